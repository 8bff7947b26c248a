"""Pick and place (paper Sec. 6: "grasped with an accurate position and force control and then
released to another position"): after the hold, the stage carries the grasped object to
``place.position`` through the camera, the force loop still closed, and the release lets it go
there (``task=pick_place``).

The place is a world point; the camera model (the calibration: focal length, pixel size, pose)
maps it into the image, and the stage is driven on the error between it and the object's centre
as the vision measures it in each frame, like gripper positioning. With ``place.angle`` the
stage also turns the gripper to that attitude, on the axis angle the vision measures (mapped
into the world by the camera model), about the tips: the stage's own rotation axis is ``reach``
behind them, so its translation carries them back (the stage's kinematics). The jaws' faces' friction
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
        self.angle = cfg.place.angle  # rad, world; None: no turn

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
        omega, turned = 0.0, True
        if self.angle is not None:
            heading = world_angle(cam, self.place, view.angle)
            error = math.remainder(self.angle - heading, 2.0 * math.pi)
            limit = loop.cfg.gripper.rotation.max_velocity
            omega = max(-limit, min(limit, loop.cfg.place.angular_gain * error))
            # About the tips: the stage's origin, reach behind them, moves so that they stay.
            reach = loop.cfg.gripper.reach
            vx, vy = vx + omega * reach * math.sin(heading), vy - omega * reach * math.cos(heading)
            turned = abs(error) <= loop.cfg.place.angle_band
            measured.update({"heading": heading, "heading_error": error})
        done = self.settle.update(max(abs(eu), abs(ev)) <= loop.cfg.place.band_px and turned)
        command = self.command(loop, force)
        if not done:
            command = replace(command, vx=vx, vy=vy, omega=omega)
        measured.update({"object_u": ou, "object_v": ov, "place_u": pu, "place_v": pv, "place_error_u_px": eu, "place_error_v_px": ev})
        return Step(command, done, measured)


def world_angle(cam, at: np.ndarray, image_angle: float) -> float:
    """The world angle, rad, of a direction at ``image_angle`` (rad, from +u towards +v) in the image
    near world point ``at`` (1, 3): the camera model's local map from the world plane to the image, inverted."""
    step = 1e-4  # m: the map is affine over the view at this scale (a pinhole above the plane)
    pts = np.vstack([at, at + [[step, 0.0, 0.0]], at + [[0.0, step, 0.0]]])
    uv = np.asarray(cam.project3d(pts), dtype=float)
    jac = np.column_stack([uv[1] - uv[0], uv[2] - uv[0]]) / step  # px per m: columns d(u, v)/dx, d(u, v)/dy
    dx, dy = np.linalg.solve(jac, [math.cos(image_angle), math.sin(image_angle)])
    return math.atan2(dy, dx)


def pick_place_stages() -> list[StageBase]:
    """The episode with the transport between hold and release."""
    return [GripperPosition(), CameraControl(), JawPosition(), ForceControl(), Hold(), Transport(), Release()]
