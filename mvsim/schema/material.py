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
    adhesion: AdhesionConfig = field(default_factory=AdhesionConfig)
