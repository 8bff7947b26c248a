"""Report tables of issue 10's studies: the robustness sweep and the controller rankings on two plants.

Pure functions of the runs the report found (:class:`mvsim.reporting.catalog.Run`):
``robustness`` lists each condition (camera, actuator, blur, noise, angle,
start) with its success rate over seeds and its metrics; ``factor_summary``
gives the success rate per level of each factor; ``rankings`` puts the
Table 1 and Table 4 controller comparisons on the ideal and the realistic
plant side by side.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from mvsim.runner import check

FACTORS = ["camera", "actuator", "blur_px", "noise", "angle", "start_mm"]
ROBUSTNESS_LABEL = "robustness"
RANKING_LABEL = "realistic_controllers"


def paper_bounds() -> dict[str, dict]:
    """The paper's bounds (mvsim/thresholds/paper.yaml), as mvsim-check applies them."""
    return check.load_thresholds(check.shipped("paper"))


def failed_bounds(metrics: dict, bounds: dict[str, dict]) -> list[str]:
    """The bounds a run's metrics break (a missing metric breaks its bound)."""
    return check.broken(metrics, bounds)


def _runs(runs: list, label: str) -> list:
    return [r for r in runs if r.params.get("label") == label and r.params.get("task") == "episode"]


def _get(m: dict | None, stage: str, key: str) -> Any:
    v = ((m or {}).get(stage) or {}).get(key)
    return None if isinstance(v, bool) else v


def _max(values: list) -> float | None:
    vals = [float(v) for v in values if v is not None]
    return float(np.max(vals)) if vals else None


def robustness(runs: list) -> pd.DataFrame:
    """One row per condition of the robustness study: runs, completed, within the paper's bounds,
    the bounds most often broken, and the worst (max) metric over its seeds."""
    study = _runs(runs, ROBUSTNESS_LABEL)
    if not study:
        return pd.DataFrame()
    bounds = paper_bounds()
    groups: dict[tuple, list] = {}
    for r in study:
        groups.setdefault(tuple(r.params[f] for f in FACTORS), []).append(r)
    rows = []
    for key, members in sorted(groups.items(), key=lambda kv: tuple(str(k) for k in kv[0])):
        ms = [r.metrics for r in members]
        done = [m for m in ms if m is not None and m.get("completed")]
        broken: dict[str, int] = {}
        within = 0
        for m in ms:
            failed = ["completed"] if m is None else failed_bounds(m, bounds)
            within += not failed
            for k in failed:
                broken[k] = broken.get(k, 0) + 1
        why = sorted({(m or {}).get("failure") or "" for m in ms if m is None or not m.get("completed")} - {""})
        rows.append({
            **dict(zip(FACTORS, key)),
            "runs": len(members),
            "completed %": 100.0 * len(done) / len(members),
            "within bounds %": 100.0 * within / len(members),
            "bounds broken": ", ".join(f"{k.split('.')[-1]} ({n})" for k, n in sorted(broken.items(), key=lambda kv: -kv[1])) or "-",
            "gp settling s (max)": _max([max(filter(None, [_get(m, "gripper_position", "settling_time_x_s"), _get(m, "gripper_position", "settling_time_y_s")]), default=None) for m in ms]),
            "gp SSE px (max)": _max([max(filter(lambda v: v is not None, [_get(m, "gripper_position", "steady_state_error_x_px"), _get(m, "gripper_position", "steady_state_error_y_px")]), default=None) for m in ms]),
            "contact force uN (max)": _max([_get(m, "jaw_position", "max_contact_force_uN") for m in ms]),
            "VBFM error uN (max)": _max([_get(m, "force_control", "max_force_error_uN") for m in ms]),
            "force settling s (max)": _max([_get(m, "force_control", "settling_time_s") for m in ms]),
            "force SSE % (max)": _max([_get(m, "force_control", "steady_state_error_pct") for m in ms]),
            "failures": "; ".join(why) or "-",
        })
    return pd.DataFrame(rows)


def factor_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Completed and within-bounds rates of the runs at each level of each factor."""
    if table.empty:
        return table
    rows = []
    for f in FACTORS:
        for level, part in table.groupby(f, sort=True):
            n = part["runs"].sum()
            rows.append({"factor": f, "level": level, "runs": int(n),
                         "completed %": float((part["completed %"] * part["runs"]).sum() / n),
                         "within bounds %": float((part["within bounds %"] * part["runs"]).sum() / n)})
    return pd.DataFrame(rows)


def design(table: pd.DataFrame) -> str:
    """The design the study's conditions form, found in the runs: the full factorial of its factors'
    levels, or a half fraction whose two-level factors' codes multiply to one sign (I = ABC...)."""
    if table.empty:
        return "no runs"
    levels = {f: sorted(table[f].dropna().unique(), key=str) for f in FACTORS}
    full = int(np.prod([max(len(v), 1) for v in levels.values()]))
    conditions = len(table.drop_duplicates(subset=FACTORS))
    if conditions == full:
        return f"full factorial: {conditions} conditions of {len(levels)} factors"
    two = [f for f in FACTORS if len(levels[f]) == 2]
    codes = np.prod([np.where(table[f] == levels[f][1], 1, -1) for f in two], axis=0) if two else np.ones(len(table))
    if two and conditions * 2 == full and len(set(codes.tolist())) == 1:
        letters = "·".join(chr(65 + i) for i in range(len(two)))
        resolution = {3: "III", 4: "IV", 5: "V", 6: "VI"}.get(len(two), str(len(two)))
        return (f"2^({len(two)}-1) half fraction of {', '.join(two)} (I = {'' if codes[0] > 0 else '-'}{letters}, resolution {resolution}), "
                f"crossed with {', '.join(f for f in FACTORS if f not in two) or 'nothing'}: {conditions} of the full factorial's {full} conditions")
    return f"{conditions} of the full factorial's {full} conditions (not a regular fraction)"


def effects(table: pd.DataFrame) -> pd.DataFrame:
    """Each factor's main effect: the change in the mean rate (and worst metrics) from its first level
    to its last, over the study's conditions weighted by runs. In a full factorial or a regular
    fraction of resolution >= III each level meets every other factor's levels equally often, so the
    difference of the level means estimates the factor's own effect."""
    if table.empty:
        return table
    columns = ["completed %", "within bounds %", "VBFM error uN (max)", "force SSE % (max)", "gp settling s (max)"]
    rows = []
    for f in FACTORS:
        means = {}
        for level, part in table.groupby(f, sort=True):
            w = part["runs"].to_numpy(float)
            means[level] = {c: float(np.nansum(pd.to_numeric(part[c], errors="coerce").to_numpy(float) * w) / w.sum()) for c in columns}
        order = sorted(means, key=str)
        if len(order) < 2:
            continue
        lo, hi = means[order[0]], means[order[-1]]
        rows.append({"factor": f, "from": order[0], "to": order[-1], "levels": len(order),
                     **{f"effect on {c}": hi[c] - lo[c] for c in columns}})
    return pd.DataFrame(rows)


def rankings(runs: list) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The Table 1 (gripper) and Table 4 (force) controller comparisons on both plants, ranked.

    Gripper controllers are ranked by the slower axis' settling time, then the
    steady-state error; force controllers by settling time, then SSE. Force
    rows are the runs with the paper's gripper controller (incremental PID).
    """
    study = [r for r in _runs(runs, RANKING_LABEL) if r.metrics is not None and r.problem is None]
    grip, force = [], []
    for r in study:
        m, plant = r.metrics, ("realistic" if r.params["camera"] == "realistic" else "ideal")
        g = m.get("gripper_position") or {}
        grip.append({"plant": plant, "controller": r.params["gripper_controller"],
                     "settling s": _max([g.get("settling_time_x_s"), g.get("settling_time_y_s")]),
                     "SSE px": _max([g.get("steady_state_error_x_px"), g.get("steady_state_error_y_px")]),
                     "overshoot px": _max([g.get("overshoot_x_px"), g.get("overshoot_y_px")])})
        if r.params["gripper_controller"] == "incremental_pid":
            f = m.get("force_control") or {}
            force.append({"plant": plant, "controller": r.params["force_controller"], "completed": bool(m.get("completed")),
                          "settling s": f.get("settling_time_s"), "SSE %": f.get("steady_state_error_pct"), "VBFM error uN": f.get("max_force_error_uN")})
    return _side_by_side(pd.DataFrame(grip), ["settling s", "SSE px"]), _side_by_side(pd.DataFrame(force), ["settling s", "SSE %"])


def _side_by_side(df: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """One row per controller, each plant's columns and its rank (1 = best: smallest ``by``, in order)."""
    if df.empty:
        return df
    parts = []
    for plant in ("ideal", "realistic"):
        part = df[df["plant"] == plant].drop_duplicates(subset="controller").drop(columns="plant").set_index("controller")
        if part.empty:
            continue
        order = part.sort_values(by, na_position="last").index
        part["rank"] = pd.Series(range(1, len(order) + 1), index=order)
        parts.append(part.add_prefix(f"{plant}: "))
    return pd.concat(parts, axis=1).reset_index()
