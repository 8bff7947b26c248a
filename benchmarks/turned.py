"""A turned gripper's episode against a straight one's, A/B interleaved in one process, in CPU time.

    python benchmarks/turned.py [--pairs 5] [--angle 0.1] [--json FILE]

Each pair runs the default episode (images recorded, calibration excluded) and the same episode
with ``gripper.angle=ANGLE``, one after the other in this process, and takes the ratio of their
process CPU times per simulated second. On a shared machine two runs minutes apart differ by a
third; two runs side by side in one process meet the same load, so the pairs' median ratio is the
turned gripper's own cost (issue 25: within 1.3x). ``--json`` writes the ratios and their median.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from hydra import compose, initialize_config_module

from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.data.recorder import Recorder, image_policy
from mvsim.runner.configure import build_config
from mvsim.vision import vbfm


def cpu_per_simulated_s(cfg) -> float:
    """Process CPU time of one episode's loop per simulated second, s/s."""
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp), image_policy(cfg.record.images))
        loop = Loop(cfg, vbfm.PAPER, recorder)
        t0 = time.process_time()
        completed, _, _ = loop.run(episode_stages(), cfg.stop_after)
        cpu = time.process_time() - t0
        recorder.close({})
    if not completed:
        raise RuntimeError("the episode did not complete")
    return cpu / loop.plant.time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--angle", type=float, default=0.1, help="rad")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        straight = build_config(compose(config_name="config"))
        turned = build_config(compose(config_name="config", overrides=[f"gripper.angle={args.angle}"]))
    ratios, costs = [], []
    for _ in range(args.pairs):
        a, b = cpu_per_simulated_s(straight), cpu_per_simulated_s(turned)
        ratios.append(b / a)
        costs.append((a, b))
    result = {
        "angle_rad": args.angle,
        "pairs": args.pairs,
        "ratio_median": statistics.median(ratios),
        "ratios": ratios,
        "cpu_s_per_simulated_s": [{"straight": a, "turned": b} for a, b in costs],
    }
    print(f"turned ({args.angle} rad) / straight CPU time: median {result['ratio_median']:.2f} over {args.pairs} pairs ({min(ratios):.2f}-{max(ratios):.2f})")
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
