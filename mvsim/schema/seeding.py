"""One random generator per component, all derived from the run's seed."""

from __future__ import annotations

import zlib

import numpy as np


def component_rng(seed: int, component: str) -> np.random.Generator:
    """An independent generator for ``component`` (a stable name) under ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), zlib.crc32(component.encode())]))
