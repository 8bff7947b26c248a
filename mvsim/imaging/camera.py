"""Pinhole top-view camera: projection, resolution and field of view (paper Eq. 1-4, 7).

The camera looks straight down (-z). Its frame has X along world x and Y
along world -y, so that world +y points up in the image; pixel centres sit
at integer (u, v), as in OpenCV.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from mvsim.schema import CameraConfig


@dataclass(frozen=True)
class Camera:
    """Camera intrinsics and position.

    Parameters
    ----------
    focal_length : float
        f, m.
    pixel_size : float
        p_z, m (square pixels).
    resolution : tuple of int
        (w, h), px.
    principal_point : tuple of float
        (u0, v0), px.
    position : tuple of float
        Optical centre (x, y, z) in the world, m.
    plane_z : float
        Height of the imaged plane (the gripper's top face), m.
    f_number : float or None
        Working f-number N of the lens; None = a pinhole, sharp at every depth.
    focus_distance : float
        Optical centre to the plane in focus, m.
    wavelength : float
        Of the illumination, m (diffraction).
    """

    focal_length: float
    pixel_size: float
    resolution: tuple[int, int]
    principal_point: tuple[float, float]
    position: tuple[float, float, float]
    plane_z: float
    f_number: float | None = None
    focus_distance: float = 0.0
    wavelength: float = 550e-9

    @classmethod
    def from_config(cls, cfg: CameraConfig, plane_z: float) -> "Camera":
        w, h = (int(r) for r in cfg.resolution)
        pp = cfg.principal_point
        u0, v0 = ((w - 1) / 2.0, (h - 1) / 2.0) if pp is None else (float(pp[0]), float(pp[1]))
        return cls(
            focal_length=float(cfg.focal_length),
            pixel_size=float(cfg.pixel_size),
            resolution=(w, h),
            principal_point=(u0, v0),
            position=tuple(float(p) for p in cfg.position),
            plane_z=float(plane_z),
            f_number=None if cfg.optics.f_number is None else float(cfg.optics.f_number),
            focus_distance=float(cfg.position[2] - plane_z if cfg.optics.focus_distance is None else cfg.optics.focus_distance),
            wavelength=float(cfg.optics.wavelength),
        )

    def moved(self, dx: float, dy: float) -> "Camera":
        """The camera carried by (dx, dy) m in the world plane (camera tracking), looking as before."""
        x, y, z = self.position
        return replace(self, position=(x + dx, y + dy, z))

    def optics(self) -> "Camera":
        """The camera without its position in the world plane: a tracking camera is the same camera moved."""
        return replace(self, position=(0.0, 0.0, self.position[2]))

    def zoomed(self, focal_length: float, distance: float, focus_distance: float | None = None) -> "Camera":
        """The camera after camera control: new f, Zc = ``distance`` (m) and the lens focused at
        ``focus_distance`` (m; None = on the same world height as before)."""
        x, y, z = self.position
        z_new = self.plane_z + distance
        focus = self.focus_distance + (z_new - z) if focus_distance is None else focus_distance
        return replace(self, focal_length=focal_length, position=(x, y, z_new), focus_distance=focus)

    @property
    def focal_plane_z(self) -> float:
        """World height of the plane in focus, m."""
        return self.position[2] - self.focus_distance

    def blur_sigma(self, z_low: float, z_high: float) -> float:
        """Lens blur of an outline spanning heights [z_low, z_high] (m), as a Gaussian sigma, px.

        Defocus from the part of the outline nearest the focal plane: the
        thin-lens blur disc c = (f^2 / N) |1/Z_f - 1/Z| has sigma c / 4; the
        Airy disc adds 0.42 lambda N in quadrature. 0 for a pinhole.
        """
        if self.f_number is None:
            return 0.0
        zf = self.focal_plane_z
        z = min(max(zf, z_low), z_high)  # the outline's height nearest focus
        depth = self.position[2] - z
        disc = self.focal_length**2 / self.f_number * abs(1.0 / self.focus_distance - 1.0 / depth)
        airy = 0.42 * self.wavelength * self.f_number
        return math.hypot(disc / 4.0, airy) / self.pixel_size

    @classmethod
    def views(cls, cfg: CameraConfig, plane_z: float) -> tuple["Camera", "Camera"]:
        """The camera before and after camera control (``cfg.zoom``)."""
        before = cls.from_config(cfg, plane_z)
        return before, before.zoomed(cfg.zoom.focal_length, cfg.zoom.distance, cfg.zoom.focus_distance)

    @property
    def gain(self) -> float:
        """G_x = f / p_z, px per unit of X/Z (Eq. 4)."""
        return self.focal_length / self.pixel_size

    @property
    def depth(self) -> float:
        """Z_c, distance from the optical centre to the imaged plane, m."""
        return self.position[2] - self.plane_z

    @property
    def position_resolution(self) -> float:
        """dL/dP = Z_c / G_x, m per px (Eq. 3)."""
        return self.depth / self.gain

    def force_resolution(self, stiffness: float) -> float:
        """dF/dP = k Z_c / G_x, N per px, for a calibration slope k in N/m (Eq. 7)."""
        return abs(stiffness) * self.position_resolution

    @property
    def field_of_view(self) -> tuple[float, float]:
        """(width, height) of the imaged plane, m: the gripper motion range."""
        w, h = self.resolution
        return (w * self.position_resolution, h * self.position_resolution)

    @property
    def intrinsic_matrix(self) -> np.ndarray:
        """K such that [u, v, 1]^T ~ K [X, Y, Z]^T in the camera frame."""
        u0, v0 = self.principal_point
        return np.array([[self.gain, 0.0, u0], [0.0, self.gain, v0], [0.0, 0.0, 1.0]])

    def project3d(self, points: np.ndarray) -> np.ndarray:
        """World points (N, 3), m -> pixels (N, 2), by Eq. 1 with each point's own Z."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        cx, cy, cz = self.position
        z = cz - p[:, 2]
        if np.any(z <= 0):
            raise ValueError("a point lies at or above the camera")
        u0, v0 = self.principal_point
        u = self.gain * (p[:, 0] - cx) / z + u0
        v = self.gain * (cy - p[:, 1]) / z + v0
        return np.stack([u, v], axis=1)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 2) on the imaged plane, m -> pixels (N, 2)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        s = self.gain / self.depth
        cx, cy, _ = self.position
        u0, v0 = self.principal_point
        return np.stack([s * (p[:, 0] - cx) + u0, s * (cy - p[:, 1]) + v0], axis=1)

    def backproject(self, pixels: np.ndarray, depth: float | None = None) -> np.ndarray:
        """Pixels (N, 2) -> world (x, y) at camera depth ``depth`` (m; default Z_c)."""
        q = np.asarray(pixels, dtype=float).reshape(-1, 2)
        z = self.depth if depth is None else depth
        s = z / self.gain
        cx, cy, _ = self.position
        u0, v0 = self.principal_point
        return np.stack([cx + s * (q[:, 0] - u0), cy - s * (q[:, 1] - v0)], axis=1)

    def contains(self, points: np.ndarray, margin_px: float = 0.0) -> bool:
        """True when every plane point (N, 2), m, images inside the frame."""
        uv = self.project(points)
        w, h = self.resolution
        lo, hi_u, hi_v = -0.5 + margin_px, w - 0.5 - margin_px, h - 0.5 - margin_px
        return bool(np.all((uv[:, 0] >= lo) & (uv[:, 0] <= hi_u) & (uv[:, 1] >= lo) & (uv[:, 1] <= hi_v)))
