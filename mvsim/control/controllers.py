"""Discrete controllers, chosen by name from a small registry.

Each controller maps an error sample e_k to a command u_k once per sample
period T, clamps u_k to +-``limit`` and exposes its last P, I and D
components. Gains are continuous-time (kp, ki per s, kd times s), so a
preset carries over between sample frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass

from mvsim.schema import ControllerStageConfig, PIDGains


@dataclass
class Components:
    """The last command's parts: u = p + i + d (incremental forms: their increments)."""

    p: float = 0.0
    i: float = 0.0
    d: float = 0.0


class Controller:
    """Base: ``update(e)`` returns the clamped command; ``reset()`` forgets the past."""

    name = "base"
    per_sample_gains = False  # True: gains act per sample period, not per second

    def __init__(self, gains: PIDGains, period: float, limit: float):
        self.kp, self.ki, self.kd = gains.kp, gains.ki, gains.kd
        self.period = period  # s
        self.limit = limit
        self.components = Components()
        self.reset()

    def reset(self) -> None:
        self.components = Components()
        self.output = 0.0

    def _clamp(self, u: float) -> float:
        return min(max(u, -self.limit), self.limit)

    def update(self, error: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError


class P(Controller):
    """u_k = kp e_k."""

    name = "p"

    def update(self, error: float) -> float:
        self.components = Components(p=self.kp * error)
        self.output = self._clamp(self.components.p)
        return self.output


class PositionalPID(Controller):
    """Positional PID: u_k = kp e_k + ki T sum(e) + kd (e_k - e_{k-1}) / T.

    Anti-windup by conditional integration: the integral does not grow while
    the output is saturated in the error's direction.
    """

    name = "positional_pid"

    def reset(self) -> None:
        super().reset()
        self.integral = 0.0
        self.previous: float | None = None

    def _integrate(self, error: float) -> bool:
        saturated = abs(self.output) >= self.limit and error * self.output > 0
        return not saturated

    def _derivative(self, raw: float) -> float:
        return raw

    def update(self, error: float) -> float:
        T = self.period
        if self._integrate(error):
            self.integral += error * T
        de = self._derivative(0.0 if self.previous is None else (error - self.previous) / T)
        self.previous = error
        self.components = Components(self.kp * error, self.ki * self.integral, self.kd * de)
        self.output = self._clamp(self.components.p + self.components.i + self.components.d)
        return self.output


class PI(PositionalPID):
    """PI: the positional PID without its derivative term."""

    name = "pi"

    def __init__(self, gains: PIDGains, period: float, limit: float):
        super().__init__(PIDGains(gains.kp, gains.ki, 0.0), period, limit)


class ImprovedPID(PositionalPID):
    """Improved positional PID.

    Adds to the positional PID (i) integral separation: the integral only
    acts once |e| is below ``separation`` (a large step is driven by P and D
    alone, so the integral cannot wind up and overshoot), and (ii) a
    first-order low-pass on the derivative (time constant ``T``).
    """

    name = "improved_pid"

    def __init__(self, gains: PIDGains, period: float, limit: float, separation: float):
        self.separation = separation
        super().__init__(gains, period, limit)

    def reset(self) -> None:
        super().reset()
        self.derivative = 0.0

    def _integrate(self, error: float) -> bool:
        return abs(error) < self.separation and super()._integrate(error)

    def _derivative(self, raw: float) -> float:
        self.derivative += 0.5 * (raw - self.derivative)  # low-pass, time constant ~ T
        return self.derivative


class IncrementalPID(Controller):
    """Incremental PID: the increment (velocity) algorithm of digital control.

    It computes the increment of the actuator's position over the next
    period, du_k = kp (e_k - e_{k-1}) + ki e_k + kd (e_k - 2 e_{k-1} + e_{k-2}),
    and commands the velocity u_k = du_k / T. Its gains are per sample and
    dimensionless for a position loop: ki is the fraction of the error removed
    each period (deadbeat at 1), kp damps on the error's change, kd on its
    curvature. Nothing accumulates, so a saturated output cannot wind up.
    """

    name = "incremental_pid"
    per_sample_gains = True

    def reset(self) -> None:
        super().reset()
        self.e1: float | None = None
        self.e2: float | None = None

    def update(self, error: float) -> float:
        T = self.period
        e1 = error if self.e1 is None else self.e1
        e2 = e1 if self.e2 is None else self.e2
        self.components = Components(self.kp * (error - e1) / T, self.ki * error / T, self.kd * (error - 2 * e1 + e2) / T)
        self.e2, self.e1 = e1, error
        self.output = self._clamp(self.components.p + self.components.i + self.components.d)
        return self.output


REGISTRY: dict[str, type[Controller]] = {c.name: c for c in (P, PI, PositionalPID, ImprovedPID, IncrementalPID)}
STAGE_CHOICES = {
    "gripper": ("p", "positional_pid", "improved_pid", "incremental_pid"),
    "jaw": ("p",),
    # improved_pid's integral separation keeps a force loop's integral out of the approach: what a
    # creeping piezo jaw needs (conf/controller/force/improved_pid_piezo.yaml, actuator=piezo).
    "force": ("p", "pi", "positional_pid", "incremental_pid", "improved_pid"),
}


# The gains' units, as conf/controller/*/*.yaml give them: (stage, per-sample form) -> text.
GAIN_UNITS = {
    ("gripper", False): "kp 1/s, ki 1/s^2, kd dimensionless (position error in m -> velocity in m/s)",
    ("gripper", True): "per sample, dimensionless (position increment per period)",
    ("jaw", False): "kp 1/s (gap in m -> jaw velocity in m/s)",
    ("jaw", True): "per sample, dimensionless",
    ("force", False): "kp m/(N s), ki m/(N s^2), kd m/N (force error in N -> jaw closing velocity in m/s)",
    ("force", True): "per sample, m/N (jaw position increment per period)",
}


def gain_units(stage: str, name: str) -> str:
    """The units of controller ``name``'s gains in ``stage`` (gripper, jaw, force)."""
    return GAIN_UNITS[stage, REGISTRY[name].per_sample_gains]


def gains_for(cfg: ControllerStageConfig, sample_hz: float) -> PIDGains:
    """The preset gains at ``sample_hz``, then the overrides.

    Between presets the gains are interpolated linearly. Below them the
    nearest preset is carried over at the same loop gain per sample (for the
    continuous-time gains of the positional forms kp scales with the
    frequency, ki with its square), so a slow loop stays stable; above them
    at the same continuous-time gains (the incremental form's per-sample ki
    scales down with the frequency), so a fast loop keeps its bandwidth.
    """
    if not cfg.presets:
        raise ValueError("no gain presets")
    table = sorted((float(hz), g) for hz, g in cfg.presets.items())
    per_sample = REGISTRY[cfg.name].per_sample_gains
    if sample_hz <= table[0][0]:
        hz0, g = table[0]
        r = 1.0 if per_sample else sample_hz / hz0
        base = PIDGains(g.kp * r, g.ki * r * r, g.kd)
    elif sample_hz >= table[-1][0]:
        hz0, g = table[-1]
        base = PIDGains(g.kp, g.ki * (hz0 / sample_hz if per_sample else 1.0), g.kd)
    else:
        for (h0, g0), (h1, g1) in zip(table, table[1:]):
            if h0 <= sample_hz <= h1:
                f = (sample_hz - h0) / (h1 - h0)
                base = PIDGains(*(a + f * (b - a) for a, b in ((g0.kp, g1.kp), (g0.ki, g1.ki), (g0.kd, g1.kd))))
                break
    o = cfg.gains
    return PIDGains(base.kp if o.kp is None else o.kp, base.ki if o.ki is None else o.ki, base.kd if o.kd is None else o.kd)


def make_controller(cfg: ControllerStageConfig, sample_hz: float, limit: float, separation: float | None = None) -> Controller:
    """Build the named controller with gains for ``sample_hz`` and output limit ``limit``.

    ``separation`` (improved_pid): |error| below which the integral acts;
    None takes ``cfg.integral_separation`` (None there too: always).
    """
    cls = REGISTRY[cfg.name]
    if separation is None:
        separation = float("inf") if cfg.integral_separation is None else cfg.integral_separation
    gains = gains_for(cfg, sample_hz)
    limit = limit if cfg.output_limit is None else min(limit, cfg.output_limit)
    if cls is ImprovedPID:
        return ImprovedPID(gains, 1.0 / sample_hz, limit, separation)
    return cls(gains, 1.0 / sample_hz, limit)
