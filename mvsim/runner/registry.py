"""What Hydra composes from: mvsim's schemas, its launchers and the ``mvsim_uid`` resolver, registered once."""

from __future__ import annotations

import secrets

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from mvsim.runner import composition_store
from mvsim.schema.run import Config


def register_configs() -> None:
    """Register the schemas (the whole tree and one per config group) and the ``mvsim_uid`` resolver.

    ``${mvsim_uid:}`` is six random hex digits, drawn once per composed config:
    the suffix that keeps run directories started in the same instant apart.
    """
    if not OmegaConf.has_resolver("mvsim_uid"):
        OmegaConf.register_new_resolver("mvsim_uid", lambda: secrets.token_hex(3), use_cache=True)
    cs = ConfigStore.instance()
    # Built from the dataclasses, or read back as an earlier process built it from the same code.
    cs.store(name="mvsim_schema", node=composition_store.schema(lambda: OmegaConf.structured(Config)))
    # Each group's schema is the whole schema's node (typed as its dataclass): building each
    # dataclass's node again cost 0.15 s of every command.
    tree = cs.load("mvsim_schema.yaml").node
    for group, part in (("camera", tree.camera), ("gripper", tree.gripper), ("object", tree.object), ("object/motion", tree.object.motion), ("medium", tree.medium), ("task", tree.task)):
        cs.store(group=group, name="schema", node=part)
    for stage in ("gripper", "jaw", "force"):
        cs.store(group=f"controller/{stage}", name="schema", node=tree.controller[stage])
    # hydra/launcher=submitit_local|submitit_slurm: mvsim's launchers (after Hydra's plugin scan, which stores the plugin's)
    from mvsim.runner import launchers

    launchers.register_configs()
