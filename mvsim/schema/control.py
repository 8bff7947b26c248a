"""The controllers' and stages' typed config: gains per sample frequency, targets, bands, timeouts (SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional


@dataclass
class PIDGains:
    """Controller gains; which apply depends on the controller type."""

    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0


@dataclass
class GainOverrides:
    """Gains that replace the preset's, one by one; None keeps the preset's."""

    kp: Optional[float] = None
    ki: Optional[float] = None
    kd: Optional[float] = None


@dataclass
class ControllerStageConfig:
    """One stage's controller, chosen by name from the registry.

    ``presets`` maps a sample frequency in Hz (as a string key, e.g. "30") to
    gains, as the paper's app saves them; ``gains`` overrides single gains.
    """

    name: str = "p"
    presets: Dict[str, PIDGains] = field(default_factory=dict)
    gains: GainOverrides = field(default_factory=GainOverrides)
    output_limit: Optional[float] = None  # m/s; None = the actuator limit
    integral_separation: Optional[float] = None  # improved_pid: |error| below which the integral acts


@dataclass
class ControllerConfig:
    gripper: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    jaw: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    force: ControllerStageConfig = field(default_factory=ControllerStageConfig)


@dataclass
class GripperPositionConfig:
    """Stage 1: align the tips' centre on the object (paper Sec. 3.2)."""

    settle_band_px: float = 0.5  # px of the initial camera: the stage ends once inside for settle_time
    settle_time: float = 0.2  # s
    clearance: float = 50e-6  # m, kept between the tips and the object while approaching
    timeout: float = 5.0  # s
    # What the stage aims at (mvsim/control/tracking.py): ``mean``, the mean of the object's measured
    # positions (it lies still: the mean averages the pixel noise out); ``kalman``, a constant-velocity
    # Kalman filter's prediction of where it will be when the command has acted, and its velocity fed forward.
    predictor: str = "mean"
    acceleration_noise: float = 1e-3  # m/s^2: kalman, the white acceleration the object's motion may have
    measurement_noise: float = 0.1  # px: kalman, the vision's position noise (standard deviation)


@dataclass
class PlaceConfig:
    """Pick and place (task=pick_place): where the transport stage carries the held object, and how."""

    position: List[float] = field(default_factory=lambda: [5.05e-3, -0.1e-3])  # m, world (x, y): 150 um back along the gripper axis, 100 um across it
    # rad, world: the grasp axis' attitude at the place (the gripper turned about the tips to it); None: not turned.
    angle: Optional[float] = None
    angle_band: float = 1e-3  # rad: the transport ends once the measured axis is within it (and the place within band_px)
    angular_gain: float = 4.0  # 1/s, the turn's proportional law on the measured angle error
    max_velocity: float = 0.3e-3  # m/s, the stage's speed while carrying
    band_px: float = 0.5  # px of the zoomed camera: the transport ends once inside for settle_time
    settle_time: float = 0.2  # s
    timeout: float = 10.0  # s


@dataclass
class CameraControlConfig:
    """Stage 2: zoom to camera.zoom (paper Sec. 3.3)."""

    duration: float = 0.2  # s, focal length and camera z move linearly over it
    # Keep a moving object in view: while the stage follows the tracked object (gripper_position.predictor=
    # kalman, until the jaws touch it), the camera moves with it at the same velocity (with the mean
    # predictor nothing is followed, and the camera stays).
    tracking: bool = False


@dataclass
class JawPositionConfig:
    """Stage 3: close the jaws to contact (paper Sec. 3.4, Eq. 5)."""

    # m, set point of the nearer jaw's gap: contact. The P law approaches it geometrically, so the stage
    # ends once the images show contact or that gap is end_gap: short of contact by more than the
    # length's and the faces' measurement error (~0.1 um each), so no jaw presses the object first.
    target_gap: float = 0.0
    end_gap: float = 0.2e-6  # m
    timeout: float = 3.0  # s
    # The original generation (paper Table 3) instead: measure Lo on several frames, close fast,
    # then slowly, and stop once the measured G1 is no longer positive.
    mode: str = "single"  # "single" (new) or "two_state" (original)
    length_measurements: int = 1  # frames Lo is measured on (averaged)
    fast_velocity: float = 0.5e-3  # m/s, two_state: closing speed far from the object
    slow_gap: float = 60e-6  # m, two_state: G1 below which the jaws close slowly
    slow_velocity: float = 60e-6  # m/s, two_state


@dataclass
class ForceControlConfig:
    """Stage 4: regulate the VBFM force to reference_force (paper Sec. 3.5)."""

    band: float = 0.02  # relative settling band around reference_force
    settle_time: float = 0.5  # s inside the band (measured force) that ends the stage
    timeout: float = 5.0  # s


@dataclass
class HoldConfig:
    duration: float = 2.0  # s
    regulate: bool = True  # keep the force loop closed while holding


@dataclass
class ReleaseConfig:
    """Stage 6: open the jaws, and push the object off with the plunger (then retract it) or shake it off.

    ``method``: ``plunger`` (the paper's) or ``vibration``: the jaws open vibrating, and a tip's
    bond lets go once the force that makes the object follow the tip's vibration reaches its
    pull-off (inertial release; :func:`mvsim.sim.softobject.vibration_force`).
    """

    method: str = "plunger"  # "plunger" or "vibration"
    vibration_amplitude: float = 1e-6  # m, each jaw's peak displacement while it vibrates
    vibration_frequency: float = 5e3  # Hz
    opening: float = 120e-6  # m, gap beyond the object length the jaws open to
    jaw_velocity: float = 0.2e-3  # m/s, slow enough that adhesion can drag the object along
    push_beyond: float = 100e-6  # m, plunger face past the tips' front
    plunger_velocity: float = 1e-3  # m/s while pushing
    timeout: float = 5.0  # s
