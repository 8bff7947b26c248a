"""``mvsim-app`` in a real browser: Debian's Chromium driven by Playwright.

The app runs as its own command (``python -m mvsim.app``) on a free loopback
port, with its outputs in a temporary directory; every check reads what the
page shows and, where it can, compares it with the Python API or the files
the run wrote.
"""

import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
from conftest import run_mvsim

import mvsim
from mvsim.vision import vbfm

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# Without the networking flags Chromium keeps dialling Google's hosts, which this machine refuses.
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic"]
RUN_TIMEOUT_MS = 180_000


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_app(root: Path):
    """``mvsim-app`` as its own command on a free port, its folders and log below ``root``, once it answers."""
    port = _free_port()
    log = open(root / "app.log", "w")
    # NiceGUI takes a process with PYTEST_CURRENT_TEST for its own test harness: the app is a plain command here.
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_CURRENT_TEST"}
    proc = subprocess.Popen([sys.executable, "-m", "mvsim.app", "--port", str(port), "--out", str(root / "outputs"),
                             "--reports", str(root / "reports"), "--configs", str(root / "configs")], stdout=log, stderr=subprocess.STDOUT, cwd=root, env=env)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(url + "/preview", timeout=2).read()
            return proc, url, port, log
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()  # an app that never answered is not left serving after the tests
                proc.wait(10)
                pytest.fail(f"mvsim-app did not start: {(root / 'app.log').read_text()}")
            time.sleep(0.3)


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    root = tmp_path_factory.mktemp("app")
    proc, url, port, log = _start_app(root)
    yield SimpleNamespace(url=url, root=root, log=root / "app.log", port=port)
    proc.terminate()
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(10)
        raise
    finally:
        log.close()


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.fail("the browser tests need Chromium: apt-get install chromium (the README's set-up; .ci/run installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser, app):
    context = browser.new_context(viewport={"width": 1600, "height": 1100})
    pg = context.new_page()
    pg.set_default_timeout(30_000)
    yield pg
    context.close()


def _id(name: str) -> str:
    return f'[data-testid="{name}"]'


def _text_is(page, name: str, text: str, timeout: float = 30_000) -> None:
    page.wait_for_function("([sel, text]) => { const e = document.querySelector(sel); return e && e.innerText.trim() === text; }",
                           arg=[_id(name), text], timeout=timeout)


def _field_message(page, pid: str):
    return page.locator(f'label.q-field:has({_id("field-" + pid)}) .q-field__messages')


def _png(page, name: str) -> np.ndarray:
    src = page.locator(f"{_id(name)} img").get_attribute("src")
    assert src.startswith("data:image/png;base64,")
    return cv2.imdecode(np.frombuffer(base64.b64decode(src.split(",", 1)[1]), np.uint8), cv2.IMREAD_COLOR)


def test_the_app_says_where_it_serves(app):
    assert f"mvsim-app: serving on http://127.0.0.1:{app.port}/" in app.log.read_text()


# -- the Image Generation Simulator -----------------------------------------------------------------
def test_the_preview_shows_the_papers_resolutions_and_follows_the_zoom(page, app):
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-before", "4.48 um")
    _text_is(page, "res-pos-after", "1.12 um")
    before_src = page.locator(f"{_id('preview-image')} img").get_attribute("src")
    page.locator(_id("field-camera.zoom.focal_length")).fill("30")
    expected = mvsim.generate_images(["camera.zoom.focal_length=0.03"]).table
    _text_is(page, "res-pos-after", f"{expected['position_resolution_after_um']:.2f} um")
    _text_is(page, "res-force-after", f"{expected['force_resolution_after_uN']:.2f} uN")
    _text_is(page, "res-pos-before", "4.48 um")
    page.wait_for_function("([sel, old]) => { const e = document.querySelector(sel); return e !== null && e.getAttribute('src') !== old; }", arg=[f"{_id('preview-image')} img", before_src])
    assert page.locator(_id("fits")).inner_text().strip().endswith("fits the view")


# Counts the preview image's source changes (each a new render shown) from the moment it is installed.
COUNT_IMAGES = """sel => { window.__renders = 0; const box = document.querySelector(sel); let last = null;
    const seen = () => { const imgs = [...box.querySelectorAll('img')]; const src = imgs.length ? imgs[imgs.length - 1].getAttribute('src') : null;
        if (src !== last) { last = src; window.__renders += 1; } };
    seen(); window.__renders = 0;
    new MutationObserver(seen).observe(box, {subtree: true, childList: true, attributes: true, attributeFilter: ['src']}); }"""


# Twenty edits of a field at once, as fast as the page sends them (a drag's moves outrun the server).
BURST = """([sel, values]) => { const input = document.querySelector(sel);
    const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set;
    for (const v of values) { setter.call(input, v); input.dispatchEvent(new Event('input', {bubbles: true})); } }"""


def test_a_burst_of_edits_coalesces_and_the_last_value_wins(page, app):
    """Issue 25: dragging a slider queued 17 full reloads for 20 mouse moves. The edits made while one
    preview is computed fold into the next: a few renders for twenty edits, and the last value is shown."""
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    page.evaluate(COUNT_IMAGES, _id("preview-image"))
    values = [f"{20 + k}" for k in range(20)]  # mm, the last 39
    page.evaluate(BURST, [_id("field-camera.zoom.focal_length"), values])
    expected = mvsim.generate_images(["camera.zoom.focal_length=0.039"]).table
    _text_is(page, "res-pos-after", f"{expected['position_resolution_after_um']:.2f} um", timeout=60_000)
    page.wait_for_timeout(1500)  # anything still queued would show now
    renders = page.evaluate("window.__renders")
    assert page.locator(_id("field-camera.zoom.focal_length")).input_value() == "39"
    assert page.locator(_id("res-pos-after")).inner_text().strip() == f"{expected['position_resolution_after_um']:.2f} um"
    assert 1 <= renders <= 5, f"{renders} renders for 20 edits"


def test_a_dragged_slider_ends_on_its_last_value(page, app):
    """The slider beside a field, dragged end to end: the field and the numbers follow to its last value."""
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    # The slider beside the field: in the nearest element around the field that holds a slider.
    slider = page.locator(_id("field-camera.zoom.focal_length")).locator("xpath=ancestor::div[.//div[contains(@class, 'q-slider')]][1]").locator(".q-slider")
    box = slider.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 2, y)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] - 2, y, steps=20)
    page.mouse.up()
    # Near the slider's right end (60 mm): where the last move let go of it.
    page.wait_for_function("sel => Number(document.querySelector(sel)?.value) >= 55", arg=_id("field-camera.zoom.focal_length"))
    page.wait_for_timeout(1000)
    last = float(page.locator(_id("field-camera.zoom.focal_length")).input_value())
    expected = mvsim.generate_images([f"camera.zoom.focal_length={last / 1e3!r}"]).table
    _text_is(page, "res-pos-after", f"{expected['position_resolution_after_um']:.2f} um", timeout=60_000)


def test_an_invalid_value_shows_the_command_lines_message_at_its_field(page, app, tmp_path):
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    page.locator(_id("field-camera.zoom.focal_length")).fill("-1")
    cli = run_mvsim("task=preview", "camera.zoom.focal_length=-0.001", f"hydra.run.dir={tmp_path}").stderr.strip().splitlines()[-1]
    message = cli.removeprefix("mvsim: error: ")
    assert message != cli
    # The command line's message, its numbers in the field's unit (mm here, SI on the command line).
    from mvsim.app import params as P

    field = next(p for p in P.SCENE if p.key == "camera.zoom.focal_length")
    message = P.in_field_units(field, message)
    assert "(got -1 mm)" in message
    _field_message(page, "camera.zoom.focal_length").get_by_text(message, exact=True).wait_for()
    assert page.locator(".q-field--error").count() == 1  # that field alone
    page.locator(_id("field-camera.zoom.focal_length")).fill("35")
    _field_message(page, "camera.zoom.focal_length").get_by_text(message, exact=True).wait_for(state="detached")


def test_the_fields_hold_the_configs_values_from_the_first_paint(browser, app):
    """CI, stop 33: a field drawn empty and filled by the first validation could overwrite what the
    user typed meanwhile (the run then read ``vbfm.calibration=null``). Fields are drawn with their values."""
    c = mvsim.configure([])
    pg = browser.new_page(viewport={"width": 1600, "height": 1100})
    try:
        # No socket: the page shows what its HTML brought, and no validation can answer.
        pg.route("**/_nicegui_ws/**", lambda route: route.abort())
        pg.goto(app.url + "/", wait_until="domcontentloaded")
        pg.locator(_id("field-vbfm.calibration")).wait_for()
        assert pg.locator(_id("field-vbfm.calibration")).input_value() == c.vbfm.calibration
        pg.locator(_id("tab-force")).click()
        assert pg.locator(_id("field-hold.duration")).input_value() == f"{c.hold.duration:g}"
    finally:
        pg.close()


def test_two_tabs_keep_their_own_parameters(browser, app):
    zoomed = mvsim.generate_images(["camera.zoom.focal_length=0.03"]).table
    stiffer = mvsim.generate_images(["object.stiffness=5"]).table
    tabs = [browser.new_page(viewport={"width": 1600, "height": 1100}) for _ in range(2)]
    try:
        for t in tabs:
            t.goto(app.url + "/preview")
            _text_is(t, "res-pos-after", "1.12 um")
        tabs[0].locator(_id("field-camera.zoom.focal_length")).fill("30")
        tabs[1].locator(_id("field-object.stiffness")).fill("5")
        _text_is(tabs[0], "res-pos-after", f"{zoomed['position_resolution_after_um']:.2f} um")
        _text_is(tabs[1], "res-force-after", f"{stiffer['force_resolution_after_uN']:.2f} uN")
        _text_is(tabs[0], "res-force-after", f"{zoomed['force_resolution_after_uN']:.2f} uN")
        _text_is(tabs[1], "res-pos-after", "1.12 um")
        assert tabs[0].locator(_id("field-object.stiffness")).input_value() == "2.7778"
        assert tabs[1].locator(_id("field-camera.zoom.focal_length")).input_value() == "35"
    finally:
        for t in tabs:
            t.close()


def test_a_saved_scene_loads_back(page, app):
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    page.locator(_id("field-object.diameter")).fill("420")
    page.locator(_id("save-name")).fill("browser_scene")
    page.locator(_id("save")).click()
    page.get_by_text("run it with: mvsim --config-dir").wait_for()
    saved = app.root / "configs" / "experiment" / "browser_scene.yaml"
    assert "diameter: 0.00042" in saved.read_text()
    page.reload()
    _text_is(page, "res-pos-after", "1.12 um")
    assert page.locator(_id("field-object.diameter")).input_value() == "500"
    page.locator(_id("save-name")).fill("browser_scene")
    page.locator(_id("load")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.value === '420'", arg=_id("field-object.diameter"))


# -- the main app -----------------------------------------------------------------------------------
def test_debug_stop_after_gripper_position_lights_exactly_the_first_lamp(page, app):
    page.goto(app.url + "/")
    page.locator(_id("stop-gripper_position")).click()
    page.get_by_text("mvsim stop_after=gripper_position").wait_for()
    page.locator(_id("run")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('completed')", arg=_id("status"), timeout=RUN_TIMEOUT_MS)
    states = {s: page.locator(_id(f"lamp-{s}")).get_attribute("data-state") for s in
              ("gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release")}
    assert states == {"gripper_position": "passed", "camera_control": "idle", "jaw_position": "idle", "force_control": "idle", "hold": "idle", "release": "idle"}
    run_dir = Path(page.locator(_id("run-dir")).inner_text().removeprefix("run directory: ").strip())
    assert run_dir.is_relative_to(app.root / "outputs" / "app")
    run = mvsim.load(run_dir)
    assert run.completed and set(run.metrics["stages"]) == {"gripper_position"}
    assert run.config.stop_after.name == "gripper_position"
    assert page.locator(f"{_id('live-frame')} img").get_attribute("src").startswith("data:image/jpeg")


def test_the_gains_follow_the_sample_frequencys_presets_until_typed(page, app):
    page.goto(app.url + "/")
    page.locator(_id("tab-controllers")).click()
    kp, ki = page.locator(_id("field-controller.force.gains.kp")), page.locator(_id("field-controller.force.gains.ki"))
    page.wait_for_function("sel => document.querySelector(sel)?.value === '3.24'", arg=_id("field-controller.force.gains.kp"))
    page.locator(_id("field-sample_hz")).fill("10")
    at10 = mvsim.gains(mvsim.configure(["sample_hz=10"]), "force")
    page.wait_for_function("([sel, v]) => document.querySelector(sel)?.value === v", arg=[_id("field-controller.force.gains.kp"), f"{at10.kp:.6g}"])
    assert ki.input_value() == f"{at10.ki:.6g}"
    kp.fill("2.5")
    page.locator(_id("field-sample_hz")).fill("20")
    at20 = mvsim.gains(mvsim.configure(["sample_hz=20"]), "force")
    page.wait_for_function("([sel, v]) => document.querySelector(sel)?.value === v", arg=[_id("field-controller.force.gains.ki"), f"{at20.ki:.6g}"])
    assert kp.input_value() == "2.5"  # typed: it stays
    page.locator(_id("tab-simulation")).click()
    page.get_by_text("mvsim sample_hz=20.0 controller.force.gains.kp=2.5").wait_for()
    page.locator(_id("tab-controllers")).click()
    page.locator(_id("group-controller/force")).click()
    page.get_by_role("option", name="incremental_pid", exact=True).click()
    inc = mvsim.gains(mvsim.configure(["sample_hz=20", "controller/force=incremental_pid"]), "force")
    page.wait_for_function("([sel, v]) => document.querySelector(sel)?.value === v", arg=[_id("field-controller.force.gains.ki"), f"{inc.ki:.6g}"])


def _run_into_a_long_hold(page, app) -> None:
    """Start a run from the main page with a 300 s hold and wait until it holds (30 s of hold
    took under 6 s once the renderer reused still frames: the run ended before the test looked)."""
    page.goto(app.url + "/")
    page.locator(_id("field-vbfm.calibration")).fill("paper")
    page.locator(_id("tab-force")).click()
    page.locator(_id("field-hold.duration")).fill("300")
    page.locator(_id("tab-simulation")).click()
    page.get_by_text("hold.duration=300.0").wait_for()
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    try:
        page.locator(_id("run")).click(timeout=RUN_TIMEOUT_MS)  # enabled once the page has validated the edits (slow on a loaded machine)
    except PlaywrightTimeoutError as exc:
        # Say what the page said: once in a loaded suite the button stayed disabled for the whole wait.
        raise AssertionError(f"Run stayed disabled; status {page.locator(_id('status')).inner_text()!r}; app log tail: "
                             f"{app.log.read_text()[-2000:] if app.log.exists() else '(none)'}") from exc
    page.wait_for_function("sel => { const e = document.querySelector(sel); return e !== null && e.innerText.startsWith('running: hold'); }", arg=_id("status"), timeout=RUN_TIMEOUT_MS)


def _cancel(page) -> None:
    """Cancel the page's run and wait until it says so."""
    page.locator(_id("cancel")).click()
    page.wait_for_function("sel => { const e = document.querySelector(sel); return e !== null && e.innerText.startsWith('interrupted'); }", arg=_id("status"), timeout=60_000)


def test_cancel_stops_a_run_and_it_says_interrupted(page, app):
    _run_into_a_long_hold(page, app)
    _cancel(page)
    run_dir = Path(page.locator(_id("run-dir")).inner_text().removeprefix("run directory: ").strip())
    assert mvsim.load(run_dir).status == "interrupted"
    assert page.locator(_id("lamp-gripper_position")).get_attribute("data-state") == "passed"
    assert page.locator(_id("lamp-force_control")).get_attribute("data-state") == "passed"
    assert page.locator(_id("lamp-hold")).get_attribute("data-state") == "interrupted"  # cancelled there: not passed
    assert page.locator(_id("lamp-release")).get_attribute("data-state") == "idle"


def test_the_live_frame_shows_the_latest_picture_without_a_spinner(page, app):
    """Issue 23: the live frame was a loading spinner most of a run (a picture in 8 of 35 samples)."""
    _run_into_a_long_hold(page, app)
    # A spinner that can be seen (with no-spinner Quasar's loading overlay over a new source is empty).
    # Quasar keeps the shown picture while it decodes the next one: a sample sees a picture if any of its images is one.
    look = """sel => { const e = document.querySelector(sel); const imgs = [...e.querySelectorAll('img')];
        const img = imgs.find(i => i.complete && i.naturalWidth > 0 && getComputedStyle(i).opacity > 0.1);
        const seen = x => getComputedStyle(x).display !== 'none' && Number(getComputedStyle(x).opacity) > 0.1;
        return {spinner: [...e.querySelectorAll('.q-spinner')].some(seen) || [...e.querySelectorAll('.q-img__loading')].some(x => seen(x) && x.children.length > 0),
                picture: !!img && img.src.startsWith('data:image/jpeg'), images: imgs.length,
                src: img ? img.src.length + ':' + img.src.slice(200, 264) : ''}; }"""
    samples = []
    for _ in range(30):
        samples.append(page.evaluate(look, _id("live-frame")))
        page.wait_for_timeout(200)
    _cancel(page)
    assert not any(s["spinner"] for s in samples), samples
    assert sum(s["picture"] for s in samples) == len(samples), samples  # a picture in every sample
    assert len({s["src"] for s in samples}) >= 5, samples  # and it moves on: the latest frame, not the first


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    return mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper"], out=tmp_path_factory.mktemp("recorded") / "run")


def test_playback_shows_frame_n_of_a_run(page, app, recorded):
    page.goto(app.url + "/")
    page.locator(_id("tab-playback")).click()
    page.locator(_id("playback-dir")).fill(str(recorded.path))
    page.locator(_id("playback-open")).click()
    n = recorded.recording().count()
    _text_is(page, "playback-info", f"{n} frames, t = 0 to {recorded.to_pandas()['t [s]'].iloc[-1]:.2f} s")
    page.locator(_id("playback-frame")).fill("5")
    page.locator(_id("playback-show")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('frame 5 ')", arg=_id("playback-caption"))
    t, record, expected = recorded.recording().frame(5, overlay=True)
    assert page.locator(_id("playback-caption")).inner_text().startswith(f"frame 5 | t = {t:.3f} s | gripper_position |")
    assert np.array_equal(_png(page, "playback-image"), expected)


WATCH_CAPTION = """sel => { window.shown = [];
  new MutationObserver(() => { const m = document.querySelector(sel)?.innerText.match(/^frame \\d+ \\| t = ([0-9.]+) s/);
    if (m) window.shown.push([performance.now() / 1000, +m[1]]); })
    .observe(document.querySelector(sel), {subtree: true, childList: true, characterData: true}); }"""


@pytest.mark.parametrize("speed", [0.25, 1.0])
def test_playback_plays_to_the_end_at_the_chosen_speed(page, app, recorded, speed):
    page.goto(app.url + "/")
    page.locator(_id("tab-playback")).click()
    page.locator(_id("playback-dir")).fill(str(recorded.path))
    page.locator(_id("playback-open")).click()
    n = recorded.recording().count()
    page.get_by_text(f"{n} frames").wait_for()
    page.locator(_id("playback-speed")).click()
    page.get_by_role("option", name=f"{speed:g}x", exact=True).click()
    page.evaluate(WATCH_CAPTION, _id("playback-caption"))
    page.locator(_id("playback-play")).click()
    page.wait_for_function("([sel, n]) => document.querySelector(sel)?.innerText.startsWith(`frame ${n} `)", arg=[_id("playback-caption"), n - 1], timeout=60_000)
    page.get_by_role("button", name="Play").wait_for()  # it stopped at the end
    shown = np.array(page.evaluate("window.shown"))
    wall, sim = shown[:, 0] - shown[0, 0], shown[:, 1] - shown[0, 1]
    assert sim[-1] == pytest.approx(recorded.to_pandas()["t [s]"].iloc[-1], abs=1e-3)
    # Simulated time against the browser's clock: its slope is the speed (the page keeps to it by skipping frames).
    slope = np.polyfit(wall, sim, 1)[0]
    assert slope == pytest.approx(speed, rel=0.35), shown


def test_a_calibration_from_the_app_writes_calibration_json_and_is_used(page, app):
    page.goto(app.url + "/")
    page.locator(_id("tab-calibration")).click()
    page.locator(_id("cal-velocity")).fill("40")
    page.locator(_id("cal-run")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('wrote ')", arg=_id("cal-status"), timeout=RUN_TIMEOUT_MS)
    path = Path(page.locator(_id("cal-status")).inner_text().removeprefix("wrote ").strip())
    assert path.name == "calibration.json" and path.is_relative_to(app.root / "outputs" / "app")
    cal = vbfm.load(path)
    assert cal.jaw_velocity_m_per_s == pytest.approx(40e-6)
    assert f"r2 = {cal.r2:.6f}" in page.locator(_id("cal-fit")).inner_text()
    assert page.locator(f"{_id('cal-figure')} img").get_attribute("src").startswith("data:image/png")
    page.locator(_id("cal-use")).click()
    page.locator(_id("tab-simulation")).click()
    page.wait_for_function("([sel, p]) => document.querySelector(sel)?.innerText.includes(p)", arg=[_id("summary"), f"vbfm.calibration={path}"])


def test_results_show_the_metrics_of_each_stage(page, app, recorded):
    page.goto(app.url + "/")
    page.locator(_id("tab-results")).click()
    page.locator(_id("results-dir")).fill(str(recorded.path))
    page.locator(_id("results-open")).click()
    table = page.locator(_id("metrics-gripper_position"))
    table.get_by_text("settling_time_x_s").wait_for()
    value = recorded.metrics["gripper_position"]["settling_time_x_s"]
    assert table.locator("tr:has-text('settling_time_x_s') td").nth(1).inner_text().strip() == f"{value:.4g}"
    page.wait_for_function("sel => (document.querySelector(sel)?.getAttribute('src') || '').startsWith('data:image/png')",
                           arg=f"{_id('figure-image-gripper_position')} img")


# -- sweeps -----------------------------------------------------------------------------------------
def test_the_sweeps_page_lists_the_experiments(page, app):
    page.goto(app.url + "/sweeps")
    table = page.locator(_id("experiments"))
    table.locator("tbody tr").first.wait_for()
    shown = [c.strip() for c in table.locator("tbody tr td:nth-child(2)").all_inner_texts()]
    assert shown == list(mvsim.experiments())


@pytest.mark.parametrize("extra,said", [
    ("hydra.sweep.subdir=../../..", "Hydra's own settings"),
    ("hydra.job_logging.handlers.file.filename=/tmp/mvsim-hostile.log", "Hydra's own settings"),
    ("object.adhesion.work=0", "not a parameter the app shows"),
    ("vbfm.calibration=/etc/hostname", "must be below"),
])
def test_the_sweeps_page_refuses_what_it_does_not_show_at_the_field(page, app, extra, said):
    before = set((app.root / "outputs").rglob("*")) if (app.root / "outputs").exists() else set()
    page.goto(app.url + "/sweeps")
    page.locator(f'{_id("experiments")} tr:has(td:text-is("calibration")) .q-checkbox').click()
    page.locator(_id("sweep-extra")).fill(extra)
    page.locator(_id("sweep-run")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('not started')", arg=_id("sweep-status"))
    assert said in page.locator(_id("sweep-status")).inner_text()
    # ... said at the field too, and nothing written.
    page.get_by_text(said).first.wait_for()
    after = set((app.root / "outputs").rglob("*")) if (app.root / "outputs").exists() else set()
    assert after == before and not Path("/tmp/mvsim-hostile.log").exists()


def test_a_scene_is_saved_only_below_the_configs_folder(page, app, tmp_path):
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    outside = tmp_path / "elsewhere"
    page.locator(_id("save-dir")).fill(str(outside))
    page.locator(_id("save-name")).fill("escaped")
    page.locator(_id("save")).click()
    page.get_by_text("not saved: the directory must be below").wait_for()
    assert not outside.exists()
    page.locator(_id("save-dir")).fill("../../escaped")
    page.locator(_id("save")).click()
    page.get_by_text("not saved: the directory must be below").wait_for()
    assert not (app.root / "escaped").exists() and not (app.root.parent / "escaped").exists()


@pytest.mark.slow
def test_a_sweep_from_the_app_reports(page, app):
    page.goto(app.url + "/sweeps")
    page.locator(f'{_id("experiments")} tr:has(td:text-is("calibration")) .q-checkbox').click()
    page.locator(_id("sweep-extra")).fill("calibration.jaw_velocity=40e-6 camera.zoom.focal_length=0.035")
    page.locator(_id("sweep-run")).click()
    link = page.locator(_id("sweep-report"))
    link.wait_for(state="visible", timeout=RUN_TIMEOUT_MS)
    assert "completed: 1 completed" in page.locator(_id("sweep-status")).inner_text()
    html = urllib.request.urlopen(app.url + link.get_attribute("href")).read().decode()
    assert "<html" in html and "calibration" in html
    sweep_dirs = list((app.root / "outputs" / "app" / "multirun").glob("*/*-calibration"))
    assert len(sweep_dirs) == 1
    assert json.loads((sweep_dirs[0] / "0" / "status.json").read_text())["status"] == "completed"


# -- what users hit (issue #23) ---------------------------------------------------------------------
def test_invalid_input_is_said_in_the_fields_units_and_the_views_go_stale(page, app):
    page.goto(app.url + "/preview")
    _text_is(page, "res-pos-after", "1.12 um")
    assert page.locator(_id("preview-image")).get_attribute("data-stale") == "false"
    page.locator(_id("field-gripper.jaw_gap")).fill("-5")
    message = _field_message(page, "gripper.jaw_gap")
    message.get_by_text("(got -5 um)").wait_for()
    assert "0.005" not in message.inner_text()
    page.wait_for_function("sel => document.querySelector(sel)?.getAttribute('data-stale') === 'true'", arg=_id("preview-image"))
    assert "stale: of the last valid input" in page.locator(_id("fits")).inner_text()
    page.locator(_id("field-gripper.jaw_gap")).fill("")
    message.get_by_text("needs a value in um").wait_for()
    # A decimal comma is a decimal point, not Hydra's list.
    page.locator(_id("field-gripper.jaw_gap")).fill("300,5")
    page.wait_for_function("sel => document.querySelector(sel)?.getAttribute('data-stale') === 'false'", arg=_id("preview-image"))
    assert "multirun" not in page.content()


def test_a_field_that_is_no_number_says_why_the_run_waits(page, app):
    page.goto(app.url + "/")
    page.locator(_id("tab-controllers")).click()
    page.locator(_id("field-sample_hz")).fill("abc")
    page.locator(_id("tab-simulation")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('not ready: ')", arg=_id("status"))
    assert "sample_hz" in page.locator(_id("status")).inner_text() or "sample frequency" in page.locator(_id("status")).inner_text()
    assert page.locator(_id("run")).is_disabled()
    page.get_by_text("Not ready:").first.wait_for()
    page.locator(_id("tab-controllers")).click()
    page.locator(_id("field-sample_hz")).fill("20")
    page.locator(_id("tab-simulation")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText === 'ready'", arg=_id("status"))
    assert page.locator(_id("run")).is_enabled()


def test_the_guide_and_reset(page, app):
    page.goto(app.url + "/")
    page.locator(_id("tab-guide")).click()
    page.locator(_id("guide")).get_by_text("The episode").wait_for()
    page.locator(_id("tab-model")).click()
    page.locator(_id("field-object.diameter")).fill("420")
    page.locator(_id("group-object")).click()
    page.get_by_role("option", name="hydrogel", exact=True).click()
    page.locator(_id("tab-simulation")).click()
    page.get_by_text("object=hydrogel").first.wait_for()
    page.locator(_id("reset")).click()
    page.locator(_id("tab-model")).click()
    # Reset draws the fields again: for a moment there is no field to read (a loaded machine shows it).
    page.wait_for_function("sel => { const e = document.querySelector(sel); return e !== null && e.value === '500'; }", arg=_id("field-object.diameter"))
    page.locator(_id("tab-simulation")).click()
    page.wait_for_function("sel => { const e = document.querySelector(sel); return e !== null && !e.innerText.includes('object=hydrogel'); }", arg=_id("summary"))


def test_a_rejected_sweep_says_why_on_the_page(page, app):
    page.goto(app.url + "/sweeps")
    page.locator(f'{_id("experiments")} tr:has(td:text-is("calibration")) .q-checkbox').click()
    page.locator(_id("sweep-extra")).fill("sample_hz=0")
    page.locator(_id("sweep-run")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.includes('rejected')", arg=_id("sweep-status"), timeout=120_000)
    assert "sample_hz: must be" in page.locator(_id("sweep-status")).inner_text()


def test_playing_and_one_frame_are_two_modes_and_play_resumes(page, app, recorded):
    from playwright.sync_api import expect

    page.goto(app.url + "/")
    page.locator(_id("tab-playback")).click()
    page.locator(_id("playback-dir")).fill(str(recorded.path))
    page.locator(_id("playback-open")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.includes('frames')", arg=_id("playback-info"))
    page.locator(_id("playback-speed")).click()
    page.get_by_role("option", name="0.25x", exact=True).click()
    page.locator(_id("playback-play")).click()
    page.wait_for_function("sel => document.querySelector(sel)?.innerText.startsWith('frame 3 ')", arg=_id("playback-caption"))
    assert page.locator(_id("playback-frame")).is_disabled() and page.locator(_id("playback-show")).is_disabled()
    page.locator(_id("playback-play")).click()  # pause
    # The page hears of the pause from the server: under load the field is enabled a moment later.
    expect(page.locator(_id("playback-frame"))).to_be_enabled(timeout=60_000)
    paused = int(page.locator(_id("playback-frame")).input_value())
    assert paused >= 3
    page.locator(_id("playback-play")).click()  # play on: from where it was, not from frame 0
    page.wait_for_function("([sel, n]) => { const m = document.querySelector(sel)?.innerText.match(/^frame (\\d+) /); return m && +m[1] > n; }",
                           arg=[_id("playback-caption"), paused])
    page.locator(_id("playback-play")).click()


def test_the_playback_tab_offers_the_runs_that_exist(page, app):
    made = mvsim.run(["stop_after=gripper_position", "vbfm.calibration=paper"], out=app.root / "outputs" / "app" / "offered" / "run")
    page.goto(app.url + "/")
    page.locator(_id("tab-playback")).click()
    page.locator(_id("playback-refresh")).click()
    page.locator(_id("playback-runs")).click()
    # The app's own runs with frames (this module's runs wrote some below --out).
    page.get_by_role("option", name="app/offered/run (completed)").wait_for()
    page.get_by_role("option", name="app/offered/run (completed)").click()
    _text_is(page, "playback-info", f"{made.recording().count()} frames, t = 0 to {made.to_pandas()['t [s]'].iloc[-1]:.2f} s")


@pytest.mark.slow
def test_stopping_the_app_ends_every_process_it_started(browser, tmp_path):
    """A sweep's joblib workers and their resource trackers end with the app (they were left idling)."""
    from mvsim.app.worker import descendants

    proc, url, _, log = _start_app(tmp_path)
    try:
        page = browser.new_page()
        page.goto(url + "/sweeps")
        page.locator(f'{_id("experiments")} tr:has(td:text-is("robustness")) .q-checkbox').click()  # long: stopped early
        page.locator(_id("sweep-run")).click()
        page.wait_for_function("sel => /runs done/.test(document.querySelector(sel)?.innerText)", arg=_id("sweep-status"), timeout=RUN_TIMEOUT_MS)
        deadline = time.monotonic() + 60
        while len(descendants(proc.pid)) < 3 and time.monotonic() < deadline:
            time.sleep(0.5)
        started = descendants(proc.pid)
        assert len(started) >= 3  # the sweep's worker and its joblib workers
        page.close()
    finally:
        proc.send_signal(signal.SIGINT)  # Ctrl-C
        proc.wait(60)
        log.close()
    deadline = time.monotonic() + 15
    alive = lambda: [p for p in started if Path(f"/proc/{p}").exists() and Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"]  # noqa: E731
    while alive() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not alive(), [Path(f"/proc/{p}/cmdline").read_bytes() for p in alive()]
    log_text = (tmp_path / "app.log").read_text()
    assert "Traceback" not in log_text, log_text[-2500:]
    assert "Application shutdown failed" not in (tmp_path / "app.log").read_text()
