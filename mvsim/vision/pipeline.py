"""Vision: frames in, measurements out (paper Sec. 3.2-3.5, Fig. 8, 11).

Everything here sees only a mono8 frame, the camera model (intrinsics and
pose, the camera's calibration) and the gripper's design dimensions. The
image x axis (u) runs along the gripper axis; +v is world -y.

:class:`Vision` keeps what one camera setup carries from frame to frame (the
flat field, the held axis, the jaws' last boxes and widths, the last blur)
and hands each measurement to the module of its concern:

- :mod:`~mvsim.vision.light`: flat field and exposure;
- :mod:`~mvsim.vision.axis`: the gripper axis and the turned view;
- :mod:`~mvsim.vision.positions`: the object's centre and ends, the jaws, the tip region;
- :mod:`~mvsim.vision.gap`: the gap between the jaws' faces (``GapMethod``) and their contact;
- :mod:`~mvsim.vision.contact`: the object against the jaws, the plunger's front.
"""

from __future__ import annotations

import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.schema import GripperConfig, VisionConfig
from mvsim.vision import contact, positions
from mvsim.vision.axis import HeldAxis, axis_angle
from mvsim.vision.features import Box, Gap, Jaws, Levels, Memory, View, levels
from mvsim.vision.gap import measure_gap
from mvsim.vision.light import FlatField

FLAT_FIELD_FRAMES = 4  # empty-view frames averaged for the flat field


class Vision:
    """Measurements on frames of one camera setup.

    Parameters
    ----------
    params : VisionConfig
        Thresholds, filter and gap method.
    gripper : GripperConfig
        The gripper's design dimensions (tip length, jaw width), m.
    """

    def __init__(self, params: VisionConfig, gripper: GripperConfig):
        self.p = params
        self.tip_length = gripper.tip_length  # m
        self.jaw_width = gripper.jaw_width  # m
        self.memory = Memory()
        self.light = FlatField()
        self.held_axis = HeldAxis(params)

    @property
    def widths(self) -> tuple[float, float] | None:
        """The jaws' widths, px, measured once (:meth:`measure_widths`; center_point)."""
        return self.memory.widths

    @property
    def blur_px(self) -> float:
        """The blur last measured at a jaw's outer edge, Gaussian sigma, px."""
        return self.memory.blur_px

    # -- the view: light and orientation ---------------------------------------------------
    def set_flat_field(self, frames: list[np.ndarray]) -> None:
        """Calibrate the backlight from frames of the empty view (no parts), as a flat-field correction."""
        self.light.set(frames)

    def observe(self, frame: np.ndarray, camera: Camera) -> View:
        """The frame made ready for measuring: light corrected (:meth:`correct_light`), then
        turned into the gripper's frame (:class:`~mvsim.vision.axis.HeldAxis`).

        Parameters
        ----------
        frame : numpy.ndarray
            Mono8 image (h, w).
        camera : Camera
            The camera it was taken with.

        Returns
        -------
        View
            The frame, the gripper axis' angle (rad) and the image-to-view map.
        """
        return self.held_axis.view(self.correct_light(frame), camera)

    def correct_light(self, frame: np.ndarray) -> np.ndarray:
        """The frame with the backlight made uniform and its exposure brought back to the flat field's."""
        return self.light.correct(frame)

    def axis(self, frame: np.ndarray) -> float:
        """The gripper axis' angle in a frame, rad (from +u towards +v)."""
        return axis_angle(frame, self.p)

    # -- grey levels and positions ---------------------------------------------------------
    def levels(self, frame: np.ndarray) -> Levels:
        """Background, object and jaw grey levels of a frame."""
        return levels(frame, self.p)

    def find_object(self, frame: np.ndarray) -> Box:
        """Box of the object: the largest blob of object grey (tracked from the previous frame)."""
        return positions.find_object(frame, self.p, self.memory)

    def object_centre(self, frame: np.ndarray, lv: Levels | None = None) -> tuple[float, float, float]:
        """Sub-pixel (u, v) of the object, the centroid of its coverage, and its area, px^2."""
        return positions.object_centre(frame, self.p, lv, self.memory)

    def object_length(self, frame: np.ndarray, lv: Levels | None = None) -> float:
        """The object's extent along v (the squeeze axis) through its centre, px (see :meth:`object_ends`)."""
        top, bottom = self.object_ends(frame, lv)
        return bottom - top

    def object_ends(self, frame: np.ndarray, lv: Levels | None = None) -> tuple[float, float]:
        """The rows of the object's two ends along v through its centre, px (:func:`~mvsim.vision.positions.object_ends`)."""
        return positions.object_ends(frame, self.p, self.memory.blur_px, lv, self.memory)

    def object_length_threshold(self, frame: np.ndarray) -> float:
        """The original generation's length: the raw frame thresholded, whole pixels."""
        return positions.object_length_threshold(frame, self.p)

    def find_jaws(self, frame: np.ndarray, lv: Levels | None = None, camera: Camera | None = None) -> Jaws:
        """The two jaw bars, their front and centre lines, sub-pixel (tracked from the previous frame)."""
        return positions.find_jaws(frame, self.p, self.memory, self.tip_length, lv, camera)

    def tip_region(self, frame: np.ndarray, camera: Camera, jaws: Jaws) -> Box:
        """The cropped tip region: whole jaws across, the tips' columns along."""
        return positions.tip_region(frame, self.tip_length, camera, jaws)

    # -- gap and contact -------------------------------------------------------------------
    def gap(self, frame: np.ndarray, camera: Camera, jaws: Jaws | None = None, lv: Levels | None = None) -> Gap:
        """Gap between the jaws' inner faces by the configured method, px (:func:`~mvsim.vision.gap.measure_gap`)."""
        lv = lv or self.levels(frame)
        jaws = jaws or self.find_jaws(frame, lv, camera)
        return measure_gap(frame, camera, jaws, lv, self.p, self.memory, self.tip_length)

    def measure_widths(self, frame: np.ndarray, camera: Camera, jaws: Jaws | None = None) -> tuple[float, float]:
        """Measure and keep the binarized jaws' widths (the paper's tip length), px."""
        saved = self.memory.widths
        self.memory.widths = (0.0, 0.0)
        try:
            g = self.gap(frame, camera, jaws)
        finally:
            self.memory.widths = saved
        self.memory.widths = (g.upper_width, g.lower_width)
        self.memory.widths_scale = camera.position_resolution
        return self.memory.widths

    def object_touches_jaws(self, frame: np.ndarray, jaws: Jaws) -> bool:
        """Whether object-grey pixels lie within 2 px of either jaw (no background between)."""
        return contact.object_touches_jaws(frame, jaws, self.p, self.memory.blur_px)

    def plunger_front(self, frame: np.ndarray, jaws: Jaws) -> float:
        """u of the plunger's front face between the jaws, px."""
        return contact.plunger_front(frame, jaws, self.p)
