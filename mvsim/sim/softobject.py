"""The soft object at its physical mass: a massless viscoelastic disc on the substrate (paper Sec. 2.1).

A 500 um bead of water-like density weighs ~65 ng; squeezed by N/m-stiff
jaws its inertial time sqrt(m / k) is ~5 us, three orders below the control
period, so inertia is dropped (an overdamped, quasi-static body) and every
physics step solves equilibrium exactly:

- **Deformation**, per contact with a part (each jaw, the plunger): the
  surface's indentation u (m) carries the force f = k_c u + c_c du/dt + q,
  a Kelvin-Voigt element (``object.relaxation_time`` = c/k) in parallel
  with an optional Maxwell arm q (``object.viscoelastic``: a standard linear
  solid), dq/dt = k1_c du/dt - q / tau. Two opposite contacts in series give
  the squeeze stiffness ``object.stiffness`` (k_c = 2 k), so the squeezed
  length obeys the paper's Eq. 6, F = k (D - L), once relaxed. Over a step of
  h with u linear in time the dashpot is exact in mean and the arm exactly
  integrated: f(u1) = K u1 + A.
- **Contact**: a part touches while its face reaches the free surface; the
  surface then follows it (u = the undeformed disc's penetration p) and the
  force is >= 0, or >= -F0 while the tip adheres.
- **Adhesion** (:func:`pull_off_force`): a tip bonds when contact begins and
  holds a tension up to the pull-off F0 of the named contact model; pulled
  harder, the surfaces part at F0 (a Dugdale cohesive zone: constant tension
  over ``adhesion.range`` of separation), and the bond is gone past it.
- **Rigid motion**: the centre stays while the net contact force is within
  the substrate's friction ``object.substrate_friction``; otherwise it slides
  so that the net force equals the friction (the minimiser of the step's
  convex incremental potential plus the friction's dissipation:
  :mod:`mvsim.sim.equilibrium`, with a medium's drag and the jaws' faces' friction).

Internal units are the plant's: 1 um, 1 ms, 1 mg, so forces are uN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mvsim.schema import AdhesionConfig, MediumConfig, ObjectConfig
from mvsim.sim.medium import stokes_drag

REST = 1e-9  # internal length (um): an indentation below this, with no force, has recovered


def mass(obj: ObjectConfig) -> float:
    """The object's mass from its diameter and density, kg."""
    return obj.density * math.pi * obj.diameter**3 / 6.0


def contact_radius(obj: ObjectConfig, edge: bool = False) -> float:
    """The effective radius R* of the tip-object contact, m: 1/R* = 1/R_object + 1/R_tip, with R_tip
    the tip face's curvature (None: flat, R* = R_object), or on a tip's edge its ``edge_radius``."""
    r = obj.diameter / 2.0
    tip = obj.adhesion.edge_radius if edge else obj.adhesion.tip_radius
    return r if tip is None else r * tip / (r + tip)


def pull_off_force(obj: ObjectConfig, edge: bool = False) -> float:
    """The tip-object pull-off force, N: DMT 2 pi R* w, JKR 1.5 pi R* w (w: work of adhesion)."""
    a: AdhesionConfig = obj.adhesion
    factor = {"dmt": 2.0, "jkr": 1.5}[a.model]
    return factor * math.pi * contact_radius(obj, edge) * a.work


def inertial_time(obj: ObjectConfig) -> float:
    """sqrt(m / k): the time scale inertia would act on, s (the model assumes it far below the physics step)."""
    return math.sqrt(mass(obj) / obj.stiffness)


@dataclass(frozen=True)
class ContactLaw:
    """One contact's half of the object, internal units: spring, KV dashpot, Maxwell arm."""

    stiffness: float  # k_c, uN/um
    damping: float  # c_c, uN ms/um
    arm_stiffness: float  # k1_c, uN/um
    arm_time: float  # tau, ms (0: no arm)

    @classmethod
    def of(cls, obj: ObjectConfig, stiffness_unit: float, time: float) -> "ContactLaw":
        """From the config (SI), in the plant's units: ``stiffness_unit`` N/m and ``time`` s."""
        k = 2.0 * obj.stiffness / stiffness_unit  # two in series give object.stiffness
        v = obj.viscoelastic
        arm = v.stiffness > 0.0 and v.relaxation_time > 0.0
        return cls(k, k * obj.relaxation_time / time, 2.0 * v.stiffness / stiffness_unit if arm else 0.0, v.relaxation_time / time if arm else 0.0)

    def step(self, h: float) -> "StepLaw":
        """The law over a step of ``h`` (ms) for an indentation linear in time."""
        if self.arm_time > 0.0:
            decay = math.exp(-h / self.arm_time)
            gain = self.arm_stiffness * self.arm_time / h * -math.expm1(-h / self.arm_time)  # 1 - decay, without cancellation
        else:
            decay, gain = 0.0, 0.0
        rate = self.damping / h
        return StepLaw(self.stiffness + rate + gain, rate + gain, decay, gain)


def vibration_force(mass: float, radius: float, medium: MediumConfig, amplitude: float, frequency: float) -> float:
    """The peak force, N, a tip vibrating at ``amplitude`` (m) and ``frequency`` (Hz) must apply to make
    the object (``mass``, kg, a sphere of ``radius``, m, in ``medium``) follow it: A sqrt((M w^2)^2 + (c w)^2).

    The fluid oscillates with it (Landau and Lifshitz, Fluid Mechanics, sec. 24, problem 5; unbounded
    fluid, a lower bound beside the substrate): the drag c = 6 pi eta R (1 + R / delta) and the mass
    M = m + 3 pi R^2 rho delta + (2/3) pi R^3 rho (the boundary layer and the added mass), delta =
    sqrt(2 eta / (rho w)) the viscous penetration depth; inertia and drag peak a quarter period apart.

    The vibration (kHz) is far faster than the control period and far slower than the object's
    inertial time under the bond (sqrt(m / k) ~ 5 us), so it enters the quasi-static model only
    through this force, which the bond must carry on top of its static tension (inertial release:
    Haliyo, Regnier and Guinot, Mechatronics 13 (2003); Chen et al., J. Micromech. Microeng. 20 (2010)).
    """
    w = 2.0 * math.pi * frequency
    eta, rho = medium.viscosity, medium.density
    # R / delta and rho delta written without delta, which is infinite in a fluid of no density.
    drag = stokes_drag(medium, radius) + 6.0 * math.pi * radius**2 * math.sqrt(eta * rho * w / 2.0)
    entrained = 3.0 * math.pi * radius**2 * math.sqrt(2.0 * eta * rho / w) + 2.0 / 3.0 * math.pi * radius**3 * rho if w > 0 else 0.0
    return amplitude * w * math.hypot((mass + entrained) * w, drag)


def release_frequency(mass: float, radius: float, medium: MediumConfig, amplitude: float, force: float) -> float:
    """The frequency, Hz, at which :func:`vibration_force` reaches ``force`` (N): the lowest that shakes a bond of
    that pull-off loose (it rises with the frequency: bisection on a log scale)."""
    lo, hi = 1e-3, 1e9
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if vibration_force(mass, radius, medium, amplitude, mid) < force else (lo, mid)
    return math.sqrt(lo * hi)


@dataclass(frozen=True)
class StepLaw:
    """f(u1) = K u1 + A with A = -memory u0 + decay q0; the arm's q1 = decay q0 + gain (u1 - u0)."""

    K: float
    memory: float
    decay: float
    gain: float


class Contact:
    """The object's surface where one part meets it: indentation, arm force, bond (internal units)."""

    __slots__ = ("u", "q", "bonded", "pull_off", "edge_pull_off", "on_edge", "separation", "touching", "force", "normal", "elastic", "shake")

    def __init__(self, pull_off: float, edge_pull_off: float):
        self.u = 0.0  # um, indentation of the surface
        self.q = 0.0  # uN, the Maxwell arm's force
        self.bonded = False
        self.pull_off = pull_off  # uN, what this part's bond holds on its face (0: the part does not adhere)
        self.edge_pull_off = edge_pull_off  # uN, ... on an edge, where the contact is as small as the edge's radius
        self.on_edge = False
        self.separation = 0.0  # um, a bonded surface off the part (the cohesive zone's opening)
        self.touching = False
        self.force = 0.0  # uN, on the object along ``normal`` (negative: adhesion pulling)
        self.normal = (0.0, 0.0)  # from the part into the object
        self.elastic = 0.0  # uN, the spring and the arm (the force without the dashpot)
        self.shake = 0.0  # uN, the part's vibration's peak force on the bond (vibration_force), carried on top

    def hold(self) -> float:
        """The tension the contact can carry now, uN."""
        if not self.bonded:
            return 0.0
        if self.shake:
            return max((self.edge_pull_off if self.on_edge else self.pull_off) - self.shake, 0.0)
        return self.edge_pull_off if self.on_edge else self.pull_off

    def shaken_off(self) -> bool:
        """Let go if the part's vibration alone pulls as hard as the bond holds; True if it did."""
        if self.bonded and self.shake and self.hold() <= 0.0:
            self.bonded, self.separation = False, 0.0
            return True
        return False


def breaks(p: float, K: float, A: float, H: float, h_range: float) -> bool:
    """Whether a bond holding ``H`` at penetration ``p`` is pulled open past its cohesive zone."""
    return K * p + A < -H and (-H - A) / K - p >= h_range


def settle(contact: Contact, law: StepLaw, p: float, normal: tuple[float, float], h_range: float) -> bool:
    """Update ``contact`` to the end of the step at penetration ``p``; True if its bond broke."""
    u0, q0 = contact.u, contact.q
    A = -law.memory * u0 + law.decay * q0
    H = contact.hold()
    f = law.K * p + A
    broke = False
    was = contact.touching
    if f >= -H:
        u1, contact.touching, contact.separation = p, True, 0.0
    else:
        f = -H if H else 0.0  # not -0.0: a free surface carries no force
        u1 = (-H - A) / law.K
        contact.touching = False
        contact.separation = u1 - p if contact.bonded else 0.0
        if contact.bonded and contact.separation >= h_range:
            contact.bonded, broke = False, True
            f, u1, contact.separation = 0.0, -A / law.K, 0.0
    if contact.touching and not was and not contact.bonded and contact.pull_off > 0.0:
        contact.bonded = True  # adhesion forms as contact begins (it holds from the next step)
    contact.q = law.decay * q0 + law.gain * (u1 - u0)
    contact.u = u1
    contact.force = f
    contact.normal = normal
    contact.elastic = (law.K - law.memory) * u1 + contact.q
    return broke
