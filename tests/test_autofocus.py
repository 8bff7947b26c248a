"""Autofocus (issue 27, 3): focus measures, the lens searched through the camera only, its metrics."""

import cv2
import numpy as np
import pytest

from mvsim.control import metrics as M
from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.data.recorder import Memory, to_frame
from mvsim.schema import ConfigError
from mvsim.vision import vbfm
from mvsim.vision.focus import MEASURES

UM = 1e-6


@pytest.mark.parametrize("name", sorted(MEASURES))
def test_a_focus_measure_falls_as_the_frame_blurs(name):
    frame = np.full((200, 200), 220, np.uint8)
    cv2.circle(frame, (100, 100), 60, 90, -1, cv2.LINE_AA)
    values = [MEASURES[name](cv2.GaussianBlur(frame, (0, 0), s) if s else frame) for s in (0, 1.0, 2.0, 4.0, 8.0)]
    assert all(a > b for a, b in zip(values, values[1:])), values


def _focus(config, *overrides):
    cfg = config("camera=microscope", "stop_after=camera_control", *overrides)
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, _, reason = loop.run(episode_stages(), cfg.stop_after)
    assert completed, reason
    return loop, M.autofocus(to_frame(loop.recorder.records), cfg.object.position[2])


@pytest.mark.slow
@pytest.mark.parametrize("method", ["sweep", "hill_climb"])
@pytest.mark.parametrize("offset_um", [-150.0, 120.0])
def test_autofocus_brings_the_object_into_focus_from_either_side(config, method, offset_um):
    """Started 120-150 um off focus (8-9 px of blur in the zoomed view), the search ends within
    8 um of the object's true height, seeing only frames and its own lens position."""
    loop, m = _focus(config, f"camera.autofocus.method={method}", f"camera.autofocus.start_offset={offset_um * UM}")
    assert m["start_error_um"] == pytest.approx(abs(offset_um), abs=1e-6)
    assert m["focus_error_um"] < 8.0, m
    assert 3 <= m["frames"] <= loop.cfg.camera.autofocus.max_frames
    # The next stages take the frames at the focus found.
    assert abs(loop.camera.focal_plane_z - loop.cfg.object.position[2]) == pytest.approx(m["focus_error_um"] * UM, abs=1e-9)


def test_without_autofocus_the_lens_stays_off_focus(config):
    loop, m = _focus(config, "camera.autofocus.start_offset=1.2e-4")
    assert m == {}
    assert loop.camera.focal_plane_z - loop.cfg.object.position[2] == pytest.approx(120 * UM, abs=1e-9)


def test_the_focus_follows_the_object_in_the_images_not_the_config(config):
    """The object 60 um higher than the gripper's mid-plane (the config's focus): the search finds
    the object's height, which only its images show."""
    z = config().object.position[2] + 60 * UM
    loop, m = _focus(config, "camera.autofocus.method=hill_climb", f"object.position=[5.2e-3,-0.2e-3,{z!r}]")
    assert m["start_error_um"] == pytest.approx(60.0, abs=1e-6)
    assert m["focus_error_um"] < 8.0, m


@pytest.mark.parametrize(
    "overrides, key",
    [
        (["camera.autofocus.method=sweep"], "camera.autofocus.method"),  # the pinhole camera is sharp at every depth
        (["camera=microscope", "camera.autofocus.method=spiral"], "camera.autofocus.method"),
        (["camera=microscope", "camera.autofocus.measure=entropy"], "camera.autofocus.measure"),
        (["camera=microscope", "camera.autofocus.method=sweep", "camera.autofocus.steps=2"], "camera.autofocus.steps"),
        (["camera=microscope", "camera.autofocus.range=-1e-4"], "camera.autofocus.range"),
        (["camera=microscope", "camera.autofocus.start_offset=0.02"], "camera.autofocus.start_offset"),
    ],
)
def test_bad_autofocus_settings_are_one_line_errors(config, overrides, key):
    with pytest.raises(ConfigError) as err:
        config(*overrides)
    assert str(err.value).startswith(key) and "\n" not in str(err.value)


def test_the_report_tables_each_search_of_the_study_and_plots_it(tmp_path):
    from mvsim.reporting import figures
    from mvsim.reporting.autofocus import LABEL, autofocus_table
    from mvsim.reporting.catalog import Run

    def run(method, offset, error, frames, label=LABEL):
        flat = {"camera.autofocus.method": method, "camera.autofocus.measure": "laplacian", "camera.autofocus.start_offset": offset}
        metrics = {"autofocus": {"frames": frames, "time_s": frames / 30, "focus_error_um": error, "start_error_um": abs(offset) * 1e6, "measure_gain": 3.0}}
        return Run(tmp_path / f"{method}{offset}", None, metrics, params={"label": label}, flat=flat)

    runs = [run("sweep", 1.1e-4, 4.8, 14), run("hill_climb", -7e-5, 1.25, 10), run("hill_climb", 4e-5, 2.5, 9), run("sweep", 4e-5, 9.9, 14, label="other")]
    table = autofocus_table(runs)
    assert list(table["method"]) == ["hill_climb", "hill_climb", "sweep"]  # the study's runs only
    assert list(table["start offset [um]"]) == pytest.approx([-70.0, 40.0, 110.0])
    assert list(table["focus error [um]"]) == [1.25, 2.5, 4.8] and list(table["frames"]) == [10, 9, 14]
    assert figures.autofocus(table) is not None
