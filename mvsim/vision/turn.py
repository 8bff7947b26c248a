"""A frame turned onto the gripper axis, computed only where the frame is not its background.

A view pixel blends the four frame pixels around its source point (bilinear). Where all
four are the background (or beyond the frame, where the border is the background too),
a blend of four equal levels is that level exactly, so :func:`turn` warps only the view
pixels whose source points lie near the frame's non-background pixels and fills the rest
with the background. ``cv2.warpAffine`` of a view window under the map shifted by the
window's corner gives the whole view's pixels in it, bit for bit (``tests/test_vision.py``).
"""

from __future__ import annotations

import cv2
import numpy as np


def turn(frame: np.ndarray, m: np.ndarray, out: tuple[int, int], border: float) -> np.ndarray:
    """``cv2.warpAffine(frame, m, out, INTER_LINEAR, BORDER_CONSTANT, border)``: the view (h, w =
    out[1], out[0]) of a uint8 frame under the affine map ``m`` (2x3, frame px -> view px), its
    uniform background ``border`` (a whole grey level) drawn without warping."""
    w, h = out
    if not float(border).is_integer():
        return _warp(frame, m, (0, 0, w, h), border)
    level = int(border)
    x, y, bw, bh = cv2.boundingRect(cv2.compare(frame, level, cv2.CMP_NE))
    view = np.full((h, w), level, dtype=np.uint8)
    if bw == 0:
        return view
    # The view pixels whose source points lie within 2 px of the box of non-background pixels
    # (a blend reads its point's pixel and the next ones): the box's corners mapped, widened.
    corners = np.array([[x - 2, y - 2], [x + bw + 1, y - 2], [x - 2, y + bh + 1], [x + bw + 1, y + bh + 1]], dtype=np.float64)
    turned = corners @ np.asarray(m)[:, :2].T + np.asarray(m)[:, 2]
    u0, v0 = (int(c) - 2 for c in np.floor(turned.min(axis=0)))
    u1, v1 = (int(c) + 3 for c in np.ceil(turned.max(axis=0)))
    box = (max(u0, 0), max(v0, 0), min(u1, w), min(v1, h))
    if box[0] < box[2] and box[1] < box[3]:
        view[box[1] : box[3], box[0] : box[2]] = _warp(frame, m, box, level)
    return view


def _warp(frame: np.ndarray, m: np.ndarray, box: tuple[int, int, int, int], border: float) -> np.ndarray:
    """The view's window ``box`` (u0, v0, u1, v1), px: the map shifted by the window's corner."""
    u0, v0, u1, v1 = box
    shifted = np.array(m, dtype=np.float64)
    shifted[:, 2] -= (u0, v0)
    return cv2.warpAffine(frame, shifted, (u1 - u0, v1 - v0), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=border)
