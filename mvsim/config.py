"""Typed configuration schemas, registered in Hydra's ConfigStore.

Every quantity is in SI units (m, N, s, Hz, rad); grey levels are 0-255.
The defaults are the paper's Fig. 19 scenario and its Table 2 cameras.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from hydra.core.config_store import ConfigStore


class Stage(enum.Enum):
    """The six stages of the grasp-hold-release episode (paper Fig. 4)."""

    gripper_position = 1
    camera_control = 2
    jaw_position = 3
    force_control = 4
    hold = 5
    release = 6


class GapMethod(enum.Enum):
    """How the gap between the jaws is measured in the images (paper Sec. 3.5)."""

    center_point = 1
    find_peaks = 2


class ConfigError(ValueError):
    """A configuration value breaks a rule; the message names the full key."""

    def __init__(self, key: str, rule: str):
        super().__init__(f"{key}: {rule}")
        self.key = key
        self.rule = rule


@dataclass
class ZoomConfig:
    """Camera-control target (paper Table 2, right column)."""

    focal_length: float = 0.035  # m
    distance: float = 0.03923  # m, Zc after camera control


@dataclass
class CameraConfig:
    """Virtual top-view pinhole camera (paper Eq. 1, Table 2)."""

    focal_length: float = 0.01  # m
    pixel_size: float = 1e-6  # m, square pixels
    resolution: List[int] = field(default_factory=lambda: [1000, 1000])  # [w, h] px
    principal_point: Optional[List[float]] = None  # [u0, v0] px; None = image centre
    position: List[float] = field(default_factory=lambda: [5e-3, -0.2e-3, 50e-3])  # m
    noise_std: float = 0.0  # grey levels, Gaussian sensor noise
    blur_sigma: float = 0.0  # px, Gaussian optical blur
    zoom: ZoomConfig = field(default_factory=ZoomConfig)


@dataclass
class ActuatorConfig:
    """A velocity-commanded axis: saturation and first-order lag."""

    max_velocity: float = 2e-3  # m/s (rad/s for a rotary axis)
    time_constant: float = 2e-3  # s; 0 = the velocity follows the command at once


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
    stage: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(5e-3, 5e-3))
    rotation: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(0.5, 5e-3))
    jaws: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(1.5e-3, 2e-3))
    plunger: ActuatorConfig = field(default_factory=lambda: ActuatorConfig(2e-3, 2e-3))


@dataclass
class AdhesionConfig:
    """Simplified Van der Waals adhesion tip-object: F = A R / (6 d^2), d >= cutoff."""

    hamaker: float = 1e-19  # J
    cutoff: float = 0.4e-9  # m, contact separation where the law saturates
    range: float = 5e-6  # m, a bond stretched past it breaks
    variation: float = 0.1  # relative spread of the two tips' pull-off forces, drawn from the seed


@dataclass
class ObjectConfig:
    """Soft object: a lumped radial-element ball (paper Fig. 3)."""

    diameter: float = 500e-6  # m
    stiffness: float = 2.7778  # N/m, squeeze force per length change (paper Eq. 6-8)
    position: List[float] = field(default_factory=lambda: [5.2e-3, -0.2e-3, 5e-3])  # m
    damping_ratio: float = 0.7  # of each radial element
    elements: int = 8  # radial elements (4 beams through the centre, as in Fig. 3)
    # A numerical mass, larger than the physical ~65 ng, so that the elastic
    # elements resolve at a ms physics step; micro dynamics are quasi-static.
    mass: float = 2e-5  # kg
    substrate_friction: float = 2e-6  # N, static friction that keeps it in place
    adhesion: AdhesionConfig = field(default_factory=AdhesionConfig)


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


@dataclass
class ControllerConfig:
    gripper: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    jaw: ControllerStageConfig = field(default_factory=ControllerStageConfig)
    force: ControllerStageConfig = field(default_factory=ControllerStageConfig)


@dataclass
class TaskConfig:
    """Which job to run: episode, preview, calibration or stability."""

    name: str = "episode"


@dataclass
class SceneConfig:
    """Grey levels of the rendered top view (0-255): dark parts on a bright backlight."""

    background: int = 220
    object: int = 130
    gripper: int = 40
    plunger: int = 70
    outline_vertices: int = 96  # polygon vertices of the object outline


@dataclass
class PhysicsConfig:
    """Fixed physics step: a whole number of substeps per control period."""

    max_step: float = 1e-3  # s, largest physics step


@dataclass
class Config:
    camera: CameraConfig = field(default_factory=CameraConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    sample_hz: float = 30.0  # Hz, control and camera sample frequency
    seed: int = 0
    reference_force: float = 65e-6  # N
    stop_after: Optional[Stage] = None


def register_configs() -> None:
    """Register the schemas: the whole tree and one per config group."""
    cs = ConfigStore.instance()
    cs.store(name="mvsim_schema", node=Config)
    cs.store(group="camera", name="schema", node=CameraConfig)
    cs.store(group="gripper", name="schema", node=GripperConfig)
    cs.store(group="object", name="schema", node=ObjectConfig)
    cs.store(group="task", name="schema", node=TaskConfig)
    for stage in ("gripper", "jaw", "force"):
        cs.store(group=f"controller/{stage}", name="schema", node=ControllerStageConfig)
