"""``mvsim-playback``: single-frame check and continuous play of a recorded run (paper Sec. 4).

    mvsim-playback RUN_DIR --frame N [--out frame.png]
    mvsim-playback RUN_DIR --video out.mp4 [--speed 2]

Reads only the run's files: ``images.mcap`` for the frames and
``state.mcap`` for the stage and the measured and true force drawn on them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

from mvsim.recorder import read_frames, read_state
from mvsim.runio import write_bytes_atomic


def _state_at(state, t: float) -> dict:
    """The state record logged at time ``t`` (s), or the last before it."""
    times = state["t"].to_numpy()
    i = int(np.searchsorted(times, t + 1e-9) - 1)
    return state.iloc[max(i, 0)].to_dict()


def annotate(frame: np.ndarray, record: dict, index: int) -> np.ndarray:
    """BGR frame with the stage, time and forces written on it."""
    img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    lines = [f"#{index}  t = {record['t']:.3f} s  {record['stage']}"]
    measured, true = record.get("measured.force"), record.get("true.force")
    if measured is not None and not (isinstance(measured, float) and np.isnan(measured)):
        lines.append(f"force measured {measured * 1e6:6.2f} uN   true {true * 1e6:6.2f} uN")
    elif true is not None:
        lines.append(f"force true {true * 1e6:6.2f} uN")
    for k, text in enumerate(lines):
        cv2.putText(img, text, (20, 40 + 38 * k), cv2.FONT_HERSHEY_SIMPLEX, 1.0, (0, 0, 0), 5, cv2.LINE_AA)
        cv2.putText(img, text, (20, 40 + 38 * k), cv2.FONT_HERSHEY_SIMPLEX, 1.0, (0, 215, 255), 2, cv2.LINE_AA)
    return img


def write_frame(run_dir: Path, index: int, out: Path) -> Path:
    state = read_state(run_dir / "state.mcap")
    for t, i, frame in read_frames(run_dir / "images.mcap", [index]):
        ok, png = cv2.imencode(".png", annotate(frame, _state_at(state, t), i))
        if not ok:
            raise RuntimeError("PNG encoding failed")
        write_bytes_atomic(out, png.tobytes())
        return out
    raise IndexError(f"frame {index} is not in {run_dir / 'images.mcap'}")


def write_video(run_dir: Path, out: Path, speed: float) -> int:
    state = read_state(run_dir / "state.mcap")
    times = state["t"].to_numpy()
    period = float(np.median(np.diff(times))) if times.size > 1 else 1.0
    frames = list(read_frames(run_dir / "images.mcap"))
    if not frames:
        raise IndexError("the run recorded no frames")
    step = float(np.median(np.diff([f[0] for f in frames]))) if len(frames) > 1 else period
    fps = max(1.0, speed / step)
    h, w = frames[0][2].shape
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
    if not writer.isOpened():
        raise RuntimeError(f"cannot open a video writer for {out}")
    for t, i, frame in frames:
        writer.write(annotate(frame, _state_at(state, t), i))
    writer.release()
    tmp.replace(out)
    return len(frames)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mvsim-playback", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--frame", type=int, help="write frame N (0-based) as PNG")
    group.add_argument("--video", type=Path, help="write the recording as an MP4 video")
    parser.add_argument("--out", type=Path, help="PNG path for --frame (default RUN_DIR/frame_N.png)")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed for --video (x real time)")
    args = parser.parse_args(argv)
    if not (args.run_dir / "images.mcap").is_file() or not (args.run_dir / "state.mcap").is_file():
        print(f"mvsim-playback: error: {args.run_dir} has no images.mcap and state.mcap", file=sys.stderr)
        return 2
    if args.speed <= 0:
        print("mvsim-playback: error: --speed must be > 0", file=sys.stderr)
        return 2
    try:
        if args.frame is not None:
            out = write_frame(args.run_dir, args.frame, args.out or args.run_dir / f"frame_{args.frame}.png")
            print(f"wrote {out}")
        else:
            n = write_video(args.run_dir, args.video, args.speed)
            print(f"wrote {args.video} ({n} frames)")
    except IndexError as exc:
        print(f"mvsim-playback: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
