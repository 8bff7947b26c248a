"""What the command line prints: its own help, one line a sweep job, the calibration announced, files not overwritten."""

import subprocess
import sys
from pathlib import Path

import pytest

MVSIM = Path(sys.executable).with_name("mvsim")


def _run(*args, cwd):
    return subprocess.run([str(MVSIM), *args], capture_output=True, text=True, timeout=300, cwd=cwd)


def test_help_is_mvsims_own_and_lists_no_schema(tmp_path):
    done = _run("--help", cwd=tmp_path)
    assert done.returncode == 0
    assert done.stdout.startswith("mvsim: the vision-based micromanipulation simulator")
    assert "powered by Hydra" not in done.stdout and "schema" not in done.stdout
    for line in ("camera: ideal, microscope", "object: cell, hydrogel, paper", "controller/force:", "materials"):
        assert line in done.stdout
    assert not (tmp_path / "outputs").exists()


@pytest.mark.parametrize("args", [["camera=schema", "task=preview"], ["-m", "object=paper,schema", "task=preview"]])
def test_a_groups_schema_is_not_an_option(tmp_path, args):
    done = _run(*args, cwd=tmp_path)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 2 and len(lines) == 1 and "schema" in lines[0], done.stderr


def test_a_sweep_prints_a_line_a_job_and_keeps_the_tables_in_each_log(tmp_path):
    done = _run("-m", "seed=0,1,2,3", "stop_after=jaw_position", "record.images=none", f"hydra.sweep.dir={tmp_path / 'sweep'}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    out = (done.stdout + done.stderr).splitlines()
    assert len(out) <= 25, "\n".join(out)  # was ~150: every job's metrics table
    for job in range(4):
        assert f"[job {job}] completed" in done.stdout + done.stderr
        assert f"[job {job}] calibrating first" in done.stdout + done.stderr  # the automatic calibration is said
        log = (tmp_path / "sweep" / str(job) / "cli.log").read_text()
        assert "jaw_position:" in log and "adjustment_time_s" in log  # the whole table, in the job's log


def test_playback_with_the_overlay_writes_a_frame_of_its_own(tmp_path):
    run = tmp_path / "run"
    assert _run("stop_after=gripper_position", "vbfm.calibration=paper", f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    playback = MVSIM.with_name("mvsim-playback")
    assert subprocess.run([str(playback), str(run), "--frame", "2"], capture_output=True, timeout=120).returncode == 0
    plain = (run / "frame_2.png").read_bytes()
    assert subprocess.run([str(playback), str(run), "--frame", "2", "--overlay"], capture_output=True, timeout=120).returncode == 0
    assert (run / "frame_2_overlay.png").exists() and (run / "frame_2.png").read_bytes() == plain


def test_the_progress_bar_counts_the_episodes_periods_not_the_calibrations(monkeypatch):
    import io

    from mvsim.runner import execute as cli
    from mvsim.runner import tasks

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(cli.sys, "stderr", Terminal())
    tracker = tasks.Progress()
    bar = cli._progress_bar(tracker)
    for k in range(58):
        tracker.listener(k / 30, "calibration: jaw_position")
    for k in range(161):
        tracker.listener(k / 30, "gripper_position" if k < 16 else "force_control")
    assert bar.n == 161  # was 219: the calibration's 58 periods counted too
    bar.close()
