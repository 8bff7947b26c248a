"""A tuning study: Optuna's ask and tell over ordinary runs, in worker processes sharing one storage.

Each trial is a run directory ``<study dir>/trials/<number>/`` of the
scenario's overrides plus the trial's gains; its value is the cost
(:mod:`mvsim.tuning.objective`). ``n_trials`` is the study's total: a rerun
of the same command resumes it and runs only what is missing. Workers take
the next trial under a file lock (the count of trials finished or running
and the ask happen together), so that two workers on one SQLite file neither
lose a trial nor run one twice. A trial stopped by Ctrl-C is told FAIL and
does not count; a trial left RUNNING by a killed process is failed when the
study is opened again.
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import multiprocessing
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import optuna

from mvsim.runner import check
from mvsim.tuning import objective
from mvsim.tuning.space import Dimension

log = logging.getLogger("mvsim.tune")
COUNTED = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.RUNNING)


@dataclass(frozen=True)
class Plan:
    """What a study tunes: the scenario, the space, the cost, where it is stored, how many trials, where it starts."""

    name: str
    directory: Path
    storage: str
    scenario: tuple[str, ...]
    space: tuple[Dimension, ...]
    expression: str
    n_trials: int
    seed: int = 0
    stage: str = "force"
    bounds: dict = field(default_factory=dict)
    start: dict = field(default_factory=dict)  # the first trial's params (the presets' gains), within the space

    @property
    def trials_dir(self) -> Path:
        return self.directory / "trials"


def default_storage(directory: Path) -> str:
    """The study's own SQLite file."""
    return f"sqlite:///{(directory / 'study.db').resolve()}"


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def sampler(plan: Plan, seed: int) -> optuna.samplers.TPESampler:
    """Optuna's TPE with its own random start (10 trials): a study of at most 10 trials is a seeded random
    search about the presets (a shorter start, tried with 6 trials a study, found no better gains at any rate)."""
    return optuna.samplers.TPESampler(seed=seed)


def _initialise(plan: Plan) -> None:
    """Make the default SQLite file appear with Optuna's tables already in it.

    Opening a database creates its tables: a reader that opened the file while the tuner was
    creating them (the dashboard, a script watching the trials) wrote them too, and the second
    to write the schema's version failed the tuner (UNIQUE constraint on alembic_version).
    The tables are created in ``study.db.part``, which is then renamed.
    """
    db = plan.directory / "study.db"
    if plan.storage != default_storage(plan.directory) or db.exists():
        return
    with _locked(plan.directory / ".open.lock"):
        if db.exists():
            return  # another tuner of this directory made it meanwhile
        part = db.with_name("study.db.part")
        part.unlink(missing_ok=True)  # left by a tuner stopped while it made it
        storage = optuna.storages.RDBStorage(f"sqlite:///{part.resolve()}")
        storage.remove_session()
        storage.engine.dispose()
        os.replace(part, db)


def _create(plan: Plan, attempts: int = 3) -> optuna.Study:
    """``optuna.create_study``, again when another process wrote the storage's schema at the same
    moment (a reader that made study.db before the tuner did: the second writer of the schema's
    version fails with an IntegrityError, and the schema is then there)."""
    import sqlalchemy.exc

    def create() -> optuna.Study:
        return optuna.create_study(study_name=plan.name, storage=plan.storage, direction="minimize", load_if_exists=True, sampler=sampler(plan, plan.seed))

    for _ in range(attempts - 1):
        try:
            return create()
        except sqlalchemy.exc.IntegrityError:
            time.sleep(0.2)
    return create()


def open_study(plan: Plan) -> optuna.Study:
    """Create or load the study; fail the trials a killed process left running."""
    plan.directory.mkdir(parents=True, exist_ok=True)
    _initialise(plan)
    study = _create(plan)
    if not study.trials and plan.start:
        # The first trial is the presets' own gains: the best the study reports is never worse than them.
        study.enqueue_trial(plan.start)
    study.set_user_attr("scenario", list(plan.scenario))
    study.set_user_attr("objective", plan.expression)
    study.set_user_attr("stage", plan.stage)
    study.set_user_attr("space", [d.__dict__ for d in plan.space])
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        log.info(f"trial {t.number} was left running by a stopped tuner: failed")
    return study


def trial_overrides(plan: Plan, params: dict[str, float]) -> list[str]:
    """The exact ``mvsim`` overrides of a trial: the scenario's, then its gains."""
    return [*plan.scenario, *(f"{k}={v!r}" for k, v in params.items())]


def run_trial(plan: Plan, trial: optuna.Trial) -> float:
    """Sample the gains, run the job into its run directory, return its cost."""
    from mvsim.runner.job import run_job
    from mvsim.schema import ConfigError

    params = {d.key: trial.suggest_float(d.key, d.low, d.high, log=d.log) for d in plan.space}
    run_dir = plan.trials_dir / f"{trial.number:04d}"
    overrides = trial_overrides(plan, params)
    trial.set_user_attr("run_dir", str(run_dir))
    trial.set_user_attr("overrides", overrides)
    try:
        run_job(overrides, run_dir)
    except ConfigError as exc:
        # Gains the validation refuses (a bound of the schema): the sampler learns to stay away.
        trial.set_user_attr("penalised", f"refused: {exc}")
        return objective.FAILED
    value, why, _ = run_cost(plan, run_dir)
    if why is not None:
        trial.set_user_attr("penalised", why)
    return value


def run_cost(plan: Plan, run_dir: Path) -> tuple[float, str | None, dict | None]:
    """A finished run's cost under the plan (:func:`mvsim.tuning.objective.cost`), why it was penalised, and its metrics."""
    from mvsim.runner.results import load

    metrics = load(run_dir).metrics
    # A bound whose metric the run lacks is the cost's to judge (it costs FAILED there), not broken here.
    broken = [] if metrics is None else check.broken(metrics, plan.bounds, missing_breaks=False)
    value, why = objective.cost(objective.parse(plan.expression), metrics, broken)
    return value, why, metrics


def work(plan: Plan, worker: int = 0) -> int:
    """Run trials until the study has ``plan.n_trials`` finished or running; returns how many ran here."""
    # Each worker samples with its own seed: the same seed would ask two workers for the same gains.
    study = optuna.load_study(study_name=plan.name, storage=plan.storage, sampler=sampler(plan, plan.seed + 1000 * worker + _finished(plan)))
    ran = 0
    lock = plan.directory / ".ask.lock"
    while True:
        with _locked(lock):
            if len(study.get_trials(deepcopy=False, states=COUNTED)) >= plan.n_trials:
                return ran
            trial = study.ask()
        try:
            value = run_trial(plan, trial)
        except BaseException:
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
            raise
        study.tell(trial, value)
        ran += 1
        log.info(f"trial {trial.number}: cost {value:.4g} {trial.params}")


def _finished(plan: Plan) -> int:
    storage = optuna.storages.get_storage(plan.storage)
    study_id = storage.get_study_id_from_name(plan.name)
    return len(storage.get_all_trials(study_id, deepcopy=False))


def _worker(plan: Plan, worker: int) -> None:
    # A worker process: its own logging to the terminal; Ctrl-C reaches it with the terminal's group.
    logging.basicConfig(level=logging.INFO, format=f"[worker {worker}] %(message)s")
    logging.getLogger("mvsim").setLevel(logging.WARNING)
    log.setLevel(logging.INFO)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from mvsim.data import interrupt

    try:
        with interrupt.handled():
            work(plan, worker)
    except (KeyboardInterrupt, interrupt.Interrupted):
        log.info("stopped; the running trial is failed in the study")


def optimize(plan: Plan, jobs: int) -> optuna.Study:
    """Open the study and run it to ``plan.n_trials`` with ``jobs`` worker processes (1: in this process)."""
    study = open_study(plan)
    if jobs <= 1:
        work(plan)
        return study
    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_worker, args=(plan, i), name=f"mvsim-tune-{i}") for i in range(jobs)]
    for p in procs:
        p.start()
    try:
        for p in procs:
            p.join()
    except BaseException:
        # Stopped (Ctrl-C, SIGTERM): each worker is told the same, fails its running trial and ends.
        for p in procs:
            if p.is_alive():
                os.kill(p.pid, signal.SIGINT)
        for p in procs:
            p.join(60)
            if p.is_alive():
                p.terminate()
        raise
    failed = [p.name for p in procs if p.exitcode not in (0, None)]
    if failed:
        raise RuntimeError(f"worker {', '.join(failed)} stopped with an error (its trial is failed in the study)")
    return study


def paper_bounds(stage: str) -> dict:
    """The paper's bounds on the tuned stage's metrics (mvsim/thresholds/paper.yaml), and completion."""
    prefix = {"force": "force_control.", "gripper": "gripper_position.", "jaw": "jaw_position."}[stage]
    bounds = check.load_thresholds(check.shipped("paper"))
    return {k: v for k, v in bounds.items() if k.startswith(prefix)}
