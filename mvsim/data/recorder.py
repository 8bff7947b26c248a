"""Recording to MCAP, and reading it back, complete or not.

A run writes two files, so that reading the scalar state never touches image
chunks: ``images.mcap`` (``/camera/image``, ``foxglove.RawImage`` mono8, and
``/camera/calibration``, ``foxglove.CameraCalibration`` of each frame's camera) and
``state.mcap`` (``/state``, one JSON message a control period on the named
schema ``mvsim.State``, plus metadata records). While the run goes on they are
``state.mcap.part`` and ``images.mcap.part``, flushed to disk at least every
``FLUSH_INTERVAL`` s of simulated time, so a run killed at any point leaves
all but its last second; they get their names only when the run has ended.
The readers accept a partial file and say how far it goes.

A noisy frame does not compress (1 MB a 1000 x 1000 frame, 150 MB a run): it
is stored as what it is made of instead, ``/camera/radiance`` (the drawn image
before exposure, ``foxglove.RawImage`` 32FC1, ~70 kB compressed) after
``/camera/exposure`` (JSON ``mvsim.Exposure``: the light, the sensor, the noise
bank's seed and the frame's draws from it, :mod:`mvsim.imaging.sensor`), and
:func:`read_frames` exposes it again to the very same bytes.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pandas as pd
from foxglove.messages import CameraCalibration, RawImage, Timestamp
from mcap.exceptions import McapError
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from zstandard import ZstdError

from mvsim.data.interrupt import critical
from mvsim.imaging.sensor import Exposure, FrameSource
from mvsim.schema.fields import state_schema

log = logging.getLogger("mvsim")

FLUSH_INTERVAL = 1.0  # s of simulated time between flushes to disk
PART = ".part"
STATE_TOPIC = "/state"
IMAGE_TOPIC = "/camera/image"
CALIBRATION_TOPIC = "/camera/calibration"  # foxglove.CameraCalibration of each recorded frame's camera
RADIANCE_TOPIC = "/camera/radiance"  # a noisy frame before exposure, foxglove.RawImage 32FC1
EXPOSURE_TOPIC = "/camera/exposure"  # how that radiance is exposed to the frame, JSON mvsim.Exposure
# The state messages' schema, every field with its unit (mvsim/schema/fields.py).
STATE_SCHEMA = state_schema()
EXPOSURE_SCHEMA = {
    "type": "object",
    "description": "How a recorded radiance (/camera/radiance) is exposed to its mono8 frame: mvsim.imaging.sensor.Exposure",
    "properties": {
        "exposure": {
            "type": "object",
            "properties": {
                "resolution": {"type": "array", "items": {"type": "integer"}, "description": "[w, h], px"},
                "noise_std": {"type": "number", "description": "Gaussian noise, grey levels"},
                "sensor": {"type": ["object", "null"], "description": "mvsim.schema.SensorConfig of a photon sensor"},
                "illumination": {"type": ["object", "null"], "description": "mvsim.schema.IlluminationConfig"},
                "bank_seed": {"type": "integer", "description": "seed of the noise bank"},
                "numpy": {"type": "string", "description": "the NumPy that drew it"},
            },
        },
        "draws": {"type": "array", "items": {"type": "array", "items": {"type": "integer"}}, "description": "[offset into the bank, sign] per noise term"},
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

    def frame(self, t: float, frame: np.ndarray, intrinsics: np.ndarray | None = None, source: FrameSource | None = None) -> None:
        pass

    def state(self, record: dict[str, Any]) -> None:
        self.records.append(record)


class _McapFile:
    """One MCAP file written as ``NAME.part`` and renamed to ``NAME`` when complete.

    An I/O error while writing is raised again naming the file.
    """

    def __init__(self, path: Path, compression: CompressionType, crcs: bool):
        self.path = Path(path)
        self.part = self.path.with_name(self.path.name + PART)
        self.part.unlink(missing_ok=True)
        self._stream = open(self.part, "wb")
        self.writer = Writer(self._stream, compression=compression, enable_crcs=crcs)
        self.writer.start(profile="", library="mvsim")
        self.open = True

    def finish(self, rename: bool) -> None:
        """Write the summary and close; give the file its name only if ``rename``."""
        if not self.open:
            return
        self.open = False
        try:
            self.writer.finish()
        finally:
            self._stream.close()
        if rename:
            os.replace(self.part, self.path)


@contextlib.contextmanager
def _naming(path: Path) -> Iterator[None]:
    """Re-raise an OSError without a file name as one naming ``path``."""
    try:
        yield
    except OSError as exc:
        if exc.filename is not None:
            raise
        raise OSError(exc.errno, exc.strerror, str(path)) from exc


class Recorder(Memory):
    """Writes a run's frames and state; keeps the state in memory for the metrics.

    Use as a context manager: a block left without :meth:`close` (an exception,
    an interrupt) leaves the ``.part`` files, closed where the disk allows.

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
        self.last_t: float | None = None
        self._frames = 0
        self._flushed_t = 0.0
        self._state = _McapFile(self.run_dir / "state.mcap", CompressionType.ZSTD, crcs=True)
        schema = self._state.writer.register_schema("mvsim.State", "jsonschema", json.dumps(STATE_SCHEMA).encode())
        self._state_channel = self._state.writer.register_channel(STATE_TOPIC, "json", schema)
        # Frames go through LZ4, three times faster than zstd here at about twice the size, and
        # without chunk CRCs (a third of the remaining cost).
        self._images = _McapFile(self.run_dir / "images.mcap", CompressionType.LZ4, crcs=False) if every else None
        if self._images is not None:
            s = RawImage.get_schema()
            image_schema = self._images.writer.register_schema(s.name, s.encoding, s.data)
            self._image_channel = self._images.writer.register_channel(IMAGE_TOPIC, "protobuf", image_schema)
            c = CameraCalibration.get_schema()
            self._calibration_channel = self._images.writer.register_channel(CALIBRATION_TOPIC, "protobuf", self._images.writer.register_schema(c.name, c.encoding, c.data))
            self._image_schema = image_schema
            self._source_channels: tuple[int, int] | None = None  # radiance, exposure: registered with the first noisy frame
            self._exposure_json: tuple[Exposure, str] | None = None  # the last source's exposure, serialised
        self._files = [f for f in (self._state, self._images) if f is not None]

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, *exc) -> None:
        self.abandon()

    def frame(self, t: float, frame: np.ndarray, intrinsics: np.ndarray | None = None, source: FrameSource | None = None) -> None:
        """Log a mono8 frame taken at ``t`` (s), if the policy keeps it, with its camera's 3x3 intrinsic matrix (px).

        A frame with a ``source`` (noisy) is logged as that source.
        """
        k = self._frames
        self._frames += 1
        if not self.every or k % self.every:
            return
        ns = _ns(t)
        h, w = frame.shape
        stamp = Timestamp(ns // 10**9, ns % 10**9)
        with critical(), _naming(self._images.part):
            if source is None:
                msg = RawImage(timestamp=stamp, frame_id="camera", width=w, height=h, encoding="mono8", step=w, data=frame.tobytes())
                self._images.writer.add_message(self._image_channel, log_time=ns, data=msg.encode(), publish_time=ns, sequence=k)
            else:
                self._write_source(ns, stamp, k, source)
            if intrinsics is not None:
                K = [float(x) for x in np.asarray(intrinsics, dtype=float).ravel()]
                P = [K[0], K[1], K[2], 0.0, K[3], K[4], K[5], 0.0, K[6], K[7], K[8], 0.0]
                cal = CameraCalibration(timestamp=stamp, frame_id="camera", width=w, height=h, distortion_model="plumb_bob", D=[0.0] * 5, K=K,
                                        R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], P=P)
                self._images.writer.add_message(self._calibration_channel, log_time=ns, data=cal.encode(), publish_time=ns, sequence=k)

    def _write_source(self, ns: int, stamp: Timestamp, k: int, source: FrameSource) -> None:
        """A noisy frame as its radiance and exposure (see the module's docstring)."""
        writer = self._images.writer
        if self._source_channels is None:
            exposure_schema = writer.register_schema("mvsim.Exposure", "jsonschema", json.dumps(EXPOSURE_SCHEMA).encode())
            self._source_channels = (writer.register_channel(RADIANCE_TOPIC, "protobuf", self._image_schema), writer.register_channel(EXPOSURE_TOPIC, "json", exposure_schema))
        radiance_channel, exposure_channel = self._source_channels
        if self._exposure_json is None or self._exposure_json[0] is not source.exposure:
            self._exposure_json = (source.exposure, json.dumps(source.exposure.to_json()))
        exposure = '{"exposure": %s, "draws": %s}' % (self._exposure_json[1], json.dumps([list(d) for d in source.draws]))
        writer.add_message(exposure_channel, log_time=ns, data=exposure.encode(), publish_time=ns, sequence=k)
        h, w = source.radiance.shape
        data = np.ascontiguousarray(source.radiance, dtype="<f4").tobytes()
        msg = RawImage(timestamp=stamp, frame_id="camera", width=w, height=h, encoding="32FC1", step=4 * w, data=data)
        writer.add_message(radiance_channel, log_time=ns, data=msg.encode(), publish_time=ns, sequence=k)

    def state(self, record: dict[str, Any]) -> None:
        """Log one period's state (JSON-serialisable, SI)."""
        self.records.append(record)
        t = record["t"]
        ns = _ns(t)
        with critical():
            with _naming(self._state.part):
                self._state.writer.add_message(self._state_channel, log_time=ns, data=json.dumps(record, allow_nan=True).encode(), publish_time=ns)
            self.last_t = t
            if t - self._flushed_t >= FLUSH_INTERVAL:
                for f in self._files:
                    with _naming(f.part):
                        f.writer.flush()
                self._flushed_t = t

    def close(self, metadata: dict[str, dict[str, str]]) -> None:
        """Write the metadata records, close both files and give them their names."""
        with critical():
            for name, values in metadata.items():
                self._state.writer.add_metadata(name, values)
            for f in self._files:
                with _naming(f.part):
                    f.finish(rename=True)

    def abandon(self) -> None:
        """Close what is still open and keep it as ``.part``: the run did not finish."""
        with critical():
            for f in self._files:
                if f.open:
                    try:
                        f.finish(rename=False)
                    except OSError:
                        # A full or failing disk: what was flushed stays readable as a partial file.
                        f.open = False


def to_frame(records: list[dict[str, Any]]) -> pd.DataFrame:
    """Recorded state as a flat DataFrame (columns like ``true.contact_force``)."""
    return pd.json_normalize(records)


# Errors of a truncated or corrupt MCAP file; reading stops there and keeps what came before.
# What a damaged file raises in the readers: mcap's own errors, a chunk that does not decompress (zstd, lz4), bad bytes.
READ_ERRORS = (McapError, ZstdError, struct.error, ValueError, EOFError, RuntimeError, KeyError, IndexError, MemoryError)


@dataclass
class Scan:
    """What an MCAP file holds, complete or not.

    ``complete`` is true once the footer was read; ``problem`` says where a
    truncated or corrupt file stopped being readable.
    """

    path: Path
    complete: bool = False
    problem: str | None = None
    messages: int = 0
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)

    def iter(self, topic: str) -> Iterator[tuple[Message, Schema | None]]:
        """Yield (message, schema) of ``topic`` in file order, up to the first unreadable byte."""
        for message, schema, _ in self.iter_topics((topic,)):
            yield message, schema

    def iter_topics(self, topics: tuple[str, ...]) -> Iterator[tuple[Message, Schema | None, str]]:
        """Yield (message, schema, topic) of any of ``topics`` in file order, up to the first unreadable byte."""
        channels: dict[int, Channel] = {}
        schemas: dict[int, Schema] = {}
        self.complete, self.problem, self.messages = False, None, 0
        try:
            with open(self.path, "rb") as f:
                for rec in StreamReader(f, record_size_limit=1 << 30).records:
                    if isinstance(rec, Message):
                        ch = channels.get(rec.channel_id)
                        if ch is not None and ch.topic in topics:
                            self.messages += 1
                            yield rec, schemas.get(ch.schema_id), ch.topic
                    elif isinstance(rec, Schema):
                        schemas[rec.id] = rec
                    elif isinstance(rec, Channel):
                        channels[rec.id] = rec
                    elif isinstance(rec, Metadata):
                        self.metadata[rec.name] = dict(rec.metadata)
                    elif isinstance(rec, Footer):
                        self.complete = True
        except OSError as exc:
            self.problem = f"{self.path.name}: unreadable ({exc.strerror or type(exc).__name__})"
        except READ_ERRORS as exc:
            self.problem = f"{self.path.name}: unreadable after {self.messages} messages ({type(exc).__name__})"
        if self.problem is None and not self.complete:
            self.problem = f"{self.path.name}: ends after {self.messages} messages without its summary"


def state_file(run_dir: Path) -> Path | None:
    """``state.mcap``, else the ``state.mcap.part`` of an unfinished run, else None."""
    for name in ("state.mcap", "state.mcap" + PART):
        if (Path(run_dir) / name).is_file():
            return Path(run_dir) / name
    return None


def image_file(run_dir: Path) -> Path | None:
    for name in ("images.mcap", "images.mcap" + PART):
        if (Path(run_dir) / name).is_file():
            return Path(run_dir) / name
    return None


def scan_state(path: Path) -> tuple[pd.DataFrame, Scan]:
    """The ``/state`` messages of a state file as a flat DataFrame, and what the scan found."""
    scan = Scan(Path(path))
    rows = []
    for message, _ in scan.iter(STATE_TOPIC):
        try:
            rows.append(json.loads(message.data))
        except ValueError:
            scan.problem = f"{scan.path.name}: message {scan.messages} is not JSON"
            break
    return to_frame(rows), scan


def read_state(path: Path) -> pd.DataFrame:
    """The ``/state`` messages of a ``state.mcap`` (or what a partial one holds) as a flat DataFrame."""
    return scan_state(path)[0]


def read_metadata(path: Path) -> dict[str, dict[str, str]]:
    """The metadata records of an MCAP file."""
    scan = Scan(Path(path))
    for _ in scan.iter(STATE_TOPIC):
        pass
    return scan.metadata


def read_frames(path: Path, indices: list[int] | None = None, scan: Scan | None = None):
    """Yield (log time s, index, mono8 frame) from an ``images.mcap`` (or a partial one).

    A frame stored as its radiance is exposed again (see the module's docstring).
    """
    from mcap_protobuf.decoder import DecoderFactory

    scan = scan or Scan(Path(path))
    factory = DecoderFactory()
    wanted = None if indices is None else set(indices)
    exposures: dict[str, Exposure] = {}  # one noise bank per exposure, built once
    draw = None  # the exposure message that precedes each radiance
    i = -1
    for message, schema, topic in scan.iter_topics((IMAGE_TOPIC, RADIANCE_TOPIC, EXPOSURE_TOPIC)):
        if topic == EXPOSURE_TOPIC:
            draw = message.data
            continue
        i += 1
        if wanted is not None and i not in wanted:
            continue
        img = factory.decoder_for("protobuf", schema)(message.data)
        if topic == IMAGE_TOPIC:
            frame = np.frombuffer(img.data, dtype=np.uint8).reshape(img.height, img.step)[:, : img.width]
        else:
            d = json.loads(draw)
            key = json.dumps(d["exposure"], sort_keys=True)
            if key not in exposures:
                exposures[key] = Exposure.from_json(d["exposure"])
                if d["exposure"].get("numpy") != np.__version__:
                    log.warning(f"{Path(path).name}: recorded with NumPy {d['exposure'].get('numpy')}, read with {np.__version__}: "
                                "the noisy frames are re-created from a noise bank this NumPy may draw differently")
            radiance = np.frombuffer(img.data, dtype="<f4").reshape(img.height, img.step // 4)[:, : img.width]
            frame = exposures[key].expose(radiance, [tuple(x) for x in d["draws"]])
        yield message.log_time / 1e9, i, frame
        if wanted is not None and i >= max(wanted):
            return
    scan.messages = i + 1  # frames: not counting their exposure messages
