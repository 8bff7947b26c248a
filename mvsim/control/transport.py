"""Pick and place (paper Sec. 6: "grasped with an accurate position and force control and then
released to another position"): after the hold, the stage carries the grasped object to
``place.position`` through the camera, the force loop still closed, and the release lets it go
there (``task=pick_place``).

The place is a world point; the camera model (the calibration: focal length, pixel size, pose)
maps it into the image, and the stage is driven on the error between it and the object's centre
as the vision measures it in each frame, like gripper positioning. The jaws' faces' friction
(``object.tip_friction``) is what carries the object along them: without it a grasp could only
push it across.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from mvsim.control.controllers import make_controller
from mvsim.control.episode import Loop, StageBase, Step
from mvsim.control.release import Release
from mvsim.control.stages import CameraControl, ForceControl, GripperPosition, Hold, JawPosition, _ForceLoop, _Settle
from mvsim.schema import Stage


class Transport(_ForceLoop):
    """Carry the held object to ``place.position``: the stage on the measured object-to-place
    error in the image (one controller per world axis), the jaws on the force loop; ends after
    ``place.settle_time`` within ``place.band_px``."""

    name = Stage.transport.name

    def start(self, loop: Loop) -> None:
        cfg = loop.cfg
        self.timeout = cfg.place.timeout
        limit = cfg.place.max_velocity
        self.cx = make_controller(cfg.controller.gripper, loop.hz, limit)
        self.cy = make_controller(cfg.controller.gripper, loop.hz, limit)
        self.settle = _Settle(cfg.place.settle_time, loop.period)
        self.place = np.array([[cfg.place.position[0], cfg.place.position[1], cfg.object.position[2]]])

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        force, measured, view, lv = self.measure_view(loop, frame)  # one view and its levels for the force and the object
        cam = loop.frame_camera
        res = cam.position_resolution
        ou, ov = view.to_image(*loop.vision.object_centre(view.frame, lv)[:2])
        pu, pv = (float(c) for c in cam.project3d(self.place)[0])
        eu, ev = pu - ou, pv - ov  # px: where the object has to go
        # World x along u, y against v; the controllers' limits are the transport's speed.
        vx, vy = self.cx.update(eu * res), self.cy.update(-ev * res)
        speed = math.hypot(vx, vy)
        if speed > loop.cfg.place.max_velocity:
            vx, vy = vx * loop.cfg.place.max_velocity / speed, vy * loop.cfg.place.max_velocity / speed
        done = self.settle.update(max(abs(eu), abs(ev)) <= loop.cfg.place.band_px)
        command = self.command(loop, force)
        if not done:
            command = replace(command, vx=vx, vy=vy)
        measured.update({"object_u": ou, "object_v": ov, "place_u": pu, "place_v": pv, "place_error_u_px": eu, "place_error_v_px": ev})
        return Step(command, done, measured)


def pick_place_stages() -> list[StageBase]:
    """The episode with the transport between hold and release."""
    return [GripperPosition(), CameraControl(), JawPosition(), ForceControl(), Hold(), Transport(), Release()]
