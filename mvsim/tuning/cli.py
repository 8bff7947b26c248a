"""``mvsim-tune [--trials N] [--jobs N] [--storage URL] [--study NAME] [--objective EXPR] [--space FILE] [--stage S] [--out DIR] [overrides ...]``

Tunes a stage controller's gains on the scenario the overrides fix (for
example ``stop_after=hold sample_hz=20 controller/force=positional_pid``):
Optuna's TPE sampler over the space (:mod:`mvsim.tuning.space`), the cost
(:mod:`mvsim.tuning.objective`), each trial an ordinary run directory below
``--out`` (default ``outputs/tune/<study>``), the study in a SQLite file
there unless ``--storage`` names another database (any SQLAlchemy URL). The
same command again resumes the study to ``--trials`` in all. At the end it
runs the controller's presets on the same scenario once for comparison and
writes ``tuning.json`` (the best gains, their exact ``mvsim`` overrides, the
preset's and the best trial's metrics) and the preset file
``controller/<stage>/tuned.yaml`` that
``mvsim hydra.searchpath=[file://DIR] controller/<stage>=tuned`` loads.
"""

from __future__ import annotations

import hashlib
import json
import logging
import sys
from pathlib import Path

from mvsim.schema import ConfigError
from mvsim.schema.cmdline import EXIT_FAILED, EXIT_INPUT, Parser

log = logging.getLogger("mvsim.tune")
EXIT_INTERRUPTED = 130


def _parser() -> Parser:
    p = Parser(prog="mvsim-tune", description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=30, help="trials in the study in all (a rerun resumes to this many)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes sharing the study")
    p.add_argument("--storage", help="an SQLAlchemy URL (default: sqlite:///<out>/study.db)")
    p.add_argument("--study", help="the study's name (default: the stage and a digest of the scenario, space and cost)")
    p.add_argument("--objective", help="the cost: an expression of metric keys (default: the stage's documented cost)")
    p.add_argument("--space", type=Path, help="a YAML file of override keys to {low, high, log}")
    p.add_argument("--stage", default="force", choices=("gripper", "jaw", "force"), help="whose controller is tuned (default force)")
    p.add_argument("--out", type=Path, help="the study's folder (default outputs/tune/<study>)")
    p.add_argument("--seed", type=int, default=0, help="the sampler's seed")
    p.add_argument("overrides", nargs="*", help="mvsim overrides that fix the scenario")
    return p


def _quiet_runs() -> None:
    """The tuner's own lines on the terminal; each trial run's log stays in its run directory (cli.log)."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("mvsim").setLevel(logging.WARNING)
    log.setLevel(logging.INFO)
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)


def main(argv: list[str] | None = None) -> int:
    from mvsim.data import interrupt
    from mvsim.runner.configure import configure
    from mvsim.tuning import objective, results, space, study

    parser = _parser()
    args = parser.parse_args(argv)
    if args.trials < 1 or args.jobs < 1:
        parser.error("--trials and --jobs must be >= 1")
    if any("," in o and not o.startswith(("+", "~")) for o in args.overrides if "=" in o and "[" not in o):
        parser.error("the overrides fix one scenario: no sweeps (a=1,2)")
    _quiet_runs()
    try:
        cfg = configure(args.overrides)
        dims = space.load_space(args.space) if args.space else space.default_space(cfg, args.stage)
        for d in dims:  # every searched key must be a key of the config, and its bounds valid values
            configure([*args.overrides, f"{d.key}={d.low!r}"])
            configure([*args.overrides, f"{d.key}={d.high!r}"])
        if not dims:
            raise ValueError("nothing to search: the stage's gains are all 0 in its preset; give --space")
        expression = args.objective or objective.DEFAULT[args.stage]
        objective.parse(expression)
    except ConfigError as exc:
        print(f"mvsim-tune: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (ValueError, OSError) as exc:
        print(f"mvsim-tune: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    digest = hashlib.sha256(json.dumps([args.stage, args.overrides, [d.__dict__ for d in dims], expression]).encode()).hexdigest()[:8]
    name = args.study or f"{args.stage}-{digest}"
    directory = args.out or Path("outputs") / "tune" / name
    plan = study.Plan(name, directory, args.storage or study.default_storage(directory), tuple(args.overrides), tuple(dims), expression,
                      args.trials, args.seed, args.stage, study.paper_bounds(args.stage), space.preset_point(cfg, args.stage, dims))
    print(f"mvsim-tune: study {name} in {plan.storage}: {args.trials} trials, {args.jobs} jobs; trials in {plan.trials_dir}")
    try:
        with interrupt.handled():
            s = study.optimize(plan, args.jobs)
    except (KeyboardInterrupt, interrupt.Interrupted) as exc:
        print(f"mvsim-tune: interrupted; the finished trials are kept in {plan.storage}: rerun the same command to resume", file=sys.stderr)
        return exc.exit_code if isinstance(exc, interrupt.Interrupted) else EXIT_INTERRUPTED
    except RuntimeError as exc:
        print(f"mvsim-tune: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    summary = results.summarise(plan, s, cfg)
    print(f"best: trial {summary['best']['trial']}, cost {summary['best']['cost']:.4g} (the presets: {summary['preset']['cost']:.4g})")
    print("  mvsim " + " ".join(summary["best"]["overrides"]))
    print(f"  preset file: {summary['preset_file']}; load it with: {summary['preset_command']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
