"""Every gate of mvsim/thresholds/paper.yaml can fail: a config that breaks each one, checked by mvsim-check."""

import json
import subprocess
from importlib.resources import files

import pytest
import yaml
from conftest import MVSIM, run_mvsim

pytestmark = pytest.mark.slow  # one episode per gate

PAPER = yaml.safe_load((files("mvsim") / "thresholds" / "paper.yaml").read_text())
QUICK = ["record.images=none", "vbfm.calibration=paper"]
GRIPPER = [*QUICK, "stop_after=camera_control"]
SLOW_GRIPPER = [*GRIPPER, "controller/gripper=positional_pid", "sample_hz=10"]
TWO_STATE = [*QUICK, "stop_after=jaw_position", "jaw_position.mode=two_state", "jaw_position.length_measurements=20", "jaw_position.timeout=6"]
FORCE = ["record.images=none", "stop_after=hold", "hold.duration=1"]


def _miscalibrated(tmp_path) -> str:
    """A VBFM line whose slope is 10 % too shallow through the same zero-force gap: the force reads 10 % low."""
    path = tmp_path / "calibration.json"
    k, zero_gap = 0.9 * 2.7778, 0.0013889 / 2.7778
    path.write_text(json.dumps({"slope_N_per_m": -k, "intercept_N": k * zero_gap, "r2": 1.0, "n_points": 10, "jaw_velocity_m_per_s": 2e-5}))
    return f"vbfm.calibration={path}"


# gate -> overrides of a run that breaks it (why, in the comment)
BREAKERS = {
    "completed": [*GRIPPER, "gripper_position.settle_band_px=1e-6", "gripper_position.timeout=0.5"],  # times out
    "gripper_position.settling_time_x_s": SLOW_GRIPPER,  # positional PID at 10 Hz: seconds
    "gripper_position.settling_time_y_s": SLOW_GRIPPER,
    # A soft P law that may stop anywhere within 8 px: it leaves with pixels of error.
    "gripper_position.steady_state_error_x_px": [*GRIPPER, "controller/gripper=p", "controller.gripper.gains.kp=2", "gripper_position.settle_band_px=8"],
    "gripper_position.steady_state_error_y_px": [*GRIPPER, "controller/gripper=p", "controller.gripper.gains.kp=2", "gripper_position.settle_band_px=8"],
    "gripper_position.overshoot_x_px": SLOW_GRIPPER,  # tens of px past the target
    "gripper_position.overshoot_y_px": SLOW_GRIPPER,
    "jaw_position.max_contact_force_uN": TWO_STATE,  # closes past contact
    "jaw_position.length_measurements": TWO_STATE,
    "force_control.force_resolution_uN": [*FORCE, "vbfm.calibration=paper", "vision.gap_method=find_peaks"],  # a whole pixel per step
    "force_control.max_force_error_uN": [*FORCE, "MISCALIBRATED"],
    "force_control.settling_time_s": [*FORCE, "vbfm.calibration=paper", "controller.force.gains.kp=0.05", "controller.force.gains.ki=0", "force_control.timeout=3"],  # far too soft
    "force_control.steady_state_error_pct": [*FORCE, "MISCALIBRATED"],
    "release.detached": [*QUICK, "hold.duration=0.3", "release.timeout=0.1"],  # gives up before the object is free
}


def test_every_gate_has_a_breaking_config():
    assert set(BREAKERS) == set(PAPER)


@pytest.mark.parametrize("gate", sorted(PAPER))
def test_the_gate_fails_on_a_config_that_breaks_it(gate, tmp_path):
    overrides = [_miscalibrated(tmp_path) if o == "MISCALIBRATED" else o for o in BREAKERS[gate]]
    run_dir = tmp_path / "run"
    proc = run_mvsim(*overrides, f"hydra.run.dir={run_dir}")
    assert proc.returncode in (0, 1) and "Traceback" not in proc.stderr, proc.stderr
    thresholds = tmp_path / "gate.yaml"
    thresholds.write_text(yaml.safe_dump({gate: PAPER[gate]}))
    check = subprocess.run([str(MVSIM.with_name("mvsim-check")), str(run_dir), "--thresholds", str(thresholds)], capture_output=True, text=True)
    assert check.returncode == 1, check.stdout + check.stderr
    assert any(line.startswith("FAIL") and gate in line for line in check.stdout.splitlines()), check.stdout
