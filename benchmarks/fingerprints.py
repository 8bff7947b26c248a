"""Episode fingerprints: the sha256 of every recorded field, frame and metric of a few seeded runs.

A refactoring that must change nothing (issue 24: the layout) is checked by
writing the fingerprints before it and comparing after::

    python benchmarks/fingerprints.py --out /tmp/before.json
    ... change the code ...
    python benchmarks/fingerprints.py --check /tmp/before.json

``--check`` also lists each metric whose value changed, with its relative change
(issue 25: which speed-up changed which numbers, and by how much).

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
    return prints, (_numbers(json.loads(metrics.read_text())) if metrics.exists() else {})


def _numbers(tree, prefix: str = "") -> dict[str, float]:
    """The numeric leaves of a metrics tree, by dotted key."""
    out: dict[str, float] = {}
    items = tree.items() if isinstance(tree, dict) else enumerate(tree) if isinstance(tree, list) else ()
    for k, v in items:
        key = f"{prefix}{k}"
        if isinstance(v, (dict, list)):
            out.update(_numbers(v, key + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[key] = float(v)
    return out


def changes(want: dict[str, float], got: dict[str, float]) -> list[str]:
    """The metrics whose value changed: key, before, after, relative change."""
    rows = []
    for k in sorted(set(want) & set(got)):
        a, b = want[k], got[k]
        if a != b:
            rel = abs(b - a) / abs(a) if a else float("inf")
            rows.append(f"  {k}: {a:.6g} -> {b:.6g} ({rel:.2e} relative)")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the fingerprints here (JSON)")
    parser.add_argument("--check", type=Path, help="compare with fingerprints written before; exit 1 on any difference")
    parser.add_argument("--only", nargs="*", default=None, help="scenario names (default: all)")
    parser.add_argument("--extra", nargs="*", default=[], help="overrides added to every scenario (e.g. vision.axis_frames=0: one change at a time)")
    args = parser.parse_args(argv)
    names = args.only or list(SCENARIOS)
    got: dict[str, dict[str, str]] = {}
    values: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            got[name], values[name] = fingerprint(SCENARIOS[name] + args.extra, Path(tmp) / name)
            print(f"{name}: {len(got[name])} fingerprints", flush=True)
    if args.out:
        args.out.write_text(json.dumps({"fingerprints": got, "metrics": values}, indent=1, sort_keys=True) + "\n")
    if args.check:
        before = json.loads(args.check.read_text())
        want = before["fingerprints"]
        bad = [f"{n}/{k}" for n in names for k in sorted(set(want.get(n, {})) | set(got[n])) if want.get(n, {}).get(k) != got[n].get(k)]
        total = sum(len(got[n]) for n in names)
        print(f"{total - len(bad)} of {total} fingerprints identical" + (f"; differ: {' '.join(bad[:20])}" if bad else ""))
        for n in names:
            rows = changes(before.get("metrics", {}).get(n, {}), values[n])
            if rows:
                print(f"{n}: {len(rows)} metrics changed")
                print("\n".join(rows))
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
