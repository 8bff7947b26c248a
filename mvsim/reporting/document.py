"""One report, two renderings: a list of blocks written as HTML and as an A4 PDF with the same content.

Blocks are headings, paragraphs, tables (header texts, cell texts, and a
verdict per cell that colours it) and figures (a matplotlib figure and its
caption; figures are numbered in order). :func:`mvsim.reporting.html.write_html` embeds the figures
as PNG; :func:`mvsim.reporting.pdf.write_pdf` lays the blocks out on A4 portrait pages with
matplotlib only: text wrapped to the page, tables split across pages (rows,
and columns when they do not fit the width, the first columns repeated), no
text under 8 pt, each figure with its number and caption.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

SAME = ("matches", "meets the bound", "reproduced", "completed")


BETTER = ("better",)


BAD = ("worse", "misses the bound", "not reproduced", "failed")


# Blue, green, orange, grey: told apart without red-green vision too.
SCREEN_DPI, PRINT_DPI = 110, 200  # figures in the HTML and in the PDF


COLOURS = {"same": "#d3e4f5", "better": "#d5efd5", "bad": "#f9d7b5", "other": "#e8e8e8"}


LEGEND = "Cell colours: blue = matches or meets the paper's bound, green = better than the paper, orange = worse, misses the bound or not reproduced."


def tone(verdict: str) -> str:
    """'same', 'better', 'bad', 'other' or '' for a verdict."""
    if not verdict:
        return ""
    return "same" if verdict in SAME else "better" if verdict in BETTER else "bad" if verdict in BAD else "other"


@dataclass
class Heading:
    text: str
    level: int = 2


@dataclass
class Text:
    text: str
    note: bool = False


@dataclass
class Table:
    title: str
    headers: list[str]
    cells: list[list[str]]
    marks: list[list[str]] | None = None  # a verdict per cell, '' for none
    note: str = ""
    csv: str | None = None
    keys: int = 1  # leading columns repeated when the table is split across pages by columns


@dataclass
class Figure:
    """A matplotlib figure and its caption; drawn to PNG (screen and print resolution) and closed when added."""

    caption: str
    fig: Any
    number: int = 0
    png: bytes = b""  # for the HTML
    png_print: bytes = b""  # for the PDF
    size: tuple[float, float] = (0.0, 0.0)  # in

    def render(self) -> None:
        import matplotlib.pyplot as plt

        self.size = tuple(self.fig.get_size_inches())
        self.png_print = _png_bytes(self.fig, PRINT_DPI)
        self.png = _downscaled(self.png_print, SCREEN_DPI / PRINT_DPI)  # drawing it again would double the figures' cost
        plt.close(self.fig)
        self.fig = None


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)

    def add(self, block) -> None:
        if isinstance(block, Figure):
            block.number = 1 + sum(isinstance(b, Figure) for b in self.blocks)
            block.render()  # a report holds dozens of figures: keep their pictures, not the figures
        self.blocks.append(block)

    @property
    def figures(self) -> list[Figure]:
        return [b for b in self.blocks if isinstance(b, Figure)]


def table_from_frame(title: str, df, note: str = "", csv: str | None = None, marks=None, keys: int = 1, formatter=None) -> Table:
    """A Table of a DataFrame's columns and rows, cells formatted by ``formatter`` (3 significant figures)."""
    from mvsim.reporting.comparison import fmt

    f = formatter or fmt
    cells = [[f(v) for v in row] for row in df.itertuples(index=False)]
    return Table(title, [str(c) for c in df.columns], cells, marks, note, csv, keys)


# -- HTML ---------------------------------------------------------------------------------------
def _png_bytes(fig, dpi: int) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _downscaled(png: bytes, scale: float) -> bytes:
    """The PNG ``png`` resized by ``scale`` (area averaging)."""
    import cv2

    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    h, w = img.shape[:2]
    small = cv2.resize(img, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)
    ok, out = cv2.imencode(".png", small)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return out.tobytes()


def finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and not np.isnan(v)
