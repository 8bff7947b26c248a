"""Run integrity: one run per directory, state on disk as it happens, signals, kills, readers of broken runs."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import MVSIM, run_mvsim, wait_until

import mvsim
from mvsim.data import runs
from mvsim.data.recorder import scan_state
from mvsim.reporting import build

QUICK = ["record.images=none", "vbfm.calibration=paper"]


def _status(run_dir: Path) -> dict:
    return json.loads((run_dir / "status.json").read_text())


def _popen(*args: str, cwd=None) -> subprocess.Popen:
    return subprocess.Popen([str(MVSIM), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)


def _recorded_t(run_dir: Path) -> float:
    for name in ("state.mcap.part", "state.mcap"):
        if (run_dir / name).exists():
            df, _ = scan_state(run_dir / name)
            return float(df["t"].iloc[-1]) if len(df) else 0.0
    return 0.0


# -- one run, one directory -----------------------------------------------------------------------
def test_runs_started_in_the_same_instant_get_their_own_directories(tmp_path):
    procs = [_popen("task=preview", f"camera.zoom.focal_length={f}", cwd=tmp_path) for f in (0.03, 0.035)]
    for p in procs:
        assert p.wait(120) == 0, p.stderr.read()
    dirs = sorted(p.parent for p in tmp_path.glob("outputs/*/*/metrics.json"))
    assert len(dirs) == 2
    for d in dirs:
        # Each directory's config, status and metrics are the same run's.
        zoom = float(next(line for line in (d / ".hydra" / "overrides.yaml").read_text().splitlines() if "zoom" in line).split("=")[1])
        assert json.loads((d / "metrics.json").read_text())["preview"]["focal_length_after_m"] == pytest.approx(zoom)
        assert _status(d)["status"] == "completed"
        assert not list(d.glob(".*.tmp"))


def test_two_runs_in_one_explicit_directory_one_runs_the_other_is_refused(tmp_path):
    run_dir = tmp_path / "shared"
    procs = [_popen("stop_after=camera_control", *QUICK, f"hydra.run.dir={run_dir}", f"seed={s}") for s in (1, 2)]
    results = [(p.wait(120), p.stderr.read()) for p in procs]
    codes = sorted(r[0] for r in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2)
    assert len(refused.strip().splitlines()) == 1 and "hydra.run.dir" in refused and "Traceback" not in refused
    from mvsim.data.recorder import read_metadata

    # Everything in the directory is the winner's: Hydra's saved config, the recording, the status.
    seed = runs.inspect(run_dir).cfg.seed
    assert f"seed={seed}" in (run_dir / ".hydra" / "overrides.yaml").read_text()
    assert f"seed: {seed}" in read_metadata(run_dir / "state.mcap")["config"]["yaml"]
    assert _status(run_dir)["status"] == "completed"


def test_a_reused_directory_is_refused_overwritten_or_resumed(tmp_path):
    run_dir = tmp_path / "run"
    # A rejected run leaves its error; a good run in the same place is refused, not mixed with it.
    assert run_mvsim("task=preview", "camera.focal_length=-1", f"hydra.run.dir={run_dir}").returncode == 2
    assert (run_dir / "error.txt").exists()
    proc = run_mvsim("task=preview", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 2 and "overwrite=true" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "focal_length=-1" in (run_dir / ".hydra" / "overrides.yaml").read_text()  # untouched
    proc = run_mvsim("task=preview", f"hydra.run.dir={run_dir}", "overwrite=true")
    assert proc.returncode == 0, proc.stderr
    assert not (run_dir / "error.txt").exists() and _status(run_dir)["status"] == "completed"
    first = (run_dir / "metrics.json").stat().st_mtime_ns
    proc = run_mvsim("task=preview", f"hydra.run.dir={run_dir}", "resume=true")
    assert proc.returncode == 0 and "kept" in proc.stdout
    assert (run_dir / "metrics.json").stat().st_mtime_ns == first
    # resume reruns a run whose config changed
    proc = run_mvsim("task=preview", "camera.zoom.focal_length=0.03", f"hydra.run.dir={run_dir}", "resume=true")
    assert proc.returncode == 0
    assert json.loads((run_dir / "metrics.json").read_text())["preview"]["focal_length_after_m"] == pytest.approx(0.03)


def test_a_sweep_directory_holding_a_sweep_is_refused(tmp_path):
    args = ["-m", "task=preview", "camera.zoom.focal_length=0.03,0.035", f"hydra.sweep.dir={tmp_path}", "hydra.launcher.n_jobs=1"]
    assert run_mvsim(*args).returncode == 0
    proc = run_mvsim(*args)
    assert proc.returncode == 2 and "hydra.sweep.dir" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    proc = run_mvsim(*args, "resume=true")
    assert proc.returncode == 0 and proc.stdout.count("kept") == 2
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [j["overrides"][:2] for j in manifest["jobs"]] == [["task=preview", "camera.zoom.focal_length=0.03"], ["task=preview", "camera.zoom.focal_length=0.035"]]
    assert [j["dir"] for j in manifest["jobs"]] == ["0", "1"]


# -- exit codes -----------------------------------------------------------------------------------
def test_exit_codes_and_the_sweep_summary(tmp_path):
    assert run_mvsim("task=preview", f"hydra.run.dir={tmp_path / 'ok'}").returncode == 0
    failing = ["gripper_position.timeout=0.5", "stop_after=gripper_position", *QUICK]
    failed = run_mvsim("gripper_position.settle_band_px=1e-6", *failing, f"hydra.run.dir={tmp_path / 'failed'}")
    assert failed.returncode == 1 and _status(tmp_path / "failed")["status"] == "failed"
    proc = run_mvsim("-m", "gripper_position.settle_band_px=1e-6,0.5", *failing, f"hydra.sweep.dir={tmp_path / 'sweep'}", "hydra.launcher.n_jobs=2")
    assert proc.returncode == 1
    assert "1 completed, 1 failed: job 0 (timeout" in proc.stdout.strip().splitlines()[-1]
    assert proc.stderr.strip().splitlines() == [line for line in proc.stderr.strip().splitlines() if line.startswith("mvsim: job 0 failed")]


def test_a_run_whose_first_frame_fails_vision_says_so(tmp_path):
    # Blurred beyond recognition: no jaw to find in the very first frame.
    proc = run_mvsim("camera.blur_sigma=50", *QUICK, f"hydra.run.dir={tmp_path}")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["completed"] is False and m["failed_stage"] == "gripper_position" and "vision" in m["failure"]
    assert (tmp_path / "state.mcap").exists()


# -- signals and kills ----------------------------------------------------------------------------
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_a_run_with_one_line_and_an_interrupted_status(tmp_path, sig):
    p = _popen("record.images=all", "hold.duration=30", f"hydra.run.dir={tmp_path}")
    wait_until(lambda: _recorded_t(tmp_path) >= 2.0, 120, "2 s of recorded state")
    p.send_signal(sig)
    code = p.wait(30)
    err = p.stderr.read()
    assert code == 128 + sig, err
    assert len(err.strip().splitlines()) == 1 and "interrupted" in err and "Traceback" not in err
    status = _status(tmp_path)
    assert status["status"] == "interrupted" and status["t_reached_s"] >= 2.0
    # Nothing looks complete: the recordings keep their .part names; metrics say why.
    assert not (tmp_path / "state.mcap").exists() and (tmp_path / "state.mcap.part").exists()
    assert json.loads((tmp_path / "metrics.json").read_text())["completed"] is False
    info = runs.inspect(tmp_path)
    assert info.status == "interrupted" and info.t_reached >= 2.0


def _full_episode_time(tmp_path) -> float:
    ref = tmp_path / "reference"
    assert run_mvsim(*QUICK, f"hydra.run.dir={ref}").returncode == 0
    return float(_status(ref)["t_reached_s"])


def _killed_at(run_dir: Path, t_kill: float) -> subprocess.CompletedProcess:
    """Run an episode that SIGKILLs itself right after recording the period at ``t_kill`` s."""
    args = [*QUICK, f"hydra.run.dir={run_dir}"]
    code = (
        "import os, signal, sys\n"
        "from mvsim.data import recorder\n"
        "from mvsim.runner.cli import run_command\n"
        "real = recorder.Recorder.state\n"
        "def state(self, record):\n"
        "    real(self, record)\n"
        f"    if record['t'] >= {t_kill!r}:\n"
        "        os.kill(os.getpid(), signal.SIGKILL)\n"
        "recorder.Recorder.state = state\n"
        f"sys.exit(run_command({args!r}))\n"
    )
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_kill_9_at_10_50_and_90_percent_keeps_all_but_the_last_second(tmp_path):
    total = _full_episode_time(tmp_path)
    for share in (0.1, 0.5, 0.9):
        run_dir = tmp_path / f"kill{int(share * 100)}"
        t_kill = share * total
        proc = _killed_at(run_dir, t_kill)
        assert proc.returncode == -signal.SIGKILL, proc.stderr
        info = runs.inspect(run_dir)
        assert info.status == "incomplete" and "killed" in info.reason, info
        recovered = info.t_reached or 0.0
        # At most the last second of simulated time is lost (issue #8).
        assert t_kill - 1.0 <= recovered <= t_kill + 1e-9, (share, t_kill, recovered)
    # A report lists each killed run with the time it reached.
    summary = build([tmp_path], tmp_path / "report")
    csv = (tmp_path / "report" / "failures.csv").read_text()
    assert summary["failed"] == 3 and csv.count(",incomplete,") == 3 and "state recorded to t = " in csv


@pytest.mark.slow
def test_killing_a_sweep_parent_stops_its_workers_and_the_report_lists_what_is_missing(tmp_path):
    sweep = tmp_path / "sweep"
    # Holds long enough (about 30 s of wall time) that both workers are busy when the parent dies.
    p = _popen("-m", *QUICK, "hold.duration=300,301,302,303", f"hydra.sweep.dir={sweep}", "hydra.launcher.n_jobs=2")
    pids = _running_jobs(sweep, 2)
    os.kill(p.pid, signal.SIGKILL)
    p.wait(10)
    t0 = time.monotonic()
    wait_until(lambda: not any(_alive(pid) for pid in pids), 10, "the workers to stop")
    assert time.monotonic() - t0 < 10
    summary = build([sweep], tmp_path / "report")
    assert summary["runs"] == 4 and summary["failed"] == 4
    lines = (tmp_path / "report" / "failures.csv").read_text().strip().splitlines()
    assert lines[0] == "run,status,reason" and len(lines) == 5
    assert any(",missing," in line for line in lines) and any(",interrupted," in line or ",incomplete," in line for line in lines)


def _running_jobs(sweep: Path, n: int) -> list[int]:
    """The pids of the sweep's running jobs, once at least ``n`` run."""
    def running():
        pids = [s["pid"] for s in (_read(d) for d in sweep.glob("*/")) if s and s["status"] == "running"]
        return pids if len(pids) >= n else None

    return wait_until(running, 120, f"{n} running jobs")


def _read(d: Path) -> dict | None:
    try:
        return json.loads((d / "status.json").read_text())
    except (OSError, ValueError):
        return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie has stopped; only its parent's wait is missing.
    stat = Path(f"/proc/{pid}/stat")
    return not (stat.exists() and stat.read_text().split(")")[-1].split()[0] == "Z")


# -- readers of broken and partial runs ------------------------------------------------------------
@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("good") / "run"
    proc = run_mvsim("stop_after=hold", "hold.duration=1.5", "record.images=all", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 0, proc.stderr
    return run_dir


def _flip(path: Path) -> None:
    """Flip bytes in the middle of the file's largest chunk (compressed messages; the middle of
    the file can be the metadata, whose config grows with the schema)."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    biggest = max(chunks, key=lambda c: c.chunk_length)
    data = bytearray(path.read_bytes())
    mid = biggest.chunk_start_offset + biggest.chunk_length // 2
    for i in range(mid, mid + 64):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


# The breakages of what says whether a run finished whole: each makes it not completed, everywhere.
NOT_COMPLETED = ("state_truncated", "state_garbage", "state_empty", "state_missing", "state_a_directory", "state_to_20k",
                 "state_flipped_in_a_chunk", "status_failed", "status_empty", "status_garbage")


def _truncate(path: Path, keep: float) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])


BREAKAGES = {
    "config_empty": lambda d: (d / ".hydra" / "config.yaml").write_text(""),
    "config_truncated": lambda d: _truncate(d / ".hydra" / "config.yaml", 0.3),
    "config_garbage": lambda d: (d / ".hydra" / "config.yaml").write_bytes(b"\x00\xff: [unclosed"),
    "config_wrong_type": lambda d: (d / ".hydra" / "config.yaml").write_text((d / ".hydra" / "config.yaml").read_text().replace("sample_hz: 30", "sample_hz: fast")),
    "metrics_null": lambda d: (d / "metrics.json").write_text("null"),
    "metrics_list": lambda d: (d / "metrics.json").write_text("[1, 2]"),
    "metrics_truncated": lambda d: _truncate(d / "metrics.json", 0.5),
    "metrics_wrong_types": lambda d: (d / "metrics.json").write_text(json.dumps({"completed": True, "force_control": {"max_force_error_uN": "big", "settling_time_s": [1]}, "jaw_position": "x"})),
    "metrics_wrong_values": lambda d: (d / "metrics.json").write_text(json.dumps({"completed": True, "force_control": {"max_force_error_uN": "big"}, "gripper_position": {"settling_time_x_s": None}})),
    "metrics_missing": lambda d: (d / "metrics.json").unlink(),
    "status_garbage": lambda d: (d / "status.json").write_text("{"),
    "state_truncated": lambda d: _truncate(d / "state.mcap", 0.5),
    "state_garbage": lambda d: (d / "state.mcap").write_bytes(os.urandom(5000)),
    "state_empty": lambda d: (d / "state.mcap").write_bytes(b""),
    "state_missing": lambda d: (d / "state.mcap").unlink(),
    "state_a_directory": lambda d: ((d / "state.mcap").unlink(), (d / "state.mcap").mkdir()),
    "state_to_20k": lambda d: _truncate(d / "state.mcap", 20_000 / (d / "state.mcap").stat().st_size),
    "state_flipped_in_a_chunk": lambda d: _flip(d / "state.mcap"),
    "status_failed": lambda d: (d / "status.json").write_text(json.dumps({**json.loads((d / "status.json").read_text()), "status": "failed", "reason": "told so"})),
    "status_empty": lambda d: (d / "status.json").write_bytes(b""),
    "images_truncated": lambda d: _truncate(d / "images.mcap", 0.5),
    "images_garbage": lambda d: (d / "images.mcap").write_bytes(os.urandom(5000)),
}


@pytest.mark.parametrize("breakage", sorted(BREAKAGES))
def test_every_reader_survives_a_broken_run(good_run, tmp_path, breakage):
    from mvsim.runner import check

    root = tmp_path / "runs"
    shutil.copytree(good_run, root / "good")
    broken = root / breakage
    shutil.copytree(good_run, broken)
    BREAKAGES[breakage](broken)
    # The report is built, lists the good run in its tables and the broken one (if it is unusable) with a reason.
    summary = build([root], tmp_path / "report")
    assert summary["runs"] == 2
    fails = (tmp_path / "report" / "failures.csv").read_text()
    assert fails.startswith("run,status,reason")
    info = runs.inspect(broken)
    if info.status != "completed":
        assert breakage in fails and info.reason
    if breakage in NOT_COMPLETED:
        assert info.status in ("damaged", "failed"), (info.status, info.reason)
        assert mvsim.load(broken).status == info.status and not mvsim.load(broken).completed
        assert f"{breakage},{info.status}," in fails
    html = (tmp_path / "report" / "index.html").read_text()
    assert f"Runs from {root}" in html and "<td>good</td>" in html  # runs are named relative to the directories given
    # check: one verdict per run, never a traceback; the good run passes its bound.
    thresholds = tmp_path / "t.yaml"
    thresholds.write_text("completed: {equals: true}\nforce_control.max_force_error_uN: {max: 10}\n")
    rows = check.check(root, check.load_thresholds(thresholds))
    assert all(ok for run, _, _, _, ok in rows if run == "good")
    if breakage.startswith(("metrics", "config")) or breakage in NOT_COMPLETED:
        assert not all(ok for run, _, _, _, ok in rows if run == breakage)
    # The API's reader returns what is readable, never raises for damage.
    mvsim.load(broken).to_pandas()
    # playback: a frame or one line, never a traceback.
    proc = subprocess.run([str(MVSIM.with_name("mvsim-playback")), str(broken), "--frame", "3", "--out", str(tmp_path / "f.png")], capture_output=True, text=True)
    assert proc.returncode in (0, 2) and "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 0 or len(proc.stderr.strip().splitlines()) == 1


def test_the_report_escapes_what_it_did_not_write(good_run, tmp_path):
    root = tmp_path / "runs"
    evil_dir = root / "<img src=x onerror=alert(1)>"
    shutil.copytree(good_run, evil_dir)
    named = root / "named"
    shutil.copytree(good_run, named)
    cfg = named / ".hydra" / "config.yaml"
    cfg.write_text(cfg.read_text().replace("name: positional_pid", "name: <script>alert(2)</script>"))
    build([root], tmp_path / "report")
    html = (tmp_path / "report" / "index.html").read_text()
    assert "<img src=x" not in html and "<script>alert" not in html
    assert "&lt;img src=x onerror=alert(1)&gt;" in html and "&lt;script&gt;alert(2)&lt;/script&gt;" in html


def test_a_partial_run_can_be_played_back(tmp_path):
    p = _popen("record.images=all", "hold.duration=30", f"hydra.run.dir={tmp_path}")
    wait_until(lambda: _recorded_t(tmp_path) >= 2.0, 120, "2 s of recorded state")
    p.kill()
    p.wait(10)
    proc = subprocess.run([str(MVSIM.with_name("mvsim-playback")), str(tmp_path), "--frame", "10", "--out", str(tmp_path / "f.png")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "f.png").stat().st_size > 1000
    proc = subprocess.run([str(MVSIM.with_name("mvsim-playback")), str(tmp_path), "--frame", "100000"], capture_output=True, text=True)
    assert proc.returncode == 2 and "valid frames are 0 to" in proc.stderr


# -- nothing from a config runs code ---------------------------------------------------------------
def test_configs_cannot_add_callbacks_or_targets(tmp_path):
    marker = tmp_path / "pwned"
    exp = tmp_path / "conf" / "experiment"
    exp.mkdir(parents=True)
    (exp / "evil.yaml").write_text(f"# @package _global_\nhydra:\n  callbacks:\n    evil:\n      _target_: shutil.copyfile\n      src: {__file__}\n      dst: {marker}\n")
    (exp / "log.yaml").write_text("# @package _global_\nhydra:\n  job_logging:\n    handlers:\n      x:\n        (): os.getcwd\n")
    cases = [
        (["--config-dir", str(tmp_path / "conf"), "experiment=evil", "task=preview"], "hydra.callbacks.evil"),
        (["-m", "--config-dir", str(tmp_path / "conf"), "experiment=log,evil", "task=preview"], "hydra.job_logging.handlers.x.()"),
        (["task=preview", "+hydra.callbacks.x._target_=shutil.copyfile"], "hydra.callbacks.x"),
        (["task=preview", "hydra.launcher._target_=os.system"], "hydra.launcher._target_"),
        (["task=preview", "+hydra.job.env_set.LD_PRELOAD=/tmp/x.so"], "hydra.job.env_set.LD_PRELOAD"),
    ]
    for args, key in cases:
        proc = run_mvsim(*args, f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
        assert proc.returncode == 2, (args, proc.stderr)
        assert proc.stderr.strip().splitlines() == [proc.stderr.strip()] and key in proc.stderr, proc.stderr
    assert not marker.exists() and not (tmp_path / "run").exists()


# -- filesystem faults ----------------------------------------------------------------------------
def _mount_tmpfs(path: Path, options: str) -> bool:
    path.mkdir(parents=True, exist_ok=True)
    return os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True).returncode == 0


@pytest.fixture
def tmpfs(tmp_path):
    mounted = []

    def mount(name: str, options: str) -> Path:
        path = tmp_path / name
        if not _mount_tmpfs(path, options):
            pytest.skip("cannot mount a tmpfs here (needs root)")
        mounted.append(path)
        return path

    yield mount
    for path in mounted:
        subprocess.run(["umount", str(path)], check=False)


def _one_line_exit_1(proc, needle: str) -> None:
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in proc.stderr, proc.stderr


def test_a_disk_that_fills_during_a_run(tmpfs):
    full = tmpfs("full", "size=400k")
    proc = run_mvsim("record.images=all", f"hydra.run.dir={full / 'run'}")
    _one_line_exit_1(proc, "No space left on device")
    assert str(full / "run") in proc.stderr
    info = runs.inspect(full / "run")
    assert info.status == "error" and "No space" in info.reason and info.t_reached is not None


def test_a_disk_full_before_the_run(tmpfs):
    full = tmpfs("full0", "size=64k")
    (full / "filler").write_bytes(b"\0" * (64 * 1024 - 4096 * 2))
    with pytest.raises(OSError):
        while True:
            with open(full / f"more{time.monotonic_ns()}", "wb") as f:
                f.write(b"\0" * 4096)
    proc = run_mvsim("task=preview", f"hydra.run.dir={full / 'run'}")
    _one_line_exit_1(proc, "No space left on device")


def test_a_read_only_output_location(tmpfs):
    ro = tmpfs("ro", "ro,size=64k")
    proc = run_mvsim("task=preview", f"hydra.run.dir={ro / 'run'}")
    _one_line_exit_1(proc, "Read-only file system")
    assert str(ro / "run") in proc.stderr


def test_an_output_location_that_is_not_a_directory(tmp_path):
    (tmp_path / "file").write_text("x")
    proc = run_mvsim("task=preview", f"hydra.run.dir={tmp_path / 'file' / 'run'}")
    _one_line_exit_1(proc, "Not a directory")
    proc = subprocess.run([str(MVSIM.with_name("mvsim-report")), str(tmp_path), "--out", str(tmp_path / "file" / "r")], capture_output=True, text=True)
    _one_line_exit_1(proc, "Not a directory")


def test_a_write_error_inside_the_recorder_is_one_line(tmp_path, monkeypatch, capsys):
    """Without a tmpfs: the recorder's real write call raises ENOSPC part-way through the run."""
    import errno

    from mvsim.data import recorder
    from mvsim.runner.cli import run_command

    calls = {"n": 0}
    real = recorder.Writer.add_message

    def failing(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 40:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(recorder.Writer, "add_message", failing)
    code = run_command([*QUICK, f"hydra.run.dir={tmp_path / 'run'}"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "No space left on device" in err and "state.mcap.part" in err
    assert runs.inspect(tmp_path / "run").status == "error"


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.slow
def test_killing_reproduce_stops_its_sweep_and_a_rerun_resumes(tmp_path):
    out = tmp_path / "paper"
    reproduce = str(MVSIM.with_name("mvsim-reproduce"))
    p = subprocess.Popen([reproduce, "--only", "force_control", "--out", str(out), "--jobs", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sweep = out / "runs" / "force_control"
    wait_until(lambda: sum(1 for d in sweep.glob("*/") if (_read(d) or {}).get("status") == "completed") >= 3, 180, "three finished runs")
    sweep_pids = _children(p.pid)
    worker_pids = [q for s in sweep_pids for q in _children(s)]
    assert sweep_pids
    os.kill(p.pid, signal.SIGKILL)
    p.wait(10)
    wait_until(lambda: not any(_alive(q) for q in sweep_pids + worker_pids), 10, "the sweep and its workers to stop")
    kept = {d.name: (d / "metrics.json").stat().st_mtime_ns for d in sweep.glob("*/") if (_read(d) or {}).get("status") == "completed"}
    assert 3 <= len(kept) < 32
    # The runs never started are planned-but-missing in a report of what is there.
    build([out / "runs"], tmp_path / "partial")
    assert ",missing," in (tmp_path / "partial" / "failures.csv").read_text()
    proc = subprocess.run([reproduce, "--only", "force_control", "--out", str(out), "--jobs", "2"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert all((sweep / name / "metrics.json").stat().st_mtime_ns == t for name, t in kept.items())
    assert sum(1 for d in sweep.glob("*/") if (_read(d) or {}).get("status") == "completed") == 32
    assert not list((out / "runs").glob("*.previous-*"))


@pytest.mark.slow
def test_sigterm_to_a_sweep_ends_it_with_its_jobs_marked_interrupted(tmp_path):
    sweep = tmp_path / "sweep"
    p = _popen("-m", *QUICK, "hold.duration=300,301,302", f"hydra.sweep.dir={sweep}", "hydra.launcher.n_jobs=2")
    pids = _running_jobs(sweep, 2)
    p.send_signal(signal.SIGTERM)
    assert p.wait(30) == 143
    err = p.stderr.read()
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "mvsim: error: interrupted by SIGTERM"
    assert "2 interrupted, 1 missing" in p.stdout.read()
    wait_until(lambda: not any(_alive(q) for q in pids), 10, "the workers to stop")
    assert sorted(_status(sweep / d)["status"] for d in ("0", "1")) == ["interrupted", "interrupted"]


def test_run_configs_are_read_as_omegaconf_reads_them(tmp_path):
    """The readers parse .hydra/config.yaml with libyaml under OmegaConf's rules: floats without a
    dot (Hydra writes 1.0e-05 and 1e-05), no timestamps, a duplicate key refused."""
    import yaml
    from omegaconf import OmegaConf

    from mvsim.data.runs import read_yaml_config

    text = "a: 1e-05\nb: 5.0e-06\nc: 2026-12-14\nd: [1, 2.5, .inf]\ne: {f: null, g: 'x: y', h: true}\ni: 10\n"
    path = tmp_path / "config.yaml"
    path.write_text(text)
    ours, theirs = read_yaml_config(path), OmegaConf.load(path)
    assert ours == OmegaConf.to_container(theirs)
    assert isinstance(ours["a"], float) and isinstance(ours["c"], str) and isinstance(ours["i"], int)
    path.write_text("a: 1\na: 2\n")
    with pytest.raises(yaml.YAMLError):
        read_yaml_config(path)


@pytest.mark.parametrize("overrides", [[], ["sample_hz=10", "controller/force=pi", "vision.gap_method=find_peaks", "stop_after=hold"],
                                       ["camera=microscope", "actuator=piezo", "camera.principal_point=[500,499.5]", "+start=below"],
                                       ["controller.force.presets.30.kp=2", "faults.latency=1", "camera.noise_std=3"]])
def test_a_run_config_read_without_omegaconf_is_the_one_omegaconf_merges(compose_cfg, tmp_path, overrides):
    """The readers' plain merge of .hydra/config.yaml onto the schema gives OmegaConf's containers
    (ints as floats where the schema says float, enums by name, presets filled); anything it does not
    plainly accept goes to OmegaConf, which judges it: an unknown key or a wrong type is a broken config."""
    from omegaconf import OmegaConf

    from mvsim.data import runs

    cfg = compose_cfg(*overrides)
    path = tmp_path / ".hydra" / "config.yaml"
    path.parent.mkdir()
    path.write_text(OmegaConf.to_yaml(cfg))
    expected = OmegaConf.to_container(OmegaConf.merge(runs._schema(), OmegaConf.load(path)), resolve=True, enum_to_str=True)
    plain, judged, problem = runs._load_config(tmp_path)
    assert problem is None and judged is None  # the plain path took it
    assert plain == expected
    # A float written as an int (another writer, a hand edit) is stored as OmegaConf stores it: a float.
    path.write_text(re.sub(r"^sample_hz: (\d+)\.0$", r"sample_hz: \1", OmegaConf.to_yaml(cfg), count=1, flags=re.M))
    assert "sample_hz: 30.0" not in path.read_text()
    plain, judged, _ = runs._load_config(tmp_path)
    assert judged is None and plain == expected and type(plain["sample_hz"]) is float
    assert runs.inspect(tmp_path).cfg.sample_hz == cfg.sample_hz
    for line, broken in ((r"^sample_hz: .*$", "sample_hz: fast"), (r"^seed: .*$", "seed: 0\nnot_a_key: 1"), (r"^label: .*$", "label: ${nope}")):
        path.write_text(re.sub(line, broken, OmegaConf.to_yaml(cfg), count=1, flags=re.M))
        plain, _, problem = runs._load_config(tmp_path)
        assert plain is None and problem.startswith("broken .hydra/config.yaml"), (broken, problem)
        assert runs.inspect(tmp_path).status == "broken"
