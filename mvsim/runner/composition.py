"""Hydra's config composition, with what repeats from one composition to the next kept.

Composing mvsim's config takes Hydra about 0.3 s: reading and parsing some
fifteen YAML files, building the defaults list from them, and merging the
files it names into one tree on the schema. A sweep composes every job twice
(the sweeper checks each job before the first one starts, then the launcher
composes it to run it), and its jobs mostly differ only in values, which
Hydra applies after the merge. :class:`CachingConfigLoader` is Hydra's own
loader with two things kept between compositions, each per process:

- the config files as loaded, per search path (Hydra keeps them within one
  composition already, in a :class:`CachingConfigRepository`), handed out
  as copies where Hydra would change them;
- the merged tree, per defaults list, handed out as a copy.

Everything else (the overrides, the ``hydra`` node, the checks) is Hydra's
code, run every time. The caches belong to one multirun (``generation``): a
file edited between two sweeps run by one process is read again.
Both are also kept on disk for the next process (:mod:`mvsim.runner.composition_store`,
keyed by the bytes of every file Hydra could read). ``tests/test_composition.py``
checks that the result equals Hydra's on mixed override lists composed one after
another, from memory and from disk.
:func:`install` makes the running Hydra use it (mvsim's sweep callback does,
at the start of a multirun).
"""

from __future__ import annotations

import contextlib
import copy
import itertools
import os
import threading
import warnings
from typing import Any, Iterator

from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.config_repository import CachingConfigRepository
from hydra.core.override_parser.overrides_parser import OverridesParser

from mvsim.runner import composition_store

_LIMIT = 64  # trees kept; a sweep over more choices of groups composes the rest afresh
_GENERATIONS = itertools.count()
# What one multirun has loaded and merged, in this process: a loader pickled to a joblib worker
# for each job finds there the compositions of the jobs before it. A loader of another multirun
# (a new install, or a reused worker serving the next sweep) starts afresh, since its files may
# have changed since.
_CACHE: dict[str, Any] = {"generation": None, "repositories": {}, "trees": {}}
# Hydra merges the cached files' nodes into its tree while a repository hands out copies
# (see _Repository): one composition at a time (a sweep's launcher may run jobs in threads).
_LOCK = threading.RLock()


def _cache(generation: tuple) -> dict[str, Any]:
    if _CACHE["generation"] != generation:
        _CACHE.update(generation=generation, repositories={}, trees={})
    return _CACHE


class _Repository(CachingConfigRepository):
    """Hydra's per-composition file cache, kept across compositions.

    Building the defaults list only reads the files. The merge does not copy their nodes into
    the tree, which it then changes (it pops their defaults lists): while ``merging``, each file
    is handed out as a copy, so that the next composition reads it as it was read.
    """

    merging = False
    stored: str | None = None  # its entry in the cache folder (composition_store), None: not kept on disk
    search_key: tuple = ()  # the loader's key it was made for
    new = False  # it loaded a file that its stored entry lacks

    def load_config(self, config_path: str):
        self.new |= f"config_path={config_path}" not in self.cache
        loaded = super().load_config(config_path)
        return copy.deepcopy(loaded) if self.merging else loaded


class CachingConfigLoader(ConfigLoaderImpl):
    """:class:`hydra._internal.config_loader_impl.ConfigLoaderImpl` that loads each file and merges each defaults list once.

    Parameters
    ----------
    config_search_path : ConfigSearchPath
        Hydra's search path.
    generation : tuple
        What the caches belong to (one multirun): another generation's are dropped.
    """

    def __init__(self, config_search_path, generation: tuple):
        super().__init__(config_search_path=config_search_path)
        self.generation = generation
        self._repo: _Repository | None = None  # the repository of the composition under way

    def _load_configuration_impl(self, *args, **kwargs):
        with _LOCK:
            self._repo = None
            try:
                cfg = super()._load_configuration_impl(*args, **kwargs)
                repo = self._repo
            finally:
                self._repo = None  # not pickled with the loader to a sweep's workers
            if repo is not None and repo.new and self._still(repo):
                # The files this composition read afresh, for the next process.
                composition_store.save_files(repo.stored, dict(repo.cache))
                repo.new = False
            return cfg

    def _still(self, repo: _Repository) -> bool:
        """Whether the files are still those ``repo``'s entry is named after. The name was made when
        the repository was, before the files it then loaded were read: a file edited since (in a
        sweep, between two compositions) would be kept under the name of its old bytes. Such a
        repository keeps nothing more on disk."""
        if repo.stored is None:
            return False
        if composition_store.key_of(repo.search_key, repo.get_sources()) != repo.stored:
            repo.stored = None
        return repo.stored is not None

    def _search_key(self, config_name: str | None, overrides: list[str]) -> tuple:
        # hydra.searchpath (from the command line or the primary config, relative to the working
        # directory) changes which files are found.
        paths = tuple((e.provider, e.path) for e in self.config_search_path.get_path())
        return (paths, os.getcwd(), config_name, tuple(o for o in overrides if o.lstrip("+~").startswith("hydra.searchpath")))

    def _parse_overrides_and_create_caching_repo(self, config_name, overrides):
        repositories = _cache(self.generation)["repositories"]
        key = self._search_key(config_name, list(overrides))
        parsed = OverridesParser.create().parse_overrides(overrides=overrides)
        repo = repositories.get(key)
        if repo is None:
            # As Hydra does it (it reads the primary config's hydra.searchpath), into a repository that is kept.
            repo = _Repository(self.repository)
            self._process_config_searchpath(config_name, parsed, repo)
            self._restore(repo, key)
            repositories[key] = repo
        self._repo = repo
        return parsed, repo

    def _restore(self, repo: _Repository, key: tuple) -> None:
        """Fill a new repository (and its trees) with what an earlier process stored for the same files."""
        repo.search_key = key
        repo.stored = composition_store.key_of(key, repo.get_sources())
        files = composition_store.load_files(repo.stored)
        if files is None:
            repo.new = True
            return
        for path, loaded in files.items():
            repo.cache.setdefault(path, loaded)
        repo.new = False

    def _compose_config_from_defaults_list(self, defaults, repo):
        trees = _cache(self.generation)["trees"]
        # The repository is kept with the trees, so its id names it for as long as they are.
        key = (id(repo), tuple((d.config_path, d.parent, d.package, d.is_self) for d in defaults))
        tree = trees.get(key)
        if tree is None:
            stored = composition_store.load_tree(repo.stored, key[1])
            if stored is not None:
                tree, warned = stored
                _say(warned)
                if len(trees) < _LIMIT:
                    trees[key] = tree
        if tree is None:
            repo.merging = True
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    tree = super()._compose_config_from_defaults_list(defaults, repo)
            finally:
                repo.merging = False
            warned = [(str(w.message), w.category) for w in caught]
            _say(warned)
            if self._still(repo):
                composition_store.save_tree(repo.stored, key[1], tree, warned)
            if len(trees) < _LIMIT:
                trees[key] = copy.deepcopy(tree)
            return tree
        # Hydra sets flags on the tree and applies the overrides to it: a copy each time.
        return copy.deepcopy(tree)


def _say(warned: list) -> None:
    """Raise the warnings Hydra gave while merging a tree (a deprecation, say), as it gave them:
    again for a tree read from disk, and once more for one merged under ``catch_warnings``."""
    for message, category in warned:
        warnings.warn(message, category, stacklevel=3)


def install() -> None:
    """Make the initialised Hydra (``GlobalHydra``) compose with a new :class:`CachingConfigLoader` on its search path."""
    from hydra.core.global_hydra import GlobalHydra

    hydra = GlobalHydra.instance().hydra
    if hydra is None:
        return
    hydra.config_loader = CachingConfigLoader(hydra.config_loader.get_search_path(), generation=(os.getpid(), next(_GENERATIONS)))


@contextlib.contextmanager
def one_command() -> Iterator[None]:
    """Every Hydra that starts within (the command line's check, then Hydra's own two compositions
    of a run: its mode, then the run) composes with a :class:`CachingConfigLoader` of one generation,
    so that the files are read and each defaults list is merged once for the whole command."""
    from hydra._internal import hydra as hydra_module

    generation = (os.getpid(), next(_GENERATIONS))
    plain = hydra_module.ConfigLoaderImpl

    def loader(config_search_path):
        return CachingConfigLoader(config_search_path, generation=generation)

    hydra_module.ConfigLoaderImpl = loader
    try:
        yield
    finally:
        hydra_module.ConfigLoaderImpl = plain
