"""One job from its config to its run directory: claim it, run the task, record how it ended; the console's progress bar and headlines."""

from __future__ import annotations

import contextlib
import logging
import sys
import traceback
from pathlib import Path
from typing import Callable, Iterator

from omegaconf import DictConfig

from mvsim.data import interrupt, rundir
from mvsim.data.rundir import Status
from mvsim.data.runio import write_json_atomic, write_text_atomic
from mvsim.runner import preview, sweep, tasks
from mvsim.runner.configure import build_config
from mvsim.schema import Config, ConfigError
from mvsim.schema.cmdline import EXIT_FAILED, EXIT_OK, os_error
from mvsim.schema.cmdline import EXIT_INPUT as EXIT_CONFIG

log = logging.getLogger("mvsim")

# task.name -> job(config, run_dir) -> metrics
TASKS: dict[str, Callable[[Config, Path], dict]] = {
    "preview": lambda cfg, out, progress: preview.run(cfg, out),
    "episode": tasks.run_episode,
    "pick_place": tasks.run_episode,  # the episode with the transport (mvsim.control.transport)
    "calibration": tasks.run_calibration,
    "stability": tasks.run_stability,
}


class RunFailed(RuntimeError):
    """A run that started could not finish (I/O error, internal error): exit 1."""


def execute(cfg: DictConfig, run_dir: Path, job: int | None, multirun: bool, on_claim: Callable[[Path], None] | None = None, progress: tasks.Progress | None = None) -> None:
    """Claim ``run_dir``, run the task, and leave status.json saying how it ended.

    What the run says goes to the ``mvsim`` logger; a sweep's job prefixes it with its number.
    ``on_claim(run_dir)`` runs once the directory is this run's (the API writes ``.hydra/`` there).
    ``progress`` follows the run (a new one by default; the app passes one with a watcher).
    """
    tag = _JobTag(job) if multirun else None
    if tag is not None:
        log.addFilter(tag)
    try:
        with _console_headlines() if multirun else contextlib.nullcontext():
            _execute(cfg, Path(run_dir), job, multirun, on_claim, progress or tasks.Progress())
    finally:
        if tag is not None:
            log.removeFilter(tag)


class _JobTag(logging.Filter):
    """Names a sweep's job on each line it logs: parallel jobs' lines interleave."""

    def __init__(self, job: int):
        super().__init__()
        self.prefix = f"[job {job}] "

    def filter(self, record: logging.LogRecord) -> bool:
        record.msg = "\n".join(self.prefix + line for line in record.getMessage().splitlines() or [""])
        record.args = None
        record.job_prefix = self.prefix
        return True


class _Headlines(logging.Formatter):
    """A sweep's console: a job's metrics table as its one-line headline (the table stays in its cli.log)."""

    def __init__(self, inner: logging.Formatter | None):
        super().__init__()
        self.inner = inner or logging.Formatter("%(message)s")

    def format(self, record: logging.LogRecord) -> str:
        headline = getattr(record, "headline", None)
        if headline is not None:
            return f"{getattr(record, 'job_prefix', '')}{headline}"
        return self.inner.format(record)


@contextlib.contextmanager
def _console_headlines() -> Iterator[None]:
    consoles = [h for h in logging.getLogger().handlers if type(h) is logging.StreamHandler]
    kept = [h.formatter for h in consoles]
    for h in consoles:
        h.setFormatter(_Headlines(h.formatter))
    try:
        yield
    finally:
        for h, f in zip(consoles, kept):
            h.setFormatter(f)


def _progress_bar(tracker: tasks.Progress):
    """A progress bar on a terminal, from 2 s into the run: simulated time and the current stage."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=None, delay=2.0, file=sys.stderr, unit=" periods", bar_format="{desc} | {n_fmt}{unit} | {elapsed} [{rate_fmt}]", leave=False)

    phase = {"calibrating": False}

    def listen(t: float, stage: str) -> None:
        calibrating = stage.startswith("calibration: ")
        if phase["calibrating"] and not calibrating:
            bar.reset()  # the episode's own periods from here: the calibration's are not its
        phase["calibrating"] = calibrating
        bar.set_description_str(f"mvsim: {stage}, t = {t:.2f} s", refresh=False)
        bar.update(1)

    tracker.listener = listen
    return bar


def _execute(cfg: DictConfig, run_dir: Path, job: int | None, multirun: bool, on_claim: Callable[[Path], None] | None, tracker: tasks.Progress) -> None:
    digest = rundir.config_digest(sweep.task_config(cfg))
    claim = sweep.session["claims"].pop(str(run_dir.resolve()), None)
    if claim is None:
        claim = rundir.claim(run_dir, digest, bool(cfg.get("overwrite")), bool(cfg.get("resume")), key="hydra.sweep.dir" if multirun else "hydra.run.dir", job=job)
    if claim.skip:
        log.info(f"{run_dir}: a finished run with the same config is kept (resume=true)")
        return
    if on_claim is not None:
        on_claim(run_dir)
    log.info(f"run directory: {run_dir}")
    bar = None if multirun else _progress_bar(tracker)
    if bar is None:
        _run_task(cfg, run_dir, job, digest, tracker)
        return
    from tqdm.contrib.logging import logging_redirect_tqdm

    # Lines logged while the bar shows go above it, not onto its line.
    try:
        with logging_redirect_tqdm(loggers=[logging.getLogger()]):
            _run_task(cfg, run_dir, job, digest, tracker)
    finally:
        bar.close()


def _run_task(cfg: DictConfig, run_dir: Path, job: int | None, digest: str, tracker: tasks.Progress) -> None:
    with interrupt.handled():
        try:
            try:
                config = build_config(cfg)
                result = TASKS[config.task.name](config, run_dir, tracker)
            except ConfigError as exc:
                # The run dir keeps the reason; it holds no result that looks finished.
                write_text_atomic(run_dir / "error.txt", f"{exc}\n")
                rundir.finish(run_dir, Status.rejected, digest, job, EXIT_CONFIG, str(exc))
                raise
            except interrupt.Interrupted as exc:
                reason = f"{exc} at t = {tracker.t:.3f} s" if tracker.t is not None else str(exc)
                write_json_atomic(run_dir / "metrics.json", {"completed": False, "failed_stage": tracker.phase or tracker.stage, "failure": reason})
                rundir.finish(run_dir, Status.interrupted, digest, job, exc.exit_code, reason, tracker.t)
                raise
            except OSError as exc:
                reason = os_error(exc)
                _finish_quietly(run_dir, Status.error, digest, job, reason, tracker.t)
                raise RunFailed(reason) from None
            except Exception as exc:
                (run_dir / "traceback.txt").write_text(traceback.format_exc())
                # submitit raises inside the job when the scheduler timed it out: the cluster's word, not a bug.
                kind = "cluster" if type(exc).__module__.startswith("submitit") else "internal error"
                reason = f"{kind}: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''} (traceback in {run_dir / 'traceback.txt'})"
                _finish_quietly(run_dir, Status.error, digest, job, reason, tracker.t)
                raise RunFailed(reason) from None
        except OSError as exc:
            # Recording the end failed too (a full disk): the status stays "running" with a dead pid.
            raise RunFailed(os_error(exc)) from None
    completed = bool(result.get("completed", True))
    reason = None if completed else result.get("failure")
    rundir.finish(run_dir, Status.completed if completed else Status.failed, digest, job, EXIT_OK if completed else EXIT_FAILED, reason, tracker.t)


def _finish_quietly(run_dir: Path, status: Status, digest: str, job: int | None, reason: str, t: float | None) -> None:
    """Record the run's end where the disk still allows; the caller reports the reason either way."""
    with contextlib.suppress(OSError):
        rundir.finish(run_dir, status, digest, job, EXIT_FAILED, reason, t)
