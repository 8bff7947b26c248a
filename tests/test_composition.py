"""The sweep's config loader (mvsim.runner.composition) composes exactly what Hydra composes."""

from __future__ import annotations

import pytest
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.utils import create_config_search_path
from hydra.types import RunMode
from omegaconf import OmegaConf

import mvsim.runner.cli  # noqa: F401  (registers the schema)
from mvsim.runner import composition

# One after another, so that later ones meet what earlier ones left in the caches: the same
# groups with other values, other groups, additions and deletions, an experiment, hydra's own.
SEQUENCE = [
    [],
    ["seed=3", "sample_hz=20"],
    ["seed=4"],
    ["camera=microscope", "seed=4"],
    ["camera=microscope", "camera.noise_std=1.5"],
    ["experiment=robustness"],
    ["experiment=robustness", "seed=2", "+plant=realistic"],
    ["~reference_force", "seed=5"],
    ["hydra/launcher=basic", "seed=6"],
    ["actuator=piezo", "controller/force=pi"],
    ["seed=3", "sample_hz=20"],
    [],
]


def _loaders(generation=("test", 0)):
    path = create_config_search_path("pkg://mvsim.conf")
    return ConfigLoaderImpl(config_search_path=path), composition.CachingConfigLoader(path, generation=generation)


def _tree(loader, overrides):
    cfg = loader.load_configuration(config_name="config", overrides=list(overrides), run_mode=RunMode.RUN)
    return OmegaConf.to_container(cfg, resolve=False)


def test_the_caching_loader_composes_what_hydra_composes():
    hydra_loader, caching = _loaders()
    for overrides in SEQUENCE:
        assert _tree(caching, overrides) == _tree(hydra_loader, overrides), overrides


def test_a_composed_config_changed_by_its_job_does_not_change_the_next():
    _, caching = _loaders()
    first = caching.load_configuration(config_name="config", overrides=["seed=1"], run_mode=RunMode.RUN)
    first.seed = 99
    first.camera.noise_std = 7.0
    second = caching.load_configuration(config_name="config", overrides=["seed=1"], run_mode=RunMode.RUN)
    assert second.seed == 1 and second.camera.noise_std == 0.0


def test_errors_are_hydras_own():
    hydra_loader, caching = _loaders()
    for bad in (["seed=notanumber"], ["camera=nosuchcamera"], ["nosuchkey=1"]):
        messages = []
        for loader in (hydra_loader, caching):
            with pytest.raises(Exception) as err:
                loader.load_configuration(config_name="config", overrides=bad, run_mode=RunMode.RUN)
            messages.append((type(err.value), str(err.value)))
        assert messages[0] == messages[1], bad


def test_a_search_path_of_the_users_own_is_kept_apart(tmp_path):
    (tmp_path / "experiment").mkdir()
    (tmp_path / "experiment" / "mine.yaml").write_text("# @package _global_\nseed: 42\n")
    hydra_loader, caching = _loaders()
    mine = [f"hydra.searchpath=[file://{tmp_path}]", "experiment=mine"]
    assert _tree(caching, mine) == _tree(hydra_loader, mine)
    assert _tree(caching, mine)["seed"] == 42
    # The same loader without that search path does not find the file it found before.
    with pytest.raises(Exception, match="mine"):
        caching.load_configuration(config_name="config", overrides=["experiment=mine"], run_mode=RunMode.RUN)


def test_a_file_changed_between_two_multiruns_is_read_again(tmp_path):
    (tmp_path / "experiment").mkdir()
    mine = tmp_path / "experiment" / "mine.yaml"
    overrides = [f"hydra.searchpath=[file://{tmp_path}]", "experiment=mine"]
    mine.write_text("# @package _global_\nlabel: first\n")
    _, first = _loaders(generation=("test", 1))
    assert _tree(first, overrides)["label"] == "first"
    mine.write_text("# @package _global_\nlabel: second\n")
    # The same multirun keeps what it read; the next one reads the file again.
    assert _tree(first, overrides)["label"] == "first"
    _, second = _loaders(generation=("test", 2))
    assert _tree(second, overrides)["label"] == "second"


@pytest.mark.parametrize("overrides", [[], ["camera=microscope", "actuator=piezo"], ["experiment=pick_place"], ["+plant=realistic", "object=hydrogel", "medium=water"]])
def test_the_runs_config_yaml_is_omegaconfs(overrides):
    """The YAML a run records of its typed config (without building an OmegaConf tree) is OmegaConf's, byte for byte."""
    from hydra import compose, initialize_config_module

    from mvsim.runner.configure import build_config, config_yaml

    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        cfg = build_config(compose(config_name="config", overrides=overrides))
    assert config_yaml(cfg) == OmegaConf.to_yaml(OmegaConf.structured(cfg))
