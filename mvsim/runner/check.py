"""``mvsim-check RUN_OR_SWEEP_DIR --thresholds FILE``: a regression gate on runs' metrics.

The thresholds file maps dotted metric keys to bounds, e.g.
``force_control.max_force_error_uN: {max: 4}`` (also ``min`` and ``equals``).
Every run directory below the given one is checked, and every job a sweep
manifest planned: a run that did not finish (failed runs do finish), lacks a
checked metric, or has a metric of the wrong type fails that bound. Prints a
table and exits 1 on any failure, 2 on bad arguments or thresholds.
"""

from __future__ import annotations

import json
import sys
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from mvsim.data import runs
from mvsim.schema.cmdline import Parser

RULES = ("min", "max", "equals")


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
    if ("min" in bound or "max" in bound) and (isinstance(value, bool) or not isinstance(value, (int, float))):
        return False
    if "equals" in bound and value != bound["equals"]:
        return False
    if "min" in bound and not value >= bound["min"]:
        return False
    if "max" in bound and not value <= bound["max"]:
        return False
    return True


def broken(metrics: dict, bounds: dict[str, dict], missing_breaks: bool = True) -> list[str]:
    """The keys of ``bounds`` a run's ``metrics`` break (a missing metric breaks its bound unless ``missing_breaks`` is false)."""
    out = []
    for key, bound in bounds.items():
        found, value = lookup(metrics, key)
        if (not found and missing_breaks) or (found and not check_value(value, bound)):
            out.append(key)
    return out


def shipped_names() -> list[str]:
    """Names of the bounds files shipped with mvsim (``paper``: the paper's results as bounds)."""
    return sorted(p.name[: -len(".yaml")] for p in files("mvsim").joinpath("thresholds").iterdir() if p.name.endswith(".yaml"))


def shipped(name: str) -> Path:
    """The path of a shipped bounds file (``mvsim/thresholds/NAME.yaml``)."""
    return Path(str(files("mvsim").joinpath("thresholds", f"{name}.yaml")))


def load_thresholds(path: Path) -> dict[str, dict]:
    """Metric key -> bound from a YAML file; ValueError with a one-line reason naming the key."""
    import math

    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        raise ValueError(f"invalid YAML at line {mark.line + 1}: {exc.problem or exc.context}" if mark else f"invalid YAML: {exc.problem or exc.context}") from None
    data = {} if data is None else data
    if not isinstance(data, dict):
        raise ValueError(f"must map metric keys to bounds, e.g. 'completed: {{equals: true}}' (got {type(data).__name__} {str(data)[:40]})")
    for key, bound in data.items():
        if not isinstance(key, str) or not key:
            raise ValueError(f"{key!r}: a metric key is a dotted name such as force_control.max_force_error_uN")
        if not isinstance(bound, dict) or not bound or set(bound) - set(RULES):
            raise ValueError(f"{key}: a bound is a mapping with min, max and/or equals (got {bound!r})")
        for rule in ("min", "max"):
            value = bound.get(rule)
            if rule in bound and (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)):
                raise ValueError(f"{key}: {rule} must be a finite number (got {value!r})")
        if "min" in bound and "max" in bound and bound["min"] > bound["max"]:
            raise ValueError(f"{key}: min {bound['min']!r} exceeds max {bound['max']!r}")
        if "equals" in bound and not isinstance(bound["equals"], (str, int, float, bool)):
            raise ValueError(f"{key}: equals must be a number, a string or true/false (got {bound['equals']!r})")
    return data


def check(root: Path, thresholds: dict[str, dict]) -> list[tuple[str, str, Any, str, bool]]:
    """Rows (run, metric, value, bound, passed)."""
    rows = []
    for info in runs.find([root]):
        name = str(info.path.relative_to(root.resolve())) if info.path.is_relative_to(root.resolve()) else str(info.path)
        name = name or "."
        told_failed = info.status == "failed" and (info.metrics or {}).get("completed") is not False  # status.json says so, metrics do not
        if info.metrics is None or info.status == "damaged" or told_failed:
            # A damaged run's metrics are not judged: its files do not say it ran whole.
            rows.append((name, "run", info.status, f"finished ({info.reason})", False))
            continue
        for key, bound in thresholds.items():
            present, value = lookup(info.metrics, key)
            rule = ", ".join(f"{k} {v}" for k, v in bound.items())
            if not present:
                rows.append((name, key, None, f"{rule}; missing", False))
                continue
            rows.append((name, key, value, rule, check_value(value, bound)))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = Parser(prog="mvsim-check", description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path)
    parser.add_argument("--thresholds", type=Path, required=True, help="a YAML file of bounds, or the name of a shipped one: " + ", ".join(shipped_names()))
    args = parser.parse_args(argv)
    if not args.thresholds.exists() and str(args.thresholds) in shipped_names():
        args.thresholds = shipped(str(args.thresholds))
    if not args.root.is_dir():
        print(f"mvsim-check: error: {args.root} is not a directory", file=sys.stderr)
        return 2
    try:
        thresholds = load_thresholds(args.thresholds)
    except OSError as exc:
        print(f"mvsim-check: error: {args.thresholds}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except (ValueError, yaml.YAMLError) as exc:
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
