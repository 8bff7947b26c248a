"""The calibration and resolution cache: keyed by exactly what determines them, reused bit for bit, bypassed on request."""

import dataclasses
import json
import os
import pickle
import subprocess

import pytest

from mvsim.data import cache
from mvsim.runner import tasks

from conftest import MVSIM

RUN = ["stop_after=force_control", "record.images=none"]


@pytest.fixture
def cache_on(tmp_path, monkeypatch):
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    monkeypatch.setenv(cache.ENV_DIR, str(tmp_path / "cache"))
    return tmp_path / "cache"


def _run(tmp_path, name, *extra, env=None):
    out = tmp_path / name
    proc = subprocess.run([str(MVSIM), *RUN, f"hydra.run.dir={out}", *extra], capture_output=True, text=True, timeout=600, env=env or os.environ.copy())
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_a_second_run_reuses_the_calibration_and_resolution_bit_for_bit(cache_on, tmp_path):
    first, p1 = _run(tmp_path, "first")
    second, p2 = _run(tmp_path, "second")
    assert json.loads((first / "cache.json").read_text()) == {k: {"key": v["key"], "reused": False} for k, v in json.loads((second / "cache.json").read_text()).items()}
    assert all(v["reused"] for v in json.loads((second / "cache.json").read_text()).values())
    assert set(json.loads((second / "cache.json").read_text())) == {"calibration", "resolution"}
    assert "calibration reused from the cache" in p2.stderr + p2.stdout and "calibrating first" in p1.stderr + p1.stdout
    assert (first / "calibration.json").read_bytes() == (second / "calibration.json").read_bytes()
    assert (first / "metrics.json").read_bytes() == (second / "metrics.json").read_bytes()
    assert (first / "state.mcap").read_bytes() == (second / "state.mcap").read_bytes()


def test_no_cache_computes_afresh_and_stores_nothing(cache_on, tmp_path):
    out, proc = _run(tmp_path, "run", "--no-cache")
    assert "calibrating first" in proc.stderr + proc.stdout
    assert not cache_on.exists() or not any(cache_on.iterdir())
    assert not (out / "cache.json").exists()


def test_a_damaged_entry_is_computed_again(cache_on, tmp_path):
    first, _ = _run(tmp_path, "first")
    name = json.loads((first / "cache.json").read_text())["calibration"]["key"]
    (cache_on / f"{name}.json").write_text('{"kind": "calibration", "inputs": "x", "val')
    second, proc = _run(tmp_path, "second")
    assert json.loads((second / "cache.json").read_text())["calibration"]["reused"] is False
    assert "calibrating first" in proc.stderr + proc.stdout
    assert json.loads((cache_on / f"{name}.json").read_text())["kind"] == "calibration"  # rewritten whole


def test_concurrent_runs_share_one_entry(cache_on, tmp_path):
    env = os.environ.copy()
    procs = [subprocess.Popen([str(MVSIM), *RUN, f"hydra.run.dir={tmp_path / str(i)}"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) for i in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    entries = sorted(cache_on.iterdir())
    # The two results, and what the processes composed from (mvsim.runner.composition_store).
    assert [e.name.split("-")[0] for e in entries] == ["calibration", "composition", "resolution", "schema", "tree"]
    for e in entries:
        if e.suffix == ".json":
            assert json.loads(e.read_text())["value"]  # whole entries, no temporary files left
        else:
            assert pickle.loads(e.read_bytes())
    a, b = (json.loads((tmp_path / str(i) / "metrics.json").read_text()) for i in range(2))
    assert a == b


def test_the_key_covers_the_inputs_and_the_code(config, monkeypatch):
    cfg = config()
    inputs = tasks.calibration_inputs(cfg)
    assert cache.key("calibration", inputs) == cache.key("calibration", tasks.calibration_inputs(config()))
    assert cache.key("calibration", inputs) != cache.key("calibration", tasks.calibration_inputs(config("seed=1")))
    assert cache.key("calibration", inputs) != cache.key("calibration", tasks.calibration_inputs(config("object.stiffness=3.0")))
    now = cache.key("calibration", inputs)
    monkeypatch.setattr(cache, "code_version", lambda: "another version of mvsim")
    assert cache.key("calibration", inputs) != now


def test_the_keys_left_out_of_the_calibrations_key_do_not_change_it(config):
    """Each key calibration_inputs leaves out, changed: the calibration computed afresh is the same to the bit."""
    base = config()
    changed = dataclasses.replace(
        config("hold.duration=2", "release.timeout=3", "force_control.timeout=4", "record.images=none", "label=x", "stop_after=hold",
               "faults.drop_rate=0.2", "controller/force=positional_pid", "controller.force.gains.kp=0.001", "overwrite=true", "max_jobs=7"),
    )
    assert tasks.calibration_inputs(base) == tasks.calibration_inputs(changed)
    a, _, _ = tasks.calibrate(base, auto=True)
    b, _, _ = tasks.calibrate(changed, auto=True)
    assert a.summary() == b.summary()
