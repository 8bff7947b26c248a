"""Submitit launchers (local processes, SLURM) that account for every job of a sweep.

hydra-submitit-launcher submits a sweep as a job array and then collects it
with ``[j.results()[0] for j in jobs]``: a job that ended without a result
(killed, cancelled, failed, timed out) raises a multi-line
``UncompletedJobError`` out of the sweep, the jobs after it are never
collected, and a job whose scheduler state stays ``UNKNOWN`` (a cancelled
pending array task) is waited for forever.

:class:`LocalLauncher` and :class:`SlurmLauncher` submit the same way and then
:func:`collect` every job. A job that ends without a result is one line on
stderr (``mvsim: job 7 (1234_7) FAILED: <reason>``), is recorded as ``lost``
in its run directory's status.json (:func:`mvsim.data.rundir.mark_lost`, which
keeps a final status the job wrote itself) and comes back as a
:class:`FailedJob`, which the sweeper can read without raising, so that the
sweep goes on collecting and ends with mvsim's per-job report and summary. A
job whose state stays ``UNKNOWN`` (or cannot be read) for ``lost_after``
seconds, and whose run directory does not show it running, is reported and
recorded the same way (``LOST``) and no longer waited for.

:func:`register_configs` makes ``hydra/launcher=submitit_local`` and
``hydra/launcher=submitit_slurm`` select these classes: the plugin's own
config dataclasses plus ``lost_after``, stored under the plugin's names.
Hydra instantiates a launcher only from a class of the ``hydra_plugins``
namespace package, so the configs name the subclasses of the same names in
:data:`PLUGIN_MODULE`, a module that does nothing else.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, filter_overrides
from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf, LocalQueueConf, SlurmQueueConf
from hydra_plugins.hydra_submitit_launcher.submitit_launcher import BaseSubmititLauncher
from omegaconf import OmegaConf

from mvsim.runner.collect import _last_line, collect, map_array, run_dirs
from mvsim.runner.design import DesignSweeperConf

log = logging.getLogger(__name__)


# Hydra instantiates a launcher only from a class of the hydra_plugins namespace package:
# this module there subclasses LocalLauncher and SlurmLauncher under the same names.
PLUGIN_MODULE = "hydra_plugins.mvsim_launchers"




# -- configs -------------------------------------------------------------------------------------
@dataclass
class LocalConf(LocalQueueConf):
    """``hydra/launcher=submitit_local``: the plugin's fields and defaults, mvsim's launcher."""

    _target_: str = f"{PLUGIN_MODULE}.LocalLauncher"
    # s a job's state may stay unknown (or unreadable) before it counts as lost
    lost_after: float = 60.0


@dataclass
class SlurmConf(SlurmQueueConf):
    """``hydra/launcher=submitit_slurm``: the plugin's fields and defaults, mvsim's launcher."""

    _target_: str = f"{PLUGIN_MODULE}.SlurmLauncher"
    lost_after: float = 600.0
    # A sweep stopped (Ctrl-C, SIGTERM) cancels the jobs it submitted (scancel); true: they go on,
    # and the sweep says which are still queued or running and how to cancel them.
    keep_jobs: bool = False


def register_configs() -> None:
    """Store :class:`LocalConf` and :class:`SlurmConf` under the plugin's option names; register the launchers.

    Hydra's plugin scan (re)runs the plugin's config module, which stores its
    own dataclasses under the same names; the scan runs once per process, so
    it is done here first. (A YAML file of the same name in mvsim's config
    module does not replace them: Hydra validates it against the stored
    dataclass of that name, with a deprecation warning, and rejects
    ``lost_after``.) The scan does not see :data:`PLUGIN_MODULE` in an
    editable install (setuptools' import hook lists no modules to
    ``pkgutil``), so its classes are registered here by name.
    """
    import importlib

    from hydra.core.config_store import ConfigStore
    from hydra.core.plugins import Plugins

    plugins = Plugins.instance()
    module = importlib.import_module(PLUGIN_MODULE)
    plugins.register(module.LocalLauncher)
    plugins.register(module.SlurmLauncher)
    plugins.register(module.DesignSweeper)
    cs = ConfigStore.instance()
    cs.store(group="hydra/sweeper", name="design", node=DesignSweeperConf, provider="mvsim")
    cs.store(group="hydra/launcher", name="submitit_local", node=LocalConf, provider="mvsim")
    cs.store(group="hydra/launcher", name="submitit_slurm", node=SlurmConf, provider="mvsim")


class _CollectingLauncher(BaseSubmititLauncher):
    LOST_AFTER = 600.0
    RESULT_GRACE = 15.0  # s a finished job's result file may take to show on a shared file system

    def __init__(self, lost_after: float | None = None, **params: Any) -> None:
        self.lost_after = float(self.LOST_AFTER if lost_after is None else lost_after)
        super().__init__(**params)

    def _executor(self) -> Any:
        import submitit

        params = dict(self.params)
        folder = params.pop("submitit_folder")
        init = {f"{self._EXECUTOR}_max_num_timeout": params.pop("max_num_timeout")} if "max_num_timeout" in params else {}
        executor = submitit.AutoExecutor(cluster=self._EXECUTOR, folder=folder, **init)
        # BaseQueueConf's fields are submitit's generic parameters, the others the executor's own
        generic = set(OmegaConf.structured(BaseQueueConf).keys())
        executor.update_parameters(**{k if k in generic else f"{self._EXECUTOR}_{k}": v for k, v in params.items()})
        return executor

    def _controller_log(self) -> Path | None:
        return None

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        """Submit the batch as a job array, as the plugin does, then :func:`collect` every job."""
        assert self.config is not None
        assert len(job_overrides) > 0
        executor = self._executor()
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        log.info(f"Submitit '{self._EXECUTOR}' sweep output dir : {sweep_dir}")
        sweep_dir.mkdir(parents=True, exist_ok=True)
        if "mode" in self.config.hydra.sweep:
            os.chmod(sweep_dir, mode=int(str(self.config.hydra.sweep.mode), 8))
        nums = [initial_job_idx + i for i in range(len(job_overrides))]
        for num, overrides in zip(nums, job_overrides):
            log.info(f"\t#{num} : {' '.join(filter_overrides(overrides))}")
        n = len(nums)
        jobs = map_array(
            executor, self, [list(o) for o in job_overrides], ["hydra.sweep.dir"] * n, nums,
            [f"job_id_for_{num}" for num in nums], [Singleton.get_state()] * n, controller_log=self._controller_log(),
        )
        try:
            return collect(jobs, nums, job_overrides, run_dirs(self.config, nums), self.lost_after, self.RESULT_GRACE)
        except BaseException:
            self._abandon(jobs)
            raise

    def _abandon(self, jobs: Sequence[Any]) -> None:
        """The sweep stops collecting (a signal): what becomes of the jobs it submitted."""


class LocalLauncher(_CollectingLauncher):
    """``hydra/launcher=submitit_local``: each job a local process, every job collected."""

    _EXECUTOR = "local"
    LOST_AFTER = 60.0
    RESULT_GRACE = 2.0  # a local job writes its result file before its process ends

    def _controller_log(self) -> Path | None:
        from submitit.core.utils import JobPaths

        return JobPaths.get_first_id_independent_folder(self.params["submitit_folder"]) / "controllers.log"

    def _abandon(self, jobs: Sequence[Any]) -> None:
        # Nobody collects the jobs any more: stop them (each run records "interrupted").
        for job in jobs:
            with contextlib.suppress(Exception):
                if not job.done():
                    job.cancel(check=False)


class _SaidOnce(logging.Filter):
    """submitit warns at every status query that SLURM's accounting (sacct) failed: once is enough."""

    def __init__(self) -> None:
        super().__init__()
        self.said = False

    def filter(self, record: logging.LogRecord) -> bool:
        if "Bypassing sacct error" not in record.getMessage():
            return True
        if self.said:
            return False
        self.said = True
        record.msg, record.args = record.getMessage() + " (said once for the sweep: without accounting, states come from squeue)", ()
        return True


class SlurmLauncher(_CollectingLauncher):
    """``hydra/launcher=submitit_slurm``: a SLURM job array, every job collected.

    A sweep stopped by a signal cancels the jobs it submitted (``scancel``
    through submitit) and says so; with ``keep_jobs=true`` they go on and the
    sweep names them and the command that cancels them.
    """

    _EXECUTOR = "slurm"
    LOST_AFTER = 600.0

    def __init__(self, lost_after: float | None = None, keep_jobs: bool = False, **params: Any) -> None:
        self.keep_jobs = bool(keep_jobs)
        super().__init__(lost_after=lost_after, **params)

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        once = _SaidOnce()
        submitit_log = logging.getLogger("submitit")
        submitit_log.addFilter(once)
        try:
            return super().launch(job_overrides, initial_job_idx)
        finally:
            submitit_log.removeFilter(once)

    def _abandon(self, jobs: Sequence[Any]) -> None:
        def unfinished(job: Any) -> bool:
            try:
                return not job.done()
            except Exception:  # noqa: BLE001 - a job whose state cannot be read may still be there
                return True

        left = [j for j in jobs if unfinished(j)]
        ids = [str(getattr(j, "job_id", "?")) for j in left]
        if not left:
            return
        if self.keep_jobs:
            print(f"mvsim: {len(left)} SLURM jobs go on (keep_jobs=true): {' '.join(ids)}; cancel them with: scancel {' '.join(ids)}", file=sys.stderr, flush=True)
            return
        cancelled, failed = [], []
        for job, job_id in zip(left, ids):
            try:
                job.cancel(check=True)
                cancelled.append(job_id)
            except Exception as exc:  # noqa: BLE001 - said, with what to do
                failed.append(f"{job_id} ({_last_line(str(exc)) or type(exc).__name__})")
        if cancelled:
            print(f"mvsim: cancelled {len(cancelled)} SLURM jobs of the sweep: {' '.join(cancelled)}", file=sys.stderr, flush=True)
        if failed:
            print(f"mvsim: could not cancel {', '.join(failed)}: scancel them", file=sys.stderr, flush=True)
