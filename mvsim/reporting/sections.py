"""The report's figure sections: the paper's figures, the showcase run's frames and processing steps, each sweep's metrics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mvsim.data.recorder import read_frames, read_state
from mvsim.reporting import catalog, comparison, paper, robustness, sweep_figures
from mvsim.reporting import figures as F
from mvsim.reporting.catalog import Run
from mvsim.reporting.document import Document, Figure, Text

STAGES = ["gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release"]

MAX_SWEEP_METRICS = 12


def state_of(run: Run) -> pd.DataFrame | None:
    path = run.path / "state.mcap"
    return read_state(path) if path.exists() else None


def showcase(runs: list[Run]) -> Run | None:
    """A complete six-stage paper-scenario run with its frames: the source of the time responses."""
    full = [r for r in comparison.usable(runs, "episode", "release") if (r.path / "images.mcap").exists() and (r.path / "state.mcap").exists()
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


def _varies(values: pd.Series) -> bool:
    """More than rounding noise apart (an R^2 of 0.99999997 +- 1e-9 is not a trend)."""
    v = values.dropna().to_numpy(dtype=float)
    return v.size > 1 and float(v.max() - v.min()) > 1e-6 * max(float(np.abs(v).max()), 1e-12)


def sweep_section(doc: Document, sweeps: list[catalog.Sweep], table: pd.DataFrame) -> None:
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
                               build=(sweep_figures.sweep_metrics, (rows[list(dict.fromkeys([x, *group, *chosen]))], x, chosen, group, bounds), {})))


def paper_figures(doc: Document, t: comparison.Comparison, runs: list[Run], show: Run | None, show_df) -> None:
    """The figures that go with a paper table."""
    if t.name == "table1_gripper_position":
        frame = t.to_frame()
        doc.add(Figure("Settling time of each gripper controller along (x) and across (y) the gripper axis against sample frequency; stars: the paper's.",
                       F.controller_settling(frame)))
        series = {}
        for r in comparison.usable(runs, "episode", "gripper_position"):
            if int(r.params["sample_hz"]) == 30 and catalog.paper_scenario(r, ("sample_hz", "controller.gripper")) and r.params["gripper_controller"] not in series:
                df = state_of(r)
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
        orig = [r for r in comparison.usable(runs, "episode", "jaw_position") if r.params["jaw_mode"] == "two_state"]
        if orig:
            df = state_of(orig[0])
            if df is not None:
                series[f"original (approx.), {orig[0].params['sample_hz']:g} Hz"] = df
        if series:
            doc.add(Figure("Jaw position control, its last 25 um (the stage starts about 200 um away): the measured G1 and the true gap between "
                           "the jaws and the object; left the new generation (a P law on the nearer jaw's gap), right the original's two-state "
                           "closing (fast, then slow, until the measured G1 <= 0), which ends pressed into the object.", F.jaw_closing(series)))
    elif t.name == "table4_force_control":
        series = {}
        for r in comparison.usable(runs, "episode", "force_control"):
            if int(r.params["sample_hz"]) == 30 and r.params["gap_method"] == "center_point" and catalog.paper_scenario(r, ("sample_hz", "controller.force", "vision.gap_method")):
                df = state_of(r)
                if df is not None and r.params["force_controller"] not in series:
                    series[r.params["force_controller"]] = df
        if series:
            ref = float(next(iter(comparison.usable(runs, "episode", "force_control"))).flat["reference_force"])
            doc.add(Figure("Force control and hold at 30 Hz with the centre-point method, one line per force controller: the true contact force (left) "
                           "and the VBFM error, measured minus true (right).", F.force_controllers(dict(sorted(series.items())), ref)))
    elif t.name == "calibration":
        cal = paper.default_calibration(runs)
        df = state_of(cal) if cal is not None else None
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


def showcase_figures(doc: Document, show: Run, df: pd.DataFrame, roots: list[Path]) -> None:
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
