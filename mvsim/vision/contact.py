"""Contact and release from the frames: whether the object touches a jaw, where the plunger's front is."""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.schema import VisionConfig
from mvsim.vision.features import Jaws, VisionError


def object_touches_jaws(frame: np.ndarray, jaws: Jaws, p: VisionConfig, blur_px: float) -> bool:
    """Whether object-grey pixels lie within 2 px of either jaw (no background between)."""
    # The jaw's own rim, anti-aliased and blurred, is object-grey too: look past a ring of it,
    # 1 px plus twice the blur measured at the jaws' edges.
    ring = 1 + int(math.ceil(2.0 * blur_px))
    for box in (jaws.upper_box, jaws.lower_box):
        b = box.grow(8 + ring, frame.shape)
        roi = frame[b.v0:b.v1, b.u0:b.u1]
        core = (roi < p.jaw_threshold).astype(np.uint8)
        jaw = cv2.dilate(core, np.ones((2 * ring + 3, 2 * ring + 3), np.uint8))
        # Object-grey as a region, not as single pixels: sensor noise dips a background pixel below the
        # object's threshold now and then (10 grey levels of it: some per cent of them), an object never
        # covers just one. A 3 x 3 opening keeps every region of 3 px across and drops the speckles.
        obj = ((roi >= p.plunger_threshold) & (roi < p.object_threshold)).astype(np.uint8)
        obj = cv2.morphologyEx(obj, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)) > 0
        rim = cv2.dilate(core, np.ones((2 * ring + 1, 2 * ring + 1), np.uint8))
        if np.count_nonzero(obj & (jaw > 0) & (rim == 0)) > 3:
            return True
    return False


def plunger_front(frame: np.ndarray, jaws: Jaws, p: VisionConfig) -> float:
    """u of the plunger's front face between the jaws, px."""
    v0 = int(jaws.upper_box.v1)
    v1 = int(jaws.lower_box.v0)
    if v1 - v0 < 3:
        raise VisionError("no room between the jaws")
    band = frame[v0:v1]
    mask = (band >= p.jaw_core_threshold) & (band < p.plunger_threshold)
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
