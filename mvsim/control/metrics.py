"""Metrics: pure functions of a run's recorded series (a flat DataFrame from the recorder).

Every metric is measured on what the run did, never on the window or band
that ended a stage: a stage ends on the *measured* signal inside its exit
band (``gripper_position.settle_band_px``, ``force_control.band``), the
metrics judge the *true* signal, with bands and windows of their own.

Definitions
-----------
- Settling time: from the stage's start to the first sample after which the
  signal stays inside its band until the end of the judged rows (None if it
  never does).
- Gripper position: signal = true tips-to-object error in pixels of the
  initial camera, per axis; band = +-``band_px`` (1 px, the paper's); judged
  over the stage and the camera control after it (the gripper stands still
  there, so an error the stage left shows); steady-state error = |mean error|
  over camera control (None without it); overshoot = largest excursion past
  zero against the initial error's sign, px.
- Force control: signal = true force; band = +-2 % of the reference (the
  paper's settling band, whatever ``force_control.band`` ends the stage with);
  judged over force control and hold; steady-state error = |mean true force
  - reference| / reference over the last ``SSE_WINDOW_S`` of hold (the
  whole hold if shorter; None without a hold), in %; overshoot = largest
  true force above the reference over force control and hold, % of the
  reference (0 if it never passes it); max force error =
  largest |measured - true force| over the stage (the VBFM error, paper
  Table 4); position resolution as the paper defines it (Eq. 3 at the zoomed
  camera, times the method's step: half a pixel for the centre-point method,
  whose centres fall on half pixels of a binarized edge pair, a pixel for
  find-peaks); force resolution = |calibration slope| x position resolution
  (Eq. 7). These two are the paper's definitions, not measurements: they
  cannot come out otherwise. ``gap_error`` gives what the simulator measured
  instead: the bias and RMS of measured - true gap over force control and hold.
- Release: detached once neither tip touches nor holds the object, for good;
  release time from the stage's start to that sample; stuck to a tip if a
  tip held it by adhesion alone (bonded, no tip pressing on it and the
  plunger not pushing it) at some sample; drag = the object's path while so
  held (the bonds' cohesive-zone openings, up to ``object.adhesion.range``,
  are in ``state.mcap`` as ``true.separation_*``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

UM, UN, PCT = 1e6, 1e6, 100.0


def stage_rows(df: pd.DataFrame, stage: str) -> pd.DataFrame:
    """The rows of ``stage``; none for a run that recorded nothing (it failed on its first frame)."""
    if "stage" not in df:
        return df.iloc[0:0]
    return df[df["stage"] == stage]


def settling_time(t: np.ndarray, inside: np.ndarray, t0: float) -> float | None:
    """Time from ``t0`` until ``inside`` holds for every later sample."""
    inside = np.asarray(inside, dtype=bool)
    if inside.size == 0 or not inside[-1]:
        return None
    outside = np.nonzero(~inside)[0]
    first = 0 if outside.size == 0 else outside[-1] + 1
    return float(t[first] - t0)


def _window(t: np.ndarray, window: float) -> np.ndarray:
    return t >= t[-1] - window + 1e-12


def overshoot(error: np.ndarray) -> float:
    """Largest excursion past zero against the sign of the first error."""
    e = np.asarray(error, dtype=float)
    if e.size == 0 or e[0] == 0:
        return 0.0
    return float(max(0.0, np.max(-np.sign(e[0]) * e)))


GRIPPER_BAND_PX = 1.0  # paper Sec. 3.2: settled within +-1 px of the initial camera
FORCE_BAND = 0.02  # paper Sec. 3.5: settled within +-2 % of the reference force
SSE_WINDOW_S = 1.0  # s of hold over which the force's steady-state error is measured


def gripper_position(df: pd.DataFrame, resolution_m_per_px: float, angle: float = 0.0, band_px: float = GRIPPER_BAND_PX) -> dict[str, Any]:
    """Settling, steady-state error and overshoot of the true alignment error, px of the initial camera.

    In the gripper's frame, as the two controllers act: x along the gripper axis at ``angle`` (rad),
    y across it; at angle 0 the world's x and y.
    """
    rows = stage_rows(df, "gripper_position")
    if rows.empty:
        return {}
    after = stage_rows(df, "camera_control")
    judged = pd.concat([rows, after])
    t = judged["t"].to_numpy()
    out: dict[str, Any] = {}
    # Metres over the initial camera's resolution: camera control changes the recorded px scale.
    ex, ey = judged["true.error_x"].to_numpy(), judged["true.error_y"].to_numpy()
    c, s = np.cos(angle), np.sin(angle)
    for axis, world, sign in (("x", c * ex + s * ey, 1.0), ("y", -s * ex + c * ey, -1.0)):
        e = sign * world / resolution_m_per_px
        out[f"settling_time_{axis}_s"] = settling_time(t, np.abs(e) <= band_px, t[0])
        out[f"steady_state_error_{axis}_px"] = float(abs(e[len(rows):].mean())) if len(after) else None
        out[f"overshoot_{axis}_px"] = overshoot(e[: len(rows)])
    return {k: out[k] for k in ("settling_time_x_s", "settling_time_y_s", "steady_state_error_x_px", "steady_state_error_y_px", "overshoot_x_px", "overshoot_y_px")}


def camera_control(before, after) -> dict[str, Any]:
    """Resolutions and motion ranges of the two cameras (Eq. 3)."""
    return {
        "position_resolution_before_um": before.position_resolution * UM,
        "position_resolution_after_um": after.position_resolution * UM,
        "motion_range_before_mm": [v * 1e3 for v in before.field_of_view],
        "motion_range_after_mm": [v * 1e3 for v in after.field_of_view],
    }


def jaw_position(df: pd.DataFrame, length_measurements: int) -> dict[str, Any]:
    rows = stage_rows(df, "jaw_position")
    if rows.empty:
        return {}
    t = rows["t"].to_numpy()
    forces = rows[["true.contact_force_left", "true.contact_force_right"]].to_numpy()
    # Absent when the stage ended (failed, or lost its frames) before a length was measured.
    length = rows["measured.object_length"].dropna() if "measured.object_length" in rows else pd.Series(dtype=float)
    if not length.empty:
        length = length.iloc[-1:]  # the length the stage ended with (an average in two-state mode)
    last = rows.iloc[-1]
    return {
        "adjustment_time_s": float(t[-1] - t[0] + (t[1] - t[0] if t.size > 1 else 0.0)),
        "max_contact_force_uN": float(max(0.0, forces.max())) * UN,
        "length_measurements": int(length_measurements),
        "object_length_um": float(length.iloc[0]) * UM if not length.empty else None,
        # The frame that ended the stage: how far each jaw truly was from the undeformed object
        # (negative: pressed into it) and the force it truly applied when the images said contact.
        "contact_detection_gap_um": float(last["true.jaw_gap"] - rows["true.object_length"].iloc[0]) / 2.0 * UM,
        "contact_force_at_detection_uN": float(max(0.0, last["true.contact_force"])) * UN,
    }


METHOD_STEP_PX = {"center_point": 0.5, "find_peaks": 1.0}


def force_control(df: pd.DataFrame, reference: float, slope: float, resolution_m_per_px: float, method: str, band: float = FORCE_BAND, window: float = SSE_WINDOW_S) -> dict[str, Any]:
    """VBFM error, settling, steady-state error and overshoot of the true force, and the paper-definition resolutions."""
    rows = stage_rows(df, "force_control")
    if rows.empty:
        return {}
    hold = stage_rows(df, "hold")
    judged = pd.concat([rows, hold])
    t = judged["t"].to_numpy()
    true = judged["true.contact_force"].to_numpy()
    measured = rows["measured.force"].to_numpy()
    step = resolution_m_per_px * METHOD_STEP_PX[method]
    if len(hold):
        th, fh = hold["t"].to_numpy(), hold["true.contact_force"].to_numpy()
        sse = float(abs(fh[_window(th, window)].mean() - reference) / reference * PCT)
    else:
        sse = None
    return {
        "position_resolution_um": step * UM,
        "force_resolution_uN": abs(slope) * step * UN,
        # Over the frames measured: a lost frame (faults.drop_rate) has no measurement.
        "max_force_error_uN": float(np.nanmax(np.abs(measured - true[: len(rows)]))) * UN if np.isfinite(measured).any() else None,
        "settling_time_s": settling_time(t, np.abs(true - reference) <= band * reference, t[0]),
        "steady_state_error_pct": sse,
        # The true force's largest excursion above the reference over force control and the hold.
        "overshoot_pct": float(max(0.0, np.nanmax(true) - reference) / reference * PCT),
    }


def gap_error(df: pd.DataFrame) -> dict[str, Any]:
    """What the gap measurement really achieved over force control and hold: bias and RMS about it."""
    both = pd.concat([stage_rows(df, "force_control"), stage_rows(df, "hold")])
    if both.empty:
        return {}
    err = (both["measured.gap"] - both["true.jaw_gap"]).to_numpy()
    return {"gap_bias_um": float(err.mean()) * UM, "gap_error_rms_um": float(np.sqrt(np.mean((err - err.mean()) ** 2))) * UM}


def hold(df: pd.DataFrame) -> dict[str, Any]:
    rows = stage_rows(df, "hold")
    if rows.empty:
        return {}
    err = np.abs(rows["measured.force"].to_numpy() - rows["true.contact_force"].to_numpy())
    return {"max_force_error_uN": float(np.nanmax(err)) * UN if np.isfinite(err).any() else None}


def release(df: pd.DataFrame) -> dict[str, Any]:
    rows = stage_rows(df, "release")
    if rows.empty:
        return {}
    t = rows["t"].to_numpy()
    bonded = rows["true.bonded_left"].to_numpy(bool) | rows["true.bonded_right"].to_numpy(bool)
    touching = rows["true.contact_left"].to_numpy(bool) | rows["true.contact_right"].to_numpy(bool)
    free = ~(touching | bonded)
    when = settling_time(t, free, t[0])
    xy = rows[["true.object_x", "true.object_y"]].to_numpy()
    # The drag: the object's path over the periods that began with a tip holding it by adhesion alone
    # (bonded, no tip pressing on it, the plunger not pushing it).
    pushed = rows["true.plunger_contact"].to_numpy(bool) if "true.plunger_contact" in rows else np.zeros(len(rows), bool)
    held_apart = bonded & ~touching & ~pushed
    steps = np.hypot(*np.diff(xy, axis=0).T)
    return {
        "detached": bool(free[-1]),
        "release_time_s": when,
        "stuck_to_tip": bool(held_apart.any()),
        "drag_um": float(steps[held_apart[:-1]].sum()) * UM,
    }


def _first_touch(df: pd.DataFrame, plunger: bool = False) -> int:
    """The row of the first period in which a jaw (or, with ``plunger``, the plunger too) presses on the object; len(df) if none."""
    touching = df["true.contact_left"].to_numpy(bool) | df["true.contact_right"].to_numpy(bool)
    if plunger:
        touching |= df["true.plunger_contact"].to_numpy(bool)
    return int(np.argmax(touching)) if touching.any() else len(df)


def tracking(df: pd.DataFrame) -> dict[str, Any]:
    """A moving object's grasp: whether the hold ended with both jaws on it, the true tips-to-object
    distance while the stage followed it (camera control and jaw position up to the first touch; RMS
    and largest, um), the true force at the first touch and how far the object went before it, um."""
    if df.empty or "true.contact_left" not in df:
        return {}
    first = _first_touch(df)
    before = df.iloc[:first]
    follow = before[before["stage"].isin(["camera_control", "jaw_position"])]
    d = np.hypot(follow["true.error_x"].to_numpy(), follow["true.error_y"].to_numpy()) if not follow.empty else np.array([])
    hold = stage_rows(df, "hold")
    xy = df[["true.object_x", "true.object_y"]].to_numpy()
    return {
        "grasped": bool(not hold.empty and hold["true.contact_left"].iloc[-1] and hold["true.contact_right"].iloc[-1]),
        "following_error_rms_um": float(np.sqrt(np.mean(d * d))) * UM if d.size else None,
        "following_error_max_um": float(d.max()) * UM if d.size else None,
        "first_touch_force_uN": float(df["true.contact_force"].iloc[first]) * UN if first < len(df) else None,
        "travel_before_touch_um": float(np.hypot(*(xy[min(first, len(df) - 1)] - xy[0]))) * UM,
    }


def diffusion(df: pd.DataFrame, expected: float) -> dict[str, Any]:
    """A thermally agitated object while nothing touches it (before the first touch): its diffusion
    coefficient from the mean squared step per period (<dx^2 + dy^2> = 4 D dt) against ``expected``
    (Stokes-Einstein, m^2/s), um^2/s; the steps it is estimated from (its relative error is about
    one over their square root); the RMS step and the distance it wandered, um."""
    if df.empty or "true.contact_left" not in df:
        return {}
    free = df.iloc[:_first_touch(df, plunger=True)]
    if len(free) < 3:
        return {}
    steps = np.diff(free[["true.object_x", "true.object_y"]].to_numpy(), axis=0)
    dt = np.diff(free["t"].to_numpy())
    sq = np.sum(steps * steps, axis=1)
    xy = free[["true.object_x", "true.object_y"]].to_numpy()
    return {
        "diffusion_model_um2_s": expected * UM * UM,
        "diffusion_measured_um2_s": float(np.mean(sq / (4.0 * dt))) * UM * UM,
        "steps": int(sq.size),
        "rms_step_um": float(np.sqrt(np.mean(sq))) * UM,
        "wander_um": float(np.hypot(*(xy[-1] - xy[0]))) * UM,
    }


def pick_place(df: pd.DataFrame, place: list[float], max_force: float, angle: float | None = None, start_angle: float = 0.0) -> dict[str, Any]:
    """Pick and place: how far from ``place`` (world x, y, m) the transport left the held object and
    where it came to rest once released, um; whether it was let go; whether any squeeze passed
    ``max_force`` (N); the transport's time. The attitude: the turn the object took from the
    transport's start to its rest, against the turn asked (``angle`` - ``start_angle``, the place's
    attitude of the grasp axis against the gripper's, rad; none asked when ``angle`` is None), rad."""
    rows = stage_rows(df, "transport")
    if rows.empty:
        return {}
    last = df.iloc[-1]
    rel = stage_rows(df, "release")
    free = bool(not rel.empty and not (rel["true.contact_left"].iloc[-1] or rel["true.contact_right"].iloc[-1] or rel["true.bonded_left"].iloc[-1] or rel["true.bonded_right"].iloc[-1]))
    t = rows["t"].to_numpy()
    end = rows.iloc[-1]
    return {
        # Where the transport left it, held (the stage's accuracy), and where it came to rest once released.
        "transport_error_um": float(math.hypot(end["true.object_x"] - place[0], end["true.object_y"] - place[1])) * UM,
        "placement_error_um": float(math.hypot(last["true.object_x"] - place[0], last["true.object_y"] - place[1])) * UM,
        "placement_angle_error_rad": abs(math.remainder(float(last["true.object_angle"] - rows["true.object_angle"].iloc[0])
                                                        - (0.0 if angle is None else angle - start_angle), 2.0 * math.pi)),
        "released": free,
        "damaged": bool(df["true.contact_force_peak"].max() > max_force),
        "max_force_uN": float(df["true.contact_force_peak"].max()) * UN,
        "transport_time_s": float(t[-1] - t[0]),
    }


def autofocus(df: pd.DataFrame, object_z: float) -> dict[str, Any]:
    """The focus search after the zoom: its frames and time (from the zoom's end to the frame it
    ended on), the true distance of the plane in focus from the object's height (``object_z``, m)
    at its start and where it left the lens, um, and the focus measure's gain over the search."""
    rows = stage_rows(df, "camera_control")
    if rows.empty or "measured.focal_plane_start_z" not in rows:
        return {}
    start = rows[rows["measured.focal_plane_start_z"].notna()]
    search = rows[rows["measured.focus_measure"].notna()]
    if start.empty or search.empty:
        return {}
    measure = search["measured.focus_measure"].to_numpy()
    return {
        "frames": int(len(search)),
        "time_s": float(search["t"].iloc[-1] - start["t"].iloc[0]),
        "start_error_um": abs(float(start["measured.focal_plane_start_z"].iloc[0]) - object_z) * UM,
        "focus_error_um": abs(float(search["measured.focal_plane_next_z"].iloc[-1]) - object_z) * UM,
        "measure_gain": float(measure.max() / measure[0]) if measure[0] > 0 else None,
    }


def clean(value: Any) -> Any:
    """JSON-safe: NaN and inf become None, numpy scalars plain numbers."""
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
