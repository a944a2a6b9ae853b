"""Checks of continuum/shared/metrics.py on hand-checkable signals (SciPy style: tiny inputs, known answers)."""
import json
import math

import numpy as np
import pytest

from continuum.shared import metrics
from continuum.shared.errors import TrackvibError


# ----------------------------------------------------------------------------- peak
def test_peak_of_a_sampled_resonance_curve_vs_its_exact_peak():
    # SDOF displacement FRF |H| = 1/sqrt((1 - r^2)^2 + (2 zeta r)^2), r = f/f0: exact peak at
    # r = sqrt(1 - 2 zeta^2), height 1 / (2 zeta sqrt(1 - zeta^2))
    f0, zeta = 3.7, 0.05
    f = np.linspace(0.0, 14.0, 281)              # the quick Fig 8 grid: 0.05 Hz steps
    r = f / f0
    h = 1.0 / np.sqrt((1 - r ** 2) ** 2 + (2 * zeta * r) ** 2)
    fp, hp = metrics.refined_peak(f, h)
    f_exact = f0 * math.sqrt(1 - 2 * zeta ** 2)
    h_exact = 1.0 / (2 * zeta * math.sqrt(1 - zeta ** 2))
    assert fp == pytest.approx(f_exact, abs=2e-3)          # grid step 0.05 Hz: refined 25x better
    assert hp == pytest.approx(h_exact, rel=2e-3)
    k = int(np.argmax(h))                                  # better than the grid maximum
    assert abs(fp - f_exact) < abs(f[k] - f_exact) and abs(hp - h_exact) < abs(h[k] - h_exact)


def test_peak_is_exact_for_a_gaussian_and_uses_magnitudes():
    x = np.linspace(0.0, 10.0, 101)
    y = 3.0 * np.exp(-((x - 4.237) / 1.3) ** 2) * np.exp(0.7j)
    xp, yp = metrics.refined_peak(x, y)
    assert xp == pytest.approx(4.237, rel=1e-12)
    assert yp == pytest.approx(3.0, rel=1e-12)


def test_peak_at_the_grid_end_or_beside_a_zero_is_the_grid_value():
    x = np.linspace(0.0, 1.0, 11)
    assert metrics.refined_peak(x, x) == (1.0, 1.0)
    y = np.zeros(11)
    y[5] = 2.0
    assert metrics.refined_peak(x, y) == (0.5, 2.0)


def test_reference_sets_use_the_metrics_peak_rule():
    from comparisons import reference
    from comparisons.studies import forced
    assert reference._peak is metrics.refined_peak
    assert forced.refined_peak is metrics.refined_peak


# ----------------------------------------------------------------------------- RMS, energy
def test_rms_of_a_sine_is_amplitude_over_root_two():
    t = np.arange(0.0, 2.0, 1e-3)                  # 10 whole periods of 5 Hz
    assert metrics.rms(0.3 * np.sin(2 * np.pi * 5.0 * t)) == pytest.approx(0.3 / math.sqrt(2), rel=1e-9)
    two = np.stack([np.sin(2 * np.pi * 5.0 * t), 2 * np.cos(2 * np.pi * 5.0 * t)])
    np.testing.assert_allclose(metrics.rms(two, axis=1), [1 / math.sqrt(2), 2 / math.sqrt(2)], rtol=1e-9)


def test_white_noise_of_known_variance():
    rng = np.random.default_rng(1)
    sigma = 0.02
    t = np.arange(200_000) / 200.0
    x = sigma * rng.standard_normal(t.size)
    assert metrics.rms(x) == pytest.approx(sigma, rel=1e-2)
    # flat PSD: the variance is spread uniformly over 0 .. fs/2 = 100 Hz
    f, p = metrics.psd(t, x)
    assert np.trapezoid(p, f) == pytest.approx(sigma ** 2, rel=2e-2)
    assert metrics.band_energy_fraction(t, x, 25.0) == pytest.approx(0.25, abs=0.01)


def test_band_energy_of_a_two_tone_signal():
    t = np.arange(0.0, 90.0, 1.0 / 200.0)          # the bump-course record: 90 s at 200 Hz
    a1, a2 = 0.03, 0.01                             # variances a^2/2: fractions 0.9 and 0.1
    x = 0.5 + a1 * np.sin(2 * np.pi * 3.7 * t) + a2 * np.sin(2 * np.pi * 25.0 * t)
    assert metrics.band_energy_fraction(t, x, 5.0) == pytest.approx(0.9, abs=2e-3)
    assert metrics.band_energy_fraction(t, x, 40.0, f_min_hz=20.0) == pytest.approx(0.1, abs=2e-3)
    assert math.isnan(metrics.band_energy_fraction(t, np.ones_like(t), 5.0))


# ----------------------------------------------------------------------------- harmonic
def test_first_harmonic_amplitude_of_a_sine_with_noise():
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 4.0, 1e-3)
    x = 0.2 + 0.05 * np.cos(2 * np.pi * 7.0 * t + 1.1) + 0.01 * rng.standard_normal(t.size)
    # least-squares amplitude error ~ sigma sqrt(2/N) = 2e-4
    assert metrics.first_harmonic_amplitude(t, x, 7.0) == pytest.approx(0.05, abs=1e-3)
    # a transient before start_s is excluded; columns are fitted independently
    y = np.stack([x + 0.4 * np.exp(-8 * t), 2 * x], axis=1)
    amp = metrics.first_harmonic_amplitude(t, y, 7.0, start_s=2.0)
    np.testing.assert_allclose(amp, [0.05, 0.10], atol=2e-3)


def test_first_harmonic_window_needs_a_whole_period():
    t = np.arange(0.0, 1.0, 1e-3)
    with pytest.raises(TrackvibError, match="whole pitch period"):
        metrics.first_harmonic_amplitude(t, np.sin(t), 0.5, start_s=0.2)


# ----------------------------------------------------------------------------- relative error
def test_relative_error_sign_is_model_minus_reference_over_reference():
    assert metrics.relative_error(1.1, 1.0) == pytest.approx(0.1)       # model high: positive
    assert metrics.relative_error(0.9, 1.0) == pytest.approx(-0.1)      # model low: negative
    for bad in ((1.0, 0.0), (1.0, None), (None, 1.0), (1.0, float("nan"))):
        assert math.isnan(metrics.relative_error(*bad))


# ----------------------------------------------------------------------------- JSON
def test_json_clean_on_nan_inf_and_numpy_types():
    obj = {"a": float("nan"), "b": [np.float64(1.5), np.inf, -np.inf], "c": np.arange(3),
           "d": (np.int64(2), np.bool_(True)), 3: np.float32(0.25), "e": {"f": np.array([[1.0, np.nan]])},
           "g": None, "h": "text"}
    out = metrics.json_clean(obj)
    text = json.dumps(out, allow_nan=False)
    assert json.loads(text) == {"a": None, "b": [1.5, None, None], "c": [0, 1, 2], "d": [2, True], "3": 0.25,
                                "e": {"f": [[1.0, None]]}, "g": None, "h": "text"}
    assert type(out["c"][0]) is int and type(out["d"][1]) is bool and type(out["b"][0]) is float
