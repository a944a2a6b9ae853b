"""The span element of paper sec 2, eqs (1)-(12), its closed forms and the dynamic-stretching variant.

A span of chord length L, mass per length rho, static tension P0, axial stiffness EA and
equilibrium curvature K = rho g cos(theta) / P0 (shallow parabola on the chord, theta the chord
inclination).  S in [0, L] runs along the span; U(S) is the longitudinal (tangential) and V(S)
the transverse displacement, V positive towards the centre of equilibrium curvature (upwards
for a sagging span).  The dynamic strain is eq (15), eps = U' - K V, the dynamic tension EA eps.

Equations of motion, eqs (1)-(2) in dimensional form::

    EA (U' - K V)'              = rho U_tt          (1)
    P0 V'' + K EA (U' - K V)    = rho V_tt          (2)

*Quasi-static stretching* (the paper's model, eq (4)) drops rho U_tt: eps = F is uniform and,
for time dependence exp(i w t), eqs (9), (11), (12)::

    V(S) = A sin(aS) + B cos(aS) - C F,   a = w sqrt(rho/P0),   C = K EA / (rho w^2)
    U(S) = F S + K int_0^S V + G

*Dynamic stretching* keeps rho U_tt: a 4th-order system, written here as the first-order
system z' = M(w) z for the state z = (U, eps, V, V'), solved by the matrix exponential
(transfer matrix; no exponentially growing terms occur for track data, |k| L << 1 for the
evanescent branch).

Closed forms (Irvine & Caughey 1974, paper ref [10]) for a span fixed at both ends
(U = V = 0 at S = 0 and S = L), quasi-static stretching:

* antisymmetric modes at the taut-string values beta = 2 n pi,
* symmetric modes at the roots of tan(beta/2) = beta/2 - (4/lambda_I^2) (beta/2)^3,

with beta = w L sqrt(rho/P0) and Irvine's sag parameter, as this element defines it,

    irvine_lambda_sq = (K L)^2 EA / P0 = (rho g L cos(theta) / P0)^2 * L / (P0 L / EA).

(Irvine's L_e = L (1 + 8 (d/L)^2) is replaced by L: the element's linearised strain is measured on
the chord; for the track, 8 (d/L)^2 < 1e-3.)  ``irvine_lambda_sq`` is *not* the paper's lambda,
which is the distance between nodes of a mode (sec 3.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from .shared.errors import TrackvibError, check_finite, check_nonnegative, check_positive

STRETCHING = ("quasi-static", "dynamic")


def check_stretching(stretching: str) -> str:
    """Validate the stretching variant name ("quasi-static" or "dynamic")."""
    if stretching not in STRETCHING:
        raise TrackvibError(f"unknown stretching {stretching!r}; valid: {', '.join(STRETCHING)}")
    return stretching


@dataclass(frozen=True)
class SpanElement:
    """One free span of track (SI units).

    Parameters
    ----------
    length_m : float
        Chord length L between the end (tangent) points, m.
    tension_n : float
        Static tension P0, N.
    ea_n : float
        Axial stiffness EA, N.
    density_kg_per_m : float
        Mass per unit length rho, kg/m.
    curvature_per_m : float
        Equilibrium curvature K = rho g cos(theta) / P0, 1/m (>= 0; 0 is a taut string).
    """

    length_m: float
    tension_n: float
    ea_n: float
    density_kg_per_m: float
    curvature_per_m: float

    def __post_init__(self):
        check_positive("span length_m (span length)", self.length_m, "m")
        check_positive("tension_n (static tension P0)", self.tension_n, "N")
        check_positive("ea_n (EA)", self.ea_n, "N")
        check_positive("density_kg_per_m (rho)", self.density_kg_per_m, "kg/m")
        check_nonnegative("curvature_per_m (K)", self.curvature_per_m, "1/m")

    @classmethod
    def from_track(cls, track, tension_n: float, length_m: float, inclination_rad: float = 0.0):
        """Span of strand ``track`` (a :class:`continuum.shared.params.TrackProperties`).

        The curvature is K = rho g cos(theta) / P0 (paper sec 2, small-sag parabola).
        """
        tension_n = check_positive("tension_n (static tension P0)", tension_n, "N")
        theta = check_finite("inclination_rad", inclination_rad, "rad")
        if not abs(theta) < math.pi / 2:
            raise TrackvibError(f"inclination_rad must lie in (-1.5708, 1.5708) (in rad), got {theta!r}")
        curvature = track.density_kg_per_m * track.gravity_m_s2 * math.cos(theta) / tension_n
        return cls(length_m, tension_n, track.ea_n, track.density_kg_per_m, curvature)

    @property
    def transverse_wave_speed_m_s(self) -> float:
        """sqrt(P0 / rho), m/s."""
        return math.sqrt(self.tension_n / self.density_kg_per_m)

    @property
    def longitudinal_wave_speed_m_s(self) -> float:
        """sqrt(EA / rho), m/s."""
        return math.sqrt(self.ea_n / self.density_kg_per_m)

    @property
    def irvine_lambda_sq(self) -> float:
        """Irvine's sag parameter lambda_I^2 = (K L)^2 EA / P0 (dimensionless)."""
        return (self.curvature_per_m * self.length_m) ** 2 * self.ea_n / self.tension_n

    @property
    def sag_m(self) -> float:
        """Mid-span static sag K L^2 / 8 of the parabola, m."""
        return self.curvature_per_m * self.length_m ** 2 / 8.0


# ----------------------------------------------------------------------------- quasi-static solution
def wavenumber(span: SpanElement, omega_rad_s):
    """Transverse wavenumber a = w sqrt(rho / P0) of eq (12), 1/m."""
    return np.asarray(omega_rad_s) * math.sqrt(span.density_kg_per_m / span.tension_n)


def particular_coefficient(span: SpanElement, omega_rad_s):
    """C = K EA / (rho w^2) of eq (11): V contains -C F, m per unit strain."""
    w = np.asarray(omega_rad_s, dtype=float)
    return span.curvature_per_m * span.ea_n / (span.density_kg_per_m * w * w)


def quasi_static_fields(span: SpanElement, omega_rad_s: float, coefficients, s_m):
    """U, V and dynamic strain of the quasi-static solution, eqs (9), (11), (15).

    Parameters
    ----------
    span : SpanElement
    omega_rad_s : float or array
        Circular frequency w > 0, rad/s.
    coefficients : sequence (A, B, F, G)
        A, B, G in m; F the (uniform) dynamic strain, dimensionless. May be complex.
    s_m : array_like
        Positions S along the span, m.  ``omega_rad_s``, the coefficients and ``s_m`` broadcast
        (e.g. one mode per column: w and coefficients shaped (k,), s shaped (n, 1)).

    Returns
    -------
    (U, V, strain) : arrays of the broadcast shape (m, m, dimensionless).
    """
    a_coef, b_coef, f_coef, g_coef = coefficients
    s = np.asarray(s_m, dtype=float)
    a = wavenumber(span, omega_rad_s)
    c = particular_coefficient(span, omega_rad_s)
    sin, cos = np.sin(a * s), np.cos(a * s)
    v = a_coef * sin + b_coef * cos - c * f_coef
    int_v = a_coef * (1.0 - cos) / a + b_coef * sin / a - c * f_coef * s
    u = f_coef * s + span.curvature_per_m * int_v + g_coef
    strain = f_coef * np.ones_like(u)
    return u, v, strain


# ----------------------------------------------------------------------------- state-space form
def state_matrix(span: SpanElement, omega_rad_s, stretching: str = "dynamic"):
    """System matrix M(w) of z' = M z for z = (U, eps, V, V'), shape (..., 4, 4).

    ``U' = eps + K V``, ``eps' = -(rho w^2 / EA) U`` (0 for quasi-static stretching),
    ``V'' = -(K EA / P0) eps - (rho w^2 / P0) V``.
    """
    check_stretching(stretching)
    w2 = np.asarray(omega_rad_s, dtype=float) ** 2
    m = np.zeros(w2.shape + (4, 4))
    k, ea, p0, rho = span.curvature_per_m, span.ea_n, span.tension_n, span.density_kg_per_m
    m[..., 0, 1] = 1.0
    m[..., 0, 2] = k
    if stretching == "dynamic":
        m[..., 1, 0] = -rho * w2 / ea
    m[..., 2, 3] = 1.0
    m[..., 3, 1] = -k * ea / p0
    m[..., 3, 2] = -rho * w2 / p0
    return m


def _even_odd_parts(sq, s):
    """cosh(sqrt(sq) s) and sinh(sqrt(sq) s)/sqrt(sq), real, for real sq of either sign."""
    k = np.sqrt(np.abs(sq))
    ks = k * s
    pos = sq > 0
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        g = np.where(pos, np.cosh(ks), np.cos(ks))
        h = np.where(pos, np.sinh(ks), np.sin(ks)) / np.where(k > 0, k, 1.0)
    h = np.where(k * np.maximum(np.abs(s), 1e-300) < 1e-8, s * (1.0 + sq * s * s / 6.0), h)
    return g, h


def transfer_matrix(span: SpanElement, omega_rad_s, s_m, stretching: str = "dynamic"):
    """Transfer matrix exp(M(w) S): z(S) = T z(0), for z = (U, eps, V, V').

    ``omega_rad_s`` and ``s_m`` broadcast; result shape broadcast + (4, 4).

    Closed form: M has the eigenvalues +-mu_1, +-mu_2 (its characteristic polynomial is even),
    mu^2 = s_1, s_2 the roots of s^2 - (tr M^2 / 2) s + det M, and
    exp(M S) = g(M^2) + M h(M^2) with g = cosh(sqrt(s) S), h = sinh(sqrt(s) S)/sqrt(s)
    interpolated linearly in M^2 through s_1, s_2 (exact: the minimal polynomial of M^2 is
    (x - s_1)(x - s_2)).  Falls back to ``scipy.linalg.expm`` if s_1 and s_2 nearly coincide.
    """
    w, s = np.broadcast_arrays(np.asarray(omega_rad_s, dtype=float), np.asarray(s_m, dtype=float))
    m = state_matrix(span, w, stretching)
    m2 = m @ m
    half_trace = 0.5 * np.trace(m2, axis1=-2, axis2=-1)
    det = np.linalg.det(m)
    root = np.sqrt(np.maximum(half_trace ** 2 - 4.0 * det, 0.0) / 4.0)
    half = 0.5 * half_trace
    big = half + np.where(half < 0, -root, root)           # larger-magnitude root
    small = np.where(big != 0, det / np.where(big != 0, big, 1.0), 0.0)
    gap = small - big
    ok = np.abs(gap) > 1e-9 * np.maximum(np.abs(big), 1e-300)
    gap = np.where(ok, gap, 1.0)
    g1, h1 = _even_odd_parts(small, s)
    g2, h2 = _even_odd_parts(big, s)
    a1 = (g1 - g2) / gap
    b1 = (h1 - h2) / gap
    # both roots small (low w): divided differences from the series, no cancellation
    s2 = s * s
    low = np.abs(big) * s2 < 1e-2
    if np.any(low):
        p1 = small + big
        p2 = small * small + small * big + big * big
        p3 = p1 * (small * small + big * big)
        a1 = np.where(low, s2 / 2 + p1 * s2 ** 2 / 24 + p2 * s2 ** 3 / 720 + p3 * s2 ** 4 / 40320, a1)
        b1 = np.where(low, s * (s2 / 6 + p1 * s2 ** 2 / 120 + p2 * s2 ** 3 / 5040 + p3 * s2 ** 4 / 362880), b1)
        ok = ok | low
    a0 = g1 - a1 * small
    b0 = h1 - b1 * small
    eye = np.eye(4)
    t = a0[..., None, None] * eye + a1[..., None, None] * m2 \
        + m @ (b0[..., None, None] * eye + b1[..., None, None] * m2)
    if not np.all(ok):
        t[~ok] = expm(m[~ok] * s[~ok][..., None, None])
    return t


def end_stiffness(span: SpanElement, omega_rad_s, stretching: str = "dynamic"):
    """Exact dynamic stiffness of the span between its end displacements, shape (..., 4, 4).

    Relates the forces applied *to* the span at its ends, (-N(0), -Q(0), N(L), Q(L)) with
    N = EA eps and Q = P0 V', to the end displacements (U(0), V(0), U(L), V(L)).  Symmetric;
    it has poles at the natural frequencies of the span clamped at both ends.
    """
    t = transfer_matrix(span, omega_rad_s, span.length_m, stretching)
    ea, p0 = span.ea_n, span.tension_n
    # reorder state to d = (U, V), f = (N, Q): z = P (d; f) with N = EA eps, Q = P0 V'
    scale = np.array([1.0, ea, 1.0, p0])  # z -> (U, N, V, Q)
    tt = t * scale[:, None] / scale[None, :]
    order = [0, 2, 1, 3]  # (U, V, N, Q)
    tt = tt[..., order, :][..., :, order]
    t11, t12, t21, t22 = tt[..., :2, :2], tt[..., :2, 2:], tt[..., 2:, :2], tt[..., 2:, 2:]
    t12_inv = np.linalg.inv(t12)
    k = np.empty(tt.shape)
    k[..., :2, :2] = t12_inv @ t11
    k[..., :2, 2:] = -t12_inv
    k[..., 2:, :2] = t21 - t22 @ t12_inv @ t11
    k[..., 2:, 2:] = t22 @ t12_inv
    return k


# ----------------------------------------------------------------------------- closed forms
def taut_string_frequencies_hz(span: SpanElement, n_modes: int):
    """f_n = n sqrt(P0/rho) / (2 L), n = 1..n_modes, Hz."""
    return np.arange(1, n_modes + 1) * span.transverse_wave_speed_m_s / (2.0 * span.length_m)


def _irvine_symmetric_residual(x: float, lam2: float) -> float:
    # cos(x) * lam2 * [tan x - x + 4 x^3 / lam2]: pole-free, same roots inside each branch
    return lam2 * math.sin(x) - (lam2 * x - 4.0 * x ** 3) * math.cos(x)


def irvine_frequencies_hz(span: SpanElement, fmax_hz: float):
    """Irvine's closed-form natural frequencies of the fixed-fixed span below ``fmax_hz``.

    Returns
    -------
    (frequencies_hz, symmetric) : ndarray, ndarray of bool (ascending).
        Antisymmetric modes: beta = 2 n pi.  Symmetric: the root of
        tan(beta/2) = beta/2 - (4/lambda_I^2)(beta/2)^3 in each branch
        beta/2 in ((n - 1/2) pi, (n + 1/2) pi), n >= 1 (exactly one per branch; it tends
        to beta = (2n - 1) pi, the taut string, as lambda_I^2 -> 0).
    """
    fmax_hz = check_positive("fmax_hz", fmax_hz, "Hz")
    lam2 = span.irvine_lambda_sq
    to_hz = span.transverse_wave_speed_m_s / (2.0 * math.pi * span.length_m)  # f = beta * to_hz
    beta_max = fmax_hz / to_hz
    out = []
    n = 1
    while (2 * n - 1) * math.pi < beta_max + 1e-12:
        lo, hi = (n - 0.5) * math.pi, (n + 0.5) * math.pi
        if lam2 == 0.0:
            x = lo
        else:
            x = brentq(_irvine_symmetric_residual, lo, hi, args=(lam2,), xtol=1e-15, rtol=1e-15, maxiter=200)
        out.append((2.0 * x, True))
        out.append((2.0 * n * math.pi, False))
        n += 1
    out = sorted(b for b in out if b[0] < beta_max)
    beta = np.array([b for b, _ in out])
    return beta * to_hz, np.array([s for _, s in out], dtype=bool)


def clamped_mode_count(span: SpanElement, omega_rad_s):
    """Number of fixed-fixed (U = V = 0 at both ends) quasi-static span modes below w.

    Closed form from the Irvine branch structure (see :func:`irvine_frequencies_hz`); this is
    the J0 term of the Wittrick-Williams count used by :mod:`continuum.circuit`.
    Returns (antisymmetric_count, symmetric_count) as integer arrays.
    """
    x = np.asarray(wavenumber(span, omega_rad_s)) * span.length_m / 2.0
    return clamped_count_from_x(x, span.irvine_lambda_sq)


def clamped_count_from_x(x, lam2):
    """:func:`clamped_mode_count` in terms of x = a L / 2 and lambda_I^2 (arrays broadcast)."""
    x = np.asarray(x, dtype=float)
    lam2 = np.asarray(lam2, dtype=float)
    antisym = np.floor(x / math.pi - 1e-15).astype(int)
    antisym = np.maximum(antisym, 0)
    branch = np.floor(x / math.pi + 0.5).astype(int)  # x in ((branch-1/2)pi, (branch+1/2)pi)
    # root of this branch lies below x iff g(x) = tan x - x + 4x^3/lam2 > 0 (g increasing);
    # for lam2 = 0 the root is the branch start (n - 1/2) pi itself
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.tan(x) - x + 4.0 * x ** 3 / np.where(lam2 > 0, lam2, 1.0)
    past = np.where(lam2 > 0, g > 0.0, x > (branch - 0.5) * math.pi)
    sym = np.where(branch >= 1, branch - 1 + past.astype(int), 0)
    return antisym, sym


def quasi_static_axial_factor(span: SpanElement, omega_rad_s):
    """D(w) and the pole-free P(w) = D cos(x) of the quasi-static span, x = a L / 2.

    The span clamped transversely at both ends transmits N = EA (U(L) - U(0)) / (L D(w)),
    ``D = 1 + (lambda_I^2 / (4 x^2)) (tan x / x - 1)``; D -> 1 + lambda_I^2/12 as w -> 0
    (the sag-reduced static stiffness), D = 0 at the symmetric Irvine frequencies.
    """
    x = np.asarray(wavenumber(span, omega_rad_s)) * span.length_m / 2.0
    return axial_factor_from_x(x, span.irvine_lambda_sq)


def axial_factor_from_x(x, lam2):
    """:func:`quasi_static_axial_factor` in terms of x = a L / 2 and lambda_I^2 (arrays broadcast)."""
    x = np.asarray(x, dtype=float)
    cos, sin = np.cos(x), np.sin(x)
    x2 = x * x
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(x < 0.1, 1 / 3 - x2 / 30 + x2 * x2 / 840 - x2 ** 3 / 45360,  # series, no cancellation
                         (sin / x - cos) / np.where(x2 > 0, x2, 1.0))       # (sin x / x - cos x) / x^2
    p = cos + lam2 / 4.0 * ratio
    return p / cos, p
