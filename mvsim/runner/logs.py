"""Logging for runs: a log file that fails once, quietly.

The run's own writes report a failing disk as one line and an exit code; a
log handler that printed a traceback for every record after that would bury
it, so :class:`FileHandler` stops writing after its first error.
"""

from __future__ import annotations

import logging


class FileHandler(logging.FileHandler):
    """``logging.FileHandler`` that drops every record after its first write error."""

    failed = False

    def emit(self, record: logging.LogRecord) -> None:
        if not self.failed:
            super().emit(record)

    def handleError(self, record: logging.LogRecord) -> None:
        self.failed = True
