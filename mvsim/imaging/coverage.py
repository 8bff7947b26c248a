"""Pixel coverage of polygon outlines: the signed distance of a thin band of pixels to an outline,
and the exact area of a box aligned with the pixel grid (the renderer's anti-aliasing)."""

from __future__ import annotations

import math

import numpy as np

def band_signed_distance(px: np.ndarray, seg: np.ndarray, poly: np.ndarray, span_px: float = 3.0) -> np.ndarray:
    """Signed distance (P,) of points (P, 2) to a closed polygon (E, 2); < 0 inside.

    ``seg`` (P,) names a segment within ``span_px`` (along the outline) of each
    point's nearest one; the nearest is searched among it and its neighbours.
    """
    e = poly.shape[0]
    ax, ay = poly[:, 0], poly[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    len2 = np.maximum(ex * ex + ey * ey, 1e-24)
    orient = 1.0 if float(np.dot(ax, np.roll(ay, -1)) - np.dot(np.roll(ax, -1), ay)) > 0 else -1.0
    # The neighbours a span of span_px covers.
    reach = min(int(math.ceil(span_px / math.sqrt(float(len2.min())))), (e - 1) // 2) if span_px > 3.0 else (1 if len2.min() >= 9.0 else 2)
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


CONVEX_MAX_VERTICES = 8  # a convex outline up to this many vertices takes its exact signed distance over all edges


def is_small_convex(poly: np.ndarray) -> bool:
    """A convex outline of at most CONVEX_MAX_VERTICES vertices (a jaw or the plunger, turned or not)."""
    e = poly.shape[0]
    if e < 3 or e > CONVEX_MAX_VERTICES:
        return False
    d = np.roll(poly, -1, axis=0) - poly
    cross = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
    return bool(np.all(cross > 0) or np.all(cross < 0))


def convex_signed_distance(px: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Exact signed distance (P,) of points (P, 2) to a small convex polygon (E, 2); < 0 inside.

    A convex polygon is the intersection of its edges' half-planes: inside, the distance to the
    outline is the nearest edge line's (the largest signed line distance); outside, it is the
    nearest segment's. One pass per edge, no search for the nearest."""
    nxt = np.roll(poly, -1, axis=0)
    area2 = float(np.dot(poly[:, 0], nxt[:, 1]) - np.dot(nxt[:, 0], poly[:, 1]))
    orient = 1.0 if area2 > 0 else -1.0
    x, y = px[:, 0], px[:, 1]
    line = None
    d2 = None
    for (ax, ay), (bx, by) in zip(poly.tolist(), nxt.tolist()):
        ex, ey = bx - ax, by - ay
        len2 = max(ex * ex + ey * ey, 1e-24)
        dx, dy = x - ax, y - ay
        s = (orient / math.sqrt(len2)) * (dx * ey - dy * ex)
        line = s if line is None else np.maximum(line, s)
        t = np.clip((dx * ex + dy * ey) / len2, 0.0, 1.0)
        qx, qy = dx - t * ex, dy - t * ey
        q = qx * qx + qy * qy
        d2 = q if d2 is None else np.minimum(d2, q)
    return np.where(line > 0, np.sqrt(d2), line)


def blend(under: np.ndarray, share: np.ndarray, grey: np.float32, prev: np.ndarray, background: float) -> np.ndarray:
    """A shape covering ``share`` of pixels that hold ``under``, of which earlier shapes cover ``prev``.

    Where an earlier edge shares the pixel and the two fit in it, they abut: the new shape
    takes the pixel's background, as a camera sees two bodies side by side. Elsewhere it lies
    over what is there (an interior it overlaps)."""
    over = under + share * (grey - under)
    abut = (prev > 0.0) & (prev < 1.0) & (prev + share <= 1.0 + 1e-6)
    if abut.any():
        over = np.where(abut, under + share * (grey - np.float32(background)), over)
    return over


SMOOTH_TURN = math.radians(8.0)
STAR_SPAN_PX = 4.0  # px along a star-shaped outline between a band pixel's angular segment and its nearest


def is_smooth(poly: np.ndarray) -> bool:
    """A convex-ish outline turning by less than 8 degrees at every vertex (the object's)."""
    if poly.shape[0] < 12:
        return False
    e = np.roll(poly, -1, axis=0) - poly
    a = np.arctan2(e[:, 1], e[:, 0])
    turn = np.abs((np.diff(np.concatenate([a, a[:1]])) + np.pi) % (2 * np.pi) - np.pi)
    return bool(turn.max() < SMOOTH_TURN)


def star_angles(poly: np.ndarray):
    """(centroid, angle of vertex 0, direction, vertex angles from vertex 0) when the outline is
    star-shaped about its vertex centroid, its vertices in angular order; else None."""
    c = poly.mean(axis=0)
    a = np.arctan2(poly[:, 1] - c[1], poly[:, 0] - c[0])
    for direction in (1.0, -1.0):
        rel = np.mod(direction * (a - a[0]), 2 * np.pi)
        if np.all(np.diff(rel) > 0):
            return c, a[0], direction, rel
    return None


def smooth_signed_distance(px: np.ndarray, seg: np.ndarray, poly: np.ndarray) -> np.ndarray:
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


def is_pixel_aligned_box(uv: np.ndarray) -> bool:
    if uv.shape[0] != 4:
        return False
    # In plain Python: numpy's overhead on four points was a tenth of a frame's rendering.
    pts = uv.tolist()
    return all(abs(b[0] - a[0]) < 1e-9 or abs(b[1] - a[1]) < 1e-9 for a, b in zip(pts, pts[1:] + pts[:1]))


def interval_cover(centres: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Length of [lo, hi] inside each pixel [c - 0.5, c + 0.5], px."""
    return np.clip(np.minimum(centres + 0.5, hi) - np.maximum(centres - 0.5, lo), 0.0, 1.0)
