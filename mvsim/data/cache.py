"""Results that only their inputs determine, kept on disk under the sha256 of those inputs.

An episode's automatic calibration and its gap method's measured resolution
depend on the plant, the camera, the vision, the controllers that approach and
the seed, and on mvsim's code: the key is the sha256 of a text naming all of
them plus the source of every module of the package, so a changed key or a
changed line of code misses the cache. Entries are JSON (floats round-trip
exactly), written to a unique temporary name and renamed, so concurrent runs
and sweep workers never read half an entry; two that compute the same entry
write the same bytes.

Where: ``$MVSIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/mvsim``, else
``~/.cache/mvsim``. ``mvsim --no-cache`` (or ``MVSIM_NO_CACHE=1``) computes
everything afresh and stores nothing.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from mvsim.data.runio import read_json, write_json_atomic

ENV_DIR = "MVSIM_CACHE_DIR"
ENV_OFF = "MVSIM_NO_CACHE"


def directory() -> Path | None:
    """The cache's folder, or None when the cache is off."""
    if os.environ.get(ENV_OFF, "") not in ("", "0"):
        return None
    if os.environ.get(ENV_DIR):
        return Path(os.environ[ENV_DIR])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mvsim"


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """sha256 of every module of the installed mvsim package (paths and contents)."""
    root = Path(__file__).resolve().parent.parent  # the mvsim package
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def key(kind: str, inputs: str) -> str:
    """The entry's name: ``kind`` and the sha256 of its inputs and of the code."""
    return f"{kind}-" + hashlib.sha256(f"{kind}\n{code_version()}\n{inputs}".encode()).hexdigest()[:32]


def get(kind: str, inputs: str) -> tuple[dict[str, Any] | None, str]:
    """(the stored value or None, its key)."""
    name = key(kind, inputs)
    where = directory()
    if where is None:
        return None, name
    path = where / f"{name}.json"
    entry, _ = read_json(path)  # absent or damaged: None, computed again and rewritten
    if not isinstance(entry, dict) or entry.get("inputs") != inputs or not isinstance(entry.get("value"), dict):
        return None, name
    return entry["value"], name


def put(kind: str, inputs: str, value: dict[str, Any]) -> None:
    """Store ``value`` (JSON) for ``inputs``; a cache that cannot be written is skipped."""
    where = directory()
    if where is None:
        return
    try:
        where.mkdir(parents=True, exist_ok=True)
        write_json_atomic(where / f"{key(kind, inputs)}.json", {"kind": kind, "inputs": inputs, "value": value})
    except OSError:
        return  # a read-only or full disk: the run goes on, it only computes again next time


def note(run_dir: Path, kind: str, name: str, reused: bool) -> None:
    """Record in the run directory (``cache.json``) which cached results the run used or stored (nothing with the cache off)."""
    if directory() is None:
        return
    path = Path(run_dir) / "cache.json"
    try:
        entries = json.loads(path.read_text()) if path.exists() else {}
    except (OSError, ValueError):
        entries = {}
    entries[kind] = {"key": name, "reused": reused}
    write_json_atomic(path, entries)
