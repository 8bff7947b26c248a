"""What the Grasp agent is shown: the camera's frame, or the vision's measurements of it as a vector.

Both come from the rendered frame only (and the VBFM calibration): the ground
truth never enters an observation.
"""

from __future__ import annotations

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.vision.features import VisionError
from mvsim.vision.pipeline import Vision
from mvsim.vision.vbfm import Calibration

# The feature vector, its units and bounds (a measurement outside is clipped to them).
FEATURES = (
    ("error_x_um", -2000.0, 2000.0),  # object centre - tips' centre, world x, um
    ("error_y_um", -2000.0, 2000.0),  # ... world y, um
    ("gap_um", 0.0, 2000.0),  # between the jaws' inner faces, um (G1 before contact, G2 in it)
    ("force_uN", 0.0, 1000.0),  # VBFM, paper Eq. 6, uN (0 without contact)
    ("contact_upper", 0.0, 1.0),
    ("contact_lower", 0.0, 1.0),
    ("measured", 0.0, 1.0),  # 1: this frame was measured; 0: the vision failed and the rest are 0
    ("time", 0.0, 1.0),  # elapsed over the episode's time limit
)
FEATURE_NAMES = tuple(name for name, _, _ in FEATURES)
LOW = np.array([lo for _, lo, _ in FEATURES], np.float32)
HIGH = np.array([hi for _, _, hi in FEATURES], np.float32)


def features(vision: Vision, frame: np.ndarray, camera: Camera, calibration: Calibration, tip_length: float, elapsed: float) -> np.ndarray:
    """The measurement vector (see :data:`FEATURES`) of one frame; ``elapsed`` in [0, 1]."""
    return measure(vision, frame, camera, calibration, tip_length, elapsed)[0]


def measure(vision: Vision, frame: np.ndarray, camera: Camera, calibration: Calibration, tip_length: float, elapsed: float) -> tuple[np.ndarray, dict[str, float]]:
    """:func:`features`, and where the object's and the tips' centres were found in the image (px; for playback's marks)."""
    out = np.zeros(len(FEATURES), np.float32)
    out[-1] = elapsed
    res = camera.position_resolution
    try:
        view = vision.observe(frame, camera)
        f = view.frame
        lv = vision.levels(f)
        jaws = vision.find_jaws(f, lv, camera)
        if vision.widths is None:
            vision.measure_widths(f, camera, jaws)
        ou, ov, _ = vision.object_centre(f, lv)
        tu, tv = jaws.tips_centre(tip_length / res)
        gap = vision.gap(f, camera, jaws, lv)
    except VisionError:
        return out, {}
    # Back in the image's axes, then the world's (x along u, y against v), as the stages do.
    (ou, ov), (tu, tv) = view.to_image(ou, ov), view.to_image(tu, tv)
    ex, ey = (ou - tu) * res, -(ov - tv) * res
    touching = gap.contact[0] or gap.contact[1]
    g = gap.gap * res
    out[:7] = (ex * 1e6, ey * 1e6, g * 1e6, calibration.force(g) * 1e6 if touching else 0.0, float(gap.contact[0]), float(gap.contact[1]), 1.0)
    return np.clip(out, LOW, HIGH), {"object_u": ou, "object_v": ov, "tips_u": tu, "tips_v": tv}


def image(frame: np.ndarray, downscale: int) -> np.ndarray:
    """The frame (h, w) mono8, averaged over ``downscale`` x ``downscale`` pixel blocks."""
    if downscale == 1:
        return frame.copy()
    h, w = frame.shape
    return cv2.resize(frame, (w // downscale, h // downscale), interpolation=cv2.INTER_AREA)
