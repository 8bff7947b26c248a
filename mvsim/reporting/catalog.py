"""The runs a report is about: one record per run, and the runs table.

:func:`find_runs` reads every run below some directories through
:mod:`mvsim.data.runs` (never raising for a broken one). :func:`runs_table` is
``runs.csv``: one row per run, no run dropped or merged, with the run's status,
every parameter its command line overrode (``.hydra/overrides.yaml``) as its
own column, and every scalar metric as its own numeric column
(``gripper_position.settling_time_x_s``). :func:`sweeps` groups the runs by
the sweep that made them and names the parameters each one swept.

:func:`paper_scenario` says whether a run ran the paper's scenario, up to the
keys a table varies: the run's whole config is compared with the default
config (``conf/config.yaml``), so a run at 40 uN of reference force, or with
another object, is never compared with the paper's numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import pandas as pd
import yaml
from omegaconf import OmegaConf

from mvsim.data import runs as runs_api

# Keys that name where and how a run was recorded, not what it simulated.
BOOKKEEPING = ("seed", "record", "overwrite", "resume", "max_jobs", "stop_after", "label", "hold.duration", "vbfm.calibration")


@dataclass
class Run:
    """A run as the report sees it: the reader's record, the run's config flattened, its parameters."""

    path: Path
    info: runs_api.RunInfo | None
    metrics: dict | None
    problem: str | None = None
    params: dict = field(default_factory=dict)
    status: str = "completed"
    overrides: list[str] = field(default_factory=list)
    flat: dict = field(default_factory=dict)  # dotted config key -> value

    @property
    def cfg(self):
        """The run's config as a DictConfig (built on first use), or None."""
        return None if self.info is None else self.info.cfg


def _camera_kind(flat: dict) -> str:
    """``realistic`` for a camera with a photon sensor, a lens or uneven light; else ``ideal``."""
    lit = flat["camera.illumination.vignetting"] != 0 or flat["camera.illumination.gradient"] != 0
    return "realistic" if flat["camera.sensor.model"] == "photon" or flat["camera.optics.f_number"] is not None or lit else "ideal"


def params(flat: dict) -> dict:
    """The parameters the tables group runs by, from a run's flattened config."""
    faults = bool(flat["faults.latency"] or flat["faults.drop_rate"] or any(flat[f"faults.{w}.start"] is not None for w in ("exposure", "stuck", "shift")))
    return {
        "label": str(flat["label"]),
        "camera": _camera_kind(flat),
        "actuator": "piezo" if "piezo" in (flat["gripper.jaws.model"], flat["gripper.stage.model"]) else "ideal",
        "blur_px": float(flat["camera.blur_sigma"]),
        "noise": float(flat["camera.noise_std"]),
        "angle": float(flat["gripper.angle"]),
        "start_mm": "[" + ", ".join(f"{v * 1e3:g}" for v in flat["gripper.position"][:2]) + "]",
        "seed": int(flat["seed"]),
        "faults": faults,
        "task": flat["task.name"],
        "sample_hz": float(flat["sample_hz"]),
        "gripper_controller": flat["controller.gripper.name"],
        "force_controller": flat["controller.force.name"],
        "gap_method": str(flat["vision.gap_method"]),
        "stop_after": None if flat["stop_after"] is None else str(flat["stop_after"]),
        "zoom_focal_length": float(flat["camera.zoom.focal_length"]),
        "jaw_velocity": float(flat["calibration.jaw_velocity"]),
        "jaw_mode": str(flat["jaw_position.mode"]),
        "reference_force": float(flat["reference_force"]),
    }


def flatten(tree: Any, prefix: str = "") -> dict[str, Any]:
    """A nested mapping as {dotted key: leaf}; lists stay leaves."""
    out: dict[str, Any] = {}
    if isinstance(tree, dict):
        for k, v in tree.items():
            out.update(flatten(v, f"{prefix}{k}."))
    else:
        out[prefix[:-1]] = tree
    return out


def _flat_config(cfg) -> dict[str, Any]:
    return flatten(OmegaConf.to_container(cfg, resolve=True, enum_to_str=True))


@lru_cache(maxsize=1)
def default_config() -> dict[str, Any]:
    """The default config (``mvsim`` without overrides), flattened as the readers merge it."""
    from mvsim.runner.configure import compose
    from mvsim.schema import Config

    return _flat_config(OmegaConf.merge(OmegaConf.structured(Config), compose([])))


def differences(run: Run) -> set[str]:
    """Config keys whose value in ``run`` differs from the default config's."""
    base = default_config()
    return {k for k in set(base) | set(run.flat) if base.get(k) != run.flat.get(k)}


def _under(key: str, prefix: str) -> bool:
    return key == prefix or key.startswith(prefix + ".")


def paper_scenario(run: Run, varies: tuple[str, ...] = ()) -> bool:
    """The run ran the paper's scenario, but for the keys at or below ``varies`` (and bookkeeping)."""
    if not run.flat:
        return False
    allowed = BOOKKEEPING + tuple(varies)
    return all(any(_under(k, a) for a in allowed) for k in differences(run))


def study_runs(runs: list[Run], label: str, readable: bool = False) -> list[Run]:
    """The runs of one study (``label``) that wrote metrics; ``readable``: and were read without a problem."""
    return [r for r in runs if r.params.get("label") == label and r.metrics is not None and not (readable and r.problem is not None)]


def study_table(rows: list[dict], by, key=None) -> pd.DataFrame:
    """A study's rows sorted by ``by`` (``key`` as pandas' sort takes it); an empty table without rows."""
    if not rows:
        return pd.DataFrame()
    return pd.DataFrame(rows).sort_values(by, key=key).reset_index(drop=True)


def natural_key(text: str) -> list:
    """Sort key that puts run 2 before run 10."""
    import re

    return [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", text)]


def find_runs(dirs: list[Path], mapper=map) -> list[Run]:
    """Every run below ``dirs`` (and every planned one that is missing), inspected by ``mapper`` (see :func:`mvsim.data.runs.find`)."""
    out = []
    for info in sorted(runs_api.find(dirs, mapper), key=lambda i: natural_key(str(i.path))):
        problem = None if info.ok else f"{info.status}: {info.reason}"
        flat = flatten(info.config) if info.config is not None else {}
        out.append(Run(info.path, info, info.metrics, problem, params(flat) if flat else {}, info.status, list(info.overrides), flat))
    return out


# -- the runs table --------------------------------------------------------------------------------
def _value(text: str) -> Any:
    """An override's value as a number where it is one (``10e-6`` too, which YAML reads as text)."""
    try:
        return float(text) if any(c in text for c in ".eE") else int(text)
    except ValueError:
        pass
    try:
        v = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    return v if isinstance(v, (int, float, bool)) or v is None else text


def override_items(overrides: list[str]) -> dict[str, Any]:
    """``key=value`` overrides as {key: value}; ``+``/``~`` prefixes dropped (``+start=below`` -> start)."""
    out = {}
    for o in overrides:
        if "=" not in o:
            continue
        key, value = o.split("=", 1)
        out[key.lstrip("+~")] = _value(value)
    return out


def scalar_metrics(metrics: dict | None) -> dict[str, Any]:
    """Every scalar of ``metrics.json`` by its dotted key (lists left out)."""
    if not metrics:
        return {}
    flat = flatten(metrics)
    return {k: v for k, v in flat.items() if v is None or isinstance(v, (bool, int, float, str))}


def relative_path(path: Path, roots: list[Path]) -> str:
    """``path`` relative to the first of ``roots`` that holds it, else as it is."""
    for root in roots:
        try:
            return str(path.resolve().relative_to(root.resolve()))
        except ValueError:
            continue
    return str(path)


def runs_table(runs: list[Run], roots: list[Path] | None = None) -> pd.DataFrame:
    """One row per run: ``run``, ``status``, ``reason``, every override, every scalar metric.

    Overrides that set directories (``hydra.*``) and the bookkeeping flags are left out;
    metric columns hold numbers (true/false for flags, text for a failure's reason).
    """
    rows = []
    for r in runs:
        row: dict[str, Any] = {"run": relative_path(r.path, roots or []), "status": r.status, "reason": r.problem}
        row.update({k: v for k, v in override_items(r.overrides).items() if not k.startswith("hydra.") and k not in ("overwrite", "resume")})
        row.update(scalar_metrics(r.metrics))
        rows.append(row)
    df = pd.DataFrame(rows)
    if df.empty:
        return pd.DataFrame(columns=["run", "status", "reason"])
    metric_cols = sorted({k for r in runs for k in scalar_metrics(r.metrics)})
    first = ["run", "status", "reason"]
    params_cols = [c for c in df.columns if c not in first and c not in metric_cols]
    return df[first + params_cols + [c for c in metric_cols if c in df.columns]]


# -- sweeps ----------------------------------------------------------------------------------------
@dataclass
class Sweep:
    """The runs one sweep made (the directory of its ``manifest.json``) and what it swept."""

    path: Path
    runs: list[Run]
    numeric: list[str]  # swept parameters with numeric values
    categorical: list[str]


def _sweep_dir(path: Path) -> Path | None:
    for parent in [path, *path.parents][:3]:
        if (parent / "manifest.json").exists() or (parent / "multirun.yaml").exists():
            return parent
    return None


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values)


def sweeps(runs: list[Run]) -> list[Sweep]:
    """The sweeps among ``runs`` with two runs or more, each with its swept parameters."""
    groups: dict[Path, list[Run]] = {}
    for r in runs:
        d = _sweep_dir(r.path)
        if d is not None:
            groups.setdefault(d, []).append(r)
    out = []
    for d, members in sorted(groups.items()):
        if len(members) < 2:
            continue
        items = [override_items(r.overrides) for r in members]
        keys = sorted({k for it in items for k in it if not k.startswith("hydra.") and k not in ("overwrite", "resume")})
        swept = [k for k in keys if len({repr(it.get(k)) for it in items}) > 1]
        numeric = [k for k in swept if _numeric([it.get(k) for it in items])]
        out.append(Sweep(d, members, numeric, [k for k in swept if k not in numeric]))
    return out
