"""NiceGUI pieces the pages share: a form's fields, images, figures, the header."""

from __future__ import annotations

import base64
import io
import threading
from pathlib import Path
from typing import Callable, Protocol

import cv2
import numpy as np
from nicegui import ui

from mvsim.app.params import Form, Group, Param

FIGURES = threading.Lock()  # pyplot keeps global state: one figure is drawn at a time, whichever thread draws it
PAGES = (("/", "Main app"), ("/preview", "Image Generation Simulator"), ("/sweeps", "Sweeps"))


def header(current: str) -> None:
    with ui.header().classes("items-center gap-6 py-2 bg-slate-800"):
        ui.label("mvsim").classes("text-xl font-bold")
        for path, title in PAGES:
            link = ui.link(title, path).classes("text-white no-underline" + (" font-bold underline" if path == current else " opacity-80"))
            link.props(f'data-testid="nav-{path.strip("/") or "main"}"')


def testid(element, name: str):
    """Mark ``element`` for the browser tests (``[data-testid=name]``)."""
    return element.props(f'data-testid="{name}"')


def data_url(image: np.ndarray, fmt: str = ".png", quality: int = 90) -> str:
    """``image`` (mono8 or BGR) as a data URL: PNG is exact, JPEG small."""
    params = [cv2.IMWRITE_JPEG_QUALITY, quality] if fmt == ".jpg" else []
    ok, buf = cv2.imencode(fmt, image, params)
    if not ok:
        raise RuntimeError(f"{fmt} encoding failed")
    return jpeg_url(buf.tobytes(), "png" if fmt == ".png" else "jpeg")


def jpeg_url(data: bytes, kind: str = "jpeg") -> str:
    return f"data:image/{kind};base64,{base64.b64encode(data).decode()}"


def figure_url(fig) -> str:
    """A matplotlib figure as a PNG data URL (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return jpeg_url(buf.getvalue(), "png")


def _number(text) -> float | None:
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


class FormView:
    """The fields of a :class:`~mvsim.app.params.Form`; ``on_change()`` after every edit.

    A field keeps what the user typed; a slider beside it moves with it. The
    page calls :meth:`show` with the texts and the errors of the latest config.
    A field is drawn with ``texts()``'s text (the page's config as it starts): the first
    validation then has nothing to write into a field the user may already be typing in.
    """

    def __init__(self, form: Form, on_change: Callable[[], None], texts: Callable[[], dict[str, str]]):
        self.form, self.on_change, self.texts = form, on_change, texts
        self._initial: dict[str, str] | None = None
        self.inputs: dict[str, ui.input] = {}
        self.sliders: dict[str, ui.slider] = {}
        self.selects: dict[str, ui.select] = {}
        self._quiet = False

    # -- drawing ---------------------------------------------------------------------------------
    def group(self, g: Group) -> ui.select:
        sel = ui.select(list(g.options), label=g.label, value=self.form.choice[g.name], on_change=lambda e, g=g: self._choose(g, e.value))
        testid(sel.classes("w-48"), f"group-{g.name}")
        self.selects[g.name] = sel
        return sel

    def field(self, p: Param) -> None:
        label = f"{p.label} [{p.unit}]" if p.unit else p.label
        if self._initial is None:
            self._initial = self.texts()
        text = self._initial[p.id]
        with ui.row().classes("w-full items-start no-wrap gap-2"):
            if p.kind == "choice":
                options = list(p.options) + ([text] if text and text not in p.options else [])
                inp = ui.select(options, label=label, value=text or None, new_value_mode="add-unique", on_change=lambda e, p=p: self._edit(p, str(e.value)))
            elif p.kind == "switch":
                inp = ui.select(["true", "false"], label=label, value=text or None, on_change=lambda e, p=p: self._edit(p, str(e.value)))
            else:
                inp = ui.input(label, value=text, on_change=lambda e, p=p: self._edit(p, e.value)).props("dense")
            testid(inp.classes("w-44" if p.slider else "w-64"), f"field-{p.id}")
            self.inputs[p.id] = inp
            if p.slider:
                x = _number(text)
                start = x if x is not None and p.lo <= x <= p.hi else None
                s = ui.slider(min=p.lo, max=p.hi, step=p.step, value=start, on_change=lambda e, p=p: self._slide(p, e.value)).classes("grow pt-3")
                s.props("dense")
                self.sliders[p.id] = s

    def fields(self, params: list[Param]) -> None:
        for p in params:
            self.field(p)

    # -- events ----------------------------------------------------------------------------------
    def _choose(self, g: Group, value: str) -> None:
        if self._quiet or value is None:
            return
        self.form.choose(g.name, value)
        self.on_change()

    def _edit(self, p: Param, text: str) -> None:
        if self._quiet:
            return
        self.form.edited[p.id] = "" if text is None else str(text)
        s = self.sliders.get(p.id)
        if s is not None:
            x = _number(text)
            if x is not None and p.lo <= x <= p.hi:
                self._quiet = True
                try:
                    s.value = x
                finally:
                    self._quiet = False
        self.on_change()

    def _slide(self, p: Param, value: float) -> None:
        if self._quiet or value is None:
            return
        self.inputs[p.id].value = f"{value:.6g}"  # its own change event records the edit

    # -- showing ---------------------------------------------------------------------------------
    def show(self, texts: dict[str, str] | None, errors: dict[str, str]) -> None:
        """Put ``texts`` (None: leave the fields) and the errors by field id (others cleared)."""
        self._quiet = True
        try:
            for pid, inp in self.inputs.items():
                if texts is not None and pid in texts and inp.value != texts[pid]:
                    inp.value = texts[pid]
                s = self.sliders.get(pid)
                x = _number(texts[pid]) if s is not None and texts is not None and pid in texts else None
                p = self.form.param(pid) if x is not None else None
                if p is not None and p.lo <= x <= p.hi:  # text that is no number, or off the slider's range, leaves it where it was
                    s.value = x
                inp.error = errors.get(pid)
            for name, sel in self.selects.items():
                if sel.value != self.form.choice[name]:
                    sel.value = self.form.choice[name]
                sel.error = errors.get(name)
        finally:
            self._quiet = False


class LiveForm:
    """A form whose every edit is composed and validated off the event loop, the latest edit winning.

    ``work(overrides)`` runs in a worker thread and returns (config or None,
    ConfigError or None, anything); ``done(result)`` then runs on the page with
    that tuple, after the fields show the config's values and the error.
    Edits made while ``work`` runs are folded into one more call.
    """

    def __init__(self, form: Form, work: Callable, done: Callable, config):
        self.form, self.work, self.done, self.config = form, work, done, config
        self.view = FormView(form, self.changed, lambda: form.texts(self.config))
        self.error = None
        self.general = None  # a label for errors on keys without a field
        self._busy = self._dirty = False

    def overrides(self) -> list[str]:
        return self.form.overrides(self.config)

    def changed(self) -> None:
        if self._busy:
            self._dirty = True
            return
        from nicegui import background_tasks

        # Busy from now, not from when the task first runs: an edit that comes before it starts (a
        # field cleared, then typed into) is folded into it, rather than a second task whose older
        # result could land last and leave the page showing a stale error.
        self._busy = True
        background_tasks.create(self._refresh())

    async def _refresh(self) -> None:
        from nicegui import run

        try:
            while True:
                self._dirty = False
                early = self.form.field_error()
                # A field that holds no value is said at once, in its units; the last good config stays shown, marked stale.
                result = (None, early, None) if early is not None else await run.io_bound(self.work, self.overrides())
                config, self.error = result[0], result[1]
                if config is not None:
                    self.config = config
                self._show()
                self.done(result)
                if not self._dirty:
                    break
        finally:
            self._busy = False

    def _show(self) -> None:
        errors: dict[str, str] = {}
        general = ""
        if self.error is not None:
            ids = self.form.field_of(self.error.key)
            errors = {pid: self.form.message_for(pid, self.error) for pid in ids}
            general = "" if ids else str(self.error)
        if self.general is not None:
            self.general.text = general
        self.view.show(self.form.texts(self.config), errors)


class JobControls:
    """Run and Cancel, a status line, a progress bar and a log for a :class:`~mvsim.app.worker.Job`.

    The page draws the pieces where it wants them (:meth:`buttons`, :meth:`feedback`);
    ``poll()`` is called every ``interval`` s while a job runs.
    """

    def __init__(self, poll: Callable, interval: float, name: str = ""):
        self.job = None
        self._poll, self._interval, self._name = poll, interval, name

    def buttons(self, start: Callable, label: str) -> None:
        self.run_button = testid(ui.button(label, icon="play_arrow", on_click=start), f"{self._name}run")
        self.cancel_button = testid(ui.button("Cancel", icon="stop", color="red", on_click=self.cancel).props("outline"), f"{self._name}cancel")
        self.cancel_button.disable()
        self.timer = ui.timer(self._interval, self._poll, active=False)

    def feedback(self, status: str) -> None:
        self.status = testid(ui.label(status).classes("font-bold"), f"{self._name}status")
        self.progress = testid(ui.linear_progress(value=0, show_value=False).props("size=12px instant-feedback"), f"{self._name}progress")

    def log_box(self, height: str = "h-48") -> None:
        self.log = ui.log(max_lines=300).classes(f"w-full {height} text-xs")

    @property
    def running(self) -> bool:
        return self.job is not None and self.job.running

    def started(self, job, status: str) -> None:
        self.job = job
        ui.context.client.on_delete(job.detach)  # the tab closed: the job finishes unseen
        self.status.text = status
        self.progress.value = 0
        self.log.clear()
        self.run_button.disable()
        self.cancel_button.enable()
        self.timer.activate()

    def cancel(self) -> None:
        if self.job is not None:
            self.job.cancel()
            self.status.text = "cancelling"

    def poll(self):
        """The job's :class:`~mvsim.app.worker.Live`, its log lines moved to the log box."""
        live = self.job.poll()
        for line in live.log:
            self.log.push(line)
        live.log.clear()
        return live

    def ended(self) -> None:
        self.timer.deactivate()
        self.cancel_button.disable()
        self.run_button.enable()
        self.job = None


class Page(Protocol):
    """What a tab uses of the page it is on (:class:`mvsim.app.main_page.MainPage`): the tabs sit below the page."""

    out: Path
    form: Form
    live: LiveForm

    @property
    def config(self): ...

    def overrides(self) -> list[str]: ...

    def new_run_dir(self) -> Path: ...

    def command(self, extra: list[str]) -> str: ...

    async def ran(self, run_dir: Path) -> None: ...
