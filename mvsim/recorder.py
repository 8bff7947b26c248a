"""Recording to MCAP with foxglove-sdk, and reading it back.

A run writes two files, so that reading the scalar state never touches image
chunks: ``images.mcap`` (``/camera/image``, ``foxglove.RawImage`` mono8) and
``state.mcap`` (``/state``, one JSON message a control period on the named
schema ``mvsim.State``, plus metadata records). Both are written under a
temporary name and renamed when closed: a file is complete or absent.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
import pandas as pd
from foxglove.channels import RawImageChannel
from foxglove.mcap import MCAPCompression, MCAPWriteOptions
from foxglove.messages import RawImage, Timestamp

STATE_TOPIC = "/state"
IMAGE_TOPIC = "/camera/image"
STATE_SCHEMA = {
    "title": "mvsim.State",
    "description": "One control period of an mvsim run, SI units: time, stage, measured and true values, commands, controller components.",
    "type": "object",
    "properties": {
        "t": {"type": "number", "description": "simulated time, s"},
        "stage": {"type": "string"},
        "measured": {"type": "object"},
        "true": {"type": "object"},
        "command": {"type": "object"},
        "controller": {"type": "object"},
        "camera": {"type": "object"},
    },
}


def image_policy(spec: str) -> int:
    """Record every n-th frame: 'all' -> 1, 'none' -> 0, 'n' -> n."""
    if spec == "all":
        return 1
    if spec == "none":
        return 0
    if spec.isdigit() and int(spec) > 0:
        return int(spec)
    raise ValueError(spec)


def _ns(t: float) -> int:
    return int(round(t * 1e9))


class Memory:
    """Keeps a run's state in memory only (runs whose files nobody reads)."""

    def __init__(self) -> None:
        self.records: list[dict[str, Any]] = []

    def frame(self, t: float, frame: np.ndarray) -> None:
        pass

    def state(self, record: dict[str, Any]) -> None:
        self.records.append(record)


class Recorder(Memory):
    """Writes a run's frames and state; keeps the state in memory for the metrics.

    Parameters
    ----------
    run_dir : Path
        Where ``state.mcap`` and ``images.mcap`` go.
    every : int
        Record every n-th frame (0: no images file).
    """

    def __init__(self, run_dir: Path, every: int):
        super().__init__()
        self.run_dir = Path(run_dir)
        self.every = every
        self._frames = 0
        self._ctx = foxglove.Context()
        options = MCAPWriteOptions(compression=MCAPCompression.Zstd, compression_level=1)
        # Frames go through LZ4, three times faster than zstd here at about twice the size, and
        # without chunk CRCs (a third of the remaining cost): the file is renamed only once complete.
        image_options = MCAPWriteOptions(compression=MCAPCompression.Lz4, calculate_chunk_crcs=False, calculate_data_section_crc=False)
        self._tmp = {name: self.run_dir / f".{name}.tmp" for name in ("state.mcap", "images.mcap") if name == "state.mcap" or every}
        for tmp in self._tmp.values():
            tmp.unlink(missing_ok=True)
        self._state_writer = foxglove.open_mcap(self._tmp["state.mcap"], context=self._ctx, writer_options=options, channel_filter=lambda ch: ch.topic != IMAGE_TOPIC)
        self._image_writer = (
            foxglove.open_mcap(self._tmp["images.mcap"], context=self._ctx, writer_options=image_options, channel_filter=lambda ch: ch.topic == IMAGE_TOPIC) if every else None
        )
        schema = foxglove.Schema(name="mvsim.State", encoding="jsonschema", data=json.dumps(STATE_SCHEMA).encode())
        self._state = foxglove.Channel(STATE_TOPIC, schema=schema, message_encoding="json", context=self._ctx)
        self._image = RawImageChannel(IMAGE_TOPIC, context=self._ctx) if every else None

    def frame(self, t: float, frame: np.ndarray) -> None:
        """Log a mono8 frame taken at ``t`` (s), if the policy keeps it."""
        k = self._frames
        self._frames += 1
        if not self.every or k % self.every:
            return
        ns = _ns(t)
        h, w = frame.shape
        msg = RawImage(timestamp=Timestamp(ns // 10**9, ns % 10**9), frame_id="camera", width=w, height=h, encoding="mono8", step=w, data=frame.tobytes())
        self._image.log(msg, log_time=ns)

    def state(self, record: dict[str, Any]) -> None:
        """Log one period's state (JSON-serialisable, SI)."""
        self.records.append(record)
        self._state.log(json.dumps(record, allow_nan=True).encode(), log_time=_ns(record["t"]))

    def close(self, metadata: dict[str, dict[str, str]]) -> None:
        """Write the metadata records, close both files and give them their names."""
        for name, values in metadata.items():
            self._state_writer.write_metadata(name, values)
        self._state_writer.close()
        if self._image_writer is not None:
            self._image_writer.close()
        for name, tmp in self._tmp.items():
            os.replace(tmp, self.run_dir / name)

    def abort(self) -> None:
        """Close and delete the unfinished files."""
        self._state_writer.close()
        if self._image_writer is not None:
            self._image_writer.close()
        for tmp in self._tmp.values():
            tmp.unlink(missing_ok=True)


def to_frame(records: list[dict[str, Any]]) -> pd.DataFrame:
    """Recorded state as a flat DataFrame (columns like ``true.force``)."""
    return pd.json_normalize(records)


def read_state(path: Path) -> pd.DataFrame:
    """The ``/state`` messages of a ``state.mcap`` as a flat DataFrame."""
    from mcap.reader import make_reader

    rows = []
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=[STATE_TOPIC]):
            rows.append(json.loads(message.data))
    return to_frame(rows)


def read_metadata(path: Path) -> dict[str, dict[str, str]]:
    """The metadata records of an MCAP file."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}


def read_frames(path: Path, indices: list[int] | None = None):
    """Yield (log time s, index, mono8 frame) from an ``images.mcap``."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    wanted = None if indices is None else set(indices)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for i, (_, _, message, img) in enumerate(reader.iter_decoded_messages(topics=[IMAGE_TOPIC])):
            if wanted is not None and i not in wanted:
                continue
            frame = np.frombuffer(img.data, dtype=np.uint8).reshape(img.height, img.step)[:, : img.width]
            yield message.log_time / 1e9, i, frame
            if wanted is not None and i >= max(wanted):
                return
