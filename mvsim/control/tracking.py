"""Where a moving object will be: predictors of the object's image position from the vision's
measurements (issue 27, 2), one measurement a frame.

- ``mean`` (the stage's own, :class:`mvsim.control.stages.GripperPosition`): the mean of every
  measurement (an object that lies still: the mean averages the pixel noise out).
- ``kalman``, :class:`ConstantVelocity`: a Kalman filter per image axis on the state (position px, velocity
  px/s) with white acceleration noise (Bar-Shalom, Li and Kirubarajan, Estimation with
  Applications to Tracking and Navigation, 2001, Sec. 6.3.2: the discretised white-noise
  acceleration model); it predicts ahead at the estimated velocity.
"""

from __future__ import annotations

import numpy as np


class ConstantVelocity:
    """A constant-velocity Kalman filter on both image axes (independent, alike).

    Parameters
    ----------
    acceleration : float
        Standard deviation of the white acceleration, px/s^2 (the motion's unpredictability).
    noise : float
        Standard deviation of a position measurement, px.
    """

    def __init__(self, acceleration: float, noise: float) -> None:
        self.q = float(acceleration) ** 2
        self.r = float(noise) ** 2
        self.x: np.ndarray | None = None  # (2 axes, [position, velocity])
        self.P: np.ndarray | None = None  # (2x2) covariance, the same for both axes
        self.t = 0.0

    def _propagate(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        F = np.array([[1.0, dt], [0.0, 1.0]])
        Q = self.q * np.array([[dt**4 / 4.0, dt**3 / 2.0], [dt**3 / 2.0, dt**2]])
        return self.x @ F.T, F @ self.P @ F.T + Q

    def update(self, z: tuple[float, float], t: float) -> None:
        """Fold in the measurement ``z`` (px) taken at ``t`` (s)."""
        z = np.asarray(z, dtype=float)
        if self.x is None:
            # The first measurement: the position, at an unknown velocity (a wide prior).
            self.x = np.stack([z, np.zeros(2)], axis=1)
            self.P = np.diag([self.r, 1e6])
            self.t = t
            return
        x, P = self._propagate(t - self.t)
        gain = P[:, 0] / (P[0, 0] + self.r)
        self.x = x + np.outer(z - x[:, 0], gain)
        self.P = P - np.outer(gain, P[0, :])
        self.t = t

    def predict(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """(position px, velocity px/s) expected at time ``t`` (s)."""
        if self.x is None:
            return (float("nan"), float("nan")), (0.0, 0.0)
        x, _ = self._propagate(t - self.t)
        return (float(x[0, 0]), float(x[1, 0])), (float(x[0, 1]), float(x[1, 1]))


PREDICTORS = ("mean", "kalman")
