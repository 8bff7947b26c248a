"""The ``mvsim`` command's entry point: what must hold before the runner is imported.

Importing the runner registers the config schema, whose OmegaConf node is read
from the cache (:func:`mvsim.runner.composition_store.schema`): ``--no-cache``
must turn the cache off before that import, not after it.
"""

from __future__ import annotations

import os
import sys


def main() -> None:
    """``mvsim``: :func:`mvsim.runner.cli.main`, with ``--no-cache`` in force from the first import."""
    if "--no-cache" in sys.argv[1:]:
        os.environ["MVSIM_NO_CACHE"] = "1"  # the same switch mvsim.runner.cli sets (mvsim.data.cache.ENV_OFF)
    from mvsim.runner.cli import main as run

    run()
