"""The report as an A4 PDF: text wrapped to the page, tables split across pages (rows, and columns when they do not fit the width, the first columns repeated), no text under 8 pt, each figure with its number and caption. Drawn by :mod:`mvsim.reporting.pdfcanvas`."""

from __future__ import annotations

from pathlib import Path

from mvsim.reporting.document import COLOURS, LEGEND, Document, Figure, Heading, Table, Text, tone
from mvsim.reporting.pdfcanvas import Canvas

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

    The PDF draws its text in the built-in Helvetica. DejaVu is some 20 % wider
    than Helvetica on this text, so what is measured to fit a column fits it.
    """

    def __init__(self):
        from matplotlib.font_manager import FontProperties
        from matplotlib.textpath import TextToPath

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

    def __init__(self, canvas: Canvas, measure: _Measure):
        self.c, self.m = canvas, measure
        self.y = 0.0
        self.count = 0

    def new(self) -> None:
        self.c.new_page()
        self.count += 1
        number = str(self.count)
        self.c.text(PAGE_W / 2, PAGE_H - MARGIN / 2 + 0.35 * NOTE, number, NOTE, colour="#555", centre=True, width=self.m.width(number, NOTE))
        self.y = MARGIN

    def room(self) -> float:
        return PAGE_H - MARGIN - self.y

    def need(self, height: float) -> None:
        if self.count == 0 or height > self.room():
            self.new()

    def text(self, text: str, size: float, bold: bool = False, colour: str = "#000", gap: float = 4.0, x: float = MARGIN, width: float = TEXT_W) -> None:
        lines = self.m.wrap(text, width, size, bold)
        step = size * LEADING
        for line in lines:
            self.need(step)
            self.c.text(x, self.y + ASCENT * size, line, size, bold, colour)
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
                p.c.rect(x, p.y, w, head_h, "#e8e8e8", CELL_EDGE)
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
                p.c.rect(x, p.y, w, h, COLOURS[tone(mark)] if tone(mark) else "#fff", CELL_EDGE)
                _cell_text(p, x, p.y, lines)
                x += w
            p.y += h
        p.y += 8
    if t.marks and any(m for row in t.marks for m in row):
        p.text(LEGEND, NOTE, colour="#555", gap=2)
    if t.csv:
        p.text(f"CSV: {t.csv}", NOTE, colour="#555", gap=6)


CELL_EDGE = "#aaa"


def _cell_text(p: _Pages, x: float, y: float, lines: list[str], bold: bool = False) -> None:
    for i, line in enumerate(lines):
        if line:
            p.c.text(x + PAD, y + PAD + ASCENT * TABLE + i * TABLE * LEADING, line, TABLE, bold)


def _figure(p: _Pages, f: Figure) -> None:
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
    p.c.image(x, p.y, w, h, f.png_print)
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
    tmp = path.with_name(f".{path.name}.tmp")
    p = _Pages(Canvas(PAGE_W, PAGE_H), _Measure())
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
    p.c.save(tmp, doc.title)
    tmp.replace(path)
    return p.count
