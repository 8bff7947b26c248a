"""The metrics are converged in the numerical knobs: benchmarks/convergence.py's ladder (issue #22)."""

import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import convergence  # noqa: E402


def test_the_tolerance_disagrees_with_a_change_it_should_see():
    ok, ref = convergence.within, 65.0
    assert ok("force_control.max_force_error_uN", 0.50, 0.515, ref)  # 0.015 uN: inside the 0.02 uN floor
    assert not ok("force_control.max_force_error_uN", 0.50, 0.53, ref)
    assert not ok("force_control.max_force_error_uN", 5.0, 5.2, ref)  # 4 %
    assert not ok("force_control.settling_time_s", 0.1333, 0.1667, ref)  # a period later
    assert not ok("release.stuck_to_tip", True, False, ref)
    assert not ok("release.drag_um", 100.0, 106.0, ref) and ok("release.drag_um", 100.0, 104.0, ref)
    assert not ok("release.release_time_s", None, 0.9, ref)


def test_the_default_rung_matches_one_twice_as_fine():
    """The cheap rung: the defaults against the step halved and the outline's vertices doubled, at 20 Hz."""
    _, failures, lines = convergence.run_case(20.0, "default", [], rungs=(2,))
    assert failures == 0, "\n".join(lines)


def test_the_ladder_fails_a_step_too_coarse():
    """One physics step a period at 10 Hz: the release ends a period late and the VBFM error moves by
    0.007 uN; the ladder (against 1/8 of that step) must say so."""
    _, failures, lines = convergence.run_case(10.0, "default", ["physics.max_step=0.1"], rungs=(8,))
    assert failures > 0, "\n".join(lines)


@pytest.mark.slow
@pytest.mark.parametrize("args", [["--hz", "10", "20", "30", "40"], ["--hz", "30", "--preset", "microscope", "piezo"]], ids=["rates", "presets"])
def test_every_rung_of_the_ladder_is_within_the_tolerance(args):
    done = subprocess.run([sys.executable, str(BENCHMARKS / "convergence.py"), *args], capture_output=True, text=True, timeout=3000)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "0 values outside the tolerance over" in done.stdout
