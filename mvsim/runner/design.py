"""Designed sweeps: ``hydra/sweeper=design`` runs a fraction of the full factorial of ``params``.

A study of many two-level factors need not run every combination to estimate
each factor's effect. ``hydra.sweeper.fraction`` names two-level factors of
``params`` (each swept over exactly two values, coded -1 and +1 in the order
given); the sweep keeps the combinations whose coded levels multiply to +1,
the half fraction with the defining relation I = ABC...: with five factors
(resolution V) every main effect and every two-factor interaction stays
unconfounded with the others (Montgomery, *Design and Analysis of
Experiments*, Sec. 8.2). The other swept keys stay full factorial. An empty
``fraction`` is the basic sweeper, and mvsim's default.

Before the first job starts, the sweeper checks that the jobs compose. Hydra's
checks every job, which costs one composition each (about as much as a short
run's episode here); :func:`covering_jobs` is a subset that still composes every
override value and every combination of config-group choices once. A job that
fails to compose only by a combination of plain values is not caught up front:
it fails when the launcher composes it.

:func:`design_points` is the selection itself, a pure function of the swept
values; ``mvsim-reproduce`` counts the runs with it and the report states the
design it finds in the runs (:func:`describe`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.override_parser.types import Override

PLUGIN_TARGET = "hydra_plugins.mvsim_launchers.DesignSweeper"


@dataclass
class DesignSweeperConf:
    """``hydra/sweeper=design``: the basic sweeper's fields and ``fraction``, the two-level factors halved."""

    _target_: str = PLUGIN_TARGET
    max_batch_size: int | None = None
    params: dict[str, str] | None = None
    fraction: list[str] = field(default_factory=list)


def design_points(swept: dict[str, list[str]], fraction: list[str]) -> list[dict[str, str]]:
    """The combinations of ``swept`` (key -> its values, in order) the design keeps, in the
    full factorial's order: those whose ``fraction`` factors' codes (-1, +1) multiply to +1.
    Keys are matched without their ``+``/``~`` prefix (``+start`` is ``start``)."""
    bare = {k.lstrip("+~"): k for k in swept}
    fraction = [bare.get(k.lstrip("+~"), k) for k in fraction]
    missing = [k for k in fraction if k not in swept]
    if missing:
        raise ValueError(f"hydra.sweeper.fraction: {', '.join(missing)} not swept in hydra.sweeper.params")
    bad = [k for k in fraction if len(swept[k]) != 2]
    if bad:
        raise ValueError(f"hydra.sweeper.fraction: {', '.join(bad)} must be swept over exactly two values")
    keys = list(swept)
    points = []
    for values in itertools.product(*(swept[k] for k in keys)):
        point = dict(zip(keys, values))
        if math.prod(1 if swept[k].index(point[k]) == 1 else -1 for k in fraction) == 1:
            points.append(point)
    return points


def describe(fraction: list[str], swept: dict[str, list[str]]) -> str:
    """The design in words, for the report."""
    full = math.prod(len(v) for v in swept.values())
    if not fraction:
        return f"full factorial, {full} runs"
    k = len(fraction)
    resolution = {3: "III", 4: "IV", 5: "V", 6: "VI"}.get(k, str(k))
    return (f"2^({k}-1) half fraction of {', '.join(fraction)} (I = {'·'.join(chr(65 + i) for i in range(k))}, resolution {resolution})"
            f" crossed with the other factors: {full // 2} of the full factorial's {full} runs")


class DesignSweeper(BasicSweeper):
    """The basic sweeper over the design's combinations only (see the module)."""

    def __init__(self, max_batch_size: int | None = None, params: dict[str, str] | None = None, fraction: list[str] | None = None) -> None:
        # BasicSweeper.__init__ is not called: Hydra's plugin scan executes its module again, and
        # its super(BasicSweeper, self) then names a class this one does not derive from.
        self.overrides = None
        self.batch_index = 0
        self.max_batch_size = max_batch_size
        self.params = dict(params or {})
        self.hydra_context = None
        self.config = None
        self.launcher = None
        self.fraction = list(fraction or [])

    def validate_batch_is_legal(self, batch) -> None:
        repository = getattr(self.hydra_context.config_loader, "repository", None) if self.hydra_context is not None else None
        if repository is None:
            return super().validate_batch_is_legal(batch)
        return super().validate_batch_is_legal(covering_jobs(batch, lambda key: repository.group_exists(key.lstrip("+~"))))

    def split_arguments(self, overrides: list[Override], max_batch_size: int | None) -> list[list[list[str]]]:  # type: ignore[override]
        jobs = design_jobs(overrides, self.fraction)
        if max_batch_size is None or max_batch_size <= 0:
            return [jobs]
        return [jobs[i:i + max_batch_size] for i in range(0, len(jobs), max_batch_size)]


def covering_jobs(jobs, is_group) -> list[list[str]]:
    """The first jobs (each a list of ``key=value``) that between them hold every override and every
    combination of the overrides whose keys ``is_group``: the ones that choose the config's files."""
    seen_overrides: set[str] = set()
    seen_groups: set[tuple[str, ...]] = set()
    kept = []
    for job in jobs:
        job = list(job)
        groups = tuple(sorted(o for o in job if "=" in o and is_group(o.split("=", 1)[0])))
        if groups not in seen_groups or not seen_overrides.issuperset(job):
            kept.append(job)
            seen_groups.add(groups)
            seen_overrides.update(job)
    return kept


def design_jobs(overrides: list[Override], fraction: list[str]) -> list[list[str]]:
    """Each job's overrides, in the order the sweep runs them (what the run's manifest plans)."""
    # As the basic sweeper: a later override of a key replaces an earlier one.
    values: dict[str, list[str]] = {}
    for override in overrides:
        key = override.get_key_element()
        values[key] = list(override.sweep_string_iterator()) if override.is_sweep_override() else [override.get_value_element_as_str()]
    return [[f"{k}={v}" for k, v in point.items()] for point in design_points(values, fraction)]


def swept_values(params: dict[str, Any]) -> dict[str, list[str]]:
    """An experiment's ``hydra.sweeper.params`` as key -> values (a plain comma list each)."""
    return {str(k): str(v).split(",") for k, v in params.items()}
