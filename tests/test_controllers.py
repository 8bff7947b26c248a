import pytest

from mvsim.control.controllers import PI, REGISTRY, ImprovedPID, IncrementalPID, P, PositionalPID, gains_for, make_controller
from mvsim.schema import ControllerStageConfig, GainOverrides, PIDGains


def test_registry_names():
    assert set(REGISTRY) == {"p", "pi", "positional_pid", "improved_pid", "incremental_pid"}


def test_p_clamps_and_exposes_its_component():
    c = P(PIDGains(2.0, 0, 0), 0.1, limit=1.0)
    assert c.update(0.3) == pytest.approx(0.6)
    assert c.components.p == pytest.approx(0.6)
    assert c.update(5.0) == 1.0
    assert c.update(-5.0) == -1.0


def test_positional_pid_components_and_reset():
    c = PositionalPID(PIDGains(1.0, 2.0, 0.5), 0.1, limit=10.0)
    u1 = c.update(1.0)
    assert c.components.i == pytest.approx(2.0 * 0.1)
    assert c.components.d == 0.0
    assert u1 == pytest.approx(1.0 + 0.2)
    c.update(0.5)
    assert c.components.d == pytest.approx(0.5 * (0.5 - 1.0) / 0.1)
    c.reset()
    assert c.integral == 0.0 and c.output == 0.0 and c.previous is None


def test_anti_windup_stops_the_integral_while_saturated():
    c = PositionalPID(PIDGains(1.0, 10.0, 0.0), 0.1, limit=0.5)
    for _ in range(50):
        c.update(2.0)
    assert c.output == 0.5
    # Conditional integration: it stopped growing once the output saturated.
    assert c.integral <= 0.2 + 1e-12  # one sample integrated before the first saturated output
    pi = PI(PIDGains(1.0, 10.0, 3.0), 0.1, limit=0.5)
    assert pi.kd == 0.0


def test_improved_pid_separates_the_integral():
    c = ImprovedPID(PIDGains(1.0, 1.0, 0.0), 0.1, limit=100.0, separation=0.5)
    c.update(2.0)
    assert c.integral == 0.0
    c.update(0.2)
    assert c.integral == pytest.approx(0.02)


def test_incremental_pid_is_a_position_increment_per_period():
    c = IncrementalPID(PIDGains(0.1, 0.8, 0.0), 0.05, limit=100.0)
    u = c.update(1e-3)
    # First sample: ki e / T (no change of error yet).
    assert u == pytest.approx(0.8 * 1e-3 / 0.05)
    u = c.update(0.5e-3)
    assert u == pytest.approx((0.1 * (0.5e-3 - 1e-3) + 0.8 * 0.5e-3) / 0.05)
    c.reset()
    assert c.e1 is None and c.output == 0.0


def _stage(name="p", presets=None, **over):
    return ControllerStageConfig(name=name, presets=presets or {"10": PIDGains(1.0, 2.0, 0.1), "40": PIDGains(4.0, 8.0, 0.1)}, gains=GainOverrides(**over))


def test_gains_interpolate_between_presets_and_extrapolate_per_sample():
    g = gains_for(_stage(), 25.0)
    assert g.kp == pytest.approx(2.5) and g.ki == pytest.approx(5.0)
    low = gains_for(_stage(), 5.0)  # half the lowest preset: same loop gain per sample
    assert low.kp == pytest.approx(0.5) and low.ki == pytest.approx(2.0 * 0.25)
    high = gains_for(_stage(), 80.0)  # continuous-time gains kept
    assert high.kp == pytest.approx(4.0)
    inc = gains_for(_stage("incremental_pid", {"10": PIDGains(0.1, 0.9, 0.0)}), 5.0)
    assert inc.ki == pytest.approx(0.9)


def test_overrides_replace_single_gains():
    g = gains_for(_stage(kp=7.0), 10.0)
    assert (g.kp, g.ki) == (7.0, 2.0)


def test_make_controller_respects_the_output_limit():
    c = make_controller(ControllerStageConfig(name="p", presets={"30": PIDGains(1.0, 0, 0)}, output_limit=0.2), 30.0, limit=1.0)
    assert c.limit == 0.2


def test_make_controller_takes_the_integral_separation_from_the_config_unless_given():
    cfg = ControllerStageConfig(name="improved_pid", presets={"30": PIDGains(1.0, 1.0, 0)}, integral_separation=2e-6)
    assert make_controller(cfg, 30.0, limit=1.0).separation == 2e-6  # the force stage passes none
    assert make_controller(cfg, 30.0, limit=1.0, separation=5e-6).separation == 5e-6
    cfg.integral_separation = None
    assert make_controller(cfg, 30.0, limit=1.0).separation == float("inf")
