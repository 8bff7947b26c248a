"""The main app (paper Sec. 4, Fig. 15-21): parameters, controllers, simulation and debug, playback, calibration, results.

One :class:`MainPage` per browser tab: its form, its runs, its calibration.
The parameters are the config groups' (camera, gripper, actuators, object,
controllers per stage, force, hold, release); every edit is composed and
validated as ``mvsim`` would, and the gains shown are the ones the run will
use (the presets at the sample frequency, unless typed in).
"""

from __future__ import annotations

import shlex
from pathlib import Path

from nicegui import ui

import mvsim
from mvsim.app import dynamic_params as D
from mvsim.app import params as P
from mvsim.app.calibration_tab import CalibrationTab
from mvsim.app.playback_tab import PlaybackTab
from mvsim.app.results_tab import ResultsTab
from mvsim.app.simulation_tab import SimulationTab
from mvsim.app.widgets import LiveForm, header, testid
from mvsim.schema import ConfigError

MODEL = [p for p in P.SCENE if p.key.startswith("object.") and p.index is None]
INITIAL = [p for p in P.SCENE if p.key.startswith("gripper.") or (p.key == "object.position")]
CAMERA = [p for p in P.SCENE if p.key.startswith("camera.")] + P.CAMERA_MORE + [P.CAMERA_CONTROL_DURATION]
GAINS = {s: P.controller_params(s) for s in ("gripper", "jaw", "force")}
# The paper's introduction to its simulator (Sec. 2 and 4): what each tab sets and what a run does.
GUIDE = """
### mvsim: the vision-based manipulator simulator (Yu and Hao, *Actuators* 2023, 12(2), 78)

A two-jaw microgripper grasps, holds and releases a ~500 um soft object. Every loop is closed
through the camera: the controllers see only the rendered frames, and the force is measured from
the object's deformation in the images (vision-based force measurement, VBFM, Eq. 6).

**The episode**, one stage after the other (Sec. 3):
1. *gripper position*: the stage brings the tips' centre onto the object (Table 1);
2. *camera control*: the camera zooms in, raising the resolution (Table 2);
3. *jaw position*: the jaws close until the images show contact (Table 3);
4. *force control*: the jaws squeeze to the reference force, read from the images (Table 4);
5. *hold*: the force is held;
6. *release*: the jaws open, and the plunger pushes the object off the tip it sticks to.

**The tabs**: *Model* (the object's material and size, the actuators), *Initialization* (where
the gripper and the object start), *Camera* (camera and zoom), *Controllers* (each stage's
controller and gains), *Force, hold, release*; *Simulation* runs it, with a lamp per stage and
the debug stops (stop after a stage); *Playback* shows the recorded frames, *Calibration* fits
Eq. 6, *Results* draws the responses. *Reset* puts every field back to the paper's scenario.

Everything here is also the command line: the Simulation tab shows the `mvsim` command that
runs the same episode, and every run is an ordinary run directory.
"""
SAMPLE_HZ = P.RUN[0]


def _work(overrides: list[str]):
    try:
        return mvsim.configure(overrides), None, None
    except ConfigError as exc:
        return None, exc, None


class MainPage:
    def __init__(self, out: Path, configs: Path):
        base = mvsim.configure([])
        self.out, self.configs = out, configs
        self.groups = [P.CAMERA, P.ACTUATOR, P.MATERIAL, P.START, D.MOTION, D.MEDIUM, D.TASK, *P.controller_groups(base)]
        params = MODEL + INITIAL + D.FIELDS + CAMERA + [p for g in GAINS.values() for p in g] + P.FORCE + D.RELEASE + P.RUN
        self.form = P.Form(params, self.groups)
        self.live = LiveForm(self.form, _work, self._configured, base)
        self.simulation = SimulationTab(self)
        self.playback = PlaybackTab(self)
        self.calibration = CalibrationTab(self)
        self.results = ResultsTab(self)

    # -- what the other tabs use -------------------------------------------------------------------
    @property
    def config(self):
        return self.live.config

    def overrides(self) -> list[str]:
        """The parameters as the command line's overrides (without the debug stop)."""
        return self.live.overrides()

    def new_run_dir(self) -> Path:
        return mvsim.api.default_run_dir(self.out, "app")

    async def ran(self, run_dir: Path) -> None:
        """A run of this page ended: playback and results show it."""
        await self.playback.open(run_dir)
        await self.results.open(run_dir)

    # -- page ------------------------------------------------------------------------------------
    def build(self) -> None:
        header("/")
        view = self.live.view
        with ui.tabs().classes("w-full bg-slate-100") as tabs:
            names = ["Guide", "Model", "Initialization", "Camera", "Controllers", "Force, hold, release", "Simulation", "Playback", "Calibration", "Results"]
            tab = {n: testid(ui.tab(n), f"tab-{n.split(',')[0].lower()}") for n in names}
        self.tabs = tabs
        with ui.row().classes("w-full justify-end px-4"):
            testid(ui.button("Reset", icon="restart_alt", on_click=self.reset).props("flat"), "reset")
        with ui.tab_panels(tabs, value=tab["Simulation"]).classes("w-full"):
            with ui.tab_panel(tab["Guide"]):
                testid(ui.markdown(GUIDE).classes("max-w-4xl"), "guide")
            with ui.tab_panel(tab["Model"]):
                with ui.row().classes("gap-6 items-start"):
                    with ui.card().classes("w-[32rem]"):
                        ui.label("Object (paper Eq. 6-8)").classes("text-lg font-bold")
                        view.group(P.MATERIAL)
                        ui.label("paper: linear elastic, as Eq. 6 assumes; hydrogel, cell: viscoelastic (conf/object/). A value typed below wins over the preset.").classes("text-sm text-gray-600")
                        view.fields(MODEL)
                    with ui.card().classes("w-[32rem]"):
                        ui.label("Actuators").classes("text-lg font-bold")
                        view.group(P.ACTUATOR)
                        ui.label("ideal: first-order lag to the commanded velocity; piezo: stage and jaws with resonance, hysteresis and creep (conf/actuator/piezo.yaml)").classes("text-sm text-gray-600")
            with ui.tab_panel(tab["Initialization"]):
                with ui.card().classes("w-[32rem]"):
                    ui.label("Initial positions").classes("text-lg font-bold")
                    view.group(P.START)
                    ui.label("A start preset sets the gripper's position; a value typed below wins over it.").classes("text-sm text-gray-600")
                    view.fields(INITIAL)
                with ui.card().classes("w-[32rem]"):
                    ui.label("Moving objects, tracking, pick and place").classes("text-lg font-bold")
                    view.group(D.MOTION)
                    view.group(D.MEDIUM)
                    view.group(D.TASK)
                    ui.label(D.NOTE).classes("text-sm text-gray-600")
                    view.fields(D.FIELDS)
            with ui.tab_panel(tab["Camera"]):
                with ui.card().classes("w-[32rem]"):
                    ui.label("Camera and camera control").classes("text-lg font-bold")
                    view.group(P.CAMERA)
                    view.fields(CAMERA)
            with ui.tab_panel(tab["Controllers"]):
                self._controllers()
            with ui.tab_panel(tab["Force, hold, release"]):
                with ui.card().classes("w-[32rem]"):
                    ui.label("Force control, hold and release").classes("text-lg font-bold")
                    view.fields(P.FORCE + D.RELEASE)
            with ui.tab_panel(tab["Simulation"]):
                self.simulation.build()
            with ui.tab_panel(tab["Playback"]):
                self.playback.build()
            with ui.tab_panel(tab["Calibration"]):
                self.calibration.build()
            with ui.tab_panel(tab["Results"]):
                self.results.build()
        self.live.changed()

    def reset(self) -> None:
        """Every field and choice back to the defaults (the paper's scenario), as a new page would have them."""
        self.form.edited.clear()
        for g in self.groups:
            self.form.choice[g.name] = g.default
        self.live.changed()

    def _controllers(self) -> None:
        view = self.live.view
        self.units: dict[str, ui.label] = {}
        with ui.card().classes("w-[32rem]"):
            ui.label("Sample frequency").classes("text-lg font-bold")
            view.field(SAMPLE_HZ)
            ui.label("The gains follow the presets of each controller (10, 20, 30, 40 Hz, interpolated) "
                     "until you type one in.").classes("text-sm text-gray-600")
        with ui.row().classes("gap-6 items-start"):
            controllers = {g.name: g for g in self.groups if g.name.startswith("controller/")}
            for stage, group in ((s, controllers[f"controller/{s}"]) for s in GAINS):
                with ui.card().classes("w-80"):
                    ui.label({"gripper": "Gripper position", "jaw": "Jaw position", "force": "Force control (and hold)"}[stage]).classes("text-lg font-bold")
                    view.group(group)
                    view.fields(GAINS[stage])
                    self.units[stage] = testid(ui.label("").classes("text-sm text-gray-600"), f"units-{stage}")
                    testid(ui.button("gains from the presets", on_click=lambda s=stage: self._presets(s)).props("flat dense"), f"presets-{stage}")

    def _presets(self, stage: str) -> None:
        for p in GAINS[stage]:
            self.form.edited.pop(p.id, None)
        self.live.changed()

    def _configured(self, result) -> None:
        from mvsim.control.controllers import gain_units

        for stage, label in getattr(self, "units", {}).items():
            label.text = gain_units(stage, getattr(self.config.controller, stage).name)
        self.simulation.summary(self.live.error)

    def command(self, extra: list[str]) -> str:
        return "mvsim " + " ".join(shlex.quote(o) for o in self.overrides() + extra)


def page(out: Path, configs: Path) -> None:
    MainPage(out, configs).build()
