"""The soft object's typed config: size, density, viscoelasticity, adhesion, friction (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional


@dataclass
class AdhesionConfig:
    """Tip-object adhesion: a pull-off force from a named contact model, a cohesive zone of ``range``."""

    # Contact model of the pull-off: jkr (1.5 pi R* w: soft, large bodies, Tabor parameter >> 1, as a
    # 500 um hydrogel or cell is) or dmt (2 pi R* w: stiff, small ones). Johnson, Kendall & Roberts,
    # Proc. R. Soc. A 324 (1971); Derjaguin, Muller & Toporov, J. Colloid Interface Sci. 53 (1975).
    model: str = "jkr"
    # J/m^2, work of adhesion w = 2 gamma. Van der Waals solids in air: 0.02-0.1 (Israelachvili,
    # Intermolecular and Surface Forces, 3rd ed. 2011, ch. 13); 0.02 is a polymer or hydrogel surface.
    work: float = 0.02
    # m, the tip's radius of curvature; None: a flat tip, R* = the object's radius.
    tip_radius: Optional[float] = None
    # m: the radius of a tip's edges (its corners seen from above). An object rolled onto an edge
    # touches it over a patch that small: the pull-off there is R_edge / R_object of the face's.
    edge_radius: float = 1e-6
    # m: the cohesive zone's opening (Dugdale): a surface pulled off at the pull-off force stays held
    # at it until this far apart, then lets go. Van der Waals forces between micro parts act below
    # ~100 nm (Fearing 1995, "Survey of sticking effects for micro parts handling", IROS).
    range: float = 100e-9
    variation: float = 0.1  # relative spread of the two tips' pull-off forces, drawn from the seed


@dataclass
class ViscoelasticConfig:
    """A Maxwell arm in parallel with the spring: a standard linear solid (0 stiffness: none)."""

    stiffness: float = 0.0  # N/m, the squeeze stiffness the arm adds at once (relaxes away)
    relaxation_time: float = 0.0  # s, the arm's stress relaxation time


@dataclass
class MediumConfig:
    """The fluid the object is in (conf/medium/): its drag, its thermal agitation, and how much
    of the work of adhesion is left in it."""

    name: str = "air"
    viscosity: float = 1.81e-5  # Pa s: air at 20 C
    density: float = 1.204  # kg/m^3: what the fluid entrains when the object oscillates (the vibrating release)
    temperature: float = 293.15  # K
    # The work of adhesion in this medium over the object's (object.adhesion.work, in air). Immersed,
    # van der Waals attraction falls with the Hamaker constant, about tenfold in water for most
    # solids (Israelachvili, Intermolecular and Surface Forces, 3rd ed. 2011, ch. 13), and no
    # capillary bridge forms.
    adhesion_factor: float = 1.0


@dataclass
class MotionConfig:
    """How the medium moves the object (mvsim/sim/medium.py: Stokes drag toward the medium's
    velocity, against the substrate's friction): presets in conf/object/motion/."""

    model: str = "static"  # static, drift, flow or oscillation: the medium's velocity field
    velocity: List[float] = field(default_factory=lambda: [0.0, 0.0])  # m/s, drift: world (x, y)
    max_velocity: float = 0.0  # m/s, flow: along +x on the channel's centre line (Poiseuille)
    channel_centre: float = -0.2e-3  # m, flow: world y of the centre line
    channel_width: float = 2e-3  # m, flow: across the channel
    amplitude: float = 0.0  # m, oscillation: of the medium's displacement
    frequency: float = 0.0  # Hz, oscillation
    direction: float = 0.0  # rad, oscillation: from world x
    thermal: bool = False  # Brownian agitation at the medium's temperature (Stokes-Einstein)


@dataclass
class ObjectConfig:
    """Soft object: a massless viscoelastic disc on the substrate (mvsim/sim/softobject.py)."""

    diameter: float = 500e-6  # m
    stiffness: float = 2.7778  # N/m, relaxed squeeze force per length change (paper Eq. 6-8)
    position: List[float] = field(default_factory=lambda: [5.2e-3, -0.2e-3, 5e-3])  # m
    # kg/m^3: with the diameter it gives the mass (65 ng for 500 um of water), which only the
    # validation reads: the object's inertial time is microseconds, and the model drops it.
    density: float = 1000.0
    # s, Kelvin-Voigt retardation time c/k: the dashpot force is relaxation_time x stiffness per m/s.
    relaxation_time: float = 0.5e-3
    viscoelastic: ViscoelasticConfig = field(default_factory=ViscoelasticConfig)
    substrate_friction: float = 2e-6  # N, Coulomb friction that keeps it in place
    # Coulomb coefficient between a jaw's face and the object (0: frictionless faces, the paper's model):
    # what holds a grasped object against a pull along the faces (a flow, a transport along the axis).
    tip_friction: float = 0.0
    # N: a squeeze force above this damages the object (pick and place's damaged). The paper gives none:
    # three times its reference force, 195 uN, squeezes the paper's object by 14 %.
    max_force: float = 195e-6
    adhesion: AdhesionConfig = field(default_factory=AdhesionConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
