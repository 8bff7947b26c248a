"""SIGINT and SIGTERM end a run cleanly; a worker whose parent died stops itself.

A signal raises :class:`Interrupted` in the main thread, except inside a
:func:`critical` section (a record being written), where it is held until the
section ends, so a file is never left with half a record.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from typing import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)
# How often a worker looks for its parent, s; it stops within this plus GRACE.
WATCH_PERIOD = 1.0
GRACE = 5.0


class Interrupted(BaseException):
    """A run was stopped by a signal. A BaseException, so that no ``except Exception`` swallows it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    def __str__(self) -> str:
        return f"interrupted by {self.name}"


_state = {"depth": 0, "pending": None}


def _handler(signum, frame) -> None:
    if _state["depth"]:
        _state["pending"] = signum
        return
    raise Interrupted(signum)


@contextlib.contextmanager
def critical() -> Iterator[None]:
    """Hold SIGINT/SIGTERM until the block has finished."""
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        pending = _state["pending"]
        if not _state["depth"] and pending is not None:
            _state["pending"] = None
            raise Interrupted(pending)


@contextlib.contextmanager
def handled() -> Iterator[None]:
    """Within the block SIGINT and SIGTERM raise :class:`Interrupted` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


_watching: set[int] = set()


def watch_parent(parent_pid: int) -> None:
    """Send SIGTERM to this process once its parent ``parent_pid`` is gone; exit after GRACE s.

    For sweep workers (joblib, submitit_local) and for a sweep started by
    ``mvsim-reproduce``: without their parent nobody collects their results.
    One watcher per process, whatever the number of jobs it runs.
    """
    if parent_pid in _watching or parent_pid <= 1:
        return
    _watching.add(parent_pid)

    def loop() -> None:
        while os.getppid() == parent_pid:
            time.sleep(WATCH_PERIOD)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(GRACE)
        os._exit(143)

    threading.Thread(target=loop, name="mvsim-parent-watch", daemon=True).start()
