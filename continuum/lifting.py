"""Liftings of the boundary inputs: the static solution of the circuit and the paper's App. A interpolation.

Paper equations: the interpolation transformation (A1)-(A10) (:func:`interpolation_lifting`), and
the exact static solution of the massless circuit to the boundary motions of eqs (17)-(22)
(:func:`static_lifting`, closed form below), with the quasi-static stretching of eqs (5)-(6).
The modal expansion that uses them is :mod:`continuum.modal`.

Liftings and the static correction (see paper-notes "Numerical traps")
----------------------------------------------------------------------
The response is written ``V = Phi q + V*``, ``U = Phi_U q + U*`` with ``V*``, ``U*`` homogeneous.
:func:`interpolation_lifting` is the paper's Phi of (A1)-(A10): linear in S, the whole prescribed
longitudinal motion lands in span 1 (or 5) only.  Substituted into (25) it gives the forcing
``f = -M Phi q_tt - K Phi q``.  The stiffness part ``-K Phi q`` is quasi-static and lives in very
high modes, so with N modes span tensions are wrong (the first mode alone misses almost all of
the uniform stretch).  The residual-flexibility (mode-acceleration) correction adds the exact
static response to that part, ``K^-1 (-K Phi q) = (Phi_s - Phi) q``, minus its N-mode content.
Collected, this is the same as using the *static* lifting :func:`static_lifting` ``Phi_s`` (the
exact static solution of the massless circuit to the boundary motion, closed form below) and
expanding only the dynamic remainder: ``K(psi_j, Phi_s) = 0`` for every mode, the modal forcing
is purely inertial, ``-M(psi_j, Phi_s) q_tt``, and the static limit and tensions are exact for
every N.  (The two forms differ only in which coordinates the modal damping acts on: here the
quasi-static motion is undamped.)  :class:`continuum.modal.ModalForcedModel` implements both;
``static_correction=False`` is the uncorrected paper form, kept so the trap can be measured.

Second mode-acceleration term: the unretained modes j > N still respond, quasi-statically, to
the inertia load of the quasi-static motion: ``b_j ~ -G_j q'' / w_j^2``.  Summed over all of them
this is ``-(K^-1 M Phi_s - sum_{j<=N} psi_j G_j / w_j^2) q''`` (:func:`inertia_residual_lifting`,
closed form: a static solve with the polynomial span load rho Phi_s and the wheel forces
(I/r^2) u_s).  It matters for the tensions under longitudinal input: the wheel inertia drives
wheel/stretch modes near 400 Hz, and without the term the N-mode tensions keep a ~4 % error at
14 Hz whatever N (measured against :mod:`continuum.direct`); with it they converge (4e-4 at
N = 30).  In the time domain it needs q'' (the alpha'' of the App. A transformation), supplied
or differentiated robustly; the proper state-space export carries it as ``D_acceleration``.

Static lifting, closed form: in statics the wheels carry no torque, so every span has the same
dynamic strain ``eps``; ``P0 V'' = -EA K_i eps`` makes each span a parabola through its end
values, and the total stretch compatibility ``sum(eps L_i + K_i int V_i) = U_5(L_5) - U_1(0)``
gives ``eps * sum L_i (1 + lambda_i^2 / 12) = U_5(L_5) - U_1(0) - sum K_i L_i (a_i + c_i) / 2``
with ``lambda_i^2 = EA K_i^2 L_i^2 / P0`` Irvine's parameter and ``a_i, c_i`` the end values of V.

Driven sprocket (held wheels): a wheel whose rotation is prescribed holds ``U = 0`` on both
adjacent span ends and carries any torque through its drive, so the compatibility above holds on
each segment between held wheels and the roadwheels separately -- one uniform strain per segment
(``held_wheels=`` of :func:`static_solution`, :func:`static_lifting`,
:func:`inertia_residual_lifting`, :func:`wheel_transverse_lifting`).  The App. A lifting leaves
every wheel unmoved and satisfies a held wheel as it stands.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .inputs import N_INPUTS, N_SPANS, prescribed_span_ends


@dataclass(frozen=True)
class Lifting:
    """Span fields per unit value of each of n "inputs" (a boundary lifting or a static solution).

    For input b and span i, ``V_i(S) = sum_n v_poly[b, i, n] S^n`` (m per unit input) and
    ``U_i(S) = u_start + strain S + K_i int_0^S V_i`` with the uniform dynamic strain ``strain``
    (eqs 5-6 with quasi-static stretching).

    Attributes
    ----------
    kind : str
        ``"static"`` (exact static solution to unit boundary displacements), ``"interpolation"``
        (App. A, A1-A10) or ``"inertia-residual"`` (static response to the inertia load).
    span_lengths_m, curvature_per_m : ndarray (n_spans,)
    v_poly : ndarray (n, n_spans, d + 1)
        Ascending polynomial coefficients of V in S (S in m).
    u_start, u_end, strain : ndarray (n, n_spans)
    """

    kind: str
    span_lengths_m: np.ndarray
    curvature_per_m: np.ndarray
    v_poly: np.ndarray
    u_start: np.ndarray
    u_end: np.ndarray
    strain: np.ndarray

    @property
    def wheel_displacement(self) -> np.ndarray:
        """``r_k theta_k`` of the wheels between the spans per unit input, shape (n, n_spans - 1) (m per unit)."""
        return self.u_end[:, :-1]

    @property
    def bulge_per_m2(self) -> np.ndarray:
        """Minus the S^2 coefficient of V, shape (n, n_spans) (the parabola ``b S (L - S)`` of a
        uniform strain; for the liftings of degree 2)."""
        return -self.v_poly[:, :, 2] if self.v_poly.shape[2] > 2 else np.zeros(self.strain.shape)

    def transverse(self, span: int, s_m) -> np.ndarray:
        """V of span ``span`` (1..n_spans) at positions ``s_m``: shape (n, len(s))."""
        s = np.atleast_1d(np.asarray(s_m, dtype=float))
        c = self.v_poly[:, span - 1, :]
        return c @ (s[None, :] ** np.arange(c.shape[1])[:, None])

    def longitudinal(self, span: int, s_m) -> np.ndarray:
        """U of span ``span`` at ``s_m`` from ``U = u_start + eps S + K int_0^S V``: shape (n, len(s))."""
        i = span - 1
        s = np.atleast_1d(np.asarray(s_m, dtype=float))
        c = self.v_poly[:, i, :]
        powers = np.arange(1, c.shape[1] + 1)
        int_v = (c / powers) @ (s[None, :] ** powers[:, None])
        return self.u_start[:, i, None] + self.strain[:, i, None] * s + self.curvature_per_m[i] * int_v

    def midspan_transverse(self) -> np.ndarray:
        """V at ``S = L/2`` per unit input, shape (n, n_spans)."""
        half = (self.span_lengths_m / 2)[:, None] ** np.arange(self.v_poly.shape[2])[None, :]   # (n_spans, d+1)
        return np.einsum("bin,in->bi", self.v_poly, half)

    def integral_transverse(self) -> np.ndarray:
        """``int_0^L V_i dS`` per unit input, shape (n, n_spans)."""
        powers = np.arange(1, self.v_poly.shape[2] + 1)
        lp = self.span_lengths_m[:, None] ** powers[None, :] / powers[None, :]
        return np.einsum("bin,in->bi", self.v_poly, lp)


def span_curvatures(params) -> np.ndarray:
    """Equilibrium curvature ``K_i = rho g cos(theta_i) / P0`` of each span, 1/m."""
    theta = np.asarray(params.span_inclinations_rad)
    return params.track.weight_n_per_m * np.cos(theta) / params.static_tension_n


def _end_values():
    """V end values and U boundary values per unit input: (v_start, v_end, u_first, u_last)."""
    v_start = np.zeros((N_INPUTS, N_SPANS))
    v_end = np.zeros((N_INPUTS, N_SPANS))
    u_first = np.zeros(N_INPUTS)   # U_1(0)
    u_last = np.zeros(N_INPUTS)    # U_n(L_n)
    for b, ends in enumerate(prescribed_span_ends()):
        for span, end, component in ends:
            if component == "V":
                (v_start if end == "start" else v_end)[b, span - 1] = 1.0
            else:
                (u_first if end == "start" else u_last)[b] = 1.0
    return v_start, v_end, u_first, u_last


def static_solution(params, v_start, v_end, u_first, u_last, load_poly=None, wheel_force=None,
                    kind: str = "static", held_wheels: tuple = ()) -> Lifting:
    """Exact static solution of the circuit (quasi-static stretching), n cases at once.

    Solves ``P0 V_i'' + EA K_i eps_i = -p_i(S)`` with V_i linear-plus-polynomial between the
    prescribed end values, wheel equilibrium ``EA (eps_k - eps_{k+1}) = F_k`` (eq 14 with a
    tangential force F_k at the pitch line of wheel k) and the stretch compatibility
    ``sum_i (eps_i L_i + K_i int V_i) = U_n(L_n) - U_1(0)`` -- one linear equation for eps_1.

    Parameters
    ----------
    v_start, v_end : ndarray (n, n_spans)
        V_i(0) and V_i(L_i), m.
    u_first, u_last : ndarray (n,)
        U_1(0) and U_n(L_n), m.
    load_poly : ndarray (n, n_spans, d + 1), optional
        Transverse load p_i(S) per unit length (+V direction), ascending coefficients, N/m.
    wheel_force : ndarray (n, n_spans - 1), optional
        Tangential force on wheel k at its pitch line, +S direction, N.
    held_wheels : tuple of int
        Wheels (1-based, :class:`continuum.circuit.SpanChain`) whose rotation is held (a driven
        sprocket): ``U = 0`` at both adjacent span ends, so the stretch compatibility holds on each
        segment between held wheels and fixed ends separately (one strain per segment), and a
        force on a held wheel is carried by its drive.  Default none (the paper).
    """
    L = np.asarray(params.span_lengths_m, dtype=float)
    K = span_curvatures(params)
    ea, p0 = params.track.ea_n, params.static_tension_n
    v_start, v_end = np.atleast_2d(v_start), np.atleast_2d(v_end)
    n = v_start.shape[0]
    u_first, u_last = np.broadcast_to(u_first, (n,)), np.broadcast_to(u_last, (n,))
    deg = 2 if load_poly is None else max(2, load_poly.shape[2] + 1)
    poly = np.zeros((n, N_SPANS, deg + 1))
    # linear interpolation of the end values
    poly[:, :, 0] = v_start
    poly[:, :, 1] = (v_end - v_start) / L
    if load_poly is not None:   # particular solution V_p'' = -p / P0 with V_p(0) = V_p(L) = 0
        m = np.arange(load_poly.shape[2])
        cp = -load_poly / (p0 * ((m + 1) * (m + 2)))            # coefficients of S^(m+2)
        poly[:, :, 2:2 + len(m)] += cp
        poly[:, :, 1] -= np.einsum("bim,im->bi", cp, L[:, None] ** (m + 1)[None, :])
    jumps = np.zeros((n, N_SPANS))
    if wheel_force is not None:  # eps_{k+1} = eps_k - F_k / EA
        jumps[:, 1:] = -np.cumsum(np.asarray(wheel_force, dtype=float), axis=1) / ea
    irvine = ea * K**2 * L**2 / p0
    d = L * (1 + irvine / 12)                                   # eps_i * d_i = eps L + K int(parabola)
    partial = Lifting(kind, L, K, poly, np.zeros((n, N_SPANS)), np.zeros((n, N_SPANS)), np.zeros((n, N_SPANS)))
    int_fixed = partial.integral_transverse()                  # the eps-independent part of int V
    if held_wheels:
        strain = _segment_strains(held_wheels, d, K * int_fixed, jumps, u_first, u_last)
    else:
        eps1 = (u_last - u_first - (K * int_fixed).sum(axis=1) - (jumps * d).sum(axis=1)) / d.sum()
        strain = eps1[:, None] + jumps
    bulge = ea * K * strain / (2 * p0)                          # + bulge S (L - S)
    poly[:, :, 1] += bulge * L
    poly[:, :, 2] -= bulge
    full = Lifting(kind, L, K, poly, np.zeros((n, N_SPANS)), np.zeros((n, N_SPANS)), strain)
    elongation = strain * L + K * full.integral_transverse()   # U_i(L) - U_i(0)
    if held_wheels:
        u_start, u_end = _segment_displacements(held_wheels, elongation, u_first)
        return Lifting(kind, L, K, poly, u_start, u_end, strain)
    u_end = u_first[:, None] + np.cumsum(elongation, axis=1)
    u_start = np.concatenate([u_first[:, None], u_end[:, :-1]], axis=1)
    return Lifting(kind, L, K, poly, u_start, u_end, strain)


def _segments(held_wheels) -> list:
    """Spans (0-based) of each segment between the fixed ends and the held wheels (wheel k joins
    span k and span k + 1, 1-based)."""
    cuts = sorted(set(int(h) for h in held_wheels))
    edges = [0, *cuts, N_SPANS]
    return [list(range(a, b)) for a, b in zip(edges[:-1], edges[1:])]


def _segment_strains(held_wheels, d, k_int_fixed, jumps, u_first, u_last) -> np.ndarray:
    """Dynamic strain of every span with held wheels: on each segment
    ``sum (eps_i d_i + K_i int V_i^fixed) = U(segment end) - U(segment start)`` with U = 0 at a held
    wheel, ``u_first`` / ``u_last`` at the roadwheels; the wheel-force jumps act within a segment."""
    segs = _segments(held_wheels)
    strain = np.zeros_like(jumps)
    for m, spans in enumerate(segs):
        du = (u_last if m == len(segs) - 1 else 0.0) - (u_first if m == 0 else 0.0)
        eps = (du - k_int_fixed[:, spans].sum(axis=1) - (jumps[:, spans] * d[spans]).sum(axis=1)) / d[spans].sum()
        strain[:, spans] = eps[:, None] + jumps[:, spans]
    return strain


def _segment_displacements(held_wheels, elongation, u_first):
    """U at the start and end of every span with held wheels (U = 0 exactly at a held wheel)."""
    n = elongation.shape[0]
    u_start = np.zeros((n, N_SPANS))
    u_end = np.zeros((n, N_SPANS))
    segs = _segments(held_wheels)
    for m, spans in enumerate(segs):
        u = np.array(u_first, dtype=float) if m == 0 else np.zeros(n)
        for i in spans:
            u_start[:, i] = u
            u = u + elongation[:, i]
            u_end[:, i] = u
        if m < len(segs) - 1:
            u_end[:, spans[-1]] = 0.0          # the held wheel (compatibility holds to round-off)
    return u_start, u_end


def static_lifting(params, held_wheels: tuple = ()) -> Lifting:
    """Exact static response of the (massless) circuit to unit boundary displacements.

    Closed form (module docstring): uniform dynamic strain ``eps`` in all spans, parabolic V;
    with ``held_wheels`` (a driven sprocket) one uniform strain per segment between them.
    """
    if held_wheels:
        return static_solution(params, *_end_values(), held_wheels=tuple(held_wheels))
    return static_solution(params, *_end_values())


def interpolation_lifting(params) -> Lifting:
    """The paper's App. A lifting (A1)-(A10): V linear between prescribed end values, the
    longitudinal roadwheel motions linear in span 1 (A6) and span 5 (A10) only, wheels unmoved."""
    L = np.asarray(params.span_lengths_m, dtype=float)
    K = span_curvatures(params)
    v_start, v_end, u_first, u_last = _end_values()
    u_start = np.zeros((N_INPUTS, N_SPANS))
    u_end = np.zeros((N_INPUTS, N_SPANS))
    u_start[:, 0] = u_first
    u_end[:, -1] = u_last
    poly = np.zeros((N_INPUTS, N_SPANS, 3))
    poly[:, :, 0] = v_start
    poly[:, :, 1] = (v_end - v_start) / L
    strain = (u_end - u_start - K * L * (v_start + v_end) / 2) / L
    return Lifting("interpolation", L, K, poly, u_start, u_end, strain)


def inertia_residual_lifting(params, lifting: Lifting, held_wheels: tuple = ()) -> Lifting:
    """Static response ``K^-1 M Phi`` to the inertia load of a lifting (homogeneous boundaries).

    Load: ``p_i = rho V_i^Phi(S)`` on the spans and ``F_k = (I_k / r_k^2) u_k^Phi`` on the wheels
    (quasi-static stretching: no longitudinal span inertia).  With ``q''`` the input
    accelerations, ``-K^-1 M Phi q''`` is the quasi-static response to the inertia of the
    quasi-static motion -- the second term of the mode-acceleration (residual-flexibility)
    correction: the wheel inertia under a longitudinal input drives modes near 400 Hz, whose
    effect on the tensions is quasi-static in the band of interest.  ``held_wheels``: as
    :func:`static_solution` (a held wheel does not move: no inertia load).
    """
    n = lifting.v_poly.shape[0]
    rho = params.track.density_kg_per_m
    wheel_mass = np.asarray(params.wheel_inertias_kg_m2) / np.asarray(params.wheel_radii_m) ** 2
    zeros = np.zeros((n, N_SPANS))
    extra = {"held_wheels": tuple(held_wheels)} if held_wheels else {}
    return static_solution(params, zeros, zeros, np.zeros(n), np.zeros(n), load_poly=rho * lifting.v_poly,
                           wheel_force=wheel_mass * lifting.wheel_displacement, kind="inertia-residual", **extra)


def concatenate_liftings(first: Lifting, second: Lifting) -> Lifting:
    """One lifting holding the inputs of ``first`` then those of ``second`` (same circuit)."""
    deg = max(first.v_poly.shape[2], second.v_poly.shape[2])

    def pad(p):
        return np.pad(p, ((0, 0), (0, 0), (0, deg - p.shape[2])))
    return Lifting(first.kind, first.span_lengths_m, first.curvature_per_m,
                   np.concatenate([pad(first.v_poly), pad(second.v_poly)]),
                   np.concatenate([first.u_start, second.u_start]), np.concatenate([first.u_end, second.u_end]),
                   np.concatenate([first.strain, second.strain]))


def wheel_transverse_lifting(params, wheels, held_wheels: tuple = ()) -> Lifting:
    """Static response to a unit transverse displacement at each of ``wheels`` (loop-wheel names).

    A wheel between span i and span i+1 prescribes ``V_i(L_i) = V_{i+1}(0)`` (as the idler and
    sprocket inputs do); used for the support-roller sites of the ``roller-sites`` correction.
    ``held_wheels``: as :func:`static_solution`.
    """
    from .shared.layout import LAYOUT
    n = len(wheels)
    v_start = np.zeros((n, N_SPANS))
    v_end = np.zeros((n, N_SPANS))
    for b, wheel in enumerate(wheels):
        arriving, leaving = LAYOUT.spans_over(wheel)
        v_end[b, arriving - 1] = 1.0
        v_start[b, leaving - 1] = 1.0
    extra = {"held_wheels": tuple(held_wheels)} if held_wheels else {}
    return static_solution(params, v_start, v_end, np.zeros(n), np.zeros(n), **extra)
