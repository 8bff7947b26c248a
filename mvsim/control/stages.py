"""The episode's stages (paper Fig. 4): gripper position, camera control, jaw position, force control, hold, and the release (:mod:`mvsim.control.release`).

Each stage's ``step`` takes the frame of the period and returns the command;
its exit condition reads the measured signal only (bands held for a settle
time, countdowns in whole periods)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from mvsim.control.autofocus import SEARCHES
from mvsim.control.controllers import Controller, make_controller
from mvsim.control.episode import STOP, Loop, StageBase, StageFailure, Step
from mvsim.control.release import Release
from mvsim.control.tracking import ConstantVelocity
from mvsim.imaging.camera import Camera
from mvsim.schema import Stage
from mvsim.sim.state import Command
from mvsim.vision.features import Box, Gap, Jaws, View
from mvsim.vision.focus import focus_measure

# Along the gripper axis the tips may not reach the clearance line sooner than this many periods:
# the command acts a period late, and the stage lags by a few ms behind it.
APPROACH_PERIODS = 1.25


def _components(prefix: str, c: Controller) -> dict[str, float]:
    return {f"{prefix}_p": c.components.p, f"{prefix}_i": c.components.i, f"{prefix}_d": c.components.d, f"{prefix}_u": c.output}


def follow(loop: Loop, command: Command = STOP) -> Command:
    """``command`` with the stage moving at the tracked object's velocity (``loop.follow``, world m/s),
    from the end of gripper positioning until the jaws touch it: the tips keep up with a moving object."""
    if loop.follow is None:
        return command
    return replace(command, vx=command.vx + loop.follow[0], vy=command.vy + loop.follow[1])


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
        self.seen_camera: Camera | None = None  # the camera the sums are in: its optics and where it stood at their first frame
        self.tracker: ConstantVelocity | None = None  # gripper_position.predictor=kalman: the object's image motion
        self.first: tuple[tuple[float, float], tuple[float, float]] | None = None  # the object and the tips in the first frame, px

    def aim_camera(self, cam: Camera, obj: tuple[float, float], tips: tuple[float, float], period: float) -> tuple[float, float]:
        """Camera tracking while the stage aligns: the camera's velocity (world m/s) that carries ``cam`` (where
        the camera is now, its own command: a late frame's camera stood elsewhere), over the next period, to
        where the tips and the object both stay in view. ``obj`` and ``tips`` are in the first frame's px (the
        camera's own motion taken out). Far apart, it keeps their midpoint where it was in the
        first frame; as the tips close in, the object, so that the zoom finds it where the paper's scene has it."""
        if self.first is None:
            self.first = (obj, tips)
        (ou0, ov0), (tu0, tv0) = self.first
        start = math.hypot(ou0 - tu0, ov0 - tv0)
        w = min(1.0, math.hypot(obj[0] - tips[0], obj[1] - tips[1]) / start) if start > 0 else 0.0
        du = w * 0.5 * (obj[0] + tips[0] - ou0 - tu0) + (1.0 - w) * (obj[0] - ou0)
        dv = w * 0.5 * (obj[1] + tips[1] - ov0 - tv0) + (1.0 - w) * (obj[1] - ov0)
        res = self.seen_camera.position_resolution
        # World x along u, y against v; less the way the camera has come.
        gx, gy = du * res - (cam.position[0] - self.seen_camera.position[0]), -dv * res - (cam.position[1] - self.seen_camera.position[1])
        return gx / period, gy / period

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cfg, cam, vision = loop.cfg, loop.frame_camera, loop.vision
        res = cam.position_resolution
        view = vision.observe(frame, cam)
        lv = vision.levels(view.frame)
        ou, ov, area = vision.object_centre(view.frame, lv)
        # The object lies still on the substrate until the jaws close on it: its position is the mean
        # over this camera's frames, which averages the pixel noise out (the tips move and cannot be).
        if self.seen_camera is None or cam.optics() != self.seen_camera.optics():
            self.seen, self.seen_camera = np.zeros(4), cam
            p = cfg.gripper_position
            if p.predictor == "kalman":
                self.tracker = ConstantVelocity(p.acceleration_noise / res, p.measurement_noise)
        # A tracking camera has moved since the sums began (its own known motion): positions in the first frame's px.
        su, sv = (cam.position[0] - self.seen_camera.position[0]) / res, -(cam.position[1] - self.seen_camera.position[1]) / res
        iu, iv = view.to_image(ou, ov)
        self.seen += (iu + su, iv + sv, area, 1.0)
        mu, mv, area = (float(x) for x in self.seen[:3] / self.seen[3])
        feed = (0.0, 0.0)  # m/s, world: the object's velocity, fed forward
        if self.tracker is not None:
            # A moving object: the filtered position now and its velocity, which the tips take on as well.
            t = loop.plant.time
            self.tracker.update((iu + su, iv + sv), t)
            (mu, mv), (vu, vv) = self.tracker.predict(t)
            feed = (vu * res, -vv * res)
        ou, ov = view.to_view(mu - su, mv - sv)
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
        vx, vy = va * c + vc * s + feed[0], -(va * s - vc * c) + feed[1]
        (ou, ov), (tu, tv) = view.to_image(ou, ov), view.to_image(tu, tv)
        eu, ev = ou - tu, ov - tv
        ex, ey = eu * res, -ev * res
        band = cfg.gripper_position.settle_band_px
        done = self.settle.update(max(abs(eu), abs(ev)) <= band)
        measured = {"object_u": ou, "object_v": ov, "tips_u": tu, "tips_v": tv, "error_u_px": eu, "error_v_px": ev, "error_x": ex, "error_y": ey, "axis_angle": view.angle}
        controller = {**_components("x", self.cx), **_components("y", self.cy)}
        if self.tracker is not None:
            if done:
                loop.follow, loop.camera_velocity = feed, None
            elif cfg.camera_control.tracking:
                loop.camera_velocity = self.aim_camera(loop.camera, (mu, mv), (tu + su, tv + sv), loop.period)
        return Step(follow(loop) if done else Command(vx=vx, vy=vy), done, measured, controller)


class CameraControl(StageBase):
    """Move focal length and Zc linearly to camera.zoom over camera_control.duration; then, with
    ``camera.autofocus.method``, search the lens' focus for the sharpest frames (:class:`Autofocus`)."""

    name = Stage.camera_control.name

    def start(self, loop: Loop) -> None:
        self.clock = _Countdown(loop.cfg.camera_control.duration, loop.hz)
        self.n = self.clock.left
        self.focus: Autofocus | None = None

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        if self.focus is not None:
            return self.focus.step(loop, frame)
        done = self.clock.tick()
        f = (self.n - self.clock.left) / self.n
        b, a = loop.before, loop.after
        focus = b.focus_distance + f * (a.focus_distance - b.focus_distance)
        loop.camera = b.zoomed(b.focal_length + f * (a.focal_length - b.focal_length), b.depth + f * (a.depth - b.depth), focus)
        if loop.camera_shift != (0.0, 0.0):
            loop.camera = loop.camera.moved(*loop.camera_shift)  # camera tracking has carried it
        measured = {"focal_length": loop.camera.focal_length}
        if done and loop.cfg.camera.autofocus.method != "none":
            self.focus = Autofocus(loop)
            measured["focal_plane_start_z"] = loop.camera.focal_plane_z
            measured.update(self.focus.next_lens(loop))
            done = False
        return Step(follow(loop), done, measured)


class Autofocus:
    """The lens' focus distance searched, one frame a position (:mod:`mvsim.control.autofocus`),
    on the focus measure of the region the object takes in the first frame at the zoom."""

    def __init__(self, loop: Loop):
        self.p = loop.cfg.camera.autofocus
        self.search = SEARCHES[self.p.method](self.p, loop.camera.focus_distance)
        self.lens = self.search.first()  # m, the focus distance of the next frame
        self.region: Box | None = None
        self.frames = 0

    def next_lens(self, loop: Loop) -> dict[str, float]:
        """Set the lens for the next frame; what the stage records of it (its own setting, m)."""
        loop.camera = replace(loop.camera, focus_distance=self.lens)
        return {"focus_next": self.lens, "focal_plane_next_z": loop.camera.focal_plane_z}

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        if self.frames >= self.p.max_frames:
            raise StageFailure(f"autofocus: not in focus after {self.frames} frames (camera.autofocus.max_frames)")
        self.frames += 1
        if self.region is None:
            # The object's region at the start, kept: a region that grew and shrank with the blur
            # would weigh the background differently from frame to frame.
            self.region = loop.vision.find_object(frame)
        value = focus_measure(frame, self.p.measure, self.region)
        self.lens, done = self.search.next(value)
        measured = {"focus_measure": value, "focus_distance": loop.frame_camera.focus_distance, **self.next_lens(loop)}
        return Step(follow(loop), done, measured)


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
                return Step(follow(loop), False, {"object_length": loop.object_length}, _components("jaw", self.ctrl))
        gap = vision.gap(frame, cam, jaws, lv)
        g2 = gap.gap * res
        g1 = 0.5 * (g2 - loop.object_length)
        measured = {"gap": g2, "g1": g1, "object_length": loop.object_length, "contact_left": gap.contact[0], "contact_right": gap.contact[1],
                    **_features(view, gap), "object_ends_px": self.ends_px}
        if self.two_state:
            if g1 <= 0.0:
                loop.follow = None
                return Step(STOP, True, measured)
            v = cfg.jaw_position.fast_velocity if g1 > cfg.jaw_position.slow_gap else cfg.jaw_position.slow_velocity
            return Step(follow(loop, Command(jaw=-v)), False, measured)
        # Each jaw's gap to the object's end it faces (the object stays put until a jaw touches it).
        near = min(self.ends[0] - gap.faces[0], gap.faces[1] - self.ends[1]) * res
        measured["near_gap"] = near
        # The images show contact, or the nearer gap has closed (a blurred, noisy view may never read
        # the last fraction of a pixel of background).
        if any(gap.contact) or near <= (cfg.jaw_position.end_gap if self._end_gap is None else self._end_gap):
            loop.follow = None  # held from here: the stage stops
            return Step(STOP, True, measured, _components("jaw", self.ctrl))
        u = self.ctrl.update(near - self.target)
        return Step(follow(loop, Command(jaw=-u)), False, measured, _components("jaw", self.ctrl))


class _ForceLoop(StageBase):
    """VBFM feedback: F = slope * G2 + intercept, closing velocity from the force controller."""

    def measure(self, loop: Loop, frame: np.ndarray) -> tuple[float, dict[str, Any]]:
        force, measured, _, _ = self.measure_view(loop, frame)
        return force, measured

    def measure_view(self, loop: Loop, frame: np.ndarray):
        """The VBFM force and what was measured, with the view and its grey levels (for more measurements on them)."""
        cam, vision = loop.frame_camera, loop.vision
        view = vision.observe(frame, cam)
        lv = vision.levels(view.frame)
        gap = vision.gap(view.frame, cam, vision.find_jaws(view.frame, lv, cam), lv)
        g2 = gap.gap * cam.position_resolution
        force = loop.calibration.force(g2)
        return force, {"gap": g2, "force": force, "contact_left": gap.contact[0], "contact_right": gap.contact[1], **_features(view, gap)}, view, lv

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


def episode_stages() -> list[StageBase]:
    return [GripperPosition(), CameraControl(), JawPosition(), ForceControl(), Hold(), Release()]
