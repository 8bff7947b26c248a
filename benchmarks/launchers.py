"""A sweep's wall time with Hydra's basic launcher (one job after another) against joblib's workers.

    python benchmarks/launchers.py [--runs 6] [--jobs 2] [--json FILE] [overrides ...]

Runs the same multirun twice as a user does, ``mvsim -m`` in a fresh process each time: ``--runs``
default episodes differing only in their seed (``record.images=none``), first with
``hydra/launcher=basic``, then with ``hydra/launcher=joblib hydra.launcher.n_jobs=--jobs``, each
into its own temporary directory. Prints both wall times (process start, imports, Hydra's job
set-up and the runs' own calibrations included) and the speed-up; ``--json`` writes them. Both
sweeps must complete every run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MVSIM = Path(sys.executable).with_name("mvsim")


def sweep(launcher: list[str], runs: int, overrides: list[str]) -> float:
    """Wall time of one ``mvsim -m`` sweep over ``runs`` seeds, s."""
    with tempfile.TemporaryDirectory() as tmp:
        seeds = ",".join(str(i) for i in range(runs))
        cmd = [str(MVSIM), "-m", f"seed={seeds}", "record.images=none", f"hydra.sweep.dir={tmp}/sweep", *launcher, *overrides]
        t0 = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
        completed = sum(json.loads(p.read_text()).get("status") == "completed" for p in Path(tmp, "sweep").glob("*/status.json"))
        if completed != runs:
            raise SystemExit(f"{' '.join(launcher)}: {completed} of {runs} runs completed")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=6)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", type=Path)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    basic = sweep(["hydra/launcher=basic"], args.runs, args.overrides)
    joblib = sweep(["hydra/launcher=joblib", f"hydra.launcher.n_jobs={args.jobs}"], args.runs, args.overrides)
    result = {"runs": args.runs, "jobs": args.jobs, "overrides": args.overrides, "basic_wall_s": basic, "joblib_wall_s": joblib, "speedup": basic / joblib}
    print(f"{args.runs} runs: basic launcher {basic:.1f} s, joblib with {args.jobs} workers {joblib:.1f} s: {basic / joblib:.2f}x")
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
