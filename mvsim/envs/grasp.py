"""``mvsim/Grasp-v0``: grasp the object at the reference force, hold it, release it, through the camera.

The same plant, camera, vision and VBFM calibration as ``mvsim``'s episode,
one control period a step. :meth:`GraspEnv.reset` builds a fresh plant from
the config and the seed and runs the episode's own first two stages (gripper
position control in the wide view, then camera control: the zoom), so that
an episode starts with the object between the open jaws in the zoomed view.
From there the agent commands the velocities:

- action: ``Box([-1, 1]^4)``, the stage's x and y, each jaw (positive opens) and
  the plunger (positive extends), as fractions of their ``max_velocity`` (m/s);
- observation: the camera's frame (``Box`` uint8, (h, w) / ``downscale``) or, with
  ``observation="features"``, the vision's measurements of it
  (:data:`mvsim.envs.observe.FEATURES`);
- reward, termination: :mod:`mvsim.envs.reward` (the ground truth judges; it is
  in ``info["truth"]``, never in the observation); truncated at ``time_limit``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from mvsim.control.episode import Loop, Step
from mvsim.control.stages import CameraControl, GripperPosition
from mvsim.data.playback import annotate
from mvsim.data.recorder import Memory
from mvsim.envs import observe
from mvsim.envs.reward import Judge, Task
from mvsim.runner.configure import configure
from mvsim.runner.tasks import calibration_for
from mvsim.runner.validate.limits import linear_squeeze_range
from mvsim.sim.state import Command

OBSERVATIONS = ("image", "features")
DEFAULT_TIME_LIMIT = 10.0  # s of simulated time after the zoom


class GraspEnv(gym.Env):
    """The grasp, hold and release of ``mvsim``'s episode as a Gymnasium environment.

    Parameters
    ----------
    overrides : sequence of str
        ``mvsim`` overrides (``camera=microscope``, ``sample_hz=20``); each further
        keyword ``a__b=v`` is the override ``a.b=v``.
    observation : {"image", "features"}
    downscale : int
        Image observations averaged over ``downscale`` x ``downscale`` pixels.
    time_limit : float
        s of simulated time after the zoom before the episode is truncated.
    max_force : float, optional
        N of squeeze that breaks the object (default: its linear range's force,
        ``stiffness x MAX_STRAIN x diameter``, beyond which paper Eq. 6 no longer holds).
    render_mode : {"rgb_array"}, optional
        :meth:`render` returns the playback's annotated frame (RGB).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, overrides: Sequence[str] = (), observation: str = "image", downscale: int = 1, time_limit: float = DEFAULT_TIME_LIMIT,
                 max_force: float | None = None, render_mode: str | None = None, **config: Any):
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)} (got {observation!r})")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be rgb_array or None (got {render_mode!r})")
        if int(downscale) < 1 or not math.isfinite(time_limit) or time_limit <= 0:
            raise ValueError("downscale must be >= 1 and time_limit > 0 s")
        self.cfg = configure([*overrides, *(f"{k.replace('__', '.')}={v}" for k, v in config.items())])
        self.observation, self.downscale, self.render_mode = observation, int(downscale), render_mode
        self.metadata = {**self.metadata, "render_fps": self.cfg.sample_hz}
        g = self.cfg.gripper
        self.max_velocity = np.array([g.stage.max_velocity, g.stage.max_velocity, g.jaws.max_velocity, g.plunger.max_velocity])  # m/s
        self.max_steps = int(math.ceil(time_limit * self.cfg.sample_hz))
        o = self.cfg.object
        self.task = Task(self.cfg.reference_force, self.cfg.force_control.band, max(1, int(math.ceil(self.cfg.hold.duration * self.cfg.sample_hz))),
                         o.stiffness * linear_squeeze_range(o) if max_force is None else float(max_force), o.diameter)
        self.calibration = calibration_for(self.cfg)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        if observation == "features":
            self.observation_space = gym.spaces.Box(observe.LOW, observe.HIGH, dtype=np.float32)
        else:
            w, h = self.cfg.camera.resolution
            self.observation_space = gym.spaces.Box(0, 255, (h // self.downscale, w // self.downscale), np.uint8)
        self.loop: Loop | None = None
        self.judge: Judge | None = None
        self._frame: np.ndarray | None = None  # the rendered frame (what playback shows)
        self._seen: np.ndarray | None = None  # the frame the agent gets (after the camera's faults, faults.*)
        self._obs: np.ndarray | None = None
        self._fault: str | None = None
        self._record: dict | None = None
        self._steps = 0

    # -- the episode ---------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        # The plant's seed: the one given, else one drawn from the environment's own generator.
        run_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31))
        cfg = dataclasses.replace(self.cfg, seed=run_seed)
        self.loop = Loop(cfg, self.calibration, Memory())
        completed, failed, reason = self.loop.run([GripperPosition(), CameraControl()])
        if not completed:
            raise RuntimeError(f"the episode's {failed} stage failed before the grasp: {reason}")
        self.judge = Judge(self.task)
        self._steps = 0
        self._obs = None
        self._take()
        obs, measured = self._observe()
        self._record = self._state(Command(), measured, self.loop.plant.truth())
        return obs, self._info()

    def step(self, action):
        if self.loop is None:
            raise RuntimeError("call reset() before step()")
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * self.max_velocity
        command = Command(vx=float(a[0]), vy=float(a[1]), jaw=float(a[2]), plunger=float(a[3]))
        self.loop.plant.step(command)
        self._steps += 1
        self._take()
        truth = self.loop.plant.truth()
        reward, terminated = self.judge.score(truth)
        truncated = not terminated and self._steps >= self.max_steps
        obs, measured = self._observe()
        self._record = self._state(command, measured, truth)
        return obs, float(reward), bool(terminated), bool(truncated), self._info()

    def render(self):
        if self.render_mode != "rgb_array" or self._frame is None:
            return None
        # Playback annotates the state table's rows: one column per field, "measured.force" and the like.
        row = {f"{k}.{kk}" if isinstance(v, dict) else k: vv for k, v in self._record.items() for kk, vv in (v.items() if isinstance(v, dict) else [(k, v)])}
        return annotate(self._frame, row, self._steps, overlay=True)[:, :, ::-1].copy()

    # -- what is shown and said ------------------------------------------------------------------------
    def _take(self) -> None:
        """Render the plant's state; the frame the agent gets passes the camera's faults, as in the episode."""
        loop = self.loop
        self._frame = loop.render_frame()
        self._seen, self._fault = self._frame, None
        if loop.faults.enabled:
            self._seen, _, self._fault = loop.faults.apply(loop.plant.time, self._frame, loop.camera)

    def _observe(self) -> tuple[np.ndarray, dict[str, float]]:
        loop = self.loop
        if self._seen is None:
            # A lost frame: the agent is shown the last one again, or nothing before the first (info["fault"] says so).
            if self._obs is None:
                self._obs = np.zeros(self.observation_space.shape, self.observation_space.dtype)
            return self._obs, {}
        frame = self._seen
        measured: dict[str, float] = {}
        if self.observation == "features" or self.render_mode is not None:
            vec, marks = observe.measure(loop.vision, frame, loop.camera, self.calibration, loop.cfg.gripper.tip_length, min(self._steps / self.max_steps, 1.0))
            measured = {**dict(zip(observe.FEATURE_NAMES, (float(x) for x in vec))), **marks}
        self._obs = vec if self.observation == "features" else observe.image(frame, self.downscale)
        return self._obs, measured

    def _state(self, command: Command, measured: dict[str, float], truth) -> dict:
        loop = self.loop
        shown = {"force": measured["force_uN"] * 1e-6, "gap": measured["gap_um"] * 1e-6, **{k: measured[k] for k in ("object_u", "object_v", "tips_u", "tips_v")}} if measured.get("measured") else {}
        return loop.state_record(loop.plant.time, self.judge.phase, Step(command, measured=shown), truth)

    def _info(self) -> dict[str, Any]:
        """The phase, the time and the truth (for logging and evaluation; never an observation)."""
        return {"phase": self.judge.phase, "t": self.loop.plant.time, "steps": self._steps, "broken": self.judge.broken, "fault": self._fault,
                "truth": self._record["true"]}
