"""Vision-based force measurement: the calibration line F = slope * L + intercept (paper Eq. 6)."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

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


def squeeze_pairs(state) -> tuple[np.ndarray, np.ndarray]:
    """The (measured gap m, true force N) pairs a calibration fits: squeeze periods with both jaws
    touching and more than 1 uN, from a run's state (a DataFrame of state.mcap)."""
    rows = state[state["stage"] == "squeeze"]
    touching = rows[(rows["true.contact_left"].astype(bool) & rows["true.contact_right"].astype(bool)) & (rows["true.contact_force"] > 1e-6)]
    return touching["measured.gap"].to_numpy(dtype=float), touching["true.contact_force"].to_numpy(dtype=float)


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


FIELDS = ("slope_N_per_m", "intercept_N", "r2", "n_points")


def _number(data: dict, name: str) -> float:
    value = data[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} must be a number (got {value!r})")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite (got {value!r})")
    return float(value)


def check(data: Any) -> Calibration:
    """The calibration a calibration.json's parsed content describes; ValueError naming the field.

    A usable line falls with the gap (slope_N_per_m < 0: a shorter gap is more
    force) and gives no force at a positive gap (intercept_N > 0).
    """
    if not isinstance(data, dict):
        raise ValueError(f"must hold a JSON object with {', '.join(FIELDS)} (got a {type(data).__name__})")
    for name in FIELDS:
        if name not in data:
            raise ValueError(f"lacks {name} (a calibration has {', '.join(FIELDS)})")
    slope, intercept, r2, n = (_number(data, name) for name in FIELDS)
    if not slope < 0:
        raise ValueError(f"slope_N_per_m must be < 0: a shorter gap means more force (got {data['slope_N_per_m']!r})")
    if not intercept > 0:
        raise ValueError(f"intercept_N must be > 0 so the force vanishes at a positive gap (got {data['intercept_N']!r})")
    if not 0 <= r2 <= 1:
        raise ValueError(f"r2 must be in [0, 1] (got {data['r2']!r})")
    if not (n >= 0 and n.is_integer()):
        raise ValueError(f"n_points must be a whole number >= 0 (got {data['n_points']!r})")
    velocity = data.get("jaw_velocity_m_per_s")
    if velocity is not None and not _number(data, "jaw_velocity_m_per_s") > 0:
        raise ValueError(f"jaw_velocity_m_per_s must be > 0 or null (got {velocity!r})")
    return Calibration(slope, intercept, r2, int(n), None if velocity is None else float(velocity))


def load(path: Path) -> Calibration:
    """A calibration.json written by ``mvsim task=calibration``.

    Raises ValueError with a one-line reason (empty, not JSON, a field missing,
    of the wrong type or out of range) and OSError if the file cannot be read.
    """
    path = Path(path)
    text = path.read_text()
    if not text.strip():
        raise ValueError("is empty")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not valid JSON ({exc.msg}, line {exc.lineno} column {exc.colno})") from None
    return replace(check(data), source=str(path))
