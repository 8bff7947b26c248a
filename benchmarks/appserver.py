"""``mvsim-app`` on a free port with its folders in a temporary directory, and Debian's Chromium: what the app benchmarks drive."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Iterator

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"]


@contextlib.contextmanager
def serving() -> Iterator[str]:
    """The app's base URL while it runs (it is stopped on leaving)."""
    root = Path(tempfile.mkdtemp(prefix="mvsim-bench-app-"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_CURRENT_TEST"}
    app = subprocess.Popen([sys.executable, "-m", "mvsim.app", "--port", str(port), "--out", str(root / "outputs"), "--configs", str(root / "configs"),
                            "--reports", str(root / "reports")], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            try:
                urllib.request.urlopen(url + "/preview", timeout=2)
                break
            except OSError:
                time.sleep(0.3)
        yield url
    finally:
        app.terminate()
        app.wait(30)


@contextlib.contextmanager
def browser_page() -> Iterator:
    """A Chromium page, 1600 x 1100."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1600, "height": 1100})
            page.set_default_timeout(60_000)
            yield page
        finally:
            browser.close()
