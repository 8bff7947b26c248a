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
:func:`mvsim.runner.execute.execute`. Library code prints nothing: what a run has to say
goes to the ``mvsim`` logger, which the command line shows and writes to
``cli.log``.
"""

from __future__ import annotations

import datetime as _dt
import logging
import secrets
from pathlib import Path
from typing import Any, Sequence

from mvsim.runner.configure import compose, configure, experiments
from mvsim.runner.results import Run, find, load

__all__ = ["Run", "compose", "configure", "default_run_dir", "experiments", "find", "gains", "generate_images", "load", "report", "run"]

log = logging.getLogger("mvsim")


def default_run_dir(root: str | Path = "outputs", kind: str = "api") -> Path:
    """A fresh run directory name like the command line's: ``outputs/KIND/DATE/TIME-UID``."""
    now = _dt.datetime.now()
    return Path(root) / kind / now.strftime("%Y-%m-%d") / f"{now.strftime('%H-%M-%S.%f')}-{secrets.token_hex(3)}"


def generate_images(overrides: Sequence[str] | None = None):
    """The Image Generation Simulator's views and resolutions (:class:`mvsim.runner.preview.Preview`) of ``overrides``.

    Validated as ``mvsim task=preview`` validates: bad input raises :class:`mvsim.schema.ConfigError`.
    """
    from mvsim.runner import preview as preview_task

    return preview_task.compute(configure(["task=preview", *(overrides or [])]))


def gains(config, stage: str):
    """The gains (:class:`mvsim.schema.PIDGains`) the ``stage`` controller of ``config`` runs with: its presets at ``config.sample_hz``, then its overrides."""
    from mvsim.control.controllers import gains_for

    return gains_for(getattr(config.controller, stage), config.sample_hz)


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
        :class:`mvsim.schema.ConfigError` before anything runs.
    """
    from mvsim.runner.job import run_job

    run_dir = Path(out) if out is not None else default_run_dir()
    run_job(list(overrides or []), run_dir, watch)
    return load(run_dir)


def report(run_dirs: Sequence[str | Path], out: str | Path) -> dict[str, Any]:
    """Build the report (``runs.csv``, ``index.html``, ``report.pdf``, tables as CSV) of ``run_dirs`` into ``out``.

    Returns a summary: the number of runs, of failed ones, and of rows per table.
    """
    from mvsim.reporting import build

    return build([Path(d) for d in run_dirs], Path(out))
