import json

import cv2
import pytest
from conftest import run_mvsim


def test_preview_end_to_end(tmp_path):
    run_dir = tmp_path / "run"
    proc = run_mvsim("task=preview", f"hydra.run.dir={run_dir}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "4.48 um" in proc.stdout and "1.12 um" in proc.stdout
    assert "4.48 x 4.48 mm" in proc.stdout
    m = json.loads((run_dir / "metrics.json").read_text())["preview"]
    assert m["position_resolution_before_um"] == pytest.approx(4.483)
    assert round(m["position_resolution_after_um"], 2) == 1.12
    assert m["force_resolution_before_uN"] == pytest.approx(2.7778 * 4.483)
    assert m["force_resolution_after_uN"] == pytest.approx(2.7778 * 0.03923 / 0.035)
    assert m["motion_range_before_mm"] == pytest.approx([4.483, 4.483])
    assert m["motion_range_after_mm"] == pytest.approx([1.120857, 1.120857], rel=1e-5)
    assert m["fits_zoomed_view"] is True
    img = cv2.imread(str(run_dir / "preview.png"))
    assert img is not None and img.shape[1] > 2000 and img.shape[0] > 1000
    assert not list(run_dir.glob(".*.tmp"))


def test_preview_force_resolution_follows_the_stiffness(tmp_path):
    run_dir = tmp_path / "run"
    proc = run_mvsim("task=preview", "object.stiffness=5.0", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 0, proc.stderr
    m = json.loads((run_dir / "metrics.json").read_text())["preview"]
    assert m["force_resolution_after_uN"] == pytest.approx(5.0 * 0.03923 / 0.035)


def test_preview_sweep_over_zoom(tmp_path):
    sweep = tmp_path / "sweep"
    proc = run_mvsim("-m", "task=preview", "camera.zoom.focal_length=0.02,0.035,0.05", f"hydra.sweep.dir={sweep}")
    assert proc.returncode == 0, proc.stderr
    results = {}
    for i in range(3):
        m = json.loads((sweep / str(i) / "metrics.json").read_text())["preview"]
        assert (sweep / str(i) / "preview.png").exists()
        results[m["focal_length_after_m"]] = m
    assert sorted(results) == [0.02, 0.035, 0.05]
    assert results[0.02]["position_resolution_after_um"] == pytest.approx(0.03923 / 0.02 * 1e6 * 1e-6)
    # At f = 50 mm the open tips fall outside the zoomed view: reported, not fatal, for a preview.
    assert results[0.05]["fits_zoomed_view"] is False
    assert results[0.035]["fits_zoomed_view"] is True
