"""The app's edit fields: config keys shown in display units, turned into overrides.

A page holds the config groups it offers (``camera=microscope``) and the
fields the user has edited, as typed. Everything else is read from the config
those make, so a field shows what a run would use. The overrides go through
:func:`mvsim.configure`, the command line's composition and validation: an
invalid value comes back as the command line's message, on its key.

Nothing here imports the web framework: the pages draw these, tests use them.
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from dataclasses import dataclass, field
from operator import attrgetter
from pathlib import Path
from typing import Any

import yaml

from mvsim.schema import Stage

_GAIN = re.compile(r"^controller\.(gripper|jaw|force)\.gains\.(kp|ki|kd)$")


@dataclass(frozen=True)
class Param:
    """One edit field.

    Attributes
    ----------
    key : str
        The config key (``camera.focal_length``); a list element has ``index``.
    label, unit : str
        What the field says; ``unit`` is the display unit.
    scale : float
        Display value = SI value * scale (mm: 1e3).
    lo, hi, step : float, optional
        The slider's range and step, display units (no slider without them).
    kind : str
        ``number``, ``int``, ``switch`` (true/false), ``choice`` (``options``) or ``text``.
    """

    key: str
    label: str
    unit: str = ""
    scale: float = 1.0
    lo: float | None = None
    hi: float | None = None
    step: float | None = None
    index: int | None = None
    kind: str = "number"
    options: tuple[str, ...] = ()

    @property
    def id(self) -> str:
        return self.key if self.index is None else f"{self.key}[{self.index}]"

    @property
    def slider(self) -> bool:
        return self.lo is not None and self.hi is not None


@dataclass(frozen=True)
class Group:
    """A config group choice (``camera``: ``ideal`` or ``microscope``).

    A group the primary config does not list (``start``) is added (``+start=below``);
    its ``default`` is ``NONE``.
    """

    name: str
    label: str
    options: tuple[str, ...]
    default: str
    added: bool = False

    def override(self, choice: str) -> str:
        return f"{'+' if self.added else ''}{self.name}={choice}"


NONE = "(none)"


def config_value(config, p: Param) -> Any:
    """The SI value of ``p`` in a typed config (a gain: the one the controller runs with, presets included)."""
    m = _GAIN.match(p.key)
    if m:
        from mvsim import api

        return getattr(api.gains(config, m.group(1)), m.group(2))
    v = attrgetter(p.key)(config)
    if p.index is not None:
        v = v[p.index]
    return v.name if hasattr(v, "name") and not isinstance(v, (int, float, str)) else v


def display(p: Param, v: Any) -> str:
    """The text a field shows for SI value ``v``."""
    if v is None:
        return ""
    if p.kind == "switch":
        return "true" if v else "false"
    if p.kind in ("choice", "text"):
        return str(v)
    if p.kind == "int":
        return str(int(v))
    x = float(v) * p.scale
    return f"{x:.6g}" if math.isfinite(x) else str(x)


_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d*,\d+(?:[eE][-+]?\d+)?\s*$")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def number_text(text: str) -> str:
    """What a number field holds, a decimal comma read as a point ("1,5" is 1.5 here, not Hydra's list)."""
    text = (text or "").strip()
    return text.replace(",", ".") if _DECIMAL_COMMA.match(text) else text


def field_problem(p: Param, text: str) -> str | None:
    """What is wrong with a number field's text before any config is composed, in its own units; None: nothing."""
    if p.kind not in ("number", "int"):
        return None
    text = number_text(text)
    if not text:
        return f"{p.label}: needs a value" + (f" in {p.unit}" if p.unit else "")
    try:
        x = float(text)
    except ValueError:
        return f"{p.label}: must be a number" + (f" in {p.unit}" if p.unit else "") + f" (got {text!r})"
    if p.kind == "int" and not x.is_integer():
        return f"{p.label}: must be a whole number (got {text!r})"
    return None


_SI = {"mm": "m", "um": "m", "uN": "N", "um/s": "m/s", "mm/s": "m/s"}


def in_field_units(p: Param, message: str) -> str:
    """A validation message (SI) restated in the field's units: its bounds, the value given and any
    quantity in the field's SI unit (-5 typed in mm: 'got -5', not 'got -0.005')."""
    si = _SI.get(p.unit)
    if si is None or p.scale == 1.0:
        return message

    def scaled(x: str) -> str:
        return f"{float(x) * p.scale:.6g}"

    out = re.sub(rf"({_NUMBER}) {re.escape(si)}(?![\w/])", lambda m: f"{scaled(m.group(1))} {p.unit}", message)
    out = re.sub(rf"((?:>=|<=|>|<) )({_NUMBER})(?= and)", lambda m: m.group(1) + scaled(m.group(2)), out)
    return re.sub(rf"\(got ({_NUMBER})\)", lambda m: f"(got {scaled(m.group(1))} {p.unit})", out)


def override_value(p: Param, text: str) -> str:
    """The override's value for what the user typed: SI if it is a number, else as typed (the command line will say why not)."""
    text = text.strip()
    if p.kind in ("switch", "choice", "text"):
        return text if text else "null"
    text = number_text(text)
    try:
        x = float(text)
    except ValueError:
        return text if text else "null"
    if p.kind == "int":
        return str(int(x)) if x.is_integer() else text
    return repr(x / p.scale)


@dataclass
class Form:
    """The groups chosen and the fields edited on one page.

    ``fixed`` overrides come first (a page's task, say); ``edited`` maps a
    field's id to its text, as typed, in display units.
    """

    params: list[Param]
    groups: list[Group] = field(default_factory=list)
    fixed: list[str] = field(default_factory=list)
    choice: dict[str, str] = field(default_factory=dict)
    edited: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for g in self.groups:
            self.choice.setdefault(g.name, g.default)

    def choose(self, group: str, option: str) -> None:
        """Choose ``option`` for ``group``; a new controller type drops the gains typed for the old one
        (their units may differ: per sample or continuous)."""
        if group.startswith("controller/") and option != self.choice.get(group):
            stage = group.split("/", 1)[1]
            for pid in [pid for pid in self.edited if pid.startswith(f"controller.{stage}.gains.")]:
                del self.edited[pid]
        self.choice[group] = option

    def param(self, pid: str) -> Param:
        return next(p for p in self.params if p.id == pid)

    def overrides(self, config) -> list[str]:
        """The command line's overrides for this form (a list is set whole: its other elements from ``config``)."""
        out = list(self.fixed) + [g.override(self.choice[g.name]) for g in self.groups if self.choice[g.name] != g.default]
        lists: dict[str, dict[int, str]] = {}
        for pid, text in self.edited.items():
            p = self.param(pid)
            if p.index is None:
                out.append(f"{p.key}={override_value(p, text)}")
            else:
                lists.setdefault(p.key, {})[p.index] = override_value(p, text)
        for key, items in lists.items():
            base = list(attrgetter(key)(config))
            n = max(len(base), max(items) + 1)
            values = [items.get(i, repr(base[i]) if i < len(base) else "null") for i in range(n)]
            out.append(f"{key}=[{','.join(values)}]")
        return out

    def texts(self, config) -> dict[str, str]:
        """Every field's text: as typed where edited, else the config's value."""
        return {p.id: self.edited.get(p.id, display(p, config_value(config, p))) for p in self.params}

    def field_error(self):
        """A ConfigError for the first edited field whose text is no value at all (checked here, in its units)."""
        from mvsim.schema import ConfigError

        for pid, text in self.edited.items():
            problem = field_problem(self.param(pid), text)
            if problem is not None:
                return ConfigError(pid, problem.split(": ", 1)[1])
        return None

    def message_for(self, pid: str, error) -> str:
        """``error`` as shown at field ``pid``: in the field's units."""
        return in_field_units(self.param(pid), str(error)) if pid in {p.id for p in self.params} else str(error)

    def field_of(self, key: str) -> list[str]:
        """The ids of the fields an error on config ``key`` belongs to (a group's error: the group)."""
        # A list element's error names the element (camera.position[2]); a list's, the list.
        ids = [p.id for p in self.params if p.id == key or p.key == key]
        if not ids and any(g.name == key for g in self.groups):
            ids = [key]
        return ids

    # -- files ---------------------------------------------------------------------------------
    def experiment_yaml(self, config, title: str, command: str) -> str:
        """An experiment file (``# @package _global_``) holding the groups chosen and the values edited, SI."""
        tree: dict[str, Any] = {}
        for o in self.overrides(config)[len(self.fixed):]:
            key, _, value = o.partition("=")
            if "/" in key or any(g.name == key for g in self.groups):
                continue
            node = tree
            *parents, leaf = key.split(".")
            for part in parents:
                node = node.setdefault(part, {})
            node[leaf] = yaml.safe_load(value)
        head = [
            "# @package _global_",
            f"# {title}, saved by mvsim-app on {_dt.datetime.now():%Y-%m-%d %H:%M}.",
            f"#   {command}",
        ]
        body: dict[str, Any] = {}
        chosen = [{f"{'' if g.added else 'override '}/{g.name}": self.choice[g.name]} for g in self.groups if self.choice[g.name] != g.default]
        if chosen:
            body["defaults"] = chosen
        body.update(tree)
        return "\n".join(head) + "\n" + (yaml.safe_dump(body, sort_keys=False) if body else "{}\n")

    def load(self, path: Path) -> None:
        """Take the groups and values of experiment file ``path``; raises ConfigError (the command line's message) for a bad one."""
        from mvsim import api
        from mvsim.runner import guard
        from mvsim.schema import ConfigError

        path = Path(path)
        try:
            check_name(path.stem)
        except ValueError as exc:
            raise ConfigError(str(path), str(exc)) from None
        try:
            text = path.read_text()
            guard.check_yaml(text, str(path))
            data = yaml.safe_load(text) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ConfigError(str(path), f"cannot be read ({exc})") from exc
        choice = {g.name: g.default for g in self.groups}
        for entry in data.get("defaults", []) if isinstance(data, dict) else []:
            if isinstance(entry, dict):
                for k, v in entry.items():
                    name = k.removeprefix("override").strip().lstrip("/")
                    if name in choice:
                        choice[name] = str(v)
        base = [g.override(choice[g.name]) for g in self.groups if choice[g.name] != g.default]
        loaded = api.configure([*self.fixed, f"hydra.searchpath=[file://{path.parent.parent.resolve()}]", f"experiment={path.stem}"])
        plain = api.configure([*self.fixed, *base])
        self.choice, self.edited = choice, {}
        for p in self.params:
            v, d = config_value(loaded, p), config_value(plain, p)
            if v != d:
                self.edited[p.id] = display(p, v)


def check_name(name: str) -> None:
    """A saved experiment's name: a plain file name that no shipped experiment has (``--config-dir``
    would put the saved one first, a Hydra search path the shipped one: the two would differ)."""
    from mvsim import api

    if not re.fullmatch(r"[A-Za-z0-9_-]+", name or ""):
        raise ValueError("the name must be letters, digits, '_' and '-'")
    if name in api.experiments():
        raise ValueError(f"{name!r} is a shipped experiment (conf/experiment/{name}.yaml): choose another name")


def save_experiment(form: Form, config, directory: Path, name: str, title: str, extra: str = "") -> tuple[Path, str]:
    """Write ``directory/experiment/name.yaml``; returns the file and the command that runs it.

    ``config`` must be the valid config of the form (the file is what ``mvsim`` runs).
    """
    check_name(name)
    directory = Path(directory)
    command = f"mvsim --config-dir {directory} experiment={name}{extra}"
    path = directory / "experiment" / f"{name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(form.experiment_yaml(config, title, command))
    return path, command


# -- what the pages show ------------------------------------------------------------------------
CAMERA = Group("camera", "camera", ("ideal", "microscope"), "ideal")
ACTUATOR = Group("actuator", "actuators", ("ideal", "piezo"), "ideal")
MATERIAL = Group("object", "material", ("paper", "hydrogel", "cell"), "paper")

SCENE = [
    # camera (paper Fig. 14: focal length before and after, Zc, position, pixel size, resolution)
    Param("camera.focal_length", "focal length before", "mm", 1e3, 4, 60, 0.5),
    Param("camera.zoom.focal_length", "focal length after", "mm", 1e3, 4, 60, 0.5),
    Param("camera.position", "camera z", "mm", 1e3, 10, 100, 0.1, index=2),
    Param("camera.zoom.distance", "Zc after", "mm", 1e3, 10, 100, 0.01),
    Param("camera.position", "camera x", "mm", 1e3, 0, 10, 0.01, index=0),
    Param("camera.position", "camera y", "mm", 1e3, -3, 3, 0.01, index=1),
    Param("camera.pixel_size", "pixel size", "um", 1e6, 0.5, 10, 0.1),
    Param("camera.resolution", "width", "px", 1, 200, 2000, 10, index=0, kind="int"),
    Param("camera.resolution", "height", "px", 1, 200, 2000, 10, index=1, kind="int"),
    Param("camera.autofocus.method", "autofocus (with a lens)", "", kind="choice", options=("none", "sweep", "hill_climb")),
    Param("camera.autofocus.start_offset", "focus start offset", "um", 1e6, -500, 500, 5),
    # gripper, jaws, plunger
    Param("gripper.position", "gripper x", "mm", 1e3, -2, 6, 0.01, index=0),
    Param("gripper.position", "gripper y", "mm", 1e3, -3, 3, 0.01, index=1),
    Param("gripper.angle", "gripper angle", "rad", 1, -0.5, 0.5, 0.01),
    Param("gripper.jaw_gap", "jaw gap (each jaw to axis)", "um", 1e6, 260, 600, 1),
    Param("gripper.plunger_position", "plunger stroke", "um", 1e6, 0, 1200, 10),
    # object
    Param("object.position", "object x", "mm", 1e3, 3, 7, 0.01, index=0),
    Param("object.position", "object y", "mm", 1e3, -2, 2, 0.01, index=1),
    Param("object.diameter", "object diameter", "um", 1e6, 100, 1000, 5),
    Param("object.stiffness", "object stiffness", "N/m", 1, 0.1, 20, 0.1),
]


def controller_params(stage: str) -> list[Param]:
    return [Param(f"controller.{stage}.gains.{g}", g, "") for g in ("kp", "ki", "kd")]


def controller_groups(config) -> list[Group]:
    """A type selector per stage, its default the one ``config`` (the shipped defaults) uses."""
    from mvsim.control.controllers import STAGE_CHOICES

    return [Group(f"controller/{s}", f"{s} controller", STAGE_CHOICES[s], getattr(config.controller, s).name) for s in ("gripper", "jaw", "force")]


STAGES = tuple(s.name for s in Stage)
STAGE_LABELS = {s: s.replace("_", " ") for s in STAGES}
START = Group("start", "start (conf/start)", (NONE, "paper", "below"), NONE, added=True)

RUN = [
    Param("sample_hz", "sample frequency", "Hz", 1, 5, 100, 1),
    Param("seed", "seed", "", kind="int"),
    Param("record.images", "record frames", "", kind="choice", options=("all", "none", "2", "5", "10")),
    Param("vbfm.calibration", "calibration: auto, paper or a calibration.json", "", kind="text"),
]
CALIBRATION_VELOCITY = Param("calibration.jaw_velocity", "jaw velocity", "um/s", 1e6)
CAMERA_CONTROL_DURATION = Param("camera_control.duration", "camera control duration", "s", 1, 0.05, 2, 0.05)
CAMERA_MORE = [
    Param("camera.noise_std", "noise std", "grey", 1, 0, 20, 0.5),
    Param("camera.blur_sigma", "blur sigma", "px", 1, 0, 4, 0.1),
]
FORCE = [
    Param("reference_force", "reference force", "uN", 1e6, 10, 120, 1),
    Param("force_control.band", "settling band", "%", 1e2, 0.5, 10, 0.5),
    Param("force_control.settle_time", "settle time", "s", 1, 0.1, 2, 0.1),
    Param("hold.duration", "hold duration", "s", 1, 0, 10, 0.5),
    Param("hold.regulate", "regulate while holding", "", kind="switch"),
    Param("release.opening", "release opening", "um", 1e6, 20, 300, 5),
    Param("release.jaw_velocity", "release jaw velocity", "um/s", 1e6, 20, 1000, 10),
    Param("release.plunger_velocity", "plunger velocity", "um/s", 1e6, 100, 2000, 50),
]
