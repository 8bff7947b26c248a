"""Hostile input bounded: YAML bombs, sweeps too large to expand, run directories that escape, the app's fields."""

import subprocess
import sys
from pathlib import Path

import pytest

from mvsim.runner import guard
from mvsim.schema import ConfigError

MVSIM = Path(sys.executable).with_name("mvsim")
BOMB = '# @package _global_\na: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [" + ",".join([f"*{chr(97 + i)}"] * 9) + "]\n" for i in range(8))


def _mvsim(*args, cwd):
    done = subprocess.run([str(MVSIM), *args], capture_output=True, text=True, timeout=120, cwd=cwd)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    return done.returncode, lines


@pytest.mark.parametrize("how", ["--config-dir", "searchpath"])
def test_a_billion_laughs_experiment_is_one_line_not_a_hang(tmp_path, how):
    (tmp_path / "conf" / "experiment").mkdir(parents=True)
    (tmp_path / "conf" / "experiment" / "laughs.yaml").write_text(BOMB)
    where = ["--config-dir", str(tmp_path / "conf")] if how == "--config-dir" else [f"hydra.searchpath=[file://{tmp_path / 'conf'}]"]
    code, lines = _mvsim(*where, "experiment=laughs", cwd=tmp_path)
    assert code == 2 and len(lines) == 1 and "aliases" in lines[0] and "laughs.yaml" in lines[0], lines


def test_yaml_check_passes_the_shipped_configs_and_refuses_a_bomb():
    conf = Path(guard.__file__).resolve().parents[1] / "conf"
    guard.check_yaml_dirs([conf])
    with pytest.raises(ConfigError, match="aliases"):
        guard.check_yaml(BOMB, "bomb.yaml")
    with pytest.raises(ConfigError, match="bytes"):
        guard.check_yaml("a: 1\n" * 300_000, "big.yaml")


def test_a_sweep_too_large_is_refused_before_it_expands(tmp_path):
    code, lines = _mvsim("-m", "seed=range(0,100000)", "task=preview", cwd=tmp_path)
    assert code == 2 and len(lines) == 1 and "max_jobs" in lines[0] and "100000 jobs" in lines[0], lines
    assert not (tmp_path / "outputs").exists()


def test_sweep_sizes_are_counted_without_listing_a_range():
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parse = OverridesParser.create().parse_override
    assert guard.sweep_length(parse("seed=range(0,1e12)")) == 10**12
    assert guard.sweep_length(parse("x=range(0,1,0.25)")) == 4
    assert guard.sweep_length(parse("x=1,2,3")) == 3
    guard._check_sweep_size({"camera": "ideal,microscope"}, [parse("seed=range(0,10)")], 20)
    with pytest.raises(ConfigError, match="21"):
        guard._check_sweep_size({"camera": "a,b,c"}, [parse("seed=range(0,7)")], 20)
    # The command line's sweep replaces the experiment's over the same key.
    guard._check_sweep_size({"seed": "0,1,2,3,4,5,6,7,8,9,10"}, [parse("seed=1,2")], 5)


@pytest.mark.parametrize("override,key", [
    ("hydra.run.dir=''", "hydra.run.dir"),
    ("hydra.output_subdir=../..", "hydra.output_subdir"),
    ("hydra.output_subdir=/tmp/elsewhere", "hydra.output_subdir"),
])
def test_a_run_directory_that_escapes_is_refused(tmp_path, override, key):
    code, lines = _mvsim(override, "task=preview", cwd=tmp_path)
    assert code == 2 and len(lines) == 1 and lines[0].startswith(f"mvsim: error: {key}:"), lines
    assert not any(p.name in ("status.json", ".hydra") for p in tmp_path.iterdir())


def test_a_sweep_subdir_that_escapes_is_refused(tmp_path):
    code, lines = _mvsim("-m", "hydra.sweep.subdir=../../..", "seed=1,2", "task=preview", cwd=tmp_path)
    assert code == 2 and len(lines) == 1 and "hydra.sweep.subdir" in lines[0], lines


# -- the app's fields -----------------------------------------------------------------------------
@pytest.mark.parametrize("text,said", [
    ("hydra.sweep.subdir=../../..", "Hydra's own settings"),
    ("hydra.job_logging.handlers.file.filename=/tmp/x.log", "Hydra's own settings"),
    ("hydra/launcher=basic", "Hydra's own settings"),
    ("object.adhesion.work=0", "not a parameter the app shows"),
    ("vbfm.calibration=/etc/passwd", "must be below"),
    ("vbfm.calibration=../../x.json", "must be below"),
    ("sample_hz=${oc.env:HOME}", "interpolations"),
    ("seed=range(0,100000)", "one value per key"),
    ("~seed", "plain key=value"),
    ("sample_hz=1,", "not an override"),
])
def test_the_sweep_page_takes_only_the_parameters_the_app_shows(tmp_path, text, said):
    pytest.importorskip("nicegui")
    from mvsim.app import safety

    with pytest.raises(ValueError, match=said.replace("(", r"\(")):
        safety.sweep_overrides(text, tmp_path)


def test_the_sweep_page_takes_what_it_shows(tmp_path):
    pytest.importorskip("nicegui")
    from mvsim.app import safety

    text = "sample_hz=20 record.images=none camera=microscope object=hydrogel +start=below controller/force=p vbfm.calibration=auto"
    assert safety.sweep_overrides(text, tmp_path) == text.split()
    inside = tmp_path / "app" / "calibration.json"
    assert safety.sweep_overrides(f"vbfm.calibration={inside}", tmp_path) == [f"vbfm.calibration={inside}"]


def test_a_folder_field_stays_below_its_base(tmp_path):
    pytest.importorskip("nicegui")
    from mvsim.app import safety

    assert safety.below(tmp_path, "scenes/a") == (tmp_path / "scenes" / "a").resolve()
    assert safety.below(tmp_path, str(tmp_path)) == tmp_path.resolve()
    for bad in ("..", "../elsewhere", "/tmp", "scenes/../../x", "~"):
        with pytest.raises(ValueError, match="must be below"):
            safety.below(tmp_path, bad)
