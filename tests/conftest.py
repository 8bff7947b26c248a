import logging
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hydra import compose, initialize_config_module

from mvsim.runner.configure import build_config

# Every test computes its calibration and resolution afresh (a cached one would hide what a test
# changes at run time, e.g. a scrambled truth); tests/test_cache.py turns the cache on in a folder of its own.
os.environ["MVSIM_NO_CACHE"] = "1"


@pytest.fixture(autouse=True)
def _root_logging_restored():
    """A test that runs the CLI in-process gets Hydra's job logging on the root logger, its stream
    handler bound to that test's captured stderr: take it off again, or later tests log into a
    closed stream."""
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    yield
    for h in root.handlers[:]:
        if h not in handlers:
            root.removeHandler(h)
            h.close()
    root.setLevel(level)


@pytest.fixture
def compose_cfg():
    """Compose the app's config with overrides, as Hydra does for a run."""

    def _compose(*overrides: str):
        with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
            return compose(config_name="config", overrides=list(overrides))

    return _compose


@pytest.fixture
def config(compose_cfg):
    """The typed, validated Config for overrides."""

    def _config(*overrides: str):
        return build_config(compose_cfg(*overrides))

    return _config


MVSIM = Path(sys.executable).with_name("mvsim")


def run_mvsim(*args: str, cwd=None) -> subprocess.CompletedProcess:
    """Run the installed ``mvsim`` console script in a subprocess."""
    return subprocess.run([str(MVSIM), *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def wait_until(predicate, timeout: float = 60.0, what: str = "condition"):
    """Poll ``predicate`` until it returns something truthy (returned), or fail after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")
