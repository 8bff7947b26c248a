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

Modules: :mod:`.report` (this command: build and main), :mod:`.sections` (the figure sections), :mod:`.catalog` (runs, the runs table, sweeps, matching the paper's
scenario), :mod:`.paper` (the paper's tables), :mod:`.robustness` (issue 10's
studies), :mod:`.figures` (matplotlib), :mod:`.document` (HTML and PDF).
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

import pandas as pd

from mvsim.reporting import autofocus, brownian, catalog, comparison, materials, moving, paper, pickplace, robustness, tuning
from mvsim.reporting import beyond_figures as BF
from mvsim.reporting import figures as F
from mvsim.reporting.catalog import Run
from mvsim.reporting.document import Document, Figure, Heading, Table, Text, table_from_frame
from mvsim.reporting.drawing import Painter
from mvsim.reporting.html import write_html
from mvsim.reporting.pdf import write_pdf
from mvsim.reporting.sections import paper_figures, showcase, showcase_figures, state_of, sweep_section
from mvsim.schema.cmdline import EXIT_FAILED, EXIT_INPUT, Parser, os_error

log = logging.getLogger("mvsim")




FAILURE_COLUMNS = ["run", "status", "reason"]


# Metrics shown in the HTML/PDF runs table (every metric is in runs.csv).
HEADLINE = {
    "gripper_position.settling_time_x_s": "gripper settling x [s]", "gripper_position.settling_time_y_s": "gripper settling y [s]",
    "jaw_position.max_contact_force_uN": "jaw contact force [uN]", "force_control.max_force_error_uN": "max VBFM error [uN]",
    "force_control.settling_time_s": "force settling [s]", "force_control.steady_state_error_pct": "force SSE [%]",
}




def write_csv(df: pd.DataFrame, path: Path) -> None:
    """A table's CSV; one without columns (no run of its kind) says so under a header instead of being one empty line."""
    if len(df.columns) == 0:
        df = pd.DataFrame({"note": [f"no run below the report's directories gives this table ({path.stem})"]})
    df.to_csv(path, index=False)


def failures(runs: list[Run]) -> pd.DataFrame:
    """Every run that is not completed, with its status and reason (columns run, status, reason)."""
    return pd.DataFrame([{"run": str(r.path), "status": r.status, "reason": r.problem} for r in runs if r.problem], columns=FAILURE_COLUMNS)


def _runs_display(runs: list[Run], table: pd.DataFrame) -> pd.DataFrame:
    """The runs table as the HTML and the PDF show it: run, status, its overrides in one column, the headline metrics."""
    shown = pd.DataFrame({"run": table["run"], "status": table["status"],
                          "overrides": [" ".join(o for o in r.overrides if not o.startswith(("hydra.", "overwrite=", "resume="))) for r in runs]})
    for key, label in HEADLINE.items():
        if key in table.columns:
            shown[label] = table[key].to_numpy()
    return shown


def build(dirs: list[Path], out: Path) -> dict[str, Any]:
    """Write the report of the runs below ``dirs`` into ``out``; returns counts (runs, failed, rows per table)."""
    roots = [Path(d) for d in dirs]
    out.mkdir(parents=True, exist_ok=True)
    with Painter() as painter:
        runs = catalog.find_runs(dirs, painter.map)
        doc = Document(f"mvsim report: {len(runs)} runs", painter=painter)
        return _build(runs, roots, out, doc)


def _build(runs: list, roots: list[Path], out: Path, doc: Document) -> dict[str, Any]:
    done = sum(r.status == "completed" for r in runs)
    doc.add(Text(f"Runs from {', '.join(map(str, roots))}: {done} completed, {len(runs) - done} not (listed at the end). "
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
    show_df = state_of(show) if show is not None else None
    if present:
        doc.add(Heading("The paper's results"))
        for t in present:
            headers, cells, marks = t.display()
            doc.add(Table(t.title, headers + ["run"], [c + [catalog.relative_path(Path(r["run"]), roots)] for c, r in zip(cells, t.rows)],
                          [m + [""] for m in marks], t.note, f"{t.name}.csv", keys=len(t.keys)))
            paper_figures(doc, t, runs, show, show_df)

    write_csv(comp4, out / "force_comparison.csv")
    release = paper.release_table(runs)
    write_csv(release, out / "release.csv")
    stab = paper.stability_table(runs)
    write_csv(stab, out / "stability.csv")
    rob = robustness.robustness(runs)
    write_csv(rob, out / "robustness.csv")
    factors = robustness.factor_summary(rob)
    write_csv(factors, out / "robustness_factors.csv")
    effects = robustness.effects(rob)
    write_csv(effects, out / "robustness_effects.csv")
    design = robustness.design(rob)
    mats = materials.materials_table(runs)
    write_csv(mats, out / "materials.csv")
    focus = autofocus.autofocus_table(runs)
    write_csv(focus, out / "autofocus.csv")
    beads = brownian.brownian_table(runs)
    write_csv(beads, out / "brownian.csv")
    flow = moving.moving_table(runs)
    write_csv(flow, out / "moving.csv")
    placed = pickplace.pick_place_table(runs)
    write_csv(placed, out / "pick_place.csv")
    shaken = pickplace.vibration_table(runs)
    write_csv(shaken, out / "release_vibration.csv")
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
        ("Moving objects: grasping in a flow (beyond the paper, Sec. 5-6)", "conf/experiment/moving.yaml: a floating object in water carried along a channel's "
         "centre line (Poiseuille) at each speed; the stage aims at the mean of its measured positions (the paper's still object) or at a constant-velocity "
         "Kalman filter's estimate and follows its velocity until the jaws touch, with or without the camera moving along (with the tips and the object "
         "while the stage aligns, then with the object); the jaws' faces' friction (0.3) holds it, and the jaws release it vibrating. The following "
         "error is the true tips-to-object distance from the alignment to the first touch.", rel(flow), "moving.csv", 3),
        ("Brownian beads of several sizes (beyond the paper, Sec. 5)", "conf/experiment/brownian.yaml: beads of the paper's material at each size "
         "(conf/object/size/: stiffness ~ E D, reference force ~ E D^2) floating in water, agitated at the Stokes-Einstein rate, grasped with the mean "
         "of their positions or the Kalman predictor. D recorded: from the path before the first touch, <dx^2 + dy^2> / (4 dt); its statistical error "
         "is about 1/sqrt(steps).", rel(beads), "brownian.csv", 2),
        ("Pick and place (beyond the paper, Sec. 6)", "conf/experiment/pick_place.yaml: after the hold the stage carries the object 180 um to "
         "place.position, turning it 0.2 rad about the tips to place.angle on the measured gripper axis, through the camera (the camera model maps the place into the image), the force loop closed and the jaws' faces' friction (0.3) "
         "carrying it; then the paper's release (jaws open, the plunger pushes) or the jaws open vibrating (release.method=vibration, 1 um at 5 kHz). "
         "Transport error: held, at the transport's end; placement error: at rest after the release; attitude error: the object's turn "
         "against the turn asked.", rel(placed), "pick_place.csv", 2),
        ("Releasing by vibration: the frequency that lets go", "conf/experiment/release_vibration.yaml: pick and place at 30 Hz, the jaws opening while "
         "vibrating 1 um at each frequency. A tip's bond lets go once the force that makes the object follow the vibration, A w sqrt((M w)^2 + c^2) "
         "(M: the object's mass and the fluid it entrains, c: the fluid's drag, both of an oscillating sphere), reaches its pull-off; the model's frequency for the nominal pull-off, +-object.adhesion.variation. "
         "Below it a tip drags the object off the place.", rel(shaken), "release_vibration.csv", 1),
        ("Autofocus after the zoom (beyond the paper, Sec. 6)", "conf/experiment/autofocus.yaml: the microscope's lens starts with the plane in focus off the "
         "object's by the offset (the zoomed view's depth of field: 170 um blur by 8.5 px) and searches its focus distance on the frames alone, one frame a lens "
         "position (mvsim.control.autofocus); the focus error is the true distance of the plane in focus from the object's equator where the search left it.",
         rel(focus), "autofocus.csv", 3),
        ("Fig. 9: stability of the length measurements", "Standard deviation and range over the repeats of one scene. The paper: the original threshold method "
         "unstable, the new one stable.", rel(stab), "stability.csv", 1),
        ("Robustness: success rate per factor level", "Runs of the robustness study (conf/experiment/robustness.yaml) at each level, over all other factors and "
         f"seeds. Within bounds: completed and every bound of mvsim/thresholds/paper.yaml met. Design: {design}.", factors, "robustness_factors.csv", 2),
        ("Robustness: each factor's effect", f"The change in each mean from a factor's first level to its last (camera ideal to microscope, actuator ideal "
         f"to piezo, blur and noise 0 to the larger, angle -0.2 to 0.2 rad, start paper to below), over the study's conditions. Design: {design}: "
         "each level of a factor meets every other factor's levels equally often, so each difference estimates that factor's main effect.",
         effects, "robustness_effects.csv", 1),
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
            series = {name: df for name, r in materials.series_runs(runs).items() if (df := state_of(r)) is not None}
            if series:
                ref = next(iter(materials.series_runs(runs).values())).params["reference_force"]
                doc.add(Figure("Force control and hold at 30 Hz for each material: the true force and the force VBFM measured from the images. "
                               "The viscoelastic objects' true force drifts while the measured one holds the reference.", F.materials(series, ref)))
        if title.startswith("Moving objects"):
            doc.add(Figure("The moving-object study: the following error and the grasp against the flow's speed, for each way of aiming.", F.moving(df)))
        if title.startswith("Brownian"):
            doc.add(Figure("The Brownian study: the diffusion recorded from each bead's path before the first touch against Stokes-Einstein's, "
                           "and its RMS step per period.", BF.brownian(df)))
        if title.startswith("Releasing by vibration"):
            doc.add(Figure("The vibrating release: where the released object came to rest against the frequency; shaded, the model's frequencies "
                           "at which the vibration's force reaches the tips' pull-offs.", BF.release_vibration(df)))
        if title.startswith("Pick and place"):
            doc.add(Figure("The pick-and-place study: the held object's distance from the place at the transport's end, and the released object's.", F.pick_place(df)))
        if title.startswith("Autofocus"):
            doc.add(Figure("The autofocus study: the focus error each search and focus measure left, and the frames it took, against the start offset.", F.autofocus(df)))
        if title.startswith("Fig. 9"):
            for r in comparison.usable(runs, "stability", "stability"):
                if r.params["label"] == "stability_microscope" or catalog.paper_scenario(r, ("task", "stability")):
                    cam = "the microscope camera (photon noise, lens blur, flat-field-corrected light)" if r.params["label"] == "stability_microscope" else \
                        f"the ideal camera with {r.metrics['stability'].get('noise_std')} grey levels of Gaussian noise"
                    doc.add(Figure(f"The paper's Fig. 9 under {cam}: {r.metrics['stability']['repeats']} length measurements of one scene by the original "
                                   "threshold method and the new one.", F.stability(r.metrics["stability"])))
    tuning_section(doc, roots, out)
    if show is not None and show_df is not None:
        showcase_figures(doc, show, show_df, roots)

    sw = catalog.sweeps(runs)
    if any(s.numeric for s in sw):
        doc.add(Heading("Sweeps"))
        doc.add(Text("Each sweep's metrics against each swept numeric parameter, grouped by the others; the paper's bounds first.", note=True))
        sweep_section(doc, sw, table)

    doc.add(Heading("Runs"))
    doc.add(Text("runs.csv has every run with every overridden parameter and every scalar metric as its own column; below, "
                 "each run's overrides and its headline metrics.", note=True))
    doc.add(table_from_frame(f"Runs ({len(table)})", _runs_display(runs, table), csv="runs.csv", keys=1))

    fails = failures(runs)
    write_csv(fails, out / "failures.csv")
    doc.add(Heading("Runs that failed or are incomplete"))
    doc.add(table_from_frame(f"Failed or incomplete ({len(fails)})", rel(fails), csv="failures.csv"))
    doc.finish()
    write_html(doc, out / "index.html")
    pages = write_pdf(doc, out / "report.pdf")
    F.close_all()
    return {"runs": len(runs), "failed": len(fails), "pages": pages, "figures": len(doc.figures),
            "tables": {t.name: len(t.rows) for t in comparisons}}


def tuning_section(doc: Document, roots: list[Path], out: Path) -> None:
    """The mvsim-tune studies below ``roots``: tuned gains against the presets, and one study's figures per plant."""
    found = tuning.summaries(roots)
    if not found:
        return
    df = tuning.table(found)
    df["study"] = [catalog.relative_path(Path(p), roots) for p in df["study"]]
    write_csv(df, out / "tuned_gains.csv")
    doc.add(Heading("Tuned gains (mvsim-tune)"))
    doc.add(table_from_frame("Tuned force-controller gains against the paper's presets", df, csv="tuned_gains.csv", keys=3,
                             note="Each study (mvsim-tune, Optuna's TPE over a decade about each preset gain, log-uniform) on one scenario: the presets' "
                                  "cost and the best trial's (mvsim.tuning.objective: settling / 1.5 s + SSE / 1.2 % + VBFM error / 4 uN + overshoot / 10 %, "
                                  "+10 per paper bound broken), and the true force's metrics of both runs. A negative change: tuning beat the presets."))
    for s in tuning.shown(found):
        for caption, fig in tuning.figures(s):
            doc.add(Figure(caption, fig))


def summary(comparisons: list[comparison.Comparison], runs: list[Run]) -> pd.DataFrame:
    """The summary's findings: per table, generation and metric, the worst mvsim value against the paper's, and a verdict."""
    rows = []
    for t in comparisons:
        groups: dict[str, list[dict]] = {}
        for r in t.rows:
            groups.setdefault(str(r.get("generation", "")), []).append(r)
        for gen, members in groups.items():
            for m in t.metrics:
                judged = [(comparison.number(r["mvsim"].get(m.key)), r["paper"].get(m.key), r) for r in members if r["paper"].get(m.key) is not None]
                if not judged:
                    continue
                def badness(item):
                    mv, p, _ = item
                    if mv is None:
                        return float("inf")
                    pv = p.value if isinstance(p, comparison.Bound) else float(p)
                    return (mv - pv) * (1 if m.better != "higher" else -1) if m.better else abs(mv - pv)
                mv, p, worst = max(judged, key=badness)
                pv = p.value if isinstance(p, comparison.Bound) else comparison.number(p)
                varying = [k for k in t.keys if k != "generation" and len({repr(r.get(k)) for _, _, r in judged}) > 1]
                cond = ", ".join(f"{k} {comparison.fmt(worst[k])}" for k in varying)
                rows.append({"table": t.title.split(":")[0], "generation": gen, "metric": f"{m.label}" + (f" [{m.unit}]" if m.unit else ""),
                             "rows": len(judged), "worst at": cond, "mvsim": mv, "paper": str(p) if isinstance(p, comparison.Bound) else pv,
                             "deviation": None if mv is None or pv is None else mv - pv, "verdict": comparison.verdict(mv, p, m)})
    for r in comparison.usable(runs, "stability", "stability"):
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
