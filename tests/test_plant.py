import math

import numpy as np
import pytest

from mvsim.runner.validate import linear_squeeze_range
from mvsim.schema import Config, SceneConfig
from mvsim.schema.seeding import component_rng
from mvsim.sim.bodies import penetrations
from mvsim.sim.geometry import aligned_pose, to_world
from mvsim.sim.plant import Plant, snapshot, substeps_per_period
from mvsim.sim.softobject import mass, pull_off_force
from mvsim.sim.state import Command


def aligned_config(stiffness=2.7778, diameter=500e-6, clearance=5e-6) -> Config:
    """The default scenario with the tips already around the object, just clear of it."""
    c = Config()
    c.object.stiffness = stiffness
    c.object.diameter = diameter
    c.gripper.jaw_gap = diameter / 2 + clearance
    pose = aligned_pose(c.gripper, c.object)
    c.gripper.position = [pose.x, pose.y, c.gripper.position[2]]
    return c


def make_plant(c: Config, seed: int = 0, sample_hz: float = 30.0) -> Plant:
    return Plant(c.gripper, c.object, sample_hz, c.physics.max_step, component_rng(seed, "plant"))


def squeeze(plant: Plant, diameter: float, until: float, jaw_velocity: float = 0.05e-3):
    """Close both jaws at a constant velocity until the true compression exceeds ``until`` (m)."""
    samples = []
    for _ in range(2000):
        plant.step(Command(jaw=-jaw_velocity))
        t = plant.truth()
        samples.append(t)
        if diameter - t.object_length > until:
            return samples
    raise AssertionError("the squeeze never reached the target compression")


@pytest.mark.parametrize("stiffness,diameter", [(2.7778, 500e-6), (5.0, 500e-6), (2.7778, 400e-6), (4.0, 600e-6)])
def test_squeeze_is_linear_with_the_configured_stiffness(stiffness, diameter):
    c = aligned_config(stiffness, diameter)
    samples = squeeze(make_plant(c), diameter, 0.8 * linear_squeeze_range(c.object))
    touching = [t for t in samples if all(t.contact)]
    comp = np.array([diameter - t.object_length for t in touching])
    force = np.array([t.force for t in touching])
    sel = comp > 1e-6
    assert sel.sum() >= 8
    slope, intercept = np.polyfit(comp[sel], force[sel], 1)
    pred = slope * comp[sel] + intercept
    r2 = 1 - ((force[sel] - pred) ** 2).sum() / ((force[sel] - force[sel].mean()) ** 2).sum()
    assert slope == pytest.approx(stiffness, rel=0.01)
    assert r2 >= 0.999
    # Both jaws feel the same squeeze, but for what the substrate friction holds.
    left = np.array([t.contact_force[0] for t in touching])
    right = np.array([t.contact_force[1] for t in touching])
    assert np.all(np.abs(left - right) <= c.object.substrate_friction + 0.5e-6)


def test_force_is_zero_before_contact():
    c = aligned_config(clearance=40e-6)
    plant = make_plant(c)
    samples = squeeze(plant, c.object.diameter, 5e-6)
    before = [t for t in samples if not any(t.contact)]
    assert len(before) >= 10
    assert all(t.contact_force == (0.0, 0.0) for t in before)
    assert all(t.object_length == pytest.approx(c.object.diameter, abs=1e-9) for t in before)
    assert any(t.force > 5e-6 for t in samples)


def test_object_stays_put_unless_pushed():
    c = aligned_config(clearance=100e-6)
    plant = make_plant(c)
    start = plant.truth().object_centre
    for _ in range(30):
        plant.step(Command(vx=-1e-3, vy=-0.05e-3))
    moved = plant.truth()
    assert not any(moved.contact)
    assert moved.object_centre == start


def _grasp_then_open(seed: int):
    c = aligned_config()
    plant = make_plant(c, seed)
    for _ in range(120):  # squeeze to ~65 uN with a P law on the true force
        t = plant.truth()
        plant.step(Command(jaw=-min(max(5.0 * (65e-6 - t.force), -0.2e-3), 0.2e-3) if any(t.contact) else -0.1e-3))
    held = plant.truth()
    # Open at the release stage's speed: slow enough for the (numerically heavy) object to follow a tip.
    for _ in range(30):
        t = plant.truth()
        plant.step(Command(jaw=c.release.jaw_velocity if t.pose.jaw_gap < c.object.diameter / 2 + 80e-6 else 0.0))
    return c, plant, held


@pytest.mark.parametrize("seed", [0, 1])
def test_adhesion_keeps_the_object_on_a_tip_until_the_plunger_pushes_it_off(seed):
    c, plant, held = _grasp_then_open(seed)
    assert held.force == pytest.approx(65e-6, abs=1e-6)
    assert held.bonded == (True, True)
    opened = plant.truth()
    assert opened.pose.jaw_gap > c.object.diameter / 2 + 60e-6
    # Exactly one tip kept the object and dragged it along, off the gripper axis: the stronger (seed 1's
    # two pull-offs are 0.015 uN apart, both reached in one step: the weaker still goes first).
    assert sum(opened.bonded) == 1
    side = 0 if opened.bonded[0] else 1
    assert ("left", "right")[side] == max(plant.pull_off, key=plant.pull_off.get)
    axis_y = opened.pose.y
    offset = opened.object_centre[1] - axis_y
    assert (offset > 50e-6) if side == 0 else (offset < -50e-6)
    x_before = opened.object_centre[0]
    for _ in range(30):
        plant.step(Command(plunger=1e-3))
    pushed = plant.truth()
    assert pushed.bonded == (False, False)
    assert pushed.contact == (False, False)
    assert pushed.object_centre[0] - x_before > 100e-6
    for _ in range(40):
        plant.step(Command(plunger=-2e-3))
    retracted = plant.truth()
    assert retracted.pose.plunger == pytest.approx(0.0, abs=1e-9)
    assert retracted.bonded == (False, False)


def test_without_adhesion_the_object_stays_between_the_jaws():
    c = aligned_config()
    c.object.adhesion.work = 0.0
    plant = make_plant(c)
    for _ in range(90):
        t = plant.truth()
        plant.step(Command(jaw=-min(max(5.0 * (65e-6 - t.force), -0.2e-3), 0.2e-3) if any(t.contact) else -0.1e-3))
    for _ in range(30):
        plant.step(Command(jaw=1.5e-3))
    t = plant.truth()
    assert abs(t.object_centre[1] - c.object.position[1]) < 5e-6


def test_pull_off_forces_follow_their_contact_models():
    o = Config().object
    # JKR on a flat tip, R* = R = 250 um, w = 0.02 J/m^2: 1.5 pi R w = 23.6 uN, comparable with the squeeze force.
    assert pull_off_force(o) == pytest.approx(1.5 * math.pi * 250e-6 * 0.02)
    o.adhesion.model = "dmt"
    assert pull_off_force(o) == pytest.approx(2.0 * math.pi * 250e-6 * 0.02)
    # A curved tip and an edge: the contact as small as their radius (in series with the object's).
    o.adhesion.tip_radius = 250e-6
    assert pull_off_force(o) == pytest.approx(2.0 * math.pi * 125e-6 * 0.02)
    assert pull_off_force(o, edge=True) == pytest.approx(2.0 * math.pi * 0.02 / (1 / 250e-6 + 1 / o.adhesion.edge_radius))


def test_the_object_has_its_physical_mass():
    o = Config().object
    assert mass(o) == pytest.approx(1000.0 * math.pi / 6 * (500e-6) ** 3)  # 65 ug of water


def test_velocity_limits_and_lag_are_respected():
    c = aligned_config(clearance=100e-6)
    g = c.gripper
    plant = make_plant(c)
    start = plant.truth().pose
    huge = Command(vx=1.0, vy=-1.0, jaw=-1.0, plunger=1.0)
    plant.step(huge)
    first = plant.truth().velocity
    # After one period the lagged velocity has reached its saturated target.
    assert first.vx == pytest.approx(g.stage.max_velocity, rel=5e-3)
    assert first.vy == pytest.approx(-g.stage.max_velocity, rel=5e-3)
    assert abs(first.jaw) <= g.jaws.max_velocity * (1 + 1e-12)
    for _ in range(5):
        plant.step(huge)
        v = plant.truth().velocity
        assert abs(v.vx) <= g.stage.max_velocity * (1 + 1e-12)
        assert abs(v.vy) <= g.stage.max_velocity * (1 + 1e-12)
        assert abs(v.plunger) <= g.plunger.max_velocity * (1 + 1e-12)
    end = plant.truth()
    elapsed = end.time
    assert end.pose.x - start.x <= g.stage.max_velocity * elapsed
    # The lag costs distance: less than the saturated speed over the whole time.
    assert end.pose.x - start.x < g.stage.max_velocity * elapsed
    assert end.pose.x - start.x > g.stage.max_velocity * (elapsed - 3 * g.stage.time_constant)


def test_one_substep_follows_the_first_order_lag():
    c = Config()
    plant = Plant(c.gripper, c.object, 1000.0, 1e-3, component_rng(0, "plant"))
    assert plant.substeps == 1
    plant.step(Command(vx=1e-3))
    tau = c.gripper.stage.time_constant
    assert plant.truth().velocity.vx == pytest.approx(1e-3 * (1 - math.exp(-1e-3 / tau)))


def test_jaws_stop_at_their_travel_limits():
    c = Config()
    plant = make_plant(c)
    for _ in range(40):
        plant.step(Command(jaw=1e-3))
    assert plant.truth().pose.jaw_gap == pytest.approx(c.gripper.max_jaw_gap)


def test_substeps_are_a_whole_number_per_period():
    for hz in (1, 10, 20, 30, 40, 200, 1000):
        n = substeps_per_period(hz, 1e-3)
        assert n >= 1 and (1 / hz) / n <= 1e-3 + 1e-15
    plant = make_plant(Config(), sample_hz=30.0)
    plant.step(Command())
    assert plant.truth().time == pytest.approx(1 / 30)


def test_rotation_moves_the_tips_with_the_stage():
    c = aligned_config(clearance=100e-6)
    plant = make_plant(c)
    for _ in range(10):
        plant.step(Command(omega=0.1))
    t = plant.truth()
    assert t.pose.angle == pytest.approx(10 / 30 * 0.1, rel=0.02)
    tips = to_world(np.array([[c.gripper.reach, 0.0]]), t.pose.x, t.pose.y, t.pose.angle)[0]
    assert t.tips_centre == pytest.approx(tuple(tips), abs=1e-12)
    scene = snapshot(plant, SceneConfig())
    jaw = scene.get("jaw_left").polygon
    along = jaw[1] - jaw[0]  # the jaw's first edge runs along the gripper axis
    assert math.atan2(along[1], along[0]) == pytest.approx(t.pose.angle, abs=1e-9)


def _rollout(seed: int):
    c = aligned_config()
    plant = make_plant(c, seed)
    out = []
    for k in range(90):
        cmd = Command(vx=1e-4 * math.sin(k / 7), jaw=-0.3e-3 if k < 60 else 1.0e-3)
        plant.step(cmd)
        out.append(plant.truth())
    return out


def test_two_seeded_rollouts_are_identical():
    a, b = _rollout(3), _rollout(3)
    assert a == b


def test_snapshot_shows_the_object_flattened_against_the_jaws():
    c = aligned_config()
    plant = make_plant(c)
    squeeze(plant, c.object.diameter, 10e-6)
    scene = snapshot(plant, SceneConfig())
    t = plant.truth()
    obj = scene.get("object").polygon
    # The outline's extremes across the axis lie on the jaws' inner faces: the faces flatten it.
    for side, sign in (("left", 1.0), ("right", -1.0)):
        jaw = scene.get(f"jaw_{side}").polygon
        face = jaw[:, 1].min() if sign > 0 else jaw[:, 1].max()
        extreme = obj[:, 1].max() if sign > 0 else obj[:, 1].min()
        assert extreme == pytest.approx(face, abs=1e-9)
        # ... over a flat patch: several vertices on the face.
        assert np.sum(np.abs(obj[:, 1] - face) < 1e-9) >= 3
    assert t.object_length == pytest.approx(obj[:, 1].max() - obj[:, 1].min(), abs=1e-9)
    assert t.object_length < c.object.diameter - 9e-6
    assert scene.get("plunger").polygon[:, 0].max() == pytest.approx(t.pose.x + c.gripper.reach - c.gripper.plunger_setback, abs=1e-12)


def test_the_jaws_meet_the_object_at_its_rendered_outline():
    """No penetration at zero force: a jaw pushes only once its face reaches the outline the camera sees.

    The element's collision polygon is flat where a jaw meets it; were that face a chord inside the
    circle, the jaws would sink into the imaged object before any force, and Eq. 6 would read low.
    """
    c = aligned_config(clearance=2e-6)
    plant = make_plant(c)
    radius = c.object.diameter / 2
    for _ in range(400):
        plant.step(Command(jaw=-2e-6))  # 2 um/s: 0.07 um per period at 30 Hz
        t = plant.truth()
        off = t.object_centre[1] - t.pose.y  # object centre off the gripper axis (angle 0)
        clear = min(t.pose.jaw_gap - off - radius, t.pose.jaw_gap + off - radius)  # each jaw face to the outline
        if max(t.contact_force) > 0.2e-6:
            break
        assert clear > -0.1e-6, f"a jaw face is {-clear * 1e6:.3f} um inside the outline at zero force"
    else:
        raise AssertionError("the jaws never pressed on the object")
    assert clear > -0.2e-6  # at the first push


def test_the_squeeze_is_the_material_law_in_balance():
    """Deep and slow: the two jaws' forces balance (but for friction), the relaxed force is k x and the
    elastic force is the contact force less the dashpot's c v (paper Eq. 6 with its Kelvin-Voigt element)."""
    c = aligned_config()
    v = 0.05e-3
    samples = squeeze(make_plant(c), c.object.diameter, 40e-6, jaw_velocity=v)
    deep = samples[-1]
    comp = c.object.diameter - deep.object_length
    left, right = deep.contact_force
    assert abs(left - right) <= c.object.substrate_friction + 1e-12
    k, tau = c.object.stiffness, c.object.relaxation_time
    assert 0.5 * (deep.element_force[0] + deep.element_force[1]) == pytest.approx(k * comp, rel=1e-6)
    # Each contact's dashpot, 2 k tau, at the jaw's closing speed v.
    assert deep.force == pytest.approx(k * comp + 2 * k * tau * v, rel=1e-3)


def test_a_viscoelastic_object_relaxes_under_a_held_squeeze():
    """A standard linear solid: the force jumps with the arm's stiffness, then relaxes to the
    spring's alone with the arm's time constant."""
    c = aligned_config()
    c.object.viscoelastic.stiffness = c.object.stiffness
    c.object.viscoelastic.relaxation_time = 0.5
    c.object.relaxation_time = 0.0
    plant = make_plant(c)
    squeeze(plant, c.object.diameter, 20e-6, jaw_velocity=0.5e-3)
    forces, lengths = [], []
    for _ in range(121):
        plant.step(Command())  # the first period: the jaws' lag runs out
        t = plant.truth()
        forces.append(t.force)
        lengths.append(t.object_length)
    held, comp = np.array(forces[1:]), c.object.diameter - lengths[-1]
    assert np.ptp(lengths[1:]) < 1e-12  # held still
    assert held[0] > 1.5 * c.object.stiffness * comp  # fast: both springs
    assert np.all(np.diff(held) < 0)
    assert held[-1] == pytest.approx(c.object.stiffness * comp, rel=1e-3)  # 4 s = 8 tau later
    excess = held - c.object.stiffness * comp
    assert excess[30] / excess[0] == pytest.approx(math.exp(-1.0 / 0.5), rel=1e-9)  # 30 periods = 1 s


def test_period_mean_and_peak_bracket_the_force_during_a_steady_squeeze():
    c = aligned_config()
    samples = squeeze(make_plant(c), c.object.diameter, 20e-6)
    rising = [(a, b) for a, b in zip(samples, samples[1:]) if all(a.contact) and a.force > 5e-6]
    assert len(rising) >= 5
    for before, after in rising:
        mean = 0.5 * sum(after.contact_force_mean)
        assert before.force < mean < after.force
        # The force rises steadily: its largest value over the period is the one at its end.
        assert after.contact_force_peak == pytest.approx(after.contact_force, rel=1e-6)


_SIDE = {"left": 0, "right": 1}


def test_a_bond_pulls_off_at_its_force_and_lets_go_past_its_cohesive_zone():
    c = aligned_config()
    c.object.substrate_friction = 1e-3  # the object stays put: only the bonds can give
    plant = make_plant(c, sample_hz=1000.0)  # sampled every physics step: the pull-off is not missed
    for _ in range(200):
        plant.step(Command(jaw=-0.05e-3))
    assert plant.truth().bonded == (True, True)
    weaker = min(plant.pull_off, key=plant.pull_off.get)
    pulls, separations, left_alone, first_pull = [], [], None, None
    for _ in range(4000):
        plant.step(Command(jaw=0.02e-3))
        t = plant.truth()
        pulls.append(-t.contact_force[_SIDE[weaker]])
        separations.append(max(t.separation))
        if sum(t.bonded) == 1 and left_alone is None:
            left_alone = "left" if t.bonded[0] else "right"
            first_pull = max(pulls)
            weaker = left_alone  # now the one left
        if not any(t.bonded):
            break
    else:
        raise AssertionError("the bonds never let go")
    # Both tips pull alike (the object between them is in series with both), so the weaker lets go
    # first, at its own pull-off force; the surfaces part at that force over the cohesive zone.
    first = min(plant.pull_off, key=plant.pull_off.get)
    assert left_alone != first
    assert first_pull == pytest.approx(plant.pull_off[first], rel=1e-9)
    assert max(pulls) == pytest.approx(plant.pull_off[left_alone], rel=1e-9)  # then the other, at its own
    opening = [s for s, f in zip(separations, pulls) if s > 0]
    assert opening and max(opening) <= c.object.adhesion.range
    assert max(opening) > 0.5 * c.object.adhesion.range  # seen opening: 20 nm a step


@pytest.mark.parametrize("stop", ["jaw_position", "force_control"])
def test_periods_out_of_reach_are_skipped_and_change_nothing(config, monkeypatch, stop):
    """The episode up to contact and through it, with and without the out-of-reach periods skipped:
    the same truth every period (to rounding), the first contact in the same period, and the skip taken."""
    from mvsim.control.episode import Loop
    from mvsim.control.stages import episode_stages
    from mvsim.data.recorder import Memory
    from mvsim.schema import Stage
    from mvsim.vision import vbfm

    def truths(skip: bool):
        if not skip:
            monkeypatch.setattr(Plant, "_within_reach", lambda self: ("left", "right", "plunger"))
        loop = Loop(config(), vbfm.PAPER, Memory())
        steps = []
        advance = loop.plant._advance_free
        loop.plant._advance_free = lambda: steps.append(loop.plant.time) or advance()
        assert loop.run(episode_stages(), Stage[stop])[0]
        monkeypatch.undo()
        return [r["true"] for r in loop.recorder.records], len(steps)

    fast, skipped = truths(True)
    slow, none = truths(False)
    assert skipped > 20 and none == 0
    assert len(fast) == len(slow)
    first = [next(i for i, t in enumerate(run) if t["contact_left"] or t["contact_right"]) if any(t["contact_left"] or t["contact_right"] for t in run) else None for run in (fast, slow)]
    assert first[0] == first[1]
    for a, b in zip(fast, slow):
        for key in ("tips_x", "tips_y", "error_x", "error_y", "jaw_gap", "plunger", "object_x", "object_y", "object_length", "contact_force", "contact_force_peak"):
            assert a[key] == pytest.approx(b[key], rel=1e-6, abs=1e-12), key


def test_a_closing_jaw_is_stepped_from_the_period_it_can_reach_the_object(monkeypatch):
    """Jaws closing at 0.5 mm/s (17 um a period) from 40 um off the object: the skip stops in time,
    and the squeeze is the one of a plant stepped throughout ."""
    def run(skip: bool):
        if not skip:
            monkeypatch.setattr(Plant, "_within_reach", lambda self: ("left", "right", "plunger"))
        plant = make_plant(aligned_config(clearance=40e-6))
        skipped, advance = [], plant._advance_free
        plant._advance_free = lambda: skipped.append(plant.time) or advance()
        out = []
        for _ in range(6):
            plant.step(Command(jaw=-0.5e-3))
            t = plant.truth()
            out.append((t.pose.jaw_gap, t.contact_force_peak[0], t.contact_force_mean[0], float(t.contact[0])))
        monkeypatch.undo()
        return np.array(out), len(skipped)

    (fast, skipped), (slow, none) = run(True), run(False)
    assert skipped == 2 and none == 0
    assert slow[-1, 2] > 1e-6  # squeezing by the last period
    assert np.allclose(fast, slow, rtol=1e-4, atol=1e-12)


def test_a_jaw_never_passes_into_an_object_the_other_jaw_pushes():
    """The object off the axis by 100 um, both jaws closing at full speed: the first jaw pushes it
    (friction 2 uN) into the second within a period. Every part's overlap with the undeformed disc
    must be carried by the surface (indentation = penetration while touching), never left unsolved."""
    c = aligned_config(clearance=225e-6)
    c.object.position = [c.object.position[0], c.object.position[1] + 100e-6, c.object.position[2]]
    plant = make_plant(c)
    for _ in range(8):  # 8 periods: the jaws travel 400 um each, the squeeze is under way
        plant.step(Command(jaw=-1.5e-3))
        for name, p, *_ in penetrations(plant._shapes, plant._corners, plant._stage_pose, plant._jaw_gap, plant._plunger_pos, plant._centre, plant._radius, ("left", "right", "plunger")):
            contact = plant._contacts[name]
            assert p <= contact.u + 1e-9 or not contact.touching and p <= 0.0, (plant.time, name, p, contact.u)
    assert all(plant.truth().contact)
