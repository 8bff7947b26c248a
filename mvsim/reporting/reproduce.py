"""``mvsim-reproduce [--out reports/paper] [--jobs N] [--fresh] [--only X ...]``: every experiment, then the report.

Writes ``runs/plan.json`` (every experiment, its run count and sweep
directory) first, then runs each experiment of conf/experiment/ as a Hydra
multirun into ``runs/<experiment>/``, in order and on ``--jobs`` cores: a sweep
of more than SMALL_SWEEP runs takes them all (joblib launcher, a worker
process each), a smaller one runs in its own process on one core (the basic
launcher) beside the next small one, and each of tuned_gains' Optuna studies
runs on one core beside the next. It shows runs done of total with the
elapsed time and an ETA, then builds the report (:mod:`mvsim.reporting`) from
every run there: ``--only`` updates those experiments and keeps the others'
runs in the report.

A rerun resumes: runs that finished with the same resolved config are kept,
everything else (missing, interrupted, killed, changed) runs again. ``--fresh``
replaces every run instead. SIGINT/SIGTERM stop the running sweep and its
workers; so does killing this process (the sweep watches it).
"""

from __future__ import annotations

import functools
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Callable
from pathlib import Path

from omegaconf import OmegaConf

from mvsim import reporting
from mvsim.data import interrupt
from mvsim.data.runio import write_json_atomic
from mvsim.data.runs import PLAN
from mvsim.schema.cmdline import EXIT_FAILED, Parser, os_error

EXPERIMENTS = ["gripper_position", "camera_control", "camera_original", "jaw_position", "force_control", "calibration", "stability", "showcase", "original_generation", "stability_microscope", "autofocus", "moving", "brownian", "pick_place", "release_vibration", "materials", "realistic_controllers", "robustness", "tuned_gains"]
STOP_WAIT = 10.0  # s a sweep gets to stop after SIGTERM before it is killed
STUDIES = ("autofocus", "moving", "brownian", "pick_place", "release_vibration", "materials", "realistic_controllers", "robustness", "tuned_gains")  # beyond the paper's own experiments
# tuned_gains (issue 26): mvsim-tune of the paper's force controller (positional PID) at each sample rate on
# the ideal and the realistic plant, each study TUNING_TRIALS trials and one run of the presets.
TUNING_RATES = (10, 20, 30, 40)
TUNING_TRIALS = 6
TUNING_SCENARIO = ("stop_after=hold", "hold.duration=1.0", "record.images=none")


def tuning_studies() -> dict[str, list[str]]:
    """tuned_gains' studies: name -> the scenario's overrides."""
    return {f"{plant}_{hz}hz": [*TUNING_SCENARIO, f"sample_hz={hz}", *(["+plant=realistic"] if plant == "realistic" else [])]
            for plant in ("ideal", "realistic") for hz in TUNING_RATES}


def experiment_size(name: str) -> int:
    """Number of runs an experiment's sweep expands to (its design's, :mod:`mvsim.runner.design`)."""
    if name == "tuned_gains":
        return len(tuning_studies()) * (TUNING_TRIALS + 1)
    from importlib.resources import files

    from mvsim.runner.design import design_points, swept_values

    cfg = OmegaConf.load(str(files("mvsim.conf") / "experiment" / f"{name}.yaml"))
    params = OmegaConf.select(cfg, "hydra.sweeper.params") or {}
    fraction = list(OmegaConf.select(cfg, "hydra.sweeper.fraction") or [])
    return max(1, len(design_points(swept_values(params), fraction)))


def finished(sweep_dir: Path) -> int:
    """Runs of a sweep (or of tuned_gains' studies) that have ended, one way or another (their status.json is final)."""
    from mvsim.data.rundir import read_status

    dirs = [*sweep_dir.glob("*/"), *sweep_dir.glob("*/trials/*/"), *sweep_dir.glob("*/preset/"), *sweep_dir.glob("trials/*/")]
    return sum(1 for p in dirs if (read_status(p) or {}).get("status") not in (None, "running"))


def tuning_steps(sweep_dir: Path, fresh: bool) -> list["Step"]:
    """tuned_gains: one mvsim-tune study per plant and rate, each a step on one core (a rerun resumes
    each; --fresh starts them again). One core each: a study's trials then run one after another, so
    Optuna's sampler sees them in the same order every time, and two studies side by side cost less
    than one on two cores (a study of 7 short runs: 8.3 s against 9.7 s, measured here)."""
    tune = Path(sys.executable).with_name("mvsim-tune")
    steps = []
    for name, scenario in tuning_studies().items():
        out = sweep_dir / name
        cmd = [str(tune), "--trials", str(TUNING_TRIALS), "--jobs", "1", "--out", str(out), "--study", name, *scenario]
        steps.append(Step(f"tuned_gains/{name}", cmd, 1, sweep_dir.parent / f"tuned_gains_{name}.log", out, functools.partial(_begin_study, sweep_dir, out, fresh)))
    return steps


def _begin_study(sweep_dir: Path, out: Path, fresh: bool) -> None:
    """As a tuning study starts: tuned_gains' manifest (what a sweep leaves for the report's plan check,
    mvsim.data.runs: this step has started; its runs are the studies' trials), the study's old runs gone with --fresh."""
    import shutil

    sweep_dir.mkdir(parents=True, exist_ok=True)
    write_json_atomic(sweep_dir / "manifest.json", {"sweep_dir": str(sweep_dir), "studies": list(tuning_studies()), "jobs": None})
    if fresh and out.exists():
        shutil.rmtree(out)


class _Progress:
    """Runs done of total with the elapsed time and an ETA: one bar on a terminal, a line per change otherwise."""

    def __init__(self, total: int, t0: float):
        self.total, self.t0 = total, t0
        self.bar = None
        if sys.stdout.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="run", file=sys.stdout, dynamic_ncols=True)

    def show(self, done: int, name: str) -> None:
        if self.bar is not None:
            self.bar.set_description_str(name, refresh=False)
            self.bar.update(done - self.bar.n)
            return
        elapsed = time.perf_counter() - self.t0
        eta = f", ETA {elapsed / done * (self.total - done):.0f} s" if done else ""
        print(f"  runs done {done}/{self.total}  ({name})  elapsed {elapsed:.0f} s{eta}", flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# runs: a sweep this small runs in its own process (Hydra's basic launcher) on one core, beside another
# one: a joblib worker's start (its imports, ~1.7 s) costs more than the parallel runs save.
SMALL_SWEEP = 4
POLL = 0.1  # s between looks at whether a step has ended
COUNT_EVERY = 0.5  # s between counts of the runs done


def sweep_cores(runs: int, jobs: int) -> int:
    """The cores an experiment of ``runs`` runs takes: one for a small sweep, else up to ``jobs``."""
    return 1 if runs <= SMALL_SWEEP else max(1, min(runs, jobs))


@dataclass(frozen=True)
class Step:
    """One process of the reproduction: an experiment's sweep or a tuning study, on ``cores`` cores."""

    name: str
    cmd: list[str]
    cores: int
    log: Path
    out: Path  # where its runs are (:func:`finished` counts them)
    begin: Callable[[], None] | None = None  # what to do as it starts


def experiment_step(name: str, runs: int, runs_dir: Path, jobs: int, fresh: bool) -> Step:
    """The ``mvsim -m`` sweep of one experiment of ``runs`` runs on :func:`sweep_cores` cores."""
    mvsim = Path(sys.executable).with_name("mvsim")
    cores = sweep_cores(runs, jobs)
    launcher = "hydra/launcher=basic" if cores == 1 else f"hydra.launcher.n_jobs={cores}"
    cmd = [str(mvsim), "-m", f"experiment={name}", f"hydra.sweep.dir={runs_dir / name}", launcher, "overwrite=true" if fresh else "resume=true"]
    return Step(name, cmd, cores, runs_dir / f"{name}.log", runs_dir / name)


def _start(step: Step) -> subprocess.Popen:
    if step.begin is not None:
        step.begin()
    step.log.parent.mkdir(parents=True, exist_ok=True)
    with step.log.open("w") as log:
        return subprocess.Popen(step.cmd, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, "MVSIM_PARENT_PID": str(os.getpid())})


def run_steps(steps: list[Step], jobs: int, progress: "_Progress") -> tuple[dict[str, int], dict[str, tuple[float, float]]]:
    """Each step in order, as many at once as the ``jobs`` cores allow (a step waits for the cores
    it takes), showing the runs done: each one's exit code, and its (start, end) on the
    perf_counter clock, s. An interrupt stops the running steps (:func:`_stop`) and is raised again."""
    pending = list(steps)
    running: dict[str, tuple[subprocess.Popen, int]] = {}
    codes: dict[str, int] = {}
    spans: dict[str, tuple[float, float]] = {}
    outs = {step.name: step.out for step in steps}
    ended = 0  # runs of the steps that have ended
    last, counted = None, 0.0
    try:
        while pending or running:
            free = jobs - sum(c for _, c in running.values())
            while pending and (pending[0].cores <= free or not running):
                step = pending.pop(0)
                running[step.name] = (_start(step), step.cores)
                spans[step.name] = (time.perf_counter(), math.nan)
                free -= step.cores
            for name, (proc, _) in list(running.items()):
                if proc.poll() is not None:
                    codes[name] = proc.returncode
                    spans[name] = (spans[name][0], time.perf_counter())
                    del running[name]
                    ended += finished(outs[name])
                    counted = 0.0
            if time.perf_counter() - counted >= COUNT_EVERY:
                # Only the running steps' runs are looked at, and not at every poll: they read a status file each.
                done = ended + sum(finished(outs[n]) for n in running)
                counted = time.perf_counter()
                if done != last:
                    progress.show(done, ", ".join(running) or steps[-1].name)
                    last = done
            if running:
                time.sleep(POLL)
    except interrupt.Interrupted:
        _stop([proc for proc, _ in running.values()])
        raise
    return codes, spans


def _stop(procs: list[subprocess.Popen]) -> None:
    """SIGTERM the steps (each stops its workers), then SIGKILL those not gone in STOP_WAIT s."""
    for proc in procs:
        proc.send_signal(signal.SIGTERM)
    deadline = time.perf_counter() + STOP_WAIT
    for proc in procs:
        try:
            proc.wait(max(deadline - time.perf_counter(), 0.0))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _read_plan(runs_dir: Path) -> list[dict] | None:
    from mvsim.data.runio import read_json

    plan, _ = read_json(runs_dir / PLAN)
    experiments = plan.get("experiments") if isinstance(plan, dict) else None
    return [e for e in experiments if isinstance(e, dict)] if isinstance(experiments, list) else None


def main(argv: list[str] | None = None) -> int:
    parser = Parser(prog="mvsim-reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("reports/paper"))
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--only", nargs="+", choices=EXPERIMENTS, help="a subset of the experiments")
    parser.add_argument("--fresh", action="store_true", help="replace every run instead of keeping the finished ones")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be >= 1")
    try:
        with interrupt.handled():
            return _reproduce(args)
    except interrupt.Interrupted as exc:
        print(f"mvsim-reproduce: {exc}; finished runs are kept, rerun to resume", file=sys.stderr)
        return exc.exit_code
    except OSError as exc:
        print(f"mvsim-reproduce: error: {os_error(exc)}", file=sys.stderr)
        return EXIT_FAILED


def _reproduce(args) -> int:
    names = args.only or EXPERIMENTS
    runs_dir = args.out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    sizes = {n: experiment_size(n) for n in names}
    total = sum(sizes.values())
    # --only updates those experiments: the plan keeps the others that ran before, and the report has them all.
    kept = [e for e in (_read_plan(runs_dir) or []) if e.get("name") not in names and (runs_dir / str(e.get("dir"))).is_dir()]
    write_json_atomic(runs_dir / PLAN, {"experiments": kept + [{"name": n, "runs": sizes[n], "dir": n} for n in names]})
    print(f"mvsim-reproduce: {len(names)} experiments, {total} runs, {args.jobs} jobs -> {args.out}" + ("" if args.fresh else " (finished runs are kept)")
          + (f"; the report keeps {', '.join(e['name'] for e in kept)}" if kept else ""))
    t0 = time.perf_counter()
    done = 0
    failed = []
    progress = _Progress(total, t0)
    try:
        steps = [experiment_step(n, sizes[n], runs_dir, args.jobs, args.fresh) for n in names if n != "tuned_gains"]
        if "tuned_gains" in names:
            steps += tuning_steps(runs_dir / "tuned_gains", args.fresh)
        codes, spans = run_steps(steps, args.jobs, progress)
        done = sum(finished(runs_dir / n) for n in names)
        # tuned_gains is its studies together: it fails if one did, and spans them all.
        studies = [n for n in spans if n.startswith("tuned_gains/")]
        if studies:
            codes["tuned_gains"] = next((codes[n] for n in studies if codes[n] != 0), 0)
            spans["tuned_gains"] = (min(spans[n][0] for n in studies), max(spans[n][1] for n in studies))
        for name in names:
            if codes.get(name, 0) != 0:
                failed.append(name)
                print(f"  {name}: exited {codes[name]}; see {runs_dir / (name + '.log')}" + (" and the tuned_gains_*.log there" if name == "tuned_gains" else ""), flush=True)
    finally:
        progress.close()
    walls = {n: b - a for n, (a, b) in spans.items() if not n.startswith("tuned_gains/")}
    paper = [spans[n] for n in names if n not in STUDIES and n in spans]
    runs_wall = time.perf_counter() - t0
    print(f"  runs done {done}/{total}  elapsed {runs_wall:.0f} s", flush=True)
    summary = reporting.build([runs_dir], args.out)
    wall = time.perf_counter() - t0
    # What the README's set-up states (python -m mvsim.reporting.readme), as this reproduction measured it.
    children = os.times()
    write_json_atomic(args.out / "reproduce.json", {
        "experiments": names, "runs": total, "jobs": args.jobs, "cores": os.cpu_count(), "fresh": args.fresh,
        "runs_wall_s": runs_wall, "report_wall_s": wall - runs_wall, "wall_s": wall,
        "cpu_s": children.user + children.system + children.children_user + children.children_system,
        "pages": summary.get("pages"), "figures": summary.get("figures"),
        "paper_runs": sum(sizes[n] for n in names if n not in STUDIES),
        # The paper's sweeps run first, some side by side: from the first one's start to the last one's end.
        "experiment_wall_s": walls, "paper_wall_s": (max(b for _, b in paper) - min(a for a, _ in paper)) if paper else None,
    })
    size = sum(p.stat().st_size for p in args.out.rglob("*") if p.is_file())
    print(f"report: {args.out / 'index.html'} and {args.out / 'report.pdf'} ({summary['runs']} runs, {summary['failed']} failed or incomplete)")
    print(f"wall time {wall:.0f} s, outputs {size / 1e6:.1f} MB")
    return EXIT_FAILED if failed else 0


if __name__ == "__main__":
    sys.exit(main())
