"""Screenshots of every page of ``mvsim-app`` for the README, taken in Debian's Chromium.

    python docs/app/make_screenshots.py [OUT_DIR]     (default: this directory)

Starts the app on a free loopback port with its runs in a temporary
directory, runs what each page shows (an episode, a calibration, a one-run
sweep), and writes one PNG per page. Needs the ``app`` and ``test`` extras
and ``/usr/bin/chromium``.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from PIL import Image
from playwright.sync_api import sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]
WIDTH = 1280  # px of the saved pictures


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _id(name: str) -> str:
    return f'[data-testid="{name}"]'


def _save(page, out: Path, name: str, full: bool = False) -> None:
    path = out / f"{name}.png"
    page.screenshot(path=str(path), full_page=full)
    img = Image.open(path)
    if img.width > WIDTH:
        img = img.resize((WIDTH, round(img.height * WIDTH / img.width)), Image.LANCZOS)
    img.convert("P", palette=Image.ADAPTIVE, colors=256).save(path, optimize=True)
    print(f"wrote {path} ({path.stat().st_size // 1024} kB)")


def _wait_text(page, name: str, starts: str, timeout: float = 300_000) -> None:
    page.wait_for_function("([sel, s]) => document.querySelector(sel).innerText.startsWith(s)", arg=[_id(name), starts], timeout=timeout)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    root = Path(tempfile.mkdtemp(prefix="mvsim-app-shots-"))
    port = _port()
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_CURRENT_TEST"}
    app = subprocess.Popen([sys.executable, "-m", "mvsim.app", "--port", str(port), "--out", str(root / "outputs"),
                            "--reports", str(root / "reports"), "--configs", str(root / "configs")], env=env, cwd=root)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            try:
                urllib.request.urlopen(url + "/preview", timeout=2)
                break
            except OSError:
                time.sleep(0.3)
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1600, "height": 1150})
            page.set_default_timeout(60_000)

            page.goto(url + "/preview")
            _wait_text(page, "res-pos-after", "1.12")
            page.wait_for_timeout(500)
            _save(page, out, "preview")

            page.goto(url + "/")
            page.locator(_id("tab-controllers")).click()
            page.wait_for_timeout(800)
            _save(page, out, "controllers")
            page.locator(_id("tab-camera")).click()
            page.wait_for_timeout(500)
            _save(page, out, "camera")

            page.locator(_id("tab-simulation")).click()
            page.locator(_id("run")).click()
            _wait_text(page, "status", "running: force control")
            page.wait_for_timeout(1200)
            _save(page, out, "simulation-running")
            _wait_text(page, "status", "completed")
            page.wait_for_timeout(500)
            _save(page, out, "simulation-done")

            page.locator(_id("tab-playback")).click()
            page.locator(_id("playback-frame")).fill("100")
            page.locator(_id("playback-show")).click()
            _wait_text(page, "playback-caption", "frame 100 ")
            page.wait_for_timeout(500)
            _save(page, out, "playback")

            page.locator(_id("tab-results")).click()
            page.locator(_id("results-tab-force_control")).click()
            page.wait_for_function("sel => (document.querySelector(sel)?.getAttribute('src') || '').startsWith('data:image/png')",
                                   arg=f"{_id('figure-image-force_control')} img")
            page.wait_for_timeout(500)
            _save(page, out, "results")

            page.locator(_id("tab-calibration")).click()
            page.locator(_id("cal-run")).click()
            _wait_text(page, "cal-status", "wrote ")
            page.wait_for_timeout(800)
            _save(page, out, "calibration")

            page.goto(url + "/sweeps")
            page.locator(f'{_id("experiments")} tr:has(td:text-is("calibration")) .q-checkbox').click()
            page.locator(_id("sweep-extra")).fill("calibration.jaw_velocity=40e-6 camera.zoom.focal_length=0.035")
            page.locator(_id("sweep-run")).click()
            page.locator(_id("sweep-report")).wait_for(state="visible", timeout=300_000)
            _save(page, out, "sweeps")
            browser.close()
    finally:
        app.terminate()
        app.wait(20)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)
