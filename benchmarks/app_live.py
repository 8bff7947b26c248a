"""The app under a dragged slider and during a run: renders per drag, and live frames per second (issue 25).

    python benchmarks/app_live.py [--moves 20] [--seconds 5] [--json FILE]

Starts ``mvsim-app`` on a free port and drives Debian's Chromium. The drag moves
the Image Generation Simulator's zoomed focal-length slider from end to end in
``--moves`` mouse moves; a MutationObserver counts the preview image's new
sources, and the time from the mouse's release to the last one is taken with
the browser's clock. The live frame: a run with a 30 s hold is started from the
main page, and the live frame's new sources are counted over ``--seconds``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from appserver import browser_page, serving

WATCH = """sel => { window.__times = []; const box = document.querySelector(sel); let last = null;
  const seen = () => { const imgs = [...box.querySelectorAll('img')]; const src = imgs.length ? imgs[imgs.length - 1].getAttribute('src') : null;
    if (src !== last) { last = src; window.__times.push(performance.now()); } };
  seen(); window.__times = [];
  new MutationObserver(seen).observe(box, {subtree: true, childList: true, attributes: true, attributeFilter: ['src']}); }"""


def _id(name: str) -> str:
    return f'[data-testid="{name}"]'


def drag(page, url: str, moves: int) -> dict:
    page.goto(url + "/preview")
    page.wait_for_function("document.querySelector('[data-testid=\"res-pos-after\"]').innerText.includes('um')")
    page.wait_for_timeout(1000)
    page.evaluate(WATCH, _id("preview-image"))
    # The slider beside the field: in the nearest element around the field that holds a slider.
    slider = page.locator(_id('field-camera.zoom.focal_length')).locator("xpath=ancestor::div[.//div[contains(@class, 'q-slider')]][1]").locator(".q-slider")
    box = slider.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 2, y)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] - 2, y, steps=moves)
    page.mouse.up()
    released = page.evaluate("performance.now()")
    page.wait_for_timeout(3000)
    times = page.evaluate("window.__times")
    return {"moves": moves, "renders": len(times), "last_render_after_release_ms": (max(times) - released) if times else None}


def live(page, url: str, seconds: float) -> dict:
    page.goto(url + "/")
    page.locator(_id("field-vbfm.calibration")).fill("paper")
    page.locator(_id("tab-force")).click()
    page.locator(_id("field-hold.duration")).fill("30")
    page.locator(_id("tab-simulation")).click()
    page.get_by_text("hold.duration=30.0").wait_for()
    page.locator(_id("run")).click(timeout=120_000)
    page.wait_for_function("sel => { const e = document.querySelector(sel); return e !== null && e.innerText.startsWith('running: hold'); }", arg=_id("status"), timeout=120_000)
    page.evaluate(WATCH, _id("live-frame"))
    page.wait_for_timeout(seconds * 1000)
    times = page.evaluate("window.__times")
    page.locator(_id("cancel")).click()
    return {"seconds": seconds, "frames": len(times), "frames_per_s": len(times) / seconds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=20)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with serving() as url, browser_page() as page:
        result = {"drag": drag(page, url, args.moves), "live": live(page, url, args.seconds)}
    d, lv = result["drag"], result["live"]
    print(f"drag: {d['moves']} moves -> {d['renders']} renders, the last {d['last_render_after_release_ms']:.0f} ms after the release")
    print(f"live frame: {lv['frames']} new frames in {lv['seconds']:g} s ({lv['frames_per_s']:.1f} a second)")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
