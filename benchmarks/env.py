"""Steps per second of CPU of ``mvsim/Grasp-v0``, with feature and with image observations (issue 26).

    python benchmarks/env.py [--steps 300] [--repeat 3] [--json FILE]

Each repeat resets with a new seed and steps a fixed action (the jaws closing
slowly, the stage still) until ``--steps`` steps have run, resetting when an
episode ends; the reset (gripper positioning and the zoom) is timed apart.
Process CPU time, median over the repeats; images at the camera's 1000x1000 px.
Also the scripted baseline's and a random policy's return (seed 0).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import mvsim.envs  # noqa: F401  (registers mvsim/Grasp-v0)
from mvsim.envs import ENV_ID, PaperPolicy

ACTION = np.array([0.0, 0.0, -0.01, 0.0], np.float32)


def steps_per_second(observation: str, steps: int, seed: int) -> tuple[float, float]:
    env = gym.make(ENV_ID, observation=observation)
    t = time.process_time()
    env.reset(seed=seed)
    reset_s = time.process_time() - t
    cpu = 0.0
    for _ in range(steps):
        t = time.process_time()
        _, _, term, trunc, _ = env.step(ACTION)
        cpu += time.process_time() - t
        if term or trunc:
            env.reset(seed=seed + 1)
    env.close()
    return steps / cpu, reset_s


def episode_return(policy: str) -> tuple[float, str, int]:
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    act = PaperPolicy(env) if policy == "paper" else None
    if act is not None:
        act.reset()
    env.action_space.seed(0)
    total, n = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(act(obs) if act is not None else env.action_space.sample())
        total, n = total + r, n + 1
        if term or trunc:
            return total, ("broken" if info["broken"] else info["phase"]), n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    result: dict = {"steps": args.steps, "repeats": args.repeat}
    for observation in ("features", "image"):
        runs = [steps_per_second(observation, args.steps, 10 * k) for k in range(args.repeat)]
        result[f"{observation}_steps_per_cpu_s"] = statistics.median(r[0] for r in runs)
        result[f"{observation}_reset_cpu_s"] = statistics.median(r[1] for r in runs)
        print(f"{observation}: {result[f'{observation}_steps_per_cpu_s']:.0f} steps per s of CPU; reset {result[f'{observation}_reset_cpu_s']:.2f} s")
    for policy in ("paper", "random"):
        ret, end, n = episode_return(policy)
        result[f"{policy}_return"], result[f"{policy}_end"], result[f"{policy}_steps"] = ret, end, n
        print(f"{policy} policy: return {ret:.1f} over {n} steps, ended {end}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
