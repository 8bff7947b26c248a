"""The materials study (conf/experiment/materials.yaml): what a viscoelastic object does to VBFM.

The paper's Eq. 6 assumes a linear elastic object, so that the force follows the measured length
at every instant. A standard linear solid does not: the line fitted by the calibration squeeze
holds only at that squeeze's rate, and under a held length the force relaxes from the
instantaneous stiffness to the relaxed one.
"""

from __future__ import annotations

import json

import pandas as pd

from mvsim.reporting.catalog import Run, study_runs, study_table

LABEL = "materials"


def material(run: Run) -> str:
    """The object preset a run used, from its overrides (the config holds only its values)."""
    chosen = [o.split("=", 1)[1] for o in run.overrides if o.split("=", 1)[0].lstrip("+~") == "object"]
    return chosen[-1] if chosen else "paper"


def materials_table(runs: list[Run]) -> pd.DataFrame:
    """One row per material and sample rate of the materials study."""
    rows = []
    for r in study_runs(runs, LABEL, readable=True):
        f, m = r.flat, r.metrics
        k, arm = float(f["object.stiffness"]), float(f["object.viscoelastic.stiffness"])
        cal_path = r.path / "calibration.json"
        cal = json.loads(cal_path.read_text()) if cal_path.exists() else {}
        fc, hold = m.get("force_control") or {}, m.get("hold") or {}
        rel = m.get("release") or {}
        slope = cal.get("slope_N_per_m")
        rows.append({
            "material": material(r),
            "sample_hz": int(r.params["sample_hz"]),
            "k relaxed [N/m]": k,
            "k at once [N/m]": k + arm,
            "stress relaxation [s]": float(f["object.viscoelastic.relaxation_time"]) if arm else None,
            "calibration slope [N/m]": None if slope is None else -float(slope),
            "calibration R^2": cal.get("r2"),
            "max VBFM error, force control [uN]": fc.get("max_force_error_uN"),
            "settling [s]": fc.get("settling_time_s"),
            "max VBFM error, hold [uN]": hold.get("max_force_error_uN"),
            "steady-state error [%]": fc.get("steady_state_error_pct"),
            "completed": r.status == "completed",
            "stuck to tip": rel.get("stuck_to_tip"),
            "run": str(r.path),
        })
    order = {"paper": 0, "hydrogel": 1, "cell": 2}
    return study_table(rows, ["material", "sample_hz"], key=lambda s: s.map(order).fillna(9) if s.name == "material" else s)


def series_runs(runs: list[Run], hz: int = 30) -> dict[str, Run]:
    """The study's run of each material at ``hz``: the source of the force responses."""
    out = {}
    for r in study_runs(runs, LABEL, readable=True):
        if int(r.params["sample_hz"]) == hz:
            out.setdefault(material(r), r)
    return dict(sorted(out.items(), key=lambda kv: {"paper": 0, "hydrogel": 1, "cell": 2}.get(kv[0], 9)))

