"""One run, one directory, one owner.

A run claims its directory by creating ``status.json`` exclusively before it
writes anything else, and keeps that file up to date: ``running`` (with its
process id) while it runs, then ``completed``, ``failed`` (the run ended
without completing, the reason in ``metrics.json``), ``error`` (an I/O or
internal error), ``rejected`` (bad input) or ``interrupted`` (a signal), with
the simulated time reached. A directory that already holds another run's
results is refused unless ``overwrite=true`` (the old results are removed
first) or ``resume=true`` (a finished run with the same resolved config is
kept and not run again).
"""

from __future__ import annotations

import enum
import errno
import hashlib
import json
import os
import shutil
import socket
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mvsim.data.runio import read_json, write_json_atomic

STATUS_FILE = "status.json"
# Everything a run writes besides Hydra's .hydra/ and cli.log.
RESULT_FILES = (
    STATUS_FILE, "metrics.json", "error.txt", "traceback.txt", "state.mcap", "images.mcap", "state.mcap.part",
    "images.mcap.part", "calibration.json", "calibration.png", "preview.png",
)
# Config keys that say how to treat the directory or the sweep, not what to run: left out of the digest.
DIRECTORY_KEYS = ("overwrite", "resume", "max_jobs")


class Status(str, enum.Enum):
    running = "running"
    completed = "completed"
    failed = "failed"
    error = "error"
    rejected = "rejected"
    interrupted = "interrupted"
    lost = "lost"  # a cluster job whose scheduler state stayed unknown, or that ended without a trace


# A run in one of these states is a result: resume keeps it.
FINISHED = (Status.completed, Status.failed)


class RunDirError(RuntimeError):
    """The directory cannot be used for this run; the message names the key that chose it."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key = key

    def __reduce__(self):
        return (RunDirError, (self.key, str(self).split(": ", 1)[1]))


def config_digest(task_config: dict) -> str:
    """SHA-256 of the resolved task config (a plain dict), without the directory keys."""
    clean = {k: v for k, v in task_config.items() if k not in DIRECTORY_KEYS}
    return hashlib.sha256(json.dumps(clean, sort_keys=True, default=str).encode()).hexdigest()


def pid_alive(pid: int, host: str | None) -> bool:
    """Whether process ``pid`` on this host still runs (a run on another host counts as alive)."""
    if host is not None and host != socket.gethostname():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def read_status(run_dir: Path) -> dict | None:
    data, _ = read_json(Path(run_dir) / STATUS_FILE)
    return data if isinstance(data, dict) else None


def live_owner(status: dict | None) -> int | None:
    """The pid of a run that still owns the directory, else None."""
    if not status or status.get("status") != Status.running.value:
        return None
    pid = status.get("pid")
    if not isinstance(pid, int) or pid == os.getpid():
        return None
    return pid if pid_alive(pid, status.get("host")) else None


def results_present(run_dir: Path) -> list[str]:
    return [name for name in RESULT_FILES if (Path(run_dir) / name).exists()]


def remove_results(run_dir: Path) -> None:
    """Delete a previous run's results and any temporary files a killed writer left."""
    run_dir = Path(run_dir)
    for name in RESULT_FILES:
        (run_dir / name).unlink(missing_ok=True)
    for tmp in run_dir.glob(".*.tmp"):
        tmp.unlink(missing_ok=True)


def _describe(status: dict | None, present: list[str]) -> str:
    if status and status.get("status"):
        return f"a {status['status']} run"
    return "another run's " + ", ".join(present[:3])


@dataclass
class Claim:
    """The outcome of claiming a directory: the run goes ahead, or a finished identical run is kept."""

    run_dir: Path
    digest: str
    skip: bool = False


def claim(run_dir: Path, digest: str, overwrite: bool, resume: bool, key: str = "hydra.run.dir", job: int | None = None) -> Claim:
    """Take ``run_dir`` for a run whose config digest is ``digest``.

    Raises :class:`RunDirError` when another live run owns it, or when it holds
    results and neither ``overwrite`` nor ``resume`` allows reusing it. Raises
    ``OSError`` when it cannot be created or written.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    status = read_status(run_dir)
    owner = live_owner(status)
    if owner is not None:
        raise RunDirError(key, f"{run_dir} is in use by a running mvsim (pid {owner})")
    present = results_present(run_dir)
    if present:
        finished = status is not None and status.get("status") in [s.value for s in FINISHED]
        if resume and finished and status.get("config_sha256") == digest:
            return Claim(run_dir, digest, skip=True)
        if not (overwrite or resume):
            raise RunDirError(key, f"{run_dir} already holds {_describe(status, present)}; pass overwrite=true to replace it or resume=true to keep finished runs")
        remove_results(run_dir)
    record = _status_record(Status.running, digest, job)
    try:
        fd = os.open(run_dir / STATUS_FILE, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        raise RunDirError(key, f"{run_dir} was claimed by another mvsim started at the same time") from None
    with os.fdopen(fd, "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")
    return Claim(run_dir, digest)


def _status_record(status: Status, digest: str | None, job: int | None, **extra: Any) -> dict[str, Any]:
    return {
        "status": status.value,
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "job": job,
        "config_sha256": digest,
        "updated_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **extra,
    }


def finish(run_dir: Path, status: Status, digest: str | None, job: int | None, exit_code: int, reason: str | None = None, t_reached: float | None = None) -> None:
    """Replace status.json with the run's final state.

    On a full disk the new text is written over the old file in place: its
    block is already allocated, where a temporary copy would need a new one.
    """
    path = Path(run_dir) / STATUS_FILE
    record = _status_record(status, digest, job, exit_code=exit_code, reason=reason, t_reached_s=t_reached)
    try:
        write_json_atomic(path, record)
    except OSError as exc:
        if exc.errno != errno.ENOSPC or not path.exists():
            raise
        with open(path, "r+") as f:
            f.write(json.dumps(record, indent=2) + "\n")
            f.truncate()


def mark_lost(run_dir: Path, reason: str, job: int | None) -> None:
    """Record that a job ended (or vanished) without writing its own final status."""
    run_dir = Path(run_dir)
    status = read_status(run_dir)
    if status is not None and status.get("status") != Status.running.value:
        return  # the job wrote its own end: it was not lost
    run_dir.mkdir(parents=True, exist_ok=True)
    digest = status.get("config_sha256") if status else None
    write_json_atomic(run_dir / STATUS_FILE, {**_status_record(Status.lost, digest, job, exit_code=1, reason=reason, t_reached_s=(status or {}).get("t_reached_s")), "pid": None})


def remove_sweep_runs(sweep_dir: Path) -> None:
    """Overwriting a sweep: delete the job directories a previous sweep left in ``sweep_dir``."""
    for hydra_dir in Path(sweep_dir).glob("*/.hydra"):
        shutil.rmtree(hydra_dir.parent)
