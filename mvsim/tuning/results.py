"""What a study found: the best trial against the presets on the same scenario, as ``tuning.json`` and a preset file."""

from __future__ import annotations

import json
from pathlib import Path

import optuna
import yaml

from mvsim.control.controllers import gains_for
from mvsim.data.runio import write_json_atomic, write_text_atomic
from mvsim.schema import Config
from mvsim.tuning.study import Plan, run_cost

SUMMARY = "tuning.json"


def preset_run(plan: Plan) -> Path:
    """The scenario with the controller's own presets, run once into ``<study>/preset`` (kept if it completed before)."""
    from mvsim.data.rundir import read_status
    from mvsim.runner.job import run_job

    run_dir = plan.directory / "preset"
    if (read_status(run_dir) or {}).get("status") != "completed":
        run_job([*plan.scenario, "overwrite=true"], run_dir)
    return run_dir


def summarise(plan: Plan, study: optuna.Study, cfg: Config) -> dict:
    """Write ``tuning.json`` and ``controller/<stage>/tuned.yaml``; return the summary."""
    best = study.best_trial
    preset_dir = preset_run(plan)
    preset_cost, preset_why, preset_metrics = run_cost(plan, preset_dir)
    best_dir = Path(best.user_attrs["run_dir"])
    best_metrics = run_cost(plan, best_dir)[2]
    stage_cfg = getattr(cfg.controller, plan.stage)
    base = gains_for(stage_cfg, cfg.sample_hz)
    gains = {g: float(best.params.get(f"controller.{plan.stage}.gains.{g}", getattr(base, g))) for g in ("kp", "ki", "kd")}
    preset_file = plan.directory / "controller" / plan.stage / "tuned.yaml"
    preset_file.parent.mkdir(parents=True, exist_ok=True)
    hz = f"{cfg.sample_hz:g}"
    text = (f"# Tuned by mvsim-tune: study {plan.name}, trial {best.number}, cost {best.value:.4g} (the presets: {preset_cost:.4g}).\n"
            f"# Scenario: {' '.join(plan.scenario) or '(defaults)'}\n"
            + yaml.safe_dump({"defaults": ["schema", "_self_"], "name": stage_cfg.name, "presets": {hz: gains}}, sort_keys=False))
    write_text_atomic(preset_file, text)
    completed = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    summary = {
        "study": plan.name, "storage": plan.storage, "stage": plan.stage, "controller": stage_cfg.name, "sample_hz": cfg.sample_hz,
        "scenario": list(plan.scenario), "objective": plan.expression, "space": [d.__dict__ for d in plan.space],
        "trials": len(completed), "penalised": sum(1 for t in completed if "penalised" in t.user_attrs),
        "best": {"trial": best.number, "cost": best.value, "params": best.params, "gains": gains, "overrides": best.user_attrs["overrides"],
                 "run_dir": str(best_dir), "metrics": best_metrics},
        "preset": {"cost": preset_cost, "penalised": preset_why, "gains": {"kp": base.kp, "ki": base.ki, "kd": base.kd}, "run_dir": str(preset_dir),
                   "metrics": preset_metrics},
        "preset_file": str(preset_file),
        "preset_command": f"mvsim hydra.searchpath=[file://{plan.directory.resolve()}] controller/{plan.stage}=tuned {' '.join(plan.scenario)}".strip(),
    }
    write_json_atomic(plan.directory / SUMMARY, summary)
    return summary


def load_summary(path: Path) -> dict | None:
    """A study's ``tuning.json`` (None if unreadable)."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
