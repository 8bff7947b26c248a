"""mvsim/Grasp-v0: Gymnasium's checker, seeded determinism, the vector env, the truth kept out, the baseline solving it."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
import mvsim.envs  # noqa: E402,F401  (registers mvsim/Grasp-v0)
from gymnasium.utils.env_checker import check_env  # noqa: E402
from mvsim.envs import ENV_ID, PaperPolicy  # noqa: E402
from mvsim.envs.observe import FEATURE_NAMES  # noqa: E402
from mvsim.sim.plant import Plant  # noqa: E402

FAST = ["vbfm.calibration=paper"]  # the paper's line: no calibration squeeze per environment


def _actions(n: int, seed: int = 3) -> np.ndarray:
    # Close the jaws a little, with some stage motion: a fixed sequence to replay.
    rng = np.random.default_rng(seed)
    a = rng.uniform(-0.05, 0.05, (n, 4)).astype(np.float32)
    a[:, 2] = -0.02
    return a


@pytest.mark.parametrize("observation", ["features", "image"])
def test_the_environment_passes_gymnasiums_checker(observation):
    env = gym.make(ENV_ID, overrides=FAST, observation=observation, downscale=4).unwrapped
    check_env(env, skip_render_check=True)


def test_render_returns_the_annotated_frame():
    env = gym.make(ENV_ID, overrides=FAST, observation="features", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(4, np.float32))
    img = env.render()
    assert img.dtype == np.uint8 and img.shape == (1000, 1000, 3)
    assert (img[..., 0] != img[..., 1]).any()  # the coloured overlay, not the grey frame


def _trajectory(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    rewards, truths = [], []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs.copy())
        rewards.append(r)
        truths.append(info["truth"]["contact_force"])
        if term or trunc:
            break
    return out, rewards, truths


@pytest.mark.parametrize("observation", ["features", "image"])
def test_one_seed_gives_identical_observations_and_trajectories(observation):
    env = gym.make(ENV_ID, overrides=FAST, observation=observation)
    actions = _actions(40)
    a = _trajectory(env, 11, actions)
    b = _trajectory(env, 11, actions)
    assert len(a[0]) == len(b[0])
    assert all(np.array_equal(x, y) for x, y in zip(a[0], b[0]))
    assert a[1] == b[1] and a[2] == b[2]


def test_another_seed_gives_another_plant():
    env = gym.make(ENV_ID, overrides=FAST, observation="features", **{"camera__noise_std": 2.0})
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=2)
    assert not np.array_equal(a, b)


def test_it_runs_under_the_async_vector_env():
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID, overrides=FAST, observation="features") for _ in range(2)])
    try:
        obs, _ = envs.reset(seed=[5, 5])
        assert obs.shape == (2, len(FEATURE_NAMES))
        assert np.array_equal(obs[0], obs[1])
        for a in _actions(5):
            obs, r, term, trunc, info = envs.step(np.stack([a, a]))
        assert np.array_equal(obs[0], obs[1]) and r[0] == r[1]
    finally:
        envs.close()


def test_the_ground_truth_is_only_in_info(monkeypatch):
    """Scrambled truth: the observations stay the same (they come from the frames), the reward does not."""
    env = gym.make(ENV_ID, overrides=FAST, observation="features")
    actions = _actions(30)
    obs, rewards, _ = _trajectory(env, 4, actions)
    real = Plant.truth

    def scrambled(self):
        t = real(self)
        import dataclasses

        return dataclasses.replace(t, object_centre=(t.object_centre[0] + 1e-4, t.object_centre[1] - 1e-4), contact_force=(5e-5, 5e-5))

    monkeypatch.setattr(Plant, "truth", scrambled)
    obs2, rewards2, _ = _trajectory(env, 4, actions)
    assert all(np.array_equal(x, y) for x, y in zip(obs, obs2))
    assert rewards != rewards2


def test_the_features_follow_a_shifted_image(monkeypatch):
    """The measurements are of the frame: the frame shifted by 10 px moves the object error by 10 px of world y."""
    env = gym.make(ENV_ID, overrides=FAST, observation="features").unwrapped
    obs, _ = env.reset(seed=0)
    frame = env._seen.copy()
    shifted = np.full_like(frame, frame[0, 0])
    shifted[10:] = frame[:-10]  # everything 10 px down (+v)
    from mvsim.envs import observe
    from mvsim.vision.pipeline import Vision

    cam, cal, tip = env.loop.camera, env.calibration, env.cfg.gripper.tip_length
    a = observe.features(Vision(env.cfg.vision, env.cfg.gripper), frame, cam, cal, tip, 0.0)
    b = observe.features(Vision(env.cfg.vision, env.cfg.gripper), shifted, cam, cal, tip, 0.0)
    assert a[FEATURE_NAMES.index("measured")] == 1.0 and b[FEATURE_NAMES.index("measured")] == 1.0
    # Object and tips both moved: their difference stays; the gap stays.
    assert b[0] == pytest.approx(a[0], abs=0.05) and b[1] == pytest.approx(a[1], abs=0.05)
    assert b[2] == pytest.approx(a[2], abs=0.05)
    only_object = frame.copy()
    (v0, v1), (u0, u1) = _object_box(frame)
    only_object[v0:v1, u0:u1] = frame[0, 0]
    only_object[v0 + 10:v1 + 10, u0:u1] = frame[v0:v1, u0:u1]
    c = observe.features(Vision(env.cfg.vision, env.cfg.gripper), only_object, cam, cal, tip, 0.0)
    assert c[1] - a[1] == pytest.approx(-10 * cam.position_resolution * 1e6, rel=0.02)


def _object_box(frame):
    from mvsim.schema import VisionConfig

    p = VisionConfig()
    mask = (frame < p.object_threshold) & (frame > p.plunger_threshold)
    rows, cols = np.nonzero(mask.any(axis=1))[0], np.nonzero(mask.any(axis=0))[0]
    return (rows[0] - 3, rows[-1] + 4), (cols[0] - 3, cols[-1] + 4)


@pytest.mark.slow
def test_the_papers_controllers_solve_it_and_a_random_policy_does_not():
    env = gym.make(ENV_ID, overrides=FAST)
    policy = PaperPolicy(env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    ret, info = 0.0, {}
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        ret += r
        if term or trunc:
            break
    assert term and info["phase"] == "done" and not info["broken"]
    env.action_space.seed(0)
    env.reset(seed=0)
    random_ret = 0.0
    while True:
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        random_ret += r
        if term or trunc:
            break
    assert info["phase"] != "done" or info["broken"]
    assert ret > random_ret + 50
