"""Metric functions against hand-computed signals and python-control's step_info; the VBFM line."""

import json

import control
import numpy as np
import pandas as pd
import pytest

from mvsim.control import metrics as M
from mvsim.vision import vbfm


def _second_order(zeta: float, wn: float, t: np.ndarray) -> np.ndarray:
    _, y = control.step_response(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]), T=t)
    return y


@pytest.mark.parametrize("zeta", [0.3, 0.6, 0.9, 1.5])
def test_settling_time_and_overshoot_agree_with_python_control(zeta):
    t = np.linspace(0.0, 10.0, 4001)
    y = _second_order(zeta, 3.0, t)
    info = control.step_info(y, timepts=t, final_output=1.0, SettlingTimeThreshold=0.02)
    ours = M.settling_time(t, np.abs(y - 1.0) <= 0.02, t[0])
    assert ours == pytest.approx(info["SettlingTime"], abs=t[1] - t[0])
    # The overshoot of the error 1 - y past zero is the response's overshoot past its final value.
    assert M.overshoot(1.0 - y) == pytest.approx(info["Overshoot"] / 100.0, abs=1e-9)


def test_settling_time_by_hand():
    t = np.array([1.0, 1.1, 1.2, 1.3, 1.4, 1.5])
    assert M.settling_time(t, [False, False, True, False, True, True], t[0]) == pytest.approx(0.4)
    assert M.settling_time(t, [True] * 6, t[0]) == 0.0
    assert M.settling_time(t, [True, True, True, True, True, False], t[0]) is None  # never settles
    assert M.settling_time(t, [], t[0]) is None


def test_overshoot_by_hand():
    assert M.overshoot(np.array([10.0, 4.0, -1.5, 0.2, 0.0])) == 1.5
    assert M.overshoot(np.array([-10.0, -4.0, 2.5, -0.2])) == 2.5
    assert M.overshoot(np.array([3.0, 1.0, 0.0])) == 0.0
    assert M.overshoot(np.array([])) == 0.0


def _frame(stage: str, t: np.ndarray, **columns) -> pd.DataFrame:
    return pd.DataFrame({"t": t, "stage": stage, **columns})


def test_gripper_position_metrics_by_hand():
    res = 4.483e-6  # m per px of the initial camera
    t = np.arange(10) * 0.1
    ex = np.array([40.0, 20.0, 5.0, 1.5, -0.8, 0.5, 0.2])
    ey = np.array([-10.0, -3.0, -0.5, 0.2, 0.0, 0.0, 0.0])  # px, image v (down) = -y
    # Camera control after the stage: the gripper stands still, the error that is left shows.
    cx, cy = np.array([0.1, -0.1, 0.3]), np.array([0.0, 0.0, 0.0])
    df = pd.concat([
        _frame("gripper_position", t[:7], **{"true.error_x": ex * res, "true.error_y": -ey * res}),
        _frame("camera_control", t[7:], **{"true.error_x": cx * res, "true.error_y": -cy * res}),
    ])
    m = M.gripper_position(df, res, band_px=1.0)
    assert m["settling_time_x_s"] == pytest.approx(0.4)  # |e| <= 1 px from t = 0.4 s on
    assert m["settling_time_y_s"] == pytest.approx(0.2)
    assert m["steady_state_error_x_px"] == pytest.approx(0.1)  # |mean| over camera control: 0.1, -0.1, 0.3
    assert m["steady_state_error_y_px"] == pytest.approx(0.0)
    assert m["overshoot_x_px"] == pytest.approx(0.8)
    assert m["overshoot_y_px"] == pytest.approx(0.2)
    # An error that grows again after the stage ended unsettles it, and shows as steady-state error.
    drift = df.copy()
    drift.loc[drift["stage"] == "camera_control", "true.error_x"] = 2.0 * res
    m = M.gripper_position(drift, res)
    assert m["settling_time_x_s"] is None and m["steady_state_error_x_px"] == pytest.approx(2.0)
    # Without camera control there is no window to judge the steady state on.
    assert M.gripper_position(df[df["stage"] == "gripper_position"], res)["steady_state_error_x_px"] is None


def test_force_control_metrics_by_hand():
    ref = 65e-6
    t = np.arange(12) * 0.1
    true = ref * np.array([0.0, 0.5, 0.9, 1.03, 1.01, 0.99, 1.005, 1.0, 1.0, 1.004, 1.006, 1.008])
    measured = true[:5] + np.array([0, 1e-6, -2e-6, 0.5e-6, 0])
    df = pd.concat([
        _frame("force_control", t[:5], **{"true.contact_force": true[:5], "measured.force": measured}),
        _frame("hold", t[5:], **{"true.contact_force": true[5:], "measured.force": true[5:]}),
    ])
    m = M.force_control(df, ref, slope=-2.7778, resolution_m_per_px=1.12e-6, method="center_point", band=0.02, window=0.35)
    assert m["max_force_error_uN"] == pytest.approx(2.0)  # over force control only
    assert m["settling_time_s"] == pytest.approx(0.4)  # inside +-2 % from t = 0.4 s, through the hold
    assert m["steady_state_error_pct"] == pytest.approx(abs(np.mean([1.0, 1.004, 1.006, 1.008]) - 1.0) * 100)  # hold, t >= 0.75 s
    # A force that leaves the band during the hold was not settled.
    leaving = df.copy()
    leaving.loc[leaving.index[-1], "true.contact_force"] = 1.05 * ref
    assert M.force_control(leaving, ref, -2.7778, 1.12e-6, "center_point")["settling_time_s"] is None
    # Without a hold there is no window for the steady state.
    assert M.force_control(df[df["stage"] == "force_control"], ref, -2.7778, 1.12e-6, "center_point")["steady_state_error_pct"] is None
    # Overshoot: the true force's largest excursion above the reference (3 % at t = 0.3 s), 0 when it never passes it.
    assert m["overshoot_pct"] == pytest.approx(3.0)
    below = df.assign(**{"true.contact_force": np.minimum(df["true.contact_force"], ref)})
    assert M.force_control(below, ref, -2.7778, 1.12e-6, "center_point")["overshoot_pct"] == 0.0


def test_jaw_position_metrics_by_hand():
    t = np.arange(5) / 30
    df = _frame("jaw_position", t, **{
        "true.contact_force_left": [0, 0, 0, 3e-6, 0], "true.contact_force_right": [0, 0, 0, 0, 1e-6], "true.contact_force": [0, 0, 0, 1.5e-6, 0.5e-6],
        "true.jaw_gap": [900e-6, 700e-6, 560e-6, 503e-6, 501.2e-6], "true.object_length": [500e-6] * 5,
        "measured.object_length": [500e-6] + [np.nan] * 4,
    })
    m = M.jaw_position(df, 1)
    assert m["adjustment_time_s"] == pytest.approx(5 / 30)  # five periods
    assert m["max_contact_force_uN"] == pytest.approx(3.0)
    assert m["object_length_um"] == pytest.approx(500.0)
    assert m["contact_detection_gap_um"] == pytest.approx(0.6)  # each jaw 0.6 um short of the object
    assert m["contact_force_at_detection_uN"] == pytest.approx(0.5)


def test_release_metrics_by_hand():
    t = np.arange(6) * 0.2
    touching = np.array([1, 0, 0, 1, 0, 0], bool)
    bonded = np.array([1, 1, 1, 0, 0, 0], bool)  # samples 1 and 2: held by adhesion alone
    none = np.zeros(6, bool)
    x = np.array([0.0, 0.0, 3e-6, 7e-6, 7e-6, 9e-6])  # from held-apart samples 1 and 2: 3 um, then 5 um; later 2 um free
    y = np.array([0.0, 0.0, 0.0, 3e-6, 3e-6, 3e-6])
    df = _frame("release", t, **{"true.contact_left": touching, "true.contact_right": none, "true.bonded_left": none, "true.bonded_right": bonded,
                                 "true.object_x": x, "true.object_y": y})
    m = M.release(df)
    assert m == {"detached": True, "release_time_s": pytest.approx(0.8), "stuck_to_tip": True, "drag_um": pytest.approx(8.0)}
    df["true.contact_left"] = np.ones(6, bool)
    assert M.release(df)["detached"] is False and M.release(df)["release_time_s"] is None
    assert M.release(df)["stuck_to_tip"] is False and M.release(df)["drag_um"] == 0.0


def test_gap_error_by_hand():
    df = pd.concat([
        _frame("force_control", np.array([0.0, 0.1]), **{"measured.gap": [10e-6, 11e-6], "true.jaw_gap": [9e-6, 10e-6]}),
        _frame("hold", np.array([0.2, 0.3]), **{"measured.gap": [10e-6, 12e-6], "true.jaw_gap": [10e-6, 10e-6]}),
    ])
    m = M.gap_error(df)
    err = np.array([1, 1, 0, 2]) * 1e-6
    assert m["gap_bias_um"] == pytest.approx(err.mean() * 1e6)
    assert m["gap_error_rms_um"] == pytest.approx(np.sqrt(np.mean((err - err.mean()) ** 2)) * 1e6)


def test_a_run_that_recorded_nothing_has_no_metrics():
    empty = pd.DataFrame()
    assert M.gripper_position(empty, 4.483e-6) == {} and M.jaw_position(empty, 0) == {} and M.release(empty) == {}
    assert M.force_control(empty, 65e-6, -2.7, 1e-6, "center_point") == {} and M.hold(empty) == {} and M.gap_error(empty) == {}


# -- VBFM --------------------------------------------------------------------------------------------
def test_fit_recovers_a_known_line_and_its_quality():
    gap = np.linspace(470e-6, 500e-6, 25)
    exact = vbfm.fit(gap, -2.7778 * gap + 0.0013889, jaw_velocity=20e-6)
    assert exact.slope_N_per_m == pytest.approx(-2.7778, rel=1e-9) and exact.intercept_N == pytest.approx(0.0013889, rel=1e-9)
    assert exact.r2 == pytest.approx(1.0) and exact.n_points == 25 and exact.jaw_velocity_m_per_s == 20e-6
    noisy = vbfm.fit(gap, -2.7778 * gap + 0.0013889 + np.random.default_rng(0).normal(0, 2e-6, gap.size))
    assert abs(noisy.slope_N_per_m + 2.7778) < 0.1 and 0.9 < noisy.r2 < 1.0
    with pytest.raises(ValueError):
        vbfm.fit(gap[:2], gap[:2])


def test_force_follows_the_line_and_is_never_negative():
    line = vbfm.Calibration(-2.0, 1e-3, 1.0, 10)
    assert line.force(400e-6) == pytest.approx(-2.0 * 400e-6 + 1e-3)
    assert line.force(600e-6) == 0.0  # an open gap: no squeeze, no force


def test_calibration_file_round_trip(tmp_path):
    line = vbfm.fit(np.linspace(1e-4, 2e-4, 5), np.linspace(3e-4, 1e-4, 5), jaw_velocity=1e-5)
    path = tmp_path / "calibration.json"
    path.write_text(json.dumps(line.summary()))
    loaded = vbfm.load(path)
    assert (loaded.slope_N_per_m, loaded.intercept_N, loaded.r2, loaded.n_points) == (line.slope_N_per_m, line.intercept_N, line.r2, line.n_points)
    assert loaded.source == str(path)
