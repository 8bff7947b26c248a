"""Run directories and sweeps: who owns a directory, what a sweep planned, how it ended.

:class:`RunDirectories` is the Hydra callback that mvsim's primary config
installs. For a single run it claims the run directory before Hydra writes
``.hydra/`` into it; for a sweep it refuses a sweep directory that holds a
previous sweep (unless ``overwrite`` or ``resume``) and writes
``manifest.json``, every planned job with its overrides and directory, before
any job starts. In a worker process it starts the parent watch.
"""

from __future__ import annotations

import copy
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict

from mvsim.data import interrupt, rundir
from mvsim.data.runio import read_json, write_json_atomic
from mvsim.runner import composition

MANIFEST = "manifest.json"
BASIC_SWEEPER = "hydra._internal.core_plugins.basic_sweeper.BasicSweeper"
DEFAULT_SUBDIR = "${hydra.job.num}"

# Set in the process that runs the command, read by mvsim.runner.cli.main after Hydra returns.
# "reported": job numbers a launcher has already named on stderr (once a job, issue #8).
session: dict[str, Any] = {"claims": {}, "run_dir": None, "sweep_dir": None, "reported": set()}


def task_config(cfg: DictConfig) -> dict:
    """The resolved task config of a composed config (without its ``hydra`` node), as plain data."""
    cfg = copy.deepcopy(cfg)
    with open_dict(cfg):
        cfg.pop("hydra", None)
    return OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)


def planned_jobs(config: DictConfig) -> list[list[str]] | None:
    """Every job's overrides, as Hydra's basic sweeper or mvsim's designed one will expand them; None for other sweepers."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from mvsim.runner import design

    target = OmegaConf.select(config, "hydra.sweeper._target_")
    if target not in (BASIC_SWEEPER, design.PLUGIN_TARGET):
        return None
    params = OmegaConf.select(config, "hydra.sweeper.params") or {}
    arguments = [f"{k}={v}" for k, v in params.items()] + list(config.hydra.overrides.task)
    overrides = OverridesParser.create().parse_overrides(arguments)
    if target == design.PLUGIN_TARGET:
        return design.design_jobs(overrides, list(OmegaConf.select(config, "hydra.sweeper.fraction") or []))
    return [list(job) for batch in BasicSweeper.split_arguments(overrides, None) for job in batch]


def write_manifest(sweep_dir: Path, config: DictConfig, jobs: list[list[str]] | None) -> None:
    default_subdir = OmegaConf.to_container(config.hydra.sweep, resolve=False).get("subdir") == DEFAULT_SUBDIR
    entries = None if jobs is None else [{"num": i, "overrides": job, "dir": str(i) if default_subdir else None} for i, job in enumerate(jobs)]
    write_json_atomic(sweep_dir / MANIFEST, {
        "sweep_dir": str(sweep_dir),
        "created_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "pid": os.getpid(),
        "launcher": OmegaConf.select(config, "hydra.launcher._target_"),
        "overrides": list(config.hydra.overrides.task),
        "jobs": entries,
    })


def _flag(config: DictConfig, key: str) -> bool:
    return bool(OmegaConf.select(config, key, default=False))


class Abort(BaseException):
    """Carries an error out of a Hydra callback: Hydra turns an Exception there into a warning and goes on."""

    def __init__(self, error: Exception):
        super().__init__(error)
        self.error = error


def _aborting(method):
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except (rundir.RunDirError, OSError) as exc:
            raise Abort(exc) from None

    wrapper.__name__, wrapper.__doc__ = method.__name__, method.__doc__
    return wrapper


class RunDirectories(Callback):
    """Claims run directories and writes sweep manifests (see the module docstring)."""

    def __init__(self) -> None:
        self.parent_pid: int | None = None

    @_aborting
    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        run_dir = Path(str(config.hydra.run.dir))
        session["run_dir"] = run_dir
        digest = rundir.config_digest(task_config(config))
        claim = rundir.claim(run_dir, digest, _flag(config, "overwrite"), _flag(config, "resume"))
        session["claims"][str(run_dir.resolve())] = claim

    @_aborting
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self.parent_pid = os.getpid()
        sweep_dir = Path(str(config.hydra.sweep.dir))
        session["sweep_dir"] = sweep_dir
        sweep_dir.mkdir(parents=True, exist_ok=True)
        previous, _ = read_json(sweep_dir / MANIFEST)
        owner = rundir.live_owner({"status": "running", "pid": previous.get("pid"), "host": None}) if isinstance(previous, dict) else None
        if owner is not None:
            raise rundir.RunDirError("hydra.sweep.dir", f"{sweep_dir} is in use by a running sweep (pid {owner})")
        earlier = (sweep_dir / MANIFEST).exists() or any(sweep_dir.glob("*/.hydra"))
        if earlier:
            if _flag(config, "overwrite"):
                rundir.remove_sweep_runs(sweep_dir)
            elif not _flag(config, "resume"):
                raise rundir.RunDirError("hydra.sweep.dir", f"{sweep_dir} already holds a sweep; pass overwrite=true to replace it or resume=true to keep its finished runs")
        write_manifest(sweep_dir, config, planned_jobs(config))
        # Hydra composes every job twice (its sweeper checks them all before the first starts): the
        # rest of the multirun composes with the loader that keeps what repeats between jobs.
        composition.install()

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        # A job in a process of its own (joblib, submitit) is useless once the sweep that
        # collects it has gone; a job in the sweep's own process (n_jobs=1) has no such parent.
        if self.parent_pid is not None and os.getpid() != self.parent_pid:
            interrupt.watch_parent(os.getppid())


# -- how a sweep ended ----------------------------------------------------------------------------
@dataclass
class JobOutcome:
    num: int
    overrides: list[str]
    run_dir: Path | None
    status: str  # a rundir.Status value, or "missing" (planned, never started or lost)
    exit_code: int
    reason: str | None


def job_outcomes(sweep_dir: Path) -> list[JobOutcome] | None:
    """Each planned job of the sweep in ``sweep_dir`` and how it ended; None without a job plan."""
    manifest, _ = read_json(Path(sweep_dir) / MANIFEST)
    if not isinstance(manifest, dict) or not isinstance(manifest.get("jobs"), list):
        return None
    out = []
    for job in manifest["jobs"]:
        d = Path(sweep_dir) / job["dir"] if job.get("dir") else None
        status = rundir.read_status(d) if d is not None else None
        if status is None:
            out.append(JobOutcome(job["num"], job["overrides"], d, "missing", 1, "planned but never started, or lost"))
            continue
        state = status.get("status")
        if state == rundir.Status.running.value:
            reason = "still running" if rundir.live_owner(status) else f"stopped without a trace at t = {status.get('t_reached_s')} s (killed?)"
            out.append(JobOutcome(job["num"], job["overrides"], d, state, 1, reason))
            continue
        out.append(JobOutcome(job["num"], job["overrides"], d, state, int(status.get("exit_code") or 0), status.get("reason")))
    return out


def mark_interrupted(sweep_dir: Path, reason: str, wait: float = 3.0) -> None:
    """After the sweep itself was interrupted: jobs whose process is gone without a final status were interrupted too.

    Waits up to ``wait`` s for workers that got the signal as well to record their own end.
    """
    deadline = time.monotonic() + wait
    while True:
        running = [o for o in job_outcomes(sweep_dir) or [] if o.status == rundir.Status.running.value and o.run_dir is not None]
        orphans = [o for o in running if rundir.live_owner(rundir.read_status(o.run_dir)) is None]
        if len(orphans) == len(running) or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    for o in orphans:
        status = rundir.read_status(o.run_dir) or {}
        t = status.get("t_reached_s")
        rundir.finish(o.run_dir, rundir.Status.interrupted, status.get("config_sha256"), o.num, 128 + 15, f"the sweep was {reason}", t)


def summary(outcomes: list[JobOutcome]) -> tuple[str, int]:
    """(``12 completed, 1 failed: job 7 (...)``, the sweep's exit code)."""
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o.status] = counts.get(o.status, 0) + 1
    order = ["completed"] + sorted(k for k in counts if k != "completed")
    text = ", ".join(f"{counts[k]} {k}" for k in order if counts.get(k))
    bad = [o for o in outcomes if o.status != rundir.Status.completed.value]
    if bad:
        text += ": " + ", ".join(f"job {o.num} ({o.reason})" for o in bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")
    # A job stopped by a signal failed the sweep (1); 130/143 are for the sweep's own interruption.
    return text or "no jobs", max([1 if o.exit_code >= 128 else o.exit_code for o in outcomes], default=0)
