"""A trial's cost: an expression of the run's metrics, with penalties for what the paper forbids.

The default cost of a stage (:data:`DEFAULT`) adds its step metrics, each over
the paper's bound for it (Table 1: 0.5 s settling, 0.5 px of error and
overshoot; Table 4: 1.5 s settling, 1.2 % steady-state error, 4 uN of VBFM
error; a force overshoot over 10 % of the reference), so that 1 is "at the
bound" for each term. ``--objective EXPR`` replaces it: ``+ - * / **``,
numbers, ``min``, ``max``, ``abs`` and metric keys (``force_control.settling_time_s``);
nothing else is evaluated.

A run that fails, or lacks a metric the expression reads, costs :data:`FAILED`;
each bound of ``mvsim/thresholds/paper.yaml`` it breaks adds :data:`PENALTY`:
the study goes on and the sampler learns to stay away.
"""

from __future__ import annotations

import ast
import math
import operator
from typing import Any

DEFAULT = {
    "force": "force_control.settling_time_s / 1.5 + force_control.steady_state_error_pct / 1.2 + force_control.max_force_error_uN / 4"
             " + force_control.overshoot_pct / 10",
    "gripper": "max(gripper_position.settling_time_x_s, gripper_position.settling_time_y_s) / 0.5"
               " + max(gripper_position.steady_state_error_x_px, gripper_position.steady_state_error_y_px) / 0.5"
               " + max(gripper_position.overshoot_x_px, gripper_position.overshoot_y_px) / 0.5",
    "jaw": "jaw_position.max_contact_force_uN / 2",
}
FAILED = 100.0  # the cost of a run that did not complete, or lacks a metric the cost reads
PENALTY = 10.0  # added per paper bound broken

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv, ast.Pow: operator.pow,
        ast.USub: operator.neg, ast.UAdd: operator.pos}
_FUNCS = {"min": min, "max": max, "abs": abs}


class MissingMetric(LookupError):
    """The run has no value for a metric the expression reads."""


def _key(node: ast.AST) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        base = _key(node.value)
        return None if base is None else f"{base}.{node.attr}"
    return None


def parse(expression: str) -> ast.Expression:
    """The expression's tree, refused (ValueError, one line) if it holds anything but the allowed parts."""
    try:
        tree = ast.parse(expression, mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"--objective: not an expression: {exc.msg}") from None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Load, *_OPS)):
            continue
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            continue
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS and not node.keywords:
            continue
        if isinstance(node, (ast.Name, ast.Attribute)) and _key(node) is not None:
            continue
        raise ValueError(f"--objective: only numbers, metric keys, + - * / **, min, max and abs are allowed (got {ast.dump(node)[:60]})")
    return tree


def evaluate(tree: ast.Expression, metrics: dict[str, Any]) -> float:
    """The expression's value over ``metrics`` (a run's metrics.json); MissingMetric if one is absent."""

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return value(node.body)
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.BinOp):
            return _OPS[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp):
            return _OPS[type(node.op)](value(node.operand))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS:
            return float(_FUNCS[node.func.id](*(value(a) for a in node.args)))
        key = _key(node)
        found = metrics
        for part in key.split("."):
            found = found.get(part) if isinstance(found, dict) else None
        if isinstance(found, bool) or not isinstance(found, (int, float)) or not math.isfinite(found):
            raise MissingMetric(key)
        return float(found)

    return value(tree)


def cost(tree: ast.Expression, metrics: dict[str, Any] | None, broken: list[str]) -> tuple[float, str | None]:
    """(the trial's value, why it was penalised or None)."""
    if metrics is None or not metrics.get("completed"):
        why = (metrics or {}).get("failure") or "the run did not complete"
        return FAILED + PENALTY * len(broken), f"failed: {why}"
    try:
        v = evaluate(tree, metrics)
    except MissingMetric as exc:
        return FAILED + PENALTY * len(broken), f"no value for {exc.args[0]}"
    except (ZeroDivisionError, OverflowError, ValueError) as exc:
        return FAILED + PENALTY * len(broken), f"cost not computable: {exc}"
    if not math.isfinite(v):
        return FAILED + PENALTY * len(broken), "cost not finite"
    return v + PENALTY * len(broken), (f"breaks {', '.join(broken)}" if broken else None)
