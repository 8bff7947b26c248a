"""The closed loop: stages (paper Fig. 4) run by one control-period loop.

One period: render the frame of the plant's state at t_k, measure it,
compute the stage's command, record, and apply the command over
[t_k, t_k+1] (a one-sample delay). Stages see frames, the current camera
model and the calibration only; ground truth is recorded beside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import Config, Stage
from mvsim.control.controllers import Controller, make_controller
from mvsim.sim.faults import Faults
from mvsim.sim.geometry import plane_z
from mvsim.sim.plant import Command, GroundTruth, Plant, snapshot
from mvsim.data.recorder import Memory
from mvsim.imaging.render import Renderer
from mvsim.sim.scene import Scene
from mvsim.schema.seeding import component_rng
from mvsim.vision.vbfm import Calibration
from mvsim.vision.pipeline import FLAT_FIELD_FRAMES, Vision
from mvsim.vision.features import Gap, Jaws, View, VisionError

STOP = Command()
MIN_TIMEOUT_PERIODS = 20
# Along the gripper axis the tips may not reach the clearance line sooner than this many periods:
# the command acts a period late, and the stage lags by a few ms behind it.
APPROACH_PERIODS = 1.25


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
        self.plant = Plant(cfg.gripper, cfg.object, cfg.sample_hz, cfg.physics.max_step, component_rng(cfg.seed, "plant"))
        self.before, self.after = Camera.views(cfg.camera, plane_z(cfg.gripper))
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
            truth = self.plant.truth()
            self.recorder.frame(t, frame, self.camera.intrinsic_matrix, self.renderer.source)
            record = self._record(t, stage.name, step, truth)
            if fault is not None:
                record["fault"] = fault
            self.recorder.state(record)
            if self.progress is not None:
                self.progress.observe(frame, record)
            self.plant.step(step.command)
            if step.done:
                return

    def _record(self, t: float, stage: str, step: Step, truth: GroundTruth) -> dict[str, Any]:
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
            },
            "command": {"vx": step.command.vx, "vy": step.command.vy, "jaw": step.command.jaw, "plunger": step.command.plunger},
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


def _components(prefix: str, c: Controller) -> dict[str, float]:
    return {f"{prefix}_p": c.components.p, f"{prefix}_i": c.components.i, f"{prefix}_d": c.components.d, f"{prefix}_u": c.output}


class _Settle:
    """Counts consecutive samples inside a band; settled after ``time`` s."""

    def __init__(self, time: float, period: float):
        self.needed = max(1, math.ceil(time / period - 1e-9))
        self.count = 0

    def update(self, inside: bool) -> bool:
        self.count = self.count + 1 if inside else 0
        return self.count >= self.needed


class _Countdown:
    """Ends a stage of fixed duration after a whole number of periods (at least one)."""

    def __init__(self, duration: float, hz: float):
        self.left = max(1, round(duration * hz))

    def tick(self) -> bool:
        """Count one period; True on the last."""
        self.left -= 1
        return self.left <= 0


def approach_room(ou: float, ov: float, reach: float, jaws: Jaws, tips_v: float, jaw_width: float) -> float:
    """How far the jaw fronts may advance along the gripper axis before a jaw meets the object, px of the view.

    The object is a circle of radius ``reach`` (its own plus the clearance) about (``ou``, ``ov``);
    each jaw a bar ``jaw_width`` wide across the axis about its centre line, ending at ``front_u``.
    A jaw's band is the strip it sweeps across the axis while the tips' centre ``tips_v`` moves
    onto ``ov``: a jaw that still has to pass the object blocks it. Where the circle overlaps a
    band, the bar meets it at the circle's nearest point within the band: at the band's edge when
    the centre lies outside it, so the room opens gradually as the object clears a jaw's face.
    ``inf`` when neither band overlaps; 0 when an input is not finite.
    """
    if not all(math.isfinite(x) for x in (ou, ov, reach, tips_v, jaws.front_u, jaws.upper_v, jaws.lower_v)):
        return 0.0  # nothing measured to go by: no advance
    shift = ov - tips_v
    room = math.inf
    for centre in (jaws.upper_v, jaws.lower_v):
        lo, hi = centre - jaw_width / 2.0, centre + jaw_width / 2.0
        lo, hi = min(lo, lo + shift), max(hi, hi + shift)
        across = 0.0 if lo <= ov <= hi else min(abs(ov - lo), abs(ov - hi))
        if across < reach:
            room = min(room, ou - math.sqrt(reach * reach - across * across) - jaws.front_u)
    return room


class GripperPosition(StageBase):
    """Align the tips' centre on the object centre, x and y each by its own controller.

    Coordination: while the object overlaps a jaw's band across the axis, the
    jaw fronts may not advance closer than ``clearance`` to it (:func:`approach_room`).
    """

    name = Stage.gripper_position.name

    def start(self, loop: Loop) -> None:
        cfg = loop.cfg
        self.timeout = cfg.gripper_position.timeout
        limit = cfg.gripper.stage.max_velocity
        self.cx = make_controller(cfg.controller.gripper, loop.hz, limit)
        self.cy = make_controller(cfg.controller.gripper, loop.hz, limit)
        self.settle = _Settle(cfg.gripper_position.settle_time, loop.period)
        self.seen = np.zeros(4)  # sums of the object's image u, v and area over this camera's frames, and their count
        self.seen_camera: Camera | None = None

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cfg, cam, vision = loop.cfg, loop.frame_camera, loop.vision
        res = cam.position_resolution
        view = vision.observe(frame, cam)
        lv = vision.levels(view.frame)
        ou, ov, area = vision.object_centre(view.frame, lv)
        # The object lies still on the substrate until the jaws close on it: its position is the mean
        # over this camera's frames, which averages the pixel noise out (the tips move and cannot be).
        if cam != self.seen_camera:
            self.seen, self.seen_camera = np.zeros(4), cam
        self.seen += (*view.to_image(ou, ov), area, 1.0)
        mu, mv, area = (float(x) for x in self.seen[:3] / self.seen[3])
        ou, ov = view.to_view(mu, mv)
        jaws = vision.find_jaws(view.frame, lv, cam)
        tu, tv = jaws.tips_centre(cfg.gripper.tip_length / res)
        reach_px = math.sqrt(area / math.pi) + cfg.gripper_position.clearance / res
        room_px = approach_room(ou, ov, reach_px, jaws, tv, cfg.gripper.jaw_width / res)
        # One controller along the gripper axis (x at angle 0), one across it (y), on the view's error.
        va, vc = self.cx.update((ou - tu) * res), self.cy.update(-(ov - tv) * res)
        if math.isfinite(room_px):
            # Along the axis the jaw fronts may not reach the object's clearance circle within APPROACH_PERIODS.
            va = min(va, max(room_px, 0.0) * res / (APPROACH_PERIODS * loop.period))
        # The command back in the image's axes (the view is the image turned by the axis' angle), then
        # in the stage's: world x along u, y against v.
        c, s = math.cos(view.angle), math.sin(view.angle)
        vx, vy = va * c + vc * s, -(va * s - vc * c)
        (ou, ov), (tu, tv) = view.to_image(ou, ov), view.to_image(tu, tv)
        eu, ev = ou - tu, ov - tv
        ex, ey = eu * res, -ev * res
        band = cfg.gripper_position.settle_band_px
        done = self.settle.update(max(abs(eu), abs(ev)) <= band)
        measured = {"object_u": ou, "object_v": ov, "tips_u": tu, "tips_v": tv, "error_u_px": eu, "error_v_px": ev, "error_x": ex, "error_y": ey, "axis_angle": view.angle}
        controller = {**_components("x", self.cx), **_components("y", self.cy)}
        return Step(STOP if done else Command(vx=vx, vy=vy), done, measured, controller)


class CameraControl(StageBase):
    """Move focal length and Zc linearly to camera.zoom over camera_control.duration."""

    name = Stage.camera_control.name

    def start(self, loop: Loop) -> None:
        self.clock = _Countdown(loop.cfg.camera_control.duration, loop.hz)
        self.n = self.clock.left

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        done = self.clock.tick()
        f = (self.n - self.clock.left) / self.n
        b, a = loop.before, loop.after
        focus = b.focus_distance + f * (a.focus_distance - b.focus_distance)
        loop.camera = b.zoomed(b.focal_length + f * (a.focal_length - b.focal_length), b.depth + f * (a.depth - b.depth), focus)
        return Step(STOP, done, {"focal_length": loop.camera.focal_length})


def _features(view: View, gap: Gap) -> dict[str, Any]:
    """What the vision found, in image px, for playback's overlays: the tip region's corners and each inner face's ends."""
    b = gap.roi
    if b is None:
        return {}
    def px(u: float, v: float) -> list[float]:
        return [float(c) for c in view.to_image(float(u), float(v))]

    corners = [px(u, v) for u, v in ((b.u0, b.v0), (b.u1, b.v0), (b.u1, b.v1), (b.u0, b.v1))]
    faces = [[px(b.u0, f), px(b.u1, f)] for f in gap.faces]
    return {"roi_px": corners, "face_left_px": faces[0], "face_right_px": faces[1]}


class JawPosition(StageBase):
    """Close the jaws to contact (paper Sec. 3.4).

    ``single`` (the new generation): the object length Lo is measured once, on the
    first frame, then a P law closes the jaws until the images show contact or the
    nearer jaw's gap is ``end_gap``. The law acts on that jaw's gap, which is
    G1 = (G2 - Lo) / 2 (Eq. 5) when the object sits on the jaws' mid-line, and
    less by the offset when the gripper stage left one (its 0.5 px bound in the
    initial view is 2 um). ``two_state`` (the original): Lo is averaged over
    ``length_measurements`` frames with the jaws still, then the jaws close at full
    speed, slowly below ``slow_gap``, and stop once the measured G1 is no longer
    positive.
    """

    name = Stage.jaw_position.name

    def __init__(self, target_gap: float | None = None, end_gap: float | None = None):
        self._target = target_gap
        self._end_gap = end_gap  # calibration approach: end once G1 is this small

    def start(self, loop: Loop) -> None:
        cfg = loop.cfg
        self.timeout = cfg.jaw_position.timeout
        self.target = cfg.jaw_position.target_gap if self._target is None else self._target
        self.ctrl = make_controller(cfg.controller.jaw, loop.hz, cfg.gripper.jaws.max_velocity)
        self.two_state = cfg.jaw_position.mode == "two_state" and self._end_gap is None
        self.lengths: list[float] = []
        self.ends = (math.nan, math.nan)  # rows of the object's ends, first frame, px
        self.ends_px: list = []  # the same in the image, [[u, v], [u, v]]

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cfg, cam, vision = loop.cfg, loop.frame_camera, loop.vision
        res = cam.position_resolution
        view = vision.observe(frame, cam)
        frame = view.frame
        lv = vision.levels(frame)
        jaws = vision.find_jaws(frame, lv, cam)
        wanted = cfg.jaw_position.length_measurements if self.two_state else 1
        if len(self.lengths) < wanted:
            if not self.lengths:
                vision.measure_widths(frame, cam, jaws)
            top, bottom = vision.object_ends(frame, lv)
            if not self.lengths:
                self.ends = (top, bottom)
                u = vision.object_centre(frame, lv)[0]
                self.ends_px = [[float(c) for c in view.to_image(u, top)], [float(c) for c in view.to_image(u, bottom)]]
            self.lengths.append((bottom - top) * res)
            loop.length_measurements += 1
            loop.object_length = float(np.mean(self.lengths))
            if len(self.lengths) < wanted:
                return Step(STOP, False, {"object_length": loop.object_length}, _components("jaw", self.ctrl))
        gap = vision.gap(frame, cam, jaws, lv)
        g2 = gap.gap * res
        g1 = 0.5 * (g2 - loop.object_length)
        measured = {"gap": g2, "g1": g1, "object_length": loop.object_length, "contact_left": gap.contact[0], "contact_right": gap.contact[1],
                    **_features(view, gap), "object_ends_px": self.ends_px}
        if self.two_state:
            if g1 <= 0.0:
                return Step(STOP, True, measured)
            v = cfg.jaw_position.fast_velocity if g1 > cfg.jaw_position.slow_gap else cfg.jaw_position.slow_velocity
            return Step(Command(jaw=-v), False, measured)
        # Each jaw's gap to the object's end it faces (the object stays put until a jaw touches it).
        near = min(self.ends[0] - gap.faces[0], gap.faces[1] - self.ends[1]) * res
        measured["near_gap"] = near
        # The images show contact, or the nearer gap has closed (a blurred, noisy view may never read
        # the last fraction of a pixel of background).
        if any(gap.contact) or near <= (cfg.jaw_position.end_gap if self._end_gap is None else self._end_gap):
            return Step(STOP, True, measured, _components("jaw", self.ctrl))
        u = self.ctrl.update(near - self.target)
        return Step(Command(jaw=-u), False, measured, _components("jaw", self.ctrl))


class _ForceLoop(StageBase):
    """VBFM feedback: F = slope * G2 + intercept, closing velocity from the force controller."""

    def measure(self, loop: Loop, frame: np.ndarray) -> tuple[float, dict[str, Any]]:
        cam, vision = loop.frame_camera, loop.vision
        view = vision.observe(frame, cam)
        frame = view.frame
        lv = vision.levels(frame)
        gap = vision.gap(frame, cam, vision.find_jaws(frame, lv, cam), lv)
        g2 = gap.gap * cam.position_resolution
        force = loop.calibration.force(g2)
        return force, {"gap": g2, "force": force, "contact_left": gap.contact[0], "contact_right": gap.contact[1], **_features(view, gap)}

    def command(self, loop: Loop, force: float) -> Command:
        u = loop.force_controller.update(loop.cfg.reference_force - force)
        return Command(jaw=-u)


class ForceControl(_ForceLoop):
    """Regulate the measured force; ends after settle_time inside the band. Starts from rest."""

    name = Stage.force_control.name

    def start(self, loop: Loop) -> None:
        cfg = loop.cfg
        self.timeout = cfg.force_control.timeout
        loop.force_controller = make_controller(cfg.controller.force, loop.hz, cfg.gripper.jaws.max_velocity)
        self.settle = _Settle(cfg.force_control.settle_time, loop.period)

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        force, measured = self.measure(loop, frame)
        ref = loop.cfg.reference_force
        done = self.settle.update(abs(force - ref) <= loop.cfg.force_control.band * ref)
        cmd = self.command(loop, force)
        return Step(cmd, done, measured, _components("force", loop.force_controller))


class Hold(_ForceLoop):
    """Hold for hold.duration, the force loop still closed unless hold.regulate is false."""

    name = Stage.hold.name

    def start(self, loop: Loop) -> None:
        self.clock = _Countdown(loop.cfg.hold.duration, loop.hz)

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        force, measured = self.measure(loop, frame)
        cmd = self.command(loop, force) if loop.cfg.hold.regulate else STOP
        return Step(cmd, self.clock.tick(), measured, _components("force", loop.force_controller))


class Release(StageBase):
    """Open the jaws, push the object off the tips with the plunger, retract the plunger."""

    name = Stage.release.name

    def start(self, loop: Loop) -> None:
        self.timeout = loop.cfg.release.timeout
        self.phase = "open"
        self.home: float | None = None

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cfg, cam, vision = loop.cfg, loop.frame_camera, loop.vision
        res = cam.position_resolution
        frame = vision.observe(frame, cam).frame
        lv = vision.levels(frame)
        jaws = vision.find_jaws(frame, lv, cam)
        plunger = vision.plunger_front(frame, jaws)
        measured: dict[str, Any] = {"phase": self.phase, "plunger_u": plunger}
        if self.home is None:
            self.home = plunger
        if self.phase == "open":
            g2 = vision.gap(frame, cam, jaws, lv).gap * res
            measured["gap"] = g2
            if g2 < loop.object_length + cfg.release.opening:
                return Step(Command(jaw=cfg.release.jaw_velocity), False, measured)
            self.phase = "push"
        if self.phase == "push":
            # Push until the plunger is past the tips and the images show the object free of both jaws.
            if plunger < jaws.front_u + cfg.release.push_beyond / res or vision.object_touches_jaws(frame, jaws):
                return Step(Command(plunger=cfg.release.plunger_velocity), False, measured)
            self.phase = "retract"
        if plunger > self.home + 1.0:
            return Step(Command(plunger=-cfg.gripper.plunger.max_velocity), False, measured)
        return Step(STOP, True, measured)


def episode_stages() -> list[StageBase]:
    return [GripperPosition(), CameraControl(), JawPosition(), ForceControl(), Hold(), Release()]
