"""Wall time of ``.ci/run`` on a fresh clone of this repository's HEAD (issue 25: <= 12 min).

    python benchmarks/tests_time.py [--json FILE] [--keep]

Clones HEAD into a temporary folder and runs its ``.ci/run`` there (a fresh
virtualenv, the README's install, ``lint-imports`` and the README's test
command), recording the wall time, the exit code and the counts pytest printed.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path)
    parser.add_argument("--keep", action="store_true", help="keep the clone and its log")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="mvsim-ci-"))
    clone = tmp / "mvsim"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=clone, capture_output=True, text=True, check=True).stdout.strip()
    t0 = time.perf_counter()
    with open(tmp / "ci.log", "w") as log:
        rc = subprocess.run([str(clone / ".ci" / "run")], cwd=clone, stdout=log, stderr=subprocess.STDOUT).returncode
    wall = time.perf_counter() - t0
    text = (tmp / "ci.log").read_text()
    summary = next((line for line in reversed(text.splitlines()) if re.search(r"\d+ (passed|failed)", line)), "")
    counts = {k: int(n) for n, k in re.findall(r"(\d+) (passed|failed|skipped|errors?)", summary)}
    result = {"commit": head, "wall_s": wall, "exit_code": rc, **counts}
    print(f".ci/run on {head[:10]}: {wall / 60:.1f} min, exit {rc}: {summary.strip('= ')}" + (f"; log {tmp / 'ci.log'}" if args.keep or rc else ""))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    if not args.keep and rc == 0:
        shutil.rmtree(tmp, ignore_errors=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
