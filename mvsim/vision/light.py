"""The backlight made uniform (flat field, from frames of the empty view) and the exposure held at its level."""

from __future__ import annotations

import cv2
import numpy as np

from mvsim.vision.features import background_level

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


class FlatField:
    """The flat-field gain and the background level frames are corrected to (none until :meth:`set`)."""

    def __init__(self) -> None:
        self.gain: np.ndarray | None = None  # per-pixel gain that makes the backlight uniform
        self.background: float | None = None  # the background's level in the flat field

    def set(self, frames: list[np.ndarray]) -> None:
        """Calibrate the backlight from frames of the empty view (no parts), as a flat-field correction.

        A uniform backlight (within one grey level) needs no correction.
        """
        mean = np.mean(np.stack([f.astype(np.float32) for f in frames]), axis=0)
        if float(mean.max() - mean.min()) > 1.0:
            mean = _smooth_surface(mean)
        level = float(mean.mean())
        self.gain = None if float(mean.max() - mean.min()) <= 1.0 else (level / np.maximum(mean, 1.0)).astype(np.float32)
        self.background = background_level(frames[0]) if self.gain is None else level

    def correct(self, frame: np.ndarray) -> np.ndarray:
        """The frame with the backlight made uniform by the flat field and its exposure brought back
        to the flat field's (the background's level)."""
        out = frame
        if self.gain is not None:
            out = cv2.convertScaleAbs(out.astype(np.float32) * self.gain)
        if self.background is not None:
            level = background_level(out)
            if level > 0 and abs(level / self.background - 1.0) > _EXPOSURE_TOLERANCE:
                out = cv2.convertScaleAbs(out, alpha=self.background / level)
        return out
