import numpy as np
import pytest

from mvsim.imaging.camera import Camera
from mvsim.schema import CameraConfig, GripperConfig
from mvsim.sim.geometry import plane_z


@pytest.fixture
def cams():
    before = Camera.from_config(CameraConfig(), plane_z(GripperConfig()))
    return before, before.zoomed(0.035, 0.03923)


def test_table2_numbers(cams):
    before, after = cams
    assert before.depth == pytest.approx(0.04483, abs=1e-12)
    assert after.depth == pytest.approx(0.03923, abs=1e-12)
    assert round(before.position_resolution * 1e6, 2) == 4.48
    assert round(after.position_resolution * 1e6, 2) == 1.12
    assert [round(v * 1e3, 2) for v in before.field_of_view] == [4.48, 4.48]
    assert before.gain == pytest.approx(1e4)
    assert after.gain == pytest.approx(3.5e4)


def test_force_resolution_eq7(cams):
    before, after = cams
    k = 2.7778
    assert after.force_resolution(k) == pytest.approx(k * 0.03923 / 3.5e4)
    assert after.force_resolution(-k) == after.force_resolution(k)


def test_projection_round_trip(cams):
    rng = np.random.default_rng(1)
    for cam in cams:
        pts = np.stack([rng.uniform(3e-3, 7e-3, 50), rng.uniform(-2e-3, 2e-3, 50)], axis=1)
        assert np.allclose(cam.backproject(cam.project(pts)), pts, atol=1e-15, rtol=0)


def test_projection_is_eq1(cams):
    before, _ = cams
    pts = np.array([[5.0e-3, -0.2e-3], [5.2e-3, -0.2e-3], [5.0e-3, 0.3e-3]])
    uv = before.project(pts)
    # The optical axis hits the principal point; +x is +u, +y is -v; 1 px = Zc / Gx.
    assert uv[0] == pytest.approx([499.5, 499.5])
    assert uv[1][0] - uv[0][0] == pytest.approx(0.2e-3 / 4.483e-6)
    assert uv[2][1] - uv[0][1] == pytest.approx(-0.5e-3 / 4.483e-6)
    xyz = np.concatenate([pts, np.full((3, 1), before.plane_z)], axis=1)
    assert np.allclose(before.project3d(xyz), uv)
    hom = (before.intrinsic_matrix @ np.array([0.2e-3, 0.0, before.depth])).ravel()
    assert hom[:2] / hom[2] == pytest.approx(uv[1])


def test_principal_point_and_containment():
    cam = Camera.from_config(CameraConfig(principal_point=[400.0, 600.0]), 0.0)
    assert cam.project(np.array([[5e-3, -0.2e-3]]))[0] == pytest.approx([400.0, 600.0])
    assert cam.contains(np.array([[5e-3, -0.2e-3]]))
    assert not cam.contains(np.array([[9e-3, -0.2e-3]]))
