"""The report's tuning section: each mvsim-tune study found (its ``tuning.json``), tuned gains against the presets.

The table is a pure function of the summaries; the figures are Optuna's own
matplotlib visualisations of one study (the optimisation history, the
parameters' importances by PED-ANOVA, which needs no scikit-learn, and the
contour of the two most important gains).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from mvsim.tuning.results import SUMMARY, load_summary

FIGURE_RATE = 30.0  # Hz: the studies whose figures are shown (one per plant), else the first


def summaries(roots: list[Path]) -> list[dict]:
    """Every study summary below ``roots``, sorted by plant and sample rate."""
    found = []
    for root in roots:
        for path in sorted(Path(root).rglob(SUMMARY)):
            s = load_summary(path)
            if s is not None and "best" in s and "preset" in s:
                found.append({**s, "path": str(path.parent)})
    return sorted(found, key=lambda s: (plant(s), s["sample_hz"], s["study"]))


def plant(s: dict) -> str:
    """ideal, or realistic when the scenario names the realistic plant or camera."""
    text = " ".join(s.get("scenario", []))
    return "realistic" if ("plant=realistic" in text or "camera=microscope" in text) else "ideal"


def _metric(s: dict, which: str, key: str):
    return (((s[which].get("metrics") or {}).get("force_control")) or {}).get(key)


def table(found: list[dict]) -> pd.DataFrame:
    """One row per study: the presets' and the tuned gains' cost and force-control metrics, and the cost's change."""
    rows = []
    for s in found:
        pc, tc = s["preset"]["cost"], s["best"]["cost"]
        row = {"plant": plant(s), "sample_hz": s["sample_hz"], "controller": s["controller"], "trials": s["trials"],
               "preset cost": pc, "tuned cost": tc, "cost change %": (tc - pc) / pc * 100.0 if pc else None}
        for key, label in (("settling_time_s", "settling s"), ("steady_state_error_pct", "SSE %"), ("overshoot_pct", "overshoot %"),
                           ("max_force_error_uN", "VBFM error uN")):
            row[f"preset {label}"] = _metric(s, "preset", key)
            row[f"tuned {label}"] = _metric(s, "best", key)
        row["tuned gains"] = ", ".join(f"{k} {v:.4g}" for k, v in s["best"]["gains"].items())
        row["preset gains"] = ", ".join(f"{k} {v:.4g}" for k, v in s["preset"]["gains"].items())
        row["study"] = s["path"]
        rows.append(row)
    return pd.DataFrame(rows)


def figures(s: dict) -> list[tuple[str, object]]:
    """Optuna's history, importances and contour of study ``s`` (captions, matplotlib figures)."""
    import warnings

    import optuna
    from optuna.visualization import matplotlib as ovm

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # Optuna marks its matplotlib plots experimental (their interface may change): said once here, not per figure.
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    study = optuna.load_study(study_name=s["study"], storage=s["storage"])
    done = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.COMPLETE]
    where = f"{plant(s)} plant, {s['sample_hz']:g} Hz, {s['controller']}"
    out = [(f"Tuning the force controller ({where}): each trial's cost and the best so far (Optuna's optimisation history; "
            f"{s['trials']} trials, {s.get('penalised', 0)} penalised).", ovm.plot_optimization_history(study).figure)]
    params = sorted({k for t in done for k in t.params})
    if len(done) >= 4 and len(params) >= 2:
        importance = optuna.importance.PedAnovaImportanceEvaluator()
        ranked = list(optuna.importance.get_param_importances(study, evaluator=importance))
        out.append((f"The gains' importances for the cost ({where}; PED-ANOVA).", ovm.plot_param_importances(study, evaluator=importance).figure))
        axes = ovm.plot_contour(study, params=ranked[:2])
        out.append((f"The cost over the two most important gains, {ranked[0]} and {ranked[1]} ({where}).", axes.figure))
    for _, fig in out:
        fig.set_layout_engine("tight")  # Optuna's axes labels (the gains' full keys) otherwise run off the figure
    return out


def shown(found: list[dict]) -> list[dict]:
    """The studies whose figures the report shows: one per plant, at FIGURE_RATE if there is one."""
    out = []
    for p in ("ideal", "realistic"):
        mine = [s for s in found if plant(s) == p]
        if mine:
            out.append(next((s for s in mine if s["sample_hz"] == FIGURE_RATE), mine[0]))
    return out
