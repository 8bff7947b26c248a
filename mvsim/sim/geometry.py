"""Gripper and object outlines as plain polygons (gripper frame -> world).

The gripper frame has its origin at the gripper centre and its x axis along
the gripper axis, pointing from the jaws' base to the tips. The jaw on +y is
``jaw_left``, the one on -y ``jaw_right``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvsim.schema import GripperConfig, ObjectConfig, SceneConfig
from mvsim.sim.scene import Disc, Scene, Shape


def rectangle(x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    """Counter-clockwise corners (4, 2) of an axis-aligned box."""
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def to_world(local: np.ndarray, x: float, y: float, angle: float) -> np.ndarray:
    """Rotate by ``angle`` (rad) and translate to (x, y), m."""
    c, s = np.cos(angle), np.sin(angle)
    p = np.asarray(local, dtype=float)
    return np.stack([x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1]], axis=1)


@dataclass(frozen=True)
class GripperPose:
    """Actuator state: stage (x, y, angle) in m, m, rad; jaw gap and plunger stroke in m."""

    x: float
    y: float
    angle: float
    jaw_gap: float
    plunger: float


def gripper_local_parts(g: GripperConfig, jaw_gap: float, plunger: float) -> dict[str, np.ndarray]:
    """Gripper parts in the gripper frame, m: jaw arms, tips and plunger.

    ``jaw_gap`` is the distance from each jaw's inner face to the axis.
    """
    t0, t1 = g.reach - g.tip_length / 2.0, g.reach + g.tip_length / 2.0
    a0 = t0 - g.jaw_length
    y_in, y_out = jaw_gap, jaw_gap + g.jaw_width
    front = g.reach - g.plunger_setback + plunger
    return {
        "jaw_left": rectangle(a0, t0, y_in, y_out),
        "tip_left": rectangle(t0, t1, y_in, y_out),
        "jaw_right": rectangle(a0, t0, -y_out, -y_in),
        "tip_right": rectangle(t0, t1, -y_out, -y_in),
        "plunger": rectangle(front - g.plunger_length, front, -g.plunger_width / 2.0, g.plunger_width / 2.0),
    }


def gripper_shapes(g: GripperConfig, pose: GripperPose, scene: SceneConfig) -> list[Shape]:
    """World polygons of the gripper at ``pose``: the plunger, then each jaw with its tip.

    A jaw and its tip are drawn as one bar so that no anti-aliased seam
    shows where they meet.
    """
    parts = gripper_local_parts(g, pose.jaw_gap, pose.plunger)
    # Jaws and plunger are prisms: their outlines span the gripper's whole thickness.
    z = (g.position[2] - g.thickness / 2.0, g.position[2] + g.thickness / 2.0)
    shapes = [Shape("plunger", to_world(parts["plunger"], pose.x, pose.y, pose.angle), scene.plunger, z)]
    for side in ("left", "right"):
        arm, tip = parts[f"jaw_{side}"], parts[f"tip_{side}"]
        bar = rectangle(arm[:, 0].min(), tip[:, 0].max(), tip[:, 1].min(), tip[:, 1].max())
        shapes.append(Shape(f"jaw_{side}", to_world(bar, pose.x, pose.y, pose.angle), scene.gripper, z))
    return shapes


def tips_centre(g: GripperConfig, pose: GripperPose) -> np.ndarray:
    """World (x, y) of the tips' centre, m."""
    return to_world(np.array([[g.reach, 0.0]]), pose.x, pose.y, pose.angle)[0]


def world_scene(gripper: GripperConfig, pose: GripperPose, body: Disc, object_z: float, scene: SceneConfig) -> Scene:
    """The object's outline (``body``, m; its silhouette, the equator at height ``object_z``, m)
    and the gripper at ``pose``, back to front."""
    obj = Shape("object", body.outline, scene.object, (object_z, object_z), body)
    return Scene(tuple([obj] + gripper_shapes(gripper, pose, scene)))


def initial_scene(gripper: GripperConfig, obj: ObjectConfig, scene: SceneConfig, pose: GripperPose | None = None) -> Scene:
    """The undeformed object and the gripper at ``pose`` (default: the configured start)."""
    if pose is None:
        pose = GripperPose(gripper.position[0], gripper.position[1], gripper.angle, gripper.jaw_gap, gripper.plunger_position)
    return world_scene(gripper, pose, undeformed(gripper, obj, scene), obj.position[2], scene)


def undeformed(gripper: GripperConfig, obj: ObjectConfig, scene: SceneConfig) -> Disc:
    """The object as configured, its outline's vertices starting on the squeeze axis."""
    return Disc((obj.position[0], obj.position[1]), obj.diameter / 2.0, (), scene.outline_vertices, gripper.angle + np.pi / 2.0)


def aligned_pose(gripper: GripperConfig, obj: ObjectConfig) -> GripperPose:
    """The pose after gripper position control: tips' centre on the object centre."""
    c, s = np.cos(gripper.angle), np.sin(gripper.angle)
    return GripperPose(
        obj.position[0] - c * gripper.reach,
        obj.position[1] - s * gripper.reach,
        gripper.angle,
        gripper.jaw_gap,
        gripper.plunger_position,
    )


def plane_z(gripper: GripperConfig) -> float:
    """Height of the imaged plane, the gripper's top face, m."""
    return gripper.position[2] + gripper.thickness / 2.0
