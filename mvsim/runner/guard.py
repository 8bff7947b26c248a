"""Nothing from a config runs code.

Hydra instantiates ``hydra.callbacks``, the launcher and the sweeper from
``_target_`` strings, and configures logging from ``class`` and ``()`` entries,
as soon as it has composed a config. :func:`check_command` composes the
config of an ``mvsim`` command line first (every option a sweep chooses from
a config group included) and refuses, with one line naming the key, any
callback but mvsim's own, any ``_target_`` outside :data:`ALLOWED_TARGETS`,
logging factories, and environment variables other than thread counts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

from omegaconf import DictConfig, OmegaConf

from mvsim.schema import ConfigError

CALLBACK = "mvsim.runner.sweep.RunDirectories"
SCHEMAS = ("schema", "mvsim_schema")  # the typed bases the config store holds under each group
ALLOWED_TARGETS = frozenset({
    CALLBACK,
    "hydra._internal.core_plugins.basic_launcher.BasicLauncher",
    "hydra._internal.core_plugins.basic_sweeper.BasicSweeper",
    "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher",
    "hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher",
    "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher",
    "hydra_plugins.mvsim_launchers.LocalLauncher",
    "hydra_plugins.mvsim_launchers.SlurmLauncher",
    "hydra_plugins.mvsim_launchers.DesignSweeper",
})
LOGGING_CLASS_PREFIXES = ("logging.", "colorlog.", "mvsim.")
ALLOWED_ENV = frozenset({"OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"})
# A YAML file a user brings (--config-dir, --config-path, hydra.searchpath) is read only if it is
# this small and has this few aliases: aliases of aliases expand exponentially ("billion laughs"),
# and at most 32 of them expand to at most 3^10 nodes.
MAX_YAML_BYTES = 1_000_000
MAX_YAML_ALIASES = 32
MAX_YAML_FILES = 2000
# Hydra flags that print or inspect instead of running; nothing to check.
_INFO_FLAGS = ("help", "hydra_help", "version", "cfg", "shell_completion", "info", "resolve")


def _walk(node: Any, path: str) -> Iterator[tuple[str, Any]]:
    if isinstance(node, dict):
        for k, v in node.items():
            key = f"{path}.{k}" if path else str(k)
            yield key, v
            yield from _walk(v, key)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, f"{path}[{i}]")


def check_tree(cfg: DictConfig) -> None:
    """Raise :class:`ConfigError` for the first entry of ``cfg`` that would make Hydra run code."""
    tree = OmegaConf.to_container(cfg, resolve=False)
    callbacks = (tree.get("hydra") or {}).get("callbacks") or {}
    for name, spec in callbacks.items():
        target = spec.get("_target_") if isinstance(spec, dict) else spec
        if target != CALLBACK:
            raise ConfigError(f"hydra.callbacks.{name}", f"mvsim runs no callbacks but its own (got {target!r})")
    for key, value in _walk(tree, ""):
        leaf = key.rsplit(".", 1)[-1]
        if leaf == "_target_" and value not in ALLOWED_TARGETS:
            raise ConfigError(key, f"mvsim instantiates nothing from configs but Hydra's launchers and sweepers (got {value!r})")
        if key.startswith(("hydra.job_logging.", "hydra.hydra_logging.")):
            if leaf == "()":
                raise ConfigError(key, "logging factories ('()') are not allowed")
            if leaf == "class" and not (isinstance(value, str) and value.startswith(LOGGING_CLASS_PREFIXES)):
                raise ConfigError(key, f"must be a logging class (got {value!r})")
    _check_run_dirs(tree.get("hydra") or {})
    env = ((tree.get("hydra") or {}).get("job") or {}).get("env_set") or {}
    for name in env:
        if name not in ALLOWED_ENV:
            raise ConfigError(f"hydra.job.env_set.{name}", f"only thread counts may be set ({', '.join(sorted(ALLOWED_ENV))})")


def check_yaml(text: str, where: str) -> None:
    """Refuse YAML that would take more than a moment to load: too large, or too many aliases."""
    import yaml

    if len(text) > MAX_YAML_BYTES:
        raise ConfigError(where, f"is {len(text)} bytes, more than a config needs ({MAX_YAML_BYTES})")
    try:
        aliases = sum(isinstance(t, yaml.AliasToken) for t in yaml.scan(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)))
    except yaml.YAMLError:
        return  # not YAML: whoever loads it reports that, with its line
    if aliases > MAX_YAML_ALIASES:
        raise ConfigError(where, f"has {aliases} YAML aliases (at most {MAX_YAML_ALIASES}): aliases of aliases expand exponentially")


def check_yaml_dirs(dirs: list[Path]) -> None:
    """:func:`check_yaml` every YAML file below ``dirs`` (the user's config folders)."""
    seen = 0
    for base in dirs:
        for path in sorted(Path(base).rglob("*.yaml")) if Path(base).is_dir() else []:
            seen += 1
            if seen > MAX_YAML_FILES:
                raise ConfigError(str(base), f"holds more than {MAX_YAML_FILES} YAML files")
            if path.is_file():
                size = path.stat().st_size
                if size > MAX_YAML_BYTES:
                    raise ConfigError(str(path), f"is {size} bytes, more than a config needs ({MAX_YAML_BYTES})")
                check_yaml(path.read_text(errors="replace"), str(path))


def _user_dirs(args, fixed: list[str]) -> list[Path]:
    """The config folders a command line brings: --config-dir, --config-path, hydra.searchpath's file:// entries."""
    import re

    dirs = [Path(d) for d in (args.config_dir, args.config_path) if d]
    for o in fixed:
        if o.lstrip("+").startswith("hydra.searchpath="):
            dirs += [Path(m) for m in re.findall(r"file://([^,\]\s'\"]+)", o)]
    return dirs


def _check_run_dirs(hydra: dict) -> None:
    """A run's directory must be one (not the current directory), and what goes below it must stay there."""
    for key in ("run", "sweep"):
        where = (hydra.get(key) or {}).get("dir")
        if where is not None and not str(where).strip():
            raise ConfigError(f"hydra.{key}.dir", "must name a directory (empty would write the run into the current one)")
    for key, value in (("hydra.output_subdir", hydra.get("output_subdir")), ("hydra.sweep.subdir", (hydra.get("sweep") or {}).get("subdir"))):
        if value is None or "${" in str(value):
            continue
        parts = Path(str(value)).parts
        if Path(str(value)).is_absolute() or ".." in parts or not str(value).strip():
            raise ConfigError(key, f"must be a relative path below the run's directory, without '..' (got {value!r})")


def check_command(argv: list[str]) -> None:
    """Compose what ``mvsim ARGV`` would run and :func:`check_tree` it, sweep choices included."""
    from hydra import compose, initialize_config_dir, initialize_config_module
    from hydra._internal.utils import get_args_parser
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = get_args_parser()

    def refuse(message: str):
        raise ConfigError("command line", message)

    # Hydra's parser would print its usage and exit; one line instead, before Hydra sees the arguments.
    parser.error = refuse
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        refuse(f"unrecognized arguments: {' '.join(unknown)} (options go before the overrides)")
    if any(getattr(args, f, None) for f in _INFO_FLAGS):
        return
    try:
        parsed = OverridesParser.create().parse_overrides(args.overrides)
    except ValueError as exc:
        # Hydra's own parser errors are HydraExceptions; a ValueError is an override it cannot hold (=3).
        raise ConfigError("command line", str(exc).splitlines()[0]) from None
    fixed = [o.input_line for o in parsed if not o.is_sweep_override()]
    sweeps = [o for o in parsed if o.is_sweep_override()]
    for o in parsed:
        key = o.get_key_element().lstrip("+~")
        chosen = list(o.sweep_string_iterator()) if o.is_sweep_override() and sweep_length(o) <= 1000 else [str(o.value())] if o.value() is not None else []
        if "." not in key and any(str(v).strip() in SCHEMAS for v in chosen):
            raise ConfigError(key, "the schema is what a group's options build on, not an option (choose one of the group's files)")
        if key.startswith("hydra.callbacks") or key.endswith("_target_") or key.startswith("hydra.job.env_set"):
            # Checked on the composed tree below; a sweep over them is refused outright.
            if o.is_sweep_override():
                raise ConfigError(key, "cannot be swept")
    check_yaml_dirs(_user_dirs(args, fixed))
    if args.config_dir:
        fixed.append(f"hydra.searchpath=[file://{Path(args.config_dir).resolve()}]")
    name = args.config_name or "config"
    init = initialize_config_dir(config_dir=str(Path(args.config_path).resolve()), version_base="1.3") if args.config_path else initialize_config_module("mvsim.conf", version_base="1.3")
    with init:
        try:
            cfg = compose(config_name=name, overrides=fixed, return_hydra_config=True)
        except ValueError as exc:
            # Hydra raises ValueError for overrides of the wrong kind ("=3"); its own errors are HydraExceptions.
            raise ConfigError("override", str(exc).splitlines()[0]) from None
        check_tree(cfg)
        repository = _repository(args.config_path, cfg)
        # The sweeper's own parameters (experiment files set them) and the command line's sweeps:
        # every option of a config group that a job will compose.
        params = OmegaConf.select(cfg, "hydra.sweeper.params") or {}
        fraction = list(OmegaConf.select(cfg, "hydra.sweeper.fraction") or [])
        _check_sweep_size(params, sweeps, int(OmegaConf.select(cfg, "max_jobs") or 0), fraction)
        choices = [(k, [v.strip() for v in str(vals).split(",")]) for k, vals in params.items()]
        choices += [(o.get_key_element().lstrip("+~"), list(o.sweep_string_iterator())) for o in sweeps]
        for key, values in choices:
            if not repository.group_exists(key):
                continue
            for value in values:
                _check_file(repository, f"{key}/{value}", depth=0)


def sweep_length(override) -> int:
    """How many values a sweep override takes, without listing a range (range(0, 1e12) would not end)."""
    import math

    from hydra.core.override_parser.types import RangeSweep

    value = override.value()
    if isinstance(value, RangeSweep):
        start, stop, step = float(value.start), float(value.stop), float(value.step or 1)
        return max(0, math.ceil((stop - start) / step)) if step else 0
    return sum(1 for _ in override.sweep_string_iterator())


def _check_sweep_size(params: dict, sweeps: list, limit: int, fraction: list[str] = ()) -> None:
    """The jobs a multirun expands to (the experiment's sweep, the command line's replacing its keys,
    halved by a designed sweep's ``fraction``, :mod:`mvsim.runner.design`) within ``max_jobs``."""
    sizes = {str(k).lstrip("+~"): len(str(v).split(",")) for k, v in params.items()}
    for o in sweeps:
        sizes[o.get_key_element().lstrip("+~")] = sweep_length(o)
    for key in fraction:
        if sizes.get(key.lstrip("+~")) != 2:
            raise ConfigError("hydra.sweeper.fraction", f"{key} must be swept over exactly two values (it is swept over {sizes.get(key, 0)})")
    jobs = 1
    for n in sizes.values():
        jobs *= max(n, 1)
    if fraction:
        jobs //= 2
    if limit and jobs > limit:
        raise ConfigError("max_jobs", f"the sweep expands to {jobs:g} jobs, more than max_jobs={limit} (set max_jobs=N to allow more)")


def _repository(config_path: str | None, cfg: DictConfig):
    """The config files Hydra will search: mvsim's (or --config-path), then hydra.searchpath."""
    from hydra._internal.config_repository import ConfigRepository
    from hydra._internal.utils import create_config_search_path

    search_path = create_config_search_path(f"file://{Path(config_path).resolve()}" if config_path else "pkg://mvsim.conf")
    for extra in OmegaConf.select(cfg, "hydra.searchpath") or []:
        search_path.append("command-line", str(extra))
    return ConfigRepository(config_search_path=search_path)


def _check_file(repository, path: str, depth: int) -> None:
    """Check one group option's file as written, and the files its defaults list names."""
    result = repository.load_config(path)
    if result is None or depth > 8:
        return
    check_tree(result.config)
    defaults = OmegaConf.to_container(result.config, resolve=False).get("defaults") or []
    for entry in defaults:
        if not isinstance(entry, dict):
            continue
        for group, option in entry.items():
            group = str(group).removeprefix("override").strip().lstrip("/")
            if isinstance(option, str) and group and not group.startswith("hydra/"):
                _check_file(repository, f"{group}/{option}", depth + 1)
