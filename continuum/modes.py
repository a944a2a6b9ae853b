"""Natural modes of the circuit and of the test span (paper sec 4.2, Fig 7; the eigenfunctions of eq (26)).

The natural frequencies come from :func:`continuum.circuit.natural_frequencies` (complete, exact
count) and are certified against the Ritz model of :mod:`continuum.galerkin`; each mode shape is
the null vector of R(w) (eq 24) evaluated with the exact span solution.

Orthogonality is in the kinetic-energy inner product of the model (the paper's printed eq (28)
omits the weights; derived here from the energies instead)::

    <phi_j, phi_k> = sum_i rho int_0^L_i (V_ij V_ik [+ U_ij U_ik]) dS + sum_w I_w theta_wj theta_wk

where the U term is present for dynamic stretching only (quasi-static stretching is massless,
eq 4).  ``modal_masses_kg[j] = <phi_j, phi_j>``.

Normalisation: every shape is scaled so that its largest displacement component (|U| or |V|,
over all spans, sampled on ``n_points`` uniform points per span including the ends) is exactly
1 and positive there.  A modal coordinate beta_j = 1 m is therefore a mode whose peak
displacement is 1 m; the modal equation is m_j (beta_j'' + w_j^2 beta_j) = <f, phi_j>.
Per unit modal coordinate, shapes are in m/m, wheel rotations in rad/m and the dynamic tension
EA eps_i(S) in N/m.  Multiply the shape by ``1/sqrt(modal_masses_kg)`` for unit modal mass.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .circuit import SpanChain, natural_frequencies, null_vectors
from .shared.errors import check_int, check_positive
from .galerkin import certify_roots
from .span import check_stretching, quasi_static_fields, transfer_matrix

KINDS = ("transverse", "longitudinal")


def _fields(chain: SpanChain, span: int, omegas, coefficients, s_m, stretching):
    """U, V, strain of span ``span`` (0-based) for k modes: arrays (len(s), k)."""
    sp = chain.spans[span]
    block = np.asarray(coefficients)[4 * span: 4 * span + 4]  # (4, k)
    s = np.asarray(s_m, dtype=float)[:, None]
    w = np.asarray(omegas, dtype=float)[None, :]
    if stretching == "quasi-static":
        return quasi_static_fields(sp, w, [block[i][None, :] for i in range(4)], s)
    t = transfer_matrix(sp, w, s, "dynamic")  # (n, k, 4, 4)
    z = np.einsum("nkij,jk->nki", t, block)
    return z[..., 0], z[..., 2], z[..., 1]


@dataclass(frozen=True, eq=False)
class CircuitModes:
    """Natural modes of a span chain below ``fmax_hz`` (the circuit, or the one-span test span).

    Attributes
    ----------
    chain : SpanChain
    case : str
        ``"circuit"`` or ``"test-span"``.
    stretching : str
        ``"quasi-static"`` or ``"dynamic"``.
    fmax_hz : float
        Band searched, Hz: every natural frequency below it is listed.
    omegas_rad_s : ndarray (n,)
        Natural circular frequencies, ascending, rad/s (repeated roots repeated).
    coefficients : ndarray (4 n_spans, n)
        Normalised unknowns of R(w) a = 0 per mode (layout: :func:`continuum.circuit.circuit_matrix`).
    modal_masses_kg : ndarray (n,)
        <phi_j, phi_j> of the normalised shapes, kg.
    kinetic_energy_fractions : ndarray (n, n_spans + 1)
        Share of each span's (and, last column, all wheels') kinetic energy in the mode.
    longitudinal_fractions : ndarray (n,)
        Share of longitudinal kinetic energy (rho U_t^2 of the spans and the wheel rotations).
    kind : tuple of str
        ``"longitudinal"`` when that share exceeds 1/2, else ``"transverse"``.
    dominant_span : ndarray of int (n,)
        Span (1-based) with the largest kinetic energy.
    wheel_rotations_rad : ndarray (n_spans - 1, n)
        theta_i per unit modal coordinate (eq 16), rad/m.
    tension_amplitude_n : ndarray (n, n_spans)
        Largest |EA eps_i(S)| per unit modal coordinate in each span, N/m (uniform along a span
        for quasi-static stretching).
    sample_positions_m : tuple of ndarray
        Per span, the uniform sample points S, m.
    sampled_u_m, sampled_v_m, sampled_tension_n : tuple of ndarray (n_points, n)
        U_i(S), V_i(S) (m/m) and EA eps_i(S) (N/m) at those points, per span.
    ritz_omegas_rad_s : ndarray or None
        The certifying Ritz frequencies (upper bounds, matched one to one), rad/s.
    """

    chain: SpanChain
    case: str
    stretching: str
    fmax_hz: float
    omegas_rad_s: np.ndarray
    coefficients: np.ndarray
    modal_masses_kg: np.ndarray
    kinetic_energy_fractions: np.ndarray
    longitudinal_fractions: np.ndarray
    kind: tuple
    dominant_span: np.ndarray
    wheel_rotations_rad: np.ndarray
    tension_amplitude_n: np.ndarray
    sample_positions_m: tuple
    sampled_u_m: tuple
    sampled_v_m: tuple
    sampled_tension_n: tuple
    ritz_omegas_rad_s: np.ndarray | None = field(default=None)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies, Hz, ascending."""
        return self.omegas_rad_s / (2.0 * math.pi)

    @property
    def n_modes(self) -> int:
        return int(self.omegas_rad_s.size)

    def fields(self, mode: int, span: int, s_m):
        """Exact U_i(S), V_i(S) (m/m) and dynamic tension EA eps_i(S) (N/m) of one mode.

        Parameters
        ----------
        mode : int
            Mode index, 0-based (ascending frequency).
        span : int
            Span number, 1-based.
        s_m : array_like
            Positions along the span, m.
        """
        mode = check_int("mode", mode, 0, self.n_modes - 1)
        span = check_int("span", span, 1, self.chain.n_spans)
        s = np.atleast_1d(np.asarray(s_m, dtype=float))
        u, v, e = _fields(self.chain, span - 1, self.omegas_rad_s[[mode]], self.coefficients[:, [mode]], s,
                          self.stretching)
        shape = np.shape(s_m)
        return (u[:, 0].reshape(shape), v[:, 0].reshape(shape),
                (self.chain.ea_n * e[:, 0]).reshape(shape))

    def mass_matrix(self, n_gauss: int | None = None) -> np.ndarray:
        """Kinetic-energy inner products <phi_j, phi_k> of all modes (n x n), kg."""
        return _mass_matrix(self.chain, self.omegas_rad_s, self.coefficients, self.stretching, n_gauss)

    def orthogonality(self) -> np.ndarray:
        """<phi_j, phi_k> / sqrt(m_j m_k): the identity up to round-off."""
        m = self.mass_matrix()
        d = np.sqrt(np.diag(m))
        return m / np.outer(d, d)

    def to_frame(self):
        """One row per mode: frequency, kind, dominant span, modal mass, energy shares, tensions."""
        import pandas as pd
        n_s = self.chain.n_spans
        data = {"mode": np.arange(1, self.n_modes + 1), "frequency_hz": self.frequencies_hz,
                "kind": list(self.kind), "dominant_span": self.dominant_span,
                "modal_mass_kg": self.modal_masses_kg}
        for i in range(n_s):
            data[f"ke_fraction_span{i + 1}"] = self.kinetic_energy_fractions[:, i]
        data["ke_fraction_wheels"] = self.kinetic_energy_fractions[:, n_s]
        for i in range(n_s):
            data[f"tension_amplitude_n_per_m_span{i + 1}"] = self.tension_amplitude_n[:, i]
        return pd.DataFrame(data)


def _gauss(chain, omegas, n_gauss):
    if n_gauss is None:
        a_max = max(float(np.max(omegas, initial=0.0)) * s.length_m / s.transverse_wave_speed_m_s
                    for s in chain.spans)
        n_gauss = int(24 + math.ceil(0.75 * a_max))
    return np.polynomial.legendre.leggauss(n_gauss)


def _energies(chain, omegas, coefficients, stretching, n_gauss=None):
    """Per-span transverse and longitudinal Gram matrices and the wheel Gram matrix."""
    xg, wg = _gauss(chain, omegas, n_gauss)
    trans, longi = [], []
    for i, sp in enumerate(chain.spans):
        s = 0.5 * sp.length_m * (xg + 1.0)
        w = 0.5 * sp.length_m * wg * sp.density_kg_per_m
        u, v, _ = _fields(chain, i, omegas, coefficients, s, stretching)
        trans.append((v.T * w) @ v)
        longi.append((u.T * w) @ u if stretching == "dynamic" else np.zeros((u.shape[1],) * 2))
    theta = np.zeros((chain.n_spans - 1, np.shape(coefficients)[1]))
    for i, r in enumerate(chain.wheel_radii_m):
        u0, _, e0 = _fields(chain, i + 1, omegas, coefficients, [0.0], stretching)
        rim = u0[0]
        if chain.contact_lengths_m:   # the rim beyond the contact spring (SpanChain.contact_lengths_m)
            rim = u0[0] - chain.contact_lengths_m[2 * (i + 1)] * e0[0]
        theta[i] = rim / r
    wheels = (theta.T * np.array(chain.wheel_inertias_kg_m2)) @ theta
    return trans, longi, wheels, theta


def _mass_matrix(chain, omegas, coefficients, stretching, n_gauss=None):
    trans, longi, wheels, _ = _energies(chain, omegas, coefficients, stretching, n_gauss)
    return sum(trans) + sum(longi) + wheels


def chain_modes(chain: SpanChain, fmax_hz: float, stretching: str = "quasi-static", case: str = "circuit",
                certify: bool = True, n_points: int = 51) -> CircuitModes:
    """All modes of ``chain`` below ``fmax_hz`` (see :func:`circuit_modes`)."""
    fmax_hz = check_positive("fmax_hz (fmax)", fmax_hz, "Hz")
    check_stretching(stretching)
    n_points = check_int("n_points", n_points, 2)
    omegas = natural_frequencies(chain, fmax_hz, stretching)
    ritz = certify_roots(chain, omegas, fmax_hz, stretching) if certify else None
    n = omegas.size
    coeffs = np.zeros((4 * chain.n_spans, n))
    groups = []  # (first, last + 1) of repeated roots (multiplicity from the exact count)
    j = 0
    while j < n:
        k = j + 1
        while k < n and omegas[k] - omegas[j] <= 1e-11 * omegas[j]:
            k += 1
        groups.append((j, k))
        j = k
    if groups:
        firsts = np.array([g[0] for g in groups])
        vt = null_vectors(chain, omegas[firsts], 1, stretching, all_vectors=True)
        for (j, k), v in zip(groups, vt):
            vecs = v[:, -(k - j):]
            if k - j > 1:  # make the repeated-root shapes mass-orthogonal
                m = _mass_matrix(chain, omegas[j:k], vecs, stretching)
                _, q = np.linalg.eigh(m)
                vecs = vecs @ q
            coeffs[:, j:k] = vecs
    # normalise: peak |U| or |V| over the sampled circuit = 1, positive there
    positions = tuple(np.linspace(0.0, sp.length_m, n_points) for sp in chain.spans)
    sampled = [_fields(chain, i, omegas, coeffs, positions[i], stretching) for i in range(chain.n_spans)]
    stack = np.concatenate([np.concatenate([u, v], 0) for u, v, _ in sampled], 0)  # (points, n)
    peak_idx = np.argmax(np.abs(stack), axis=0)
    scale = 1.0 / stack[peak_idx, np.arange(n)] if n else np.ones(0)
    coeffs = coeffs * scale
    sampled = [(u * scale, v * scale, e * scale) for u, v, e in sampled]
    trans, longi, wheels, theta = _energies(chain, omegas, coeffs, stretching)
    span_ke = np.array([np.diag(t) + np.diag(lo) for t, lo in zip(trans, longi)]).T  # (n, n_spans)
    wheel_ke = np.diag(wheels)
    total = span_ke.sum(axis=1) + wheel_ke
    longitudinal = (sum(np.diag(lo) for lo in longi) + wheel_ke) / total
    kind = tuple(KINDS[1] if f > 0.5 else KINDS[0] for f in longitudinal)
    ea = chain.ea_n
    tension = np.array([np.max(np.abs(ea * e), axis=0) for _, _, e in sampled]).T.reshape(n, chain.n_spans)
    return CircuitModes(
        chain=chain, case=case, stretching=stretching, fmax_hz=fmax_hz, omegas_rad_s=omegas,
        coefficients=coeffs, modal_masses_kg=total,
        kinetic_energy_fractions=np.column_stack([span_ke, wheel_ke]) / total[:, None],
        longitudinal_fractions=longitudinal, kind=kind,
        dominant_span=np.argmax(span_ke, axis=1) + 1 if n else np.zeros(0, dtype=int),
        wheel_rotations_rad=theta, tension_amplitude_n=tension, sample_positions_m=positions,
        sampled_u_m=tuple(u for u, _, _ in sampled), sampled_v_m=tuple(v for _, v, _ in sampled),
        sampled_tension_n=tuple(ea * e for _, _, e in sampled), ritz_omegas_rad_s=ritz)


def circuit_modes(params, fmax_hz: float = 20.0, stretching: str = "quasi-static", certify: bool = True,
                  n_points: int = 51, held_wheels: tuple = (), contact_lengths_m: tuple = ()) -> CircuitModes:
    """Every natural mode of the track circuit below ``fmax_hz`` (paper sec 4.2, Fig 7).

    Parameters
    ----------
    params : CircuitParameters
        From :func:`continuum.shared.params.load_circuit` (span inclinations from the geometry).
    fmax_hz : float
        Band, Hz (> 0).
    stretching : {"quasi-static", "dynamic"}
        The paper's massless stretching, or with the longitudinal inertia of eqs (1)-(2).
    certify : bool
        Check the list against the Ritz model (:func:`continuum.galerkin.certify_roots`); raises
        TrackvibError when completeness cannot be certified.
    n_points : int
        Uniform sample points per span for the sampled shapes and the normalisation.
    held_wheels : tuple of int
        Wheels with prescribed rotation (e.g. ``(4,)``: the driven sprocket); not certified by the
        Ritz model (``certify`` is ignored for them).
    contact_lengths_m : tuple of float
        Compliance of the track's hold on the wheels (:class:`continuum.circuit.SpanChain`); not
        certified by the Ritz model either.
    """
    chain = SpanChain.from_circuit(params, held_wheels, contact_lengths_m)
    return chain_modes(chain, fmax_hz, stretching, "circuit",
                       certify and not chain.held_wheels and not chain.contact_lengths_m, n_points)


def test_span_modes(span_params, fmax_hz: float = 150.0, stretching: str = "quasi-static",
                    certify: bool = True, n_points: int = 51) -> CircuitModes:
    """Every natural mode below ``fmax_hz`` of the fixed-fixed test span (paper sec 3, Table 1).

    ``span_params`` is a :class:`continuum.shared.params.TestSpanParameters`; the span is horizontal
    (K = rho g / P0) and fixed at both ends (U = V = 0), the paper's sec 3.1 boundary conditions.
    """
    return chain_modes(SpanChain.from_test_span(span_params), fmax_hz, stretching, "test-span", certify,
                       n_points)


test_span_modes.__test__ = False  # not a pytest test
