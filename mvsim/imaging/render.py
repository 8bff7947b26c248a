"""Image generation: a scene of plain polygons -> the camera's mono8 frame.

Edges are anti-aliased by coverage: a pixel whose centre lies a signed
distance d (px, negative inside) from a shape's outline is covered by
clip(0.5 - d, 0, 1), which is the exact pixel area for a straight edge along
a pixel axis, so sub-pixel positions show in the intensities. Interiors are
filled by OpenCV; only a thin band along each outline is evaluated in numpy.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.imaging.sensor import Draw, Exposure, FrameSource
from mvsim.schema import CameraConfig, IlluminationConfig, SensorConfig
from mvsim.sim.scene import Scene

_SHIFT = 8  # fractional bits OpenCV uses for vertex coordinates
# An outline that moved by at most this (px) since the last frame reuses that frame's edge band:
# an edge shift of 1e-3 px changes an edge pixel by 0.2 grey levels at most, below one level.
REUSE_TOLERANCE_PX = 1e-3
_SCALE = float(1 << _SHIFT)


def _band_signed_distance(px: np.ndarray, seg: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance (P,) of points (P, 2) to a closed polygon (E, 2); < 0 inside.

    ``seg`` (P,) names a segment drawn through each point; the nearest segment
    is searched among it and its neighbours.
    """
    e = poly.shape[0]
    ax, ay = poly[:, 0], poly[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    len2 = np.maximum(ex * ex + ey * ey, 1e-24)
    orient = 1.0 if float(np.dot(ax, np.roll(ay, -1)) - np.dot(np.roll(ax, -1), ay)) > 0 else -1.0
    reach = 1 if len2.min() >= 9.0 else 2  # the 3 px band spans at most this many neighbours
    cand = (seg[:, None] + np.arange(-reach, reach + 1)[None, :]) % e
    x, y = px[:, 0:1], px[:, 1:2]
    dx, dy = x - ax[cand], y - ay[cand]
    cx, cy = ex[cand], ey[cand]
    t = np.clip((dx * cx + dy * cy) / len2[cand], 0.0, 1.0)
    qx, qy = dx - t * cx, dy - t * cy
    d2 = qx * qx + qy * qy
    best = d2.argmin(axis=1)
    rows = np.arange(px.shape[0])
    k = cand[rows, best]
    tk = t[rows, best]
    dist = np.sqrt(d2[rows, best])
    # Outer side of segment k's line (> 0 outside), in px.
    side = orient * (dx[rows, best] * ey[k] - dy[rows, best] * ex[k])
    at_vertex = (tk <= 0.0) | (tk >= 1.0)
    if np.any(at_vertex):
        # Near a vertex the sign comes from whichever adjacent edge's line is farther.
        v = np.where(tk <= 0.0, k, (k + 1) % e)[at_vertex]
        p, n = (v - 1) % e, v
        xv, yv = px[at_vertex, 0], px[at_vertex, 1]
        s_prev = orient * ((xv - ax[p]) * ey[p] - (yv - ay[p]) * ex[p]) / np.sqrt(len2[p])
        s_next = orient * ((xv - ax[n]) * ey[n] - (yv - ay[n]) * ex[n]) / np.sqrt(len2[n])
        side[at_vertex] = np.where(np.abs(s_prev) > np.abs(s_next), s_prev, s_next)
    return np.where(side > 0, dist, -dist)


class Renderer:
    """Draws scenes for one image size, with seeded noise and blur.

    Parameters
    ----------
    resolution : tuple of int
        (w, h), px.
    background : int
        Grey level of the empty view.
    noise_std : float
        Standard deviation of additive Gaussian noise, grey levels.
    blur_sigma : float
        Gaussian blur, px (0 = none).
    rng : numpy.random.Generator
        The renderer's own noise source: the seed of its exposure's noise
        bank and each frame's draws from it (:mod:`mvsim.imaging.sensor`).
    sensor : SensorConfig, optional
        A ``photon`` sensor replaces ``noise_std`` by shot and read noise,
        gain and an ADC (see :class:`mvsim.schema.SensorConfig`).
    illumination : IlluminationConfig, optional
        Vignetting and gradient of the backlight.

    Each shape is blurred by ``blur_sigma`` and by the camera's lens at the
    shape's heights (:meth:`Camera.blur_sigma`): with a lens, shapes are drawn
    as separately blurred coverage layers, back to front.

    After a frame, :attr:`source` (the drawn image before exposure and its
    noise draws) gives it back through ``exposure.expose``, until the next
    frame is drawn: a recording keeps that, not the noisy frame.
    """

    def __init__(
        self,
        resolution: tuple[int, int],
        background: int,
        noise_std: float,
        blur_sigma: float,
        rng: np.random.Generator,
        sensor: SensorConfig | None = None,
        illumination: IlluminationConfig | None = None,
    ):
        w, h = resolution
        self.resolution = (int(w), int(h))
        self.blur_sigma = float(blur_sigma)
        self._rng = rng
        self.exposure = Exposure(self.resolution, noise_std, sensor, illumination, int(rng.integers(2**63)))
        self.draws: list[Draw] = []  # the last frame's noise draws
        self._layer: np.ndarray | None = None  # one shape's coverage, blurred on its own (lens blur)
        self._grey = float(background)
        self._blank = np.full((h, w), int(background), dtype=np.uint8)
        # Float canvas kept at the background between frames: only the boxes a
        # frame drew into are converted and then restored.
        self._canvas = np.full((h, w), self._grey, dtype=np.float32)
        self._canvas_dirty: list[tuple[int, int, int, int]] = []  # the last frame's boxes, restored at the next
        # How much of each pixel the shapes drawn so far cover (sharp drawing): where a shape's edge
        # meets an earlier one's, both partly covering a pixel, they abut (the scene's bodies are
        # disjoint), so the new one takes background, not the blend of what is there: without this
        # a jaw pressed on the object would show a(1 - a) of background along the face.
        self._cover = np.zeros((h, w), dtype=np.float32)
        self._labels = np.zeros((h, w), dtype=np.uint16)  # scratch, all zero between draws
        self._bands: dict[str, tuple] = {}  # shape name -> its last outline's band, reused while unchanged
        self._frame: np.ndarray | None = None  # render_into's buffer
        self._frame_dirty: list[tuple[int, int, int, int]] = []

    @classmethod
    def for_camera(cls, cfg: CameraConfig, background: int, rng: np.random.Generator, noise_std: float | None = None) -> "Renderer":
        """The renderer of camera ``cfg``'s sensor, blur and illumination; ``noise_std`` replaces its Gaussian noise."""
        noise = cfg.noise_std if noise_std is None else noise_std
        return cls(tuple(cfg.resolution), background, noise, cfg.blur_sigma, rng, cfg.sensor, cfg.illumination)

    @property
    def source(self) -> FrameSource | None:
        """What the last frame is made from, valid until the next frame (None: it is its radiance rounded)."""
        return None if self.exposure.identity else FrameSource(self.exposure, self._canvas, self.draws)

    def render(self, scene: Scene, camera: Camera) -> np.ndarray:
        """The mono8 frame (h, w) of ``scene`` as ``camera`` sees it (a new array)."""
        return self._render(scene, camera, self._blank.copy(), fresh=True)

    def render_into(self, scene: Scene, camera: Camera) -> np.ndarray:
        """Like :meth:`render`, into one buffer kept by the renderer and overwritten by the
        next call: only the pixels that changed are written, no full-frame copy."""
        if self._frame is None:
            self._frame = self._blank.copy()
        else:
            for x0, y0, x1, y1 in self._frame_dirty:
                self._frame[y0:y1, x0:x1] = self._blank[y0:y1, x0:x1]
        return self._render(scene, camera, self._frame, fresh=False)

    def _render(self, scene: Scene, camera: Camera, frame: np.ndarray, fresh: bool) -> np.ndarray:
        if camera.resolution != self.resolution:
            raise ValueError(f"renderer is {self.resolution} px, camera is {camera.resolution} px")
        canvas, cover = self._canvas, self._cover
        for x0, y0, x1, y1 in self._canvas_dirty:
            canvas[y0:y1, x0:x1] = self._grey
            cover[y0:y1, x0:x1] = 0.0
        w, h = self.resolution
        boxes = []
        if camera.f_number is not None:
            boxes = self._draw_layers(scene, camera)
        else:
            for shape in scene.shapes:
                box = self._draw(canvas, camera.project(shape.polygon), float(shape.grey), shape.name, cover)
                if box is not None:
                    boxes.append(box)
        if camera.f_number is None and self.blur_sigma > 0 and boxes:
            pad = int(np.ceil(4 * self.blur_sigma)) + 1
            x0 = max(min(b[0] for b in boxes) - pad, 0)
            y0 = max(min(b[1] for b in boxes) - pad, 0)
            x1 = min(max(b[2] for b in boxes) + pad, w)
            y1 = min(max(b[3] for b in boxes) + pad, h)
            roi = canvas[y0:y1, x0:x1]
            roi[...] = cv2.GaussianBlur(roi, (0, 0), self.blur_sigma, borderType=cv2.BORDER_REPLICATE)
            boxes = [(x0, y0, x1, y1)]
        if not self.exposure.identity:
            self.draws = self.exposure.draws(self._rng)
            frame[...] = self.exposure.expose(canvas, self.draws)
            dirty = [(0, 0, w, h)]
        else:
            for x0, y0, x1, y1 in boxes:
                # Without noise every value is a blend of grey levels in [0, 255]: round only.
                frame[y0:y1, x0:x1] = cv2.convertScaleAbs(canvas[y0:y1, x0:x1])
            dirty = boxes
        if not fresh:
            self._frame_dirty = dirty
        self._canvas_dirty = boxes
        return frame

    def _draw_layers(self, scene: Scene, camera: Camera) -> list[tuple[int, int, int, int]]:
        """Composite each shape's coverage, blurred by its own lens blur, onto the canvas."""
        canvas = self._canvas
        h, w = canvas.shape
        if self._layer is None:
            self._layer = np.zeros_like(canvas)
        layer = self._layer
        boxes = []
        for shape in scene.shapes:
            box = self._draw(layer, camera.project(shape.polygon), 1.0, shape.name)
            if box is None:
                continue
            sigma = math.hypot(self.blur_sigma, camera.blur_sigma(*shape.heights))
            if sigma > 0:
                pad = int(math.ceil(4 * sigma)) + 1
                box = (max(box[0] - pad, 0), max(box[1] - pad, 0), min(box[2] + pad, w), min(box[3] + pad, h))
            x0, y0, x1, y1 = box
            alpha = layer[y0:y1, x0:x1]
            if sigma > 0:
                # Replicated: a part that runs off the image goes on beyond it, as without a lens.
                alpha[...] = cv2.GaussianBlur(alpha, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
            roi = canvas[y0:y1, x0:x1]
            roi += alpha * (np.float32(shape.grey) - roi)
            alpha[...] = 0.0
            boxes.append(box)
        return boxes

    def _draw(self, img: np.ndarray, uv: np.ndarray, grey: float, shape_id: str = "", covered: np.ndarray | None = None):
        """Composite one polygon (vertices in px) onto ``img``; returns its pixel box.

        With ``covered`` (what earlier shapes cover of each pixel, updated here) an edge pixel
        that an earlier shape's edge shares is composited as abutting (:func:`_blend`)."""
        h, w = img.shape
        x0 = max(int(np.floor(uv[:, 0].min())) - 2, 0)
        y0 = max(int(np.floor(uv[:, 1].min())) - 2, 0)
        x1 = min(int(np.ceil(uv[:, 0].max())) + 3, w)
        y1 = min(int(np.ceil(uv[:, 1].max())) + 3, h)
        if x0 >= x1 or y0 >= y1:
            return None
        if _is_pixel_aligned_box(uv):
            # Separable exact pixel-area coverage of a box aligned with the pixel grid: the
            # fully covered core is filled, the partial rim rows and columns blended.
            cx = _interval_cover(np.arange(x0, x1), uv[:, 0].min(), uv[:, 0].max()).astype(np.float32)
            cy = _interval_cover(np.arange(y0, y1), uv[:, 1].min(), uv[:, 1].max()).astype(np.float32)
            fx, fy = np.nonzero(cx >= 1.0)[0], np.nonzero(cy >= 1.0)[0]
            roi = img[y0:y1, x0:x1]
            croi = None if covered is None else covered[y0:y1, x0:x1]
            g = np.float32(grey)
            if fx.size and fy.size:
                a, b, c, d = fy[0], fy[-1] + 1, fx[0], fx[-1] + 1
                roi[a:b, c:d] = g
                if croi is not None:
                    croi[a:b, c:d] = 1.0
                strips = ((slice(0, a), slice(None)), (slice(b, None), slice(None)), (slice(a, b), slice(0, c)), (slice(a, b), slice(d, None)))
            else:
                strips = ((slice(None), slice(None)),)
            for rows, cols in strips:
                part = roi[rows, cols]
                if part.size:
                    share = np.outer(cy[rows], cx[cols])
                    if croi is None:
                        part += share * (g - part)
                    else:
                        prev = croi[rows, cols]
                        part[...] = _blend(part, share, g, prev, self._grey)
                        prev[...] = np.minimum(prev + share, 1.0)
            return (x0, y0, x1, y1)
        cached = self._bands.get(shape_id)
        if cached is not None and cached[0] == grey and cached[1].shape == uv.shape and np.abs(cached[1] - uv).max() <= REUSE_TOLERANCE_PX:
            # Same outline in the image as last frame: reuse its band.
            _, _, pts, bx, by, cover = cached
            self._fill(img, pts, bx, by, cover, grey, covered)
            return (x0, y0, x1, y1)
        pts = np.rint(uv * _SCALE).astype(np.int32)
        labels = self._labels
        smooth = _is_smooth(uv)
        star = _star_angles(uv) if smooth else None
        if star is not None:
            # A star-shaped outline: one call marks the band, and each band pixel's segment
            # follows from its angle about the centroid.
            cv2.polylines(labels, [pts], True, 1, 3, cv2.LINE_8, _SHIFT)
        else:
            for i in range(pts.shape[0]):
                # Each outline segment marks the 3 px band around it with its index + 1.
                cv2.line(labels, tuple(pts[i]), tuple(pts[(i + 1) % pts.shape[0]]), i + 1, 3, cv2.LINE_8, _SHIFT)
        found = cv2.findNonZero(labels[y0:y1, x0:x1])
        if found is None:
            return None
        found = found.reshape(-1, 2)
        bx = found[:, 0] + x0
        by = found[:, 1] + y0
        if star is not None:
            centre, a0, direction, rel = star
            a = np.mod(direction * (np.arctan2(by - centre[1], bx - centre[0]) - a0), 2 * np.pi)
            seg = np.searchsorted(rel, a, side="right") - 1
        else:
            seg = labels[by, bx].astype(np.int64) - 1
        labels[by, bx] = 0
        centres = np.stack([bx, by], axis=1).astype(float)
        sd = _smooth_signed_distance(centres, seg, uv) if smooth else _band_signed_distance(centres, seg, uv)
        cover = np.clip(0.5 - sd, 0.0, 1.0).astype(np.float32)
        self._fill(img, pts, bx, by, cover, grey, covered)
        self._bands[shape_id] = (grey, uv.copy(), pts, bx, by, cover)
        return (x0, y0, x1, y1)

    def _fill(self, img: np.ndarray, pts: np.ndarray, bx: np.ndarray, by: np.ndarray, cover: np.ndarray, grey: float, covered: np.ndarray | None) -> None:
        """Fill a polygon's interior and blend its edge band (pixels ``bx``, ``by`` covered ``cover``)."""
        under = img[by, bx]
        cv2.fillPoly(img, [pts], grey, cv2.LINE_8, _SHIFT)
        g = np.float32(grey)
        if covered is None:
            img[by, bx] = under + cover * (g - under)
            return
        prev = covered[by, bx]
        img[by, bx] = _blend(under, cover, g, prev, self._grey)
        cv2.fillPoly(covered, [pts], 1.0, cv2.LINE_8, _SHIFT)
        covered[by, bx] = np.minimum(prev + cover, 1.0)


def _blend(under: np.ndarray, share: np.ndarray, grey: np.float32, prev: np.ndarray, background: float) -> np.ndarray:
    """A shape covering ``share`` of pixels that hold ``under``, of which earlier shapes cover ``prev``.

    Where an earlier edge shares the pixel and the two fit in it, they abut: the new shape
    takes the pixel's background, as a camera sees two bodies side by side. Elsewhere it lies
    over what is there (an interior it overlaps)."""
    over = under + share * (grey - under)
    abut = (prev > 0.0) & (prev < 1.0) & (prev + share <= 1.0 + 1e-6)
    if abut.any():
        over = np.where(abut, under + share * (grey - np.float32(background)), over)
    return over


_SMOOTH_TURN = math.radians(8.0)


def _is_smooth(poly: np.ndarray) -> bool:
    """A convex-ish outline turning by less than 8 degrees at every vertex (the object's)."""
    if poly.shape[0] < 12:
        return False
    e = np.roll(poly, -1, axis=0) - poly
    a = np.arctan2(e[:, 1], e[:, 0])
    turn = np.abs((np.diff(np.concatenate([a, a[:1]])) + np.pi) % (2 * np.pi) - np.pi)
    return bool(turn.max() < _SMOOTH_TURN)


def _star_angles(poly: np.ndarray):
    """(centroid, angle of vertex 0, direction, vertex angles from vertex 0) when the outline is
    star-shaped about its vertex centroid, its vertices in angular order; else None."""
    c = poly.mean(axis=0)
    a = np.arctan2(poly[:, 1] - c[1], poly[:, 0] - c[0])
    for direction in (1.0, -1.0):
        rel = np.mod(direction * (a - a[0]), 2 * np.pi)
        if np.all(np.diff(rel) > 0):
            return c, a[0], direction, rel
    return None


def _smooth_signed_distance(px: np.ndarray, seg: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance (< 0 inside) as the largest distance to the lines of each point's
    segment and its two neighbours: the signed distance of a convex outline, exact along
    its edges and around its vertices, for an outline that turns a few degrees per vertex."""
    nxt = np.roll(poly, -1, axis=0)
    ex, ey = nxt[:, 0] - poly[:, 0], nxt[:, 1] - poly[:, 1]
    length = np.maximum(np.hypot(ex, ey), 1e-12)
    area2 = float(np.dot(poly[:, 0], nxt[:, 1]) - np.dot(nxt[:, 0], poly[:, 1]))
    orient = 1.0 if area2 > 0 else -1.0
    nx, ny = orient * ey / length, -orient * ex / length  # outward normals
    c = nx * poly[:, 0] + ny * poly[:, 1]
    e = poly.shape[0]
    out = None
    for k in (-1, 0, 1):
        j = (seg + k) % e
        d = nx[j] * px[:, 0] + ny[j] * px[:, 1] - c[j]
        out = d if out is None else np.maximum(out, d)
    return out


def _is_pixel_aligned_box(uv: np.ndarray) -> bool:
    if uv.shape[0] != 4:
        return False
    # In plain Python: numpy's overhead on four points was a tenth of a frame's rendering.
    pts = uv.tolist()
    return all(abs(b[0] - a[0]) < 1e-9 or abs(b[1] - a[1]) < 1e-9 for a, b in zip(pts, pts[1:] + pts[:1]))


def _interval_cover(centres: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Length of [lo, hi] inside each pixel [c - 0.5, c + 0.5], px."""
    return np.clip(np.minimum(centres + 0.5, hi) - np.maximum(centres - 0.5, lo), 0.0, 1.0)
