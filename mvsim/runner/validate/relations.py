"""Pass 2: rules between keys (the object fits the tips, the view holds them, grey levels in the vision's order)."""

from __future__ import annotations

import numpy as np

from mvsim.imaging.camera import Camera
from mvsim.runner.validate.checks import _less, _require
from mvsim.runner.validate.limits import LINEAR_MARGIN, linear_squeeze_range
from mvsim.schema import Config
from mvsim.sim.geometry import GripperPose, aligned_pose, gripper_local_parts, plane_z, to_world
from mvsim.sim.piezo import piezo_reach

# What mvsim.vision.pipeline assumes of the grey levels: dark parts on a bright backlight.
GREY_ORDER = (
    ("scene.gripper", "vision.jaw_core_threshold", "the jaws' cores are the pixels darker than the threshold"),
    ("vision.jaw_core_threshold", "scene.plunger", "the plunger must not pass for a jaw's core"),
    ("vision.jaw_core_threshold", "vision.jaw_threshold", "a jaw's edge is binarized past its core"),
    ("vision.jaw_threshold", "scene.object", "the object must not be binarized as a jaw"),
    ("scene.plunger", "vision.plunger_threshold", "the plunger is darker than the threshold"),
    ("vision.plunger_threshold", "scene.object", "the object is lighter than the plunger threshold"),
    ("scene.object", "vision.object_threshold", "the object is darker than the threshold"),
    ("vision.object_threshold", "scene.background", "the background is lighter than the object threshold"),
)


def _tips(cfg: Config, pose: GripperPose) -> np.ndarray:
    parts = gripper_local_parts(cfg.gripper, pose.jaw_gap, pose.plunger)
    local = np.concatenate([parts["tip_left"], parts["tip_right"]])
    return to_world(local, pose.x, pose.y, pose.angle)


def _object_box(cfg: Config) -> np.ndarray:
    x, y, _ = cfg.object.position
    r = cfg.object.diameter / 2.0
    return np.array([[x - r, y - r], [x + r, y - r], [x + r, y + r], [x - r, y + r]])


def zoomed_view_problem(cfg: Config) -> str | None:
    """Why the zoomed view cannot serve the closed loop, or None when it can."""
    before, after = Camera.views(cfg.camera, plane_z(cfg.gripper))
    if after.f_number is not None and after.focus_distance <= 0:
        return "the focal plane after camera control must lie below the camera (camera.zoom.focus_distance)"
    if not after.contains(_object_box(cfg)):
        return "the object must lie inside the zoomed view"
    if not after.contains(_tips(cfg, aligned_pose(cfg.gripper, cfg.object))):
        return "both tips, open and aligned on the object, must lie inside the zoomed view"
    return None


_CAMERA_KEYS = ("camera.position", "camera.focal_length", "camera.pixel_size", "camera.resolution", "camera.principal_point")


def _relations(cfg: Config, closed_loop: bool) -> None:
    cam, grip, obj = cfg.camera, cfg.gripper, cfg.object
    for lo, hi, why in GREY_ORDER:
        _less(cfg, lo, hi, why)

    radius = obj.diameter / 2.0
    _require(cfg, grip.jaw_gap > radius, {
        "gripper.jaw_gap": f"must exceed the object radius {radius:g} m so the open tips clear it (got {grip.jaw_gap!r})",
        "object.diameter": f"must be < 2 * gripper.jaw_gap = {2 * grip.jaw_gap:g} m so the open tips clear the object (got {obj.diameter!r})",
    })
    _require(cfg, grip.jaw_gap <= grip.max_jaw_gap, {
        "gripper.jaw_gap": f"must be <= gripper.max_jaw_gap {grip.max_jaw_gap:g} m (got {grip.jaw_gap!r})",
        "gripper.max_jaw_gap": f"must be >= gripper.jaw_gap {grip.jaw_gap:g} m (got {grip.max_jaw_gap!r})",
    })
    # A piezo axis reaches no further than its stroke allows, less the hysteresis it saturates (mvsim.sim.piezo.piezo_reach).
    if grip.jaws.model == "piezo":
        p = grip.jaws.piezo
        travel, reach = grip.jaw_gap - radius - cfg.jaw_position.target_gap, piezo_reach(p)
        _require(cfg, reach >= travel, {
            "gripper.jaws.piezo.stroke": f"must let each jaw close the {travel:g} m onto the object: gain x stroke less the saturated hysteresis alpha gain / (beta + gamma) reaches {reach:g} m (got {p.stroke!r})",
            "gripper.jaw_gap": f"must leave the piezo jaws ({reach:g} m of reach) able to close onto the object: <= {radius + cfg.jaw_position.target_gap + reach:g} m (got {grip.jaw_gap!r})",
        })
    if grip.stage.model == "piezo":
        p = grip.stage.piezo
        start, aligned = grip.position, aligned_pose(grip, obj)
        travel, reach = max(abs(aligned.x - start[0]), abs(aligned.y - start[1])), piezo_reach(p)
        _require(cfg, reach >= travel, {
            "gripper.stage.piezo.stroke": f"must let the stage travel the {travel:g} m to the object: gain x stroke less the saturated hysteresis alpha gain / (beta + gamma) reaches {reach:g} m (got {p.stroke!r})",
            "gripper.position": f"must be within the piezo stage's reach ({reach:g} m per axis) of the aligned pose (got {list(start)!r})",
        })
    _require(cfg, grip.plunger_position <= grip.plunger_stroke, {
        "gripper.plunger_position": f"must be in [0, gripper.plunger_stroke = {grip.plunger_stroke:g}] m (got {grip.plunger_position!r})",
        "gripper.plunger_stroke": f"must be >= gripper.plunger_position {grip.plunger_position:g} m (got {grip.plunger_stroke!r})",
    })
    _require(cfg, abs(obj.position[2] - grip.position[2]) <= grip.thickness / 2.0, {
        "object.position[2]": f"must be within gripper.thickness / 2 of gripper.position[2] so the jaws can reach it (got {obj.position[2]!r})",
        "gripper.position[2]": f"must be within gripper.thickness / 2 of object.position[2] so the jaws can reach the object (got {grip.position[2]!r})",
        "gripper.thickness": f"must be >= 2 |object.position[2] - gripper.position[2]| = {2 * abs(obj.position[2] - grip.position[2]):g} m so the jaws can reach the object (got {grip.thickness!r})",
    })

    squeeze = cfg.reference_force / obj.stiffness
    linear = LINEAR_MARGIN * linear_squeeze_range(obj)
    beyond = f"needs a squeeze of {squeeze:g} m at object.stiffness {obj.stiffness:g} N/m, beyond the {linear:g} m the object's linear law is taken to hold"
    _require(cfg, squeeze <= linear, {k: beyond for k in ("reference_force", "object.stiffness", "object.diameter")})
    _require(cfg, grip.plunger_width < obj.diameter - squeeze, {
        "gripper.plunger_width": f"must be narrower than the squeezed object ({obj.diameter - squeeze:g} m) so it fits between the closed jaws (got {grip.plunger_width!r})",
        "object.diameter": f"must exceed gripper.plunger_width {grip.plunger_width:g} m plus the squeeze {squeeze:g} m so the plunger fits between the closed jaws (got {obj.diameter!r})",
    })
    _require(cfg, -radius <= cfg.jaw_position.target_gap, {
        "jaw_position.target_gap": f"must be >= -object.diameter / 2 = {-radius:g} m (got {cfg.jaw_position.target_gap!r})",
        "object.diameter": f"must be >= -2 * jaw_position.target_gap = {-2 * cfg.jaw_position.target_gap:g} m (got {obj.diameter!r})",
    })
    _require(cfg, obj.diameter + cfg.release.opening <= 2 * grip.max_jaw_gap, {
        "release.opening": f"must be <= 2 * gripper.max_jaw_gap - object.diameter = {2 * grip.max_jaw_gap - obj.diameter:g} m, or the jaws cannot open that far (got {cfg.release.opening!r})",
        "gripper.max_jaw_gap": f"must be >= (object.diameter + release.opening) / 2 = {(obj.diameter + cfg.release.opening) / 2:g} m so the jaws can open for the release (got {grip.max_jaw_gap!r})",
        "object.diameter": f"must be <= 2 * gripper.max_jaw_gap - release.opening = {2 * grip.max_jaw_gap - cfg.release.opening:g} m so the jaws can open for the release (got {obj.diameter!r})",
    })
    reach = grip.plunger_stroke - grip.plunger_setback - grip.tip_length / 2.0
    _require(cfg, cfg.release.push_beyond <= reach, {
        "release.push_beyond": f"must be <= gripper.plunger_stroke - gripper.plunger_setback - gripper.tip_length / 2 = {reach:g} m, as far as the plunger gets past the tips (got {cfg.release.push_beyond!r})",
        "gripper.plunger_stroke": f"must reach release.push_beyond past the tips: >= {cfg.release.push_beyond + grip.plunger_setback + grip.tip_length / 2:g} m (got {grip.plunger_stroke!r})",
        "gripper.plunger_setback": f"must be <= {grip.plunger_stroke - grip.tip_length / 2 - cfg.release.push_beyond:g} m so the plunger gets release.push_beyond past the tips (got {grip.plunger_setback!r})",
        "gripper.tip_length": f"must be <= {2 * (grip.plunger_stroke - grip.plunger_setback - cfg.release.push_beyond):g} m so the plunger gets release.push_beyond past the tips (got {grip.tip_length!r})",
    })
    _less(cfg, "gripper_position.settle_time", "gripper_position.timeout", "the stage settles before it times out")
    _less(cfg, "force_control.settle_time", "force_control.timeout", "the stage settles before it times out")
    jp = cfg.jaw_position
    _require(cfg, jp.slow_velocity <= jp.fast_velocity, {
        "jaw_position.slow_velocity": f"must be <= jaw_position.fast_velocity {jp.fast_velocity:g} m/s (got {jp.slow_velocity!r})",
        "jaw_position.fast_velocity": f"must be >= jaw_position.slow_velocity {jp.slow_velocity:g} m/s (got {jp.fast_velocity!r})",
    })

    z_plane = plane_z(grip)
    _require(cfg, cam.position[2] > z_plane, {
        "camera.position[2]": f"must be above the imaged plane at z = {z_plane:g} m (got {cam.position[2]!r})",
        "gripper.position[2]": f"must leave the gripper's top face (z = {z_plane:g} m) below the camera at z = {cam.position[2]:g} m (got {grip.position[2]!r})",
        "gripper.thickness": f"must leave the gripper's top face (z = {z_plane:g} m) below the camera at z = {cam.position[2]:g} m (got {grip.thickness!r})",
    })
    before = Camera.from_config(cam, z_plane)
    inside = "the object must lie inside the initial camera view"
    _require(cfg, before.contains(_object_box(cfg)), {k: inside for k in ("object.position", "object.diameter", *_CAMERA_KEYS)})
    start = GripperPose(grip.position[0], grip.position[1], grip.angle, grip.jaw_gap, grip.plunger_position)
    tips = "both tips must start inside the initial camera view"
    tip_keys = ("gripper.position", "gripper.reach", "gripper.angle", "gripper.jaw_gap", "gripper.tip_length", "gripper.jaw_width", *_CAMERA_KEYS)
    _require(cfg, before.contains(_tips(cfg, start)), {k: tips for k in tip_keys})
    problem = zoomed_view_problem(cfg)
    if closed_loop and problem is not None:
        zoom_keys = ("camera.zoom.focal_length", "camera.zoom.distance", "camera.zoom.focus_distance", "camera.optics.focus_distance", "object.position", "object.diameter", "gripper.reach", "gripper.angle", "gripper.jaw_gap", "gripper.tip_length", "gripper.jaw_width", *_CAMERA_KEYS)
        _require(cfg, False, {k: problem for k in zoom_keys})
