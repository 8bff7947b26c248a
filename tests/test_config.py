import pytest
from conftest import run_mvsim
from omegaconf import OmegaConf

from mvsim.schema import Config, ConfigError, GapMethod, Stage

GROUP_OPTIONS = {
    "camera": ["ideal", "microscope"],
    "gripper": ["default"],
    "actuator": ["ideal", "piezo"],
    "object": ["cell", "hydrogel", "paper"],
    "controller/gripper": ["p", "positional_pid", "improved_pid", "incremental_pid"],
    "controller/jaw": ["p"],
    "controller/force": ["p", "pi", "positional_pid", "incremental_pid"],
    "task": ["episode", "preview", "calibration", "stability"],
}


@pytest.mark.parametrize("group,option", [(g, o) for g, opts in GROUP_OPTIONS.items() for o in opts])
def test_every_group_option_composes_to_a_typed_config(compose_cfg, group, option):
    cfg = compose_cfg(f"{group}={option}")
    obj = OmegaConf.to_object(cfg)
    assert isinstance(obj, Config)
    node = OmegaConf.select(cfg, group.replace("/", "."))
    if group.startswith("controller") or group == "task":
        assert node.name == option


def test_experiment_group_composes(compose_cfg):
    cfg = compose_cfg("experiment=camera_control")
    assert cfg.task.name == "preview"


def test_defaults_are_the_paper_scenario(config):
    c = config()
    assert c.camera.position == pytest.approx([5e-3, -0.2e-3, 50e-3])
    assert c.object.position == pytest.approx([5.2e-3, -0.2e-3, 5e-3])
    assert c.gripper.position == pytest.approx([0.0, 0.6e-3, 5e-3])
    assert c.gripper.plunger_position == 0.0
    assert c.gripper.jaw_gap == pytest.approx(0.5e-3)
    assert c.sample_hz == 30
    assert c.reference_force == pytest.approx(65e-6)
    assert c.camera.focal_length == pytest.approx(0.01)
    assert c.camera.zoom.focal_length == pytest.approx(0.035)
    assert c.camera.zoom.distance == pytest.approx(0.03923)
    assert c.camera.resolution == [1000, 1000]
    assert c.stop_after is None
    assert c.task.name == "episode"


def test_enums_match_lower_case_names(config):
    assert config("stop_after=hold").stop_after is Stage.hold
    assert [s.name for s in Stage] == ["gripper_position", "camera_control", "jaw_position", "force_control", "hold", "transport", "release"]
    assert [m.name for m in GapMethod] == ["center_point", "find_peaks"]


def test_seed_zero_is_kept(config):
    assert config("seed=0").seed == 0


BAD = [
    ("camera.focal_length=-1", "camera.focal_length", ">= 0.0001 and <= 1 m"),
    ("camera.pixel_size=0", "camera.pixel_size", ">= 1e-08"),
    ("camera.resolution=[8,1000]", "camera.resolution[0]", ">= 16"),
    ("camera.principal_point=[1200,500]", "camera.principal_point", "inside"),
    ("camera.noise_std=-2", "camera.noise_std", ">= 0"),
    ("camera.blur_sigma=-0.5", "camera.blur_sigma", ">= 0"),
    ("camera.zoom.distance=0", "camera.zoom.distance", "> 0"),
    ("camera.zoom.focal_length=0.06", "camera.zoom.focal_length", "zoomed view"),
    ("camera.position=[0.0,-0.2e-3,50e-3]", "camera.position", "initial camera view"),
    ("camera.position=[5e-3,-0.2e-3,4e-3]", "camera.position[2]", "above the imaged plane"),
    ("object.diameter=-5e-4", "object.diameter", ">= 1e-07"),
    ("object.stiffness=0", "object.stiffness", "> 0"),
    ("object.position=[5.2e-3,-0.2e-3,7e-3]", "object.position[2]", "gripper.thickness"),
    ("gripper.jaw_gap=0.2e-3", "gripper.jaw_gap", "object radius"),
    ("gripper.reach=1e-3", "gripper.reach", "initial camera view"),
    ("gripper.tip_length=0", "gripper.tip_length", ">= 1e-07"),
    ("gripper.stage.max_velocity=0", "gripper.stage.max_velocity", ">= 1e-07"),
    ("gripper.plunger_position=5e-3", "gripper.plunger_position", "plunger_stroke"),
    ("sample_hz=0", "sample_hz", ">= 1 and <= 1000 Hz"),
    ("sample_hz=1500", "sample_hz", ">= 1 and <= 1000 Hz"),
    ("reference_force=-1e-6", "reference_force", "> 0"),
    ("reference_force=150e-6", "reference_force", "linear"),
    ("seed=-1", "seed", ">= 0"),
    ("scene.object=300", "scene.object", "[0, 255]"),
]


@pytest.mark.parametrize("override,key,rule", BAD)
def test_bad_values_are_rejected_naming_the_key(config, override, key, rule):
    with pytest.raises(ConfigError) as info:
        config(override)
    assert info.value.key == key
    assert rule in info.value.rule


def test_preview_tolerates_a_zoom_too_tight_for_the_closed_loop(config):
    c = config("task=preview", "camera.zoom.focal_length=0.05")
    assert c.camera.zoom.focal_length == 0.05


def test_unknown_keys_are_rejected_even_with_plus(config):
    with pytest.raises(ConfigError) as info:
        config("+camera.bogus=1")
    assert info.value.key == "camera.bogus"


@pytest.mark.parametrize(
    "override,key",
    [
        ("camera.focal_length=-1", "camera.focal_length"),
        ("camera.focal_length=abc", "camera.focal_length"),
        ("sample_hz=0", "sample_hz"),
        ("gripper.jaw_gap=0.1e-3", "gripper.jaw_gap"),
        ("stop_after=nowhere", "stop_after"),
        ("task=nothing", "task"),
        ("+typo=1", "typo"),
    ],
)
def test_console_script_exits_2_with_one_line(tmp_path, override, key):
    run_dir = tmp_path / "run"
    proc = run_mvsim("task=preview", override, f"hydra.run.dir={run_dir}")
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert key in lines[0]
    assert "Traceback" not in proc.stderr
    assert not (run_dir / "metrics.json").exists()
    assert not (run_dir / "preview.png").exists()


def test_a_rejected_run_dir_keeps_the_reason(tmp_path):
    run_dir = tmp_path / "run"
    proc = run_mvsim("task=preview", "camera.pixel_size=-1", f"hydra.run.dir={run_dir}")
    assert proc.returncode == 2
    assert "camera.pixel_size" in (run_dir / "error.txt").read_text()
