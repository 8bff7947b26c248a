"""The scene's radiance on a float canvas: plain polygons composited with anti-aliased edges.

Edges are anti-aliased by coverage: a pixel whose centre lies a signed
distance d (px, negative inside) from a shape's outline is covered by
clip(0.5 - d, 0, 1), which is the exact pixel area for a straight edge along
a pixel axis, so sub-pixel positions show in the intensities. Interiors are
filled by OpenCV; only a thin band along each outline is evaluated in numpy.

The canvas stays at the background between frames: a frame restores only the
boxes the last one drew into, and when only some outlines moved and their
boxes are apart from the others', only those are redrawn (:meth:`Canvas.draw`).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from mvsim.imaging.band import SHIFT, DiscPx, band_pixels, clipped, disc_segments, marked_band, polygon_planes
from mvsim.imaging.camera import Camera
from mvsim.imaging.coverage import STAR_SPAN_PX, band_signed_distance, blend, convex_signed_distance, interval_cover, is_pixel_aligned_box, is_small_convex, is_smooth, smooth_signed_distance

# An outline that moved by at most this (px) since the last frame reuses that frame's edge band:
# an edge shift of 1e-3 px changes an edge pixel by 0.2 grey levels at most, below one level.
REUSE_TOLERANCE_PX = 1e-3
_SCALE = float(1 << SHIFT)
# px: the band holds every pixel this near the outline, outside and inside. Its partly covered pixels
# are within 0.5; beyond, OpenCV's fill decides, which fills pixels up to 1.84 px outside a polygon
# within the image with 8 fractional bits (measured on 2000 turned boxes) and misses none more than
# 0.7 px inside (a polygon reaching beyond the image is cut first: see _draw).
BAND_OUTSIDE_PX = 2.0
BAND_INSIDE_PX = 1.0
SMALL_BOX_PX = 8000  # px: a pixel-aligned box up to this size is blended in one pass, a larger one filled in its core
Outline = tuple[str, float, np.ndarray, tuple[float, float], DiscPx | None]  # a shape's name, grey level, vertices (px), heights (m) and disc
PixelBox = tuple[int, int, int, int]  # x0, y0, x1, y1, px


class Canvas:
    """The radiance (float32 grey levels) of the outlines last drawn, for one image size.

    Parameters
    ----------
    shape : tuple of int
        (h, w), px.
    background : float
        Grey level of the empty view.
    blur_sigma : float
        Gaussian blur of the whole drawing, px (0 = none); with a lens
        (``camera.f_number``) each shape is also blurred at its own heights.
    """

    def __init__(self, shape: tuple[int, int], background: float, blur_sigma: float):
        h, w = shape
        self.grey = float(background)
        self.blur_sigma = float(blur_sigma)
        self.radiance = np.full((h, w), self.grey, dtype=np.float32)
        self.boxes: list[PixelBox] = []  # where the shapes are drawn; elsewhere the radiance is the background
        # How much of each pixel the shapes drawn so far cover (sharp drawing): where a shape's edge
        # meets an earlier one's, both partly covering a pixel, they abut (the scene's bodies are
        # disjoint), so the new one takes background, not the blend of what is there: without this
        # a jaw pressed on the object would show a(1 - a) of background along the face.
        self._cover = np.zeros((h, w), dtype=np.float32)
        self._labels = np.zeros((h, w), dtype=np.uint16)  # scratch, all zero between draws
        self._layer: np.ndarray | None = None  # one shape's coverage, blurred on its own (lens blur)
        self._bands: dict[str, tuple] = {}  # shape name -> its last outline's band, reused while unchanged
        # The camera and the outlines the radiance holds, and each outline's box on it
        # (None: not drawn; the list None: the shapes were blurred together or as lens layers).
        self._drawn: tuple[Camera, list[Outline]] | None = None
        self._shape_boxes: list[PixelBox | None] | None = None

    def moved(self, outlines: list[Outline], camera: Camera) -> list[int] | None:
        """The outlines that moved by more than REUSE_TOLERANCE_PX (or changed grey) since they were
        drawn, by index; None when the canvas holds another camera's view or other shapes."""
        if self._drawn is None or self._drawn[0] != camera or len(self._drawn[1]) != len(outlines):
            return None
        moved = []
        for i, ((name, grey, uv, heights, _), (drawn_name, drawn_grey, drawn_uv, drawn_heights, _)) in enumerate(zip(outlines, self._drawn[1])):
            if name != drawn_name or uv.shape != drawn_uv.shape:
                return None
            if grey != drawn_grey or heights != drawn_heights or np.abs(uv - drawn_uv).max() > REUSE_TOLERANCE_PX:
                moved.append(i)
        return moved

    def draw(self, outlines: list[Outline], camera: Camera, moved: list[int] | None = None) -> list[PixelBox] | None:
        """Draw the outlines' radiance; :attr:`boxes` says where the shapes are. Returns the boxes
        redrawn when only the ``moved`` outlines (:meth:`moved`) were, else None (all were)."""
        touched = self._redraw(outlines, moved) if moved else None
        if touched is None:
            self._draw_all(outlines, camera)
        if self._shape_boxes is not None:
            self.boxes = [b for b in self._shape_boxes if b is not None]
        self._drawn = (camera, [(name, grey, uv.copy(), heights, disc) for name, grey, uv, heights, disc in outlines])
        return touched

    def _redraw(self, outlines: list[Outline], moved: list[int]) -> list[PixelBox] | None:
        """Redraw only the moved outlines, each in its own box; None (nothing drawn) when a moved
        shape's old or new box meets another shape's, or the canvas is blurred.

        Each pixel's value depends only on the shapes whose boxes hold it (the abutting rule
        included), so with the boxes apart this gives the full redraw's canvas exactly."""
        old = self._shape_boxes
        if old is None or self.blur_sigma > 0:
            return None
        h, w = self.radiance.shape
        new = list(old)
        for i in moved:
            new[i] = _extent(outlines[i][2], w, h)
        for i in moved:
            for b in (old[i], new[i]):
                if b is not None and any(j != i and c is not None and _meet(b, c) for j in range(len(old)) for c in (old[j], new[j])):
                    return None
        canvas, cover = self.radiance, self._cover
        touched = []
        drawn = self._drawn[1]
        boxes_moved = [i for i in moved if old[i] is not None and drawn[i][1] == outlines[i][1] and is_pixel_aligned_box(outlines[i][2]) and is_pixel_aligned_box(drawn[i][2])]
        for i in boxes_moved:
            # A box that moved along the pixel grid: only its rows and columns whose coverage changed.
            touched.extend(self._move_box(drawn[i][2], outlines[i][2], outlines[i][1]))
        for i in moved:
            if old[i] is not None and i not in boxes_moved:
                x0, y0, x1, y1 = old[i]
                canvas[y0:y1, x0:x1] = self.grey
                cover[y0:y1, x0:x1] = 0.0
        for i in moved:
            if i in boxes_moved:
                continue
            name, grey, uv, _, disc = outlines[i]
            new[i] = self._draw(canvas, uv, grey, name, cover, disc)
            # A shape that moved a little overlaps its old box: the two as one box, written once.
            a, b = old[i], new[i]
            if a is not None and b is not None and _meet(a, b):
                touched.append((min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])))
            else:
                touched.extend(x for x in (a, b) if x is not None)
        self._shape_boxes = new
        return touched

    def _move_box(self, before: np.ndarray, after: np.ndarray, grey: float) -> list[PixelBox]:
        """Repaint a pixel-aligned box that moved from corners ``before`` to ``after`` (px) with no
        other shape near: only the runs of rows and of columns whose coverage changed. Alone, a box's
        pixel is background + cy cx (grey - background), as :meth:`_draw` makes it; returns the strips."""
        h, w = self.radiance.shape
        a, b = _extent(before, w, h), _extent(after, w, h)
        boxes = [x for x in (a, b) if x is not None]
        if not boxes:
            return []
        x0, y0 = min(x[0] for x in boxes), min(x[1] for x in boxes)
        x1, y1 = max(x[2] for x in boxes), max(x[3] for x in boxes)
        xs, ys = np.arange(x0, x1), np.arange(y0, y1)
        cx = interval_cover(xs, after[:, 0].min(), after[:, 0].max()).astype(np.float32)
        cy = interval_cover(ys, after[:, 1].min(), after[:, 1].max()).astype(np.float32)
        was_x = interval_cover(xs, before[:, 0].min(), before[:, 0].max()).astype(np.float32)
        was_y = interval_cover(ys, before[:, 1].min(), before[:, 1].max()).astype(np.float32)
        bg, g = np.float32(self.grey), np.float32(grey)
        strips = []
        for r0, r1 in _runs(cy != was_y):
            strips.append((slice(r0, r1), slice(None)))
        for c0, c1 in _runs(cx != was_x):
            strips.append((slice(None), slice(c0, c1)))
        out = []
        for rows, cols in strips:
            share = np.outer(cy[rows], cx[cols])
            region = (slice(y0 + (rows.start or 0), y0 + (rows.stop or ys.size)), slice(x0 + (cols.start or 0), x0 + (cols.stop or xs.size)))
            self.radiance[region] = bg + share * (g - bg)
            self._cover[region] = np.minimum(share, 1.0)
            out.append((region[1].start, region[0].start, region[1].stop, region[0].stop))
        return out

    def _draw_all(self, outlines: list[Outline], camera: Camera) -> None:
        """Restore the radiance to the background and draw every outline on it."""
        canvas, cover = self.radiance, self._cover
        for x0, y0, x1, y1 in self.boxes:
            canvas[y0:y1, x0:x1] = self.grey
            cover[y0:y1, x0:x1] = 0.0
        h, w = canvas.shape
        if camera.f_number is not None:
            self.boxes = self._draw_layers(outlines, camera)
            self._shape_boxes = None
            return
        shape_boxes = [self._draw(canvas, uv, grey, name, cover, disc) for name, grey, uv, _, disc in outlines]
        boxes = [b for b in shape_boxes if b is not None]
        self._shape_boxes = shape_boxes
        if self.blur_sigma > 0 and boxes:
            pad = int(np.ceil(4 * self.blur_sigma)) + 1
            x0 = max(min(b[0] for b in boxes) - pad, 0)
            y0 = max(min(b[1] for b in boxes) - pad, 0)
            x1 = min(max(b[2] for b in boxes) + pad, w)
            y1 = min(max(b[3] for b in boxes) + pad, h)
            roi = canvas[y0:y1, x0:x1]
            roi[...] = cv2.GaussianBlur(roi, (0, 0), self.blur_sigma, borderType=cv2.BORDER_REPLICATE)
            # Blurred, the shapes share one box: no shape can be redrawn on its own.
            self.boxes, self._shape_boxes = [(x0, y0, x1, y1)], None

    def _draw_layers(self, outlines: list[Outline], camera: Camera) -> list[PixelBox]:
        """Composite each shape's coverage, blurred by its own lens blur, onto the canvas."""
        canvas = self.radiance
        h, w = canvas.shape
        if self._layer is None:
            self._layer = np.zeros_like(canvas)
        layer = self._layer
        boxes = []
        for name, grey, uv, heights, disc in outlines:
            box = self._draw(layer, uv, 1.0, name, None, disc)
            if box is None:
                continue
            sigma = math.hypot(self.blur_sigma, camera.blur_sigma(*heights))
            if sigma > 0:
                pad = int(math.ceil(4 * sigma)) + 1
                box = (max(box[0] - pad, 0), max(box[1] - pad, 0), min(box[2] + pad, w), min(box[3] + pad, h))
            x0, y0, x1, y1 = box
            alpha = layer[y0:y1, x0:x1]
            if sigma > 0:
                # Replicated: a part that runs off the image goes on beyond it, as without a lens.
                alpha[...] = cv2.GaussianBlur(alpha, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
            roi = canvas[y0:y1, x0:x1]
            roi += alpha * (np.float32(grey) - roi)
            alpha[...] = 0.0
            boxes.append(box)
        return boxes

    def _draw(self, img: np.ndarray, uv: np.ndarray, grey: float, shape_id: str = "", covered: np.ndarray | None = None, disc: DiscPx | None = None):
        """Composite one polygon (vertices in px) onto ``img``; returns its pixel box.

        With ``covered`` (what earlier shapes cover of each pixel, updated here) an edge pixel
        that an earlier shape's edge shares is composited as abutting (:func:`blend`)."""
        h, w = img.shape
        extent = _extent(uv, w, h)
        if extent is None:
            return None
        x0, y0, x1, y1 = extent
        if is_pixel_aligned_box(uv):
            # Separable exact pixel-area coverage of a box aligned with the pixel grid: the
            # fully covered core is filled, the partial rim rows and columns blended.
            cx = interval_cover(np.arange(x0, x1), uv[:, 0].min(), uv[:, 0].max()).astype(np.float32)
            cy = interval_cover(np.arange(y0, y1), uv[:, 1].min(), uv[:, 1].max()).astype(np.float32)
            roi = img[y0:y1, x0:x1]
            croi = None if covered is None else covered[y0:y1, x0:x1]
            g = np.float32(grey)
            fx, fy = np.nonzero(cx >= 1.0)[0], np.nonzero(cy >= 1.0)[0]
            if roi.size > SMALL_BOX_PX and fx.size and fy.size:
                # A large box (a jaw in the zoomed view): its core is filled, and only the rim of
                # partly covered rows and columns is blended.
                a, b, c, d = fy[0], fy[-1] + 1, fx[0], fx[-1] + 1
                roi[a:b, c:d] = g
                if croi is not None:
                    croi[a:b, c:d] = 1.0
                parts = ((slice(0, a), slice(None)), (slice(b, None), slice(None)), (slice(a, b), slice(0, c)), (slice(a, b), slice(d, None)))
            else:
                # A small box in one pass: the core's share is 1, so it takes the grey exactly (the
                # same values as filling it); fewer array operations than a core and four strips.
                parts = ((slice(None), slice(None)),)
            for rows, cols in parts:
                part = roi[rows, cols]
                if not part.size:
                    continue
                share = np.outer(cy[rows], cx[cols])
                if croi is None:
                    part += share * (g - part)
                else:
                    prev = croi[rows, cols]
                    part[...] = blend(part, share, g, prev, self.grey)
                    np.minimum(prev + share, 1.0, out=prev)
            return (x0, y0, x1, y1)
        cached = self._bands.get(shape_id)
        if cached is not None and cached[0] == grey and cached[1].shape == uv.shape and np.abs(cached[1] - uv).max() <= REUSE_TOLERANCE_PX:
            # Same outline in the image as last frame: reuse its band.
            _, _, pts, bx, by, cover = cached
            self._fill(img, pts, bx, by, cover, grey, covered)
            return (x0, y0, x1, y1)
        # OpenCV's fill paints an edge column on rows where a polygon lies wholly beyond the image: the
        # polygon it fills is cut 2 px beyond the outermost pixel centres (what it then spills lies in the band).
        fill = uv if _within(uv, w, h) else clipped(uv, (-2.0, -2.0, w + 1.0, h + 1.0))
        pts = np.rint(fill * _SCALE).astype(np.int32)
        convex = is_small_convex(uv)
        if convex or disc is not None:
            # The band from the outline's half-planes (and disc), row by row (a disc's polygon lies
            # up to one edge's length inside the disc's outline).
            planes = polygon_planes(uv) if convex else disc.planes
            inside = BAND_INSIDE_PX + (0.0 if convex else disc.chord)
            bx, by = band_pixels(extent, None if convex else disc, planes, BAND_OUTSIDE_PX, inside)
            if bx.size == 0:
                return None
            centres = np.stack([bx, by], axis=1).astype(float)
            if convex:
                sd = convex_signed_distance(centres, uv)
            else:
                seg = disc_segments(bx, by, disc)
                sd = smooth_signed_distance(centres, seg, uv) if is_smooth(uv) else band_signed_distance(centres, seg, uv, STAR_SPAN_PX)
        else:
            bx, by, sd = marked_band(self._labels, uv, pts, extent)
            if bx is None:
                return None
        cover = np.clip(0.5 - sd, 0.0, 1.0).astype(np.float32)
        self._fill(img, pts, bx, by, cover, grey, covered)
        self._bands[shape_id] = (grey, uv.copy(), pts, bx, by, cover)
        return (x0, y0, x1, y1)

    def _fill(self, img: np.ndarray, pts: np.ndarray, bx: np.ndarray, by: np.ndarray, cover: np.ndarray, grey: float, covered: np.ndarray | None) -> None:
        """Fill a polygon's interior and blend its edge band (pixels ``bx``, ``by`` covered ``cover``)."""
        under = img[by, bx]
        inside = pts.shape[0] >= 3  # a polygon cut to the image may keep no interior, only band pixels at the edge
        if inside:
            cv2.fillPoly(img, [pts], grey, cv2.LINE_8, SHIFT)
        g = np.float32(grey)
        if covered is None:
            img[by, bx] = under + cover * (g - under)
            return
        prev = covered[by, bx]
        img[by, bx] = blend(under, cover, g, prev, self.grey)
        if inside:
            cv2.fillPoly(covered, [pts], 1.0, cv2.LINE_8, SHIFT)
        covered[by, bx] = np.minimum(prev + cover, 1.0)


def _within(uv: np.ndarray, w: int, h: int) -> bool:
    """Whether a polygon (vertices, px) lies within 2 px of the image's outermost pixel centres."""
    return bool(uv[:, 0].min() >= -2.0 and uv[:, 1].min() >= -2.0 and uv[:, 0].max() <= w + 1.0 and uv[:, 1].max() <= h + 1.0)


def _extent(uv: np.ndarray, w: int, h: int) -> PixelBox | None:
    """The pixel box a polygon (vertices in px) is drawn into, its anti-aliased rim included; None when off the image."""
    x0 = max(int(np.floor(uv[:, 0].min())) - 2, 0)
    y0 = max(int(np.floor(uv[:, 1].min())) - 2, 0)
    x1 = min(int(np.ceil(uv[:, 0].max())) + 3, w)
    y1 = min(int(np.ceil(uv[:, 1].max())) + 3, h)
    return None if x0 >= x1 or y0 >= y1 else (x0, y0, x1, y1)


def _runs(changed: np.ndarray) -> list[tuple[int, int]]:
    """The [start, stop) runs of True in a 1-D boolean array."""
    edges = np.flatnonzero(np.diff(np.concatenate(([False], changed, [False])).astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def _meet(a: PixelBox, b: PixelBox) -> bool:
    """Whether two pixel boxes share a pixel."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
