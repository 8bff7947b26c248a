"""``mvsim-playback``: single-frame check and continuous play of a recorded run (paper Sec. 4).

    mvsim-playback RUN_DIR --frame N [--out frame.png] [--overlay]
    mvsim-playback RUN_DIR --video [out.mp4|out.webm|out.gif] [--speed 2] [--overlay]

Reads only the run's files: ``images.mcap`` for the frames and ``state.mcap``
for the stage, the measured and true values written beside each frame, and,
with ``--overlay``, what the vision measured drawn on it (the tip region, the
jaws' inner faces, the object's ends, the tips and the object's centre). A
scale bar comes from the camera's recorded resolution. Videos are H.264 MP4 or
VP9 WebM (both play in browsers; the encoder is the ffmpeg that the
imageio-ffmpeg wheel ships) or GIF. Outputs go next to the run unless a path
is given. A run that did not finish is played from its ``.part`` files, as far
as they go.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Iterator

import cv2
import numpy as np

from mvsim.data.recorder import IMAGE_TOPIC, RADIANCE_TOPIC, Scan, image_file, read_frames, read_state, state_file
from mvsim.data.runio import write_bytes_atomic
from mvsim.schema.cmdline import EXIT_FAILED, EXIT_INPUT, Parser, os_error

VIDEO_FORMATS = {".mp4": "H.264", ".webm": "VP9", ".gif": "GIF"}
GIF_WIDTH, GIF_FPS = 480, 12  # a GIF has no inter-frame compression: small and slow keeps it a few MB
TEXT, BOX = (255, 255, 255), (30, 30, 30)  # white on dark grey: readable on the light background and the dark jaws
MEASURED, TRUE = (0, 200, 255), (80, 220, 80)  # BGR: measured orange, true green


class PlaybackError(ValueError):
    """The run cannot give what was asked (no frames, a frame outside the recording)."""


def _state_at(state, t: float) -> dict:
    """The state record logged at time ``t`` (s), or the last before it (an empty record if none)."""
    if "t" not in state or state.empty:
        return {"t": t, "stage": "?"}
    times = state["t"].to_numpy()
    i = int(np.searchsorted(times, t + 1e-9) - 1)
    return state.iloc[max(i, 0)].to_dict()


def _value(record: dict, key: str) -> float | None:
    v = record.get(key)
    if v is None or isinstance(v, (list, str, bool)) or (isinstance(v, float) and math.isnan(v)):
        return None
    return float(v)


def _points(record: dict, key: str) -> np.ndarray | None:
    v = record.get(key)
    if not isinstance(v, list) or not v:
        return None
    try:
        return np.asarray(v, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        return None


def _label(img: np.ndarray, lines: list[str], origin: tuple[int, int], scale: float) -> None:
    """Text lines in a dark box: readable on any part of the frame."""
    thick = max(1, int(round(2 * scale)))
    sizes = [cv2.getTextSize(line, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)[0] for line in lines]
    step = int(max(s[1] for s in sizes) * 1.7)
    x, y = origin
    w = max(s[0] for s in sizes) + int(16 * scale)
    overlay = img.copy()
    cv2.rectangle(overlay, (x, y), (x + w, y + step * len(lines) + int(10 * scale)), BOX, -1)
    cv2.addWeighted(overlay, 0.75, img, 0.25, 0, dst=img)
    for k, line in enumerate(lines):
        cv2.putText(img, line, (x + int(8 * scale), y + step * (k + 1)), cv2.FONT_HERSHEY_SIMPLEX, scale, TEXT, thick, cv2.LINE_AA)


def _scale_bar(img: np.ndarray, resolution: float | None, scale: float) -> None:
    """A bar of a round length (1-2-5 x 10^n um) about a fifth of the frame wide, bottom right."""
    if not resolution or resolution <= 0:
        return
    h, w = img.shape[:2]
    target = 0.2 * w * resolution * 1e6  # um
    base = 10 ** math.floor(math.log10(target))
    length = max(m * base for m in (1, 2, 5) if m * base <= target)
    px = int(round(length / (resolution * 1e6)))
    x1, y = w - int(30 * scale), h - int(30 * scale)
    cv2.rectangle(img, (x1 - px - int(10 * scale), y - int(40 * scale)), (x1 + int(10 * scale), y + int(12 * scale)), BOX, -1)
    cv2.line(img, (x1 - px, y), (x1, y), TEXT, max(2, int(4 * scale)))
    text = f"{length:g} um"
    size = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.8 * scale, 2)[0]
    cv2.putText(img, text, (x1 - px // 2 - size[0] // 2, y - int(12 * scale)), cv2.FONT_HERSHEY_SIMPLEX, 0.8 * scale, TEXT, max(1, int(2 * scale)), cv2.LINE_AA)


def _draw_features(img: np.ndarray, record: dict) -> None:
    """What the vision measured in this frame, in the image (recorded by the stages in px)."""
    thick = max(1, img.shape[1] // 500)
    roi = _points(record, "measured.roi_px")
    if roi is not None and len(roi) == 4:
        cv2.polylines(img, [np.round(roi).astype(np.int32)], True, MEASURED, thick, cv2.LINE_AA)
    for key in ("measured.face_left_px", "measured.face_right_px"):
        face = _points(record, key)
        if face is not None and len(face) == 2:
            cv2.line(img, tuple(np.round(face[0]).astype(int)), tuple(np.round(face[1]).astype(int)), MEASURED, thick + 1, cv2.LINE_AA)
    ends = _points(record, "measured.object_ends_px")
    if ends is not None:
        for u, v in ends:
            cv2.line(img, (int(u) - 40, int(round(v))), (int(u) + 40, int(round(v))), MEASURED, thick + 1, cv2.LINE_AA)
    for ku, kv, marker in (("measured.object_u", "measured.object_v", cv2.MARKER_CROSS), ("measured.tips_u", "measured.tips_v", cv2.MARKER_TILTED_CROSS)):
        u, v = _value(record, ku), _value(record, kv)
        if u is not None and v is not None:
            cv2.drawMarker(img, (int(round(u)), int(round(v))), MEASURED, marker, 30, thick + 1)


def _lines(record: dict, index: int) -> list[str]:
    """The frame's number, time and stage, and each measured value beside the truth."""
    out = [f"frame {index}   t = {record['t']:.3f} s   {record.get('stage', '?')}"]

    def both(name: str, measured: str, true: str, factor: float, unit: str) -> None:
        m, t = _value(record, measured), _value(record, true)
        if m is None:  # not measured in this stage
            return
        fm = f"{m * factor:8.2f}" if m is not None else "       -"
        ft = f"{t * factor:8.2f}" if t is not None else "       -"
        out.append(f"{name:<7} measured {fm}  true {ft} {unit}")

    both("force", "measured.force", "true.contact_force", 1e6, "uN")
    both("gap G2", "measured.gap", "true.jaw_gap", 1e6, "um")
    both("length", "measured.object_length", "true.object_length", 1e6, "um")
    both("error x", "measured.error_x", "true.error_x", 1e6, "um")
    both("error y", "measured.error_y", "true.error_y", 1e6, "um")
    return out


def annotate(frame: np.ndarray, record: dict, index: int, overlay: bool = False) -> np.ndarray:
    """BGR frame with the stage, time, measured and true values and a scale bar (and, with ``overlay``, the vision's features)."""
    img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    scale = img.shape[1] / 1000.0
    if overlay:
        _draw_features(img, record)
    _label(img, _lines(record, index), (int(12 * scale), int(12 * scale)), 0.8 * scale)
    _scale_bar(img, _value(record, "camera.resolution"), scale)
    return img


def _sources(run_dir: Path) -> tuple[Path, Path | None]:
    images = image_file(run_dir)
    if images is None:
        raise PlaybackError(f"{run_dir} has no recorded frames (no images.mcap: was it run with record.images=none?)")
    return images, state_file(run_dir)


def _state(path: Path | None):
    import pandas as pd

    return read_state(path) if path is not None else pd.DataFrame()


class Recording:
    """A run's recorded frames with the state beside each: what playback shows.

    Parameters
    ----------
    run_dir : Path
        A run directory with ``images.mcap`` (or its ``.part``); PlaybackError without.
    """

    def __init__(self, run_dir: Path):
        self.images, states = _sources(Path(run_dir))
        self.state = _state(states)

    def count(self) -> int:
        """How many frames the recording holds (as far as it is readable)."""
        scan = Scan(self.images)
        return sum(1 for _ in scan.iter_topics((IMAGE_TOPIC, RADIANCE_TOPIC)))

    def record(self, t: float) -> dict:
        """The state record logged with the frame taken at ``t`` (s)."""
        return _state_at(self.state, t)

    def frame(self, index: int, overlay: bool = False) -> tuple[float, dict, np.ndarray]:
        """(t in s, state record, annotated BGR image) of frame ``index``."""
        scan = Scan(self.images)
        for t, i, frame in read_frames(self.images, [index], scan):
            record = self.record(t)
            return t, record, annotate(frame, record, i, overlay)
        n = scan.messages
        partial = f" ({scan.problem})" if scan.problem else ""
        raise PlaybackError(f"frame {index} is not in the recording: valid frames are 0 to {n - 1}{partial}" if n else f"{self.images} holds no frames{partial}")

    def __iter__(self) -> Iterator[tuple[float, int, dict, np.ndarray]]:
        """Yield (t in s, index, state record, mono8 frame) in recording order."""
        for t, i, frame in read_frames(self.images):
            yield t, i, self.record(t), frame


def write_frame(run_dir: Path, index: int, out: Path, overlay: bool = False) -> Path:
    _, _, img = Recording(run_dir).frame(index, overlay)
    ok, png = cv2.imencode(".png", img)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    write_bytes_atomic(out, png.tobytes())
    return out


def _ffmpeg_writer(path: Path, size: tuple[int, int], fps: float):
    import imageio_ffmpeg

    if path.suffix == ".mp4":
        codec, params = "libx264", ["-pix_fmt", "yuv420p", "-crf", "20", "-preset", "veryfast", "-movflags", "+faststart"]
    else:
        codec, params = "libvpx-vp9", ["-pix_fmt", "yuv420p", "-b:v", "0", "-crf", "32", "-row-mt", "1", "-deadline", "realtime", "-cpu-used", "8"]
    writer = imageio_ffmpeg.write_frames(str(path), size, fps=fps, codec=codec, pix_fmt_in="rgb24", output_params=params,
                                         macro_block_size=2, ffmpeg_log_level="error")
    writer.send(None)
    return writer


def write_video(run_dir: Path, out: Path, speed: float, overlay: bool = False) -> int:
    """Write the recording as a video at ``speed`` x real time; returns the frames written."""
    images, states = _sources(run_dir)
    state = _state(states)
    frames = read_frames(images)
    first = next(frames, None)
    if first is None:
        raise PlaybackError(f"{images} holds no frames")
    second = next(frames, None)
    step = (second[0] - first[0]) if second is not None else 1.0
    fps = max(1.0, speed / step) if step > 0 else 30.0
    keep_every = 1
    if out.suffix == ".gif" and fps > GIF_FPS:
        keep_every = int(math.ceil(fps / GIF_FPS))
        fps = fps / keep_every
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    count = 0

    def all_frames():
        yield first
        if second is not None:
            yield second
        yield from frames

    try:
        if out.suffix == ".gif":
            from PIL import Image

            pictures = []
            for k, (t, i, frame) in enumerate(all_frames()):
                if k % keep_every:
                    continue
                img = annotate(frame, _state_at(state, t), i, overlay)
                h, w = img.shape[:2]
                small = cv2.resize(img, (GIF_WIDTH, int(round(h * GIF_WIDTH / w))), interpolation=cv2.INTER_AREA)
                pictures.append(Image.fromarray(small[:, :, ::-1]).convert("P", palette=Image.Palette.ADAPTIVE, colors=64))
            pictures[0].save(tmp, format="GIF", save_all=True, append_images=pictures[1:], duration=int(round(1000 / fps)), loop=0, optimize=True)
            count = len(pictures)
        else:
            h, w = first[2].shape
            writer = _ffmpeg_writer(tmp, (w, h), fps)
            try:
                for t, i, frame in all_frames():
                    writer.send(np.ascontiguousarray(annotate(frame, _state_at(state, t), i, overlay)[:, :, ::-1]))
                    count += 1
            finally:
                writer.close()
        tmp.replace(out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return count


def main(argv: list[str] | None = None) -> int:
    parser = Parser(prog="mvsim-playback", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--frame", type=int, help="write frame N (0-based) as PNG")
    group.add_argument("--video", type=Path, nargs="?", const=Path(""), metavar="FILE",
                       help="write the recording as a video: .mp4 (H.264), .webm (VP9) or .gif (default RUN_DIR/playback.mp4)")
    parser.add_argument("--out", type=Path, help="PNG path for --frame (default RUN_DIR/frame_N.png, frame_N_overlay.png with --overlay)")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed for --video (x real time)")
    parser.add_argument("--overlay", action="store_true", help="draw what the vision measured on each frame")
    args = parser.parse_args(argv)
    if not args.run_dir.is_dir():
        parser.error(f"{args.run_dir} is not a run directory")
    if not (args.speed > 0 and np.isfinite(args.speed)):
        parser.error(f"--speed must be a positive number (got {args.speed})")
    if args.frame is not None and args.frame < 0:
        parser.error(f"--frame must be >= 0 (got {args.frame})")
    video = None
    if args.video is not None:
        video = args.run_dir / "playback.mp4" if str(args.video) in ("", ".") else args.video
        if video.suffix.lower() not in VIDEO_FORMATS:
            parser.error(f"--video {video}: the format must be one of {', '.join(VIDEO_FORMATS)}")
    try:
        if args.frame is not None:
            # With the overlay a frame of its own name: the plain frame is not overwritten.
            default = args.run_dir / f"frame_{args.frame}{'_overlay' if args.overlay else ''}.png"
            out = write_frame(args.run_dir, args.frame, args.out or default, args.overlay)
            print(f"wrote {out}")
        else:
            n = write_video(args.run_dir, video, args.speed, args.overlay)
            print(f"wrote {video} ({n} frames, {VIDEO_FORMATS[video.suffix.lower()]})")
    except PlaybackError as exc:
        print(f"mvsim-playback: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as exc:
        print(f"mvsim-playback: error: {os_error(exc)}", file=sys.stderr)
        return EXIT_FAILED
    return 0


if __name__ == "__main__":
    sys.exit(main())
