"""Passive autofocus: the lens' focus distance searched for the sharpest frame (paper Sec. 6's
"camera motion control and autofocus"), one frame per lens position.

A search sees only the focus measure of each frame (:mod:`mvsim.vision.focus`) and the lens
position it set itself; it proposes the next position, and says when it is done.

- ``sweep``: ``steps`` positions evenly over +-``range`` about the start, then the peak of a
  parabola through the best one and its neighbours (on the log of the measure: a Gaussian peak,
  which a defocused edge's measure follows near focus), and one frame there.
- ``hill_climb``: steps of ``step`` m towards a rising measure; where it falls, back to the best
  position, reverse and halve the step, until the step is under ``tolerance``.
"""

from __future__ import annotations

import math

from mvsim.schema import AutofocusConfig


class Sweep:
    """Evenly spaced lens positions, then the interpolated peak."""

    def __init__(self, p: AutofocusConfig, start: float):
        n = max(p.steps, 3)
        self.positions = [start - p.range + 2.0 * p.range * i / (n - 1) for i in range(n)]
        self.measures: list[float] = []
        self.final: float | None = None

    def first(self) -> float:
        return self.positions[0]

    def next(self, measure: float) -> tuple[float, bool]:
        """The next lens position after a frame with ``measure`` at the last one, and whether done."""
        if self.final is not None:
            return self.final, True
        self.measures.append(measure)
        if len(self.measures) < len(self.positions):
            return self.positions[len(self.measures)], False
        self.final = _peak(self.positions, self.measures)
        return self.final, False


class HillClimb:
    """Steps towards a rising measure, halved at each reversal."""

    def __init__(self, p: AutofocusConfig, start: float):
        self.step = p.step
        self.tolerance = p.tolerance
        self.position = start
        self.best: tuple[float, float] | None = None  # (measure, position)
        self.direction = 1.0

    def first(self) -> float:
        return self.position

    def next(self, measure: float) -> tuple[float, bool]:
        if self.best is None or measure > self.best[0]:
            self.best = (measure, self.position)
        elif self.step >= self.tolerance:
            # Past the peak: back to the best position, the other way, half as far.
            self.direction, self.step = -self.direction, self.step / 2.0
        if self.step < self.tolerance:
            return self.best[1], True
        self.position = self.best[1] + self.direction * self.step
        return self.position, False


SEARCHES = {"sweep": Sweep, "hill_climb": HillClimb}


def _peak(positions: list[float], measures: list[float]) -> float:
    """The vertex of the parabola through the largest measure's log and its neighbours'."""
    i = max(range(len(measures)), key=measures.__getitem__)
    if i == 0 or i == len(measures) - 1:
        return positions[i]
    y0, y1, y2 = (math.log(max(measures[j], 1e-12)) for j in (i - 1, i, i + 1))
    curve = y0 - 2.0 * y1 + y2
    if curve >= 0.0:
        return positions[i]
    h = positions[i + 1] - positions[i]
    return positions[i] + 0.5 * h * (y0 - y2) / curve
