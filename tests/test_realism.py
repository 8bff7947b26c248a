"""The realistic camera (sensor, lens, light), the sensor faults, and the vision that survives them."""

import dataclasses
import math

import numpy as np
import pytest

from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.imaging.sensor import illumination_map
from mvsim.schema import FaultsConfig, IlluminationConfig, SensorConfig
from mvsim.sim.faults import Faults
from mvsim.sim.geometry import aligned_pose, initial_scene, plane_z, rectangle
from mvsim.sim.scene import Scene, Shape
from mvsim.vision.pipeline import Vision


def _plane_camera(n: int = 96, f_number=None, focus: float = 1.0) -> Camera:
    # 1 px = 1 um on the plane at z = 0, seen from z = 1 m.
    return Camera(1.0, 1e-6, (n, n), ((n - 1) / 2, (n - 1) / 2), (0.0, 0.0, 1.0), 0.0, f_number, focus)


# -- sensor ------------------------------------------------------------------------------------
@pytest.mark.parametrize("gain", [1.0, 4.0])
def test_noise_variance_follows_the_shot_noise_law_in_flat_regions(gain):
    """Variance in DN = K^2 (electrons + read^2) + 1/12: it grows with the signal (a flat Gaussian
    would not), and by gain^2."""
    sensor = SensorConfig(model="photon", full_well=10000.0, read_noise=5.0, bit_depth=12, gain=gain, exposure=1.0 / gain)
    cam = _plane_camera(200)
    # Three flat patches of radiance 40, 120 and 220 grey levels side by side.
    shapes = tuple(Shape(f"p{i}", rectangle((-100 + 66 * i) * 1e-6, (-34 + 66 * i) * 1e-6, -1e-4, 1e-4), g, (0.0, 0.0)) for i, g in enumerate((40, 120, 220)))
    renderer = Renderer(cam.resolution, 220, 0.0, 0.0, np.random.default_rng(1), sensor)
    frame = renderer.render(Scene(shapes[:2]), cam).astype(float)
    k = gain * (2**12 - 1) / sensor.full_well / 16.0  # DN8 per electron
    for i, grey in enumerate((40, 120, 220)):
        patch = frame[20:180, 10 + 66 * i: 56 + 66 * i]
        electrons = grey / 255.0 * sensor.exposure * sensor.full_well
        expected = k**2 * (electrons + sensor.read_noise**2) + 1.0 / 12.0
        assert patch.var() == pytest.approx(expected, rel=0.12), grey
        # The mean: the radiance (full scale 4095 / 16 = 255.9 levels), less half a level for the 8 bits kept of 12.
        assert patch.mean() == pytest.approx(grey * gain * sensor.exposure * 4095 / (255 * 16) - 0.5, abs=0.3)


def test_photon_frames_are_seeded():
    sensor = SensorConfig(model="photon")
    cam = _plane_camera()
    scene = Scene((Shape("s", rectangle(-2e-5, 2e-5, -2e-5, 2e-5), 40, (0.0, 0.0)),))
    a, b, c = (Renderer(cam.resolution, 220, 0, 0, np.random.default_rng(s), sensor).render(scene, cam) for s in (3, 3, 4))
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_gaussian_noise_from_the_bank_is_white_and_new_every_frame():
    """Each frame's noise is a random slice of a seeded bank (mvsim.imaging.sensor): per frame the set std
    (with the rounding's 1/12), no correlation between neighbours or between frames at a pixel."""
    cam = _plane_camera(300)
    renderer = Renderer(cam.resolution, 128, 3.0, 0.0, np.random.default_rng(5))
    frames = [renderer.render(Scene(()), cam).astype(float) - 128.0 for _ in range(6)]
    for f in frames:
        assert f.mean() == pytest.approx(0.0, abs=0.03)
        assert f.std() == pytest.approx(math.sqrt(9.0 + 1 / 12), rel=0.01)
        assert abs(np.corrcoef(f[:, 1:].ravel(), f[:, :-1].ravel())[0, 1]) < 0.01
    for a, b in zip(frames, frames[1:]):
        assert abs(np.corrcoef(a.ravel(), b.ravel())[0, 1]) < 0.01


# -- lens --------------------------------------------------------------------------------------
def _edge_sigma(img: np.ndarray, row: int) -> float:
    """Gaussian sigma of a dark-left edge along a row, px, from its derivative's spread."""
    p = img[row].astype(float)
    d = np.clip(np.diff(p), 0, None)
    x = np.arange(d.size) + 0.5
    m = (d * x).sum() / d.sum()
    return math.sqrt(max((d * (x - m) ** 2).sum() / d.sum() - 1 / 12, 0.0))


@pytest.mark.parametrize("defocus", [0.0, 8e-6, 2e-5, 4e-5])
def test_blur_grows_with_defocus_as_the_thin_lens_says(defocus):
    cam = _plane_camera(160, f_number=2.0, focus=1.0)
    # A dark half-plane whose outline lies `defocus` below the focal plane.
    shape = Shape("s", rectangle(-1e-3, 0.0, -1e-3, 1e-3), 20, (-defocus, -defocus))
    img = Renderer(cam.resolution, 220, 0, 0, np.random.default_rng(0)).render(Scene((shape,)), cam)
    depth = 1.0 + defocus
    disc = cam.focal_length**2 / cam.f_number * abs(1 / 1.0 - 1 / depth) / cam.pixel_size
    expected = math.hypot(disc / 4, 0.42 * cam.wavelength * cam.f_number / cam.pixel_size)
    assert cam.blur_sigma(-defocus, -defocus) == pytest.approx(expected)
    # A kernel of a fraction of a pixel is not resolved by the pixel grid: there only "sharp" is checked.
    assert _edge_sigma(img, 80) == (pytest.approx(expected, rel=0.05) if expected > 1 else pytest.approx(0.3, abs=0.3))


def test_a_part_reaching_through_the_focal_plane_stays_sharp_and_zoom_shrinks_the_depth_of_field(config):
    cfg = config("camera=microscope")
    before, after = Camera.views(cfg.camera, plane_z(cfg.gripper))
    g = cfg.gripper
    jaw = (g.position[2] - g.thickness / 2, g.position[2] + g.thickness / 2)
    top = (jaw[1], jaw[1])
    airy = 0.42 * before.wavelength * before.f_number / before.pixel_size
    assert before.blur_sigma(*jaw) == pytest.approx(airy) and after.blur_sigma(*jaw) == pytest.approx(airy)
    # The jaws' top face, 0.17 mm above focus: blurred, and more after the zoom (magnification 4x).
    assert after.blur_sigma(*top) > 5 * before.blur_sigma(*top) > 2 * airy
    # Autofocus keeps the focal plane's height through the zoom; a fixed focus distance does not.
    assert after.focal_plane_z == pytest.approx(before.focal_plane_z)
    fixed = before.zoomed(after.focal_length, after.depth, before.focus_distance)
    assert fixed.blur_sigma(*jaw) > 50 * airy


def test_an_outline_blurs_by_its_height_nearest_the_focal_plane():
    cam = _plane_camera(f_number=4.0, focus=1.0)  # focal plane at z = 0
    at = lambda z: cam.blur_sigma(z, z)  # noqa: E731
    assert cam.blur_sigma(-1e-4, 3e-4) == pytest.approx(at(0.0))  # reaches through focus: sharp
    assert cam.blur_sigma(1e-4, 5e-4) == pytest.approx(at(1e-4))  # wholly above: its lowest point
    assert cam.blur_sigma(-5e-4, -2e-4) == pytest.approx(at(-2e-4))  # wholly below: its highest
    assert at(1e-4) > 2 * at(0.0)


# -- light -------------------------------------------------------------------------------------
def test_vignetting_darkens_the_corners_and_the_flat_field_undoes_it():
    light = IlluminationConfig(vignetting=0.2, gradient=0.1)
    m = illumination_map((100, 80), light)
    assert m[40, 50] == pytest.approx(1.0, abs=0.01)
    assert m[0, 0] == pytest.approx(1 - 0.2 - 0.05, abs=1e-6) and m[0, -1] == pytest.approx(1 - 0.2 + 0.05, abs=1e-6)
    cam = _plane_camera(100)
    sensor = SensorConfig(model="photon", gain=2.0, exposure=0.5)
    r = Renderer(cam.resolution, 200, 0, 0, np.random.default_rng(0), sensor, light)
    raw = r.render(Scene(()), cam).astype(float)
    assert raw[:10, :10].mean() < 0.8 * raw[45:55, 45:55].mean()
    from mvsim.schema import GripperConfig, VisionConfig

    vision = Vision(VisionConfig(), GripperConfig())
    vision.set_flat_field([r.render(Scene(()), cam) for _ in range(8)])
    flat = np.mean([vision.correct_light(r.render(Scene(()), cam)).astype(float) for _ in range(4)], axis=0)
    corners = [flat[:20, :20].mean(), flat[:20, -20:].mean(), flat[-20:, :20].mean(), flat[-20:, -20:].mean()]
    # Uniform to within the noise of the 1600 pixels averaged (~0.2 levels) and the 8 bits' rounding.
    assert max(abs(c - flat[40:60, 40:60].mean()) for c in corners) < 1.0


# -- faults ------------------------------------------------------------------------------------
def _frames(n: int = 6) -> list[np.ndarray]:
    return [np.full((8, 8), 10 * (k + 1), dtype=np.uint8) for k in range(n)]


def test_latency_delivers_each_frame_n_periods_late_with_its_camera():
    faults = Faults(FaultsConfig(latency=2), np.random.default_rng(0))
    got = [faults.apply(0.1 * k, f, f"cam{k}") for k, f in enumerate(_frames())]
    assert [g[0] is None for g in got] == [True, True, False, False, False, False]
    assert [int(g[0][0, 0]) for g in got[2:]] == [10, 20, 30, 40]
    assert [g[1] for g in got[2:]] == ["cam0", "cam1", "cam2", "cam3"]
    assert got[4][2]["frame_t"] == pytest.approx(0.2) and got[4][2]["dropped"] is False


def test_drops_happen_at_the_configured_rate_and_are_seeded():
    def drops(seed):
        faults = Faults(FaultsConfig(drop_rate=0.3), np.random.default_rng(seed))
        return [faults.apply(k, f, None)[0] is None for k, f in enumerate(_frames(1) * 3000)]

    a = drops(1)
    assert np.mean(a) == pytest.approx(0.3, abs=0.03)
    assert a == drops(1) and a != drops(2)


def test_exposure_step_stuck_and_shifted_frames_act_in_their_windows_only():
    cfg = FaultsConfig()
    cfg.exposure = dataclasses.replace(cfg.exposure, start=1.0, duration=1.0, factor=0.5)
    cfg.stuck = dataclasses.replace(cfg.stuck, start=3.0, duration=0.25)
    cfg.shift = dataclasses.replace(cfg.shift, start=5.0, duration=1.0, offset=[2.0, 0.0])
    faults = Faults(cfg, np.random.default_rng(0))
    ramp = np.tile(np.arange(0, 160, 20, dtype=np.uint8), (8, 1))
    out = {t: faults.apply(t, ramp + np.uint8(round(10 * t)), None) for t in (0.5, 1.0, 1.5, 2.0, 3.0, 3.1, 3.2, 3.3, 5.0, 6.0)}
    assert np.array_equal(out[0.5][0], ramp + 5)
    assert np.array_equal(out[1.5][0], np.rint((ramp + 15) * 0.5).astype(np.uint8)) and out[1.5][2]["exposure"] == 0.5
    assert out[2.0][2]["exposure"] == 1.0
    assert np.array_equal(out[3.1][0], out[3.0][0]) and np.array_equal(out[3.2][0], out[3.0][0]) and out[3.1][2]["stuck"]
    assert out[3.1][2]["frame_t"] == 3.0 and not np.array_equal(out[3.3][0], out[3.0][0])
    shifted = out[5.0][0]
    assert np.array_equal(shifted[:, 2:], (ramp + 50)[:, :-2]) and out[5.0][2]["shift_u"] == 2.0
    assert np.array_equal(out[6.0][0], ramp + 60)


def test_faults_are_recorded_and_a_lost_frame_holds_the_axes(config):
    from mvsim.control.episode import Loop
    from mvsim.control.stages import episode_stages
    from mvsim.data.recorder import Memory, to_frame
    from mvsim.vision import vbfm

    cfg = config("faults.drop_rate=0.3", "faults.exposure.start=0.5", "faults.exposure.duration=0.5", "faults.exposure.factor=0.8")
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, failed, reason = loop.run(episode_stages()[:3])
    assert completed, (failed, reason)
    df = to_frame(loop.recorder.records)
    lost = df[df["fault.dropped"]]
    assert 0.15 < len(lost) / len(df) < 0.45
    assert (lost[["command.vx", "command.vy", "command.jaw"]] == 0).all().all()
    assert set(df.loc[(df.t >= 0.5) & (df.t < 1.0 - 1e-9), "fault.exposure"]) == {0.8}
    assert set(df.loc[df.t >= 1.0, "fault.exposure"]) == {1.0}


# -- vision ------------------------------------------------------------------------------------
def _zoomed(config, *overrides):
    cfg = config(*overrides)
    before, after = Camera.views(cfg.camera, plane_z(cfg.gripper))
    return cfg, after


@pytest.mark.parametrize("angle", [-0.2, -0.1, -0.03, 0.0, 0.05, 0.2])
def test_the_gripper_axis_is_measured_in_the_image_and_the_gap_in_its_frame(config, angle):
    cfg, cam = _zoomed(config, f"gripper.angle={angle}")
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    vision = Vision(cfg.vision, cfg.gripper)
    pose = dataclasses.replace(aligned_pose(cfg.gripper, cfg.object), jaw_gap=cfg.object.diameter / 2 + 20e-6)
    view = vision.observe(renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, pose), cam), cam)
    # Image v points along world -y: a gripper turned by +a in the world is turned by -a in the image.
    assert view.angle == pytest.approx(-angle, abs=1e-3)
    vision.measure_widths(view.frame, cam)
    gap = vision.gap(view.frame, cam).gap * cam.position_resolution
    assert gap == pytest.approx(2 * pose.jaw_gap, abs=0.2e-6)


@pytest.mark.parametrize("blur,noise", [(0, 0), (1, 0), (2, 0), (0, 10), (2, 10)])
def test_contact_is_not_seen_before_the_jaws_are_within_a_pixel_and_is_seen_once_they_press(config, blur, noise):
    cfg, cam = _zoomed(config, f"camera.blur_sigma={blur}", f"camera.noise_std={noise}")
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    vision = Vision(cfg.vision, cfg.gripper)
    vision.set_flat_field([renderer.render(Scene(()), cam) for _ in range(4)])
    aligned = aligned_pose(cfg.gripper, cfg.object)
    r = cfg.object.diameter / 2
    res = cam.position_resolution

    def contact(clearance_px: float) -> tuple[bool, bool]:
        pose = dataclasses.replace(aligned, jaw_gap=r + clearance_px * res)
        view = vision.observe(renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, pose), cam), cam)
        return vision.gap(view.frame, cam).contact

    far = dataclasses.replace(aligned, jaw_gap=r + 100e-6)
    vision.measure_widths(vision.observe(renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, far), cam), cam).frame, cam)
    for clearance in (200.0, 20.0, 5.0, 2.0):
        assert contact(clearance) == (False, False), clearance
    assert contact(-0.5) == (True, True)


def test_a_turned_view_maps_back_onto_the_image(config):
    cfg, cam = _zoomed(config, "gripper.angle=0.2")
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    vision = Vision(cfg.vision, cfg.gripper)
    frame = renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), cam)
    view = vision.observe(frame, cam)
    assert view.matrix is not None
    # The object's centroid does not care about the turn: measured in the view and mapped back,
    # it is where the image has it, and where the camera projects the object.
    u, v, _ = vision.object_centre(view.frame)
    truth = cam.project(np.array(cfg.object.position[:2]))[0]
    assert np.allclose(view.to_image(u, v), vision.object_centre(frame)[:2], atol=0.05)
    assert np.allclose(view.to_image(u, v), truth, atol=0.1)


def test_jaw_widths_measured_at_one_zoom_serve_another(config):
    """A late frame comes from the zoom before: widths are kept in metres, not in that frame's pixels."""
    cfg, cam = _zoomed(config)
    earlier = cam.zoomed(0.97 * cam.focal_length, cam.depth)
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    vision = Vision(cfg.vision, cfg.gripper)
    pose = dataclasses.replace(aligned_pose(cfg.gripper, cfg.object), jaw_gap=cfg.object.diameter / 2 + 20e-6)
    scene = initial_scene(cfg.gripper, cfg.object, cfg.scene, pose)
    vision.measure_widths(renderer.render(scene, earlier), earlier)
    gap = vision.gap(renderer.render(scene, cam), cam).gap * cam.position_resolution
    assert gap == pytest.approx(2 * pose.jaw_gap, abs=0.2e-6)


def test_an_exposure_step_is_undone_before_measuring(config):
    cfg, cam = _zoomed(config)
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    vision = Vision(cfg.vision, cfg.gripper)
    vision.set_flat_field([renderer.render(Scene(()), cam)])
    frame = renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), cam)
    darker = Faults(FaultsConfig(exposure=dataclasses.replace(FaultsConfig().exposure, start=0.0, duration=1.0, factor=0.7)), np.random.default_rng(0)).apply(0.0, frame, cam)[0]
    assert abs(np.median(darker) - 0.7 * np.median(frame)) <= 1
    fixed = vision.correct_light(darker)
    assert abs(float(np.median(fixed)) - float(np.median(frame))) <= 1
    vision.measure_widths(vision.observe(frame, cam).frame, cam)
    assert vision.gap(vision.observe(darker, cam).frame, cam).gap == pytest.approx(vision.gap(frame, cam).gap, abs=0.05)


def test_object_centre_is_unbiased_under_noise(config):
    cfg = config("camera.noise_std=10")
    before, _ = Camera.views(cfg.camera, plane_z(cfg.gripper))
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0))
    clean = Renderer.for_camera(cfg.camera, cfg.scene.background, np.random.default_rng(0), noise_std=0.0)
    scene = initial_scene(cfg.gripper, cfg.object, cfg.scene)
    vision = Vision(cfg.vision, cfg.gripper)
    truth = np.array(vision.object_centre(clean.render(scene, before))[:2])
    found = np.array([vision.object_centre(renderer.render(scene, before))[:2] for _ in range(20)])
    assert np.abs(found.mean(axis=0) - truth).max() < 0.1


# -- closed loop -------------------------------------------------------------------------------
def test_the_approach_room_opens_as_the_object_clears_a_jaw():
    """Jaws 20 px wide at v = -100 and +100, fronts at u = 0; the object (reach 50 px) ahead at u = 200."""
    from mvsim.control.stages import approach_room
    from mvsim.vision.features import Box, Jaws

    box = Box(0, 1, 0, 1)
    jaws = Jaws(front_u=0.0, upper_v=-100.0, lower_v=100.0, upper_box=box, lower_box=box, level=20.0)

    def room(ov: float, tips_v: float = 0.0) -> float:
        return approach_room(200.0, ov, 50.0, jaws, tips_v, 20.0)

    assert room(0.0) == math.inf  # between the jaws, 40 px clear of each face
    assert room(-100.0, -100.0) == pytest.approx(150.0)  # on a jaw's centre line: its nearest point, ou - reach
    # Overlapping the upper jaw's face (v = -90) by 10 px: the circle's chord there.
    assert room(-50.0) == pytest.approx(200.0 - math.sqrt(50.0**2 - 40.0**2))
    rooms = [room(ov) for ov in (-100.0, -80.0, -60.0, -45.0)]
    assert rooms == sorted(rooms) and rooms[-1] > rooms[0] + 25.0
    assert room(-40.0) == math.inf  # just clear
    # Beyond the upper jaw (v = -200): the jaw passes the object on its way across, so it blocks
    # the approach though its bar does not overlap the object now.
    assert room(-200.0) == pytest.approx(150.0)
    # The lower jaw (v = +100), mirrored, and fronts elsewhere along the axis.
    assert room(50.0) == pytest.approx(200.0 - math.sqrt(50.0**2 - 40.0**2))
    assert room(200.0) == pytest.approx(150.0)
    ahead = Jaws(front_u=120.0, upper_v=-100.0, lower_v=100.0, upper_box=box, lower_box=box, level=20.0)
    assert approach_room(200.0, -200.0, 50.0, ahead, 0.0, 20.0) == pytest.approx(30.0)
    assert approach_room(100.0, -200.0, 50.0, ahead, 0.0, 20.0) == pytest.approx(-70.0)  # already past: no advance
    assert approach_room(200.0, math.nan, 50.0, jaws, 0.0, 20.0) == 0.0  # nothing measured: no advance


@pytest.mark.parametrize("angle", [-0.2, 0.2])
def test_the_approach_from_below_touches_nothing_and_settles_in_time(config, angle):
    """From below, the upper jaw must pass the object before the tips can advance onto it.

    No margin: at -0.2 rad the stage settles in 0.5 s, the bound, and a period more (the rule
    before the swept band's chord, 0.533 s) fails."""
    from mvsim.control import metrics
    from mvsim.control.episode import Loop
    from mvsim.control.stages import GripperPosition
    from mvsim.data.recorder import Memory, to_frame

    cfg = config(f"gripper.angle={angle}", "+start=below", "camera=microscope", "camera.blur_sigma=2")
    loop = Loop(cfg, None, Memory())
    assert loop.run([GripperPosition()]) == (True, None, None)
    df = to_frame(loop.recorder.records)
    assert df["true.contact_force"].abs().max() == 0.0
    m = metrics.gripper_position(df, loop.before.position_resolution, angle)
    assert max(m["settling_time_x_s"], m["settling_time_y_s"]) <= 0.5, m


@pytest.mark.slow
@pytest.mark.parametrize("overrides", [
    ["camera.blur_sigma=2"],
    ["camera.noise_std=10"],
    ["gripper.angle=0.2"],
    ["gripper.angle=-0.2", "+start=below"],
    ["camera=microscope"],
    ["camera=microscope", "actuator=piezo", "controller/force=improved_pid_piezo"],
], ids=lambda o: " ".join(o))
def test_the_episode_meets_the_paper_bounds_under_realistic_images(config, overrides, tmp_path):
    from mvsim.control.episode import Loop
    from mvsim.control.stages import episode_stages
    from mvsim.data.recorder import Memory
    from mvsim.reporting import robustness
    from mvsim.runner.tasks import episode_calibration, episode_metrics

    cfg = config(*overrides, "hold.duration=1.0")
    cal = episode_calibration(cfg, tmp_path)
    loop = Loop(cfg, cal, Memory())
    completed, failed, reason = loop.run(episode_stages())
    metrics = episode_metrics(cfg, loop, completed, failed, reason, cal)
    broken = robustness.failed_bounds(metrics, robustness.paper_bounds())
    assert completed, (failed, reason)
    assert not broken, {k: metrics for k in broken}


@pytest.mark.slow
def test_the_jaws_stop_before_the_nearer_one_touches_an_object_off_their_mid_line(config, tmp_path):
    """The gripper stage may leave the object off the jaws' mid-line (0.5 px in the initial view is
    2 um): closing on G1 would press the nearer jaw into it; the jaw stage must not."""
    from mvsim.control.episode import Loop, StageBase, Step
    from mvsim.control.stages import CameraControl, GripperPosition, JawPosition
    from mvsim.data.recorder import Memory, to_frame
    from mvsim.runner.tasks import episode_calibration
    from mvsim.sim.state import Command

    offset = 1.5e-6  # m, across the gripper axis

    class Nudge(StageBase):
        name = "nudge"

        def start(self, loop):
            self.steps = 0

        def step(self, loop, frame):
            self.steps += 1
            return Step(Command(vy=offset * loop.hz) if self.steps == 1 else Command(), self.steps > 2)

    cfg = config()
    loop = Loop(cfg, episode_calibration(cfg, tmp_path), Memory())
    completed, failed, reason = loop.run([GripperPosition(), Nudge(), CameraControl(), JawPosition()])
    assert completed, (failed, reason)
    df = to_frame(loop.recorder.records)
    jaw = df[df.stage == "jaw_position"]
    across = abs(jaw["true.tips_y"].iloc[0] - jaw["true.object_y"].iloc[0])
    assert across > 0.8 * offset  # the nudge left the object off the mid-line
    assert jaw[["true.contact_force_left", "true.contact_force_right"]].to_numpy().max() == 0.0
    # ... and stopped close to it: the nearer jaw within a um of the object.
    assert (jaw["true.jaw_gap"].iloc[-1] - cfg.object.diameter) / 2 - across < 1e-6
