import numpy as np
import pytest

from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.schema import Config
from mvsim.sim.geometry import aligned_pose, initial_scene, plane_z, rectangle, to_world
from mvsim.sim.scene import disc_outline
from mvsim.sim.scene import Scene, Shape

BG, FG = 200, 40


def _camera(n: int = 64) -> Camera:
    # 1 px = 1 um on the plane: focal length equal to the depth and 1 um pixels.
    return Camera(1.0, 1e-6, (n, n), ((n - 1) / 2, (n - 1) / 2), (0.0, 0.0, 1.0), 0.0)


def _coverage(row: np.ndarray) -> np.ndarray:
    return (BG - row.astype(float)) / (BG - FG)


@pytest.mark.parametrize("edge_px", np.linspace(20.0, 21.0, 11))
def test_vertical_edge_recovered_to_a_tenth_of_a_pixel(edge_px):
    cam = _camera()
    x_edge = (edge_px - cam.principal_point[0]) * 1e-6
    box = rectangle(-1e-3, x_edge, -1e-3, 1e-3)
    img = Renderer(cam.resolution, BG, 0, 0, np.random.default_rng(0)).render(Scene((Shape("s", box, FG, (0.0, 0.0)),)), cam)
    # A half-plane covering pixel centres 0 .. e has total coverage e + 0.5 per row.
    estimate = _coverage(img[32]).sum() - 0.5
    assert abs(estimate - edge_px) < 0.1


@pytest.mark.parametrize("edge_px", [30.13, 30.5, 30.77])
@pytest.mark.parametrize("angle", [0.0, 0.2, -0.35])
def test_slanted_edge_recovered_to_a_tenth_of_a_pixel(edge_px, angle):
    # A large box whose bottom edge, rotated by `angle`, crosses the middle column at edge_px.
    cam = _camera()
    col = 32
    x = (col - cam.principal_point[0]) * 1e-6
    y = (cam.principal_point[1] - edge_px) * 1e-6
    box = to_world(rectangle(-1e-3, 1e-3, 0.0, 2e-3), x, y, angle)
    img = Renderer(cam.resolution, BG, 0, 0, np.random.default_rng(0)).render(Scene((Shape("s", box, FG, (0.0, 0.0)),)), cam)
    # The shape covers the column from the top down to the edge: coverage sums to edge + 0.5.
    estimate = _coverage(img[:, col]).sum() - 0.5
    assert abs(estimate - edge_px) < 0.1


def test_noise_is_reproducible_from_the_seed():
    cfg = Config()
    cam = Camera.from_config(cfg.camera, plane_z(cfg.gripper))
    scene = initial_scene(cfg.gripper, cfg.object, cfg.scene)

    def frames(seed):
        r = Renderer(cam.resolution, 220, 3.0, 0.0, np.random.default_rng(seed))
        return [r.render(scene, cam) for _ in range(2)]

    a, b, c = frames(7), frames(7), frames(8)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[0], a[1])
    assert not np.array_equal(a[0], c[0])
    residual = a[0].astype(float) - Renderer(cam.resolution, 220, 0.0, 0.0, np.random.default_rng(0)).render(scene, cam)
    assert residual.std() == pytest.approx(3.0, rel=0.05)


def test_blur_keeps_the_edge_position():
    cam = _camera()
    x_edge = (20.3 - cam.principal_point[0]) * 1e-6
    box = rectangle(-1e-3, x_edge, -1e-3, 1e-3)
    img = Renderer(cam.resolution, BG, 0, 1.5, np.random.default_rng(0)).render(Scene((Shape("s", box, FG, (0.0, 0.0)),)), cam)
    assert abs(_coverage(img[32]).sum() - 0.5 - 20.3) < 0.1
    assert 0.05 < _coverage(img[32])[18] < 0.999  # the edge is spread over several pixels


def test_default_scene_renders_what_the_camera_sees():
    cfg = Config()
    before = Camera.from_config(cfg.camera, plane_z(cfg.gripper))
    after = before.zoomed(cfg.camera.zoom.focal_length, cfg.camera.zoom.distance)
    r = Renderer(before.resolution, cfg.scene.background, 0, 0, np.random.default_rng(0))
    img = r.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), after)
    assert img.shape == (1000, 1000) and img.dtype == np.uint8
    u, v = np.rint(after.project(np.array(cfg.object.position[:2])[None])[0]).astype(int)
    assert img[v, u] == cfg.scene.object
    # The object's area in pixels matches pi r^2 at 1.12 um/px to within 0.5 %.
    area = ((cfg.scene.background - img.astype(float)) / (cfg.scene.background - cfg.scene.object))[v - 250:v + 250, u - 250:u + 250]
    expected = np.pi * (cfg.object.diameter / 2 / after.position_resolution) ** 2
    assert area.clip(0, 1).sum() == pytest.approx(expected, rel=5e-3)
    # A second render is identical: the renderer restores its canvas.
    assert np.array_equal(img, r.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), after))


def test_render_into_reuses_its_buffer_and_matches_render():
    cfg = Config()
    cam = Camera.from_config(cfg.camera, plane_z(cfg.gripper))
    a = Renderer(cam.resolution, 220, 0.0, 0.0, np.random.default_rng(0))
    b = Renderer(cam.resolution, 220, 0.0, 0.0, np.random.default_rng(0))
    scenes = [initial_scene(cfg.gripper, cfg.object, cfg.scene), initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object))]
    first = b.render_into(scenes[0], cam)
    for scene in scenes + scenes[::-1]:
        out = b.render_into(scene, cam)
        assert out is first
        assert np.array_equal(out, a.render(scene, cam))


def _box_scene(x0_um: float) -> Scene:
    return Scene((Shape("part", rectangle(x0_um * 1e-6, 10e-6, 20e-6, 30e-6), FG, (0.0, 0.0)),))


def test_a_scene_that_did_not_move_keeps_its_frame_and_one_that_moved_is_drawn_again(monkeypatch):
    """Issue 25: outlines within REUSE_TOLERANCE_PX of where they were drawn reuse the canvas; beyond it the frame is drawn."""
    from mvsim.imaging import canvas

    cam = _camera()
    r = Renderer(cam.resolution, BG, 0.0, 0.0, np.random.default_rng(0))
    drawn = []
    real = canvas.Canvas.draw
    monkeypatch.setattr(canvas.Canvas, "draw", lambda self, o, c, m=None: drawn.append(1) or real(self, o, c, m))
    first = r.render_into(_box_scene(20.0), cam).copy()
    again = r.render_into(_box_scene(20.0 + 0.5 * canvas.REUSE_TOLERANCE_PX), cam)  # 1 px = 1 um
    assert len(drawn) == 1 and np.array_equal(again, first)
    moved = r.render_into(_box_scene(20.3), cam)
    assert len(drawn) == 2 and not np.array_equal(moved, first)
    assert np.array_equal(moved, Renderer(cam.resolution, BG, 0.0, 0.0, np.random.default_rng(0)).render(_box_scene(20.3), cam))


@pytest.mark.parametrize("blur", [0.0, 1.0])
def test_redrawing_only_the_shapes_that_moved_gives_the_full_drawing_exactly(blur, monkeypatch):
    """Issue 26: when only some outlines move and their boxes are apart from the others', only they
    are redrawn; frame after frame of random moves (boxes apart, touching, overlapping, leaving the
    view) the kept frame equals a fresh renderer's, pixel for pixel; a box moved along the pixel
    grid repaints only its rows and columns whose coverage changed."""
    from mvsim.imaging import canvas

    cam = _camera(96)  # +-48 um
    rng = np.random.default_rng(3)
    kept = Renderer(cam.resolution, BG, 0.0, blur, np.random.default_rng(0))
    partial, boxes_moved = [], []
    real, real_move = canvas.Canvas._redraw, canvas.Canvas._move_box
    monkeypatch.setattr(canvas.Canvas, "_redraw", lambda self, o, m: partial.append(r := real(self, o, m)) or r)
    monkeypatch.setattr(canvas.Canvas, "_move_box", lambda self, a, b, g: boxes_moved.append(1) or real_move(self, a, b, g))
    pos = {"a": [-30.0, -25.0], "b": [10.0, 5.0], "c": [-20.0, 20.0]}  # um
    for k in range(60):
        name = ("a", "b", "c")[k % 3]
        if rng.random() < 0.8:
            pos[name][0] += float(rng.normal(0.0, 8.0))
            pos[name][1] += float(rng.normal(0.0, 8.0))
        scene = Scene(
            (
                Shape("a", rectangle(*(np.array([pos["a"][0], pos["a"][0] + 15.0, pos["a"][1], pos["a"][1] + 12.0]) * 1e-6)), FG, (0.0, 0.0)),
                Shape("b", disc_outline((pos["b"][0] * 1e-6, pos["b"][1] * 1e-6), 9e-6, [], 64), 120, (0.0, 0.0)),
                Shape("c", rectangle(*(np.array([pos["c"][0] + 0.3, pos["c"][0] + 20.3, pos["c"][1], pos["c"][1] + 7.4]) * 1e-6)), 60, (0.0, 0.0)),
            )
        )
        frame = kept.render_into(scene, cam)
        fresh = Renderer(cam.resolution, BG, 0.0, blur, np.random.default_rng(0)).render(scene, cam)
        assert np.array_equal(frame, fresh), k
    redrawn = [t for t in partial if t is not None]
    if blur:
        assert not redrawn  # blurred together, the shapes are never redrawn apart
    else:
        assert len(redrawn) > 10 and len(redrawn) < len(partial)  # both paths were taken
        assert len(boxes_moved) > 5  # and boxes were moved by their changed rows and columns


def test_a_noisy_camera_exposes_a_kept_canvas_with_new_noise():
    cam = _camera()
    r = Renderer(cam.resolution, BG, 3.0, 0.0, np.random.default_rng(0))
    a = r.render_into(_box_scene(20.0), cam).copy()
    b = r.render_into(_box_scene(20.0), cam).copy()
    assert not np.array_equal(a, b)  # the scene kept, the noise drawn again
    assert abs(float(a.mean()) - float(b.mean())) < 1.0


def _assert_exact_band(cam: Camera, shape: Shape, uv: np.ndarray) -> None:
    """Every partly covered pixel of ``shape`` drawn alone is clip(0.5 - d) of its exact signed
    distance d to the outline ``uv`` (px; OpenCV's pointPolygonTest over every segment)."""
    import cv2

    img = Renderer(cam.resolution, BG, 0.0, 0.0, np.random.default_rng(0)).render(Scene((shape,)), cam)
    contour = uv.astype(np.float32).reshape(-1, 1, 2)
    rows, cols = np.nonzero((img > FG) & (img < BG))
    assert len(rows) > 100
    for v, u in zip(rows, cols):
        d = cv2.pointPolygonTest(contour, (float(u), float(v)), True)  # > 0 inside
        want = BG + np.clip(0.5 + d, 0.0, 1.0) * (FG - BG)
        assert abs(float(img[v, u]) - want) <= 0.51 + 0.01 * (BG - FG), (u, v)


def test_a_squeezed_outline_finds_each_edge_pixels_nearest_segment():
    """The object pressed flat (a star-shaped outline with corners, 1440 vertices of 0.13 px here): each
    band pixel's coverage is clip(0.5 - d) of its exact signed distance d to the whole outline (OpenCV's
    pointPolygonTest over every segment), whatever segment its angle names first."""

    from mvsim.imaging import coverage
    from mvsim.sim.scene import disc_outline

    cam = _camera(96)
    outline = disc_outline((0.0, 0.0), 30e-6, [(0.0, 1.0, 4e-6), (0.0, -1.0, 4e-6)], 1440, 0.3)
    uv = cam.project(outline)
    assert not coverage.is_smooth(uv) and coverage.star_angles(uv) is not None  # the path under test
    _assert_exact_band(cam, Shape("object", outline, FG, (0.0, 0.0)), uv)


def test_render_between_two_render_intos_does_not_leave_a_stale_buffer():
    cam = _camera()
    r = Renderer(cam.resolution, BG, 0.0, 0.0, np.random.default_rng(0))
    a = r.render_into(_box_scene(20.0), cam).copy()
    b = r.render(_box_scene(30.0), cam)
    again = r.render_into(_box_scene(30.0), cam)
    assert np.array_equal(again, b) and not np.array_equal(again, a)


def test_a_turned_bar_takes_its_exact_signed_distance():
    """A jaw turned off the pixel grid (a small convex outline): every band pixel's coverage is
    clip(0.5 - d) of its exact signed distance d to the outline (OpenCV's pointPolygonTest)."""

    from mvsim.imaging import coverage

    cam = _camera(96)
    c, s = np.cos(0.1), np.sin(0.1)
    bar = rectangle(-35e-6, 35e-6, -6e-6, 6e-6) @ np.array([[c, s], [-s, c]]) + np.array([1.3e-6, 0.4e-6])
    uv = cam.project(bar)
    assert coverage.is_small_convex(uv) and not coverage.is_pixel_aligned_box(uv)  # the path under test
    _assert_exact_band(cam, Shape("jaw_left", bar, FG, (0.0, 0.0)), uv)


def test_convex_signed_distance_is_the_distance_to_the_outline():
    import cv2

    from mvsim.imaging.coverage import convex_signed_distance

    rng = np.random.default_rng(3)
    poly = np.array([[10.0, 12.0], [70.0, 18.0], [64.0, 41.0], [30.0, 50.0], [8.0, 33.0]])
    pts = rng.uniform(0.0, 80.0, (2000, 2))
    contour = poly.astype(np.float32).reshape(-1, 1, 2)
    want = np.array([-cv2.pointPolygonTest(contour, (float(x), float(y)), True) for x, y in pts])
    np.testing.assert_allclose(convex_signed_distance(pts, poly), want, atol=1e-4)
    np.testing.assert_allclose(convex_signed_distance(pts, poly[::-1]), want, atol=1e-4)  # either orientation



def test_turned_boxes_take_their_exact_coverage_on_every_pixel():
    """Seeded boxes at every angle and size, inside the image and across its edges: each pixel, not
    only the band's, is clip(0.5 - d) of its signed distance d to the outline. The band found from
    the box's half-planes must reach past where OpenCV's fill spills (up to 1.84 px outside): a band
    1 px wide leaves filled pixels outside; and a box reaching beyond the image must be cut before
    it is filled (OpenCV paints the edge column on rows the box passes wholly beyond it)."""
    from mvsim.imaging.canvas import Canvas
    from mvsim.imaging.coverage import convex_signed_distance

    rng = np.random.default_rng(3)
    yy, xx = np.mgrid[0:120, 0:120]
    centres = np.stack([xx.ravel(), yy.ravel()], axis=1).astype(float)
    for k in range(400):
        half = np.array([rng.uniform(1.0, 50.0), rng.uniform(1.0, 15.0)])
        c, s = np.cos(a := rng.uniform(0.0, np.pi)), np.sin(a)
        middle = rng.uniform(40.0, 80.0, 2) if k < 150 else rng.uniform(-30.0, 150.0, 2)
        uv = (np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half) @ np.array([[c, s], [-s, c]]) + middle
        canvas = Canvas((120, 120), float(BG), 0.0)
        canvas.draw([("box", float(FG), uv, (0.0, 0.0), None)], _camera(120))
        want = BG + np.clip(0.5 - convex_signed_distance(centres, uv), 0.0, 1.0) * (FG - BG)
        np.testing.assert_allclose(canvas.radiance.ravel(), want, atol=1e-3, err_msg=f"box {k}")


def test_a_disc_draws_as_its_polygon_does():
    """The object's band found from its disc (rows of the disc and its flats, each pixel's segment
    from its angle about the centre) is another set of pixels than the band marked by drawing the
    polygon's outline, but every pixel's radiance comes out the same: seeded discs from 0.2 to 75 px,
    0-3 flats (deep ones too), coarse and fine outlines, across the image's edges."""
    from mvsim.imaging.band import disc_in_pixels
    from mvsim.imaging.canvas import Canvas
    from mvsim.sim.scene import Disc

    rng = np.random.default_rng(5)
    cam = _camera(160)
    for k in range(120):
        r = 10 ** rng.uniform(np.log10(0.2e-6), np.log10(75e-6))
        cuts = tuple((np.cos(a), np.sin(a), rng.uniform(0.0, 0.9) * r) for a in rng.uniform(0.0, 2 * np.pi, rng.integers(0, 4)))
        centre = tuple(rng.uniform(-8e-6, 8e-6, 2)) if k < 80 else tuple(rng.uniform(-90e-6, 90e-6, 2))
        disc = Disc(centre, r, cuts, int(rng.choice([96, 360, 1440])), rng.uniform(0.0, 6.0))
        uv = cam.project(disc.outline)
        fast, marked = Canvas((160, 160), float(BG), 0.0), Canvas((160, 160), float(BG), 0.0)
        fast.draw([("object", float(FG), uv, (0.0, 0.0), disc_in_pixels(disc, cam))], cam)
        marked.draw([("object", float(FG), uv, (0.0, 0.0), None)], cam)
        np.testing.assert_array_equal(fast.radiance, marked.radiance, err_msg=f"disc {k}")


def test_a_cut_without_a_direction_cuts_nothing_and_one_through_the_centre_takes_the_marked_band():
    from mvsim.imaging.band import disc_in_pixels
    from mvsim.sim.scene import Disc

    cam = _camera(96)
    plain = disc_in_pixels(Disc((0.0, 0.0), 20e-6, (), 96, 0.0), cam)
    assert disc_in_pixels(Disc((0.0, 0.0), 20e-6, ((0.0, 0.0, 0.0),), 96, 0.0), cam) == plain
    assert disc_in_pixels(Disc((0.0, 0.0), 20e-6, ((1.0, 0.0, 20e-6),), 96, 0.0), cam) is None


def test_a_shape_and_its_disc_move_together():
    from mvsim.sim.scene import Disc

    disc = Disc((0.0, 0.0), 10e-6, ((1.0, 0.0, 1e-6),), 96, 0.0)
    shape = Shape("object", disc.outline, FG, (0.0, 0.0), disc)
    moved = shape.moved((2e-6, -1e-6))
    np.testing.assert_allclose(moved.polygon, shape.polygon + [2e-6, -1e-6], atol=1e-18)
    assert moved.disc.centre == (2e-6, -1e-6)
    with pytest.raises(ValueError, match="disc's outline"):
        Shape("object", disc.outline + 1e-6, FG, (0.0, 0.0), disc)
