"""A run directory as the API sees it (:class:`Run`): its status, metrics, typed config, state and frames."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np
import pandas as pd

from mvsim.data import runs as runs_api
from mvsim.data.recorder import image_file, read_frames, read_state, state_file
from mvsim.runner.configure import build_config
from mvsim.schema import ConfigError, fields


@dataclass
class Run:
    """One run directory as the API sees it.

    Attributes
    ----------
    path : Path
        The run directory.
    status : str
        completed, failed, rejected, interrupted, error, lost, incomplete,
        broken or missing (see :mod:`mvsim.data.runs`).
    reason : str or None
        Why a run is not completed.
    metrics : dict or None
        ``metrics.json``: named metrics per stage, SI units or as their names say.
    config : mvsim.schema.Config or None
        The typed config the run ran with.
    overrides : list of str
        The command-line overrides it was started with.
    """

    path: Path
    status: str
    reason: str | None = None
    metrics: dict | None = None
    config: Any = None
    overrides: list[str] = field(default_factory=list)

    @property
    def completed(self) -> bool:
        """The run finished and its task completed (every stage, for an episode)."""
        return self.status == "completed"

    def to_pandas(self, units: bool = True) -> pd.DataFrame:
        """The recorded state, one row per control period and one column per field.

        With ``units``, the columns are named ``field [unit]`` (``true.jaw_gap [m]``);
        :mod:`mvsim.schema.fields` describes each. Empty for a run without ``state.mcap``.
        """
        path = state_file(self.path)
        if path is None:
            return pd.DataFrame()
        df = read_state(path)
        return df.rename(columns=fields.with_unit) if units else df

    def frames(self) -> Iterator[tuple[float, np.ndarray]]:
        """Yield (t in s, mono8 image) for every recorded frame (none without ``images.mcap``)."""
        path = image_file(self.path)
        if path is None:
            return
        for t, _, image in read_frames(path):
            yield t, image


    def recording(self):
        """The frames with the state beside each (:class:`mvsim.data.playback.Recording`): frame N, or all in order."""
        from mvsim.data.playback import Recording

        return Recording(self.path)

    @property
    def calibration(self):
        """The run's ``calibration.json`` (:class:`mvsim.vision.vbfm.Calibration`), or None."""
        from mvsim.vision import vbfm

        path = self.path / "calibration.json"
        return vbfm.load(path) if path.is_file() else None


def load(run_dir: str | Path) -> Run:
    """The run in ``run_dir`` (never raises for a broken or partial run: see ``status``)."""
    info = runs_api.inspect(Path(run_dir))
    return _from_info(info)


def _from_info(info: runs_api.RunInfo) -> Run:
    config = None
    if info.cfg is not None:
        try:
            config = build_config(info.cfg)
        except ConfigError:
            config = None  # a rejected run: its reason says why
    return Run(info.path, info.status, info.reason, info.metrics, config, list(info.overrides))


def find(dirs: Sequence[str | Path]) -> list[Run]:
    """Every run at or below ``dirs`` (and every planned one that is missing)."""
    return [_from_info(i) for i in runs_api.find([Path(d) for d in dirs])]
