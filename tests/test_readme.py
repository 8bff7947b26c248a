"""The README's measured numbers come from python -m mvsim.reporting.readme, not from a hand."""

import re
from pathlib import Path

import pandas as pd

from mvsim.reporting import readme

ROOT = Path(__file__).resolve().parents[1]


def test_every_generated_block_of_the_readme_is_known_and_filled():
    text = (ROOT / "README.md").read_text()
    names = re.findall(r"<!-- mvsim:generated ([\w-]+) -->", text)
    assert names and set(names) <= set(readme.BLOCKS)
    for m in readme.BLOCK.finditer(text):
        assert m.group("body").startswith("| "), f"block {m.group('name')} was not generated"


def test_a_block_is_rewritten_from_its_source_and_one_without_is_left(tmp_path):
    report = tmp_path / "report"
    report.mkdir()
    pd.DataFrame([{"source": "calibration run", "jaw velocity [um/s]": 20.0, "zoom f [mm]": 35.0, "mvsim_slope_N_per_m": -2.77781,
                   "mvsim_intercept_N": 0.0013889, "mvsim_r2": 0.99999}]).to_csv(report / "calibration.csv", index=False)
    text = "a\n<!-- mvsim:generated calibration -->\nold\n<!-- /mvsim:generated calibration -->\nb\n<!-- mvsim:generated materials -->\nkept\n<!-- /mvsim:generated materials -->\n"
    new, done, left = readme.rewrite(text, report, tmp_path / "none")
    assert done == ["calibration"] and left == ["materials"]
    assert "-2.77781" in new and "old" not in new and "kept" in new
    assert new.startswith("a\n") and "\nb\n" in new
    # Written once, it is stable: --check finds nothing to change.
    again, _, _ = readme.rewrite(new, report, tmp_path / "none")
    assert again == new
