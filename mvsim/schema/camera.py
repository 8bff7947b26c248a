"""The camera's typed config: projection, zoom, sensor, optics and illumination (paper Table 2; SI units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional


@dataclass
class ZoomConfig:
    """Camera-control target (paper Table 2, right column)."""

    focal_length: float = 0.035  # m
    distance: float = 0.03923  # m, Zc after camera control
    # m from the optical centre to the plane in focus after camera control; None = refocus on the
    # same world height as before (an autofocus zoom). Only with optics.f_number set.
    focus_distance: Optional[float] = None


@dataclass
class SensorConfig:
    """How light becomes grey levels.

    ``ideal``: the scene's grey levels plus Gaussian ``camera.noise_std``.
    ``photon``: grey level g is a radiance giving g / 255 x ``exposure`` x
    ``full_well`` electrons; shot noise (variance = electrons), read noise,
    analog ``gain``, a ``bit_depth`` ADC whose top 8 bits form the mono8
    frame (EMVA 1288's linear camera model).
    """

    model: str = "ideal"  # "ideal" or "photon"
    full_well: float = 10500.0  # e-, saturation capacity
    read_noise: float = 2.4  # e-, temporal dark noise
    bit_depth: int = 12  # ADC bits
    gain: float = 1.0  # analog gain, linear (6 dB = 2)
    exposure: float = 1.0  # electrons at grey 255 as a share of the full well (the gain then scales them to DN)


@dataclass
class OpticsConfig:
    """Lens blur: diffraction and defocus through the depth of field (thin lens).

    A point at distance Z from the optical centre, with the lens focused at
    Z_f, blurs to a disc of diameter c = (f^2 / N) |1/Z_f - 1/Z| on the
    sensor (geometric optics, with f the pinhole model's principal distance,
    lens to sensor, and N the image-side working f-number); its Gaussian
    equivalent has sigma = c / 4. Diffraction adds sigma = 0.42 lambda N (the
    Airy disc's Gaussian fit). A part blurs by its outline's height nearest
    focus: a prism through the focal plane is drawn sharp, which is optimistic
    (its walls' out-of-focus parts would widen a backlit edge by about
    height x NA, several px after the zoom).
    """

    f_number: Optional[float] = None  # working f-number N; None = pinhole, everything sharp
    focus_distance: Optional[float] = None  # m, optical centre to the plane in focus; None = the imaged plane
    wavelength: float = 550e-9  # m, illumination (diffraction)


@dataclass
class IlluminationConfig:
    """Non-uniform backlight: relative irradiance 1 - vignetting (r / r_corner)^2 + gradient x (u / w - 0.5)."""

    vignetting: float = 0.0  # relative fall-off at the image corners
    gradient: float = 0.0  # relative change across the image width, left to right


@dataclass
class AutofocusConfig:
    """Passive autofocus after the zoom (:mod:`mvsim.control.autofocus`): the lens' focus distance
    searched for the frames whose focus measure (:mod:`mvsim.vision.focus`) is largest, one frame
    a lens position, on the object's region of the first frame. Only with a lens (optics.f_number)."""

    method: str = "none"  # "none", "sweep" or "hill_climb"
    measure: str = "laplacian"  # "laplacian" (variance of the Laplacian) or "tenengrad"
    start_offset: float = 0.0  # m: the plane in focus starts this far above (+) or below the object's
    range: float = 0.3e-3  # m: sweep, the positions span +- this about the start
    steps: int = 13  # sweep: lens positions
    step: float = 0.1e-3  # m: hill climb, its first step
    tolerance: float = 4e-6  # m: hill climb, done once its step is below this
    max_frames: int = 60  # the search fails after this many frames


@dataclass
class CameraConfig:
    """Virtual top-view pinhole camera (paper Eq. 1, Table 2)."""

    focal_length: float = 0.01  # m
    pixel_size: float = 1e-6  # m, square pixels
    resolution: List[int] = field(default_factory=lambda: [1000, 1000])  # [w, h] px
    principal_point: Optional[List[float]] = None  # [u0, v0] px; None = image centre
    position: List[float] = field(default_factory=lambda: [5e-3, -0.2e-3, 50e-3])  # m
    noise_std: float = 0.0  # grey levels, Gaussian noise (with sensor.model = photon: on top of shot and read noise)
    blur_sigma: float = 0.0  # px, Gaussian optical blur, on top of the lens' own
    zoom: ZoomConfig = field(default_factory=ZoomConfig)
    sensor: SensorConfig = field(default_factory=SensorConfig)
    optics: OpticsConfig = field(default_factory=OpticsConfig)
    illumination: IlluminationConfig = field(default_factory=IlluminationConfig)
    autofocus: AutofocusConfig = field(default_factory=AutofocusConfig)
