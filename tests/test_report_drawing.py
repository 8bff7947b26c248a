"""The report's drawing (issue 25): figures drawn in worker processes are the pictures drawn inline; the PDF writer's text and pictures read back."""

import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mvsim.reporting.document import Document, Figure  # noqa: E402
from mvsim.reporting.drawing import Painter, pictures  # noqa: E402
from mvsim.reporting.pdfcanvas import Canvas, png_rows, winansi  # noqa: E402


def a_figure(n: int = 3):
    fig, axes = plt.subplots(1, n, figsize=(7, 2.5))
    for k, ax in enumerate(axes):
        ax.plot(np.arange(10), np.arange(10) ** (k + 1), "o-")
        ax.set_title(f"panel {k}")
    fig.set_layout_engine("tight")
    return fig


def test_a_worker_draws_the_same_pictures_as_this_process():
    inline = pictures(a_figure())
    doc_inline = Document("x")
    doc_inline.add(Figure.later("built here", a_figure, 2))
    with Painter(2) as painter:
        doc = Document("x", painter=painter)
        doc.add(Figure("pickled", a_figure()))
        doc.add(Figure.later("built there", a_figure, 2))
        doc.finish()
    pickled, built = doc.figures
    assert (pickled.size, pickled.png_print, pickled.png) == inline
    assert (built.size, built.png_print, built.png) == (doc_inline.figures[0].size, doc_inline.figures[0].png_print, doc_inline.figures[0].png)
    assert built.png_print != pickled.png_print  # two panels, not three: the arguments reached the worker


def test_painter_maps_in_order():
    with Painter(2) as painter:
        assert painter.map(abs, list(range(-50, 0))) == list(range(50, 0, -1))


def test_the_pdf_writer_text_and_pictures_read_back(tmp_path):
    size, png_print, _ = pictures(a_figure())
    c = Canvas(595.0, 842.0)
    c.new_page()
    c.text(45, 60, "force (uN) <= 3 \\ 4 \u2264 5 \u00b5m", 9)
    c.rect(45, 80, 100, 20, "#d3e4f5", "#aaa")
    c.text(50, 94, "a bold cell", 8, bold=True)
    c.image(45, 120, 400, 400 * size[1] / size[0], png_print)
    c.new_page()
    c.text(45, 60, "page two", 9)
    path = tmp_path / "t.pdf"
    c.save(path, "a (title)")
    info = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True, check=True).stdout
    assert "Pages:           2" in info and "a (title)" in info
    text = subprocess.run(["pdftotext", "-raw", str(path), "-"], capture_output=True, text=True, check=True).stdout
    assert "force (uN) <= 3 \\ 4 <= 5 \u00b5m" in text and "a bold cell" in text and "page two" in text
    images = subprocess.run(["pdfimages", "-list", str(path)], capture_output=True, text=True, check=True).stdout.splitlines()[2:]
    w, h, _ = png_rows(png_print)
    assert len(images) == 1 and images[0].split()[3:5] == [str(w), str(h)]
    # The picture's rows decode (the PDF's PNG predictor) to the figure's pixels, exactly.
    import cv2

    subprocess.run(["pdfimages", "-png", str(path), str(tmp_path / "img")], check=True)
    extracted = cv2.imread(str(tmp_path / "img-000.png"), cv2.IMREAD_COLOR)
    assert np.array_equal(extracted, cv2.imdecode(np.frombuffer(png_print, np.uint8), cv2.IMREAD_COLOR))


def test_winansi_keeps_cp1252_and_spells_out_the_rest():
    assert winansi("\u00b5 \u00b1 \u00d7") == "\u00b5 \u00b1 \u00d7".encode("cp1252")
    assert winansi("\u2264\u2265\u03c3") == b"<=>=sigma"
    assert winansi("\u4e2d") == b"?"


def test_png_rows_refuses_what_the_pdf_cannot_take():
    import cv2

    ok, rgba = cv2.imencode(".png", np.zeros((4, 4, 4), np.uint8))
    with pytest.raises(ValueError, match="8-bit RGB"):
        png_rows(rgba.tobytes())
