"""Every job of a submitted sweep accounted for: its result, or one line saying why there is none (:func:`collect`).

A job that ends without a result is reported (``FAILED``), recorded as ``lost``
in its run directory and returned as a :class:`FailedJob`; a job whose
scheduler state stays ``UNKNOWN`` for ``lost_after`` seconds, and whose run
directory does not show it running, is reported ``LOST`` and no longer waited for."""

from __future__ import annotations

import contextlib
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence, TextIO

from hydra.core.utils import JobReturn, JobStatus
from omegaconf import OmegaConf

from mvsim.data import rundir
from mvsim.data.runio import read_json
from mvsim.runner import sweep

# Polling period, s: short at first (a short sweep ends promptly), at most POLL_MAX.
POLL_MIN, POLL_MAX = 0.5, 5.0

UNKNOWN = "UNKNOWN"


# -- what a job that ended without a result returns ---------------------------------------------
@dataclass
class FailedJob(JobReturn):
    """A job that ended without a result: status FAILED, ``return_value`` None.

    Hydra's ``JobReturn.return_value`` raises for a failed job, and the basic
    sweeper reads it for every job; the failure has been reported (one line)
    and recorded in the run directory already, so reading it here does not raise.
    """

    reason: str | None = None
    job_id: str | None = None

    @property  # type: ignore[override]
    def return_value(self) -> Any:
        return None

    @return_value.setter
    def return_value(self, value: Any) -> None:
        self._return_value = value


# -- collecting a sweep's jobs --------------------------------------------------------------------
@dataclass
class _Watch:
    job: Any  # a submitit Job
    num: int
    overrides: list[str]
    run_dir: Path | None
    unknown_since: float | None = None
    done_since: float | None = None


def _last_line(text: str) -> str:
    lines = [line.strip() for line in str(text).splitlines() if line.strip()]
    return lines[-1] if lines else ""


def _exception_line(exc: BaseException) -> str:
    text = _last_line(str(exc))
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _remote_error_line(exc: BaseException) -> str:
    """The last line of the traceback in submitit's FailedJobError ("...with trace:\n---\n<trace>\n---\nYou can check...")."""
    trace = str(exc).split("with trace:", 1)[-1].split("You can check full logs", 1)[0]
    lines = [line.strip() for line in trace.splitlines() if line.strip().strip("-")]
    return lines[-1] if lines else _exception_line(exc)


def _state(job: Any) -> str:
    try:
        return str(job.state)
    except Exception:  # noqa: BLE001 - a state that cannot be read is unknown
        return UNKNOWN


def _no_result(state: str) -> str:
    # A local job whose process was killed ends FINISHED (its controller exited normally).
    hint = "; killed?" if state.upper() in ("FINISHED", "COMPLETED") else ""
    return f"ended without a result (state {state}{hint})"


def _has_result(job: Any) -> bool:
    try:
        return all(job.task(k).paths.result_pickle.exists() for k in range(job.num_tasks))
    except Exception:  # noqa: BLE001
        return False


def _alive(run_dir: Path | None) -> bool:
    """Whether the run directory shows its job running (a live pid here, or a run on another host)."""
    return run_dir is not None and rundir.live_owner(rundir.read_status(run_dir)) is not None


def _outcome(w: _Watch) -> tuple[JobReturn | None, str | None]:
    """The job's JobReturn, or (None, the one-line reason it has none)."""
    try:
        result = w.job.results()[0]
    except Exception as exc:  # noqa: BLE001 - submitit's errors carry the remote traceback
        from submitit.core.utils import FailedJobError, UncompletedJobError

        if isinstance(exc, FailedJobError):
            return None, _remote_error_line(exc)
        if isinstance(exc, UncompletedJobError):
            return None, _no_result(_state(w.job))
        return None, f"its result cannot be read: {_exception_line(exc)}"
    if isinstance(result, JobReturn) and result.status == JobStatus.FAILED:
        return None, _exception_line(result._return_value) if isinstance(result._return_value, BaseException) else "failed"
    return result, None


def collect(
    jobs: Sequence[Any],
    nums: Sequence[int],
    overrides: Sequence[Sequence[str]],
    run_dirs: Sequence[Path | None],
    lost_after: float,
    result_grace: float = 2.0,
    stderr: TextIO | None = None,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> list[JobReturn]:
    """Wait for every job and return one JobReturn per job, in order; never raises for a job.

    A job is done when it has a result or its scheduler says it ended; one
    that ended without a result gets ``result_grace`` s for the result file
    to appear (a slow shared file system) before it counts as failed. A job
    whose state stays ``UNKNOWN`` for ``lost_after`` s (checked once more
    with a forced scheduler query) is lost, unless its run directory shows it
    running. Each failed or lost job is one line on ``stderr``, is recorded
    with :func:`mvsim.data.rundir.mark_lost` and returns a :class:`FailedJob`.
    """
    watches = [_Watch(j, n, list(o), d) for j, n, o, d in zip(jobs, nums, overrides, run_dirs, strict=True)]
    out: list[JobReturn | None] = [None] * len(watches)

    def give_up(i: int, word: str, reason: str) -> None:
        w = watches[i]
        job_id = str(getattr(w.job, "job_id", "?"))
        print(f"mvsim: job {w.num} ({job_id}) {word}: {reason}", file=stderr or sys.stderr, flush=True)
        sweep.session["reported"].add(w.num)  # the end-of-sweep report names it no more
        if w.run_dir is not None:
            try:
                rundir.mark_lost(w.run_dir, f"submitit job {job_id}: {reason}", w.num)
            except OSError as exc:
                print(f"mvsim: job {w.num}: cannot record it in {w.run_dir}: {exc.strerror or exc}", file=stderr or sys.stderr, flush=True)
        out[i] = FailedJob(overrides=w.overrides, working_dir=str(w.run_dir) if w.run_dir else None, status=JobStatus.FAILED, reason=reason, job_id=job_id)

    delay = POLL_MIN
    while True:
        for i, w in enumerate(watches):
            if out[i] is not None:
                continue
            now = clock()
            if _has_result(w.job):
                result, reason = _outcome(w)
                if result is not None:
                    out[i] = result
                else:
                    give_up(i, "FAILED", reason)
                continue
            try:
                done = bool(w.job.done())
            except Exception:  # noqa: BLE001
                done = False
            state = _state(w.job)
            if done:
                w.done_since = now if w.done_since is None else w.done_since
                if now - w.done_since >= result_grace:
                    give_up(i, "FAILED", _no_result(state))
                continue
            if state.upper() != UNKNOWN:
                w.unknown_since = None
                continue
            if w.unknown_since is None:
                w.unknown_since = now
            elif now - w.unknown_since >= lost_after:
                try:
                    done = bool(w.job.done(force_check=True))
                except Exception:  # noqa: BLE001
                    done = False
                if done or _state(w.job).upper() != UNKNOWN:
                    w.unknown_since = None  # the scheduler knows it after all: next round
                elif _alive(w.run_dir):
                    w.unknown_since = now  # it is running, whatever the scheduler says
                else:
                    give_up(i, "LOST", f"scheduler state {UNKNOWN} for {lost_after:g} s; no longer waited for")
        if all(r is not None for r in out):
            return out  # type: ignore[return-value]
        sleep(delay)
        delay = min(POLL_MAX, delay * 1.5)


# -- the launchers --------------------------------------------------------------------------------
def run_dirs(config: Any, nums: Sequence[int]) -> list[Path | None]:
    """Each job's run directory: from the sweep's manifest.json, else ``<sweep dir>/<num>`` for the default subdir."""
    sweep_dir = Path(str(config.hydra.sweep.dir))
    manifest, _ = read_json(sweep_dir / sweep.MANIFEST)
    planned = {}
    if isinstance(manifest, dict) and isinstance(manifest.get("jobs"), list):
        planned = {j.get("num"): j for j in manifest["jobs"] if isinstance(j, dict)}
    default_subdir = OmegaConf.to_container(config.hydra.sweep, resolve=False).get("subdir") == sweep.DEFAULT_SUBDIR
    dirs: list[Path | None] = []
    for num in nums:
        if num in planned:
            d = planned[num].get("dir")
            dirs.append(sweep_dir / d if d else None)
        else:
            dirs.append(sweep_dir / str(num) if default_subdir else None)
    return dirs


@contextlib.contextmanager
def _stderr_to(path: Path) -> Iterator[None]:
    """Point file descriptor 2 at ``path`` while processes started in the block inherit it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    sys.stderr.flush()
    saved = os.dup(2)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    try:
        os.dup2(fd, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(fd)


def map_array(executor: Any, fn: Callable[..., Any], *iterables: Sequence[Any], controller_log: Path | None = None) -> list[Any]:
    """``executor.map_array(fn, *iterables)``; with ``controller_log``, the processes it starts write their stderr there.

    A local job's controller process inherits the sweep's stderr and prints a
    Python traceback there when the job is cancelled (``job.cancel()`` sends it
    SIGINT); the job's own output goes to its submitit log files either way.
    """
    if controller_log is None:
        return executor.map_array(fn, *iterables)
    with _stderr_to(controller_log):
        return executor.map_array(fn, *iterables)
