"""Pass 3: the work a run asks for (periods, physics steps, rendered pixels) and the inertia rule of the massless object."""

from __future__ import annotations

import math

from mvsim.control.episode import MIN_TIMEOUT_PERIODS
from mvsim.runner.validate.checks import _DEFAULTS, _get, _require
from mvsim.runner.validate.limits import MAX_INERTIAL_SHARE, MAX_PERIODS, MAX_PHYSICS_STEPS, MAX_RENDERED_PIXELS, linear_squeeze_range
from mvsim.schema import Config, ConfigError
from mvsim.sim.plant import substeps_per_period
from mvsim.sim.softobject import mass

# Keys whose smaller values mean more work.
_INVERSE_WORK = ("calibration.jaw_velocity", "physics.max_step")


# -- work ---------------------------------------------------------------------------------------
def _timed_s(timeout: float, period: float) -> float:
    """Longest run of a stage with a timeout, s (the loop grants at least MIN_TIMEOUT_PERIODS)."""
    return max(timeout, MIN_TIMEOUT_PERIODS * period) + period


def _countdown_s(duration: float, hz: float) -> float:
    """Run of a fixed-duration stage, s: a whole number of periods, at least one."""
    return max(1, round(duration * hz)) / hz


AUTO_POINTS = 20  # an automatic calibration slows the squeeze to get at least this many samples


def squeeze_velocity(cfg: Config, auto: bool) -> tuple[float, float]:
    """The calibration's squeeze, m, and jaw velocity, m/s; ``auto`` (an episode's own) slows it to AUTO_POINTS samples."""
    c = cfg.calibration
    squeeze = c.squeeze * linear_squeeze_range(cfg.object)
    velocity = min(c.jaw_velocity, squeeze * cfg.sample_hz / (2 * AUTO_POINTS)) if auto else c.jaw_velocity
    return squeeze, velocity


def squeeze_timeout(cfg: Config, auto: bool) -> float:
    """The calibration squeeze's timeout, s (see :class:`mvsim.runner.tasks.Squeeze`); ``auto``: an episode's own."""
    squeeze, velocity = squeeze_velocity(cfg, auto)
    return 2.0 * (squeeze + 2 * cfg.calibration.approach_gap) / (2 * velocity) + 1.0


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
