"""The scripted baseline of ``mvsim/Grasp-v0``: the paper's controllers driven through the env's interface.

:class:`PaperPolicy` runs the episode's own stages after the zoom (jaw position
control, force control, hold, release; :mod:`mvsim.control.stages`) on the
frames the environment returns, with a vision of its own, and turns each
stage's command into the normalised action. It reads the camera model (the
zoomed view's focal length and pixel size, a setting the camera was commanded
to, not a measurement) and the VBFM calibration from the environment; never
its plant.
"""

from __future__ import annotations

import numpy as np

from mvsim.control.episode import StageBase
from mvsim.control.release import Release
from mvsim.control.stages import ForceControl, Hold, JawPosition
from mvsim.vision.pipeline import Vision


class _Context:
    """What the stages read of a loop: the config, the camera, a vision, the calibration, shared state."""

    def __init__(self, env) -> None:
        self.cfg = env.cfg
        self.hz = env.cfg.sample_hz
        self.period = 1.0 / self.hz
        self.camera = self.frame_camera = env.loop.camera
        self.calibration = env.calibration
        self.vision = Vision(env.cfg.vision, env.cfg.gripper)
        self.object_length: float | None = None
        self.length_measurements = 0
        self.force_controller = None
        # The env starts at jaw positioning: no tracked object's velocity for the stage to keep.
        self.follow: tuple[float, float] | None = None


class PaperPolicy:
    """``action = policy(observation)`` for an image observation at full resolution; :meth:`reset` after the env's."""

    def __init__(self, env) -> None:
        self.env = env.unwrapped
        if self.env.observation != "image" or self.env.downscale != 1:
            raise ValueError("the paper's stages measure full-resolution frames: observation='image', downscale=1")
        self.stages: list[StageBase] = []
        self.context: _Context | None = None

    def reset(self) -> None:
        self.context = _Context(self.env)
        self.stages = [JawPosition(), ForceControl(), Hold(), Release()]
        self.stages[0].start(self.context)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        if self.context is None:
            self.reset()
        if not self.stages:
            return np.zeros(4, np.float32)
        step = self.stages[0].step(self.context, observation)
        if step.done:
            self.stages.pop(0)
            if self.stages:
                self.stages[0].start(self.context)
        c = step.command
        return (np.array([c.vx, c.vy, c.jaw, c.plunger]) / self.env.max_velocity).astype(np.float32)
