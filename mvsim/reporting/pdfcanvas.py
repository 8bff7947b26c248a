"""A small PDF 1.4 writer: pages of Helvetica text, filled rectangles and RGB pictures.

The report's layout (:mod:`mvsim.reporting.pdf`) places every piece itself, so
the PDF needs only these three operators; writing them directly takes a few
milliseconds a page where laying each page out as a matplotlib figure took
0.15 s (issue 25). Coordinates are pt from the page's top left, y down, as
the layout measures them. Text is in the PDF's built-in Helvetica (no font
embedded), encoded WinAnsi (cp1252); a character outside it is written as its
closest ASCII form. Pictures are PNG files (8-bit RGB, not interlaced) whose
compressed rows go into the PDF as they are (its PNG predictor decodes them).
"""

from __future__ import annotations

import struct
import unicodedata
import zlib
from pathlib import Path

FONTS = {False: "F1", True: "F2"}  # bold -> resource name
_BASE = {"F1": "Helvetica", "F2": "Helvetica-Bold"}
_ASCII = {"\u2264": "<=", "\u2265": ">=", "\u2248": "~", "\u2212": "-", "\u2192": "->", "\u2190": "<-", "\u221e": "inf",
          "\u03c3": "sigma", "\u0394": "Delta", "\u03c9": "omega", "\u03b1": "alpha", "\u03b2": "beta", "\u03b3": "gamma",
          "\u03bc": "\u00b5", "\u2009": " ", "\u202f": " "}


def winansi(text: str) -> bytes:
    """``text`` in cp1252, each character outside it replaced by its ASCII form (or '?')."""
    out = []
    for ch in text:
        try:
            out.append(ch.encode("cp1252"))
        except UnicodeEncodeError:
            alt = _ASCII.get(ch) or unicodedata.normalize("NFKD", ch).encode("ascii", "ignore").decode() or "?"
            out.append(alt.encode("cp1252", "replace"))
    return b"".join(out)


def _string(text: str) -> bytes:
    """A PDF literal string: parentheses and backslashes escaped, control and high bytes as octal."""
    out = bytearray(b"(")
    for b in winansi(text):
        if b in b"()\\":
            out += b"\\" + bytes([b])
        elif b < 32 or b > 126:
            out += b"\\%03o" % b
        else:
            out.append(b)
    return bytes(out + b")")


def rgb(colour: str) -> tuple[float, float, float]:
    """'#rgb' or '#rrggbb' -> components in 0..1."""
    h = colour.lstrip("#")
    if len(h) == 3:
        h = "".join(c * 2 for c in h)
    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4))


def png_rows(png: bytes) -> tuple[int, int, bytes]:
    """Width, height and the zlib stream of filtered rows of an 8-bit RGB, non-interlaced PNG."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, data, width = 8, [], None
    while pos < len(png):
        length, kind = struct.unpack(">I4s", png[pos:pos + 8])
        body = png[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour_type, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if (depth, colour_type, interlace) != (8, 2, 0):
                raise ValueError(f"PNG must be 8-bit RGB, not interlaced (depth {depth}, colour type {colour_type}, interlace {interlace})")
        elif kind == b"IDAT":
            data.append(body)
        elif kind == b"IEND":
            break
        pos += 12 + length
    if width is None:
        raise ValueError("PNG without IHDR")
    return width, height, b"".join(data)


class Canvas:
    """Pages being drawn; :meth:`save` writes them as one PDF."""

    def __init__(self, width: float, height: float):
        self.width, self.height = width, height
        self.pages: list[list[bytes]] = []
        self.images: list[tuple[int, int, bytes]] = []
        self._page_images: list[list[int]] = []

    def new_page(self) -> None:
        self.pages.append([])
        self._page_images.append([])

    def text(self, x: float, baseline: float, text: str, size: float, bold: bool = False, colour: str = "#000",
             centre: bool = False, width: float = 0.0) -> None:
        """One line of text with its baseline at ``baseline`` pt from the top; ``centre`` centres it on x given its ``width``."""
        if centre:
            x -= width / 2
        r, g, b = rgb(colour)
        self.pages[-1].append(b"BT /%s %.2f Tf %.3f %.3f %.3f rg %.2f %.2f Td %s Tj ET" % (
            FONTS[bold].encode(), size, r, g, b, x, self.height - baseline, _string(text)))

    def rect(self, x: float, y: float, w: float, h: float, fill: str, stroke: str | None = None, line_width: float = 0.4) -> None:
        """A rectangle whose top left is (x, y) pt, filled and, given ``stroke``, outlined."""
        r, g, b = rgb(fill)
        ops = b"%.3f %.3f %.3f rg " % (r, g, b)
        if stroke:
            sr, sg, sb = rgb(stroke)
            ops += b"%.3f %.3f %.3f RG %.2f w " % (sr, sg, sb, line_width)
        ops += b"%.2f %.2f %.2f %.2f re %s" % (x, self.height - y - h, w, h, b"B" if stroke else b"f")
        self.pages[-1].append(ops)

    def image(self, x: float, y: float, w: float, h: float, png: bytes) -> None:
        """The PNG ``png`` scaled into the box whose top left is (x, y) pt."""
        self.images.append(png_rows(png))
        k = len(self.images)
        self._page_images[-1].append(k)
        self.pages[-1].append(b"q %.3f 0 0 %.3f %.3f %.3f cm /Im%d Do Q" % (w, h, x, self.height - y - h, k))

    def save(self, path: Path, title: str, creator: str = "mvsim") -> None:
        """Write every page to ``path``."""
        objects: list[bytes] = []

        def add(body: bytes) -> int:
            objects.append(body)
            return len(objects)

        def stream(header: bytes, data: bytes) -> bytes:
            return b"<< %s /Length %d >>\nstream\n%s\nendstream" % (header, len(data), data)

        catalog, pages_obj = add(b""), add(b"")  # filled in below, once the pages are numbered
        fonts = {name: add(b"<< /Type /Font /Subtype /Type1 /BaseFont /%s /Encoding /WinAnsiEncoding >>" % base.encode())
                 for name, base in _BASE.items()}
        image_ids = [add(stream(b"/Type /XObject /Subtype /Image /Width %d /Height %d /ColorSpace /DeviceRGB /BitsPerComponent 8 "
                                b"/Interpolate true /Filter /FlateDecode /DecodeParms << /Predictor 15 /Colors 3 /BitsPerComponent 8 /Columns %d >>"
                                % (w, h, w), data)) for w, h, data in self.images]
        font_dict = b" ".join(b"/%s %d 0 R" % (name.encode(), i) for name, i in fonts.items())
        kids = []
        for ops, used in zip(self.pages, self._page_images):
            content = add(stream(b"/Filter /FlateDecode", zlib.compress(b"\n".join(ops), 6)))
            xobjects = b" ".join(b"/Im%d %d 0 R" % (k, image_ids[k - 1]) for k in used)
            kids.append(add(b"<< /Type /Page /Parent %d 0 R /MediaBox [0 0 %.0f %.0f] /Contents %d 0 R "
                            b"/Resources << /Font << %s >> /XObject << %s >> >> >>"
                            % (pages_obj, self.width, self.height, content, font_dict, xobjects)))
        objects[catalog - 1] = b"<< /Type /Catalog /Pages %d 0 R >>" % pages_obj
        objects[pages_obj - 1] = b"<< /Type /Pages /Kids [%s] /Count %d >>" % (b" ".join(b"%d 0 R" % k for k in kids), len(kids))
        info = add(b"<< /Title %s /Creator %s /Producer (mvsim) >>" % (_string(title), _string(creator)))

        out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
        offsets = []
        for i, body in enumerate(objects, 1):
            offsets.append(len(out))
            out += b"%d 0 obj\n%s\nendobj\n" % (i, body)
        xref = len(out)
        out += b"xref\n0 %d\n0000000000 65535 f \n" % (len(objects) + 1)
        out += b"".join(b"%010d 00000 n \n" % o for o in offsets)
        out += b"trailer\n<< /Size %d /Root %d 0 R /Info %d 0 R >>\nstartxref\n%d\n%%%%EOF\n" % (len(objects) + 1, catalog, info, xref)
        Path(path).write_bytes(bytes(out))
