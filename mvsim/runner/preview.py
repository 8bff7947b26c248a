"""The Image Generation Simulator (paper Sec. 4, Fig. 14): views and resolutions.

``resolution_table`` is pure; ``preview_image`` composes the two rendered
views with their annotations; ``run`` is the ``task=preview`` job.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from mvsim.data.runio import write_bytes_atomic, write_json_atomic
from mvsim.imaging.camera import Camera
from mvsim.imaging.render import Renderer
from mvsim.runner.validate import zoomed_view_problem
from mvsim.schema import Config
from mvsim.schema.seeding import component_rng
from mvsim.sim.geometry import aligned_pose, initial_scene, plane_z

log = logging.getLogger("mvsim")  # what a run says: the command line shows it and writes cli.log


def cameras(cfg: Config) -> tuple[Camera, Camera]:
    """The camera before and after camera control."""
    return Camera.views(cfg.camera, plane_z(cfg.gripper))


def resolution_table(before: Camera, after: Camera, stiffness: float) -> dict:
    """Position resolution (Eq. 3), force resolution (Eq. 7) and motion range, display units."""
    return {
        "position_resolution_before_um": before.position_resolution * 1e6,
        "position_resolution_after_um": after.position_resolution * 1e6,
        "force_resolution_before_uN": before.force_resolution(stiffness) * 1e6,
        "force_resolution_after_uN": after.force_resolution(stiffness) * 1e6,
        "motion_range_before_mm": [v * 1e3 for v in before.field_of_view],
        "motion_range_after_mm": [v * 1e3 for v in after.field_of_view],
        "focal_length_before_m": before.focal_length,
        "focal_length_after_m": after.focal_length,
        "depth_before_m": before.depth,
        "depth_after_m": after.depth,
    }


def format_table(t: dict) -> str:
    rows = [
        ("", "before", "after"),
        ("focal length", f"{t['focal_length_before_m'] * 1e3:.2f} mm", f"{t['focal_length_after_m'] * 1e3:.2f} mm"),
        ("Zc", f"{t['depth_before_m'] * 1e3:.2f} mm", f"{t['depth_after_m'] * 1e3:.2f} mm"),
        ("position resolution", f"{t['position_resolution_before_um']:.2f} um", f"{t['position_resolution_after_um']:.2f} um"),
        ("force resolution", f"{t['force_resolution_before_uN']:.2f} uN", f"{t['force_resolution_after_uN']:.2f} uN"),
        ("motion range", "{:.2f} x {:.2f} mm".format(*t["motion_range_before_mm"]), "{:.2f} x {:.2f} mm".format(*t["motion_range_after_mm"])),
    ]
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    return "\n".join(f"{r[0]:<{widths[0]}}  {r[1]:>{widths[1]}}  {r[2]:>{widths[2]}}" for r in rows)


_YELLOW, _CYAN, _WHITE = (0, 215, 255), (255, 200, 0), (255, 255, 255)


def _scale_bar(img: np.ndarray, camera: Camera, length_m: float, label: str) -> None:
    px = int(round(length_m / camera.position_resolution))
    h, w = img.shape[:2]
    x0, y0 = w - 30 - px, h - 40
    cv2.rectangle(img, (x0, y0), (x0 + px, y0 + 8), _CYAN, -1)
    cv2.putText(img, label, (x0, y0 - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.9, _CYAN, 2, cv2.LINE_AA)


def preview_image(frames: tuple[np.ndarray, np.ndarray], before: Camera, after: Camera, table: dict) -> np.ndarray:
    """Side-by-side BGR image: initial view with the zoomed footprint, zoomed view."""
    panels = []
    titles = [
        "initial view  f {:.1f} mm  Zc {:.2f} mm  {:.2f} um/px".format(before.focal_length * 1e3, before.depth * 1e3, table["position_resolution_before_um"]),
        "zoomed view (tips aligned)  f {:.1f} mm  Zc {:.2f} mm  {:.2f} um/px".format(after.focal_length * 1e3, after.depth * 1e3, table["position_resolution_after_um"]),
    ]
    ranges = [table["motion_range_before_mm"], table["motion_range_after_mm"]]
    for i, (frame, cam) in enumerate(zip(frames, (before, after))):
        img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
        h, w = frame.shape
        # The motion range: the part of the plane the camera sees, drawn as the frame border.
        cv2.rectangle(img, (1, 1), (w - 2, h - 2), _YELLOW, 3)
        if i == 0:
            # Footprint of the zoomed view inside the initial one.
            fw, fh = after.field_of_view
            cx, cy, _ = after.position
            corners = before.project(np.array([[cx - fw / 2, cy + fh / 2], [cx + fw / 2, cy - fh / 2]]))
            p0 = tuple(int(round(v)) for v in corners[0])
            p1 = tuple(int(round(v)) for v in corners[1])
            cv2.rectangle(img, p0, p1, _YELLOW, 2)
            cv2.putText(img, "zoomed view", (p0[0], max(p0[1] - 10, 60)), cv2.FONT_HERSHEY_SIMPLEX, 0.8, _YELLOW, 2, cv2.LINE_AA)
            _scale_bar(img, cam, 1e-3, "1 mm")
        else:
            _scale_bar(img, cam, 200e-6, "200 um")
        header = np.full((100, w, 3), 30, dtype=np.uint8)
        cv2.putText(header, titles[i], (15, 40), cv2.FONT_HERSHEY_SIMPLEX, 0.85, _WHITE, 2, cv2.LINE_AA)
        cv2.putText(header, "motion range (yellow border) {:.2f} x {:.2f} mm".format(*ranges[i]), (15, 82), cv2.FONT_HERSHEY_SIMPLEX, 0.85, _YELLOW, 2, cv2.LINE_AA)
        panels.append(np.vstack([header, img]))
    gap = np.full((panels[0].shape[0], 12, 3), 30, dtype=np.uint8)
    return np.hstack([panels[0], gap, panels[1]])


@dataclass
class Preview:
    """What the Image Generation Simulator shows for one config.

    Attributes
    ----------
    table : dict
        :func:`resolution_table` plus ``fits_zoomed_view``.
    problem : str or None
        Why the zoomed view does not suit the closed loop (None: it does).
    frames : tuple of ndarray
        The initial and the zoomed view (mono8), as the camera renders them.
    image : ndarray
        Both views side by side with their annotations (BGR).
    config : Config
        The config they show.
    """

    table: dict
    problem: str | None
    frames: tuple[np.ndarray, np.ndarray]
    image: np.ndarray
    config: Config


def compute(cfg: Config) -> Preview:
    """Render both views of ``cfg`` and measure what they resolve."""
    before, after = cameras(cfg)
    table = resolution_table(before, after, cfg.object.stiffness)
    problem = zoomed_view_problem(cfg)
    table["fits_zoomed_view"] = problem is None
    renderer = Renderer.for_camera(cfg.camera, cfg.scene.background, component_rng(cfg.seed, "camera"))
    frames = (
        renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene), before),
        renderer.render(initial_scene(cfg.gripper, cfg.object, cfg.scene, aligned_pose(cfg.gripper, cfg.object)), after),
    )
    return Preview(table, problem, frames, preview_image(frames, before, after, table), cfg)


def run(cfg: Config, out_dir: Path) -> dict:
    """Write ``preview.png`` and ``metrics.json`` into ``out_dir``; print the table."""
    p = compute(cfg)
    ok, png = cv2.imencode(".png", p.image)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    write_bytes_atomic(out_dir / "preview.png", png.tobytes())
    write_json_atomic(out_dir / "metrics.json", {"preview": p.table})
    log.info(format_table(p.table))
    if p.problem is not None:
        log.warning(f"warning: {p.problem}: this zoom does not suit the closed loop")
    log.info(f"wrote {out_dir / 'preview.png'}")
    return p.table
