"""A run's typed config: the task, scene, vision, VBFM, calibration, recording, faults, physics, and the whole tree (:class:`Config`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

from mvsim.schema.base import GapMethod, Stage
from mvsim.schema.camera import CameraConfig
from mvsim.schema.control import CameraControlConfig, ControllerConfig, ForceControlConfig, GripperPositionConfig, HoldConfig, JawPositionConfig, PlaceConfig, ReleaseConfig
from mvsim.schema.gripper import GripperConfig
from mvsim.schema.material import MediumConfig, ObjectConfig


@dataclass
class TaskConfig:
    """Which job to run: episode, pick_place, preview, calibration or stability."""

    name: str = "episode"


@dataclass
class SceneConfig:
    """Grey levels of the rendered top view (0-255): dark parts on a bright backlight."""

    background: int = 220
    object: int = 160
    gripper: int = 20
    plunger: int = 90
    # Polygon vertices of the drawn object outline: 96 biased the measured length by -0.17 um; 360 moved
    # the contact the images show by 0.009 um and the 10 Hz VBFM error by 0.02 uN (benchmarks/convergence.py).
    outline_vertices: int = 1440


@dataclass
class VisionConfig:
    """Image processing: crop, median filter, binarize, extract (paper Sec. 3.4-3.5).

    Thresholds are grey levels between the scene's levels: a jaw's core is
    darker than ``jaw_core_threshold``; a jaw edge is binarized at
    ``jaw_threshold`` (half way between jaw and background); the object is
    darker than ``object_threshold`` and lighter than ``plunger_threshold``.
    """

    gap_method: GapMethod = GapMethod.center_point
    jaw_core_threshold: int = 55
    jaw_threshold: int = 120
    plunger_threshold: int = 125
    object_threshold: int = 190
    filter_size: int = 3  # px, median filter aperture (1 = none)
    decimation: int = 4  # coarse search on every n-th pixel before refining at full resolution
    contact_clearance_px: float = 0.25  # px of background left between a jaw face and the object below which they touch
    axis_frames: int = 5  # a camera's first frames the gripper axis is fitted on, then held until the stage turns (0 = every frame)


@dataclass
class VBFMConfig:
    """Vision-based force measurement: F = slope * G2 + intercept (paper Eq. 6)."""

    calibration: str = "auto"  # "auto" (calibrate first), "paper" (Eq. 6) or a calibration.json path


@dataclass
class CalibrationConfig:
    """task=calibration: squeeze at a constant jaw velocity and fit the line."""

    jaw_velocity: float = 20e-6  # m/s per jaw
    approach_gap: float = 5e-6  # m, G1 at which constant-velocity closing begins
    squeeze: float = 0.8  # of the object's linear range


@dataclass
class StabilityConfig:
    """task=stability: repeated measurements of one scene (paper Fig. 9)."""

    repeats: int = 40
    noise_std: float = 2.0  # grey levels, used when camera.noise_std is 0


@dataclass
class RecordConfig:
    """What a run writes to MCAP."""

    images: str = "all"  # "all", "none", or n: every n-th frame


@dataclass
class FaultWindowConfig:
    """A fault active over [start, start + duration) s of simulated time; start None = never."""

    start: Optional[float] = None  # s
    duration: float = 0.0  # s


@dataclass
class ExposureFaultConfig(FaultWindowConfig):
    """The frame's light changes by ``factor`` (an exposure or illumination step)."""

    factor: float = 1.0


@dataclass
class ShiftFaultConfig(FaultWindowConfig):
    """The frame is displaced by ``offset`` (a knock to the camera mount)."""

    offset: List[float] = field(default_factory=lambda: [0.0, 0.0])  # [du, dv] px


@dataclass
class FaultsConfig:
    """Sensor faults between the camera and the vision; all off by default."""

    latency: int = 0  # periods a frame reaches the vision late
    drop_rate: float = 0.0  # probability that a frame is lost; the axes then hold still until the next one
    exposure: ExposureFaultConfig = field(default_factory=ExposureFaultConfig)
    stuck: FaultWindowConfig = field(default_factory=FaultWindowConfig)  # the camera repeats one frame
    shift: ShiftFaultConfig = field(default_factory=ShiftFaultConfig)


@dataclass
class PhysicsConfig:
    """Fixed physics step: a whole number of substeps per control period."""

    max_step: float = 5e-3  # s, largest physics step: converged to 2 % and better (benchmarks/convergence.py)


@dataclass
class Config:
    camera: CameraConfig = field(default_factory=CameraConfig)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    medium: MediumConfig = field(default_factory=MediumConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    vision: VisionConfig = field(default_factory=VisionConfig)
    vbfm: VBFMConfig = field(default_factory=VBFMConfig)
    gripper_position: GripperPositionConfig = field(default_factory=GripperPositionConfig)
    camera_control: CameraControlConfig = field(default_factory=CameraControlConfig)
    jaw_position: JawPositionConfig = field(default_factory=JawPositionConfig)
    force_control: ForceControlConfig = field(default_factory=ForceControlConfig)
    hold: HoldConfig = field(default_factory=HoldConfig)
    release: ReleaseConfig = field(default_factory=ReleaseConfig)
    place: PlaceConfig = field(default_factory=PlaceConfig)
    calibration: CalibrationConfig = field(default_factory=CalibrationConfig)
    stability: StabilityConfig = field(default_factory=StabilityConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    sample_hz: float = 30.0  # Hz, control and camera sample frequency
    seed: int = 0
    label: str = ""  # free text that names the study a run belongs to, for the report (e.g. robustness)
    reference_force: float = 65e-6  # N
    stop_after: Optional[Stage] = None
    # What to do with a run directory that already holds a run (mvsim.data.rundir):
    overwrite: bool = False  # remove the old results first
    resume: bool = False  # keep a finished run with the same config, rerun anything else
    max_jobs: int = 5000  # a multirun that expands to more jobs is refused before it starts (mvsim.runner.guard)
