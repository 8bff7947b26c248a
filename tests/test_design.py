"""Designed sweeps (hydra/sweeper=design): the half fraction, its balance, a real multirun, the report's reading of it."""

import itertools
import json

import numpy as np
import pandas as pd
import pytest
import yaml

from conftest import run_mvsim
from mvsim.reporting import robustness
from mvsim.reporting.reproduce import experiment_size
from mvsim.runner.design import design_points, describe

SWEPT = {"camera": ["ideal", "microscope"], "actuator": ["ideal", "piezo"], "camera.blur_sigma": ["0", "2"], "camera.noise_std": ["0", "10"],
         "gripper.angle": ["-0.2", "0", "0.2"], "+start": ["paper", "below"], "seed": ["0", "1"]}
FRACTION = ["camera", "actuator", "camera.blur_sigma", "camera.noise_std", "start"]


def test_the_half_fraction_keeps_half_and_is_balanced_to_two_factor_interactions():
    points = design_points(SWEPT, FRACTION)
    assert len(points) == 96
    keys = ["camera", "actuator", "camera.blur_sigma", "camera.noise_std", "+start"]
    code = lambda p, k: 1 if SWEPT[k].index(p[k]) == 1 else -1  # noqa: E731
    assert {int(np.prod([code(p, k) for k in keys])) for p in points} == {1}
    # Resolution V: every pair of the five (and every level of each) appears equally often.
    for a, b in itertools.combinations(keys, 2):
        counts = pd.Series([(p[a], p[b]) for p in points]).value_counts()
        assert len(counts) == 4 and counts.nunique() == 1
    # The factors outside the fraction stay full: each angle and seed with every kept condition.
    assert pd.Series([(p["gripper.angle"], p["seed"]) for p in points]).value_counts().nunique() == 1
    assert "resolution V" in describe(keys, SWEPT) and "96 of the full factorial's 192" in describe(keys, SWEPT)


def test_without_a_fraction_the_design_is_the_full_factorial():
    assert len(design_points(SWEPT, [])) == 192


@pytest.mark.parametrize("fraction, message", [(["gripper.angle"], "exactly two values"), (["object.diameter"], "not swept")])
def test_a_fraction_over_a_factor_that_is_not_two_level_is_refused(fraction, message):
    with pytest.raises(ValueError, match=message):
        design_points(SWEPT, fraction)


def test_the_robustness_experiment_runs_its_design():
    assert experiment_size("robustness") == 96


def test_a_designed_multirun_runs_exactly_the_design(tmp_path):
    sweep = tmp_path / "sweep"
    r = run_mvsim("-m", "hydra/sweeper=design", "hydra.sweeper.fraction=[seed,camera.noise_std]", "seed=0,1", "camera.noise_std=0,1",
                  "gripper.angle=0,0.1", "task=preview", f"hydra.sweep.dir={sweep}")
    assert r.returncode == 0, r.stderr
    ran = set()
    for d in sorted(p for p in sweep.iterdir() if p.is_dir()):
        overrides = dict(o.split("=", 1) for o in yaml.safe_load((d / ".hydra" / "overrides.yaml").read_text()))
        ran.add((overrides["seed"], overrides["camera.noise_std"], overrides["gripper.angle"]))
    assert ran == {("0", "0", "0"), ("0", "0", "0.1"), ("1", "1", "0"), ("1", "1", "0.1")}
    # The manifest plans exactly these jobs (the app's progress and the report's missing runs read it).
    manifest = json.loads((sweep / "manifest.json").read_text())
    assert [j["dir"] for j in manifest["jobs"]] == ["0", "1", "2", "3"]
    assert {tuple(o.split("=")[1] for o in j["overrides"] if o.split("=")[0] in ("seed", "camera.noise_std", "gripper.angle")) for j in manifest["jobs"]} == ran


def test_a_fraction_over_a_three_level_sweep_is_a_one_line_error(tmp_path):
    r = run_mvsim("-m", "hydra/sweeper=design", "hydra.sweeper.fraction=[seed]", "seed=0,1,2", "task=preview", f"hydra.sweep.dir={tmp_path / 's'}")
    assert r.returncode != 0
    assert "hydra.sweeper.fraction" in r.stderr and "exactly two values" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def _table(points, within):
    rows = []
    for p in points:
        rows.append({"camera": p["camera"], "actuator": p["actuator"], "blur_px": float(p["camera.blur_sigma"]), "noise": float(p["camera.noise_std"]),
                     "angle": float(p["gripper.angle"]), "start_mm": p["+start"], "runs": 1, "completed %": 100.0,
                     "within bounds %": within(p), "VBFM error uN (max)": 1.0, "force SSE % (max)": 1.0, "gp settling s (max)": 1.0})
    return pd.DataFrame(rows)


def test_the_report_finds_the_design_and_estimates_each_effect_from_the_fraction():
    swept = {k: v for k, v in SWEPT.items() if k != "seed"}
    points = design_points(swept, FRACTION)
    # A known truth: the microscope costs 40 points, noise 10, the angle nothing.
    table = _table(points, lambda p: 100.0 - 40.0 * (p["camera"] == "microscope") - 10.0 * (p["camera.noise_std"] == "10"))
    assert "half fraction" in robustness.design(table) and "resolution V" in robustness.design(table)
    eff = robustness.effects(table).set_index("factor")["effect on within bounds %"]
    assert eff["camera"] == pytest.approx(-40.0) and eff["noise"] == pytest.approx(-10.0)
    assert eff["angle"] == pytest.approx(0.0) and eff["actuator"] == pytest.approx(0.0)
    full = _table(design_points(swept, []), lambda p: 50.0)
    assert robustness.design(full).startswith("full factorial")


def test_the_sweep_checks_a_covering_subset_of_its_jobs():
    """force_control's grid: 4 rates x 4 controllers (a config group) x 2 gap methods. The jobs checked
    before the first starts hold every value and every controller, in 8 compositions, not 32."""
    from mvsim.runner.design import covering_jobs

    jobs = [[f"sample_hz={hz}", f"controller/force={c}", f"vision.gap_method={m}"] for hz in (10, 20, 30, 40) for c in ("p", "pi", "positional_pid", "incremental_pid") for m in ("center_point", "find_peaks")]
    kept = covering_jobs(jobs, lambda key: key == "controller/force")
    assert {o for job in kept for o in job} == {o for job in jobs for o in job}
    assert len(kept) == 8 and kept[0] == jobs[0]
    # Two group keys: every combination of their choices is composed.
    jobs = [[f"camera={c}", f"actuator={a}", f"seed={s}"] for c in ("ideal", "microscope") for a in ("ideal", "piezo") for s in range(3)]
    kept = covering_jobs(jobs, lambda key: key in ("camera", "actuator"))
    assert {tuple(j[:2]) for j in kept} == {tuple(j[:2]) for j in jobs} and {j[2] for j in kept} == {"seed=0", "seed=1", "seed=2"}


def test_a_bad_value_late_in_a_sweep_stops_it_before_any_job_runs(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    mvsim = Path(sys.executable).with_name("mvsim")
    out = tmp_path / "sweep"
    proc = subprocess.run([str(mvsim), "-m", "sample_hz=10,20,abc", "controller/force=p,pi", "stop_after=gripper_position", f"hydra.sweep.dir={out}", "hydra/launcher=basic"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "sample_hz" in proc.stderr
    assert not list(out.glob("*/status.json"))
