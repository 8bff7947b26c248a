"""Measured position resolution of a gap method: known sub-pixel jaw steps in rendered frames.

The paper defines the resolution of the centre-point method as half a pixel
and of find-peaks as a pixel (Sec. 3.5); here it is measured. One jaw of the
aligned, open gripper in the zoomed view is moved by a step ``delta`` from
``POSITIONS`` starting points spread over one pixel; a method resolves
``delta`` when every such move changes its measured gap the right way by at
least half of ``delta``. The measured resolution is the smallest step of
``STEPS_PX`` it resolves. Every measurement is a single frame, as in the
closed loop, so a noisy camera resolves only steps that stand out of its
noise; the noise is the standard deviation of ``NOISE_REPEATS`` measurements
of one scene. Frames are rendered with the run's camera (noise, blur) from a
generator of their own, seeded from the run's seed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.schema import Config, GapMethod
from mvsim.schema.seeding import component_rng
from mvsim.sim.geometry import GripperPose, aligned_pose, plane_z, undeformed, world_scene
from mvsim.sim.scene import Scene, Shape
from mvsim.vision.pipeline import FLAT_FIELD_FRAMES, Vision

STEPS_PX = (0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 0.75, 1.0)  # candidate steps, px of the zoomed camera
POSITIONS = 10  # starting points per step, spread over one pixel
NOISE_REPEATS = 16  # frames of one scene for the noise figure


@dataclass(frozen=True)
class Resolution:
    """What a gap method resolves, measured in rendered frames."""

    method: str
    step_um: float | None  # smallest resolved step, um; None if no candidate step is resolved
    step_px: float | None
    noise_um: float  # std of one gap measurement of one scene at the camera's noise, um


def _scene(cfg: Config, pose: GripperPose, jaw_shift: float) -> Scene:
    """The aligned scene with the upper (left) jaw moved ``jaw_shift`` m away from the axis."""
    scene = world_scene(cfg.gripper, pose, undeformed(cfg.gripper, cfg.object, cfg.scene), cfg.object.position[2], cfg.scene)
    c, s = np.cos(pose.angle), np.sin(pose.angle)
    normal = np.array([-s, c]) * jaw_shift
    return Scene(tuple(Shape(sh.name, sh.polygon + normal, sh.grey, sh.heights) if sh.name == "jaw_left" else sh for sh in scene.shapes))


def measure(cfg: Config, method: GapMethod) -> Resolution:
    """The measured resolution and noise of ``method`` with the run's zoomed camera.

    It depends only on the camera, the scene, the vision, the geometry and the
    seed: a worker that runs many jobs of a sweep measures each once.
    """
    key = inputs(cfg, method)
    if key not in _MEASURED:
        _MEASURED[key] = _measure(cfg, method)
    return _MEASURED[key]


_MEASURED: dict[str, Resolution] = {}


def inputs(cfg: Config, method: GapMethod) -> str:
    """Everything the measurement depends on, as text: the key of its caches."""
    return repr((cfg.camera, cfg.gripper, cfg.object, cfg.scene, cfg.vision, cfg.seed, method))


def _measure(cfg: Config, method: GapMethod) -> Resolution:
    _, cam = Camera.views(cfg.camera, plane_z(cfg.gripper))
    res = cam.position_resolution
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, f"resolution-{method.name}"))
    vision = Vision(dataclasses.replace(cfg.vision, gap_method=method), cfg.gripper)
    # Jaws a little wider than the object, as near contact: the tip regions hold object and background.
    pose = dataclasses.replace(aligned_pose(cfg.gripper, cfg.object), jaw_gap=cfg.object.diameter / 2.0 + 5e-6)
    # As in the episode: a flat field of the empty view, then the jaws' widths on a frame of the camera.
    flat = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "flat field"))
    vision.set_flat_field([flat.render(Scene(()), cam) for _ in range(FLAT_FIELD_FRAMES)])

    def view(shift_px: float) -> np.ndarray:
        return vision.observe(renderer.render(_scene(cfg, pose, shift_px * res), cam), cam).frame

    vision.measure_widths(view(0.0), cam)

    def gap(shift_px: float) -> float:
        return vision.gap(view(shift_px), cam).gap

    step = None
    for delta in STEPS_PX:
        starts = np.arange(POSITIONS) / POSITIONS
        if all(gap(x + delta) - gap(x) >= 0.5 * delta for x in starts):
            step = delta
            break
    samples = [gap(0.0) for _ in range(NOISE_REPEATS)]
    return Resolution(method.name, None if step is None else step * res * 1e6, step, float(np.std(samples)) * res * 1e6)
