"""mvsim-app off loopback asks for its token; every page sends the browser's safety headers; the
websocket takes the app's own origin only. The app runs as its own command on a free port."""

import os
import re
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

import pytest

pytest.importorskip("nicegui")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(tmp_path, host: str):
    port = _free_port()
    log = tmp_path / f"app-{host}.log"
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_CURRENT_TEST"}
    proc = subprocess.Popen([sys.executable, "-m", "mvsim.app", "--host", host, "--port", str(port), "--out", str(tmp_path / "o"),
                             "--reports", str(tmp_path / "r"), "--configs", str(tmp_path / "c")], stdout=open(log, "w"), stderr=subprocess.STDOUT, env=env)
    deadline = time.monotonic() + 60
    while "serving on" not in log.read_text():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(log.read_text())
        time.sleep(0.2)
    base = f"http://127.0.0.1:{port}"
    while True:
        try:
            urllib.request.urlopen(base + "/favicon.ico", timeout=2)
            break
        except urllib.error.HTTPError:
            break  # it answers
        except OSError:
            if time.monotonic() > deadline:
                proc.kill()
                pytest.fail(log.read_text())
            time.sleep(0.2)
    return proc, base, port, log.read_text()


def _get(url: str, headers: dict | None = None):
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers or {}), timeout=10) as r:
            return r.status, r.headers
    except urllib.error.HTTPError as exc:
        return exc.code, exc.headers


@pytest.fixture(scope="module")
def off_loopback(tmp_path_factory):
    proc, base, port, printed = _start(tmp_path_factory.mktemp("off"), "0.0.0.0")
    yield base, port, printed
    proc.terminate()
    proc.wait(30)


def test_off_loopback_a_request_without_the_token_is_refused(off_loopback):
    base, _, printed = off_loopback
    token = re.search(r"\?token=([\w-]+)", printed).group(1)
    assert printed.count(token) == 1  # printed once, at start
    for path in ("/", "/preview", "/sweeps", "/reports/", "/_nicegui_ws/socket.io/?EIO=4&transport=polling"):
        assert _get(base + path)[0] == 401, path
    assert _get(base + "/?token=wrong")[0] == 401
    status, headers = _get(f"{base}/?token={token}")
    assert status == 200
    assert f"mvsim_token={token}" in headers["set-cookie"] and "HttpOnly" in headers["set-cookie"]
    # The cookie alone then serves the pages.
    assert _get(base + "/preview", {"Cookie": f"mvsim_token={token}"})[0] == 200


def test_every_response_carries_the_safety_headers(off_loopback):
    base, _, _ = off_loopback
    for status, headers in (_get(base + "/"), _get(base + "/preview")):
        assert headers["X-Frame-Options"] == "DENY" and headers["X-Content-Type-Options"] == "nosniff"
        assert "frame-ancestors 'none'" in headers["Content-Security-Policy"] and headers["Referrer-Policy"] == "no-referrer"


def test_the_websocket_takes_only_the_apps_own_origin(off_loopback):
    base, port, printed = off_loopback
    token = re.search(r"\?token=([\w-]+)", printed).group(1)
    poll = base + "/_nicegui_ws/socket.io/?EIO=4&transport=polling"
    cookie = f"mvsim_token={token}"
    assert _get(poll, {"Cookie": cookie, "Origin": "http://evil.example"})[0] == 400
    assert _get(poll, {"Cookie": cookie, "Origin": f"http://127.0.0.1:{port}"})[0] == 200


def test_on_loopback_no_token_is_asked_and_the_headers_are_sent(tmp_path):
    proc, base, _, printed = _start(tmp_path, "127.0.0.1")
    try:
        assert "token" not in printed
        status, headers = _get(base + "/preview")
        assert status == 200 and headers["X-Frame-Options"] == "DENY"
    finally:
        proc.terminate()
        proc.wait(30)
