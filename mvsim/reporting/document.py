"""One report, two renderings: a list of blocks written as HTML and as an A4 PDF with the same content.

Blocks are headings, paragraphs, tables (header texts, cell texts, and a
verdict per cell that colours it) and figures (a matplotlib figure and its
caption; figures are numbered in order). :func:`write_html` embeds the figures
as PNG; :func:`write_pdf` lays the blocks out on A4 portrait pages with
matplotlib only: text wrapped to the page, tables split across pages (rows,
and columns when they do not fit the width, the first columns repeated), no
text under 8 pt, each figure with its number and caption.
"""

from __future__ import annotations

import base64
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jinja2
import numpy as np
from markupsafe import Markup

from mvsim.data.runio import write_text_atomic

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
    from mvsim.reporting.paper import fmt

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


_HTML = jinja2.Environment(autoescape=True).from_string(
    """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{{ title }}</title>
<style>
body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1150px;color:#111;line-height:1.4;padding:0 1em}
h1{font-size:1.6em} h2{margin-top:1.8em;border-bottom:1px solid #ccc} h3{margin-top:1.4em}
.scroll{overflow-x:auto;margin-bottom:0.4em}
table{border-collapse:collapse;font-size:13px}
td,th{border:1px solid #bbb;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#eee;position:sticky;top:0}
td.same{background:{{ colours.same }}} td.better{background:{{ colours.better }}} td.bad{background:{{ colours.bad }}} td.other{background:{{ colours.other }}}
.note{color:#444;font-size:0.92em} figure{margin:1.2em 0} figcaption{font-size:0.95em;color:#222;margin-top:0.3em}
img{max-width:100%}
.legend span{padding:1px 8px;margin-right:6px;border:1px solid #bbb}
</style></head><body>
<h1>{{ title }}</h1>
{% for b in blocks %}
{% if b.kind == "heading" %}<h{{ b.level }} id="{{ b.anchor }}">{{ b.text }}</h{{ b.level }}>
{% elif b.kind == "text" %}<p{% if b.note %} class="note"{% endif %}>{{ b.text }}</p>
{% elif b.kind == "table" %}<h3>{{ b.title }}</h3>{% if b.note %}<p class="note">{{ b.note }}</p>{% endif %}
{% if b.rows %}<div class="scroll"><table><thead><tr>{% for h in b.headers %}<th>{{ h }}</th>{% endfor %}</tr></thead><tbody>
{% for row in b.rows %}<tr>{% for text, cls, tip in row %}<td{% if cls %} class="{{ cls }}"{% endif %}{% if tip %} title="{{ tip }}"{% endif %}>{{ text }}</td>{% endfor %}</tr>
{% endfor %}</tbody></table></div>{% else %}<p>No runs.</p>{% endif %}
{% if b.coloured %}<p class="note">{{ legend }}</p>{% endif %}
{% if b.csv %}<p class="note">CSV: <a href="{{ b.csv }}">{{ b.csv }}</a></p>{% endif %}
{% elif b.kind == "figure" %}<figure><img alt="Figure {{ b.number }}" src="data:image/png;base64,{{ b.png }}"><figcaption><b>Figure {{ b.number }}.</b> {{ b.caption }}</figcaption></figure>
{% endif %}{% endfor %}
</body></html>"""
)


def _anchor(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-")


def write_html(doc: Document, path: Path) -> None:
    blocks = []
    for b in doc.blocks:
        if isinstance(b, Heading):
            blocks.append({"kind": "heading", "text": b.text, "level": b.level, "anchor": _anchor(b.text)})
        elif isinstance(b, Text):
            blocks.append({"kind": "text", "text": b.text, "note": b.note})
        elif isinstance(b, Table):
            rows = []
            for i, row in enumerate(b.cells):
                marks = b.marks[i] if b.marks else [""] * len(row)
                rows.append([(text, tone(m), m) for text, m in zip(row, marks)])
            coloured = bool(b.marks) and any(m for row in b.marks for m in row)
            blocks.append({"kind": "table", "title": b.title, "note": b.note, "headers": b.headers, "rows": rows, "csv": b.csv,
                           "coloured": coloured, "wide": len(b.headers) > 12})
        elif isinstance(b, Figure):
            blocks.append({"kind": "figure", "number": b.number, "caption": b.caption, "png": base64.b64encode(b.png).decode()})
    write_text_atomic(path, _HTML.render(title=doc.title, blocks=blocks, colours=COLOURS, legend=LEGEND))


# -- PDF ------------------------------------------------------------------------------------------
PAGE_W, PAGE_H = 595.0, 842.0  # A4 portrait, pt
MARGIN = 45.0
TEXT_W = PAGE_W - 2 * MARGIN  # 505 pt: a 7 in figure (504 pt) fits unscaled
BODY, NOTE, TABLE, CAPTION = 9.0, 8.0, 8.0, 8.5
HEADING = {1: 15.0, 2: 12.0, 3: 10.0}
LEADING = 1.25
ASCENT = 0.8  # em from the top of a line to its baseline
PAD = 2.0  # pt around a cell's text


class _Measure:
    """Text widths in pt, from DejaVu Sans.

    The PDF draws its text in the built-in Helvetica when it can (``core``: no
    font embedded; matplotlib lays an embedded font out glyph by glyph with
    FreeType, 3.7 times slower, and the tables' text was most of the report's
    time). DejaVu is some 20 % wider than Helvetica on this text, so what is
    measured to fit a column fits it in either.
    """

    def __init__(self, core: bool = False):
        from matplotlib.font_manager import FontProperties
        from matplotlib.textpath import TextToPath

        self.weight = {False: "medium" if core else "normal", True: "bold"}  # Helvetica's regular weight is "medium"
        self._ttp = TextToPath()
        self._props = {False: FontProperties(family="DejaVu Sans", weight="normal"), True: FontProperties(family="DejaVu Sans", weight="bold")}
        self._chars: dict[tuple[str, bool], float] = {}

    def width(self, text: str, size: float, bold: bool = False) -> float:
        """The sum of the characters' widths (laid out alone: without kerning, which only narrows)."""
        total = 0.0
        for c in text:
            key = (c, bold)
            if key not in self._chars:
                prop = self._props[bold].copy()
                prop.set_size(100.0)
                # Between two bars, so that a space or a character's side bearings are measured too.
                bars, _, _ = self._ttp.get_text_width_height_descent("||", prop, ismath=False)
                w, _, _ = self._ttp.get_text_width_height_descent(f"|{c}|", prop, ismath=False)
                self._chars[key] = (w - bars) / 100.0
            total += self._chars[key]
        return total * size

    def wrap(self, text: str, width: float, size: float, bold: bool = False) -> list[str]:
        """Greedy word wrap to ``width`` pt; a word longer than the width is broken where it must be."""
        lines: list[str] = []
        for paragraph in str(text).split("\n"):
            line = ""
            for word in paragraph.split(" "):
                trial = f"{line} {word}" if line else word
                if self.width(trial, size, bold) <= width:
                    line = trial
                    continue
                if line:
                    lines.append(line)
                while self.width(word, size, bold) > width and len(word) > 1:
                    cut = max(1, int(len(word) * width / self.width(word, size, bold)))
                    while cut > 1 and self.width(word[:cut], size, bold) > width:
                        cut -= 1
                    lines.append(word[:cut])
                    word = word[cut:]
                line = word
            lines.append(line)
        return lines

    def longest_word(self, text: str, size: float, bold: bool = False) -> float:
        return max((self.width(w, size, bold) for w in str(text).split()), default=0.0)


class _Pages:
    """The PDF being laid out: a cursor on the current page, new pages as needed."""

    def __init__(self, pdf, measure: _Measure):
        self.pdf, self.m = pdf, measure
        self.fig = self.ax = None
        self.y = 0.0
        self.count = 0

    def new(self) -> None:
        import matplotlib.pyplot as plt

        self.flush()
        self.fig = plt.figure(figsize=(PAGE_W / 72, PAGE_H / 72))
        self.ax = self.fig.add_axes((0, 0, 1, 1))
        self.ax.set_xlim(0, PAGE_W)
        self.ax.set_ylim(PAGE_H, 0)
        self.ax.axis("off")
        self.count += 1
        self.ax.text(PAGE_W / 2, PAGE_H - MARGIN / 2, str(self.count), fontsize=NOTE, fontweight=self.m.weight[False], ha="center", va="center", color="#555")
        self.y = MARGIN

    def flush(self) -> None:
        import matplotlib.pyplot as plt

        if self.fig is not None:
            self.pdf.savefig(self.fig)
            plt.close(self.fig)
            self.fig = None

    def room(self) -> float:
        return PAGE_H - MARGIN - self.y

    def need(self, height: float) -> None:
        if self.fig is None or height > self.room():
            self.new()

    def text(self, text: str, size: float, bold: bool = False, colour: str = "#000", gap: float = 4.0, x: float = MARGIN, width: float = TEXT_W) -> None:
        lines = self.m.wrap(text, width, size, bold)
        step = size * LEADING
        for line in lines:
            self.need(step)
            # On the baseline: "top" aligns each line's ink, which moves a line without capitals up.
            self.ax.text(x, self.y + ASCENT * size, line, fontsize=size, fontweight=self.m.weight[bold], color=colour, va="baseline", ha="left")
            self.y += step
        self.y += gap


def _column_widths(m: _Measure, headers: list[str], cells: list[list[str]]) -> tuple[list[float], list[float]]:
    """Natural (unwrapped, capped) and smallest (longest word) widths of each column, pt, padding included."""
    natural, smallest = [], []
    for j, h in enumerate(headers):
        texts = [row[j] for row in cells]
        full = max([m.width(t, TABLE) for t in texts] + [m.longest_word(h, TABLE, True)])
        word = max([m.longest_word(t, TABLE) for t in texts] + [m.longest_word(h, TABLE, True)])
        natural.append(min(max(full, word), 170.0) + 2 * PAD)
        # A token longer than this (a path, a list of overrides) may break inside: the page keeps its width.
        smallest.append(min(word, 110.0) + 2 * PAD)
    return natural, smallest


def _fit(natural: list[float], smallest: list[float], width: float) -> list[float]:
    """Shrink the widest columns towards their smallest widths until the sum fits ``width``."""
    w = list(natural)
    for _ in range(400):
        excess = sum(w) - width
        if excess <= 0:
            break
        j = max(range(len(w)), key=lambda k: w[k] - smallest[k])
        if w[j] - smallest[j] <= 0.5:
            break
        w[j] = max(smallest[j], w[j] - max(excess, 1.0) if w[j] - excess >= smallest[j] else smallest[j])
    return w


def _column_groups(natural: list[float], smallest: list[float], keys: int) -> list[list[int]]:
    """Column index groups that each fit the page width: the first ``keys`` columns start every group."""
    n = len(natural)
    if sum(smallest) <= TEXT_W:
        return [list(range(n))]
    keys = min(keys, n)
    base = sum(smallest[:keys])
    groups, current, used = [], list(range(keys)), base
    for j in range(keys, n):
        if used + smallest[j] > TEXT_W and len(current) > keys:
            groups.append(current)
            current, used = list(range(keys)), base
        current.append(j)
        used += smallest[j]
    groups.append(current)
    return groups


def _table(p: _Pages, t: Table) -> None:
    m = p.m
    p.need(HEADING[3] * LEADING * 2 + 3 * TABLE * LEADING)
    p.text(t.title, HEADING[3], bold=True, gap=2)
    if t.note:
        p.text(t.note, NOTE, colour="#333", gap=3)
    if not t.cells:
        p.text("No runs.", BODY)
        return
    natural, smallest = _column_widths(m, t.headers, t.cells)
    groups = _column_groups(natural, smallest, t.keys)
    for g_i, cols in enumerate(groups):
        widths = _fit([natural[j] for j in cols], [smallest[j] for j in cols], TEXT_W)
        if len(groups) > 1:
            p.text(f"columns {g_i + 1} of {len(groups)}" + (" (continued)" if g_i else ""), NOTE, colour="#555", gap=1)
        widths = [w + 0.5 for w in widths]  # measured to the point: a word as wide as its column must not wrap
        header = [m.wrap(t.headers[j], w - 2 * PAD, TABLE, True) for j, w in zip(cols, widths)]
        head_h = max(len(h) for h in header) * TABLE * LEADING + 2 * PAD
        rows = [[m.wrap(t.cells[i][j], w - 2 * PAD, TABLE) for j, w in zip(cols, widths)] for i in range(len(t.cells))]

        def draw_header(continued: bool) -> None:
            if continued:
                p.text(f"{t.title} (continued)", NOTE, bold=True, colour="#333", gap=1)
            x = MARGIN
            for lines, w in zip(header, widths):
                p.ax.add_artist(_rect(x, p.y, w, head_h, "#e8e8e8"))
                _cell_text(p, x, p.y, lines, bold=True)
                x += w
            p.y += head_h

        p.need(head_h + (max(len(c) for c in rows[0]) * TABLE * LEADING + 2 * PAD))
        draw_header(False)
        for i, row in enumerate(rows):
            h = max(len(c) for c in row) * TABLE * LEADING + 2 * PAD
            if h > p.room():
                p.new()
                draw_header(True)
            x = MARGIN
            for j, lines, w in zip(cols, row, widths):
                mark = t.marks[i][j] if t.marks else ""
                p.ax.add_artist(_rect(x, p.y, w, h, COLOURS[tone(mark)] if tone(mark) else "white"))
                _cell_text(p, x, p.y, lines)
                x += w
            p.y += h
        p.y += 8
    if t.marks and any(m for row in t.marks for m in row):
        p.text(LEGEND, NOTE, colour="#555", gap=2)
    if t.csv:
        p.text(f"CSV: {t.csv}", NOTE, colour="#555", gap=6)


def _rect(x: float, y: float, w: float, h: float, colour: str):
    from matplotlib.patches import Rectangle

    return Rectangle((x, y), w, h, facecolor=colour, edgecolor="#aaa", linewidth=0.4)


def _cell_text(p: _Pages, x: float, y: float, lines: list[str], bold: bool = False) -> None:
    if any(lines):
        p.ax.text(x + PAD, y + PAD, "\n".join(lines), fontsize=TABLE, fontweight=p.m.weight[bold], va="top", ha="left", linespacing=LEADING)


def _figure(p: _Pages, f: Figure) -> None:
    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(f.png_print))
    w_in, h_in = f.size
    scale = min(1.0, TEXT_W / (w_in * 72))
    w, h = w_in * 72 * scale, h_in * 72 * scale
    caption = p.m.wrap(f"Figure {f.number}. {f.caption}", TEXT_W, CAPTION)
    cap_h = len(caption) * CAPTION * LEADING + 6
    if h + cap_h > PAGE_H - 2 * MARGIN:  # a figure taller than a page: scale it to one
        s = (PAGE_H - 2 * MARGIN - cap_h) / h
        w, h = w * s, h * s
    room = p.room()
    if h + cap_h > room and room - cap_h >= MIN_FIGURE_SCALE * h:
        # Scaled to the room left rather than moved on, leaving the page below mostly blank.
        s = (room - cap_h) / h
        w, h = w * s, h * s
    p.need(h + cap_h)
    x = MARGIN + (TEXT_W - w) / 2
    p.ax.imshow(img, extent=(x, x + w, p.y + h, p.y), interpolation="antialiased")
    p.ax.set_xlim(0, PAGE_W)
    p.ax.set_ylim(PAGE_H, 0)
    p.y += h + 4
    p.text(f"Figure {f.number}. {f.caption}", CAPTION, gap=10)


MIN_FIGURE_SCALE = 0.7  # a figure is shrunk to this share at most to fit what is left of a page


def _start_height(p: "_Pages", b) -> float:
    """How much of block ``b`` must share the page with the heading before it, pt: two lines of text, a
    table's header and first row, a figure (at the smallest it is drawn) with its caption."""
    if isinstance(b, Text):
        return 2 * (NOTE if b.note else BODY) * LEADING
    if isinstance(b, Table):
        return (3 + 2) * TABLE * LEADING + 4 * PAD
    if isinstance(b, Figure):
        w_in, h_in = b.size
        scale = min(1.0, TEXT_W / (w_in * 72))
        return min(MIN_FIGURE_SCALE * h_in * 72 * scale, PAGE_H - 2 * MARGIN - 60) + 3 * CAPTION * LEADING
    return 0.0


def write_pdf(doc: Document, path: Path) -> int:
    """Lay ``doc`` out on A4 portrait pages into ``path`` (atomically); returns the page count."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_pdf import PdfPages

    tmp = path.with_name(f".{path.name}.tmp")
    # The built-in fonts hold WinAnsi (cp1252) only: a document with any other character embeds DejaVu Sans.
    core = all(_latin1(t) for t in _texts(doc))
    style = {"pdf.use14corefonts": True, "font.family": "sans-serif", "font.sans-serif": ["Helvetica"]} if core else {}
    with matplotlib.rc_context(style), PdfPages(tmp, metadata={"Title": doc.title, "Creator": "mvsim"}) as pdf:
        p = _Pages(pdf, _Measure(core))
        p.new()
        p.text(doc.title, HEADING[1], bold=True, gap=8)
        blocks = list(doc.blocks)
        for k, b in enumerate(blocks):
            if isinstance(b, Heading):
                size = HEADING.get(b.level, BODY)
                # A heading starts its section: it goes on with the beginning of what follows it, never alone at a page's foot.
                following = _start_height(p, blocks[k + 1]) if k + 1 < len(blocks) else 0.0
                if (b.level <= 2 and p.room() < 0.25 * (PAGE_H - 2 * MARGIN)) or p.room() < size * LEADING + 4 + following:
                    p.new()
                p.text(b.text, size, bold=True, gap=4)
            elif isinstance(b, Text):
                p.text(b.text, NOTE if b.note else BODY, colour="#333" if b.note else "#000", gap=5)
            elif isinstance(b, Table):
                _table(p, b)
            elif isinstance(b, Figure):
                _figure(p, b)
        p.flush()
        pages = p.count
    tmp.replace(path)
    return pages


def _texts(doc: Document):
    """Every text the PDF draws (figures are pictures)."""
    yield doc.title
    for b in doc.blocks:
        if isinstance(b, (Heading, Text)):
            yield b.text
        elif isinstance(b, Table):
            yield from (b.title, b.note, b.csv or "", *b.headers)
            for row in b.cells:
                yield from map(str, row)
        elif isinstance(b, Figure):
            yield b.caption


def _latin1(text: str) -> bool:
    try:
        text.encode("cp1252")
    except UnicodeEncodeError:
        return False
    return True


def finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and not np.isnan(v)
