"""Train a small PPO agent on mvsim/Grasp-v0's features with Stable-Baselines3 (not a dependency of mvsim).

    pip install stable-baselines3
    python examples/train_sb3.py [--steps 20000]

Then evaluates it against the paper's stages (mvsim.envs.PaperPolicy) on seed 0.
A few ten thousand steps teach it to close and squeeze; the paper's controllers
remain far better at this budget.
"""

import argparse
import sys

import gymnasium as gym

import mvsim.envs  # noqa: F401  (registers mvsim/Grasp-v0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()
    try:
        from stable_baselines3 import PPO
    except ImportError:
        print("train_sb3: stable-baselines3 is not installed (pip install stable-baselines3)", file=sys.stderr)
        return 1
    env = gym.make("mvsim/Grasp-v0", observation="features", overrides=["vbfm.calibration=paper"])
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=64, seed=0, verbose=1)
    model.learn(total_timesteps=args.steps)
    obs, _ = env.reset(seed=0)
    total = 0.0
    while True:
        action, _ = model.predict(obs, deterministic=True)
        obs, r, term, trunc, info = env.step(action)
        total += r
        if term or trunc:
            break
    print(f"PPO after {args.steps} steps: return {total:.1f}, ended {info['phase']}{' (broken)' if info['broken'] else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
