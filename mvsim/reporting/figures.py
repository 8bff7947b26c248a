"""The report's figures: pure functions of recorded series (DataFrames of ``state.mcap``) and metrics.

Every figure is 7 in wide (an A4 page's text width, so nothing is scaled down
in the PDF), with fonts of 8 pt or more, units on every axis and legends
placed beside or below the data. Captions and numbers are the document's
(:mod:`mvsim.reporting.document`).
"""

from __future__ import annotations

import contextlib

import matplotlib
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

matplotlib.use("Agg")


WIDTH = 7.0  # in


STYLE = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "xtick.labelsize": 8, "ytick.labelsize": 8, "legend.fontsize": 8,
         "figure.dpi": 110, "axes.grid": True, "grid.alpha": 0.3,
         "axes.formatter.useoffset": False}  # an offset ("+5e2") makes 500 um read as 0


UM, UN = 1e6, 1e6


@contextlib.contextmanager
def style():
    with plt.rc_context(STYLE):
        yield


def _fig(rows: int = 1, cols: int = 1, height: float = 3.0, **kw):
    with style():
        return plt.subplots(rows, cols, figsize=(WIDTH, height), squeeze=False, **kw)


def done(fig):
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    if not isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine):  # a figure-level legend needs the constrained layout
        fig.set_layout_engine("tight")  # laid out when drawn (mvsim.reporting.drawing), not twice
    return fig


def legend_below(ax, ncol: int = 3) -> None:
    """A legend under the axes, where it covers no data."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=ncol, frameon=False)


def _stage_spans(ax, df: pd.DataFrame, label_y: float = 1.01) -> None:
    """Alternating shades per stage, the stage's name above the axes (8 pt)."""
    for k, (stage, rows) in enumerate(df.groupby((df["stage"] != df["stage"].shift()).cumsum(), sort=False)):
        t = rows["t"].to_numpy()
        name = str(rows["stage"].iloc[0])
        if k % 2 == 0:
            ax.axvspan(t[0], t[-1], alpha=0.07, color="k", lw=0)
        # Two lines, alternating heights: short stages side by side do not overlap.
        ax.text(0.5 * (t[0] + t[-1]), label_y + (0.11 if k % 2 else 0.0), name.replace("_", "\n"), transform=ax.get_xaxis_transform(),
                fontsize=8, ha="center", va="bottom", linespacing=1.0)


# -- calibration --------------------------------------------------------------------------------
def calibration_fit(gap: np.ndarray, force: np.ndarray, slope: float, intercept: float, paper: tuple[float, float]):
    """F against L with the fitted line and Eq. 6, and the fit's residuals (Fig. 10)."""
    with style():
        fig, axes = plt.subplots(2, 1, figsize=(WIDTH, 5.0), sharex=True, gridspec_kw={"height_ratios": [3, 1.4]})
    top, bottom = axes
    g = np.asarray(gap) * UM
    top.plot(g, np.asarray(force) * UN, ".", ms=4, label="squeeze samples: true force vs measured gap")
    line = np.linspace(g.min(), g.max(), 50) / UM
    top.plot(line * UM, (slope * line + intercept) * UN, "-", label=f"fit: F = {slope:.4f} L + {intercept:.7f}")
    top.plot(line * UM, (paper[0] * line + paper[1]) * UN, "--", label=f"paper Eq. 6: F = {paper[0]} L + {paper[1]}")
    top.set_ylabel("contact force F (uN)")
    top.legend(loc="upper right")
    resid = (np.asarray(force) - (slope * np.asarray(gap) + intercept)) * UN
    bottom.plot(g, resid, ".", ms=4)
    bottom.axhline(0, color="k", lw=0.6)
    bottom.set_ylabel("residual (uN)")
    bottom.set_xlabel("measured gap between the jaws L (um)")
    return done(fig)


def calibration_slopes(df: pd.DataFrame, paper_slope: float):
    """The fitted slope across jaw velocities and zooms, against Eq. 6."""
    fig, axes = _fig(height=2.8)
    ax = axes[0, 0]
    for f, rows in df.groupby("zoom f [mm]"):
        rows = rows.sort_values("jaw velocity [um/s]")
        ax.plot(rows["jaw velocity [um/s]"], rows["slope [N/m]"], "o-", label=f"zoom f = {f:g} mm")
    ax.axhline(paper_slope, color="k", lw=0.8, ls="--", label=f"paper Eq. 6: {paper_slope} N/m")
    lo, hi = min(df["slope [N/m]"].min(), paper_slope), max(df["slope [N/m]"].max(), paper_slope)
    pad = max(0.02 * abs(paper_slope), 0.2 * (hi - lo))
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlabel("jaw velocity during the squeeze (um/s)")
    ax.set_ylabel("fitted slope (N/m)")
    ax.legend(loc="lower right")
    return done(fig)


# -- gripper position ------------------------------------------------------------------------------
def gripper_responses(series: dict[str, pd.DataFrame]):
    """Step responses of the gripper controllers: the true error along and across the gripper axis (Fig. 7)."""
    fig, axes = _fig(1, 2, height=3.2, sharey=True)
    for name, df in series.items():
        rows = df[df["stage"] == "gripper_position"]
        t = rows["t"] - rows["t"].iloc[0]
        axes[0, 0].plot(t, rows["true.error_u_px"], label=name)
        axes[0, 1].plot(t, rows["true.error_v_px"], label=name)
    for ax, axis in zip(axes[0], ("x (along the gripper axis)", "y (across it)")):
        ax.axhspan(-1, 1, color="g", alpha=0.1, lw=0)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("time in the stage (s)")
        ax.set_title(f"error {axis}")
    axes[0, 0].set_ylabel("object minus tips (px, initial camera)")
    axes[0, 1].legend(loc="upper right")
    return done(fig)


def controller_settling(df: pd.DataFrame):
    """Settling time of each gripper controller against sample frequency, both axes."""
    fig, axes = _fig(1, 2, height=3.0, sharey=True)
    for name, rows in df.groupby("controller"):
        rows = rows.sort_values("sample_hz")
        axes[0, 0].plot(rows["sample_hz"], rows["mvsim_settling_time_x_s"], "o-", label=name)
        axes[0, 1].plot(rows["sample_hz"], rows["mvsim_settling_time_y_s"], "o-", label=name)
    paper = df[df["paper_settling_time_x_s"].notna()]
    for ax, col, axis in ((axes[0, 0], "paper_settling_time_x_s", "x"), (axes[0, 1], "paper_settling_time_y_s", "y")):
        ax.plot(paper["sample_hz"], paper[col], "k*", ms=8, label="paper")
        ax.set_xlabel("sample frequency (Hz)")
        ax.set_title(f"settling time, {axis}")
    axes[0, 0].set_ylabel("settling time (s)")
    axes[0, 1].legend(loc="upper right")
    return done(fig)


# -- camera control, jaws ----------------------------------------------------------------------------
def camera_control(df: pd.DataFrame):
    """Focal length and Zc while the camera zooms (stage 2)."""
    rows = df[df["stage"].isin(["gripper_position", "camera_control", "jaw_position"])]
    fig, axes = _fig(1, 2, height=2.8)
    axes[0, 0].plot(rows["t"], rows["camera.focal_length"] * 1e3, label="camera")
    if "measured.focal_length" in rows:
        axes[0, 0].plot(rows["t"], rows["measured.focal_length"] * 1e3, "--", label="reported by the zoom")
    axes[0, 0].set_ylabel("focal length (mm)")
    axes[0, 0].legend(loc="lower right")
    axes[0, 1].plot(rows["t"], rows["camera.depth"] * 1e3)
    axes[0, 1].set_ylabel("Zc, camera to object plane (mm)")
    for ax in axes[0]:
        ax.set_xlabel("t (s)")
        _stage_spans(ax, rows)
    return done(fig)


def jaw_closing(series: dict[str, pd.DataFrame]):
    """Jaw position control: the measured G1 and the true jaw-to-object gap, for each generation: the
    whole approach above, its last 25 um (where contact is decided) below."""
    fig, axes = _fig(2, len(series), height=5.2, layout="constrained", sharex="col", gridspec_kw={"height_ratios": [1, 1.3]})
    for k, (name, df) in enumerate(series.items()):
        whole, near = axes[0, k], axes[1, k]
        rows = df[df["stage"] == "jaw_position"]
        t = rows["t"] - rows["t"].iloc[0]
        true_gap = (rows["true.jaw_gap"] - rows["true.object_length"]) / 2 * UM
        for ax in (whole, near):
            ax.plot(t, rows["measured.g1"] * UM, label="measured G1 = (G2 - Lo)/2")
            ax.plot(t, true_gap, "--", label="true (jaw gap - length)/2")
            ax.axhline(0, color="k", lw=0.6)
        near.set_ylim(min(-1.0, float(np.nanmin(true_gap)) - 0.5), 25.0)
        near.set_xlabel("time in the stage (s)")
        whole.set_title(name)
    axes[0, 0].set_ylabel("gap jaw to object (um)")
    axes[1, 0].set_ylabel("the last 25 um (um)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, frameon=False)
    return done(fig)


# -- force --------------------------------------------------------------------------------------------
def force_response(df: pd.DataFrame, reference: float, band: float = 0.02, sse: float = 0.005):
    """Force control and hold (Fig. 13): measured and true force, the reference and the 2 % settling band."""
    rows = df[df["stage"].isin(["force_control", "hold"])]
    fig, axes = _fig(1, 2, height=4.0, layout="constrained", gridspec_kw={"width_ratios": [1.4, 1]})
    whole, zoom = axes[0]
    for ax in (whole, zoom):
        ax.plot(rows["t"], rows["measured.force"] * UN, label="measured (VBFM)")
        ax.plot(rows["t"], rows["true.contact_force"] * UN, "--", label="true contact force")
        ax.axhline(reference * UN, color="k", lw=0.8, label="reference")
        ax.axhspan(reference * (1 - band) * UN, reference * (1 + band) * UN, color="g", alpha=0.12, lw=0, label="+-2 % (settled)")
        ax.set_xlabel("t (s)")
    hold = rows[rows["stage"] == "hold"]
    lo, hi = reference * (1 - 4 * band), reference * (1 + 4 * band)
    zoom.set_ylim(lo * UN, hi * UN)
    zoom.axhspan(reference * (1 - sse) * UN, reference * (1 + sse) * UN, color="b", alpha=0.12, lw=0, label="+-0.5 %")
    if len(hold):
        zoom.set_xlim(rows["t"].iloc[0], hold["t"].iloc[-1])
    whole.set_ylim(0, reference * 1.25 * UN)
    whole.set_ylabel("force (uN)")
    _stage_spans(whole, rows)
    zoom.set_title("near the reference", pad=14)
    zoom.set_ylabel("force (uN)")
    # One legend for both panels, below them, clear of their axis labels.
    handles, labels = zoom.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, frameon=False)
    return done(fig)


def force_controllers(series: dict[str, pd.DataFrame], reference: float):
    """The true force under each force controller, and the VBFM error (measured - true) over time."""
    fig, axes = _fig(1, 2, height=3.3)
    for name, df in series.items():
        rows = df[df["stage"].isin(["force_control", "hold"])]
        t = rows["t"] - rows["t"].iloc[0]
        axes[0, 0].plot(t, rows["true.contact_force"] * UN, label=name)
        axes[0, 1].plot(t, (rows["measured.force"] - rows["true.contact_force"]) * UN, label=name)
    axes[0, 0].axhline(reference * UN, color="k", lw=0.8)
    axes[0, 0].set_ylabel("true contact force (uN)")
    axes[0, 1].axhline(0, color="k", lw=0.5)
    axes[0, 1].set_ylabel("VBFM error, measured - true (uN)")
    for ax in axes[0]:
        ax.set_xlabel("time from the start of force control (s)")
    legend_below(axes[0, 0], ncol=2)
    legend_below(axes[0, 1], ncol=2)
    return done(fig)


def gap_error(df: pd.DataFrame):
    """The gap measurement's error (measured - true G2) over force control and hold."""
    rows = df[df["stage"].isin(["jaw_position", "force_control", "hold"])]
    fig, axes = _fig(height=2.6)
    ax = axes[0, 0]
    ax.plot(rows["t"], (rows["measured.gap"] - rows["true.jaw_gap"]) * UM, ".-", ms=3)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("measured - true gap G2 (um)")
    _stage_spans(ax, rows)
    return done(fig)


def force_comparison(df: pd.DataFrame):
    """Settling time and SSE of every force controller and gap method against sample frequency."""
    fig, axes = _fig(1, 2, height=3.6)
    for (ctrl, method), rows in df.groupby(["controller", "gap method"]):
        rows = rows.sort_values("sample_hz")
        style_ = "-" if method == "center_point" else "--"
        axes[0, 0].plot(rows["sample_hz"], rows["settling [s]"], "o" + style_, label=f"{ctrl}, {method}")
        axes[0, 1].plot(rows["sample_hz"], rows["SSE [%]"], "o" + style_, label=f"{ctrl}, {method}")
    axes[0, 0].set_ylabel("settling time (s)")
    axes[0, 1].set_ylabel("steady-state error (%)")
    for ax in axes[0]:
        ax.set_xlabel("sample frequency (Hz)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    rows = int(np.ceil(len(labels) / 2))
    fig.set_size_inches(WIDTH, 3.0 + 0.22 * rows)
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False)
    fig.set_layout_engine("tight", rect=(0, (0.22 * rows + 0.1) / (3.0 + 0.22 * rows), 1, 1))
    return fig


# -- release -----------------------------------------------------------------------------------------
def release(df: pd.DataFrame):
    """Release: each jaw's force (negative: adhesion pulling), the bonds, the plunger and the object's path."""
    rows = df[df["stage"] == "release"]
    with style():
        fig, (top, mid, bottom) = plt.subplots(3, 1, figsize=(WIDTH, 6.0), sharex=True)
    for side, ls in (("left", "-"), ("right", "--")):
        top.plot(rows["t"], rows[f"true.contact_force_{side}"] * UN, ls, label=f"{side} jaw")
        mid.plot(rows["t"], rows[f"true.bonded_{side}"].astype(float) + (0.04 if side == "left" else 0), ls, label=f"{side} bond (1: holds)")
    top.axhline(0, color="k", lw=0.5)
    top.set_yscale("symlog", linthresh=1.0)
    top.set_ylabel("force on object (uN)")
    top.legend(loc="upper right")
    mid.plot(rows["t"], rows["true.plunger_contact"].astype(float) - 0.04, ":", label="plunger touches")
    mid.set_ylabel("state")
    mid.set_yticks([0, 1], ["no", "yes"])
    mid.legend(loc="center right")
    xy = rows[["true.object_x", "true.object_y"]].to_numpy()
    bottom.plot(rows["t"], np.hypot(*(xy - xy[0]).T) * UM, label="object from where release began")
    bottom.plot(rows["t"], (rows["true.plunger"] - rows["true.plunger"].iloc[0]) * UM, "--", label="plunger extension")
    bottom.set_ylabel("distance (um)")
    bottom.set_xlabel("t (s)")
    bottom.legend(loc="upper left")
    return done(fig)


# -- materials ---------------------------------------------------------------------------------------
def materials(series: dict[str, pd.DataFrame], reference: float):
    """Force control and hold for each material: the true force and what VBFM measured."""
    fig, axes = _fig(len(series), 1, height=1.9 * len(series) + 0.6, sharex=True)
    for ax, (name, df) in zip(axes[:, 0], series.items()):
        rows = df[df["stage"].isin(["force_control", "hold"])]
        t = rows["t"] - rows["t"].iloc[0]
        ax.plot(t, rows["true.contact_force"] * UN, label="true force")
        ax.plot(t, rows["measured.force"] * UN, "--", label="measured (VBFM, Eq. 6)")
        ax.axhline(reference * UN, color="k", lw=0.6, label="reference")
        ax.set_ylabel(f"{name}\nforce (uN)")
    axes[0, 0].legend(loc="lower right", ncol=3)
    axes[-1, 0].set_xlabel("t from the start of force control (s)")
    return done(fig)


# -- images ------------------------------------------------------------------------------------------
def image_panels(panels: list[tuple[str, np.ndarray]], height: float = 2.6, cmap: str = "gray"):
    """Images side by side, each titled."""
    fig, axes = _fig(1, len(panels), height=height)
    for ax, (title, img) in zip(axes[0], panels):
        ax.imshow(img, cmap=cmap, vmin=0, vmax=255) if img.ndim == 2 else ax.imshow(img)
        ax.set_title(title, fontsize=8)
        ax.axis("off")
        ax.grid(False)
    return done(fig)


def stability(result: dict):
    """Fig. 9: repeated length measurements of one noisy scene by both methods."""
    fig, axes = _fig(height=2.8)
    ax = axes[0, 0]
    for name in ("original", "new"):
        values = result["methods"][name]["values_um"]
        ax.plot(range(1, len(values) + 1), values, "o-", ms=3, label=f"{name}: std {result['methods'][name]['std_um']:.3f} um")
    ax.axhline(result["true_object_length_um"], color="k", lw=0.8, label="true length")
    ax.set_xlabel("repeat")
    ax.set_ylabel("object length (um)")
    legend_below(ax)
    return done(fig)


def close_all() -> None:
    plt.close("all")


# -- autofocus ---------------------------------------------------------------------------------------
def autofocus(table: pd.DataFrame):
    """The autofocus study: the focus error each search left, and the frames it took, against the start offset."""
    fig, axes = _fig(1, 2, height=2.8)
    for (method, measure), rows in table.groupby(["method", "measure"]):
        x = rows["start offset [um]"]
        axes[0, 0].plot(x, rows["focus error [um]"], "o-", ms=3, label=f"{method}, {measure}")
        axes[0, 1].plot(x, rows["frames"], "o-", ms=3, label=f"{method}, {measure}")
    axes[0, 0].set_xlabel("start offset of the plane in focus (um)")
    axes[0, 0].set_ylabel("focus error at the end (um)")
    axes[0, 1].set_xlabel("start offset of the plane in focus (um)")
    axes[0, 1].set_ylabel("frames to focus")
    legend_below(axes[0, 0], ncol=2)
    return done(fig)


# -- moving objects ----------------------------------------------------------------------------------
def moving(table: pd.DataFrame):
    """The moving-object study: the following error and the grasp against the flow's speed, per aim."""
    fig, axes = _fig(1, 2, height=3.2, layout="constrained")
    for (predictor, tracking), rows in table.groupby(["predictor", "camera tracking"]):
        label = f"{predictor}{', camera tracking' if tracking else ''}"
        x = rows["speed [um/s]"]
        axes[0, 0].plot(x, rows["following error RMS [um]"], "o-", ms=3, label=label)
        axes[0, 1].plot(x, rows["grasped"].astype(float), "o-", ms=3, label=label)
    for ax in axes[0]:
        ax.set_xscale("log")
        ax.set_xlabel("flow speed (um/s)")
    axes[0, 0].set_yscale("log")
    axes[0, 0].set_ylabel("following error, RMS (um)")
    axes[0, 1].set_ylabel("grasped (1) or not (0)")
    # Under both panels: a legend under one ran off the figure's left edge.
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, frameon=False)
    return done(fig)


# -- pick and place ----------------------------------------------------------------------------------
def pick_place(table: pd.DataFrame):
    """The pick-and-place study: where the transport left the held object and where it came to rest, per release."""
    fig, axes = _fig(1, 2, height=2.8)
    for k, (release, rows) in enumerate(table.groupby("release", sort=True)):
        axes[0, 0].plot(rows["sample_hz"], rows["transport error [um]"], "o-", ms=3, color=f"C{k}", label=release)
        axes[0, 1].plot(rows["sample_hz"], rows["placement error after release [um]"], "o-", ms=3, color=f"C{k}", label=release)
    axes[0, 0].set_ylabel("transport error, held (um)")
    axes[0, 1].set_ylabel("placement error after release (um)")
    axes[0, 1].set_yscale("symlog", linthresh=1.0)  # the plunger's hundreds of um and the vibration's fraction of one
    axes[0, 1].legend(fontsize=7)
    for ax in axes[0]:
        ax.set_xlabel("sample frequency (Hz)")
    return done(fig)
