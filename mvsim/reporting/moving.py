"""The moving-object study (conf/experiment/moving.yaml): a floating object carried by a channel
flow at each speed, grasped with or without tracking it (paper Sec. 5-6)."""

from __future__ import annotations

import pandas as pd

from mvsim.reporting.catalog import Run, study_runs, study_table

LABEL = "moving"


def moving_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run of the study: the flow's speed, how the stage aimed, and the grasp."""
    rows = []
    for r in study_runs(runs, LABEL):  # a failed run stays in: not grasping is the result
        f, m = r.flat, r.metrics.get("tracking") or {}
        rows.append({
            "speed [um/s]": float(f.get("object.motion.max_velocity", 0.0)) * 1e6,
            "predictor": f.get("gripper_position.predictor"),
            "camera tracking": bool(f.get("camera_control.tracking", False)),
            "grasped": bool(m.get("grasped", False)),
            "released": bool((r.metrics.get("release") or {}).get("detached", False)),
            "following error RMS [um]": m.get("following_error_rms_um"),
            "following error max [um]": m.get("following_error_max_um"),
            "force at first touch [uN]": m.get("first_touch_force_uN"),
            "travel before touch [um]": m.get("travel_before_touch_um"),
            "failed": r.metrics.get("failure") or "",
            "run": str(r.path),
        })
    return study_table(rows, ["predictor", "camera tracking", "speed [um/s]"])
