"""Positions from the pixels' coverage: the object (box, centre, ends along the squeeze axis) and the jaws (bars, front, centre lines, tip region).

The coverage c = (background - I) / (background - level) resolves sub-pixel
positions of anti-aliased edges (paper Sec. 3.2-3.4, Fig. 8).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import VisionConfig
from mvsim.vision.features import SHARP_BLUR_PX, Box, Jaws, Levels, Memory, VisionError, blobs, clamp, hist_level, levels

_TRACK_MARGIN_PX = 64  # how far a jaw may move between frames and still be tracked
_OBJECT_TRACK_PX = 24  # how far the object may move between frames and still be tracked
_OBJECT_MARGIN_PX = 8  # px more around the object box: room for a blurred edge
_PLATEAU_PX = 4  # px at the start of the front window that lie inside the bar
_FRONT_TAIL_PX = 6  # px past a jaw's front edge that its coverage is summed over (a 2 px blur's tail)


def find_object(frame: np.ndarray, p: VisionConfig, memory: Memory | None = None) -> Box:
    """Box of the object: the largest blob of object grey.

    With ``memory``, it is looked for near where it was last found first
    (:func:`object_near`), and in the whole (decimated) frame when that fails.
    """
    found = object_near(frame, memory, p) if memory is not None and memory.last_object is not None else None
    if found is None:
        found = _object_blob(frame, Box(0, 0, frame.shape[1], frame.shape[0]), p)
        if found is None:
            raise VisionError("object not found")
    if memory is not None:
        memory.last_object = found
    # The coarse box can miss up to a decimated pixel, and the opening one more, on each side.
    return found.grow(3 * p.decimation + _OBJECT_MARGIN_PX, frame.shape)


def object_near(frame: np.ndarray, memory: Memory, p: VisionConfig) -> Box | None:
    """The object's coarse box in a window around the last one (``memory.last_object``), or None
    if it is not wholly inside.

    The window lies on the whole frame's decimation grid, and a blob 2
    decimated px clear of the window's inner edges has the same pixels and
    opening as in the whole frame, so the box is the one the full search
    finds (for the largest blob there). A window whose sampled pixels are
    those of the last frame's gives the last box again."""
    d = p.decimation
    h, w = frame.shape
    grown = memory.last_object.grow(_OBJECT_TRACK_PX, frame.shape)
    win = Box(grown.u0 // d * d, grown.v0 // d * d, min(-(-grown.u1 // d) * d, w), min(-(-grown.v1 // d) * d, h))
    key = (win, frame[win.v0:win.v1:d, win.u0:win.u1:d].tobytes())
    if memory.last_window is not None and memory.last_window[0] == key:
        return memory.last_window[1]
    found = _object_blob(frame, win, p)
    if found is None:
        return None
    clear = 2 * d
    if (win.u0 > 0 and found.u0 - win.u0 < clear) or (win.v0 > 0 and found.v0 - win.v0 < clear):
        return None
    if (win.u1 < w and win.u1 - found.u1 < clear) or (win.v1 < h and win.v1 - found.v1 < clear):
        return None
    memory.last_window = (key, found)
    return found


def _object_blob(frame: np.ndarray, win: Box, p: VisionConfig) -> Box | None:
    """The coarse (decimated) box of the largest object-grey blob in ``win`` (on the frame's decimation grid), or None."""
    d = p.decimation
    sub = frame[win.v0:win.v1:d, win.u0:win.u1:d]
    mask = (sub >= p.plunger_threshold) & (sub < p.object_threshold)
    # Opening drops the thin anti-aliased rims of the dark parts, whose greys pass for the object's.
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
    found = blobs(mask, d)
    if not found:
        return None
    b = found[0][1]
    return Box(b.u0 + win.u0, b.v0 + win.v0, b.u1 + win.u0, b.v1 + win.v0)


def object_weights(frame: np.ndarray, box: Box, lv: Levels, p: VisionConfig) -> np.ndarray:
    """The object's coverage in ``box``, the dark parts and their rims left out."""
    roi = frame[box.v0:box.v1, box.u0:box.u1].astype(np.float32)
    # Clipped only far outside [0, 1]: clipping at 0 would turn the background's noise into a
    # positive weight that pulls the centroid towards the box's centre.
    w = np.clip((lv.background - roi) / max(lv.background - lv.object, 1.0), -1.0, 2.0)
    dark = (roi < p.plunger_threshold).astype(np.uint8)
    if dark.any():
        # Leave out the dark parts and their anti-aliased rims.
        w[cv2.dilate(dark, np.ones((5, 5), np.uint8)) > 0] = 0.0
    return w


def locate(frame: np.ndarray, lv: Levels, p: VisionConfig, memory: Memory | None = None) -> tuple[Box, float, float, float]:
    """The object's box, the sub-pixel centroid (u, v) of its coverage and its area, px^2."""
    box = find_object(frame, p, memory)
    roi = frame[box.v0:box.v1, box.u0:box.u1]
    lo, hi, grey_cols, grey_rows = grey_sums(roi, box, memory)
    span = max(lv.background - lv.object, 1.0)
    if lo >= max(p.plunger_threshold, lv.background - 2.0 * span) and hi <= lv.background + span:
        # No dark part in the box and no grey the weights would clip: the coverage is linear in the
        # grey levels, so its sums follow from the pixels' integer row and column sums (exact).
        cols = (roi.shape[0] * lv.background - grey_cols) / span
        rows = (roi.shape[1] * lv.background - grey_rows) / span
    else:
        w = object_weights(frame, box, lv, p)
        cols, rows = w.sum(axis=0), w.sum(axis=1)
    total = float(cols.sum())
    if total <= 0:
        raise VisionError("object not found")
    u = float(cols @ np.arange(box.u0, box.u1)) / total
    v = float(rows @ np.arange(box.v0, box.v1)) / total
    return box, u, v, total


def grey_sums(roi: np.ndarray, box: Box, memory: Memory | None = None) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The darkest and brightest grey in ``roi`` and its column and row sums (exact integers, as float64).

    With ``memory``, kept for the last box and pixels: a resting object's
    pixels are summed once (the levels the coverage needs are applied after)."""
    key = (box, roi.tobytes()) if memory is not None else None
    if key is not None and memory.last_sums is not None and memory.last_sums[0] == key:
        return memory.last_sums[1]
    lo, hi, _, _ = cv2.minMaxLoc(roi)
    sums = (
        lo,
        hi,
        cv2.reduce(roi, 0, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.float64),
        cv2.reduce(roi, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel().astype(np.float64),
    )
    if key is not None:
        memory.last_sums = (key, sums)
    return sums


def object_centre(frame: np.ndarray, p: VisionConfig, lv: Levels | None = None, memory: Memory | None = None) -> tuple[float, float, float]:
    """Sub-pixel (u, v) of the object, the centroid of its coverage, and its area, px^2."""
    _, u, v, area = locate(frame, lv or levels(frame, p), p, memory)
    return (u, v, area)


def object_ends(frame: np.ndarray, p: VisionConfig, blur_px: float, lv: Levels | None = None, memory: Memory | None = None) -> tuple[float, float]:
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
    lv = lv or levels(frame, p)
    box, u, v, _ = locate(frame, lv, p, memory)
    crop = np.ascontiguousarray(frame[box.v0:box.v1, box.u0:box.u1])
    if p.filter_size > 1:
        crop = cv2.medianBlur(crop, p.filter_size)
    col = int(round(u)) - box.u0
    row = int(round(v)) - box.v0
    inside = (crop[:, col] >= p.plunger_threshold) & (crop[:, col] < p.object_threshold)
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
    k = 3 + (int(math.ceil(2.5 * blur_px)) if blur_px >= SHARP_BLUR_PX else 0)
    if a - k < 0 or b + k >= raw.shape[0]:
        raise VisionError("object too close to the crop's edge")
    top = a + k + 0.5 - (raw[a - k : a + k + 1].sum(axis=0) + sag).mean()
    bottom = b - k - 0.5 + (raw[b - k : b + k + 1].sum(axis=0) + sag).mean()
    return float(box.v0 + top), float(box.v0 + bottom)


def object_length_threshold(frame: np.ndarray, p: VisionConfig) -> float:
    """The original generation's length: the whole raw frame thresholded, no crop or filter,
    the object's run through the centre in the centre column, whole pixels."""
    u, v, _ = object_centre(frame, p)
    col = frame[:, int(round(u))]
    inside = (col >= p.plunger_threshold) & (col < p.object_threshold)
    row = int(round(v))
    outside = np.nonzero(~inside)[0]
    above, below = outside[outside < row], outside[outside > row]
    if not inside[row] or above.size == 0 or below.size == 0:
        raise VisionError("object not found in its centre column")
    return float(below[0] - above[-1] - 1)


def track(frame: np.ndarray, box: Box, p: VisionConfig) -> Box | None:
    """The jaw-core pixels' box near where a jaw was last frame, or None if it left the window."""
    d = p.decimation
    win = box.grow(_TRACK_MARGIN_PX, frame.shape)
    sub = frame[win.v0:win.v1:d, win.u0:win.u1:d] < p.jaw_core_threshold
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


def find_jaws(frame: np.ndarray, p: VisionConfig, memory: Memory, tip_length: float, lv: Levels | None = None, camera: Camera | None = None) -> Jaws:
    """The two jaw bars, their front (the tips' ends) and centre lines, sub-pixel.

    The centre lines are taken over the tips' columns (their length from the
    gripper's design through ``camera``; without it, the last 48 px). The
    bars are looked for next to where they were in the previous frame
    first, and in the whole (decimated) frame when that fails.
    """
    lv = lv or levels(frame, p)
    d = p.decimation
    tracked = [track(frame, box, p) for box in memory.last_jaws] if memory.last_jaws else []
    if len(tracked) == 2 and all(tracked) and tracked[0].v1 <= tracked[1].v0:
        upper, lower = tracked
    else:
        sub = frame[::d, ::d]
        found = blobs(sub < p.jaw_core_threshold, p.decimation)
        if len(found) < 2:
            raise VisionError("jaws not found")
        a, b = found[0][1], found[1][1]
        upper, lower = (a, b) if a.v0 < b.v0 else (b, a)
    memory.last_jaws = (upper, lower)
    grow = 3 * d
    # The jaws' own grey, from their core pixels (a sparse frame sample can miss thin bars).
    core = frame[upper.v0:upper.v1, max(upper.u1 - 4 * grow, upper.u0):upper.u1]
    level = hist_level(np.bincount(core.ravel(), minlength=256), 0, p.jaw_core_threshold, lv.jaw)
    span = max(lv.background - level, 1.0)
    tip_px = 4.0 * grow if camera is None else tip_length / camera.position_resolution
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
        block = clamp((lv.background - frame[box.v0:box.v1, c0:c1].astype(np.float32)) / span, 0.0, 1.0)  # clipped: weights
        v = np.arange(box.v0, box.v1, dtype=np.float64)
        vs.append(float(((v @ block) / np.maximum(block.sum(axis=0), 1e-9)).mean()))
    return Jaws(front_u, vs[0], vs[1], boxes[0], boxes[1], level)


def tip_region(frame: np.ndarray, tip_length: float, camera: Camera, jaws: Jaws) -> Box:
    """The cropped tip region: whole jaws across, the tips' columns along."""
    tip_px = tip_length / camera.position_resolution
    margin = max(2, int(0.1 * tip_px))
    u1 = int(math.floor(jaws.front_u)) - margin
    u0 = int(math.ceil(jaws.front_u - tip_px)) + margin
    if u1 - u0 < 3:
        raise VisionError("tips too short in the image")
    v0 = max(jaws.upper_box.v0 - 3, 0)
    v1 = min(jaws.lower_box.v1 + 3, frame.shape[0])
    return Box(max(u0, 0), v0, min(u1, frame.shape[1]), v1)
