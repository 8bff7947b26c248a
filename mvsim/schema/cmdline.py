"""What mvsim's commands share: an argument parser whose errors are one line, and exit codes.

Exit codes of every command: 0 done, 1 ran but failed (or found failures),
2 bad input, 130/143 interrupted.
"""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


class Parser(argparse.ArgumentParser):
    """``argparse`` with one-line errors (``PROG: error: ...``) and exit code 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_INPUT)


def os_error(exc: OSError) -> str:
    """One line for an I/O error, naming the path."""
    where = exc.filename if exc.filename is not None else "a file"
    return f"cannot write {where}: {exc.strerror or exc}"
