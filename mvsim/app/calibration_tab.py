"""The Calibration tab (paper Fig. 10): squeeze at a jaw velocity, fit F = k L + b, use the line.

The calibration is ``mvsim task=calibration`` with the page's parameters, in
its own run directory; its ``calibration.json`` is what "use this
calibration" hands to the episode (``vbfm.calibration=PATH``).
"""

from __future__ import annotations

from nicegui import run, ui

import mvsim
from mvsim.app import params as P
from mvsim.app.widgets import FIGURES, JobControls, Page, figure_url, testid
from mvsim.app.worker import Job
from mvsim.schema import ConfigError
from mvsim.vision import vbfm


def _figure(run_dir):
    """The F-vs-L scatter with the fitted line and the paper's Eq. 6, and the fit (worker thread)."""
    from mvsim.reporting import figures

    r = mvsim.load(run_dir)
    cal = r.calibration
    gap, force = vbfm.squeeze_pairs(r.to_pandas(units=False))
    with FIGURES:
        fig = figures.calibration_fit(gap, force, cal.slope_N_per_m, cal.intercept_N, (vbfm.PAPER.slope_N_per_m, vbfm.PAPER.intercept_N))
        return cal, figure_url(fig)


class CalibrationTab:
    def __init__(self, page: Page):
        self.page = page
        self.controls = JobControls(self.poll, 0.3, "cal-")
        self.result = None  # the calibration.json of the last calibration that completed

    def build(self) -> None:
        with ui.row().classes("w-full items-end gap-4"):
            v = self.page.config.calibration.jaw_velocity
            self.velocity = testid(ui.input("jaw velocity [um/s]", value=f"{v * 1e6:g}").classes("w-40"), "cal-velocity")
            self.controls.buttons(self.start, "Run calibration")
            self.use_button = testid(ui.button("Use this calibration", icon="check", on_click=self.use).props("outline"), "cal-use")
            self.use_button.disable()
        self.controls.feedback("The squeeze runs with the parameters of the other tabs (camera, object, gripper).")
        self.fit = testid(ui.label("").classes("font-mono"), "cal-fit")
        with ui.row().classes("w-full no-wrap items-start gap-6"):
            self.image = testid(ui.image("").classes("w-[720px] shrink-0"), "cal-figure")
            with ui.column().classes("grow"):
                self.controls.log_box("h-64")

    def overrides(self) -> list[str]:
        v = P.override_value(P.CALIBRATION_VELOCITY, str(self.velocity.value or ""))
        return [*self.page.overrides(), f"{P.CALIBRATION_VELOCITY.key}={v}", "task=calibration"]

    def start(self) -> None:
        if self.controls.running:
            return
        overrides = self.overrides()
        try:
            mvsim.configure(overrides)
        except ConfigError as exc:
            self.velocity.error = str(exc) if exc.key == "calibration.jaw_velocity" else None
            self.controls.status.text = f"not started: {exc}"
            return
        self.velocity.error = None
        run_dir = self.page.new_run_dir()
        self.controls.started(Job(overrides, run_dir).start(), f"calibrating in {run_dir}")

    async def poll(self) -> None:
        job = self.controls.job
        if job is None:
            return
        live = self.controls.poll()
        if live.end is None:
            if live.stage:
                self.controls.status.text = f"calibrating: {live.stage.replace('_', ' ')}, t = {live.t:.2f} s"
            return
        self.controls.ended()
        if live.end["status"] != "completed":
            self.controls.status.text = f"calibration {live.end['status']}: {live.end.get('reason')}"
            return
        cal, url = await run.io_bound(_figure, job.out)
        self.result = job.out / "calibration.json"
        self.image.set_source(url)
        self.fit.text = (f"F = {cal.slope_N_per_m:.4f} L + {cal.intercept_N:.7f}  (N, m)   r2 = {cal.r2:.6f}   n = {cal.n_points}   "
                         f"slope vs stiffness {(-cal.slope_N_per_m / self.page.config.object.stiffness - 1) * 100:+.3f} %")
        self.controls.status.text = f"wrote {self.result}"
        self.controls.progress.value = 1.0
        self.use_button.enable()

    def use(self) -> None:
        if self.result is None:
            return
        self.page.form.edited["vbfm.calibration"] = str(self.result)
        self.page.live.changed()
        self.controls.status.text = f"episodes now use {self.result} (vbfm.calibration)"
