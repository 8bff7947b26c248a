"""``mvsim-reproduce [--out reports/paper] [--jobs N]``: every experiment, then the report.

Runs each experiment of conf/experiment/ as a Hydra multirun (joblib launcher,
``--jobs`` worker processes), showing runs done of total with the elapsed
time, then builds ``index.html`` and ``report.pdf`` from the runs it wrote.
"""

from __future__ import annotations

import argparse
import itertools
import os
import subprocess
import sys
import time
from pathlib import Path

from omegaconf import OmegaConf

from mvsim import report

EXPERIMENTS = ["gripper_position", "camera_control", "camera_original", "jaw_position", "force_control", "calibration", "stability", "showcase", "original_generation"]


def experiment_size(name: str) -> int:
    """Number of runs an experiment's sweep expands to."""
    from importlib.resources import files

    cfg = OmegaConf.load(str(files("mvsim.conf") / "experiment" / f"{name}.yaml"))
    params = OmegaConf.select(cfg, "hydra.sweeper.params") or {}
    return max(1, len(list(itertools.product(*[str(v).split(",") for v in params.values()]))))


def finished(sweep_dir: Path) -> int:
    return sum(1 for p in sweep_dir.glob("*/") if (p / "metrics.json").exists() or (p / "error.txt").exists())


def run_experiment(name: str, sweep_dir: Path, jobs: int, done_before: int, total: int, t0: float) -> int:
    mvsim = Path(sys.executable).with_name("mvsim")
    cmd = [str(mvsim), "-m", f"experiment={name}", f"hydra.sweep.dir={sweep_dir}", f"hydra.launcher.n_jobs={jobs}"]
    log = (sweep_dir.parent / f"{name}.log").open("w")
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    last = None
    while proc.poll() is None:
        done = done_before + finished(sweep_dir)
        if done != last:
            print(f"  runs done {done}/{total}  ({name})  elapsed {time.perf_counter() - t0:.0f} s", flush=True)
            last = done
        time.sleep(0.5)
    log.close()
    return proc.returncode


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mvsim-reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("reports/paper"))
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--only", nargs="*", choices=EXPERIMENTS, help="a subset of the experiments")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        print("mvsim-reproduce: error: --jobs must be >= 1", file=sys.stderr)
        return 2
    names = args.only or EXPERIMENTS
    runs_dir = args.out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    total = sum(experiment_size(n) for n in names)
    print(f"mvsim-reproduce: {len(names)} experiments, {total} runs, {args.jobs} jobs -> {args.out}")
    t0 = time.perf_counter()
    done = 0
    failed = []
    for name in names:
        sweep = runs_dir / name
        if sweep.exists():
            # A previous reproduction's runs are kept, not mixed in: move them aside.
            sweep.rename(runs_dir / f"{name}.previous-{int(time.time())}")
        rc = run_experiment(name, sweep, args.jobs, done, total, t0)
        done += finished(sweep)
        if rc != 0:
            failed.append(name)
            print(f"  {name}: mvsim exited {rc}; see {runs_dir / (name + '.log')}", flush=True)
    print(f"  runs done {done}/{total}  elapsed {time.perf_counter() - t0:.0f} s", flush=True)
    summary = report.build([runs_dir / n for n in names if (runs_dir / n).exists()], args.out)
    wall = time.perf_counter() - t0
    size = sum(p.stat().st_size for p in args.out.rglob("*") if p.is_file())
    print(f"report: {args.out / 'index.html'} and {args.out / 'report.pdf'} ({summary['runs']} runs, {summary['failed']} failed or incomplete)")
    print(f"wall time {wall:.0f} s, outputs {size / 1e6:.1f} MB")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
