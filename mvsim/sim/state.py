"""What goes into the plant and what comes out: the velocity command and the ground truth, in SI."""

from __future__ import annotations

from dataclasses import dataclass

from mvsim.sim.geometry import GripperPose


@dataclass(frozen=True)
class Command:
    """Velocity commands in SI; positive ``jaw`` opens, positive ``plunger`` extends."""

    vx: float = 0.0  # m/s, stage
    vy: float = 0.0  # m/s, stage
    omega: float = 0.0  # rad/s, stage rotation
    jaw: float = 0.0  # m/s, each jaw, away from the axis
    plunger: float = 0.0  # m/s
    vibration_amplitude: float = 0.0  # m, the jaws' vibration (0: none), each jaw's peak displacement
    vibration_frequency: float = 0.0  # Hz


@dataclass(frozen=True)
class GroundTruth:
    """What the physics knows, in SI: for logging, metrics and tests only."""

    time: float  # s
    pose: GripperPose
    tips_centre: tuple[float, float]  # m
    object_centre: tuple[float, float]  # m
    object_length: float  # m, extent along the squeeze (gripper y) axis
    contact_force: tuple[float, float]  # N, left and right jaw's squeeze force on the object at the sample (negative: adhesion pulling)
    contact_force_mean: tuple[float, float]  # N, ... its impulse over the last control period, per time
    contact_force_peak: tuple[float, float]  # N, ... the largest value at a physics step over that period
    element_force: tuple[float, float]  # N, the object's elastic force (spring and Maxwell arm, no dashpot) at each jaw's contact
    separation: tuple[float, float]  # m, a bonded surface's opening off its tip (the cohesive zone; 0: touching or no bond)
    contact: tuple[bool, bool]  # left, right tip pressing on the object (a compressive contact)
    bonded: tuple[bool, bool]  # left, right tip holding the object by adhesion
    plunger_contact: bool
    velocity: Command  # the actuators' actual velocities
    object_angle: float = 0.0  # rad, world: the object's attitude (a mark on it, 0 along x at the start; it turns with the jaws that hold it)

    @property
    def force(self) -> float:
        """The squeeze force: the two jaws' mean contact force now, N."""
        return 0.5 * (self.contact_force[0] + self.contact_force[1])
