"""The recorded state's fields: unit and meaning of each, one table for every reader.

``state.mcap`` holds one JSON message per control period (:mod:`mvsim.data.recorder`);
its JSON schema, :meth:`mvsim.api.Run.to_pandas`'s column names and the plots'
labels all come from :data:`FIELDS`. A field is named ``group.name``; the
groups are ``measured`` (what vision and the stage saw: the only inputs of the
controllers), ``true`` (the physics: for logging, metrics and tests),
``command``, ``controller`` (the P, I and D components and output of the active
controller), ``camera`` (the camera of the period) and ``fault`` (sensor faults,
only in runs with ``faults.*`` set). The jaws are ``left`` (+y in the world,
the upper one in the image) and ``right`` everywhere.
"""

from __future__ import annotations

import re

# name -> (unit, description); "-" for text, "bool" for true/false. Image coordinates are the
# gripper's view: u along the gripper axis, v across it (the jaws' squeeze direction).
FIELDS: dict[str, tuple[str, str]] = {
    "t": ("s", "simulated time of the frame"),
    "stage": ("-", "the stage that handled the frame"),
    # gripper position (stage 1), in the initial view
    "measured.object_u": ("px", "object centroid, along the gripper axis"),
    "measured.object_v": ("px", "object centroid, across the gripper axis"),
    "measured.tips_u": ("px", "jaw tips' centre, along the gripper axis"),
    "measured.tips_v": ("px", "jaw tips' centre, across the gripper axis"),
    "measured.error_u_px": ("px", "object minus tips, along the axis"),
    "measured.error_v_px": ("px", "object minus tips, across the axis"),
    "measured.error_x": ("m", "object minus tips, world x, from the image and the calibration"),
    "measured.error_y": ("m", "object minus tips, world y, from the image and the calibration"),
    "measured.axis_angle": ("rad", "gripper axis measured in the image, from the image u axis"),
    # camera control (stage 2)
    "measured.focal_length": ("m", "focal length the zoom reports"),
    # jaw position, force control, hold (stages 3-5)
    "measured.gap": ("m", "G2, the gap between the jaws' inner faces"),
    "measured.g1": ("m", "G1 = (G2 - Lo) / 2, paper Eq. 5"),
    "measured.near_gap": ("m", "gap between the nearer jaw and the object"),
    "measured.object_length": ("m", "Lo, the object's length along the squeeze axis"),
    "measured.contact_left": ("bool", "the images show the left jaw (the upper one in the image) touching the object"),
    "measured.contact_right": ("bool", "the images show the right jaw (the lower one in the image) touching the object"),
    "measured.force": ("N", "vision-based force F = slope * G2 + intercept, paper Eq. 6"),
    # what the vision found, in image px, for overlays
    "measured.roi_px": ("px", "the tip region's corners in the image, [[u, v] x 4]"),
    "measured.face_left_px": ("px", "the left (upper in the image) jaw's inner face, its two ends in the image, [[u, v], [u, v]]"),
    "measured.face_right_px": ("px", "the right (lower in the image) jaw's inner face, its two ends in the image, [[u, v], [u, v]]"),
    "measured.object_ends_px": ("px", "the object's ends along the squeeze axis in the image, [[u, v], [u, v]]"),
    # release (stage 6)
    "measured.heading": ("rad", "transport with place.angle: the gripper axis' world angle, from the measured axis through the camera model"),
    "measured.heading_error": ("rad", "transport: place.angle minus the measured heading"),
    "measured.phase": ("-", "release phase: open, push, retract (release.method=plunger) or vibrate (vibration)"),
    "measured.plunger_u": ("px", "plunger front along the gripper axis"),
    # ground truth
    "true.tips_x": ("m", "jaw tips' centre, world x"),
    "true.tips_y": ("m", "jaw tips' centre, world y"),
    "true.object_x": ("m", "object centre, world x"),
    "true.object_y": ("m", "object centre, world y"),
    "true.error_x": ("m", "object minus tips, world x"),
    "true.error_y": ("m", "object minus tips, world y"),
    "true.error_u_px": ("px", "object minus tips along the gripper axis, in the camera's px"),
    "true.error_v_px": ("px", "object minus tips across the gripper axis, in the camera's px"),
    "true.jaw_gap": ("m", "gap between the jaws' inner faces"),
    "true.object_length": ("m", "object's length along the squeeze axis (deformed)"),
    "true.contact_force": ("N", "jaws' squeeze force on the object at the sample (negative: adhesion pulling)"),
    "true.contact_force_mean": ("N", "jaws' squeeze force averaged over the period's physics steps"),
    "true.contact_force_peak": ("N", "largest contact force of the period's physics steps"),
    "true.contact_force_left": ("N", "contact force of the left jaw (the upper one in the image)"),
    "true.contact_force_right": ("N", "contact force of the right jaw (the lower one in the image)"),
    "true.element_force": ("N", "the object's elastic force at the jaws (spring and Maxwell arm, no dashpot)"),
    "true.separation_left": ("m", "left jaw's adhesion: the cohesive zone's opening (0: touching or no bond)"),
    "true.separation_right": ("m", "right jaw's adhesion: the cohesive zone's opening (0: touching or no bond)"),
    "true.contact_left": ("bool", "the left jaw presses on the object"),
    "true.contact_right": ("bool", "the right jaw presses on the object"),
    "true.bonded_left": ("bool", "the object adheres to the left jaw"),
    "true.bonded_right": ("bool", "the object adheres to the right jaw"),
    "true.plunger": ("m", "plunger extension"),
    "true.plunger_contact": ("bool", "the plunger presses on the object"),
    "true.object_angle": ("rad", "the object's attitude, world: a mark on it, 0 along x at the start; it turns with the jaws while their faces' friction holds it"),
    # commands
    "command.vx": ("m/s", "stage velocity, world x"),
    "command.vy": ("m/s", "stage velocity, world y"),
    "command.omega": ("rad/s", "stage rotation, counterclockwise in the world"),
    "command.jaw": ("m/s", "each jaw's velocity, positive opens"),
    "command.plunger": ("m/s", "plunger velocity, positive extends"),
    # camera of the period
    "camera.focal_length": ("m", "focal length"),
    "camera.depth": ("m", "Zc, optical centre to the imaged plane"),
    "camera.resolution": ("m/px", "position resolution dL/dP at the imaged plane"),
    # sensor faults
    "fault.dropped": ("bool", "the frame was lost"),
    "fault.frame_t": ("s", "time the delivered frame was taken"),
    "fault.latency": ("periods", "frame latency"),
    "fault.exposure": ("1", "exposure factor of the delivered frame"),
    "fault.stuck": ("bool", "the delivered frame is a stuck one"),
    "fault.shift_u": ("px", "shift of the delivered frame, u"),
    "fault.shift_v": ("px", "shift of the delivered frame, v"),
}

# controller.<loop>_<part>: the components of the command a controller gives (loops x, y: the
# stage, m/s; jaw: m/s; force: m/s of jaw velocity).
_CONTROLLER = re.compile(r"^controller\.(x|y|jaw|force)_(p|i|d|u)$")
_PARTS = {"p": "proportional component", "i": "integral component", "d": "derivative component", "u": "output"}
_LOOPS = {"x": "gripper x (along the axis)", "y": "gripper y (across the axis)", "jaw": "jaw position", "force": "force"}


def field(name: str) -> tuple[str, str] | None:
    """(unit, description) of a state field, or None for a name that is not one."""
    if name in FIELDS:
        return FIELDS[name]
    m = _CONTROLLER.match(name)
    if m:
        return "m/s", f"{_LOOPS[m.group(1)]} controller, {_PARTS[m.group(2)]}"
    return None


def unit(name: str) -> str:
    """The unit of a state field ('' when unknown)."""
    found = field(name)
    return found[0] if found else ""


def with_unit(name: str) -> str:
    """``name [unit]`` for a field with a unit, else ``name``."""
    u = unit(name)
    return f"{name} [{u}]" if u and u not in ("-", "bool") else name


def controller_fields() -> dict[str, tuple[str, str]]:
    """Every controller.* field, spelled out."""
    return {f"controller.{loop}_{part}": field(f"controller.{loop}_{part}") for loop in _LOOPS for part in _PARTS}  # type: ignore[misc]


def _json_type(unit: str) -> dict:
    if unit == "bool":
        return {"type": "boolean"}
    if unit == "-":
        return {"type": "string"}
    return {"type": "number"}


def state_schema() -> dict:
    """The JSON schema of a ``state.mcap`` message: every field with its type, and its unit in the description."""
    groups: dict[str, dict] = {}
    top: dict[str, dict] = {}
    for name, (u, text) in {**FIELDS, **controller_fields()}.items():
        kind = {"type": "array", "items": {"type": "array", "items": {"type": "number"}}} if name.endswith("_px") and u == "px" and "[[" in text else _json_type(u)
        entry = {**kind, "description": f"{text} [{u}]" if u not in ("-", "bool") else text}
        if "." in name:
            group, key = name.split(".", 1)
            groups.setdefault(group, {})[key] = entry
        else:
            top[name] = entry
    described = {"measured": "what the vision and the stage measured: the controllers' only inputs",
                 "true": "ground truth from the physics: for logging, metrics and tests", "command": "the period's velocity command",
                 "controller": "the active controller's components and output", "camera": "the camera of the period",
                 "fault": "sensor faults of the period (runs with faults.* only)"}
    props = {**top, **{g: {"type": "object", "description": described.get(g, g), "properties": p} for g, p in groups.items()}}
    return {"title": "mvsim.State", "description": "One control period of an mvsim run, SI units unless a field says otherwise.",
            "type": "object", "properties": props, "required": ["t", "stage"]}
