"""The sensor's exposure against its model written out step by step (EMVA 1288's linear model)."""

from __future__ import annotations

import numpy as np
import pytest

from mvsim.imaging.sensor import Exposure
from mvsim.schema import IlluminationConfig, SensorConfig


def _reference(exposure: Exposure, radiance: np.ndarray, draws) -> np.ndarray:
    """The frame by the model's steps, one full-frame float32 operation each."""
    s, bank = exposure.sensor, exposure.bank
    n = radiance.size
    img = radiance if exposure.illumination is None else radiance * exposure._light

    def noise(draw, scale):
        offset, sign = draw
        return np.float32(sign) * scale * bank.values[offset : offset + n].reshape(radiance.shape)

    if s is None:
        if exposure.noise_std > 0:
            img = img + noise(draws[0], np.float32(exposure.noise_std))
        return np.clip(np.rint(img), 0, 255).astype(np.uint8)
    electrons = img * np.float32(s.exposure * s.full_well / 255.0)
    electrons = electrons + noise(draws[0], np.sqrt(electrons + np.float32(s.read_noise**2)))
    electrons = np.clip(electrons, 0.0, np.float32(s.full_well))
    top = float(2**s.bit_depth - 1)
    dn = np.clip(np.rint(electrons * np.float32(s.gain * top / s.full_well)), 0.0, top)
    out = np.floor(dn * np.float32(2.0 ** (8 - s.bit_depth)))
    if exposure.noise_std > 0:
        out = out + noise(draws[1], np.float32(exposure.noise_std))
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def _scene(rng, shape, background):
    """A radiance that is ``background`` but in two boxes, one dark, one bright."""
    radiance = np.full(shape, background, np.float32)
    boxes = [(5, 7, 40, 30), (50, 20, 77, 61)]
    for (x0, y0, x1, y1), level in zip(boxes, (20.0, 250.0)):
        radiance[y0:y1, x0:x1] = rng.uniform(level - 20.0, min(level + 20.0, 255.0), (y1 - y0, x1 - x0))
    return radiance, boxes


@pytest.mark.parametrize("bits", [8, 10, 12, 16])
@pytest.mark.parametrize("noise_std", [0.0, 3.0])
@pytest.mark.parametrize("lit", [False, True])
def test_a_photon_sensor_exposes_as_its_model_says_with_or_without_the_background_maps(bits, noise_std, lit):
    rng = np.random.default_rng(bits)
    light = IlluminationConfig(vignetting=0.15, gradient=0.05) if lit else None
    for gain, exposure_level in ((2.0, 0.5), (1.0, 1.0), (7.3, 0.9)):  # the last saturates
        sensor = SensorConfig(model="photon", full_well=10500.0, read_noise=2.4, bit_depth=bits, gain=gain, exposure=exposure_level)
        exposure = Exposure((80, 64), noise_std, sensor, light, 11)
        for _ in range(3):
            radiance, boxes = _scene(rng, (64, 80), 200.0)
            draws = exposure.draws(rng)
            want = _reference(exposure, radiance, draws)
            np.testing.assert_array_equal(exposure.expose(radiance, draws), want)
            np.testing.assert_array_equal(exposure.expose(radiance, draws, boxes, 200.0), want)


@pytest.mark.parametrize("lit", [False, True])
def test_gaussian_noise_exposes_as_its_model_says(lit):
    rng = np.random.default_rng(1)
    exposure = Exposure((80, 64), 10.0, None, IlluminationConfig(vignetting=0.15, gradient=0.05) if lit else None, 3)
    radiance, _ = _scene(rng, (64, 80), 240.0)  # noise reaches past 255 and below 0
    for _ in range(5):
        draws = exposure.draws(rng)
        np.testing.assert_array_equal(exposure.expose(radiance, draws), _reference(exposure, radiance, draws))


def test_the_background_maps_follow_the_background():
    rng = np.random.default_rng(2)
    sensor = SensorConfig(model="photon", full_well=10500.0, read_noise=2.4, bit_depth=12, gain=2.0, exposure=0.5)
    exposure = Exposure((80, 64), 0.0, sensor, None, 5)
    for background in (200.0, 120.0, 200.0):
        radiance, boxes = _scene(rng, (64, 80), background)
        draws = exposure.draws(rng)
        np.testing.assert_array_equal(exposure.expose(radiance, draws, boxes, background), _reference(exposure, radiance, draws))
