"""Forced response of the continuum circuit: boundary inputs, App. A transformation, modal expansion.

Paper equations implemented here: the inhomogeneous boundary conditions (17)-(22), the
interpolation transformation (A1)-(A10), the polygonal-action amplitude (A11) and frequency (23),
and the modal expansion (25)-(30) with modal damping.  The time stepping lives in
:mod:`continuum.timeresponse`, the independent direct solve in :mod:`continuum.direct`.

Sign conventions (the ONE place they are written down; both models use them)
--------------------------------------------------------------------------------
* Spans are numbered along the circuit: front roadwheel -> span 1 -> idler (wheel 1) -> span 2
  -> roller 1 (wheel 2) -> span 3 -> roller 2 (wheel 3) -> span 4 -> sprocket (wheel 4) -> span 5
  -> rear roadwheel.  ``S_i`` runs from 0 at the start of span i to ``L_i`` at its end.
* ``U_i`` (longitudinal) is positive along the span tangent in the direction of increasing
  ``S_i`` (towards the next wheel in circuit order).
* ``V_i`` (transverse) is positive along the span normal that points towards the centre of
  curvature of the sagged equilibrium, i.e. *upwards* (away from the ground, towards the hull) for
  the upper spans.  The dynamic strain is then ``eps_i = U_i,S - K_i V_i`` with the equilibrium
  curvature ``K_i = rho g cos(theta_i) / P0 > 0`` and eq (2) reads
  ``P0 V'' + EA K eps = rho V_tt`` (moving towards the centre of curvature shortens the span).
* Wheel rotation ``theta_k`` is positive when the track on the wheel moves towards +S, so that
  ``U_k(L_k) = U_{k+1}(0) = r_k theta_k`` (eq 16).  Dynamic tension ``T_i = EA eps_i`` (positive:
  more tension); its torque on wheel k is ``r_k (T_{k+1} - T_k)`` (eq 14).
* Roadarm angle ``alpha`` (front ``alpha_1``, rear ``alpha_5``) is positive when the roadwheel
  moves *up* relative to the hull (jounce, e.g. climbing an obstacle).  The roadwheel centre then
  moves by ``l_arm * alpha * o_hat`` with ``o_hat`` the unit vector normal to the arm in the
  sense of increasing alpha, and ``k_u = l_arm o_hat . t``, ``k_v = l_arm o_hat . n`` (m/rad)
  with t, n the span tangent (towards +S) and normal (towards +V) at that end (eqs 17-18).
* Polygonal action at site k is the transverse displacement ``k_p,k cos(Omega t + phi_k)``
  (eqs 19-22) with ``phi_k = 2 pi n_k`` and ``n_k`` the (fractional) number of pitches along the
  circuit from the front-roadwheel site to site k (so ``phi_fr = 0``).  Reversing the direction of
  travel conjugates every phasor and leaves steady-state amplitudes unchanged.

The six boundary inputs
-----------------------
All excitation enters through six prescribed boundary displacements ``q`` (m), named in
:data:`INPUTS`: ``U_1(0)``, ``V_1(0)``, ``V_1(L_1) = V_2(0)`` (idler), ``V_4(L_4) = V_5(0)``
(sprocket), ``U_5(L_5)``, ``V_5(L_5)``.  Roadarm motion and polygonal action are maps onto ``q``
(:func:`roadarm_input_matrix`, :func:`polygonal_phasors`).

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
quasi-static motion is undamped.)  :class:`ModalForcedModel` implements both; ``static_correction
=False`` is the uncorrected paper form, kept so the trap can be measured.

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

Modal expansion: modes ``psi_j`` are mass-normalised in the kinetic-energy inner product
``M(x, y) = sum_i rho int V_i^x V_i^y dS + sum_k I_k theta_k^x theta_k^y`` (not the unweighted
printed eq 28).  The modal coordinates obey
``b_j'' + 2 zeta w_j b_j' + w_j^2 b_j = -G_j q'' - P_j q`` with ``G_j = M(psi_j, Phi)`` and
``P_j = K(psi_j, Phi) = sum_i EA L_i eps_i(psi_j) eps_i(Phi)`` (zero for the static lifting).
With dynamic stretching the inner product also carries ``rho int U^x U^y`` (the static
lifting's U field enters G); the inertia residual term is quasi-static-stretching only.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .shared.errors import TrackvibError, check_choice, check_finite, check_int, check_nonnegative, check_positive, check_range

#: The six prescribed boundary displacements q (m), in this order.
INPUTS = (
    "front_roadwheel_longitudinal_m",  # U_1(0)
    "front_roadwheel_transverse_m",    # V_1(0)
    "idler_transverse_m",              # V_1(L_1) = V_2(0)
    "sprocket_transverse_m",           # V_4(L_4) = V_5(0)
    "rear_roadwheel_longitudinal_m",   # U_5(L_5)
    "rear_roadwheel_transverse_m",     # V_5(L_5)
)
N_INPUTS = len(INPUTS)
N_SPANS = 5
N_WHEELS = 4

#: Polygonal-action sites (paper order) and the boundary input each one drives.
POLYGONAL_SITES = ("front-roadwheel", "idler", "sprocket", "rear-roadwheel")
POLYGONAL_INPUT = {"front-roadwheel": 1, "idler": 2, "sprocket": 3, "rear-roadwheel": 5}

#: CLI input/direction -> boundary input index.
HARMONIC_INPUT = {
    ("front-roadwheel", "longitudinal"): 0,
    ("front-roadwheel", "transverse"): 1,
    ("rear-roadwheel", "longitudinal"): 4,
    ("rear-roadwheel", "transverse"): 5,
}


def output_names() -> tuple:
    """Names of the model outputs: mid-span V of spans 1-5 (m), then dynamic tension of spans 1-5 (N)."""
    return tuple(f"span{i}_midspan_transverse_m" for i in range(1, 6)) + tuple(
        f"span{i}_dynamic_tension_n" for i in range(1, 6))


# ----------------------------------------------------------------------------- input maps
def harmonic_input_index(input: str, direction: str) -> int:
    """Boundary-input index for a harmonic roadwheel input (``front-roadwheel``/``rear-roadwheel``,
    ``longitudinal`` = along the end span's tangent, ``transverse`` = along its normal)."""
    check_choice("input", input, ("front-roadwheel", "rear-roadwheel"))
    check_choice("direction", direction, ("longitudinal", "transverse"))
    return HARMONIC_INPUT[(input, direction)]


def roadarm_input_matrix(k_u1: float, k_v1: float, k_u5: float, k_v5: float) -> np.ndarray:
    """Map ``[alpha_1, alpha_5]`` (rad) onto the six boundary inputs q (m), eqs (17)-(18).

    Returns
    -------
    ndarray, shape (6, 2)
        ``q = G @ [alpha_1, alpha_5]``; the k's are in m/rad.
    """
    g = np.zeros((N_INPUTS, 2))
    g[0, 0], g[1, 0] = check_finite("k_u1", k_u1, "m/rad"), check_finite("k_v1", k_v1, "m/rad")
    g[4, 1], g[5, 1] = check_finite("k_u5", k_u5, "m/rad"), check_finite("k_v5", k_v5, "m/rad")
    return g


def polygonal_amplitude(radius_m, pitch_length_m):
    """Polygonal-action amplitude (A11): ``k_p = R [1 - cos(asin(L_pitch / 2R))] / 2`` (m).

    Half the difference between the circumscribed radius R and the inscribed radius of the pitch
    polygon.  Requires ``L_pitch <= 2 R``.
    """
    r = np.asarray(radius_m, dtype=float)
    p = np.asarray(pitch_length_m, dtype=float)
    if np.any(~np.isfinite(r)) or np.any(r <= 0):
        raise TrackvibError(f"radius_m must be positive and finite (in m), got {radius_m!r}")
    if np.any(~np.isfinite(p)) or np.any(p <= 0) or np.any(p > 2 * r):
        raise TrackvibError(f"pitch_length_m must lie in (0, 2 R] (in m), got {pitch_length_m!r}")
    return r * (1.0 - np.cos(np.arcsin(p / (2.0 * r)))) / 2.0


def polygonal_frequency_rad_s(speed_m_s, pitch_length_m):
    """Pitch-passing circular frequency (23): ``Omega = 2 pi V / L_pitch`` (rad/s)."""
    return 2.0 * np.pi * np.asarray(speed_m_s, dtype=float) / float(pitch_length_m)


@dataclass(frozen=True)
class PolygonalSites:
    """Polygonal action at the four sites (paper order :data:`POLYGONAL_SITES`).

    Attributes
    ----------
    radius_m : tuple of 4 float
        Wheel radius at each site (front roadwheel, idler, sprocket, rear roadwheel), m.
    distance_m : tuple of 4 float
        Track length along the circuit from the front-roadwheel site to each site, m
        (``0`` for the front roadwheel); the fractional pitch count is ``distance / pitch``.
    pitch_length_m : float
        Nominal pitch length, m.
    """

    radius_m: tuple
    distance_m: tuple
    pitch_length_m: float

    @classmethod
    def from_pitch_counts(cls, radius_m, pitch_counts, pitch_length_m):
        """Build from fractional pitch counts (front-roadwheel site -> each site) at ``pitch_length_m``."""
        counts = [float(c) for c in pitch_counts]
        return cls(tuple(float(r) for r in radius_m), tuple(c * pitch_length_m for c in counts),
                   float(pitch_length_m))

    def pitch_counts(self, pitch_length_m=None) -> np.ndarray:
        """Fractional pitch counts from the front-roadwheel site to each site."""
        p = self.pitch_length_m if pitch_length_m is None else pitch_length_m
        return np.asarray(self.distance_m) / p

    def amplitudes_m(self, pitch_length_m=None) -> np.ndarray:
        """(A11) amplitude at each site, m."""
        p = self.pitch_length_m if pitch_length_m is None else pitch_length_m
        return polygonal_amplitude(np.asarray(self.radius_m), p)

    def phases_rad(self, pitch_length_m=None) -> np.ndarray:
        """Phases ``phi_k = 2 pi frac(n_k)`` in [0, 2 pi), rad (integer counts: in phase; half: pi)."""
        n = self.pitch_counts(pitch_length_m)
        return 2.0 * np.pi * (n - np.floor(n))


def polygonal_phasors(sites: PolygonalSites, pitch_length_m=None) -> np.ndarray:
    """Complex amplitudes of the six boundary inputs for polygonal action, m.

    ``q(t) = Re(Q e^{i Omega t})`` with ``Q_b = k_p e^{i phi}`` at the driven inputs.
    """
    amp = sites.amplitudes_m(pitch_length_m)
    ph = sites.phases_rad(pitch_length_m)
    q = np.zeros(N_INPUTS, dtype=complex)
    for k, site in enumerate(POLYGONAL_SITES):
        q[POLYGONAL_INPUT[site]] += amp[k] * np.exp(1j * ph[k])
    return q


# ----------------------------------------------------------------------------- liftings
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
    span_lengths_m, curvature_per_m : ndarray (5,)
    v_poly : ndarray (n, 5, d + 1)
        Ascending polynomial coefficients of V in S (S in m).
    u_start, u_end, strain : ndarray (n, 5)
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
        """``r_k theta_k`` of wheels 1-4 per unit input, shape (n, 4) (m per unit)."""
        return self.u_end[:, :4]

    @property
    def bulge_per_m2(self) -> np.ndarray:
        """Minus the S^2 coefficient of V, shape (n, 5) (the parabola ``b S (L - S)`` of a
        uniform strain; for the liftings of degree 2)."""
        return -self.v_poly[:, :, 2] if self.v_poly.shape[2] > 2 else np.zeros(self.strain.shape)

    def transverse(self, span: int, s_m) -> np.ndarray:
        """V of span ``span`` (1-5) at positions ``s_m``: shape (n, len(s))."""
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
        """V at ``S = L/2`` per unit input, shape (n, 5)."""
        half = (self.span_lengths_m / 2)[:, None] ** np.arange(self.v_poly.shape[2])[None, :]   # (5, d+1)
        return np.einsum("bin,in->bi", self.v_poly, half)

    def integral_transverse(self) -> np.ndarray:
        """``int_0^L V_i dS`` per unit input, shape (n, 5)."""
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
    v_start[1, 0] = 1.0           # V_1(0)
    v_end[2, 0] = 1.0             # V_1(L_1)  (idler)
    v_start[2, 1] = 1.0           # V_2(0)    (idler)
    v_end[3, 3] = 1.0             # V_4(L_4)  (sprocket)
    v_start[3, 4] = 1.0           # V_5(0)    (sprocket)
    v_end[5, 4] = 1.0             # V_5(L_5)
    u_first = np.zeros(N_INPUTS)
    u_last = np.zeros(N_INPUTS)
    u_first[0] = 1.0              # U_1(0)
    u_last[4] = 1.0               # U_5(L_5)
    return v_start, v_end, u_first, u_last


def static_solution(params, v_start, v_end, u_first, u_last, load_poly=None, wheel_force=None,
                    kind: str = "static") -> Lifting:
    """Exact static solution of the circuit (quasi-static stretching), n cases at once.

    Solves ``P0 V_i'' + EA K_i eps_i = -p_i(S)`` with V_i linear-plus-polynomial between the
    prescribed end values, wheel equilibrium ``EA (eps_k - eps_{k+1}) = F_k`` (eq 14 with a
    tangential force F_k at the pitch line of wheel k) and the stretch compatibility
    ``sum_i (eps_i L_i + K_i int V_i) = U_5(L_5) - U_1(0)`` -- one linear equation for eps_1.

    Parameters
    ----------
    v_start, v_end : ndarray (n, 5)
        V_i(0) and V_i(L_i), m.
    u_first, u_last : ndarray (n,)
        U_1(0) and U_5(L_5), m.
    load_poly : ndarray (n, 5, d + 1), optional
        Transverse load p_i(S) per unit length (+V direction), ascending coefficients, N/m.
    wheel_force : ndarray (n, 4), optional
        Tangential force on wheel k at its pitch line, +S direction, N.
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
    eps1 = (u_last - u_first - (K * int_fixed).sum(axis=1) - (jumps * d).sum(axis=1)) / d.sum()
    strain = eps1[:, None] + jumps
    bulge = ea * K * strain / (2 * p0)                          # + bulge S (L - S)
    poly[:, :, 1] += bulge * L
    poly[:, :, 2] -= bulge
    full = Lifting(kind, L, K, poly, np.zeros((n, N_SPANS)), np.zeros((n, N_SPANS)), strain)
    elongation = strain * L + K * full.integral_transverse()   # U_i(L) - U_i(0)
    u_end = u_first[:, None] + np.cumsum(elongation, axis=1)
    u_start = np.concatenate([u_first[:, None], u_end[:, :-1]], axis=1)
    return Lifting(kind, L, K, poly, u_start, u_end, strain)


def static_lifting(params) -> Lifting:
    """Exact static response of the (massless) circuit to unit boundary displacements.

    Closed form (module docstring): uniform dynamic strain ``eps`` in all spans, parabolic V.
    """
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
    u_end[:, 4] = u_last
    poly = np.zeros((N_INPUTS, N_SPANS, 3))
    poly[:, :, 0] = v_start
    poly[:, :, 1] = (v_end - v_start) / L
    strain = (u_end - u_start - K * L * (v_start + v_end) / 2) / L
    return Lifting("interpolation", L, K, poly, u_start, u_end, strain)


def inertia_residual_lifting(params, lifting: Lifting) -> Lifting:
    """Static response ``K^-1 M Phi`` to the inertia load of a lifting (homogeneous boundaries).

    Load: ``p_i = rho V_i^Phi(S)`` on the spans and ``F_k = (I_k / r_k^2) u_k^Phi`` on the wheels
    (quasi-static stretching: no longitudinal span inertia).  With ``q''`` the input
    accelerations, ``-K^-1 M Phi q''`` is the quasi-static response to the inertia of the
    quasi-static motion -- the second term of the mode-acceleration (residual-flexibility)
    correction: the wheel inertia under a longitudinal input drives modes near 400 Hz, whose
    effect on the tensions is quasi-static in the band of interest.
    """
    n = lifting.v_poly.shape[0]
    rho = params.track.density_kg_per_m
    wheel_mass = np.asarray(params.wheel_inertias_kg_m2) / np.asarray(params.wheel_radii_m) ** 2
    zeros = np.zeros((n, N_SPANS))
    return static_solution(params, zeros, zeros, np.zeros(n), np.zeros(n), load_poly=rho * lifting.v_poly,
                           wheel_force=wheel_mass * lifting.wheel_displacement, kind="inertia-residual")


# ----------------------------------------------------------------------------- modal basis
@dataclass(frozen=True)
class ModalBasis:
    """N mass-normalised circuit modes in the form the forced response needs.

    Attributes
    ----------
    frequencies_rad_s : ndarray (N,)
    quadrature_s_m, quadrature_w_m : ndarray (5, nq)
        Gauss-Legendre nodes and weights on each span.
    transverse_at_nodes : ndarray (N, 5, nq)
        Mode shape V_i(S) at the nodes (m per unit modal amplitude).
    midspan_transverse : ndarray (N, 5)
        V_i(L_i/2).
    strain : ndarray (N, 5)
        Dynamic strain eps_i (tension / EA) per unit modal amplitude.
    wheel_displacement : ndarray (N, 4)
        ``r_k theta_k`` per unit modal amplitude, m.
    density_kg_per_m : float
    wheel_inertias_kg_m2, wheel_radii_m : ndarray (4,)
    ea_n : float
    span_lengths_m : ndarray (5,)
    longitudinal_at_nodes : ndarray (N, 5, nq) or None
        U_i(S) at the nodes; only for dynamic stretching (quasi-static stretching is massless
        longitudinally, eq 4), else None.
    stretching : str
    """

    frequencies_rad_s: np.ndarray
    quadrature_s_m: np.ndarray
    quadrature_w_m: np.ndarray
    transverse_at_nodes: np.ndarray
    midspan_transverse: np.ndarray
    strain: np.ndarray
    wheel_displacement: np.ndarray
    density_kg_per_m: float
    wheel_inertias_kg_m2: np.ndarray
    wheel_radii_m: np.ndarray
    ea_n: float
    span_lengths_m: np.ndarray
    longitudinal_at_nodes: np.ndarray | None = None
    stretching: str = "quasi-static"

    @property
    def count(self) -> int:
        return len(self.frequencies_rad_s)

    def truncate(self, n_modes: int) -> "ModalBasis":
        """The first ``n_modes`` modes."""
        n = check_int("modes", n_modes, 1, self.count)
        lon = None if self.longitudinal_at_nodes is None else self.longitudinal_at_nodes[:n]
        return ModalBasis(self.frequencies_rad_s[:n], self.quadrature_s_m, self.quadrature_w_m,
                          self.transverse_at_nodes[:n], self.midspan_transverse[:n], self.strain[:n],
                          self.wheel_displacement[:n], self.density_kg_per_m, self.wheel_inertias_kg_m2,
                          self.wheel_radii_m, self.ea_n, self.span_lengths_m, lon, self.stretching)

    def mass_products(self, lifting: Lifting) -> np.ndarray:
        """Kinetic-energy inner products ``M(psi_j, Phi_b)``, shape (N, 6) (kg per unit amplitude)."""
        phi = np.stack([lifting.transverse(i + 1, self.quadrature_s_m[i]) for i in range(N_SPANS)],
                       axis=1)                                                  # (6, 5, nq)
        span = self.density_kg_per_m * np.einsum("jiq,biq,iq->jb", self.transverse_at_nodes, phi,
                                                 self.quadrature_w_m)
        if self.longitudinal_at_nodes is not None:
            phi_u = np.stack([lifting.longitudinal(i + 1, self.quadrature_s_m[i]) for i in range(N_SPANS)], axis=1)
            span = span + self.density_kg_per_m * np.einsum("jiq,biq,iq->jb", self.longitudinal_at_nodes, phi_u,
                                                            self.quadrature_w_m)
        wheel_mass = self.wheel_inertias_kg_m2 / self.wheel_radii_m**2
        wheels = np.einsum("jk,bk,k->jb", self.wheel_displacement, lifting.wheel_displacement, wheel_mass)
        return span + wheels

    def stiffness_products(self, lifting: Lifting) -> np.ndarray:
        """``K(psi_j, Phi_b) = sum_i EA L_i eps_i(psi_j) eps_i(Phi_b)``, shape (N, 6) (N/m per unit amplitude).

        The P0 part vanishes: Phi is linear plus, for the static lifting, a parabola whose
        P0 work is cancelled exactly by the EA K term (module docstring).  Only valid for the
        App. A lifting (bulge 0); for the static lifting the product is identically zero.
        """
        if lifting.kind == "static":
            # P0 int psi' Phi' = int psi EA K eps (parabola) -> combined product is EA eps (u5 - u0)(psi) = 0
            return np.zeros((self.count, N_INPUTS))
        return self.ea_n * np.einsum("ji,bi,i->jb", self.strain, lifting.strain, self.span_lengths_m)

    def mass_matrix(self) -> np.ndarray:
        """``M(psi_j, psi_k)`` by quadrature (identity for mass-normalised modes), shape (N, N)."""
        span = self.density_kg_per_m * np.einsum("jiq,kiq,iq->jk", self.transverse_at_nodes,
                                                 self.transverse_at_nodes, self.quadrature_w_m)
        if self.longitudinal_at_nodes is not None:
            span = span + self.density_kg_per_m * np.einsum("jiq,kiq,iq->jk", self.longitudinal_at_nodes,
                                                            self.longitudinal_at_nodes, self.quadrature_w_m)
        wheel_mass = self.wheel_inertias_kg_m2 / self.wheel_radii_m**2
        return span + np.einsum("jw,kw,w->jk", self.wheel_displacement, self.wheel_displacement, wheel_mass)


def gauss_nodes(span_lengths_m, n_points: int = 96):
    """Gauss-Legendre nodes and weights on each span, shapes (5, n)."""
    x, w = np.polynomial.legendre.leggauss(n_points)
    L = np.asarray(span_lengths_m, dtype=float)[:, None]
    return (x[None, :] + 1) * L / 2, w[None, :] * L / 2


#: Modes are searched up to this frequency; ``modes`` beyond the count below it are refused.
MODE_SEARCH_FMAX_HZ = 100.0


def modal_basis(modes, n_modes: int | None = None, n_gauss: int | None = None) -> ModalBasis:
    """Mass-normalised :class:`ModalBasis` from :func:`continuum.modes.circuit_modes` output.

    Parameters
    ----------
    modes : continuum.modes.CircuitModes
        Circuit modes (peak-normalised; divided here by ``sqrt(modal_masses_kg)``).
    n_modes : int, optional
        Keep the first ``n_modes`` (default: all).
    n_gauss : int, optional
        Gauss points per span for the inner products (default: enough for the highest mode,
        ``24 + 0.75 a_max L`` as in :mod:`continuum.modes`, at least 48).
    """
    n_avail = modes.n_modes
    n = n_avail if n_modes is None else check_int("modes", n_modes, 1, n_avail)
    chain = modes.chain
    if chain.n_spans != N_SPANS:
        raise TrackvibError("the forced response needs the 5-span circuit")
    omegas = np.asarray(modes.omegas_rad_s[:n], dtype=float)
    lengths = np.array([sp.length_m for sp in chain.spans])
    if n_gauss is None:
        a_max = max(float(omegas.max()) * sp.length_m / sp.transverse_wave_speed_m_s for sp in chain.spans)
        n_gauss = max(48, int(24 + np.ceil(0.75 * a_max)))
    nodes, weights = gauss_nodes(lengths, n_gauss)
    scale = 1.0 / np.sqrt(np.asarray(modes.modal_masses_kg[:n], dtype=float))
    dynamic = modes.stretching == "dynamic"
    v_nodes = np.zeros((n, N_SPANS, n_gauss))
    u_nodes = np.zeros((n, N_SPANS, n_gauss)) if dynamic else None
    v_mid = np.zeros((n, N_SPANS))
    strain = np.zeros((n, N_SPANS))
    ea = chain.ea_n
    for j in range(n):
        for i in range(N_SPANS):
            u, v, _ = modes.fields(j, i + 1, nodes[i])
            v_nodes[j, i] = v * scale[j]
            if dynamic:
                u_nodes[j, i] = u * scale[j]
            _, vm, tm = modes.fields(j, i + 1, lengths[i] / 2)
            v_mid[j, i] = float(vm) * scale[j]
            strain[j, i] = float(tm) / ea * scale[j]
    radii = np.asarray(chain.wheel_radii_m, dtype=float)
    wheel_disp = (np.asarray(modes.wheel_rotations_rad)[:, :n] * radii[:, None]).T * scale[:, None]
    return ModalBasis(omegas, nodes, weights, v_nodes, v_mid, strain, wheel_disp,
                      chain.spans[0].density_kg_per_m, np.asarray(chain.wheel_inertias_kg_m2, dtype=float),
                      radii, ea, lengths, u_nodes, modes.stretching)


_BASIS_CACHE: dict = {}


def circuit_basis(params, n_modes: int, stretching: str = "quasi-static") -> ModalBasis:
    """The first ``n_modes`` mass-normalised circuit modes (cached per parameters).

    Modes are computed with :func:`continuum.modes.circuit_modes` on a band widened until it
    holds ``n_modes`` modes; at most :data:`MODE_SEARCH_FMAX_HZ`.
    """
    from .modes import circuit_modes

    n_req = check_int("modes", n_modes, 1)
    key = (params, stretching)
    cached = _BASIS_CACHE.get(key)
    if cached is not None and cached.count >= n_req:
        return cached.truncate(n_req)
    fmax = 20.0
    while True:
        modes = circuit_modes(params, fmax, stretching, certify=False)
        if modes.n_modes >= n_req or fmax >= MODE_SEARCH_FMAX_HZ:
            break
        fmax = min(MODE_SEARCH_FMAX_HZ, fmax * 2.0)
    if modes.n_modes < n_req:
        raise TrackvibError(f"modes must be an integer in [1, {modes.n_modes}] (the modes below "
                            f"{MODE_SEARCH_FMAX_HZ:g} Hz), got {n_modes!r}")
    basis = modal_basis(modes)
    if len(_BASIS_CACHE) > 16:
        _BASIS_CACHE.clear()
    _BASIS_CACHE[key] = basis
    return basis.truncate(n_req)


# ----------------------------------------------------------------------------- forced model
DAMPING_MODELS = ("viscous", "hysteretic")


@dataclass(frozen=True)
class ModalForcedModel:
    """The N-mode forced-response model ``q (6 boundary inputs) -> y (10 outputs)``.

    Modal equations ``b'' + 2 zeta w b' + w^2 b = -G q'' - P q``, outputs
    ``y = C_static q + C_modal b + R q''``.

    ``R`` (:attr:`acceleration_output`) is the second mode-acceleration term: the quasi-static
    response of the *unretained* modes to the inertia load of the quasi-static motion,
    ``-(C[K^-1 M Phi_s] - C_modal diag(w_j^-2) G)`` (:func:`inertia_residual_lifting`).  It is
    zero when built with ``residual_inertia=False`` or in the uncorrected App. A form.

    Attributes
    ----------
    frequencies_rad_s : ndarray (N,)
    damping_ratio : float
    inertia_participation : ndarray (N, 6)   (G)
    stiffness_participation : ndarray (N, 6) (P; zero with the static correction)
    static_output : ndarray (10, 6)
    modal_output : ndarray (10, N)
    static_correction : bool
    acceleration_output : ndarray (10, 6)    (R, output per m/s^2 of input acceleration)
    input_names, output_names : tuple of str
    """

    frequencies_rad_s: np.ndarray
    damping_ratio: float
    inertia_participation: np.ndarray
    stiffness_participation: np.ndarray
    static_output: np.ndarray
    modal_output: np.ndarray
    static_correction: bool
    acceleration_output: np.ndarray | None = None
    input_names: tuple = INPUTS
    output_names: tuple = field(default_factory=output_names)

    @property
    def mode_count(self) -> int:
        return len(self.frequencies_rad_s)

    @property
    def has_acceleration_term(self) -> bool:
        return self.acceleration_output is not None and bool(np.any(self.acceleration_output))

    def frequency_response(self, frequency_hz, damping_model: str = "viscous",
                           acceleration_term: bool = True) -> np.ndarray:
        """Complex FRF ``H[f, output, input]`` (output units per m of input).

        ``damping_model``: ``viscous`` (modal, ``2 i zeta w_j w``) or ``hysteretic`` (loss factor
        ``eta = 2 zeta``: ``w_j^2 (1 + i eta)``), the latter equal to the direct solve's.
        ``acceleration_term=False`` leaves out ``R q''`` (what the proper state-space export has).
        """
        check_choice("damping model", damping_model, DAMPING_MODELS)
        w = 2 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        wj = self.frequencies_rad_s
        z = self.damping_ratio
        if damping_model == "viscous":
            den = wj[None, :] ** 2 - w[:, None] ** 2 + 2j * z * wj[None, :] * w[:, None]
        else:
            den = wj[None, :] ** 2 * (1 + 2j * z) - w[:, None] ** 2 + 0j
        # modal amplitude per unit input: (w^2 G - P) / den   -> (F, N, 6); hysteretic damping
        # scales the whole stiffness operator, so also the stiffness forcing P of the App. A form
        stiff = 1.0 if damping_model == "viscous" else 1 + 2j * z
        num = w[:, None, None] ** 2 * self.inertia_participation[None] - stiff * self.stiffness_participation[None]
        b = num / den[:, :, None]
        h = self.static_output[None] + np.einsum("on,fnb->fob", self.modal_output, b)
        if acceleration_term and self.has_acceleration_term:
            h = h - (w**2 / stiff)[:, None, None] * self.acceleration_output[None]
        return h

    def harmonic_amplitudes(self, frequency_hz, input_phasor, damping_model="viscous") -> np.ndarray:
        """Complex output amplitudes for inputs ``q = Re(Q e^{i w t})``: shape (F, 10).

        ``input_phasor`` is (6,) or (F, 6) (complex, m)."""
        h = self.frequency_response(frequency_hz, damping_model)
        q = np.asarray(input_phasor, dtype=complex)
        if q.ndim == 1:
            return h @ q
        return np.einsum("fob,fb->fo", h, q)


def build_forced_model(basis: ModalBasis, params, damping_ratio: float | None = None,
                       static_correction: bool = True, residual_inertia: bool = True) -> ModalForcedModel:
    """Assemble the modal forced-response model from a modal basis and the circuit parameters.

    Parameters
    ----------
    basis : ModalBasis
    params : CircuitParameters
    damping_ratio : float, optional
        Modal damping ratio zeta in [0, 1); default ``params.modal_damping_ratio`` (5 %, sec 4.3).
    static_correction : bool
        True: static lifting (exact quasi-static response, the residual-flexibility correction
        of the App. A stiffness forcing). False: the paper's uncorrected App. A form.
    residual_inertia : bool
        With the static correction, also the second mode-acceleration term ``R q''``
        (quasi-static stretching only).
    """
    zeta = check_damping(params.modal_damping_ratio if damping_ratio is None else damping_ratio)
    if not static_correction and basis.stretching != "quasi-static":
        raise TrackvibError("the uncorrected App. A form (static_correction=False) needs quasi-static stretching")
    lifting = static_lifting(params) if static_correction else interpolation_lifting(params)
    g = basis.mass_products(lifting)
    p = basis.stiffness_products(lifting)
    ea = params.track.ea_n
    c_static = np.vstack([lifting.midspan_transverse().T, ea * lifting.strain.T])      # (10, 6)
    c_modal = np.vstack([basis.midspan_transverse.T, ea * basis.strain.T])             # (10, N)
    acc = None
    if static_correction and residual_inertia and basis.stretching == "quasi-static":
        res = inertia_residual_lifting(params, lifting)
        c_res = np.vstack([res.midspan_transverse().T, ea * res.strain.T])             # (10, 6)
        acc = -(c_res - c_modal @ (g / basis.frequencies_rad_s[:, None] ** 2))
    return ModalForcedModel(np.asarray(basis.frequencies_rad_s, float), zeta, g, p, c_static, c_modal,
                            bool(static_correction), acc)


# ----------------------------------------------------------------------------- validation helpers
def check_amplitude(value) -> float:
    """Input amplitude: finite and >= 0 (m)."""
    return check_nonnegative("amplitude", value, "m")


def check_frequencies(fmin, fmax, points) -> np.ndarray:
    """Validate a band and point count; return the frequency grid (Hz)."""
    lo, hi = _band(fmin, fmax)
    n = check_int("points", points, 2)
    return np.linspace(lo, hi, n)


def _band(fmin, fmax):
    from .shared.errors import check_band
    return check_band(fmin, fmax)


def check_speed_range(vmin_mph, vmax_mph, points) -> np.ndarray:
    """Validate a speed range (mph, both > 0, vmin < vmax) and point count; return speeds (mph)."""
    lo = check_positive("vmin-mph", vmin_mph, "mph")
    hi = check_positive("vmax-mph", vmax_mph, "mph")
    if lo >= hi:
        raise TrackvibError(f"vmin-mph must be < vmax-mph (0 < vmin-mph < vmax-mph), got {lo:g} >= {hi:g}")
    n = check_int("points", points, 2)
    return np.linspace(lo, hi, n)


def default_amplitude(value=None) -> float:
    """Validated amplitude (m); None gives the Fig 8 amplitude of ``data/excitations.toml``."""
    if value is None:
        from .shared.params import load_fig8
        value = load_fig8().amplitude_m
    return check_amplitude(value)


def check_damping(value) -> float:
    """Modal damping ratio in [0, 1)."""
    return check_range("damping", value, 0.0, 1.0)



# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class HarmonicResponse:
    """Steady-state response to one harmonic input (complex amplitudes, ``x(t) = Re(X e^{iwt})``).

    Attributes
    ----------
    frequency_hz : ndarray (F,)
    midspan_transverse_m : complex ndarray (F, 5)
        Mid-span transverse displacement of spans 1-5, m.
    dynamic_tension_n : complex ndarray (F, 5)
        Dynamic tension ``EA eps`` of spans 1-5, N.
    method : str
        ``"modal"`` or ``"direct"``.
    modes : int or None
        Retained modes (modal method).
    input, direction : str
    amplitude_m : float
    """

    frequency_hz: np.ndarray
    midspan_transverse_m: np.ndarray
    dynamic_tension_n: np.ndarray
    method: str
    modes: int | None
    input: str
    direction: str
    amplitude_m: float

    def to_frame(self):
        """Amplitudes as a DataFrame: ``frequency_hz``, ``midspan_transverse_amplitude_m_span<i>``,
        ``dynamic_tension_amplitude_n_span<i>``."""
        import pandas as pd
        cols = {"frequency_hz": self.frequency_hz}
        for i in range(5):
            cols[f"midspan_transverse_amplitude_m_span{i + 1}"] = np.abs(self.midspan_transverse_m[:, i])
        for i in range(5):
            cols[f"dynamic_tension_amplitude_n_span{i + 1}"] = np.abs(self.dynamic_tension_n[:, i])
        return pd.DataFrame(cols)


# ----------------------------------------------------------------------------- user-level API
def model_for(params, modes: int = 8, damping: float | None = None, static_correction: bool = True,
              residual_inertia: bool = True, stretching: str = "quasi-static") -> ModalForcedModel:
    """The N-mode forced-response model of a circuit (modes from :func:`circuit_basis`);
    ``damping`` defaults to ``params.modal_damping_ratio``."""
    zeta = check_damping(params.modal_damping_ratio if damping is None else damping)
    basis = circuit_basis(params, modes, stretching)
    return build_forced_model(basis, params, zeta, static_correction, residual_inertia)


def harmonic_response(params, frequency_hz, input: str = "front-roadwheel", direction: str = "longitudinal",
                      amplitude_m: float | None = None, modes: int = 8, damping: float | None = None,
                      damping_model: str = "viscous", static_correction: bool = True,
                      residual_inertia: bool = True) -> HarmonicResponse:
    """Steady-state response to a harmonic roadwheel displacement (paper sec 4.4.1, Fig 8).

    Parameters
    ----------
    params : CircuitParameters
    frequency_hz : array_like
        Excitation frequencies, Hz.
    input : {"front-roadwheel", "rear-roadwheel"}
    direction : {"longitudinal", "transverse"}
        Along the end span's tangent (U_1 / U_5) or normal (V_1 / V_5).
    amplitude_m : float, optional
        Displacement amplitude, m (>= 0); default the Fig 8 amplitude of ``data/excitations.toml``.
    modes : int
        Retained modes N (>= 1).
    damping : float, optional
        Modal damping ratio zeta in [0, 1); default ``params.modal_damping_ratio``.
    damping_model : {"viscous", "hysteretic"}
    static_correction, residual_inertia : bool
        See :func:`build_forced_model`.
    """
    b = harmonic_input_index(input, direction)
    amp = default_amplitude(amplitude_m)
    model = model_for(params, modes, damping, static_correction, residual_inertia)
    h = model.frequency_response(frequency_hz, damping_model)[:, :, b] * amp
    return HarmonicResponse(np.atleast_1d(np.asarray(frequency_hz, float)), h[:, :5], h[:, 5:],
                            method="modal", modes=model.mode_count, input=input, direction=direction,
                            amplitude_m=amp)


def mode_count_convergence(params, frequency_hz, mode_counts=(1, 2, 3, 4, 5, 6, 7, 8), input="front-roadwheel",
                           direction="longitudinal", amplitude_m=None, damping=None, reference=None):
    """Peak mid-span amplitude and peak dynamic tension per span for 1, 2, 3, ... retained modes.

    Parameters
    ----------
    reference : HarmonicResponse, optional
        If given (e.g. :func:`continuum.direct.direct_harmonic_response` or many modes), the
        error columns ``*_error`` are ``max_f |H_N - H_ref| / max_f |H_ref|`` per span.

    Returns
    -------
    pandas.DataFrame
        One row per mode count: ``modes``, ``midspan_peak_m_span<i>``, ``tension_peak_n_span<i>``
        (and errors when a reference is given).
    """
    import pandas as pd
    rows = []
    for n in mode_counts:
        r = harmonic_response(params, frequency_hz, input, direction, amplitude_m, n, damping,
                              damping_model="viscous" if reference is None or reference.method != "direct"
                              else "hysteretic")
        row = {"modes": int(n)}
        for i in range(5):
            row[f"midspan_peak_m_span{i + 1}"] = float(np.abs(r.midspan_transverse_m[:, i]).max())
            row[f"tension_peak_n_span{i + 1}"] = float(np.abs(r.dynamic_tension_n[:, i]).max())
        if reference is not None:
            for i in range(5):
                rv = reference.midspan_transverse_m[:, i]
                rt = reference.dynamic_tension_n[:, i]
                row[f"midspan_error_span{i + 1}"] = float(np.abs(r.midspan_transverse_m[:, i] - rv).max()
                                                          / np.abs(rv).max())
                row[f"tension_error_span{i + 1}"] = float(np.abs(r.dynamic_tension_n[:, i] - rt).max()
                                                         / np.abs(rt).max())
        rows.append(row)
    return pd.DataFrame(rows)


def polygonal_sites_from_geometry(geometry=None) -> PolygonalSites:
    """Polygonal-action sites of the track geometry (radii and fractional pitch counts)."""
    if geometry is None:
        from .shared.geometry import load_geometry
        geometry = load_geometry()
    radii = (geometry.roadwheel_radius_m, geometry.wheel_radius("idler"), geometry.wheel_radius("sprocket"),
             geometry.roadwheel_radius_m)
    counts = np.concatenate([[0.0], np.cumsum(geometry.site_pitch_counts)])
    return PolygonalSites.from_pitch_counts(radii, counts, geometry.pitch_length_m)


def roadarm_matrix_from_geometry(geometry=None) -> np.ndarray:
    """:func:`roadarm_input_matrix` with the k_u, k_v of the track geometry (eqs 17-18)."""
    if geometry is None:
        from .shared.geometry import load_geometry
        geometry = load_geometry()
    return roadarm_input_matrix(geometry.k_u1, geometry.k_v1, geometry.k_u5, geometry.k_v5)


#: Inputs of the "vehicle" view of the model: roadarm angles and the four polygonal sites.
VEHICLE_INPUTS = ("roadarm_front_rad", "roadarm_rear_rad", "polygonal_front_roadwheel_m", "polygonal_idler_m",
                  "polygonal_sprocket_m", "polygonal_rear_roadwheel_m")


def vehicle_input_matrix(geometry=None) -> np.ndarray:
    """Map the :data:`VEHICLE_INPUTS` (alpha_1, alpha_5 in rad; the four polygonal-site
    displacements in m) onto the six boundary inputs: ``q = T @ u``, shape (6, 6).

    The polygonal displacement at a roadwheel adds to that roadwheel's transverse input
    (eqs 17-22 prescribe V_1(0) = k_v1 alpha_1 + k_pfr cos(...)).
    """
    t = np.zeros((N_INPUTS, len(VEHICLE_INPUTS)))
    t[:, :2] = roadarm_matrix_from_geometry(geometry)
    for k, site in enumerate(POLYGONAL_SITES):
        t[POLYGONAL_INPUT[site], 2 + k] = 1.0
    return t


@dataclass(frozen=True)
class PolygonalResponse:
    """Steady-state response to polygonal action versus vehicle speed (paper sec 4.4.2, Fig 9).

    Attributes
    ----------
    speed_m_s, frequency_hz : ndarray (V,)
        Vehicle speed and pitch-passing frequency ``V / L_pitch``.
    midspan_transverse_m : complex ndarray (V, 5)
        Nominal pitch.
    band_min_m, band_max_m : ndarray (V, 5)
        Envelope of the mid-span amplitude over pitch lengths ``(1 +- band) L_pitch`` (phases,
        amplitudes (A11) and Omega (23) all recomputed), m.
    pitch_length_m, pitch_band_fraction : float
    modes : int
    """

    speed_m_s: np.ndarray
    frequency_hz: np.ndarray
    midspan_transverse_m: np.ndarray
    band_min_m: np.ndarray
    band_max_m: np.ndarray
    pitch_length_m: float
    pitch_band_fraction: float
    modes: int


def polygonal_response(params, speed_m_s, modes: int = 8, damping: float | None = None, sites: PolygonalSites | None = None,
                       pitch_band_fraction: float = 0.02, band_samples: int = 21) -> PolygonalResponse:
    """Mid-span amplitude of every span under polygonal action at each vehicle speed.

    The four sites are driven at ``Omega = 2 pi V / L_pitch`` with (A11) amplitudes and the
    fractional-pitch phases; the pitch-length band recomputes all three for
    ``band_samples`` pitch lengths in ``(1 +- pitch_band_fraction) L_pitch``.
    """
    v = np.atleast_1d(np.asarray(speed_m_s, dtype=float))
    if np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise TrackvibError("speed must be positive and finite (in m/s)")
    band = check_range("pitch band fraction", pitch_band_fraction, 0.0, 0.5)
    n_band = check_int("band samples", band_samples, 2)
    sites = polygonal_sites_from_geometry() if sites is None else sites
    model = model_for(params, modes, damping)
    p0 = sites.pitch_length_m

    def amplitudes(pitch):
        f = v / pitch
        q = polygonal_phasors(sites, pitch)
        return model.harmonic_amplitudes(f, q)[:, :5]

    nominal = amplitudes(p0)
    env = np.stack([np.abs(amplitudes(p)) for p in np.linspace((1 - band) * p0, (1 + band) * p0, n_band)])
    return PolygonalResponse(v, v / p0, nominal, env.min(axis=0), env.max(axis=0), p0, band, model.mode_count)


@dataclass(frozen=True)
class RoadarmResponse:
    """Time response to roadarm motion with polygonal action superposed (paper sec 4.4.3, Fig 11).

    Attributes
    ----------
    time_s : ndarray (T,)
    alpha_front_rad, alpha_rear_rad : ndarray (T,)
    midspan_transverse_m, dynamic_tension_n : ndarray (5, T)
    speed_m_s : float or None
        Vehicle speed of the superposed polygonal action (None: roadarm motion only).
    polygonal_frequency_hz : float or None
    modes : int
    """

    time_s: np.ndarray
    alpha_front_rad: np.ndarray
    alpha_rear_rad: np.ndarray
    midspan_transverse_m: np.ndarray
    dynamic_tension_n: np.ndarray
    speed_m_s: float | None
    polygonal_frequency_hz: float | None
    modes: int


def roadarm_time_response(params, time_s, alpha_front_rad, alpha_rear_rad, speed_m_s=None,
                          alpha_front_accel_rad_s2=None, alpha_rear_accel_rad_s2=None, modes: int = 8,
                          damping: float | None = None, geometry=None, model: ModalForcedModel | None = None,
                          sites: PolygonalSites | None = None) -> RoadarmResponse:
    """Response of the N-mode model to roadarm histories alpha_1(t), alpha_5(t) (eqs 17-18) with
    the polygonal action of the vehicle speed superposed (eqs 19-23).

    The roadarm part starts at rest in the static configuration of the first sample and is
    stepped exactly (:func:`continuum.timeresponse.simulate`); the polygonal part, the vehicle
    having run at constant speed before t = 0, is the exact steady state
    ``Re(H(Omega) Q e^{i Omega t})`` added by superposition (no start-up transient).

    Parameters
    ----------
    time_s : array (T,)
        Uniform sample times, s.
    alpha_front_rad, alpha_rear_rad : array (T,)
        Roadarm angles (positive: roadwheel up relative to the hull), rad.
    speed_m_s : float, optional
        Vehicle speed for the polygonal action (None: no polygonal action).
    alpha_front_accel_rad_s2, alpha_rear_accel_rad_s2 : array (T,), optional
        Angular accelerations (e.g. from the vehicle integrator) for the ``R q''`` term of the
        mode-acceleration correction; if omitted they are differentiated robustly
        (Savitzky-Golay, :func:`continuum.timeresponse.second_derivative`).  The modal
        equations themselves need no derivatives (:mod:`continuum.timeresponse`).
    modes, damping : int, float
    geometry : TrackGeometry, optional
        For k_u, k_v and the polygonal sites (default :func:`continuum.shared.geometry.load_geometry`).
    model : ModalForcedModel, optional
        Prebuilt model (skips the mode computation).
    """
    from .timeresponse import second_derivative, simulate

    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise TrackvibError("time_s must be a 1-D array of at least 2 samples (in s)")
    h = float(t[1] - t[0])
    if h <= 0 or np.ptp(np.diff(t)) > 1e-6 * h:
        raise TrackvibError("time_s must be uniformly increasing (in s)")
    af, ar = np.asarray(alpha_front_rad, float), np.asarray(alpha_rear_rad, float)
    if af.shape != t.shape or ar.shape != t.shape or not np.isfinite(af.sum() + ar.sum()):
        raise TrackvibError("roadarm angles must be finite arrays with one value per time sample (in rad)")
    a = np.vstack([af, ar])
    model = model_for(params, modes, damping) if model is None else model
    if geometry is None:
        from .shared.geometry import load_geometry
        geometry = load_geometry()
    g = roadarm_matrix_from_geometry(geometry)
    aa = None
    if model.has_acceleration_term:
        if alpha_front_accel_rad_s2 is not None and alpha_rear_accel_rad_s2 is not None:
            aaf = np.asarray(alpha_front_accel_rad_s2, float)
            aar = np.asarray(alpha_rear_accel_rad_s2, float)
            if aaf.shape != t.shape or aar.shape != t.shape:
                raise TrackvibError("roadarm accelerations must have one value per time sample (in rad/s^2)")
            aa = np.vstack([aaf, aar])
        else:
            aa = second_derivative(a, h)
    f_poly = None
    harmonic = None
    if speed_m_s is not None:
        # the vehicle has been running at this speed: polygonal action in steady state (exact)
        v = check_positive("speed", speed_m_s, "m/s")
        sites = polygonal_sites_from_geometry(geometry) if sites is None else sites
        omega = polygonal_frequency_rad_s(v, sites.pitch_length_m)
        f_poly = float(omega / (2 * np.pi))
        y_poly = model.harmonic_amplitudes(f_poly, polygonal_phasors(sites))[0]               # (10,)
        harmonic = (y_poly * np.exp(1j * omega * t[0]), omega)   # simulate counts time from t[0]
    r = simulate(model, h, a, accelerations_m_s2=aa, input_matrix=g, steady_harmonic=harmonic)
    y = r.outputs
    return RoadarmResponse(t, a[0], a[1], y[:5], y[5:],
                           None if speed_m_s is None else float(speed_m_s), f_poly, model.mode_count)
