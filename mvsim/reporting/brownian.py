"""The Brownian study (conf/experiment/brownian.yaml): floating beads of several sizes agitated at
the Stokes-Einstein rate, their diffusion measured from the recorded path and grasped (paper Sec. 5)."""

from __future__ import annotations

import pandas as pd

from mvsim.reporting.catalog import Run, study_runs, study_table

LABEL = "brownian"


def brownian_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run: the size, the model's and the recorded diffusion, and the grasp."""
    rows = []
    for r in study_runs(runs, LABEL):
        f, b, t = r.flat, r.metrics.get("brownian") or {}, r.metrics.get("tracking") or {}
        fc = r.metrics.get("force_control") or {}
        steps = b.get("steps")
        rows.append({
            "diameter [um]": float(f.get("object.diameter", 0.0)) * 1e6,
            "predictor": f.get("gripper_position.predictor"),
            "D model [um^2/s]": b.get("diffusion_model_um2_s"),
            "D recorded [um^2/s]": b.get("diffusion_measured_um2_s"),
            "steps": steps,
            "its error, 1/sqrt(steps) [%]": 100.0 / steps**0.5 if steps else None,
            "RMS step [nm]": None if b.get("rms_step_um") is None else b["rms_step_um"] * 1e3,
            "wandered [nm]": None if b.get("wander_um") is None else b["wander_um"] * 1e3,
            "grasped": bool(t.get("grasped", False)),
            "following error RMS [um]": t.get("following_error_rms_um"),
            "force SSE [%]": fc.get("steady_state_error_pct"),
            "run": str(r.path),
        })
    return study_table(rows, ["predictor", "diameter [um]"])
