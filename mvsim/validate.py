"""Rules a configuration must meet before anything runs.

Types are checked by the schema when Hydra composes; these are the rules of
meaning, in three passes, each raising :class:`~mvsim.config.ConfigError`
for the first broken rule:

1. every key on its own: finite, within bounds (the limits below);
2. rules between keys (the object fits the tips, grey levels and
   thresholds in the order the vision relies on, ...), naming the key the
   user most likely set: the first of the rule's keys that differs from
   its default;
3. the work the run asks for, estimated from its longest possible stages:
   control periods, physics steps and rendered pixels.

Units are SI (m, s, N, Hz, rad); grey levels 0-255; px for image sizes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from mvsim import vbfm
from mvsim.actuators import MODELS as ACTUATOR_MODELS, piezo_reach
from mvsim.camera import Camera
from mvsim.config import ActuatorConfig, Config, ConfigError, PiezoConfig
from mvsim.controllers import STAGE_CHOICES
from mvsim.episode import MIN_TIMEOUT_PERIODS
from mvsim.geometry import GripperPose, aligned_pose, gripper_local_parts, plane_z, to_world
from mvsim.plant import substeps_per_period
from mvsim.softobject import mass
from mvsim.recorder import image_policy

# Share of the lumped object's linear range a reference squeeze may use; the
# rest is margin for the force overshoot of the closed loop.
LINEAR_MARGIN = 0.8

# -- limits of single keys --------------------------------------------------------------------
MIN_SAMPLE_HZ, MAX_SAMPLE_HZ = 1.0, 1000.0  # Hz
MIN_PHYSICS_STEP, MAX_PHYSICS_STEP = 1e-6, 1.0  # s
MAX_DURATION = 600.0  # s, any one timeout, duration or settle time
MIN_VELOCITY, MAX_VELOCITY = 1e-7, 1.0  # m/s: 0.1 um/s crosses a 500 um object in 80 min
MAX_ANGULAR_VELOCITY = 100.0  # rad/s
MAX_TIME_CONSTANT = 10.0  # s, actuator lag
# Piezo axes (mvsim.actuators): discretised exactly, so no bound ties them to the physics step.
MAX_PIEZO_GAIN = 10.0  # m of displacement per m of drive
MAX_NATURAL_FREQUENCY = 1e5  # Hz
MAX_DAMPING_RATIO = 10.0
MAX_HYSTERESIS_RATE = 1e9  # 1/m, Bouc-Wen beta and |gamma|: a loop saturating within 1 nm of drive
MAX_CREEP_FACTOR = 0.1  # per creep element
MAX_CREEP_ELEMENTS = 8
MAX_CREEP_TIME = 1e4  # s
MIN_SIZE, MAX_SIZE = 1e-7, 0.1  # m, any part, gap or stroke
MAX_POSITION = 1.0  # m, |coordinate| of the camera, gripper and object
MIN_FOCAL_LENGTH, MAX_FOCAL_LENGTH = 1e-4, 1.0  # m
MIN_PIXEL_SIZE, MAX_PIXEL_SIZE = 1e-8, 1e-3  # m
MIN_IMAGE_SIDE = 16  # px
MAX_PIXELS = 16e6  # px per frame (w * h): 16 MB per mono8 frame, 64 MB for its float canvas
MAX_NOISE_STD = 255.0  # grey levels
MAX_BLUR_SIGMA = 50.0  # px; the blur kernel spans 8 sigma
SENSOR_MODELS = ("ideal", "photon")
MAX_FULL_WELL = 1e7  # e-
MAX_READ_NOISE = 1e4  # e-
MAX_SENSOR_GAIN = 1e3  # linear, 60 dB
MAX_EXPOSURE = 100.0  # of the full well at grey 255 (above 1 saturates)
MIN_F_NUMBER, MAX_F_NUMBER = 0.5, 64.0
MAX_LATENCY = 100  # periods
MAX_LABEL = 80  # characters
MAX_DROP_RATE = 0.9  # a loop that sees one frame in ten still sees some
MAX_SHIFT_PX = 1000.0
MAX_FILTER_SIZE = 31  # px, median filter aperture
MAX_DECIMATION = 16
MAX_CONTACT_CLEARANCE_PX = 5.0  # px of background left between a jaw face and the object
MAX_OUTLINE_VERTICES = 16384
MAX_STIFFNESS = 1e4  # N/m
MIN_DENSITY, MAX_DENSITY = 1.0, 3e4  # kg/m^3: a foam to the densest metals
MAX_FORCE = 1.0  # N (reference force, substrate friction)
MAX_WORK_OF_ADHESION = 10.0  # J/m^2, far above any surface's (~0.1)
ADHESION_MODELS = ("jkr", "dmt")
MIN_ADHESION_RANGE = 0.3e-9  # m: no cohesive zone is shorter than the van der Waals cutoff, ~0.2-0.4 nm
MAX_ADHESION_RANGE = 1e-3  # m
MAX_FRICTION = 10.0  # Coulomb coefficient
MAX_RELAXATION_TIME = 1.0  # s, Kelvin-Voigt retardation
MAX_STRESS_RELAXATION_TIME = 1e4  # s, a Maxwell arm's
# The object is massless (quasi-static): its inertial time must be this far below every time the run
# resolves, or the inertia the model drops would show.
MAX_INERTIAL_SHARE = 0.1
MAX_STRAIN = 0.1  # squeeze / diameter up to which the linear (paper Eq. 6) object is taken to hold
MAX_GAIN = 1e6  # any controller gain
MAX_SETTLE_BAND_PX = 100.0  # px
MAX_LENGTH_MEASUREMENTS = 1000
MAX_REPEATS = 10_000  # stability.repeats
MAX_SEED = 2**63 - 1
MAX_SWEEP_JOBS = 10**7  # max_jobs: a multirun's jobs are composed one by one before the first runs
# -- limits of a run's work, from its longest possible stages ------------------------------------
MAX_PERIODS = 2e5  # control periods: each renders, measures and keeps a state record in memory
MAX_PHYSICS_STEPS = 5e7  # physics steps, ~25 us each in contact here: ~20 min
MAX_RENDERED_PIXELS = 5e10  # pixels rendered over the run (with noise ~20 ms per Mpx here: ~17 min)

_DEFAULTS = Config()
# Keys whose smaller values mean more work.
_INVERSE_WORK = ("calibration.jaw_velocity", "physics.max_step")


def linear_squeeze_range(obj) -> float:
    """Largest squeeze, m, for which the object's linear law (paper Eq. 6) is taken to hold: MAX_STRAIN of D."""
    return MAX_STRAIN * obj.diameter


# -- single keys ------------------------------------------------------------------------------
def _finite(key: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, f"must be a finite number (got {value!r})")


def _bounded(key: str, value: float, lo: float, hi: float, unit: str = "", lo_open: bool = False) -> None:
    """``lo <= value <= hi`` (``lo < value`` if ``lo_open``); ``unit`` is shown in the message."""
    _finite(key, value)
    if value < lo or (lo_open and value == lo) or value > hi:
        unit = f" {unit}" if unit else ""
        raise ConfigError(key, f"must be {'>' if lo_open else '>='} {lo:g} and <= {hi:g}{unit} (got {value!r})")


def _positive(key: str, value: float, hi: float, unit: str = "") -> None:
    """``0 < value <= hi``."""
    _bounded(key, value, 0.0, hi, unit, lo_open=True)


def _non_negative(key: str, value: float, hi: float, unit: str = "") -> None:
    """``0 <= value <= hi``."""
    _bounded(key, value, 0.0, hi, unit)


def _optional_positive(key: str, value: float | None, hi: float, unit: str = "") -> None:
    if value is not None:
        _positive(key, value, hi, unit)


def _vector(key: str, values, n: int, lo: float, hi: float, unit: str) -> None:
    """``n`` values, each in [lo, hi]; a bad one is named by its index, ``key[i]``."""
    if len(values) != n:
        raise ConfigError(key, f"must have {n} values (got {len(values)})")
    for i, v in enumerate(values):
        _bounded(f"{key}[{i}]", v, lo, hi, unit)


def _grey(key: str, value: int) -> None:
    if not 0 <= value <= 255:
        raise ConfigError(key, f"must be a grey level in [0, 255] (got {value})")


def _speed(key: str, value: float) -> None:
    _bounded(key, value, MIN_VELOCITY, MAX_VELOCITY, "m/s")


def _duration(key: str, value: float) -> None:
    _positive(key, value, MAX_DURATION, "s")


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


# -- rules between keys -----------------------------------------------------------------------
def _get(cfg: Config, key: str) -> Any:
    """The value of a dotted key, e.g. ``object.position[2]``."""
    node: Any = cfg
    for part in key.split("."):
        name, _, index = part.partition("[")
        node = getattr(node, name)
        if index:
            node = node[int(index.rstrip("]"))]
    return node


def _set_by_user(cfg: Config, keys) -> str:
    """The first of ``keys`` whose value differs from its default, else the first."""
    for key in keys:
        if _get(cfg, key) != _get(_DEFAULTS, key):
            return key
    return next(iter(keys))


def _require(cfg: Config, ok: bool, rules: dict[str, str]) -> None:
    """Raise for a broken rule between keys, naming the one the user most likely set.

    ``rules`` maps each key of the rule, in order of preference, to the rule
    phrased for that key.
    """
    if not ok:
        key = _set_by_user(cfg, rules)
        raise ConfigError(key, rules[key])


def _less(cfg: Config, lo_key: str, hi_key: str, why: str) -> None:
    """``lo_key < hi_key``."""
    lo, hi = _get(cfg, lo_key), _get(cfg, hi_key)
    _require(cfg, lo < hi, {
        hi_key: f"must be > {lo_key} ({lo:g}): {why} (got {hi:g})",
        lo_key: f"must be < {hi_key} ({hi:g}): {why} (got {lo:g})",
    })


# What mvsim.vision assumes of the grey levels: dark parts on a bright backlight.
GREY_ORDER = (
    ("scene.gripper", "vision.jaw_core_threshold", "the jaws' cores are the pixels darker than the threshold"),
    ("vision.jaw_core_threshold", "scene.plunger", "the plunger must not pass for a jaw's core"),
    ("vision.jaw_core_threshold", "vision.jaw_threshold", "a jaw's edge is binarized past its core"),
    ("vision.jaw_threshold", "scene.object", "the object must not be binarized as a jaw"),
    ("scene.plunger", "vision.plunger_threshold", "the plunger is darker than the threshold"),
    ("vision.plunger_threshold", "scene.object", "the object is lighter than the plunger threshold"),
    ("scene.object", "vision.object_threshold", "the object is darker than the threshold"),
    ("vision.object_threshold", "scene.background", "the background is lighter than the object threshold"),
)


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
    before, after = Camera.views(cfg.camera, plane_z(cfg.gripper))
    if after.f_number is not None and after.focus_distance <= 0:
        return "the focal plane after camera control must lie below the camera (camera.zoom.focus_distance)"
    if not after.contains(_object_box(cfg)):
        return "the object must lie inside the zoomed view"
    if not after.contains(_tips(cfg, aligned_pose(cfg.gripper, cfg.object))):
        return "both tips, open and aligned on the object, must lie inside the zoomed view"
    return None


_CAMERA_KEYS = ("camera.position", "camera.focal_length", "camera.pixel_size", "camera.resolution", "camera.principal_point")


def _relations(cfg: Config, closed_loop: bool) -> None:
    cam, grip, obj = cfg.camera, cfg.gripper, cfg.object
    for lo, hi, why in GREY_ORDER:
        _less(cfg, lo, hi, why)

    radius = obj.diameter / 2.0
    _require(cfg, grip.jaw_gap > radius, {
        "gripper.jaw_gap": f"must exceed the object radius {radius:g} m so the open tips clear it (got {grip.jaw_gap!r})",
        "object.diameter": f"must be < 2 * gripper.jaw_gap = {2 * grip.jaw_gap:g} m so the open tips clear the object (got {obj.diameter!r})",
    })
    _require(cfg, grip.jaw_gap <= grip.max_jaw_gap, {
        "gripper.jaw_gap": f"must be <= gripper.max_jaw_gap {grip.max_jaw_gap:g} m (got {grip.jaw_gap!r})",
        "gripper.max_jaw_gap": f"must be >= gripper.jaw_gap {grip.jaw_gap:g} m (got {grip.max_jaw_gap!r})",
    })
    # A piezo axis reaches no further than its stroke allows, less the hysteresis it saturates (mvsim.actuators.piezo_reach).
    if grip.jaws.model == "piezo":
        p = grip.jaws.piezo
        travel, reach = grip.jaw_gap - radius - cfg.jaw_position.target_gap, piezo_reach(p)
        _require(cfg, reach >= travel, {
            "gripper.jaws.piezo.stroke": f"must let each jaw close the {travel:g} m onto the object: gain x stroke less the saturated hysteresis alpha gain / (beta + gamma) reaches {reach:g} m (got {p.stroke!r})",
            "gripper.jaw_gap": f"must leave the piezo jaws ({reach:g} m of reach) able to close onto the object: <= {radius + cfg.jaw_position.target_gap + reach:g} m (got {grip.jaw_gap!r})",
        })
    if grip.stage.model == "piezo":
        p = grip.stage.piezo
        start, aligned = grip.position, aligned_pose(grip, obj)
        travel, reach = max(abs(aligned.x - start[0]), abs(aligned.y - start[1])), piezo_reach(p)
        _require(cfg, reach >= travel, {
            "gripper.stage.piezo.stroke": f"must let the stage travel the {travel:g} m to the object: gain x stroke less the saturated hysteresis alpha gain / (beta + gamma) reaches {reach:g} m (got {p.stroke!r})",
            "gripper.position": f"must be within the piezo stage's reach ({reach:g} m per axis) of the aligned pose (got {list(start)!r})",
        })
    _require(cfg, grip.plunger_position <= grip.plunger_stroke, {
        "gripper.plunger_position": f"must be in [0, gripper.plunger_stroke = {grip.plunger_stroke:g}] m (got {grip.plunger_position!r})",
        "gripper.plunger_stroke": f"must be >= gripper.plunger_position {grip.plunger_position:g} m (got {grip.plunger_stroke!r})",
    })
    _require(cfg, abs(obj.position[2] - grip.position[2]) <= grip.thickness / 2.0, {
        "object.position[2]": f"must be within gripper.thickness / 2 of gripper.position[2] so the jaws can reach it (got {obj.position[2]!r})",
        "gripper.position[2]": f"must be within gripper.thickness / 2 of object.position[2] so the jaws can reach the object (got {grip.position[2]!r})",
        "gripper.thickness": f"must be >= 2 |object.position[2] - gripper.position[2]| = {2 * abs(obj.position[2] - grip.position[2]):g} m so the jaws can reach the object (got {grip.thickness!r})",
    })

    squeeze = cfg.reference_force / obj.stiffness
    linear = LINEAR_MARGIN * linear_squeeze_range(obj)
    beyond = f"needs a squeeze of {squeeze:g} m at object.stiffness {obj.stiffness:g} N/m, beyond the {linear:g} m the object's linear law is taken to hold"
    _require(cfg, squeeze <= linear, {k: beyond for k in ("reference_force", "object.stiffness", "object.diameter")})
    _require(cfg, grip.plunger_width < obj.diameter - squeeze, {
        "gripper.plunger_width": f"must be narrower than the squeezed object ({obj.diameter - squeeze:g} m) so it fits between the closed jaws (got {grip.plunger_width!r})",
        "object.diameter": f"must exceed gripper.plunger_width {grip.plunger_width:g} m plus the squeeze {squeeze:g} m so the plunger fits between the closed jaws (got {obj.diameter!r})",
    })
    _require(cfg, -radius <= cfg.jaw_position.target_gap, {
        "jaw_position.target_gap": f"must be >= -object.diameter / 2 = {-radius:g} m (got {cfg.jaw_position.target_gap!r})",
        "object.diameter": f"must be >= -2 * jaw_position.target_gap = {-2 * cfg.jaw_position.target_gap:g} m (got {obj.diameter!r})",
    })
    _require(cfg, obj.diameter + cfg.release.opening <= 2 * grip.max_jaw_gap, {
        "release.opening": f"must be <= 2 * gripper.max_jaw_gap - object.diameter = {2 * grip.max_jaw_gap - obj.diameter:g} m, or the jaws cannot open that far (got {cfg.release.opening!r})",
        "gripper.max_jaw_gap": f"must be >= (object.diameter + release.opening) / 2 = {(obj.diameter + cfg.release.opening) / 2:g} m so the jaws can open for the release (got {grip.max_jaw_gap!r})",
        "object.diameter": f"must be <= 2 * gripper.max_jaw_gap - release.opening = {2 * grip.max_jaw_gap - cfg.release.opening:g} m so the jaws can open for the release (got {obj.diameter!r})",
    })
    reach = grip.plunger_stroke - grip.plunger_setback - grip.tip_length / 2.0
    _require(cfg, cfg.release.push_beyond <= reach, {
        "release.push_beyond": f"must be <= gripper.plunger_stroke - gripper.plunger_setback - gripper.tip_length / 2 = {reach:g} m, as far as the plunger gets past the tips (got {cfg.release.push_beyond!r})",
        "gripper.plunger_stroke": f"must reach release.push_beyond past the tips: >= {cfg.release.push_beyond + grip.plunger_setback + grip.tip_length / 2:g} m (got {grip.plunger_stroke!r})",
        "gripper.plunger_setback": f"must be <= {grip.plunger_stroke - grip.tip_length / 2 - cfg.release.push_beyond:g} m so the plunger gets release.push_beyond past the tips (got {grip.plunger_setback!r})",
        "gripper.tip_length": f"must be <= {2 * (grip.plunger_stroke - grip.plunger_setback - cfg.release.push_beyond):g} m so the plunger gets release.push_beyond past the tips (got {grip.tip_length!r})",
    })
    _less(cfg, "gripper_position.settle_time", "gripper_position.timeout", "the stage settles before it times out")
    _less(cfg, "force_control.settle_time", "force_control.timeout", "the stage settles before it times out")
    jp = cfg.jaw_position
    _require(cfg, jp.slow_velocity <= jp.fast_velocity, {
        "jaw_position.slow_velocity": f"must be <= jaw_position.fast_velocity {jp.fast_velocity:g} m/s (got {jp.slow_velocity!r})",
        "jaw_position.fast_velocity": f"must be >= jaw_position.slow_velocity {jp.slow_velocity:g} m/s (got {jp.fast_velocity!r})",
    })

    z_plane = plane_z(grip)
    _require(cfg, cam.position[2] > z_plane, {
        "camera.position[2]": f"must be above the imaged plane at z = {z_plane:g} m (got {cam.position[2]!r})",
        "gripper.position[2]": f"must leave the gripper's top face (z = {z_plane:g} m) below the camera at z = {cam.position[2]:g} m (got {grip.position[2]!r})",
        "gripper.thickness": f"must leave the gripper's top face (z = {z_plane:g} m) below the camera at z = {cam.position[2]:g} m (got {grip.thickness!r})",
    })
    before = Camera.from_config(cam, z_plane)
    inside = "the object must lie inside the initial camera view"
    _require(cfg, before.contains(_object_box(cfg)), {k: inside for k in ("object.position", "object.diameter", *_CAMERA_KEYS)})
    start = GripperPose(grip.position[0], grip.position[1], grip.angle, grip.jaw_gap, grip.plunger_position)
    tips = "both tips must start inside the initial camera view"
    tip_keys = ("gripper.position", "gripper.reach", "gripper.angle", "gripper.jaw_gap", "gripper.tip_length", "gripper.jaw_width", *_CAMERA_KEYS)
    _require(cfg, before.contains(_tips(cfg, start)), {k: tips for k in tip_keys})
    problem = zoomed_view_problem(cfg)
    if closed_loop and problem is not None:
        zoom_keys = ("camera.zoom.focal_length", "camera.zoom.distance", "camera.zoom.focus_distance", "camera.optics.focus_distance", "object.position", "object.diameter", "gripper.reach", "gripper.angle", "gripper.jaw_gap", "gripper.tip_length", "gripper.jaw_width", *_CAMERA_KEYS)
        _require(cfg, False, {k: problem for k in zoom_keys})


# -- work ---------------------------------------------------------------------------------------
def _timed_s(timeout: float, period: float) -> float:
    """Longest run of a stage with a timeout, s (the loop grants at least MIN_TIMEOUT_PERIODS)."""
    return max(timeout, MIN_TIMEOUT_PERIODS * period) + period


def _countdown_s(duration: float, hz: float) -> float:
    """Run of a fixed-duration stage, s: a whole number of periods, at least one."""
    return max(1, round(duration * hz)) / hz


def squeeze_timeout(cfg: Config, auto: bool) -> float:
    """The calibration squeeze's timeout, s (see :class:`mvsim.tasks.Squeeze`); ``auto``: an episode's own."""
    from mvsim.tasks import AUTO_POINTS

    c = cfg.calibration
    squeeze = c.squeeze * linear_squeeze_range(cfg.object)
    velocity = min(c.jaw_velocity, squeeze * cfg.sample_hz / (2 * AUTO_POINTS)) if auto else c.jaw_velocity
    return 2.0 * (squeeze + 2 * c.approach_gap) / (2 * velocity) + 1.0


def simulated_time(cfg: Config) -> list[tuple[str, float]]:
    """The longest simulated time of each stage the run may go through, s, by the key that sets it.

    An episode with ``vbfm.calibration=auto`` calibrates first (align, zoom,
    approach, squeeze); ``stop_after`` ends it early; preview and stability
    simulate nothing.
    """
    period, hz = 1.0 / cfg.sample_hz, cfg.sample_hz
    task = cfg.task.name
    approach = [
        ("gripper_position.timeout", _timed_s(cfg.gripper_position.timeout, period)),
        ("camera_control.duration", _countdown_s(cfg.camera_control.duration, hz)),
        ("jaw_position.timeout", _timed_s(cfg.jaw_position.timeout, period)),
    ]
    terms: list[tuple[str, float]] = []
    if task == "calibration" or (task == "episode" and cfg.vbfm.calibration == "auto"):
        terms += approach + [("calibration.jaw_velocity", _timed_s(squeeze_timeout(cfg, auto=task == "episode"), period))]
    if task == "episode":
        stages = approach + [
            ("force_control.timeout", _timed_s(cfg.force_control.timeout, period) + cfg.force_control.settle_time),
            ("hold.duration", _countdown_s(cfg.hold.duration, hz)),
            ("release.timeout", _timed_s(cfg.release.timeout, period)),
        ]
        terms += stages[: cfg.stop_after.value] if cfg.stop_after is not None else stages
    return terms


def _push(cfg: Config, key: str) -> float:
    """How far ``key`` is from its default towards more work (1 = the default)."""
    if key == "camera.resolution":
        w, h = cfg.camera.resolution
        w0, h0 = _DEFAULTS.camera.resolution
        return (w * h) / (w0 * h0)
    value, default = float(_get(cfg, key)), float(_get(_DEFAULTS, key))
    return default / value if key in _INVERSE_WORK else value / default


def _advice(keys: list[str]) -> str:
    """"lower a, b or c" / "raise d", as each key's smaller or larger values mean less work."""
    lower = [k for k in keys if k not in _INVERSE_WORK]
    raise_ = [k for k in keys if k in _INVERSE_WORK]
    parts = [f"{verb} {', '.join(ks[:-1])} or {ks[-1]}" if len(ks) > 1 else f"{verb} {ks[0]}" for verb, ks in (("lower", lower), ("raise", raise_)) if ks]
    return " or ".join(parts)


def _sci(x: float) -> str:
    """3.2e9 style."""
    mantissa, _, exponent = f"{x:.2g}".partition("e")
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


def _too_much(cfg: Config, what: str, amount: float, limit: float, keys: list[str]) -> None:
    if amount > limit:
        key = max(keys, key=lambda k: _push(cfg, k))
        keys = [key] + [k for k in keys if k != key]
        raise ConfigError(key, f"needs ~{_sci(amount)} {what} (limit {_sci(limit)}): {_advice(keys)}")


def _work(cfg: Config) -> None:
    """Reject a run whose longest possible course needs more than the work limits."""
    terms = simulated_time(cfg)
    w, h = cfg.camera.resolution
    if terms:
        seconds = sum(s for _, s in terms)
        longest = max(terms, key=lambda t: t[1])[0]
        periods = seconds * cfg.sample_hz
        _too_much(cfg, "control periods", periods, MAX_PERIODS, [longest, "sample_hz"])
        steps = periods * substeps_per_period(cfg.sample_hz, cfg.physics.max_step)
        _too_much(cfg, "physics steps", steps, MAX_PHYSICS_STEPS, [longest, "physics.max_step"])
        _too_much(cfg, "rendered pixels", periods * w * h, MAX_RENDERED_PIXELS, [longest, "sample_hz", "camera.resolution"])
    elif cfg.task.name == "stability":
        _too_much(cfg, "rendered pixels", (cfg.stability.repeats + 1) * w * h, MAX_RENDERED_PIXELS, ["stability.repeats", "camera.resolution"])


def _integration(cfg: Config) -> None:
    """The massless object must be quasi-static: its fastest mode, the mass between both jaws'
    contacts (stiffness 4 k at once, Maxwell arm included; dashpot 4 k relaxation_time), must be far
    faster than anything the run resolves: the control period, the actuators' lags, the retardation."""
    obj, grip = cfg.object, cfg.gripper
    m = mass(obj)
    k = 4.0 * (obj.stiffness + obj.viscoelastic.stiffness)  # N/m
    c = 4.0 * obj.stiffness * obj.relaxation_time  # N s/m
    # Overdamped, its fast (inertial) pole acts over 2m / (c + sqrt(c^2 - 4mk)), m / c when heavily
    # damped (the slow pole is the retardation, which the model keeps); underdamped, it rings at sqrt(k / m).
    overdamped = c * c >= 4.0 * m * k
    mode = 2.0 * m / (c + math.sqrt(c * c - 4.0 * m * k)) if overdamped else math.sqrt(m / k)
    times = {"the control period": 1.0 / cfg.sample_hz, "object.relaxation_time": obj.relaxation_time,
             "object.viscoelastic.relaxation_time": obj.viscoelastic.relaxation_time if obj.viscoelastic.stiffness > 0 else 0.0}
    times.update({f"gripper.{a}.time_constant": getattr(grip, a).time_constant for a in ("stage", "jaws", "plunger")})
    name, shortest = min(((n, t) for n, t in times.items() if t > 0.0), key=lambda nt: nt[1])
    how = "its inertial pole acts over" if overdamped else "it rings (sqrt(m / 4k)) over"
    why = (f"the object's mass ({m:.3g} kg from object.density and object.diameter) on its stiffness: {how} {mode:.3g} s, "
           f"more than {MAX_INERTIAL_SHARE:g} of {name} ({shortest:.3g} s): the massless model would drop it")
    _require(cfg, mode <= MAX_INERTIAL_SHARE * shortest, {k: why for k in ("object.density", "object.stiffness", "object.diameter", "object.relaxation_time", "sample_hz")})


def validate(cfg: Config, closed_loop: bool = True) -> None:
    """Raise :class:`ConfigError` for the first rule ``cfg`` breaks.

    With ``closed_loop`` false (the preview) a zoomed view too small for the
    tips is reported by the task instead of rejected.
    """
    _task_keys(cfg)
    _camera_keys(cfg)
    _fault_keys(cfg)
    _label(cfg)
    _gripper_keys(cfg)
    _object_keys(cfg)
    _controller_keys(cfg)
    _scene_vision_keys(cfg)
    _stage_keys(cfg)
    _integration(cfg)
    _relations(cfg, closed_loop)
    _work(cfg)
