"""A report's figures drawn to pictures: at print resolution for the PDF, resized for the HTML.

Drawing is most of a report's time (issue 25), and each figure is drawn on
its own: a :class:`Painter` draws them in worker processes (the figure
pickled, or built there from its data, then laid out and drawn) while the
report goes on building the next ones; it also reads the runs in parallel.
The pictures are the same as drawing inline.
"""

from __future__ import annotations

import logging
import os
import pickle
import sys
from concurrent.futures import Future, ProcessPoolExecutor

import cv2
import numpy as np

SCREEN_DPI, PRINT_DPI = 110, 200  # figures in the HTML and in the PDF
PNG_LEVEL = 3  # zlib level: 6 made files 10 % smaller and took 60 % longer

log = logging.getLogger(__name__)


def drawn(fig, dpi: int) -> np.ndarray:
    """``fig`` drawn at ``dpi`` (its layout engine run): an 8-bit BGR picture, over white where it is transparent."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    bgr = cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGR)
    alpha = rgba[..., 3]
    if alpha.min() < 255:
        a = alpha[..., None].astype(np.float32) / 255.0
        bgr = np.rint(bgr * a + 255.0 * (1.0 - a)).astype(np.uint8)
    return bgr


def png(bgr: np.ndarray) -> bytes:
    """An 8-bit RGB PNG of ``bgr`` (the PDF embeds its compressed rows as they are)."""
    ok, out = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, PNG_LEVEL])
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return out.tobytes()


def pictures(fig) -> tuple[tuple[float, float], bytes, bytes]:
    """(size in inches, print PNG, screen PNG) of ``fig``; drawing it twice would double the cost, so the screen's is the print's resized."""
    size = tuple(float(v) for v in fig.get_size_inches())
    pixels = drawn(fig, PRINT_DPI)
    h, w = pixels.shape[:2]
    scale = SCREEN_DPI / PRINT_DPI
    small = cv2.resize(pixels, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)
    return size, png(pixels), png(small)


def _pictures_of(data: bytes):
    import matplotlib.pyplot as plt

    fig = pickle.loads(data)
    try:
        return pictures(fig)
    finally:
        plt.close(fig)


def _built(function, args: tuple, kwargs: dict):
    import matplotlib.pyplot as plt

    fig = function(*args, **kwargs)
    try:
        return pictures(fig)
    finally:
        plt.close(fig)


class _Done:
    """A Future's face for a figure drawn inline."""

    def __init__(self, value):
        self._value = value

    def result(self):
        return self._value


def default_workers() -> int:
    """One worker per core this process may use, none on a single core (drawing inline is then as fast)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return cores if cores > 1 else 0


class Painter:
    """Draws figures in ``workers`` processes (0: inline); use as a context manager."""

    def __init__(self, workers: int | None = None):
        import multiprocessing

        self.workers = default_workers() if workers is None else workers
        # fork (Linux): the workers start with matplotlib imported; elsewhere (macOS, Windows) fork is unsafe or absent: spawn.
        method = "fork" if sys.platform.startswith("linux") else "spawn"
        self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context(method)) if self.workers else None

    def submit(self, fig) -> "Future | _Done":
        if self._pool is None:
            return _Done(pictures(fig))
        try:
            data = pickle.dumps(fig)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:  # an artist that does not pickle (a lambda formatter)
            log.warning("a figure does not pickle (%s): drawn in this process", exc)
            return _Done(pictures(fig))
        return self._pool.submit(_pictures_of, data)

    def submit_build(self, function, args: tuple, kwargs: dict) -> "Future | _Done":
        """The figure ``function(*args, **kwargs)`` built and drawn in a worker (a module-level function, picklable arguments)."""
        if self._pool is None:
            return _Done(_built(function, args, kwargs))
        return self._pool.submit(_built, function, args, kwargs)

    def map(self, function, items: list) -> list:
        """``[function(x) for x in items]``, in the workers (a module-level function, picklable items and results)."""
        if self._pool is None:
            return [function(x) for x in items]
        return list(self._pool.map(function, items, chunksize=max(1, len(items) // (4 * self.workers))))

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> "Painter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
