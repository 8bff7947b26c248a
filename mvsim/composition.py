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
code, run every time. ``tests/test_composition.py`` checks that the result
equals Hydra's on mixed override lists composed one after another.
:func:`install` makes the running Hydra use it (mvsim's sweep callback does,
at the start of a multirun).
"""

from __future__ import annotations

import copy
from typing import Any

from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.config_repository import CachingConfigRepository
from hydra.core.override_parser.overrides_parser import OverridesParser

# Per process, so that a loader pickled to a joblib worker for each job still finds the
# compositions of the jobs before it there. Keyed by the search path (and the overrides that
# change it); a worker serves one sweep, the app one search path.
_REPOSITORIES: dict[tuple, CachingConfigRepository] = {}
_TREES: dict[tuple, Any] = {}
_LIMIT = 64  # trees kept per process; a sweep over more choices of groups composes the rest afresh


class _Repository(CachingConfigRepository):
    """Hydra's per-composition file cache, kept across compositions.

    Building the defaults list only reads the files. The merge does not copy their nodes into
    the tree, which it then changes (it pops their defaults lists): while ``merging``, each file
    is handed out as a copy, so that the next composition reads it as it was read.
    """

    merging = False

    def load_config(self, config_path: str):
        loaded = super().load_config(config_path)
        return copy.deepcopy(loaded) if self.merging else loaded


class CachingConfigLoader(ConfigLoaderImpl):
    """:class:`hydra._internal.config_loader_impl.ConfigLoaderImpl` that loads each file and merges each defaults list once."""

    def _search_key(self, config_name: str | None, overrides: list[str]) -> tuple:
        # hydra.searchpath (from the command line or the primary config) changes which files are found.
        paths = tuple((e.provider, e.path) for e in self.config_search_path.get_path())
        return (paths, config_name, tuple(o for o in overrides if o.lstrip("+~").startswith("hydra.searchpath")))

    def _parse_overrides_and_create_caching_repo(self, config_name, overrides):
        key = self._search_key(config_name, list(overrides))
        parsed = OverridesParser.create().parse_overrides(overrides=overrides)
        repo = _REPOSITORIES.get(key)
        if repo is None:
            # As Hydra does it (it reads the primary config's hydra.searchpath), into a repository that is kept.
            repo = _Repository(self.repository)
            self._process_config_searchpath(config_name, parsed, repo)
            _REPOSITORIES[key] = repo
        return parsed, repo

    def _compose_config_from_defaults_list(self, defaults, repo):
        key = (id(repo), tuple((d.config_path, d.parent, d.package, d.is_self) for d in defaults))
        tree = _TREES.get(key)
        if tree is None:
            repo.merging = True
            try:
                tree = super()._compose_config_from_defaults_list(defaults, repo)
            finally:
                repo.merging = False
            if len(_TREES) < _LIMIT:
                _TREES[key] = copy.deepcopy(tree)
            return tree
        # Hydra sets flags on the tree and applies the overrides to it: a copy each time.
        return copy.deepcopy(tree)


def install() -> None:
    """Make the initialised Hydra (``GlobalHydra``) compose with a :class:`CachingConfigLoader` on its search path."""
    from hydra.core.global_hydra import GlobalHydra

    hydra = GlobalHydra.instance().hydra
    if hydra is None or isinstance(hydra.config_loader, CachingConfigLoader):
        return
    hydra.config_loader = CachingConfigLoader(config_search_path=hydra.config_loader.get_search_path())
