"""The Foxglove layout shipped with mvsim (``mvsim/layouts/mvsim.json``), built with foxglove-sdk's layout API.

It shows a run's two files side by side: the camera frames with their
calibration (``images.mcap``), the stage over time, the measured and the true
force, the gap and the gripper's error (``state.mcap``), and the raw state.
Open both files in Foxglove, then import the layout. ``python -m
mvsim.data.foxglove_layout`` rewrites the file; a test keeps it in step with this code.
"""

from __future__ import annotations

import sys
from importlib.resources import files
from pathlib import Path

from mvsim.data.recorder import CALIBRATION_TOPIC, IMAGE_TOPIC, STATE_TOPIC


def layout():
    from foxglove import layouts as L

    def plot(title: str, series: list[tuple[str, str]], unit: str):
        return L.PlotPanel(title=title, config=L.PlotConfig(paths=[L.PlotSeries(value=f"{STATE_TOPIC}.{path}", label=label) for path, label in series],
                                                               show_legend=True, legend_display="top", y_axis_label=unit))

    image = L.ImagePanel(title="camera", config=L.ImageConfig(image_mode=L.ImageModeConfig(image_topic=IMAGE_TOPIC, calibration_topic=CALIBRATION_TOPIC)))
    stages = L.StateTransitionsPanel(title="stage", config=L.StateTransitionsConfig(paths=[L.StateTransitionsSeries(value=f"{STATE_TOPIC}.stage", label="stage")]))
    force = plot("force (N)", [("measured.force", "measured (VBFM)"), ("true.contact_force", "true contact force")], "N")
    gap = plot("gap G2 (m)", [("measured.gap", "measured"), ("true.jaw_gap", "true")], "m")
    error = plot("gripper error (m)", [("measured.error_x", "measured x"), ("measured.error_y", "measured y"), ("true.error_x", "true x"), ("true.error_y", "true y")], "m")
    raw = L.RawMessagesPanel(title="state", config=L.RawMessagesConfig(topic_path=STATE_TOPIC))
    right = L.SplitContainer(direction="column", items=[L.SplitItem(proportion=0.5, content=stages), L.SplitItem(content=force), L.SplitItem(content=gap), L.SplitItem(content=error)])
    left = L.SplitContainer(direction="column", items=[L.SplitItem(proportion=2, content=image), L.SplitItem(content=raw)])
    return L.Layout(content=L.SplitContainer(direction="row", items=[L.SplitItem(content=left), L.SplitItem(content=right)]))


def layout_json() -> str:
    return layout().to_json()


def shipped() -> Path:
    """The shipped layout file."""
    return Path(str(files("mvsim").joinpath("layouts", "mvsim.json")))


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else shipped()
    target.write_text(layout_json() + "\n")
    print(f"wrote {target}")
