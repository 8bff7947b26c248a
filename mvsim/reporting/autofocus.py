"""The autofocus study (conf/experiment/autofocus.yaml): each search and focus measure from
several start offsets, in the zoomed microscope view (paper Sec. 6: "camera motion control and
autofocus might be applied")."""

from __future__ import annotations

import pandas as pd

from mvsim.reporting.catalog import Run, study_runs, study_table

LABEL = "autofocus"


def autofocus_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run of the study: the search, where it started and ended, and what it took."""
    rows = []
    for r in study_runs(runs, LABEL, readable=True):
        f, m = r.flat, r.metrics.get("autofocus") or {}
        rows.append({
            "method": f.get("camera.autofocus.method"),
            "measure": f.get("camera.autofocus.measure"),
            "start offset [um]": float(f.get("camera.autofocus.start_offset", 0.0)) * 1e6,
            "frames": m.get("frames"),
            "time [s]": m.get("time_s"),
            "focus error [um]": m.get("focus_error_um"),
            "measure gain": m.get("measure_gain"),
            "completed": r.status == "completed",
            "run": str(r.path),
        })
    return study_table(rows, ["method", "measure", "start offset [um]"])
