"""Sensor faults between the camera and the vision: late, lost, darker, stuck or shifted frames.

The camera keeps rendering the plant at every period; :class:`Faults` decides
what the vision gets instead. A lost frame reaches nobody: the axes then hold
still (the commands are velocities, each one period's move). All are off by default and drawn from their own generator.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import cv2
import numpy as np

from mvsim.schema import FaultsConfig, FaultWindowConfig


def _active(w: FaultWindowConfig, t: float) -> bool:
    """Whether fault window ``w`` covers time ``t``, s (to within rounding of the period clock)."""
    return w.start is not None and w.start - 1e-9 <= t < w.start + w.duration - 1e-9


class Faults:
    """Applies ``cfg``'s faults to the frame of each period.

    Parameters
    ----------
    cfg : FaultsConfig
        Which faults, when and how strong.
    rng : numpy.random.Generator
        The faults' own generator (frame drops).
    """

    def __init__(self, cfg: FaultsConfig, rng: np.random.Generator):
        self.cfg = cfg
        self._rng = rng
        self._queue: deque[tuple[float, np.ndarray, Any]] = deque()
        self._stuck: tuple[float, np.ndarray] | None = None
        self.enabled = bool(cfg.latency or cfg.drop_rate > 0 or any(w.start is not None for w in (cfg.exposure, cfg.stuck, cfg.shift)))

    def apply(self, t: float, frame: np.ndarray, camera: Any) -> tuple[np.ndarray | None, Any, dict[str, Any]]:
        """The frame the vision gets at time ``t`` (s), or None when it is lost, the camera that
        frame was taken with (a late frame comes from an earlier zoom), and what happened."""
        c = self.cfg
        factor = c.exposure.factor if _active(c.exposure, t) else 1.0
        shift = tuple(c.shift.offset) if _active(c.shift, t) else (0.0, 0.0)
        out, frame_t = frame, t
        if factor != 1.0:
            out = cv2.convertScaleAbs(out, alpha=factor)
        if shift != (0.0, 0.0):
            m = np.array([[1.0, 0.0, shift[0]], [0.0, 1.0, shift[1]]])
            out = cv2.warpAffine(out, m, (out.shape[1], out.shape[0]), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        if _active(c.stuck, t):
            # A frozen camera goes on sending the old image as if new: the vision pairs it with the
            # camera of now, as a real system would (a late frame, below, carries its time stamp).
            if self._stuck is None:
                self._stuck = (t, out.copy())
            frame_t, out = self._stuck
        else:
            self._stuck = None
        if c.latency:
            # The renderer reuses its buffer: a frame that waits must be copied.
            self._queue.append((frame_t, out if out is not frame else out.copy(), camera))
            if len(self._queue) <= c.latency:
                out = None
            else:
                frame_t, out, camera = self._queue.popleft()
        dropped = out is None or (c.drop_rate > 0 and self._rng.random() < c.drop_rate)
        info = {"dropped": bool(dropped), "frame_t": frame_t, "latency": c.latency, "exposure": factor, "stuck": _active(c.stuck, t), "shift_u": shift[0], "shift_v": shift[1]}
        return (None if dropped else out), camera, info
