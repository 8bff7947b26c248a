"""The figure a calibration run writes beside its results (calibration.png); the report's figures are in :mod:`mvsim.reporting.figures`."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mvsim.data.runio import write_bytes_atomic  # noqa: E402


def calibration_figure(gap: np.ndarray, force: np.ndarray, cal, stiffness: float, diameter: float):
    """Force vs measured gap with the fit and the paper's Eq. 6 for the same object."""
    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.plot(np.asarray(gap) * 1e6, np.asarray(force) * 1e6, ".", ms=4, label="true force vs measured gap")
    g = np.linspace(min(gap), max(gap), 50)
    ax.plot(g * 1e6, (cal.slope_N_per_m * g + cal.intercept_N) * 1e6, "-", label=f"fit F = {cal.slope_N_per_m:.4f} L + {cal.intercept_N:.7f}, R² = {cal.r2:.5f}")
    ax.plot(g * 1e6, (-stiffness * g + stiffness * diameter) * 1e6, "--", label=f"F = -{stiffness:g} (L - {diameter * 1e3:g} mm) (Eq. 6 form)")
    ax.set_xlabel("gap between the jaws L (um)")
    ax.set_ylabel("contact force F (uN)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def save_calibration(path: Path, gap, force, cal, stiffness: float, diameter: float) -> None:
    import io

    fig = calibration_figure(gap, force, cal, stiffness, diameter)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    write_bytes_atomic(path, buf.getvalue())
