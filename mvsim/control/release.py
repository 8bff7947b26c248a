"""Stage 6, the release (paper Fig. 4): open the jaws and push the object off with the plunger, or open them vibrating."""

from __future__ import annotations

from typing import Any

import numpy as np

from mvsim.control.episode import STOP, Loop, StageBase, Step
from mvsim.schema import Stage
from mvsim.sim.state import Command


class Release(StageBase):
    """Open the jaws, push the object off the tips with the plunger, retract the plunger; or open
    them vibrating (``release.method=vibration``), which shakes the object off, and stop."""

    name = Stage.release.name

    def start(self, loop: Loop) -> None:
        self.timeout = loop.cfg.release.timeout
        self.phase = "vibrate" if loop.cfg.release.method == "vibration" else "open"
        self.home: float | None = None

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cfg, cam, vision = loop.cfg, loop.frame_camera, loop.vision
        res = cam.position_resolution
        frame = vision.observe(frame, cam).frame
        lv = vision.levels(frame)
        jaws = vision.find_jaws(frame, lv, cam)
        plunger = vision.plunger_front(frame, jaws)
        measured: dict[str, Any] = {"phase": self.phase, "plunger_u": plunger}
        if self.home is None:
            self.home = plunger
        if self.phase in ("open", "vibrate"):
            g2 = vision.gap(frame, cam, jaws, lv).gap * res
            measured["gap"] = g2
            shaking = self.phase == "vibrate"
            if g2 < loop.object_length + cfg.release.opening:
                return Step(Command(jaw=cfg.release.jaw_velocity, vibration_amplitude=cfg.release.vibration_amplitude if shaking else 0.0,
                                    vibration_frequency=cfg.release.vibration_frequency if shaking else 0.0), False, measured)
            if shaking:
                return Step(STOP, True, measured)
            self.phase = "push"
        if self.phase == "push":
            # Push until the plunger is past the tips and the images show the object free of both jaws.
            if plunger < jaws.front_u + cfg.release.push_beyond / res or vision.object_touches_jaws(frame, jaws):
                return Step(Command(plunger=cfg.release.plunger_velocity), False, measured)
            self.phase = "retract"
        if plunger > self.home + 1.0:
            return Step(Command(plunger=-cfg.gripper.plunger.max_velocity), False, measured)
        return Step(STOP, True, measured)
