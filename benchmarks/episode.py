"""Real-time factor of the default episode, in-process, with images recorded.

    python benchmarks/episode.py [--sample-hz 30] [overrides ...]

Prints simulated s / wall s for the episode loop and the cost per control
period split into physics, render, vision, control and recording. The split
wraps the loop's parts with timers here, outside the library.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from hydra import compose, initialize_config_module

from mvsim import vbfm
from mvsim.cli import build_config
from mvsim.episode import Loop, episode_stages
from mvsim.recorder import Recorder, image_policy
from mvsim.tasks import calibrate

COST = defaultdict(float)


def timed(name, fn):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            COST[name] += time.perf_counter() - t0

    return wrapper


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3, help="runs; the fastest is reported (the machine is shared)")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        cfg = build_config(compose(config_name="config", overrides=args.overrides))
    runs = [run(cfg) for _ in range(args.repeat)]
    factors = sorted(r[0] for r in runs)
    best = max(runs, key=lambda r: r[0])
    print(f"real-time factor over {args.repeat} runs: best {factors[-1]:.1f}x, median {factors[len(factors) // 2]:.1f}x, worst {factors[0]:.1f}x")
    print(best[1])


def run(cfg) -> tuple[float, str]:
    COST.clear()
    t0 = time.perf_counter()
    if cfg.vbfm.calibration == "auto":
        cal, _, cal_loop = calibrate(cfg, auto=True)
        cal_sim = cal_loop.plant.time
    else:
        cal, cal_sim = vbfm.PAPER, 0.0
    cal_wall = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp), image_policy(cfg.record.images))
        loop = Loop(cfg, cal, recorder)
        plant, vision = loop.plant, loop.vision
        plant.step = timed("physics", plant.step)
        plant.truth = timed("physics", plant.truth)
        loop.render_frame = timed("render", loop.render_frame)
        for name in ("observe", "levels", "object_centre", "object_length", "object_ends", "find_jaws", "gap", "measure_widths", "plunger_front", "object_touches_jaws"):
            setattr(vision, name, timed("vision", getattr(vision, name)))
        recorder.frame = timed("recording", recorder.frame)
        recorder.state = timed("recording", recorder.state)
        stages = episode_stages()
        for stage in stages:
            stage.step = timed("stage", stage.step)
        t0 = time.perf_counter()
        completed, failed, reason = loop.run(stages, cfg.stop_after)
        wall = time.perf_counter() - t0
        close0 = time.perf_counter()
        recorder.close({})
        COST["recording"] += time.perf_counter() - close0
        wall += time.perf_counter() - close0
        sizes = {p.name: p.stat().st_size for p in Path(tmp).glob("*.mcap")}
    periods = len(recorder.records)
    sim = plant.time
    COST["control"] = COST.pop("stage") - COST["vision"]
    lines = [f"episode: {sim:.2f} s simulated in {wall:.2f} s wall at {cfg.sample_hz:g} Hz: real-time factor {sim / wall:.1f}x  (completed: {completed})"]
    lines.append(f"calibration first: {cal_sim:.2f} s simulated in {cal_wall:.2f} s wall; both together {(sim + cal_sim) / (wall + cal_wall):.1f}x")
    lines.append(f"per control period ({periods} periods, {plant.substeps} physics substeps each):")
    for name in ("physics", "render", "vision", "control", "recording"):
        lines.append(f"  {name:<10} {COST[name] / periods * 1e3:7.3f} ms")
    other = wall - sum(COST[n] for n in ("physics", "render", "vision", "control", "recording"))
    lines.append(f"  {'other':<10} {other / periods * 1e3:7.3f} ms")
    lines.append("files: " + ", ".join(f"{k} {v / 1e6:.2f} MB" for k, v in sorted(sizes.items())))
    return sim / wall, "\n".join(lines)


if __name__ == "__main__":
    main()
