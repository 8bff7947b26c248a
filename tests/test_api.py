"""The Python API (mvsim.run, mvsim.load, mvsim.report) and what a run says on the command line."""

import json
import os
import pty
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import MVSIM, run_mvsim

import mvsim
from mvsim.schema import ConfigError

EXAMPLES = Path(__file__).parents[1] / "examples"


@pytest.fixture(scope="module")
def api_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("api") / "run"
    return mvsim.run(["stop_after=gripper_position", "record.images=5"], out=out)


def test_run_gives_metrics_config_series_and_frames(api_run):
    run = api_run
    assert run.completed and run.status == "completed"
    assert run.config.sample_hz == 30 and run.config.stop_after.name == "gripper_position"
    g = run.metrics["gripper_position"]
    assert 0 < g["settling_time_x_s"] < 1
    df = run.to_pandas()
    # One column per field, units in the names; the values are the recorded ones.
    assert {"t [s]", "true.error_u_px [px]", "measured.error_x [m]", "command.vx [m/s]", "stage"} <= set(df.columns)
    raw = run.to_pandas(units=False)
    assert np.array_equal(raw["true.error_u_px"].to_numpy(), df["true.error_u_px [px]"].to_numpy())
    frames = list(run.frames())
    n = int((df["stage"] == "gripper_position").sum())
    assert len(frames) == (n + 4) // 5  # every 5th frame
    t, image = frames[1]
    assert t == pytest.approx(5 / 30) and image.shape == (1000, 1000) and image.dtype == np.uint8


def test_a_run_made_by_the_api_is_an_ordinary_run_directory(api_run, tmp_path):
    d = api_run.path
    assert json.loads((d / "status.json").read_text())["status"] == "completed"
    assert (d / ".hydra" / "config.yaml").exists() and "stop_after=gripper_position" in (d / ".hydra" / "overrides.yaml").read_text()
    loaded = mvsim.load(d)
    assert loaded.metrics == api_run.metrics and loaded.overrides == api_run.overrides
    # The command-line tools read it.
    proc = subprocess.run([str(MVSIM.with_name("mvsim-check")), str(d.parent), "--thresholds", "paper"], capture_output=True, text=True)
    assert "gripper_position.settling_time_x_s" in proc.stdout, proc.stdout + proc.stderr
    proc = subprocess.run([str(MVSIM.with_name("mvsim-playback")), str(d), "--frame", "2", "--out", str(tmp_path / "f.png")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_library_code_prints_nothing(tmp_path, capfd):
    run = mvsim.run(["task=preview"], out=tmp_path / "quiet")
    assert run.completed
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_bad_input_raises_before_anything_is_written(tmp_path):
    with pytest.raises(ConfigError, match="sample_hz"):
        mvsim.run(["sample_hz=-5"], out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def test_load_of_a_broken_run_says_so(tmp_path):
    (tmp_path / "empty" / ".hydra").mkdir(parents=True)
    run = mvsim.load(tmp_path / "empty")
    assert run.status == "broken" and not run.completed and "config.yaml" in run.reason
    assert run.to_pandas().empty and list(run.frames()) == []


def test_report_of_api_runs(api_run, tmp_path):
    summary = mvsim.report([api_run.path.parent], tmp_path / "r")
    assert summary["runs"] == 1
    import pandas as pd

    df = pd.read_csv(tmp_path / "r" / "runs.csv")
    assert len(df) == 1 and df["status"][0] == "completed" and df["stop_after"][0] == "gripper_position"
    assert df["gripper_position.settling_time_x_s"][0] == pytest.approx(api_run.metrics["gripper_position"]["settling_time_x_s"])


@pytest.mark.slow
@pytest.mark.parametrize("script", ["one_episode.py", "sweep_and_report.py"])
def test_the_examples_run(script, tmp_path):
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), str(tmp_path / "out")], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr


# -- the command line talks ------------------------------------------------------------------------
def test_a_run_prints_its_directory_and_logs_to_cli_log(tmp_path):
    proc = run_mvsim("task=preview", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stderr
    assert f"run directory: {tmp_path / 'run'}" in proc.stdout
    log = (tmp_path / "run" / "cli.log").read_text()
    assert "run directory" in log and "position resolution" in log


def test_an_experiment_without_multirun_warns_in_one_line(tmp_path):
    proc = run_mvsim("experiment=camera_control", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in (proc.stdout + proc.stderr).splitlines() if "warning" in line and "-m" in line]
    assert len(warnings) == 1 and "camera.zoom.focal_length" in warnings[0]


def test_a_sweeps_lines_name_their_job(tmp_path):
    proc = run_mvsim("-m", "task=preview", "camera.zoom.focal_length=0.03,0.035", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    summary = [line for line in proc.stdout.splitlines() if "position resolution" in line]
    assert summary and all(line.startswith(("[job 0] ", "[job 1] ")) for line in summary)
    assert {line[:7] for line in summary} == {"[job 0]", "[job 1]"}


@pytest.mark.slow
def test_a_long_run_on_a_terminal_shows_a_progress_bar_with_its_stage(tmp_path):
    main, child = pty.openpty()
    proc = subprocess.Popen([str(MVSIM), "stop_after=hold", "record.images=none", f"hydra.run.dir={tmp_path / 'run'}"],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=child)
    os.close(child)
    chunks = []
    while True:
        try:
            data = os.read(main, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    assert proc.wait(timeout=600) == 0
    shown = b"".join(chunks).decode(errors="replace")
    assert "mvsim: " in shown and "t = " in shown and "periods" in shown, shown[-500:]
    assert any(f"mvsim: {stage}, t = " in shown for stage in ("gripper_position", "camera_control", "jaw_position", "force_control", "hold"))
