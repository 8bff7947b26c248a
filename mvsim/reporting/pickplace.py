"""The pick-and-place studies: carry the held object to a place through the camera and release it,
at each sample rate with each release (conf/experiment/pick_place.yaml), and the vibrating release
at each frequency against the model's (conf/experiment/release_vibration.yaml) (paper Sec. 6)."""

from __future__ import annotations

import pandas as pd

from mvsim.reporting.catalog import Run, study_runs, study_table

LABEL = "pick_place"
VIBRATION_LABEL = "release_vibration"


def pick_place_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run of the study: the rate, where the transport left the object, where it came to rest."""
    rows = []
    for r in study_runs(runs, LABEL):
        m = r.metrics.get("pick_place") or {}
        rows.append({
            "sample_hz": int(r.params.get("sample_hz", r.flat.get("sample_hz", 0))),
            "release": _release(r),
            "transport error [um]": m.get("transport_error_um"),
            "placement error after release [um]": m.get("placement_error_um"),
            "attitude error [mrad]": None if m.get("placement_angle_error_rad") is None else m["placement_angle_error_rad"] * 1e3,
            "transport time [s]": m.get("transport_time_s"),
            "max force [uN]": m.get("max_force_uN"),
            "damaged": m.get("damaged"),
            "released": m.get("released"),
            "stuck to tip": (r.metrics.get("release") or {}).get("stuck_to_tip"),
            "completed": r.status == "completed",
            "run": str(r.path),
        })
    return study_table(rows, ["release", "sample_hz"])


def _release(r: Run) -> str:
    method = r.flat.get("release.method", "plunger")
    return f"vibration {r.flat['release.vibration_frequency'] / 1e3:g} kHz" if method == "vibration" else str(method)


def vibration_table(runs: list[Run]) -> pd.DataFrame:
    """One row per run of the vibration study: the frequency, the model's frequency at which the
    vibration's force reaches the nominal pull-off, whether the object was let go where it was put."""
    from mvsim.sim.softobject import mass, pull_off_force, release_frequency

    rows = []
    for r in study_runs(runs, VIBRATION_LABEL):
        if r.info.config is None:
            continue
        cfg = r.info.cfg
        nominal = pull_off_force(cfg.object) * cfg.medium.adhesion_factor
        spread = cfg.object.adhesion.variation
        m = r.metrics.get("pick_place") or {}
        rel = r.metrics.get("release") or {}
        f_lo, f_hi = (release_frequency(mass(cfg.object), cfg.object.diameter / 2.0, cfg.medium, cfg.release.vibration_amplitude, nominal * (1 + s)) for s in (-spread, spread))
        rows.append({
            "frequency [kHz]": cfg.release.vibration_frequency / 1e3,
            "amplitude [um]": cfg.release.vibration_amplitude * 1e6,
            "model: lets go above [kHz]": f"{f_lo / 1e3:.2f}-{f_hi / 1e3:.2f}",
            "released": m.get("released"),
            "placement error after release [um]": m.get("placement_error_um"),
            "dragged [um]": rel.get("drag_um"),
            "completed": r.status == "completed",
            "run": str(r.path),
        })
    return study_table(rows, "frequency [kHz]")
