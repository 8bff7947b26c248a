"""Vision: frames in, measurements out (paper Sec. 3.2-3.5, Fig. 8, 11).

Everything here sees only a mono8 frame, the camera model (intrinsics and
pose, the camera's calibration) and the gripper's design dimensions. The
image x axis (u) runs along the gripper axis; +v is world -y.

Two kinds of feature:

- positions (object centre, tips' centre, object length) from the pixels'
  coverage, c = (background - I) / (background - level), which resolves
  sub-pixel positions of anti-aliased edges;
- the gap between the jaws (force control) from the cropped, median-filtered
  and binarized tip region, by one of two methods (``GapMethod``):
  ``center_point`` (Fig. 11) takes each jaw's centre line and subtracts the
  jaws' widths measured once before force control; ``find_peaks`` takes the
  peaks of the binarized profile's derivative at the jaws' inner edges. Both
  average over the tip's columns, so slanted edges resolve below a pixel; for
  edges along the pixel grid, the centre of a binarized edge pair steps by
  half a pixel and an edge by a whole one, which is why the centre-point
  method has twice the resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import GapMethod, GripperConfig, VisionConfig

_MIN_AREA_PX = 12  # smallest blob (in decimated pixels) taken for a part
_TRACK_MARGIN_PX = 64  # how far a jaw may move between frames and still be tracked
# Below this the frame is not turned: over a 200 px tip region the slant stays under 0.1 px, and
# the gap is a mean over the tip's columns, which a slant common to both jaws does not bias.
_MIN_TURN = 5e-4  # rad
FLAT_FIELD_FRAMES = 4  # empty-view frames averaged for the flat field
_SHARP_BLUR_PX = 0.6  # px: an edge blurred less than this is taken as sharp (a pixel's own spread reads 0-0.4)
_CLEARANCE_SMOOTH_PX = 0.6  # px, smoothing across the jaw edges before their profiles are compared
_MAX_TURN = 0.35  # rad: the largest gripper angle a turned view has room for
_AXIS_DARK = 30.0  # grey levels below the background that count as a jaw's darkness
_OBJECT_MARGIN_PX = 8  # px more around the object box: room for a blurred edge
_PLATEAU_PX = 4  # px at the start of the front window that lie inside the bar
_FRONT_TAIL_PX = 6  # px past a jaw's front edge that its coverage is summed over (a 2 px blur's tail)
_FLAT_DEGREE = 4  # the backlight varies over hundreds of pixels: a smooth surface of this degree holds it
_FLAT_STEP_PX = 8  # the flat frames' pixels it is fitted to: every n-th in each direction
_FLAT_ROWS = 64  # rows of the flat field's surface evaluated at once
_EXPOSURE_TOLERANCE = 0.02  # relative change of the background level that is corrected


def _smooth_surface(img: np.ndarray) -> np.ndarray:
    """The least-squares polynomial surface of degree _FLAT_DEGREE through an image: its smooth part,
    without the pixels' noise (and without the edge effects of a smoothing filter)."""
    h, w = img.shape
    v, u = np.mgrid[0:h:_FLAT_STEP_PX, 0:w:_FLAT_STEP_PX]

    def basis(uu: np.ndarray, vv: np.ndarray) -> np.ndarray:
        x, y = uu / max(w - 1, 1) * 2 - 1, vv / max(h - 1, 1) * 2 - 1
        return np.stack([x**i * y**j for i in range(_FLAT_DEGREE + 1) for j in range(_FLAT_DEGREE + 1 - i)], axis=-1)

    a = basis(u, v)
    coef, *_ = np.linalg.lstsq(a.reshape(-1, a.shape[-1]), img[::_FLAT_STEP_PX, ::_FLAT_STEP_PX].ravel(), rcond=None)
    coef = coef.astype(np.float32)
    out = np.empty((h, w), dtype=np.float32)
    uu = np.arange(w, dtype=np.float32)[None, :]
    # A block of rows at a time: the whole frame's basis took 150 MB, and the values are the same.
    for r0 in range(0, h, _FLAT_ROWS):
        vv = np.arange(r0, min(h, r0 + _FLAT_ROWS), dtype=np.float32)[:, None]
        out[r0 : r0 + _FLAT_ROWS] = basis(*np.broadcast_arrays(uu, vv)) @ coef
    return out


def _blur_reach(blur_px: float) -> int:
    """Rows past a binarized edge that a Gaussian blur of ``blur_px`` (sigma, px) still darkens: 3 sigma."""
    return int(math.ceil(3.0 * blur_px)) if blur_px >= _SHARP_BLUR_PX else 0


def _turn_margins(w: int, h: int) -> tuple[int, int]:
    """Margins (u, v), px, that hold a w x h image turned by up to _MAX_TURN about its centre."""
    c, s = math.cos(_MAX_TURN), math.sin(_MAX_TURN)
    return (int(math.ceil((w * c + h * s - w) / 2.0)) + 2, int(math.ceil((w * s + h * c - h) / 2.0)) + 2)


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


def _edge_peak(img: np.ndarray, row: np.ndarray, sign: int) -> np.ndarray:
    """Sub-pixel row of the inner edge next to ``row`` in each column: the peak of the
    vertical derivative (``sign`` +1: dark above, light below), refined by a parabola."""
    d = np.diff(img, axis=0) * sign  # d[i] lies between rows i and i + 1
    cols = np.arange(img.shape[1])
    n = d.shape[0]
    # Search the derivative around the binarized edge for its peak.
    start = np.clip(row - 2 if sign > 0 else row - 3, 0, n - 5) if sign > 0 else np.clip(row - 3, 0, n - 5)
    window = np.stack([d[start + k, cols] for k in range(5)])
    k = window.argmax(axis=0)
    k = np.clip(k, 1, 3)
    y0, y1, y2 = window[k - 1, cols], window[k, cols], window[k + 1, cols]
    denom = y0 - 2 * y1 + y2
    offset = np.where(np.abs(denom) > 1e-9, 0.5 * (y0 - y2) / np.where(np.abs(denom) > 1e-9, denom, 1.0), 0.0)
    return start + k + np.clip(offset, -0.5, 0.5) + 0.5


def _hist_level(hist: np.ndarray, lo: int, hi: int, default: float, reach: int = 8) -> float:
    """A part's grey level from the histogram's bins lo..hi-1: the mean within ``reach`` levels of
    their median, so not rounded to a whole level (a noisy sensor's levels fall between)."""
    m = _hist_median(hist, lo, hi, default)
    a, b = max(int(m) - reach, lo), min(int(m) + reach + 1, hi)
    part = hist[a:b]
    total = float(part.sum())
    return default if total == 0 else float(part @ np.arange(a, b)) / total


def _hist_median(hist: np.ndarray, lo: int, hi: int, default: float) -> float:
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


class Vision:
    """Measurements on frames of one camera setup.

    Parameters
    ----------
    params : VisionConfig
        Thresholds, filter and gap method.
    gripper : GripperConfig
        The gripper's design dimensions (tip length, jaw width).
    """

    def __init__(self, params: VisionConfig, gripper: GripperConfig):
        self.p = params
        self.tip_length = gripper.tip_length  # m
        self.jaw_width = gripper.jaw_width  # m
        self.widths: tuple[float, float] | None = None  # jaw widths, px, measured once (center_point)
        self._widths_scale: float | None = None  # m per px of the camera they were measured in
        self._last_jaws: tuple[Box, Box] | None = None  # coarse jaw boxes of the previous frame
        self.blur_px = 0.0  # the blur last measured at a jaw's outer edge, Gaussian sigma, px
        self._axis_camera: Camera | None = None  # the camera the angles below were measured with
        self._angles: list[float] = []  # the gripper axis' angle in each of its frames, rad
        self._flat_gain: np.ndarray | None = None  # per-pixel gain that makes the backlight uniform
        self._background: float | None = None  # the background's level in the flat field

    # -- the view: light and orientation ---------------------------------------------------
    def set_flat_field(self, frames: list[np.ndarray]) -> None:
        """Calibrate the backlight from frames of the empty view (no parts), as a flat-field correction.

        A uniform backlight (within one grey level) needs no correction.
        """
        mean = np.mean(np.stack([f.astype(np.float32) for f in frames]), axis=0)
        if float(mean.max() - mean.min()) > 1.0:
            mean = _smooth_surface(mean)
        level = float(mean.mean())
        self._flat_gain = None if float(mean.max() - mean.min()) <= 1.0 else (level / np.maximum(mean, 1.0)).astype(np.float32)
        self._background = background_level(frames[0]) if self._flat_gain is None else level

    def observe(self, frame: np.ndarray, camera: Camera) -> View:
        """The frame made ready for measuring: light corrected (:meth:`correct_light`), then
        turned into the gripper's frame.

        Parameters
        ----------
        frame : numpy.ndarray
            Mono8 image (h, w).
        camera : Camera
            The camera it was taken with.

        Returns
        -------
        View
            The frame, the gripper axis' angle (rad) and the image-to-view map.

        The gripper's rotation is held, so its angle is the mean of the angles
        measured in every frame of this camera (a new zoom starts afresh: its
        pixels measure it better). The frame is turned about the image centre
        onto a canvas larger by a fixed margin, so that view coordinates stay
        put from frame to frame; what lies outside the image reads as background.
        """
        out = self.correct_light(frame)
        if camera != self._axis_camera:
            self._axis_camera, self._angles = camera, []
        self._angles.append(self.axis(out))
        angle = float(np.mean(self._angles))
        if abs(angle) < _MIN_TURN:
            return View(out, angle)
        h, w = out.shape
        mu, mv = _turn_margins(w, h)
        m = cv2.getRotationMatrix2D(((w - 1) / 2.0, (h - 1) / 2.0), math.degrees(angle), 1.0)
        m[:, 2] += (mu, mv)
        turned = cv2.warpAffine(out, m, (w + 2 * mu, h + 2 * mv), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=background_level(out))
        return View(turned, angle, m)

    def correct_light(self, frame: np.ndarray) -> np.ndarray:
        """The frame with the backlight made uniform by the flat field and its exposure brought back
        to the flat field's (the background's level)."""
        out = frame
        if self._flat_gain is not None:
            out = cv2.convertScaleAbs(out.astype(np.float32) * self._flat_gain)
        if self._background is not None:
            level = background_level(out)
            if level > 0 and abs(level / self._background - 1.0) > _EXPOSURE_TOLERANCE:
                out = cv2.convertScaleAbs(out, alpha=self._background / level)
        return out

    def axis(self, frame: np.ndarray) -> float:
        """The gripper axis' angle in a frame, rad (from +u towards +v).

        The jaw bars are found in the decimated frame; in each column that
        holds a bar's whole width the bar's centre is the darkness-weighted
        mean row at full resolution, and a line through them gives its slope.
        The angle is the two bars' mean, weighted by their columns.
        """
        d = self.p.decimation
        bg = background_level(frame)
        mask = (frame[::d, ::d] < self.p.jaw_core_threshold).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        order = sorted(range(1, n), key=lambda i: -stats[i, cv2.CC_STAT_AREA])[:2]
        if len(order) < 2 or stats[order[1], cv2.CC_STAT_AREA] < _MIN_AREA_PX:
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

    # -- grey levels and blobs --------------------------------------------------------------
    def levels(self, frame: np.ndarray) -> Levels:
        """Background, object and jaw grey levels: medians of their grey ranges in a sparse sample."""
        hist = np.bincount(frame[::11, ::11].ravel(), minlength=256)
        p = self.p
        return Levels(
            _hist_level(hist, p.object_threshold, 256, 255.0),
            _hist_level(hist, p.plunger_threshold, p.object_threshold, float(p.object_threshold)),
            _hist_level(hist, 0, p.jaw_core_threshold, 0.0),
        )

    def _blobs(self, mask: np.ndarray) -> list[tuple[int, Box]]:
        """(area, box at full resolution) of the connected parts of a decimated mask."""
        d = self.p.decimation
        n, _, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        out = []
        for i in range(1, n):
            x, y, w, h, area = stats[i]
            if area >= _MIN_AREA_PX:
                out.append((int(area), Box(x * d, y * d, (x + w) * d, (y + h) * d)))
        return sorted(out, key=lambda a: -a[0])

    def find_object(self, frame: np.ndarray) -> Box:
        """Box of the object: the largest blob of object grey."""
        d = self.p.decimation
        sub = frame[::d, ::d]
        mask = (sub >= self.p.plunger_threshold) & (sub < self.p.object_threshold)
        # Opening drops the thin anti-aliased rims of the dark parts, whose greys pass for the object's.
        mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
        blobs = self._blobs(mask)
        if not blobs:
            raise VisionError("object not found")
        # The coarse box can miss up to a decimated pixel, and the opening one more, on each side.
        return blobs[0][1].grow(3 * d + _OBJECT_MARGIN_PX, frame.shape)

    def _object_weights(self, frame: np.ndarray, box: Box, lv: Levels) -> np.ndarray:
        roi = frame[box.v0:box.v1, box.u0:box.u1].astype(np.float32)
        # Clipped only far outside [0, 1]: clipping at 0 would turn the background's noise into a
        # positive weight that pulls the centroid towards the box's centre.
        w = np.clip((lv.background - roi) / max(lv.background - lv.object, 1.0), -1.0, 2.0)
        dark = (roi < self.p.plunger_threshold).astype(np.uint8)
        if dark.any():
            # Leave out the dark parts and their anti-aliased rims.
            w[cv2.dilate(dark, np.ones((5, 5), np.uint8)) > 0] = 0.0
        return w

    def _locate(self, frame: np.ndarray, lv: Levels) -> tuple[Box, float, float, float]:
        """The object's box, the sub-pixel centroid (u, v) of its coverage and its area, px^2."""
        box = self.find_object(frame)
        w = self._object_weights(frame, box, lv)
        cols, rows = w.sum(axis=0), w.sum(axis=1)
        total = float(cols.sum())
        if total <= 0:
            raise VisionError("object not found")
        u = float(cols @ np.arange(box.u0, box.u1)) / total
        v = float(rows @ np.arange(box.v0, box.v1)) / total
        return box, u, v, total

    def object_centre(self, frame: np.ndarray, lv: Levels | None = None) -> tuple[float, float, float]:
        """Sub-pixel (u, v) of the object, the centroid of its coverage, and its area, px^2."""
        _, u, v, area = self._locate(frame, lv or self.levels(frame))
        return (u, v, area)

    def object_length(self, frame: np.ndarray, lv: Levels | None = None) -> float:
        """The object's extent along v (the squeeze axis) through its centre, px (see :meth:`object_ends`)."""
        top, bottom = self.object_ends(frame, lv)
        return bottom - top

    def object_ends(self, frame: np.ndarray, lv: Levels | None = None) -> tuple[float, float]:
        """The rows of the object's two ends along v (the squeeze axis) through its centre, px.

        Crop to the object, median-filter and binarize it to find its run in
        the centre column; then place each end to a fraction of a pixel from the
        raw coverage of the 7 pixels around it (unclipped, so noise averages out),
        averaged over the centre column and sqrt(R) on each side (R: half the
        run, px), less the sag R - sqrt(R^2 - du^2) of a round end there (at
        most 0.5 px): the noise of 2 sqrt(R) + 1 columns averages out. (A
        parabola fitted to the ends instead was biased 0.2 px by the drawn
        outline's polygon facets.)
        """
        lv = lv or self.levels(frame)
        box, u, v, _ = self._locate(frame, lv)
        crop = np.ascontiguousarray(frame[box.v0:box.v1, box.u0:box.u1])
        if self.p.filter_size > 1:
            crop = cv2.medianBlur(crop, self.p.filter_size)
        col = int(round(u)) - box.u0
        row = int(round(v)) - box.v0
        inside = (crop[:, col] >= self.p.plunger_threshold) & (crop[:, col] < self.p.object_threshold)
        if not inside[row]:
            raise VisionError("object centre not inside the object")
        outside = np.nonzero(~inside)[0]
        above, below = outside[outside < row], outside[outside > row]
        if above.size == 0 or below.size == 0:
            raise VisionError("object touches the crop's edge")
        a, b = int(above[-1]) + 1, int(below[0]) - 1  # first and last object row
        # The ends from the unfiltered pixels: a median filter bends the edge of a curved outline.
        r = max(b - a, 0) / 2.0
        du = np.arange(-int(math.sqrt(r)), int(math.sqrt(r)) + 1)
        sag = r - np.sqrt(np.maximum(r * r - du * du, 0.0))
        cols = box.u0 + col + du
        if cols[0] < 0 or cols[-1] >= frame.shape[1]:
            raise VisionError("object too close to the view's edge")
        raw = (lv.background - frame[box.v0:box.v1, cols].astype(np.float64)) / max(lv.background - lv.object, 1.0)
        # The window holds a blurred edge's whole transition and the sag: 3 px, and 2.5 sigma of the
        # blur last measured at the jaws' edges.
        k = 3 + (int(math.ceil(2.5 * self.blur_px)) if self.blur_px >= _SHARP_BLUR_PX else 0)
        if a - k < 0 or b + k >= raw.shape[0]:
            raise VisionError("object too close to the crop's edge")
        top = a + k + 0.5 - (raw[a - k : a + k + 1].sum(axis=0) + sag).mean()
        bottom = b - k - 0.5 + (raw[b - k : b + k + 1].sum(axis=0) + sag).mean()
        return float(box.v0 + top), float(box.v0 + bottom)

    def object_length_threshold(self, frame: np.ndarray) -> float:
        """The original generation's length: the whole raw frame thresholded, no crop or filter,
        the object's run through the centre in the centre column, whole pixels."""
        u, v, _ = self.object_centre(frame)
        col = frame[:, int(round(u))]
        inside = (col >= self.p.plunger_threshold) & (col < self.p.object_threshold)
        row = int(round(v))
        outside = np.nonzero(~inside)[0]
        above, below = outside[outside < row], outside[outside > row]
        if not inside[row] or above.size == 0 or below.size == 0:
            raise VisionError("object not found in its centre column")
        return float(below[0] - above[-1] - 1)

    # -- jaws -------------------------------------------------------------------------------
    def _track(self, frame: np.ndarray, box: Box) -> Box | None:
        """The jaw-core pixels' box near where a jaw was last frame, or None if it left the window."""
        d = self.p.decimation
        win = box.grow(_TRACK_MARGIN_PX, frame.shape)
        sub = frame[win.v0:win.v1:d, win.u0:win.u1:d] < self.p.jaw_core_threshold
        rows = np.nonzero(sub.any(axis=1))[0]
        cols = np.nonzero(sub.any(axis=0))[0]
        if rows.size == 0 or cols.size == 0:
            return None
        found = Box(win.u0 + int(cols[0]) * d, win.v0 + int(rows[0]) * d, win.u0 + (int(cols[-1]) + 1) * d, win.v0 + (int(rows[-1]) + 1) * d)
        h, w = frame.shape
        # Touching the window's edge (not the image's) means it may extend beyond: search afresh.
        for inner, outer, limit in ((found.u0, win.u0, 0), (found.v0, win.v0, 0)):
            if inner - outer < d and outer > limit:
                return None
        for inner, outer, limit in ((found.u1, win.u1, w), (found.v1, win.v1, h)):
            if outer - inner < d and outer < limit:
                return None
        return found

    def find_jaws(self, frame: np.ndarray, lv: Levels | None = None, camera: Camera | None = None) -> Jaws:
        """The two jaw bars, their front (the tips' ends) and centre lines, sub-pixel.

        The centre lines are taken over the tips' columns (their length from the
        gripper's design through ``camera``; without it, the last 48 px). The
        bars are looked for next to where they were in the previous frame
        first, and in the whole (decimated) frame when that fails.
        """
        lv = lv or self.levels(frame)
        d = self.p.decimation
        tracked = [self._track(frame, box) for box in self._last_jaws] if self._last_jaws else []
        if len(tracked) == 2 and all(tracked) and tracked[0].v1 <= tracked[1].v0:
            upper, lower = tracked
        else:
            sub = frame[::d, ::d]
            blobs = self._blobs(sub < self.p.jaw_core_threshold)
            if len(blobs) < 2:
                raise VisionError("jaws not found")
            a, b = blobs[0][1], blobs[1][1]
            upper, lower = (a, b) if a.v0 < b.v0 else (b, a)
        self._last_jaws = (upper, lower)
        grow = 3 * d
        # The jaws' own grey, from their core pixels (a sparse frame sample can miss thin bars).
        core = frame[upper.v0:upper.v1, max(upper.u1 - 4 * grow, upper.u0):upper.u1]
        level = _hist_level(np.bincount(core.ravel(), minlength=256), 0, self.p.jaw_core_threshold, lv.jaw)
        span = max(lv.background - level, 1.0)
        tip_px = 4.0 * grow if camera is None else self.tip_length / camera.position_resolution
        fronts, boxes = [], []
        for box in (upper, lower):
            box = box.grow(grow, frame.shape)
            boxes.append(box)
            # Front edge: near the coarse box's end only, from the rows' coverage.
            u0 = max(box.u1 - 3 * grow, box.u0)
            # Unclipped: clipping would turn the background's noise into a bias of the summed length.
            cover = (lv.background - frame[box.v0:box.v1, u0:box.u1].astype(np.float32)) / span
            rows = np.nonzero(cover[:, 0] > 0.8)[0]
            if rows.size < 3:
                raise VisionError("jaw too thin to measure")
            prof = cover[rows[1:-1]].mean(axis=0)
            # In a bar a few pixels wide a blur lowers the core rows' coverage even inside it: count
            # the length against the bar's own plateau, measured where the window starts.
            plateau = float(prof[:_PLATEAU_PX].mean())
            if plateau < 0.8:
                raise VisionError("jaw front not found")
            prof = prof / plateau
            # The window ends a few px past the edge, before any part lying ahead of the tip.
            below = np.nonzero(prof < 0.5)[0]
            end = min(int(below[0]) + _FRONT_TAIL_PX, prof.size) if below.size else prof.size
            if prof[0] < 0.9 or prof[end - 1] > 0.1:
                raise VisionError("jaw front not found")
            # The window starts inside the bar and ends past its front: the covered length
            # is the sum of the column coverage (noise averages out).
            fronts.append(u0 - 0.5 + float(prof[:end].sum()))
        front_u = float(np.mean(fronts))
        vs = []
        for box in boxes:
            # Centre line over the tip's columns, from the column coverage.
            c0 = max(int(front_u - 0.8 * tip_px), box.u0)
            c1 = max(int(front_u) - 2, c0 + 1)
            block = np.clip((lv.background - frame[box.v0:box.v1, c0:c1].astype(np.float32)) / span, 0.0, 1.0)  # clipped: weights
            v = np.arange(box.v0, box.v1, dtype=np.float64)
            vs.append(float(((v @ block) / np.maximum(block.sum(axis=0), 1e-9)).mean()))
        return Jaws(front_u, vs[0], vs[1], boxes[0], boxes[1], level)

    def tip_region(self, frame: np.ndarray, camera: Camera, jaws: Jaws) -> Box:
        """The cropped tip region: whole jaws across, the tips' columns along."""
        tip_px = self.tip_length / camera.position_resolution
        margin = max(2, int(0.1 * tip_px))
        u1 = int(math.floor(jaws.front_u)) - margin
        u0 = int(math.ceil(jaws.front_u - tip_px)) + margin
        if u1 - u0 < 3:
            raise VisionError("tips too short in the image")
        v0 = max(jaws.upper_box.v0 - 3, 0)
        v1 = min(jaws.lower_box.v1 + 3, frame.shape[0])
        return Box(max(u0, 0), v0, min(u1, frame.shape[1]), v1)

    def _jaw_band(self, band: np.ndarray, centre: int, background: float, level: float, object_level: float, known_width: float | None) -> dict[str, np.ndarray]:
        """Per column of a band whose jaw lies on top and whose inner side faces down.

        Rows are local to the band; ``centre`` is the jaw's centre row. Returns
        the outer edge (from the coverage, exact against the background), the
        last binarized jaw row, the width, the derivative-peak inner edge and
        whether the object touches the inner face (see :meth:`_clearance`).
        """
        raw = band.astype(np.float32)
        if self.p.filter_size > 1:
            band = cv2.medianBlur(np.ascontiguousarray(band), self.p.filter_size)
        img = band.astype(np.float32)
        jaw = img[centre:] < self.p.jaw_threshold
        if not jaw[0].all():
            raise VisionError("a jaw is missing from the tip region")
        last = centre + jaw.argmin(axis=0) - 1  # last jaw row below the centre line
        n = img.shape[0]
        if np.any(last + 3 >= n):
            raise VisionError("jaw inner edge outside the tip region")
        cover = np.clip((background - img) / max(background - level, 1.0), 0.0, 1.0)
        outer = centre + 0.5 - cover[: centre + 1].sum(axis=0)
        # The blur, measured on every frame (the object's length, measured right after the widths, needs it).
        blur = self.blur_px = self._edge_blur(raw, outer, background, level)
        # A blurred face's coverage reaches ~3 sigma past the binarized rows: cutting it there made the
        # widths 0.2 px short per jaw at 2.5 px of blur, and the gap as much too long.
        reach = 2 + _blur_reach(blur)
        rows = np.arange(n)[:, None]
        inner = (rows > centre) & (rows <= np.minimum(last + reach, n - 1)[None, :])
        width = (cover * inner).sum(axis=0) + (centre + 0.5 - outer)
        if known_width is not None:
            if blur < _SHARP_BLUR_PX:
                # Sharp edges: each pixel's jaw share is known from the face, the rest splits into
                # background and object by its grey level.
                contact = self._sharp_clearance(raw, outer + known_width, background, level, object_level) <= self.p.contact_clearance_px
            else:
                # Blurred edges: the jaw's own blur is taken out by its mirror image at the outer edge.
                # A blurred object's darkness also spreads under the jaw: in contact the window past
                # the face still misses sigma / sqrt(2 pi) of it (sigma: the edge's blur and the smoothing).
                clearance = self._clearance(raw, outer, outer + known_width, background, object_level)
                sigma = math.hypot(blur, _CLEARANCE_SMOOTH_PX)
                contact = clearance <= self.p.contact_clearance_px + sigma / math.sqrt(2.0 * math.pi)
        else:
            # Before the jaws' widths are known: object-grey right below the binarized jaw.
            bg = band >= self.p.object_threshold
            cols = np.arange(band.shape[1])
            contact = bool(np.any(~bg[last + 1, cols] & ~bg[last + 2, cols]))
        return {"outer": outer, "last": last, "width": width, "edge": _edge_peak(img, last, +1), "contact": contact}

    @staticmethod
    def _sharp_clearance(raw: np.ndarray, face: np.ndarray, background: float, jaw: float, obj: float, rows: int = 4, columns: int = 5) -> float:
        """Background between a sharp jaw's inner face and the object, px: the mean of the ``columns`` smallest.

        Per column, the rows from the one holding the face (sub-pixel, from
        the outer edge and the jaw's known width) downwards: each pixel's jaw
        share follows from the face, and its grey level splits the rest into
        background and object, so what is left is the background share. Summed
        over ``rows`` rows it is the free gap in px (at most ``rows``); the
        apex, where the object comes nearest, has the smallest.
        """
        n = raw.shape[0]
        r0 = np.floor(face + 0.5).astype(int)
        span = max(background - obj, 1.0)
        total = np.zeros(raw.shape[1], dtype=np.float64)
        cols = np.arange(raw.shape[1])
        for k in range(rows):
            r = np.minimum(r0 + k, n - 1)
            a = np.clip(face - (r - 0.5), 0.0, 1.0)
            grey = raw[r, cols]
            total += np.clip((grey - a * jaw - (1.0 - a) * obj) / span, 0.0, 1.0 - a)
        return float(np.sort(total)[:columns].mean())

    @staticmethod
    def _edge_blur(raw: np.ndarray, outer: np.ndarray, background: float, level: float, reach: int = 8) -> float:
        """The blur at the jaw's outer edge, a Gaussian sigma, px: from the spread of the derivative
        of the column-averaged coverage profile, less a pixel's own 1/12 px^2."""
        r = int(round(float(np.mean(outer))))
        lo, hi = max(r - reach, 0), min(r + reach + 1, raw.shape[0])
        prof = ((background - raw[lo:hi]) / max(background - level, 1.0)).mean(axis=1)
        d = np.clip(np.diff(prof), 0.0, None)
        if d.sum() <= 0:
            return 0.0
        x = np.arange(d.size) + 0.5
        mean = float((d * x).sum() / d.sum())
        var = float((d * (x - mean) ** 2).sum() / d.sum())
        return math.sqrt(max(var - 1.0 / 12.0, 0.0))

    @staticmethod
    def _clearance(raw: np.ndarray, outer: np.ndarray, face: np.ndarray, background: float, obj: float, rows: int = 10, columns: int = 21) -> float:
        """Background between the jaw's inner face and the object, px, at the object's apex.

        Per column, the grey profile from the inner face inwards is compared
        with the mirror image of the profile from the outer edge outwards,
        which faces the background: a free face's two sides look alike
        whatever the blur, so what the inner side lacks over ``rows`` rows is
        the object's coverage there, (rows - clearance) x (background - object).
        The clearance is the mean over the ``columns`` columns where it is
        smallest in a running mean (the apex, where the object comes nearest;
        the object's curvature changes it by < 0.25 px over them), so pixel
        noise averages out.
        """
        # A slight smoothing across the edges first: a sharp edge's pixel does not hold the scene's
        # grey at every point of it, a smooth profile nearly does, so window sums start at the edge.
        raw = cv2.GaussianBlur(raw, (1, 0), sigmaX=0.0, sigmaY=_CLEARANCE_SMOOTH_PX)
        n = raw.shape[0]
        cols = np.arange(raw.shape[1])
        k = np.arange(rows, dtype=np.float64)[:, None] + 0.5

        def sample(pos: np.ndarray) -> np.ndarray:
            # Linear interpolation along each column at sub-pixel rows ``pos`` (rows x columns).
            pos = np.clip(pos, 0.0, n - 1.0)
            i = np.minimum(np.floor(pos).astype(int), n - 2)
            f = pos - i
            return raw[i, cols] * (1.0 - f) + raw[i + 1, cols] * f

        # Pixel centres sit at integer rows: the pixel-sized steps out of an edge at e are at e +/- k.
        inner = sample(face[None, :] + k)
        free = sample(outer[None, :] - k)
        missing = np.clip((free - inner).sum(axis=0) / max(background - obj, 1.0), 0.0, rows)
        clearance = rows - missing
        w = min(columns, clearance.size)
        run = np.convolve(clearance, np.ones(w) / w, mode="valid")
        return float(run.min())

    def gap(self, frame: np.ndarray, camera: Camera, jaws: Jaws | None = None, lv: Levels | None = None) -> Gap:
        """Gap between the jaws' inner faces by the configured method, px.

        Each jaw is processed in its own band of the tip's columns; the lower
        band is flipped so that both read as a jaw on top facing down.
        """
        lv = lv or self.levels(frame)
        jaws = jaws or self.find_jaws(frame, lv, camera)
        box = self.tip_region(frame, camera, jaws)
        cols = slice(box.u0, box.u1)
        h = frame.shape[0]
        # The bands reach past the blurred outer edges (by the blur last measured), so the coverage sums see all of them.
        m = _blur_reach(self.blur_px)
        u0, u1 = max(jaws.upper_box.v0 - 3 - m, 0), min(jaws.upper_box.v1 + 8 + m, h)
        l0, l1 = max(jaws.lower_box.v0 - 8 - m, 0), min(jaws.lower_box.v1 + 3 + m, h)
        widths = self._widths_for(camera)
        known = widths if widths is not None and min(widths) > 0 else (None, None)
        up = self._jaw_band(frame[u0:u1, cols], int(round(jaws.upper_v)) - u0, lv.background, jaws.level, lv.object, known[0])
        flipped = frame[l0:l1, cols][::-1]
        low = self._jaw_band(flipped, (l1 - 1) - int(round(jaws.lower_v)), lv.background, jaws.level, lv.object, known[1])
        top = l1 - 1  # a flipped band's local coordinate y is absolute row top - y
        outer1, outer2 = up["outer"] + u0, top - low["outer"]
        if self.p.gap_method is GapMethod.center_point:
            if widths is None:
                raise VisionError("jaw widths not measured yet")
            w1, w2 = widths
            faces = (float((outer1 + w1).mean()), float((outer2 - w2).mean()))
            g = faces[1] - faces[0]
        else:
            faces = (float((up["edge"] + u0).mean()), float((top - low["edge"]).mean()))
            g = faces[1] - faces[0]
        return Gap(
            gap=g,
            upper_width=float(up["width"].mean()),
            lower_width=float(low["width"].mean()),
            contact=(up["contact"], low["contact"]),
            faces=faces,
            roi=box,
        )

    def measure_widths(self, frame: np.ndarray, camera: Camera, jaws: Jaws | None = None) -> tuple[float, float]:
        """Measure and keep the binarized jaws' widths (the paper's tip length), px."""
        saved = self.widths
        self.widths = (0.0, 0.0)
        try:
            g = self.gap(frame, camera, jaws)
        finally:
            self.widths = saved
        self.widths = (g.upper_width, g.lower_width)
        self._widths_scale = camera.position_resolution
        return self.widths

    def _widths_for(self, camera: Camera) -> tuple[float, float] | None:
        """The jaws' widths in this camera's px: a frame may come from another zoom than the one they were measured in."""
        if self.widths is None or self._widths_scale is None:
            return self.widths
        k = self._widths_scale / camera.position_resolution
        return (self.widths[0] * k, self.widths[1] * k)

    def object_touches_jaws(self, frame: np.ndarray, jaws: Jaws) -> bool:
        """Whether object-grey pixels lie within 2 px of either jaw (no background between)."""
        # The jaw's own rim, anti-aliased and blurred, is object-grey too: look past a ring of it,
        # 1 px plus twice the blur measured at the jaws' edges.
        ring = 1 + int(math.ceil(2.0 * self.blur_px))
        for box in (jaws.upper_box, jaws.lower_box):
            b = box.grow(8 + ring, frame.shape)
            roi = frame[b.v0:b.v1, b.u0:b.u1]
            core = (roi < self.p.jaw_threshold).astype(np.uint8)
            jaw = cv2.dilate(core, np.ones((2 * ring + 3, 2 * ring + 3), np.uint8))
            # Object-grey as a region, not as single pixels: sensor noise dips a background pixel below the
            # object's threshold now and then (10 grey levels of it: some per cent of them), an object never
            # covers just one. A 3 x 3 opening keeps every region of 3 px across and drops the speckles.
            obj = ((roi >= self.p.plunger_threshold) & (roi < self.p.object_threshold)).astype(np.uint8)
            obj = cv2.morphologyEx(obj, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)) > 0
            rim = cv2.dilate(core, np.ones((2 * ring + 1, 2 * ring + 1), np.uint8))
            if np.count_nonzero(obj & (jaw > 0) & (rim == 0)) > 3:
                return True
        return False

    def plunger_front(self, frame: np.ndarray, jaws: Jaws) -> float:
        """u of the plunger's front face between the jaws, px."""
        v0 = int(jaws.upper_box.v1)
        v1 = int(jaws.lower_box.v0)
        if v1 - v0 < 3:
            raise VisionError("no room between the jaws")
        band = frame[v0:v1]
        mask = (band >= self.p.jaw_core_threshold) & (band < self.p.plunger_threshold)
        cols = np.nonzero(mask.sum(axis=0) >= 3)[0]
        if cols.size == 0:
            raise VisionError("plunger not found")
        # The plunger is the run of columns starting at the image's left edge or behind the tips.
        run_end = cols[0]
        for c in cols[1:]:
            if c != run_end + 1:
                break
            run_end = c
        return float(run_end) + 0.5
