"""Episode fingerprints: the sha256 of every recorded field, frame and metric of a few seeded runs.

A refactoring that must change nothing (issue 24: the layout) is checked by
writing the fingerprints before it and comparing after::

    python benchmarks/fingerprints.py --out /tmp/before.json
    ... change the code ...
    python benchmarks/fingerprints.py --check /tmp/before.json

The scenarios cover each layer: the ideal and the microscope camera, a turned
gripper, the piezo actuators, each force controller family, a soft material,
a slow sample rate and the automatic calibration.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

SCENARIOS: dict[str, list[str]] = {
    "default": [],
    "microscope": ["camera=microscope", "stop_after=hold"],
    "realistic": ["+plant=realistic", "stop_after=force_control"],
    "turned": ["gripper.angle=0.1", "stop_after=force_control"],
    "positional_pid_10hz": ["controller/force=positional_pid", "sample_hz=10", "stop_after=hold"],
    "hydrogel": ["object=hydrogel", "stop_after=hold"],
    "seed_7": ["seed=7", "vbfm.calibration=paper"],
}


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def fingerprint(overrides: list[str], out: Path) -> dict[str, str]:
    """sha256 of each recorded column (raw units), of the frames in order, and of metrics.json."""
    import mvsim

    run = mvsim.run(overrides, out=out)
    prints: dict[str, str] = {"status": run.status}
    table = run.to_pandas(units=False)
    for name in table.columns:
        column = table[name]
        values = column.to_numpy()
        data = values.tobytes() if values.dtype != object else json.dumps([str(v) for v in values]).encode()
        prints[f"field:{name}"] = _sha(data)
    frames = hashlib.sha256()
    count = 0
    for t, image in run.frames():
        frames.update(np.float64(t).tobytes())
        frames.update(np.ascontiguousarray(image).tobytes())
        count += 1
    prints["frames"] = f"{count}:{frames.hexdigest()}"
    metrics = out / "metrics.json"
    prints["metrics"] = _sha(metrics.read_bytes()) if metrics.exists() else "-"
    return prints


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the fingerprints here (JSON)")
    parser.add_argument("--check", type=Path, help="compare with fingerprints written before; exit 1 on any difference")
    parser.add_argument("--only", nargs="*", default=None, help="scenario names (default: all)")
    args = parser.parse_args(argv)
    names = args.only or list(SCENARIOS)
    got: dict[str, dict[str, str]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            got[name] = fingerprint(SCENARIOS[name], Path(tmp) / name)
            print(f"{name}: {len(got[name])} fingerprints", flush=True)
    if args.out:
        args.out.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
    if args.check:
        want = json.loads(args.check.read_text())
        bad = [f"{n}/{k}" for n in names for k in sorted(set(want.get(n, {})) | set(got[n])) if want.get(n, {}).get(k) != got[n].get(k)]
        total = sum(len(got[n]) for n in names)
        print(f"{total - len(bad)} of {total} fingerprints identical" + (f"; differ: {' '.join(bad[:20])}" if bad else ""))
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
