"""Hydra's loaded config files and merged trees, kept on disk between processes.

Every ``mvsim`` process (and every sweep worker) composed its config from
scratch: about 0.3 s of reading, parsing and merging YAML files before its
first job. :class:`mvsim.runner.composition.CachingConfigLoader` keeps those
within a process; this module keeps them for the next process, in the cache
folder of :mod:`mvsim.data.cache`: the files a loader loaded as one entry, and
each merged tree as an entry of its own (a sweep over many group choices
merges many trees, and a process reads only those it composes). An entry's
name is the sha256 of everything it was made from:

- the content of every YAML file below each directory Hydra searches (mvsim's
  ``conf``, Hydra's own, a user's ``--config-dir`` or ``hydra.searchpath``; a
  folder of more than MAX_ENTRIES entries is not kept at all);
- the schemas and launchers registered in Hydra's ConfigStore, by the source
  of mvsim's modules, the versions of Hydra and OmegaConf and the files of
  the installed Hydra plugins;
- the search key the loader uses (the search path, the working directory, the
  primary config's name).

A changed byte in any of them is another key. An entry is a pickle of Hydra's
own objects (OmegaConf nodes keep their types and flags that way; text would
lose them), written to a unique name and renamed, so concurrent processes
never read half of one. Since reading a pickle runs code, entries are read and
written only in a folder of this user's own that nobody else can write to. The
schema's own node (what ``OmegaConf.structured`` builds from mvsim's
dataclasses) is kept the same way, keyed by mvsim's code. ``mvsim --no-cache``
(``MVSIM_NO_CACHE=1``) neither reads nor writes them.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import pickle
import sys
from pathlib import Path
from typing import Any, Callable

from mvsim.data import cache, runio

KIND = "composition"
FORMAT = 2  # bump when an entry's layout changes


def _package_dir(module: str) -> list[Path]:
    spec = importlib.util.find_spec(module)
    return [Path(p) for p in (spec.submodule_search_locations or [])] if spec is not None else []


MAX_ENTRIES = 5000  # files and folders walked below one searched folder; beyond it nothing is kept on disk
_CONFIG_SUFFIXES = (".yaml", ".yml")


class _TooLarge(Exception):
    """A searched folder holds more than MAX_ENTRIES entries (a project's root with its outputs, say)."""


def _hash_tree(h, root: Path, contents: bool) -> None:
    """Below ``root`` (symlinks followed, hidden folders too: Hydra reads both): each config file's
    relative path and bytes (``contents``), or each file's relative path, size and mtime (installed
    code, its ``__pycache__`` left out)."""
    seen = 0
    for dirpath, dirnames, filenames in os.walk(root, followlinks=True):
        dirnames[:] = sorted(d for d in dirnames if contents or d != "__pycache__")
        seen += len(dirnames) + len(filenames)
        if seen > MAX_ENTRIES:
            raise _TooLarge(root)  # also what stops a symlink loop
        for name in sorted(filenames):
            path = Path(dirpath) / name
            if contents and not name.endswith(_CONFIG_SUFFIXES):
                continue
            h.update(str(path.relative_to(root)).encode() + b"\0")
            if contents:
                h.update(path.read_bytes())
            else:
                st = path.stat()
                h.update(f"{st.st_size}:{st.st_mtime_ns}".encode())
            h.update(b"\0")


def _schema_digest(h) -> None:
    import hydra
    import omegaconf

    h.update(f"hydra {hydra.__version__} omegaconf {omegaconf.__version__} mvsim {cache.code_version()}\n".encode())
    # Plugins register their launchers' structured configs: a new version is new files. mvsim's own
    # plugin is found by its name (an editable install maps it where a folder listing does not look).
    for root in [*_package_dir("hydra_plugins"), *_package_dir("hydra_plugins.mvsim_launchers")]:
        if root.is_dir():
            _hash_tree(h, root, contents=False)


def key_of(search_key: tuple, sources: list) -> str | None:
    """The entry's name for a loader's search key and its repository's sources; None when the cache is off."""
    if cache.directory() is None:
        return None
    h = hashlib.sha256(f"{KIND} {FORMAT}\n{search_key!r}\n".encode())
    try:
        for source in sources:
            scheme, path = source.scheme(), source.path
            h.update(f"{scheme} {source.provider} {path}\n".encode())
            if scheme == "file":
                _hash_tree(h, Path(path), contents=True)
            elif scheme == "pkg":
                for root in _package_dir(path):
                    _hash_tree(h, root, contents=True)
            else:
                _schema_digest(h)
    except _TooLarge:
        return None  # hashing it would cost more than composing
    except (OSError, ImportError, ValueError):
        # A file that cannot be read (a dangling editor lock file, say) or a searched package that
        # is not installed: Hydra composes without them (it warns), so the composition is not kept.
        return None
    return f"{KIND}-{h.hexdigest()[:32]}"


def _trusted(path: Path) -> bool:
    """``path`` belongs to this user and nobody else can write it: a pickle runs code when read,
    so entries are read only where no one else could have put them (a cache folder shared by a
    team keeps its JSON entries and composes afresh)."""
    try:
        st = path.stat()
    except OSError:
        return False
    return st.st_uid == os.getuid() and not st.st_mode & 0o022


def _folder() -> Path | None:
    """The cache folder when it is this user's own, else None (nothing read or written)."""
    where = cache.directory()
    if where is None or (where.exists() and not _trusted(where)):
        return None
    return where


def _read(name: str) -> Any:
    """What is stored under ``name``, or None."""
    where = _folder()
    if where is None:
        return None
    path = where / f"{name}.pickle"
    if not _trusted(path):
        return None  # not stored yet, or not by this user
    try:
        data = path.read_bytes()
    except OSError:
        return None
    try:
        return pickle.loads(data)
    except Exception:  # noqa: BLE001 - a damaged or foreign entry is a miss: made again and rewritten
        return None


def _write(name: str, value: Any) -> None:
    """Store ``value`` under ``name``; a folder that cannot be written is skipped."""
    where = _folder()
    if where is None:
        return
    try:
        data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, TypeError, AttributeError):
        return  # something in it cannot be kept: the next process composes afresh
    try:
        where.mkdir(parents=True, exist_ok=True)
        runio.write_bytes_atomic(where / f"{name}.pickle", data)
    except OSError:
        return  # a read-only or full disk: the next process makes it afresh


def load_files(name: str | None) -> dict[str, Any] | None:
    """The config files a loader of entry ``name`` loaded, by Hydra's cache key, or None."""
    entry = None if name is None else _read(name)
    ok = isinstance(entry, dict) and entry.get("format") == FORMAT and isinstance(entry.get("files"), dict)
    return entry["files"] if ok else None


def save_files(name: str | None, files: dict[str, Any]) -> None:
    """Store the config files a loader of entry ``name`` has loaded."""
    if name is not None:
        _write(name, {"format": FORMAT, "files": files})


def _tree_name(name: str, defaults: tuple) -> str:
    # One entry per merged tree: a process reads only the trees its compositions need.
    return f"tree-{hashlib.sha256(f'{name} {defaults!r}'.encode()).hexdigest()[:32]}"


def load_tree(name: str | None, defaults: tuple) -> tuple[Any, list] | None:
    """(the tree merged for ``defaults``, a defaults list as the loader keys it, under entry ``name``;
    the warnings Hydra gave while merging it, as (message, category)), or None."""
    entry = None if name is None else _read(_tree_name(name, defaults))
    ok = isinstance(entry, dict) and entry.get("format") == FORMAT and entry.get("defaults") == defaults and isinstance(entry.get("warnings"), list)
    return (entry["tree"], entry["warnings"]) if ok else None


def save_tree(name: str | None, defaults: tuple, tree: Any, warned: list) -> None:
    """Store the tree merged for ``defaults`` under entry ``name``, with the warnings its merge gave."""
    if name is not None:
        _write(_tree_name(name, defaults), {"format": FORMAT, "defaults": defaults, "tree": tree, "warnings": warned})


def schema(build: Callable[[], Any]) -> Any:
    """The schema's OmegaConf node: the one an earlier process built from this very code (0.02 s to
    read), else ``build()`` (0.09 s: OmegaConf walks every dataclass), stored for the next process."""
    if _folder() is None or "--no-cache" in sys.argv[1:]:
        # The schema is registered when the runner is imported, before ``mvsim --no-cache``'s
        # command line is read (mvsim.runner.cli): the flag is looked for here too.
        return build()
    import omegaconf
    from omegaconf import DictConfig

    inputs = f"schema {FORMAT} omegaconf {omegaconf.__version__} python {sys.version} mvsim {cache.code_version()}"
    name = f"schema-{hashlib.sha256(inputs.encode()).hexdigest()[:32]}"
    node = _read(name)
    if isinstance(node, DictConfig):
        return node
    node = build()
    _write(name, node)
    return node
