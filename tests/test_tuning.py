"""mvsim-tune: a study that resumes, two workers on one SQLite file, Ctrl-C, the cost and its penalties, the preset it writes."""

import contextlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest

from conftest import run_mvsim
from mvsim.tuning import objective
from mvsim.tuning.space import SPAN, Dimension, default_space

TUNE = Path(sys.executable).with_name("mvsim-tune")
SCENARIO = ["stop_after=hold", "vbfm.calibration=paper", "record.images=none", "hold.duration=0.5"]


def tune(out: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([str(TUNE), "--out", str(out), *args, *SCENARIO], capture_output=True, text=True, timeout=timeout)


def trials(out: Path) -> list:
    storage = f"sqlite:///{out / 'study.db'}"
    summaries = optuna.get_all_study_summaries(storage)
    if not summaries:  # the database is there, the study not yet
        return []
    (summary,) = summaries
    return optuna.load_study(study_name=summary.study_name, storage=storage).get_trials(deepcopy=False)


def test_the_default_space_is_a_decade_about_the_preset_and_skips_zero_gains(config):
    cfg = config("controller/force=positional_pid", "sample_hz=20")
    dims = {d.key: d for d in default_space(cfg, "force")}
    assert set(dims) == {f"controller.force.gains.{g}" for g in ("kp", "ki", "kd")}
    kp = dims["controller.force.gains.kp"]
    assert kp.log and kp.low == pytest.approx(2.16 / SPAN) and kp.high == pytest.approx(2.16 * SPAN)
    incremental = {d.key for d in default_space(config("controller/force=incremental_pid"), "force")}
    assert incremental == {"controller.force.gains.kp", "controller.force.gains.ki"}  # its kd preset is 0
    with pytest.raises(ValueError):
        Dimension("k", 0.0, 1.0, log=True)


def test_the_cost_reads_metrics_only_and_penalises_failure_and_broken_bounds():
    tree = objective.parse(objective.DEFAULT["force"])
    m = {"completed": True, "force_control": {"settling_time_s": 0.75, "steady_state_error_pct": 0.6, "max_force_error_uN": 2.0, "overshoot_pct": 5.0}}
    assert objective.cost(tree, m, [])[0] == pytest.approx(0.5 + 0.5 + 0.5 + 0.5)
    assert objective.cost(tree, m, ["force_control.settling_time_s"])[0] == pytest.approx(2.0 + objective.PENALTY)
    assert objective.cost(tree, {**m, "completed": False}, [])[0] == objective.FAILED
    no_overshoot = {"completed": True, "force_control": {k: v for k, v in m["force_control"].items() if k != "overshoot_pct"}}
    value, why = objective.cost(tree, no_overshoot, [])
    assert value == objective.FAILED and "overshoot_pct" in why
    for bad in ("__import__('os').system('true')", "force_control.settling_time_s.__class__()", "open('x')", "[1][0]", "lambda: 1"):
        with pytest.raises(ValueError):
            objective.parse(bad)


def test_a_study_resumes_and_two_workers_share_its_sqlite_file(tmp_path):
    out = tmp_path / "study"
    r = tune(out, "--trials", "2")
    assert r.returncode == 0, r.stderr
    first = trials(out)
    assert [t.state for t in first] == [optuna.trial.TrialState.COMPLETE] * 2
    r = tune(out, "--trials", "5", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    ts = trials(out)
    # Resumed: the first two kept as they were, three more, none lost or run twice.
    assert len(ts) == 5 and sorted(t.number for t in ts) == list(range(5))
    assert all(t.state == optuna.trial.TrialState.COMPLETE for t in ts)
    assert [t.params for t in ts[:2]] == [t.params for t in first]
    assert len({tuple(sorted(t.params.items())) for t in ts}) == 5
    for t in ts:  # every trial is an ordinary run directory; one whose gains fail the run is penalised, not lost
        run_dir = Path(t.user_attrs["run_dir"])
        status = json.loads((run_dir / "status.json").read_text())["status"]
        assert status in ("completed", "failed")
        assert (run_dir / "metrics.json").exists() and (run_dir / ".hydra" / "config.yaml").exists()
        assert (t.value >= objective.FAILED) == (status == "failed")
    summary = json.loads((out / "tuning.json").read_text())
    assert summary["trials"] == 5 and summary["best"]["cost"] == min(t.value for t in ts)
    # The first trial is the presets' gains, so the best is never worse than the presets' own run (the same run).
    assert ts[0].params == {f"controller.force.gains.{g}": v for g, v in summary["preset"]["gains"].items()}
    assert ts[0].value == pytest.approx(summary["preset"]["cost"], rel=1e-12)
    assert summary["best"]["cost"] <= summary["preset"]["cost"]


def test_the_best_gains_reproduce_from_the_overrides_and_the_preset_file(tmp_path):
    out = tmp_path / "study"
    assert tune(out, "--trials", "2").returncode == 0
    summary = json.loads((out / "tuning.json").read_text())
    best = summary["best"]["metrics"]["force_control"]
    again = run_mvsim(*summary["best"]["overrides"], f"hydra.run.dir={tmp_path / 'again'}")
    assert again.returncode == 0, again.stderr
    preset = run_mvsim(f"hydra.searchpath=[file://{out.resolve()}]", "controller/force=tuned", *SCENARIO, f"hydra.run.dir={tmp_path / 'preset'}")
    assert preset.returncode == 0, preset.stderr
    for d in ("again", "preset"):
        m = json.loads((tmp_path / d / "metrics.json").read_text())["force_control"]
        assert m == best


def _trials_once_created(out: Path) -> list:
    """:func:`trials`, or none while the tuner is still creating the database: a reader that opens it
    then sets up the same tables and the two collide (sqlite: UNIQUE constraint on alembic_version)."""
    import sqlalchemy.exc

    try:
        return trials(out)
    except sqlalchemy.exc.SQLAlchemyError:
        return []


def test_the_study_file_appears_with_its_tables(tmp_path):
    """CI: the Ctrl-C test's reader opened study.db while the tuner created its tables, wrote them too,
    and the tuner died (UNIQUE constraint on alembic_version). A reader now never sees the file without them."""
    import sqlite3

    out = tmp_path / "study"
    db = out / "study.db"
    proc = subprocess.Popen([str(TUNE), "--out", str(out), "--trials", "1", *SCENARIO], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not db.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.001)
        assert db.exists(), "the tuner made no study.db"
        # Read-only: this reader writes nothing, so it cannot disturb what it looks at.
        with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as con:
            tables = {r[0] for r in con.execute("select name from sqlite_master where type='table'")}
        assert {"alembic_version", "version_info", "studies", "trials"} <= tables
    finally:
        _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err


def test_ctrl_c_leaves_the_study_consistent_and_a_rerun_resumes(tmp_path):
    out = tmp_path / "study"
    proc = subprocess.Popen([str(TUNE), "--out", str(out), "--trials", "40", *SCENARIO], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        if (out / "study.db").exists() and any(t.state == optuna.trial.TrialState.COMPLETE for t in _trials_once_created(out)):
            break
        time.sleep(0.5)
    time.sleep(0.5)  # into the next trial
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "rerun the same command to resume" in err
    ts = trials(out)
    states = {t.state for t in ts}
    assert optuna.trial.TrialState.RUNNING not in states and optuna.trial.TrialState.COMPLETE in states
    done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in ts)
    r = tune(out, "--trials", str(done + 1))
    assert r.returncode == 0, r.stderr
    assert sum(t.state == optuna.trial.TrialState.COMPLETE for t in trials(out)) == done + 1


@pytest.mark.parametrize("args, message", [(["--objective", "import os"], "not an expression"), (["--trials", "0"], "--trials"),
                                           (["controller.force.gains.kp=1,2"], "no sweeps")])
def test_bad_input_is_one_line(tmp_path, args, message):
    r = subprocess.run([str(TUNE), "--out", str(tmp_path / "s"), *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_a_space_outside_the_schemas_bounds_is_refused_in_one_line(tmp_path):
    space = tmp_path / "space.yaml"
    space.write_text("controller.force.gains.kp: {low: 1.0e+7, high: 1.0e+8, log: true}\n")
    r = tune(tmp_path / "s", "--trials", "1", "--space", str(space))
    assert r.returncode == 2 and "controller.force.gains.kp" in r.stderr and len(r.stderr.strip().splitlines()) == 1

