"""Rules a configuration must meet before anything runs.

Types are checked by the schema when Hydra composes; these are the rules of
meaning. Each broken rule raises :class:`~mvsim.config.ConfigError` naming
the full key.
"""

from __future__ import annotations

import math

import numpy as np

from pathlib import Path

from mvsim.camera import Camera
from mvsim.controllers import STAGE_CHOICES
from mvsim.recorder import image_policy
from mvsim.config import ActuatorConfig, Config, ConfigError
from mvsim.geometry import GripperPose, aligned_pose, gripper_local_parts, plane_z, to_world

# Share of the lumped object's linear range a reference squeeze may use; the
# rest is margin for the force overshoot of the closed loop.
LINEAR_MARGIN = 0.8
MAX_SAMPLE_HZ = 1000.0


def linear_squeeze_range(obj) -> float:
    """Largest squeeze, m, before the elements next to the squeezed pair touch the tips.

    Each element is a 360/K degree slice: a flat tip pressing on one reaches
    its neighbours once it has moved R (1 - cos(pi / K)) in from the apex.
    """
    return obj.diameter * (1.0 - math.cos(math.pi / obj.elements))


def _positive(key: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0):
        raise ConfigError(key, f"must be > 0 (got {value!r})")


def _non_negative(key: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ConfigError(key, f"must be >= 0 (got {value!r})")


def _length(key: str, values, n: int) -> None:
    if len(values) != n:
        raise ConfigError(key, f"must have {n} values (got {len(values)})")
    for i, v in enumerate(values):
        if not math.isfinite(v):
            raise ConfigError(f"{key}[{i}]", f"must be finite (got {v!r})")


def _actuator(key: str, a: ActuatorConfig) -> None:
    _positive(f"{key}.max_velocity", a.max_velocity)
    _non_negative(f"{key}.time_constant", a.time_constant)


def _tips(cfg: Config, pose: GripperPose) -> np.ndarray:
    parts = gripper_local_parts(cfg.gripper, pose.jaw_gap, pose.plunger)
    local = np.concatenate([parts["tip_left"], parts["tip_right"]])
    return to_world(local, pose.x, pose.y, pose.angle)


def _object_box(cfg: Config) -> np.ndarray:
    x, y, _ = cfg.object.position
    r = cfg.object.diameter / 2.0
    return np.array([[x - r, y - r], [x + r, y - r], [x + r, y + r], [x - r, y + r]])


def zoomed_view_problem(cfg: Config) -> str | None:
    """Why the zoomed view cannot serve the closed loop, or None when it can."""
    before = Camera.from_config(cfg.camera, plane_z(cfg.gripper))
    after = before.zoomed(cfg.camera.zoom.focal_length, cfg.camera.zoom.distance)
    if not after.contains(_object_box(cfg)):
        return "the object must lie inside the zoomed view"
    if not after.contains(_tips(cfg, aligned_pose(cfg.gripper, cfg.object))):
        return "both tips, open and aligned on the object, must lie inside the zoomed view"
    return None


def validate(cfg: Config, closed_loop: bool = True) -> None:
    """Raise :class:`ConfigError` for the first rule ``cfg`` breaks.

    With ``closed_loop`` false (the preview) a zoomed view too small for the
    tips is reported by the task instead of rejected.
    """
    cam, grip, obj = cfg.camera, cfg.gripper, cfg.object

    if not (0 < cfg.sample_hz <= MAX_SAMPLE_HZ):
        raise ConfigError("sample_hz", f"must be in (0, {MAX_SAMPLE_HZ:g}] Hz (got {cfg.sample_hz!r})")
    if cfg.seed < 0:
        raise ConfigError("seed", f"must be >= 0 (got {cfg.seed})")
    _positive("physics.max_step", cfg.physics.max_step)

    _positive("camera.focal_length", cam.focal_length)
    _positive("camera.pixel_size", cam.pixel_size)
    if len(cam.resolution) != 2:
        raise ConfigError("camera.resolution", f"must be [w, h] (got {len(cam.resolution)} values)")
    for i, r in enumerate(cam.resolution):
        if r < 16:
            raise ConfigError(f"camera.resolution[{i}]", f"must be >= 16 px (got {r})")
    _length("camera.position", cam.position, 3)
    _non_negative("camera.noise_std", cam.noise_std)
    _non_negative("camera.blur_sigma", cam.blur_sigma)
    _positive("camera.zoom.focal_length", cam.zoom.focal_length)
    _positive("camera.zoom.distance", cam.zoom.distance)
    if cam.principal_point is not None:
        if len(cam.principal_point) != 2:
            raise ConfigError("camera.principal_point", "must be null or [u0, v0]")
        w, h = cam.resolution
        u0, v0 = cam.principal_point
        if not (0 <= u0 <= w - 1 and 0 <= v0 <= h - 1):
            raise ConfigError("camera.principal_point", f"must lie inside the {w}x{h} px image (got [{u0}, {v0}])")

    _length("object.position", obj.position, 3)
    _positive("object.diameter", obj.diameter)
    _positive("object.stiffness", obj.stiffness)
    _positive("object.mass", obj.mass)
    _non_negative("object.damping_ratio", obj.damping_ratio)
    _non_negative("object.substrate_friction", obj.substrate_friction)
    if obj.elements < 4 or obj.elements % 2:
        raise ConfigError("object.elements", f"must be an even number >= 4 (got {obj.elements})")
    _non_negative("object.adhesion.hamaker", obj.adhesion.hamaker)
    _positive("object.adhesion.cutoff", obj.adhesion.cutoff)
    if not obj.adhesion.range > obj.adhesion.cutoff:
        raise ConfigError("object.adhesion.range", f"must exceed object.adhesion.cutoff (got {obj.adhesion.range!r})")

    _length("gripper.position", grip.position, 3)
    for key in ("reach", "jaw_width", "tip_length", "jaw_length", "thickness", "plunger_width", "plunger_length", "plunger_stroke", "max_jaw_gap"):
        _positive(f"gripper.{key}", getattr(grip, key))
    _non_negative("gripper.plunger_setback", grip.plunger_setback)
    _non_negative("gripper.friction", grip.friction)
    for key in ("stage", "rotation", "jaws", "plunger"):
        _actuator(f"gripper.{key}", getattr(grip, key))
    radius = obj.diameter / 2.0
    if not grip.jaw_gap > radius:
        raise ConfigError("gripper.jaw_gap", f"must exceed the object radius {radius:g} m so the open tips clear it (got {grip.jaw_gap!r})")
    if grip.jaw_gap > grip.max_jaw_gap:
        raise ConfigError("gripper.jaw_gap", f"must be <= gripper.max_jaw_gap {grip.max_jaw_gap:g} m (got {grip.jaw_gap!r})")
    if not (0 <= grip.plunger_position <= grip.plunger_stroke):
        raise ConfigError("gripper.plunger_position", f"must be in [0, gripper.plunger_stroke = {grip.plunger_stroke:g}] m (got {grip.plunger_position!r})")
    if abs(obj.position[2] - grip.position[2]) > grip.thickness / 2.0:
        raise ConfigError("object.position[2]", f"must be within gripper.thickness / 2 of gripper.position[2] so the jaws can reach it (got {obj.position[2]!r})")

    if not 0 <= obj.adhesion.variation < 1:
        raise ConfigError("object.adhesion.variation", f"must be in [0, 1) (got {obj.adhesion.variation!r})")
    _positive("reference_force", cfg.reference_force)
    squeeze = cfg.reference_force / obj.stiffness
    linear = LINEAR_MARGIN * linear_squeeze_range(obj)
    if squeeze > linear:
        raise ConfigError(
            "reference_force",
            f"needs a squeeze of {squeeze:g} m at object.stiffness {obj.stiffness:g} N/m, beyond the {linear:g} m the object's elements stay linear",
        )
    if grip.plunger_width >= obj.diameter - squeeze:
        raise ConfigError("gripper.plunger_width", "must be narrower than the squeezed object so it fits between the closed jaws")

    z_plane = plane_z(grip)
    if not cam.position[2] > z_plane:
        raise ConfigError("camera.position[2]", f"must be above the imaged plane at z = {z_plane:g} m (got {cam.position[2]!r})")
    before = Camera.from_config(cam, z_plane)
    start = GripperPose(grip.position[0], grip.position[1], grip.angle, grip.jaw_gap, grip.plunger_position)
    if not before.contains(_object_box(cfg)):
        raise ConfigError("object.position", "the object must lie inside the initial camera view")
    if not before.contains(_tips(cfg, start)):
        raise ConfigError("gripper.position", "both tips must start inside the initial camera view")
    problem = zoomed_view_problem(cfg)
    if closed_loop and problem is not None:
        raise ConfigError("camera.zoom", problem)

    try:
        image_policy(cfg.record.images)
    except ValueError:
        raise ConfigError("record.images", f"must be 'all', 'none' or a positive whole number n (every n-th frame) (got {cfg.record.images!r})") from None
    for name in ("gripper", "jaw", "force"):
        c = getattr(cfg.controller, name)
        if c.name not in STAGE_CHOICES[name]:
            raise ConfigError(f"controller.{name}.name", f"must be one of {', '.join(STAGE_CHOICES[name])} (got {c.name!r})")
        if not c.presets:
            raise ConfigError(f"controller.{name}.presets", "needs at least one sample frequency's gains")
    if cfg.vbfm.calibration not in ("auto", "paper") and not Path(cfg.vbfm.calibration).is_file():
        raise ConfigError("vbfm.calibration", f"must be auto, paper or an existing calibration.json (got {cfg.vbfm.calibration!r})")
    for key, value in (("hold.duration", cfg.hold.duration), ("camera_control.duration", cfg.camera_control.duration), ("calibration.jaw_velocity", cfg.calibration.jaw_velocity), ("release.jaw_velocity", cfg.release.jaw_velocity), ("release.plunger_velocity", cfg.release.plunger_velocity)):
        _positive(key, value)
    if cfg.jaw_position.mode not in ("single", "two_state"):
        raise ConfigError("jaw_position.mode", f"must be single or two_state (got {cfg.jaw_position.mode!r})")
    if cfg.jaw_position.length_measurements < 1:
        raise ConfigError("jaw_position.length_measurements", f"must be >= 1 (got {cfg.jaw_position.length_measurements})")
    _positive("jaw_position.slow_velocity", cfg.jaw_position.slow_velocity)
    _positive("jaw_position.fast_velocity", cfg.jaw_position.fast_velocity)
    if not 0 < cfg.calibration.squeeze <= 1:
        raise ConfigError("calibration.squeeze", f"must be in (0, 1] of the linear range (got {cfg.calibration.squeeze!r})")
    if cfg.stability.repeats < 2:
        raise ConfigError("stability.repeats", f"must be >= 2 (got {cfg.stability.repeats})")
    for key in ("background", "object", "gripper", "plunger"):
        v = getattr(cfg.scene, key)
        if not 0 <= v <= 255:
            raise ConfigError(f"scene.{key}", f"must be a grey level in [0, 255] (got {v})")
    if cfg.scene.outline_vertices < 16:
        raise ConfigError("scene.outline_vertices", f"must be >= 16 (got {cfg.scene.outline_vertices})")
