"""The loop sees only frames: scrambling the truth changes nothing, shifting a part in the image moves the command."""

import copy
import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.control.transport import pick_place_stages
from mvsim.data.recorder import Memory, to_frame
from mvsim.imaging.render import Renderer
from mvsim.schema.seeding import component_rng
from mvsim.sim.plant import Plant, snapshot
from mvsim.sim.scene import Scene
from mvsim.vision import vbfm

# A fixed VBFM line: the automatic calibration pairs the truth with the images by design.
FIXED = ["vbfm.calibration=paper", "hold.duration=0.5"]


def _episode(cfg) -> pd.DataFrame:
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, failed, reason = loop.run(pick_place_stages() if cfg.task.name == "pick_place" else episode_stages(), cfg.stop_after)
    assert completed, (failed, reason)
    return to_frame(loop.recorder.records)


def _scrambled_truth(real_truth):
    rng = np.random.default_rng(1)

    def truth(self):
        t = real_truth(self)
        d = lambda: float(rng.normal(0.0, 50e-6))  # noqa: E731
        return dataclasses.replace(
            t,
            tips_centre=(t.tips_centre[0] + d(), t.tips_centre[1] + d()),
            object_centre=(t.object_centre[0] + d(), t.object_centre[1] + d()),
            object_length=t.object_length * (1 + d() * 1e3),
            contact_force=(t.contact_force[0] + d(), t.contact_force[1] + d()),
            contact_force_mean=(t.contact_force_mean[0] + d(), t.contact_force_mean[1] + d()),
            contact_force_peak=(t.contact_force_peak[0] + d(), t.contact_force_peak[1] + d()),
            element_force=(t.element_force[0] + d(), t.element_force[1] + d()),
            separation=(t.separation[0] + d(), t.separation[1] + d()),
            contact=(not t.contact[0], not t.contact[1]),
            bonded=(not t.bonded[0], not t.bonded[1]),
            plunger_contact=not t.plunger_contact,
            pose=dataclasses.replace(t.pose, x=t.pose.x + d(), y=t.pose.y + d(), jaw_gap=t.pose.jaw_gap + d()),
        )

    return truth


# A drifting object tracked by the Kalman predictor and held by the faces' friction; the lens searched for focus.
MOVING = ["medium=water", "object/motion=drift", "object.motion.velocity=[1e-4,0.0]", "object.substrate_friction=0", "object.tip_friction=0.3",
          "gripper_position.predictor=kalman", "stop_after=hold"]
PICKING = ["task=pick_place", "object.tip_friction=0.3", "stop_after=transport"]
# A 1 mm/s flow that the camera keeps in view while the stage aligns (it moves with the tips and the object).
FOLLOWING = ["medium=water", "object/motion=flow", "object.motion.max_velocity=1e-3", "object.substrate_friction=0", "object.tip_friction=0.3",
             "gripper_position.predictor=kalman", "camera_control.tracking=true", "stop_after=hold", "hold.duration=0.3"]
SHAKING = ["task=pick_place", "object.tip_friction=0.3", "release.method=vibration", "hold.duration=0.3"]  # through the release
FOCUSING = ["camera=microscope", "camera.autofocus.method=hill_climb", "camera.autofocus.start_offset=1.1e-4", "stop_after=force_control"]


@pytest.mark.parametrize("extra", [[], MOVING, FOLLOWING, FOCUSING, PICKING, SHAKING], ids=["paper", "moving", "following", "focusing", "picking", "shaking"])
def test_scrambled_truth_leaves_every_command_and_measurement_unchanged(config, monkeypatch, extra):
    cfg = config(*FIXED, *extra)
    ref = _episode(cfg)
    monkeypatch.setattr(Plant, "truth", _scrambled_truth(Plant.truth))
    scrambled = _episode(cfg)
    seen = [c for c in ref.columns if not c.startswith("true.")]
    assert {"measured.gap", "measured.force", "command.jaw", "command.vx", "controller.force_u"} <= set(seen)
    assert list(ref.columns) == list(scrambled.columns)
    # Bit-identical: stage sequence, every measured value, command and controller component.
    pd.testing.assert_frame_equal(ref[seen], scrambled[seen], check_exact=True)
    # ... while the truth the recorder logged did change.
    assert not np.allclose(ref["true.contact_force"], scrambled["true.contact_force"])


# -- image dependence ----------------------------------------------------------------------------
def _shifted(scene: Scene, moves: dict[str, tuple[float, float]]) -> Scene:
    return Scene(tuple(s.moved(moves.get(s.name, (0.0, 0.0))) for s in scene.shapes))


def _probe(cfg, stage_name: str, moves: dict[str, tuple[float, float]], at: int = 3):
    """The stage's step on its ``at``-th frame, and on the same frame with parts moved (m), from the same state."""
    loop = Loop(cfg, vbfm.PAPER, Memory())
    stages = pick_place_stages() if cfg.task.name == "pick_place" else episode_stages()
    target = next(s for s in stages if s.name == stage_name)
    real_step = target.step
    result = {}
    calls = {"n": 0}

    def step(loop_, frame):
        calls["n"] += 1
        if calls["n"] == at and not result:
            saved = copy.deepcopy((target.__dict__, loop_.vision.__dict__, loop_.force_controller, loop_.object_length, loop_.length_measurements))
            renderer = Renderer(loop_.camera.resolution, cfg.scene.background, 0.0, 0.0, component_rng(0, "probe"))
            scene = snapshot(loop_.plant, cfg.scene)
            frames = {"plain": renderer.render(scene, loop_.camera), "moved": renderer.render(_shifted(scene, moves), loop_.camera)}
            for name, f in frames.items():
                s = copy.deepcopy(saved)
                target.__dict__.update(s[0])
                loop_.vision.__dict__.update(s[1])
                loop_.force_controller, loop_.object_length, loop_.length_measurements = s[2], s[3], s[4]
                result[name] = real_step(loop_, f)
            s = copy.deepcopy(saved)
            target.__dict__.update(s[0])
            loop_.vision.__dict__.update(s[1])
            loop_.force_controller, loop_.object_length, loop_.length_measurements = s[2], s[3], s[4]
        return real_step(loop_, frame)

    target.step = step
    loop.run(stages, stop_after=target_stage(stage_name))
    assert result, f"{stage_name} ran fewer than {at} periods"
    return result["plain"], result["moved"], loop


def target_stage(name):
    from mvsim.schema import Stage

    return Stage[name]


def test_gripper_position_follows_the_object_in_the_image(config):
    cfg = config(*FIXED)
    d = 20e-6  # m: 4.5 px of the initial camera
    # Late in the stage: early on the command is saturated at the stage's velocity limit.
    plain, moved, loop = _probe(cfg, "gripper_position", {"object": (d, 0.0)}, at=10)
    # The object's position is the mean over the stage's frames (it lies still): a shift in the 10th
    # frame moves the measured error by 1/10 of it, and the x command with it.
    assert moved.measured["error_x"] - plain.measured["error_x"] == pytest.approx(d / 10, rel=0.02)
    assert moved.measured["error_y"] == pytest.approx(plain.measured["error_y"], abs=1e-8)
    dv = moved.command.vx - plain.command.vx
    assert dv > 0 and abs(moved.command.vy - plain.command.vy) < 1e-3 * dv
    # y: the object moved up in the world, the y command follows the other way round.
    plain_y, moved_y, _ = _probe(cfg, "gripper_position", {"object": (0.0, d)}, at=10)
    assert moved_y.measured["error_y"] - plain_y.measured["error_y"] == pytest.approx(d / 10, rel=0.02)
    assert moved_y.command.vy > plain_y.command.vy


JAWS_OUT = lambda d: {"jaw_left": (0.0, d), "jaw_right": (0.0, -d)}  # noqa: E731  each jaw d further out


def test_jaw_position_closes_faster_when_the_image_shows_a_wider_gap(config):
    cfg = config(*FIXED)
    d = 5e-6
    # Late in the stage: early on the command is saturated at the jaws' velocity limit.
    plain, moved, _ = _probe(cfg, "jaw_position", JAWS_OUT(d), at=6)
    assert moved.measured["gap"] - plain.measured["gap"] == pytest.approx(2 * d, rel=0.02)
    assert moved.measured["g1"] - plain.measured["g1"] == pytest.approx(d, rel=0.02)
    assert moved.command.jaw < plain.command.jaw < 0  # closing, faster


@pytest.mark.parametrize("stage", ["force_control", "hold"])
def test_force_loop_squeezes_harder_when_the_image_shows_a_wider_gap(config, stage):
    cfg = config(*FIXED)
    d = 1e-6  # a wider gap by 2 um reads as 5.6 uN less force (paper Eq. 6)
    plain, moved, loop = _probe(cfg, stage, JAWS_OUT(d))
    assert moved.measured["gap"] - plain.measured["gap"] == pytest.approx(2 * d, rel=0.05)
    assert plain.measured["force"] - moved.measured["force"] == pytest.approx(2 * d * -vbfm.PAPER.slope_N_per_m, rel=0.05)
    assert moved.command.jaw < plain.command.jaw  # more closing


def test_release_pushes_once_the_image_shows_the_jaws_open(config):
    cfg = config(*FIXED)
    plain, moved, _ = _probe(cfg, "release", JAWS_OUT(150e-6), at=1)
    assert plain.command.jaw > 0 and plain.command.plunger == 0  # still opening
    assert moved.command.plunger > 0 and moved.command.jaw == 0  # the images say open: push


def test_a_vibrating_release_stops_once_the_image_shows_the_jaws_open(config):
    cfg = config(*FIXED, "release.method=vibration")
    plain, moved, _ = _probe(cfg, "release", JAWS_OUT(150e-6), at=1)
    assert plain.command.jaw > 0 and plain.command.vibration_amplitude > 0 and not plain.done  # still opening, shaking
    assert moved.done and moved.command.jaw == 0 and moved.command.vibration_amplitude == 0  # the images say open: done


def test_the_transport_drives_the_stage_on_the_object_the_image_shows(config):
    """The place lies 150 um towards -x and 100 um towards +y of the held object: shown 200 um
    towards -x, past the place, the stage is commanded back towards +x (y as before)."""
    cfg = config(*FIXED, *PICKING)
    plain, moved, _ = _probe(cfg, "transport", {"object": (-200e-6, 0.0)}, at=3)
    assert plain.measured["place_error_u_px"] < 0.0 < moved.measured["place_error_u_px"]
    assert plain.command.vx < 0.0 < moved.command.vx and plain.command.vy > 0.0 and moved.command.vy > 0.0, (plain.command, moved.command)


def test_camera_control_is_open_loop(config):
    """The paper's camera control ramps f and Zc without feedback: its command never depends on the image."""
    cfg = config(*FIXED)
    plain, moved, _ = _probe(cfg, "camera_control", {"object": (50e-6, 0.0)}, at=2)
    assert plain.command == moved.command and plain.measured == moved.measured
    assert math.isfinite(plain.measured["focal_length"])
