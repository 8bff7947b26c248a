"""The gripper's moving bodies: each one's outline in its own frame and their origins for a pose."""

from __future__ import annotations

import math

import numpy as np

from mvsim.schema import GripperConfig
from mvsim.sim.geometry import rectangle


def gripper_body_parts(g: GripperConfig) -> dict[str, np.ndarray]:
    """Each moving body's outline in its own frame, m: a jaw with its tip as one bar (their inner
    faces are one plane, so the object meets one face), inner face on the body's origin; the plunger."""
    t1 = g.reach + g.tip_length / 2.0
    a0 = g.reach - g.tip_length / 2.0 - g.jaw_length
    front = g.reach - g.plunger_setback
    return {
        "left": rectangle(a0, t1, 0.0, g.jaw_width),
        "right": rectangle(a0, t1, -g.jaw_width, 0.0),
        "plunger": rectangle(front - g.plunger_length, front, -g.plunger_width / 2.0, g.plunger_width / 2.0),
    }


def body_origins(x: float, y: float, angle: float, jaw_gap: float, plunger: float) -> tuple[tuple[float, float], ...]:
    """The origins of the stage, left jaw, right jaw and plunger bodies for a gripper pose, internal units."""
    c, s = math.cos(angle), math.sin(angle)
    return ((x, y), (x - s * jaw_gap, y + c * jaw_gap), (x + s * jaw_gap, y - c * jaw_gap), (x + c * plunger, y + s * plunger))


def carried(before: tuple[float, float, float], after: tuple[float, float, float], point: tuple[float, float]) -> tuple[float, float]:
    """How far the stage's material point at ``point`` moves when the stage goes from pose
    ``before`` to ``after`` (x, y, angle): turned about the stage and carried with it."""
    (ox, oy, th0), (bx, by, th) = before, after
    c, s = math.cos(th - th0), math.sin(th - th0)
    rx, ry = point[0] - ox, point[1] - oy
    return c * rx - s * ry + bx - point[0], s * rx + c * ry + by - point[1]


def distance_outside(px: float, py: float, poly: list[tuple[float, float]]) -> float:
    """Distance from a point to a convex polygon, 0 inside it."""
    n = len(poly)
    inside, best = True, math.inf
    area = sum(poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1] for i in range(n))
    for i in range(n):
        (ax, ay), (bx, by) = poly[i], poly[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        if (ex * (py - ay) - ey * (px - ax)) * area < 0.0:
            inside = False
        t = min(max(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        best = min(best, math.hypot(px - ax - t * ex, py - ay - t * ey))
    return 0.0 if inside else best


_ON_CORNER = 1e-6  # internal length (1 pm): a closest point this near a part's corner is on its edge


def penetrations(shapes: dict, corners: dict, stage: tuple[float, float, float], jaw_gap: float, plunger: float,
                 centre: tuple[float, float], radius: float, names: tuple[str, ...]) -> list[tuple[str, float, float, float, bool]]:
    """For each part in ``names``: how deep the undeformed disc (``centre``, ``radius``) reaches into
    it (negative: apart), the normal from the part towards the centre (world), and whether it meets a
    corner of the part (an edge, seen from above) rather than a face: each part's pymunk shape
    (``shapes``, its vertices ``corners``) queried in its own frame, the stage at pose ``stage``.
    Internal units (the plant's)."""
    bx, by, th = stage
    c, s = math.cos(th), math.sin(th)
    cx, cy = centre
    out = []
    for name in names:
        if name == "plunger":
            ox, oy = bx + c * plunger, by + s * plunger
        else:
            off = jaw_gap if name == "left" else -jaw_gap
            ox, oy = bx - s * off, by + c * off
        dx, dy = cx - ox, cy - oy
        q = shapes[name].point_query((c * dx + s * dy, -s * dx + c * dy))
        gx, gy = q.gradient
        px, py = q.point
        edge = any(abs(px - vx) < _ON_CORNER and abs(py - vy) < _ON_CORNER for vx, vy in corners[name])
        out.append((name, radius - q.distance, c * gx - s * gy, s * gx + c * gy, edge))
    return out
