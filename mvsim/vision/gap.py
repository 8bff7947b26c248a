"""The gap between the jaws' inner faces in the tip region, by one of two methods (paper Sec. 3.5, Fig. 11), and each jaw's contact with the object.

``center_point`` takes each jaw's centre line and subtracts the jaws' widths
measured once before force control; ``find_peaks`` takes the peaks of the
binarized profile's derivative at the jaws' inner edges. Both average over the
tip's columns, so slanted edges resolve below a pixel; for edges along the
pixel grid, the centre of a binarized edge pair steps by half a pixel and an
edge by a whole one, which is why the centre-point method has twice the
resolution.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import GapMethod, VisionConfig
from mvsim.vision.features import SHARP_BLUR_PX, Gap, Jaws, Levels, Memory, VisionError, blur_reach, clamp
from mvsim.vision.positions import tip_region

_CLEARANCE_SMOOTH_PX = 0.6  # px, smoothing across the jaw edges before their profiles are compared


def edge_peak(img: np.ndarray, row: np.ndarray, sign: int) -> np.ndarray:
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


def jaw_band(band: np.ndarray, centre: int, background: float, level: float, object_level: float, known_width: float | None, p: VisionConfig, memory: Memory) -> dict[str, np.ndarray]:
    """Per column of a band whose jaw lies on top and whose inner side faces down.

    Rows are local to the band; ``centre`` is the jaw's centre row. Returns
    the outer edge (from the coverage, exact against the background), the
    last binarized jaw row, the width, the derivative-peak inner edge and
    whether the object touches the inner face (see :func:`face_clearance`).
    """
    raw = band.astype(np.float32)
    if p.filter_size > 1:
        band = cv2.medianBlur(np.ascontiguousarray(band), p.filter_size)
    img = band.astype(np.float32)
    jaw = img[centre:] < p.jaw_threshold
    if not jaw[0].all():
        raise VisionError("a jaw is missing from the tip region")
    last = centre + jaw.argmin(axis=0) - 1  # last jaw row below the centre line
    n = img.shape[0]
    if int(last.max()) + 3 >= n:
        raise VisionError("jaw inner edge outside the tip region")
    cover = clamp((background - img) / max(background - level, 1.0), 0.0, 1.0)
    outer = centre + 0.5 - cover[: centre + 1].sum(axis=0)
    # The blur, measured on every frame (the object's length, measured right after the widths, needs it).
    blur = memory.blur_px = edge_blur(raw, outer, background, level)
    # A blurred face's coverage reaches ~3 sigma past the binarized rows: cutting it there made the
    # widths 0.2 px short per jaw at 2.5 px of blur, and the gap as much too long.
    reach = 2 + blur_reach(blur)
    if known_width is None:
        # The width is what measure_widths keeps (the jaws' widths are measured once).
        rows = np.arange(n)[:, None]
        inner = (rows > centre) & (rows <= np.minimum(last + reach, n - 1)[None, :])
        width = (cover * inner).sum(axis=0) + (centre + 0.5 - outer)
    else:
        width = np.full(1, np.nan)
    if known_width is not None:
        if blur < SHARP_BLUR_PX:
            # Sharp edges: each pixel's jaw share is known from the face, the rest splits into
            # background and object by its grey level.
            contact = sharp_clearance(raw, outer + known_width, background, level, object_level) <= p.contact_clearance_px
        else:
            # Blurred edges: the jaw's own blur is taken out by its mirror image at the outer edge.
            # A blurred object's darkness also spreads under the jaw: in contact the window past
            # the face still misses sigma / sqrt(2 pi) of it (sigma: the edge's blur and the smoothing).
            clearance = face_clearance(raw, outer, outer + known_width, background, object_level)
            sigma = math.hypot(blur, _CLEARANCE_SMOOTH_PX)
            contact = clearance <= p.contact_clearance_px + sigma / math.sqrt(2.0 * math.pi)
    else:
        # Before the jaws' widths are known: object-grey right below the binarized jaw.
        bg = band >= p.object_threshold
        cols = np.arange(band.shape[1])
        contact = bool(np.any(~bg[last + 1, cols] & ~bg[last + 2, cols]))
    # The derivative peak only for the method that uses it.
    edge = edge_peak(img, last, +1) if p.gap_method is GapMethod.find_peaks else None
    return {"outer": outer, "last": last, "width": width, "edge": edge, "contact": contact}


def sharp_clearance(raw: np.ndarray, face: np.ndarray, background: float, jaw: float, obj: float, rows: int = 4, columns: int = 5) -> float:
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
    r = np.minimum(r0[None, :] + np.arange(rows)[:, None], n - 1)  # (rows, columns)
    a = clamp(face[None, :] - (r - 0.5), 0.0, 1.0)
    grey = np.take_along_axis(raw, r, axis=0)
    total = clamp((grey - a * jaw - (1.0 - a) * obj) / span, 0.0, 1.0 - a).sum(axis=0)
    # The smallest, in ascending order as a full sort gives them (the mean's rounding follows the order).
    smallest = np.sort(np.partition(total, columns - 1)[:columns]) if total.size > columns else np.sort(total)
    return float(smallest.mean())


def edge_blur(raw: np.ndarray, outer: np.ndarray, background: float, level: float, reach: int = 8) -> float:
    """The blur at the jaw's outer edge, a Gaussian sigma, px: from the spread of the derivative
    of the column-averaged coverage profile, less a pixel's own 1/12 px^2."""
    r = int(round(float(np.mean(outer))))
    lo, hi = max(r - reach, 0), min(r + reach + 1, raw.shape[0])
    prof = ((background - raw[lo:hi]) / max(background - level, 1.0)).mean(axis=1)
    d = np.maximum(np.diff(prof), 0.0)
    if d.sum() <= 0:
        return 0.0
    x = np.arange(d.size) + 0.5
    mean = float((d * x).sum() / d.sum())
    var = float((d * (x - mean) ** 2).sum() / d.sum())
    return math.sqrt(max(var - 1.0 / 12.0, 0.0))


def face_clearance(raw: np.ndarray, outer: np.ndarray, face: np.ndarray, background: float, obj: float, rows: int = 10, columns: int = 21) -> float:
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


def measure_gap(frame: np.ndarray, camera: Camera, jaws: Jaws, lv: Levels, p: VisionConfig, memory: Memory, tip_length: float) -> Gap:
    """Gap between the jaws' inner faces by the configured method, px.

    Each jaw is processed in its own band of the tip's columns; the lower
    band is flipped so that both read as a jaw on top facing down.
    """
    box = tip_region(frame, tip_length, camera, jaws)
    cols = slice(box.u0, box.u1)
    h = frame.shape[0]
    # The bands reach past the blurred outer edges (by the blur last measured), so the coverage sums see all of them.
    m = blur_reach(memory.blur_px)
    u0, u1 = max(jaws.upper_box.v0 - 3 - m, 0), min(jaws.upper_box.v1 + 8 + m, h)
    l0, l1 = max(jaws.lower_box.v0 - 8 - m, 0), min(jaws.lower_box.v1 + 3 + m, h)
    widths = widths_for(memory, camera)
    known = widths if widths is not None and min(widths) > 0 else (None, None)
    up = jaw_band(frame[u0:u1, cols], int(round(jaws.upper_v)) - u0, lv.background, jaws.level, lv.object, known[0], p, memory)
    flipped = frame[l0:l1, cols][::-1]
    low = jaw_band(flipped, (l1 - 1) - int(round(jaws.lower_v)), lv.background, jaws.level, lv.object, known[1], p, memory)
    top = l1 - 1  # a flipped band's local coordinate y is absolute row top - y
    outer1, outer2 = up["outer"] + u0, top - low["outer"]
    if p.gap_method is GapMethod.center_point:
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


def widths_for(memory: Memory, camera: Camera) -> tuple[float, float] | None:
    """The jaws' widths in this camera's px: a frame may come from another zoom than the one they were measured in."""
    if memory.widths is None or memory.widths_scale is None:
        return memory.widths
    k = memory.widths_scale / camera.position_resolution
    return (memory.widths[0] * k, memory.widths[1] * k)
