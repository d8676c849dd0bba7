"""Road inputs (issue 5, item 2): ISO 8608 random profiles, bumps, steps."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from airsusp.errors import ParameterError
from airsusp.excitation import Sampled
from airsusp.roads import (
    ISO8608_CLASSES,
    bump_road,
    iso8608_class_limits,
    iso8608_profile,
    iso8608_psd,
    parse_road,
    step_road,
)

# ISO 8608:2016 classification: geometric mean of G_d(n0) per class, in 1e-6 m^3,
# at n0 = 0.1 cycles/m, waviness w = 2 (typed in from the standard's class table).
ISO8608_MEANS = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384,
                 "G": 65536, "H": 262144}


def test_class_table_is_the_standards():
    assert {k: v * 1e-6 for k, v in ISO8608_MEANS.items()} == pytest.approx(ISO8608_CLASSES)
    # Class limits are a factor 2 around the mean (ISO 8608: B is 32e-6 .. 128e-6 m^3).
    assert iso8608_class_limits("B") == pytest.approx((32e-6, 128e-6))
    assert iso8608_class_limits("a")[0] == 0.0
    assert iso8608_class_limits("H")[1] == np.inf


def _fit_psd(road: Sampled, speed: float, band=(0.03, 2.0)):
    """Fit log G_d = log G_d(n0) - w log(n/n0) to a Welch estimate of the profile's PSD.

    Independent of the generator: Welch's averaged, Hann-windowed periodogram
    against distance, averaged in one-third-octave bands as ISO 8608 smooths
    measured spectra, then a least-squares line in log-log coordinates.
    """
    time, displacement, _ = road.arrays()
    step = speed * (time[1] - time[0])
    n, psd = signal.welch(displacement[:-1], fs=1.0 / step, nperseg=2 ** 13)
    edges = 0.1 * 2.0 ** (np.arange(-12, 15) / 3.0)
    centres, levels = [], []
    for low, high in zip(edges[:-1], edges[1:], strict=True):
        inside = (n >= low) & (n < high)
        if low >= band[0] and high <= band[1] and inside.any():
            centres.append(np.sqrt(low * high))
            levels.append(psd[inside].mean())
    slope, intercept = np.polyfit(np.log(np.array(centres) / 0.1), np.log(levels), 1)
    return np.exp(intercept), -slope


@pytest.mark.parametrize("road_class, seed", [("A", 0), ("C", 1), ("C", 7), ("H", 2)])
def test_fitted_psd_recovers_class_unevenness_and_waviness(road_class, seed):
    speed = 20.0
    road = iso8608_profile(road_class, speed, 60.0, seed=seed, fade_in=0.0)
    unevenness, waviness = _fit_psd(road, speed)
    # ISO 8608: G_d(n0) = the class's geometric mean, w = 2.
    assert unevenness == pytest.approx(ISO8608_CLASSES[road_class], rel=0.10)
    assert waviness == pytest.approx(2.0, abs=0.08)
    low, high = iso8608_class_limits(road_class)
    assert low < unevenness < high


def test_profile_variance_is_the_integral_of_the_psd():
    # Closed form: int_{n1}^{n2} G0 (n/n0)^-2 dn = G0 n0^2 (1/n1 - 1/n2).
    # The road is L = 25 m/s * 80 s = 2000 m, lines every 1/L = 5e-4 cycles/m;
    # the band edges sit half-way between lines, so the lines' cells tile
    # [n1, n2] and the sum of the line variances is the integral up to the
    # midpoint rule's O(dn^2) error.
    speed, n1, n2 = 25.0, 0.01125, 2.83025
    road = iso8608_profile("D", speed, 80.0, seed=4, fade_in=0.0, band=(n1, n2))
    _, z, _ = road.arrays()
    expected = 1024e-6 * 0.1 ** 2 * (1 / n1 - 1 / n2)
    assert np.var(z[:-1]) == pytest.approx(expected, rel=5e-3)


def test_profile_is_reproducible_and_seeded():
    a = iso8608_profile("C", 20.0, 5.0, seed=3).arrays()
    b = iso8608_profile("C", 20.0, 5.0, seed=3).arrays()
    c = iso8608_profile("C", 20.0, 5.0, seed=4).arrays()
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a[1], c[1])


def test_fade_is_the_window_product_over_the_whole_grid_to_the_bit():
    # The fade multiplies only the samples before fade_in; the result must be
    # the documented product z w, z' w + z w' over every sample, with the
    # window 1 (and its rate 0) after fade_in, signed zeros included.
    faded = iso8608_profile("C", 20.0, 3.0, seed=5, fade_in=0.8).arrays()
    t, z, v = iso8608_profile("C", 20.0, 3.0, seed=5, fade_in=0.0).arrays()
    inside = t < 0.8
    window = np.ones_like(t)
    rate = np.zeros_like(t)
    window[inside] = 0.5 * (1.0 - np.cos(np.pi * t[inside] / 0.8))
    rate[inside] = 0.5 * np.pi / 0.8 * np.sin(np.pi * t[inside] / 0.8)
    for got, want in ((faded[1], z * window), (faded[2], v * window + z * rate)):
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(want))


def test_profile_velocity_is_the_time_derivative_and_fade_starts_at_rest():
    road = iso8608_profile("C", 20.0, 4.0, seed=1, fade_in=1.0)
    t, z, v = road.arrays()
    assert z[0] == 0.0 and v[0] == 0.0
    # Central differences of z against the analytic velocity: O(dt^2) close.
    central = (z[2:] - z[:-2]) / (t[2:] - t[:-2])
    assert np.max(np.abs(central - v[1:-1])) < 0.01 * np.max(np.abs(v))
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(4.0)


def test_psd_function_and_errors():
    assert iso8608_psd(0.1, "C") == pytest.approx(256e-6)
    assert iso8608_psd(0.2, "C") == pytest.approx(64e-6)  # (0.2/0.1)^-2 = 1/4
    with pytest.raises(ParameterError, match="road_class"):
        iso8608_psd(0.1, "Z")
    with pytest.raises(ParameterError, match="spatial_frequency"):
        iso8608_psd(0.0)
    with pytest.raises(ParameterError, match="speed"):
        iso8608_profile("C", -1.0, 5.0)
    with pytest.raises(ParameterError, match="sample_rate"):
        iso8608_profile("C", 20.0, 5.0, sample_rate=100.0)
    with pytest.raises(ParameterError, match="seed"):
        iso8608_profile("C", 20.0, 5.0, seed=1.5)


@settings(max_examples=25, deadline=None)
@given(height=st.floats(0.005, 0.2) | st.floats(-0.2, -0.005),
       length=st.floats(0.1, 5.0), speed=st.floats(1.0, 40.0))
def test_bump_geometry(height, length, speed):
    start = 0.5
    passage = length / speed
    for shape, area in (("half-sine", 2.0 / np.pi), ("cosine", 0.5)):
        road = bump_road(shape, height, length, speed, start + passage + 1.0, start=start)
        t, z, v = road.arrays()
        assert np.all(np.diff(t) > 0)
        middle = np.interp(start + passage / 2, t, z)
        assert middle == pytest.approx(height, rel=1e-4)  # peak at mid-length
        outside = (t < start - 1e-12) | (t > start + passage + 1e-12)
        assert np.all(z[outside] == 0.0) and np.all(v[outside] == 0.0)
        # No two samples closer than the bump's own spacing (passage / 400, or
        # the 1 ms of the default rate for a long bump).
        assert np.min(np.diff(t)) >= 0.99 * min(passage / 400, 1e-3)
        # Closed forms: int z dt = (2/pi) H L / v (half-sine), H L / (2 v) (cosine).
        assert np.trapezoid(z, t) == pytest.approx(area * height * passage, rel=1e-3)
        # The velocity integrates back to the displacement (to pi H / 800 for the
        # half-sine, whose velocity step is spread over one interval).
        rebuilt = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        bound = np.pi / 800 * 1.01 if shape == "half-sine" else 1e-4
        assert np.max(np.abs(rebuilt - z)) < bound * abs(height)


def test_half_sine_slope_jump_and_cosine_smoothness():
    h, length, speed = 0.05, 0.5, 10.0
    t, z, v = bump_road("half-sine", h, length, speed, 2.0, start=0.5).arrays()
    entry = np.searchsorted(t, 0.5)
    assert v[entry] == pytest.approx(np.pi * h * speed / length)  # slope jump pi H v / L
    t, z, v = bump_road("versine", h, length, speed, 2.0).arrays()
    assert np.max(np.abs(np.diff(v))) < 0.02 * np.pi * h * speed / length


def test_step_geometry():
    t, z, v = step_road(0.04, 10.0, 2.0, rise=0.2, start=0.3).arrays()
    assert z[-1] == pytest.approx(0.04)
    assert np.interp(0.3 + 0.01, t, z) == pytest.approx(0.02)  # half height at half rise
    assert np.max(v) == pytest.approx(0.5 * np.pi * 0.04 * 10.0 / 0.2, rel=1e-4)
    assert np.all(z[t < 0.3] == 0.0) and np.all(z[t > 0.32] == pytest.approx(0.04))


def test_parse_road_syntax():
    a = parse_road("iso8608:C", 20.0, 3.0, seed=2).arrays()
    b = iso8608_profile("C", 20.0, 3.0, seed=2).arrays()
    np.testing.assert_array_equal(a[1], b[1])
    bump = parse_road("bump:half-sine:0.05:0.5", 10.0, 2.0).arrays()
    assert bump[1].max() == pytest.approx(0.05, rel=1e-4)
    cosine = parse_road("bump:cosine:0.03:1.0", 10.0, 2.0).arrays()
    assert cosine[1].max() == pytest.approx(0.03, rel=1e-4)
    step = parse_road("step:0.02:0.3", 10.0, 2.0).arrays()
    assert step[1][-1] == pytest.approx(0.02)
    for bad in ("iso8608", "iso8608:Q", "bump:square:0.05:0.5", "bump:half-sine:0.05",
                "bump:half-sine:x:0.5", "step:", "gravel"):
        with pytest.raises(ParameterError):
            parse_road(bad, 10.0, 2.0)
    with pytest.raises(ParameterError, match="duration"):
        parse_road("bump:half-sine:0.05:50", 10.0, 2.0)  # bump longer than the run
