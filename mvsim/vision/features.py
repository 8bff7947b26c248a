"""What the measurements return and share: grey levels, boxes, jaws, gap, the turned view, the vision's memory.

Pixels throughout; the image x axis (u) runs along the gripper axis, +v is world -y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from mvsim.schema import VisionConfig

MIN_AREA_PX = 12  # smallest blob (in decimated pixels) taken for a part
SHARP_BLUR_PX = 0.6  # px: an edge blurred less than this is taken as sharp (a pixel's own spread reads 0-0.4)


def clamp(x: np.ndarray, lo, hi) -> np.ndarray:
    """``np.clip(x, lo, hi)``, the same values, without its Python-level dispatch (~6 us a call;
    a frame's measurements clip some thirty small arrays)."""
    return np.minimum(np.maximum(x, lo), hi)


def blur_reach(blur_px: float) -> int:
    """Rows past a binarized edge that a Gaussian blur of ``blur_px`` (sigma, px) still darkens: 3 sigma."""
    return int(math.ceil(3.0 * blur_px)) if blur_px >= SHARP_BLUR_PX else 0


def background_level(frame: np.ndarray) -> float:
    """The background's grey level: the peak of a sparse sample's smoothed histogram in its
    brighter half (the background is the brightest part and most of any view)."""
    sample = frame[::11, ::11].ravel()
    hist = np.bincount(sample, minlength=256).astype(np.float32)
    hist = cv2.GaussianBlur(hist.reshape(1, -1), (0, 0), 2.0, borderType=cv2.BORDER_CONSTANT).ravel()
    lo = int(np.median(sample))
    return float(lo + int(np.argmax(hist[lo:])))


class VisionError(RuntimeError):
    """A part the measurement needs is not in the image."""


@dataclass(frozen=True)
class Levels:
    """Grey levels estimated from a frame."""

    background: float
    object: float
    jaw: float


@dataclass(frozen=True)
class Box:
    """Pixel box [u0, u1) x [v0, v1)."""

    u0: int
    v0: int
    u1: int
    v1: int

    def grow(self, px: int, shape: tuple[int, int]) -> "Box":
        h, w = shape
        return Box(max(self.u0 - px, 0), max(self.v0 - px, 0), min(self.u1 + px, w), min(self.v1 + px, h))


@dataclass(frozen=True)
class Jaws:
    """The two jaw bars: ``upper`` is the +y (left) jaw. Pixels, sub-pixel."""

    front_u: float  # mean front edge (tips' ends) along u
    upper_v: float  # centre line of the upper jaw's tip
    lower_v: float
    upper_box: Box
    lower_box: Box
    level: float  # the jaws' grey level

    def tips_centre(self, tip_px: float) -> tuple[float, float]:
        return (self.front_u - tip_px / 2.0, 0.5 * (self.upper_v + self.lower_v))


@dataclass(frozen=True)
class Gap:
    """Result of a gap measurement in the tip region, px."""

    gap: float  # between the jaws' inner faces
    upper_width: float
    lower_width: float
    contact: tuple[bool, bool]  # upper, lower jaw touching the object
    faces: tuple[float, float] = (math.nan, math.nan)  # rows of the upper and lower inner faces (center_point)
    roi: "Box | None" = None  # the tip region the gap was measured in


def hist_level(hist: np.ndarray, lo: int, hi: int, default: float, reach: int = 8) -> float:
    """A part's grey level from the histogram's bins lo..hi-1: the mean within ``reach`` levels of
    their median, so not rounded to a whole level (a noisy sensor's levels fall between)."""
    m = hist_median(hist, lo, hi, default)
    a, b = max(int(m) - reach, lo), min(int(m) + reach + 1, hi)
    part = hist[a:b]
    total = float(part.sum())
    return default if total == 0 else float(part @ np.arange(a, b)) / total


def hist_median(hist: np.ndarray, lo: int, hi: int, default: float) -> float:
    """Median grey level of the histogram's bins lo..hi-1."""
    part = hist[lo:hi]
    total = int(part.sum())
    if total == 0:
        return default
    return float(lo + int(np.searchsorted(np.cumsum(part), (total + 1) / 2.0)))


@dataclass(frozen=True)
class View:
    """A frame made ready for measuring: light corrected and turned so that the gripper axis runs along u.

    ``matrix`` (2 x 3) maps image pixels to view pixels; None when the view is the image.
    """

    frame: np.ndarray
    angle: float  # rad, the gripper axis in the image, from +u towards +v
    matrix: np.ndarray | None = None

    def to_view(self, u: float, v: float) -> tuple[float, float]:
        """View pixel of image pixel (u, v)."""
        if self.matrix is None:
            return (u, v)
        p = self.matrix[:, :2] @ np.array([u, v]) + self.matrix[:, 2]
        return (float(p[0]), float(p[1]))

    def to_image(self, u: float, v: float) -> tuple[float, float]:
        """Image pixel of view pixel (u, v)."""
        if self.matrix is None:
            return (u, v)
        a = self.matrix[:, :2]
        p = np.linalg.solve(a, np.array([u, v]) - self.matrix[:, 2])
        return (float(p[0]), float(p[1]))


@dataclass
class Memory:
    """What the vision keeps from frame to frame of one camera setup."""

    widths: tuple[float, float] | None = None  # jaw widths, px, measured once (center_point)
    widths_scale: float | None = None  # m per px of the camera they were measured in
    last_jaws: tuple[Box, Box] | None = None  # coarse jaw boxes of the previous frame
    last_object: Box | None = None  # the object's coarse box in the previous frame
    last_window: tuple | None = None  # ((window, its sampled pixels), the box found in it) of the last object tracked
    last_sums: tuple | None = None  # ((box, its pixels), their grey sums) of the object's last box (positions.grey_sums)
    blur_px: float = 0.0  # the blur last measured at a jaw's outer edge, Gaussian sigma, px


def levels(frame: np.ndarray, p: VisionConfig) -> Levels:
    """Background, object and jaw grey levels: medians of their grey ranges in a sparse sample."""
    hist = np.bincount(frame[::11, ::11].ravel(), minlength=256)
    return Levels(
        hist_level(hist, p.object_threshold, 256, 255.0),
        hist_level(hist, p.plunger_threshold, p.object_threshold, float(p.object_threshold)),
        hist_level(hist, 0, p.jaw_core_threshold, 0.0),
    )


def blobs(mask: np.ndarray, d: int) -> list[tuple[int, Box]]:
    """(area, box at full resolution) of the connected parts of a mask decimated by ``d``."""
    n, _, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    out = []
    for i in range(1, n):
        x, y, w, h, area = stats[i]
        if area >= MIN_AREA_PX:
            out.append((int(area), Box(x * d, y * d, (x + w) * d, (y + h) * d)))
    return sorted(out, key=lambda a: -a[0])
