"""The README's table helpers: numbers formatted, markdown tables, a report's CSV, a benchmark's JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd


def fmt(value, digits: int = 3) -> str:
    """A number to ``digits`` significant digits (a bool as yes/no, a missing value as -)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, (bool,)) or str(value) in ("True", "False"):
        return "yes" if str(value) == "True" else "no"
    if isinstance(value, (int, float)):
        if value == 0:
            return "0"
        return f"{value:.{digits}g}"
    return str(value)


def markdown(headers: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(fmt(v) if not isinstance(v, str) else v for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _csv(report: Path, name: str) -> pd.DataFrame | None:
    path = report / f"{name}.csv"
    if not path.exists() or path.stat().st_size <= 1:
        return None
    df = pd.read_csv(path)
    return None if list(df.columns) == ["note"] else df  # a table no run gave


def _json(benchmarks: Path, name: str) -> dict | None:
    path = benchmarks / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None
