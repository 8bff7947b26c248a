"""The README's measured numbers, written from what runs and benchmarks wrote: nothing copied by hand.

    python -m mvsim.reporting.readme [--report reports/paper] [--benchmarks benchmarks/results] [--check] README.md

Each block between ``<!-- mvsim:generated NAME -->`` and ``<!-- /mvsim:generated NAME -->`` is
replaced by the table ``NAME`` made from the report's CSVs (``mvsim-reproduce``) or the
benchmarks' JSON files (each benchmark's ``--json``). A block whose source is missing is left
as it is, and said so. ``--check`` changes nothing and exits 1 if any block would change.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Callable


from mvsim.reporting.readme_beyond import autofocus, brownian, moving, pick_place, release_vibration
from mvsim.reporting.readme_tables import _csv, _json, fmt, markdown

BLOCK = re.compile(r"(<!-- mvsim:generated (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /mvsim:generated (?P=name) -->)", re.S)


# -- the blocks ------------------------------------------------------------------------------------
def by_rate(report: Path, _: Path) -> str | None:
    """The paper scenario at each sample rate: Tables 1, 3 and 4's new generation and the release."""
    t1, t3, t4, rel = (_csv(report, n) for n in ("table1_gripper_position", "table3_jaw_position", "table4_force_control", "release"))
    if t1 is None or t3 is None or t4 is None:
        return None
    t1 = t1[(t1["generation"] == "new")].set_index("sample_hz")
    t3 = t3[t3["generation"] == "new"].set_index("sample_hz")
    t4 = t4[t4["generation"] == "new"].set_index("sample_hz")
    rel = rel[(rel["controller"] == "positional_pid") & (rel["gap method"] == "center_point")].drop_duplicates("sample_hz").set_index("sample_hz") if rel is not None else None
    rows = []
    for hz in sorted(set(t1.index) & set(t3.index) & set(t4.index)):
        a, b, c = t1.loc[hz], t3.loc[hz], t4.loc[hz]
        release = "-"
        if rel is not None and hz in rel.index:
            r = rel.loc[hz]
            release = f"{fmt(r['release time [s]'])} s, {'stuck, ' if str(r['stuck to a tip']) == 'True' else ''}dragged {fmt(r['dragged [um]'])} um"
        rows.append([int(hz), f"{fmt(a['mvsim_settling_time_x_s'])} / {fmt(a['mvsim_settling_time_y_s'])} s",
                     f"{a['mvsim_steady_state_error_x_px']:.3f} / {a['mvsim_steady_state_error_y_px']:.3f} px",
                     f"{fmt(b['mvsim_adjustment_time_s'])} s ({round(b['mvsim_adjustment_time_s'] * hz)} periods), {b['mvsim_contact_detection_gap_um']:+.2f} um, {fmt(b['mvsim_max_contact_force_uN'])} uN",
                     f"{fmt(c['mvsim_settling_time_s'])} s", f"{fmt(c['mvsim_steady_state_error_pct'])} %", f"{fmt(c['mvsim_max_force_error_uN'])} uN",
                     f"{fmt(c['mvsim_measured_position_resolution_um'])} um, {fmt(c['mvsim_measured_force_resolution_uN'])} uN", release])
    return markdown(["sample_hz", "settling x / y", "SSE x / y", "jaw stage (time, true gap at its end, max force)", "force settling", "force SSE (hold)",
                     "max VBFM error", "measured resolution", "release"], rows)


def gripper_saturation(report: Path, _: Path) -> str | None:
    """Why mvsim's Table 1 settles faster at higher rates: how long the stage ran at its speed limit."""
    t1 = _csv(report, "table1_gripper_position")
    if t1 is None:
        return None
    from mvsim.runner.results import load

    rows = []
    for _, r in t1[(t1["generation"] == "new")].sort_values("sample_hz").iterrows():
        run = load(r["run"])
        df = run.to_pandas(units=False)
        g = run.config.gripper
        stage = df[df["stage"] == "gripper_position"]
        vmax = g.stage.max_velocity
        at_limit = (stage["command.vx"].abs() >= vmax * (1 - 1e-9)).sum() / run.config.sample_hz
        travel = abs(stage["true.tips_x"].iloc[-1] - stage["true.tips_x"].iloc[0])
        hz = int(r["sample_hz"])
        rows.append([hz, f"{fmt(r['mvsim_settling_time_x_s'])} s ({round(r['mvsim_settling_time_x_s'] * hz)} periods)", f"{fmt(at_limit)} s",
                     f"{fmt(travel * 1e3)} mm / {fmt(vmax * 1e3)} mm/s = {fmt(travel / vmax)} s"])
    return markdown(["sample_hz", "settling x (incremental PID)", "x commanded at the speed limit", "the travel at the speed limit"], rows)


def paper_tables(report: Path, _: Path) -> str | None:
    """Each paper table's rows against the paper's numbers (the report's summary, one row per metric)."""
    summary = _csv(report, "summary")
    if summary is None:
        return None
    cols = list(summary.columns)
    return markdown(cols, summary.astype(object).where(summary.notna(), None).values.tolist())


def calibration(report: Path, _: Path) -> str | None:
    cal = _csv(report, "calibration")
    if cal is None:
        return None
    rows = [[r["source"], r["jaw velocity [um/s]"], r["zoom f [mm]"], f"{r['mvsim_slope_N_per_m']:.5f}", f"{r['mvsim_intercept_N']:.7f}", f"{r['mvsim_r2']:.6f}"] for _, r in cal.iterrows()]
    return markdown(["source", "jaw velocity [um/s]", "zoom f [mm]", "slope [N/m] (Eq. 6: -2.7778)", "intercept [N] (Eq. 6: 0.0013889)", "R^2"], rows)


def materials(report: Path, _: Path) -> str | None:
    m = _csv(report, "materials")
    if m is None:
        return None
    keep = ["material", "sample_hz", "k relaxed [N/m]", "k at once [N/m]", "calibration slope [N/m]", "calibration R^2", "max VBFM error, force control [uN]",
            "settling [s]", "max VBFM error, hold [uN]", "steady-state error [%]", "stuck to tip"]
    return markdown(keep, [[r[k] if k != "calibration R^2" else f"{r[k]:.4f}" for k in keep] for _, r in m.iterrows()])


CONVERGENCE_KEYS = [("force_control.max_force_error_uN", "max VBFM error [uN]"), ("force_control.settling_time_s", "force settling [s]"),
                    ("force_control.steady_state_error_pct", "force SSE [%]"), ("hold.max_force_error_uN", "hold VBFM error [uN]"),
                    ("release.release_time_s", "release time [s]"), ("release.drag_um", "drag [um]")]


def convergence(_: Path, benchmarks: Path) -> str | None:
    """benchmarks/convergence.py --json: the default rung against the finest, per case."""
    data = _json(benchmarks, "convergence")
    if data is None:
        return None
    rows = []
    for case, result in data.items():
        d, f = result["rungs"]["defaults"], result["rungs"]["finest"]
        rungs = len(result["rungs"]) - 1
        rows.append([case.replace("Hz/", " Hz, "), f"{result['failures']} of {rungs * len(f)}"] + [f"{fmt(d.get(k), 5)} / {fmt(f.get(k), 5)}" for k, _ in CONVERGENCE_KEYS])
    return markdown(["case", "values outside the tolerance"] + [f"{label}, default / finest" for _, label in CONVERGENCE_KEYS], rows)


def physics(_: Path, benchmarks: Path) -> str | None:
    """benchmarks/episode.py --json (default and microscope): the plant's CPU time per stepped period."""
    rows = []
    for name, label in (("episode", "ideal camera (default)"), ("episode_microscope", "microscope preset")):
        r = _json(benchmarks, name)
        if r is None:
            continue
        rows.append([label, r["repeats"], r["substeps_per_period"], f"{r['stepped_periods']} of {r['periods']}", f"{r['physics_cpu_ms_per_period']:.3f} ms",
                     f"{r['cpu_real_time_factor_median']:.1f}x" if "cpu_real_time_factor_median" in r else "-"])
    if not rows:
        return None
    return markdown(["episode", "repeats", "physics steps a period", "periods stepped", "physics CPU per stepped period (median)", "episode, CPU real-time factor"], rows)


def episode(_: Path, benchmarks: Path) -> str | None:
    """benchmarks/episode.py --json (default and microscope): each part per period against the floor."""
    cases = [(label, r) for name, label in (("episode", "ideal camera (default)"), ("episode_microscope", "microscope preset")) if (r := _json(benchmarks, name)) is not None]
    if not cases:
        return None
    rows = [["repeats"] + [str(r["repeats"]) for _, r in cases],
            ["real-time factor, wall (median / worst)"] + [f"{r['real_time_factor_median']:.1f}x / {r['real_time_factor_worst']:.1f}x" for _, r in cases],
            ["real-time factor, process CPU (median)"] + [f"{r['cpu_real_time_factor_median']:.1f}x" for _, r in cases],
            ["floor's real-time factor"] + [f"{r['floor_real_time_factor_median']:.1f}x" for _, r in cases],
            ["floor ratio, median (repeats)"] + [f"{r['floor_ratio']:.2f} ({min(r['floor_ratio_runs']):.2f}-{max(r['floor_ratio_runs']):.2f})" for _, r in cases],
            ["physics CPU per stepped period"] + [f"{r['physics_cpu_ms_per_period']:.3f} ms ({r['stepped_periods']} of {r['periods']} periods)" for _, r in cases]]
    for part in ("physics", "render", "vision", "control", "recording"):
        cells = []
        for _, r in cases:
            e, f = r["cost_per_period_ms"].get(part), r["floor_cost_per_period_ms"].get(part)
            cells.append(f"{e:.2f} ms" if f is None else f"{e:.2f} / {f:.2f} ms")
        rows.append([f"{part}, episode / floor (wall)"] + cells)
    rows.append(["noise, one frame"] + [f"{r['noise_ms_per_frame']:.2f} ms" if r["noise_ms_per_frame"] else "-" for _, r in cases])
    rows.append(["images.mcap"] + [f"{r['files_bytes'].get('images.mcap', 0) / 1e6:.2f} MB" for _, r in cases])
    return markdown([""] + [label for label, _ in cases], rows)


def reproduce(report: Path, _: Path) -> str | None:
    """mvsim-reproduce's own account (reproduce.json): runs, times, the report."""
    path = report / "reproduce.json"
    if not path.exists():
        return None
    r = json.loads(path.read_text())
    rows = [[f"{r['runs']} ({r['paper_runs']} the paper's own experiments)", f"{r['jobs']} jobs on {r['cores']} cores", f"{r['runs_wall_s'] / 60:.1f} min",
             f"{r['report_wall_s']:.0f} s, {r['pages']} pages, {r['figures']} figures", f"{r['wall_s'] / 60:.1f} min", f"{r['cpu_s'] / 60:.1f} min"]]
    return markdown(["runs", "workers", "the runs (wall)", "the report (wall)", "total (wall)", "CPU time"], rows)


def robustness(report: Path, _: Path) -> str | None:
    """The robustness study per camera and actuators against blur and noise: completed / within bounds, over the angles, starts and seeds."""
    rob = _csv(report, "robustness")
    if rob is None:
        return None
    rob = rob.assign(done=rob["completed %"] * rob["runs"] / 100.0, ok=rob["within bounds %"] * rob["runs"] / 100.0)
    names = {(0.0, 0.0): "none", (2.0, 0.0): "blur 2 px", (0.0, 10.0): "noise 10", (2.0, 10.0): "blur 2 + noise 10"}
    rows = []
    for (camera, actuator), part in rob.groupby(["camera", "actuator"], sort=True):
        cells = []
        for key in names:
            cell = part[(part["blur_px"] == key[0]) & (part["noise"] == key[1])]
            n = cell["runs"].sum()
            cells.append(f"{100 * cell['done'].sum() / n:.0f} % / {100 * cell['ok'].sum() / n:.0f} %" if n else "-")
        rows.append([f"{camera}, {actuator}", *cells])
    total = rob["runs"].sum()
    rows.append([f"all {total} runs", f"{100 * rob['done'].sum() / total:.0f} % / {100 * rob['ok'].sum() / total:.0f} %", "", "", ""])
    return markdown(["camera, actuators", *names.values()], rows)


def robustness_effects(report: Path, _: Path) -> str | None:
    """Each factor's main effect in the robustness study, from its design (robustness_effects.csv)."""
    eff = _csv(report, "robustness_effects")
    if eff is None or eff.empty:
        return None
    return markdown(["factor (from -> to)", "completed", "within bounds", "VBFM error (max)", "force SSE (max)"],
                    [[f"{r['factor']} ({r['from']} -> {r['to']})", f"{r['effect on completed %']:+.0f} points", f"{r['effect on within bounds %']:+.0f} points",
                      f"{r['effect on VBFM error uN (max)']:+.2f} uN", f"{r['effect on force SSE % (max)']:+.2f} %"] for _, r in eff.iterrows()])


def rankings(report: Path, _: Path) -> str | None:
    """The controller rankings on the ideal and the realistic plant (experiment=realistic_controllers)."""
    g, f = _csv(report, "ranking_gripper"), _csv(report, "ranking_force")
    if g is None or f is None:
        return None
    out = markdown(["gripper controller", "ideal: settling, SSE, overshoot (rank)", "realistic (rank)"],
                   [[r["controller"], f"{fmt(r['ideal: settling s'])} s, {r['ideal: SSE px']:.3f} px, {fmt(r['ideal: overshoot px'], 2)} px ({r['ideal: rank']})",
                     f"{fmt(r['realistic: settling s'])} s, {r['realistic: SSE px']:.3f} px, {fmt(r['realistic: overshoot px'], 2)} px ({r['realistic: rank']})"]
                    for _, r in g.sort_values("ideal: rank").iterrows()])
    out += "\n" + markdown(["force controller", "ideal: settling, SSE, VBFM error (rank)", "realistic (rank)"],
                            [[r["controller"], f"{fmt(r['ideal: settling s'])} s, {fmt(r['ideal: SSE %'])} %, {fmt(r['ideal: VBFM error uN'])} uN ({r['ideal: rank']})",
                              f"{fmt(r['realistic: settling s'])} s, {fmt(r['realistic: SSE %'])} %, {fmt(r['realistic: VBFM error uN'])} uN ({r['realistic: rank']})"]
                             for _, r in f.sort_values("ideal: rank").iterrows()])
    return out


PROCESS_KEYS = [("total", "the whole process"), ("imports", "imports of the command"), ("episode", "the episode's loop"), ("calibration", "automatic calibration"),
                ("resolution", "resolution measurement"), ("other", "composition, validation, results"), ("beyond_episode", "beyond the episode (target <= 1.5 s)")]


def process(_: Path, benchmarks: Path) -> str | None:
    """benchmarks/process.py --json: one mvsim process's CPU time by part, the cache cold and warm."""
    data = _json(benchmarks, "process")
    if data is None:
        return None
    rows = [[label, f"{data['cold'][k]:.2f} s", f"{data['warm'][k]:.2f} s"] for k, label in PROCESS_KEYS]
    return markdown([f"`mvsim {' '.join(data['overrides'])}`".replace(" `", "`") + f", process CPU, median of {data['repeat']}", "cache cold", "cache warm"], rows)


def env(_: Path, benchmarks: Path) -> str | None:
    """benchmarks/env.py --json: mvsim/Grasp-v0's steps per second of CPU, and the baseline's and a random policy's return."""
    d = _json(benchmarks, "env")
    if d is None:
        return None
    rows = [[f"`observation=\"{o}\"`" + (" (1000x1000 px)" if o == "image" else ""), f"{d[f'{o}_steps_per_cpu_s']:.0f}", f"{d[f'{o}_reset_cpu_s']:.2f} s"]
            for o in ("features", "image")]
    out = markdown(["observation", "steps per s of CPU", "reset (positioning and zoom)"], rows)
    pol = [[name, f"{d[f'{k}_return']:.1f}", str(d[f"{k}_steps"]), d[f"{k}_end"]] for k, name in (("paper", "the paper's stages (`PaperPolicy`)"), ("random", "uniform random actions"))]
    return out + "\n\n" + markdown(["policy (seed 0)", "return", "steps", "ended"], pol)


def tuned_gains(report: Path, _: Path) -> str | None:
    """reproduce's tuned_gains studies (tuned_gains.csv): the presets' cost and the tuned one, per plant and rate."""
    df = _csv(report, "tuned_gains")
    if df is None or df.empty:
        return None
    rows = [[r["plant"], f"{r['sample_hz']:g}", f"{r['preset cost']:.3f}", f"{r['tuned cost']:.3f}", f"{r['cost change %']:+.0f} %",
             f"{fmt(r['preset settling s'])} / {fmt(r['tuned settling s'])}", f"{fmt(r['preset overshoot %'], 2)} / {fmt(r['tuned overshoot %'], 2)}",
             f"{fmt(r['preset SSE %'], 2)} / {fmt(r['tuned SSE %'], 2)}", r["tuned gains"]] for _, r in df.iterrows()]
    return markdown(["plant", "Hz", "preset cost", "tuned cost", "change", "settling s (preset / tuned)", "overshoot %", "SSE %", "tuned gains"], rows)


def speed_targets(report: Path, benchmarks: Path) -> str | None:
    """Issue 25's targets against what the benchmarks and the reproduction measured (each row where its source exists)."""
    rows = []

    def row(target: str, source: str, value: str | None, met: bool | None) -> None:
        if value is not None:
            rows.append([target, value, "met" if met else "not met", source])

    ep, mic, turned = _json(benchmarks, "episode"), _json(benchmarks, "episode_microscope"), _json(benchmarks, "episode_turned")
    if ep:
        row("default episode >= 25x real time (process CPU)", "benchmarks/episode.py", f"{ep['cpu_real_time_factor_median']:.1f}x", ep["cpu_real_time_factor_median"] >= 25)
        row("floor ratio <= 1.5 (the floor: the regions the vision reads, the physics the model needs)", "benchmarks/episode.py",
            f"{ep['floor_ratio']:.2f}", ep["floor_ratio"] <= 1.5)
    if mic:
        row("`camera=microscope` >= 12x", "benchmarks/episode.py camera=microscope", f"{mic['cpu_real_time_factor_median']:.1f}x", mic["cpu_real_time_factor_median"] >= 12)
    ab = _json(benchmarks, "turned")
    if ab:
        # A/B in one process: two benchmark runs minutes apart meet different loads on a shared machine.
        row("`gripper.angle=0.1` within 1.3x of a straight gripper", "benchmarks/turned.py (A/B interleaved)", f"{ab['ratio_median']:.2f}x slower", ab["ratio_median"] <= 1.3)
    elif ep and turned:
        ratio = ep["cpu_real_time_factor_median"] / turned["cpu_real_time_factor_median"]
        row("`gripper.angle=0.1` within 1.3x of a straight gripper", "benchmarks/episode.py gripper.angle=0.1", f"{ratio:.2f}x slower", ratio <= 1.3)
    pr = _json(benchmarks, "process")
    if pr:
        row("one default `mvsim` process <= 1.5 s of CPU beyond its episode (cache warm)", "benchmarks/process.py", f"{pr['warm']['beyond_episode']:.2f} s", pr["warm"]["beyond_episode"] <= 1.5)
    path = report / "reproduce.json"
    if path.exists():
        r = json.loads(path.read_text())
        row("`mvsim-reproduce` <= 3 min wall on 2 cores", "mvsim-reproduce", f"{r['wall_s'] / 60:.1f} min ({r['runs']} runs)", r["wall_s"] <= 180)
        if "paper_wall_s" in r:
            row("the paper's own experiments <= 45 s", "mvsim-reproduce", f"{r['paper_wall_s']:.1f} s ({r['paper_runs']} runs)", r["paper_wall_s"] <= 45)
        row("the report <= 10 s", "mvsim-reproduce", f"{r['report_wall_s']:.0f} s", r["report_wall_s"] <= 10)
    t = _json(benchmarks, "tests")
    if t:
        row("`.ci/run` <= 12 min (its test command)", "benchmarks/tests_time.py", f"{t['wall_s'] / 60:.1f} min ({t.get('passed', 0)} tests)", t["wall_s"] <= 720)
    ap = _json(benchmarks, "app_preview")
    if ap:
        row("app preview p50 <= 150 ms, p95 <= 300 ms", "benchmarks/app_preview.py", f"{ap['image_ms_median']:.0f} / {ap['image_ms_p95']:.0f} ms",
            ap["image_ms_median"] <= 150 and ap["image_ms_p95"] <= 300)
    al = _json(benchmarks, "app_live")
    if al:
        d, lv = al["drag"], al["live"]
        row("a dragged slider: the latest value wins, no backlog (the last view within 300 ms of the release)", "benchmarks/app_live.py",
            f"{d['moves']} moves -> {d['renders']} views, the last {d['last_render_after_release_ms']:.0f} ms after the release",
            d["renders"] <= d["moves"] and d["last_render_after_release_ms"] is not None and d["last_render_after_release_ms"] <= 300)
        row("the live frame >= 5 frames/s", "benchmarks/app_live.py", f"{lv['frames_per_s']:.1f} frames/s", lv["frames_per_s"] >= 5)
    la = _json(benchmarks, "launchers")
    if la:
        row("joblib, 2 workers >= 1.8x the basic launcher (16 runs)", "benchmarks/launchers.py --runs 16", f"{la['speedup']:.2f}x ({la['runs']} runs)", la["speedup"] >= 1.8)
    return markdown(["target (issue 25)", "measured", "", "by"], rows) if rows else None


def against(report: Path, benchmarks: Path) -> str | None:
    """benchmarks/against.py --json: this checkout against an earlier commit, A/B interleaved (medians)."""
    a = _json(benchmarks, "against")
    if a is None:
        return None
    m = a["median"]
    rows = [[f"{label}, real-time factor (process CPU)", f"{m[n]['earlier']:.1f}x", f"{m[n]['this']:.1f}x", f"{m[n]['this'] / m[n]['earlier']:.2f}x"]
            for n, label in (("default", "default episode"), ("microscope", "`camera=microscope` episode"), ("turned", "`gripper.angle=0.1` episode"))]
    if "process" in m:
        p = m["process"]
        rows.append(["one default `mvsim` process beyond its episode (cache warm), CPU", f"{p['earlier']:.2f} s", f"{p['this']:.2f} s", f"{p['this'] - p['earlier']:+.2f} s"])
    e, t = m["paper"]["earlier"], m["paper"]["this"]
    rows.append(["the paper's own experiments (`mvsim-reproduce --only`), wall", f"{e['paper_wall_s']:.0f} s", f"{t['paper_wall_s']:.0f} s", f"{e['paper_wall_s'] / t['paper_wall_s']:.2f}x faster"])
    rows.append(["... the CPU time of that reproduction", f"{e['cpu_s']:.0f} s", f"{t['cpu_s']:.0f} s", f"{t['cpu_s'] / e['cpu_s'] - 1:+.0%}"])
    return markdown([f"A/B interleaved, median of {a['rounds']} rounds", f"before ({a['earlier'][:7]})", f"now ({a['this'][:7]})", "change"], rows)


BLOCKS: dict[str, Callable[[Path, Path], str | None]] = {
    "reproduce": reproduce, "by-rate": by_rate, "gripper-saturation": gripper_saturation, "paper-tables": paper_tables, "calibration": calibration, "materials": materials,
    "convergence": convergence, "physics": physics, "episode": episode, "robustness": robustness, "robustness_effects": robustness_effects, "rankings": rankings,
    "process": process, "env": env, "tuned_gains": tuned_gains, "speed-targets": speed_targets, "against": against, "autofocus": autofocus, "moving": moving, "pick_place": pick_place, "release_vibration": release_vibration, "brownian": brownian,
}


def rewrite(text: str, report: Path, benchmarks: Path) -> tuple[str, list[str], list[str]]:
    """The text with every block it can make replaced; the names replaced and those left."""
    done, left = [], []

    def sub(m: re.Match) -> str:
        name = m.group("name")
        make = BLOCKS.get(name)
        body = make(report, benchmarks) if make is not None else None
        if body is None:
            left.append(name)
            return m.group(0)
        done.append(name)
        return m.group(1) + body + m.group(4)

    return BLOCK.sub(sub, text), done, left


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mvsim.reporting.readme", description=__doc__.splitlines()[0])
    parser.add_argument("readme", type=Path)
    parser.add_argument("--report", type=Path, default=Path("reports/paper"))
    parser.add_argument("--benchmarks", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--check", action="store_true", help="exit 1 if a block would change; write nothing")
    args = parser.parse_args(argv)
    text = args.readme.read_text()
    new, done, left = rewrite(text, args.report, args.benchmarks)
    for name in left:
        print(f"readme: block {name}: no source found (left as it is)", file=sys.stderr)
    if args.check:
        if new != text:
            print("readme: generated blocks are stale", file=sys.stderr)
            return 1
        return 0
    args.readme.write_text(new)
    print(f"readme: wrote {', '.join(done) or 'nothing'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
