"""Independent Rayleigh-Ritz (Galerkin) model of a span chain: the cross-check of the roots of R(w).

Same physics as eqs (1)-(2), (13)-(16), different method: admissible functions instead of the
exact span solution, a symmetric generalized eigenproblem K x = w^2 M x instead of det R(w) = 0.

Degrees of freedom: the longitudinal pitch-line displacements u_i = r_i theta_i of the n - 1 wheels
(eq 16; the chain ends are fixed) and, per span, a sine series V = sum_n q_n sin(n pi S / L).

* quasi-static stretching: the strain of eq (5) is uniform, eps = (u_end - u_start)/L - (K/L) int V
  (the exact minimiser over U of the stretching energy), strain energy
  1/2 sum [P0 int V'^2 + EA L eps^2], kinetic energy 1/2 sum [rho int V_t^2] + 1/2 sum I theta_t^2
  (the stretching is massless, eq 4);
* dynamic stretching: U = u_start (1 - S/L) + u_end S/L + sum_n p_n sin(n pi S / L) is a field of its
  own, strain energy 1/2 EA int (U' - K V)^2, kinetic energy 1/2 rho int (U_t^2 + V_t^2).

Being a Ritz model, its n-th eigenvalue is an upper bound of the exact n-th eigenvalue and converges
to it from above as terms are added: the basis of :func:`certify_roots`.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import eigh

from .shared.errors import TrackvibError, check_int
from .span import check_stretching


def terms_for_band(chain, fmax_hz: float, extra: int = 16) -> tuple:
    """Sine terms per span: the string modes below 2 fmax plus ``extra``.

    With ``extra`` = 6 (quasi-static) / 16 (dynamic) the Ritz frequencies in the band are within
    ~1e-7 / ~1e-6 of the roots for the paper's circuit (tests/continuum/test_galerkin.py).
    """
    out = []
    for s in chain.spans:
        n_band = math.ceil(2.0 * s.length_m * 2.0 * fmax_hz / s.transverse_wave_speed_m_s)
        out.append(n_band + extra)
    return tuple(out)


def galerkin_matrices(chain, n_terms, stretching: str = "quasi-static"):
    """Stiffness and mass matrices (K, M) of the Ritz model.

    Parameters
    ----------
    chain : continuum.circuit.SpanChain
    n_terms : int or sequence of int
        Sine terms per span (for V, and for U in the dynamic variant).
    stretching : {"quasi-static", "dynamic"}

    Returns
    -------
    (K, M) : symmetric ndarrays; DOF order: wheel displacements u_1..u_{n-1} [m], then per span
        the V sine amplitudes [m] (and, dynamic, the U sine amplitudes [m]).
    """
    check_stretching(stretching)
    n_spans = chain.n_spans
    terms = [n_terms] * n_spans if np.ndim(n_terms) == 0 else list(n_terms)
    terms = [check_int("n_terms", t, 1) for t in terms]
    n_w = n_spans - 1
    per_span = [t * (2 if stretching == "dynamic" else 1) for t in terms]
    n_dof = n_w + sum(per_span)
    k_mat = np.zeros((n_dof, n_dof))
    m_mat = np.zeros((n_dof, n_dof))
    m_mat[np.arange(n_w), np.arange(n_w)] = chain.wheel_masses_kg
    start = n_w
    for j, (s, t) in enumerate(zip(chain.spans, terms)):
        length, rho, p0, ea, k = s.length_m, s.density_kg_per_m, s.tension_n, s.ea_n, s.curvature_per_m
        n = np.arange(1, t + 1)
        kn = n * math.pi / length
        iv = start + np.arange(t)  # V sine dofs
        ends = [j - 1 if j > 0 else None, j if j < n_w else None]  # wheel dofs at S = 0 and S = L
        m_mat[iv, iv] += rho * length / 2.0
        k_mat[iv, iv] += p0 * kn ** 2 * length / 2.0
        if stretching == "quasi-static":
            # eps = g . x, stretching energy EA L eps^2 / 2
            g = np.zeros(n_dof)
            if ends[0] is not None:
                g[ends[0]] -= 1.0 / length
            if ends[1] is not None:
                g[ends[1]] += 1.0 / length
            g[iv] = -k * (1.0 - (-1.0) ** n) / (n * math.pi)
            k_mat += ea * length * np.outer(g, g)
        else:
            iu = iv + t  # U sine dofs
            # Gauss-Legendre quadrature, exact for these trigonometric products to round-off
            xg, wg = np.polynomial.legendre.leggauss(2 * t + 24)
            sg = 0.5 * length * (xg + 1.0)
            wg = 0.5 * length * wg
            sin = np.sin(np.outer(sg, kn))
            cos = np.cos(np.outer(sg, kn))
            # U and eps = U' - K V on the quadrature points as rows x dofs
            u_basis = np.zeros((sg.size, n_dof))
            e_basis = np.zeros((sg.size, n_dof))
            if ends[0] is not None:
                u_basis[:, ends[0]] += 1.0 - sg / length
                e_basis[:, ends[0]] += -1.0 / length
            if ends[1] is not None:
                u_basis[:, ends[1]] += sg / length
                e_basis[:, ends[1]] += 1.0 / length
            u_basis[:, iu] += sin
            e_basis[:, iu] += cos * kn
            e_basis[:, iv] += -k * sin
            k_mat += ea * (e_basis.T * wg) @ e_basis
            m_mat += rho * (u_basis.T * wg) @ u_basis
        start += per_span[j]
    return k_mat, m_mat


def galerkin_frequencies(chain, n_terms, stretching: str = "quasi-static", fmax_hz: float | None = None):
    """Ritz natural frequencies, rad/s, ascending (only those below ``fmax_hz`` if given)."""
    k_mat, m_mat = galerkin_matrices(chain, n_terms, stretching)
    if stretching == "quasi-static":  # M is diagonal: a standard symmetric problem is cheaper
        d = 1.0 / np.sqrt(np.diag(m_mat))
        lam = np.linalg.eigvalsh(k_mat * d[:, None] * d[None, :])
        if fmax_hz is not None:
            lam = lam[lam <= (2 * math.pi * fmax_hz) ** 2]
        return np.sqrt(np.maximum(lam, 0.0))
    if fmax_hz is None:
        lam = eigh(k_mat, m_mat, eigvals_only=True)
    else:
        lam = eigh(k_mat, m_mat, eigvals_only=True, subset_by_value=(-np.inf, (2 * math.pi * fmax_hz) ** 2))
    return np.sqrt(np.maximum(lam, 0.0))


def certify_roots(chain, roots_rad_s, fmax_hz: float, stretching: str = "quasi-static",
                  n_terms=None, rtol: float = 1e-4):
    """Check that ``roots_rad_s`` are all the natural frequencies below ``fmax_hz``, or raise.

    The Ritz eigenvalues w_G,j bound the exact w_j from above.  Accepted when (1) the Ritz model has
    no more frequencies below fmax than there are roots, (2) w_G,j >= w_j (1 - 1e-9) for every j and
    (3) w_G,j <= w_j (1 + rtol): a missed root shifts the list so that (2) or (3) fails by the gap
    between neighbouring roots (> rtol for this chain), a duplicated root fails (2).

    Returns
    -------
    ndarray : the Ritz frequencies matched to the roots, rad/s.
    """
    roots = np.asarray(roots_rad_s, dtype=float)
    extra = 6 if stretching == "quasi-static" else 16
    base = np.array(terms_for_band(chain, fmax_hz, extra) if n_terms is None else
                    np.broadcast_to(n_terms, (chain.n_spans,)), dtype=int)
    for factor in (1, 2, 4):  # a Ritz list that is merely unconverged is refined before giving up
        problems, unconverged, wg = _compare(chain, roots, fmax_hz, stretching, base * factor, rtol)
        if not problems or not unconverged:
            break
    if problems:
        raise TrackvibError("completeness of the natural frequencies below "
                            f"{fmax_hz:g} Hz could not be certified ({stretching} stretching): "
                            + "; ".join(problems)
                            + "; try a slightly different --fmax, or more Ritz terms (n_terms)")
    return wg[: roots.size]


def _compare(chain, roots, fmax_hz, stretching, n_terms, rtol):
    """Problems found comparing roots with the Ritz list; whether more terms could cure them."""
    w_max = 2.0 * math.pi * fmax_hz
    wg = galerkin_frequencies(chain, tuple(int(t) for t in n_terms), stretching,
                              fmax_hz * (1.0 + 2.0 * rtol) + 1e-9)
    n = roots.size
    problems = []
    unconverged = False
    if np.sum(wg < w_max * (1.0 - 1e-9)) > n:
        problems.append(f"the Ritz model has {np.sum(wg < w_max)} frequencies below {fmax_hz:g} Hz, "
                        f"the root finder {n}")
    if wg.size < n:
        problems.append(f"the Ritz model has only {wg.size} frequencies up to {fmax_hz * (1 + 2 * rtol):g} Hz "
                        f"for {n} roots")
    else:
        rel = wg[:n] / roots - 1.0
        if np.any(rel < -1e-9):
            j = int(np.argmin(rel))
            problems.append(f"Ritz frequency {j + 1} ({wg[j] / 2 / math.pi:.6g} Hz) lies below root "
                            f"{j + 1} ({roots[j] / 2 / math.pi:.6g} Hz): a root is missing")
        if np.any(rel > rtol):
            j = int(np.argmax(rel))
            problems.append(f"Ritz frequency {j + 1} exceeds root {j + 1} by {rel[j]:.2g} (> {rtol:g}) with "
                            f"up to {int(max(n_terms))} terms per span: a root is duplicated or the Ritz model "
                            "is not converged")
            unconverged = not np.any(rel < -1e-9)
    return problems, unconverged, wg
