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

import cv2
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

    def values_of(self, draw: Draw, shape: tuple[int, int]) -> np.ndarray:
        """The bank's values of ``draw`` as an (h, w) view, before its sign."""
        offset, _ = draw
        return self.values[offset : offset + shape[0] * shape[1]].reshape(shape)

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
        self._maps: tuple | None = None  # a photon sensor's background electrons and noise (:meth:`_electrons_over`)
        self._work: np.ndarray | None = None  # its electrons, overwritten by each frame

    @property
    def identity(self) -> bool:
        """The frame is the radiance rounded: no light map, no sensor, no noise."""
        return self.sensor is None and self._light is None and self.noise_std <= 0

    def draws(self, rng: np.random.Generator) -> list[Draw]:
        """One frame's noise draws (none for a noise-free exposure)."""
        w, h = self.resolution
        return [self.bank.draw(rng, w * h) for _ in range(self.terms)] if self.bank is not None else []

    def expose(self, radiance: np.ndarray, draws: list[Draw], boxes: list[tuple[int, int, int, int]] | None = None, background: float | None = None) -> np.ndarray:
        """The mono8 frame (h, w) of ``radiance`` (grey levels as drawn, float32) with the noise of ``draws``.

        ``boxes`` (x0, y0, x1, y1; px) and ``background``: the radiance is ``background`` outside
        the boxes (the renderer knows), so a photon sensor's electrons and noise there are taken
        from maps made once: the same bytes, fewer passes over the frame."""
        shape = radiance.shape
        s = self.sensor
        if s is None:
            img = radiance if self._light is None else radiance * self._light
            if self.noise_std > 0:
                # cv2's saturating add rounds half to even as np.rint does: to_mono8(img + noise) in one pass.
                return cv2.add(img, self.bank.field(draws[0], shape, np.float32(self.noise_std)), dtype=cv2.CV_8U)
            return to_mono8(img)
        if boxes is None or background is None:
            electrons = self._electrons(radiance, draws[0])
        else:
            electrons = self._electrons_over(float(background), radiance, draws[0], boxes)
        top = 2**s.bit_depth - 1
        if self.noise_std > 0:
            # A pixel holds at most its full well, whatever the gain does after it.
            np.clip(electrons, 0.0, np.float32(s.full_well), out=electrons)
            dn = np.multiply(electrons, np.float32(s.gain * top / s.full_well), out=electrons)
            np.rint(dn, out=dn)
            np.clip(dn, 0.0, float(top), out=dn)
            # Mono8 output keeps the ADC's 8 most significant bits.
            out = np.floor(np.multiply(dn, np.float32(2.0 ** (8 - s.bit_depth)), out=dn), out=dn)
            # camera.noise_std on a photon sensor: further noise of the electronics, grey levels.
            return cv2.add(out, self.bank.field(draws[1], shape, np.float32(self.noise_std)), dtype=cv2.CV_8U)
        # The same steps in fewer passes. Each is monotone, so clipping the electrons to the full well
        # before the gain and the rounding clips the rounded counts to the full well's count instead;
        # the 8 most significant bits of an integer count n are floor(n a) = round(n a - (1 - a) / 2)
        # for a = 2^(8 - bits), all exact in float32, as cv2's saturating cast rounds it.
        k = np.float32(s.gain * top / s.full_well)
        dn = np.multiply(electrons, k, out=electrons)
        np.rint(dn, out=dn)
        np.clip(dn, 0.0, min(float(np.rint(np.float32(s.full_well) * k)), float(top)), out=dn)
        a = 2.0 ** (8 - s.bit_depth)
        return cv2.convertScaleAbs(dn, alpha=a, beta=-(1.0 - a) / 2.0 if a < 1.0 else 0.0)

    def _electrons(self, radiance: np.ndarray, draw: Draw) -> np.ndarray:
        """A photon sensor's electrons with their shot and read noise, float32 (a new array)."""
        return self._electrons_of(radiance, self._light, self.bank.values_of(draw, radiance.shape), draw[1])

    def _mean_and_spread(self, img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The mean electrons of a radiance (times its light) and their noise's standard deviation, e-."""
        s = self.sensor
        electrons = np.multiply(img, np.float32(s.exposure * s.full_well / 255.0))
        # Shot noise (Poisson, variance = mean) in its Gaussian limit, exact to < 1 % above ~100 e-
        # (the darkest part here holds several hundred), plus read noise: one draw of the summed variance.
        spread = np.add(electrons, np.float32(s.read_noise**2))
        np.sqrt(spread, out=spread)
        return electrons, spread

    def _electrons_of(self, part: np.ndarray, light: np.ndarray | None, bank: np.ndarray, sign: int) -> np.ndarray:
        """The electrons of a radiance (a frame or a box of it) lit by ``light``, its noise the bank
        values ``bank`` times ``sign``; in place where it can (each temporary costs as much as an operation)."""
        electrons, noise = self._mean_and_spread(part if light is None else part * light)
        if sign < 0:
            np.negative(noise, out=noise)
        electrons += np.multiply(noise, bank, out=noise)
        return electrons

    def _electrons_over(self, background: float, radiance: np.ndarray, draw: Draw, boxes) -> np.ndarray:
        """:meth:`_electrons` of a radiance that is ``background`` outside ``boxes``: the background's
        electrons and noise scale from maps kept per background level, the boxes computed."""
        if self._maps is None or self._maps[0] != background:
            lit = np.full(radiance.shape, background, np.float32) if self._light is None else np.float32(background) * self._light
            e0, spread = self._mean_and_spread(lit)
            self._maps = (background, e0, spread, np.negative(spread))
        _, e0, spread, negative = self._maps
        sign = draw[1]
        bank = self.bank.values_of(draw, radiance.shape)
        # Into a frame kept for it: a fresh 4 MB array costs its page faults, more than the multiply.
        if self._work is None or self._work.shape != radiance.shape:
            self._work = np.empty(radiance.shape, np.float32)
        electrons = np.multiply(spread if sign > 0 else negative, bank, out=self._work)
        electrons += e0
        for x0, y0, x1, y1 in boxes:
            light = None if self._light is None else self._light[y0:y1, x0:x1]
            electrons[y0:y1, x0:x1] = self._electrons_of(radiance[y0:y1, x0:x1], light, bank[y0:y1, x0:x1], sign)
        return electrons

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
