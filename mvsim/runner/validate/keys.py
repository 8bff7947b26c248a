"""Pass 1: every key on its own, by topic (task, camera, faults, gripper, object, controllers, scene and vision, stages)."""

from __future__ import annotations

import math
from pathlib import Path

from mvsim.control.controllers import STAGE_CHOICES
from mvsim.data.recorder import image_policy
from mvsim.runner.validate.checks import _bounded, _duration, _finite, _grey, _non_negative, _optional_positive, _positive, _require, _speed, _vector
from mvsim.runner.validate.dynamic import autofocus_keys, motion_keys
from mvsim.runner.validate.limits import (
    ADHESION_MODELS,
    MAX_ADHESION_RANGE,
    MAX_ANGULAR_VELOCITY,
    MAX_AXIS_FRAMES,
    MAX_BLUR_SIGMA,
    MAX_CONTACT_CLEARANCE_PX,
    MAX_CREEP_ELEMENTS,
    MAX_CREEP_FACTOR,
    MAX_CREEP_TIME,
    MAX_DAMPING_RATIO,
    MAX_DECIMATION,
    MAX_DENSITY,
    MAX_DROP_RATE,
    MAX_DURATION,
    MAX_EXPOSURE,
    MAX_FILTER_SIZE,
    MAX_FOCAL_LENGTH,
    MAX_FORCE,
    MAX_FRICTION,
    MAX_FULL_WELL,
    MAX_F_NUMBER,
    MAX_GAIN,
    MAX_HYSTERESIS_RATE,
    MAX_LABEL,
    MAX_LATENCY,
    MAX_LENGTH_MEASUREMENTS,
    MAX_NATURAL_FREQUENCY,
    MAX_NOISE_STD,
    MAX_OUTLINE_VERTICES,
    MAX_PERIODS,
    MAX_PHYSICS_STEP,
    MAX_PIEZO_GAIN,
    MAX_PIXELS,
    MAX_PIXEL_SIZE,
    MAX_POSITION,
    MAX_READ_NOISE,
    MAX_RELAXATION_TIME,
    MAX_REPEATS,
    MAX_SAMPLE_HZ,
    MAX_SEED,
    MAX_SENSOR_GAIN,
    MAX_SETTLE_BAND_PX,
    MAX_SHIFT_PX,
    MAX_SIZE,
    MAX_STIFFNESS,
    MAX_STRESS_RELAXATION_TIME,
    MAX_SWEEP_JOBS,
    MAX_TIME_CONSTANT,
    MAX_VELOCITY,
    MAX_VIBRATION_AMPLITUDE,
    MAX_VIBRATION_FREQUENCY,
    MAX_WORK_OF_ADHESION,
    MIN_ADHESION_RANGE,
    MIN_DENSITY,
    MIN_FOCAL_LENGTH,
    MIN_F_NUMBER,
    MIN_IMAGE_SIDE,
    MIN_PHYSICS_STEP,
    MIN_PIXEL_SIZE,
    MIN_SAMPLE_HZ,
    MIN_SIZE,
    MIN_VELOCITY,
    RELEASE_METHODS,
    SENSOR_MODELS,
)
from mvsim.runner.validate.work import _sci
from mvsim.schema import ActuatorConfig, Config, ConfigError, PiezoConfig
from mvsim.sim.actuators import MODELS as ACTUATOR_MODELS
from mvsim.vision import vbfm


def _actuator(cfg: Config, key: str, a: ActuatorConfig, lo: float, hi: float, unit: str, travel: str, max_stroke: float) -> None:
    """An axis: its velocity keys, its model and its piezo keys (in ``travel`` units, m or rad), whatever the model."""
    _bounded(f"{key}.max_velocity", a.max_velocity, lo, hi, unit)
    _non_negative(f"{key}.time_constant", a.time_constant, MAX_TIME_CONSTANT, "s")
    if a.model not in ACTUATOR_MODELS:
        raise ConfigError(f"{key}.model", f"must be one of {', '.join(ACTUATOR_MODELS)} (got {a.model!r})")
    _piezo(cfg, f"{key}.piezo", a.piezo, travel, max_stroke)


def _piezo(cfg: Config, key: str, p: PiezoConfig, travel: str, max_stroke: float) -> None:
    _bounded(f"{key}.stroke", p.stroke, MIN_SIZE, max_stroke, travel)
    _positive(f"{key}.gain", p.gain, MAX_PIEZO_GAIN, f"{travel}/{travel}")
    _positive(f"{key}.natural_frequency", p.natural_frequency, MAX_NATURAL_FREQUENCY, "Hz")
    _positive(f"{key}.damping_ratio", p.damping_ratio, MAX_DAMPING_RATIO)
    h = p.hysteresis
    _finite(f"{key}.hysteresis.alpha", h.alpha)
    if not 0 <= h.alpha < 1:
        raise ConfigError(f"{key}.hysteresis.alpha", f"must be >= 0 (0 = no hysteresis) and < 1 (got {h.alpha!r})")
    _positive(f"{key}.hysteresis.beta", h.beta, MAX_HYSTERESIS_RATE, f"1/{travel}")
    _bounded(f"{key}.hysteresis.gamma", h.gamma, -MAX_HYSTERESIS_RATE, MAX_HYSTERESIS_RATE, f"1/{travel}")
    bounded = "|gamma| <= beta keeps the Bouc-Wen loop bounded (Ismail et al. 2009)"
    _require(cfg, abs(h.gamma) <= h.beta, {
        f"{key}.hysteresis.gamma": f"must be within +-{key}.hysteresis.beta = {h.beta:g} 1/{travel}: {bounded} (got {h.gamma!r})",
        f"{key}.hysteresis.beta": f"must be >= |{key}.hysteresis.gamma| = {abs(h.gamma):g} 1/{travel}: {bounded} (got {h.beta!r})",
    })
    limit = (h.beta + h.gamma) / (2 * h.beta)
    reverse = "2 alpha beta < beta + gamma, or the axis moves against its drive after a reversal"
    _require(cfg, h.alpha < limit, {
        f"{key}.hysteresis.alpha": f"must be < (beta + gamma) / (2 beta) = {limit:g}: {reverse} (got {h.alpha!r})",
        f"{key}.hysteresis.gamma": f"must be > (2 alpha - 1) beta = {(2 * h.alpha - 1) * h.beta:g} 1/{travel}: {reverse} (got {h.gamma!r})",
        f"{key}.hysteresis.beta": f"must give 2 alpha beta < beta + gamma (got beta {h.beta!r} with alpha {h.alpha!r}, gamma {h.gamma!r}): the axis would move against its drive after a reversal",
    })
    c = p.creep
    _non_negative(f"{key}.creep.factor", c.factor, MAX_CREEP_FACTOR, "per element")
    if len(c.time_constants) > MAX_CREEP_ELEMENTS:
        raise ConfigError(f"{key}.creep.time_constants", f"must have at most {MAX_CREEP_ELEMENTS} elements (got {len(c.time_constants)})")
    for i, tau in enumerate(c.time_constants):
        _positive(f"{key}.creep.time_constants[{i}]", tau, MAX_CREEP_TIME, "s")


def _camera_keys(cfg: Config) -> None:
    cam = cfg.camera
    _bounded("camera.focal_length", cam.focal_length, MIN_FOCAL_LENGTH, MAX_FOCAL_LENGTH, "m")
    _bounded("camera.pixel_size", cam.pixel_size, MIN_PIXEL_SIZE, MAX_PIXEL_SIZE, "m")
    if len(cam.resolution) != 2:
        raise ConfigError("camera.resolution", f"must be [w, h] (got {len(cam.resolution)} values)")
    for i, r in enumerate(cam.resolution):
        if r < MIN_IMAGE_SIDE:
            raise ConfigError(f"camera.resolution[{i}]", f"must be >= {MIN_IMAGE_SIDE} px (got {r})")
    w, h = cam.resolution
    if w * h > MAX_PIXELS:
        raise ConfigError("camera.resolution", f"must have w * h <= {_sci(MAX_PIXELS)} px per frame (got {w}x{h} = {_sci(w * h)} px)")
    if cam.principal_point is not None:
        if len(cam.principal_point) != 2:
            raise ConfigError("camera.principal_point", "must be null or [u0, v0]")
        for i, v in enumerate(cam.principal_point):
            _finite(f"camera.principal_point[{i}]", v)
        u0, v0 = cam.principal_point
        if not (0 <= u0 <= w - 1 and 0 <= v0 <= h - 1):
            raise ConfigError("camera.principal_point", f"must lie inside the {w}x{h} px image (got [{u0}, {v0}])")
    _vector("camera.position", cam.position, 3, -MAX_POSITION, MAX_POSITION, "m")
    _non_negative("camera.noise_std", cam.noise_std, MAX_NOISE_STD, "grey levels")
    _non_negative("camera.blur_sigma", cam.blur_sigma, MAX_BLUR_SIGMA, "px")
    _bounded("camera.zoom.focal_length", cam.zoom.focal_length, MIN_FOCAL_LENGTH, MAX_FOCAL_LENGTH, "m")
    _positive("camera.zoom.distance", cam.zoom.distance, MAX_POSITION, "m")
    _optional_positive("camera.zoom.focus_distance", cam.zoom.focus_distance, MAX_POSITION, "m")
    s = cam.sensor
    if s.model not in SENSOR_MODELS:
        raise ConfigError("camera.sensor.model", f"must be one of {', '.join(SENSOR_MODELS)} (got {s.model!r})")
    _bounded("camera.sensor.full_well", s.full_well, 1.0, MAX_FULL_WELL, "e-")
    _non_negative("camera.sensor.read_noise", s.read_noise, MAX_READ_NOISE, "e-")
    if isinstance(s.bit_depth, bool) or not 8 <= s.bit_depth <= 16:
        raise ConfigError("camera.sensor.bit_depth", f"must be 8 to 16 bits (got {s.bit_depth!r})")
    _bounded("camera.sensor.gain", s.gain, 0.01, MAX_SENSOR_GAIN)
    _positive("camera.sensor.exposure", s.exposure, MAX_EXPOSURE)
    o = cam.optics
    _optional_positive("camera.optics.f_number", o.f_number, MAX_F_NUMBER)
    if o.f_number is not None and o.f_number < MIN_F_NUMBER:
        raise ConfigError("camera.optics.f_number", f"must be null or >= {MIN_F_NUMBER:g} (got {o.f_number!r})")
    _optional_positive("camera.optics.focus_distance", o.focus_distance, MAX_POSITION, "m")
    if o.f_number is None and (o.focus_distance is not None or cam.zoom.focus_distance is not None):
        key = "camera.optics.focus_distance" if o.focus_distance is not None else "camera.zoom.focus_distance"
        raise ConfigError(key, "needs camera.optics.f_number: a pinhole (f_number null) has no focus")
    if s.model == "photon" and s.gain * s.exposure * cfg.scene.background / 255.0 >= 1.0:
        raise ConfigError("camera.sensor.gain", f"with camera.sensor.exposure saturates the background (gain x exposure x scene.background / 255 = {s.gain * s.exposure * cfg.scene.background / 255.0:.3g}, must be < 1)")
    _bounded("camera.optics.wavelength", o.wavelength, 1e-7, 2e-6, "m")
    autofocus_keys(cam)
    light = cam.illumination
    _bounded("camera.illumination.vignetting", light.vignetting, 0.0, 0.9)
    _bounded("camera.illumination.gradient", light.gradient, -0.9, 0.9)
    if light.vignetting + abs(light.gradient) / 2 > 0.95:
        raise ConfigError("camera.illumination.vignetting", f"with camera.illumination.gradient leaves a corner almost dark (vignetting + |gradient| / 2 must be <= 0.95, got {light.vignetting + abs(light.gradient) / 2:g})")


def _label(cfg: Config) -> None:
    """``label`` is one short printable line (it names runs in the report)."""
    if len(cfg.label) > MAX_LABEL or not cfg.label.isprintable():
        raise ConfigError("label", f"must be one printable line of at most {MAX_LABEL} characters (got {len(cfg.label)})")


def _fault_keys(cfg: Config) -> None:
    """``faults.*``: latency in whole periods, a drop rate below 1, windows in s, a positive exposure factor."""
    f = cfg.faults
    if isinstance(f.latency, bool) or not 0 <= f.latency <= MAX_LATENCY:
        raise ConfigError("faults.latency", f"must be 0 to {MAX_LATENCY} periods (got {f.latency!r})")
    _bounded("faults.drop_rate", f.drop_rate, 0.0, MAX_DROP_RATE)
    for name in ("exposure", "stuck", "shift"):
        w = getattr(f, name)
        if w.start is not None:
            _non_negative(f"faults.{name}.start", w.start, MAX_DURATION, "s")
        _non_negative(f"faults.{name}.duration", w.duration, MAX_DURATION, "s")
    _bounded("faults.exposure.factor", f.exposure.factor, 0.05, 4.0)
    _vector("faults.shift.offset", f.shift.offset, 2, -MAX_SHIFT_PX, MAX_SHIFT_PX, "px")


def _gripper_keys(cfg: Config) -> None:
    grip = cfg.gripper
    _vector("gripper.position", grip.position, 3, -MAX_POSITION, MAX_POSITION, "m")
    _bounded("gripper.angle", grip.angle, -2 * math.pi, 2 * math.pi, "rad")
    _positive("gripper.jaw_gap", grip.jaw_gap, MAX_SIZE, "m")
    _non_negative("gripper.plunger_position", grip.plunger_position, MAX_SIZE, "m")
    for key in ("reach", "jaw_width", "tip_length", "jaw_length", "thickness", "plunger_width", "plunger_length", "plunger_stroke", "max_jaw_gap"):
        _bounded(f"gripper.{key}", getattr(grip, key), MIN_SIZE, MAX_SIZE, "m")
    _non_negative("gripper.plunger_setback", grip.plunger_setback, MAX_SIZE, "m")
    _non_negative("gripper.friction", grip.friction, MAX_FRICTION)
    for key in ("stage", "jaws", "plunger"):
        _actuator(cfg, f"gripper.{key}", getattr(grip, key), MIN_VELOCITY, MAX_VELOCITY, "m/s", "m", MAX_SIZE)
    _actuator(cfg, "gripper.rotation", grip.rotation, MIN_VELOCITY, MAX_ANGULAR_VELOCITY, "rad/s", "rad", 2 * math.pi)


def _object_keys(cfg: Config) -> None:
    obj = cfg.object
    _vector("object.position", obj.position, 3, -MAX_POSITION, MAX_POSITION, "m")
    _bounded("object.diameter", obj.diameter, MIN_SIZE, MAX_SIZE, "m")
    _positive("object.stiffness", obj.stiffness, MAX_STIFFNESS, "N/m")
    _bounded("object.density", obj.density, MIN_DENSITY, MAX_DENSITY, "kg/m^3")
    _non_negative("object.relaxation_time", obj.relaxation_time, MAX_RELAXATION_TIME, "s")
    _non_negative("object.viscoelastic.stiffness", obj.viscoelastic.stiffness, MAX_STIFFNESS, "N/m")
    _non_negative("object.viscoelastic.relaxation_time", obj.viscoelastic.relaxation_time, MAX_STRESS_RELAXATION_TIME, "s")
    _non_negative("object.substrate_friction", obj.substrate_friction, MAX_FORCE, "N")
    _non_negative("object.tip_friction", obj.tip_friction, 2.0)
    a = obj.adhesion
    if a.model not in ADHESION_MODELS:
        raise ConfigError("object.adhesion.model", f"must be one of {', '.join(ADHESION_MODELS)} (got {a.model!r})")
    _non_negative("object.adhesion.work", a.work, MAX_WORK_OF_ADHESION, "J/m^2")
    if a.tip_radius is not None:
        _bounded("object.adhesion.tip_radius", a.tip_radius, MIN_SIZE, MAX_SIZE, "m")
    _bounded("object.adhesion.edge_radius", a.edge_radius, MIN_SIZE, MAX_SIZE, "m")
    _bounded("object.adhesion.range", a.range, MIN_ADHESION_RANGE, MAX_ADHESION_RANGE, "m")
    _finite("object.adhesion.variation", a.variation)
    if not 0 <= a.variation < 1:
        raise ConfigError("object.adhesion.variation", f"must be >= 0 and < 1 (got {a.variation!r})")
    motion_keys(cfg)


def _controller_keys(cfg: Config) -> None:
    for stage in ("gripper", "jaw", "force"):
        c = getattr(cfg.controller, stage)
        key = f"controller.{stage}"
        if c.name not in STAGE_CHOICES[stage]:
            raise ConfigError(f"{key}.name", f"must be one of {', '.join(STAGE_CHOICES[stage])} (got {c.name!r})")
        if not c.presets:
            raise ConfigError(f"{key}.presets", "needs at least one sample frequency's gains")
        for hz, gains in c.presets.items():
            try:
                f = float(hz)
            except ValueError:
                f = math.nan
            if not MIN_SAMPLE_HZ <= f <= MAX_SAMPLE_HZ:
                raise ConfigError(f"{key}.presets", f"keys are sample frequencies in [{MIN_SAMPLE_HZ:g}, {MAX_SAMPLE_HZ:g}] Hz (got {hz!r})")
            for g in ("kp", "ki", "kd"):
                _non_negative(f"{key}.presets.{hz}.{g}", getattr(gains, g), MAX_GAIN)
        for g in ("kp", "ki", "kd"):
            value = getattr(c.gains, g)
            if value is not None:
                _non_negative(f"{key}.gains.{g}", value, MAX_GAIN)
        _optional_positive(f"{key}.output_limit", c.output_limit, MAX_VELOCITY, "m/s")
        _optional_positive(f"{key}.integral_separation", c.integral_separation, 1.0, "(error units: m or N)")


def _scene_vision_keys(cfg: Config) -> None:
    for key in ("background", "object", "gripper", "plunger"):
        _grey(f"scene.{key}", getattr(cfg.scene, key))
    if not 16 <= cfg.scene.outline_vertices <= MAX_OUTLINE_VERTICES:
        raise ConfigError("scene.outline_vertices", f"must be >= 16 and <= {MAX_OUTLINE_VERTICES} (got {cfg.scene.outline_vertices})")
    v = cfg.vision
    for key in ("jaw_core_threshold", "jaw_threshold", "plunger_threshold", "object_threshold"):
        _grey(f"vision.{key}", getattr(v, key))
    if not (1 <= v.filter_size <= MAX_FILTER_SIZE and v.filter_size % 2 == 1):
        raise ConfigError("vision.filter_size", f"must be an odd number >= 1 and <= {MAX_FILTER_SIZE} px (1 = no filter) (got {v.filter_size})")
    if not 1 <= v.decimation <= MAX_DECIMATION:
        raise ConfigError("vision.decimation", f"must be >= 1 and <= {MAX_DECIMATION} (got {v.decimation})")
    _non_negative("vision.contact_clearance_px", v.contact_clearance_px, MAX_CONTACT_CLEARANCE_PX, "px")
    if not 0 <= v.axis_frames <= MAX_AXIS_FRAMES:
        raise ConfigError("vision.axis_frames", f"must be >= 0 and <= {MAX_AXIS_FRAMES} frames (0 = fit on every frame) (got {v.axis_frames})")


def _stage_keys(cfg: Config) -> None:
    gp = cfg.gripper_position
    _positive("gripper_position.settle_band_px", gp.settle_band_px, MAX_SETTLE_BAND_PX, "px")
    _duration("gripper_position.settle_time", gp.settle_time)
    _non_negative("gripper_position.clearance", gp.clearance, MAX_SIZE, "m")
    _duration("gripper_position.timeout", gp.timeout)
    _duration("camera_control.duration", cfg.camera_control.duration)
    jp = cfg.jaw_position
    _finite("jaw_position.target_gap", jp.target_gap)
    if not -MAX_SIZE <= jp.target_gap <= 0:
        raise ConfigError("jaw_position.target_gap", f"must be <= 0 m, a set point at or past contact (a positive one stops the jaws short of the object), and >= {-MAX_SIZE:g} m (got {jp.target_gap!r})")
    _non_negative("jaw_position.end_gap", jp.end_gap, MAX_SIZE, "m")
    if jp.end_gap <= jp.target_gap:
        raise ConfigError("jaw_position.end_gap", f"must be > jaw_position.target_gap = {jp.target_gap:g} m: the P law only approaches its set point, so the stage would never end (got {jp.end_gap!r})")
    _duration("jaw_position.timeout", jp.timeout)
    if jp.mode not in ("single", "two_state"):
        raise ConfigError("jaw_position.mode", f"must be single or two_state (got {jp.mode!r})")
    if not 1 <= jp.length_measurements <= MAX_LENGTH_MEASUREMENTS:
        raise ConfigError("jaw_position.length_measurements", f"must be >= 1 and <= {MAX_LENGTH_MEASUREMENTS} (got {jp.length_measurements})")
    _speed("jaw_position.fast_velocity", jp.fast_velocity)
    _non_negative("jaw_position.slow_gap", jp.slow_gap, MAX_SIZE, "m")
    _speed("jaw_position.slow_velocity", jp.slow_velocity)
    fc = cfg.force_control
    _finite("force_control.band", fc.band)
    if not 0 < fc.band < 1:
        raise ConfigError("force_control.band", f"must be > 0 and < 1, a share of reference_force (got {fc.band!r})")
    _duration("force_control.settle_time", fc.settle_time)
    _duration("force_control.timeout", fc.timeout)
    _duration("hold.duration", cfg.hold.duration)
    r = cfg.release
    if r.method not in RELEASE_METHODS:
        raise ConfigError("release.method", f"must be one of {', '.join(RELEASE_METHODS)} (got {r.method!r})")
    _positive("release.vibration_amplitude", r.vibration_amplitude, MAX_VIBRATION_AMPLITUDE, "m")
    _positive("release.vibration_frequency", r.vibration_frequency, MAX_VIBRATION_FREQUENCY, "Hz")
    _positive("release.opening", r.opening, MAX_SIZE, "m")
    _speed("release.jaw_velocity", r.jaw_velocity)
    _positive("release.push_beyond", r.push_beyond, MAX_SIZE, "m")
    _speed("release.plunger_velocity", r.plunger_velocity)
    _duration("release.timeout", r.timeout)


def _calibration_file(spec: str) -> None:
    if spec in ("auto", "paper"):
        return
    path = Path(spec)
    if not path.is_file():
        raise ConfigError("vbfm.calibration", f"must be auto, paper or an existing calibration.json (got {spec!r})")
    try:
        vbfm.load(path)
    except OSError as exc:
        raise ConfigError("vbfm.calibration", f"{path}: cannot read: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise ConfigError("vbfm.calibration", f"{path}: {exc}") from None


def _task_keys(cfg: Config) -> None:
    _bounded("sample_hz", cfg.sample_hz, MIN_SAMPLE_HZ, MAX_SAMPLE_HZ, "Hz")
    if not 0 <= cfg.seed <= MAX_SEED:
        raise ConfigError("seed", f"must be >= 0 and <= 2**63 - 1 (got {cfg.seed})")
    _positive("reference_force", cfg.reference_force, MAX_FORCE, "N")
    _bounded("physics.max_step", cfg.physics.max_step, MIN_PHYSICS_STEP, MAX_PHYSICS_STEP, "s")
    if not 1 <= cfg.max_jobs <= MAX_SWEEP_JOBS:
        raise ConfigError("max_jobs", f"must be >= 1 and <= {MAX_SWEEP_JOBS:g} (got {cfg.max_jobs})")
    try:
        every = image_policy(cfg.record.images)
    except ValueError:
        every = -1
    if not 0 <= every <= MAX_PERIODS:
        raise ConfigError("record.images", f"must be 'all', 'none' or a whole number n >= 1 and <= {MAX_PERIODS:g} (every n-th frame) (got {cfg.record.images!r})")
    _calibration_file(cfg.vbfm.calibration)
    c = cfg.calibration
    _speed("calibration.jaw_velocity", c.jaw_velocity)
    _positive("calibration.approach_gap", c.approach_gap, MAX_SIZE, "m")
    _finite("calibration.squeeze", c.squeeze)
    if not 0 < c.squeeze <= 1:
        raise ConfigError("calibration.squeeze", f"must be > 0 and <= 1 of the linear range (got {c.squeeze!r})")
    if not 2 <= cfg.stability.repeats <= MAX_REPEATS:
        raise ConfigError("stability.repeats", f"must be >= 2 and <= {MAX_REPEATS} (got {cfg.stability.repeats})")
    _non_negative("stability.noise_std", cfg.stability.noise_std, MAX_NOISE_STD, "grey levels")
