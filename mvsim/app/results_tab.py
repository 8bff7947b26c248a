"""The Results tab (paper Fig. 21): a page per stage with its metrics and a choice of figures.

The metrics are the run's ``metrics.json``; the figures are drawn from its
``state.mcap``: the report's figure of the stage, or any recorded field over
the stage, measured beside true where both exist.
"""

from __future__ import annotations

import math
from pathlib import Path

from nicegui import run, ui

import mvsim
from mvsim.app import params as P
from mvsim.app.widgets import FIGURES, Page, figure_url, testid
from mvsim.schema import fields

REPORT_FIGURE = "the report's figure"


def _report_figure(stage: str, df, config):
    from mvsim.reporting import figures

    if stage == "gripper_position":
        return figures.gripper_responses({"this run": df})
    if stage == "camera_control":
        return figures.camera_control(df)
    if stage == "jaw_position":
        return figures.jaw_closing({"this run": df})
    if stage in ("force_control", "hold"):
        return figures.force_response(df, config.reference_force, config.force_control.band)
    return figures.release(df)


def _field_figure(stage: str, df, name: str):
    import matplotlib.pyplot as plt

    rows = df[df["stage"] == stage]
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    unit = fields.unit(name)
    scale, shown = {"m": (1e6, "um"), "N": (1e6, "uN")}.get(unit, (1.0, unit))
    other = name.replace("measured.", "true.", 1) if name.startswith("measured.") else name.replace("true.", "measured.", 1)
    ax.plot(rows["t"], rows[name].astype(float) * scale, label=name)
    if other != name and other in rows and rows[other].notna().any():
        ax.plot(rows["t"], rows[other].astype(float) * scale, "--", label=other)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"{name.split('.', 1)[-1]} ({shown})" if shown and shown != "-" else name)
    ax.set_title(f"{P.STAGE_LABELS[stage]}: {fields.field(name)[1] if fields.field(name) else name}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _draw(run_dir: Path, stage: str, choice: str):
    """The figure's data URL (worker thread)."""
    r = mvsim.load(run_dir)
    df = r.to_pandas(units=False)
    if df.empty or "stage" not in df or not (df["stage"] == stage).any():
        return None
    with FIGURES:
        fig = _report_figure(stage, df, r.config) if choice == REPORT_FIGURE else _field_figure(stage, df, choice)
        return figure_url(fig)


def _load(run_dir: Path):
    """The run and its state, one column per field (worker thread)."""
    r = mvsim.load(run_dir)
    return r, r.to_pandas(units=False)


def _numeric_fields(df, stage: str) -> list[str]:
    rows = df[df["stage"] == stage]
    out = []
    for name in rows.columns:
        if name in ("t", "stage") or not (name.startswith("measured.") or name.startswith("true.") or name.startswith("command.") or name.startswith("controller.")):
            continue
        col = rows[name]
        if col.notna().any() and col.map(lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)).all():
            out.append(name)
    return out


def _value(v) -> str:
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.4g}"
    if isinstance(v, (list, dict)):
        return ", ".join(_value(x) for x in v) if isinstance(v, list) else str(v)
    return "-" if v is None else str(v)


class ResultsTab:
    def __init__(self, page: Page):
        self.page = page
        self.run_dir: Path | None = None
        self.df = None

    def build(self) -> None:
        with ui.row().classes("w-full items-end gap-4"):
            self.dir = testid(ui.input("run directory").classes("w-[44rem]"), "results-dir")
            testid(ui.button("Open", on_click=lambda: self.open(Path(self.dir.value))), "results-open")
        self.status = testid(ui.label("").classes("font-bold"), "results-status")
        with ui.tabs() as tabs:
            tab = {s: testid(ui.tab(P.STAGE_LABELS[s]), f"results-tab-{s}") for s in P.STAGES}
        self.tables, self.selects, self.images = {}, {}, {}
        with ui.tab_panels(tabs, value=tab[P.STAGES[0]]).classes("w-full"):
            for s in P.STAGES:
                with ui.tab_panel(tab[s]):
                    with ui.row().classes("w-full no-wrap items-start gap-6"):
                        self.tables[s] = testid(ui.table(columns=[{"name": "metric", "label": "metric", "field": "metric", "align": "left"},
                                                                  {"name": "value", "label": "value", "field": "value", "align": "right"}],
                                                         rows=[], row_key="metric").props("dense flat").classes("w-[26rem] shrink-0"), f"metrics-{s}")
                        with ui.column().classes("grow"):
                            self.selects[s] = testid(ui.select([REPORT_FIGURE], value=REPORT_FIGURE, label="figure",
                                                               on_change=lambda e, s=s: self.draw(s)).classes("w-96"), f"figure-{s}")
                            self.images[s] = testid(ui.image("").classes("w-[760px]"), f"figure-image-{s}")

    async def open(self, run_dir: Path) -> None:
        self.dir.value = str(run_dir)
        self.status.text = "reading"
        try:
            r, self.df = await run.io_bound(_load, Path(run_dir))
        except (OSError, ValueError, KeyError) as exc:  # a reader that gives up says so, never leaves "reading"
            self.status.text = f"{Path(run_dir).name}: cannot be read ({type(exc).__name__}: {exc})"
            return
        if not self.df.empty and "stage" not in self.df:
            self.df = self.df.iloc[0:0]  # a damaged state without its stages: nothing to draw
        self.run_dir = r.path
        self.status.text = f"{r.path.name}: {r.status}" + (f" ({r.reason})" if r.reason else "")
        metrics = r.metrics or {}
        for s in P.STAGES:
            m = metrics.get(s) or {}
            rows = [{"metric": k, "value": _value(v)} for k, v in m.items()] if isinstance(m, dict) else []
            self.tables[s].rows = rows or [{"metric": "(not reached)", "value": ""}]
            self.tables[s].update()
            names = _numeric_fields(self.df, s) if not self.df.empty else []
            self.selects[s].options = [REPORT_FIGURE, *names]
            self.selects[s].update()
            self.images[s].set_source("")
        self.draw(*[s for s in P.STAGES if (self.df["stage"] == s).any()] if not self.df.empty else [])

    def draw(self, *stages: str) -> None:
        """Draw the chosen figure of each of ``stages``, one after the other, off the event loop."""
        from nicegui import background_tasks

        async def go() -> None:
            for stage in stages:
                url = await run.io_bound(_draw, self.run_dir, stage, self.selects[stage].value)
                self.images[stage].set_source(url or "")

        if self.run_dir is not None and stages:
            background_tasks.create(go())
