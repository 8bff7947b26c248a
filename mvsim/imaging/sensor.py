"""Exposure: a radiance image (grey levels as drawn) -> the sensor's mono8 frame.

The backlight's non-uniformity, the sensor's noise and its ADC, as one
object that the renderer exposes each frame with and that the readers of a
recording re-create it with, so that a noisy frame need not be stored: the
noise-free radiance and the frame's noise draws are, and
:meth:`Exposure.expose` gives back the very same bytes.

Noise comes from a :class:`NoiseBank`: ``size`` standard normal values
drawn once from a seed, of which each frame takes ``n = w h`` contiguous
values at a random offset, with a random sign. Drawing a fresh normal per
pixel costs ~12 ms a 1000 x 1000 frame here; a slice of the bank costs
nothing. Within a frame the values are independent; two frames share
values only shifted by the difference of their offsets (flattened), so at
the same pixel they are independent unless the offsets are equal (chance
1 / (size - n)), and a region's noise in one frame shows up, moved, in
another only when their offsets differ by less than the region's flattened
extent, with a random sign.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from mvsim.schema import IlluminationConfig, SensorConfig

# Bank size, in frames' worth of values: the larger, the rarer two frames' noise overlaps.
BANK_FRAMES = 8

Draw = tuple[int, int]  # (offset into the bank, sign +-1)


class NoiseBank:
    """``size`` standard normal float32 values from ``seed``; frames take slices of it.

    Parameters
    ----------
    seed : int
        Seed of the bank's own generator.
    size : int
        Number of values.
    """

    def __init__(self, seed: int, size: int):
        self.seed = int(seed)
        self.size = int(size)
        self.values = np.random.default_rng(self.seed).standard_normal(self.size, dtype=np.float32)

    def draw(self, rng: np.random.Generator, n: int) -> Draw:
        """A random slice of ``n`` values for one frame's noise: (offset, sign)."""
        return int(rng.integers(0, self.size - n + 1)), 1 if rng.random() < 0.5 else -1

    def scale_into(self, draw: Draw, scale: np.ndarray) -> np.ndarray:
        """``scale`` (float32) multiplied in place by the noise of ``draw``: the same values as :meth:`field`."""
        offset, sign = draw
        if sign < 0:
            np.negative(scale, out=scale)
        return np.multiply(scale, self.values[offset : offset + scale.size].reshape(scale.shape), out=scale)

    def field(self, draw: Draw, shape: tuple[int, int], scale: Any) -> np.ndarray:
        """The noise (h, w) of ``draw`` times ``scale`` (a number or an array of that shape), float32."""
        offset, sign = draw
        n = shape[0] * shape[1]
        return self.values[offset : offset + n].reshape(shape) * (np.float32(sign) * scale)


def illumination_map(resolution: tuple[int, int], light: IlluminationConfig) -> np.ndarray:
    """Relative irradiance (h, w) of the backlight: 1 - vignetting (r / r_corner)^2 + gradient (u / w - 0.5)."""
    w, h = resolution
    u = (np.arange(w, dtype=np.float32) - (w - 1) / 2.0)[None, :]
    v = (np.arange(h, dtype=np.float32) - (h - 1) / 2.0)[:, None]
    r2 = (u * u + v * v) / np.float32(((w - 1) / 2.0) ** 2 + ((h - 1) / 2.0) ** 2)
    return (1.0 - light.vignetting * r2 + light.gradient * (u / max(w - 1, 1))).astype(np.float32)


def to_mono8(values: np.ndarray) -> np.ndarray:
    """Round to grey levels and saturate at 0 and 255."""
    return np.clip(np.rint(values), 0, 255).astype(np.uint8)


class Exposure:
    """Light, sensor noise and ADC of one camera (EMVA 1288's linear model for ``photon``).

    Parameters
    ----------
    resolution : tuple of int
        (w, h), px.
    noise_std : float
        Gaussian noise, grey levels (on a photon sensor: on top of its shot and read noise).
    sensor : SensorConfig or None
        A ``photon`` sensor; None: grey levels as drawn.
    illumination : IlluminationConfig or None
        The backlight's vignetting and gradient; None: uniform.
    bank_seed : int
        Seed of the noise bank (drawn only if the exposure is noisy).
    """

    def __init__(self, resolution: tuple[int, int], noise_std: float, sensor: SensorConfig | None, illumination: IlluminationConfig | None, bank_seed: int):
        self.resolution = (int(resolution[0]), int(resolution[1]))
        self.noise_std = float(noise_std)
        self.sensor = sensor if sensor is not None and sensor.model == "photon" else None
        lit = illumination is not None and (illumination.vignetting != 0 or illumination.gradient != 0)
        self.illumination = illumination if lit else None
        self._light = illumination_map(self.resolution, illumination) if lit else None
        self.bank_seed = int(bank_seed)
        # A photon sensor draws its shot and read noise, then camera.noise_std on top: one slice each.
        self.terms = (1 if self.sensor is not None else 0) + (1 if self.noise_std > 0 else 0)
        w, h = self.resolution
        self.bank = NoiseBank(self.bank_seed, BANK_FRAMES * w * h) if self.terms else None

    @property
    def identity(self) -> bool:
        """The frame is the radiance rounded: no light map, no sensor, no noise."""
        return self.sensor is None and self._light is None and self.noise_std <= 0

    def draws(self, rng: np.random.Generator) -> list[Draw]:
        """One frame's noise draws (none for a noise-free exposure)."""
        w, h = self.resolution
        return [self.bank.draw(rng, w * h) for _ in range(self.terms)] if self.bank is not None else []

    def expose(self, radiance: np.ndarray, draws: list[Draw]) -> np.ndarray:
        """The mono8 frame (h, w) of ``radiance`` (grey levels as drawn, float32) with the noise of ``draws``."""
        shape = radiance.shape
        img = radiance if self._light is None else radiance * self._light
        s = self.sensor
        if s is None:
            if self.noise_std > 0:
                img = img + self.bank.field(draws[0], shape, np.float32(self.noise_std))
            return to_mono8(img)
        # Full-frame arithmetic in place (out=): each temporary frame costs as much as the operation.
        electrons = np.multiply(img, np.float32(s.exposure * s.full_well / 255.0))
        # Shot noise (Poisson, variance = mean) in its Gaussian limit, exact to < 1 % above ~100 e-
        # (the darkest part here holds several hundred), plus read noise: one draw of the summed variance.
        noise = np.add(electrons, np.float32(s.read_noise**2))
        np.sqrt(noise, out=noise)
        electrons += self.bank.scale_into(draws[0], noise)
        # A pixel holds at most its full well, whatever the gain does after it.
        np.clip(electrons, 0.0, np.float32(s.full_well), out=electrons)
        top = float(2**s.bit_depth - 1)
        dn = np.multiply(electrons, np.float32(s.gain * top / s.full_well), out=electrons)
        np.rint(dn, out=dn)
        np.clip(dn, 0.0, top, out=dn)
        # Mono8 output keeps the ADC's 8 most significant bits.
        out = np.floor(np.multiply(dn, np.float32(2.0 ** (8 - s.bit_depth)), out=dn), out=dn)
        if self.noise_std > 0:
            # camera.noise_std on a photon sensor: further noise of the electronics, grey levels.
            return to_mono8(out + self.bank.field(draws[1], shape, np.float32(self.noise_std)))
        return out.astype(np.uint8)

    def to_json(self) -> dict[str, Any]:
        """Everything :meth:`from_json` needs to expose the same radiance to the same bytes."""
        return {
            "resolution": list(self.resolution),
            "noise_std": self.noise_std,
            "sensor": None if self.sensor is None else dataclasses.asdict(self.sensor),
            "illumination": None if self.illumination is None else dataclasses.asdict(self.illumination),
            "bank_seed": self.bank_seed,
            # NumPy keeps a seed's stream within a release, not across them: a reader on another one may draw another bank.
            "numpy": np.__version__,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> "Exposure":
        sensor = None if d["sensor"] is None else SensorConfig(**d["sensor"])
        light = None if d["illumination"] is None else IlluminationConfig(**d["illumination"])
        return cls(tuple(d["resolution"]), d["noise_std"], sensor, light, d["bank_seed"])


@dataclass(frozen=True)
class FrameSource:
    """What a noisy frame is made from: ``exposure.expose(radiance, draws)`` is the frame."""

    exposure: Exposure
    radiance: np.ndarray  # float32 (h, w), grey levels as drawn
    draws: list[Draw]
