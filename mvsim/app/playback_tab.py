"""The Playback tab: a run's recorded frames, one by number or played at a chosen speed.

Each frame is drawn as ``mvsim-playback`` draws it (:class:`mvsim.playback.Recording`):
its number, time and stage, the measured values beside the true ones, and,
with the overlay, what the vision found. A single frame is sent as PNG (the
exact pixels), played frames as JPEG.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

from nicegui import run, ui

import mvsim
from mvsim.app.widgets import data_url, testid
from mvsim.playback import PlaybackError, annotate

if TYPE_CHECKING:
    from mvsim.app.main_page import MainPage

PLAY_FPS = 12.0  # frames a second shown while playing; frames in between are skipped, the time is kept
SPEEDS = {"0.25x": 0.25, "0.5x": 0.5, "1x": 1.0, "2x": 2.0, "4x": 4.0}


def _caption(index: int, record: dict) -> str:
    def uN(key: str) -> str:
        v = record.get(key)
        return "-" if v is None or v != v else f"{v * 1e6:.2f} uN"

    return f"frame {index} | t = {record.get('t', float('nan')):.3f} s | {record.get('stage', '?')} | force measured {uN('measured.force')}, true {uN('true.contact_force')}"


def _open(run_dir: Path):
    """The run's recording and its number of frames (worker thread: it reads the whole file)."""
    recording = mvsim.load(run_dir).recording()
    return recording, recording.count()


class PlaybackTab:
    def __init__(self, page: "MainPage"):
        self.page = page
        self.recording = None
        self.frames = None  # the iterator while playing
        self.playing = 0  # which play the ticks belong to
        self.pending = None  # a frame read but not yet due
        self.count = 0

    def build(self) -> None:
        with ui.row().classes("w-full items-end gap-4"):
            self.dir = testid(ui.input("run directory").classes("w-[44rem]"), "playback-dir")
            testid(ui.button("Open", on_click=lambda: self.open(Path(self.dir.value))), "playback-open")
            self.info = testid(ui.label("").classes("text-sm"), "playback-info")
        with ui.row().classes("w-full items-end gap-4"):
            self.index = testid(ui.number("frame", value=0, min=0, step=1, format="%d").classes("w-28"), "playback-frame")
            testid(ui.button("Show frame", on_click=self.show_frame), "playback-show")
            self.overlay = testid(ui.switch("vision overlay", value=True), "playback-overlay")
            self.speed = testid(ui.select(list(SPEEDS), value="1x", label="speed").classes("w-24"), "playback-speed")
            self.play_button = testid(ui.button("Play", icon="play_arrow", on_click=self.toggle), "playback-play")
        self.caption = testid(ui.label("").classes("font-mono"), "playback-caption")
        self.image = testid(ui.image("").classes("w-[640px] border bg-gray-200"), "playback-image")
        self.timer = ui.timer(1.0 / PLAY_FPS, self._tick, active=False)

    async def open(self, run_dir: Path) -> None:
        self.stop()
        self.dir.value = str(run_dir)
        self.info.text = "reading"
        try:
            self.recording, self.count = await run.io_bound(_open, Path(run_dir))
        except PlaybackError as exc:
            self.recording, self.info.text = None, str(exc)
            return
        state = self.recording.state
        span = f", t = 0 to {state['t'].iloc[-1]:.2f} s" if "t" in state and len(state) else ""
        self.info.text = f"{self.count} frames{span}"

    async def show_frame(self) -> None:
        self.stop()
        if self.recording is None:
            await self.open(Path(self.dir.value))
            if self.recording is None:
                return
        index = int(self.index.value or 0)
        try:
            t, record, img = await run.io_bound(self.recording.frame, index, bool(self.overlay.value))
        except PlaybackError as exc:
            self.caption.text = str(exc)
            return
        self.image.set_source(data_url(img, ".png"))
        self.caption.text = _caption(index, record)

    async def toggle(self) -> None:
        if self.frames is not None:
            self.stop()
            return
        if self.recording is None:
            await self.open(Path(self.dir.value))
            if self.recording is None:
                return
        self.playing += 1  # a tick of an earlier play that is still reading ends with it
        self.frames, self.pending = iter(self.recording), None
        self.t0_wall, self.t0_sim = time.monotonic(), None
        self.play_button.text, self.play_button.icon = "Pause", "pause"
        self.timer.activate()

    def stop(self) -> None:
        self.timer.deactivate()
        self.frames = None
        if hasattr(self, "play_button"):
            self.play_button.text, self.play_button.icon = "Play", "play_arrow"

    @staticmethod
    def _advance(frames, pending, target: float | None):
        """Read up to simulated time ``target``: (the last frame due by then or None, the first frame not yet due, ended).

        ``pending`` is the frame read at the previous tick that was not due yet; with
        ``target`` None the next frame is due.
        """
        shown = None
        while True:
            if pending is None:
                pending = next(frames, None)
                if pending is None:
                    return shown, None, True
            if target is not None and pending[0] > target:
                return shown, pending, False
            shown, pending = pending, None
            if target is None:
                return shown, None, False

    async def _tick(self) -> None:
        if self.frames is None:
            return
        self.timer.deactivate()  # one read at a time, however long it takes
        play, frames = self.playing, self.frames
        speed = SPEEDS.get(self.speed.value, 1.0)
        target = None if self.t0_sim is None else self.t0_sim + (time.monotonic() - self.t0_wall) * speed
        shown, pending, ended = await run.io_bound(self._advance, frames, self.pending, target)
        if play != self.playing or self.frames is None:
            return  # paused (or played again) while the frames were read
        self.pending = pending
        if shown is None:
            if ended:
                self.stop()
            else:
                self.timer.activate()
            return
        t, i, record, frame = shown
        if self.t0_sim is None:
            self.t0_sim, self.t0_wall = t, time.monotonic()
        self.image.set_source(data_url(annotate(frame, record, i, bool(self.overlay.value)), ".jpg", 80))
        self.caption.text = _caption(i, record)
        self.index.value = i
        if ended:
            self.stop()
        else:
            self.timer.activate()
