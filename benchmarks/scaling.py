"""Cost per control period against image resolution and sample frequency.

    python benchmarks/scaling.py [--repeat 3] [--json FILE]

Runs the default episode (images recorded) with the view kept: at N x N px the pixel is
1000 / N um, so the scene is the same and only the pixel count changes. Then the default
resolution at 10-200 Hz (rates past the presets' 40 Hz keep the 30 Hz loop gain per sample).
Prints, per setting, the median cost per period of each part (ms) and the real-time factor;
a setting whose episode fails (at 500 x 500 px the vision does not find the jaws) says so.
Each setting runs in a fresh process, so that no setting pays for another's caches.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

EPISODE = Path(__file__).with_name("episode.py")
RESOLUTIONS = (500, 1000, 2000)  # px, square
RATES = (10, 20, 30, 40, 100, 200)  # Hz


def measure(overrides: list[str], repeat: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "result.json"
        subprocess.run([sys.executable, str(EPISODE), "--repeat", str(repeat), "--json", str(out), *overrides], check=True, stdout=subprocess.DEVNULL)
        return json.loads(out.read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    settings = [(f"{n}x{n} px, 30 Hz", [f"camera.resolution=[{n},{n}]", f"camera.pixel_size={1e-6 * 1000 / n:g}"]) for n in RESOLUTIONS]
    settings += [(f"1000x1000 px, {hz} Hz", [f"sample_hz={hz}"]) for hz in RATES if hz != 30]
    rows = []
    print(f"{'setting':<22}{'physics':>9}{'render':>9}{'vision':>9}{'record':>9}{'total ms':>10}{'x real time':>12}{'completed':>10}")
    for name, overrides in settings:
        r = measure(overrides, args.repeat)
        c = r["cost_per_period_ms"]
        total = sum(c.values())
        rows.append({"setting": name, "overrides": overrides, **r})
        if not r["completed"]:
            print(f"{name:<22}  the episode did not complete: its costs are not comparable", flush=True)
            continue
        print(f"{name:<22}{c['physics']:9.2f}{c['render']:9.2f}{c['vision']:9.2f}{c['recording']:9.2f}{total:10.2f}{r['real_time_factor_median']:12.1f}{str(r['completed']):>10}", flush=True)
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
