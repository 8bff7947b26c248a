import numpy as np
import pytest

from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.schema import Config, GapMethod
from mvsim.sim.geometry import GripperPose, aligned_pose, initial_scene, plane_z, tips_centre
from mvsim.vision.features import VisionError
from mvsim.vision.pipeline import Vision


@pytest.fixture
def setup():
    c = Config()
    before = Camera.from_config(c.camera, plane_z(c.gripper))
    after = before.zoomed(c.camera.zoom.focal_length, c.camera.zoom.distance)
    renderer = Renderer(before.resolution, c.scene.background, 0, 0, np.random.default_rng(0))
    return c, before, after, renderer


def _frame(c, renderer, camera, pose=None):
    return renderer.render(initial_scene(c.gripper, c.object, c.scene, pose), camera)


def test_object_and_tips_centres_in_the_initial_view(setup):
    c, before, _, r = setup
    v = Vision(c.vision, c.gripper)
    frame = _frame(c, r, before)
    ou, ov, area = v.object_centre(frame)
    true = before.project(np.array([c.object.position[:2]]))[0]
    assert abs(ou - true[0]) < 0.02 and abs(ov - true[1]) < 0.02
    assert area == pytest.approx(np.pi * (c.object.diameter / 2 / before.position_resolution) ** 2, rel=0.01)
    jaws = v.find_jaws(frame)
    pose = GripperPose(c.gripper.position[0], c.gripper.position[1], 0.0, c.gripper.jaw_gap, 0.0)
    tu, tv = jaws.tips_centre(c.gripper.tip_length / before.position_resolution)
    ttrue = before.project(tips_centre(c.gripper, pose)[None])[0]
    assert abs(tu - ttrue[0]) < 0.05 and abs(tv - ttrue[1]) < 0.05


def test_object_length_in_the_zoomed_view(setup):
    c, _, after, r = setup
    v = Vision(c.vision, c.gripper)
    frame = _frame(c, r, after, aligned_pose(c.gripper, c.object))
    assert v.object_length(frame) * after.position_resolution == pytest.approx(c.object.diameter, abs=0.05e-6)


@pytest.mark.parametrize("method,tolerance_px", [(GapMethod.center_point, 0.03), (GapMethod.find_peaks, 0.7)])
def test_gap_methods_are_sub_pixel(setup, method, tolerance_px):
    c, _, after, r = setup
    c.vision.gap_method = method
    v = Vision(c.vision, c.gripper)
    base = aligned_pose(c.gripper, c.object)
    v.measure_widths(_frame(c, r, after, base), after)
    errors = []
    for gap in np.linspace(0.30e-3, 0.301e-3, 9):
        frame = _frame(c, r, after, GripperPose(base.x, base.y, 0.0, gap, 0.0))
        errors.append(v.gap(frame, after).gap - 2 * gap / after.position_resolution)
    errors = np.array(errors)
    assert np.abs(errors).max() < tolerance_px
    # Sub-pixel: a tenth of a pixel of jaw motion shows in the measurement.
    assert np.ptp(errors + 2 * np.linspace(0.30e-3, 0.301e-3, 9) / after.position_resolution) > 0.5


def test_centre_point_method_is_finer_than_find_peaks(setup):
    c, _, after, r = setup
    spreads = {}
    for method in GapMethod:
        c.vision.gap_method = method
        v = Vision(c.vision, c.gripper)
        base = aligned_pose(c.gripper, c.object)
        v.measure_widths(_frame(c, r, after, base), after)
        gaps = np.linspace(0.30e-3, 0.3012e-3, 13)
        e = [v.gap(_frame(c, r, after, GripperPose(base.x, base.y, 0.0, g, 0.0)), after).gap - 2 * g / after.position_resolution for g in gaps]
        spreads[method] = np.std(e)
    assert spreads[GapMethod.center_point] * 2 <= spreads[GapMethod.find_peaks]


def test_contact_is_seen_only_when_the_tips_touch(setup):
    c, _, after, r = setup
    v = Vision(c.vision, c.gripper)
    base = aligned_pose(c.gripper, c.object)
    v.measure_widths(_frame(c, r, after, base), after)
    radius = c.object.diameter / 2
    far = v.gap(_frame(c, r, after, GripperPose(base.x, base.y, 0.0, radius + 3e-6, 0.0)), after)
    near = v.gap(_frame(c, r, after, GripperPose(base.x, base.y, 0.0, radius + 0.2e-6, 0.0)), after)
    assert far.contact == (False, False)
    assert near.contact == (True, True)


def test_missing_object_raises(setup):
    c, before, _, r = setup
    v = Vision(c.vision, c.gripper)
    blank = np.full((1000, 1000), 220, np.uint8)
    with pytest.raises(VisionError):
        v.object_centre(blank)
    with pytest.raises(VisionError):
        v.find_jaws(blank)


def test_plunger_front(setup):
    c, _, after, r = setup
    v = Vision(c.vision, c.gripper)
    base = aligned_pose(c.gripper, c.object)
    frame = _frame(c, r, after, base)
    front_x = base.x + c.gripper.reach - c.gripper.plunger_setback
    u = after.project(np.array([[front_x, base.y]]))[0][0]
    assert v.plunger_front(frame, v.find_jaws(frame)) == pytest.approx(u, abs=1.0)


@pytest.mark.parametrize("clearance_um, touching", [(-0.3, True), (0.0, True), (0.1, True), (0.5, False), (1.0, False), (3.0, False)])
def test_contact_is_the_background_left_between_jaw_and_object(config, clearance_um, touching):
    """Contact in the images: less than vision.contact_clearance_px (0.25 px = 0.28 um) of background between."""
    import dataclasses

    from mvsim.imaging.camera import Camera
    from mvsim.imaging.render import Renderer
    from mvsim.schema.seeding import component_rng
    from mvsim.sim.geometry import aligned_pose, initial_scene, plane_z
    from mvsim.vision.pipeline import Vision

    cfg = config()
    cam = Camera.from_config(cfg.camera, plane_z(cfg.gripper)).zoomed(cfg.camera.zoom.focal_length, cfg.camera.zoom.distance)
    renderer = Renderer(cam.resolution, cfg.scene.background, 0.0, 0.0, component_rng(0, "test"))
    vision = Vision(cfg.vision, cfg.gripper)
    pose = aligned_pose(cfg.gripper, cfg.object)
    vision.measure_widths(renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, dataclasses.replace(pose, jaw_gap=260e-6)), cam), cam)
    scene = initial_scene(cfg.gripper, cfg.object, cfg.scene, dataclasses.replace(pose, jaw_gap=cfg.object.diameter / 2 + clearance_um * 1e-6))
    assert vision.gap(renderer.render(scene, cam), cam).contact == (touching, touching)


def test_the_axis_is_fitted_on_a_cameras_first_frames_then_held_until_the_stage_turns(monkeypatch):
    """Issue 25: vision.axis_frames. The fit's count is what is checked: it runs on the first frames of a
    camera only, again after a commanded turn (forget) or a new camera, and on every frame with 0."""
    from dataclasses import replace

    from mvsim.vision import axis

    calls = []
    monkeypatch.setattr(axis, "axis_angle", lambda frame, p: calls.append(1) or 0.01 * len(calls))
    cfg = Config()
    cam = Camera.from_config(cfg.camera, plane_z(cfg.gripper))
    frame = np.full(tuple(cam.resolution)[::-1], 200, np.uint8)
    held = axis.HeldAxis(replace(cfg.vision, axis_frames=3))
    angles = [held.view(frame, cam).angle for _ in range(6)]
    assert len(calls) == 3 and angles[3:] == [angles[2]] * 3  # held: the mean of the first three
    held.forget()
    held.view(frame, cam)
    assert len(calls) == 4
    held.view(frame, replace(cam, focal_length=cam.focal_length * 2))
    assert len(calls) == 5
    every = axis.HeldAxis(replace(cfg.vision, axis_frames=0))
    for _ in range(4):
        every.view(frame, cam)
    assert len(calls) == 9


def test_a_commanded_turn_makes_the_loop_fit_the_axis_again(config, monkeypatch):
    from mvsim.control.episode import Loop, StageBase, Step
    from mvsim.data.recorder import Memory
    from mvsim.sim.state import Command
    from mvsim.vision import vbfm

    cfg = config("stop_after=gripper_position")
    loop = Loop(cfg, vbfm.PAPER, Memory())
    forgotten = []
    monkeypatch.setattr(loop.vision.held_axis, "forget", lambda: forgotten.append(loop.plant.time))

    class Turn(StageBase):
        name = "gripper_position"

        def __init__(self):
            self.n = 0

        def step(self, loop, frame):
            self.n += 1
            return Step(Command(omega=0.01 if self.n == 2 else 0.0), done=self.n == 4)

    loop.run([Turn()], None)
    assert len(forgotten) == 1


@pytest.mark.parametrize("angle", [0.1, -0.23, 0.004, 0.34])
def test_the_turned_view_warps_only_what_is_not_background_and_equals_the_whole_warp(angle):
    """The view turned onto the gripper axis is computed only near the frame's non-background
    pixels; it is the whole frame's warp bit for bit, for parts anywhere (at the edges too) and
    for a frame whose background is not uniform (a noisy one: the whole frame is warped)."""
    import math

    import cv2

    from mvsim.vision.axis import _turn_margins
    from mvsim.vision.turn import turn

    rng = np.random.default_rng(int(abs(angle) * 1000))
    h, w = 300, 400
    frame = np.full((h, w), 220, np.uint8)
    cv2.fillPoly(frame, [np.array([[0, 120], [260, 100], [265, 140], [0, 160]], np.int32)], 40, cv2.LINE_AA)
    cv2.circle(frame, (330, 200), 37, 120, -1, cv2.LINE_AA)
    frame[290:, 390:] = 90  # a part in the corner: its blends reach beyond the frame
    mu, mv = _turn_margins(w, h)
    m = cv2.getRotationMatrix2D(((w - 1) / 2.0, (h - 1) / 2.0), math.degrees(angle), 1.0)
    m[:, 2] += (mu, mv)
    out = (w + 2 * mu, h + 2 * mv)
    noisy = np.clip(frame + rng.integers(-2, 3, frame.shape), 0, 255).astype(np.uint8)
    for f, border in ((frame, 220.0), (np.full((h, w), 220, np.uint8), 220.0), (noisy, 220.0), (frame, 219.5)):
        whole = cv2.warpAffine(f, m, out, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=border)
        np.testing.assert_array_equal(turn(f, m, out, border), whole)
