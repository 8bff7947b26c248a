"""The gap methods' resolution, measured with known sub-pixel jaw steps in rendered frames."""

from mvsim.schema import GapMethod
from mvsim.vision import resolution


def test_the_centre_point_method_resolves_finer_than_find_peaks(config):
    cfg = config()
    centre, peaks = resolution.measure(cfg, GapMethod.center_point), resolution.measure(cfg, GapMethod.find_peaks)
    res_um = 1.12  # dL/dP of the zoomed camera
    # Measured, not defined: the paper's 1/2 px and 1 px are bounds these must not exceed.
    assert centre.step_px is not None and centre.step_px <= 0.5 and centre.step_um <= 0.5 * res_um + 1e-3
    assert peaks.step_px is not None and peaks.step_px <= 1.0
    assert centre.step_px < peaks.step_px
    assert centre.noise_um == 0.0 and peaks.noise_um == 0.0  # a noise-free camera measures a scene the same way twice


def test_sensor_noise_coarsens_the_resolution_and_shows_as_measurement_noise(config):
    clean = resolution.measure(config(), GapMethod.center_point)
    noisy = resolution.measure(config("camera.noise_std=10"), GapMethod.center_point)
    assert noisy.noise_um > 0.01 and noisy.step_px > clean.step_px


def test_blur_lets_find_peaks_interpolate_between_pixels(config):
    sharp = resolution.measure(config(), GapMethod.find_peaks)
    blurred = resolution.measure(config("camera.blur_sigma=1"), GapMethod.find_peaks)
    assert blurred.step_px < sharp.step_px
