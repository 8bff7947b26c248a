"""Are the metrics converged? A ladder of every numerical knob against the finest rung.

    python benchmarks/convergence.py [--hz 30 ...] [--preset default|microscope|piezo ...] [--json FILE] [override ...]

The model has two numerical knobs left (issue #22): the physics step
``physics.max_step`` (the object is massless and solved exactly per step, so
it sets only how finely the actuators' motion and the contacts' onsets are
followed) and the outline's vertex count ``scene.outline_vertices`` (what the
camera sees of the flattened object). For each sample rate and preset the
default episode (its automatic calibration included) runs at the defaults,
at 1/2, 1/4 and 1/8 of each knob's resolution (the step divided, the vertices
multiplied) and at the finest rung of both, and every scalar metric is
compared with the finest: within 2 % (at least 0.02 uN for forces and force
errors, and for a steady-state error the same 0.02 uN in % of the reference;
1 ms for times; 0.01 px, 0.01 um; drag within 5 %; flags equal). Prints a
table per case; exits 1 if any rung is outside.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from hydra import compose, initialize_config_module

from mvsim.runner.configure import build_config
from mvsim.runner.tasks import Progress, run_episode

PRESETS = {"default": [], "microscope": ["camera=microscope"], "piezo": ["actuator=piezo", "controller/force=improved_pid_piezo"]}
RUNGS = (2, 4, 8)  # each knob's resolution multiplied by these


def ladder(step: float, vertices: int, rungs: tuple[int, ...] = RUNGS) -> dict[str, list[str]]:
    """The runs: the defaults, each knob alone at each rung, and the finest of both."""
    runs = {"defaults": []}
    for r in rungs:
        runs[f"step/{r}"] = [f"physics.max_step={step / r:.6g}"]
    for r in rungs:
        runs[f"vertices*{r}"] = [f"scene.outline_vertices={vertices * r}"]
    top = rungs[-1]
    runs["finest"] = [f"physics.max_step={step / top:.6g}", f"scene.outline_vertices={vertices * top}"]
    return runs


def flat(m: dict) -> dict[str, float | bool | None]:
    """Every scalar metric, booleans and missing values (a stage that failed, a time never reached) included."""
    out: dict[str, float | bool | None] = {"completed": bool(m.get("completed"))}
    for section in ("gripper_position", "jaw_position", "force_control", "hold", "release"):
        for k, v in (m.get(section) or {}).items():
            if isinstance(v, bool) or v is None:
                out[f"{section}.{k}"] = v
            elif isinstance(v, (int, float)):
                out[f"{section}.{k}"] = float(v)
    return out


# Absolute floors where 2 % of a value near zero means nothing.
FLOORS = {"_s": 1e-3, "_uN": 0.02, "_px": 0.01, "_um": 0.01}
RELATIVE = 0.02
DRAG = 0.05


def within(key: str, ref, value, reference_uN: float) -> bool:
    """The tolerance of issue #22 for one metric against the finest rung."""
    if isinstance(ref, bool) or isinstance(value, bool) or ref is None or value is None:
        return ref == value  # a flag that flips, or a value only one of the two runs has
    if key.endswith("drag_um"):
        return abs(value - ref) <= max(DRAG * abs(ref), FLOORS["_um"])
    floors = dict(FLOORS, _pct=FLOORS["_uN"] / reference_uN * 100.0)
    floor = next((f for suffix, f in floors.items() if key.endswith(suffix)), 0.0)
    return abs(value - ref) <= max(RELATIVE * abs(ref), floor)


def run_case(hz: float, preset: str, overrides: list[str], rungs: tuple[int, ...] = RUNGS) -> tuple[dict[str, dict], int, list[str]]:
    """Every rung of one case; the results, the count outside the tolerance and the table's lines."""
    base = ["record.images=none", f"sample_hz={hz:g}", *PRESETS[preset], *overrides]
    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        cfg = build_config(compose(config_name="config", overrides=base))
    runs = ladder(cfg.physics.max_step, cfg.scene.outline_vertices, rungs)
    reference_uN = cfg.reference_force * 1e6
    results = {}
    for name, extra in runs.items():
        with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
            cfg = build_config(compose(config_name="config", overrides=[*base, *extra]))
        with tempfile.TemporaryDirectory() as tmp:
            results[name] = flat(run_episode(cfg, Path(tmp), Progress()))
    ref = results["finest"]
    names = list(runs)
    lines = [f"{hz:g} Hz, {preset}: against the finest rung ({' '.join(runs['finest'])})", f"{'metric':<44}" + "".join(f"{n:>15}" for n in names)]
    failures = 0
    for key in dict.fromkeys(k for n in names for k in results[n]):
        cells = []
        for n in names:
            v = results[n].get(key)
            good = n == "finest" or within(key, ref.get(key), v, reference_uN)
            failures += not good
            cells.append(f"{_cell(v)}{'' if n == 'finest' else (' ok' if good else ' !!')}")
        lines.append(f"{key:<44}" + "".join(cells))
    lines.append(f"{failures} values outside the tolerance")
    return results, failures, lines


def _cell(v) -> str:
    return f"{'-' if v is None else str(v).lower() if isinstance(v, bool) else format(v, '.5g'):>12}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hz", type=float, nargs="+", default=[10.0, 20.0, 30.0, 40.0])
    parser.add_argument("--preset", choices=list(PRESETS), nargs="+", default=None, help="default: every rate with the default preset, then 30 Hz with each other")
    parser.add_argument("--json", type=Path, default=None, help="write every rung's metrics here")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    cases = [(hz, p) for p in args.preset for hz in args.hz] if args.preset else [(hz, "default") for hz in args.hz] + [(30.0, p) for p in PRESETS if p != "default"]
    total, out = 0, {}
    for hz, preset in cases:
        results, failures, lines = run_case(hz, preset, args.overrides)
        total += failures
        out[f"{hz:g}Hz/{preset}"] = {"failures": failures, "rungs": results}
        print("\n".join(lines), flush=True)
        print()
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=1))
    print(f"{total} values outside the tolerance over {len(cases)} cases")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main())
