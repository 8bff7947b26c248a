"""Real-time factor of the default episode against its floor, in-process, with images recorded.

    python benchmarks/episode.py [--repeat 5] [--json FILE] [overrides ...]
    python benchmarks/episode.py camera=microscope          # the realistic camera preset

Each repeat runs the episode (calibration excluded) with its parts timed, keeping the scene and
camera of every period, and then the floor loop: the same work done the bare way in the same
process. The floor is the least work the episode needs (issue 25): it renders those scenes with
plain ``cv2.fillPoly`` (anti-aliased, 8 fractional bits), restoring only the last frame's parts' boxes, blurs the whole frame once by the largest blur of any part (the camera's, and the lens'
defocus), applies the light and the camera's noise (the photon sensor's as one Gaussian of its
variance, each noise term a random slice of a bank of normal values drawn before the loop, as
mvsim's are), thresholds and takes the moments of the jaws and the object in each part's box (the
regions the vision reads: the part and a margin for its edge and blur), does the physics'
collision detection (the object against each part, pymunk's point query) as many times as the
plant steps (not in the periods it skips because no part can reach the object), and writes the frames ``record.images``
keeps to an LZ4 MCAP (a noisy frame as its float32 radiance, as mvsim does). ``floor_ratio`` is
the episode's wall time over the floor's; ``floor_ratio_by_part`` the same per part;
``noise_ms_per_frame`` what drawing one frame's noise costs the camera;
``physics_cpu_ms_per_period`` the plant's step in process CPU time per period it steps.

The split wraps the loop's parts with timers here, outside the library. ``--json`` writes the
medians over the repeats (the machine is shared: the median, not the best).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
from hydra import compose, initialize_config_module
from mcap.writer import CompressionType, Writer

from mvsim.vision import vbfm
from mvsim.runner.configure import build_config
from mvsim.control.episode import Loop
from mvsim.control.stages import episode_stages
from mvsim.sim.plant import LENGTH, Plant
from mvsim.sim.bodies import body_origins
from mvsim.data.recorder import Recorder, image_policy
from mvsim.imaging.sensor import illumination_map

PARTS = ("physics", "render", "vision", "control", "recording")
COST: dict[str, float] = defaultdict(float)


def timed(name, fn):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            COST[name] += time.perf_counter() - t0

    return wrapper


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5, help="runs; medians are reported")
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    with initialize_config_module(config_module="mvsim.conf", version_base="1.3"):
        cfg = build_config(compose(config_name="config", overrides=args.overrides))
    runs = [run(cfg) for _ in range(args.repeat)]
    result = summarise(cfg, args.overrides, runs)
    print_result(result)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


def run(cfg) -> dict:
    """One episode and its floor loop; wall times in s."""
    COST.clear()
    scenes: list = []
    with tempfile.TemporaryDirectory() as tmp:
        recorder = Recorder(Path(tmp), image_policy(cfg.record.images))
        loop = Loop(cfg, vbfm.PAPER, recorder)
        plant, vision, renderer = loop.plant, loop.vision, loop.renderer
        render_into = renderer.render_into

        def keep(scene, camera):
            scenes.append((scene, camera))
            return render_into(scene, camera)

        # The periods in which the plant steps pymunk (it skips those where nothing can touch the object).
        skipped: set[int] = set()
        advance_free = plant._advance_free
        plant._advance_free = lambda: skipped.add(len(scenes) - 1) or advance_free()

        renderer.render_into = keep
        # Where the actuators have the gripper at the end of each period: the floor drives its bodies there.
        poses: list = []
        step = timed("physics", plant.step)
        cpu = [0.0]

        def step_cpu(command):
            t = time.process_time()
            step(command)
            cpu[0] += time.process_time() - t
            poses.append(plant.pose())

        plant.step = step_cpu
        plant.truth = timed("physics", plant.truth)
        loop.render_frame = timed("render", loop.render_frame)
        for name in ("observe", "levels", "object_centre", "object_length", "object_ends", "find_jaws", "gap", "measure_widths", "plunger_front", "object_touches_jaws"):
            setattr(vision, name, timed("vision", getattr(vision, name)))
        recorder.frame = timed("recording", recorder.frame)
        recorder.state = timed("recording", recorder.state)
        stages = episode_stages()
        for stage in stages:
            stage.step = timed("stage", stage.step)
        t0, c0 = time.perf_counter(), time.process_time()
        completed, _, _ = loop.run(stages, cfg.stop_after)
        t1, episode_cpu = time.perf_counter(), time.process_time() - c0
        recorder.close({})
        wall = time.perf_counter() - t0
        COST["recording"] += time.perf_counter() - t1
        sizes = {p.name: p.stat().st_size for p in Path(tmp).glob("*.mcap")}
    periods = len(recorder.records)
    COST["control"] = COST.pop("stage") - COST["vision"]
    cost = {name: COST[name] for name in PARTS}
    cost["other"] = wall - sum(cost.values())
    floor_cost = floor(cfg, scenes, poses, plant.substeps, skipped)
    noise_ms = noise_per_frame(renderer)
    return {
        "completed": completed,
        # Process CPU time of the plant's step over the periods it steps (not those it skips).
        "physics_cpu_ms_per_period": cpu[0] / max(len(poses) - len(skipped), 1) * 1e3,
        "stepped_periods": len(poses) - len(skipped),
        "simulated_s": plant.time,
        "wall_s": wall,
        "cpu_s": episode_cpu,
        "periods": periods,
        "substeps": plant.substeps,
        "cost": cost,
        "floor_cost": floor_cost,
        "floor_wall_s": sum(floor_cost.values()),
        "noise_ms_per_frame": noise_ms,
        "files_bytes": sizes,
    }


def floor(cfg, scenes: list, poses: list, substeps: int, skipped: set[int]) -> dict[str, float]:
    """The floor loop over ``scenes``, ``substeps`` pymunk steps a period but in the periods the plant
    ``skipped``, the gripper driven through ``poses`` (one a period); wall time per part, s."""
    cost = dict.fromkeys(("physics", "render", "vision", "recording"), 0.0)
    # The physics' least work: each physics step of a stepped period, the collision detection of
    # the object against the jaws and the plunger (pymunk's point query in each part's frame, with
    # the gripper where the episode's actuators had it at the period's end). The object's solve is
    # what the model adds to it.
    plant = Plant(cfg.gripper, cfg.object, cfg.sample_hz, cfg.physics.max_step, np.random.default_rng(0))
    shapes = list(plant._shapes.values())
    centre = (cfg.object.position[0] / LENGTH, cfg.object.position[1] / LENGTH)
    w, h = cfg.camera.resolution
    frame = np.full((h, w), cfg.scene.background, np.uint8)
    blank = frame.copy()
    rng = np.random.default_rng(0)
    bank = rng.standard_normal(8 * w * h, dtype=np.float32)
    light = illumination_map((w, h), cfg.camera.illumination)
    lit = cfg.camera.illumination.vignetting != 0 or cfg.camera.illumination.gradient != 0
    sensor = cfg.camera.sensor if cfg.camera.sensor.model == "photon" else None
    per_level = np.float32(sensor.exposure * sensor.full_well / 255.0) if sensor is not None else None  # electrons per grey level
    jaw, obj = cfg.vision.jaw_threshold, cfg.vision.object_threshold
    every = image_policy(cfg.record.images)
    with tempfile.TemporaryDirectory() as tmp, open(Path(tmp) / "images.mcap", "wb") as stream:
        writer = Writer(stream, compression=CompressionType.LZ4, enable_crcs=False)
        writer.start(profile="", library="floor")
        schema = writer.register_schema(name="raw", encoding="", data=b"")
        channel = writer.register_channel(topic="/camera/image", message_encoding="raw", schema_id=schema)
        boxes: list[tuple[int, int, int, int]] = []  # the last frame's parts' boxes, restored to blank at the next
        for k, (scene, camera) in enumerate(scenes):
            t0 = time.perf_counter()
            # A failed episode renders a last frame and steps no more.
            stepped = k < len(poses)
            if stepped and k not in skipped:
                origins = _body_poses(poses[k])[1:]
                for _ in range(substeps):
                    for shape, (x, y, a) in zip(shapes, origins):
                        c, s = math.cos(a), math.sin(a)
                        dx, dy = centre[0] - x, centre[1] - y
                        shape.point_query((c * dx + s * dy, -s * dx + c * dy))
            t1 = time.perf_counter()
            for x0, y0, x1, y1 in boxes:
                frame[y0:y1, x0:x1] = blank[y0:y1, x0:x1]
            boxes = []
            sigma = cfg.camera.blur_sigma
            for shape in scene.shapes:
                uv = camera.project(shape.polygon)
                cv2.fillPoly(frame, [np.round(uv * 256.0).astype(np.int32)], int(shape.grey), lineType=cv2.LINE_AA, shift=8)
                # The part's pixels and a margin for its edge and the blur: all the vision reads of it.
                pad = 3 + int(math.ceil(4 * sigma))
                lo, hi = np.floor(uv.min(axis=0)).astype(int) - pad, np.ceil(uv.max(axis=0)).astype(int) + pad
                boxes.append((max(lo[0], 0), max(lo[1], 0), min(hi[0], w), min(hi[1], h)))
                if camera.f_number is not None:
                    sigma = max(sigma, math.hypot(cfg.camera.blur_sigma, camera.blur_sigma(*shape.heights)))
            # One blur of the whole frame by the largest blur of any part (mvsim blurs each part in its box).
            image = cv2.GaussianBlur(frame, (0, 0), sigma) if sigma > 0 else frame
            noisy = sensor is not None or lit or cfg.camera.noise_std > 0
            if noisy:
                drawn = image.astype(np.float32)
                radiance = drawn * light if lit else drawn.copy()
                if sensor is not None:
                    # Shot and read noise as one Gaussian draw of their summed variance, in grey levels.
                    sd = np.sqrt(radiance * per_level + np.float32(sensor.read_noise**2)) / per_level
                    radiance += noise(bank, rng, image.shape) * sd
                if cfg.camera.noise_std > 0:
                    radiance += noise(bank, rng, image.shape) * np.float32(cfg.camera.noise_std)
                image = cv2.convertScaleAbs(radiance)
            t2 = time.perf_counter()
            for x0, y0, x1, y1 in boxes:
                # In each part's box only: the jaws' level, then the object's (and the jaws').
                for level in (jaw, obj):
                    _, binary = cv2.threshold(image[y0:y1, x0:x1], level, 1, cv2.THRESH_BINARY_INV)
                    cv2.moments(binary, binaryImage=True)
            t3 = time.perf_counter()
            if every and k % every == 0:
                writer.add_message(channel, log_time=k, data=(drawn if noisy else image).tobytes(), publish_time=k)
            t4 = time.perf_counter()
            cost["physics"] += t1 - t0
            cost["render"] += t2 - t1
            cost["vision"] += t3 - t2
            cost["recording"] += t4 - t3
        t0 = time.perf_counter()
        writer.finish()
        cost["recording"] += time.perf_counter() - t0
    return cost


def _body_poses(pose) -> list[tuple[float, float, float]]:
    """(x, y, angle) of the stage, the left and right jaws and the plunger for a gripper pose, internal units."""
    origins = body_origins(pose.x / LENGTH, pose.y / LENGTH, pose.angle, pose.jaw_gap / LENGTH, pose.plunger / LENGTH)
    return [(x, y, pose.angle) for x, y in origins]


def noise_per_frame(renderer, frames: int = 50) -> float:
    """Generating one frame's noise (all its terms) as the renderer does, ms (0: a noise-free camera)."""
    exposure = renderer.exposure
    if exposure.bank is None:
        return 0.0
    w, h = exposure.resolution
    rng = np.random.default_rng(1)
    t0 = time.perf_counter()
    for _ in range(frames):
        for draw in exposure.draws(rng):
            exposure.bank.field(draw, (h, w), np.float32(1.0))
    return (time.perf_counter() - t0) / frames * 1e3


def noise(bank: np.ndarray, rng: np.random.Generator, shape: tuple[int, int]) -> np.ndarray:
    """A frame of standard normal noise: a random slice of ``bank``."""
    n = shape[0] * shape[1]
    offset = int(rng.integers(0, bank.size - n + 1))
    return bank[offset : offset + n].reshape(shape)


def summarise(cfg, overrides: list[str], runs: list[dict]) -> dict:
    factors = [r["simulated_s"] / r["wall_s"] for r in runs]
    ratios = [r["wall_s"] / r["floor_wall_s"] for r in runs]
    periods = runs[0]["periods"]

    def per_period_ms(key: str) -> dict[str, float]:
        return {name: statistics.median(r[key][name] for r in runs) / periods * 1e3 for name in runs[0][key]}

    return {
        "overrides": overrides,
        "sample_hz": cfg.sample_hz,
        "resolution_px": list(cfg.camera.resolution),
        "repeats": len(runs),
        "completed": all(r["completed"] for r in runs),
        "simulated_s": runs[0]["simulated_s"],
        "periods": periods,
        "substeps_per_period": runs[0]["substeps"],
        "stepped_periods": runs[0]["stepped_periods"],
        "physics_cpu_ms_per_period": statistics.median(r["physics_cpu_ms_per_period"] for r in runs),
        "real_time_factor_median": statistics.median(factors),
        # Simulated time over the episode loop's process CPU time (the wall time drifts here; CPU time less).
        "cpu_real_time_factor_median": statistics.median(r["simulated_s"] / r["cpu_s"] for r in runs),
        "real_time_factor_worst": min(factors),
        "floor_real_time_factor_median": statistics.median(r["simulated_s"] / r["floor_wall_s"] for r in runs),
        "floor_ratio": statistics.median(ratios),
        "floor_ratio_runs": ratios,
        # Per part, episode over floor.
        "floor_ratio_by_part": {name: statistics.median(r["cost"][name] / r["floor_cost"][name] for r in runs) for name in runs[0]["floor_cost"]},
        "cost_per_period_ms": per_period_ms("cost"),
        "floor_cost_per_period_ms": per_period_ms("floor_cost"),
        "files_bytes": runs[0]["files_bytes"],
        "noise_ms_per_frame": statistics.median(r["noise_ms_per_frame"] for r in runs),
        # The process's peak over every repeat and its floor loop (Linux reports kB).
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def print_result(r: dict) -> None:
    print(f"episode: {r['simulated_s']:.2f} s simulated, {r['periods']} periods at {r['sample_hz']:g} Hz, "
          f"{r['substeps_per_period']} physics substeps each, {r['resolution_px'][0]}x{r['resolution_px'][1]} px (completed: {r['completed']})")
    print(f"real-time factor over {r['repeats']} runs: median {r['real_time_factor_median']:.1f}x, worst {r['real_time_factor_worst']:.1f}x; "
          f"floor {r['floor_real_time_factor_median']:.1f}x; floor ratio {r['floor_ratio']:.2f}")
    print(f"CPU real-time factor: median {r['cpu_real_time_factor_median']:.1f}x")
    print(f"physics: {r['physics_cpu_ms_per_period']:.3f} ms of CPU per stepped period ({r['stepped_periods']} of {r['periods']} periods stepped)")
    print(f"{'per period, ms':<16}{'episode':>9}{'floor':>9}")
    for name, ms in r["cost_per_period_ms"].items():
        f = r["floor_cost_per_period_ms"].get(name)
        print(f"  {name:<14}{ms:9.3f}{'' if f is None else f'{f:9.3f}':>9}")
    print("files: " + ", ".join(f"{k} {v / 1e6:.2f} MB" for k, v in sorted(r["files_bytes"].items())) + f"; peak RSS {r['peak_rss_mb']:.0f} MB")
    print(f"noise generation: {r['noise_ms_per_frame']:.3f} ms per frame")


if __name__ == "__main__":
    main()
