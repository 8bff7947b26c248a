"""The layout shows the architecture (docs/architecture.md): layers, no cycles, small rooms, the public names kept."""

import ast
import shutil
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import grimp
import pytest

import mvsim

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = Path(mvsim.__file__).resolve().parent
MAX_MODULE_LINES = 400
MAX_CLASS_LINES = 300


def _layers() -> list[str]:
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    return next(c["layers"] for c in conf["contracts"] if c["type"] == "layers")


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        if "conf" not in parts:
            yield ".".join(parts), path


def test_the_import_contracts_hold():
    """``lint-imports`` (import-linter): every import goes downwards, and the measurements import no plant."""
    exe = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    assert exe, "import-linter is part of the test extras: pip install '.[test]'"
    proc = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Contracts: 2 kept, 0 broken." in proc.stdout


def test_every_module_sits_in_a_layer():
    layers = _layers()
    outside = [m for m, _ in _modules() if m != "mvsim" and not any(m == layer or m.startswith(layer + ".") for layer in layers)]
    assert outside == [], f"modules in no layer of pyproject.toml's contract: {outside}"


def test_no_module_imports_itself_back():
    """No cycles between mvsim's modules (imports inside functions and for type checking count too)."""
    graph = grimp.build_graph("mvsim")
    cycles = []
    for module in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(module):
            if module != imported and graph.chain_exists(importer=imported, imported=module):
                cycles.append(f"{module} <-> {imported}")
    assert cycles == []


@pytest.mark.parametrize("module,path", list(_modules()), ids=[m for m, _ in _modules()])
def test_rooms_are_small(module, path):
    source = path.read_text()
    lines = source.count("\n") + 1
    assert lines <= MAX_MODULE_LINES, f"{module}: {lines} lines (split it by concern)"
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ClassDef):
            size = node.end_lineno - node.lineno + 1
            assert size <= MAX_CLASS_LINES, f"{module}.{node.name}: {size} lines"


def test_the_public_names_and_commands_are_there():
    for name in mvsim.__all__:
        assert callable(getattr(mvsim, name)), name
    scripts = {e.name: e for e in metadata.entry_points(group="console_scripts") if e.value.startswith("mvsim.")}
    assert set(scripts) == {"mvsim", "mvsim-playback", "mvsim-report", "mvsim-reproduce", "mvsim-check", "mvsim-tune", "mvsim-app"}
    for entry in scripts.values():
        assert callable(entry.load()), entry.value


def test_the_architecture_doc_is_the_codes():
    """docs/architecture.md's module table is generated from the code (python docs/architecture.py)."""
    proc = subprocess.run([sys.executable, str(ROOT / "docs" / "architecture.py"), "--check"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def test_every_package_is_installed():
    """pyproject.toml names each package (a non-editable install ships only those)."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(PACKAGE.parent).parts) for p in PACKAGE.rglob("__init__.py") if "conf" not in p.parts}
    assert found - listed == set()
