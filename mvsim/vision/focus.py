"""Focus measures of a frame: how sharp its edges are (larger is sharper).

Both are standard passive-autofocus measures (Pertuz, Puig and Garcia, "Analysis of focus
measure operators for shape-from-focus", Pattern Recognition 46, 2013): the variance of the
Laplacian (LAP4 there) and Tenengrad, the mean squared Sobel gradient (GRA7). A Gaussian of
``PRE_BLUR_PX`` first takes the pixel noise down: with only a 3x3 one, the microscope's shot noise
puts a floor under the Laplacian that hides the blur beyond ~50 um of focus in the zoomed view
(its capture range); at 1.5 px the measure falls steadily over +-200 um.
"""

from __future__ import annotations

from typing import Callable

import cv2
import numpy as np

from mvsim.vision.features import Box

PRE_BLUR_PX = 1.5  # Gaussian sigma, px


def laplacian_variance(region: np.ndarray) -> float:
    """Variance of the Laplacian of a mono8 region, grey levels^2."""
    smooth = cv2.GaussianBlur(region.astype(np.float32), (0, 0), PRE_BLUR_PX)
    return float(cv2.Laplacian(smooth, cv2.CV_32F, ksize=3).var())


def tenengrad(region: np.ndarray) -> float:
    """Mean squared Sobel gradient magnitude of a mono8 region, grey levels^2."""
    smooth = cv2.GaussianBlur(region.astype(np.float32), (0, 0), PRE_BLUR_PX)
    gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)
    return float(np.mean(gx * gx + gy * gy))


MEASURES: dict[str, Callable[[np.ndarray], float]] = {"laplacian": laplacian_variance, "tenengrad": tenengrad}


def focus_measure(frame: np.ndarray, name: str, box: Box | None = None, margin: int = 20) -> float:
    """The named measure over ``box`` (the object's, say) widened by ``margin`` px, or the whole frame."""
    if box is None:
        return MEASURES[name](frame)
    h, w = frame.shape
    u0, v0 = max(int(box.u0) - margin, 0), max(int(box.v0) - margin, 0)
    u1, v1 = min(int(box.u1) + margin + 1, w), min(int(box.v1) + margin + 1, h)
    return MEASURES[name](frame[v0:v1, u0:u1])
