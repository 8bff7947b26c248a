"""How long the Image Generation Simulator takes from an edit to the new numbers and views on screen.

    python benchmarks/app_preview.py [--edits 20] [--json FILE]

Starts ``mvsim-app`` on a free port and drives Debian's Chromium: each edit sets
the zoomed focal length and fires the field's input event, and a
MutationObserver in the page stamps when the position resolution's text and
when the image change (``performance.now()``, the browser's own clock: no
Playwright round trip in the numbers). Issue #13's goal is 300 ms.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from appserver import browser_page, serving

EDIT = """([value]) => new Promise(resolve => {
  const input = document.querySelector('[data-testid="field-camera.zoom.focal_length"]');
  const label = document.querySelector('[data-testid="res-pos-after"]');
  const img = () => document.querySelector('[data-testid="preview-image"] img');
  const text0 = label.innerText, src0 = img().getAttribute('src');
  let tText = null, tImg = null;
  const t0 = performance.now();
  const done = () => { if (tText !== null && tImg !== null) { obs.disconnect(); resolve([tText - t0, tImg - t0]); } };
  const obs = new MutationObserver(() => {
    const now = performance.now();
    if (tText === null && label.innerText !== text0) tText = now;
    if (tImg === null && img().getAttribute('src') !== src0) tImg = now;
    done();
  });
  obs.observe(document.body, {subtree: true, childList: true, characterData: true, attributes: true});
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
  setter.call(input, value);
  input.dispatchEvent(new Event('input', {bubbles: true}));
})"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edits", type=int, default=20)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with serving() as base, browser_page() as page:
        url = base + "/preview"
        page.goto(url)
        page.wait_for_function("document.querySelector('[data-testid=\"res-pos-after\"]').innerText.includes('um')")
        page.wait_for_timeout(1000)
        texts, images, made = [], [], []
        for k in range(args.edits + 2):
            f = 30 + (k % 10)  # mm; each edit differs from the one before
            t_text, t_img = page.evaluate(EDIT, [str(f)])
            made.append(float(page.locator('[data-testid="timing"]').inner_text().split()[-2]))
            if k >= 2:  # the first two warm the caches
                texts.append(t_text)
                images.append(t_img)
            page.wait_for_timeout(200)

    def row(name: str, v: list[float]) -> str:
        v = sorted(v)
        return f"| {name} | {statistics.median(v):.0f} | {v[int(0.9 * (len(v) - 1))]:.0f} | {v[-1]:.0f} |"

    print(f"{args.edits} edits of the zoomed focal length, ms (median, 90th percentile, largest)")
    print("| from the edit to | median | p90 | max |\n|---|---|---|---|")
    print(row("the new position resolution on screen", texts))
    print(row("the new views on screen", images))
    print(row("(the server's share: compose, validate, render, encode)", made[2:]))
    if args.json:
        v = sorted(images)
        args.json.write_text(json.dumps({"edits": args.edits, "text_ms_median": statistics.median(texts), "image_ms_median": statistics.median(v),
                                         "image_ms_p95": v[min(len(v) - 1, int(round(0.95 * (len(v) - 1))))], "server_ms_median": statistics.median(made[2:])}, indent=2) + "\n")


if __name__ == "__main__":
    main()
