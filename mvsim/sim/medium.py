"""The fluid around the object: the pull of a moving medium and thermal agitation (paper Sec. 5-6:
objects that "flow at speed", "randomly rotate and oscillate").

The object is massless (:mod:`mvsim.sim.softobject`): over a physics step of ``dt`` it moves by
``d`` where the contacts, the substrate's Coulomb friction and the fluid balance. The fluid pulls
with Stokes' drag toward its own velocity ``v`` at the object's centre,
``F = gamma (v - d / dt)``, ``gamma = 6 pi eta R`` (a sphere in an unbounded fluid; near the
substrate the drag is larger, Goldman, Cox and Brenner 1967, which this leaves out), and, with
``thermal``, a random force whose variance makes a free object diffuse at the Stokes-Einstein
rate ``D = k_B T / gamma`` (``sqrt(2 k_B T gamma / dt)`` per axis and step, Gaussian). The
substrate's friction holds an object the fluid pulls less hard: the paper's object (2 uN) moves
only in a flow faster than friction / gamma (0.42 m/s in water), a floating one
(``object.substrate_friction=0``) goes with the fluid.

Velocity fields (world frame, m/s): ``drift``, uniform; ``flow``, Poiseuille along +x in a channel
across y; ``oscillation``, uniform, harmonic along ``direction``.
"""

from __future__ import annotations

import math

import numpy as np

from mvsim.schema import MediumConfig, MotionConfig

BOLTZMANN = 1.380649e-23  # J/K


def stokes_drag(medium: MediumConfig, radius: float) -> float:
    """Stokes' drag coefficient of a sphere of ``radius`` (m), N s/m."""
    return 6.0 * math.pi * medium.viscosity * radius


def diffusion_coefficient(medium: MediumConfig, radius: float) -> float:
    """Stokes-Einstein: a free sphere's diffusion coefficient, m^2/s."""
    return BOLTZMANN * medium.temperature / stokes_drag(medium, radius)


def moves(motion: MotionConfig) -> bool:
    """Whether the medium pulls the object at all (``static`` without thermal agitation does not)."""
    return motion.model != "static" or motion.thermal


class Medium:
    """The fluid's pull over one physics step, in SI units.

    Parameters
    ----------
    motion : MotionConfig
        The velocity field and whether there is thermal agitation.
    medium : MediumConfig
        Viscosity (Pa s) and temperature (K).
    radius : float
        The object's radius, m.
    dt : float
        The physics step, s.
    rng : numpy.random.Generator
        The medium's own generator (the thermal force).
    """

    def __init__(self, motion: MotionConfig, medium: MediumConfig, radius: float, dt: float, rng: np.random.Generator):
        self.motion = motion
        self.gamma = stokes_drag(medium, radius)  # N s/m
        self.dt = dt
        self._rng = rng
        self._temperature = medium.temperature
        self._thermal = math.sqrt(2.0 * BOLTZMANN * medium.temperature * self.gamma / dt) if motion.thermal else 0.0  # N per axis

    def velocity(self, x: float, y: float, t: float) -> tuple[float, float]:
        """The medium's velocity at world (x, y) (m) and time ``t`` (s), m/s."""
        m = self.motion
        if m.model == "drift":
            return float(m.velocity[0]), float(m.velocity[1])
        if m.model == "flow":
            across = 2.0 * (y - m.channel_centre) / m.channel_width
            return (m.max_velocity * (1.0 - across * across) if abs(across) <= 1.0 else 0.0), 0.0
        if m.model == "oscillation":
            w = 2.0 * math.pi * m.frequency
            v = m.amplitude * w * math.cos(w * t)
            return v * math.cos(m.direction), v * math.sin(m.direction)
        return 0.0, 0.0

    def pull(self, x: float, y: float, t: float) -> tuple[float, float, float]:
        """One step's drag as (c, fx, fy): the force on an object that moves by d over the step is
        (fx, fy) - c d (N and N/m), c = gamma / dt."""
        vx, vy = self.velocity(x, y, t)
        fx, fy = self.gamma * vx, self.gamma * vy
        if self._thermal:
            nx, ny = self._rng.standard_normal(2)
            fx, fy = fx + self._thermal * float(nx), fy + self._thermal * float(ny)
        return self.gamma / self.dt, fx, fy

    def reach(self, period: float) -> float:
        """How far (m) the fluid can carry a free object in ``period`` s: its fastest velocity's
        travel, and six standard deviations of the thermal walk."""
        m = self.motion
        fastest = {"drift": math.hypot(*m.velocity), "flow": abs(m.max_velocity), "oscillation": 2.0 * math.pi * m.frequency * m.amplitude}.get(m.model, 0.0)
        walk = 6.0 * math.sqrt(2.0 * BOLTZMANN * self._temperature * period / self.gamma) if self._thermal else 0.0
        return fastest * period + walk
