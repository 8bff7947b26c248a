import json
import math

import numpy as np
import pytest
from conftest import MVSIM, run_mvsim
from mcap.reader import make_reader

from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.data.recorder import Memory, read_frames, read_metadata, read_state
from mvsim.runner.tasks import calibrate
from mvsim.sim.plant import snapshot
from mvsim.sim.scene import Scene
from mvsim.vision import vbfm

SECTIONS = {
    "gripper_position": {"settling_time_x_s", "settling_time_y_s", "steady_state_error_x_px", "steady_state_error_y_px", "overshoot_x_px", "overshoot_y_px"},
    "camera_control": {"position_resolution_before_um", "position_resolution_after_um", "motion_range_before_mm", "motion_range_after_mm"},
    "jaw_position": {"contact_detection_gap_um", "contact_force_at_detection_uN", "adjustment_time_s", "max_contact_force_uN", "length_measurements", "object_length_um"},
    "force_control": {"measured_position_resolution_um", "measured_force_resolution_uN", "gap_noise_um", "position_resolution_um", "force_resolution_uN", "max_force_error_uN", "settling_time_s", "steady_state_error_pct", "overshoot_pct"},
    "hold": {"max_force_error_uN"},
    "release": {"detached", "release_time_s", "stuck_to_tip", "drag_um"},
}
STAGES = ["gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release"]


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("episode") / "run"
    proc = run_mvsim(f"hydra.run.dir={run_dir}")
    return run_dir, proc


def _metrics(run_dir):
    return json.loads((run_dir / "metrics.json").read_text())


def assert_paper_new_generation(m):
    g, j, f = m["gripper_position"], m["jaw_position"], m["force_control"]
    assert g["settling_time_x_s"] <= 0.5 and g["settling_time_y_s"] <= 0.5
    assert g["steady_state_error_x_px"] < 0.5 and g["steady_state_error_y_px"] < 0.5
    assert g["overshoot_x_px"] < 0.5 and g["overshoot_y_px"] < 0.5
    assert j["max_contact_force_uN"] < 2  # the paper's 0 uN, within one period's closing past contact
    assert -0.5 < j["contact_detection_gap_um"] < 0.25  # contact is declared at contact, not microns before
    assert f["settling_time_s"] < 1.5
    assert f["steady_state_error_pct"] < 1.2
    assert f["max_force_error_uN"] < 4
    assert m["release"]["detached"] is True


def test_default_episode_completes_all_six_stages(default_run):
    run_dir, proc = default_run
    assert proc.returncode == 0, proc.stderr
    for name in ("state.mcap", "images.mcap", "metrics.json", "calibration.json"):
        assert (run_dir / name).is_file()
    assert not list(run_dir.glob(".*.tmp"))
    m = _metrics(run_dir)
    assert set(m) == {"completed", "failed_stage", "failure", "stages"} | set(SECTIONS)
    assert m["completed"] is True and m["failed_stage"] is None and m["failure"] is None
    assert list(m["stages"]) == STAGES
    for section, keys in SECTIONS.items():
        assert set(m[section]) == keys, section
    starts = [m["stages"][s]["start_s"] for s in STAGES]
    assert starts == sorted(starts)
    assert m["camera_control"]["position_resolution_before_um"] == pytest.approx(4.483)
    assert m["jaw_position"]["object_length_um"] == pytest.approx(500, abs=0.2)
    assert_paper_new_generation(m)
    assert "completed: true" in proc.stdout and "force_control:" in proc.stdout


def test_state_and_images_open_as_foxglove_mcap(default_run):
    run_dir, _ = default_run
    with open(run_dir / "state.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {s.name for s in summary.schemas.values()}
        assert schemas == {"mvsim.State"}
        assert [c.topic for c in summary.channels.values()] == ["/state"]
    with open(run_dir / "images.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
        assert {s.name for s in summary.schemas.values()} == {"foxglove.RawImage", "foxglove.CameraCalibration"}
        image_channel = next(c.id for c in summary.channels.values() if c.topic == "/camera/image")
    state = read_state(run_dir / "state.mcap")
    assert set(state["stage"]) == set(STAGES)
    assert np.all(np.diff(state["t"].to_numpy()) > 0)
    meta = read_metadata(run_dir / "state.mcap")
    assert json.loads(meta["metrics"]["json"]) == _metrics(run_dir)
    assert "reference_force" in meta["config"]["yaml"]
    frames = list(read_frames(run_dir / "images.mcap", [0, 5]))
    assert [i for _, i, _ in frames] == [0, 5]
    assert frames[0][2].shape == (1000, 1000) and frames[0][2].dtype == np.uint8
    assert len(state) == summary.statistics.channel_message_counts[image_channel]


@pytest.mark.slow
@pytest.mark.parametrize("hz", [10, 20, 40])
def test_new_generation_performance_across_sample_frequencies(tmp_path, hz):
    proc = run_mvsim(f"sample_hz={hz}", "record.images=none", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    assert not (tmp_path / "images.mcap").exists()
    m = _metrics(tmp_path)
    assert m["completed"] is True
    assert_paper_new_generation(m)


def test_stop_after_runs_only_up_to_that_stage(tmp_path):
    proc = run_mvsim("stop_after=jaw_position", "record.images=none", "vbfm.calibration=paper", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    m = _metrics(tmp_path)
    assert m["completed"] is True
    assert list(m["stages"]) == STAGES[:3]
    assert m["force_control"] is None and m["hold"] is None and m["release"] is None


def test_a_stage_that_cannot_finish_ends_the_run_with_its_reason(tmp_path):
    proc = run_mvsim("gripper_position.settle_band_px=1e-6", "record.images=none", "vbfm.calibration=paper", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 1, proc.stderr  # ran but failed
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1 and "timeout" in proc.stderr
    assert json.loads((tmp_path / "status.json").read_text())["status"] == "failed"
    m = _metrics(tmp_path)
    assert m["completed"] is False
    assert m["failed_stage"] == "gripper_position"
    assert "timeout" in m["failure"]
    assert (tmp_path / "state.mcap").is_file()


def test_the_same_seeded_episode_twice_gives_identical_state(tmp_path):
    dirs = [tmp_path / "a", tmp_path / "b"]
    for d in dirs:
        proc = run_mvsim("seed=7", "record.images=5", f"hydra.run.dir={d}")
        assert proc.returncode == 0, proc.stderr

    def messages(path):
        with open(path, "rb") as f:
            return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages()]

    a, b = (messages(d / "state.mcap") for d in dirs)
    assert len(a) > 100
    assert a == b
    assert messages(dirs[0] / "images.mcap") == messages(dirs[1] / "images.mcap")
    n = len(read_state(dirs[0] / "state.mcap"))
    with open(dirs[0] / "images.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    # Every 5th frame, each with its camera calibration.
    assert all(count == math.ceil(n / 5) for count in summary.statistics.channel_message_counts.values())
    assert len(summary.statistics.channel_message_counts) == 2


def _gripper_end(config, shift_px=(0.0, 0.0)):
    cfg = config("stop_after=gripper_position")
    loop = Loop(cfg, vbfm.PAPER, Memory())
    du, dv = shift_px

    def render():
        # Draw the object shifted in the image; the physics does not move it.
        scene = snapshot(loop.plant, cfg.scene)
        res = loop.camera.position_resolution
        shapes = tuple(s.moved((du * res, -dv * res)) if s.name == "object" else s for s in scene.shapes)
        return loop.renderer.render(Scene(shapes), loop.camera)

    loop.render_frame = render
    completed, _, _ = loop.run(episode_stages(), cfg.stop_after)
    assert completed
    t = loop.plant.truth()
    return np.array(t.tips_centre), loop.before.position_resolution


def test_the_loop_closes_through_the_images(config):
    base, res = _gripper_end(config)
    shifted, _ = _gripper_end(config, (7.0, -4.0))
    moved_px = (shifted - base) / res
    # +7 px in u is +x in the world, -4 px in v is +y.
    assert moved_px[0] == pytest.approx(7.0, abs=0.15)
    assert moved_px[1] == pytest.approx(4.0, abs=0.15)


def test_calibration_slope_matches_the_stiffness_and_ignores_jaw_velocity(config):
    slopes = []
    for v in (10e-6, 20e-6, 40e-6):
        cal, pairs, _ = calibrate(config(f"calibration.jaw_velocity={v}"))
        assert -cal.slope_N_per_m == pytest.approx(2.7778, rel=0.01)
        assert cal.r2 >= 0.999
        assert cal.n_points == pairs["gap"].size >= 10
        slopes.append(cal.slope_N_per_m)
    assert (max(slopes) - min(slopes)) / abs(np.mean(slopes)) < 0.01


def test_calibration_task_writes_its_files_and_an_episode_uses_them(tmp_path):
    cal_dir = tmp_path / "cal"
    proc = run_mvsim("task=calibration", "record.images=none", f"hydra.run.dir={cal_dir}")
    assert proc.returncode == 0, proc.stderr
    cal = json.loads((cal_dir / "calibration.json").read_text())
    assert set(cal) == {"slope_N_per_m", "intercept_N", "r2", "n_points", "jaw_velocity_m_per_s"}
    assert json.loads((cal_dir / "metrics.json").read_text())["calibration"] == cal
    assert (cal_dir / "calibration.png").stat().st_size > 1000
    ep = tmp_path / "ep"
    proc = run_mvsim(f"vbfm.calibration={cal_dir / 'calibration.json'}", "stop_after=force_control", "record.images=none", f"hydra.run.dir={ep}")
    assert proc.returncode == 0, proc.stderr
    assert _metrics(ep)["completed"] is True
    assert not (ep / "calibration.json").exists()


def test_stability_task(tmp_path):
    proc = run_mvsim("task=stability", "stability.repeats=12", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    s = _metrics(tmp_path)["stability"]
    assert s["repeats"] == 12 and s["noise_std"] > 0
    assert set(s["methods"]) == {"original", "new", "center_point", "find_peaks"}
    for name, stats in s["methods"].items():
        assert len(stats["values_um"]) == 12
        assert stats["min_um"] <= stats["mean_um"] <= stats["max_um"]
    new, original = s["methods"]["new"], s["methods"]["original"]
    # The new measurement resolves a fraction of a pixel and stays within a tenth of one.
    assert new["mean_um"] == pytest.approx(500, abs=0.1)
    assert new["std_um"] < 0.35  # 7 noisy pixels per end: ~0.15 um expected at noise 2
    # The original counts whole pixels.
    px = 0.03923 / 0.035
    assert (original["mean_um"] / px) == pytest.approx(round(original["mean_um"] / px), abs=1e-6)


def test_playback_frame_and_video(default_run, tmp_path):
    import subprocess

    run_dir, _ = default_run
    playback = MVSIM.with_name("mvsim-playback")
    out = tmp_path / "f.png"
    proc = subprocess.run([str(playback), str(run_dir), "--frame", "10", "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    import cv2

    img = cv2.imread(str(out))
    assert img.shape == (1000, 1000, 3)
    video = tmp_path / "v.mp4"
    proc = subprocess.run([str(playback), str(run_dir), "--video", str(video), "--speed", "2"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    cap = cv2.VideoCapture(str(video))
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    fps = cap.get(cv2.CAP_PROP_FPS)
    cap.release()
    assert n == len(read_state(run_dir / "state.mcap"))
    assert fps == pytest.approx(60, rel=0.01)
    proc = subprocess.run([str(playback), str(run_dir), "--frame", "100000"], capture_output=True, text=True)
    assert proc.returncode == 2 and "frame 100000" in proc.stderr and f"valid frames are 0 to {n - 1}" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def _codec(path) -> str:
    import subprocess

    import imageio_ffmpeg

    info = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)], capture_output=True, text=True).stderr
    return next(line for line in info.splitlines() if "Video:" in line)


def test_playback_writes_videos_browsers_play_and_draws_what_vision_measured(default_run, tmp_path):
    import subprocess

    import cv2

    run_dir, _ = default_run
    playback = str(MVSIM.with_name("mvsim-playback"))
    for name, codec in (("v.mp4", "h264"), ("v.webm", "vp9"), ("v.gif", "gif")):
        proc = subprocess.run([playback, str(run_dir), "--video", str(tmp_path / name), "--speed", "4"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        assert codec in _codec(tmp_path / name) and "yuv420p" in _codec(tmp_path / name) if codec != "gif" else True
    # Next to the run when no path is given.
    proc = subprocess.run([playback, str(run_dir), "--video"], capture_output=True, text=True)
    assert proc.returncode == 0 and (run_dir / "playback.mp4").exists(), proc.stderr
    (run_dir / "playback.mp4").unlink()
    # The overlay draws the tip region and the faces where the state says the vision found them.
    state = read_state(run_dir / "state.mcap")
    k = int(np.nonzero((state["stage"] == "force_control").to_numpy())[0][5])
    plain, drawn = tmp_path / "plain.png", tmp_path / "drawn.png"
    for out, extra in ((plain, []), (drawn, ["--overlay"])):
        assert subprocess.run([playback, str(run_dir), "--frame", str(k), "--out", str(out), *extra], capture_output=True).returncode == 0
    a, b = cv2.imread(str(plain)).astype(int), cv2.imread(str(drawn)).astype(int)
    (u0, v0), _, (u1, v1), _ = state["measured.roi_px"].iloc[k]
    face = state["measured.face_left_px"].iloc[k]
    row = int(round(face[0][1]))
    changed = np.abs(a - b).sum(axis=2) > 0
    assert changed[row, int(u0) + 5 : int(u1) - 5].mean() > 0.9  # the upper face's line
    assert changed[int(v0) + 5 : int(v1) - 5, int(round(u0))].mean() > 0.9  # the region's left side
    assert not changed[900:, :400].any()  # nothing drawn far from them


def test_original_generation_two_state_jaw_closing(tmp_path):
    proc = run_mvsim("experiment=original_generation", "stop_after=jaw_position", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    j = _metrics(tmp_path)["jaw_position"]
    assert j["length_measurements"] == 20
    assert j["object_length_um"] == pytest.approx(500, abs=0.2)
    # 20 frames of measuring before the jaws move: slower than the new single-state stage.
    assert j["adjustment_time_s"] > 20 / 30


@pytest.mark.slow
@pytest.mark.parametrize("hz", [1, 7, 55, 200])
def test_any_sample_frequency_from_1_to_200_hz_completes(tmp_path, hz):
    proc = run_mvsim(f"sample_hz={hz}", "record.images=none", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    m = _metrics(tmp_path)
    assert m["completed"] is True, m["failure"]
    assert m["jaw_position"]["max_contact_force_uN"] < 2  # contact seen within a period of closing past it
    assert m["release"]["detached"] is True


def test_the_papers_eq6_works_as_published(tmp_path):
    """With the jaws meeting the object at its imaged outline, the published line regulates the true force."""
    proc = run_mvsim("vbfm.calibration=paper", "record.images=none", "stop_after=hold", "hold.duration=1", f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    f = _metrics(tmp_path)["force_control"]
    assert f["settling_time_s"] is not None and f["settling_time_s"] < 1.5
    assert f["steady_state_error_pct"] < 1.2
