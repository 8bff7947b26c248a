"""The report as HTML: every block in order, figures embedded as PNG, table cells coloured by verdict."""

from __future__ import annotations

import base64
from pathlib import Path

import jinja2

from mvsim.data.runio import write_text_atomic
from mvsim.reporting.document import COLOURS, LEGEND, Document, Figure, Heading, Table, Text, tone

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
