"""The edge band of a convex outline found from its half-planes (and its disc), row by row.

A convex region is the intersection of half-planes n.q <= b (and, for the object, a
disc): grown or shrunk by a margin, it stays such an intersection, and its span on a
pixel row is a closed form. The band of pixels whose centres are within ``margin`` of
the outline is the grown region's span minus the shrunk one's, on every row: no
drawing of the outline and search for the pixels it marked, and for the object's
polygon each band pixel's outline segment follows from its angle about the disc
(the polygon's vertices are at equal angles about it).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.imaging.coverage import STAR_SPAN_PX, band_signed_distance, is_smooth, smooth_signed_distance, star_angles
from mvsim.sim.scene import Disc

SHIFT = 8  # fractional bits OpenCV uses for vertex coordinates
Planes = list[tuple[float, float, float]]  # (nx, ny, b), px: the region is n.q <= b, |n| = 1


class DiscPx(NamedTuple):
    """A :class:`~mvsim.sim.scene.Disc` in the image: centre (u, v) and radius, px; its flats as
    ``planes``; its polygon's vertex k at world angle ``start + k 2 pi / vertices`` (rad)."""

    centre: tuple[float, float]
    radius: float
    planes: Planes
    start: float
    vertices: int
    chord: float  # px: a chord of one vertex step, as far as the polygon lies inside the outline (a corner it cuts)


def disc_in_pixels(disc: Disc, camera: Camera) -> DiscPx | None:
    """``disc`` (m) as ``camera`` images it: the top-view projection is a similarity, y flipped.
    None for a cut through the centre (its polygon is no longer the disc's vertices on rays)."""
    if any(u >= disc.radius for nx, ny, u in disc.cuts if (nx, ny) != (0.0, 0.0)):
        return None
    s = camera.gain / camera.depth
    (cu, cv), = camera.project(np.array([disc.centre]))
    planes = []
    for nx, ny, u in disc.cuts:
        # A flat keeps m.(p - c) <= R - u for m = -n, the outward normal: (-nx, ny) in the image.
        norm = math.hypot(nx, ny)
        if norm == 0.0:
            continue  # no direction: disc_outline cuts nothing with it either
        mx, my = -nx / norm, ny / norm
        planes.append((mx, my, s * (disc.radius - u) / norm + mx * cu + my * cv))
    r = s * disc.radius
    return DiscPx((float(cu), float(cv)), float(r), planes, float(disc.start), int(disc.vertices), 2.0 * r * math.sin(math.pi / disc.vertices))


def clipped(uv: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
    """The polygon (vertices, px) cut to ``box`` (x0, y0, x1, y1) (Sutherland-Hodgman, one side at a time)."""
    p = uv
    for axis, bound, below in ((0, box[0], False), (0, box[2], True), (1, box[1], False), (1, box[3], True)):
        if p.shape[0] == 0:
            break
        v = p[:, axis]
        inside = v <= bound if below else v >= bound
        if inside.all():
            continue
        q = np.roll(p, -1, axis=0)
        crossing = inside != np.roll(inside, -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(crossing, (bound - v) / (q[:, axis] - v), 0.0)
        # Each edge gives its start if inside, then where it crosses the side.
        p = np.stack([p, p + t[:, None] * (q - p)], axis=1)[np.stack([inside, crossing], axis=1)]
    return p


def polygon_planes(uv: np.ndarray) -> Planes:
    """The half-planes (unit outward normals) of a convex polygon's edges, px."""
    nxt = np.roll(uv, -1, axis=0)
    orient = 1.0 if float(np.dot(uv[:, 0], nxt[:, 1]) - np.dot(nxt[:, 0], uv[:, 1])) > 0 else -1.0
    planes = []
    for (ax, ay), (bx, by) in zip(uv.tolist(), nxt.tolist()):
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        if length < 1e-12:
            continue
        nx, ny = orient * ey / length, -orient * ex / length
        planes.append((nx, ny, nx * ax + ny * ay))
    return planes


def _row_spans(y: np.ndarray, disc: DiscPx | None, planes: Planes, grow: float) -> tuple[np.ndarray, np.ndarray]:
    """Each row's [lo, hi] (px, float) of the region grown by ``grow`` px (shrunk when < 0); lo > hi: empty."""
    lo = np.full(y.shape, -np.inf)
    hi = np.full(y.shape, np.inf)
    if disc is not None:
        r = disc.radius + grow
        # A disc shrunk past its centre is empty.
        h2 = r * r - (y - disc.centre[1]) ** 2 if r > 0.0 else np.full(y.shape, -1.0)
        half = np.sqrt(np.maximum(h2, 0.0))
        lo = np.where(h2 >= 0.0, disc.centre[0] - half, np.inf)
        hi = np.where(h2 >= 0.0, disc.centre[0] + half, -np.inf)
    for nx, ny, b in planes:
        rhs = b + grow - ny * y
        if nx > 1e-12:
            hi = np.minimum(hi, rhs / nx)
        elif nx < -1e-12:
            lo = np.maximum(lo, rhs / nx)
        else:
            hi = np.where(rhs >= 0.0, hi, -np.inf)
    return lo, hi


def band_pixels(box: tuple[int, int, int, int], disc: DiscPx | None, planes: Planes, outside: float, inside: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixels (x, y) of ``box`` (x0, y0, x1, y1) in the region grown by ``outside`` px and not in it
    shrunk by ``inside`` px: every pixel whose centre lies within both of the outline, each once."""
    x0, y0, x1, y1 = box
    y = np.arange(y0, y1, dtype=float)
    lo, hi = _row_spans(y, disc, planes, outside)
    a = np.clip(np.ceil(lo), x0, x1).astype(np.int64)  # first pixel of the grown span
    b = np.clip(np.floor(hi) + 1.0, x0, x1).astype(np.int64)  # one past its last
    b = np.maximum(a, b)
    lo, hi = _row_spans(y, disc, planes, -inside)
    c = np.clip(np.ceil(lo), a, b).astype(np.int64)  # the shrunk span, within the grown one
    d = np.clip(np.floor(hi) + 1.0, a, b).astype(np.int64)
    empty = c >= d
    c, d = np.where(empty, b, c), np.where(empty, b, d)
    # Each row: [a, c) left of the shrunk span, [d, b) right of it.
    starts = np.concatenate([a, d])
    counts = np.concatenate([c - a, b - d])
    rows = np.concatenate([y, y]).astype(np.int64)
    total = int(counts.sum())
    first = np.cumsum(counts) - counts
    bx = np.repeat(starts - first, counts) + np.arange(total)
    by = np.repeat(rows, counts)
    return bx, by


def disc_segments(bx: np.ndarray, by: np.ndarray, disc: DiscPx) -> np.ndarray:
    """The polygon segment (k: from vertex k to k + 1) that each pixel's ray from the disc's centre crosses."""
    step = 2.0 * math.pi / disc.vertices
    # World angle of the pixel about the centre: the image's v runs along world -y.
    world = np.arctan2(disc.centre[1] - by, bx - disc.centre[0])
    return (np.floor(np.mod(world - disc.start, 2.0 * math.pi) / step).astype(np.int64)) % disc.vertices


def marked_band(labels: np.ndarray, uv: np.ndarray, pts: np.ndarray, extent: tuple[int, int, int, int]):
    """The band of a polygon with no half-plane form: marked by drawing its outline 3 px wide,
    and each marked pixel's signed distance; (None, None, None) when none is on the image.
    ``labels``: an all-zero uint16 scratch image of the frame's size, left all zero; ``pts``: the
    vertices in OpenCV's fixed point (SHIFT fractional bits)."""
    x0, y0, x1, y1 = extent
    smooth = is_smooth(uv)
    star = star_angles(uv) if uv.shape[0] >= 12 else None
    if star is not None:
        # A star-shaped outline's segment follows from the pixel's angle about the centroid.
        cv2.polylines(labels, [pts], True, 1, 3, cv2.LINE_8, SHIFT)
    else:
        for i in range(pts.shape[0]):
            # Each outline segment marks the 3 px band around it with its index + 1.
            cv2.line(labels, tuple(pts[i]), tuple(pts[(i + 1) % pts.shape[0]]), i + 1, 3, cv2.LINE_8, SHIFT)
    found = cv2.findNonZero(labels[y0:y1, x0:x1])
    if found is None:
        return None, None, None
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
    if smooth:
        return bx, by, smooth_signed_distance(centres, seg, uv)
    # A band pixel's angular segment lies within a few px of its nearest (where a flat
    # meets the arc, about the band's width along the outline): search that far.
    return bx, by, band_signed_distance(centres, seg, uv, 3.0 if star is None else STAR_SPAN_PX)
