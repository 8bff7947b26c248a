"""The mechanical system: a top-view microgripper and a soft object at its physical mass (paper Sec. 2).

Internal units
--------------
The SI <-> internal conversion happens only in this module, through the
constants below: length 1 um, time 1 ms, mass 1 mg; hence force 1 uN,
velocity 1 mm/s, stiffness 1 N/m.

Model
-----
- Gripper: a stage (x, y, rotation), two jaws that open and close
  symmetrically along the gripper's y axis and a plunger sliding along the
  gripper axis between them, each velocity-commanded through its actuator
  model (:mod:`mvsim.sim.actuators`: ``ideal`` or ``piezo``), the jaws and the
  plunger stopping at their travel limits. Each part's outline is a pymunk
  shape in its own body frame; pymunk's point query gives the object
  centre's distance to it and the contact normal (collision detection).
- Object: a massless viscoelastic disc on the substrate
  (:mod:`mvsim.sim.softobject`): per contact a Kelvin-Voigt element with an
  optional Maxwell arm, adhesion with a JKR/DMT pull-off and a cohesive
  zone, and Coulomb friction to the substrate; every physics step solves its
  equilibrium exactly (implicit in the dashpots, exact in the arm).
- Medium: a moving fluid pulls the object by Stokes' drag and agitates it
  thermally (:mod:`mvsim.sim.medium`), in the same equilibrium as the
  contacts and friction; it scales the work of adhesion.
- Time: ``substeps`` fixed physics steps per control period. A period in
  which no part can reach the object, the object is at rest and unbonded
  and no medium moves it is advanced at once: nothing in it could change.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from mvsim.schema import GripperConfig, MediumConfig, ObjectConfig, SceneConfig
from mvsim.sim.actuators import make_axes
from mvsim.sim.bodies import body_origins, distance_outside, gripper_body_parts, penetrations
from mvsim.sim.geometry import GripperPose, tips_centre, world_scene
from mvsim.sim.medium import Medium, moves
from mvsim.sim.scene import Disc, Scene
from mvsim.sim.equilibrium import displacement, face_grip, held_displacement, turns_held
from mvsim.sim.softobject import REST, Contact, ContactLaw, breaks, mass, pull_off_force, settle, vibration_force
from mvsim.sim.state import Command, GroundTruth

# Internal units, in SI.
LENGTH = 1e-6  # m
TIME = 1e-3  # s
MASS = 1e-6  # kg
FORCE = MASS * LENGTH / TIME**2  # 1e-6 N
VELOCITY = LENGTH / TIME  # 1e-3 m/s
STIFFNESS = FORCE / LENGTH  # 1 N/m
_SIDES = ("left", "right")
_PARTS = ("left", "right", "plunger")  # the moving bodies, each one contact with the object
_NO_FORCE = (0.0, 0.0)
_LENGTH_VERTICES = 360  # outline vertices for the true length along the squeeze axis
# Internal length: a part this much further from the object than it can travel in a period cannot
# touch it in that period (the object's extent and the parts' travel are bounded on their own).
_REACH_MARGIN = 1.0
_FAR = -1e30  # internal length: the penetration of a part out of reach


def substeps_per_period(sample_hz: float, max_step: float) -> int:
    """The whole number of physics steps per control period, each at most ``max_step`` s."""
    return max(1, math.ceil((1.0 / sample_hz) / max_step - 1e-9))


class Plant:
    """The gripper and the object.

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
    medium : MediumConfig, optional
        The fluid (air when None); with ``obj.motion`` it moves the object.
    medium_rng : numpy.random.Generator, optional
        The medium's own generator (thermal agitation, ``obj.motion.thermal``).
    """

    def __init__(self, gripper: GripperConfig, obj: ObjectConfig, sample_hz: float, max_step: float, rng: np.random.Generator,
                 medium: MediumConfig | None = None, medium_rng: np.random.Generator | None = None):
        self.g = gripper
        self.obj = obj
        self.substeps = substeps_per_period(sample_hz, max_step)
        self.period = 1.0 / sample_hz
        self.dt = self.period / self.substeps  # s
        self._dt = self.dt / TIME  # internal
        self._steps = 0
        self._axes = make_axes([gripper.stage, gripper.stage, gripper.rotation, gripper.jaws, gripper.plunger], self.dt)
        # Each part's outline as a pymunk shape in its own body frame (collision detection by point query).
        frame = pymunk.Body(body_type=pymunk.Body.STATIC)
        self._shapes = {}
        for name, poly in gripper_body_parts(gripper).items():
            shape = pymunk.Poly(frame, [tuple(p) for p in poly / LENGTH], radius=0.0)
            shape.cache_bb()
            self._shapes[name] = shape
        self._corners = {name: [tuple(v) for v in shape.get_vertices()] for name, shape in self._shapes.items()}
        self._jaw_gap = gripper.jaw_gap / LENGTH
        self._plunger_pos = gripper.plunger_position / LENGTH
        self._max_gap = gripper.max_jaw_gap / LENGTH
        self._stroke = gripper.plunger_stroke / LENGTH
        x, y, _ = gripper.position
        self._stage_pose = (x / LENGTH, y / LENGTH, gripper.angle)  # internal, exact
        self._moving = False
        self._coasting: tuple[float, ...] | None = None  # settled axis velocities, internal
        # The object.
        self._radius = obj.diameter / 2.0 / LENGTH
        self._centre = (obj.position[0] / LENGTH, obj.position[1] / LENGTH)
        self._attitude = 0.0  # rad, world (GroundTruth.object_angle)
        self._outline: dict[int, tuple[tuple, Disc]] = {}  # by vertex count: the last object geometry built, and for which state
        self._friction = obj.substrate_friction / FORCE
        self._tip_friction = float(obj.tip_friction)  # Coulomb coefficient at the jaws' faces
        self._law = ContactLaw.of(obj, STIFFNESS, TIME).step(self._dt)
        self._range = obj.adhesion.range / LENGTH
        medium = medium or MediumConfig()
        self._medium = Medium(obj.motion, medium, obj.diameter / 2.0, self.dt, medium_rng or np.random.default_rng(0)) if moves(obj.motion) else None
        spread = rng.uniform(-obj.adhesion.variation, obj.adhesion.variation, size=2)
        # N, each tip's pull-off on its face and on an edge (the plunger does not adhere: issue #22's model).
        self.pull_off = {side: float(pull_off_force(obj) * medium.adhesion_factor * (1.0 + s)) for side, s in zip(_SIDES, spread)}
        edge = {side: float(pull_off_force(obj, edge=True) * medium.adhesion_factor * (1.0 + s)) for side, s in zip(_SIDES, spread)}
        self._contacts = {name: Contact(self.pull_off.get(name, 0.0) / FORCE, edge.get(name, 0.0) / FORCE) for name in _PARTS}
        # What a vibrating jaw must move: the object (its mass, kg, and radius, m) in the medium.
        self._vibrated = (mass(obj), obj.diameter / 2.0, medium)
        self._force_now = self._force_mean = self._force_peak = _NO_FORCE

    # -- stepping ---------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self._steps * self.dt

    def step(self, command: Command) -> None:
        """Apply ``command`` for one control period (all substeps)."""
        self._axes.command((command.vx, command.vy, command.omega, command.jaw, command.plunger))
        shake = vibration_force(*self._vibrated, command.vibration_amplitude, command.vibration_frequency) if command.vibration_amplitude else 0.0
        self._contacts["left"].shake = self._contacts["right"].shake = shake / FORCE
        near = self._within_reach()
        if not near and self._at_rest() and not self._may_stop() and self._medium is None:
            self._advance_free()
            return
        n = self.substeps
        total, peak = [0.0, 0.0], [-math.inf, -math.inf]
        now = _NO_FORCE
        axes = self._axes
        for i in range(n):
            before = self._stage_pose
            if self._moving or not axes.at_rest():
                self._move_actuators()
            now = self._solve(near, (self._steps + i) * self.dt, before)
            total[0] += now[0]
            total[1] += now[1]
            peak[0], peak[1] = max(peak[0], now[0]), max(peak[1], now[1])
        self._steps += n
        self._force_now = now
        self._force_mean = (total[0] / n, total[1] / n)
        self._force_peak = (peak[0], peak[1])

    def _solve(self, near: tuple[str, ...], t: float = 0.0, before: tuple[float, float, float] | None = None) -> tuple[float, float]:
        """The object's equilibrium at the end of the physics step from ``t`` (s), the stage moved
        from pose ``before`` (internal); each jaw's squeeze force (internal)."""
        contacts, law, rng = self._contacts, self._law, self._range
        K, memory, decay = law.K, law.memory, law.decay
        geometry = penetrations(self._shapes, self._corners, self._stage_pose, self._jaw_gap, self._plunger_pos, self._centre, self._radius, near)
        if contacts["left"].shake:  # a bond the vibration alone pulls harder than it holds lets go
            contacts["left"].shaken_off()
            contacts["right"].shaken_off()
        terms = []
        for name, p, nx, ny, edge in geometry:
            c = contacts[name]
            c.on_edge = edge
            terms.append((p, nx, ny, K, decay * c.q - memory * c.u, c.hold()))
        drag = None  # the fluid's pull over this step, internal units
        if self._medium is not None:
            c, fx, fy = self._medium.pull(self._centre[0] * LENGTH, self._centre[1] * LENGTH, t)
            drag = (c / STIFFNESS, fx / FORCE, fy / FORCE)
        held = face_grip(contacts, self._stage_pose, before, self._centre, self._tip_friction) if self._tip_friction else None
        while True:
            dx, dy = displacement(terms, self._friction, drag) if held is None else held_displacement(terms, self._friction, drag, *held)
            # A bond pulled open past its cohesive zone lets go within the step: solve again without it.
            # Of two, the weaker goes first: the tension that opens it rises in both alike.
            opened = [(H, i) for i, (p, nx, ny, _, A, H) in enumerate(terms) if H > 0.0 and breaks(p - nx * dx - ny * dy, K, A, H, rng)]
            if not opened:
                break
            i = min(opened)[1]
            contacts[geometry[i][0]].bonded = False
            p, nx, ny, _, A, _ = terms[i]
            terms[i] = (p, nx, ny, K, A, 0.0)
        for name, p, nx, ny, _ in geometry:
            settle(contacts[name], law, p - nx * dx - ny * dy, (nx, ny), rng)
        if len(geometry) < len(_PARTS):
            for name, c in contacts.items():
                if (c.u != 0.0 or c.q != 0.0 or c.bonded) and name not in near:
                    settle(c, law, _FAR, c.normal, rng)
                    if abs(c.u) < REST and abs(c.q) < REST * K:
                        c.u = c.q = 0.0
                        c.touching = False
        if dx or dy:
            cx, cy = self._centre
            self._centre = (cx + dx, cy + dy)
        if before is not None and before[2] != self._stage_pose[2] and turns_held(contacts, self._tip_friction, self._friction):
            self._attitude += self._stage_pose[2] - before[2]
        left, right = contacts["left"], contacts["right"]
        if not (left.force or right.force):
            return _NO_FORCE
        th = self._stage_pose[2]
        s, co = math.sin(th), math.cos(th)
        # Along each jaw's inward normal (towards the gripper axis): the squeeze it applies.
        return (left.force * (left.normal[0] * s - left.normal[1] * co), -right.force * (right.normal[0] * s - right.normal[1] * co))

    def _at_rest(self) -> bool:
        """The object carries no force, bond or deformation: nothing in it moves by itself."""
        return not any(c.bonded or c.u or c.q or c.touching for c in self._contacts.values())

    def _may_stop(self) -> bool:
        """A jaw or the plunger could reach the end of its travel within this period (stepped: they stop there)."""
        bound = self._axes.speed_bound()
        if bound is None:
            return True
        T = self.period / TIME
        vj, vp = bound[3] / VELOCITY * T, bound[4] / VELOCITY * T
        return self._jaw_gap - vj < 0.0 or self._jaw_gap + vj > self._max_gap or self._plunger_pos - vp < 0.0 or self._plunger_pos + vp > self._stroke

    def _within_reach(self) -> tuple[str, ...]:
        """The parts that can touch the object within this period (the axes' speed bounds), or all."""
        bound = self._axes.speed_bound()
        if bound is None:
            return _PARTS
        T = self.period / TIME
        vx, vy, w, vj, vp = bound[0] / VELOCITY, bound[1] / VELOCITY, bound[2] * TIME, bound[3] / VELOCITY, bound[4] / VELOCITY
        ends = self._body_ends()
        bx, by, th = self._stage_pose
        c, s = math.cos(th), math.sin(th)
        cx, cy = self._centre
        gaps, reaches = {}, {}
        for i, name in enumerate(_PARTS):
            ex, ey = ends[i + 1]
            world = [(ex + c * x - s * y, ey + s * x + c * y) for x, y in self._corners[name]]
            v_axis = vj if name != "plunger" else vp
            # Turning about the stage while the part moves out along its axis: the lever grows by that travel.
            lever = max(math.hypot(x - bx, y - by) for x, y in world) + v_axis * T
            reaches[name] = (math.hypot(vx, vy) + w * lever + v_axis) * T + _REACH_MARGIN
            gaps[name] = -math.inf if self._contacts[name].bonded else distance_outside(cx, cy, world) - self._radius
        if self._medium is not None:  # the fluid can carry the object towards a part within the period
            drift = self._medium.reach(self.period) / LENGTH
            gaps = {name: g - drift for name, g in gaps.items()}
        near = [name for name in _PARTS if gaps[name] <= reaches[name]]
        if not near:
            return ()
        # A part that touches can push the object, no faster than itself, into the reach of another:
        # every part within its own reach plus the farthest the near ones can carry the object.
        carried = max(reaches[name] for name in near)
        return tuple(name for name in _PARTS if gaps[name] <= reaches[name] + carried)

    def _limited(self, velocity: list[float], gap: float, pos: float) -> tuple[float, ...]:
        """Axis velocities in internal units, a jaw stopping on the axis and fully open, the plunger at its ends."""
        dt = self._dt
        vx, vy, w, vj, vp = velocity
        vj, vp = vj / VELOCITY, vp / VELOCITY
        vj = min(max(vj, -gap / dt), (self._max_gap - gap) / dt)
        vp = min(max(vp, -pos / dt), (self._stroke - pos) / dt)
        return (vx / VELOCITY, vy / VELOCITY, w * TIME, vj, vp)

    def _body_ends(self) -> tuple[tuple[float, float], ...]:
        """Where the actuators have the stage, the left and right jaws and the plunger (internal)."""
        return body_origins(*self._stage_pose, self._jaw_gap, self._plunger_pos)

    def _advance_free(self) -> None:
        """A period out of the object's reach, the object at rest: the axes advance at once."""
        n = self.substeps
        vx, vy, w, vj, vp = self._limited(self._axes.advance(n), self._jaw_gap, self._plunger_pos)
        T = n * self._dt
        self._jaw_gap += vj * T
        self._plunger_pos += vp * T
        bx, by, th = self._stage_pose
        self._stage_pose = (bx + vx * T, by + vy * T, th + w * T)
        self._moving, self._coasting = True, None
        self._steps += n
        self._force_now = self._force_mean = self._force_peak = _NO_FORCE

    def _move_actuators(self) -> None:
        """Advance the axes by one physics step."""
        dt = self._dt
        coast = self._coasting
        if coast is not None and self._axes.settled():
            # Settled: the velocities stay, unless a jaw or the plunger would reach the end of its travel.
            gap, pos = self._jaw_gap + coast[3] * dt, self._plunger_pos + coast[4] * dt
            if 0.0 <= gap <= self._max_gap and 0.0 <= pos <= self._stroke:
                self._jaw_gap, self._plunger_pos = gap, pos
                bx, by, th = self._stage_pose
                self._stage_pose = (bx + coast[0] * dt, by + coast[1] * dt, th + coast[2] * dt)
                return
        vx, vy, w, vj, vp = actual = self._limited(self._axes.update(), self._jaw_gap, self._plunger_pos)
        self._jaw_gap += vj * dt
        self._plunger_pos += vp * dt
        bx, by, th = self._stage_pose
        self._stage_pose = (bx + vx * dt, by + vy * dt, th + w * dt)
        self._moving = any(actual)
        # Coast only where the next step's mean velocity is this one's (a piezo settles, yet rings).
        steady = self._axes.settled() and self._moving and actual == self._limited(self._axes.peek(), self._jaw_gap, self._plunger_pos)
        self._coasting = actual if steady else None

    # -- observation ------------------------------------------------------------------------
    def cuts(self) -> list[tuple[float, float, float]]:
        """The object's flattened patches: (nx, ny, indentation m), normal from the part into the object."""
        return [(c.normal[0], c.normal[1], c.u * LENGTH) for c in self._contacts.values() if c.u > 0.0]

    def object_disc(self, vertices: int = 96) -> Disc:
        """The object as plain geometry: the disc flattened where it is indented, outlined by ``vertices``."""
        c = self._centre
        start = self._stage_pose[2] + math.pi / 2.0  # vertices on the squeeze axis
        key = (c, self._radius, tuple(self.cuts()), vertices, start)
        # Asked for by the scene and the truth every period, and the same while the object rests:
        # kept (its outline built once) for the last state it was built for.
        kept = self._outline.get(vertices)
        if kept is None or kept[0] != key:
            kept = self._outline[vertices] = (key, Disc((c[0] * LENGTH, c[1] * LENGTH), self._radius * LENGTH, key[2], vertices, start))
        return kept[1]

    def pose(self) -> GripperPose:
        bx, by, th = self._stage_pose
        return GripperPose(bx * LENGTH, by * LENGTH, th, self._jaw_gap * LENGTH, self._plunger_pos * LENGTH)

    def separation(self, side: str) -> float | None:
        """A bonded surface's opening off its tip, m (None: no bond)."""
        c = self._contacts[side]
        return c.separation * LENGTH if c.bonded else None

    def truth(self) -> GroundTruth:
        """The ground truth now, SI."""
        pose = self.pose()
        outline_pts = self.object_disc(_LENGTH_VERTICES).outline
        n = np.array([-math.sin(pose.angle), math.cos(pose.angle)])
        proj = outline_pts @ n
        th = pose.angle
        elastic = []
        for side, sign in (("left", 1.0), ("right", -1.0)):
            c = self._contacts[side]
            active = c.touching or c.bonded
            elastic.append(c.elastic * sign * (c.normal[0] * math.sin(th) - c.normal[1] * math.cos(th)) * FORCE if active else 0.0)
        vx, vy, w, vj, vp = self._limited(self._axes.velocity, self._jaw_gap, self._plunger_pos)
        cx, cy = self._centre
        left, right, plunger = (self._contacts[name] for name in _PARTS)
        return GroundTruth(
            time=self.time,
            pose=pose,
            tips_centre=tuple(float(v) for v in tips_centre(self.g, pose)),
            object_centre=(cx * LENGTH, cy * LENGTH),
            object_length=float(proj.max() - proj.min()),
            contact_force=(self._force_now[0] * FORCE, self._force_now[1] * FORCE),
            contact_force_mean=(self._force_mean[0] * FORCE, self._force_mean[1] * FORCE),
            contact_force_peak=(self._force_peak[0] * FORCE, self._force_peak[1] * FORCE),
            element_force=(elastic[0], elastic[1]),
            separation=(left.separation * LENGTH if left.bonded else 0.0, right.separation * LENGTH if right.bonded else 0.0),
            contact=(left.touching and left.force > 0.0, right.touching and right.force > 0.0),
            bonded=(left.bonded, right.bonded),
            plunger_contact=plunger.touching and plunger.force > 0.0,
            velocity=Command(vx * VELOCITY, vy * VELOCITY, w / TIME, vj * VELOCITY, vp * VELOCITY),
            object_angle=self._attitude,
        )


def snapshot(plant: Plant, scene: SceneConfig) -> Scene:
    """The plant's state as the renderer's plain geometry (plant -> scene)."""
    return world_scene(plant.g, plant.pose(), plant.object_disc(scene.outline_vertices), plant.obj.position[2], scene)
