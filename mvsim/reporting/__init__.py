"""``mvsim-report DIR [DIR ...] --out DIR``: a report of any runs and sweeps, and of the paper's experiments.

Reads only what runs wrote (``metrics.json``, ``state.mcap``, ``images.mcap``,
``preview.png``, ``.hydra/``) and writes into the out dir:

- ``runs.csv``: one row per run (directory, status, every overridden
  parameter, every scalar metric as a number); no run dropped or merged;
- ``index.html`` and ``report.pdf`` (A4) with the same content: a summary of
  the paper's findings with verdicts, the runs, the paper's tables and
  figures where their experiments are present, each sweep's metrics against
  its swept parameters, and the runs that failed;
- one CSV per table, numeric (``mvsim_*``, ``paper_*``, ``deviation_*``,
  ``verdict_*`` columns), and ``failures.csv`` (its header even when empty).

Modules: :mod:`.catalog` (runs, the runs table, sweeps, matching the paper's
scenario), :mod:`.paper` (the paper's tables), :mod:`.robustness` (issue 10's
studies), :mod:`.figures` (matplotlib), :mod:`.document` (HTML and PDF).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from mvsim.schema.cmdline import EXIT_FAILED, EXIT_INPUT, Parser, os_error
from mvsim.data.recorder import read_frames, read_state
from mvsim.reporting import catalog, figures as F, materials, paper, robustness
from mvsim.reporting.catalog import Run
from mvsim.reporting.document import Document, Figure, Heading, Table, Text, table_from_frame, write_html, write_pdf
from mvsim.data.runio import write_text_atomic

log = logging.getLogger("mvsim")

STAGES = ["gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release"]
FAILURE_COLUMNS = ["run", "status", "reason"]
# Metrics shown in the HTML/PDF runs table (every metric is in runs.csv).
HEADLINE = {
    "gripper_position.settling_time_x_s": "gripper settling x [s]", "gripper_position.settling_time_y_s": "gripper settling y [s]",
    "jaw_position.max_contact_force_uN": "jaw contact force [uN]", "force_control.max_force_error_uN": "max VBFM error [uN]",
    "force_control.settling_time_s": "force settling [s]", "force_control.steady_state_error_pct": "force SSE [%]",
}
MAX_SWEEP_METRICS = 12


def write_csv(df: pd.DataFrame, path: Path) -> None:
    """A table's CSV; one without columns (no run of its kind) says so under a header instead of being one empty line."""
    if len(df.columns) == 0:
        df = pd.DataFrame({"note": [f"no run below the report's directories gives this table ({path.stem})"]})
    df.to_csv(path, index=False)


def failures(runs: list[Run]) -> pd.DataFrame:
    """Every run that is not completed, with its status and reason (columns run, status, reason)."""
    return pd.DataFrame([{"run": str(r.path), "status": r.status, "reason": r.problem} for r in runs if r.problem], columns=FAILURE_COLUMNS)


def _state(run: Run) -> pd.DataFrame | None:
    path = run.path / "state.mcap"
    return read_state(path) if path.exists() else None


def showcase(runs: list[Run]) -> Run | None:
    """A complete six-stage paper-scenario run with its frames: the source of the time responses."""
    full = [r for r in paper.usable(runs, "episode", "release") if (r.path / "images.mcap").exists() and (r.path / "state.mcap").exists()
            and catalog.paper_scenario(r, ("sample_hz",))]
    full.sort(key=lambda r: abs(r.params["sample_hz"] - 30))
    return full[0] if full else None


def frame_strip(run: Run, state: pd.DataFrame) -> list[tuple[str, np.ndarray]]:
    wanted = {}
    for stage in STAGES:
        idx = np.nonzero((state["stage"] == stage).to_numpy())[0]
        if idx.size:
            wanted[int(idx[-1])] = stage
    frames = {i: f for _, i, f in read_frames(run.path / "images.mcap", sorted(wanted))}
    return [(wanted[i].replace("_", "\n"), frames[i]) for i in sorted(wanted) if i in frames]


def processing_steps(run: Run, state: pd.DataFrame) -> list[tuple[str, np.ndarray]]:
    """The jaw stage's first frame through the vision: filtered, binarized, and what it found drawn on it."""
    import cv2

    from mvsim.imaging.camera import Camera
    from mvsim.runner.configure import build_config
    from mvsim.sim.geometry import plane_z
    from mvsim.vision.pipeline import Vision

    cfg = build_config(run.cfg)
    idx = int(np.nonzero((state["stage"] == "jaw_position").to_numpy())[0][0])
    frame = next(f for _, i, f in read_frames(run.path / "images.mcap", [idx]) if i == idx)
    _, cam = Camera.views(cfg.camera, plane_z(cfg.gripper))
    vision = Vision(cfg.vision, cfg.gripper)
    view = vision.observe(frame, cam).frame
    lv = vision.levels(view)
    jaws = vision.find_jaws(view, lv, cam)
    vision.measure_widths(view, cam, jaws)
    gap = vision.gap(view, cam, jaws, lv)
    top, bottom = vision.object_ends(view, lv)
    u, v, _ = vision.object_centre(view, lv)
    box = vision.tip_region(view, cam, jaws)
    p = cfg.vision
    filtered = cv2.medianBlur(view, p.filter_size) if p.filter_size > 1 else view
    binary = np.full_like(view, 255)
    binary[(filtered >= p.plunger_threshold) & (filtered < p.object_threshold)] = 150
    binary[filtered < p.jaw_threshold] = 0
    found = cv2.cvtColor(view, cv2.COLOR_GRAY2RGB)
    cv2.rectangle(found, (box.u0, box.v0), (box.u1, box.v1), (0, 120, 255), 3)
    for face in gap.faces:
        cv2.line(found, (box.u0, int(round(face))), (box.u1, int(round(face))), (255, 0, 0), 3)
    for end in (top, bottom):
        cv2.line(found, (int(u) - 60, int(round(end))), (int(u) + 60, int(round(end))), (0, 170, 0), 3)
    cv2.drawMarker(found, (int(round(u)), int(round(v))), (0, 170, 0), cv2.MARKER_CROSS, 40, 3)
    return [("zoomed frame", view), (f"median {p.filter_size} px", filtered), ("thresholds", binary),
            (f"found: G2 {gap.gap * cam.position_resolution * 1e6:.1f} um", found)]


def _runs_display(runs: list[Run], table: pd.DataFrame) -> pd.DataFrame:
    """The runs table as the HTML and the PDF show it: run, status, its overrides in one column, the headline metrics."""
    shown = pd.DataFrame({"run": table["run"], "status": table["status"],
                          "overrides": [" ".join(o for o in r.overrides if not o.startswith(("hydra.", "overwrite=", "resume="))) for r in runs]})
    for key, label in HEADLINE.items():
        if key in table.columns:
            shown[label] = table[key].to_numpy()
    return shown


def _varies(values: pd.Series) -> bool:
    """More than rounding noise apart (an R^2 of 0.99999997 +- 1e-9 is not a trend)."""
    v = values.dropna().to_numpy(dtype=float)
    return v.size > 1 and float(v.max() - v.min()) > 1e-6 * max(float(np.abs(v).max()), 1e-12)


def _sweep_figures(doc: Document, sweeps: list[catalog.Sweep], table: pd.DataFrame) -> None:
    """Every varying metric of each sweep against each swept numeric parameter (seeds are replicates, not an axis),
    one line per combination of the other swept parameters; the paper's bounds first (and drawn), 12 metrics a figure."""
    bounds = robustness.paper_bounds()
    for sw in sweeps:
        rows = table[table["_path"].isin({str(r.path) for r in sw.runs})]
        axes = [x for x in sw.numeric if x != "seed"]
        if rows.empty or not axes:
            continue
        # Stage start and end times (stages.*) are bookkeeping, in runs.csv; the figures show the metrics.
        metric_cols = [c for c in rows.columns if "." in c and c not in sw.numeric and not c.startswith(("hydra", "stages."))
                       and pd.api.types.is_numeric_dtype(rows[c]) and not pd.api.types.is_bool_dtype(rows[c]) and _varies(rows[c])]
        bounded = [c for c in metric_cols if c in bounds]
        ordered = bounded + [c for c in metric_cols if c not in bounded]
        chunks = [ordered[k : k + MAX_SWEEP_METRICS] for k in range(0, len(ordered), MAX_SWEEP_METRICS)]
        for x in axes:
            others = [c for c in sw.categorical + [n for n in sw.numeric if n != x] if c != "seed"]
            if not others or rows.groupby(others, dropna=False).ngroups <= 8:
                group = others
            else:
                group = [c for c in sw.categorical if c != "seed"][:1]
            agg = " Points are means over the other swept values, bars their range." if set(others) - set(group) or "seed" in sw.numeric + sw.categorical else ""
            for k, chosen in enumerate(chunks):
                part = f" (metrics {k * MAX_SWEEP_METRICS + 1}-{k * MAX_SWEEP_METRICS + len(chosen)} of {len(ordered)})" if len(chunks) > 1 else ""
                doc.add(Figure(f"Sweep {sw.path.name} ({len(rows)} runs): metrics against {x}{part}" + (f", one line per {', '.join(group)}" if group else "") + "." + agg,
                               F.sweep_metrics(rows, x, chosen, group, bounds)))


def build(dirs: list[Path], out: Path) -> dict[str, Any]:
    """Write the report of the runs below ``dirs`` into ``out``; returns counts (runs, failed, rows per table)."""
    runs = catalog.find_runs(dirs)
    roots = [Path(d) for d in dirs]
    out.mkdir(parents=True, exist_ok=True)
    doc = Document(f"mvsim report: {len(runs)} runs")
    done = sum(r.status == "completed" for r in runs)
    doc.add(Text(f"Runs from {', '.join(map(str, dirs))}: {done} completed, {len(runs) - done} not (listed at the end). "
                 "Every number is read from what the runs wrote; the paper is Yu and Hao, \"On a Vision-Based Manipulator Simulator\", "
                 "Actuators 2023, 12(2), 78."))

    # The runs table: runs.csv in full, the HTML and PDF with its parameters and headline metrics.
    table = catalog.runs_table(runs, roots)
    write_csv(table, out / "runs.csv")
    table["_path"] = [str(r.path) for r in runs]

    # The paper's tables.
    t1, t2, t3 = paper.table1(runs), paper.table2(runs), paper.table3(runs)
    t4, comp4 = paper.table4(runs)
    tc = paper.calibration(runs)
    comparisons = [t1, t2, t3, t4, tc]
    for t in comparisons:
        write_csv(t.to_frame(), out / f"{t.name}.csv")
    present = [t for t in comparisons if not t.empty]
    findings = summary(comparisons, runs)
    if present or not findings.empty:
        doc.add(Heading("Summary: the paper's findings, reproduced or not"))
        doc.add(Text("One row per table, generation and metric: the worst mvsim value over the table's rows against the paper's. "
                     "matches: within the metric's tolerance or 10 %; better / worse: in the metric's good direction; "
                     "meets / misses the bound: against the paper's '< x'.", note=True))
        write_csv(findings, out / "summary.csv")
        doc.add(table_from_frame("Findings", findings, csv="summary.csv", marks=[[""] * (findings.shape[1] - 1) + [v] for v in findings["verdict"]], keys=2))

    show = showcase(runs)
    show_df = _state(show) if show is not None else None
    if present:
        doc.add(Heading("The paper's results"))
        for t in present:
            headers, cells, marks = t.display()
            doc.add(Table(t.title, headers + ["run"], [c + [catalog.relative_path(Path(r["run"]), roots)] for c, r in zip(cells, t.rows)],
                          [m + [""] for m in marks], t.note, f"{t.name}.csv", keys=len(t.keys)))
            _paper_figures(doc, t, runs, show, show_df)

    write_csv(comp4, out / "force_comparison.csv")
    release = paper.release_table(runs)
    write_csv(release, out / "release.csv")
    stab = paper.stability_table(runs)
    write_csv(stab, out / "stability.csv")
    rob = robustness.robustness(runs)
    write_csv(rob, out / "robustness.csv")
    factors = robustness.factor_summary(rob)
    write_csv(factors, out / "robustness_factors.csv")
    mats = materials.materials_table(runs)
    write_csv(mats, out / "materials.csv")
    rank1, rank4 = robustness.rankings(runs)
    write_csv(rank1, out / "ranking_gripper.csv")
    write_csv(rank4, out / "ranking_force.csv")
    rel = lambda df: df.assign(run=[catalog.relative_path(Path(p), roots) for p in df["run"]]) if "run" in df else df  # noqa: E731
    beyond = [
        ("Force controllers and gap methods (Sec. 3.5)", "Every force controller with both gap methods; the last column is what the gap measurement achieved: "
         "RMS of measured - true jaw gap about its bias over force control and hold.", rel(comp4), "force_comparison.csv", 3),
        ("Release (stage 6)", "Adhesion (a JKR pull-off on the tips' faces, a cohesive zone of object.adhesion.range): when the jaws open, both bonds pull "
         "alike, the weaker lets go at its pull-off force and the object stays on the other, which drags it until the plunger pushes it past the tip's edge, "
         "where the contact, and so the pull-off, is as small as the edge. Dragged: the object's path while held by adhesion alone.", rel(release), "release.csv", 3),
        ("Materials: the paper's linear object against viscoelastic ones", "conf/experiment/materials.yaml: each material's own calibration (its slope against "
         "the relaxed and the instantaneous stiffness), the VBFM error and the force settling. The paper's Eq. 6 assumes a linear elastic object "
         "(object=paper); a hydrogel bead and a cell (standard linear solids, conf/object/) are stiffer at once than relaxed, so a line fitted at the "
         "calibration's rate reads a held squeeze wrong as the stress relaxes.", rel(mats), "materials.csv", 2),
        ("Fig. 9: stability of the length measurements", "Standard deviation and range over the repeats of one scene. The paper: the original threshold method "
         "unstable, the new one stable.", rel(stab), "stability.csv", 1),
        ("Robustness: success rate per factor level", "Runs of the robustness study (conf/experiment/robustness.yaml) at each level, over all other factors and "
         "seeds. Within bounds: completed and every bound of mvsim/thresholds/paper.yaml met.", factors, "robustness_factors.csv", 2),
        ("Robustness: every condition", "One row per condition over its seeds; metrics are the worst over the seeds. Camera realistic = conf/camera/microscope.yaml, "
         "actuator piezo = conf/actuator/piezo.yaml; blur and noise on top of the camera's own; start in mm.", rob, "robustness.csv", 6),
        ("Table 1 comparison on the ideal and the realistic plant", "Gripper controllers at 30 Hz (conf/experiment/realistic_controllers.yaml), ranked by the "
         "slower axis' settling time, then SSE. Realistic: microscope camera and piezo actuators.", rank1, "ranking_gripper.csv", 1),
        ("Table 4 comparison on the ideal and the realistic plant", "Force controllers at 30 Hz with the incremental PID gripper controller and the centre-point "
         "method, ranked by settling time, then SSE. improved_pid_piezo is tuned for the piezo jaws' creep.", rank4, "ranking_force.csv", 1),
    ]
    if any(not df.empty for _, _, df, _, _ in beyond) or show is not None:
        doc.add(Heading("Beyond the paper's tables"))
    for title, note, df, csv, keys in beyond:
        if df.empty:
            continue
        doc.add(table_from_frame(title, df, note=note, csv=csv, keys=keys))
        if title.startswith("Force controllers"):
            doc.add(Figure("Settling time and steady-state error of every force controller and gap method against sample frequency.", F.force_comparison(comp4)))
        if title.startswith("Release") and show_df is not None:
            doc.add(Figure(f"Release in {catalog.relative_path(show.path, roots)}: each jaw's force on the object (symmetric log; negative: adhesion pulling), "
                           "the adhesion bonds and the plunger's contact, and the object's and the plunger's paths.", F.release(show_df)))
        if title.startswith("Materials"):
            series = {name: df for name, r in materials.series_runs(runs).items() if (df := _state(r)) is not None}
            if series:
                ref = next(iter(materials.series_runs(runs).values())).params["reference_force"]
                doc.add(Figure("Force control and hold at 30 Hz for each material: the true force and the force VBFM measured from the images. "
                               "The viscoelastic objects' true force drifts while the measured one holds the reference.", F.materials(series, ref)))
        if title.startswith("Fig. 9"):
            for r in paper.usable(runs, "stability", "stability"):
                if r.params["label"] == "stability_microscope" or catalog.paper_scenario(r, ("task", "stability")):
                    cam = "the microscope camera (photon noise, lens blur, flat-field-corrected light)" if r.params["label"] == "stability_microscope" else \
                        f"the ideal camera with {r.metrics['stability'].get('noise_std')} grey levels of Gaussian noise"
                    doc.add(Figure(f"The paper's Fig. 9 under {cam}: {r.metrics['stability']['repeats']} length measurements of one scene by the original "
                                   "threshold method and the new one.", F.stability(r.metrics["stability"])))
    if show is not None and show_df is not None:
        _showcase_figures(doc, show, show_df, roots)

    sw = catalog.sweeps(runs)
    if any(s.numeric for s in sw):
        doc.add(Heading("Sweeps"))
        doc.add(Text("Each sweep's metrics against each swept numeric parameter, grouped by the others; the paper's bounds first.", note=True))
        _sweep_figures(doc, sw, table)

    doc.add(Heading("Runs"))
    doc.add(Text("runs.csv has every run with every overridden parameter and every scalar metric as its own column; below, "
                 "each run's overrides and its headline metrics.", note=True))
    doc.add(table_from_frame(f"Runs ({len(table)})", _runs_display(runs, table), csv="runs.csv", keys=1))

    fails = failures(runs)
    write_csv(fails, out / "failures.csv")
    doc.add(Heading("Runs that failed or are incomplete"))
    doc.add(table_from_frame(f"Failed or incomplete ({len(fails)})", rel(fails), csv="failures.csv"))
    write_html(doc, out / "index.html")
    pages = write_pdf(doc, out / "report.pdf")
    F.close_all()
    return {"runs": len(runs), "failed": len(fails), "pages": pages, "figures": len(doc.figures),
            "tables": {t.name: len(t.rows) for t in comparisons}}


def _paper_figures(doc: Document, t: paper.Comparison, runs: list[Run], show: Run | None, show_df) -> None:
    """The figures that go with a paper table."""
    if t.name == "table1_gripper_position":
        frame = t.to_frame()
        doc.add(Figure("Settling time of each gripper controller along (x) and across (y) the gripper axis against sample frequency; stars: the paper's.",
                       F.controller_settling(frame)))
        series = {}
        for r in paper.usable(runs, "episode", "gripper_position"):
            if int(r.params["sample_hz"]) == 30 and catalog.paper_scenario(r, ("sample_hz", "controller.gripper")) and r.params["gripper_controller"] not in series:
                df = _state(r)
                if df is not None:
                    series[r.params["gripper_controller"]] = df
        if series:
            doc.add(Figure("Step responses of the gripper controllers at 30 Hz (the paper's Fig. 7): the true object-minus-tips error in px of the initial "
                           "camera; the green band is the +-1 px settling band.", F.gripper_responses(dict(sorted(series.items())))))
    elif t.name == "table2_camera":
        import cv2

        new = [r for r in t.rows if r["generation"] == "new"]
        if new:
            png = Path(new[0]["run"]) / "preview.png"
            img = cv2.imread(str(png), cv2.IMREAD_COLOR) if png.exists() else None
            if img is not None:
                doc.add(Figure("The initial (f = 10 mm) and the zoomed (f = 35 mm) views of the paper's scenario, with the motion range and the zoomed "
                               "view's footprint, as the Image Generation Simulator draws them (preview.png).", F.image_panels([("", img[:, :, ::-1])], height=4.2)))
        if show_df is not None:
            doc.add(Figure("Camera control (stage 2) in the showcase run: focal length and Zc while the camera zooms.", F.camera_control(show_df)))
    elif t.name == "table3_jaw_position":
        series = {}
        if show_df is not None:
            series[f"new, {show.params['sample_hz']:g} Hz"] = show_df
        orig = [r for r in paper.usable(runs, "episode", "jaw_position") if r.params["jaw_mode"] == "two_state"]
        if orig:
            df = _state(orig[0])
            if df is not None:
                series[f"original (approx.), {orig[0].params['sample_hz']:g} Hz"] = df
        if series:
            doc.add(Figure("Jaw position control, its last 25 um (the stage starts about 200 um away): the measured G1 and the true gap between "
                           "the jaws and the object; left the new generation (a P law on the nearer jaw's gap), right the original's two-state "
                           "closing (fast, then slow, until the measured G1 <= 0), which ends pressed into the object.", F.jaw_closing(series)))
    elif t.name == "table4_force_control":
        series = {}
        for r in paper.usable(runs, "episode", "force_control"):
            if int(r.params["sample_hz"]) == 30 and r.params["gap_method"] == "center_point" and catalog.paper_scenario(r, ("sample_hz", "controller.force", "vision.gap_method")):
                df = _state(r)
                if df is not None and r.params["force_controller"] not in series:
                    series[r.params["force_controller"]] = df
        if series:
            ref = float(next(iter(paper.usable(runs, "episode", "force_control"))).flat["reference_force"])
            doc.add(Figure("Force control and hold at 30 Hz with the centre-point method, one line per force controller: the true contact force (left) "
                           "and the VBFM error, measured minus true (right).", F.force_controllers(dict(sorted(series.items())), ref)))
    elif t.name == "calibration":
        cal = paper.default_calibration(runs)
        df = _state(cal) if cal is not None else None
        if df is not None:
            from mvsim.vision import vbfm

            gap, force = vbfm.squeeze_pairs(df)
            c = cal.metrics["calibration"]
            if gap.size >= 3:
                doc.add(Figure(f"The calibration fit (the paper's Eq. 6, Fig. 10) at {cal.params['jaw_velocity'] * 1e6:g} um/s and a {cal.params['zoom_focal_length'] * 1e3:g} mm zoom: "
                               f"true contact force against measured gap with the fitted line (R^2 = {c['r2']:.6f}, {c['n_points']} points) and Eq. 6, and the residuals.",
                               F.calibration_fit(gap, force, c["slope_N_per_m"], c["intercept_N"], paper.PAPER_EQ6)))
        frame = pd.DataFrame([{"jaw velocity [um/s]": r["jaw velocity [um/s]"], "zoom f [mm]": r["zoom f [mm]"], "slope [N/m]": r["mvsim"]["slope_N_per_m"]} for r in t.rows])
        if len(frame) > 1:
            doc.add(Figure("The fitted slope across the calibration runs' jaw velocities and zooms, against Eq. 6's.", F.calibration_slopes(frame, paper.PAPER_EQ6[0])))


def _showcase_figures(doc: Document, show: Run, df: pd.DataFrame, roots: list[Path]) -> None:
    name = catalog.relative_path(show.path, roots)
    ref = float(show.flat["reference_force"])
    doc.add(Figure(f"Force control and hold in {name} (the paper's Fig. 13): measured (VBFM) and true force, the reference, the +-2 % settling band; "
                   "right, the same near the reference with the +-0.5 % band.", F.force_response(df, ref)))
    doc.add(Figure(f"The gap measurement's error in {name}: measured minus true G2 over jaw position, force control and hold.", F.gap_error(df)))
    try:
        steps = processing_steps(show, df)
    except (ValueError, StopIteration, RuntimeError) as exc:
        doc.add(Text(f"The image processing figure could not be drawn: {exc}", note=True))
    else:
        doc.add(Figure(f"Image processing on the jaw stage's first zoomed frame of {name}: the frame, median-filtered, binarized by the jaw and object "
                       "thresholds, and what the vision found: the tip region (blue), the jaws' inner faces (red), the object's ends and centre (green).",
                       F.image_panels(steps, height=2.4)))
    strip = frame_strip(show, df)
    if strip:
        doc.add(Figure(f"The six stages of {name}: the last frame of each.", F.image_panels(strip, height=1.9)))


def summary(comparisons: list[paper.Comparison], runs: list[Run]) -> pd.DataFrame:
    """The summary's findings: per table, generation and metric, the worst mvsim value against the paper's, and a verdict."""
    rows = []
    for t in comparisons:
        groups: dict[str, list[dict]] = {}
        for r in t.rows:
            groups.setdefault(str(r.get("generation", "")), []).append(r)
        for gen, members in groups.items():
            for m in t.metrics:
                judged = [(paper.number(r["mvsim"].get(m.key)), r["paper"].get(m.key), r) for r in members if r["paper"].get(m.key) is not None]
                if not judged:
                    continue
                def badness(item):
                    mv, p, _ = item
                    if mv is None:
                        return float("inf")
                    pv = p.value if isinstance(p, paper.Bound) else float(p)
                    return (mv - pv) * (1 if m.better != "higher" else -1) if m.better else abs(mv - pv)
                mv, p, worst = max(judged, key=badness)
                pv = p.value if isinstance(p, paper.Bound) else paper.number(p)
                varying = [k for k in t.keys if k != "generation" and len({repr(r.get(k)) for _, _, r in judged}) > 1]
                cond = ", ".join(f"{k} {paper.fmt(worst[k])}" for k in varying)
                rows.append({"table": t.title.split(":")[0], "generation": gen, "metric": f"{m.label}" + (f" [{m.unit}]" if m.unit else ""),
                             "rows": len(judged), "worst at": cond, "mvsim": mv, "paper": str(p) if isinstance(p, paper.Bound) else pv,
                             "deviation": None if mv is None or pv is None else mv - pv, "verdict": paper.verdict(mv, p, m)})
    for r in paper.usable(runs, "stability", "stability"):
        if r.params["label"] == "stability_microscope" or catalog.paper_scenario(r, ("task", "stability")):
            s = r.metrics["stability"]["methods"]
            o, n = s["original"]["std_um"], s["new"]["std_um"]
            where = "microscope camera" if r.params["label"] == "stability_microscope" else "ideal camera + Gaussian noise"
            rows.append({"table": "Fig. 9", "generation": where, "metric": f"length std of the new method [um] (original: {o:.3g})", "rows": 1, "worst at": "",
                         "mvsim": n, "paper": "original unstable, new stable", "deviation": None,
                         "verdict": "reproduced" if o > 1.5 * n and o > 0 else "not reproduced"})
    df = pd.DataFrame(rows, columns=["table", "generation", "metric", "rows", "worst at", "mvsim", "paper", "deviation", "verdict"])
    return df


def main(argv: list[str] | None = None) -> int:
    parser = Parser(prog="mvsim-report", description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    missing = [d for d in args.dirs if not d.is_dir()]
    if missing:
        print(f"mvsim-report: error: not a directory: {missing[0]}", file=sys.stderr)
        return EXIT_INPUT
    try:
        result = build(args.dirs, args.out)
    except OSError as exc:
        print(f"mvsim-report: error: {os_error(exc)}", file=sys.stderr)
        return EXIT_FAILED
    print(f"report: {args.out / 'index.html'} and {args.out / 'report.pdf'} ({result['pages']} pages, {result['figures']} figures) "
          f"from {result['runs']} runs ({result['failed']} failed or incomplete); one row per run in {args.out / 'runs.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
