"""Plain 2D top-view geometry handed from the plant to the renderer.

A scene knows nothing of the physics engine: polygons in world metres on the
imaged plane, each with a grey level, drawn in order. The object's polygon is
the outline of a :class:`Disc` flattened by its contacts, which the shape also
carries, so that the renderer can find the polygon's edge band from the disc.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np


def disc_outline(center: tuple[float, float], radius: float, cuts: list[tuple[float, float, float]], vertices: int, start: float = 0.0) -> np.ndarray:
    """Closed outline (vertices, 2), m, of a disc of ``radius`` flattened by ``cuts``.

    Each cut (nx, ny, u) is a flat contact: the plane u (m) inside the disc,
    facing the unit normal (nx, ny) that points from the part into the
    object. Vertices at equal angles from ``start`` (rad); one that falls on
    a flat lies on its plane, so a flat spanning two vertices is exact.
    """
    a = np.arange(vertices) * (2.0 * np.pi / vertices) + start
    d = np.stack([np.cos(a), np.sin(a)], axis=1)
    r = np.full(vertices, float(radius))
    for nx, ny, u in cuts:
        facing = -(d[:, 0] * nx + d[:, 1] * ny)  # along the direction towards the part
        on = facing > 0.0
        r[on] = np.minimum(r[on], (radius - u) / facing[on])
    return np.stack([center[0] + r * d[:, 0], center[1] + r * d[:, 1]], axis=1)


@dataclass(frozen=True)
class Disc:
    """A disc of ``radius`` (m) about ``centre`` (m) flattened by ``cuts`` (see :func:`disc_outline`),
    outlined by ``vertices`` vertices at equal angles from ``start`` (rad)."""

    centre: tuple[float, float]
    radius: float
    cuts: tuple[tuple[float, float, float], ...]
    vertices: int
    start: float

    @cached_property
    def outline(self) -> np.ndarray:
        """The outline polygon (vertices, 2), m (read-only: it is built once)."""
        pts = disc_outline(self.centre, self.radius, list(self.cuts), self.vertices, self.start)
        pts.flags.writeable = False
        return pts


@dataclass(frozen=True)
class Shape:
    """A filled polygon: ``polygon`` (N, 2) in m, ``grey`` 0-255; its outline spans the
    world heights ``heights`` (low, high), m, which set its defocus. ``disc``: the disc
    whose outline ``polygon`` is (None: a plain polygon)."""

    name: str
    polygon: np.ndarray
    grey: int
    heights: tuple[float, float]
    disc: Disc | None = None

    def __post_init__(self):
        # The renderer draws a disc's band from the disc and its interior from the polygon: they must agree.
        if self.disc is not None and self.polygon is not self.disc.outline:
            raise ValueError(f"shape {self.name!r}: its polygon is not its disc's outline (move both with Shape.moved)")

    def moved(self, offset) -> "Shape":
        """The shape carried by ``offset`` (dx, dy), m."""
        dx, dy = (float(v) for v in offset)
        if self.disc is None:
            return replace(self, polygon=self.polygon + np.array([dx, dy]))
        d = self.disc
        disc = replace(d, centre=(d.centre[0] + dx, d.centre[1] + dy))
        return replace(self, polygon=disc.outline, disc=disc)


@dataclass(frozen=True)
class Scene:
    """Shapes drawn back to front."""

    shapes: tuple[Shape, ...]

    def get(self, name: str) -> Shape:
        for shape in self.shapes:
            if shape.name == name:
                return shape
        raise KeyError(name)
