"""The Playback tab: a run's recorded frames, one by number or played at a chosen speed.

Each frame is drawn as ``mvsim-playback`` draws it (:class:`mvsim.data.playback.Recording`):
its number, time and stage, the measured values beside the true ones, and,
with the overlay, what the vision found. A single frame is sent as PNG (the
exact pixels), played frames as JPEG.
"""

from __future__ import annotations

import time
from pathlib import Path

from nicegui import run, ui

import mvsim
from mvsim.app.widgets import Page, data_url, testid
from mvsim.data.playback import PlaybackError, annotate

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


def _runs_with_frames(out: Path) -> list[tuple[Path, str]]:
    """(run directory, label) of the runs below ``out`` with an images.mcap, newest first (worker thread)."""
    found = []
    for info in mvsim.find([out]) if Path(out).exists() else []:
        images = info.path / "images.mcap"
        if images.is_file():
            found.append((images.stat().st_mtime, info.path, f"{info.path.relative_to(out) if info.path.is_relative_to(out) else info.path} ({info.status})"))
    return [(p, label) for _, p, label in sorted(found, key=lambda x: x[0], reverse=True)]


class PlaybackTab:
    def __init__(self, page: Page):
        self.page = page
        self.recording = None
        self.frames = None  # the iterator while playing
        self.playing = 0  # which play the ticks belong to
        self.pending = None  # a frame read but not yet due
        self.count = 0

    def build(self) -> None:
        with ui.row().classes("w-full items-end gap-4"):
            self.runs = testid(ui.select({}, label="runs with frames (newest first)", on_change=self._chosen).classes("w-[30rem]"), "playback-runs")
            testid(ui.button("refresh", icon="refresh", on_click=self.list_runs).props("flat dense"), "playback-refresh")
        with ui.row().classes("w-full items-end gap-4"):
            self.dir = testid(ui.input("run directory").classes("w-[44rem]"), "playback-dir")
            testid(ui.button("Open", on_click=lambda: self.open(Path(self.dir.value))), "playback-open")
            self.info = testid(ui.label("").classes("text-sm"), "playback-info")
        with ui.row().classes("w-full items-end gap-4"):
            self.index = testid(ui.number("frame", value=0, min=0, step=1, format="%d").classes("w-28"), "playback-frame")
            self.show_button = testid(ui.button("Show frame", on_click=self.show_frame), "playback-show")
            self.overlay = testid(ui.switch("vision overlay", value=True), "playback-overlay")
            self.speed = testid(ui.select(list(SPEEDS), value="1x", label="speed").classes("w-24"), "playback-speed")
            self.play_button = testid(ui.button("Play", icon="play_arrow", on_click=self.toggle), "playback-play")
        self.caption = testid(ui.label("").classes("font-mono"), "playback-caption")
        self.image = testid(ui.image("").classes("w-[640px] border bg-gray-200"), "playback-image")
        self.timer = ui.timer(1.0 / PLAY_FPS, self._tick, active=False)
        ui.timer(0.1, self.list_runs, once=True)

    async def list_runs(self) -> None:
        """The runs below the app's --out that recorded frames, newest first, to choose from."""
        out = self.page.out
        found = await run.io_bound(_runs_with_frames, out)
        self.runs.options = {str(p): label for p, label in found}
        self.runs.update()

    def _chosen(self, e) -> None:
        if e.value:
            self.dir.value = e.value
            from nicegui import background_tasks

            background_tasks.create(self.open(Path(e.value)))

    async def open(self, run_dir: Path) -> None:
        self.stop()
        self.dir.value = str(run_dir)
        self.info.text = "reading"
        try:
            self.recording, self.count = await run.io_bound(_open, Path(run_dir))
        except PlaybackError as exc:
            self.recording, self.info.text = None, str(exc)
            return
        except (OSError, ValueError, KeyError) as exc:  # a damaged recording: said, never "reading" for ever
            self.recording, self.info.text = None, f"cannot be read ({type(exc).__name__}: {exc})"
            return
        run_info = mvsim.load(run_dir)  # read once: its status and reason
        status = run_info.status
        if status == "damaged":
            self.info.text = f"damaged: {run_info.reason}; "
        state = self.recording.state
        span = f", t = 0 to {state['t'].iloc[-1]:.2f} s" if "t" in state and len(state) else ""
        self.info.text = (self.info.text if status == "damaged" else "") + f"{self.count} frames{span}"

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
        # Play on from the frame shown (a pause then play resumes there; at the end, from the start).
        start = int(self.index.value or 0)
        start = 0 if start >= self.count - 1 else start
        self.frames, self.pending = (f for f in iter(self.recording) if f[1] >= start), None
        self.t0_wall, self.t0_sim = time.monotonic(), None
        self.play_button.text, self.play_button.icon = "Pause", "pause"
        # Playing and showing one frame are two modes: the frame field follows the playing, read-only.
        self.index.disable()
        self.show_button.disable()
        self.timer.activate()

    def stop(self) -> None:
        self.timer.deactivate()
        self.frames = None
        if hasattr(self, "play_button"):
            self.play_button.text, self.play_button.icon = "Play", "play_arrow"
            self.index.enable()
            self.show_button.enable()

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
