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
import functools
import logging
import secrets
import threading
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


    def recording(self):
        """The frames with the state beside each (:class:`mvsim.playback.Recording`): frame N, or all in order."""
        from mvsim.playback import Recording

        return Recording(self.path)

    @property
    def calibration(self):
        """The run's ``calibration.json`` (:class:`mvsim.vbfm.Calibration`), or None."""
        from mvsim import vbfm

        path = self.path / "calibration.json"
        return vbfm.load(path) if path.is_file() else None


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


_HYDRA = threading.Lock()  # Hydra's global state: one composition at a time (the app composes from worker threads)


def _hydra_compose(overrides: list[str]):
    from hydra import compose as hydra_compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from mvsim.config import register_configs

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
    """The typed, validated :class:`mvsim.config.Config` of ``overrides``, as ``mvsim`` would run it.

    Raises
    ------
    mvsim.config.ConfigError
        With the line ``mvsim`` prints after ``mvsim: error:``; ``key`` names the field.
    """
    import yaml
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    from mvsim import cli
    from mvsim.config import ConfigError

    try:
        return cli.build_config(compose(overrides))
    except ConfigError:
        raise
    except (HydraException, OmegaConfBaseException, yaml.YAMLError) as exc:
        key, sep, rule = cli._one_line(exc, list(overrides or [])).partition(": ")
        raise (ConfigError(key, rule) if sep else ConfigError("config", key)) from exc


def default_run_dir(root: str | Path = "outputs", kind: str = "api") -> Path:
    """A fresh run directory name like the command line's: ``outputs/KIND/DATE/TIME-UID``."""
    now = _dt.datetime.now()
    return Path(root) / kind / now.strftime("%Y-%m-%d") / f"{now.strftime('%H-%M-%S.%f')}-{secrets.token_hex(3)}"


def generate_images(overrides: Sequence[str] | None = None):
    """The Image Generation Simulator's views and resolutions (:class:`mvsim.preview.Preview`) of ``overrides``.

    Validated as ``mvsim task=preview`` validates: bad input raises :class:`mvsim.config.ConfigError`.
    """
    from mvsim import preview as preview_task

    return preview_task.compute(configure(["task=preview", *(overrides or [])]))


def gains(config, stage: str):
    """The gains (:class:`mvsim.config.PIDGains`) the ``stage`` controller of ``config`` runs with: its presets at ``config.sample_hz``, then its overrides."""
    from mvsim.controllers import gains_for

    return gains_for(getattr(config.controller, stage), config.sample_hz)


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


def run(overrides: Sequence[str] | None = None, out: str | Path | None = None, watch=None) -> Run:
    """Run one job of ``mvsim`` with ``overrides`` into ``out`` and return it.

    Parameters
    ----------
    overrides : list of str, optional
        Hydra overrides as on the command line (``["sample_hz=20", "camera=microscope"]``);
        one job: sweeps (``a=1,2``) belong to ``mvsim -m``.
    out : path, optional
        The run directory; a new one below ``outputs/api/`` by default.
    watch : callable, optional
        ``watch(frame, record, phase)`` after each control period is measured: the
        frame, the state record written for it, and ``"calibration"`` while an
        episode calibrates first (None after). It cannot change the run.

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
    from mvsim.tasks import Progress

    cli.execute(cfg, run_dir, None, False, on_claim=lambda d: _write_hydra_files(d, cfg, overrides), progress=Progress(watcher=watch))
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
