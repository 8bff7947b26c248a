"""The Image Generation Simulator page (paper Sec. 4, Fig. 14).

Every edit composes the config as ``mvsim task=preview`` does
(:func:`mvsim.generate_images`), renders both views and shows the resolutions; an
invalid value is shown at its field with the command line's message. Edits
that arrive while a view is being made are folded into the next one.
"""

from __future__ import annotations

import time
from pathlib import Path

import cv2
from nicegui import run, ui

import mvsim
from mvsim.app import params as P
from mvsim.app import safety
from mvsim.app.widgets import LiveForm, data_url, header, testid
from mvsim.schema import ConfigError

PREVIEW_WIDTH = 1400  # px, the composite image as sent to the page


def _make(overrides: list[str]):
    """(config, None, (preview, image URL, s)) or (None, error, None); runs in a worker thread."""
    t0 = time.perf_counter()
    try:
        p = mvsim.generate_images(overrides)
    except ConfigError as exc:
        return None, exc, None
    except Exception as exc:  # a config that passes validation and still cannot be drawn: say so on the page
        return None, ConfigError("config", f"cannot make the views: {type(exc).__name__}: {exc}"), None
    h, w = p.image.shape[:2]
    small = cv2.resize(p.image, (PREVIEW_WIDTH, int(round(h * PREVIEW_WIDTH / w))), interpolation=cv2.INTER_LINEAR)
    return p.config, None, (p, data_url(small, ".jpg", 88), time.perf_counter() - t0)


class PreviewPage:
    def __init__(self, config_dir: Path):
        self.form = P.Form(P.SCENE, [P.CAMERA])
        self.live = LiveForm(self.form, _make, self.show, mvsim.configure(["task=preview"]))
        self.config_dir = config_dir

    def build(self) -> None:
        header("/preview")
        with ui.row().classes("w-full no-wrap items-start gap-4 p-2"):
            with ui.column().classes("w-[30rem] shrink-0 gap-1"):
                view = self.live.view
                with ui.card().classes("w-full"):
                    ui.label("Camera").classes("text-lg font-bold")
                    view.group(P.CAMERA)
                    view.fields([p for p in P.SCENE if p.key.startswith("camera.")])
                with ui.card().classes("w-full"):
                    ui.label("Gripper, jaws and plunger").classes("text-lg font-bold")
                    view.fields([p for p in P.SCENE if p.key.startswith("gripper.")])
                with ui.card().classes("w-full"):
                    ui.label("Object").classes("text-lg font-bold")
                    view.fields([p for p in P.SCENE if p.key.startswith("object.")])
                with ui.card().classes("w-full"):
                    ui.label("Config file").classes("text-lg font-bold")
                    with ui.row().classes("w-full no-wrap"):
                        self.save_dir = testid(ui.input("directory", value=str(self.config_dir)).classes("grow"), "save-dir")
                        self.save_name = testid(ui.input("name", value="scene").classes("w-32"), "save-name")
                    with ui.row():
                        testid(ui.button("Save config", on_click=self.save), "save")
                        testid(ui.button("Load config", on_click=self.load).props("outline"), "load")
                    self.file_note = testid(ui.label("").classes("text-sm font-mono break-all"), "file-note")
            with ui.column().classes("grow gap-2"):
                with ui.row().classes("items-center gap-4"):
                    self.fits = testid(ui.chip("", icon="check"), "fits")
                    self.problem = testid(ui.label("").classes("text-orange-800"), "problem")
                    self.live.general = testid(ui.label("").classes("text-red-700 font-bold"), "general-error")
                    self.timing = testid(ui.label("").classes("text-xs text-gray-500"), "timing")
                with ui.grid(columns=3).classes("gap-x-8 gap-y-1 text-base"):
                    ui.label("")
                    ui.label("before camera control").classes("font-bold")
                    ui.label("after (zoomed)").classes("font-bold")
                    self.cells = {}
                    for key, name in (("focal", "focal length"), ("zc", "Zc"), ("pos", "position resolution"), ("force", "force resolution"), ("range", "motion range")):
                        ui.label(name)
                        for when in ("before", "after"):
                            self.cells[key, when] = testid(ui.label("-").classes("font-mono"), f"res-{key}-{when}")
                self.image = testid(ui.image("").classes("w-full border"), "preview-image")
        self.live.changed()

    def show(self, result) -> None:
        stale = result[2] is None
        # Invalid input: the views and numbers are still the last valid input's, and say so.
        for element in (self.image, *self.cells.values()):
            element.classes(add="opacity-40") if stale else element.classes(remove="opacity-40")
        self.image.props(f'data-stale="{str(stale).lower()}"')
        if stale:
            self.fits.text = "stale: of the last valid input"
            self.fits.props("icon=history color=grey-7 text-color=white")
            self.timing.text = ""
            return
        p, url, seconds = result[2]
        t = p.table
        for when in ("before", "after"):
            self.cells["focal", when].text = f"{t[f'focal_length_{when}_m'] * 1e3:.2f} mm"
            self.cells["zc", when].text = f"{t[f'depth_{when}_m'] * 1e3:.2f} mm"
            self.cells["pos", when].text = f"{t[f'position_resolution_{when}_um']:.2f} um"
            self.cells["force", when].text = f"{t[f'force_resolution_{when}_uN']:.2f} uN"
            self.cells["range", when].text = "{:.2f} x {:.2f} mm".format(*t[f"motion_range_{when}_mm"])
        fits = t["fits_zoomed_view"]
        self.fits.text = "fits the view" if fits else "does not fit the view"
        self.fits.props(f"icon={'check' if fits else 'warning'} color={'green' if fits else 'orange'} text-color=white")
        self.problem.text = p.problem or ""
        self.image.set_source(url)
        self.timing.text = f"views and resolutions made in {seconds * 1e3:.0f} ms"

    def save(self) -> None:
        if self.live.error is not None:
            self.file_note.text = f"not saved: {self.live.error}"
            return
        try:
            directory = self._directory()
            path, command = P.save_experiment(self.form, self.live.config, directory, self.save_name.value, "Image Generation Simulator scene", " task=preview")
        except (ValueError, OSError) as exc:
            self.file_note.text = f"not saved: {exc}"
            return
        self.file_note.text = f"saved {path}; run it with: {command}"

    def _directory(self) -> Path:
        """The directory field, which must stay below the app's --configs folder (said at the field)."""
        try:
            directory = safety.below(self.config_dir, self.save_dir.value or ".", "directory")
        except ValueError as exc:
            self.save_dir.error = str(exc)
            raise
        self.save_dir.error = None
        return directory

    async def load(self) -> None:
        try:
            path = self._directory() / "experiment" / f"{self.save_name.value}.yaml"
            P.check_name(self.save_name.value)
        except ValueError as exc:
            self.file_note.text = f"not loaded: {exc}"
            return
        try:
            await run.io_bound(self.form.load, path)
        except ConfigError as exc:
            self.file_note.text = f"not loaded: {exc}"
            return
        self.file_note.text = f"loaded {path}"
        self.live.changed()


def page(config_dir: Path) -> None:
    PreviewPage(config_dir).build()
