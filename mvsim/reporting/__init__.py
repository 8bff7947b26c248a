"""Reports on runs and sweeps, and of the paper's experiments (``mvsim-report``, :func:`mvsim.report`): see :mod:`.report`."""

from mvsim.reporting.report import build, main

__all__ = ["build", "main"]
