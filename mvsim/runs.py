"""Reading run directories back, whatever state they are in.

:func:`inspect` says what one run directory holds and how its run ended;
:func:`find` collects the runs below some directories, and adds every job a
sweep's ``manifest.json`` (or a reproduction's ``plan.json``) planned that has
no directory. Nothing here raises for a broken or partial run: the run gets a
status and a reason instead.

Statuses: ``completed``, ``failed`` (ran, did not complete: reason from
metrics.json), ``rejected`` (bad input), ``interrupted``, ``error`` (I/O or
internal error), ``lost`` (a cluster job that vanished), ``incomplete`` (killed,
or still being written: what was recorded and the time it reached), ``broken``
(a file that cannot be read), ``missing`` (planned, never started).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf
from omegaconf._utils import get_yaml_loader
from omegaconf.errors import OmegaConfBaseException

from mvsim import rundir
from mvsim.recorder import scan_state, state_file
from mvsim.runio import read_json

PLAN = "plan.json"  # mvsim-reproduce: the experiments it will run and where
# Sections of metrics.json that readers use; each is null or an object.
SECTIONS = ("gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release", "preview", "calibration", "stability")


@dataclass
class RunInfo:
    """One run directory (or one planned job without a directory) as a reader sees it."""

    path: Path
    status: str
    reason: str | None = None
    metrics: dict | None = None
    cfg: DictConfig | None = None
    overrides: list[str] = field(default_factory=list)
    t_reached: float | None = None  # s of simulated time the recorded state reaches

    @property
    def ok(self) -> bool:
        return self.status == "completed"


class _ConfigLoader(yaml.CSafeLoader):
    """OmegaConf's YAML rules (its float forms, no timestamps, no duplicate keys) on libyaml's
    parser: ``OmegaConf.load``'s pure-Python parser was a third of a report's time."""

    _rules = get_yaml_loader()
    yaml_implicit_resolvers = _rules.yaml_implicit_resolvers
    yaml_constructors = _rules.yaml_constructors

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> Any:
        keys = [k.value for k, _ in node.value if k.tag == yaml.resolver.BaseResolver.DEFAULT_SCALAR_TAG]
        if len(keys) != len(set(keys)):
            raise yaml.constructor.ConstructorError("while constructing a mapping", node.start_mark, "found a duplicate key")
        return super().construct_mapping(node, deep=deep)


@functools.lru_cache(maxsize=1)
def _schema() -> DictConfig:
    """The config schema, built once: a merge copies it, and building it took 0.2 s a run."""
    from mvsim.config import Config

    return OmegaConf.structured(Config)


def load_yaml_config(path: Path) -> Any:
    """A Hydra-written YAML file as ``OmegaConf.load`` reads it (a DictConfig or ListConfig)."""
    with open(path, encoding="utf-8") as f:
        data = yaml.load(f, Loader=_ConfigLoader)
    return OmegaConf.create({} if data is None else data)


def _load_config(run_dir: Path) -> tuple[DictConfig | None, str | None]:
    path = run_dir / ".hydra" / "config.yaml"
    try:
        loaded = load_yaml_config(path)
    except FileNotFoundError:
        return None, "no .hydra/config.yaml"
    except (OSError, UnicodeDecodeError, yaml.YAMLError, OmegaConfBaseException) as exc:
        return None, f"broken .hydra/config.yaml ({type(exc).__name__})"
    if not isinstance(loaded, DictConfig):
        return None, "broken .hydra/config.yaml (not a mapping)"
    schema = _schema()
    missing = [k for k in schema if k not in loaded and k not in rundir.DIRECTORY_KEYS]
    if missing:
        return None, f"broken .hydra/config.yaml (no {', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''})"
    try:
        return OmegaConf.merge(schema, loaded), None
    except OmegaConfBaseException as exc:
        return None, f"broken .hydra/config.yaml ({getattr(exc, 'full_key', None) or type(exc).__name__}: wrong type)"


def _metrics_problem(metrics: Any) -> str | None:
    if not isinstance(metrics, dict):
        return f"broken metrics.json (a {type(metrics).__name__}, not an object)"
    if "completed" in metrics and not isinstance(metrics["completed"], bool):
        return "broken metrics.json (completed is not true/false)"
    for name in SECTIONS:
        if metrics.get(name) is not None and not isinstance(metrics[name], dict):
            return f"broken metrics.json ({name} is not an object)"
    return None


def _overrides(run_dir: Path) -> list[str]:
    data = None
    try:
        data = yaml.load((run_dir / ".hydra" / "overrides.yaml").read_text(), Loader=yaml.CSafeLoader)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return []
    return [str(o) for o in data] if isinstance(data, list) else []


def _partial_state(run_dir: Path) -> tuple[float | None, str]:
    path = state_file(run_dir)
    if path is None:
        return None, "no state recorded"
    df, scan = scan_state(path)
    t = float(df["t"].iloc[-1]) if "t" in df and len(df) else None
    where = f"state recorded to t = {t:.3f} s" if t is not None else "no state period recorded"
    return t, f"{where} in {path.name}"


def inspect(run_dir: Path) -> RunInfo:
    """What ``run_dir`` holds; never raises for a broken or partial run."""
    run_dir = Path(run_dir)
    cfg, cfg_problem = _load_config(run_dir)
    info = RunInfo(run_dir, "completed", cfg=cfg, overrides=_overrides(run_dir))
    status = rundir.read_status(run_dir)
    state = status.get("status") if status else None
    if cfg_problem:
        info.status, info.reason = "broken", cfg_problem
        return info
    if state == rundir.Status.rejected.value or (run_dir / "error.txt").exists():
        info.status = "rejected"
        info.reason = (status or {}).get("reason") or _first_line(run_dir / "error.txt")
        return info
    if state in (rundir.Status.interrupted.value, rundir.Status.error.value, rundir.Status.lost.value):
        info.status, info.reason = state, status.get("reason")
        info.t_reached, where = _partial_state(run_dir)
        info.reason = f"{info.reason}; {where}"
        return info
    if state == rundir.Status.running.value:
        info.t_reached, where = _partial_state(run_dir)
        alive = rundir.live_owner(status) is not None
        info.status = "incomplete"
        info.reason = f"{'still running' if alive else 'stopped without finishing (killed?)'}; {where}"
        return info
    metrics, problem = read_json(run_dir / "metrics.json")
    if problem is not None and problem.startswith("no "):
        info.t_reached, where = _partial_state(run_dir)
        info.status, info.reason = "incomplete", f"no metrics.json; {where}"
        return info
    problem = problem or _metrics_problem(metrics)
    if problem:
        info.status, info.reason = "broken", problem
        return info
    info.metrics = metrics
    if status is not None and status.get("t_reached_s") is not None:
        info.t_reached = status["t_reached_s"]
    if metrics.get("completed") is False:
        info.status = "failed"
        info.reason = f"failed in {metrics.get('failed_stage')}: {metrics.get('failure')}"
    return info


def _first_line(path: Path) -> str:
    try:
        lines = path.read_text().strip().splitlines()
    except (OSError, UnicodeDecodeError):
        return f"unreadable {path.name}"
    return lines[0] if lines else f"empty {path.name}"


def _planned(root: Path, found: set[Path]) -> list[RunInfo]:
    """Jobs that manifests and plans below ``root`` name, and that have no run directory."""
    out = []
    for manifest_path in sorted(root.rglob("manifest.json")):
        manifest, _ = read_json(manifest_path)
        jobs = manifest.get("jobs") if isinstance(manifest, dict) else None
        if not isinstance(jobs, list):
            continue
        for job in jobs:
            if not isinstance(job, dict) or not job.get("dir"):
                continue
            d = (manifest_path.parent / str(job["dir"])).resolve()
            if d not in found:
                overrides = [str(o) for o in job.get("overrides") or []]
                out.append(RunInfo(d, "missing", f"planned (job {job.get('num')}: {' '.join(overrides)}) but never started", overrides=overrides))
    for plan_path in sorted(root.rglob(PLAN)):
        plan, _ = read_json(plan_path)
        for exp in (plan.get("experiments") if isinstance(plan, dict) else None) or []:
            sweep_dir = (plan_path.parent / str(exp.get("dir", ""))).resolve()
            if not (sweep_dir / "manifest.json").exists():
                out.append(RunInfo(sweep_dir, "missing", f"experiment {exp.get('name')} ({exp.get('runs')} runs) planned but never started"))
    return out


def find(dirs: list[Path]) -> list[RunInfo]:
    """Every run directory (one with ``.hydra/``) at or below ``dirs``, then the planned ones that are missing."""
    runs: dict[Path, RunInfo] = {}
    for d in dirs:
        for hydra_dir in sorted(Path(d).rglob(".hydra")):
            run_dir = hydra_dir.parent.resolve()
            if run_dir not in runs:
                runs[run_dir] = inspect(hydra_dir.parent)
    missing = []
    for d in dirs:
        missing += [m for m in _planned(Path(d), set(runs)) if m.path not in {x.path for x in missing}]
    return list(runs.values()) + missing
