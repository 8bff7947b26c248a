"""The gripper's typed config: geometry, axes and their actuators (ideal or piezo; SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List


@dataclass
class ActuatorConfig:
    """A velocity-commanded axis, as ``model`` (:mod:`mvsim.sim.actuators`) has it move.

    ``ideal``: saturation at ``max_velocity``, then a first-order lag of
    ``time_constant``. ``piezo``: the command, saturated at ``max_velocity``,
    is integrated into a piezo's drive, which moves the axis through the
    hysteresis, creep and dynamics of ``piezo`` (``time_constant`` unused).
    """

    max_velocity: float = 2e-3  # m/s (rad/s for a rotary axis)
    time_constant: float = 2e-3  # s; 0 = the velocity follows the command at once
    model: str = "ideal"  # "ideal" or "piezo"
    piezo: PiezoConfig = field(default_factory=lambda: PiezoConfig())


# Piezo axes (issue 10). The model's structure, hysteresis and creep in series with the
# dynamics, is Rakotondrabe, Clevy & Lutz's ("Complete open loop control of hysteretic, creeped,
# and oscillating piezoelectric cantilevers", IEEE T-ASE 7(3), 2010); the Bouc-Wen form is
# Rakotondrabe's ("Bouc-Wen modeling and inverse multiplicative structure to compensate
# hysteresis nonlinearity in piezoelectric actuators", IEEE T-ASE 8(2), 2011). The values are
# representative of the ranges below, not identified on a device:
# - hysteresis: open-loop PZT "begins around 2 % (small-signal) and widens to a maximum of
#   10 % to 15 % under large-signal conditions" (PI, piezo tutorial); 23 % on Rakotondrabe's
#   piezocantilever (ACC 2012, Prandtl-Ishlinskii paper);
# - creep: dL(t) = dL(0.1 s) (1 + g log10(t / 0.1 s)), g = 0.01 to 0.02 per time decade (PI,
#   piezo tutorial), here a first-order element per decade;
# - resonance: piezoceramics offer "more than 1 kHz" of bandwidth (Rakotondrabe, ACC 2012), a
#   bender with its tip a few hundred Hz to ~1 kHz; a long-travel XY flexure stage carrying a
#   gripper ~100-200 Hz (no datasheet value checked); light damping.
# The strokes are what this scenario's travel needs. The microgripper's jaws run open loop (it
# has no position sensor); the stage is taken as run in closed loop on its own sensors, which
# "virtually eliminates" hysteresis and creep (PI tutorial), so that only its resonance is left:
# an open-loop stage (hysteresis.alpha 0.35, creep.factor 0.015) creeps ~20 um per time decade
# after the alignment, which no loop of the episode corrects.
@dataclass
class HysteresisConfig:
    """Bouc-Wen hysteresis on the drive u (m): x_h = d u - h, dh/dt = alpha d du/dt - beta |du/dt| h - gamma du/dt |h|.

    Rate-independent. The loop is bounded and the output follows the
    drive's direction for alpha >= 0, beta > 0, |gamma| <= beta and
    2 alpha beta < beta + gamma (Ismail, Ikhouane & Rodellar, "The
    hysteresis Bouc-Wen model, a survey", Arch. Comput. Methods Eng. 16,
    2009); h saturates at alpha d / (beta + gamma). The loop's width scales
    with beta times the drive's amplitude: with these values a loop over the
    whole jaw stroke is 16 % of its output wide, one over a tenth of it 3 %.
    """

    alpha: float = 0.4  # dimensionless; 0 = no hysteresis
    beta: float = 2250.0  # 1/m (1/rad for a rotary axis)
    gamma: float = 2250.0  # 1/m (1/rad for a rotary axis)


@dataclass
class CreepConfig:
    """Creep: first-order elements, each adding ``factor`` of a drive change (times d) over its time constant.

    One element per time decade approximates the logarithmic law's
    ``factor`` per decade over their span; after a drive step they add
    factor x d x step x sum(1 - exp(-t / tau)).
    """

    factor: float = 0.015  # per element (per time decade)
    time_constants: List[float] = field(default_factory=lambda: [0.1, 1.0, 10.0, 100.0])  # s


@dataclass
class PiezoConfig:
    """A piezo axis (``model: piezo``); the defaults are a piezo microgripper's jaw.

    drive u = integral of the saturated command, within +-``stroke`` of the
    start; quasi-static displacement q = d u - h + creep; displacement x
    from q through x'' = wn^2 (q - x) - 2 zeta wn x', wn = 2 pi ``natural_frequency``.
    """

    stroke: float = 400e-6  # m (rad for a rotary axis), largest |drive| from the start
    gain: float = 1.0  # d: displacement per drive, m/m
    natural_frequency: float = 800.0  # Hz, f_n
    damping_ratio: float = 0.1  # zeta
    hysteresis: HysteresisConfig = field(default_factory=HysteresisConfig)
    creep: CreepConfig = field(default_factory=CreepConfig)


def _stage_piezo() -> PiezoConfig:
    """A long-travel piezo XY flexure stage carrying the gripper, in closed loop: its resonance only (see above)."""
    return PiezoConfig(stroke=2e-3, natural_frequency=150.0, damping_ratio=0.05, hysteresis=HysteresisConfig(0.0, 600.0, 600.0), creep=CreepConfig(factor=0.0))


@dataclass
class GripperConfig:
    """Two-jaw microgripper with a plunger, seen from above (paper Fig. 2).

    The gripper centre is the point on the gripper axis midway between the jaws
    at their base; the tips' centre lies ``reach`` ahead of it along the axis.
    The camera images the top face of the gripper, ``thickness / 2`` above
    ``position[2]``.
    """

    position: List[float] = field(default_factory=lambda: [0.0, 0.6e-3, 5e-3])  # m
    angle: float = 0.0  # rad, rotation in the plane (x axis = gripper axis at 0)
    jaw_gap: float = 0.5e-3  # m, initial gap from each jaw's inner face to the axis
    plunger_position: float = 0.0  # m, plunger stroke, 0 = retracted
    reach: float = 4.0e-3  # m, gripper centre to tips' centre along the axis
    jaw_width: float = 40e-6  # m, across the axis
    tip_length: float = 200e-6  # m, along the axis; the contact pad at each jaw end
    jaw_length: float = 3.8e-3  # m, jaw bar behind the tip
    thickness: float = 0.34e-3  # m, out of plane
    plunger_width: float = 0.2e-3  # m
    plunger_length: float = 3.0e-3  # m
    plunger_setback: float = 0.6e-3  # m, retracted plunger face behind the tips' centre
    plunger_stroke: float = 1.2e-3  # m, largest plunger_position
    max_jaw_gap: float = 0.6e-3  # m, fully open
    friction: float = 0.3  # tip-object Coulomb friction coefficient
    # A piezo XY stage moves a few mm/s with a ms-scale lag; a piezo microgripper
    # jaw and plunger about a mm/s.
    stage: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(5e-3, 5e-3, piezo=_stage_piezo()))
    rotation: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(0.5, 5e-3))
    jaws: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(1.5e-3, 2e-3))
    plunger: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(2e-3, 2e-3))
