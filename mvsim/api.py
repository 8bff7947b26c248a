"""The Python API: run a task, load a run directory, report on runs.

>>> import mvsim
>>> run = mvsim.run(["stop_after=jaw_position"], out="outputs/api-example")
>>> run.completed, run.metrics["jaw_position"]["adjustment_time_s"]
>>> df = run.to_pandas()          # one column per state field, units in the names
>>> t, image = next(run.frames())
>>> same = mvsim.load("outputs/api-example")
>>> mvsim.report(["outputs/api-example"], "reports/api-example")

A run made here is an ordinary run directory (``.hydra/config.yaml``,
``status.json``, ``metrics.json``, ``state.mcap``, ``images.mcap``) that the
command-line tools read too, and the ``mvsim`` command runs through the same
:func:`mvsim.cli.execute`. Library code prints nothing: what a run has to say
goes to the ``mvsim`` logger, which the command line shows and writes to
``cli.log``.
"""

from __future__ import annotations

import datetime as _dt
import logging
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import pandas as pd
import yaml
from omegaconf import OmegaConf

from mvsim import fields, runs as runs_api
from mvsim.recorder import image_file, read_frames, read_state, state_file

log = logging.getLogger("mvsim")


@dataclass
class Run:
    """One run directory as the API sees it.

    Attributes
    ----------
    path : Path
        The run directory.
    status : str
        completed, failed, rejected, interrupted, error, lost, incomplete,
        broken or missing (see :mod:`mvsim.runs`).
    reason : str or None
        Why a run is not completed.
    metrics : dict or None
        ``metrics.json``: named metrics per stage, SI units or as their names say.
    config : mvsim.config.Config or None
        The typed config the run ran with.
    overrides : list of str
        The command-line overrides it was started with.
    """

    path: Path
    status: str
    reason: str | None = None
    metrics: dict | None = None
    config: Any = None
    overrides: list[str] = field(default_factory=list)

    @property
    def completed(self) -> bool:
        """The run finished and its task completed (every stage, for an episode)."""
        return self.status == "completed"

    def to_pandas(self, units: bool = True) -> pd.DataFrame:
        """The recorded state, one row per control period and one column per field.

        With ``units``, the columns are named ``field [unit]`` (``true.jaw_gap [m]``);
        :mod:`mvsim.fields` describes each. Empty for a run without ``state.mcap``.
        """
        path = state_file(self.path)
        if path is None:
            return pd.DataFrame()
        df = read_state(path)
        return df.rename(columns=fields.with_unit) if units else df

    def frames(self) -> Iterator[tuple[float, np.ndarray]]:
        """Yield (t in s, mono8 image) for every recorded frame (none without ``images.mcap``)."""
        path = image_file(self.path)
        if path is None:
            return
        for t, _, image in read_frames(path):
            yield t, image


def load(run_dir: str | Path) -> Run:
    """The run in ``run_dir`` (never raises for a broken or partial run: see ``status``)."""
    info = runs_api.inspect(Path(run_dir))
    return _from_info(info)


def _from_info(info: runs_api.RunInfo) -> Run:
    config = None
    if info.cfg is not None:
        from mvsim.cli import build_config
        from mvsim.config import ConfigError

        try:
            config = build_config(info.cfg)
        except ConfigError:
            config = None  # a rejected run: its reason says why
    return Run(info.path, info.status, info.reason, info.metrics, config, list(info.overrides))


def find(dirs: Sequence[str | Path]) -> list[Run]:
    """Every run at or below ``dirs`` (and every planned one that is missing)."""
    return [_from_info(i) for i in runs_api.find([Path(d) for d in dirs])]


def compose(overrides: Sequence[str] | None = None):
    """The app's config composed with ``overrides`` as ``mvsim`` would (a DictConfig, without ``hydra``)."""
    from hydra import compose as hydra_compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from mvsim.config import register_configs

    register_configs()
    if GlobalHydra.instance().is_initialized():
        return hydra_compose(config_name="config", overrides=list(overrides or []))
    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        return hydra_compose(config_name="config", overrides=list(overrides or []))


def default_run_dir(root: str | Path = "outputs") -> Path:
    """A fresh run directory name like the command line's: ``outputs/api/DATE/TIME-UID``."""
    now = _dt.datetime.now()
    return Path(root) / "api" / now.strftime("%Y-%m-%d") / f"{now.strftime('%H-%M-%S.%f')}-{secrets.token_hex(3)}"


def run(overrides: Sequence[str] | None = None, out: str | Path | None = None) -> Run:
    """Run one job of ``mvsim`` with ``overrides`` into ``out`` and return it.

    Parameters
    ----------
    overrides : list of str, optional
        Hydra overrides as on the command line (``["sample_hz=20", "camera=microscope"]``);
        one job: sweeps (``a=1,2``) belong to ``mvsim -m``.
    out : path, optional
        The run directory; a new one below ``outputs/api/`` by default.

    Returns
    -------
    Run
        ``completed`` is False for a run whose stage failed; bad input raises
        :class:`mvsim.config.ConfigError` before anything runs.
    """
    from mvsim import cli

    overrides = list(overrides or [])
    cfg = compose(overrides)
    cli.build_config(cfg)  # bad input raises here, before a directory is made
    run_dir = Path(out) if out is not None else default_run_dir()
    cli.execute(cfg, run_dir, None, False, on_claim=lambda d: _write_hydra_files(d, cfg, overrides))
    return load(run_dir)


def _write_hydra_files(run_dir: Path, cfg, overrides: list[str]) -> None:
    """What Hydra writes for a command-line run and readers look for: ``.hydra/config.yaml``, ``overrides.yaml``."""
    hydra_dir = run_dir / ".hydra"
    hydra_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, hydra_dir / "config.yaml")
    (hydra_dir / "overrides.yaml").write_text(yaml.safe_dump(overrides))


def report(run_dirs: Sequence[str | Path], out: str | Path) -> dict[str, Any]:
    """Build the report (``runs.csv``, ``index.html``, ``report.pdf``, tables as CSV) of ``run_dirs`` into ``out``.

    Returns a summary: the number of runs, of failed ones, and of rows per table.
    """
    from mvsim.reporting import build

    return build([Path(d) for d in run_dirs], Path(out))
