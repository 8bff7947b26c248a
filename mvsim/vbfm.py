"""Vision-based force measurement: the calibration line F = slope * L + intercept (paper Eq. 6)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Calibration:
    """F = slope * L + intercept, with L the measured gap between the jaws.

    slope_N_per_m is negative (a shorter object pushes back harder); the
    paper's Eq. 6 is slope -2.7778 N/m, intercept 0.0013889 N.
    """

    slope_N_per_m: float
    intercept_N: float
    r2: float
    n_points: int
    jaw_velocity_m_per_s: float | None = None
    source: str = "fit"

    def force(self, gap: float) -> float:
        """Measured force (N) for a measured gap (m); no squeeze, no force, so never below 0."""
        return max(0.0, self.slope_N_per_m * gap + self.intercept_N)

    def to_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> dict:
        """The calibration.json fields: the line, its fit and the jaw velocity (no source)."""
        return {k: v for k, v in asdict(self).items() if k != "source"}


PAPER = Calibration(slope_N_per_m=-2.7778, intercept_N=0.0013889, r2=1.0, n_points=0, source="paper Eq. 6")


def fit(gap: np.ndarray, force: np.ndarray, jaw_velocity: float | None = None) -> Calibration:
    """Least-squares line through (measured gap m, true force N) pairs."""
    gap = np.asarray(gap, dtype=float)
    force = np.asarray(force, dtype=float)
    if gap.size < 3:
        raise ValueError(f"a calibration needs at least 3 points, got {gap.size}")
    slope, intercept = np.polyfit(gap, force, 1)
    pred = slope * gap + intercept
    ss_tot = float(((force - force.mean()) ** 2).sum())
    r2 = 1.0 - float(((force - pred) ** 2).sum()) / ss_tot if ss_tot > 0 else 0.0
    return Calibration(float(slope), float(intercept), r2, int(gap.size), jaw_velocity)


def load(path: Path) -> Calibration:
    """A calibration.json written by ``mvsim task=calibration``."""
    data = json.loads(Path(path).read_text())
    return Calibration(
        slope_N_per_m=float(data["slope_N_per_m"]),
        intercept_N=float(data["intercept_N"]),
        r2=float(data["r2"]),
        n_points=int(data["n_points"]),
        jaw_velocity_m_per_s=data.get("jaw_velocity_m_per_s"),
        source=str(path),
    )
