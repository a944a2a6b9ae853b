"""Dispersion law of a periodic chain of rigid pinned pitches, and the lambda/L_pitch crossing.

The closed form (issue 4, "Checks"; also verified against the exudyn chain in
``tests/multibody/test_rig.py::test_dispersion_law_of_the_periodic_chain``, which carries its
own copy) for a straight (g = 0) chain of rigid uniform pitches of mass m and pin spacing p, pinned
to each other with bending (torsional) springs k_t, under tension T::

    w^2 = (4 tan^2(x/2) / (m p^2)) (T p + 4 k_t sin^2(x/2)) / (1 + tan^2(x/2) / 3),   x = pi p / lambda

lambda is the paper's "distance between nodes" (sec 3.2): span mode n of an N-pitch span has
lambda = L / n = N p / n.  The factor 1 / (1 + tan^2/3) is the rotational inertia m p^2 / 12 of the
uniform bars.  Long-wave limit (x -> 0, m = rho p): w^2 -> (T k^2 + k_t p k^4) / rho with
k = pi / lambda, i.e. the taut string (k_t = 0) plus a beam of bending stiffness EI = k_t p.

The continuum's (string's) frequency for the same lambda is w_s = sqrt(T / rho) pi / lambda, so the
predicted continuum-vs-chain error is e = w_s / w_chain - 1 (negative: the chain is stiffer).

:func:`crossing_ratio` finds the lambda / L_pitch beyond which every sampled |e| stays below a
threshold (the paper's claim: within 10 % when lambda >= 2.5 L_pitch).

Units: SI (kg, m, N, N m/rad, rad/s).
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared.errors import TrackvibError, check_nonnegative, check_positive


def chain_omega_rad_s(lambda_over_pitch, tension_n: float, pitch_mass_kg: float, pitch_m: float,
                      bending_stiffness_nm_per_rad: float = 0.0):
    """Angular frequency of the periodic pinned chain at node distance lambda, rad/s.

    Parameters
    ----------
    lambda_over_pitch : float or array
        lambda / p (>= 1; lambda = distance between nodes).
    tension_n : float
        Tension T, N.
    pitch_mass_kg : float
        Mass m of one pitch, kg.
    pitch_m : float
        Pin spacing p, m.
    bending_stiffness_nm_per_rad : float
        k_t, N m/rad.
    """
    check_positive("tension_n", tension_n, "N")
    check_positive("pitch_mass_kg", pitch_mass_kg, "kg")
    check_positive("pitch_m", pitch_m, "m")
    kt = check_nonnegative("bending_stiffness_nm_per_rad (k_t)", bending_stiffness_nm_per_rad, "N m/rad")
    r = np.asarray(lambda_over_pitch, dtype=float)
    if np.any(r < 1.0):
        raise TrackvibError("lambda_over_pitch must be >= 1 (a mode has at most one node per pin)")
    x = math.pi / r
    t2 = np.tan(x / 2) ** 2
    w2 = 4 * t2 / (pitch_mass_kg * pitch_m ** 2) * (tension_n * pitch_m + 4 * kt * np.sin(x / 2) ** 2) / (1 + t2 / 3)
    return np.sqrt(w2)


def string_omega_rad_s(lambda_over_pitch, tension_n: float, density_kg_per_m: float, pitch_m: float):
    """Taut-string angular frequency sqrt(T/rho) pi / lambda, rad/s (lambda = ratio * p)."""
    r = np.asarray(lambda_over_pitch, dtype=float)
    return math.sqrt(tension_n / density_kg_per_m) * math.pi / (r * pitch_m)


def predicted_error(lambda_over_pitch, tension_n: float, pitch_m: float, bending_stiffness_nm_per_rad: float = 0.0):
    """Continuum-vs-chain frequency error e = w_string / w_chain - 1 predicted by the law.

    Independent of the mass per length (m = rho p cancels); depends on k_t only through
    k_t / (T p).
    """
    rho = 1.0  # cancels
    w_c = chain_omega_rad_s(lambda_over_pitch, tension_n, rho * pitch_m, pitch_m, bending_stiffness_nm_per_rad)
    return string_omega_rad_s(lambda_over_pitch, tension_n, rho, pitch_m) / w_c - 1.0


def crossing_ratio(lambda_over_pitch, errors, threshold: float) -> float:
    """lambda / L_pitch beyond which every sampled |e| is below ``threshold``.

    The samples are sorted by lambda / L_pitch; the last sample with |e| >= threshold and the
    sample that follows it bracket the crossing, interpolated linearly in (log ratio, log |e|)
    (|e| falls roughly as a power of lambda).  If no sample reaches the threshold the result is the
    smallest sampled ratio (the bound holds everywhere sampled, so the crossing is at or below it:
    reported as that ratio); if the largest-ratio sample still violates it, ``nan`` (not reached).

    Parameters
    ----------
    lambda_over_pitch, errors : array_like (same length)
        Samples of lambda / L_pitch (> 0) and the signed or absolute errors.
    threshold : float
        |e| threshold (> 0), e.g. 0.10.
    """
    thr = check_positive("threshold", threshold)
    r = np.asarray(lambda_over_pitch, dtype=float).ravel()
    e = np.abs(np.asarray(errors, dtype=float).ravel())
    if r.shape != e.shape or r.size == 0:
        raise TrackvibError("lambda_over_pitch and errors must be non-empty and of equal length")
    if np.any(~np.isfinite(r)) or np.any(r <= 0) or np.any(~np.isfinite(e)):
        raise TrackvibError("lambda_over_pitch must be finite and > 0, errors finite")
    order = np.lexsort((-e, r))  # by ratio; at equal ratio the largest error first
    r, e = r[order], e[order]
    bad = np.nonzero(e >= thr)[0]
    if bad.size == 0:
        return float(r[0])
    i = int(bad[-1])
    if i == r.size - 1:
        return float("nan")
    r0, r1, e0, e1 = r[i], r[i + 1], e[i], e[i + 1]
    if r1 == r0:
        return float(r0)
    if e1 <= 0.0:
        return float(r0 + (r1 - r0) * (e0 - thr) / (e0 - e1)) if e0 > e1 else float(r1)
    lr0, lr1, le0, le1 = math.log(r0), math.log(r1), math.log(e0), math.log(e1)
    t = (le0 - math.log(thr)) / (le0 - le1)
    return float(math.exp(lr0 + t * (lr1 - lr0)))


def predicted_crossing_ratio(threshold: float, tension_n: float, pitch_m: float,
                             bending_stiffness_nm_per_rad: float = 0.0) -> float:
    """Largest lambda / L_pitch in [1, 1e4] at which the law's |e| equals ``threshold``.

    |e| is not monotonic near lambda = p (for k_t = 0 it peaks at ~17 % near lambda = 1.2 p and is
    9.3 % at lambda = p), so the crossing is bracketed on a fine log grid from the long-wave end
    and refined by Brent's method.  Returns 1.0 if |e| < threshold on the whole range, nan if the
    threshold is still exceeded at 1e4 pitches.
    """
    from scipy.optimize import brentq

    thr = check_positive("threshold", threshold)

    def g(log_r):
        return abs(float(predicted_error(math.exp(log_r), tension_n, pitch_m, bending_stiffness_nm_per_rad))) - thr

    grid = np.linspace(0.0, math.log(1e4), 2001)
    vals = np.array([g(v) for v in grid])
    above = np.nonzero(vals >= 0)[0]
    if above.size == 0:
        return 1.0
    i = int(above[-1])
    if i == grid.size - 1:
        return float("nan")
    return float(math.exp(brentq(g, grid[i], grid[i + 1], xtol=1e-13)))
