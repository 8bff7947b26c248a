"""The closed loop: stages (paper Fig. 4) run by one control-period loop.

One period: render the frame of the plant's state at t_k, measure it,
compute the stage's command, record, and apply the command over
[t_k, t_k+1] (a one-sample delay). Stages see frames, the current camera
model and the calibration only; ground truth is recorded beside. The
stages themselves are in :mod:`mvsim.control.stages`."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from mvsim.control.controllers import Controller
from mvsim.data.recorder import Memory
from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.schema import Config, Stage
from mvsim.schema.seeding import component_rng
from mvsim.sim.faults import Faults
from mvsim.sim.geometry import plane_z
from mvsim.sim.plant import Plant, snapshot
from mvsim.sim.scene import Scene
from mvsim.sim.state import Command, GroundTruth
from mvsim.vision.features import VisionError
from mvsim.vision.pipeline import FLAT_FIELD_FRAMES, Vision
from mvsim.vision.vbfm import Calibration

STOP = Command()


MIN_TIMEOUT_PERIODS = 20


@dataclass
class Step:
    """What a stage made of one frame."""

    command: Command
    done: bool = False
    measured: dict[str, Any] = field(default_factory=dict)
    controller: dict[str, Any] = field(default_factory=dict)


class StageFailure(RuntimeError):
    """A stage cannot finish (object lost, timeout)."""


class Loop:
    """The objects one run is made of, built from a validated config."""

    def __init__(self, cfg: Config, calibration: Calibration | None, recorder: Memory, progress: Any = None):
        self.cfg = cfg
        self.progress = progress  # a tasks.Progress: how far the run has got, and who watches it
        self.hz = cfg.sample_hz
        self.period = 1.0 / cfg.sample_hz
        self.plant = Plant(cfg.gripper, cfg.object, cfg.sample_hz, cfg.physics.max_step, component_rng(cfg.seed, "plant"), cfg.medium, component_rng(cfg.seed, "medium"))
        self.before, self.after = Camera.views(cfg.camera, plane_z(cfg.gripper))
        offset = cfg.camera.autofocus.start_offset
        if offset:
            # The plane in focus starts ``offset`` above the one the lens would be set to (autofocus).
            self.before, self.after = (replace(c, focus_distance=c.focus_distance - offset) for c in (self.before, self.after))
        self.camera = self.before
        self.renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "camera"))
        self.vision = Vision(cfg.vision, cfg.gripper)
        # Flat-field calibration: frames of the empty view, as taken before the parts are placed.
        # Their noise comes from a generator of their own: the camera's frames stay the same with or without them.
        flat = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "flat field"))
        self.vision.set_flat_field([flat.render(Scene(()), self.before) for _ in range(FLAT_FIELD_FRAMES)])
        self.faults = Faults(cfg.faults, component_rng(cfg.seed, "faults"))
        self.frame_camera = self.camera  # the camera the frame being measured was taken with
        self.calibration = calibration
        self.recorder = recorder
        # The frame lives until the next period's render: measured and recorded within its period.
        self.render_frame: Callable[[], np.ndarray] = lambda: self.renderer.render_into(snapshot(self.plant, cfg.scene), self.camera)
        # Shared between stages: the object length measured once, the force controller.
        self.object_length: float | None = None  # m
        self.length_measurements = 0
        self.force_controller: Controller | None = None
        self.follow: tuple[float, float] | None = None  # m/s, world: the tracked object's velocity the stage keeps until the grasp
        self.camera_shift = (0.0, 0.0)  # m: how far camera tracking has carried the camera (camera_control.tracking)
        # m/s, world: while the stage aligns on a tracked object, the camera's own velocity (the tips' and the object's mean).
        self.camera_velocity: tuple[float, float] | None = None
        self.stage_times: dict[str, dict[str, float]] = {}

    def run(self, stages: list["StageBase"], stop_after: Stage | None = None) -> tuple[bool, str | None, str | None]:
        """Run ``stages`` in order; returns (completed, failed stage, reason)."""
        for stage in stages:
            t0 = self.plant.time
            self.stage_times[stage.name] = {"start_s": t0, "end_s": t0}
            try:
                self._run_stage(stage)
            except (StageFailure, VisionError) as exc:
                self.stage_times[stage.name]["end_s"] = self.plant.time
                reason = f"vision: {exc}" if isinstance(exc, VisionError) else str(exc)
                return False, stage.name, reason
            self.stage_times[stage.name]["end_s"] = self.plant.time
            if stop_after is not None and stage.name == stop_after.name:
                break
        return True, None, None

    def _run_stage(self, stage: "StageBase") -> None:
        stage.start(self)
        t0 = self.plant.time
        # A slow loop gets at least MIN_TIMEOUT_PERIODS samples before it times out.
        timeout = None if stage.timeout is None else max(stage.timeout, MIN_TIMEOUT_PERIODS * self.period)
        while True:
            t = self.plant.time
            if self.progress is not None:
                self.progress.update(t, stage.name)
            if timeout is not None and t - t0 > timeout + 1e-9:
                raise StageFailure(f"timeout after {timeout:g} s")
            frame = self.render_frame()
            seen, self.frame_camera, fault = self.faults.apply(t, frame, self.camera) if self.faults.enabled else (frame, self.camera, None)
            # A lost frame: nothing to measure. The axes are velocity-commanded and each command is
            # one period's move: holding the set-points means not moving, so the loop stops until
            # the next frame (repeating the velocity would move twice).
            step = Step(STOP) if seen is None else stage.step(self, seen)
            if seen is None:
                self.camera_velocity = None  # nor does a camera that aims by the frames
            truth = self.plant.truth()
            self.recorder.frame(t, frame, self.camera.intrinsic_matrix, self.renderer.source)
            record = self.state_record(t, stage.name, step, truth)
            if fault is not None:
                record["fault"] = fault
            self.recorder.state(record)
            if self.progress is not None:
                self.progress.observe(frame, record)
            if step.command.omega != 0.0:
                # The vision holds the gripper axis while the stage does not turn (vision.axis_frames).
                self.vision.held_axis.forget()
            self.plant.step(step.command)
            carry = self.camera_velocity if self.camera_velocity is not None else self.follow
            if carry is not None and self.cfg.camera_control.tracking:
                # Camera tracking: the camera moves with the tips and the object, then with the followed object, over the period.
                dx, dy = carry[0] * self.period, carry[1] * self.period
                self.camera_shift = (self.camera_shift[0] + dx, self.camera_shift[1] + dy)
                self.camera = self.camera.moved(dx, dy)
            if step.done:
                return

    def state_record(self, t: float, stage: str, step: Step, truth: GroundTruth) -> dict[str, Any]:
        """One period's state record: what the stage measured and commanded, the truth beside, the camera."""
        cam = self.camera
        res = cam.position_resolution
        err = (truth.object_centre[0] - truth.tips_centre[0], truth.object_centre[1] - truth.tips_centre[1])
        return {
            "t": t,
            "stage": stage,
            "measured": step.measured,
            "true": {
                "tips_x": truth.tips_centre[0],
                "tips_y": truth.tips_centre[1],
                "object_x": truth.object_centre[0],
                "object_y": truth.object_centre[1],
                "error_x": err[0],
                "error_y": err[1],
                "error_u_px": err[0] / res,
                "error_v_px": -err[1] / res,
                "jaw_gap": 2.0 * truth.pose.jaw_gap,
                "object_length": truth.object_length,
                # The force the jaws apply (the object's equilibrium): at the sample, and over the period before it.
                "contact_force": truth.force,
                "contact_force_left": truth.contact_force[0],
                "contact_force_right": truth.contact_force[1],
                "contact_force_mean": 0.5 * (truth.contact_force_mean[0] + truth.contact_force_mean[1]),
                "contact_force_peak": max(truth.contact_force_peak),
                "element_force": 0.5 * (truth.element_force[0] + truth.element_force[1]),
                "separation_left": truth.separation[0],
                "separation_right": truth.separation[1],
                "contact_left": truth.contact[0],
                "contact_right": truth.contact[1],
                "bonded_left": truth.bonded[0],
                "bonded_right": truth.bonded[1],
                "plunger": truth.pose.plunger,
                "plunger_contact": truth.plunger_contact,
                "object_angle": truth.object_angle,
            },
            "command": {"vx": step.command.vx, "vy": step.command.vy, "omega": step.command.omega, "jaw": step.command.jaw, "plunger": step.command.plunger},
            "controller": step.controller,
            "camera": {"focal_length": cam.focal_length, "depth": cam.depth, "resolution": res},
        }


class StageBase:
    name = ""
    timeout: float | None = None

    def start(self, loop: Loop) -> None:
        pass

    def step(self, loop: Loop, frame: np.ndarray) -> Step:  # pragma: no cover - abstract
        raise NotImplementedError
