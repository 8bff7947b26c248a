"""The README's tables of the studies beyond the paper (issue 27), from the report's CSVs:
autofocus, moving objects, pick and place and its release (:mod:`mvsim.reporting.readme` writes them)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from mvsim.reporting.readme_tables import _csv, markdown


def autofocus(report: Path, _: Path) -> str | None:
    """The autofocus study: per search and measure, the frames and the focus error over the start offsets."""
    a = _csv(report, "autofocus")
    if a is None:
        return None
    rows = []
    for (method, measure), g in a.groupby(["method", "measure"], sort=True):
        offsets = ", ".join(f"{x:+.0f}" for x in sorted(g["start offset [um]"]))
        rows.append([f"`{method}`", f"`{measure}`", offsets, f"{g['frames'].min():.0f}-{g['frames'].max():.0f}",
                     f"{g['time [s]'].max():.2f} s", f"{g['focus error [um]'].median():.2f} / {g['focus error [um]'].max():.2f} um", "yes" if g["completed"].all() else "no"])
    return markdown(["search", "focus measure", "start offsets [um]", "frames", "time, longest", "focus error, median / worst", "all completed"], rows)



def pick_place(report: Path, _: Path) -> str | None:
    """The pick-and-place study: per rate, the transport's and the placement's errors."""
    t = _csv(report, "pick_place")
    if t is None:
        return None
    keep = ["release", "sample_hz", "transport error [um]", "placement error after release [um]", "attitude error [mrad]", "transport time [s]", "max force [uN]", "damaged", "stuck to tip"]
    return markdown(keep, [[r[k] for k in keep] for _, r in t.iterrows()])


def brownian(report: Path, _: Path) -> str | None:
    """The Brownian study: per size and aim, the model's and the recorded diffusion, and the grasp."""
    t = _csv(report, "brownian")
    if t is None:
        return None
    keep = ["diameter [um]", "predictor", "D model [um^2/s]", "D recorded [um^2/s]", "its error, 1/sqrt(steps) [%]", "RMS step [nm]", "grasped", "force SSE [%]"]
    return markdown(keep, [[r[k] for k in keep] for _, r in t.iterrows()])


def release_vibration(report: Path, _: Path) -> str | None:
    """The vibrating release at each frequency, against the model's frequency for the pull-off."""
    t = _csv(report, "release_vibration")
    if t is None:
        return None
    keep = ["frequency [kHz]", "amplitude [um]", "model: lets go above [kHz]", "released", "placement error after release [um]", "dragged [um]"]
    return markdown(keep, [[r[k] for k in keep] for _, r in t.iterrows()])


def moving(report: Path, _: Path) -> str | None:
    """The moving-object study: per way of aiming and speed, the grasp and the following error."""
    t = _csv(report, "moving")
    if t is None:
        return None
    rows = []
    for _, r in t.iterrows():
        aim = f"`{r['predictor']}`" + (", camera tracking" if r["camera tracking"] else "")
        err = "-" if pd.isna(r["following error RMS [um]"]) else f"{r['following error RMS [um]']:.3g} um"
        released = "yes" if str(r.get("released", False)) == "True" else "no"
        rows.append([aim, f"{r['speed [um/s]']:.0f}", "yes" if r["grasped"] else "no", err, released, "" if pd.isna(r["failed"]) else r["failed"]])
    return markdown(["aim", "flow speed [um/s]", "grasped", "following error, RMS", "released (vibration)", "failed with"], rows)
