"""A :class:`Comparison` is one table: condition columns, then per metric the
mvsim value, the paper's value (a number, a bound such as ``< 4``, or none),
the deviation and the verdict. :meth:`Comparison.to_frame` is its CSV (numbers
at full precision: ``mvsim_<metric>``, ``paper_<metric>``, ``deviation_<metric>``,
``verdict_<metric>``). Runs enter a table only when they ran the paper's
scenario up to the keys the table varies (:func:`catalog.paper_scenario`).

Verdicts: ``matches`` (within the metric's tolerance or 10 % of the paper's
value), ``better`` / ``worse`` (in the metric's good direction), ``meets the
bound`` / ``misses the bound`` for the paper's bounds, ``not reproduced``
when mvsim has no value, and none where the paper gives no number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from mvsim.reporting.catalog import Run


@dataclass(frozen=True)
class Bound:
    """A paper value given as a bound: ``< value``."""

    value: float

    def __str__(self) -> str:
        return f"< {self.value:g}"


@dataclass(frozen=True)
class Metric:
    """A compared quantity: its key, its label and unit for the headers, and how to judge it."""

    key: str
    label: str
    unit: str
    tol: float = 0.0  # absolute tolerance of "matches" (besides 10 % of the paper's value)
    better: str = "lower"  # "lower", "higher", or "" (neither: only matches / differs)


def verdict(mv: float | None, paper: Any, metric: Metric) -> str:
    """The verdict of an mvsim value against the paper's (see the module docstring)."""
    if paper is None:
        return ""
    if mv is None or (isinstance(mv, float) and math.isnan(mv)):
        return "not reproduced"
    if isinstance(paper, Bound):
        return "meets the bound" if mv < paper.value else "misses the bound"
    dev = float(mv) - float(paper)
    if abs(dev) <= max(metric.tol, 0.1 * abs(float(paper))) + 1e-12:
        return "matches"
    if not metric.better:
        return "differs"
    return "better" if (dev < 0) == (metric.better == "lower") else "worse"


def number(v: Any) -> float | None:
    """A metric value as a float; None for a missing or non-numeric one."""
    if v is None or isinstance(v, bool):
        return None if v is None else float(v)
    if isinstance(v, (int, float)):
        return float(v)
    return None


@dataclass
class Comparison:
    """One rebuilt table: rows of condition values and metric values, with the paper's where it has them."""

    name: str
    title: str
    note: str
    keys: list[str]  # condition columns
    metrics: list[Metric]
    rows: list[dict] = field(default_factory=list)  # keys, "run", "mvsim": {metric: v}, "paper": {metric: v}

    def add(self, conditions: dict, run: Run, mvsim: dict, paper: dict | None) -> None:
        """Add a run's row; a metric that is neither a number nor missing raises TypeError (a broken metrics.json)."""
        for m in self.metrics:
            v = mvsim.get(m.key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise TypeError(f"{m.key} is not a number ({v!r})")
        self.rows.append({**conditions, "run": str(run.path), "mvsim": mvsim, "paper": paper or {}})

    @property
    def empty(self) -> bool:
        return not self.rows

    def to_frame(self) -> pd.DataFrame:
        """Numeric CSV form: conditions, then mvsim_, paper_, deviation_, verdict_ per metric, then the run."""
        out = []
        for row in self.rows:
            rec = {k: row[k] for k in self.keys}
            for m in self.metrics:
                mv, p = number(row["mvsim"].get(m.key)), row["paper"].get(m.key)
                pv = p.value if isinstance(p, Bound) else number(p)
                rec[f"mvsim_{m.key}"] = mv
                rec[f"paper_{m.key}"] = pv
                if isinstance(p, Bound):
                    rec[f"paper_{m.key}_is_bound"] = True
                rec[f"deviation_{m.key}"] = mv - pv if mv is not None and pv is not None else None
                rec[f"verdict_{m.key}"] = verdict(mv, p, m)
            rec["run"] = row["run"]
            out.append(rec)
        return pd.DataFrame(out)

    def display(self) -> tuple[list[str], list[list[str]], list[list[str]]]:
        """Headers, cell texts and each cell's verdict ('' for none), for HTML and PDF alike."""
        headers = list(self.keys)
        for m in self.metrics:
            unit = f" [{m.unit}]" if m.unit else ""
            headers += [f"{m.label}{unit} mvsim", "paper"]
        cells, verdicts = [], []
        for row in self.rows:
            texts = [fmt(row[k]) for k in self.keys]
            marks = [""] * len(self.keys)
            for m in self.metrics:
                mv, p = row["mvsim"].get(m.key), row["paper"].get(m.key)
                texts += [fmt(mv), fmt(p) if p is not None else ""]
                marks += [verdict(number(mv), p, m), ""]
            cells.append(texts)
            verdicts.append(marks)
        return headers, cells, verdicts


def fmt(v: Any) -> str:
    """A value as the tables print it: 3 significant figures, '-' for none."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, Bound):
        return str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if v == 0:
            return "0"
        if 1e-3 <= abs(v) < 1e5:
            text = f"{v:.3g}"
            return text
        return f"{v:.2e}"
    return str(v)


# -- selecting runs ---------------------------------------------------------------------------------
READ_ERRORS = (KeyError, TypeError, ValueError, AttributeError, IndexError, OSError)


def each(runs: list[Run], make) -> None:
    """``make(run)`` for each run; a run whose files lack what the report reads, or hold the wrong type, is marked broken."""
    for r in runs:
        try:
            make(r)
        except READ_ERRORS as exc:
            r.status = "broken"
            r.problem = f"broken: {type(exc).__name__} reading {exc}"


def usable(runs: list[Run], task: str, need: str | None = None) -> list[Run]:
    """Runs of ``task`` that completed and hold metric section ``need``."""
    out = [r for r in runs if r.metrics is not None and r.problem is None and r.params.get("task") == task]
    return [r for r in out if need is None or r.metrics.get(need)]


def preferring(runs: list[Run], stop_after: str) -> list[Run]:
    """Runs that stopped at ``stop_after`` (the stage's own experiment) before the others."""
    return sorted(runs, key=lambda r: r.params["stop_after"] != stop_after)


def first_per(runs: list[Run], key) -> list[Run]:
    seen, out = set(), []
    for r in runs:
        k = key(r)
        if k not in seen:
            seen.add(k)
            out.append(r)
    return out
