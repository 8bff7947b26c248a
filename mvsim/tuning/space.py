"""The search space of a tuning study: the chosen stage controller's gains around its preset.

By default each gain the preset at the scenario's sample frequency gives
(:func:`mvsim.control.controllers.gains_for`) is searched log-uniformly from
a tenth to ten times it (gains are scale parameters: a factor matters, not a
difference); a gain that is 0 in the preset (the incremental PID's kd) is not
searched. ``--space FILE`` replaces it: a YAML map ``key: {low, high, log}``
of override keys (``controller.force.gains.kp``) to bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from mvsim.control.controllers import gain_units, gains_for
from mvsim.schema import Config

SPAN = 10.0  # the default bounds: preset / SPAN to preset * SPAN
STAGES = ("gripper", "jaw", "force")


@dataclass(frozen=True)
class Dimension:
    """One searched override: ``key`` between ``low`` and ``high`` (log-uniform with ``log``), in ``unit``."""

    key: str
    low: float
    high: float
    log: bool = True
    unit: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or self.low >= self.high or (self.log and self.low <= 0):
            raise ValueError(f"{self.key}: the bounds must be finite with low < high (and low > 0 for a log scale) (got {self.low}, {self.high})")


def default_space(cfg: Config, stage: str) -> list[Dimension]:
    """The gains of ``stage``'s controller, a decade either side of its preset at ``cfg.sample_hz``."""
    if stage not in STAGES:
        raise ValueError(f"stage must be one of {', '.join(STAGES)} (got {stage!r})")
    c = getattr(cfg.controller, stage)
    g = gains_for(c, cfg.sample_hz)
    unit = gain_units(stage, c.name)
    return [Dimension(f"controller.{stage}.gains.{name}", value / SPAN, value * SPAN, True, unit)
            for name, value in (("kp", g.kp), ("ki", g.ki), ("kd", g.kd)) if value > 0]


def preset_point(cfg: Config, stage: str, dims: list[Dimension]) -> dict[str, float]:
    """The preset gains of ``stage`` at ``cfg.sample_hz`` for those of ``dims`` that are gains and hold them."""
    g = gains_for(getattr(cfg.controller, stage), cfg.sample_hz)
    out = {}
    for d in dims:
        name = d.key.rsplit(".", 1)[-1]
        if d.key == f"controller.{stage}.gains.{name}" and name in ("kp", "ki", "kd") and d.low <= getattr(g, name) <= d.high:
            out[d.key] = float(getattr(g, name))
    return out if len(out) == len(dims) else {}


def load_space(path: Path) -> list[Dimension]:
    """A space file: ``{key: {low: .., high: .., log: true}}``."""
    data = yaml.safe_load(Path(path).read_text())
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{path}: a search space is a map of override keys to {{low, high, log}}")
    dims = []
    for key, spec in data.items():
        if not isinstance(spec, dict) or not {"low", "high"} <= set(spec):
            raise ValueError(f"{path}: {key} needs low and high")
        dims.append(Dimension(str(key), float(spec["low"]), float(spec["high"]), bool(spec.get("log", True)), str(spec.get("unit", ""))))
    return dims
