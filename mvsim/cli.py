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

The run directory's ``status.json`` says the same (see :mod:`mvsim.rundir`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import logging
import os
import re
import sys
import traceback
from pathlib import Path
from typing import Callable, Iterator

import hydra
import yaml
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from mvsim import guard, interrupt, preview, rundir, sweep, tasks
from mvsim.cmdline import os_error
from mvsim.config import Config, ConfigError, register_configs
from mvsim.rundir import RunDirError, Status
from mvsim.runio import write_json_atomic, write_text_atomic
from mvsim.validate import validate

EXIT_OK, EXIT_FAILED, EXIT_CONFIG = 0, 1, 2
log = logging.getLogger("mvsim")

# task.name -> job(config, run_dir) -> metrics
TASKS: dict[str, Callable[[Config, Path], dict]] = {
    "preview": lambda cfg, out, progress: preview.run(cfg, out),
    "episode": tasks.run_episode,
    "calibration": tasks.run_calibration,
    "stability": tasks.run_stability,
}

register_configs()
_SCHEMA = OmegaConf.structured(Config)


def build_config(cfg: DictConfig) -> Config:
    """The typed, validated config; raises :class:`ConfigError`."""
    unknown = _unknown_key(cfg, _SCHEMA)
    if unknown:
        raise ConfigError(unknown, "is not a config key")
    try:
        config = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as exc:
        raise _as_config_error(exc) from exc
    if config.task.name not in TASKS:
        raise ConfigError("task.name", f"must be one of {', '.join(sorted(TASKS))} (got {config.task.name!r})")
    validate(config, closed_loop=config.task.name != "preview")
    return config


def _as_config_error(exc: OmegaConfBaseException, key: str | None = None) -> ConfigError:
    """The OmegaConf error as a one-line ConfigError on its full key (or ``key``)."""
    key = key or getattr(exc, "full_key", None) or "config"
    msg = getattr(exc, "msg", None) or str(exc)
    lines = msg.strip().splitlines() or [type(exc).__name__]
    return ConfigError(str(key), lines[0])


class RunFailed(RuntimeError):
    """A run that started could not finish (I/O error, internal error): exit 1."""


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


def execute(cfg: DictConfig, run_dir: Path, job: int | None, multirun: bool, on_claim: Callable[[Path], None] | None = None, progress: tasks.Progress | None = None) -> None:
    """Claim ``run_dir``, run the task, and leave status.json saying how it ended.

    What the run says goes to the ``mvsim`` logger; a sweep's job prefixes it with its number.
    ``on_claim(run_dir)`` runs once the directory is this run's (the API writes ``.hydra/`` there).
    ``progress`` follows the run (a new one by default; the app passes one with a watcher).
    """
    tag = _JobTag(job) if multirun else None
    if tag is not None:
        log.addFilter(tag)
    try:
        with _console_headlines() if multirun else contextlib.nullcontext():
            _execute(cfg, Path(run_dir), job, multirun, on_claim, progress or tasks.Progress())
    finally:
        if tag is not None:
            log.removeFilter(tag)


class _JobTag(logging.Filter):
    """Names a sweep's job on each line it logs: parallel jobs' lines interleave."""

    def __init__(self, job: int):
        super().__init__()
        self.prefix = f"[job {job}] "

    def filter(self, record: logging.LogRecord) -> bool:
        record.msg = "\n".join(self.prefix + line for line in record.getMessage().splitlines() or [""])
        record.args = None
        record.job_prefix = self.prefix
        return True


class _Headlines(logging.Formatter):
    """A sweep's console: a job's metrics table as its one-line headline (the table stays in its cli.log)."""

    def __init__(self, inner: logging.Formatter | None):
        super().__init__()
        self.inner = inner or logging.Formatter("%(message)s")

    def format(self, record: logging.LogRecord) -> str:
        headline = getattr(record, "headline", None)
        if headline is not None:
            return f"{getattr(record, 'job_prefix', '')}{headline}"
        return self.inner.format(record)


@contextlib.contextmanager
def _console_headlines() -> Iterator[None]:
    consoles = [h for h in logging.getLogger().handlers if type(h) is logging.StreamHandler]
    kept = [h.formatter for h in consoles]
    for h in consoles:
        h.setFormatter(_Headlines(h.formatter))
    try:
        yield
    finally:
        for h, f in zip(consoles, kept):
            h.setFormatter(f)


def _progress_bar(tracker: tasks.Progress):
    """A progress bar on a terminal, from 2 s into the run: simulated time and the current stage."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=None, delay=2.0, file=sys.stderr, unit=" periods", bar_format="{desc} | {n_fmt}{unit} | {elapsed} [{rate_fmt}]", leave=False)

    phase = {"calibrating": False}

    def listen(t: float, stage: str) -> None:
        calibrating = stage.startswith("calibration: ")
        if phase["calibrating"] and not calibrating:
            bar.reset()  # the episode's own periods from here: the calibration's are not its
        phase["calibrating"] = calibrating
        bar.set_description_str(f"mvsim: {stage}, t = {t:.2f} s", refresh=False)
        bar.update(1)

    tracker.listener = listen
    return bar


def _execute(cfg: DictConfig, run_dir: Path, job: int | None, multirun: bool, on_claim: Callable[[Path], None] | None, tracker: tasks.Progress) -> None:
    digest = rundir.config_digest(sweep.task_config(cfg))
    claim = sweep.session["claims"].pop(str(run_dir.resolve()), None)
    if claim is None:
        claim = rundir.claim(run_dir, digest, bool(cfg.get("overwrite")), bool(cfg.get("resume")), key="hydra.sweep.dir" if multirun else "hydra.run.dir", job=job)
    if claim.skip:
        log.info(f"{run_dir}: a finished run with the same config is kept (resume=true)")
        return
    if on_claim is not None:
        on_claim(run_dir)
    log.info(f"run directory: {run_dir}")
    bar = None if multirun else _progress_bar(tracker)
    if bar is None:
        _run_task(cfg, run_dir, job, digest, tracker)
        return
    from tqdm.contrib.logging import logging_redirect_tqdm

    # Lines logged while the bar shows go above it, not onto its line.
    try:
        with logging_redirect_tqdm(loggers=[logging.getLogger()]):
            _run_task(cfg, run_dir, job, digest, tracker)
    finally:
        bar.close()


def _run_task(cfg: DictConfig, run_dir: Path, job: int | None, digest: str, tracker: tasks.Progress) -> None:
    with interrupt.handled():
        try:
            try:
                config = build_config(cfg)
                result = TASKS[config.task.name](config, run_dir, tracker)
            except ConfigError as exc:
                # The run dir keeps the reason; it holds no result that looks finished.
                write_text_atomic(run_dir / "error.txt", f"{exc}\n")
                rundir.finish(run_dir, Status.rejected, digest, job, EXIT_CONFIG, str(exc))
                raise
            except interrupt.Interrupted as exc:
                reason = f"{exc} at t = {tracker.t:.3f} s" if tracker.t is not None else str(exc)
                write_json_atomic(run_dir / "metrics.json", {"completed": False, "failed_stage": tracker.phase or tracker.stage, "failure": reason})
                rundir.finish(run_dir, Status.interrupted, digest, job, exc.exit_code, reason, tracker.t)
                raise
            except OSError as exc:
                reason = os_error(exc)
                _finish_quietly(run_dir, Status.error, digest, job, reason, tracker.t)
                raise RunFailed(reason) from None
            except Exception as exc:
                (run_dir / "traceback.txt").write_text(traceback.format_exc())
                # submitit raises inside the job when the scheduler timed it out: the cluster's word, not a bug.
                kind = "cluster" if type(exc).__module__.startswith("submitit") else "internal error"
                reason = f"{kind}: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''} (traceback in {run_dir / 'traceback.txt'})"
                _finish_quietly(run_dir, Status.error, digest, job, reason, tracker.t)
                raise RunFailed(reason) from None
        except OSError as exc:
            # Recording the end failed too (a full disk): the status stays "running" with a dead pid.
            raise RunFailed(os_error(exc)) from None
    completed = bool(result.get("completed", True))
    reason = None if completed else result.get("failure")
    rundir.finish(run_dir, Status.completed if completed else Status.failed, digest, job, EXIT_OK if completed else EXIT_FAILED, reason, tracker.t)


def _finish_quietly(run_dir: Path, status: Status, digest: str, job: int | None, reason: str, t: float | None) -> None:
    """Record the run's end where the disk still allows; the caller reports the reason either way."""
    with contextlib.suppress(OSError):
        rundir.finish(run_dir, status, digest, job, EXIT_FAILED, reason, t)


def _unknown_key(cfg: DictConfig, schema: DictConfig, prefix: str = "") -> str | None:
    """The first key of ``cfg`` the schema does not have (``+key=value`` adds them)."""
    for key in cfg.keys():
        full = f"{prefix}{key}"
        if key not in schema:
            return full
        child, ref = cfg._get_node(key), schema._get_node(key)
        if not (isinstance(child, DictConfig) and isinstance(ref, DictConfig)):
            continue
        if not _is_dict_field(ref):
            found = _unknown_key(child, ref, f"{full}.")
        else:
            # Dict[str, X] (controller presets): any key, but each value is an X with X's keys.
            element = ref._metadata.element_type
            found = None
            if dataclasses.is_dataclass(element):
                value_schema = OmegaConf.structured(element)
                for name in child.keys():
                    node = child._get_node(name)
                    found = found or (_unknown_key(node, value_schema, f"{full}.{name}.") if isinstance(node, DictConfig) else None)
        if found:
            return found
    return None


def _is_dict_field(node: DictConfig) -> bool:
    # Dict[...] fields (controller presets) take any keys; dataclass nodes do not.
    return node._metadata.object_type in (None, dict)


def _missing_option(exc: HydraException) -> str | None:
    """One line for a group option that does not exist (``task=foo``)."""
    text = str(exc)
    m = re.search(r"Could not find '([^']+)/([^']+)'", text)
    if not m:
        return None
    group, option = m.group(1), m.group(2)
    opts = re.search(r"Available options in '[^']+':\n((?:\t.*\n?)+)", text)
    names = [o.strip() for o in opts.group(1).splitlines()] if opts else []
    names = [n for n in names if n and n != "schema"]
    key = group.replace("/", ".")
    return f"{key}: no option {option!r} (choose from {', '.join(names)})"


def _one_line(exc: BaseException, argv: list[str] | None = None) -> str:
    """One line for an error of Hydra, OmegaConf or YAML: the key, or the file and line, first.

    ``argv``: the overrides given (the command line's arguments by default), where a parse error is looked for.
    """
    import yaml
    from hydra.errors import OverrideParseException

    if isinstance(exc, HydraException):
        missing = _missing_option(exc)
        if missing:
            return missing
    chain = [exc]
    while len(chain) < 8 and (chain[-1].__cause__ or chain[-1].__context__) is not None:
        chain.append(chain[-1].__cause__ or chain[-1].__context__)
    marked = next((e for e in chain if isinstance(e, yaml.MarkedYAMLError)), None)
    if marked is not None:
        # A config file that is not valid YAML: its path and line.
        mark = marked.problem_mark or marked.context_mark
        where = f"{mark.name}: line {mark.line + 1}: " if mark is not None else ""
        context = f" ({marked.context} at line {marked.context_mark.line + 1})" if marked.context and marked.context_mark else ""
        return f"{where}invalid YAML: {marked.problem or marked.context}{context}"
    inner = next((e for e in chain if isinstance(e, OmegaConfBaseException) and getattr(e, "full_key", None)), None)
    if inner is not None:
        text, key = str(exc), None
        # "Error merging override +a.b.c.d=v": OmegaConf may name only a part (c) of the key.
        m = re.match(r"Error merging override [+~]*([^=\s]+)=", text)
        if m:
            parts, tail = m.group(1).split("."), str(inner.full_key).split(".")
            ends = [i + len(tail) for i in range(len(parts) - len(tail) + 1) if parts[i : i + len(tail)] == tail]
            key = ".".join(parts[: ends[-1]]) if ends else None
        line = str(_as_config_error(inner, key))
        # "In 'experiment/bad': ... raised while composing config": the file it came from.
        m = re.match(r"In '([^']+)':", text)
        if m:
            option = m.group(1)
            hint = "; does the file lack '# @package _global_'?" if str(inner.full_key) == option.split("/")[0] else ""
            line += f" (in {option}.yaml{hint})"
        return line
    if isinstance(exc, OmegaConfBaseException):
        return str(_as_config_error(exc))
    parts = [p.strip() for p in str(exc).splitlines() if p.strip()]
    if isinstance(exc, OverrideParseException) and parts:
        # An override that does not parse, by its key: "Error parsing override 'k=v'", or the command
        # line's argument that holds the input the parser stopped at.
        m = re.match(r"Error parsing override '(.+)'$", parts[0])
        detail = parts[1] if m and len(parts) > 1 else parts[0]
        at = re.search(r"at input '(.+)'", parts[0])
        given = sys.argv[1:] if argv is None else argv
        arg = m.group(1) if m else next((a for a in given if at.group(1) in a), None) if at else None
        if arg and "=" in arg:
            return f"{arg.split('=', 1)[0].lstrip('+~')}: cannot parse {arg!r}: {detail}"
    return "; ".join(parts) or type(exc).__name__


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
"""


def help_text() -> str:
    """``mvsim --help``: the groups and their options (not the schemas they build on), the experiments, the keys."""
    from importlib import resources

    from mvsim.api import experiments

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
        with interrupt.handled():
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
