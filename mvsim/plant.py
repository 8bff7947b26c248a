"""The mechanical system on pymunk: a top-view microgripper and a soft object (paper Sec. 2).

Internal units
--------------
pymunk is fed numbers of order one. The SI <-> internal conversion happens
only in this module, through the constants below:

- length: 1 um, time: 1 ms, mass: 1 mg;
- hence force: 1 uN, velocity: 1 mm/s, stiffness: 1 N/m, impulse: 1 uN ms.

Model
-----
- Gripper: a kinematic stage body (x, y, rotation), two kinematic jaws that
  open and close symmetrically along the gripper's y axis, and a kinematic
  plunger sliding along the gripper axis between them. Every axis is
  velocity-commanded and moves as its actuator model has it
  (:mod:`mvsim.actuators`): ``ideal``, saturated at its ``max_velocity`` and
  followed through a first-order lag of ``time_constant``, or ``piezo``,
  with a piezo's hysteresis, creep and resonance; the jaws and the plunger
  stop at their travel limits.
- Object: a centre body and ``elements`` pie-slice bodies, each on a
  prismatic (groove) joint along its radius with a Kelvin-Voigt element (a
  spring and a dashpot in parallel), so that a squeeze between two opposite
  elements is linear with ``object.stiffness`` (two springs of 2 k in
  series) and the dashpot's retardation time is ``object.relaxation_time``,
  a material property, whatever the numerical mass. Static friction to the
  substrate holds the centre in place unless it is pushed.
- Contact: pymunk collisions between the jaws (tips) or plunger and the
  elements. The force a jaw applies is its contact impulses per physics
  step along the squeeze axis, less the pull of its adhesion bond.
- Adhesion: on contact a tip bonds to the element it touches, a
  tension-only joint between the two points that touched. It holds the
  element against a pull up to the Hamaker sphere-plane force at the
  cut-off separation d0, F0 = A R / (6 d0^2), while the surfaces touch;
  the most it holds falls off with their separation s along the jaw's
  normal, F0 (1 - (s / ``adhesion.range``)^2), to nothing at s = range,
  where the bond is gone until the next contact: flat where they touch, so
  that the few nm a pymunk joint gives under load do not weaken it. So
  pull-off happens at F0 and snaps: pulled harder, the element comes off
  and the bond weakens as it does. When both tips pull the object apart,
  the weaker bond lets go early, at a quarter of its pull-off force (see
  ``Plant._tend_bonds``). F0 has a seeded tip-to-tip variation, since
  real tips never adhere alike.
- Time: ``substeps`` fixed physics steps per control period. A period in
  which no part of the gripper can reach the object, at rest and unbonded,
  is not stepped by pymunk (nothing in it could change): the actuators
  advance over it at once and the parts are placed at its end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from mvsim.actuators import make_axes
from mvsim.config import GripperConfig, ObjectConfig, SceneConfig
from mvsim.interrupt import critical
from mvsim.geometry import GripperPose, gripper_local_parts, outline, tips_centre, world_scene
from mvsim.scene import Scene

# Internal units, in SI.
LENGTH = 1e-6  # m
TIME = 1e-3  # s
MASS = 1e-6  # kg
FORCE = MASS * LENGTH / TIME**2  # 1e-6 N
VELOCITY = LENGTH / TIME  # 1e-3 m/s
STIFFNESS = FORCE / LENGTH  # 1 N/m

_OBJECT_GROUP = 1
# One collision type per jaw, so that a contact callback knows its jaw without asking pymunk.
_CT_TIP = {"left": 1, "right": 4}
_CT_OBJECT, _CT_PLUNGER = 2, 3
_SIDES = ("left", "right")
_ARC_SEGMENTS = 7  # odd: a flat edge faces each jaw at the apex, so the contact normal is the jaw's
# Internal lengths: the overlap pymunk leaves between touching shapes (its default, 0.1, would be
# 100 nm here, the adhesion's whole range, and a force error of 0.3 uN at the stiffness), and a
# bond's free length, so that a tip pressed into the object does not pull on it.
_COLLISION_SLOP = 0.005
_BOND_SLACK = 0.01
# Two bonds both pulling by more than this share of the weaker one's pull-off: it lets go (see _tend_bonds).
_PULLED = 0.25
_COLLISION_CORRECTION = 0.2  # share of contact overlap removed per physics step
# Share of a joint's error removed per physics step (0.5 made a loaded adhesion bond jitter by 10 nm).
_JOINT_CORRECTION = 0.2
_NO_FORCE = (0.0, 0.0)
_LENGTH_VERTICES = 360  # outline vertices for the true length along the squeeze axis
# Internal length: a part this much further from the object than it can travel in a period
# cannot touch it in that period (200 times the overlap pymunk leaves between touching shapes;
# the object's extent and the parts' travel are bounded on their own).
_REACH_MARGIN = 1.0


@dataclass(frozen=True)
class Command:
    """Velocity commands in SI; positive ``jaw`` opens, positive ``plunger`` extends."""

    vx: float = 0.0  # m/s, stage
    vy: float = 0.0  # m/s, stage
    omega: float = 0.0  # rad/s, stage rotation
    jaw: float = 0.0  # m/s, each jaw, away from the axis
    plunger: float = 0.0  # m/s


@dataclass(frozen=True)
class GroundTruth:
    """What the physics knows, in SI: for logging, metrics and tests only."""

    time: float  # s
    pose: GripperPose
    tips_centre: tuple[float, float]  # m
    object_centre: tuple[float, float]  # m
    object_length: float  # m, extent along the squeeze (gripper y) axis
    contact_force: tuple[float, float]  # N, left and right jaw's squeeze force on the object now (median of the last 3 physics steps)
    contact_force_mean: tuple[float, float]  # N, ... its impulse over the last control period, per time
    contact_force_peak: tuple[float, float]  # N, ... the largest "now" value over that period
    element_force: tuple[float, float]  # N, elastic force of the elements each jaw touches or holds
    separation: tuple[float, float]  # m, bonded element off its tip along the jaw's normal, beyond the bond's free length (0 also: no bond)
    contact: tuple[bool, bool]  # left, right tip touching the object
    bonded: tuple[bool, bool]  # left, right tip holding the object by adhesion
    plunger_contact: bool
    velocity: Command  # the actuators' actual velocities

    @property
    def force(self) -> float:
        """The squeeze force: the two jaws' mean contact force now, N."""
        return 0.5 * (self.contact_force[0] + self.contact_force[1])


def substeps_per_period(sample_hz: float, max_step: float) -> int:
    """The whole number of physics steps per control period, each at most ``max_step`` s."""
    return max(1, math.ceil((1.0 / sample_hz) / max_step - 1e-9))


def element_frequency(obj: ObjectConfig) -> float:
    """Natural angular frequency of one radial element on its spring, rad/s."""
    return math.sqrt(_element_stiffness(obj) / _element_mass(obj))


def element_damping_rate(obj: ObjectConfig) -> float:
    """The element's dashpot over its mass, c / m, 1/s: pymunk's damping is exact only for rate x step << 1."""
    return obj.relaxation_time * _element_stiffness(obj) / _element_mass(obj)


def _element_stiffness(obj: ObjectConfig) -> float:
    return 2.0 * obj.stiffness  # N/m; two opposite elements in series give k


def _element_mass(obj: ObjectConfig) -> float:
    # Most of the mass in the elements keeps their spring-mass period well above the step.
    return 0.8 * obj.mass / obj.elements  # kg


def pull_off_force(obj: ObjectConfig) -> float:
    """Hamaker sphere-plane adhesion at the cut-off, F = A R / (6 d0^2), N."""
    a = obj.adhesion
    return a.hamaker * (obj.diameter / 2.0) / (6.0 * a.cutoff**2)


class Plant:
    """The gripper and the object in a fresh pymunk space.

    Parameters
    ----------
    gripper, obj : GripperConfig, ObjectConfig
        Geometry, actuators and material, SI.
    sample_hz : float
        Control frequency, Hz; one :meth:`step` advances one period.
    max_step : float
        Largest physics step, s.
    rng : numpy.random.Generator
        The plant's own generator (tip-to-tip adhesion variation).
    """

    def __init__(self, gripper: GripperConfig, obj: ObjectConfig, sample_hz: float, max_step: float, rng: np.random.Generator):
        self.g = gripper
        self.obj = obj
        self.substeps = substeps_per_period(sample_hz, max_step)
        self.period = 1.0 / sample_hz
        self.dt = self.period / self.substeps  # s
        self._dt = self.dt / TIME  # internal
        self._steps = 0
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.collision_slop = _COLLISION_SLOP
        # pymunk's default biases correct 10 % per 1/60 s; in these ms units that would remove
        # almost all overlap in one step and pump energy into the soft elements. Correct a
        # fixed share per physics step instead.
        self.space.collision_bias = (1.0 - _COLLISION_CORRECTION) ** (1.0 / self._dt)
        self._axes = make_axes([gripper.stage, gripper.stage, gripper.rotation, gripper.jaws, gripper.plunger], self.dt)
        self._build_gripper()
        self._build_object()
        base = pull_off_force(obj) / FORCE
        spread = rng.uniform(-obj.adhesion.variation, obj.adhesion.variation, size=2)
        self._pull_off = {side: float(base * (1.0 + s)) for side, s in zip(_SIDES, spread)}
        self._bonds: dict[str, pymunk.SlideJoint] = {}
        self._anchors: dict[str, tuple] = {}  # each bond's bodies and anchors, kept to save pymunk's getters per step
        self._holds = {side: 0.0 for side in _SIDES}  # what each bond holds now, internal force
        self._touched = {side: False for side in _SIDES}
        self._range = obj.adhesion.range / LENGTH
        # Contact impulses of the current physics step, and the jaws' forces over the period (internal).
        self._impulse = [0.0, 0.0]  # left, right
        self._recent = (_NO_FORCE, _NO_FORCE)  # the jaws' forces over the last two physics steps
        self._force_now = (0.0, 0.0)
        self._force_mean = (0.0, 0.0)
        self._force_peak = (0.0, 0.0)
        self.space.on_collision(_CT_TIP["left"], _CT_OBJECT, post_solve=self._post_solve, data=(0, 1.0))
        self.space.on_collision(_CT_TIP["right"], _CT_OBJECT, post_solve=self._post_solve, data=(1, -1.0))

    # -- construction ---------------------------------------------------------------------
    def _build_gripper(self) -> None:
        g = self.g
        x, y, _ = g.position
        self.base = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.base.position = (x / LENGTH, y / LENGTH)
        self.base.angle = g.angle
        parts = gripper_local_parts(g, 0.0, 0.0)  # jaws' inner faces on their body origins
        self.jaws: dict[str, pymunk.Body] = {}
        self.tip_shapes: dict[str, pymunk.Shape] = {}
        shapes = []
        for side in _SIDES:
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            for part in (f"jaw_{side}", f"tip_{side}"):
                shape = pymunk.Poly(body, [tuple(p) for p in parts[part] / LENGTH])
                shape.friction = g.friction
                shape.elasticity = 0.0
                shape.collision_type = _CT_TIP[side]
                shapes.append(shape)
            self.tip_shapes[side] = shape
            self.jaws[side] = body
        self.plunger = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        plunger_shape = pymunk.Poly(self.plunger, [tuple(p) for p in parts["plunger"] / LENGTH])
        plunger_shape.friction = g.friction
        plunger_shape.elasticity = 0.0
        plunger_shape.collision_type = _CT_PLUNGER
        self.space.add(self.base, *self.jaws.values(), self.plunger, plunger_shape, *shapes)
        # Each part's outline on its body and the axis that moves it besides the stage: 3 the jaws
        # (body 1 left, 2 right), 4 the plunger (body 3).
        self._parts = [([tuple(v) for v in shape.get_vertices()], 1 + i // 2, 3) for i, shape in enumerate(shapes)]
        self._parts.append(([tuple(v) for v in plunger_shape.get_vertices()], 3, 4))
        self._jaw_gap = g.jaw_gap / LENGTH
        self._plunger_pos = g.plunger_position / LENGTH
        self._max_gap = g.max_jaw_gap / LENGTH
        self._stroke = g.plunger_stroke / LENGTH
        self._jaw_signs = ((self.jaws["left"], 1.0), (self.jaws["right"], -1.0))
        self._moving = False
        self._coasting: tuple[float, ...] | None = None  # settled axis velocities, internal
        self._stage_pose = (x / LENGTH, y / LENGTH, g.angle)  # internal, exact
        self._kinematic = (self.base, self.jaws["left"], self.jaws["right"], self.plunger)
        self._placed = [None] * 4  # the velocity each was last set to
        self._spin = [0.0] * 4  # ... and the angular velocity
        self._place_gripper_parts((0.0,) * 5, (0.0,) * 5)
        for body in self._kinematic:
            body.angle = g.angle

    def _body_velocities(self, velocity: tuple[float, ...]) -> list[tuple[float, float, float]]:
        """World velocities (vx, vy, omega) of the stage, the two jaws and the plunger for axis ``velocity``."""
        vx, vy, w, vj, vp = velocity
        th = self._stage_pose[2]
        c, s = math.cos(th), math.sin(th)
        out = [(vx, vy, w)]
        for _, sign in self._jaw_signs:
            off = sign * self._jaw_gap
            # stage velocity + w x (jaw origin - stage) + opening along the jaw's normal
            out.append((vx - w * c * off - s * sign * vj, vy - w * s * off + c * sign * vj, w))
        pos = self._plunger_pos
        out.append((vx - w * s * pos + c * vp, vy + w * c * pos + s * vp, w))
        return out

    def _place_gripper_parts(self, actual: tuple[float, ...], nxt: tuple[float, ...]) -> None:
        """Put the stage, jaws and plunger where they are at the end of this step, moving at ``nxt`` (internal).

        pymunk moves a body by its velocity *before* solving contacts with
        it, so each kinematic body is set one step back along the velocity
        it will have next: after pymunk's move it is exactly where the
        actuators put it, and the contacts are solved at the velocity the
        next step moves it with. Otherwise a decelerating jaw would leave
        the element it pushes behind, a little more every step. A body
        whose velocity stays what it was set to needs nothing: pymunk's own
        move is then exact.
        """
        dt = self._dt
        th = self._stage_pose[2]
        ends = self._body_ends()
        now, then = self._body_velocities(actual), self._body_velocities(nxt)
        for i, body in enumerate(self._kinematic):
            v = then[i]
            if now[i] == v == self._placed[i]:
                continue
            self._placed[i] = v
            x, y = ends[i]
            body.velocity = (v[0], v[1])
            body.position = (x - v[0] * dt, y - v[1] * dt)
            if v[2] != 0.0 or self._spin[i] != 0.0:
                body.angular_velocity = self._spin[i] = v[2]
                body.angle = th - v[2] * dt

    def _limited(self, velocity: list[float], gap: float, pos: float) -> tuple[float, ...]:
        """Axis velocities in internal units, a jaw stopping on the axis and fully open, the plunger at its ends."""
        dt = self._dt
        vx, vy, w, vj, vp = velocity
        vj, vp = vj / VELOCITY, vp / VELOCITY
        vj = min(max(vj, -gap / dt), (self._max_gap - gap) / dt)
        vp = min(max(vp, -pos / dt), (self._stroke - pos) / dt)
        return (vx / VELOCITY, vy / VELOCITY, w * TIME, vj, vp)

    def _build_object(self) -> None:
        o = self.obj
        k = o.elements
        radius = o.diameter / 2.0 / LENGTH
        m_centre, m_elem = 0.2 * o.mass / MASS, _element_mass(o) / MASS
        k_elem = _element_stiffness(o) / STIFFNESS
        c_elem = o.relaxation_time * k_elem / TIME
        self._rest = 0.5 * radius  # element body on its radius, at rest
        self._k_elem = k_elem
        self._c_elem = c_elem
        self._radius = radius
        angle0 = self.g.angle  # elements aligned with the squeeze axis
        cx, cy = o.position[0] / LENGTH, o.position[1] / LENGTH
        self.centre = pymunk.Body(m_centre, pymunk.moment_for_circle(m_centre, 0, radius * 0.5))
        self.centre.position = (cx, cy)
        self.centre.angle = angle0
        self.space.add(self.centre)
        static = self.space.static_body
        grip = pymunk.PivotJoint(static, self.centre, (cx, cy))
        grip.max_bias = 0.0  # acts on velocity only: static friction, not a spring to the start
        grip.max_force = o.substrate_friction / FORCE
        twist = pymunk.GearJoint(static, self.centre, 0.0, 1.0)
        twist.max_bias = 0.0
        twist.max_force = o.substrate_friction / FORCE * radius
        self.space.add(grip, twist)
        self.elements: list[pymunk.Body] = []
        half = math.pi / k
        for i in range(k):
            phi = 2.0 * math.pi * i / k
            d = (math.cos(phi), math.sin(phi))
            # Vertices just outside the circle, so that each flat segment's middle (the apex face
            # a jaw meets) lies on it: the collision shape is the rendered outline, not a chord inside it.
            r_v = radius / math.cos(half / _ARC_SEGMENTS)
            self._vertex_radius = r_v  # the outline's corners, beyond the nominal radius
            arc = [(r_v * math.cos(phi + t) - self._rest * d[0], r_v * math.sin(phi + t) - self._rest * d[1]) for t in np.linspace(-half, half, _ARC_SEGMENTS + 1)]
            verts = [(-self._rest * d[0], -self._rest * d[1])] + arc
            body = pymunk.Body(m_elem, pymunk.moment_for_poly(m_elem, verts))
            body.position = self.centre.local_to_world((self._rest * d[0], self._rest * d[1]))
            body.angle = angle0
            shape = pymunk.Poly(body, verts)
            shape.friction = 1.0
            shape.elasticity = 0.0
            shape.collision_type = _CT_OBJECT
            shape.filter = pymunk.ShapeFilter(group=_OBJECT_GROUP)
            groove = pymunk.GrooveJoint(self.centre, body, (0.1 * radius * d[0], 0.1 * radius * d[1]), (0.9 * radius * d[0], 0.9 * radius * d[1]), (0, 0))
            spring = pymunk.DampedSpring(self.centre, body, (0, 0), (0, 0), self._rest, k_elem, c_elem)
            lock = pymunk.GearJoint(self.centre, body, 0.0, 1.0)
            for joint in (groove, spring, lock):
                joint.collide_bodies = False
                joint.error_bias = (1.0 - _JOINT_CORRECTION) ** (1.0 / self._dt)
            self.space.add(body, shape, groove, spring, lock)
            self.elements.append(body)

    # -- stepping ---------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self._steps * self.dt

    def step(self, command: Command) -> None:
        """Apply ``command`` for one control period (all substeps)."""
        self._axes.command((command.vx, command.vy, command.omega, command.jaw, command.plunger))
        if self._out_of_reach():
            self._advance_free()
            return
        total, peak = [0.0, 0.0], [-math.inf, -math.inf]
        older, old = self._recent  # the jaws' forces over the two physics steps before
        now = self._force_now
        n, dt, space, axes = self.substeps, self._dt, self.space, self._axes
        # pymunk swallows an exception raised in its callbacks: hold a signal until the period is done.
        with critical():
            for _ in range(n):
                if self._moving or not axes.at_rest():
                    self._move_actuators()
                space.step(dt)
                new = self._jaw_forces()
                if new is not _NO_FORCE or older is not _NO_FORCE or old is not _NO_FORCE:
                    # A jaw opening faster than the element it held can follow loses the contact
                    # for a step, and the element hits it in the next: the median of three steps
                    # ignores that pair.
                    now = (_median(older[0], old[0], new[0]), _median(older[1], old[1], new[1]))
                    total[0] += new[0]
                    total[1] += new[1]
                else:
                    now = _NO_FORCE
                if now[0] > peak[0]:
                    peak[0] = now[0]
                if now[1] > peak[1]:
                    peak[1] = now[1]
                older, old = old, new
            self._steps += n
            self._recent = (older, old)
            self._force_now = now
            self._force_mean = (total[0] / n, total[1] / n)
            self._force_peak = (peak[0], peak[1])
            self._update_bonds()

    def _out_of_reach(self) -> bool:
        """No part can touch the object within this period: it is at rest and unbonded, and each
        part is further from it than the part can travel (the axes' speed bounds). Reads the
        actuators' exact pose, not pymunk's bodies, and changes nothing."""
        if self._bonds:
            return False
        bodies = (self.centre, *self.elements)
        if any(b.velocity != (0.0, 0.0) or b.angular_velocity != 0.0 for b in bodies):
            return False
        bound = self._axes.speed_bound()
        if bound is None:
            return False
        T = self.period / TIME
        vx, vy, w, vj, vp = bound[0] / VELOCITY, bound[1] / VELOCITY, bound[2] * TIME, bound[3] / VELOCITY, bound[4] / VELOCITY
        # The jaws' and the plunger's travel limits are handled step by step.
        if self._jaw_gap - vj * T < 0.0 or self._jaw_gap + vj * T > self._max_gap or self._plunger_pos - vp * T < 0.0 or self._plunger_pos + vp * T > self._stroke:
            return False
        centre = self.centre.position
        # An element's corners lie r_v from the centre at rest; pushed out along its groove, further.
        radius = max((b.position - centre).length for b in self.elements) - self._rest + self._vertex_radius
        ends = self._body_ends()
        bx, by, th = self._stage_pose
        c, s = math.cos(th), math.sin(th)
        for verts, body, axis in self._parts:
            ex, ey = ends[body]
            world = [(ex + c * x - s * y, ey + s * x + c * y) for x, y in verts]
            v_axis = vj if axis == 3 else vp
            # Turning about the stage while the part moves out along its axis: the lever grows by that travel.
            lever = max(math.hypot(x - bx, y - by) for x, y in world) + v_axis * T
            reach = (math.hypot(vx, vy) + w * lever + v_axis) * T + _REACH_MARGIN
            if _distance_outside(centre.x, centre.y, world) - radius <= reach:
                return False
        return True

    def _body_ends(self) -> tuple[tuple[float, float], ...]:
        """Where the actuators have the stage, the left and right jaws and the plunger (internal)."""
        return body_origins(*self._stage_pose, self._jaw_gap, self._plunger_pos)

    def _place_exactly(self) -> None:
        """Put the stage, jaws and plunger where the actuators have them; the next pymunk step places them again."""
        th = self._stage_pose[2]
        for body, end in zip(self._kinematic, self._body_ends()):
            body.position = end
            body.angle = th
        self._placed = [None] * 4
        self._moving, self._coasting = True, None

    def _advance_free(self) -> None:
        """The period of a gripper out of the object's reach: the axes advance at once, pymunk not at all."""
        n = self.substeps
        vx, vy, w, vj, vp = self._limited(self._axes.advance(n), self._jaw_gap, self._plunger_pos)
        T = n * self._dt
        self._jaw_gap += vj * T
        self._plunger_pos += vp * T
        bx, by, th = self._stage_pose
        self._stage_pose = (bx + vx * T, by + vy * T, th + w * T)
        self._place_exactly()
        self._steps += n
        self._recent = (_NO_FORCE, _NO_FORCE)
        self._force_now = self._force_mean = self._force_peak = (0.0, 0.0)
        self._update_bonds()

    def _post_solve(self, arb: pymunk.Arbiter, space: pymunk.Space, data: tuple[int, float]) -> None:
        """Add a tip-element contact's impulse of this step to its jaw (``data``: index, sign), along the jaw's inward normal."""
        i, sign = data
        j = arb.total_impulse  # pymunk's sign: on the tip (shape a), from the element
        th = self._stage_pose[2]
        # The tip is pushed back outward, away from the axis: that is the squeeze it applies.
        self._impulse[i] -= sign * (j.x * math.sin(th) - j.y * math.cos(th))

    def _jaw_forces(self) -> tuple[float, float]:
        """Each jaw's squeeze force over the physics step just taken: contact push less bond pull, internal.

        Tends the bonds on the way (:meth:`_tend_bonds`), which read the same impulses.
        """
        imp = self._impulse
        if not self._bonds:
            if imp[0] == 0.0 and imp[1] == 0.0:
                return _NO_FORCE
            out = (imp[0] / self._dt, imp[1] / self._dt)
            imp[0] = imp[1] = 0.0
            return out
        out = [imp[0], imp[1]]
        imp[0] = imp[1] = 0.0
        self._tend_bonds(out)
        return out[0] / self._dt, out[1] / self._dt

    def _move_actuators(self) -> None:
        """Advance the axes by one physics step and set the kinematic bodies for pymunk's step."""
        dt = self._dt
        coast = self._coasting
        if coast is not None and self._axes.settled():
            # Settled at the velocities the bodies already have: pymunk's own move is exact,
            # unless a jaw or the plunger would reach the end of its travel in this step.
            gap, pos = self._jaw_gap + coast[3] * dt, self._plunger_pos + coast[4] * dt
            # Two steps: the contacts of this one are solved at the next one's velocity.
            gap2, pos2 = gap + coast[3] * dt, pos + coast[4] * dt
            if 0.0 <= min(gap, gap2) and max(gap, gap2) <= self._max_gap and 0.0 <= min(pos, pos2) and max(pos, pos2) <= self._stroke:
                self._jaw_gap, self._plunger_pos = gap, pos
                bx, by, th = self._stage_pose
                self._stage_pose = (bx + coast[0] * dt, by + coast[1] * dt, th + coast[2] * dt)
                return
        vx, vy, w, vj, vp = actual = self._limited(self._axes.update(), self._jaw_gap, self._plunger_pos)
        # The actuators' exact positions at the end of this step.
        self._jaw_gap += vj * dt
        self._plunger_pos += vp * dt
        bx, by, th = self._stage_pose
        self._stage_pose = (bx + vx * dt, by + vy * dt, th + w * dt)
        nxt = self._limited(self._axes.peek(), self._jaw_gap, self._plunger_pos)
        self._place_gripper_parts(actual, nxt)
        self._moving = any(actual)
        steady = self._axes.settled() and actual == nxt and w == 0.0
        self._coasting = actual if steady and self._moving else None

    # -- adhesion ---------------------------------------------------------------------------
    def _touching(self, body: pymunk.Body, shape: pymunk.Shape | None = None) -> list[tuple[pymunk.Body, tuple[float, float]]]:
        """(element body, contact point) pairs for arbiters on ``body`` (optionally one shape)."""
        found = []

        def visit(arb: pymunk.Arbiter) -> None:
            a, b = arb.shapes
            mine, other = (a, b) if a.body is body else (b, a)
            if shape is not None and mine is not shape:
                return
            if other.collision_type != _CT_OBJECT:
                return
            points = arb.contact_point_set.points
            if points:
                p = points[0].point_a if mine is a else points[0].point_b
                found.append((other.body, (p.x, p.y)))

        with critical():  # pymunk swallows an exception raised in its callback
            body.each_arbiter(visit)
        return found

    def separation(self, side: str) -> float | None:
        """How far a bonded element has come off its tip along the jaw's normal, m (None: no bond)."""
        bond = self._bonds.get(side)
        return None if bond is None else self._separation(side, bond) * LENGTH

    def _separation(self, side: str, bond: pymunk.SlideJoint) -> float:
        """Gap between the surfaces that touched, along the jaw's normal, beyond the bond's free length; internal."""
        d = bond.b.local_to_world(bond.anchor_b) - bond.a.local_to_world(bond.anchor_a)
        th = self._stage_pose[2]
        sign = 1.0 if side == "left" else -1.0
        # The element sits on the tip's inner side: it comes off towards the gripper axis.
        return max(0.0, sign * (d.x * math.sin(th) - d.y * math.cos(th)) - _BOND_SLACK)

    def _tend_bonds(self, impulse: list[float]) -> None:
        """Take each bond's pull off the jaws' squeeze ``impulse``; set what it holds at its separation.

        A bond at the adhesion range is gone. Two tips pulling the object
        apart load both bonds alike (the object between them is in series
        with both), so only the weaker one can reach its pull-off, and the
        object, whose inertia is negligible at this scale, stays on the
        stronger one. The simulated object is far heavier than the real one,
        and its recoil from a pull-off would ring and tear the stronger bond
        too; so the weaker one lets go as soon as both pull by more than
        ``_PULLED`` of its pull-off force.
        """
        th = self._stage_pose[2]
        sin, cos = math.sin(th), math.cos(th)
        pulled = []
        for side, bond in list(self._bonds.items()):
            j = bond.impulse
            if j == 0.0:
                # Slack: the surfaces are within the bond's free length, so it holds all it can.
                if self._holds[side] != self._pull_off[side]:
                    bond.max_force = self._holds[side] = self._pull_off[side]
                continue
            i, sign = (0, 1.0) if side == "left" else (1, -1.0)
            jaw, element, anchor_a, anchor_b = self._anchors[side]
            d = element.local_to_world(anchor_b) - jaw.local_to_world(anchor_a)
            normal = sign * (d.x * sin - d.y * cos)  # the element comes off towards the gripper axis
            length = d.length
            if length > 0.0:
                impulse[i] -= j * normal / length  # it pulls the element back towards the tip
            s = max(0.0, normal - _BOND_SLACK)
            if s >= self._range:
                self.space.remove(self._bonds.pop(side))
                continue
            if normal > 0.0:
                pulled.append((j * normal / length / self._dt, side))  # pulling it off, not sideways
            hold = self._pull_off[side] * (1.0 - (s / self._range) ** 2)
            if hold != self._holds[side]:
                bond.max_force = self._holds[side] = hold
        if len(pulled) == 2 and min(pulled)[0] > _PULLED * min(self._pull_off.values()):
            self.space.remove(self._bonds.pop(min(self._pull_off, key=self._pull_off.get)))

    def _update_bonds(self) -> None:
        """Bond a tip to the element it comes into contact with.

        A bond forms when a contact begins, not along a sliding contact: once
        broken, it forms again only after the tip has let go of the object.
        """
        for side in _SIDES:
            touching = self._touching(self.jaws[side], self.tip_shapes[side])
            began = bool(touching) and not self._touched[side]
            self._touched[side] = bool(touching)
            if side in self._bonds or not began:
                continue
            if touching:
                element, point = touching[0]
                anchors = (self.jaws[side].world_to_local(point), element.world_to_local(point))
                joint = pymunk.SlideJoint(self.jaws[side], element, *anchors, 0.0, _BOND_SLACK)
                self._anchors[side] = (self.jaws[side], element, *anchors)
                joint.max_force = self._holds[side] = self._pull_off[side]
                joint.error_bias = (1.0 - _JOINT_CORRECTION) ** (1.0 / self._dt)
                self.space.add(joint)
                self._bonds[side] = joint

    # -- observation ------------------------------------------------------------------------
    def element_radii(self) -> np.ndarray:
        """Distance (K,) from the object centre to each element's outer apex, m."""
        c = self.centre.position
        r = np.array([(b.position - c).length for b in self.elements])
        return (r + (self._radius - self._rest)) * LENGTH

    def object_outline(self, vertices: int = 96) -> np.ndarray:
        """The object's outline (vertices, 2), m."""
        c = self.centre.position
        return outline((c.x * LENGTH, c.y * LENGTH), self.centre.angle, self.element_radii(), vertices)

    def pose(self) -> GripperPose:
        bx, by, th = self._stage_pose
        return GripperPose(bx * LENGTH, by * LENGTH, th, self._jaw_gap * LENGTH, self._plunger_pos * LENGTH)

    def _element_force(self, side: str, sign: float) -> float:
        """The elements' spring and dashpot force along the jaw's inward normal, internal units.

        For comparison only: it misses what an element's groove carries
        (past the linear range, where neighbouring elements meet the jaw at
        an angle) and the elements' inertia; the contact force does not.
        """
        touching = []
        for body, _ in self._touching(self.jaws[side]):
            if body not in touching:
                touching.append(body)
        bond = self._bonds.get(side)
        if bond is not None and bond.b not in touching:
            touching.append(bond.b)
        if not touching:
            return 0.0
        th = self._stage_pose[2]
        inward = (math.sin(th) * sign, -math.cos(th) * sign)  # towards the axis
        c, vc = self.centre.position, self.centre.velocity
        total = 0.0
        for body in touching:
            d = body.position - c
            r = d.length
            if r > 0:
                rate = ((body.velocity - vc).dot(d)) / r
                # A compressed element pushes outward along its radius (spring and damper); the jaw pushes back.
                push = self._k_elem * (self._rest - r) - self._c_elem * rate
                total += push * -(d.x * inward[0] + d.y * inward[1]) / r
        return total

    def truth(self) -> GroundTruth:
        """The ground truth now, SI."""
        pose = self.pose()
        outline_pts = self.object_outline(_LENGTH_VERTICES)
        n = np.array([-math.sin(pose.angle), math.cos(pose.angle)])
        proj = outline_pts @ n
        elastic = tuple(self._element_force(side, sign) * FORCE for side, sign in (("left", 1.0), ("right", -1.0)))
        contact = tuple(bool(self._touching(self.jaws[side])) for side in _SIDES)
        vx, vy, w, vj, vp = self._limited(self._axes.velocity, self._jaw_gap, self._plunger_pos)
        c = self.centre.position
        return GroundTruth(
            time=self.time,
            pose=pose,
            tips_centre=tuple(float(v) for v in tips_centre(self.g, pose)),
            object_centre=(c.x * LENGTH, c.y * LENGTH),
            object_length=float(proj.max() - proj.min()),
            contact_force=(self._force_now[0] * FORCE, self._force_now[1] * FORCE),
            contact_force_mean=(self._force_mean[0] * FORCE, self._force_mean[1] * FORCE),
            contact_force_peak=(self._force_peak[0] * FORCE, self._force_peak[1] * FORCE),
            element_force=elastic,
            separation=tuple(self.separation(side) or 0.0 for side in _SIDES),
            contact=contact,
            bonded=tuple(side in self._bonds for side in _SIDES),
            plunger_contact=bool(self._touching(self.plunger)),
            velocity=Command(vx * VELOCITY, vy * VELOCITY, w / TIME, vj * VELOCITY, vp * VELOCITY),
        )


def body_origins(x: float, y: float, angle: float, jaw_gap: float, plunger: float) -> tuple[tuple[float, float], ...]:
    """The origins of the stage, left jaw, right jaw and plunger bodies for a gripper pose, internal units."""
    c, s = math.cos(angle), math.sin(angle)
    return ((x, y), (x - s * jaw_gap, y + c * jaw_gap), (x + s * jaw_gap, y - c * jaw_gap), (x + c * plunger, y + s * plunger))


def _median(a: float, b: float, c: float) -> float:
    """The middle one of three values (``sorted`` of a tuple costs a step three times as much)."""
    return max(min(a, b), min(max(a, b), c))


def _distance_outside(px: float, py: float, poly: list[tuple[float, float]]) -> float:
    """Distance from a point to a convex polygon, 0 inside it."""
    n = len(poly)
    inside, best = True, math.inf
    area = sum(poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1] for i in range(n))
    for i in range(n):
        (ax, ay), (bx, by) = poly[i], poly[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        if (ex * (py - ay) - ey * (px - ax)) * area < 0.0:
            inside = False
        t = min(max(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        best = min(best, math.hypot(px - ax - t * ex, py - ay - t * ey))
    return 0.0 if inside else best


def snapshot(plant: Plant, scene: SceneConfig) -> Scene:
    """The plant's state as the renderer's plain geometry (plant -> scene)."""
    return world_scene(plant.g, plant.pose(), plant.object_outline(scene.outline_vertices), plant.obj.position[2], scene)
