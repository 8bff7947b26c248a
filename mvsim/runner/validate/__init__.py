"""Rules a configuration must meet before anything runs.

Types are checked by the schema when Hydra composes; these are the rules of
meaning, in three passes, each raising :class:`~mvsim.schema.ConfigError`
for the first broken rule:

1. every key on its own: finite, within bounds (the limits below);
2. rules between keys (the object fits the tips, grey levels and
   thresholds in the order the vision relies on, ...), naming the key the
   user most likely set: the first of the rule's keys that differs from
   its default;
3. the work the run asks for, estimated from its longest possible stages:
   control periods, physics steps and rendered pixels.

Units are SI (m, s, N, Hz, rad); grey levels 0-255; px for image sizes."""

from __future__ import annotations

from mvsim.runner.validate.keys import _camera_keys, _controller_keys, _fault_keys, _gripper_keys, _label, _object_keys, _scene_vision_keys, _stage_keys, _task_keys
from mvsim.runner.validate.limits import linear_squeeze_range
from mvsim.runner.validate.relations import _relations, zoomed_view_problem
from mvsim.runner.validate.work import _integration, _work, simulated_time, squeeze_timeout, squeeze_velocity
from mvsim.schema import Config

__all__ = ["linear_squeeze_range", "simulated_time", "squeeze_timeout", "squeeze_velocity", "validate", "zoomed_view_problem"]


def validate(cfg: Config, closed_loop: bool = True) -> None:
    """Raise :class:`ConfigError` for the first rule ``cfg`` breaks.

    With ``closed_loop`` false (the preview) a zoomed view too small for the
    tips is reported by the task instead of rejected.
    """
    _task_keys(cfg)
    _camera_keys(cfg)
    _fault_keys(cfg)
    _label(cfg)
    _gripper_keys(cfg)
    _object_keys(cfg)
    _controller_keys(cfg)
    _scene_vision_keys(cfg)
    _stage_keys(cfg)
    _integration(cfg)
    _relations(cfg, closed_loop)
    _work(cfg)
