"""The figures users read in the report and the app: nothing cut off, legends clear of the axes."""

import pytest

import mvsim
from mvsim.reporting import figures as F


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    run = mvsim.run(["stop_after=hold", "hold.duration=0.5", "record.images=none", "vbfm.calibration=paper"], out=tmp_path_factory.mktemp("fig") / "run")
    return run.to_pandas(units=False)


def test_the_jaw_figure_shows_the_whole_approach_and_its_last_25_um(held):
    fig = F.jaw_closing({"this run": held})
    whole, near = fig.axes[0], fig.axes[1]
    rows = held[held["stage"] == "jaw_position"]
    start = float(((rows["true.jaw_gap"] - rows["true.object_length"]) / 2).iloc[0]) * 1e6
    assert whole.get_ylim()[1] >= start  # the first 0.18 s were above the old 25 um limit
    assert near.get_ylim()[1] == pytest.approx(25.0)
    assert whole.get_legend() is None and fig.legends  # one legend, below the panels


def test_the_force_figure_has_one_legend_below_its_panels(held):
    fig = F.force_response(held, 65e-6)
    assert all(ax.get_legend() is None for ax in fig.axes) and len(fig.legends) == 1
    fig.canvas.draw()
    legend = fig.legends[0].get_window_extent()
    for ax in fig.axes:
        label = ax.xaxis.label.get_window_extent()
        assert legend.y1 <= label.y0 + 1  # below the x labels, not over them
