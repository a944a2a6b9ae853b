"""Moving and bending span in the modes of the stationary model: gyroscopic, centripetal and bending terms.

Two corrections of the paper's span element (eqs 1-2) that are small and smooth enough to enter
as coupling matrices in the modal coordinates of the stationary quasi-static model
(:mod:`continuum.modal`) instead of a new span element:

* *transport* (axially moving span).  The track material moves through the fixed spans with the
  track speed V relative to the hull.  For the transverse motion of a string moving with axial
  velocity c (Wickert & Mote 1990) the inertia is ``rho (V_tt + 2 c V_tS + c^2 V_SS)``; with
  V = 0 at the wheels the Galerkin projection on the mass-normalised modes psi_j adds

      gyroscopic matrix      G_ij = 2 rho c int psi_i psi_j'      (skew-symmetric)
      centripetal stiffness  K_ij = -rho c^2 int psi_i' psi_j'

  summed over the spans.  A single taut span then tends, as modes are added, to the moving-string
  closed form ``w_n = n pi c_t / L (1 - c^2 / c_t^2)``.  Forward driving moves the upper run from
  the sprocket to the idler, i.e. towards -S on every span of the circuit: ``c = -V``.
  Longitudinal transport terms are left out (the longitudinal wave speed is 290 m/s against
  V < 5 m/s: relative effect < 3e-4).
* *bending* (beam-string).  The bushing bending stiffness k_t of a chain of pitch L_p acts as a
  distributed bending stiffness ``EI = k_t L_p`` (N m^2): ``+ EI V_SSSS`` in eq (2), pinned at the
  wheels (V = 0 and no moment: the natural condition of the weak form), giving
  ``K_ij = EI int psi_i'' psi_j''``.  A pinned taut span with string modes is exact here:
  ``f_n = (n / 2L) sqrt((P0 + EI (n pi / L)^2) / rho)``.

The boundary lifting Phi (:mod:`continuum.lifting`) enters through the same operators:
stiffness-type input terms ``K(psi_i, Phi)`` and a velocity-type term ``G(psi_i, Phi) q'``.

Derivatives of the modes are taken spectrally from their values at the Gauss nodes of
:class:`continuum.modal.ModalBasis` (Legendre interpolation, exact for the polynomial liftings and
spectrally accurate for the modes).

The coupled model (:class:`CoupledForcedModel`) keeps the outputs of :class:`ModalForcedModel`;
its frequency response solves one N x N complex system per frequency, its time response
diagonalises the first-order system and steps every complex mode exactly for a first-order hold
(:func:`scipy.signal.lfilter`), without differentiating the input.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from .inputs import N_SPANS
from .modal import ModalBasis, ModalForcedModel
from .shared.errors import TrackvibError, check_finite, check_nonnegative
from .timeresponse import TimeResponse


# ----------------------------------------------------------------------------- derivatives
def legendre_derivative_matrices(n_points: int, length_m: float):
    """First and second derivative matrices at the ``n_points`` Gauss-Legendre nodes on [0, L].

    ``f' = D1 @ f`` for f sampled at the nodes (exact for polynomials of degree < n_points).
    """
    x, w = np.polynomial.legendre.leggauss(n_points)
    v = np.polynomial.legendre.legvander(x, n_points - 1)               # (q, k)
    proj = ((2 * np.arange(n_points) + 1) / 2)[:, None] * (v * w[:, None]).T   # coefficients = proj @ f
    eye = np.eye(n_points)
    d1 = np.polynomial.legendre.legval(x, np.polynomial.legendre.legder(eye, 1, axis=0)).T
    d2 = np.polynomial.legendre.legval(x, np.polynomial.legendre.legder(eye, 2, axis=0)).T
    scale = 2.0 / length_m
    return scale * d1 @ proj, scale**2 * d2 @ proj


def _span_derivatives(values, lengths_m):
    """d/dS and d2/dS2 of fields at the Gauss nodes, values shape (n, n_spans, q)."""
    d1 = np.empty_like(values)
    d2 = np.empty_like(values)
    for i, length in enumerate(lengths_m):
        a, b = legendre_derivative_matrices(values.shape[-1], float(length))
        d1[:, i] = values[:, i] @ a.T
        d2[:, i] = values[:, i] @ b.T
    return d1, d2


# ----------------------------------------------------------------------------- coupling matrices
def transport_matrices(density_kg_per_m, axial_speed_m_s, shapes, slopes, weights):
    """Gyroscopic and centripetal matrices of an axially moving string in given mode shapes.

    Parameters
    ----------
    density_kg_per_m : float
        rho, kg/m.
    axial_speed_m_s : float
        Material velocity c along +S, m/s.
    shapes, slopes : ndarray (N, n_spans, q)
        psi_j and psi_j' at the quadrature nodes (m and 1 per unit modal amplitude).
    weights : ndarray (n_spans, q)
        Quadrature weights, m.

    Returns
    -------
    (gyroscopic (N, N) in kg/s per unit, centripetal stiffness (N, N) in N/m per unit)
    """
    rho, c = float(density_kg_per_m), float(axial_speed_m_s)
    gyro = 2 * rho * c * np.einsum("iSq,jSq,Sq->ij", shapes, slopes, weights)
    stiff = -rho * c * c * np.einsum("iSq,jSq,Sq->ij", slopes, slopes, weights)
    return gyro, stiff


def bending_matrix(ei_n_m2, curvatures, weights, other=None):
    """``EI int psi_i'' phi_j''`` summed over spans, shape (N, M) (N m^2 per m^2 per unit)."""
    other = curvatures if other is None else other
    return float(ei_n_m2) * np.einsum("iSq,jSq,Sq->ij", curvatures, other, weights)


def bending_stiffness_ei(bending_stiffness_nm_per_rad, pitch_length_m) -> float:
    """Distributed bending stiffness of a chain of rigid pitches with rotational bushings: EI = k_t L_p (N m^2)."""
    return check_nonnegative("bending stiffness k_t", bending_stiffness_nm_per_rad, "N m/rad") * \
        check_nonnegative("pitch length", pitch_length_m, "m")


@dataclass(frozen=True)
class ModalCoupling:
    """Coupling terms added to the modal equations of a :class:`ModalForcedModel`.

    ``b'' + (2 zeta W + gyroscopic) b' + (W^2 + stiffness) b
    = -G q'' - (P + input_stiffness) q - input_velocity q'``.
    """

    gyroscopic: np.ndarray
    stiffness: np.ndarray
    input_stiffness: np.ndarray
    input_velocity: np.ndarray

    @property
    def is_zero(self) -> bool:
        return not (np.any(self.gyroscopic) or np.any(self.stiffness) or np.any(self.input_stiffness)
                    or np.any(self.input_velocity))


@dataclass(frozen=True)
class CouplingParts:
    """The coupling operators per unit speed (transport) and at the given EI (bending), so that
    :meth:`at` gives the :class:`ModalCoupling` of any track speed without re-projecting."""

    gyroscopic_per_speed: np.ndarray
    centripetal_per_speed_sq: np.ndarray
    bending: np.ndarray
    input_gyroscopic_per_speed: np.ndarray
    input_centripetal_per_speed_sq: np.ndarray
    input_bending: np.ndarray

    def at(self, axial_speed_m_s: float = 0.0) -> ModalCoupling:
        """Coupling terms at material velocity ``c`` along +S (m/s)."""
        c = check_finite("axial speed", axial_speed_m_s, "m/s")
        return ModalCoupling(c * self.gyroscopic_per_speed, c * c * self.centripetal_per_speed_sq + self.bending,
                             c * c * self.input_centripetal_per_speed_sq + self.input_bending,
                             c * self.input_gyroscopic_per_speed)


def coupling_parts(basis: ModalBasis, lifting, ei_n_m2: float = 0.0) -> CouplingParts:
    """Project the transport (per unit speed) and bending (at ``ei_n_m2``, N m^2) operators on a
    circuit modal basis and its lifting (see the module docstring)."""
    ei = check_nonnegative("EI", ei_n_m2, "N m^2")
    s, w, lengths = basis.quadrature_s_m, basis.quadrature_w_m, basis.span_lengths_m
    psi = basis.transverse_at_nodes
    phi = np.stack([lifting.transverse(i + 1, s[i]) for i in range(N_SPANS)], axis=1)   # (n_in, n_spans, q)
    dpsi, ddpsi = _span_derivatives(psi, lengths)
    dphi, ddphi = _span_derivatives(phi, lengths)
    rho = basis.density_kg_per_m
    gyro, cent = transport_matrices(rho, 1.0, psi, dpsi, w)
    gyro_in, cent_in = _transport_inputs(rho, 1.0, psi, dpsi, dphi, w)
    return CouplingParts(gyro, cent, bending_matrix(ei, ddpsi, w), gyro_in, cent_in,
                         bending_matrix(ei, ddpsi, w, ddphi))


def modal_coupling(basis: ModalBasis, lifting, axial_speed_m_s: float = 0.0, ei_n_m2: float = 0.0) -> ModalCoupling:
    """Transport and bending terms of a circuit modal basis and its lifting (see the module docstring)."""
    return coupling_parts(basis, lifting, ei_n_m2).at(axial_speed_m_s)


def _transport_inputs(rho, c, psi, dpsi, dphi, w):
    gyro = 2 * rho * c * np.einsum("iSq,bSq,Sq->ib", psi, dphi, w)
    cent = -rho * c * c * np.einsum("iSq,bSq,Sq->ib", dpsi, dphi, w)
    return gyro, cent


# ----------------------------------------------------------------------------- coupled model
@dataclass(frozen=True)
class CoupledForcedModel:
    """A :class:`ModalForcedModel` with the :class:`ModalCoupling` terms (viscous modal damping).

    Same inputs and outputs; :meth:`frequency_response` and :meth:`harmonic_amplitudes` as the
    base model (``damping_model`` viscous only), :func:`simulate_coupled` for the time response.
    """

    base: ModalForcedModel
    coupling: ModalCoupling

    @property
    def frequencies_rad_s(self):
        return self.base.frequencies_rad_s

    @property
    def mode_count(self) -> int:
        return self.base.mode_count

    @property
    def input_names(self):
        return self.base.input_names

    @property
    def output_names(self):
        return self.base.output_names

    @property
    def has_acceleration_term(self) -> bool:
        return self.base.has_acceleration_term

    def damping_matrix(self) -> np.ndarray:
        w = self.base.frequencies_rad_s
        return np.diag(2 * self.base.damping_ratio * w) + self.coupling.gyroscopic

    def stiffness_matrix(self) -> np.ndarray:
        return np.diag(self.base.frequencies_rad_s ** 2) + self.coupling.stiffness

    def complex_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of the first-order system (rad/s), sorted by |Im|; undamped: ``+-i w``."""
        lam = np.linalg.eigvals(self.state_matrix())
        return lam[np.argsort(np.abs(lam.imag))]

    def natural_frequencies_hz(self) -> np.ndarray:
        """Distinct positive damped natural frequencies |Im lambda| / 2 pi, ascending (Hz)."""
        lam = self.complex_eigenvalues()
        return np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)

    def state_matrix(self) -> np.ndarray:
        n = self.mode_count
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -self.stiffness_matrix()
        a[n:, n:] = -self.damping_matrix()
        return a

    def frequency_response(self, frequency_hz, damping_model: str = "viscous",
                           acceleration_term: bool = True) -> np.ndarray:
        """Complex FRF ``H[f, output, input]`` (output units per m of input)."""
        if damping_model != "viscous":
            raise TrackvibError("the coupled (transport / bending) model has viscous modal damping only")
        m, cp = self.base, self.coupling
        w = 2 * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        k, c = self.stiffness_matrix(), self.damping_matrix()
        dyn = k[None] - (w**2)[:, None, None] * np.eye(self.mode_count)[None] + 1j * w[:, None, None] * c[None]
        rhs = (w**2)[:, None, None] * m.inertia_participation[None] - (m.stiffness_participation
                                                                        + cp.input_stiffness)[None] \
            - 1j * w[:, None, None] * cp.input_velocity[None]
        b = np.linalg.solve(dyn, rhs)
        h = m.static_output[None] + np.einsum("on,fnb->fob", m.modal_output, b)
        if acceleration_term and m.has_acceleration_term:
            h = h - (w**2)[:, None, None] * m.acceleration_output[None]
        return h

    def harmonic_amplitudes(self, frequency_hz, input_phasor, damping_model="viscous") -> np.ndarray:
        h = self.frequency_response(frequency_hz, damping_model)
        q = np.asarray(input_phasor, dtype=complex)
        return h @ q if q.ndim == 1 else np.einsum("fob,fb->fo", h, q)


def couple(model: ModalForcedModel, coupling: ModalCoupling):
    """The coupled model, or ``model`` itself when every coupling term is zero (bit-identical default)."""
    return model if coupling.is_zero else CoupledForcedModel(model, coupling)


def simulate_coupled(model: CoupledForcedModel, time_step_s: float, inputs_m, input_matrix=None,
                     accelerations_m_s2=None, steady_harmonic=None, dynamic_modes: int | None = None):
    """Time response of a :class:`CoupledForcedModel` (first-order hold, exact per complex mode).

    With ``b = -G q + y1`` and ``y2 = y1' - c1 q`` (``c1 = C G - G_v``, ``c0 = K G - P``) the modal
    equations become ``x' = A x + B q`` for ``x = (y1, y2)`` with ``A = [[0, I], [-K, -C]]`` and
    ``B = [c1; c0 - C c1]``: no derivative of q is needed.  A is diagonalised once, every complex
    mode is a first-order recursive filter.  Starts at rest in the static state of the first
    sample.  Arguments as :func:`continuum.timeresponse.simulate`; returns
    :class:`continuum.timeresponse.TimeResponse`.

    ``dynamic_modes`` (default all): step only the lowest that many complex mode pairs; the others
    follow the input quasi-statically, ``z_j = -(L_j q) / lambda_j`` (a residual-flexibility term
    at no cost per step: the enlarged projection basis of ``transport`` then costs no more per step
    than its requested modes).
    """
    from .timeresponse import second_derivative
    m, cp = model.base, model.coupling
    s = np.asarray(inputs_m, dtype=float)
    mix = np.eye(len(m.input_names)) if input_matrix is None else np.asarray(input_matrix, dtype=float)
    if s.ndim != 2 or s.shape[0] != mix.shape[1] or s.shape[1] < 2 or mix.shape[0] != len(m.input_names):
        raise TrackvibError(f"inputs must have shape ({mix.shape[1]}, T >= 2), got {s.shape}")
    h = float(time_step_s)
    n = model.mode_count
    g = m.inertia_participation @ mix
    k, c = model.stiffness_matrix(), model.damping_matrix()
    c1 = c @ g - cp.input_velocity @ mix
    c0 = k @ g - (m.stiffness_participation + cp.input_stiffness) @ mix
    b_mat = np.vstack([c1, c0 - c @ c1])
    lam, x = np.linalg.eig(model.state_matrix())
    xinv = np.linalg.inv(x)
    # real system: eigenvalues are real or come in conjugate pairs; keep one of each pair
    # (Im > 0, weight 2) and the real ones (weight 1): x(t) = sum_kept weight * Re(X_j z_j(t))
    keep = lam.imag >= 0
    if dynamic_modes is not None and dynamic_modes < n:
        order = np.argsort(np.abs(lam))
        fast = np.zeros(lam.shape, dtype=bool)
        n_fast = 2 * (n - int(dynamic_modes))
        fast[order[-n_fast:]] = True
        # quasi-static part of the fast modes: x_fast = -sum Re(X_j L_j / lambda_j) q  (all of them, both of a pair)
        static_fast = -(x[:n, fast] @ ((xinv[fast] @ b_mat) / lam[fast][:, None])).real   # (N, k)
        keep = keep & ~fast
    else:
        static_fast = np.zeros((n, s.shape[0]))
    lam, weight = lam[keep], np.where(lam[keep].imag > 0, 2.0, 1.0)
    left = xinv[keep] @ b_mat                                        # (n_kept, k)
    n_k, n_t, n_s = len(lam), s.shape[1], s.shape[0]
    y1_0 = np.linalg.solve(k, c0 @ s[:, 0])
    z0 = xinv[keep] @ np.concatenate([y1_0, -c1 @ s[:, 0]])
    e = np.exp(lam * h)
    with np.errstate(divide="ignore", invalid="ignore"):
        g0 = np.where(np.abs(lam * h) > 1e-8, (e - 1) / lam, h)
        g1 = np.where(np.abs(lam * h) > 1e-6, (e - 1 - lam * h) / lam**2, h * h / 2)
    acc = None
    if m.has_acceleration_term:
        acc = second_derivative(s, h) if accelerations_m_s2 is None else np.asarray(accelerations_m_s2, float)
    n_a = 0 if acc is None else acc.shape[0]
    n_h = 0 if steady_harmonic is None else 2
    # one stacked operand X = [q-signals; Re z; Im z; accelerations; cos; sin]: every output from a
    # single matrix product (as continuum.timeresponse.simulate); the modal coordinates only on request
    xs = np.empty((n_s + 2 * n_k + n_a + n_h, n_t))
    xs[:n_s] = s
    _modal_recursions(e, g1 / h, g0 - g1 / h, left, s, z0, xs[n_s:n_s + n_k], xs[n_s + n_k:n_s + 2 * n_k])
    top = x[:n, keep] * weight                                       # beta = Re(top z), y1 = b + G q
    rows_y = [m.static_output @ mix - m.modal_output @ g + m.modal_output @ static_fast, m.modal_output @ top.real,
              -(m.modal_output @ top.imag)]
    if acc is not None:
        xs[n_s + 2 * n_k:n_s + 2 * n_k + n_a] = acc
        rows_y.append(m.acceleration_output @ mix)
    t = np.arange(n_t) * h
    if steady_harmonic is not None:
        amp, omega = np.asarray(steady_harmonic[0], dtype=complex), float(steady_harmonic[1])
        rot = _rotation(omega, h, n_t)
        xs[-2] = rot.real
        xs[-1] = rot.imag
        rows_y.append(np.column_stack([amp.real, -amp.imag]))
    y = _blocked_product(np.hstack(rows_y), xs)
    rows_beta = np.hstack([static_fast, top.real, -top.imag, np.zeros((n, n_a + n_h))])
    return _CoupledResponse(t, y, _Deferred(rows_beta, xs), s, g, m.output_names)


def _modal_recursions(e, b0, b1, left, s, z0, out_re, out_im):
    """The complex first-order recursions ``z_k = e z_(k-1) + b0 u_k + b1 u_(k-1)``, ``z_0 = z0``,
    with ``u = left @ s`` (s real), of every kept mode, into ``out_re`` / ``out_im`` (n_k, T).

    Each mode is run as a REAL second-order recursion: multiplying by ``1 - conj(e) q^-1`` gives
    ``z_k - 2 Re(e) z_(k-1) + |e|^2 z_(k-2) = p_k`` with the real denominator, so Re z and Im z are
    one real :func:`scipy.signal.lfilter` call on two rows (about half the time of the complex
    first-order call); ``p = c0 u_k + c1 u_(k-1) + c2 u_(k-2)`` from a real (2, 3 n_s) product with
    the lagged inputs (no complex input array per mode).  Same numbers to ~1e-12.
    """
    n_k, n_t = len(e), s.shape[1]
    u0, u1 = left @ s[:, 0], left @ s[:, 1]
    z1 = e * z0 + b0 * u1 + b1 * u0
    out_re[:, 0], out_im[:, 0] = z0.real, z0.imag
    out_re[:, 1], out_im[:, 1] = z1.real, z1.imag
    if n_t <= 2:
        return
    ec = np.conj(e)
    c = np.hstack([b0[:, None] * left, (b1 - ec * b0)[:, None] * left, (-ec * b1)[:, None] * left])  # (n_k, 3 n_s)
    c2 = np.stack([c.real, c.imag], axis=1)                                                          # (n_k, 2, 3 n_s)
    lagged = np.vstack([s[:, 2:], s[:, 1:-1], s[:, :-2]])                                            # (3 n_s, T-2)
    a1, a2 = -2.0 * e.real, np.abs(e) ** 2
    for j in range(n_k):
        a = np.array([1.0, a1[j], a2[j]])
        # transposed direct form II state from the past outputs z_1, z_0 (no past input)
        y1, y0 = np.array([z1[j].real, z1[j].imag]), np.array([z0[j].real, z0[j].imag])
        zi = np.column_stack([-a1[j] * y1 - a2[j] * y0, -a2[j] * y1])
        zz, _ = scipy.signal.lfilter([1.0], a, _blocked_product(c2[j], lagged), axis=-1, zi=zi)
        out_re[j, 2:] = zz[0]
        out_im[j, 2:] = zz[1]


def _blocked_product(a, xs, block: int = 2048) -> np.ndarray:
    """``a @ xs`` for a long ``xs`` (k, T), in column blocks that stay in cache (measured 2-4x faster
    than one product over 90 001 columns on the 2-core machine; equal to ~1e-15 relative)."""
    out = np.empty((a.shape[0], xs.shape[1]))
    for i in range(0, xs.shape[1], block):
        np.matmul(a, xs[:, i:i + block], out=out[:, i:i + block])
    return out


def _rotation(omega_rad_s: float, h: float, n_t: int, block: int = 512) -> np.ndarray:
    """``exp(i omega k h)`` for k = 0 .. n_t-1 from two short tables (one complex product per
    sample instead of a cosine and a sine; within 1e-11 of ``exp(i omega t)`` over 90 s, whose own
    argument ``omega t`` rounds by ~2e-12 there)."""
    i = np.arange(block)
    nb = -(-n_t // block)
    inner = np.exp(1j * omega_rad_s * h * i)
    outer = np.exp(1j * omega_rad_s * h * block * np.arange(nb))
    return (outer[:, None] * inner[None, :]).ravel()[:n_t]


class _Deferred:
    """A product ``rows @ xs`` computed when first asked for (the modal coordinates of a coupled run)."""

    def __init__(self, rows, xs):
        self.rows, self.xs = rows, xs

    def value(self):
        return _blocked_product(self.rows, self.xs)


class _CoupledResponse(TimeResponse):
    """:class:`continuum.timeresponse.TimeResponse` whose ``filtered_coordinates`` (N x T, rarely
    used: not by the forced responses) are computed on first access instead of in every run."""

    @property
    def filtered_coordinates(self):
        v = self.__dict__["_filtered"]
        if isinstance(v, _Deferred):
            v = self.__dict__["_filtered"] = v.value()
        return v

    @filtered_coordinates.setter
    def filtered_coordinates(self, value):
        self.__dict__["_filtered"] = value
