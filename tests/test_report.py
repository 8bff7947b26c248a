import json
import shutil

import pytest
from conftest import MVSIM, run_mvsim

from mvsim.reporting import build

pytestmark = pytest.mark.slow  # sweeps of real runs


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweeps")
    jobs = [
        ("gripper_position", ["sample_hz=30", "controller/gripper=p,incremental_pid"]),
        ("jaw_position", ["sample_hz=30"]),
        ("force_control", ["sample_hz=30", "controller/force=positional_pid", "vision.gap_method=center_point,find_peaks"]),
        ("calibration", ["calibration.jaw_velocity=20e-6", "camera.zoom.focal_length=0.035"]),
        ("camera_control", ["camera.zoom.focal_length=0.035"]),
        ("stability", ["stability.repeats=5"]),
        ("showcase", ["stop_after=release"]),
    ]
    for name, overrides in jobs:
        proc = run_mvsim("-m", f"experiment={name}", *overrides, f"hydra.sweep.dir={root / name}", "hydra.launcher.n_jobs=2")
        assert proc.returncode == 0, proc.stderr
    # A run whose metrics.json is broken must be listed, not dropped.
    broken = root / "jaw_position" / "broken"
    shutil.copytree(root / "jaw_position" / "0", broken)
    (broken / "metrics.json").write_text("{ not json")
    return root


def _html_texts(html: str) -> tuple[list[str], list[str]]:
    """The cell texts and the figure captions of a report's HTML."""
    from html.parser import HTMLParser

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.cells, self.captions, self._in, self._buf = [], [], None, []

        def handle_starttag(self, tag, attrs):
            if tag in ("td", "th", "figcaption"):
                self._in, self._buf = tag, []

        def handle_endtag(self, tag):
            if tag == self._in:
                text = "".join(self._buf).strip()
                (self.captions if tag == "figcaption" else self.cells).append(text)
                self._in = None

        def handle_data(self, data):
            if self._in:
                self._buf.append(data)

    parser = Cells()
    parser.feed(html)
    return parser.cells, parser.captions


def check_pdf(pdf_path, html: str) -> None:
    """A4 portrait pages only, every table cell and figure caption of the HTML whole in the PDF, no text under 8 pt."""
    import re
    import subprocess

    from pypdf import PdfReader

    info = subprocess.run(["pdfinfo", "-f", "1", "-l", "9999", str(pdf_path)], capture_output=True, text=True, check=True).stdout
    sizes = re.findall(r"Page\s+\d+ size:\s+([\d.]+) x ([\d.]+) pts", info)
    assert sizes and all((round(float(w)), round(float(h))) == (595, 842) for w, h in sizes), set(sizes)
    text = subprocess.run(["pdftotext", "-raw", str(pdf_path), "-"], capture_output=True, text=True, check=True).stdout
    flat = re.sub(r"\s+", "", text)
    cells, captions = _html_texts(html)
    for item in cells + captions:
        assert re.sub(r"\s+", "", item) in flat, item
    smallest = []

    def visit(t, cm, tm, font, size):
        if t.strip():
            scale = abs(tm[0] * tm[3] - tm[1] * tm[2]) ** 0.5 * abs(cm[0] * cm[3] - cm[1] * cm[2]) ** 0.5
            smallest.append(size * scale)

    for page in PdfReader(str(pdf_path)).pages:
        page.extract_text(visitor_text=visit)
    assert smallest and min(smallest) >= 8 - 1e-6, min(smallest)


def test_report_holds_every_table_with_numbers_from_the_runs(small_sweep, tmp_path):
    import pandas as pd

    summary = build([small_sweep], tmp_path)
    assert summary["runs"] == 10
    html = (tmp_path / "index.html").read_text()
    for title in ("Table 1: gripper position control", "Table 2: camera", "Table 3: jaw position control", "Table 4: force control",
                  "Calibration: the VBFM line", "Findings", "Fig. 7", "Fig. 13", "Fig. 9", "Eq. 6", "The six stages", "Image processing"):
        assert title in html, title
    # The tables' CSVs are numeric, at full precision, beside the paper's values and a verdict.
    g = json.loads((small_sweep / "gripper_position" / "1" / "metrics.json").read_text())["gripper_position"]
    t1 = pd.read_csv(tmp_path / "table1_gripper_position.csv")
    row = t1[(t1["controller"] == "incremental_pid") & (t1["sample_hz"] == 30)].iloc[0]
    assert row["mvsim_settling_time_x_s"] == g["settling_time_x_s"] and row["paper_settling_time_x_s"] == 0.43
    assert row["verdict_settling_time_x_s"] in ("better", "matches", "worse")
    f = json.loads((small_sweep / "force_control" / "0" / "metrics.json").read_text())["force_control"]
    t4 = pd.read_csv(tmp_path / "table4_force_control.csv")
    assert t4["mvsim_max_force_error_uN"].iloc[0] == f["max_force_error_uN"] and t4["paper_max_force_error_uN"].iloc[0] == 4
    assert t4["verdict_max_force_error_uN"].iloc[0] == ("meets the bound" if f["max_force_error_uN"] < 4 else "misses the bound")
    cal = json.loads((small_sweep / "calibration" / "0" / "calibration.json").read_text())
    tc = pd.read_csv(tmp_path / "calibration.csv")
    assert tc["mvsim_slope_N_per_m"].iloc[0] == cal["slope_N_per_m"] and tc["paper_slope_N_per_m"].iloc[0] == -2.7778
    t2 = pd.read_csv(tmp_path / "table2_camera.csv")
    new = t2[t2["generation"] == "new"].iloc[0]
    assert new["mvsim_resolution_before_um"] == pytest.approx(4.483, abs=1e-3) and new["paper_resolution_after_um"] == 1.12
    # One row per run, no run dropped; overrides and metrics as their own columns.
    runs = pd.read_csv(tmp_path / "runs.csv")
    assert len(runs) == 10 and runs["run"].is_unique
    assert set(runs["controller/gripper"].dropna()) == {"p", "incremental_pid"}
    assert pd.api.types.is_float_dtype(runs["gripper_position.settling_time_x_s"])
    assert "broken metrics.json" in html and "broken" in (tmp_path / "failures.csv").read_text()
    check_pdf(tmp_path / "report.pdf", html)


def test_a_users_sweep_gets_one_row_per_run_and_is_never_compared_with_other_conditions(tmp_path):
    import pandas as pd

    sweep = tmp_path / "sweep"
    proc = run_mvsim("-m", "reference_force=40e-6,65e-6,80e-6", "stop_after=hold", "hold.duration=1.0", "vbfm.calibration=paper",
                     "record.images=none", f"hydra.sweep.dir={sweep}", "hydra.launcher.n_jobs=2")
    assert proc.returncode == 0, proc.stderr
    summary = build([sweep], tmp_path / "r")
    assert summary["runs"] == 3
    runs = pd.read_csv(tmp_path / "r" / "runs.csv")
    assert sorted(runs["reference_force"]) == [40e-6, 65e-6, 80e-6]
    assert pd.api.types.is_float_dtype(runs["force_control.settling_time_s"])
    # Only the 65 uN run is the paper's scenario: it alone is compared with the paper's Table 4.
    t4 = pd.read_csv(tmp_path / "r" / "table4_force_control.csv")
    assert len(t4) == 1 and t4["run"].iloc[0].endswith("/1")
    html = (tmp_path / "r" / "index.html").read_text()
    assert "metrics against reference_force" in html
    check_pdf(tmp_path / "r" / "report.pdf", html)


def test_failures_csv_has_its_header_when_nothing_failed(tmp_path):
    import pandas as pd

    run = tmp_path / "runs" / "0"
    proc = run_mvsim("task=preview", f"hydra.run.dir={run}")
    assert proc.returncode == 0, proc.stderr
    build([tmp_path / "runs"], tmp_path / "r")
    df = pd.read_csv(tmp_path / "r" / "failures.csv")
    assert list(df.columns) == ["run", "status", "reason"] and df.empty


def test_report_command_line(small_sweep, tmp_path):
    import subprocess

    proc = subprocess.run([str(MVSIM.with_name("mvsim-report")), str(small_sweep / "camera_control"), "--out", str(tmp_path / "r")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "r" / "index.html").exists() and (tmp_path / "r" / "report.pdf").exists()
    proc = subprocess.run([str(MVSIM.with_name("mvsim-report")), str(tmp_path / "nowhere"), "--out", str(tmp_path / "r2")], capture_output=True, text=True)
    assert proc.returncode == 2 and "nowhere" in proc.stderr


def _crafted(root, name, metrics):
    from omegaconf import OmegaConf

    from mvsim.schema import Config

    d = root / name
    (d / ".hydra").mkdir(parents=True)
    (d / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(Config)))
    (d / "metrics.json").write_text(json.dumps(metrics))
    return d


def test_check_passes_and_fails_on_crafted_metrics(tmp_path):
    import subprocess

    check = str(MVSIM.with_name("mvsim-check"))
    thresholds = tmp_path / "t.yaml"
    thresholds.write_text("force_control.max_force_error_uN: {max: 4}\ncompleted: {equals: true}\nrelease.detached: {equals: true}\n")
    good = tmp_path / "good"
    _crafted(good, "0", {"completed": True, "force_control": {"max_force_error_uN": 1.2}, "release": {"detached": True}})
    _crafted(good, "1", {"completed": True, "force_control": {"max_force_error_uN": 3.9}, "release": {"detached": True}})
    proc = subprocess.run([check, str(good), "--thresholds", str(thresholds)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout
    assert "6 passed, 0 failed" in proc.stdout
    # A run that lacks a checked section fails that bound instead of skipping it.
    lacking = tmp_path / "lacking"
    _crafted(lacking, "0", {"completed": True, "release": {"detached": True}})
    proc = subprocess.run([check, str(lacking), "--thresholds", str(thresholds)], capture_output=True, text=True)
    assert proc.returncode == 1 and "missing" in proc.stdout and "2 passed, 1 failed" in proc.stdout, proc.stdout
    bad = tmp_path / "bad"
    _crafted(bad, "0", {"completed": True, "force_control": {"max_force_error_uN": 4.5}})
    (bad / "0" / "metrics.json").parent.joinpath("x").write_text("")
    broken = _crafted(bad, "1", {})
    (broken / "metrics.json").write_text("{oops")
    proc = subprocess.run([check, str(bad), "--thresholds", str(thresholds)], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "FAIL" in proc.stdout and "max_force_error_uN" in proc.stdout and "metrics.json" in proc.stdout
    thresholds.write_text("completed: {below: 3}\n")
    proc = subprocess.run([check, str(good), "--thresholds", str(thresholds)], capture_output=True, text=True)
    assert proc.returncode == 2 and "completed" in proc.stderr


def test_shipped_paper_thresholds_pass_on_a_default_episode(tmp_path):
    import subprocess
    proc = run_mvsim("record.images=none", f"hydra.run.dir={tmp_path / 'run'}")
    assert proc.returncode == 0, proc.stderr
    paper = "paper"  # the shipped bounds file, by name
    proc = subprocess.run([str(MVSIM.with_name("mvsim-check")), str(tmp_path), "--thresholds", str(paper)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout
    assert " 0 failed" in proc.stdout


def test_two_job_joblib_multirun_writes_two_complete_run_dirs(tmp_path):
    proc = run_mvsim("-m", "task=preview", "camera.zoom.focal_length=0.03,0.035", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    for i in (0, 1):
        assert json.loads((tmp_path / str(i) / "metrics.json").read_text())["preview"]["position_resolution_before_um"] == pytest.approx(4.483)
        assert (tmp_path / str(i) / "preview.png").exists()
    assert "joblib" in (tmp_path / "multirun.yaml").read_text()


def test_submitit_local_launcher_works(tmp_path):
    proc = run_mvsim("-m", "task=preview", "camera.zoom.focal_length=0.03,0.035", "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=5", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 0, proc.stderr
    for i in (0, 1):
        assert (tmp_path / str(i) / "metrics.json").exists()


def test_a_bad_value_in_a_parallel_sweep_is_one_line_and_exit_2(tmp_path):
    proc = run_mvsim("-m", "task=preview", "camera.focal_length=0.01,-1", "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "camera.focal_length" in lines[0] and "Traceback" not in proc.stderr
