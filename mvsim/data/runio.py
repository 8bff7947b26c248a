"""Files a run writes: complete or absent.

Each is written to a temporary name unique to the writing process and call,
then renamed, so two writers never share a temporary file and a reader never
sees half a file.
"""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path
from typing import Any


def temporary_name(path: Path) -> Path:
    """A hidden sibling of ``path`` that no other process or call uses."""
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}-{secrets.token_hex(3)}.tmp")


def write_bytes_atomic(path: Path, data: bytes) -> None:
    path = Path(path)
    tmp = temporary_name(path)
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode())


def write_json_atomic(path: Path, data: Any) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False, allow_nan=False) + "\n")


def read_json(path: Path) -> tuple[Any, str | None]:
    """(data, None) for a readable JSON file, else (None, the reason in a few words)."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        return None, f"no {Path(path).name}"
    except (OSError, UnicodeDecodeError) as exc:
        return None, f"unreadable {Path(path).name} ({type(exc).__name__})"
    try:
        return json.loads(text), None
    except ValueError as exc:
        return None, f"broken {Path(path).name} ({type(exc).__name__}: {str(exc).splitlines()[0]})"
