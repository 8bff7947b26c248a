"""The medium (issue 27, 1): Stokes drag toward a moving fluid, friction against it, thermal agitation."""

import math

import numpy as np
import pytest

from mvsim.schema import Config, MediumConfig
from mvsim.schema.seeding import component_rng
from mvsim.sim.medium import BOLTZMANN, diffusion_coefficient, stokes_drag
from mvsim.sim.plant import Plant
from mvsim.sim.softobject import pull_off_force
from mvsim.sim.state import Command

WATER = MediumConfig(name="water", viscosity=1.002e-3, temperature=293.15, adhesion_factor=0.1)


def _free(model: str = "static", friction: float = 0.0, diameter: float = 500e-6, **motion) -> Config:
    """The default scenario's object, far from the gripper, in a moving medium."""
    c = Config()
    c.object.substrate_friction = friction
    c.object.diameter = diameter
    c.object.motion.model = model
    for k, v in motion.items():
        setattr(c.object.motion, k, v)
    return c


def _plant(c: Config, medium: MediumConfig = WATER, seed: int = 0) -> Plant:
    return Plant(c.gripper, c.object, 30.0, c.physics.max_step, component_rng(seed, "plant"), medium, component_rng(seed, "medium"))


def _centre(plant: Plant) -> np.ndarray:
    return np.array(plant.truth().object_centre)


def test_stokes_and_stokes_einstein():
    r = 250e-6
    assert stokes_drag(WATER, r) == pytest.approx(6 * math.pi * 1.002e-3 * r)
    assert diffusion_coefficient(WATER, r) == pytest.approx(BOLTZMANN * 293.15 / (6 * math.pi * 1.002e-3 * r))
    assert diffusion_coefficient(WATER, r) == pytest.approx(8.57e-16, rel=1e-2)  # m^2/s: 0.86 nm^2/ms


def test_a_floating_object_drifts_with_the_medium():
    c = _free("drift", velocity=[-3e-5, 1e-5])
    plant = _plant(c)
    start = _centre(plant)
    for _ in range(60):
        plant.step(Command())
    np.testing.assert_allclose(_centre(plant) - start, np.array([-3e-5, 1e-5]) * plant.time, rtol=1e-9, atol=1e-15)


def test_friction_holds_the_paper_object_against_a_slow_flow_and_slows_a_fast_one():
    """The substrate's Coulomb friction against the drag: below friction / gamma the object stays;
    above it, it slides at v - friction / gamma."""
    held = _plant(_free("drift", friction=2e-6, velocity=[1e-3, 0.0]))
    start = _centre(held)
    for _ in range(30):
        held.step(Command())
    assert np.array_equal(_centre(held), start)  # 4.7 nN of drag against 2 uN of friction
    friction = 1e-9
    sliding = _plant(_free("drift", friction=friction, velocity=[1e-3, 0.0]))
    start = _centre(sliding)
    for _ in range(30):
        sliding.step(Command())
    v = (_centre(sliding) - start)[0] / sliding.time
    assert v == pytest.approx(1e-3 - friction / stokes_drag(WATER, 250e-6), rel=1e-6)


def test_a_channel_flow_carries_the_object_at_the_speed_of_its_streamline():
    c = _free("flow", max_velocity=2e-5, channel_centre=-0.2e-3 + 0.5e-3, channel_width=2e-3)  # the object half-way to a wall
    plant = _plant(c)
    start = _centre(plant)
    for _ in range(30):
        plant.step(Command())
    assert (_centre(plant) - start)[0] / plant.time == pytest.approx(2e-5 * (1 - 0.5**2), rel=1e-9)
    assert (_centre(plant) - start)[1] == 0.0


def test_an_oscillating_medium_moves_a_free_object_back_and_forth():
    c = _free("oscillation", amplitude=2e-5, frequency=0.5)
    plant = _plant(c)
    start = _centre(plant)
    xs = []
    for _ in range(60):  # 2 s: one period
        plant.step(Command())
        xs.append((_centre(plant) - start)[0])
    xs = np.array(xs)
    assert xs.max() == pytest.approx(2e-5, rel=0.05) and abs(xs[-1]) < 1e-6  # the displacement A sin(w t)


def test_brownian_motion_diffuses_at_the_stokes_einstein_rate_and_is_seeded():
    """A free 20 um bead in water: the mean squared step per period is 4 D T (two axes) within the
    estimate's spread (1000 steps: 3 %), and one seed gives one path exactly."""
    c = _free("static", thermal=True, diameter=20e-6)
    plant = _plant(c)
    path = [_centre(plant)]
    for _ in range(1000):
        plant.step(Command())
        path.append(_centre(plant))
    steps = np.diff(np.array(path), axis=0)
    msd = float(np.mean(np.sum(steps**2, axis=1)))
    assert msd == pytest.approx(4 * diffusion_coefficient(WATER, 10e-6) / 30.0, rel=0.1)
    again = _plant(c)
    for _ in range(1000):
        again.step(Command())
    assert np.array_equal(_centre(again), path[-1])
    other = _plant(c, seed=1)
    for _ in range(1000):
        other.step(Command())
    assert not np.array_equal(_centre(other), path[-1])


def test_water_takes_the_adhesion_down_by_its_factor():
    c = Config()
    air, water = _plant(c, MediumConfig()), _plant(c, WATER)
    assert air.pull_off["left"] == pytest.approx(pull_off_force(c.object), rel=c.object.adhesion.variation)  # the tip-to-tip spread
    for side in ("left", "right"):
        assert water.pull_off[side] == pytest.approx(0.1 * air.pull_off[side], rel=1e-12)


def test_a_static_medium_leaves_the_plant_as_it_was():
    c = Config()
    a = Plant(c.gripper, c.object, 30.0, c.physics.max_step, component_rng(0, "plant"))
    b = _plant(c, MediumConfig())
    for _ in range(40):
        a.step(Command(vx=1e-3))
        b.step(Command(vx=1e-3))
    assert a.truth() == b.truth()


def test_a_run_written_before_the_medium_existed_reads_as_air(tmp_path):
    """Its .hydra/config.yaml has no medium section: it ran as air does, and loads so."""
    import yaml

    import mvsim

    run = mvsim.run(["task=preview"], out=tmp_path / "run")
    path = run.path / ".hydra" / "config.yaml"
    data = yaml.safe_load(path.read_text())
    del data["medium"]
    path.write_text(yaml.safe_dump(data))
    old = mvsim.load(run.path)
    assert old.status == run.status and old.config.medium == MediumConfig()


@pytest.mark.parametrize("size", ["d300", "d700"])
def test_a_brownian_bead_of_each_size_diffuses_at_its_rate_and_is_grasped(config, size):
    """experiment=brownian's runs up to the jaws' touch (the force loop needs the size's own VBFM
    line, which the runner calibrates): the diffusion recorded before the first touch is the size's
    Stokes-Einstein rate within three of its statistical errors."""
    from mvsim.control import metrics as M
    from mvsim.control.episode import Loop
    from mvsim.control.stages import episode_stages
    from mvsim.data.recorder import Memory, to_frame
    from mvsim.vision import vbfm

    cfg = config("medium=water", "object/motion=brownian", f"+object/size={size}", "object.substrate_friction=0", "object.tip_friction=0.3",
                 "vbfm.calibration=paper", "stop_after=jaw_position")
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, _, reason = loop.run(episode_stages(), cfg.stop_after)
    assert completed, reason
    df = to_frame(loop.recorder.records)
    d = diffusion_coefficient(cfg.medium, cfg.object.diameter / 2)
    m = M.diffusion(df, d)
    assert m["steps"] >= 20
    assert m["diffusion_model_um2_s"] == pytest.approx(d * 1e12)
    assert abs(m["diffusion_measured_um2_s"] / m["diffusion_model_um2_s"] - 1) < 3 / math.sqrt(m["steps"]), m
    # The metric reads the recorded path: the same path stretched by sqrt(10) about its start diffuses ten times as fast.
    stretched = df.copy()
    for col in ("true.object_x", "true.object_y"):
        stretched[col] = df[col].iloc[0] + (df[col] - df[col].iloc[0]) * math.sqrt(10)
    assert M.diffusion(stretched, d)["diffusion_measured_um2_s"] == pytest.approx(10 * m["diffusion_measured_um2_s"], rel=1e-9)
