"""The ``mvsim`` console script: a Hydra app whose primary config is conf/config.yaml.

Objects are built here from the validated config and passed down; library
code never reads a DictConfig. A config that breaks a rule ends the program
with one line on stderr naming the key, and exit code 2.
"""

from __future__ import annotations

import io
import os
import re
import sys
from pathlib import Path
from typing import Callable

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from mvsim import preview, tasks
from mvsim.config import Config, ConfigError, register_configs
from mvsim.runio import write_text_atomic
from mvsim.validate import validate

EXIT_CONFIG = 2

# task.name -> job(config, run_dir)
TASKS: dict[str, Callable[[Config, Path], object]] = {
    "preview": preview.run,
    "episode": tasks.run_episode,
    "calibration": tasks.run_calibration,
    "stability": tasks.run_stability,
}

register_configs()
_SCHEMA = OmegaConf.structured(Config)


def build_config(cfg: DictConfig) -> Config:
    """The typed, validated config; raises :class:`ConfigError`."""
    unknown = _unknown_key(cfg, _SCHEMA)
    if unknown:
        raise ConfigError(unknown, "is not a config key")
    try:
        config = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as exc:
        raise _as_config_error(exc) from exc
    if config.task.name not in TASKS:
        raise ConfigError("task.name", f"must be one of {', '.join(sorted(TASKS))} (got {config.task.name!r})")
    validate(config, closed_loop=config.task.name != "preview")
    return config


def _as_config_error(exc: OmegaConfBaseException) -> ConfigError:
    key = getattr(exc, "full_key", None) or "config"
    msg = getattr(exc, "msg", None) or str(exc)
    return ConfigError(str(key), msg.strip().splitlines()[0])


@hydra.main(version_base="1.3", config_path="pkg://mvsim.conf", config_name="config")
def _app(cfg: DictConfig) -> None:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    try:
        config = build_config(cfg)
    except ConfigError as exc:
        # The run dir keeps the reason; it holds no result that looks finished.
        write_text_atomic(run_dir / "error.txt", f"{exc}\n")
        if HydraConfig.get().mode == RunMode.MULTIRUN:
            raise ConfigError(exc.key, f"{exc.rule} [job {HydraConfig.get().job.num}: {' '.join(HydraConfig.get().overrides.task)}]") from exc
        raise
    TASKS[config.task.name](config, run_dir)


def _unknown_key(cfg: DictConfig, schema: DictConfig, prefix: str = "") -> str | None:
    """The first key of ``cfg`` the schema does not have (``+key=value`` adds them)."""
    for key in cfg.keys():
        full = f"{prefix}{key}"
        if key not in schema:
            return full
        child, ref = cfg._get_node(key), schema._get_node(key)
        if isinstance(child, DictConfig) and isinstance(ref, DictConfig) and not _is_dict_field(ref):
            found = _unknown_key(child, ref, f"{full}.")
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


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, HydraException):
        missing = _missing_option(exc)
        if missing:
            return missing
    cause = exc.__cause__
    if isinstance(cause, OmegaConfBaseException) and getattr(cause, "full_key", None):
        return str(_as_config_error(cause))
    if isinstance(exc, OmegaConfBaseException):
        return str(_as_config_error(exc))
    parts = [p.strip() for p in str(exc).splitlines() if p.strip()]
    return "; ".join(parts)


class _WithoutJobErrorBanner(io.TextIOBase):
    """stderr minus Hydra's "Error executing job" banner, which mvsim replaces by one line."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        if text.startswith("Error executing job with overrides:"):
            return len(text)
        return self._stream.write(text)

    def flush(self) -> None:
        self._stream.flush()


def main() -> None:
    """Entry point of the ``mvsim`` command."""
    # Let exceptions reach this function instead of Hydra's multi-line report.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    stderr = sys.stderr
    sys.stderr = _WithoutJobErrorBanner(stderr)
    try:
        _app()
    except ConfigError as exc:
        print(f"mvsim: error: {exc}", file=stderr)
        sys.exit(EXIT_CONFIG)
    except (HydraException, OmegaConfBaseException) as exc:
        print(f"mvsim: error: {_one_line(exc)}", file=stderr)
        sys.exit(EXIT_CONFIG)
    finally:
        sys.stderr = stderr


if __name__ == "__main__":
    main()
