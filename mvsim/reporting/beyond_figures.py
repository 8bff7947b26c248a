"""Figures of the studies beyond the paper added with issue 27's second part: the Brownian beads and the vibrating release."""

from __future__ import annotations

import numpy as np
import pandas as pd

from mvsim.reporting.figures import _fig, done


def brownian(table: pd.DataFrame):
    """The Brownian study: the diffusion recorded against Stokes-Einstein's, and the RMS step, over the bead's diameter."""
    fig, axes = _fig(1, 2, height=2.8)
    rows = table.drop_duplicates("diameter [um]").sort_values("diameter [um]")  # the aims share each size's thermal path
    d = rows["diameter [um]"].to_numpy(float)
    model, recorded = rows["D model [um^2/s]"].to_numpy(float), rows["D recorded [um^2/s]"].to_numpy(float)
    err = recorded * rows["its error, 1/sqrt(steps) [%]"].to_numpy(float) / 100.0
    axes[0, 0].plot(d, model * 1e3, "-", color="k", label="Stokes-Einstein")
    axes[0, 0].errorbar(d, recorded * 1e3, yerr=err * 1e3, fmt="o", ms=3, capsize=2, color="C0", label="recorded, +-1/sqrt(steps)")
    axes[0, 0].set_ylabel("diffusion (1e-3 um^2/s)")
    axes[0, 0].legend(fontsize=7)
    axes[0, 1].plot(d, rows["RMS step [nm]"], "o-", ms=3, color="C1")
    axes[0, 1].set_ylabel("RMS step per period (nm)")
    for ax in axes[0]:
        ax.set_xlabel("bead diameter (um)")
    return done(fig)


def release_vibration(table: pd.DataFrame):
    """The vibrating release: where the released object came to rest against the frequency, the model's band shaded."""
    fig, axes = _fig(1, 1, height=2.6)
    ax = axes[0, 0]
    rows = table.sort_values("frequency [kHz]")
    lo, hi = (float(v) for v in str(rows["model: lets go above [kHz]"].iloc[0]).split("-"))
    ax.axvspan(lo, hi, color="0.85", label="model: the bonds' pull-off reached")
    ax.plot(rows["frequency [kHz]"], np.maximum(rows["placement error after release [um]"].to_numpy(float), 1e-3), "o-", ms=3, label="placement error")
    ax.set_yscale("log")
    ax.set_xlabel("vibration frequency (kHz)")
    ax.set_ylabel("placement error after release (um)")
    ax.legend(fontsize=7)
    return done(fig)
