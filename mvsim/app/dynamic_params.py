"""The Initialization tab's dynamic tasks (issue 27): the object's motion and its medium, how the
stage tracks it, and pick and place (the task and where to)."""

from __future__ import annotations

from mvsim.app.params import Group, Param

MOTION = Group("object/motion", "object motion", ("static", "drift", "flow", "brownian", "oscillation"), "static")
MEDIUM = Group("medium", "medium", ("air", "water"), "air")
TASK = Group("task", "task", ("episode", "pick_place"), "episode")

FIELDS = [
    Param("object.substrate_friction", "substrate friction", "uN", 1e6, 0, 10, 0.1),
    Param("object.tip_friction", "jaws' faces' friction coefficient", "", 1, 0, 1, 0.05),
    Param("gripper_position.predictor", "aim at", "", kind="choice", options=("mean", "kalman")),
    Param("camera_control.tracking", "camera follows the object", "", kind="switch"),
    Param("place.position", "place x", "mm", 1e3, 4.5, 5.5, 0.01, index=0),
    Param("place.position", "place y", "mm", 1e3, -0.6, 0.2, 0.01, index=1),
    Param("place.angle", "place attitude (empty: not turned)", "rad", 1, -0.5, 0.5, 0.01),
]
# The Force, hold, release tab's release method (issue 27): the paper's plunger, or the jaws vibrating as they open.
RELEASE = [
    Param("release.method", "release by", "", kind="choice", options=("plunger", "vibration")),
    Param("release.vibration_frequency", "vibration frequency", "kHz", 1e-3, 0.5, 20, 0.1),
    Param("release.vibration_amplitude", "vibration amplitude", "um", 1e6, 0.1, 5, 0.1),
]
NOTE = ("Beyond the paper: a medium that moves the object (conf/object/motion/, conf/medium/; a floating object needs "
        "substrate friction 0), a Kalman predictor the stage follows, and pick and place (task pick_place: the jaws' faces must grip).")
