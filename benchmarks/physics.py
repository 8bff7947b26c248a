"""Cost of one control period of physics (all substeps) for the default scenario, in us of process CPU time.

    python benchmarks/physics.py [--periods 300]

Three phases: the gripper moving freely, the jaws squeezing the object (contacts
and adhesion bonds active), and the truth read-out done once per period.
"""

from __future__ import annotations

import argparse
import time

from mvsim.schema import Config
from mvsim.sim.geometry import aligned_pose
from mvsim.sim.state import Command
from mvsim.sim.plant import Plant
from mvsim.schema.seeding import component_rng


def _per_period(plant: Plant, command: Command, periods: int) -> float:
    t0 = time.process_time()
    for _ in range(periods):
        plant.step(command)
    return (time.process_time() - t0) / periods * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--periods", type=int, default=300)
    args = parser.parse_args()
    print(f"{'sample_hz':>9} {'substeps':>8} {'free us':>9} {'squeeze us':>10} {'truth us':>9}")
    for hz in (10, 20, 30, 40):
        cfg = Config()
        free = Plant(cfg.gripper, cfg.object, hz, cfg.physics.max_step, component_rng(0, "plant"))
        free_us = _per_period(free, Command(vx=1e-3, vy=-0.5e-3), args.periods)
        pose = aligned_pose(cfg.gripper, cfg.object)
        cfg.gripper.position = [pose.x, pose.y, cfg.gripper.position[2]]
        cfg.gripper.jaw_gap = cfg.object.diameter / 2 + 1e-6
        squeeze = Plant(cfg.gripper, cfg.object, hz, cfg.physics.max_step, component_rng(0, "plant"))
        # 20 um of squeeze spread over the periods: contacts all the time, within the linear range.
        squeeze_us = _per_period(squeeze, Command(jaw=-10e-6 * hz / args.periods), args.periods)
        t0 = time.process_time()
        for _ in range(args.periods):
            squeeze.truth()
        truth_us = (time.process_time() - t0) / args.periods * 1e6
        print(f"{hz:>9} {free.substeps:>8} {free_us:>9.0f} {squeeze_us:>10.0f} {truth_us:>9.0f}")


if __name__ == "__main__":
    main()
