"""How far a run's state file reads, without building its table (the report's check of every run, issue 25)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from mvsim.data.recorder import STATE_TOPIC, Scan


@dataclass
class StateExtent:
    """How far a state file reads, without building its table: the last period's time and whether its periods have stages."""

    scan: Scan
    periods: int = 0
    last_t: float | None = None
    staged: bool = False


def state_extent(path: Path) -> StateExtent:
    """The ``/state`` messages of a state file read (each parsed, as :func:`mvsim.data.recorder.scan_state` does) to their extent."""
    scan = Scan(Path(path))
    extent = StateExtent(scan)
    for message, _ in scan.iter(STATE_TOPIC):
        try:
            row = json.loads(message.data)
        except ValueError:
            scan.problem = f"{scan.path.name}: message {scan.messages} is not JSON"
            break
        extent.periods += 1
        t = row.get("t") if isinstance(row, dict) else None
        extent.last_t = float(t) if isinstance(t, (int, float)) else extent.last_t
        extent.staged |= isinstance(row, dict) and "stage" in row
    return extent
