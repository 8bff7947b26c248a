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

from mvsim.data import rundir
from mvsim.data.extent import state_extent
from mvsim.data.recorder import state_file
from mvsim.data.runio import read_json

PLAN = "plan.json"  # mvsim-reproduce: the experiments it will run and where
# Sections of metrics.json that readers use; each is null or an object.
SECTIONS = ("gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release", "preview", "calibration", "stability")


@dataclass
class RunInfo:
    """One run directory (or one planned job without a directory) as a reader sees it.

    ``config`` is the run's whole config as plain containers (enums by name, every
    default filled in); ``cfg`` the same as a DictConfig on the schema, built when asked.
    """

    path: Path
    status: str
    reason: str | None = None
    metrics: dict | None = None
    config: dict | None = None
    overrides: list[str] = field(default_factory=list)
    t_reached: float | None = None  # s of simulated time the recorded state reaches
    _cfg: DictConfig | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == "completed"

    @property
    def cfg(self) -> DictConfig | None:
        if self._cfg is None and self.config is not None:
            self._cfg = OmegaConf.merge(_schema(), OmegaConf.create(self.config))
        return self._cfg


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
    from mvsim.schema import Config

    return OmegaConf.structured(Config)


def read_yaml_config(path: Path) -> Any:
    """A Hydra-written YAML file as plain containers, read by ``OmegaConf.load``'s rules."""
    with open(path, encoding="utf-8") as f:
        return yaml.load(f, Loader=_ConfigLoader)


@functools.lru_cache(maxsize=1)
def _leaves() -> tuple[dict[str, tuple[str, bool, Any]], dict]:
    """The schema's leaves, dotted key -> (node kind, optional, enum names or list element type),
    and its defaults as plain containers."""
    import dataclasses

    from omegaconf import ListConfig

    def walk(node: DictConfig, prefix: str, leaves: dict) -> dict:
        for k in node.keys():
            child = node._get_node(k)
            key = f"{prefix}{k}"
            if isinstance(child, DictConfig) and dataclasses.is_dataclass(child._metadata.element_type):
                # A Dict[str, dataclass] (the controllers' presets): any key, each value that dataclass.
                element = OmegaConf.structured(child._metadata.element_type)
                leaves[key] = ("map", child._is_optional(), (walk(element, "", {}), OmegaConf.to_container(element)))
            elif isinstance(child, DictConfig):
                walk(child, key + ".", leaves)
            elif isinstance(child, ListConfig):
                leaves[key] = ("list", child._is_optional(), child._metadata.element_type)
            else:
                names = tuple(e.name for e in child.enum_type) if type(child).__name__ == "EnumNode" else None
                leaves[key] = (type(child).__name__, child._is_optional(), names)
        return leaves

    schema = _schema()
    return walk(schema, "", {}), OmegaConf.to_container(schema, resolve=True, enum_to_str=True)


def _plain_value(spec: tuple[str, bool, Any], v: Any) -> tuple[bool, Any]:
    """(True, ``v`` as the merge stores it) where ``v`` plainly has the leaf's type; else (False, None)."""
    kind, optional, extra = spec
    number = isinstance(v, (int, float)) and not isinstance(v, bool)
    if v is None:
        return optional, None
    if kind == "FloatNode" and number:
        return True, float(v)
    if kind == "IntegerNode" and isinstance(v, int) and not isinstance(v, bool):
        return True, v
    if kind == "BooleanNode" and isinstance(v, bool):
        return True, v
    if kind == "StringNode" and isinstance(v, str) and "${" not in v:
        return True, v
    if kind == "EnumNode" and isinstance(v, str) and v in extra:
        return True, v
    if kind == "map" and isinstance(v, dict):
        fields, defaults = extra
        out = {}
        for name, item in v.items():
            if not isinstance(name, str) or not isinstance(item, dict):
                return False, None
            out[name] = dict(defaults)
            for f, x in item.items():
                ok, x = _plain_value(fields[f], x) if f in fields else (False, None)
                if not ok:
                    return False, None
                out[name][f] = x
        return True, out
    if kind == "list" and isinstance(v, list):
        if extra is float and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return True, [float(x) for x in v]
        if extra is int and all(isinstance(x, int) and not isinstance(x, bool) for x in v):
            return True, list(v)
    return False, None


def _plain_merge(data: dict) -> dict | None:
    """The schema's defaults updated with ``data``, when every key of it is the schema's and every value
    plainly of its type (what Hydra writes); None for anything else, which OmegaConf then judges.

    The same containers as ``OmegaConf.to_container(OmegaConf.merge(schema, data), enum_to_str=True)``
    at a hundredth of the cost: that merge took a third of a report's time.
    """
    import copy

    leaves, defaults = _leaves()
    out = copy.deepcopy(defaults)

    def visit(d: dict, into: dict, prefix: str) -> bool:
        for k, v in d.items():
            key = f"{prefix}{k}"
            if isinstance(v, dict) and leaves.get(key, ("",))[0] != "map":
                if not isinstance(k, str) or key in leaves or not isinstance(into.get(k), dict) or not visit(v, into[k], key + "."):
                    return False
                continue
            spec = leaves.get(key) if isinstance(k, str) else None
            ok, value = _plain_value(spec, v) if spec is not None else (False, None)
            if not ok:
                return False
            into[k] = value
        return True

    return out if visit(data, out, "") else None


# Sections added after runs were first written: a run from before has none and ran as their defaults
# do (medium: air, the paper's setting), which is what the merge below gives it.
_ADDED_SECTIONS = ("medium", "place")


def _load_config(run_dir: Path) -> tuple[dict | None, DictConfig | None, str | None]:
    """The run's config as plain containers, the DictConfig if it had to be built to judge it, and what is wrong."""
    path = run_dir / ".hydra" / "config.yaml"
    try:
        data = read_yaml_config(path)
    except FileNotFoundError:
        return None, None, "no .hydra/config.yaml"
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        return None, None, f"broken .hydra/config.yaml ({type(exc).__name__})"
    if not isinstance(data, dict):
        return None, None, "broken .hydra/config.yaml (not a mapping)"
    schema = _schema()
    # Every section must be there (a truncated file lacks some); a top-level value added since the run
    # was written takes its default.
    missing = [k for k in schema if k not in data and k not in rundir.DIRECTORY_KEYS and k not in _ADDED_SECTIONS and isinstance(schema._get_node(k), DictConfig)]
    if missing:
        return None, None, f"broken .hydra/config.yaml (no {', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''})"
    plain = _plain_merge(data)
    if plain is not None:
        return plain, None, None
    try:
        cfg = OmegaConf.merge(schema, OmegaConf.create(data))
    except OmegaConfBaseException as exc:
        return None, None, f"broken .hydra/config.yaml ({getattr(exc, 'full_key', None) or type(exc).__name__}: wrong type)"
    try:
        return OmegaConf.to_container(cfg, resolve=True, enum_to_str=True), cfg, None
    except OmegaConfBaseException as exc:  # an interpolation that only Hydra's run could resolve, or none can
        return None, None, f"broken .hydra/config.yaml ({getattr(exc, 'full_key', None) or type(exc).__name__}: cannot be resolved)"


MAX_METRICS = 10_000  # values in a metrics.json: a run writes a few hundred; more is not a run's file


def _count_values(node: Any, limit: int) -> int:
    """Leaves of a JSON tree, counted up to ``limit`` (then it stops)."""
    count, todo = 0, [node]
    while todo and count <= limit:
        item = todo.pop()
        if isinstance(item, dict):
            todo.extend(item.values())
        elif isinstance(item, list):
            todo.extend(item)
        else:
            count += 1
    return count


def _metrics_problem(metrics: Any) -> str | None:
    if not isinstance(metrics, dict):
        return f"broken metrics.json (a {type(metrics).__name__}, not an object)"
    if _count_values(metrics, MAX_METRICS) > MAX_METRICS:
        return f"broken metrics.json (more than {MAX_METRICS} values: not what a run writes)"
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
    t = state_extent(path).last_t
    where = f"state recorded to t = {t:.3f} s" if t is not None else "no state period recorded"
    return t, f"{where} in {path.name}"


def _state_damage(run_dir: Path, t_reached: float | None) -> str | None:
    """What is wrong with a finished run's ``state.mcap``, or None: it must read whole to the last period."""
    path = Path(run_dir) / "state.mcap"
    if not path.exists() and t_reached is None:
        return None  # a task that records no state (preview, stability)
    if not path.is_file():
        return "damaged: no state.mcap" if not path.exists() else "damaged: state.mcap is not a file"
    extent = state_extent(path)
    if extent.scan.problem is not None:
        return f"damaged: {extent.scan.problem}"
    if not extent.periods or extent.last_t is None:
        return "damaged: state.mcap holds no period"
    if not extent.staged:
        return "damaged: state.mcap's periods have no stage"
    if t_reached is not None and extent.last_t < float(t_reached) - 1e-9:
        return f"damaged: state.mcap ends at t = {extent.last_t:.3f} s, the run reached {float(t_reached):.3f} s"
    return None


def inspect(run_dir: Path) -> RunInfo:
    """What ``run_dir`` holds; never raises for a broken or partial run."""
    run_dir = Path(run_dir)
    config, cfg, cfg_problem = _load_config(run_dir)
    info = RunInfo(run_dir, "completed", config=config, overrides=_overrides(run_dir), _cfg=cfg)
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
    if status is None and (run_dir / rundir.STATUS_FILE).exists():
        # A status.json there but unreadable (empty: a full disk; garbage): its run cannot be judged whole.
        info.status, info.reason = "damaged", read_json(run_dir / rundir.STATUS_FILE)[1] or "broken status.json"
        return info
    if state == rundir.Status.failed.value:
        info.status, info.reason = "failed", status.get("reason") or "status.json says failed"
        info.metrics, _ = read_json(run_dir / "metrics.json")
        info.metrics = info.metrics if isinstance(info.metrics, dict) and _metrics_problem(info.metrics) is None else None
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
    damage = _state_damage(run_dir, info.t_reached)
    if damage is not None:
        info.status, info.reason = "damaged", damage
        return info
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


def find(dirs: list[Path], mapper=map) -> list[RunInfo]:
    """Every run directory (one with ``.hydra/``) at or below ``dirs``, then the planned ones that are missing.

    ``mapper`` (``map``'s signature) inspects them: a process pool's reads them in parallel.
    """
    found: dict[Path, Path] = {}
    for d in dirs:
        for hydra_dir in sorted(Path(d).rglob(".hydra")):
            found.setdefault(hydra_dir.parent.resolve(), hydra_dir.parent)
    runs = dict(zip(found, mapper(inspect, list(found.values()))))
    missing = []
    for d in dirs:
        missing += [m for m in _planned(Path(d), set(runs)) if m.path not in {x.path for x in missing}]
    return list(runs.values()) + missing
