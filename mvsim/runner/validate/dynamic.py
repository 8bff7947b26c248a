"""Pass 1 for the dynamic tasks (issue 27), every key on its own: a moving object and its medium,
the tracking of it, and the camera's focus search."""

from __future__ import annotations

import math
import re

from mvsim.control.tracking import PREDICTORS
from mvsim.imaging.camera import Camera
from mvsim.runner.validate.checks import _bounded, _finite, _non_negative, _positive, _vector
from mvsim.runner.validate.limits import (
    AUTOFOCUS_MEASURES,
    AUTOFOCUS_METHODS,
    MAX_AUTOFOCUS_FRAMES,
    MAX_FOCUS_OFFSET,
    MAX_MEDIUM_VELOCITY,
    MAX_POSITION,
    MAX_TEMPERATURE,
    MAX_VISCOSITY,
    MIN_TEMPERATURE,
    MIN_VISCOSITY,
    MAX_TURN,
    MOTION_MODELS,
)
from mvsim.schema import CameraConfig, Config, ConfigError, Stage
from mvsim.sim.geometry import plane_z


def motion_keys(cfg: Config) -> None:
    """The medium's motion (object.motion) and the medium itself."""
    m, med = cfg.object.motion, cfg.medium
    if m.model not in MOTION_MODELS:
        raise ConfigError("object.motion.model", f"must be one of {', '.join(MOTION_MODELS)} (got {m.model!r})")
    _vector("object.motion.velocity", m.velocity, 2, -MAX_MEDIUM_VELOCITY, MAX_MEDIUM_VELOCITY, "m/s")
    _bounded("object.motion.max_velocity", m.max_velocity, -MAX_MEDIUM_VELOCITY, MAX_MEDIUM_VELOCITY, "m/s")
    _bounded("object.motion.channel_centre", m.channel_centre, -MAX_POSITION, MAX_POSITION, "m")
    _positive("object.motion.channel_width", m.channel_width, MAX_POSITION, "m")
    _non_negative("object.motion.amplitude", m.amplitude, MAX_POSITION, "m")
    _non_negative("object.motion.frequency", m.frequency, cfg.sample_hz / 2.0, "Hz (half the sample frequency: faster, the camera cannot see it)")
    _finite("object.motion.direction", m.direction)
    if m.model == "oscillation" and m.amplitude * 2.0 * math.pi * m.frequency > MAX_MEDIUM_VELOCITY:
        raise ConfigError("object.motion.amplitude", f"with object.motion.frequency moves the medium faster than {MAX_MEDIUM_VELOCITY:g} m/s")
    if not isinstance(m.thermal, bool):
        raise ConfigError("object.motion.thermal", f"must be true or false (got {m.thermal!r})")
    if not re.fullmatch(r"[A-Za-z0-9_-]{1,40}", str(med.name)):
        raise ConfigError("medium.name", f"must be a short name of letters, digits, '_' and '-' (got {med.name!r})")
    _bounded("medium.viscosity", med.viscosity, MIN_VISCOSITY, MAX_VISCOSITY, "Pa s")
    _bounded("medium.temperature", med.temperature, MIN_TEMPERATURE, MAX_TEMPERATURE, "K")
    _bounded("medium.density", med.density, 0.0, 2e4, "kg/m^3")
    _bounded("medium.adhesion_factor", med.adhesion_factor, 0.0, 1.0)
    place_keys(cfg)
    if not isinstance(cfg.camera_control.tracking, bool):
        raise ConfigError("camera_control.tracking", f"must be true or false (got {cfg.camera_control.tracking!r})")
    gp = cfg.gripper_position
    if gp.predictor not in PREDICTORS:
        raise ConfigError("gripper_position.predictor", f"must be one of {', '.join(PREDICTORS)} (got {gp.predictor!r})")
    _positive("gripper_position.acceleration_noise", gp.acceleration_noise, 1.0, "m/s^2")
    _positive("gripper_position.measurement_noise", gp.measurement_noise, 10.0, "px")



def autofocus_keys(cam: CameraConfig) -> None:
    a = cam.autofocus
    if a.method not in AUTOFOCUS_METHODS:
        raise ConfigError("camera.autofocus.method", f"must be one of {', '.join(AUTOFOCUS_METHODS)} (got {a.method!r})")
    if a.measure not in AUTOFOCUS_MEASURES:
        raise ConfigError("camera.autofocus.measure", f"must be one of {', '.join(AUTOFOCUS_MEASURES)} (got {a.measure!r})")
    _bounded("camera.autofocus.start_offset", a.start_offset, -MAX_FOCUS_OFFSET, MAX_FOCUS_OFFSET, "m")
    _positive("camera.autofocus.range", a.range, MAX_FOCUS_OFFSET, "m")
    _positive("camera.autofocus.step", a.step, MAX_FOCUS_OFFSET, "m")
    _positive("camera.autofocus.tolerance", a.tolerance, a.step, "m")
    if isinstance(a.steps, bool) or not 3 <= a.steps <= MAX_AUTOFOCUS_FRAMES:
        raise ConfigError("camera.autofocus.steps", f"must be 3 to {MAX_AUTOFOCUS_FRAMES} lens positions (got {a.steps!r})")
    if isinstance(a.max_frames, bool) or not 1 <= a.max_frames <= MAX_AUTOFOCUS_FRAMES:
        raise ConfigError("camera.autofocus.max_frames", f"must be 1 to {MAX_AUTOFOCUS_FRAMES} (got {a.max_frames!r})")
    if a.method == "sweep" and a.max_frames < a.steps + 1:
        raise ConfigError("camera.autofocus.max_frames", f"must be at least camera.autofocus.steps + 1 = {a.steps + 1} for a sweep (got {a.max_frames})")
    if cam.optics.f_number is None and (a.method != "none" or a.start_offset != 0.0):
        key = "camera.autofocus.method" if a.method != "none" else "camera.autofocus.start_offset"
        raise ConfigError(key, "needs camera.optics.f_number: a pinhole (f_number null) is sharp at every depth (camera=microscope has a lens)")


def place_keys(cfg: Config) -> None:
    """Pick and place: where to, how fast, and what it needs (a gripping face, the place in view)."""
    p = cfg.place
    _vector("place.position", p.position, 2, -MAX_POSITION, MAX_POSITION, "m")
    _positive("place.max_velocity", p.max_velocity, MAX_MEDIUM_VELOCITY, "m/s")
    _positive("place.band_px", p.band_px, 100.0, "px")
    _positive("place.settle_time", p.settle_time, 60.0, "s")
    _positive("place.timeout", p.timeout, 600.0, "s")
    if p.angle is not None:
        # The vision's axis fit reads the jaws' bars as lines, its angle within +-pi/2: a turn is kept well inside.
        _bounded("place.angle", p.angle, -MAX_TURN, MAX_TURN, "rad")
        if abs(p.angle - cfg.gripper.angle) > MAX_TURN:
            raise ConfigError("place.angle", f"must be within {MAX_TURN:g} rad of gripper.angle {cfg.gripper.angle:g} (got {p.angle!r}): the measured axis angle is read within +-pi/2")
    _positive("place.angle_band", p.angle_band, 0.1, "rad")
    _positive("place.angular_gain", p.angular_gain, 100.0, "1/s")
    _positive("object.max_force", cfg.object.max_force, 1.0, "N")
    if cfg.stop_after == Stage.transport and cfg.task.name != "pick_place":
        raise ConfigError("stop_after", "transport is pick and place's stage: needs task=pick_place")
    if cfg.task.name != "pick_place":
        return
    if cfg.object.tip_friction <= 0.0:
        raise ConfigError("object.tip_friction", "must be > 0 for task=pick_place: frictionless jaws' faces cannot carry the object along them (try 0.3)")
    after = Camera.views(cfg.camera, plane_z(cfg.gripper))[1]
    (u, v), = after.project3d([[p.position[0], p.position[1], cfg.object.position[2]]])
    w, h = cfg.camera.resolution
    margin = cfg.object.diameter / 2.0 / after.position_resolution + 20.0
    if not (margin <= u <= w - margin and margin <= v <= h - margin):
        raise ConfigError("place.position", f"must lie in the zoomed camera's view with the object's radius to spare (it projects to [{u:.0f}, {v:.0f}] px of {w}x{h})")
