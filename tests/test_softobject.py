"""The massless object's step: the incremental equilibrium with friction, the material law, adhesion."""

import math

import numpy as np
import pytest

from mvsim.schema import ObjectConfig
from mvsim.sim.equilibrium import Equilibrium, displacement, held_displacement
from mvsim.sim.softobject import Contact, ContactLaw, breaks, settle


def net_force(terms, d):
    fx, fy, *_ = Equilibrium(terms, 0.0).force(*d)
    return fx, fy


def test_below_friction_the_object_stays():
    terms = [(1.0, 0.0, 1.0, 2.0, 0.0, 0.0)]  # 2 uN of push against 3 uN of friction
    assert displacement(terms, 3.0) == (0.0, 0.0)


def test_pushed_past_friction_it_slides_until_the_net_force_is_the_friction():
    terms = [(5.0, 0.0, 1.0, 2.0, 0.0, 0.0)]  # 10 uN along +y
    d = displacement(terms, 3.0)
    assert d[0] == pytest.approx(0.0, abs=1e-15)
    assert d[1] == pytest.approx(3.5)  # (10 - 3) / 2
    assert math.hypot(*net_force(terms, d)) == pytest.approx(3.0, rel=1e-12)


def test_two_contacts_at_an_angle_slide_the_object_along_their_net_force():
    # A jaw pushing along +y and the plunger along +x, stiffnesses unequal: a 2-D solve.
    terms = [(4.0, 0.0, 1.0, 5.0, 0.0, 0.0), (3.0, 1.0, 0.0, 1.0, 0.0, 0.0)]
    d = displacement(terms, 2.0)
    fx, fy = net_force(terms, d)
    assert math.hypot(fx, fy) == pytest.approx(2.0, rel=1e-9)
    # Kinetic friction opposes the motion: the net contact force points along the displacement.
    assert math.atan2(fy, fx) == pytest.approx(math.atan2(d[1], d[0]), abs=1e-9)


def test_a_bond_pulls_the_object_to_its_part_until_friction_holds():
    # Tension 10 uN (a bond holding up to 20) pulls the object towards the part (-y).
    terms = [(-5.0, 0.0, 1.0, 2.0, 0.0, 20.0)]
    d = displacement(terms, 3.0)
    assert d[1] == pytest.approx(-3.5)
    assert math.hypot(*net_force(terms, d)) == pytest.approx(3.0, rel=1e-12)


def test_a_stretched_bond_breaks_past_its_cohesive_zone_only():
    K, H, rng = 2.0, 10.0, 0.1
    assert not breaks(-4.9, K, 0.0, H, rng)  # 9.8 uN: holds, touching
    assert not breaks(-5.04, K, 0.0, H, rng)  # opened 0.04 um at F0
    assert breaks(-5.2, K, 0.0, H, rng)  # opened 0.2 um > range


@pytest.mark.parametrize("h", [1e-3, 0.1, 3.0])  # ms
def test_the_maxwell_arm_is_exact_for_a_steady_indentation_rate(h):
    """dq/dt = k1 du/dt - q / tau with du/dt = r: q(t) = k1 r tau (1 - exp(-t / tau)), at any step."""
    obj = ObjectConfig()
    obj.relaxation_time = 0.0
    obj.viscoelastic.stiffness, obj.viscoelastic.relaxation_time = 3.0, 0.02  # N/m, s
    law = ContactLaw.of(obj, 1e-6, 1e-3)
    step = law.step(h)
    c = Contact(0.0, 0.0)
    rate, t = 0.5, 0.0  # um/ms
    for _ in range(int(round(30.0 / h))):
        t += h
        settle(c, step, rate * t, (0.0, 1.0), 0.1)
    k1, tau = law.arm_stiffness, law.arm_time
    assert c.q == pytest.approx(k1 * rate * tau * (1 - math.exp(-t / tau)), rel=1e-9)
    assert c.force == pytest.approx(law.stiffness * rate * t + c.q, rel=1e-12)


def test_kelvin_voigt_force_is_spring_plus_dashpot_at_the_step_mean_rate():
    obj = ObjectConfig()
    law = ContactLaw.of(obj, 1e-6, 1e-3)
    step = law.step(0.5)
    c = Contact(0.0, 0.0)
    settle(c, step, 1.0, (0.0, 1.0), 0.1)
    settle(c, step, 1.5, (0.0, 1.0), 0.1)
    assert c.force == pytest.approx(law.stiffness * 1.5 + law.damping * 0.5 / 0.5)
    assert c.elastic == pytest.approx(law.stiffness * 1.5)


def test_a_free_surface_recovers_and_adhesion_forms_on_touch():
    obj = ObjectConfig()
    law = ContactLaw.of(obj, 1e-6, 1e-3)
    c = Contact(20.0, 0.1)
    step = law.step(0.1)
    settle(c, step, 2.0, (0.0, 1.0), 0.1)
    assert c.touching and c.bonded and c.force > 0
    recovered = []
    for _ in range(50):
        settle(c, step, -1e30, (0.0, 1.0), 0.1)  # the part gone: the bond breaks, the surface recovers
        recovered.append(c.u)
    assert not c.bonded and c.force == 0.0
    assert np.all(np.diff(recovered) < 0) and recovered[-1] < 1e-3 * 2.0


def test_the_step_solve_finds_the_minimum_in_hard_cases():
    """Random contacts (1-3, any normals, stiff and soft, bonded plateaus, friction 0-5 uN): the
    displacement balances the net force against friction and no nearby point does better. Newton
    alone missed some (a knee with only the friction's curvature across it); the exact active-set
    solve takes those."""
    rng = np.random.default_rng(1)
    for _ in range(1000):
        terms = []
        for i in range(int(rng.integers(1, 4))):
            a = rng.uniform(0, 2 * np.pi) if rng.random() < 0.5 else (0, np.pi, np.pi / 2)[i % 3] + rng.normal(0, 0.4)
            H = float(rng.uniform(0, 30)) if rng.random() < 0.5 else 0.0
            terms.append((rng.normal(0, 5), math.cos(a), math.sin(a), 10 ** rng.uniform(0, 4), rng.normal(0, 20), H))
        eq = Equilibrium(terms, 0.0 if rng.random() < 0.2 else rng.uniform(0, 5))
        try:
            d = eq.solve()
        except FloatingPointError:
            continue  # nothing resists the net force: refused, not answered wrong
        fx, fy, *_ = eq.force(0.0, 0.0)
        assert eq.residual(*d) <= 1e-6 * max(1.0, math.hypot(fx, fy))
        e = eq.objective(*d)
        for s in (1e-3, 1e-1, 1.0, 10.0):
            for t in np.linspace(0, 2 * np.pi, 12, endpoint=False):
                assert eq.objective(d[0] + s * math.cos(t), d[1] + s * math.sin(t)) >= e - 1e-9 * max(1.0, abs(e))


# -- the jaws' faces' friction (issue 27: what holds a grasped object against a pull along them) ----------
SQUEEZE = [(2.0, 0.0, 1.0, 3.0, 0.0, 0.0), (2.0, 0.0, -1.0, 3.0, 0.0, 0.0)]  # both jaws 2 um in, faces along x


def test_without_face_friction_the_held_step_is_the_free_one():
    drag = (0.01, 0.5, 0.0)
    assert held_displacement(SQUEEZE, 0.0, drag, (1.0, 0.0), 0.0, 0.0) == displacement(SQUEEZE, 0.0, drag)


def test_a_pull_along_the_faces_below_their_friction_leaves_the_object_stuck():
    # 0.5 uN along x against a grip of 0.3 x 12 uN: stuck, and across the faces it stays balanced.
    d = held_displacement(SQUEEZE, 0.0, (0.01, 0.5, 0.0), (1.0, 0.0), 0.0, 3.6)
    assert d[0] == pytest.approx(0.0, abs=1e-12) and d[1] == pytest.approx(0.0, abs=1e-9)
    assert displacement(SQUEEZE, 0.0, (0.01, 0.5, 0.0))[0] == pytest.approx(50.0)  # frictionless: it slides out


def test_a_pull_past_the_faces_friction_slides_the_object_against_it():
    # 5 uN along x against a 3.6 uN grip, the fluid's resistance c = 0.01 uN/um: (5 - 3.6) / 0.01 um.
    d = held_displacement(SQUEEZE, 0.0, (0.01, 5.0, 0.0), (1.0, 0.0), 0.0, 3.6)
    assert d[0] == pytest.approx(140.0, rel=1e-9) and d[1] == pytest.approx(0.0, abs=1e-9)


def test_faces_that_move_along_themselves_carry_a_stuck_object_against_the_substrate():
    # The stage moves the jaws 0.4 um along x; the substrate's 2 uN of friction is below the 3.6 uN grip.
    d = held_displacement(SQUEEZE, 2.0, None, (1.0, 0.0), 0.4, 3.6)
    assert d[0] == pytest.approx(0.4, rel=1e-12) and d[1] == pytest.approx(0.0, abs=1e-9)
    # A weaker grip lets the substrate hold it back: the faces slide past it.
    assert held_displacement(SQUEEZE, 2.0, None, (1.0, 0.0), 0.4, 1.0)[0] == pytest.approx(0.0, abs=1e-9)
