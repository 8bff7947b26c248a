"""The Sweeps page: the shipped experiments, one run as ``mvsim -m experiment=NAME`` with a progress bar, and its report.

Progress is read from the sweep's manifest and its jobs' ``status.json``
(:func:`mvsim.runner.sweep.job_outcomes`), the files ``mvsim`` itself writes.
"""

from __future__ import annotations

import datetime as _dt
import secrets
from pathlib import Path

from nicegui import ui

import mvsim
from mvsim.app import safety
from mvsim.app.widgets import JobControls, header, testid
from mvsim.app.worker import Job
from mvsim.data.rundir import Status
from mvsim.runner import sweep


class SweepsPage:
    def __init__(self, out: Path, reports: Path):
        self.out, self.reports = out, reports
        self.controls = JobControls(self.poll, 0.5, "sweep-")
        self.experiments = mvsim.experiments()

    def build(self) -> None:
        header("/sweeps")
        with ui.column().classes("w-full p-4 gap-3"):
            ui.label("Experiments (conf/experiment)").classes("text-lg font-bold")
            rows = [{"name": k, "about": v} for k, v in self.experiments.items()]
            self.table = testid(ui.table(columns=[{"name": "name", "label": "experiment", "field": "name", "align": "left"},
                                                  {"name": "about", "label": "what it shows", "field": "about", "align": "left"}],
                                         rows=rows, row_key="name", selection="single").props("dense wrap-cells").classes("max-w-5xl"), "experiments")
            with ui.row().classes("items-end gap-4"):
                self.extra = testid(ui.input("extra overrides (space-separated)", placeholder="sample_hz=20 record.images=none").classes("w-[32rem]"), "sweep-extra")
                self.controls.buttons(self.start, "Run sweep")
            self.controls.feedback("choose an experiment")
            self.report_link = testid(ui.link("", "#", new_tab=True), "sweep-report")
            self.report_link.visible = False
            self.controls.log_box("h-64")

    def start(self) -> None:
        if self.controls.running:
            return
        chosen = self.table.selected
        if not chosen:
            self.controls.status.text = "choose an experiment first"
            return
        name = chosen[0]["name"]
        try:
            extra = safety.sweep_overrides(self.extra.value or "", self.out)
        except ValueError as exc:
            self.extra.error = str(exc)
            self.controls.status.text = f"not started: {exc}"
            return
        self.extra.error = None
        stamp = f"{_dt.datetime.now():%Y-%m-%d/%H-%M-%S}-{secrets.token_hex(3)}"
        sweep_dir = self.out / "app" / "multirun" / f"{stamp}-{name}"
        report = self.reports / f"{stamp.replace('/', '_')}-{name}"
        self.name = name
        self.report_link.visible = False
        self.controls.started(Job([f"experiment={name}", *extra], sweep_dir, kind="sweep", report=report).start(), f"{name}: starting in {sweep_dir}")

    def poll(self) -> None:
        if self.controls.job is None:
            return
        out = self.controls.job.out
        live = self.controls.poll()
        outcomes = sweep.job_outcomes(out) or []
        done = sum(1 for o in outcomes if o.status not in (Status.running.value, "missing"))
        if outcomes:
            self.controls.progress.value = done / len(outcomes)
            self.controls.status.text = f"{self.name}: {done} of {len(outcomes)} runs done"
        if live.end is None:
            return
        self.controls.ended()
        end = live.end
        text, _ = sweep.summary(outcomes) if outcomes else (end.get("reason") or "no jobs", 0)
        self.controls.status.text = f"{self.name}: {end['status']}: {text}"
        if end.get("report"):
            rel = Path(end["report"]).relative_to(self.reports)
            self.report_link.text = f"open the report ({rel}/index.html)"
            self.report_link.props(f'href="/reports/{rel.as_posix()}/index.html"')
            self.report_link.visible = True


def page(out: Path, reports: Path) -> None:
    SweepsPage(out, reports).build()
