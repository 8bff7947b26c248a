"""Image generation: a scene of plain polygons -> the camera's mono8 frame.

The scene's outlines are drawn as radiance on a :class:`~mvsim.imaging.canvas.Canvas`
(anti-aliased by exact pixel coverage), then exposed by the sensor
(:mod:`mvsim.imaging.sensor`): noise, gain, the ADC, or, for an ideal sensor,
rounding only.
"""

from __future__ import annotations

import cv2
import numpy as np

from mvsim.imaging.band import disc_in_pixels
from mvsim.imaging.camera import Camera
from mvsim.imaging.canvas import Canvas, Outline
from mvsim.imaging.sensor import Draw, Exposure, FrameSource
from mvsim.schema import CameraConfig, IlluminationConfig, SensorConfig
from mvsim.sim.scene import Scene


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
        self.canvas = Canvas((h, w), background, blur_sigma)
        self._blank = np.full((h, w), int(background), dtype=np.uint8)
        self._frame: np.ndarray | None = None  # render_into's buffer
        self._frame_dirty: list[tuple[int, int, int, int]] = []  # where it differs from the blank view
        self._frame_current = False  # whether render_into's buffer holds the canvas as it is

    @classmethod
    def for_camera(cls, cfg: CameraConfig, background: int, rng: np.random.Generator, noise_std: float | None = None) -> "Renderer":
        """The renderer of camera ``cfg``'s sensor, blur and illumination; ``noise_std`` replaces its Gaussian noise."""
        noise = cfg.noise_std if noise_std is None else noise_std
        return cls(tuple(cfg.resolution), background, noise, cfg.blur_sigma, rng, cfg.sensor, cfg.illumination)

    @property
    def source(self) -> FrameSource | None:
        """What the last frame is made from, valid until the next frame (None: it is its radiance rounded)."""
        return None if self.exposure.identity else FrameSource(self.exposure, self.canvas.radiance, self.draws)

    def render(self, scene: Scene, camera: Camera) -> np.ndarray:
        """The mono8 frame (h, w) of ``scene`` as ``camera`` sees it (a new array)."""
        return self._render(self._outlines(scene, camera), camera, self._blank.copy(), fresh=True)

    def render_into(self, scene: Scene, camera: Camera) -> np.ndarray:
        """Like :meth:`render`, into one buffer kept by the renderer and overwritten by the
        next call: only the pixels that changed are written, no full-frame copy."""
        outlines = self._outlines(scene, camera)
        moved = self.canvas.moved(outlines, camera)
        if self._frame_current and self.exposure.identity and moved == []:
            # The scene as last drawn into the buffer, and no noise: the buffer already holds its frame.
            return self._frame
        if self._frame is None:
            self._frame = self._blank.copy()
            self._frame_current = False
        return self._render(outlines, camera, self._frame, fresh=False, moved=moved)

    @staticmethod
    def _outlines(scene: Scene, camera: Camera) -> list[Outline]:
        return [(shape.name, float(shape.grey), camera.project(shape.polygon), tuple(shape.heights), None if shape.disc is None else disc_in_pixels(shape.disc, camera)) for shape in scene.shapes]

    def _render(self, outlines: list[Outline], camera: Camera, frame: np.ndarray, fresh: bool, moved: list[int] | None | str = "unknown") -> np.ndarray:
        if camera.resolution != self.resolution:
            raise ValueError(f"renderer is {self.resolution} px, camera is {camera.resolution} px")
        if moved == "unknown":
            moved = self.canvas.moved(outlines, camera)
        buffer_current = not fresh and self._frame_current
        touched = None
        if moved != []:
            # (Nothing moved by more than the tolerance: the canvas is this scene's radiance already.)
            touched = self.canvas.draw(outlines, camera, moved)
            self._frame_current = False  # render_into's buffer holds an earlier canvas now
        boxes = self.canvas.boxes
        w, h = self.resolution
        if not self.exposure.identity:
            self.draws = self.exposure.draws(self._rng)
            frame[...] = self.exposure.expose(self.canvas.radiance, self.draws, self.canvas.boxes, self.canvas.grey)
            dirty = [(0, 0, w, h)]
        else:
            if buffer_current and touched is not None:
                # The buffer holds the canvas as it was: only the redrawn shapes' old and new boxes differ.
                write = touched
            else:
                if not fresh:
                    for x0, y0, x1, y1 in self._frame_dirty:
                        frame[y0:y1, x0:x1] = self._blank[y0:y1, x0:x1]
                write = boxes
            for x0, y0, x1, y1 in write:
                # Without noise every value is a blend of grey levels in [0, 255]: round only.
                frame[y0:y1, x0:x1] = cv2.convertScaleAbs(self.canvas.radiance[y0:y1, x0:x1])
            dirty = boxes
        if not fresh:
            self._frame_dirty = dirty
            self._frame_current = True
        return frame

