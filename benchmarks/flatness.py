"""Is each stage's cost per control period independent of how long the episode runs?

    python benchmarks/flatness.py [--holds 1 4 16] [--json FILE] [overrides ...]

Runs the default episode (calibration excluded, images recorded to a temporary directory) once
per ``hold.duration`` in ``--holds`` (s), timing every control period from one recorded state to
the next, and prints per stage the median wall time per period (ms) for each length, plus, for
the longest run's hold, the median over its first and its last tenth: a cost that grows with
the periods already run (a list that grows, a search over the whole history) shows as a ratio
above 1. ``--json`` writes the table.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from hydra import compose, initialize_config_module

from mvsim.vision import vbfm
from mvsim.runner.configure import build_config
from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.data.recorder import Recorder, image_policy


def periods(cfg) -> list[tuple[str, float]]:
    """(stage, wall time s) of every control period of one episode."""
    out: list[tuple[str, float]] = []
    with tempfile.TemporaryDirectory() as tmp, Recorder(Path(tmp), image_policy(cfg.record.images)) as recorder:
        loop = Loop(cfg, vbfm.PAPER, recorder)
        state = recorder.state
        last = [time.perf_counter()]

        def timed_state(record):
            state(record)
            now = time.perf_counter()
            out.append((record["stage"], now - last[0]))
            last[0] = now

        recorder.state = timed_state
        completed, stage, reason = loop.run(episode_stages(), cfg.stop_after)
        recorder.close({})
    if not completed:
        raise SystemExit(f"the episode failed in {stage}: {reason}")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--holds", type=float, nargs="+", default=[1.0, 4.0, 16.0])
    parser.add_argument("--json", type=Path)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    table: dict[str, dict[str, float]] = defaultdict(dict)
    longest = None
    for hold in args.holds:
        with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
            cfg = build_config(compose(config_name="config", overrides=[*args.overrides, f"hold.duration={hold:g}"]))
        rows = periods(cfg)
        by_stage: dict[str, list[float]] = defaultdict(list)
        for stage, wall in rows[1:]:  # the first period pays for the first imports and allocations
            by_stage[stage].append(wall)
        for stage, walls in by_stage.items():
            table[stage][f"hold {hold:g} s"] = statistics.median(walls) * 1e3
        longest = by_stage.get("hold", [])
    heads = [f"hold {h:g} s" for h in args.holds]
    print(f"{'ms per period':<18}" + "".join(f"{h:>12}" for h in heads))
    for stage, row in table.items():
        print(f"{stage:<18}" + "".join(f"{row.get(h, float('nan')):12.2f}" for h in heads))
    result = {"ms_per_period": table}
    if longest:  # not with a stop_after before the hold
        tenth = max(1, len(longest) // 10)
        first, last = statistics.median(longest[:tenth]), statistics.median(longest[-tenth:])
        print(f"hold of {args.holds[-1]:g} s: first tenth {first * 1e3:.2f} ms, last tenth {last * 1e3:.2f} ms per period (ratio {last / first:.2f})")
        result.update(hold_first_tenth_ms=first * 1e3, hold_last_tenth_ms=last * 1e3)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
