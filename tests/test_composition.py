"""The sweep's config loader (mvsim.runner.composition) composes exactly what Hydra composes."""

from __future__ import annotations

import os
import pickle
import subprocess

import pytest
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra._internal.utils import create_config_search_path
from hydra.types import RunMode
from omegaconf import OmegaConf

import mvsim.runner.cli  # noqa: F401  (registers the schema)
from conftest import MVSIM
from mvsim.runner import composition, composition_store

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


# -- kept on disk between processes (mvsim.runner.composition_store) ------------------------------
@pytest.fixture
def stored(tmp_path, monkeypatch):
    """The cache on, in a folder of this test's own (the suite runs with it off)."""
    monkeypatch.delenv("MVSIM_NO_CACHE", raising=False)
    monkeypatch.setenv("MVSIM_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_stored_composition_composes_what_hydra_composes(stored):
    hydra_loader, first = _loaders(generation=("test", 10))
    expected = [_tree(hydra_loader, o) for o in SEQUENCE]
    assert [_tree(first, o) for o in SEQUENCE] == expected
    assert len(list(stored.glob("composition-*.pickle"))) == 1
    # As the next process would: nothing of the first loader's in memory, everything on disk.
    _, second = _loaders(generation=("test", 11))
    assert [_tree(second, o) for o in SEQUENCE] == expected


def test_the_next_process_composes_from_the_stored_tree(stored):
    _, first = _loaders(generation=("test", 12))
    _tree(first, ["seed=3"])
    (entry,) = stored.glob("tree-*.pickle")  # one defaults list, one tree
    stored_tree = pickle.loads(entry.read_bytes())
    stored_tree["tree"].label = "from the store"
    entry.write_bytes(pickle.dumps(stored_tree))
    _, second = _loaders(generation=("test", 13))
    assert _tree(second, ["seed=3"])["label"] == "from the store"


def test_a_file_edited_between_two_processes_is_read_again(stored, tmp_path):
    conf = tmp_path / "conf"
    (conf / "experiment").mkdir(parents=True)
    mine = conf / "experiment" / "mine.yaml"
    overrides = [f"hydra.searchpath=[file://{conf}]", "experiment=mine"]
    mine.write_text("# @package _global_\nlabel: first\n")
    _, first = _loaders(generation=("test", 14))
    assert _tree(first, overrides)["label"] == "first"
    mine.write_text("# @package _global_\nlabel: other\n")  # the same size: its bytes, not its size, tell
    _, second = _loaders(generation=("test", 15))
    assert _tree(second, overrides)["label"] == "other"
    assert len(list(stored.glob("composition-*.pickle"))) == 2


def test_a_damaged_entry_is_composed_again_and_rewritten(stored):
    hydra_loader, first = _loaders(generation=("test", 16))
    _tree(first, [])
    (entry,) = stored.glob("composition-*.pickle")
    entry.write_bytes(b"not a pickle")
    _, second = _loaders(generation=("test", 17))
    assert _tree(second, ["seed=2"]) == _tree(hydra_loader, ["seed=2"])
    assert pickle.loads(entry.read_bytes())["format"] == composition_store.FORMAT


def test_no_cache_neither_reads_nor_writes_compositions(stored, monkeypatch):
    monkeypatch.setenv("MVSIM_NO_CACHE", "1")
    _, loader = _loaders(generation=("test", 18))
    _tree(loader, [])
    assert not stored.exists() or not list(stored.glob("composition-*"))


def test_two_mvsim_processes_print_the_same_config_composed_and_stored(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "MVSIM_NO_CACHE"} | {"MVSIM_CACHE_DIR": str(tmp_path / "cache")}
    runs = [subprocess.run([str(MVSIM), "--cfg", "all", "camera=microscope"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300) for _ in range(2)]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr
    assert list((tmp_path / "cache").glob("composition-*.pickle"))
    assert {p.name.split("-")[0] for p in (tmp_path / "cache").glob("*.pickle")} == {"composition", "schema", "tree"}
    plain = subprocess.run([str(MVSIM), "--no-cache", "--cfg", "all", "camera=microscope"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert runs[0].stdout == runs[1].stdout == plain.stdout
    # The schema read back types the values as the one built: a bad value is refused in the same words.
    bad = [subprocess.run([str(MVSIM), *flag, "--cfg", "job", "camera.noise_std=loud"], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
           for flag in ([], ["--no-cache"])]
    assert bad[0].returncode == bad[1].returncode == 2 and bad[0].stderr == bad[1].stderr and "noise_std" in bad[0].stderr


def test_a_searched_folder_too_large_to_hash_is_not_kept(stored, tmp_path, monkeypatch):
    monkeypatch.setattr(composition_store, "MAX_ENTRIES", 3)
    for i in range(5):
        (tmp_path / "conf" / f"d{i}").mkdir(parents=True)
    hydra_loader, loader = _loaders(generation=("test", 19))
    mine = [f"hydra.searchpath=[file://{tmp_path / 'conf'}]", "seed=4"]
    assert _tree(loader, mine) == _tree(hydra_loader, mine)
    assert not list(stored.glob("composition-*"))


def test_the_schema_is_read_back_as_it_was_built(stored):
    from mvsim.schema.run import Config

    built = composition_store.schema(lambda: OmegaConf.structured(Config))
    assert len(list(stored.glob("schema-*.pickle"))) == 1
    again = composition_store.schema(lambda: pytest.fail("built again although stored"))
    assert OmegaConf.get_type(again) is Config and OmegaConf.to_yaml(again) == OmegaConf.to_yaml(built)


def test_a_process_reads_only_the_trees_it_composes(stored, monkeypatch):
    """A sweep over many group choices merges many trees: one stored snapshot of them all cost every
    later process 0.6 s to read (64 trees, 3 MB). Each tree is an entry of its own."""
    _, first = _loaders(generation=("test", 20))
    for overrides in SEQUENCE:
        _tree(first, overrides)
    assert len(list(stored.glob("tree-*.pickle"))) >= 6
    read = []
    real = composition_store._read
    monkeypatch.setattr(composition_store, "_read", lambda name: read.append(name) or real(name))
    _, second = _loaders(generation=("test", 21))
    _tree(second, ["seed=8"])
    assert sum(name.startswith("tree-") for name in read) == 1


@pytest.mark.parametrize("where", ["linked", ".hidden"])
def test_a_file_in_a_linked_or_hidden_folder_edited_is_read_again(stored, tmp_path, where):
    """A review found both kept stale: the hash walked neither symlinks nor hidden folders, and Hydra reads both."""
    conf, shared = tmp_path / "conf", tmp_path / "shared"
    (conf / "experiment").mkdir(parents=True)
    shared.mkdir()
    if where == "linked":
        (conf / "linked").symlink_to(shared, target_is_directory=True)
    else:
        shared = conf / ".hidden"
        shared.mkdir()
    (conf / "experiment" / "mine.yaml").write_text(f"# @package _global_\ndefaults:\n  - /{where}/common\n  - _self_\n")
    (shared / "common.yaml").write_text("# @package _global_\nlabel: first\n")
    hydra_loader, first = _loaders(generation=("test", 30 if where == "linked" else 32))
    overrides = [f"hydra.searchpath=[file://{conf}]", "experiment=mine"]
    assert _tree(first, overrides)["label"] == "first"
    (shared / "common.yaml").write_text("# @package _global_\nlabel: other\n")
    _, second = _loaders(generation=("test", 31 if where == "linked" else 33))
    assert _tree(second, overrides) == _tree(hydra_loader, overrides) and _tree(second, overrides)["label"] == "other"


def test_a_file_that_cannot_be_read_leaves_the_composition_to_hydra(stored, tmp_path):
    """An editor's dangling lock file beside a config: Hydra composes; hashing it failed the command."""
    conf = tmp_path / "conf"
    (conf / "experiment").mkdir(parents=True)
    (conf / "experiment" / "mine.yaml").write_text("# @package _global_\nseed: 9\n")
    (conf / "experiment" / ".#mine.yaml").symlink_to("user@host.1:1")
    hydra_loader, loader = _loaders(generation=("test", 34))
    overrides = [f"hydra.searchpath=[file://{conf}]", "experiment=mine"]
    assert _tree(loader, overrides) == _tree(hydra_loader, overrides)
    assert not list(stored.glob("composition-*"))


def test_a_file_edited_within_one_multirun_is_not_kept_under_its_old_bytes(stored, tmp_path):
    conf = tmp_path / "conf"
    (conf / "experiment").mkdir(parents=True)
    a, b = conf / "experiment" / "a.yaml", conf / "experiment" / "b.yaml"
    a.write_text("# @package _global_\nlabel: a\n")
    b.write_text("# @package _global_\nlabel: b-original\n")
    search = f"hydra.searchpath=[file://{conf}]"
    hydra_loader, first = _loaders(generation=("test", 35))
    _tree(first, [search, "experiment=a"])
    b.write_text("# @package _global_\nlabel: b-edited-mid-sweep\n")
    assert _tree(first, [search, "experiment=b"])["label"] == "b-edited-mid-sweep"
    b.write_text("# @package _global_\nlabel: b-original\n")
    _, second = _loaders(generation=("test", 36))
    assert _tree(second, [search, "experiment=b"]) == _tree(hydra_loader, [search, "experiment=b"])


def test_a_folder_others_can_write_is_not_read(stored):
    """Reading a pickle runs code: a cache folder shared with others keeps no compositions."""
    stored.mkdir(parents=True)
    stored.chmod(0o777)
    _, loader = _loaders(generation=("test", 37))
    _tree(loader, [])
    assert not list(stored.glob("*.pickle"))
