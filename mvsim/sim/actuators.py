"""Actuator models: how an axis turns the commanded velocity into motion.

The plant drives five axes: stage vx, vy (m/s), rotation (rad/s), jaw
opening (per jaw, m/s) and plunger (m/s). Each has a model, chosen by name
(``ActuatorConfig.model``) from :data:`MODELS`:

- ``ideal``: a velocity source: the command saturated at ``max_velocity``,
  then a first-order lag of ``time_constant``, both exact per step;
- ``piezo``: a piezoelectric axis (Rakotondrabe, Clevy & Lutz, IEEE T-ASE
  7(3), 2010: hysteresis and creep in series with the dynamics). The
  saturated command is integrated into the drive u (m), held within
  +-``stroke`` of the start; the quasi-static displacement is

      q = d u - h + sum(c_i),

  with h the Bouc-Wen hysteresis, dh/dt = alpha d du/dt - beta |du/dt| h -
  gamma du/dt |h| (Rakotondrabe, IEEE T-ASE 8(2), 2011), and c_i creep
  elements, tau_i dc_i/dt = factor d u - c_i; the displacement x follows q
  through a second-order system, x'' = wn^2 (q - x) - 2 zeta wn x'.

Every model is a bank over one or more axes with the same interface,
advanced once per physics step of ``dt`` s, in SI:

- ``command(values)``: the new commanded velocities;
- ``update()``: advance one step; the *mean* velocity of each axis over it
  (its displacement over the step / dt), so that the plant's positions
  integrate exactly;
- ``peek()``: the mean velocities over the next step if the commands hold;
- ``velocity`` / ``target``: the velocities now and the saturated commands;
- ``at_rest()``: every axis stopped, stays so, and is commanded to;
- ``settled()``: every axis moves at its commanded velocity and keeps doing
  so, so that the next step's mean velocity is the last one (the plant's
  coasting fast path relies on it);
- ``speed_bound()``: a bound on each axis' |velocity| while the commands
  hold, or None where the model cannot give one;
- ``advance(n)``: ``n`` steps at once; the mean velocity of each axis over
  them (the plant moves nothing else in a period where no part can reach
  the object).

The piezo model and its exact discretisation are in :mod:`mvsim.sim.piezo`.
"""

from __future__ import annotations

import math
from typing import Sequence

from mvsim.schema import ActuatorConfig
from mvsim.sim.piezo import PiezoAxes

# Share of max_velocity within which a lagging velocity is taken to be at its target. After the
# snap an axis is settled and costs the plant nothing per step; what it skips of the lag's tail
# moves the axis by at most SNAP x max_velocity x time_constant (3e-15 m for the jaws).
SNAP = 1e-9


class IdealAxes:
    """Velocity-commanded axes: saturation, then a first-order lag, both exact per step.

    Parameters
    ----------
    cfgs : list of ActuatorConfig
        One per axis: ``max_velocity`` (m/s or rad/s) and ``time_constant`` (s, 0 = none).
    dt : float
        Physics step, s.
    """

    def __init__(self, cfgs: Sequence[ActuatorConfig], dt: float):
        self.max_velocity = [c.max_velocity for c in cfgs]
        self.alpha = [1.0 if c.time_constant <= 0 else 1.0 - math.exp(-dt / c.time_constant) for c in cfgs]
        # Share of the velocity change that the mean over a step misses: tau / dt * alpha.
        self.lag = [0.0 if c.time_constant <= 0 else c.time_constant / dt * a for c, a in zip(cfgs, self.alpha)]
        self.velocity = [0.0] * len(cfgs)
        self.target = [0.0] * len(cfgs)
        self._mean = [0.0] * len(cfgs)

    def command(self, values: Sequence[float]) -> None:
        self.target = [min(max(v, -m), m) for v, m in zip(values, self.max_velocity)]

    def update(self) -> list[float]:
        """Advance one step; the mean velocity over it, so that positions integrate exactly."""
        v, t, mean = self.velocity, self.target, self._mean
        if v != t:
            for i, a in enumerate(self.alpha):
                mean[i] = t[i] + (v[i] - t[i]) * self.lag[i]
                nv = v[i] + a * (t[i] - v[i])
                v[i] = t[i] if abs(t[i] - nv) <= SNAP * self.max_velocity[i] else nv
        elif mean != v:
            mean[:] = v
        return mean

    def at_rest(self) -> bool:
        """Every axis stopped and commanded to stay so."""
        return not any(self.velocity) and not any(self.target)

    def settled(self) -> bool:
        """Every axis at its commanded velocity."""
        return self.velocity == self.target

    def peek(self) -> list[float]:
        """The mean velocity over the next step if the target holds."""
        v, t = self.velocity, self.target
        return [ti + (vi - ti) * lag for vi, ti, lag in zip(v, t, self.lag)]

    def speed_bound(self) -> list[float]:
        """The lag moves each velocity monotonically from where it is to its target."""
        return [max(abs(vi), abs(ti)) for vi, ti in zip(self.velocity, self.target)]

    def advance(self, n: int) -> list[float]:
        """``n`` steps in closed form: the mean velocity over them.

        The same as ``n`` calls of :meth:`update` but for rounding and the
        step at which the velocity snaps to its target (:data:`SNAP`).
        """
        v, t = self.velocity, self.target
        mean = []
        for i, a in enumerate(self.alpha):
            if v[i] == t[i]:
                mean.append(t[i])
                continue
            decay = (1.0 - a) ** n
            # The per-step means t + (v_k - t) lag summed over v_k - t = (v - t)(1 - a)^k, k < n.
            mean.append(t[i] + (v[i] - t[i]) * self.lag[i] * (1.0 - decay) / a / n)
            nv = t[i] + (v[i] - t[i]) * decay
            v[i] = t[i] if abs(t[i] - nv) <= SNAP * self.max_velocity[i] else nv
        return mean


# name -> bank of axes of that model
MODELS = {"ideal": IdealAxes, "piezo": PiezoAxes}


class MixedAxes:
    """Axes of several models: one bank per model, in the axes' order."""

    def __init__(self, cfgs: Sequence[ActuatorConfig], dt: float):
        self.n = len(cfgs)
        self.banks = []
        for name, cls in MODELS.items():
            index = [i for i, c in enumerate(cfgs) if c.model == name]
            if index:
                self.banks.append((index, cls([cfgs[i] for i in index], dt)))

    def _gather(self, per_bank: list[list[float]]) -> list[float]:
        out = [0.0] * self.n
        for (index, _), values in zip(self.banks, per_bank):
            for i, v in zip(index, values):
                out[i] = v
        return out

    @property
    def velocity(self) -> list[float]:
        return self._gather([b.velocity for _, b in self.banks])

    @property
    def target(self) -> list[float]:
        return self._gather([b.target for _, b in self.banks])

    def command(self, values: Sequence[float]) -> None:
        for index, bank in self.banks:
            bank.command([values[i] for i in index])

    def update(self) -> list[float]:
        return self._gather([b.update() for _, b in self.banks])

    def peek(self) -> list[float]:
        return self._gather([b.peek() for _, b in self.banks])

    def at_rest(self) -> bool:
        return all(b.at_rest() for _, b in self.banks)

    def settled(self) -> bool:
        return all(b.settled() for _, b in self.banks)

    def speed_bound(self) -> list[float] | None:
        bounds = [b.speed_bound() for _, b in self.banks]
        return None if any(x is None for x in bounds) else self._gather(bounds)

    def advance(self, n: int) -> list[float]:
        return self._gather([b.advance(n) for _, b in self.banks])


def make_axes(cfgs: Sequence[ActuatorConfig], dt: float):
    """The axes for ``cfgs`` (one per axis), each moving as its ``model`` says, at physics step ``dt`` s."""
    names = {c.model for c in cfgs}
    unknown = names - MODELS.keys()
    if unknown:
        raise ValueError(f"unknown actuator model {sorted(unknown)[0]!r}; known: {', '.join(MODELS)}")
    if len(names) == 1:
        return MODELS[names.pop()](cfgs, dt)
    return MixedAxes(cfgs, dt)
