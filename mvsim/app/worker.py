"""Runs and sweeps started from the app, each in a process of its own.

A run is :func:`mvsim.run` in a spawned process: the page's event loop stays
free (the simulation holds the GIL for most of a period), Cancel is SIGTERM,
which the run records as ``interrupted`` exactly as on the command line, and
the run directory is an ordinary one. Two browser tabs start two processes
with two directories; nothing is shared but the disk.

The run's watcher sends the page what it shows: every stage change, and the
latest period at most every :data:`LIVE_INTERVAL` s of wall time. The wall
clock only paces the display; the run never sees it.
"""

from __future__ import annotations

import contextlib
import io
import logging
import multiprocessing as mp
import os
import queue as queue_mod
import signal
import sys
import threading
import time
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import cv2
import numpy as np

LIVE_INTERVAL = 0.1  # s between live frames sent to the page (up to 10 a second: the page polls as often)
LIVE_WIDTH = 500  # px, width of a live frame as sent to the page
_CONTEXT = mp.get_context("spawn")  # a fork would copy the web server's threads and sockets


@dataclass
class Live:
    """What a page shows of a running job (the latest message of each kind)."""

    t: float | None = None  # s, simulated time of the latest period
    stage: str | None = None
    phase: str | None = None  # "calibration" while an episode calibrates first
    measured_force: float | None = None  # N
    true_force: float | None = None  # N
    jpeg: bytes | None = None  # the latest live frame, LIVE_WIDTH wide
    stages: list[str] = field(default_factory=list)  # episode stages entered, in order (not the calibration's)
    log: list[str] = field(default_factory=list)
    end: dict[str, Any] | None = None  # {"status", "reason", "run_dir"} once the job has ended


def _number(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) else None


def _jpeg(frame: np.ndarray) -> bytes:
    h, w = frame.shape[:2]
    small = cv2.resize(frame, (LIVE_WIDTH, int(round(h * LIVE_WIDTH / w))), interpolation=cv2.INTER_AREA)
    return cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, 85])[1].tobytes()


class _ToQueue(logging.Handler):
    def __init__(self, q):
        super().__init__(logging.INFO)
        self.q = q

    def emit(self, record: logging.LogRecord) -> None:
        self.q.put(("log", record.getMessage()))


class _Tee(io.TextIOBase):
    """Writes to two streams: the server's log and what the page is told."""

    def __init__(self, *streams):
        self.streams = streams

    def write(self, text: str) -> int:
        for s in self.streams:
            s.write(text)
        return len(text)

    def flush(self) -> None:
        for s in self.streams:
            s.flush()


def _child(q, parent: int, body) -> None:
    """Run ``body()`` -> end message in a worker; a SIGTERM at any point ends it as ``interrupted``."""
    from mvsim.data import interrupt

    with interrupt.handled():
        try:
            interrupt.watch_parent(parent)  # the app gone: the run stops and says so
            logger = logging.getLogger("mvsim")
            logger.setLevel(logging.INFO)
            logger.addHandler(_ToQueue(q))
            end = body()
        except interrupt.Interrupted as exc:
            end = {"status": "interrupted", "reason": str(exc)}
    # A sweep's joblib workers and their resource trackers would idle on for minutes after it: end them with it.
    _end_joblib_workers()
    end_processes(descendants(os.getpid()), grace=2.0)
    # The end must reach the page: a late Cancel no longer kills the process before the queue is flushed.
    for s in interrupt.SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    q.put(("end", end))
    q.close()
    q.join_thread()


def _run_target(q, overrides: list[str], run_dir: str, parent: int) -> None:
    def body() -> dict:
        import mvsim
        from mvsim.schema import ConfigError

        last = {"sent": -1e9, "key": None, "unsent": None}

        def send(frame: np.ndarray, record: dict, phase: str | None) -> None:
            measured = record.get("measured") or {}
            q.put(("period", {
                "t": record["t"], "stage": record["stage"], "phase": phase,
                "measured_force": _number(measured.get("force")),
                "true_force": _number(record["true"].get("contact_force")),
                "jpeg": _jpeg(frame),
            }))

        def watch(frame: np.ndarray, record: dict, phase: str | None) -> None:
            key = (phase, record["stage"])
            now = time.monotonic()
            if key == last["key"] and now - last["sent"] < LIVE_INTERVAL:
                last["unsent"] = (frame.copy(), record, phase)  # the frame buffer is reused by the next period
                return
            last.update(sent=now, key=key, unsent=None)
            send(frame, record, phase)

        try:
            run = mvsim.run(overrides, out=run_dir, watch=watch)
        except ConfigError as exc:
            return {"status": "rejected", "reason": str(exc)}
        except Exception as exc:  # the run directory says more (status.json, traceback.txt)
            return {"status": "error", "reason": f"{type(exc).__name__}: {exc}"}
        if last["unsent"] is not None:
            send(*last["unsent"])  # the page ends on the run's last period
        return {"status": run.status, "reason": run.reason}

    _child(q, parent, body)


def _sweep_target(q, overrides: list[str], sweep_dir: str, report_dir: str, parent: int) -> None:
    def body() -> dict:
        import mvsim
        from mvsim.runner import cli

        # The sweep's workers (and loky's resource tracker) write to this process's stderr: into a log
        # beside the sweep, not the server's terminal, where a stopped sweep's trackers print tracebacks.
        log = Path(sweep_dir).parent / f"{Path(sweep_dir).name}.worker.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a") as f:
            os.dup2(f.fileno(), 2)
        said = io.StringIO()
        with contextlib.redirect_stderr(_Tee(sys.stderr, said)):
            code = cli.run_command(["-m", *overrides, f"hydra.sweep.dir={sweep_dir}"])
        lines = [line for line in said.getvalue().splitlines() if line.strip()]
        for line in lines:
            q.put(("log", line))  # what the command line says goes to the page, not only to the server's log
        if code >= 128:
            return {"status": "interrupted", "reason": f"exit code {code}"}
        if code == cli.EXIT_CONFIG:
            return {"status": "rejected", "reason": lines[-1].removeprefix("mvsim: error: ") if lines else f"exit code {code}"}
        q.put(("log", f"sweep ended with exit code {code}; building the report"))
        try:
            mvsim.report([sweep_dir], report_dir)
        except Exception as exc:
            return {"status": "error", "reason": f"report: {type(exc).__name__}: {exc}"}
        return {"status": "completed" if code == 0 else "failed", "reason": None if code == 0 else f"exit code {code}", "report": report_dir}

    _child(q, parent, body)


# Every job the server started: the one piece of state shared by the tabs, so that stopping the server
# stops the runs (each records itself as interrupted) instead of waiting for them.
_STARTED: "weakref.WeakSet[Job]" = weakref.WeakSet()


def shutdown(timeout: float = 10.0) -> None:
    """Cancel every job still running, wait up to ``timeout`` s for each to record its end, then end
    whatever any of them started and left (a sweep's joblib workers, their resource trackers)."""
    jobs = [j for j in _STARTED if j.process.is_alive()]
    started = {pid for j in jobs if j.process.pid for pid in descendants(j.process.pid)}
    for j in jobs:
        j.cancel()
    for j in jobs:
        j.detach()
        j.process.join(timeout)
    # Workers a job started outlive it when it ends first (reparented, nobody's children): the ones seen while it ran.
    end_processes(started)


def end_processes(pids: set[int], grace: float = 5.0) -> None:
    """Give ``pids`` ``grace`` s to end by themselves, then SIGTERM them, then SIGKILL what is left."""
    left = set(pids)
    for sig in (None, signal.SIGTERM, signal.SIGKILL):
        if sig is not None:
            for pid in left:
                _signal(pid, sig)
        deadline = time.monotonic() + grace
        while left and time.monotonic() < deadline:
            left = {pid for pid in left if _alive(pid)}
            time.sleep(0.05)
        if not left:
            return


def _end_joblib_workers() -> None:
    """Shut down this process's joblib (loky) workers, as a sweep run in it leaves them idling for minutes;
    their resource tracker then ends by itself once nobody holds it."""
    from joblib.externals.loky import reusable_executor

    executor = getattr(reusable_executor, "_executor", None)
    if executor is not None:
        executor.shutdown(wait=True, kill_workers=True)


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (Linux /proc): children, their children, ..."""
    parents: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # gone meanwhile
        parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = set(), [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            if child not in out:
                out.add(child)
                todo.append(child)
    return out


def _alive(pid: int) -> bool:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] != "Z"


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except ProcessLookupError:
        return  # ended by itself meanwhile


class Job:
    """One run (``kind="run"``) or sweep (``kind="sweep"``) in its own process.

    Parameters
    ----------
    overrides : list of str
        As on the command line (a sweep's: ``experiment=NAME`` and the like).
    out : Path
        The run directory, or the sweep directory.
    report : Path, optional
        A sweep's report directory, built once the sweep has ended.
    """

    def __init__(self, overrides: Sequence[str], out: Path, kind: str = "run", report: Path | None = None):
        self.overrides, self.out, self.kind, self.report = list(overrides), Path(out), kind, report
        self.live = Live()
        self._q = _CONTEXT.Queue()
        if kind == "run":
            target, args = _run_target, (self._q, self.overrides, str(self.out), os.getpid())
        else:
            target, args = _sweep_target, (self._q, self.overrides, str(self.out), str(report), os.getpid())
        self.process = _CONTEXT.Process(target=target, args=args, daemon=kind == "run", name=f"mvsim-app-{kind}")
        self.started_at = time.monotonic()

    def start(self) -> "Job":
        self.process.start()
        _STARTED.add(self)
        return self

    def poll(self) -> Live:
        """Take in what the process has sent; the job's :class:`Live`."""
        while True:
            try:
                kind, data = self._q.get_nowait()
            except queue_mod.Empty:
                break
            if kind == "end":
                data["run_dir"] = str(self.out)
            if kind == "period":
                if data["phase"] is None and data["stage"] not in self.live.stages:
                    self.live.stages.append(data["stage"])
                for k, v in data.items():
                    setattr(self.live, k, v)
            elif kind == "log":
                self.live.log.append(data)
            elif kind == "end":
                self.live.end = data
                self.process.join(5.0)  # it has flushed its queue and exits
        if self.live.end is None and not self.process.is_alive() and self._q.empty():
            # Died without a word (killed): the run directory says what is left.
            self.live.end = {"status": "lost", "reason": f"the worker process ended with exit code {self.process.exitcode}", "run_dir": str(self.out)}
        return self.live

    @property
    def running(self) -> bool:
        return self.live.end is None

    def cancel(self) -> None:
        """Stop the job as Ctrl-C would: it records itself as interrupted."""
        if self.process.is_alive() and self.process.pid is not None:
            os.kill(self.process.pid, signal.SIGTERM)

    def detach(self) -> None:
        """Nobody shows this job any more (its page was closed): let it finish on its own.

        The queue is drained in a thread until the process ends, so that a full pipe
        never holds the worker at its exit; the run directory ends as it would have.
        """
        def drain() -> None:
            while self.process.is_alive() or not self._q.empty():
                try:
                    self._q.get(timeout=0.5)
                except queue_mod.Empty:
                    continue
            self.process.join()

        if self.process.is_alive():
            threading.Thread(target=drain, name=f"mvsim-app-drain-{self.process.pid}", daemon=True).start()

    def join(self, timeout: float | None = None) -> Live:
        """Wait for the end (tests and shutdown); the final :class:`Live`."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll().end is None:
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError(f"{self.kind} {self.out} still running after {timeout} s")
            time.sleep(0.05)
        self.process.join(5.0)
        return self.live
