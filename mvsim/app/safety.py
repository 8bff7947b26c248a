"""What the app takes from a browser: only the parameters it shows, only paths below its own folders.

The app is a server: whoever reaches its port types into its fields. A field
that takes command-line overrides would otherwise take Hydra's own settings
(``hydra.run.dir``, a logging file name: files written anywhere), and a field
that takes a directory any directory. Each check raises ValueError with the
line the page shows at the field.
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException

from mvsim.app import dynamic_params as D
from mvsim.app import params as P

# Keys whose value is a file the run reads: accepted only as a path below the app's own folders.
PATH_KEYS = ("vbfm.calibration",)
PATH_WORDS = {"vbfm.calibration": ("auto", "paper")}


def below(base: Path, text: str, what: str = "folder") -> Path:
    """``text`` as a path inside ``base`` (a relative one is taken from ``base``), resolved; ValueError if it leaves it."""
    base = Path(base).resolve()
    raw = Path(str(text).strip()).expanduser()
    path = (raw if raw.is_absolute() else base / raw).resolve()
    if path != base and base not in path.parents:
        raise ValueError(f"the {what} must be below {base} (got {text!r})")
    return path


def shown_keys() -> set[str]:
    """Every config key a page of the app shows a field for."""
    fields = [*P.SCENE, *P.RUN, *P.CAMERA_MORE, *P.FORCE, P.CALIBRATION_VELOCITY, P.CAMERA_CONTROL_DURATION, *D.FIELDS, *D.RELEASE]
    fields += [p for stage in ("gripper", "jaw", "force") for p in P.controller_params(stage)]
    return {p.key for p in fields}


def shown_groups() -> set[str]:
    """Every config group a page lets the user choose."""
    return {P.CAMERA.name, P.ACTUATOR.name, P.MATERIAL.name, P.START.name, D.MOTION.name, D.MEDIUM.name, D.TASK.name, "controller/gripper", "controller/jaw", "controller/force", "experiment"}


def check_path_value(key: str, value: str, base: Path) -> None:
    """A path-valued key's value: one of its words or a file below ``base``."""
    if value in PATH_WORDS.get(key, ()):
        return
    below(base, value, f"file of {key}")


def sweep_overrides(text: str, out: Path) -> list[str]:
    """The sweep page's extra overrides: each a parameter or group the app shows, no Hydra setting,
    any path below ``out``; ValueError naming the first that is not."""
    parser = OverridesParser.create()
    keys, groups = shown_keys(), shown_groups()
    items = [t for t in (text or "").split() if t]
    for item in items:
        if "${" in item:
            raise ValueError(f"{item}: interpolations (${{...}}) are not taken from the app")
        try:
            override = parser.parse_override(item)
        except HydraException as exc:
            raise ValueError(f"{item!r} is not an override ({str(exc).splitlines()[0]})") from None
        key = override.key_or_group
        if key == "hydra" or key.startswith(("hydra.", "hydra/")):
            raise ValueError(f"{key}: Hydra's own settings (run directories, logging, launchers) are not the app's to change")
        if key not in keys and key not in groups:
            raise ValueError(f"{key}: not a parameter the app shows (the fields of its pages, and the groups camera, actuator, object, start, controller/...)")
        if override.is_delete() or (override.is_add() and key != P.START.name):
            raise ValueError(f"{item}: only plain key=value overrides (and +start=...)")
        if override.is_sweep_override():
            raise ValueError(f"{item}: a sweep's values come from its experiment; one value per key here")
        if key in PATH_KEYS:
            check_path_value(key, str(override.value()), out)
    return items
