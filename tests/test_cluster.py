"""mvsim's submitit launchers: every job of a sweep is collected, whatever became of it.

The collector is tested on real submitit LocalExecutor jobs (real processes,
killed and cancelled for real); a scheduler state that stays UNKNOWN, which a
local executor cannot produce, on a small stand-in job with an injected
clock. The sweeps run the ``mvsim`` command with ``hydra/launcher=submitit_local``.
"""

import functools
import json
import operator
import os
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import cloudpickle
import pytest
import submitit
from conftest import MVSIM, wait_until
from hydra import compose, initialize_config_module
from hydra.core.config_store import ConfigStore
from hydra.core.utils import JobReturn, JobStatus
from hydra_plugins.hydra_submitit_launcher.config import LocalQueueConf, SlurmQueueConf
from omegaconf import OmegaConf

from mvsim.data import rundir
from mvsim.runner import guard, launchers
from mvsim.runner.collect import POLL_MAX, POLL_MIN, FailedJob, collect
from mvsim.runner.launchers import LocalConf, SlurmConf

# The job bodies below are defined here: submit them by value, the job processes cannot import this file.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


def claim_and_sleep(run_dir: str, seconds: float) -> str:
    """A job that owns its run directory (status.json "running", its pid) and takes ``seconds``."""
    rundir.claim(Path(run_dir), "digest", False, False, job=0)
    time.sleep(seconds)
    return "slept"


def failed_job_return() -> JobReturn:
    """What Hydra's run_job returns when the task raised."""
    return JobReturn(overrides=["a=1"], status=JobStatus.FAILED, _return_value=RuntimeError("boom\nsecond line"))


def completed_job_return() -> JobReturn:
    return JobReturn(overrides=["a=2"], status=JobStatus.COMPLETED, _return_value=None)


# -- helpers ---------------------------------------------------------------------------------------
@pytest.fixture
def executor(tmp_path):
    ex = submitit.AutoExecutor(cluster="local", folder=tmp_path / "submitit" / "%j")
    ex.update_parameters(timeout_min=3)
    return ex


def bounded_sleep(limit=60.0):
    """A sleep for collect() that fails the test, instead of hanging it, once ``limit`` s have passed."""
    start = time.monotonic()

    def sleep(s):
        assert time.monotonic() - start < limit, "collect() did not return"
        time.sleep(s)

    return sleep


def running_pid(run_dir: Path) -> int | None:
    status = rundir.read_status(run_dir)
    return status["pid"] if status and status.get("status") == "running" else None


def as_sweeper_reads(results):
    """What hydra's BasicSweeper does with a batch's results: it must not raise."""
    for r in results:
        if isinstance(r, JobReturn):
            _ = r.return_value


# -- the collector on real local jobs ---------------------------------------------------------------
def test_a_killed_job_is_one_line_recorded_lost_and_the_later_jobs_are_still_collected(executor, tmp_path):
    dirs = [tmp_path / "0", tmp_path / "1"]
    jobs = executor.map_array(claim_and_sleep, [str(d) for d in dirs], [120, 3])
    pid = wait_until(lambda: running_pid(dirs[0]), what="job 0 to run")
    os.kill(pid, signal.SIGKILL)
    lines = []
    start = time.monotonic()
    results = collect(jobs, [0, 1], [["a=1"], ["a=2"]], dirs, lost_after=60, result_grace=2, stderr=_Lines(lines), sleep=bounded_sleep())
    assert time.monotonic() - start < 30
    assert isinstance(results[0], FailedJob) and results[0].status == JobStatus.FAILED
    assert results[1] == "slept"  # collected after job 0 failed
    as_sweeper_reads(results)
    assert lines == [f"mvsim: job 0 ({jobs[0].job_id}) FAILED: ended without a result (state FINISHED; killed?)"]
    status = rundir.read_status(dirs[0])
    assert status["status"] == "lost" and status["job"] == 0 and status["exit_code"] == 1
    assert status["reason"] == f"submitit job {jobs[0].job_id}: ended without a result (state FINISHED; killed?)"


@pytest.fixture
def sigint_handled():
    """SIGINT handled in this process while the test submits: a shell starts a background job with
    SIGINT ignored, a child inherits that, and the job's controller would then ignore submitit's
    cancel (``pytest &`` under ``nohup`` failed this way)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_cancelled_job_is_one_line_and_its_controller_traceback_goes_to_a_log(executor, tmp_path, capfd, sigint_handled):
    dirs = [tmp_path / "0", tmp_path / "1"]
    log = tmp_path / "submitit" / "controllers.log"
    jobs = launchers.map_array(executor, claim_and_sleep, [str(d) for d in dirs], [120, 1], controller_log=log)
    wait_until(lambda: running_pid(dirs[0]), what="job 0 to run")
    jobs[0].cancel()  # submitit's cancel: SIGINT to the job's controller
    results = collect(jobs, [0, 1], [["a=1"], ["a=2"]], dirs, lost_after=60, result_grace=2, sleep=bounded_sleep())
    err = capfd.readouterr().err
    assert err.splitlines() == [f"mvsim: job 0 ({jobs[0].job_id}) FAILED: ended without a result (state INTERRUPTED)"]
    assert "Traceback" in log.read_text()  # the controller's KeyboardInterrupt, not on the terminal
    assert isinstance(results[0], FailedJob) and results[1] == "slept"
    assert rundir.read_status(dirs[0])["status"] == "lost"


def test_a_job_that_raised_is_one_line_with_the_last_line_of_its_error(executor, tmp_path):
    dirs = [tmp_path / str(i) for i in range(4)]
    jobs = [
        executor.submit(operator.truediv, 1, 0),  # raises in the job process: submitit's FailedJobError
        executor.submit(failed_job_return),  # the task raised inside Hydra's run_job
        executor.submit(completed_job_return),
        executor.submit(operator.add, 1, 2),
    ]
    lines = []
    results = collect(jobs, [0, 1, 2, 3], [["a=0"], ["a=1"], ["a=2"], ["a=3"]], dirs, lost_after=60, result_grace=2, stderr=_Lines(lines), sleep=bounded_sleep())
    assert lines == [
        f"mvsim: job 0 ({jobs[0].job_id}) FAILED: ZeroDivisionError: division by zero",
        f"mvsim: job 1 ({jobs[1].job_id}) FAILED: RuntimeError: second line",
    ]
    assert [type(r) for r in results[:2]] == [FailedJob, FailedJob]
    assert results[2].status == JobStatus.COMPLETED and results[3] == 3
    as_sweeper_reads(results)
    # No run wrote a status: the failures are on disk, for the sweep's report.
    assert [rundir.read_status(d)["status"] for d in dirs[:2]] == ["lost", "lost"]
    assert rundir.read_status(dirs[2]) is None


def test_a_job_that_wrote_its_own_end_keeps_it(executor, tmp_path):
    d = tmp_path / "0"
    d.mkdir()
    rundir.finish(d, rundir.Status.interrupted, "digest", 0, 143, "interrupted by SIGTERM at t = 1.000 s")
    lines = []
    results = collect([executor.submit(failed_job_return)], [0], [["a=1"]], [d], lost_after=60, stderr=_Lines(lines), sleep=bounded_sleep())
    assert len(lines) == 1 and isinstance(results[0], FailedJob)
    assert rundir.read_status(d)["status"] == "interrupted"


# -- a scheduler state that stays UNKNOWN: a stand-in job, an injected clock ----------------------
class _Lines:
    """A stderr that keeps each printed line."""

    def __init__(self, lines):
        self.lines, self._part = lines, ""

    def write(self, text):
        self._part += text
        *done, self._part = self._part.split("\n")
        self.lines.extend(done)
        return len(text)

    def flush(self):
        pass


class FakeClock:
    def __init__(self):
        self.t = 0.0
        self.sleeps = []
        self.on_sleep = []

    def __call__(self):
        return self.t

    def sleep(self, s):
        assert 0 < s <= POLL_MAX
        assert self.t < 100_000, "collect() never gave up"
        self.sleeps.append(s)
        self.t += s
        for hook in self.on_sleep:
            hook(self.t)


class StuckJob:
    """A job whose scheduler state stays UNKNOWN (a cancelled pending SLURM array task) and never ends."""

    def __init__(self, job_id="4242_7", state="UNKNOWN"):
        self.job_id = job_id
        self._state = state
        self.forced = 0

    @property
    def state(self):
        if isinstance(self._state, Exception):
            raise self._state
        return self._state

    def done(self, force_check=False):
        self.forced += bool(force_check)
        return False


def test_a_job_whose_state_stays_unknown_is_lost_after_lost_after(tmp_path):
    clock = FakeClock()
    stuck, finished = StuckJob(), _FinishingJob("4242_8", at=30.0, clock=clock, result="ok")
    lines = []
    start = time.monotonic()
    results = collect([stuck, finished], [7, 8], [["a=7"], ["a=8"]], [tmp_path / "7", tmp_path / "8"], lost_after=600, stderr=_Lines(lines), clock=clock, sleep=clock.sleep)
    assert time.monotonic() - start < 2
    assert 600 <= clock.t <= 600 + POLL_MAX + POLL_MIN
    assert stuck.forced == 1  # asked the scheduler once more before giving up
    assert lines == ["mvsim: job 7 (4242_7) LOST: scheduler state UNKNOWN for 600 s; no longer waited for"]
    assert isinstance(results[0], FailedJob) and results[1] == "ok"
    as_sweeper_reads(results)
    status = rundir.read_status(tmp_path / "7")
    assert status["status"] == "lost" and status["reason"].startswith("submitit job 4242_7: scheduler state UNKNOWN")


def test_the_unknown_clock_restarts_when_the_scheduler_knows_the_job_again(tmp_path):
    clock = FakeClock()
    job = StuckJob()
    # UNKNOWN for 50 s, PENDING for 10 s, UNKNOWN again: lost 60 s after the second UNKNOWN began.
    clock.on_sleep.append(lambda t: setattr(job, "_state", "PENDING" if 50 <= t < 60 else "UNKNOWN"))
    lines = []
    collect([job], [0], [[]], [tmp_path / "0"], lost_after=60, stderr=_Lines(lines), clock=clock, sleep=clock.sleep)
    assert 120 <= clock.t <= 120 + 2 * POLL_MAX
    assert len(lines) == 1 and "LOST" in lines[0]


def test_a_state_that_cannot_be_read_counts_as_unknown(tmp_path):
    clock = FakeClock()
    job = StuckJob(state=RuntimeError("sacct: error: Problem talking to the database"))
    lines = []
    results = collect([job], [0], [[]], [None], lost_after=60, stderr=_Lines(lines), clock=clock, sleep=clock.sleep)
    assert isinstance(results[0], FailedJob) and len(lines) == 1 and "LOST" in lines[0]


def test_an_unknown_job_whose_run_dir_shows_it_running_is_waited_for(tmp_path):
    clock = FakeClock()
    job = StuckJob()
    worker = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        d = tmp_path / "0"
        d.mkdir()
        (d / rundir.STATUS_FILE).write_text(json.dumps({"status": "running", "pid": worker.pid, "host": socket.gethostname()}))
        clock.on_sleep.append(lambda t: (worker.kill(), worker.wait()) if t > 300 and worker.poll() is None else None)
        lines = []
        collect([job], [0], [[]], [d], lost_after=60, stderr=_Lines(lines), clock=clock, sleep=clock.sleep)
    finally:
        worker.kill()
        worker.wait()
    # Not lost while its process ran (300 s); lost at the next look once it had gone.
    assert 300 < clock.t <= 300 + 60 + 2 * POLL_MAX
    assert len(lines) == 1 and "LOST" in lines[0]


class _FinishingJob:
    """A stand-in job that is RUNNING until ``at``, then has a result (its result file exists)."""

    def __init__(self, job_id, at, clock, result):
        self.job_id, self.at, self.clock, self.result = job_id, at, clock, result
        self.num_tasks = 1

    def task(self, k):
        return self

    @property
    def paths(self):
        return type("P", (), {"result_pickle": type("R", (), {"exists": lambda _: self.clock.t >= self.at})()})()

    @property
    def state(self):
        return "COMPLETED" if self.clock.t >= self.at else "RUNNING"

    def done(self, force_check=False):
        return self.clock.t >= self.at

    def results(self):
        return [self.result]


def test_polling_sleeps_are_bounded(tmp_path):
    clock = FakeClock()
    collect([_FinishingJob("1", at=100.0, clock=clock, result=1)], [0], [[]], [None], lost_after=60, clock=clock, sleep=clock.sleep)
    assert clock.sleeps and max(clock.sleeps) <= POLL_MAX and min(clock.sleeps) >= POLL_MIN


# -- run directories ---------------------------------------------------------------------------------
def test_run_dirs_come_from_the_manifest_else_the_default_subdir(tmp_path):
    config = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path), "subdir": "${hydra.job.num}"}}})
    assert launchers.run_dirs(config, [0, 1]) == [tmp_path / "0", tmp_path / "1"]
    (tmp_path / "manifest.json").write_text(json.dumps({"jobs": [{"num": 0, "overrides": [], "dir": "zero"}, {"num": 1, "overrides": [], "dir": None}]}))
    assert launchers.run_dirs(config, [0, 1, 2]) == [tmp_path / "zero", None, tmp_path / "2"]
    other = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path / "x"), "subdir": "${hydra.job.override_dirname}"}}})
    assert launchers.run_dirs(other, [0]) == [None]


def test_failed_job_reads_like_hydra_expects_but_does_not_raise():
    r = FailedJob(overrides=["a=1"], status=JobStatus.FAILED, reason="why")
    assert r.return_value is None and r.status == JobStatus.FAILED
    with pytest.raises(RuntimeError):  # a plain failed JobReturn raises: that is what FailedJob avoids
        _ = JobReturn(status=JobStatus.FAILED, _return_value=RuntimeError("x")).return_value


# -- configs -----------------------------------------------------------------------------------------
@pytest.fixture
def mvsim_launcher_configs():
    launchers.register_configs()
    yield
    cs = ConfigStore.instance()  # put the plugin's back for the other tests of the session
    cs.store(group="hydra/launcher", name="submitit_local", node=LocalQueueConf(), provider="submitit_launcher")
    cs.store(group="hydra/launcher", name="submitit_slurm", node=SlurmQueueConf(), provider="submitit_launcher")


def _launcher_config(*overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "validated against ConfigStore schema" deprecation
        with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
            cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    return OmegaConf.to_container(cfg.hydra.launcher, resolve=False)


@pytest.mark.parametrize("option,conf,plugin,lost_after", [("submitit_local", LocalConf, LocalQueueConf, 60), ("submitit_slurm", SlurmConf, SlurmQueueConf, 600)])
def test_the_launcher_options_have_every_plugin_field_and_lost_after(mvsim_launcher_configs, option, conf, plugin, lost_after):
    got = _launcher_config(f"hydra/launcher={option}")
    want = OmegaConf.to_container(OmegaConf.structured(plugin), resolve=False)
    assert got.pop("_target_") == conf._target_ and want.pop("_target_") != conf._target_
    assert got.pop("lost_after") == lost_after
    if option == "submitit_slurm":
        assert got.pop("keep_jobs") is False  # a stopped sweep cancels its SLURM jobs unless told otherwise
    assert got == want
    assert conf._target_ == f"{launchers.PLUGIN_MODULE}.{conf._target_.rsplit('.', 1)[1]}"


def test_the_launcher_options_take_overrides(mvsim_launcher_configs):
    got = _launcher_config("hydra/launcher=submitit_slurm", "hydra.launcher.timeout_min=5", "hydra.launcher.partition=debug", "hydra.launcher.cpus_per_task=2", "hydra.launcher.lost_after=30")
    assert (got["timeout_min"], got["partition"], got["cpus_per_task"], got["lost_after"]) == (5, "debug", 2, 30)


def test_the_launcher_takes_lost_after_and_passes_the_rest_to_submitit(tmp_path):
    launcher = launchers.SlurmLauncher(lost_after=12, submitit_folder=str(tmp_path / "%j"), timeout_min=5, partition="debug", max_num_timeout=0, cpus_per_task=2)
    assert launcher.lost_after == 12 and "lost_after" not in launcher.params
    assert not launcher.keep_jobs and "keep_jobs" not in launcher.params
    assert launchers.SlurmLauncher(keep_jobs=True, submitit_folder=str(tmp_path / "%j")).keep_jobs
    assert launchers.LocalLauncher(submitit_folder=str(tmp_path)).lost_after == 60
    assert launchers.SlurmLauncher(submitit_folder=str(tmp_path)).lost_after == 600


# -- sweeps: the mvsim command, real submitit local jobs ---------------------------------------------
@functools.cache
def _command_selects_mvsim_launcher() -> str:
    proc = subprocess.run([str(MVSIM), "task=preview", "hydra/launcher=submitit_local", "--cfg", "hydra", "-p", "hydra.launcher._target_"], capture_output=True, text=True, timeout=120)
    return proc.stdout.strip()


@pytest.fixture(scope="module")
def mvsim_cmd():
    """argv prefix and environment of the ``mvsim`` command."""
    return [str(MVSIM)], dict(os.environ)


def test_the_mvsim_command_selects_mvsim_launchers():
    assert _command_selects_mvsim_launcher() == LocalConf._target_
    assert LocalConf._target_ in guard.ALLOWED_TARGETS and SlurmConf._target_ in guard.ALLOWED_TARGETS


@pytest.mark.slow
def test_a_two_job_local_sweep_completes(mvsim_cmd, tmp_path):
    argv, env = mvsim_cmd
    proc = subprocess.run([*argv, "-m", "task=preview", "camera.zoom.focal_length=0.03,0.035", "hydra/launcher=submitit_local", f"hydra.sweep.dir={tmp_path}"], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert [rundir.read_status(tmp_path / str(i))["status"] for i in (0, 1)] == ["completed", "completed"]
    assert "mvsim_launchers.LocalLauncher" in (tmp_path / "multirun.yaml").read_text()


def _start_sweep(argv, env, sweep_dir):
    return subprocess.Popen(
        [*argv, "-m", "hydra/launcher=submitit_local", "record.images=none", "hold.duration=300,0.5", "stop_after=hold", f"hydra.sweep.dir={sweep_dir}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )


def _finish(proc, timeout=90):
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        raise AssertionError(f"the sweep did not end within {timeout} s:\n{err}")
    return out, err


def _job0_pid(proc, sweep_dir):
    """The pid of job 0 once it runs; the sweep's stderr if the sweep ended first."""
    return wait_until(lambda: running_pid(sweep_dir / "0") if proc.poll() is None else pytest.fail(proc.communicate()[1]), what="job 0 to run")


@pytest.mark.slow
def test_a_sweep_whose_job_is_killed_ends_with_one_line_for_it(mvsim_cmd, tmp_path):
    argv, env = mvsim_cmd
    proc = _start_sweep(argv, env, tmp_path)
    try:
        pid = _job0_pid(proc, tmp_path)
        os.kill(pid, signal.SIGKILL)
    finally:
        out, err = _finish(proc)
    assert proc.returncode == 1, err
    assert "Traceback" not in err and "Error" not in err
    launcher_lines = [line for line in err.splitlines() if line.startswith("mvsim: job 0 (")]
    assert len(launcher_lines) == 1 and launcher_lines[0].endswith("FAILED: ended without a result (state FINISHED; killed?)")
    # One line for the job: the sweep's end-of-run report does not name it again.
    assert [line for line in err.splitlines() if "job 0" in line] == launcher_lines
    assert "1 completed, 1 lost: job 0" in out
    assert rundir.read_status(tmp_path / "1")["status"] == "completed"
    status = rundir.read_status(tmp_path / "0")
    assert status["status"] == "lost" and "ended without a result" in status["reason"]


@pytest.mark.slow
def test_a_sweep_whose_job_is_cancelled_ends_with_one_line_for_it(mvsim_cmd, tmp_path):
    argv, env = mvsim_cmd
    proc = _start_sweep(argv, env, tmp_path)
    try:
        pid = _job0_pid(proc, tmp_path)
        controller = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        os.kill(controller, signal.SIGINT)  # what submitit's LocalJob.cancel() does
    finally:
        out, err = _finish(proc)
    assert proc.returncode == 1  # a job was interrupted, not the sweep
    assert "Traceback" not in err
    assert [line for line in err.splitlines() if "job 0" in line] == [f"mvsim: job 0 ({controller}) FAILED: ended without a result (state INTERRUPTED)"]
    assert rundir.read_status(tmp_path / "0")["status"] == "interrupted"  # the run recorded its own end
    assert rundir.read_status(tmp_path / "1")["status"] == "completed"
    assert "KeyboardInterrupt" in (tmp_path / ".submitit" / "controllers.log").read_text()


# -- a real SLURM cluster, where there is one (see the README: a single-node cluster) ---------------
@functools.cache
def _slurm_up() -> bool:
    try:
        proc = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, timeout=15)
        if proc.returncode != 0 or not any(s in proc.stdout for s in ("idle", "mixed")):
            return False
        return subprocess.run(["sacct", "-n", "-j", "1"], capture_output=True, text=True, timeout=15).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def test_the_sacct_warning_is_said_once():
    import logging

    once = launchers._SaidOnce()
    record = lambda: logging.LogRecord("submitit", logging.WARNING, "", 0, "Call #%d - Bypassing sacct error %s, status may be inaccurate.", (3, "x"), None)  # noqa: E731
    assert once.filter(record()) and not once.filter(record()) and not once.filter(record())
    assert once.filter(logging.LogRecord("submitit", logging.WARNING, "", 0, "something else", (), None))


@pytest.mark.slow
def test_slurm_ctrl_c_cancels_the_jobs_the_sweep_submitted(mvsim_cmd, tmp_path):
    if not _slurm_up():
        pytest.skip("no SLURM cluster with accounting (sinfo, sacct) here")
    argv, env = mvsim_cmd
    proc = subprocess.Popen(
        [*argv, "-m", "hydra/launcher=submitit_slurm", "record.images=none", "hold.duration=600,600", "stop_after=hold", f"hydra.sweep.dir={tmp_path}",
         "hydra.launcher.timeout_min=5", "hydra.launcher.cpus_per_task=1", "hydra.launcher.array_parallelism=1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )
    try:
        job = wait_until(lambda: next((p.name.split("_")[0] for p in (tmp_path / ".submitit").glob("*_*") if p.is_dir()), None) if proc.poll() is None else pytest.fail(proc.communicate()[1]), what="the job array")
        wait_until(lambda: rundir.read_status(tmp_path / "0") is not None, what="job 0 running")
        proc.send_signal(signal.SIGINT)
    finally:
        out, err = _finish(proc, timeout=120)
    assert "Traceback" not in err
    assert f"mvsim: cancelled 2 SLURM jobs of the sweep: {job}_0 {job}_1" in err, err
    wait_until(lambda: subprocess.run(["squeue", "-h", "-j", job], capture_output=True, text=True).stdout.strip() == "", what="the jobs gone from the queue")
    # Cancelled, not finished: a 600 s hold (about 25 s of CPU) outlasts the cancel, so only scancel ends the jobs early.
    states = subprocess.run(["sacct", "-n", "-X", "-P", "-j", job, "-o", "JobID,State"], capture_output=True, text=True, check=True).stdout.splitlines()
    assert states and all("|CANCELLED" in s for s in states), states
    assert (rundir.read_status(tmp_path / "0") or {}).get("status") != "completed"
    assert rundir.read_status(tmp_path / "1") is None  # the pending task never started


@pytest.mark.slow
def test_slurm_a_cancelled_pending_array_task_is_lost_after_lost_after(mvsim_cmd, tmp_path):
    if not _slurm_up():
        pytest.skip("no SLURM cluster with accounting (sinfo, sacct) here")
    argv, env = mvsim_cmd
    proc = subprocess.Popen(
        [*argv, "-m", "hydra/launcher=submitit_slurm", "record.images=none", "hold.duration=30,1,1", "stop_after=hold", f"hydra.sweep.dir={tmp_path}",
         "hydra.launcher.timeout_min=5", "hydra.launcher.cpus_per_task=1", "hydra.launcher.array_parallelism=1", "hydra.launcher.lost_after=15"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )
    try:
        # Job 0 runs; jobs 1 and 2 wait for it (array_parallelism=1). Cancel job 2 while it is pending.
        job = wait_until(lambda: next((p.name.split("_")[0] for p in (tmp_path / ".submitit").glob("*_*") if p.is_dir()), None) if proc.poll() is None else pytest.fail(proc.communicate()[1]), what="the job array")
        subprocess.run(["scancel", f"{job}_2"], check=True, timeout=30)
    finally:
        out, err = _finish(proc, timeout=240)
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    assert [line for line in err.splitlines() if line.startswith("mvsim: job 2 (")] == [f"mvsim: job 2 ({job}_2) LOST: scheduler state UNKNOWN for 15 s; no longer waited for"]
    assert "2 completed, 1 lost: job 2" in out
    assert rundir.read_status(tmp_path / "2")["status"] == "lost"
