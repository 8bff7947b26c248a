"""What Hydra composes from: mvsim's schemas, its launchers and the ``mvsim_uid`` resolver, registered once."""

from __future__ import annotations

import secrets

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from mvsim.schema.camera import CameraConfig
from mvsim.schema.control import ControllerStageConfig
from mvsim.schema.gripper import GripperConfig
from mvsim.schema.material import ObjectConfig
from mvsim.schema.run import Config, TaskConfig


def register_configs() -> None:
    """Register the schemas (the whole tree and one per config group) and the ``mvsim_uid`` resolver.

    ``${mvsim_uid:}`` is six random hex digits, drawn once per composed config:
    the suffix that keeps run directories started in the same instant apart.
    """
    if not OmegaConf.has_resolver("mvsim_uid"):
        OmegaConf.register_new_resolver("mvsim_uid", lambda: secrets.token_hex(3), use_cache=True)
    cs = ConfigStore.instance()
    cs.store(name="mvsim_schema", node=Config)
    cs.store(group="camera", name="schema", node=CameraConfig)
    cs.store(group="gripper", name="schema", node=GripperConfig)
    cs.store(group="object", name="schema", node=ObjectConfig)
    cs.store(group="task", name="schema", node=TaskConfig)
    for stage in ("gripper", "jaw", "force"):
        cs.store(group=f"controller/{stage}", name="schema", node=ControllerStageConfig)
    # hydra/launcher=submitit_local|submitit_slurm: mvsim's launchers (after Hydra's plugin scan, which stores the plugin's)
    from mvsim.runner import launchers

    launchers.register_configs()
