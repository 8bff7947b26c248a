"""The episode's stages (paper Fig. 4), the gap methods (Sec. 3.5) and the error every rule raises."""

from __future__ import annotations

import enum


class Stage(enum.Enum):
    """The six stages of the grasp-hold-release episode (paper Fig. 4), and pick and place's transport between hold and release."""

    gripper_position = 1
    camera_control = 2
    jaw_position = 3
    force_control = 4
    hold = 5
    transport = 7  # task=pick_place only: the held object carried to place.position
    release = 6


class GapMethod(enum.Enum):
    """How the gap between the jaws is measured in the images (paper Sec. 3.5)."""

    center_point = 1
    find_peaks = 2


class ConfigError(ValueError):
    """A configuration value breaks a rule; the message names the full key."""

    def __init__(self, key: str, rule: str):
        super().__init__(f"{key}: {rule}")
        self.key = key
        self.rule = rule

    def __reduce__(self):
        # Rebuilt from key and rule when it crosses a process boundary (joblib workers).
        return (ConfigError, (self.key, self.rule))
