"""``mvsim-check RUN_OR_SWEEP_DIR --thresholds FILE``: a regression gate on runs' metrics.

The thresholds file maps dotted metric keys to bounds, e.g.
``force_control.max_force_error_uN: {max: 4}`` (also ``min`` and ``equals``).
Every run directory below the given one is checked; a run that lacks a metric
skips that bound, a run without a readable metrics.json fails. Prints a table
and exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import yaml

RULES = ("min", "max", "equals")


def run_dirs(root: Path) -> list[Path]:
    """Run directories (with a .hydra folder) at or below ``root``."""
    found = sorted({p.parent for p in root.rglob(".hydra")} | ({root} if (root / "metrics.json").exists() else set()))
    return found


def lookup(metrics: dict, key: str) -> tuple[bool, Any]:
    node: Any = metrics
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def check_value(value: Any, bound: dict) -> bool:
    if value is None:
        return False
    if "equals" in bound and value != bound["equals"]:
        return False
    if "min" in bound and not value >= bound["min"]:
        return False
    if "max" in bound and not value <= bound["max"]:
        return False
    return True


def load_thresholds(path: Path) -> dict[str, dict]:
    data = yaml.safe_load(Path(path).read_text()) or {}
    for key, bound in data.items():
        if not isinstance(bound, dict) or not bound or set(bound) - set(RULES):
            raise ValueError(f"{key}: a bound is a mapping with min, max and/or equals (got {bound!r})")
    return data


def check(root: Path, thresholds: dict[str, dict]) -> list[tuple[str, str, Any, str, bool]]:
    """Rows (run, metric, value, bound, passed)."""
    rows = []
    for run in run_dirs(root):
        name = str(run.relative_to(root)) if run != root else "."
        try:
            metrics = json.loads((run / "metrics.json").read_text())
        except (OSError, ValueError) as exc:
            rows.append((name, "metrics.json", None, f"readable ({type(exc).__name__})", False))
            continue
        for key, bound in thresholds.items():
            present, value = lookup(metrics, key)
            if not present:
                continue
            rows.append((name, key, value, ", ".join(f"{k} {v}" for k, v in bound.items()), check_value(value, bound)))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mvsim-check", description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--thresholds", type=Path, required=True)
    args = parser.parse_args(argv)
    if not args.root.is_dir():
        print(f"mvsim-check: error: {args.root} is not a directory", file=sys.stderr)
        return 2
    try:
        thresholds = load_thresholds(args.thresholds)
    except (OSError, ValueError, yaml.YAMLError) as exc:
        print(f"mvsim-check: error: {args.thresholds}: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    rows = check(args.root, thresholds)
    if not rows:
        print(f"mvsim-check: error: no run with any of the metrics under {args.root}", file=sys.stderr)
        return 2
    width = max(len(r[0]) for r in rows)
    kw = max(len(r[1]) for r in rows)
    for run, key, value, bound, ok in rows:
        shown = json.dumps(value) if not isinstance(value, float) else f"{value:.4g}"
        print(f"{'PASS' if ok else 'FAIL'}  {run:<{width}}  {key:<{kw}}  {shown:>10}  ({bound})")
    failed = sum(not r[4] for r in rows)
    print(f"{len(rows) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
