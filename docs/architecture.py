"""The architecture picture and module table of docs/architecture.md, generated from the code.

    python docs/architecture.py           # rewrite docs/architecture.svg and the table in architecture.md
    python docs/architecture.py --check   # exit 1 when the table in architecture.md is not the code's

The layers are import-linter's contract in pyproject.toml; the modules, their
first docstring lines and imports come from the installed package
(grimp builds the import graph, the same one ``lint-imports`` checks).
"""

from __future__ import annotations

import argparse
import ast
import sys
import tomllib
from collections import Counter
from pathlib import Path

import grimp

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DOC = HERE / "architecture.md"
SVG = HERE / "architecture.svg"
BEGIN, END = "<!-- architecture:generated modules -->", "<!-- /architecture:generated modules -->"


def layers() -> list[str]:
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    return next(c["layers"] for c in conf["contracts"] if c["type"] == "layers")


def layer_of(module: str, names: list[str]) -> str | None:
    return next((n for n in names if module == n or module.startswith(n + ".")), None)


def modules() -> dict[str, tuple[int, str]]:
    """Module -> (lines, first docstring line), for every module of mvsim but the root."""
    import mvsim

    base = Path(mvsim.__file__).resolve().parent
    out = {}
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(base.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        if "conf" in parts or parts == ("mvsim",):
            continue
        source = path.read_text()
        doc = ast.get_docstring(ast.parse(source)) or ""
        first = doc.strip().split("\n\n")[0].replace("\n", " ")
        out[".".join(parts)] = (source.count("\n") + 1, first)
    return out


def table() -> str:
    names, mods = layers(), modules()
    rows = ["| layer | module | what it is |", "|---|---|---|"]
    for layer in names:
        for m, (_, first) in mods.items():
            if layer_of(m, names) == layer:
                rows.append(f"| `{layer.removeprefix('mvsim.')}` | `{m}` | {first.replace('|', '/')} |")
    return "\n".join(rows)


def layer_imports() -> Counter:
    """(importer layer, imported layer) -> number of module imports between them."""
    names = layers()
    graph = grimp.build_graph("mvsim")
    counts: Counter = Counter()
    for m in graph.modules:
        for d in graph.find_modules_directly_imported_by(m):
            a, b = layer_of(m, names), layer_of(d, names)
            if a and b and a != b:
                counts[(a, b)] += 1
    return counts


def draw(path: Path) -> None:
    """Layers as bands (top: the app; bottom: the schema), their modules as boxes, and an arrow for
    every pair of layers where one imports from the other (green: downwards; red: upwards)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch

    names, mods, counts = layers(), modules(), layer_imports()
    per = {n: [m for m in mods if layer_of(m, names) == n] for n in names}
    row_h, width = 1.0, 14.0
    fig, ax = plt.subplots(figsize=(width, 0.9 * len(names) + 0.6))
    top = len(names) * row_h
    for i, layer in enumerate(names):
        y = top - (i + 1) * row_h
        ax.add_patch(FancyBboxPatch((0.0, y + 0.08), 2.1, row_h - 0.16, boxstyle="round,pad=0.02", fc="#dfe8f3", ec="#5b7fa6"))
        ax.text(1.05, y + row_h / 2, layer.removeprefix("mvsim."), ha="center", va="center", fontsize=10, weight="bold")
        leaves = [m.removeprefix(layer).lstrip(".") or "(package)" for m in per[layer]]
        slot = (width - 4.0) / max(len(leaves), 1)
        for k, leaf in enumerate(leaves):
            x = 2.4 + k * slot
            ax.add_patch(FancyBboxPatch((x, y + 0.25), slot - 0.08, row_h - 0.5, boxstyle="round,pad=0.01", fc="white", ec="#9aa9b8", lw=0.6))
            ax.text(x + (slot - 0.08) / 2, y + row_h / 2, leaf, ha="center", va="center", fontsize=max(4.5, min(7.5, 60.0 / max(len(leaves), 8))), rotation=0 if len(leaves) < 14 else 30)
    # Arrows on the right: importer -> imported, always downwards (the contract).
    pairs = sorted(counts, key=lambda p: (names.index(p[0]), names.index(p[1])))
    for j, (a, b) in enumerate(pairs):
        ya = top - (names.index(a) + 0.5) * row_h
        yb = top - (names.index(b) + 0.5) * row_h
        x = width - 1.5 + 1.4 * j / max(len(pairs) - 1, 1)
        colour = "#2d6a2d" if names.index(b) > names.index(a) else "#b02020"
        ax.annotate("", xy=(x, yb + 0.12), xytext=(x, ya - 0.12), arrowprops={"arrowstyle": "->", "color": colour, "lw": 0.5})
    ax.text(width - 0.8, top + 0.15, f"{sum(counts.values())} imports between layers, all downwards" if all(
        names.index(b) > names.index(a) for a, b in counts) else "UPWARD IMPORTS (red)", ha="center", fontsize=8)
    ax.set_xlim(0, width)
    ax.set_ylim(-0.1, top + 0.4)
    ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, metadata={"Date": None}, format="svg")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare the module table; exit 1 if it differs")
    args = parser.parse_args(argv)
    text = DOC.read_text()
    i, j = text.index(BEGIN) + len(BEGIN), text.index(END)
    new = text[:i] + "\n" + table() + "\n" + text[j:]
    if args.check:
        if new != text:
            print("docs/architecture.md's module table is not the code's: run python docs/architecture.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(new)
    draw(SVG)
    return 0


if __name__ == "__main__":
    sys.exit(main())
