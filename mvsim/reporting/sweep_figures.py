"""A sweep's figure: each metric against the swept parameter, one line per group, the paper's bounds drawn first; coinciding lines and flat metrics said so."""

from __future__ import annotations

import re

import matplotlib
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from mvsim.reporting.figures import WIDTH, style

# -- sweeps ------------------------------------------------------------------------------------------
FLAT = 1e-3  # a metric whose points all lie within this share of their mean is drawn as flat, not autoscaled


def sweep_metrics(df: pd.DataFrame, x: str, metrics: list[str], group: list[str], bounds: dict[str, dict] | None = None):
    """Each metric against swept parameter ``x``, one line per combination of ``group`` (mean over the rest, range as bars).

    Lines that coincide are drawn with open markers over each other and counted in the panel; a metric
    that varies by less than :data:`FLAT` of its value is drawn on a scale of +-1 % and said to be flat;
    a metric with a bound in ``bounds`` (the paper's) shows it, and a panel with a point beyond it says so.
    """
    bounds = bounds or {}
    n = len(metrics)
    cols = 3 if n > 4 else max(n, 1)
    rows_n = int(np.ceil(n / cols))
    with style():
        fig, axes = plt.subplots(rows_n, cols, figsize=(WIDTH, 2.1 * rows_n + 0.9), squeeze=False)
    keys = group or [None]
    parts = list(df.groupby(group, dropna=False)) if group else [("all runs", df)]
    for k, metric in enumerate(metrics):
        ax = axes[k // cols, k % cols]
        drawn: list[tuple[np.ndarray, np.ndarray]] = []
        coincide = 0
        values = []
        for c, (name, part) in enumerate(parts):
            agg = part.groupby(x)[metric].agg(["mean", "min", "max"]).reset_index().sort_values(x)
            label = ", ".join(str(v) for v in (name if isinstance(name, tuple) else (name,)))
            # Clipped at 0: the mean of equal values can round a hair outside them.
            low, high = np.clip(agg["mean"] - agg["min"], 0, None), np.clip(agg["max"] - agg["mean"], 0, None)
            xs, ys = agg[x].to_numpy(dtype=float), agg["mean"].to_numpy(dtype=float)
            same = any(len(dx) == len(xs) and np.allclose(dx, xs) and np.allclose(dy, ys, rtol=1e-9, atol=0, equal_nan=True) for dx, dy in drawn)
            coincide += same
            style_kw = {"fmt": "o--", "ms": 6, "mfc": "none"} if same else {"fmt": "o-", "ms": 3}
            ax.errorbar(xs, ys, yerr=[low, high], capsize=2, label=label, color=f"C{c % 10}", **style_kw)
            drawn.append((xs, ys))
            values.append(agg[["min", "max"]].to_numpy(dtype=float).ravel())
        title = _wrap_name(metric)
        notes = []
        v = np.concatenate(values) if values else np.array([])
        v = v[np.isfinite(v)]
        if v.size and float(v.max() - v.min()) <= FLAT * max(float(np.abs(v).max()), 1e-300):
            mid = 0.5 * (float(v.max()) + float(v.min()))
            pad = max(0.01 * abs(mid), 1e-12)
            ax.set_ylim(mid - pad, mid + pad)
            notes.append(f"flat: within {FLAT * 100:g} % of {mid:.4g}")
        if coincide:
            notes.append(f"{coincide} line{'s' if coincide > 1 else ''} under another (open markers)")
        bound = bounds.get(metric) or {}
        beyond = False
        for side, op in (("max", np.greater), ("min", np.less)):
            if side in bound:
                ax.axhline(bound[side], color="r", ls=":", lw=1.0, label="_bound")
                beyond |= bool(v.size and np.any(op(v, bound[side])))
        if bound and ("max" in bound or "min" in bound):
            notes.append("beyond the paper's bound (red dots)" if beyond else "within the paper's bound (red dots)")
        import textwrap

        said = "\n".join(textwrap.wrap("; ".join(notes), 32)) if notes else ""
        ax.set_title(title + ("\n" + said if said else ""), fontsize=8, color="r" if beyond else "k")
        ax.set_xlabel(_wrap_name(x))
        ax.xaxis.set_major_formatter(matplotlib.ticker.EngFormatter(sep=""))  # SI values as 20u, 35m: no "1e-5" offset
    for k in range(n, rows_n * cols):
        axes[k // cols, k % cols].axis("off")
    if group:
        handles, labels = axes[0, 0].get_legend_handles_labels()
        pairs = [(h, lb) for h, lb in zip(handles, labels) if not lb.startswith("_")]
        handles, labels = [h for h, _ in pairs], [lb for _, lb in pairs]
        # As many columns as fit the page: about 5 pt a character at 8 pt, and 30 pt for the marker.
        ncol = max(1, min(len(labels), int(WIDTH * 72 // (5.0 * max(len(lb) for lb in labels) + 30))))
        fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False, title=", ".join(keys))
        legend_in = 0.25 + 0.17 * int(np.ceil(len(labels) / ncol))
        fig.set_size_inches(WIDTH, 2.1 * rows_n + 0.5 + legend_in)
        # Laid out when drawn (mvsim.reporting.drawing, maybe in another process), not twice.
        fig.set_layout_engine("tight", rect=(0, legend_in / (2.1 * rows_n + 0.5 + legend_in), 1, 1))
    else:
        fig.set_layout_engine("tight")
    return fig


def _wrap_name(name: str, width: int = 26) -> str:
    """A dotted or snake_case name in lines of about ``width`` characters, broken after '.' or '_'."""
    lines, line = [], ""
    for piece in re.findall(r"[^._/]+[._/]?", name):
        if line and len(line) + len(piece) > width:
            lines.append(line)
            line = ""
        line += piece
    return "\n".join(lines + [line])
