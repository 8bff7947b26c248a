"""The pick-and-place study (conf/experiment/pick_place.yaml): carry the held object to a place
through the camera, release it, at each sample rate (paper Sec. 6)."""

from __future__ import annotations

import pandas as pd

from mvsim.reporting.catalog import Run

LABEL = "pick_place"


def pick_place_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run of the study: the rate, where the transport left the object, where it came to rest."""
    rows = []
    for r in runs:
        if r.params.get("label") != LABEL or r.metrics is None:
            continue
        m = r.metrics.get("pick_place") or {}
        rows.append({
            "sample_hz": int(r.params.get("sample_hz", r.flat.get("sample_hz", 0))),
            "transport error [um]": m.get("transport_error_um"),
            "placement error after release [um]": m.get("placement_error_um"),
            "transport time [s]": m.get("transport_time_s"),
            "max force [uN]": m.get("max_force_uN"),
            "damaged": m.get("damaged"),
            "released": m.get("released"),
            "stuck to tip": (r.metrics.get("release") or {}).get("stuck_to_tip"),
            "completed": r.status == "completed",
            "run": str(r.path),
        })
    if not rows:
        return pd.DataFrame()
    return pd.DataFrame(rows).sort_values("sample_hz").reset_index(drop=True)
