"""The gripper axis' angle in a frame (a line through each jaw bar's centres) and the view turned onto it."""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import VisionConfig
from mvsim.vision.features import MIN_AREA_PX, View, VisionError, background_level
from mvsim.vision.turn import turn

_MIN_TURN = 5e-4  # rad
_MAX_TURN = 0.35  # rad: the largest gripper angle a turned view has room for
_AXIS_DARK = 30.0  # grey levels below the background that count as a jaw's darkness


def _turn_margins(w: int, h: int) -> tuple[int, int]:
    """Margins (u, v), px, that hold a w x h image turned by up to _MAX_TURN about its centre."""
    c, s = math.cos(_MAX_TURN), math.sin(_MAX_TURN)
    return (int(math.ceil((w * c + h * s - w) / 2.0)) + 2, int(math.ceil((w * s + h * c - h) / 2.0)) + 2)


def axis_angle(frame: np.ndarray, p: VisionConfig) -> float:
    """The gripper axis' angle in a frame, rad (from +u towards +v).

    The jaw bars are found in the decimated frame; in each column that
    holds a bar's whole width the bar's centre is the darkness-weighted
    mean row at full resolution, and a line through them gives its slope.
    The angle is the two bars' mean, weighted by their columns.
    """
    d = p.decimation
    bg = background_level(frame)
    mask = (frame[::d, ::d] < p.jaw_core_threshold).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    order = sorted(range(1, n), key=lambda i: -stats[i, cv2.CC_STAT_AREA])[:2]
    if len(order) < 2 or stats[order[1], cv2.CC_STAT_AREA] < MIN_AREA_PX:
        raise VisionError("jaws not found")
    hd = mask.shape[0]
    h = frame.shape[0]
    total, weight = 0.0, 0.0
    for i in order:
        x, y, bw, bh, _ = stats[i]
        blob = labels[y:y + bh, x:x + bw] == i
        rows = np.arange(y, y + bh, dtype=np.float64)[:, None]
        count = blob.sum(axis=0)
        top = np.where(blob, rows, np.inf).min(axis=0)
        bottom = np.where(blob, rows, -np.inf).max(axis=0)
        # The bar's centre line from the columns that hold its whole width: where the image's
        # edge cuts the bar, a column's centre is off, and so would the blob's moments be.
        whole = (count > 0) & (top > 0) & (bottom < hd - 1)
        if whole.any():
            # ... and not where the bar's slanted end cuts it.
            whole &= count >= 0.8 * np.median(count[whole])
        if whole.sum() < 4:
            raise VisionError("jaws not found")
        cols = (np.arange(x, x + bw)[whole]) * d
        r0 = max(int(top[whole].min()) * d - 2 * d, 0)
        r1 = min(int(bottom[whole].max()) * d + 3 * d, h)
        # Full-resolution columns through the bar, each a window around its coarse rows.
        block = frame[r0:r1, cols].astype(np.float32)
        dark = np.where(block < bg - _AXIS_DARK, bg - block, 0.0)
        lo = (top[whole] * d - 2 * d - r0).astype(int)
        hi = ((bottom[whole] + 1) * d + 2 * d - r0).astype(int)
        r = np.arange(r1 - r0)[:, None]
        dark *= (r >= lo[None, :]) & (r < hi[None, :])
        centre = (dark * (r + r0)).sum(axis=0) / np.maximum(dark.sum(axis=0), 1e-9)
        slope = np.polyfit(cols.astype(np.float64), centre, 1)[0]
        total += cols.size * math.atan(slope)
        weight += cols.size
    return total / weight


class HeldAxis:
    """The gripper's rotation is held between frames: its angle is the mean of the angles measured
    in a camera's first ``p.axis_frames`` frames (all of them when 0), then held until the stage is
    commanded to turn (:meth:`forget`) or the camera changes (a new zoom: its pixels measure it better).

    The gripper does not turn unless commanded, so fitting every frame only repeats the work: the
    held mean differs from an every-frame mean by the fits' scatter over the frames not fitted."""

    def __init__(self, p: VisionConfig) -> None:
        self.p = p
        self.camera: Camera | None = None  # the camera the angles below were measured with
        self.angles: list[float] = []  # the gripper axis' angle in each fitted frame, rad

    def forget(self) -> None:
        """The stage was commanded to turn: fit the axis afresh from the next frame."""
        self.camera, self.angles = None, []

    def _angle(self, frame: np.ndarray) -> float:
        if self.p.axis_frames == 0 or len(self.angles) < self.p.axis_frames:
            self.angles.append(axis_angle(frame, self.p))
        return float(np.mean(self.angles))

    def view(self, frame: np.ndarray, camera: Camera) -> View:
        """The frame turned about the image centre so that the gripper axis runs along u.

        The canvas is larger by a fixed margin, so that view coordinates stay
        put from frame to frame; what lies outside the image reads as background.
        """
        if camera != self.camera:
            self.camera, self.angles = camera, []
        angle = self._angle(frame)
        if abs(angle) < _MIN_TURN:
            return View(frame, angle)
        h, w = frame.shape
        mu, mv = _turn_margins(w, h)
        m = cv2.getRotationMatrix2D(((w - 1) / 2.0, (h - 1) / 2.0), math.degrees(angle), 1.0)
        m[:, 2] += (mu, mv)
        turned = turn(frame, m, (w + 2 * mu, h + 2 * mv), background_level(frame))
        return View(turned, angle, m)
