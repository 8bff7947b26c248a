"""The ground floor every layer reads: the typed config with units, the recorded fields, seeding, exit codes.

Every quantity is in SI units (m, N, s, Hz, rad); grey levels are 0-255.
The defaults are the paper's Fig. 19 scenario and its Table 2 cameras.
The schema checks types; :mod:`mvsim.runner.validate` checks every key's range,
the rules between keys and the work a run asks for. The config's classes are
imported from here (``from mvsim.schema import Config``); ``fields``,
``seeding`` and ``cmdline`` are modules of their own.
"""

from mvsim.schema.base import ConfigError, GapMethod, Stage
from mvsim.schema.camera import AutofocusConfig, CameraConfig, IlluminationConfig, OpticsConfig, SensorConfig, ZoomConfig
from mvsim.schema.control import (
    CameraControlConfig,
    ControllerConfig,
    ControllerStageConfig,
    ForceControlConfig,
    GainOverrides,
    GripperPositionConfig,
    HoldConfig,
    JawPositionConfig,
    PIDGains,
    PlaceConfig,
    ReleaseConfig,
)
from mvsim.schema.gripper import ActuatorConfig, CreepConfig, GripperConfig, HysteresisConfig, PiezoConfig
from mvsim.schema.material import AdhesionConfig, MediumConfig, MotionConfig, ObjectConfig, ViscoelasticConfig
from mvsim.schema.run import (
    CalibrationConfig,
    Config,
    ExposureFaultConfig,
    FaultsConfig,
    FaultWindowConfig,
    PhysicsConfig,
    RecordConfig,
    SceneConfig,
    ShiftFaultConfig,
    StabilityConfig,
    TaskConfig,
    VBFMConfig,
    VisionConfig,
)

__all__ = ["ConfigError", "GapMethod", "Stage", "AutofocusConfig", "CameraConfig", "IlluminationConfig", "OpticsConfig", "SensorConfig", "ZoomConfig", "ActuatorConfig", "CreepConfig", "GripperConfig", "HysteresisConfig", "PiezoConfig", "AdhesionConfig", "MediumConfig", "MotionConfig", "ObjectConfig", "ViscoelasticConfig", "CameraControlConfig", "ControllerConfig", "ControllerStageConfig", "ForceControlConfig", "GainOverrides", "GripperPositionConfig", "HoldConfig", "JawPositionConfig", "PIDGains", "PlaceConfig", "ReleaseConfig", "CalibrationConfig", "Config", "ExposureFaultConfig", "FaultWindowConfig", "FaultsConfig", "PhysicsConfig", "RecordConfig", "SceneConfig", "ShiftFaultConfig", "StabilityConfig", "TaskConfig", "VBFMConfig", "VisionConfig"]
