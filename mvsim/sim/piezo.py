"""The piezoelectric axis (``actuator=piezo``): Bouc-Wen hysteresis, creep and a second-order system, exact per step.

Piezo discretisation. Per step the drive is linear in time (a constant
command), and so exactly is d u; the hysteresis, being rate-independent, is
integrated exactly along the drive's monotone step (closed form on each
branch), and each creep element exactly for its linear input. The
second-order system is discretised exactly for an input linear over the
step (a first-order hold: the matrix exponential of the augmented system,
computed once per dt), so that it is stable and exact for the drive at any
step; only the curvature of h and c_i within one step is not followed
(O(dt^2)). A piezo axis is at rest only once it is commanded to stop and
its ringing and creep have died out to below :data:`REST_TOLERANCE`.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from mvsim.schema import ActuatorConfig, PiezoConfig

# m (rad): a piezo axis whose ringing and creep are all below this is stopped.
REST_TOLERANCE = 1e-15


def expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring a Taylor series (small dense matrices).

    The scaled matrix has a norm below 1/2, where 20 terms leave a relative
    error below 1e-17; each squaring doubles it at most.
    """
    norm = float(np.abs(m).sum(axis=1).max())
    squarings = max(0, math.ceil(math.log2(norm)) + 1) if norm > 0.5 else 0
    a = m / 2.0**squarings
    term = np.eye(len(m))
    out = term.copy()
    for k in range(1, 21):
        term = term @ a / k
        out = out + term
    for _ in range(squarings):
        out = out @ out
    return out


def second_order_hold(natural_frequency: float, damping_ratio: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact step of x'' = wn^2 (q - x) - 2 zeta wn x' for an input q linear over the step.

    Parameters
    ----------
    natural_frequency : float
        f_n, Hz (wn = 2 pi f_n).
    damping_ratio : float
        zeta > 0.
    dt : float
        Step, s.

    Returns
    -------
    phi : (2, 2) ndarray
        State transition of (e, x' / wn), e = x - q at the step's start.
    ramp : (2,) ndarray
        Response of that state to a rise of q by 1 over the step.

    With e0 = x0 - q0 and dq = q1 - q0: (x1 - q0, x1' / wn) = phi (e0, x0' / wn) + ramp dq.
    Scaling the velocity by wn keeps the matrix's entries of order wn dt.
    """
    wn = 2.0 * math.pi * natural_frequency
    w = wn * dt
    # z = (e, v / wn, r, s): e' = v, (v / wn)' = wn (r - e) - 2 zeta v, r' = s / dt, s' = 0, with r = q - q0.
    m = np.array(
        [
            [0.0, w, 0.0, 0.0],
            [-w, -2.0 * damping_ratio * w, w, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, 0.0, 0.0],
        ]
    )
    e = expm(m)
    return e[:2, :2], e[:2, 3]


def bouc_wen(h: float, du: float, ad: float, beta: float, gamma: float) -> float:
    """h after the drive moves by ``du`` in one direction: the Bouc-Wen equation integrated exactly.

    Along the move's progress p = |du| and with w = sign(du) h the equation
    reads dw/dp = ad - beta w - gamma |w| (ad = alpha d): an exponential
    approach on each side of w = 0, joined where w crosses it.
    """
    if du == 0.0:
        return h
    s = 1.0 if du > 0.0 else -1.0
    p, w = abs(du), s * h
    if w < 0.0:
        k = beta - gamma
        if k != 0.0:
            target = ad / k
            cross = math.log1p(-w / target) / k  # progress to w = 0
            if p <= cross:
                return s * (w * math.exp(-k * p) - target * math.expm1(-k * p))
        else:  # gamma = beta: dw/dp = ad while w < 0
            cross = -w / ad
            if p <= cross:
                return s * (w + ad * p)
        p, w = p - cross, 0.0
    k = beta + gamma
    target = ad / k
    return s * (w * math.exp(-k * p) - target * math.expm1(-k * p))


class PiezoAxis:
    """One piezo axis: drive, Bouc-Wen hysteresis, creep, second-order dynamics (see the module).

    Parameters
    ----------
    cfg : PiezoConfig
        stroke (m), gain d, natural_frequency (Hz), damping_ratio, hysteresis
        (alpha, beta 1/m, gamma 1/m), creep (factor, time_constants s).
    max_velocity : float
        Saturation of the command, m/s: the drive's slew rate.
    dt : float
        Physics step, s.

    Attributes
    ----------
    velocity : float
        x' at the end of the last step, m/s.
    target : float
        The saturated command, m/s.
    position : float
        x, the displacement from the start, m.
    """

    def __init__(self, cfg: PiezoConfig, max_velocity: float, dt: float):
        self.dt = dt
        self.max_velocity = max_velocity
        self.stroke = cfg.stroke
        self.d = cfg.gain
        h = cfg.hysteresis
        self.ad, self.beta, self.gamma = h.alpha * cfg.gain, h.beta, h.gamma
        self.wn = 2.0 * math.pi * cfg.natural_frequency
        phi, ramp = second_order_hold(cfg.natural_frequency, cfg.damping_ratio, dt)
        (self._p11, self._p12), (self._p21, self._p22) = phi.tolist()
        self._r1, self._r2 = ramp.tolist()
        # Creep elements, exact for a linear input g = factor d u: c1 = g1 + (c0 - g0) e - (g1 - g0) f.
        self._creep_gain = cfg.creep.factor * cfg.gain
        self._creep = [(math.exp(-dt / tau), -math.expm1(-dt / tau) / (dt / tau)) for tau in cfg.creep.time_constants] if cfg.creep.factor else []
        self.target = 0.0
        self.velocity = 0.0
        # State: drive u, hysteresis h, creep elements c, e = x - q, x' / wn; and q itself.
        self._state = (0.0, 0.0, (0.0,) * len(self._creep), 0.0, 0.0)
        self._q = 0.0
        self._ahead: tuple | None = None  # (target, mean, dq, state) of the step peek() computed

    @property
    def position(self) -> float:
        return self._q + self._state[3]

    @property
    def drive(self) -> float:
        """u, the integrated command within the stroke, m."""
        return self._state[0]

    def command(self, value: float) -> None:
        self.target = min(max(value, -self.max_velocity), self.max_velocity)

    def _step(self) -> tuple[float, float, tuple]:
        """The next step at the current target: (mean velocity, change of q, new state); changes nothing."""
        u, h, cs, e, vn = self._state
        dt = self.dt
        u1 = min(max(u + self.target * dt, -self.stroke), self.stroke)
        du = u1 - u
        h1 = bouc_wen(h, du, self.ad, self.beta, self.gamma) if self.ad else h
        dq = self.d * du - (h1 - h)
        if cs:
            g0, g1 = self._creep_gain * u, self._creep_gain * u1
            new = []
            for c, (decay, mean) in zip(cs, self._creep):
                c1 = g1 + (c - g0) * decay - (g1 - g0) * mean
                if abs(c1 - g1) <= REST_TOLERANCE and du == 0.0:
                    c1 = g1  # died out
                dq += c1 - c
                new.append(c1)
            cs = tuple(new)
        # The dynamics relative to q at the step's start: e1 is x1 - q0.
        e1 = self._p11 * e + self._p12 * vn + self._r1 * dq
        vn1 = self._p21 * e + self._p22 * vn + self._r2 * dq
        e1 -= dq  # now x1 - q1
        if dq == 0.0 and abs(e1) <= REST_TOLERANCE and abs(vn1) * self.wn * dt <= REST_TOLERANCE:
            e1 = vn1 = 0.0  # the ringing died out: stopped, exactly where q is
        mean = (dq + e1 - e) / dt
        return mean, dq, (u1, h1, cs, e1, vn1)

    def update(self) -> float:
        """Advance one step; the mean velocity over it, m/s."""
        ahead = self._ahead
        if ahead is not None and ahead[0] == self.target:
            _, mean, dq, state = ahead
        else:
            mean, dq, state = self._step()
        self._ahead = None
        self._state = state
        self._q += dq
        self.velocity = state[4] * self.wn
        return mean

    def peek(self) -> float:
        """The mean velocity over the next step if the target holds, m/s."""
        ahead = self._ahead
        if ahead is None or ahead[0] != self.target:
            mean, dq, state = self._step()
            self._ahead = ahead = (self.target, mean, dq, state)
        return ahead[1]

    def at_rest(self) -> bool:
        """Commanded to stop, and no ringing or creep left."""
        if self.target != 0.0:
            return False
        u, _, cs, e, vn = self._state
        g = self._creep_gain * u
        return e == 0.0 and vn == 0.0 and all(c == g for c in cs)


def piezo_reach(cfg: PiezoConfig) -> float:
    """How far a piezo axis gets from its start at full stroke, m: d S less the hysteresis it saturates, alpha d / (beta + gamma).

    Creep adds to it in time; the bound holds from the moment the drive reaches the stroke.
    """
    h = cfg.hysteresis
    return cfg.gain * cfg.stroke - h.alpha * cfg.gain / (h.beta + h.gamma)


class PiezoAxes:
    """A bank of :class:`PiezoAxis`, one per config (``ActuatorConfig.piezo``, ``max_velocity``)."""

    def __init__(self, cfgs: Sequence[ActuatorConfig], dt: float):
        self.axes = [PiezoAxis(c.piezo, c.max_velocity, dt) for c in cfgs]

    @property
    def velocity(self) -> list[float]:
        return [a.velocity for a in self.axes]

    @property
    def target(self) -> list[float]:
        return [a.target for a in self.axes]

    def command(self, values: Sequence[float]) -> None:
        for a, v in zip(self.axes, values):
            a.command(v)

    def update(self) -> list[float]:
        return [a.update() for a in self.axes]

    def peek(self) -> list[float]:
        return [a.peek() for a in self.axes]

    def at_rest(self) -> bool:
        return all(a.at_rest() for a in self.axes)

    def settled(self) -> bool:
        """A piezo axis keeps its velocity only at rest (it rings, creeps or follows its hysteresis)."""
        return self.at_rest()

    def speed_bound(self) -> list[float] | None:
        """Known only at rest: a ringing axis can overshoot its command."""
        return [0.0] * len(self.axes) if self.at_rest() else None

    def advance(self, n: int) -> list[float]:
        """``n`` steps, one at a time: the mean velocity over them."""
        total = [0.0] * len(self.axes)
        for _ in range(n):
            for i, v in enumerate(self.update()):
                total[i] += v
        return [v / n for v in total]
