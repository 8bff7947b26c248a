"""One report, two renderings: a list of blocks written as HTML and as an A4 PDF with the same content.

Blocks are headings, paragraphs, tables (header texts, cell texts, and a
verdict per cell that colours it) and figures (a matplotlib figure and its
caption; figures are numbered in order). :func:`mvsim.reporting.html.write_html` embeds the figures
as PNG; :func:`mvsim.reporting.pdf.write_pdf` lays the blocks out on A4 portrait pages:
text wrapped to the page, tables split across pages (rows,
and columns when they do not fit the width, the first columns repeated), no
text under 8 pt, each figure with its number and caption.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mvsim.reporting.drawing import Painter, pictures

SAME = ("matches", "meets the bound", "reproduced", "completed")


BETTER = ("better",)


BAD = ("worse", "misses the bound", "not reproduced", "failed")


# Blue, green, orange, grey: told apart without red-green vision too.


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
    """A matplotlib figure and its caption; drawn to PNG (screen and print resolution) and closed when added.

    :meth:`later` gives one built where it is drawn (a worker of the document's
    :class:`~mvsim.reporting.drawing.Painter`), from a module-level function and its arguments.
    """

    caption: str
    fig: Any = None
    number: int = 0
    png: bytes = b""  # for the HTML
    png_print: bytes = b""  # for the PDF
    size: tuple[float, float] = (0.0, 0.0)  # in
    build: tuple | None = None  # (function, args, kwargs) that returns the figure
    _pending: Any = None  # the worker's pictures, while a Painter draws them

    @classmethod
    def later(cls, caption: str, function, *args, **kwargs) -> "Figure":
        return cls(caption, build=(function, args, kwargs))

    def render(self, painter: "Painter | None" = None) -> None:
        """Draw the figure (in ``painter``'s workers if given: :meth:`wait` collects it) and close it."""
        import matplotlib.pyplot as plt

        if self.fig is None:
            function, args, kwargs = self.build
            if painter is not None:
                self._pending = painter.submit_build(function, args, kwargs)
                return
            self.fig = function(*args, **kwargs)
        if painter is not None:
            self._pending = painter.submit(self.fig)
        else:
            self.size, self.png_print, self.png = pictures(self.fig)
        plt.close(self.fig)
        self.fig = None

    def wait(self) -> None:
        if self._pending is not None:
            self.size, self.png_print, self.png = self._pending.result()
            self._pending = None


@dataclass
class Document:
    title: str
    blocks: list = field(default_factory=list)
    painter: "Painter | None" = None  # draws the figures in other processes while the document goes on

    def add(self, block) -> None:
        if isinstance(block, Figure):
            block.number = 1 + sum(isinstance(b, Figure) for b in self.blocks)
            block.render(self.painter)  # a report holds dozens of figures: keep their pictures, not the figures
        self.blocks.append(block)

    def finish(self) -> None:
        """Wait for every figure's pictures."""
        for f in self.figures:
            f.wait()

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
def finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and not np.isnan(v)
