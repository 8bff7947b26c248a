"""The jobs behind ``task=episode``, ``task=calibration`` and ``task=stability``.

Each builds its objects from the validated config, runs, and writes its
files into the run directory: complete or absent.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from mvsim.control import metrics as M
from mvsim.control.episode import Loop, StageBase, Step
from mvsim.control.stages import CameraControl, GripperPosition, JawPosition, episode_stages
from mvsim.control.transport import pick_place_stages
from mvsim.data import cache
from mvsim.data.recorder import Memory, Recorder, image_policy, to_frame
from mvsim.data.runio import write_json_atomic
from mvsim.imaging.render import Renderer
from mvsim.runner.configure import config_yaml
from mvsim.runner.preview import cameras
from mvsim.runner.validate import squeeze_velocity
from mvsim.sim.medium import diffusion_coefficient, moves
from mvsim.schema import Config, ControllerStageConfig, FaultsConfig, ForceControlConfig, GapMethod, HoldConfig, RecordConfig, ReleaseConfig, Stage
from mvsim.schema.seeding import component_rng
from mvsim.sim.geometry import aligned_pose, initial_scene
from mvsim.sim.scene import Scene
from mvsim.sim.state import Command
from mvsim.vision import resolution, vbfm
from mvsim.vision.pipeline import FLAT_FIELD_FRAMES, Vision

log = logging.getLogger("mvsim")  # what a run says: the command line shows it and writes cli.log


@dataclass
class Progress:
    """How far a run has got: the last control period's simulated time (s) and stage.

    ``phase`` is ``"calibration"`` while an episode calibrates before its own stages.
    ``listener(t, label)``, if given, hears every period as it starts (the command
    line's progress bar; the label is the stage, after the phase if there is one).
    ``watcher(frame, record, phase)``, if given, sees every period once it is
    measured: the frame and the state record written for it (the app's live view).
    Neither can change the run: they get the period after its command is computed.
    """

    t: float | None = None
    stage: str | None = None
    listener: Callable[[float, str], None] | None = None
    watcher: Callable[[np.ndarray, dict, str | None], None] | None = None
    phase: str | None = None

    def update(self, t: float, stage: str) -> None:
        self.t, self.stage = t, stage
        if self.listener is not None:
            self.listener(t, stage if self.phase is None else f"{self.phase}: {stage}")

    def observe(self, frame: np.ndarray, record: dict) -> None:
        if self.watcher is not None:
            # The frame buffer is the next period's canvas and the record feeds the metrics: the watcher gets
            # a read-only view and a copy.
            view = frame.view()
            view.flags.writeable = False
            self.watcher(view, copy.deepcopy(record), self.phase)

    @contextlib.contextmanager
    def within(self, phase: str) -> Iterator[None]:
        """Label the periods run inside the block with ``phase``."""
        self.phase = phase
        try:
            yield
        finally:
            self.phase = None


# -- calibration ---------------------------------------------------------------------------------
class CalibrationFailure(RuntimeError):
    """The calibration squeeze could not be completed."""


class Squeeze(StageBase):
    """Close at a constant jaw velocity through contact until the measured gap is short by ``squeeze``."""

    name = "squeeze"

    def __init__(self, velocity: float, squeeze: float):
        self.velocity = velocity
        self.squeeze = squeeze

    def start(self, loop: Loop) -> None:
        # Long enough to close the approach gap and the squeeze twice over.
        self.timeout = 2.0 * (self.squeeze + 2 * loop.cfg.calibration.approach_gap) / (2 * self.velocity) + 1.0

    def step(self, loop: Loop, frame: np.ndarray) -> Step:
        cam, vision = loop.frame_camera, loop.vision
        gap = vision.gap(vision.observe(frame, cam).frame, cam).gap * cam.position_resolution
        done = gap <= loop.object_length - self.squeeze
        return Step(Command() if done else Command(jaw=-self.velocity), done, {"gap": gap})


def calibrate(cfg: Config, recorder: Memory | None = None, auto: bool = False, progress: Progress | None = None) -> tuple[vbfm.Calibration, dict[str, np.ndarray], Loop]:
    """Align, zoom, approach, then squeeze at calibration.jaw_velocity; fit true force on measured gap.

    With ``auto`` (an episode's own calibration) the squeeze is slowed where a
    slow sample frequency would otherwise leave fewer than AUTO_POINTS samples.
    """
    recorder = recorder or Memory()
    # The calibration is its own procedure, done before the episode: the episode's faults stay out of it.
    loop = Loop(dataclasses.replace(cfg, faults=FaultsConfig()), None, recorder, progress)
    c = cfg.calibration
    squeeze, velocity = squeeze_velocity(cfg, auto)
    stages = [GripperPosition(), CameraControl(), JawPosition(target_gap=0.0, end_gap=c.approach_gap), Squeeze(velocity, squeeze)]
    completed, failed, reason = loop.run(stages)
    if not completed:
        raise CalibrationFailure(f"calibration failed in {failed}: {reason}")
    gap, force = vbfm.squeeze_pairs(to_frame(recorder.records))
    if gap.size < 3:
        raise CalibrationFailure(f"only {gap.size} samples in the squeeze: lower calibration.jaw_velocity or raise sample_hz")
    return vbfm.fit(gap, force, velocity), {"gap": gap, "force": force}, loop


def run_calibration(cfg: Config, out_dir: Path, progress: Progress) -> dict:
    """``task=calibration``: calibration.json, metrics.json["calibration"], calibration.png."""
    from mvsim.runner import plots

    with Recorder(out_dir, image_policy(cfg.record.images)) as recorder:
        try:
            cal, pairs, loop = calibrate(cfg, recorder, progress=progress)
        except CalibrationFailure as exc:
            recorder.close({"config": {"yaml": config_yaml(cfg)}})
            m = {"calibration": None, "completed": False, "failure": str(exc)}
            write_json_atomic(out_dir / "metrics.json", m)
            log.info(f"calibration failed: {exc}")
            return m
        summary = cal.summary()
        recorder.close({"config": {"yaml": config_yaml(cfg)}, "calibration": {k: json.dumps(v) for k, v in summary.items()}})
    plots.save_calibration(out_dir / "calibration.png", pairs["gap"], pairs["force"], cal, cfg.object.stiffness, cfg.object.diameter)
    write_json_atomic(out_dir / "calibration.json", summary)
    write_json_atomic(out_dir / "metrics.json", {"calibration": summary})
    log.info(f"F = {cal.slope_N_per_m:.4f} L + {cal.intercept_N:.7f}  (N, m)   r2 = {cal.r2:.6f}   n = {cal.n_points}")
    log.info(f"slope vs object.stiffness: {(-cal.slope_N_per_m / cfg.object.stiffness - 1) * 100:+.3f} %")
    return summary


# -- the episode ---------------------------------------------------------------------------------
def calibration_for(cfg: Config, progress: Progress | None = None) -> vbfm.Calibration:
    """The VBFM line an episode of ``cfg`` measures force with (``vbfm.calibration``): the paper's,
    a calibration.json's, or (``auto``) a squeeze of a fresh plant, reused from the cache by its inputs."""
    cal, _, _ = _calibration(cfg, progress)
    return cal


def _calibration(cfg: Config, progress: Progress | None) -> tuple[vbfm.Calibration, str | None, bool]:
    """The calibration, its cache entry's name (None: not ``auto``) and whether it was reused."""
    spec = cfg.vbfm.calibration
    if spec == "paper":
        return vbfm.PAPER, None, False
    if spec != "auto":
        return vbfm.load(Path(spec)), None, False
    inputs = calibration_inputs(cfg)
    stored, name = cache.get("calibration", inputs)
    if stored is not None:
        log.info(f"calibration reused from the cache ({name}): the same plant, camera, vision and seed were calibrated before")
        return vbfm.Calibration(**stored), name, True
    log.info("calibrating first (vbfm.calibration=auto): a squeeze of a fresh plant fits the line of Eq. 6")
    if progress is None:
        cal, _, _ = calibrate(cfg, auto=True)
    else:
        with progress.within("calibration"):
            cal, _, _ = calibrate(cfg, auto=True, progress=progress)
    cache.put("calibration", inputs, cal.summary())
    return cal, name, False


def episode_calibration(cfg: Config, out_dir: Path, progress: Progress | None = None) -> vbfm.Calibration:
    """:func:`calibration_for`, noted in the run directory (calibration.json, and whether the cache gave it)."""
    cal, name, reused = _calibration(cfg, progress)
    if name is not None:
        cache.note(out_dir, "calibration", name, reused)
        write_json_atomic(out_dir / "calibration.json", cal.summary())
    return cal


def calibration_inputs(cfg: Config) -> str:
    """What an episode's own calibration depends on: the config without the keys it never reads.

    The calibration approaches and squeezes a fresh plant (gripper position, camera control,
    jaw position, squeeze); the force stages, what is recorded, the faults (left out of it) and
    the run-directory switches play no part (tests/test_cache.py changes each and compares).
    """
    unread = dict(hold=HoldConfig(), release=ReleaseConfig(), force_control=ForceControlConfig(), record=RecordConfig(), faults=FaultsConfig(),
                  controller=dataclasses.replace(cfg.controller, force=ControllerStageConfig()), label="", stop_after=None, overwrite=False, resume=False, max_jobs=0)
    return repr(dataclasses.replace(cfg, **unread))


def measured_resolution(cfg: Config, out_dir: Path | None = None) -> resolution.Resolution:
    """The run's gap method's measured resolution (:func:`mvsim.vision.resolution.measure`), cached by its inputs."""
    method = cfg.vision.gap_method
    inputs = resolution.inputs(cfg, method)
    stored, name = cache.get("resolution", inputs)
    if stored is not None:
        r = resolution.Resolution(**stored)
    else:
        r = resolution.measure(cfg, method)
        cache.put("resolution", inputs, dataclasses.asdict(r))
    if out_dir is not None:
        cache.note(out_dir, "resolution", name, stored is not None)
    return r


def force_metrics(cfg: Config, df, loop: Loop, cal: vbfm.Calibration, out_dir: Path | None = None) -> dict[str, Any] | None:
    """The force-control section: the recorded series' metrics and the gap method's measured resolution."""
    m = M.force_control(df, cfg.reference_force, cal.slope_N_per_m, loop.after.position_resolution, cfg.vision.gap_method.name)
    if not m:
        return None
    r = measured_resolution(cfg, out_dir)
    m["measured_position_resolution_um"] = r.step_um
    m["measured_force_resolution_uN"] = None if r.step_um is None else abs(cal.slope_N_per_m) * r.step_um
    m["gap_noise_um"] = r.noise_um
    return m


def episode_metrics(cfg: Config, loop: Loop, completed: bool, failed: str | None, reason: str | None, cal: vbfm.Calibration, out_dir: Path | None = None) -> dict[str, Any]:
    df = to_frame(loop.recorder.records)
    return M.clean(
        {
            "completed": completed,
            "failed_stage": failed,
            "failure": reason,
            "stages": loop.stage_times,
            "gripper_position": M.gripper_position(df, loop.before.position_resolution, cfg.gripper.angle) or None,
            "camera_control": M.camera_control(loop.before, loop.after) if Stage.camera_control.name in loop.stage_times else None,
            "jaw_position": M.jaw_position(df, loop.length_measurements) or None,
            "force_control": force_metrics(cfg, df, loop, cal, out_dir),
            "hold": M.hold(df) or None,
            "release": M.release(df) or None,
            # Only a run that focuses has the section: the others' metrics stay as they were.
            **({"autofocus": M.autofocus(df, cfg.object.position[2]) or None} if cfg.camera.autofocus.method != "none" else {}),
            **({"tracking": M.tracking(df) or None} if moves(cfg.object.motion) else {}),
            **({"brownian": M.diffusion(df, diffusion_coefficient(cfg.medium, cfg.object.diameter / 2.0)) or None} if cfg.object.motion.thermal else {}),
            **({"pick_place": M.pick_place(df, cfg.place.position, cfg.object.max_force, cfg.place.angle, cfg.gripper.angle) or None} if cfg.task.name == "pick_place" else {}),
        }
    )


def format_summary(m: dict[str, Any]) -> str:
    def f(v, fmt="{:.3g}"):
        if v is None:
            return "-"
        if isinstance(v, bool):
            return str(v).lower()
        if isinstance(v, list):
            return " x ".join(fmt.format(x) for x in v)
        return fmt.format(v) if isinstance(v, (int, float)) else str(v)

    lines = [f"completed: {f(m['completed'])}" + ("" if m["completed"] else f"  (failed in {m['failed_stage']}: {m['failure']})")]
    for section in ("gripper_position", "camera_control", "autofocus", "tracking", "brownian", "jaw_position", "force_control", "hold", "pick_place", "release"):
        values = m.get(section)
        if not values:
            continue
        lines.append(f"{section}:")
        for k, v in values.items():
            lines.append(f"  {k:<32} {f(v)}")
    return "\n".join(lines)


def headline(m: dict[str, Any]) -> str:
    """An episode's metrics in one line: what a sweep prints per job (the run's own table is in cli.log)."""
    if not m.get("completed"):
        return f"failed in {m.get('failed_stage')}: {m.get('failure')}"
    fc, rel = m.get("force_control") or {}, m.get("release") or {}
    parts = ["completed"]
    if fc:
        def g(key: str, unit: str) -> str:
            v = fc.get(key)
            return "-" if v is None else f"{v:.3g} {unit}"

        parts.append(f"VBFM error {g('max_force_error_uN', 'uN')}, settling {g('settling_time_s', 's')}, SSE {g('steady_state_error_pct', '%')}")
    if rel:
        parts.append(f"released: {'yes' if rel.get('detached') else 'no'}")
    return "; ".join(parts)


def run_episode(cfg: Config, out_dir: Path, progress: Progress) -> dict:
    """``task=episode``: state.mcap, images.mcap and metrics.json in the run dir."""
    try:
        cal = episode_calibration(cfg, out_dir, progress)
    except CalibrationFailure as exc:
        m = {"completed": False, "failed_stage": "calibration", "failure": str(exc), "stages": {}}
        m.update({k: None for k in ("gripper_position", "camera_control", "jaw_position", "force_control", "hold", "release")})
        write_json_atomic(out_dir / "metrics.json", m)
        log.info(format_summary(m), extra={"headline": headline(m)})
        return m
    with Recorder(out_dir, image_policy(cfg.record.images)) as recorder:
        loop = Loop(cfg, cal, recorder, progress)
        completed, failed, reason = loop.run(pick_place_stages() if cfg.task.name == "pick_place" else episode_stages(), cfg.stop_after)
        m = episode_metrics(cfg, loop, completed, failed, reason, cal, out_dir)
        recorder.close({"config": {"yaml": config_yaml(cfg)}, "metrics": {"json": json.dumps(m)}})
    write_json_atomic(out_dir / "metrics.json", m)
    log.info(format_summary(m), extra={"headline": headline(m)})
    return m


# -- stability -----------------------------------------------------------------------------------
def run_stability(cfg: Config, out_dir: Path, progress: Progress) -> dict:
    """``task=stability``: repeated measurements of one noisy scene (paper Fig. 9).

    The scene is the zoomed view after alignment, jaws open. Methods:
    ``original`` thresholds the whole unfiltered frame and counts the object's
    pixels in its centre column (the first generation); ``new`` crops,
    filters, binarizes and refines the ends as the closed loop does;
    ``center_point`` and ``find_peaks`` measure the gap between the open jaws.
    """
    _, after_cam = cameras(cfg)
    photon = cfg.camera.sensor.model == "photon"
    # A photon sensor brings its own noise; the ideal one gets stability.noise_std unless it has some.
    noise = 0.0 if photon else cfg.camera.noise_std if cfg.camera.noise_std > 0 else cfg.stability.noise_std
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "camera"), noise_std=noise)
    scene = initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object))
    res = after_cam.position_resolution
    series: dict[str, list[float]] = {"original": [], "new": [], "center_point": [], "find_peaks": []}
    visions = {m: Vision(dataclasses.replace(cfg.vision, gap_method=m), cfg.gripper) for m in GapMethod}
    # As in the episode: a flat field of the empty view, then the jaws' widths on a frame of the
    # camera; each from a generator of its own, so the repeats' noise is that of the camera alone.
    flat_renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "flat field"), noise_std=noise)
    flat = [flat_renderer.render(Scene(()), after_cam) for _ in range(FLAT_FIELD_FRAMES)]
    for vision in visions.values():
        vision.set_flat_field(flat)
    widths_frame = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "reference"), noise_std=noise).render(scene, after_cam)
    visions[GapMethod.center_point].measure_widths(visions[GapMethod.center_point].correct_light(widths_frame), after_cam)
    for _ in range(cfg.stability.repeats):
        # Both methods get the light-corrected frame (a no-op for the ideal camera's uniform light).
        frame = visions[GapMethod.center_point].correct_light(renderer.render(scene, after_cam))
        vision = visions[GapMethod.center_point]
        series["original"].append(vision.object_length_threshold(frame) * res)
        series["new"].append(vision.object_length(frame) * res)
        for method in GapMethod:
            series[method.name].append(visions[method].gap(frame, after_cam).gap * res)
    stats = {name: {"mean_um": float(np.mean(v)) * 1e6, "std_um": float(np.std(v)) * 1e6, "min_um": float(np.min(v)) * 1e6, "max_um": float(np.max(v)) * 1e6, "values_um": [x * 1e6 for x in v]} for name, v in series.items()}
    result = {"noise_std": noise, "sensor": cfg.camera.sensor.model, "repeats": cfg.stability.repeats, "true_object_length_um": cfg.object.diameter * 1e6, "true_gap_um": 2 * cfg.gripper.jaw_gap * 1e6, "methods": stats}
    write_json_atomic(out_dir / "metrics.json", {"stability": M.clean(result)})
    for name, s in stats.items():
        log.info(f"{name:<13} mean {s['mean_um']:9.3f} um  std {s['std_um']:7.3f}  min {s['min_um']:9.3f}  max {s['max_um']:9.3f}")
    return result
