"""The checks every rule is made of: finite, within bounds, a key read by its dotted name, the key the user set."""

from __future__ import annotations

import math
from typing import Any

from mvsim.runner.validate.limits import MAX_DURATION, MAX_VELOCITY, MIN_VELOCITY
from mvsim.schema import Config, ConfigError

_DEFAULTS = Config()


# -- single keys ------------------------------------------------------------------------------
def _finite(key: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, f"must be a finite number (got {value!r})")


def _bounded(key: str, value: float, lo: float, hi: float, unit: str = "", lo_open: bool = False) -> None:
    """``lo <= value <= hi`` (``lo < value`` if ``lo_open``); ``unit`` is shown in the message."""
    _finite(key, value)
    if value < lo or (lo_open and value == lo) or value > hi:
        unit = f" {unit}" if unit else ""
        raise ConfigError(key, f"must be {'>' if lo_open else '>='} {lo:g} and <= {hi:g}{unit} (got {value!r})")


def _positive(key: str, value: float, hi: float, unit: str = "") -> None:
    """``0 < value <= hi``."""
    _bounded(key, value, 0.0, hi, unit, lo_open=True)


def _non_negative(key: str, value: float, hi: float, unit: str = "") -> None:
    """``0 <= value <= hi``."""
    _bounded(key, value, 0.0, hi, unit)


def _optional_positive(key: str, value: float | None, hi: float, unit: str = "") -> None:
    if value is not None:
        _positive(key, value, hi, unit)


def _vector(key: str, values, n: int, lo: float, hi: float, unit: str) -> None:
    """``n`` values, each in [lo, hi]; a bad one is named by its index, ``key[i]``."""
    if len(values) != n:
        raise ConfigError(key, f"must have {n} values (got {len(values)})")
    for i, v in enumerate(values):
        _bounded(f"{key}[{i}]", v, lo, hi, unit)


def _grey(key: str, value: int) -> None:
    if not 0 <= value <= 255:
        raise ConfigError(key, f"must be a grey level in [0, 255] (got {value})")


def _speed(key: str, value: float) -> None:
    _bounded(key, value, MIN_VELOCITY, MAX_VELOCITY, "m/s")


def _duration(key: str, value: float) -> None:
    _positive(key, value, MAX_DURATION, "s")


# -- rules between keys -----------------------------------------------------------------------
def _get(cfg: Config, key: str) -> Any:
    """The value of a dotted key, e.g. ``object.position[2]``."""
    node: Any = cfg
    for part in key.split("."):
        name, _, index = part.partition("[")
        node = getattr(node, name)
        if index:
            node = node[int(index.rstrip("]"))]
    return node


def _set_by_user(cfg: Config, keys) -> str:
    """The first of ``keys`` whose value differs from its default, else the first."""
    for key in keys:
        if _get(cfg, key) != _get(_DEFAULTS, key):
            return key
    return next(iter(keys))


def _require(cfg: Config, ok: bool, rules: dict[str, str]) -> None:
    """Raise for a broken rule between keys, naming the one the user most likely set.

    ``rules`` maps each key of the rule, in order of preference, to the rule
    phrased for that key.
    """
    if not ok:
        key = _set_by_user(cfg, rules)
        raise ConfigError(key, rules[key])


def _less(cfg: Config, lo_key: str, hi_key: str, why: str) -> None:
    """``lo_key < hi_key``."""
    lo, hi = _get(cfg, lo_key), _get(cfg, hi_key)
    _require(cfg, lo < hi, {
        hi_key: f"must be > {lo_key} ({lo:g}): {why} (got {hi:g})",
        lo_key: f"must be < {hi_key} ({hi:g}): {why} (got {lo:g})",
    })
