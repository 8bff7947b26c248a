"""From Hydra's composed DictConfig to the typed, validated :class:`mvsim.schema.Config`, and every config error as one line."""

from __future__ import annotations

import dataclasses
import enum
import functools
import re
import sys
import threading
from typing import Sequence

from hydra.core.config_store import ConfigStore
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from mvsim.runner.registry import register_configs
from mvsim.runner.validate import validate
from mvsim.schema import Config, ConfigError

# Hydra composes against the schemas: registered once this module, which every composition goes through, is imported.
register_configs()

TASK_NAMES = ("calibration", "episode", "pick_place", "preview", "stability")  # mvsim.runner.execute.TASKS runs each
# The schema as registered (ConfigStore keeps it as a DictConfig: building it again costs 0.1 s).
_SCHEMA = ConfigStore.instance().load("mvsim_schema.yaml").node


def build_config(cfg: DictConfig) -> Config:
    """The typed, validated config; raises :class:`ConfigError`."""
    unknown = _unknown_key(cfg, _SCHEMA)
    if unknown:
        raise ConfigError(unknown, "is not a config key")
    try:
        config = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as exc:
        raise _as_config_error(exc) from exc
    if config.task.name not in TASK_NAMES:
        raise ConfigError("task.name", f"must be one of {', '.join(TASK_NAMES)} (got {config.task.name!r})")
    validate(config, closed_loop=config.task.name != "preview")
    return config


def config_yaml(config: Config) -> str:
    """The typed config as YAML, the text ``OmegaConf.to_yaml(OmegaConf.structured(config))`` gives
    (enums by name, fields in order) without building an OmegaConf tree: 84 -> 13 ms a run here."""
    import yaml
    from omegaconf._utils import get_omega_conf_dumper

    def plain(value):
        if isinstance(value, enum.Enum):
            return value.name
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [plain(v) for v in value]
        return value

    return yaml.dump(plain(dataclasses.asdict(config)), Dumper=get_omega_conf_dumper(), default_flow_style=False, allow_unicode=True, sort_keys=False)


def _as_config_error(exc: OmegaConfBaseException, key: str | None = None) -> ConfigError:
    """The OmegaConf error as a one-line ConfigError on its full key (or ``key``)."""
    key = key or getattr(exc, "full_key", None) or "config"
    msg = getattr(exc, "msg", None) or str(exc)
    lines = msg.strip().splitlines() or [type(exc).__name__]
    return ConfigError(str(key), lines[0])


def _unknown_key(cfg: DictConfig, schema: DictConfig, prefix: str = "") -> str | None:
    """The first key of ``cfg`` the schema does not have (``+key=value`` adds them)."""
    for key in cfg.keys():
        full = f"{prefix}{key}"
        if key not in schema:
            return full
        child, ref = cfg._get_node(key), schema._get_node(key)
        if not (isinstance(child, DictConfig) and isinstance(ref, DictConfig)):
            continue
        if not _is_dict_field(ref):
            found = _unknown_key(child, ref, f"{full}.")
        else:
            # Dict[str, X] (controller presets): any key, but each value is an X with X's keys.
            element = ref._metadata.element_type
            found = None
            if dataclasses.is_dataclass(element):
                value_schema = OmegaConf.structured(element)
                for name in child.keys():
                    node = child._get_node(name)
                    found = found or (_unknown_key(node, value_schema, f"{full}.{name}.") if isinstance(node, DictConfig) else None)
        if found:
            return found
    return None


def _is_dict_field(node: DictConfig) -> bool:
    # Dict[...] fields (controller presets) take any keys; dataclass nodes do not.
    return node._metadata.object_type in (None, dict)


def _missing_option(exc: HydraException) -> str | None:
    """One line for a group option that does not exist (``task=foo``)."""
    text = str(exc)
    m = re.search(r"Could not find '([^']+)/([^']+)'", text)
    if not m:
        return None
    group, option = m.group(1), m.group(2)
    opts = re.search(r"Available options in '[^']+':\n((?:\t.*\n?)+)", text)
    names = [o.strip() for o in opts.group(1).splitlines()] if opts else []
    names = [n for n in names if n and n != "schema"]
    key = group.replace("/", ".")
    return f"{key}: no option {option!r} (choose from {', '.join(names)})"


def _one_line(exc: BaseException, argv: list[str] | None = None) -> str:
    """One line for an error of Hydra, OmegaConf or YAML: the key, or the file and line, first.

    ``argv``: the overrides given (the command line's arguments by default), where a parse error is looked for.
    """
    import yaml
    from hydra.errors import OverrideParseException

    if isinstance(exc, HydraException):
        missing = _missing_option(exc)
        if missing:
            return missing
    chain = [exc]
    while len(chain) < 8 and (chain[-1].__cause__ or chain[-1].__context__) is not None:
        chain.append(chain[-1].__cause__ or chain[-1].__context__)
    marked = next((e for e in chain if isinstance(e, yaml.MarkedYAMLError)), None)
    if marked is not None:
        # A config file that is not valid YAML: its path and line.
        mark = marked.problem_mark or marked.context_mark
        where = f"{mark.name}: line {mark.line + 1}: " if mark is not None else ""
        context = f" ({marked.context} at line {marked.context_mark.line + 1})" if marked.context and marked.context_mark else ""
        return f"{where}invalid YAML: {marked.problem or marked.context}{context}"
    inner = next((e for e in chain if isinstance(e, OmegaConfBaseException) and getattr(e, "full_key", None)), None)
    if inner is not None:
        text, key = str(exc), None
        # "Error merging override +a.b.c.d=v": OmegaConf may name only a part (c) of the key.
        m = re.match(r"Error merging override [+~]*([^=\s]+)=", text)
        if m:
            parts, tail = m.group(1).split("."), str(inner.full_key).split(".")
            ends = [i + len(tail) for i in range(len(parts) - len(tail) + 1) if parts[i : i + len(tail)] == tail]
            key = ".".join(parts[: ends[-1]]) if ends else None
        line = str(_as_config_error(inner, key))
        # "In 'experiment/bad': ... raised while composing config": the file it came from.
        m = re.match(r"In '([^']+)':", text)
        if m:
            option = m.group(1)
            hint = "; does the file lack '# @package _global_'?" if str(inner.full_key) == option.split("/")[0] else ""
            line += f" (in {option}.yaml{hint})"
        return line
    if isinstance(exc, OmegaConfBaseException):
        return str(_as_config_error(exc))
    parts = [p.strip() for p in str(exc).splitlines() if p.strip()]
    if isinstance(exc, OverrideParseException) and parts:
        # An override that does not parse, by its key: "Error parsing override 'k=v'", or the command
        # line's argument that holds the input the parser stopped at.
        m = re.match(r"Error parsing override '(.+)'$", parts[0])
        detail = parts[1] if m and len(parts) > 1 else parts[0]
        at = re.search(r"at input '(.+)'", parts[0])
        given = sys.argv[1:] if argv is None else argv
        arg = m.group(1) if m else next((a for a in given if at.group(1) in a), None) if at else None
        if arg and "=" in arg:
            return f"{arg.split('=', 1)[0].lstrip('+~')}: cannot parse {arg!r}: {detail}"
    return "; ".join(parts) or type(exc).__name__


_HYDRA = threading.Lock()  # Hydra's global state: one composition at a time (the app composes from worker threads)


def _hydra_compose(overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    with _HYDRA:
        register_configs()
        if GlobalHydra.instance().is_initialized():
            return hydra_compose(config_name="config", overrides=overrides)
        with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
            return hydra_compose(config_name="config", overrides=overrides)


@functools.lru_cache(maxsize=1)
def _groups() -> frozenset[str]:
    """Every config group of ``mvsim.conf`` (``camera``, ``controller/force``, ...), from its package data."""
    from importlib import resources

    root = resources.files("mvsim.conf")
    out: set[str] = set()

    def walk(node, prefix: str) -> None:
        for child in node.iterdir():
            if child.is_dir() and not child.name.startswith("_"):
                out.add(prefix + child.name)
                walk(child, prefix + child.name + "/")

    walk(root, "")
    return frozenset(out | {"hydra/launcher", "hydra/sweeper", "hydra/job_logging"})


@functools.lru_cache(maxsize=16)
def _composed_groups(choices: tuple[str, ...]):
    return _hydra_compose(list(choices))


def _split(overrides: list[str]):
    """(group choices, value overrides) when Hydra would apply the values after composing the groups; None otherwise."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    choices, values = [], []
    for o in parsed:
        key = o.key_or_group
        if o.is_sweep_override() or key.startswith("hydra") or o.package is not None:
            return None
        if key in _groups():
            choices.append(o.input_line)
        elif o.is_add() or o.is_delete() or o.is_force_add():
            return None
        else:
            values.append(o)
    return tuple(choices), values


def compose(overrides: Sequence[str] | None = None):
    """The app's config composed with ``overrides`` as ``mvsim`` would (a DictConfig, without ``hydra``).

    Composing the groups (``camera=microscope``, ``experiment=...``) is what takes
    Hydra 0.3 s; it is done once per choice of groups, and value overrides are
    applied to a copy the way Hydra applies them after composing (its own
    function), so that the Image Generation Simulator answers within 0.1 s.
    Anything else (``+key``, ``~key``, sweeps, ``hydra.*``) goes to Hydra whole.
    """
    import copy

    from hydra._internal.config_loader_impl import ConfigLoaderImpl

    overrides = list(overrides or [])
    split = _split(overrides)
    if split is None:
        return _hydra_compose(overrides)
    choices, values = split
    cfg = copy.deepcopy(_composed_groups(choices))
    # Hydra's own function, with its own messages: the command line's.
    ConfigLoaderImpl._apply_overrides_to_config(values, cfg)
    return cfg


def configure(overrides: Sequence[str] | None = None):
    """The typed, validated :class:`mvsim.schema.Config` of ``overrides``, as ``mvsim`` would run it.

    Raises
    ------
    mvsim.schema.ConfigError
        With the line ``mvsim`` prints after ``mvsim: error:``; ``key`` names the field.
    """
    import yaml
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    try:
        return build_config(compose(overrides))
    except ConfigError:
        raise
    except (HydraException, OmegaConfBaseException, yaml.YAMLError) as exc:
        key, sep, rule = _one_line(exc, list(overrides or [])).partition(": ")
        raise (ConfigError(key, rule) if sep else ConfigError("config", key)) from exc


def experiments() -> dict[str, str]:
    """The shipped experiment files (``mvsim -m experiment=NAME``): name -> what their header comment says."""
    from importlib import resources

    out = {}
    for f in sorted(resources.files("mvsim.conf").joinpath("experiment").iterdir(), key=lambda f: f.name):
        if f.name.endswith(".yaml"):
            about = []
            for line in f.read_text().splitlines():
                text = line[1:].strip()
                if not line.startswith("#") or text.startswith("mvsim "):
                    break  # the header ends at the first setting, or at the command that runs it
                if "@package" not in text:
                    about.append(text)
            out[f.name[:-5]] = " ".join(about)
    return out
