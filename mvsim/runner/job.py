"""One job of ``mvsim`` run in this process into a run directory: what :func:`mvsim.run` and each tuning trial do."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from mvsim.runner.configure import build_config, compose


def run_job(overrides: Sequence[str], run_dir: Path, watch=None) -> Path:
    """Compose and validate ``overrides`` (bad input raises :class:`mvsim.schema.ConfigError` before a
    directory is made), then run the job into ``run_dir`` with Hydra's ``.hydra`` files, as ``mvsim`` would."""
    from mvsim.runner.execute import execute
    from mvsim.runner.tasks import Progress

    overrides = list(overrides)
    cfg = compose(overrides)
    build_config(cfg)
    execute(cfg, Path(run_dir), None, False, on_claim=lambda d: _write_hydra_files(d, cfg, overrides), progress=Progress(watcher=watch))
    return Path(run_dir)


def _write_hydra_files(run_dir: Path, cfg, overrides: list[str]) -> None:
    """What Hydra writes for a command-line run and readers look for: ``.hydra/config.yaml``, ``overrides.yaml``."""
    hydra_dir = run_dir / ".hydra"
    hydra_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, hydra_dir / "config.yaml")
    (hydra_dir / "overrides.yaml").write_text(yaml.safe_dump(overrides))
