"""Plain 2D top-view geometry handed from the plant to the renderer.

A scene knows nothing of the physics engine: polygons in world metres on the
imaged plane, each with a grey level, drawn in order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Shape:
    """A filled polygon: ``polygon`` (N, 2) in m, ``grey`` 0-255; its outline spans the
    world heights ``heights`` (low, high), m, which set its defocus."""

    name: str
    polygon: np.ndarray
    grey: int
    heights: tuple[float, float]


@dataclass(frozen=True)
class Scene:
    """Shapes drawn back to front."""

    shapes: tuple[Shape, ...]

    def get(self, name: str) -> Shape:
        for shape in self.shapes:
            if shape.name == name:
                return shape
        raise KeyError(name)
