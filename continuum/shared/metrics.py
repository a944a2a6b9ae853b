"""Metrics shared by every study and both models: peaks, harmonics, errors, energies, JSON.

One definition of each measure the benchmark reports, below both models (the running multibody
track fits harmonics with it too), so that a number called "peak", "first-harmonic amplitude" or
"relative error" means the same thing in every table, reference set and test.

Contents
--------
- :func:`refined_peak` -- peak of a sampled resonance curve (log-parabola through 3 samples).
- :func:`first_harmonic_amplitude` -- least-squares amplitude of one harmonic (steady state).
- :func:`relative_error` -- (model - reference) / reference, as a fraction.
- :func:`rms`, :func:`psd`, :func:`band_energy_fraction` -- signal size and spectral split.
- :func:`json_clean` -- results made strict-JSON (nan/inf -> None, numpy -> Python).
"""
from __future__ import annotations

import json
import math

import numpy as np

from .errors import TrackvibError


# ----------------------------------------------------------------------------- peaks
def refined_peak(x, y) -> tuple:
    """Peak of a sampled curve |y(x)|, refined by a parabola through log|y| at 3 samples.

    The rule of the benchmark (one rule for the frozen references, the forced, sensitivity and
    paper-reproduction studies).  Why the log-parabola: a damped resonance peak
    |H| ~ 1 / sqrt((f0^2 - f^2)^2 + (2 zeta f0 f)^2) is much closer to a Gaussian (a parabola in
    log|y|) than to a parabola in |y| near its top, so the log fit is the more accurate of the
    two 3-point rules on a coarse grid and it is exact for a Gaussian; it is continuous in the
    data (no jump when the grid maximum moves by one sample); and it is the rule the frozen
    reference sets of ``data/reference/`` were made with, so they stay valid unchanged.

    Parameters
    ----------
    x : array_like, shape (n,)
        Abscissa (Hz, mph, ...), uniformly spaced for the refinement.
    y : array_like, shape (n,)
        Samples (real or complex); their magnitudes are used.

    Returns
    -------
    (x_peak, y_peak) : tuple of float
        Location (units of ``x``) and height (units of ``y``) of the refined maximum.  The grid
        maximum itself when it lies at an end of the grid, when the grid is not uniform around
        it, when a neighbour is zero, or when log|y| is not concave there.
    """
    y = np.abs(np.asarray(y))
    x = np.asarray(x, dtype=float)
    i = int(np.argmax(y))
    if i == 0 or i == y.size - 1 or np.any(y[i - 1:i + 2] <= 0):
        return float(x[i]), float(y[i])
    ly = np.log(y[i - 1:i + 2])
    h = x[i + 1] - x[i]
    denom = ly[0] - 2 * ly[1] + ly[2]
    if denom >= 0 or abs(x[i] - x[i - 1] - h) > 1e-9 * abs(h):
        return float(x[i]), float(y[i])
    d = 0.5 * (ly[0] - ly[2]) / denom
    return float(x[i] + d * h), float(math.exp(ly[1] - 0.25 * (ly[0] - ly[2]) * d))


# ----------------------------------------------------------------------------- harmonics
def whole_periods_window(time_s, frequency_hz, start_s) -> np.ndarray:
    """Boolean mask of the samples covering the largest whole number of periods of
    ``frequency_hz`` (Hz) that ends at the last sample and starts after ``start_s`` (s).

    Raises
    ------
    TrackvibError
        When no whole period fits after ``start_s``.
    """
    t = np.asarray(time_s, float)
    period = 1.0 / frequency_hz
    n_per = math.floor((t[-1] - start_s) / period)
    if n_per < 1:
        raise TrackvibError(f"steady window after {start_s:g} s holds no whole pitch period ({period:.4g} s)")
    return t >= t[-1] - n_per * period - 1e-12


def first_harmonic_amplitude(time_s, signal, frequency_hz, start_s=None):
    """Amplitude of the ``frequency_hz`` component of a signal, by least squares on [1, cos, sin].

    Parameters
    ----------
    time_s : array_like, shape (T,)
        Sample times, s.
    signal : array_like, shape (T,) or (T, k)
        One signal or k signals as columns (any unit).
    frequency_hz : float
        The harmonic's frequency, Hz (e.g. the pitch-passing frequency).
    start_s : float, optional
        Steady-state start, s: the fit then covers the whole periods after it
        (:func:`whole_periods_window`).  None: every sample given (the caller windowed them).

    Returns
    -------
    float or ndarray of shape (k,)
        Amplitude (>= 0, unit of ``signal``) of the harmonic; the mean is fitted and removed.
    """
    t = np.asarray(time_s, float)
    y = np.asarray(signal, float)
    if start_s is not None:
        m = whole_periods_window(t, frequency_hz, start_s)
        t, y = t[m], y[m]
    w = 2 * math.pi * frequency_hz * t
    a = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    amp = np.hypot(coef[1], coef[2])
    return float(amp) if y.ndim == 1 else amp


# ----------------------------------------------------------------------------- errors
def relative_error(model, reference) -> float:
    """Signed relative error (model - reference) / reference, as a fraction (0.05 = 5 % high).

    Computed as ``model / reference - 1``.  nan when either value is missing (None) or not
    finite, or the reference is 0.
    """
    if model is None or reference is None or not np.isfinite(reference) or reference == 0:
        return float("nan")
    return float(model / reference - 1.0)


# ----------------------------------------------------------------------------- signals
def rms(signal, axis=-1):
    """Root mean square sqrt(mean(x^2)) along ``axis`` (unit of the signal); a float for 1-D input.

    A sine of amplitude A over whole periods has RMS A / sqrt(2).
    """
    x = np.asarray(signal, float)
    out = np.sqrt(np.mean(x ** 2, axis=axis))
    return float(out) if np.ndim(out) == 0 else out


def psd(time_s, signal, segment_s=10.0):
    """Welch one-sided power spectral density (Hann window, 50 % overlap).

    Parameters
    ----------
    time_s : array_like, shape (T,)
        Uniform sample times, s.
    signal : array_like, shape (T,)
        The signal (unit u).
    segment_s : float
        Welch segment length, s (at least 16 samples, at most the whole record).

    Returns
    -------
    (f_hz, psd) : tuple of ndarray
        Frequencies, Hz, and the density, u^2/Hz.
    """
    from scipy.signal import welch
    t = np.asarray(time_s, float)
    fs = 1.0 / (t[1] - t[0])
    nper = int(min(t.size, max(16, round(segment_s * fs))))
    return welch(np.asarray(signal, float), fs=fs, nperseg=nper)


def band_energy_fraction(time_s, signal, f_max_hz, f_min_hz=0.0, segment_s=10.0) -> float:
    """Fraction of a signal's variance in the band [f_min_hz, f_max_hz] (Hz), from its Welch PSD.

    The mean is removed first; the fraction is the trapezoidal integral of the PSD over the band
    divided by its integral over all frequencies (nan for a constant signal).
    """
    x = np.asarray(signal, float)
    f, p = psd(time_s, x - np.mean(x), segment_s)
    total = np.trapezoid(p, f)
    band = (f >= f_min_hz) & (f <= f_max_hz)
    return float(np.trapezoid(p[band], f[band]) / total) if total > 0 else float("nan")


# ----------------------------------------------------------------------------- JSON
def _json_key(key) -> str:
    """A mapping key as ``json.dumps`` spells it (non-str keys become strings)."""
    if isinstance(key, str):
        return key
    if hasattr(key, "item"):
        key = key.item()
    if isinstance(key, bool):
        return "true" if key else "false"
    if key is None:
        return "null"
    if isinstance(key, float):
        return repr(key)
    return str(key)


def json_clean(obj):
    """``obj`` made strict JSON: the one cleaner of results.json and every ``--json`` result.

    Mappings -> dicts with string keys; lists, tuples and numpy arrays -> lists; numpy scalars ->
    Python ``int``/``float``/``bool``; non-finite floats (nan, +-inf) -> None; other objects that
    JSON cannot hold -> ``str(obj)``.  The output passes ``json.dumps(..., allow_nan=False)``.
    """
    if isinstance(obj, dict):
        return {_json_key(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [json_clean(v) for v in obj]
    if isinstance(obj, (np.generic,)) and not isinstance(obj, (np.str_, np.bytes_)):
        obj = obj.item()
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, complex):
        return str(obj)
    try:
        json.dumps(obj, allow_nan=False)
        return obj
    except (TypeError, ValueError):
        return str(obj)
