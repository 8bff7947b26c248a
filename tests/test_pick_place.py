"""Pick and place (issue 27, 4): the held object carried to a place through the camera, released there."""

import math

import numpy as np
import pytest

from mvsim.control import metrics as M
from mvsim.control.episode import Loop
from mvsim.control.transport import pick_place_stages
from mvsim.data.recorder import Memory, to_frame
from mvsim.schema import ConfigError
from mvsim.vision import vbfm

PICK = ("task=pick_place", "object.tip_friction=0.3", "vbfm.calibration=paper", "hold.duration=0.3")


def _run(config, *overrides):
    cfg = config(*PICK, *overrides)
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, failed, reason = loop.run(pick_place_stages(), cfg.stop_after)
    df = to_frame(loop.recorder.records)
    return cfg, completed, reason, df, M.pick_place(df, cfg.place.position, cfg.object.max_force, cfg.place.angle, cfg.gripper.angle)


def test_the_transport_carries_the_held_object_to_the_place_through_the_camera(config):
    """180 um to the place with the force loop closed: the held object ends within a micrometre of
    it (the 0.5 px band of the zoomed view); the release then moves it (the plunger pushes it out)."""
    cfg, completed, reason, df, m = _run(config, "stop_after=transport")
    assert completed, reason
    assert m["transport_error_um"] < 1.0, m
    start = df[df["stage"] == "transport"].iloc[0]
    assert math.hypot(start["true.object_x"] - cfg.place.position[0], start["true.object_y"] - cfg.place.position[1]) > 150e-6
    held = df[df["stage"] == "transport"]
    assert held["true.contact_left"].all() and held["true.contact_right"].all()  # held all the way
    assert not m["damaged"] and m["max_force_uN"] < 70.0


def test_a_squeeze_past_the_objects_limit_is_damage(config):
    *_, m = _run(config, "stop_after=transport", "object.max_force=50e-6")
    assert m["damaged"]


@pytest.mark.parametrize("overrides, key", [
    (["object.tip_friction=0"], "object.tip_friction"),
    (["place.position=[5.6e-3,-0.2e-3]"], "place.position"),
    (["task=episode", "stop_after=transport"], "stop_after"),
    (["place.max_velocity=0"], "place.max_velocity"),
])
def test_what_pick_and_place_needs_is_checked_in_one_line(config, overrides, key):
    with pytest.raises(ConfigError) as err:
        config(*PICK, *overrides)
    assert str(err.value).startswith(key) and "\n" not in str(err.value)


def test_the_transport_error_is_where_the_object_was_left(config):
    """Carried at 20 um/s for the 1 s it is given, the object ends ~160 um short of the place
    (the stage fails on its timeout): the metric says so."""
    _, completed, reason, _, m = _run(config, "stop_after=transport", "place.max_velocity=2e-5", "place.timeout=1.0")
    assert not completed and "timeout" in reason
    assert 140.0 < m["transport_error_um"] < 180.0, m


def test_vibration_force_is_inertia_and_drag_a_quarter_period_apart():
    """In a fluid of no density the drag is Stokes' and nothing is entrained; in water the boundary
    layer and the added mass follow Landau and Lifshitz's oscillating sphere; the frequency for a
    pull-off inverts it."""
    from mvsim.schema import MediumConfig
    from mvsim.sim.softobject import release_frequency, vibration_force

    m, r, a, f = 6.5e-8, 250e-6, 1e-6, 5e3
    w = 2 * math.pi * f
    vacuum = MediumConfig(viscosity=0.0, density=0.0)
    assert vibration_force(m, r, vacuum, a, f) == pytest.approx(m * a * w * w, rel=1e-12)
    thin = MediumConfig(viscosity=1e-3, density=0.0)
    c = 6 * math.pi * 1e-3 * r
    assert vibration_force(m, r, thin, a, f) == pytest.approx(a * w * math.hypot(m * w, c), rel=1e-12)
    water = MediumConfig(viscosity=1e-3, density=1000.0)
    delta = math.sqrt(2 * 1e-3 / (1000.0 * w))  # 8 um at 5 kHz: the layer the vibration drags along
    big_m = m + 3 * math.pi * r * r * 1000.0 * delta + 2 / 3 * math.pi * r**3 * 1000.0
    assert vibration_force(m, r, water, a, f) == pytest.approx(a * w * math.hypot(big_m * w, c * (1 + r / delta)), rel=1e-12)
    for medium in (vacuum, water):
        for force in (1e-6, 23.6e-6, 1e-3):
            assert vibration_force(m, r, medium, a, release_frequency(m, r, medium, a, force)) == pytest.approx(force, rel=1e-9)


def _threshold(cfg, loop):
    from mvsim.sim.softobject import mass, release_frequency

    return [release_frequency(mass(cfg.object), cfg.object.diameter / 2, cfg.medium, cfg.release.vibration_amplitude, loop.plant.pull_off[s]) for s in ("left", "right")]


@pytest.mark.parametrize("factor, leaves", [(1.1, True), (0.9, False)])
def test_a_vibrating_release_lets_go_only_above_the_bonds_frequency(config, factor, leaves):
    """Inertial release: the jaws open vibrating; each tip's bond lets go once the force that makes
    the object follow the vibration reaches its pull-off. 10 % above the stronger tip's frequency,
    the object stays where the transport left it; 10 % below the weaker's, a tip drags it off."""
    cfg = config(*PICK)
    bounds = _threshold(cfg, Loop(cfg, vbfm.PAPER, Memory()))
    f = factor * (max(bounds) if leaves else min(bounds))
    cfg, completed, reason, df, m = _run(config, "release.method=vibration", f"release.vibration_frequency={f}")
    assert completed, reason
    rel = M.release(df)
    phases = set(df.loc[df["stage"] == "release", "measured.phase"])
    assert phases == {"vibrate"}  # no plunger
    if leaves:
        assert m["released"] and rel["detached"] and not rel["stuck_to_tip"], (m, rel)
        assert m["placement_error_um"] < m["transport_error_um"] + 0.1, m  # where the transport left it
    else:
        assert not m["released"] and rel["stuck_to_tip"] and rel["drag_um"] > 20.0, (m, rel)
        assert m["placement_error_um"] > 20.0, m


def test_the_transport_turns_the_held_object_to_the_place_angle(config):
    """place.angle: the gripper turns about the tips on the axis angle the vision measures (through
    the camera model); the held object turns with the jaws (their faces' friction outweighs the
    substrate's), and ends within the angle band of the asked attitude, at the place."""
    cfg, completed, reason, df, m = _run(config, "stop_after=transport", "place.angle=0.2")
    assert completed, reason
    assert m["placement_angle_error_rad"] < 2e-3, m
    assert m["transport_error_um"] < 1.0, m
    rows = df[df["stage"] == "transport"]
    assert (rows["command.omega"] != 0).any()
    assert abs(rows["measured.heading_error"].iloc[-1]) <= cfg.place.angle_band
    # The metric measures the object's own turn: asked for none, the same run is 0.2 rad off.
    unasked = M.pick_place(df, cfg.place.position, cfg.object.max_force, None, cfg.gripper.angle)
    assert unasked["placement_angle_error_rad"] == pytest.approx(0.2, abs=2e-3)
    # Turned about the tips: they go straight to the place (a turn about the stage's own axis, 4 mm
    # behind them, would swing them 0.8 mm off it).
    start = np.array([rows["true.tips_x"].iloc[0], rows["true.tips_y"].iloc[0]])
    place = np.array(cfg.place.position)
    path = rows[["true.tips_x", "true.tips_y"]].to_numpy() - start
    along = (place - start) / np.linalg.norm(place - start)
    off = np.abs(path[:, 0] * along[1] - path[:, 1] * along[0])
    assert off.max() < 30e-6, off.max()


def test_without_a_turn_the_attitude_is_kept(config):
    *_, m = _run(config, "stop_after=transport")
    assert m["placement_angle_error_rad"] == 0.0
