"""The Simulation tab: summary, Run and Cancel, a lamp per stage, the debug stops, the live frame.

A lamp lights green once the episode has passed its stage (the next stage
began, or the run ended after it), amber while the stage runs, red where it
failed, orange where a cancelled run stopped; the final state is read back from the run's ``metrics.json``, the
same file every other command reads.
"""

from __future__ import annotations

from nicegui import ui

import mvsim
from mvsim.app import params as P
from mvsim.app.widgets import JobControls, Page, jpeg_url, testid
from mvsim.app.worker import Job

LAMP = {"idle": "grey-5", "running": "amber-7", "passed": "green-6", "failed": "red-6", "interrupted": "orange-9"}


class SimulationTab:
    def __init__(self, page: Page):
        self.page = page
        self.controls = JobControls(self.poll, 0.1)
        self.stop_after: str | None = None
        self.switches: dict[str, ui.switch] = {}
        self.lamps: dict[str, ui.icon] = {}
        self.state = {s: "idle" for s in P.STAGES}

    def build(self) -> None:
        with ui.row().classes("w-full no-wrap items-start gap-6"):
            with ui.column().classes("w-[34rem] shrink-0"):
                with ui.card().classes("w-full"):
                    ui.label("Run").classes("text-lg font-bold")
                    self.page.live.view.fields(P.RUN[1:])
                with ui.card().classes("w-full"):
                    with ui.row().classes("w-full items-center"):
                        ui.label("Stages").classes("text-lg font-bold")
                        ui.space()
                        ui.label("Debug: stop after").classes("text-sm text-gray-600")
                    for stage in P.STAGES:
                        with ui.row().classes("w-full items-center no-wrap"):
                            self.lamps[stage] = testid(ui.icon("circle", color=LAMP["idle"], size="sm"), f"lamp-{stage}")
                            self.lamps[stage].props('data-state="idle"')
                            ui.label(P.STAGE_LABELS[stage]).classes("grow")
                            self.switches[stage] = testid(ui.switch(on_change=lambda e, s=stage: self._stop(s, e.value)), f"stop-{stage}")
                    with ui.row().classes("w-full items-center"):
                        self.controls.buttons(self.start, "Run")
                    self.controls.feedback("ready")
                with ui.card().classes("w-full"):
                    ui.label("Summary").classes("text-lg font-bold")
                    self.summary_box = testid(ui.markdown("").classes("text-sm"), "summary")
                    self.config_error = testid(ui.label("").classes("text-red-700 font-bold"), "config-error")
                    self.page.live.general = self.config_error
            with ui.column().classes("grow"):
                with ui.row().classes("items-center gap-8 text-lg"):
                    ui.label("measured force")
                    self.measured = testid(ui.label("-").classes("font-mono font-bold"), "measured-force")
                    ui.label("true force")
                    self.true = testid(ui.label("-").classes("font-mono font-bold"), "true-force")
                    self.clock = testid(ui.label("").classes("font-mono"), "sim-time")
                # No spinner or fade between frames: the latest frame stays until the next one has arrived.
                self.frame = testid(ui.image("").props("no-spinner no-transition").classes("w-[500px] h-[500px] border bg-gray-200"), "live-frame")
                self.run_dir = testid(ui.label("").classes("text-sm font-mono break-all"), "run-dir")
                self.controls.log_box()

    # -- debug -----------------------------------------------------------------------------------
    def _stop(self, stage: str, on: bool) -> None:
        if on:
            self.stop_after = stage
            for s, sw in self.switches.items():
                if s != stage and sw.value:
                    sw.value = False
        elif self.stop_after == stage:
            self.stop_after = None
        self.summary(self.page.live.error)

    def extra(self) -> list[str]:
        return [f"stop_after={self.stop_after}"] if self.stop_after else []

    # -- summary ---------------------------------------------------------------------------------
    def summary(self, error) -> None:
        c = self.page.config
        if not hasattr(self, "summary_box"):
            return
        gains = {s: mvsim.gains(c, s) for s in ("gripper", "jaw", "force")}
        lines = [
            f"- camera **{self.page.form.choice['camera']}**: f {c.camera.focal_length * 1e3:.1f} mm, zoom to {c.camera.zoom.focal_length * 1e3:.1f} mm, "
            f"{c.camera.resolution[0]} x {c.camera.resolution[1]} px of {c.camera.pixel_size * 1e6:.2f} um",
            f"- object {c.object.diameter * 1e6:.0f} um, {c.object.stiffness:.4g} N/m; actuators **{self.page.form.choice['actuator']}**",
            f"- sample frequency **{c.sample_hz:g} Hz**; calibration `{c.vbfm.calibration}`",
            *(f"- {s}: **{getattr(c.controller, s).name}** kp {g.kp:.4g}, ki {g.ki:.4g}, kd {g.kd:.4g}" for s, g in gains.items()),
            f"- reference force **{c.reference_force * 1e6:.1f} uN**, hold {c.hold.duration:g} s, release opening {c.release.opening * 1e6:.0f} um",
            f"- stop after: **{P.STAGE_LABELS[self.stop_after] if self.stop_after else 'none (every stage)'}**",
            "",
            f"`{self.page.command(self.extra())}`",
        ]
        if error is not None:
            # The summary is the last valid config's; the run waits for the field to be fixed.
            lines = [f"**Not ready: {error}** (below: the last valid settings)", "", *lines]
        self.summary_box.content = "\n".join(lines)
        if not self.controls.running:
            self.controls.run_button.enable() if error is None else self.controls.run_button.disable()
            if error is not None:
                self.controls.status.text = f"not ready: {error}"
            elif self.controls.status.text.startswith("not ready"):
                self.controls.status.text = "ready"  # a finished run's status stays until the next run

    # -- running ---------------------------------------------------------------------------------
    def _lamp(self, stage: str, state: str) -> None:
        self.state[stage] = state
        lamp = self.lamps[stage]
        lamp.props(f'color={LAMP[state]} data-state="{state}"')

    def start(self) -> None:
        if self.page.live.error is not None or self.controls.running:
            return
        for s in P.STAGES:
            self._lamp(s, "idle")
        run_dir = self.page.new_run_dir()
        self.controls.started(Job(self.page.overrides() + self.extra(), run_dir).start(), "starting")
        self.run_dir.text = f"run directory: {run_dir}"

    def _planned(self) -> list[str]:
        stages = list(P.STAGES)
        return stages[: stages.index(self.stop_after) + 1] if self.stop_after else stages

    async def poll(self) -> None:
        if self.controls.job is None:
            return
        live = self.controls.poll()
        if live.jpeg is not None:
            self.frame.set_source(jpeg_url(live.jpeg))
            live.jpeg = None
        if live.t is not None:
            self.clock.text = f"t = {live.t:.2f} s"
            self.measured.text = "-" if live.measured_force is None else f"{live.measured_force * 1e6:.2f} uN"
            self.true.text = "-" if live.true_force is None else f"{live.true_force * 1e6:.2f} uN"
        planned = self._planned()
        if live.phase == "calibration":
            self.controls.status.text = f"calibrating first ({live.stage.replace('_', ' ')})"
        elif live.stages:
            current = live.stages[-1]
            for s in live.stages[:-1]:
                self._lamp(s, "passed")
            self._lamp(current, "running")
            self.controls.status.text = f"running: {P.STAGE_LABELS.get(current, current)}"
            self.controls.progress.value = (planned.index(current) if current in planned else 0) / len(planned)
        if live.end is not None:
            await self._ended(live)

    async def _ended(self, live) -> None:
        run = mvsim.load(live.end["run_dir"])
        if run.status in ("missing", "broken"):
            # Rejected before a directory was claimed, or stopped while the worker started: the worker's word.
            run.status, run.reason = live.end["status"], live.end.get("reason")
        metrics = run.metrics or {}
        failed = metrics.get("failed_stage")
        # An interrupted run's metrics.json names only where it stopped: the stages seen live came before.
        ran = set(metrics.get("stages") or live.stages)
        # A cancelled run stopped in the last stage it began: that one did not pass.
        began = [s for s in P.STAGES if s in ran]
        stopped = began[-1] if run.status == "interrupted" and began else None
        for s in P.STAGES:
            state = "failed" if s == failed else "interrupted" if s == stopped else "passed" if s in ran else "idle"
            self._lamp(s, state)
        passed = [s for s in P.STAGES if self.state[s] == "passed"]
        self.controls.progress.value = len(passed) / len(self._planned())
        self.controls.status.text = f"{run.status}" + (f": {run.reason}" if run.reason else "")
        self.controls.ended()
        await self.page.ran(run.path)
