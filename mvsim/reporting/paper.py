"""The paper's tables rebuilt from runs, each number beside the paper's with its deviation and verdict.

The comparison itself (:class:`~mvsim.reporting.comparison.Comparison`, verdicts) is in
:mod:`mvsim.reporting.comparison`.
"""

from __future__ import annotations

import json

import pandas as pd

from mvsim.control.metrics import gap_error
from mvsim.data.recorder import read_state
from mvsim.reporting.catalog import Run, paper_scenario
from mvsim.reporting.comparison import Bound, Comparison, Metric, each, first_per, preferring, usable

# The paper's numbers (shared/paper/README.md).
PAPER_T1 = {  # (controller, sample_hz): settling x, y (s); SSE x, y (px); overshoot x, y (px)
    ("p", 10): (1.1, 0.9, 1, 0, 0, 0),
    ("incremental_pid", 10): (0.5, 0.4, 0, 0, 0, 0),
    ("incremental_pid", 20): (0.4, 0.3, 0, 0, 0, 0),
    ("incremental_pid", 30): (0.43, 0.4, 0, 0, 0, 0),
    ("incremental_pid", 40): (0.45, 0.4, 0, 0, 0, 0),
}


PAPER_T2 = {"focal_length_before_mm": 10, "focal_length_after_mm": 35, "depth_before_m": 0.04483, "depth_after_m": 0.03923,
            "resolution_before_um": 4.48, "resolution_after_um": 1.12, "motion_range_before_mm": 4.48, "motion_range_after_mm": 1.12}


PAPER_T3 = {"new": {"adjustment_time_s": 0.4, "max_contact_force_uN": 0, "length_measurements": 1},
            "original": {"adjustment_time_s": 1.7, "max_contact_force_uN": 26, "length_measurements": 20}}


PAPER_EQ6 = (-2.7778, 0.0013889)  # slope N/m, intercept N


PAPER_T4 = {  # new: 10-40 Hz, positional PID, centre-point; original: 10 Hz, P, find-peaks
    "new": {"position_resolution_um": 0.56, "force_resolution_uN": 1.56, "measured_position_resolution_um": 0.56, "measured_force_resolution_uN": 1.56,
            "max_force_error_uN": Bound(4), "settling_time_s": Bound(1.5), "steady_state_error_pct": Bound(1.2)},
    "original": {"position_resolution_um": 2.27, "force_resolution_uN": 2.84, "measured_position_resolution_um": 2.27, "measured_force_resolution_uN": 2.84,
                 "max_force_error_uN": 15, "settling_time_s": 2.7, "steady_state_error_pct": 5.588},
}


# -- the tables ------------------------------------------------------------------------------------
T1_METRICS = [
    Metric("settling_time_x_s", "settling x", "s", tol=0.05), Metric("settling_time_y_s", "settling y", "s", tol=0.05),
    Metric("steady_state_error_x_px", "SSE x", "px", tol=0.1), Metric("steady_state_error_y_px", "SSE y", "px", tol=0.1),
    Metric("overshoot_x_px", "overshoot x", "px", tol=0.1), Metric("overshoot_y_px", "overshoot y", "px", tol=0.1),
]


def table1(runs: list[Run]) -> Comparison:
    t = Comparison("table1_gripper_position", "Table 1: gripper position control",
                   "Settling: within +-1 px of the initial camera for good; SSE and overshoot in px of the initial camera, "
                   "in the gripper's frame. The new generation's controller is incremental PID, the original's P at 10 Hz.",
                   ["generation", "controller", "sample_hz"], T1_METRICS)
    found = [r for r in usable(runs, "episode", "gripper_position") if paper_scenario(r, ("sample_hz", "controller.gripper"))]
    found = first_per(preferring(found, "camera_control"), lambda r: (r.params["gripper_controller"], r.params["sample_hz"]))
    def row(r: Run) -> None:
        key = (r.params["gripper_controller"], int(r.params["sample_hz"]))
        p = PAPER_T1.get(key)
        gen = "original" if key == ("p", 10) else ("new" if key[0] == "incremental_pid" else "comparison")
        t.add({"generation": gen, "controller": key[0], "sample_hz": key[1]}, r, r.metrics["gripper_position"],
              dict(zip([m.key for m in T1_METRICS], p)) if p else None)

    each(sorted(found, key=lambda r: (r.params["gripper_controller"], r.params["sample_hz"])), row)
    return t


T2_METRICS = [
    Metric("focal_length_before_mm", "f before", "mm"), Metric("focal_length_after_mm", "f after", "mm"),
    Metric("depth_before_m", "Zc before", "m", tol=1e-5, better=""), Metric("depth_after_m", "Zc after", "m", tol=1e-5, better=""),
    Metric("resolution_before_um", "dL/dP before", "um", tol=0.01), Metric("resolution_after_um", "dL/dP after", "um", tol=0.01),
    Metric("motion_range_before_mm", "range before", "mm", tol=0.01, better="higher"), Metric("motion_range_after_mm", "range after", "mm", tol=0.01, better="higher"),
    Metric("force_resolution_after_uN", "force res. after", "uN"),
]


def table2(runs: list[Run]) -> Comparison:
    t = Comparison("table2_camera", "Table 2: camera before and after camera control",
                   "dL/dP: the position resolution at the object plane; range: the view's width there; the force resolution after "
                   "the zoom is dL/dP x 1/2 x the calibration slope (Eq. 3, 7). Rows without a paper value are other zoom settings. "
                   "The original generation had no camera control (approximated: one fixed 24.9 mm lens).",
                   ["generation", "zoom f [mm]", "fits the zoomed view"], T2_METRICS)
    found = []

    def select(r: Run) -> None:
        m = r.metrics["preview"]
        original = abs(m["focal_length_before_m"] - m["focal_length_after_m"]) < 1e-12
        if paper_scenario(r, ("task", "camera.zoom") + (("camera.focal_length", "gripper.position") if original else ())):
            found.append((original, r))

    each(usable(runs, "preview", "preview"), select)
    found = first_per(found, lambda x: (x[0], x[1].params["zoom_focal_length"]))
    original_of = {id(r): o for o, r in found}

    def row(r: Run) -> None:
        original = original_of[id(r)]
        m = r.metrics["preview"]
        zoom = r.params["zoom_focal_length"]
        values = {"focal_length_before_mm": m["focal_length_before_m"] * 1e3, "focal_length_after_mm": m["focal_length_after_m"] * 1e3,
                  "depth_before_m": m["depth_before_m"], "depth_after_m": m["depth_after_m"],
                  "resolution_before_um": m["position_resolution_before_um"], "resolution_after_um": m["position_resolution_after_um"],
                  "motion_range_before_mm": m["motion_range_before_mm"][0], "motion_range_after_mm": m["motion_range_after_mm"][0],
                  "force_resolution_after_uN": m["force_resolution_after_uN"]}
        paper = PAPER_T2 if (not original and abs(zoom - 0.035) < 1e-12) else ({"motion_range_after_mm": 1.8} if original else None)
        gen = "original (approximated)" if original else ("new" if paper else "other zoom")
        t.add({"generation": gen, "zoom f [mm]": zoom * 1e3, "fits the zoomed view": m.get("fits_zoomed_view")}, r, values, paper)

    each([r for _, r in sorted(found, key=lambda x: (x[0], x[1].params["zoom_focal_length"]))], row)
    return t


T3_METRICS = [Metric("adjustment_time_s", "adjustment time", "s", tol=0.05), Metric("max_contact_force_uN", "max contact force", "uN", tol=0.5),
              Metric("length_measurements", "length measurements", "", better="lower"), Metric("contact_detection_gap_um", "jaw-object gap at the end", "um", better="")]


def table3(runs: list[Run]) -> Comparison:
    t = Comparison("table3_jaw_position", "Table 3: jaw position control",
                   "New: one length measurement, a P law on the nearer jaw's gap, ending at contact in the images or a gap of "
                   "jaw_position.end_gap; original (approximated): the length averaged over 20 frames, fast then slow closing, "
                   "ending at a measured G1 <= 0. Max contact force: the true force during the stage (the paper: none before force control). "
                   "Gap at the end: true distance jaw to undeformed object when the stage ended (negative: pressed in).",
                   ["generation", "sample_hz", "control states", "end condition"], T3_METRICS)
    # Any paper-scenario episode that closed the jaws; the jaw experiment's own runs (stop_after=jaw_position) first.
    new = preferring([r for r in usable(runs, "episode", "jaw_position") if r.params["jaw_mode"] == "single"
                       and paper_scenario(r, ("sample_hz", "controller.jaw", "controller.force", "vision.gap_method"))], "jaw_position")
    original = [r for r in usable(runs, "episode", "jaw_position") if r.params["jaw_mode"] == "two_state"
                and paper_scenario(r, ("sample_hz", "controller", "vision.gap_method", "jaw_position"))]
    for gen, found in (("new", new), ("original", original)):
        def row(r: Run, gen: str = gen) -> None:
            cond = {"generation": gen if gen == "new" else "original (approximated)", "sample_hz": int(r.params["sample_hz"]),
                    "control states": 1 if gen == "new" else 2, "end condition": "contact in the images or near gap" if gen == "new" else "measured G1 <= 0"}
            # The paper's Table 3 is of its default rate (30 Hz) for the new generation, 10 Hz for the original.
            t.add(cond, r, r.metrics["jaw_position"], PAPER_T3[gen] if int(r.params["sample_hz"]) == (30 if gen == "new" else 10) else None)

        each(sorted(first_per(found, lambda r: r.params["sample_hz"]), key=lambda r: r.params["sample_hz"]), row)
    return t


T4_METRICS = [
    Metric("position_resolution_um", "position res. (paper def.)", "um", tol=0.02), Metric("force_resolution_uN", "force res. (paper def.)", "uN", tol=0.02),
    Metric("measured_position_resolution_um", "position res. (measured)", "um", tol=0.02), Metric("measured_force_resolution_uN", "force res. (measured)", "uN", tol=0.02),
    Metric("max_force_error_uN", "max VBFM error", "uN", tol=0.2), Metric("settling_time_s", "settling", "s", tol=0.05), Metric("steady_state_error_pct", "SSE", "%", tol=0.1),
]


def table4(runs: list[Run]) -> tuple[Comparison, pd.DataFrame]:
    """Table 4 (the paper's two generations) and the comparison of every force controller and gap method."""
    t = Comparison("table4_force_control", "Table 4: force control",
                   "New: positional PID with the centre-point gap method; original (approximated): P with find-peaks at 10 Hz. "
                   "Resolutions twice: as the paper defines them (Eq. 3, 7: dL/dP x 1/2 for the centre-point method, x 1 for "
                   "find-peaks; definitional, they cannot disagree) and as measured (the smallest sub-pixel jaw step every "
                   "measurement follows, mvsim/vision/resolution.py). VBFM error: measured minus true contact force; settling: within "
                   "+-2 % of the reference; SSE: over the last second of hold.",
                   ["generation", "sample_hz"], T4_METRICS)
    everything = [r for r in usable(runs, "episode", "force_control") if paper_scenario(r, ("sample_hz", "controller.force", "vision.gap_method"))]
    everything = first_per(preferring(everything, "hold"), lambda r: (r.params["force_controller"], r.params["gap_method"], r.params["sample_hz"]))
    comparison = []

    def row(r: Run) -> None:
        f = r.metrics["force_control"]
        for key in ("max_force_error_uN", "settling_time_s", "steady_state_error_pct"):
            if f.get(key) is not None and (isinstance(f[key], bool) or not isinstance(f[key], (int, float))):
                raise TypeError(f"{key} is not a number ({f[key]!r})")
        measured = gap_error(read_state(r.path / "state.mcap")) if (r.path / "state.mcap").exists() else {}
        comparison.append({"controller": r.params["force_controller"], "gap method": r.params["gap_method"], "sample_hz": int(r.params["sample_hz"]),
                           "max VBFM error [uN]": f.get("max_force_error_uN"), "settling [s]": f.get("settling_time_s"), "SSE [%]": f.get("steady_state_error_pct"),
                           "measured force res. [uN]": f.get("measured_force_resolution_uN"), "gap error rms [um]": measured.get("gap_error_rms_um"), "run": str(r.path)})
        if (r.params["force_controller"], r.params["gap_method"]) == ("positional_pid", "center_point"):
            t.add({"generation": "new", "sample_hz": int(r.params["sample_hz"])}, r, f, PAPER_T4["new"])

    each(sorted(everything, key=lambda r: (r.params["force_controller"], r.params["gap_method"], r.params["sample_hz"])), row)
    original = [r for r in usable(runs, "episode", "force_control") if r.params["force_controller"] == "p" and r.params["gap_method"] == "find_peaks"
                and r.params["gripper_controller"] == "p" and int(r.params["sample_hz"]) == 10
                and paper_scenario(r, ("sample_hz", "controller", "vision.gap_method", "jaw_position"))]
    each(original[:1], lambda r: t.add({"generation": "original (approximated)", "sample_hz": 10}, r, r.metrics["force_control"], PAPER_T4["original"]))
    return t, pd.DataFrame(comparison)


CAL_METRICS = [Metric("slope_N_per_m", "slope", "N/m", tol=0.0, better=""), Metric("intercept_N", "intercept", "N", tol=0.0, better=""),
               Metric("r2", "R^2", "", better="higher")]


def calibration(runs: list[Run]) -> Comparison:
    t = Comparison("calibration", "Calibration: the VBFM line F = slope L + intercept (Eq. 6)",
                   "Each run squeezes the object at a constant jaw velocity and fits the true contact force against the measured gap; "
                   "an episode with vbfm.calibration=auto does so before it starts (its calibration.json). "
                   "The paper's Eq. 6: F = -2.7778 L + 0.0013889 (N, m). 'matches': within 10 %.",
                   ["source", "jaw velocity [um/s]", "zoom f [mm]", "points"], CAL_METRICS)
    found = [r for r in usable(runs, "calibration", "calibration") if paper_scenario(r, ("task", "calibration", "camera.zoom"))]

    def row(r: Run) -> None:
        c = r.metrics["calibration"]
        t.add({"source": "calibration run", "jaw velocity [um/s]": r.params["jaw_velocity"] * 1e6, "zoom f [mm]": r.params["zoom_focal_length"] * 1e3,
               "points": int(c["n_points"])}, r, c, {"slope_N_per_m": PAPER_EQ6[0], "intercept_N": PAPER_EQ6[1]})

    each(sorted(found, key=lambda r: (r.params["zoom_focal_length"], r.params["jaw_velocity"])), row)
    # The episodes' own calibrations (one per gap method and sample rate is enough).
    own = [r for r in usable(runs, "episode") if (r.path / "calibration.json").exists() and paper_scenario(r, ("sample_hz", "controller", "vision.gap_method"))]

    def episode_row(r: Run) -> None:
        c = json.loads((r.path / "calibration.json").read_text())
        t.add({"source": f"episode, {r.params['gap_method']}, {int(r.params['sample_hz'])} Hz", "jaw velocity [um/s]": float(c.get("jaw_velocity_m_per_s") or 0.0) * 1e6,
               "zoom f [mm]": r.params["zoom_focal_length"] * 1e3, "points": int(c["n_points"])}, r, c, {"slope_N_per_m": PAPER_EQ6[0], "intercept_N": PAPER_EQ6[1]})

    each(first_per(own, lambda r: (r.params["gap_method"], r.params["sample_hz"])), episode_row)
    return t


def default_calibration(runs: list[Run]) -> Run | None:
    """The calibration run nearest the paper's (35 mm zoom, 20 um/s)."""
    cals = [r for r in usable(runs, "calibration", "calibration") if paper_scenario(r, ("task", "calibration", "camera.zoom"))]
    if not cals:
        return None
    return sorted(cals, key=lambda r: (abs(r.params["zoom_focal_length"] - 0.035), abs(r.params["jaw_velocity"] - 20e-6)))[0]


def release_table(runs: list[Run]) -> pd.DataFrame:
    """The release of every paper-scenario run that got there (any sample rate and controllers)."""
    rows = []

    def row(r: Run) -> None:
        if not paper_scenario(r, ("sample_hz", "controller", "vision.gap_method")):
            return
        m = r.metrics["release"]
        rows.append({"controller": r.params["force_controller"], "gap method": r.params["gap_method"], "sample_hz": int(r.params["sample_hz"]),
                     "detached": m["detached"], "release time [s]": m["release_time_s"], "stuck to a tip": m.get("stuck_to_tip"),
                     "dragged [um]": m.get("drag_um"), "run": str(r.path)})

    each(usable(runs, "episode", "release"), row)
    return pd.DataFrame(rows)


def stability_table(runs: list[Run]) -> pd.DataFrame:
    """Fig. 9's spread of the two length measurements, for the ideal camera with Gaussian noise and the microscope camera."""
    rows = []

    def row(r: Run) -> None:
        ideal = paper_scenario(r, ("task", "stability"))
        if not (ideal or r.params["label"] == "stability_microscope"):
            return
        s = r.metrics["stability"]
        o, n = s["methods"]["original"], s["methods"]["new"]
        rows.append({"camera": "ideal + Gaussian noise" if ideal else "microscope", "noise [grey levels]": s.get("noise_std"), "repeats": s["repeats"],
                     "original std [um]": o["std_um"], "original range [um]": o["max_um"] - o["min_um"], "new std [um]": n["std_um"],
                     "new range [um]": n["max_um"] - n["min_um"], "new mean - true [um]": n["mean_um"] - s["true_object_length_um"], "run": str(r.path)})

    each(usable(runs, "stability", "stability"), row)
    df = pd.DataFrame(rows)
    return df.drop_duplicates(subset=["camera"]) if not df.empty else df
