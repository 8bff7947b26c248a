"""The ``mvsim`` console script: a Hydra app whose primary config is conf/config.yaml.

Objects are built here from the validated config and passed down; library
code never reads a DictConfig. Every way a run can end is one line at most
and an exit code:

====  ==========================================================
0     completed (a sweep: every job completed)
1     ran but failed: a stage failed, an I/O error, an internal error
2     bad input: a config value, a key, a directory already in use
130   interrupted by SIGINT (143: SIGTERM)
====  ==========================================================

The run directory's ``status.json`` says the same (see :mod:`mvsim.data.rundir`).
"""

from __future__ import annotations

import io
import logging
import os
import sys
from pathlib import Path

import hydra
import yaml
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from hydra.types import RunMode
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from mvsim.data import cache, interrupt, rundir
from mvsim.data.rundir import RunDirError, Status
from mvsim.runner import composition, guard, sweep
from mvsim.runner.configure import _one_line
from mvsim.runner.execute import RunFailed, execute
from mvsim.schema import ConfigError
from mvsim.schema.cmdline import EXIT_FAILED, EXIT_OK, os_error
from mvsim.schema.cmdline import EXIT_INPUT as EXIT_CONFIG

log = logging.getLogger("mvsim")




@hydra.main(version_base="1.3", config_path="pkg://mvsim.conf", config_name="config")
def _app(cfg: DictConfig) -> None:
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    multirun = hc.mode == RunMode.MULTIRUN
    job = hc.job.num if multirun else None
    if not multirun and hc.sweeper.get("params"):
        log.warning(f"mvsim: warning: one job, not the sweep of hydra.sweeper.params ({', '.join(hc.sweeper.params)}): add -m to sweep")
    try:
        execute(cfg, run_dir, job, multirun)
    except (ConfigError, RunDirError, RunFailed):
        # In a sweep a job's end is in its status.json; the sweep reports it once, by job.
        if not multirun:
            raise


class _WithoutJobErrorBanner(io.TextIOBase):
    """stderr minus Hydra's "Error executing job" banner, which mvsim replaces by one line."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        if text.startswith("Error executing job with overrides:"):
            return len(text)
        return self._stream.write(text)

    def flush(self) -> None:
        self._stream.flush()

    def isatty(self) -> bool:
        return self._stream.isatty()


def main() -> None:
    """Entry point of the ``mvsim`` command; exits with the code in the module docstring."""
    sys.exit(run_command(sys.argv[1:]))


HELP = """mvsim: the vision-based micromanipulation simulator (Yu and Hao, Actuators 2023, 12(2), 78).

    mvsim [group=option ...] [key=value ...]          one episode (task=episode), into outputs/DATE/TIME-ID/
    mvsim -m experiment=NAME [key=v1,v2 ...]          a sweep, into outputs/multirun/...
    mvsim --cfg job [overrides]                       the composed config, without running

Config groups (group=option; the README's Configuration section has every key):
{groups}

Experiments (mvsim -m experiment=NAME):
{experiments}

Common keys: sample_hz (Hz), seed, reference_force (N), stop_after=STAGE, record.images=all|none|N,
vbfm.calibration=auto|paper|PATH, hold.duration (s), overwrite=true, resume=true, max_jobs=N.
Exit codes: 0 completed, 1 failed, 2 bad input, 130/143 interrupted. Hydra's own help: --hydra-help.
--no-cache: calibrate and measure the resolution afresh (else reused by their exact inputs from
$MVSIM_CACHE_DIR or ~/.cache/mvsim; the run's cache.json says which).
"""


def help_text() -> str:
    """``mvsim --help``: the groups and their options (not the schemas they build on), the experiments, the keys."""
    from importlib import resources

    from mvsim.runner.configure import experiments

    conf = resources.files("mvsim.conf")
    groups = []

    def walk(node, prefix: str) -> None:
        for child in sorted(node.iterdir(), key=lambda c: c.name):
            if child.is_dir() and not child.name.startswith(("_", ".")) and child.name not in ("hydra", "experiment"):
                name = f"{prefix}{child.name}"
                options = sorted(c.name[:-5] for c in child.iterdir() if c.name.endswith(".yaml"))
                if options:
                    groups.append(f"  {name}: {', '.join(options)}")
                walk(child, name + "/")

    walk(conf, "")
    lines = [f"  {name:<22} {about[:90]}" for name, about in experiments().items()]
    return HELP.format(groups="\n".join(groups), experiments="\n".join(lines))


def run_command(argv: list[str]) -> int:
    """Run ``mvsim ARGV`` in this process; returns the exit code."""
    if any(a in ("--help", "-h") for a in argv):
        print(help_text(), end="")
        return EXIT_OK
    if "--no-cache" in argv:
        # Every process of the run (sweep workers too) inherits it: nothing is reused or stored.
        argv = [a for a in argv if a != "--no-cache"]
        os.environ[cache.ENV_OFF] = "1"
    # Let exceptions reach this function instead of Hydra's multi-line report.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    watched = os.environ.get("MVSIM_PARENT_PID")
    if watched and watched.isdigit():
        interrupt.watch_parent(int(watched))
    stderr, argv0 = sys.stderr, sys.argv
    sys.stderr = _WithoutJobErrorBanner(stderr)
    sys.argv = ["mvsim", *argv]
    sweep.session.update(claims={}, run_dir=None, sweep_dir=None, reported=set())
    try:
        with interrupt.handled(), composition.one_command():
            guard.check_command(argv)
            try:
                _app()
            except sweep.Abort as exc:
                raise exc.error from None
    except (ConfigError, RunDirError) as exc:
        return _fail(stderr, str(exc), EXIT_CONFIG)
    except (HydraException, OmegaConfBaseException, yaml.YAMLError) as exc:
        return _fail(stderr, _one_line(exc), EXIT_CONFIG)
    except RunFailed as exc:
        return _fail(stderr, str(exc), EXIT_FAILED)
    except OSError as exc:
        return _fail(stderr, os_error(exc), EXIT_FAILED)
    except interrupt.Interrupted as exc:
        if sweep.session["sweep_dir"] is not None:
            sweep.mark_interrupted(Path(sweep.session["sweep_dir"]), str(exc))
            _sweep_end(Path(sweep.session["sweep_dir"]), stderr)
        return _fail(stderr, str(exc), exc.exit_code)
    finally:
        sys.stderr, sys.argv = stderr, argv0
    if sweep.session["sweep_dir"] is not None:
        return _sweep_end(Path(sweep.session["sweep_dir"]), stderr)
    return _run_end()


def _fail(stderr, line: str, code: int) -> int:
    print(f"mvsim: error: {line}", file=stderr)
    return code


def _run_end() -> int:
    """A single run's exit code, from what its status.json says."""
    run_dir = sweep.session["run_dir"]
    status = rundir.read_status(Path(run_dir)) if run_dir else None
    if not status:
        return EXIT_OK
    code = int(status.get("exit_code") or 0)
    if status.get("status") == Status.failed.value:
        print(f"mvsim: run failed: {status.get('reason')} ({run_dir})", file=sys.stderr)
    return code


def _sweep_end(sweep_dir: Path, stderr) -> int:
    outcomes = sweep.job_outcomes(sweep_dir)
    if outcomes is None:
        return EXIT_OK
    for o in outcomes:
        # One line a job: a launcher may have named it already, as it happened.
        if o.status != Status.completed.value and o.num not in sweep.session["reported"]:
            print(f"mvsim: job {o.num} {o.status}: {o.reason} [{' '.join(o.overrides)}]", file=stderr)
    text, code = sweep.summary(outcomes)
    print(f"sweep {sweep_dir}: {text}")
    return code


if __name__ == "__main__":
    main()
