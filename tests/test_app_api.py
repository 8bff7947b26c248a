"""What the app stands on, without a browser: the fast composition, the watcher, the forms, the worker."""

import json
import time

import numpy as np
import pytest
from conftest import run_mvsim
from omegaconf import OmegaConf

import mvsim
from mvsim.app import params as P
from mvsim.app.worker import Job
from mvsim.data.recorder import image_file, read_frames
from mvsim.runner import configure as api
from mvsim.schema import ConfigError
from mvsim.vision import vbfm


@pytest.mark.parametrize("overrides", [
    [],
    ["camera=microscope", "camera.zoom.focal_length=0.03", "object.position=[0.0052,-0.0001,0.005]"],
    ["experiment=robustness", "sample_hz=20"],
    ["controller/force=pi", "controller.force.gains.kp=2", "actuator=piezo"],
    ["task=preview", "camera.resolution=[800,600]", "stop_after=hold", "seed=0"],
    ["+start=below", "gripper.angle=0.1"],
])
def test_the_fast_composition_is_hydras(overrides):
    fast = OmegaConf.to_container(api.compose(overrides))
    whole = OmegaConf.to_container(api._hydra_compose(list(overrides)))
    assert fast == whole


def test_the_cached_composition_is_not_changed_by_a_value_override():
    api.compose(["camera.focal_length=0.02"])
    assert api.compose([]).camera.focal_length == pytest.approx(0.01)


@pytest.mark.parametrize("bad", [
    "camera.zoom.focal_length=-0.001",
    "camera.focal_length=abc",
    "camera.resolution=[10]",
    "camera=foo",
    "camera.nokey=1",
    "object.diameter=0",
    "camera.position=[5,,0.05]",  # does not parse
])
def test_configure_raises_the_command_lines_message_on_its_key(bad, tmp_path):
    with pytest.raises(ConfigError) as err:
        api.configure(["task=preview", bad])
    cli_line = run_mvsim("task=preview", bad, f"hydra.run.dir={tmp_path}").stderr.strip().splitlines()[-1]
    assert cli_line == f"mvsim: error: {err.value}"
    assert err.value.key == bad.split("=")[0]


def test_generate_images_is_what_task_preview_writes(tmp_path):
    overrides = ["camera.zoom.focal_length=0.03", "object.diameter=0.0004"]
    p = mvsim.generate_images(overrides)
    assert run_mvsim("task=preview", *overrides, f"hydra.run.dir={tmp_path}").returncode == 0
    written = json.loads((tmp_path / "metrics.json").read_text())["preview"]
    assert written == json.loads(json.dumps(p.table))  # the same numbers, to the last bit of their JSON


def test_the_watcher_sees_each_measured_frame_and_cannot_change_the_run(tmp_path):
    seen = []
    watched = mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper", "camera.noise_std=3"], out=tmp_path / "watched",
                        watch=lambda frame, record, phase: seen.append((frame.copy(), record, phase)))
    plain = mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper", "camera.noise_std=3"], out=tmp_path / "plain")
    a, b = watched.to_pandas(), plain.to_pandas()
    assert a.equals(b)
    assert [r["t"] for _, r, _ in seen] == list(a["t [s]"])
    recorded = [img for _, _, img in read_frames(image_file(watched.path))]
    assert len(recorded) == len(seen)
    assert all(np.array_equal(f, g) for (f, _, _), g in zip(seen, recorded))
    assert {phase for _, _, phase in seen} == {None}


def test_a_watcher_cannot_write_into_the_frame_or_the_record(tmp_path):
    tried = []

    def meddle(frame, record, phase):
        record["t"] = -1.0
        try:
            frame[:] = 0
        except ValueError:
            tried.append("read-only")

    run = mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper", "record.images=none"], out=tmp_path / "r", watch=meddle)
    assert tried and set(tried) == {"read-only"}
    assert (run.to_pandas()["t [s]"] >= 0).all()
    assert run.metrics["gripper_position"]["settling_time_x_s"] == pytest.approx(0.3)


def test_an_episodes_own_calibration_is_watched_as_the_calibration_phase(tmp_path):
    phases = []
    mvsim.run(["stop_after=gripper_position", "record.images=none"], out=tmp_path / "r", watch=lambda f, r, phase: phases.append((phase, r["stage"])))
    first_episode = phases.index((None, "gripper_position"))
    assert first_episode > 0
    assert {p for p, _ in phases[:first_episode]} == {"calibration"}
    assert ("calibration", "squeeze") in phases
    assert {p for p, _ in phases[first_episode:]} == {None}


def test_gains_follow_the_presets_of_the_sample_frequency():
    at = {hz: mvsim.gains(mvsim.configure([f"sample_hz={hz}"]), "force") for hz in (10, 25, 40)}
    assert at[10].kp == pytest.approx(1.08) and at[40].kp == pytest.approx(4.32)
    assert at[25].kp == pytest.approx((2.16 + 3.24) / 2)
    typed = mvsim.gains(mvsim.configure(["sample_hz=10", "controller.force.gains.kp=7"]), "force")
    assert (typed.kp, typed.ki) == (7.0, pytest.approx(0.054))


# -- the forms ----------------------------------------------------------------------------------
def test_a_form_shows_the_configs_values_in_display_units_and_edits_as_overrides():
    form = P.Form(P.SCENE, [P.CAMERA])
    config = mvsim.configure(["task=preview"])
    texts = form.texts(config)
    assert texts["camera.zoom.focal_length"] == "35" and texts["object.diameter"] == "500" and texts["camera.position[2]"] == "50"
    form.edited.update({"camera.zoom.focal_length": "30", "camera.position[2]": "45"})
    form.choice["camera"] = "microscope"
    assert form.overrides(config) == ["camera=microscope", "camera.zoom.focal_length=0.03", "camera.position=[0.005,-0.0002,0.045]"]
    assert mvsim.configure(["task=preview", *form.overrides(config)]).camera.position == [0.005, -0.0002, 0.045]


def test_editing_one_element_of_a_list_keeps_the_others_and_their_type():
    form = P.Form(P.SCENE, [P.CAMERA])
    config = mvsim.configure(["task=preview"])
    form.edited["camera.resolution[0]"] = "800"
    assert form.overrides(config) == ["camera.resolution=[800,1000]"]
    assert mvsim.configure(["task=preview", *form.overrides(config)]).camera.resolution == [800, 1000]


def test_an_error_on_a_list_element_belongs_to_its_field():
    form = P.Form(P.SCENE, [P.CAMERA])
    form.edited["camera.position[2]"] = "1"  # mm: below the gripper's plane
    with pytest.raises(ConfigError) as err:
        mvsim.configure(["task=preview", *form.overrides(mvsim.configure(["task=preview"]))])
    assert err.value.key == "camera.position[2]"
    assert form.field_of(err.value.key) == ["camera.position[2]"]
    assert form.field_of("camera.position") == ["camera.position[2]", "camera.position[0]", "camera.position[1]"]


def test_a_new_controller_type_drops_the_gains_typed_for_the_old():
    base = mvsim.configure([])
    form = P.Form(P.controller_params("force") + P.controller_params("gripper"), P.controller_groups(base))
    form.edited.update({"controller.force.gains.kp": "2", "controller.gripper.gains.kp": "0.2"})
    form.choose("controller/force", "incremental_pid")
    assert form.edited == {"controller.gripper.gains.kp": "0.2"}
    assert form.overrides(base) == ["controller/force=incremental_pid", "controller.gripper.gains.kp=0.2"]


def test_a_start_preset_is_added_to_the_defaults():
    form = P.Form(P.SCENE, [P.START])
    base = mvsim.configure([])
    assert form.overrides(base) == []
    form.choose("start", "below")
    assert form.overrides(base) == ["+start=below"]
    assert mvsim.configure(form.overrides(base)).gripper.position == [0.0, -1.0e-3, 5.0e-3]


def test_a_typed_value_that_is_no_number_reaches_the_command_line_as_typed():
    form = P.Form(P.SCENE, [P.CAMERA])
    form.edited["camera.pixel_size"] = "1e-6 m"
    with pytest.raises(ConfigError) as err:
        mvsim.configure(["task=preview", *form.overrides(mvsim.configure(["task=preview"]))])
    assert err.value.key == "camera.pixel_size" and form.field_of(err.value.key) == ["camera.pixel_size"]


def test_a_saved_config_runs_with_mvsim_as_is_and_loads_back(tmp_path):
    form = P.Form(P.SCENE, [P.CAMERA])
    form.choice["camera"] = "microscope"
    form.edited.update({"camera.zoom.focal_length": "30", "object.diameter": "420", "gripper.position[1]": "0.5"})
    config = mvsim.configure(["task=preview", *form.overrides(mvsim.configure(["task=preview"]))])
    path, command = P.save_experiment(form, config, tmp_path / "configs", "scene", "test scene", " task=preview")
    assert path == tmp_path / "configs" / "experiment" / "scene.yaml"
    assert path.read_text().startswith("# @package _global_\n")
    out = tmp_path / "run"
    assert command.split()[:4] == ["mvsim", "--config-dir", str(tmp_path / "configs"), "experiment=scene"]
    done = run_mvsim(*command.split()[1:], f"hydra.run.dir={out}")
    assert done.returncode == 0, done.stderr
    written = json.loads((out / "metrics.json").read_text())["preview"]
    assert written["position_resolution_after_um"] == pytest.approx(mvsim.generate_images(form.overrides(config)).table["position_resolution_after_um"])
    ran = OmegaConf.load(out / ".hydra" / "config.yaml")
    assert ran.camera.sensor.model == "photon" and ran.object.diameter == pytest.approx(420e-6)
    again = P.Form(P.SCENE, [P.CAMERA])
    again.load(path)
    assert again.choice["camera"] == "microscope"
    assert again.edited == {"camera.zoom.focal_length": "30", "object.diameter": "420", "gripper.position[1]": "0.5"}


def test_a_saved_config_may_not_shadow_a_shipped_experiment(tmp_path):
    form = P.Form(P.SCENE, [P.CAMERA])
    with pytest.raises(ValueError, match="shipped experiment"):
        P.save_experiment(form, mvsim.configure(["task=preview"]), tmp_path, "showcase", "x")
    (tmp_path / "experiment").mkdir()
    (tmp_path / "experiment" / "showcase.yaml").write_text("# @package _global_\nseed: 3\n")
    with pytest.raises(ConfigError, match="shipped experiment"):
        form.load(tmp_path / "experiment" / "showcase.yaml")


def test_loading_a_broken_config_says_why(tmp_path):
    bad = tmp_path / "experiment" / "bad.yaml"
    bad.parent.mkdir()
    bad.write_text("# @package _global_\ncamera:\n  focal_length: -1\n")
    with pytest.raises(ConfigError, match="camera.focal_length: must be"):
        P.Form(P.SCENE, [P.CAMERA]).load(bad)


# -- the worker ---------------------------------------------------------------------------------
def test_runs_in_workers_are_ordinary_run_directories_and_independent(tmp_path):
    overrides = ["stop_after=gripper_position", "vbfm.calibration=paper"]
    jobs = [Job(overrides, tmp_path / name).start() for name in ("a", "b")]
    ends = [j.join(180) for j in jobs]
    for j, live in zip(jobs, ends):
        assert live.end["status"] == "completed", live.end
        assert live.stages == ["gripper_position"]
        assert live.t is not None and live.jpeg is not None
        assert json.loads((j.out / "status.json").read_text())["status"] == "completed"
    a, b = (mvsim.load(j.out).to_pandas() for j in jobs)
    assert a.equals(b)
    assert ends[0].t == a["t [s]"].iloc[-1]  # the page is left with the run's last period
    from mvsim.data.playback import main as playback

    assert playback([str(jobs[0].out), "--frame", "2", "--out", str(tmp_path / "f.png")]) == 0


def test_cancel_leaves_an_interrupted_run(tmp_path):
    job = Job(["vbfm.calibration=paper", "hold.duration=30"], tmp_path / "r").start()
    deadline = time.monotonic() + 120
    while job.poll().stages[-1:] != ["hold"] and time.monotonic() < deadline:
        time.sleep(0.1)
    job.cancel()
    live = job.join(60)
    assert live.end["status"] == "interrupted"
    status = json.loads((job.out / "status.json").read_text())
    assert status["status"] == "interrupted" and status["reason"].startswith("interrupted by SIGTERM")
    metrics = json.loads((job.out / "metrics.json").read_text())
    assert metrics["failed_stage"] == "hold"


def test_a_calibration_run_gives_its_line_and_pairs(tmp_path):
    run = mvsim.run(["task=calibration", "record.images=none"], out=tmp_path / "cal")
    cal = run.calibration
    assert cal is not None and cal.slope_N_per_m == pytest.approx(-2.7778, rel=0.01)
    gap, force = vbfm.squeeze_pairs(run.to_pandas(units=False))
    assert gap.size == cal.n_points
    again = mvsim.run(["stop_after=gripper_position", f"vbfm.calibration={tmp_path / 'cal' / 'calibration.json'}", "record.images=none"], out=tmp_path / "ep")
    assert again.completed


def test_a_recording_gives_frame_n_with_its_state(tmp_path):
    run = mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper"], out=tmp_path / "r")
    rec = run.recording()
    frames = list(run.frames())
    assert rec.count() == len(frames)
    t, record, img = rec.frame(5)
    assert t == frames[5][0] and record["t"] == pytest.approx(t) and record["stage"] == "gripper_position"
    assert img.shape == frames[5][1].shape + (3,)
    with pytest.raises(Exception, match="valid frames are 0 to"):
        rec.frame(len(frames))


def test_a_job_whose_page_is_gone_finishes_and_exits(tmp_path):
    # Nobody polls it: without detach() its live frames fill the pipe and the worker never exits.
    job = Job(["vbfm.calibration=paper", "hold.duration=0.5"], tmp_path / "r").start()
    job.detach()
    job.process.join(120)
    assert not job.process.is_alive()
    assert json.loads((tmp_path / "r" / "status.json").read_text())["status"] == "completed"
