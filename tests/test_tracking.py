"""Moving objects through the camera (issue 27, 2): the constant-velocity predictor, and a drifting
object grasped by tracking it (the stage follows it until the jaws touch; their faces' friction holds it)."""

import numpy as np
import pytest

from mvsim.control import metrics as M
from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.control.tracking import ConstantVelocity
from mvsim.data.recorder import Memory, to_frame
from mvsim.vision import vbfm


def test_the_constant_velocity_filter_learns_a_drift_through_the_noise():
    rng = np.random.default_rng(0)
    kf = ConstantVelocity(acceleration=1.0, noise=0.3)
    for k in range(60):
        t = k / 30.0
        kf.update((100.0 + 12.0 * t + rng.normal(0, 0.3), 50.0 - 5.0 * t + rng.normal(0, 0.3)), t)
    (u, v), (vu, vv) = kf.predict(2.0)
    assert vu == pytest.approx(12.0, abs=0.5) and vv == pytest.approx(-5.0, abs=0.5)
    assert u == pytest.approx(124.0, abs=0.3) and v == pytest.approx(40.0, abs=0.3)


MOVING = ("medium=water", "object/motion=drift", "object.motion.velocity=[1e-4,0.0]", "object.substrate_friction=0", "stop_after=hold", "hold.duration=0.5")


def _run(config, *overrides):
    cfg = config(*MOVING, *overrides)
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, failed, reason = loop.run(episode_stages(), cfg.stop_after)
    df = to_frame(loop.recorder.records)
    return completed, M.tracking(df), M.gripper_position(df, loop.before.position_resolution, cfg.gripper.angle)


def test_a_drifting_object_is_grasped_by_tracking_it_and_held_by_the_faces_friction(config):
    """100 um/s along the gripper axis, a floating object: the Kalman predictor and the stage
    following it keep the tips on it to a fraction of a micrometre until they touch, and the faces'
    friction holds it through the hold; the mean of its positions (for an object lying still) lags
    it by the drift, and frictionless faces let it slide out of the grasp."""
    completed, tracked, _ = _run(config, "gripper_position.predictor=kalman", "object.tip_friction=0.3")
    assert completed and tracked["grasped"]
    assert tracked["following_error_rms_um"] < 1.0
    _, slipping, _ = _run(config, "gripper_position.predictor=kalman", "object.tip_friction=0")
    assert not slipping["grasped"]
    _, lagging, gp = _run(config, "gripper_position.predictor=mean", "object.tip_friction=0.3")
    assert lagging["following_error_rms_um"] > 20 * tracked["following_error_rms_um"]


FLOW = ("medium=water", "object/motion=flow", "object.substrate_friction=0", "object.tip_friction=0.3", "stop_after=hold", "hold.duration=0.5",
        "gripper_position.predictor=kalman")


def test_a_camera_that_follows_the_tips_and_the_object_together_keeps_a_fast_object(config):
    """A 1 mm/s channel flow: the object leaves the zoomed view before the stage is aligned unless
    the camera moves while it aligns. Moving at the tips' and the object's mean velocity (both in
    view), it keeps them; the tracker reads positions in the first frame's px, the camera's own
    motion taken out. Without camera tracking the same run loses the object."""
    cfg = config(*FLOW, "object.motion.max_velocity=1e-3", "camera_control.tracking=true")
    loop = Loop(cfg, vbfm.PAPER, Memory())
    completed, _, reason = loop.run(episode_stages(), cfg.stop_after)
    assert completed, reason
    tracked = M.tracking(to_frame(loop.recorder.records))
    assert tracked["grasped"] and tracked["following_error_rms_um"] < 5.0, tracked
    assert loop.camera_shift[0] > 0.5e-3  # the camera went with it, along the flow
    still = config(*FLOW, "object.motion.max_velocity=1e-3", "camera_control.tracking=false")
    completed, _, _ = Loop(still, vbfm.PAPER, Memory()).run(episode_stages(), still.stop_after)
    assert not completed
