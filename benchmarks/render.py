"""Milliseconds per 1000x1000 frame for the default scene, before and after camera control.

    python benchmarks/render.py [--frames 200]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mvsim.schema import Config
from mvsim.sim.geometry import aligned_pose, initial_scene
from mvsim.runner.preview import cameras
from mvsim.imaging.render import Renderer
from mvsim.sim.scene import Scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=200)
    args = parser.parse_args()
    cfg = Config()
    before, after = cameras(cfg)
    cases = [
        ("initial view", before, initial_scene(cfg.gripper, cfg.object, cfg.scene), 0.0, 0.0),
        ("zoomed view", after, initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), 0.0, 0.0),
        ("zoomed view, blur 1 px", after, initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), 0.0, 1.0),
        ("zoomed view, noise 2", after, initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), 2.0, 0.0),
    ]
    for name, cam, scene, noise, blur in cases:
        r = Renderer(cam.resolution, cfg.scene.background, noise, blur, np.random.default_rng(0))
        r.render(scene, cam)
        t0 = time.perf_counter()
        for _ in range(args.frames):
            r.render(scene, cam)
        ms = (time.perf_counter() - t0) / args.frames * 1e3
        t0 = time.perf_counter()
        for k in range(args.frames):
            # A scene that changes every frame: the outline bands are computed anew.
            moved = Scene(tuple(s.moved(((k + 1) * 1e-9, (k + 1) * 1e-9)) for s in scene.shapes))
            r.render(moved, cam)
        fresh = (time.perf_counter() - t0) / args.frames * 1e3
        print(f"{name:<24} {ms:6.2f} ms/frame unchanged, {fresh:6.2f} ms/frame moving")


if __name__ == "__main__":
    main()
