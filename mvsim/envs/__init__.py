"""Gymnasium environments of mvsim's episode: ``import mvsim.envs`` registers ``mvsim/Grasp-v0``.

    import gymnasium, mvsim.envs
    env = gymnasium.make("mvsim/Grasp-v0", observation="features", sample_hz=20)
"""

from __future__ import annotations

import gymnasium

from mvsim.envs.baseline import PaperPolicy
from mvsim.envs.grasp import GraspEnv

__all__ = ["ENV_ID", "GraspEnv", "PaperPolicy"]

ENV_ID = "mvsim/Grasp-v0"
if ENV_ID not in gymnasium.registry:
    gymnasium.register(ENV_ID, entry_point="mvsim.envs.grasp:GraspEnv")
