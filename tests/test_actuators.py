"""The actuator models of mvsim.sim.actuators: ideal velocity sources and piezo axes."""

import math

import numpy as np
import pytest
from omegaconf import OmegaConf
from test_plant import aligned_config

from mvsim.schema import ActuatorConfig, Config, CreepConfig, GripperConfig, HysteresisConfig, PiezoConfig
from mvsim.schema.seeding import component_rng
from mvsim.sim.actuators import MODELS, SNAP, IdealAxes, MixedAxes, make_axes
from mvsim.sim.piezo import PiezoAxes, PiezoAxis, bouc_wen, piezo_reach
from mvsim.sim.plant import Plant
from mvsim.sim.state import Command


class LagAxes:
    """The ideal model written plainly: saturation, then the first-order lag exact per step, its
    velocity snapped onto the target within ``snap`` of max_velocity (0: never, the exact lag)."""

    def __init__(self, cfgs, dt, snap):
        self.max_velocity = [c.max_velocity for c in cfgs]
        self.alpha = [1.0 if c.time_constant <= 0 else 1.0 - math.exp(-dt / c.time_constant) for c in cfgs]
        self.lag = [0.0 if c.time_constant <= 0 else c.time_constant / dt * a for c, a in zip(cfgs, self.alpha)]
        self.velocity = [0.0] * len(cfgs)
        self.target = [0.0] * len(cfgs)
        self.snap = snap

    def command(self, values):
        self.target = [min(max(v, -m), m) for v, m in zip(values, self.max_velocity)]

    def update(self):
        v, t = self.velocity, self.target
        mean = [ti + (vi - ti) * lag for vi, ti, lag in zip(v, t, self.lag)]
        for i, a in enumerate(self.alpha):
            nv = v[i] + a * (t[i] - v[i])
            v[i] = t[i] if abs(t[i] - nv) <= self.snap * self.max_velocity[i] else nv
        return mean

    def at_rest(self):
        return not any(self.velocity) and not any(self.target)

    def peek(self):
        v, t = self.velocity, self.target
        return [ti + (vi - ti) * lag for vi, ti, lag in zip(v, t, self.lag)]


def _gripper_axes(g: GripperConfig):
    return [g.stage, g.stage, g.rotation, g.jaws, g.plunger]


def _commands(rng, n=400, hold=30):
    """Piecewise-constant commands for five axes, some beyond the limits, some zero for a while."""
    out = []
    for k in range(n):
        if k % hold == 0:
            cmd = tuple(rng.uniform(-8e-3, 8e-3, 5) * (rng.random(5) < 0.7))
        out.append(cmd)
    return out


def linear(**overrides) -> PiezoConfig:
    """A piezo axis without hysteresis and creep: its dynamics alone."""
    return PiezoConfig(hysteresis=HysteresisConfig(alpha=0.0), creep=CreepConfig(factor=0.0), **overrides)


def run(axis: PiezoAxis, velocity: float, steps: int) -> np.ndarray:
    """Command ``velocity`` for ``steps`` steps; the positions after each, m."""
    axis.command(velocity)
    out = np.empty(steps)
    for k in range(steps):
        axis.update()
        out[k] = axis.position
    return out


def step_input(cfg: PiezoConfig, dt: float, height: float, steps: int) -> np.ndarray:
    """The drive raised by ``height`` within the first step, then held; positions after each step."""
    axis = PiezoAxis(cfg, math.inf, dt)
    first = run(axis, height / dt, 1)
    return np.concatenate([first, run(axis, 0.0, steps - 1)])


# -- ideal --------------------------------------------------------------------------------------
def test_the_ideal_model_is_the_exact_lag_but_for_its_snap():
    """Against the lag that never snaps: each axis' position within SNAP x max_velocity x time_constant
    (what the skipped tail can move), its velocity within SNAP x max_velocity; the snap itself happens."""
    g = Config().gripper
    g.jaws.time_constant = 0.0  # one axis without lag
    cfgs = _gripper_axes(g)
    for dt in (2e-4, 1e-3 / 3):
        new, exact = IdealAxes(cfgs, dt), LagAxes(cfgs, dt, snap=0.0)
        x_new, x_exact = np.zeros(5), np.zeros(5)
        bound = np.array([SNAP * c.max_velocity * c.time_constant for c in cfgs]) + 1e-18
        snapped = False
        # Short holds, and long ones in which each lag settles and snaps onto its target.
        for cmd in _commands(np.random.default_rng(1)) + _commands(np.random.default_rng(2), n=6000, hold=1000):
            new.command(cmd)
            exact.command(cmd)
            assert np.all(np.abs(np.array(new.peek()) - exact.peek()) <= SNAP * np.array(new.max_velocity))
            x_new += np.array(new.update()) * dt
            x_exact += np.array(exact.update()) * dt
            assert np.all(np.abs(x_new - x_exact) <= bound * (1 + len(cfgs)))
            assert np.all(np.abs(np.array(new.velocity) - exact.velocity) <= SNAP * np.array(new.max_velocity))
            assert new.at_rest() == (not any(new.velocity) and not any(new.target))
            snapped |= new.settled() and new.velocity != exact.velocity
        assert snapped


def test_advancing_many_steps_at_once_is_stepping_them_one_by_one():
    g = Config().gripper
    cfgs = _gripper_axes(g)
    rng = np.random.default_rng(3)
    for n in (1, 7, 167):
        once, stepped = IdealAxes(cfgs, 2e-4), IdealAxes(cfgs, 2e-4)
        for cmd in _commands(rng, n=40, hold=4):
            once.command(cmd)
            stepped.command(cmd)
            mean = np.array(once.advance(n))
            by_steps = np.mean([list(stepped.update()) for _ in range(n)], axis=0)  # update() reuses its list
            tail = np.array([SNAP * c.max_velocity * c.time_constant for c in cfgs]) / (n * 2e-4)
            assert np.all(np.abs(mean - by_steps) <= 1e-12 * np.abs(by_steps) + tail + 1e-18)
            assert np.all(np.abs(np.array(once.velocity) - stepped.velocity) <= SNAP * np.array(once.max_velocity))
            once.velocity = list(stepped.velocity)  # each hold from the same start


def test_all_ideal_axes_are_one_ideal_bank_and_a_mixed_bank_keeps_each_model_exact():
    g = Config().gripper
    assert type(make_axes(_gripper_axes(g), 2e-4)) is IdealAxes
    g.jaws.model = "piezo"
    mixed = make_axes(_gripper_axes(g), 2e-4)
    assert isinstance(mixed, MixedAxes)
    ideal = LagAxes([g.stage, g.stage, g.rotation, g.plunger], 2e-4, SNAP)
    jaw = PiezoAxis(g.jaws.piezo, g.jaws.max_velocity, 2e-4)
    for cmd in _commands(np.random.default_rng(2), n=200):
        mixed.command(cmd)
        ideal.command(cmd[:3] + cmd[4:])
        jaw.command(cmd[3])
        mean = mixed.update()
        assert mean[:3] + mean[4:] == ideal.update()
        assert mean[3] == jaw.update()
        assert mixed.velocity[3] == jaw.velocity and mixed.target[3] == jaw.target


def test_models_are_chosen_by_name():
    assert set(MODELS) == {"ideal", "piezo"}
    c = ActuatorConfig(model="nothing")
    with pytest.raises(ValueError, match="nothing"):
        make_axes([c], 1e-4)


# -- piezo: dynamics ----------------------------------------------------------------------------
@pytest.mark.parametrize("fn,zeta", [(800.0, 0.1), (150.0, 0.05), (300.0, 0.4)])
def test_step_response_overshoot_and_ringing_match_fn_and_zeta(fn, zeta):
    dt = 1e-6
    x = step_input(linear(natural_frequency=fn, damping_ratio=zeta), dt, 10e-6, int(12 / (fn * zeta * 2 * math.pi) / dt))
    final = x[-1]
    assert final == pytest.approx(10e-6, rel=1e-4)
    overshoot = x.max() / final - 1
    assert overshoot == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=0.01)
    # Ringing: the crossings of the final value, half a damped period apart.
    crossings = np.flatnonzero(np.diff(np.sign(x - final)) != 0) * dt
    half_periods = np.diff(crossings[:6])
    fd = 1 / (2 * half_periods.mean())
    assert fd == pytest.approx(fn * math.sqrt(1 - zeta**2), rel=0.01)


def test_the_discrete_dynamics_are_exact_at_a_coarse_step():
    """At wn dt ~ 1 (800 Hz, 0.2 ms) the positions are the continuous system's, for the drive's ramp over one step."""
    fn, zeta, dt = 800.0, 0.1, 2e-4
    wn = 2 * math.pi * fn
    wd = wn * math.sqrt(1 - zeta**2)

    def ramp(t):  # response to a unit ramp input, x'' = wn^2 (t - x) - 2 zeta wn x'
        t = np.maximum(t, 0.0)
        return t - 2 * zeta / wn + np.exp(-zeta * wn * t) * (2 * zeta / wn * np.cos(wd * t) + (2 * zeta**2 - 1) / wd * np.sin(wd * t))

    x = step_input(linear(natural_frequency=fn, damping_ratio=zeta), dt, 1e-6, 60)
    t = dt * np.arange(1, 61)
    expected = 1e-6 / dt * (ramp(t) - ramp(t - dt))
    assert np.max(np.abs(x - expected)) < 1e-12 * 1e-6


def test_halving_the_step_changes_the_response_by_less_than_one_percent():
    """The whole model (hysteresis, creep, resonance) under a 30 Hz velocity command sequence."""
    rng = np.random.default_rng(4)
    commands = rng.uniform(-1.5e-3, 1.5e-3, 45)
    period = 1 / 30
    runs = []
    for n in (167, 334):  # 2e-4 s and half of it
        axis = PiezoAxis(PiezoConfig(), 1.5e-3, period / n)
        x = []
        for v in commands:
            axis.command(v)
            for _ in range(n):
                axis.update()
            x.append(axis.position)
        runs.append(np.array(x))
    span = np.ptp(runs[1])
    assert span > 50e-6
    # Far below 1 %: only the curvature of h and creep within a step is not followed (a
    # zero-order hold of the drive would lag by dt / 2 and miss by 1e-3 here).
    assert np.max(np.abs(runs[0] - runs[1])) < 1e-5 * span


# -- piezo: hysteresis --------------------------------------------------------------------------
def _reference_loop_width(alpha, beta, gamma, d, amplitude, n=20000):
    """The width at u = 0 of the periodic Bouc-Wen loop over +-amplitude, by RK4 in the drive (independent of the code)."""

    def integrate(h, a, b):
        us = np.linspace(a, b, n)
        du, s = us[1] - us[0], 1.0 if b > a else -1.0

        def dh(h):
            return alpha * d - beta * s * h - gamma * abs(h)

        for _ in us[1:]:
            k1 = dh(h)
            k2 = dh(h + du / 2 * k1)
            k3 = dh(h + du / 2 * k2)
            k4 = dh(h + du * k3)
            h += du / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return h

    h = integrate(0.0, 0.0, amplitude)
    for _ in range(4):  # to the periodic loop
        h = integrate(integrate(h, amplitude, -amplitude), -amplitude, amplitude)
    # By symmetry the loop's bottom is at -h(top); up from there to u = 0:
    up = integrate(-h, -amplitude, 0.0)
    return 2 * up  # x_down(0) - x_up(0) = (-h_down(0)) - (-h_up(0)), h_down(0) = -h_up(0)


def _triangle(axis, amplitude, frequency, dt, cycles=3):
    """Drive the axis through a triangle of +-amplitude at ``frequency``; (u, x) after each step."""
    v = 4 * amplitude * frequency
    n = round(amplitude / (v * dt))
    us, xs = [], []
    for direction, steps in [(1, n)] + [(-1, 2 * n), (1, 2 * n)] * cycles:
        axis.command(direction * v)
        for _ in range(steps):
            axis.update()
            us.append(axis.drive)
            xs.append(axis.position)
    return np.array(us), np.array(xs), n


def _width_at_zero(us, xs, n):
    """Descending minus ascending x where the last cycle's drive crosses 0."""
    down = xs[-3 * n - 1]  # the drive is 0 half way down
    up = xs[-n - 1]  # ... and half way up
    assert abs(us[-3 * n - 1]) < 1e-12 and abs(us[-n - 1]) < 1e-12
    return down - up


@pytest.mark.parametrize("alpha,beta,gamma", [(0.4, 2250.0, 2250.0), (0.3, 4000.0, 1000.0), (0.2, 1e4, -5e3)])
def test_a_slow_triangle_gives_the_bouc_wen_loop_width_whatever_its_rate(alpha, beta, gamma):
    cfg = PiezoConfig(hysteresis=HysteresisConfig(alpha, beta, gamma), creep=CreepConfig(factor=0.0))
    amplitude, dt = 200e-6, 2e-4
    expected = _reference_loop_width(alpha, beta, gamma, cfg.gain, amplitude)
    assert expected > 0.02 * 2 * amplitude
    widths = []
    for frequency in (2.0, 0.5):
        us, xs, n = _triangle(PiezoAxis(cfg, 1.0, dt), amplitude, frequency, dt)
        widths.append(_width_at_zero(us, xs, n))
    assert widths[0] == pytest.approx(expected, rel=0.01)
    assert widths[1] == pytest.approx(expected, rel=0.01)


def test_the_default_jaw_loop_is_16_percent_of_its_output_over_the_stroke_and_3_percent_over_a_tenth():
    cfg = PiezoConfig(creep=CreepConfig(factor=0.0))
    dt = 2e-4
    for amplitude, share in ((cfg.stroke, 0.16), (cfg.stroke / 10, 0.029)):
        us, xs, n = _triangle(PiezoAxis(cfg, 1.0, dt), amplitude, 1.0, dt)
        last = xs[-4 * n:]
        assert _width_at_zero(us, xs, n) / np.ptp(last) == pytest.approx(share, abs=0.005)


def test_the_ideal_axis_has_no_hysteresis():
    """Its loop is its lag's, 2 v tau wide, and vanishes with the drive's rate."""
    cfg = ActuatorConfig(1.0, 2e-3)
    dt, amplitude = 2e-4, 200e-6
    for frequency in (2.0, 0.5):
        axes = IdealAxes([cfg], dt)
        v = 4 * amplitude * frequency
        n = round(amplitude / (v * dt))
        x, down, up = 0.0, None, None
        for direction, steps in [(1, n)] + [(-1, 2 * n), (1, 2 * n)] * 3:
            axes.command([direction * v])
            for k in range(steps):
                x += axes.update()[0] * dt
                if k == n - 1:
                    down, up = (x, up) if direction < 0 else (down, x)
        assert down - up == pytest.approx(2 * v * cfg.time_constant, rel=0.02)


def test_bouc_wen_steps_are_exact_whatever_their_size():
    """Rate-independent: one big step of the drive gives the h that many small ones do."""
    for h0 in (-60e-6, -5e-6, 0.0, 30e-6):
        for du in (-150e-6, -10e-6, 40e-6, 150e-6):
            for beta, gamma in ((2250.0, 2250.0), (4000.0, 1000.0), (1e4, -5e3)):
                one = bouc_wen(h0, du, 0.4, beta, gamma)
                many = h0
                for _ in range(1000):
                    many = bouc_wen(many, du / 1000, 0.4, beta, gamma)
                assert one == pytest.approx(many, rel=1e-9, abs=1e-15)


# -- piezo: creep -------------------------------------------------------------------------------
def test_after_a_step_the_displacement_creeps_by_the_configured_amount():
    cfg = PiezoConfig(hysteresis=HysteresisConfig(alpha=0.0))
    dt, height = 1e-3, 100e-6
    axis = PiezoAxis(cfg, 1.0, dt)
    run(axis, height / dt, 1)
    x = run(axis, 0.0, 30000)  # 30 s
    t = dt * np.arange(2, 30002)
    creep = cfg.creep
    # Each element's response to the drive's rise over the first step (a ramp of dt), then its hold.
    rise = sum(1 - tau / dt * np.expm1(dt / tau) * np.exp(-t / tau) for tau in creep.time_constants)
    rate = sum(np.expm1(dt / tau) / dt * np.exp(-t / tau) for tau in creep.time_constants)
    q = cfg.gain * height * (1 + creep.factor * rise)
    # The resonance follows the creeping q 2 zeta / wn behind (its ringing gone after 50 ms).
    lag = 2 * cfg.damping_ratio / (2 * math.pi * cfg.natural_frequency)
    expected = q - lag * cfg.gain * height * creep.factor * rate
    settled = t > 0.05
    assert np.max(np.abs(x[settled] - expected[settled])) < 1e-4 * creep.factor * height
    assert np.all(np.diff(x[settled]) > 0)  # it keeps growing
    # PI's logarithmic law: factor per time decade after 0.1 s (here 3.7 % by 30 s).
    for t1 in (1.0, 10.0, 30.0):
        grown = (x[t.searchsorted(t1)] - x[t.searchsorted(0.1)]) / height
        assert grown == pytest.approx(creep.factor * math.log10(t1 / 0.1), rel=0.1)


def test_without_creep_a_step_settles_and_then_the_axis_is_at_rest():
    axis = PiezoAxis(linear(), 1.0, 2e-4)
    run(axis, 0.05, 1)
    axis.command(0.0)
    steps = 0
    while not axis.at_rest():
        axis.update()
        steps += 1
        assert steps < 20000
    # Rings for tens of ms at 800 Hz, zeta 0.1 (its amplitude falls 1e10-fold in ~45 ms).
    assert steps * 2e-4 > 0.03
    assert axis.velocity == 0.0
    assert axis.position == pytest.approx(10e-6, rel=1e-9)
    assert axis.update() == 0.0 and axis.at_rest()


def test_a_creeping_or_ringing_axis_is_neither_at_rest_nor_settled():
    axes = PiezoAxes([ActuatorConfig(1.5e-3, 2e-3, model="piezo")], 2e-4)
    axes.command([1e-3])
    for _ in range(5000):  # 1 s at a constant command
        axes.update()
        assert not axes.settled() and not axes.at_rest()
    axes.command([0.0])
    for _ in range(5000):  # ringing, then creeping
        axes.update()
        assert not axes.settled() and not axes.at_rest()


# -- piezo: exact mean velocities ---------------------------------------------------------------
def test_mean_velocities_integrate_to_the_displacement_and_peek_predicts_the_next_step():
    cfg = PiezoConfig(stroke=100e-6)
    dt = 1e-3 / 6
    axis = PiezoAxis(cfg, 1.5e-3, dt)
    integral = 0.0
    rng = np.random.default_rng(5)
    for k in range(600):
        if k % 20 == 0:
            axis.command(rng.uniform(-3e-3, 3e-3))  # beyond the velocity limit, into the stroke's ends
        ahead = axis.peek()
        assert axis.peek() == ahead  # peeking changes nothing
        mean = axis.update()
        assert mean == ahead
        integral += mean * dt
        assert integral == pytest.approx(axis.position, rel=1e-12, abs=1e-18)
        assert abs(axis.drive) <= cfg.stroke
        assert abs(axis.target) <= 1.5e-3


def test_the_reach_at_full_stroke_is_at_least_the_stroke_less_the_saturated_hysteresis():
    cfg = PiezoConfig(creep=CreepConfig(factor=0.0))
    h = cfg.hysteresis
    saturated = h.alpha * cfg.gain / (h.beta + h.gamma)
    axis = PiezoAxis(cfg, 1.5e-3, 1e-3)
    run(axis, -1.5e-3, 1000)  # 1.5 mm of drive, well past the stroke
    x = run(axis, 0.0, 200)
    assert axis.drive == -cfg.stroke
    # From the virgin state h has not saturated yet ...
    virgin = cfg.gain * cfg.stroke - saturated * -math.expm1(-(h.beta + h.gamma) * cfg.stroke)
    assert -x[-1] == pytest.approx(virgin, rel=1e-9)
    # ... and after full-stroke cycles it nearly has: the bound validation relies on.
    for _ in range(3):
        run(axis, 1.5e-3, 1000)
        x = run(axis, -1.5e-3, 1000)
    x = run(axis, 0.0, 200)
    assert piezo_reach(cfg) <= -x[-1] < piezo_reach(cfg) + 0.1 * saturated
    assert piezo_reach(cfg) == pytest.approx(cfg.gain * cfg.stroke - saturated)


# -- the plant with piezo jaws ------------------------------------------------------------------
def test_a_plant_with_piezo_jaws_closes_on_a_command_and_rings():
    c = aligned_config(clearance=100e-6)
    c.gripper.jaws.model = "piezo"
    c.gripper.jaws.piezo.creep.factor = 0.0  # the ringing about a still rest position
    hz = 10000.0  # one 0.1 ms physics step per period, to see the ringing
    plant = Plant(c.gripper, c.object, hz, 1e-4, component_rng(0, "plant"))
    assert plant.substeps == 1
    ref = PiezoAxis(c.gripper.jaws.piezo, c.gripper.jaws.max_velocity, plant.dt)
    start = plant.pose().jaw_gap
    gaps = []
    for k in range(600):
        v = -1e-3 if k < 100 else 0.0  # close for 10 ms, then stop
        plant.step(Command(jaw=v))
        ref.command(v)
        ref.update()
        gap = plant.pose().jaw_gap
        gaps.append(gap)
        # The plant integrates the axis' mean velocities: the jaw is where the piezo model says.
        assert gap - start == pytest.approx(ref.position, rel=1e-9, abs=1e-15)
        assert plant._coasting is None  # a moving piezo never takes the coasting path
    gaps = np.array(gaps)
    p = c.gripper.jaws.piezo
    # Fresh from its virgin state the hysteresis takes about alpha of the 10 um of drive.
    assert start - gaps[-1] == pytest.approx((1 - p.hysteresis.alpha) * 10e-6, rel=0.05)
    assert not any(plant.truth().contact)
    # After the stop the jaw rings about where it comes to rest, at the damped natural frequency.
    tail = gaps[100:] - gaps[-1]
    assert np.abs(tail).max() > 50e-9
    i = np.flatnonzero(np.diff(np.sign(tail)) != 0)[:7]
    crossings = (i + tail[i] / (tail[i] - tail[i + 1])) / hz  # interpolated
    fd = 1 / (2 * np.diff(crossings).mean())
    assert fd == pytest.approx(p.natural_frequency * math.sqrt(1 - p.damping_ratio**2), rel=0.02)


def test_the_piezo_plant_squeezes_the_object():
    c = aligned_config(clearance=5e-6)
    c.gripper.jaws.model = c.gripper.stage.model = "piezo"
    plant = Plant(c.gripper, c.object, 30.0, c.physics.max_step, component_rng(0, "plant"))
    for _ in range(30):
        plant.step(Command(jaw=-50e-6))
    t = plant.truth()
    assert all(t.contact) and t.force > 5e-6


# -- config -------------------------------------------------------------------------------------
def test_the_actuator_presets_select_the_models(config):
    ideal, piezo = config(), config("actuator=piezo")
    assert ideal.gripper == Config().gripper
    g = piezo.gripper
    assert (g.stage.model, g.rotation.model, g.jaws.model, g.plunger.model) == ("piezo", "ideal", "piezo", "ideal")
    # The preset spells out the schema's defaults, so the two cannot drift apart.
    assert g.stage.piezo == Config().gripper.stage.piezo
    assert g.jaws.piezo == Config().gripper.jaws.piezo
    assert config("actuator=piezo", "gripper.jaws.piezo.natural_frequency=500").gripper.jaws.piezo.natural_frequency == 500


def test_the_piezo_force_preset_is_an_improved_pid_with_its_integral_separated(config):
    c = config("actuator=piezo", "controller/force=improved_pid_piezo")
    f = c.controller.force
    assert f.name == "improved_pid" and f.integral_separation == pytest.approx(2e-6)
    assert sorted(f.presets, key=float) == ["10", "20", "30", "40"]
    # The 30 Hz loop gain per sample at every rate: kp ~ hz, ki ~ hz^2.
    for hz, g in f.presets.items():
        r = float(hz) / 30
        assert g.kp == pytest.approx(f.presets["30"].kp * r, rel=0.01)
        assert g.ki == pytest.approx(f.presets["30"].ki * r * r, rel=0.01)


def test_the_schema_documents_every_piezo_key_in_si():
    node = OmegaConf.structured(PiezoConfig)
    assert set(node.keys()) == {"stroke", "gain", "natural_frequency", "damping_ratio", "hysteresis", "creep"}
    assert set(node.hysteresis.keys()) == {"alpha", "beta", "gamma"}
    assert set(node.creep.keys()) == {"factor", "time_constants"}
