"""CPU time of one ``mvsim`` process beyond its episode, with the cache cold and warm.

    python benchmarks/process.py [--repeat 5] [--json FILE] [overrides ...]

Each repeat runs ``mvsim OVERRIDES`` in a fresh process that times its own parts in process CPU
time (``time.process_time``: every thread of it): the imports of the command, the episode's
loop (``Loop.run`` of the episode, the calibration's loops apart), the automatic calibration,
the resolution measurement, and the rest (composition, validation, writing the results).
``cold`` runs with an empty cache folder, ``warm`` with the one the cold run filled (the
calibration and resolution reused, bit for bit). The timers wrap mvsim's functions here, in
the child process, outside the library. ``--json`` writes the medians over the repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r"""
import json, sys, time
t0 = time.process_time()
from mvsim.runner import cli
imports = time.process_time() - t0
from mvsim.control import episode
from mvsim.runner import tasks
spent = {"calibration": 0.0, "resolution": 0.0, "episode": 0.0}
inside = []

def timed(name, fn):
    def wrapper(*a, **k):
        inside.append(name)
        s = time.process_time()
        try:
            return fn(*a, **k)
        finally:
            inside.pop()
            spent[name] += time.process_time() - s
    return wrapper

run = episode.Loop.run
def loop_run(self, *a, **k):
    s = time.process_time()
    try:
        return run(self, *a, **k)
    finally:
        if "calibration" not in inside:
            spent["episode"] += time.process_time() - s
episode.Loop.run = loop_run
tasks.calibrate = timed("calibration", tasks.calibrate)
tasks.resolution.measure = timed("resolution", tasks.resolution.measure)
code = cli.run_command(sys.argv[1:])
total = time.process_time() - t0
print(json.dumps({"code": code, "total": total, "imports": imports, **spent}))
"""


def one(overrides: list[str], cache_dir: Path, out: Path, python: str = sys.executable, env: dict[str, str] | None = None) -> dict:
    """One ``mvsim OVERRIDES`` process's parts, s of CPU (``python`` and ``env``: another commit's, for an A/B)."""
    env = {**(os.environ if env is None else env), "MVSIM_CACHE_DIR": str(cache_dir)}
    env.pop("MVSIM_NO_CACHE", None)
    # Run from the cache's folder: ``python -c`` puts the working directory first on sys.path, and a
    # checkout there would shadow the code PYTHONPATH names (an A/B against another commit).
    proc = subprocess.run([python, "-c", CHILD, *overrides, f"hydra.run.dir={out}", "overwrite=true"], capture_output=True, text=True, env=env, timeout=900,
                          cwd=cache_dir.parent)
    line = proc.stdout.strip().splitlines()[-1]
    r = json.loads(line)
    if r["code"] != 0:
        raise SystemExit(f"mvsim failed: {proc.stderr[-2000:]}")
    r["beyond_episode"] = r["total"] - r["episode"]
    r["other"] = r["beyond_episode"] - r["imports"] - r["calibration"] - r["resolution"]
    return r


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", type=Path)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args(argv)
    runs: dict[str, list[dict]] = {"cold": [], "warm": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            cache_dir = Path(tmp) / f"cache{i}"
            for kind in ("cold", "warm"):  # interleaved: the machine's load drifts
                runs[kind].append(one(args.overrides, cache_dir, Path(tmp) / f"run{i}-{kind}"))
    keys = ["total", "imports", "episode", "calibration", "resolution", "other", "beyond_episode"]
    out = {"overrides": args.overrides, "repeat": args.repeat, "unit": "s of process CPU time, median"}
    for kind, rs in runs.items():
        out[kind] = {k: round(statistics.median(r[k] for r in rs), 3) for k in keys}
        print(kind + ": " + ", ".join(f"{k} {out[kind][k]:.2f}" for k in keys))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
