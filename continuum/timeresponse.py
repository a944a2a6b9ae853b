"""Time response of the N-mode model by exact discretisation of the modal equations (paper eq 29).

Each modal equation ``b'' + 2 zeta w b' + w^2 b = -G q'' - P q`` (see :mod:`continuum.modal`)
is written, without differentiating the input, as

    b = -G q + b~,     b~ = [(2 zeta w G) s + (w^2 G - P)] / (s^2 + 2 zeta w s + w^2)  q,

so the prescribed boundary displacements q(t) enter directly; the accelerations q'' of the App. A
transformation never have to be formed (a sampled roadarm angle is enough).  The strictly proper
part is discretised *exactly* for a first-order hold (inputs piecewise linear between samples):
the 2x2 modal system and the hold integrals come from one batched matrix exponential for all
modes, the result is a second-order recursive filter per mode applied with
:func:`scipy.signal.lfilter` (compiled; no Python loop over time steps, no ``lsim``/``dlsim``).
The system starts at rest in the static configuration of the first input sample.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.signal

from .shared.errors import TrackvibError, check_positive
from .modal import ModalForcedModel
from .responses import split_outputs


#: Samples per block of the trigonometry-free polygonal harmonic (results do not depend on it).
_BLOCK = 4096


@dataclass(frozen=True)
class DiscreteModalFilters:
    """Second-order discrete filters per mode for a time step (FOH-exact).

    Attributes
    ----------
    time_step_s : float
    b_displacement, b_velocity : ndarray (N, 3)
        Numerators of ``x1/u`` and ``x2/u`` for ``x1'' + 2 zeta w x1' + w^2 x1 = u``, ``x2 = x1'``.
    a : ndarray (N, 3)
        Common denominators ``[1, -tr(Phi), det(Phi)]``.
    """

    time_step_s: float
    b_displacement: np.ndarray
    b_velocity: np.ndarray
    a: np.ndarray


def damping_per_mode(damping_ratio, n_modes: int):
    """``damping_ratio`` as given when scalar (a float), else a float array of one ratio per mode.

    Raises
    ------
    TrackvibError
        Not a scalar or an array of ``n_modes`` values, or a value outside [0, 1).
    """
    if np.ndim(damping_ratio) == 0:
        z = float(damping_ratio)
        ok = 0 <= z < 1
    else:
        z = np.asarray(damping_ratio, dtype=float)
        if z.shape != (n_modes,):
            raise TrackvibError(f"per-mode damping needs one ratio per mode ({n_modes}), got shape {z.shape}")
        ok = bool(np.all((z >= 0) & (z < 1)))
    if not ok:
        raise TrackvibError("modal frequencies must be > 0 and the damping ratio in [0, 1)")
    return z


def discretise_modes(frequencies_rad_s, damping_ratio, time_step_s: float) -> DiscreteModalFilters:
    """Exact first-order-hold discretisation of ``x'' + 2 zeta w x' + w^2 x = u`` for every mode.

    ``damping_ratio`` is one zeta for every mode, or an array of one zeta per mode.

    With ``u`` linear between samples, ``x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 (u_{k+1}-u_k)/h``
    with ``Phi = e^{Ah}``, ``Gamma0 = int_0^h e^{As} ds B = A^-1 (Phi - I) B`` and
    ``Gamma1 = int_0^h e^{As} (h - s) ds B = A^-1 (Gamma0 - h B)`` (integration by parts), all in
    closed form for the under-damped oscillator (``0 <= zeta < 1``), vectorised over modes.
    The discrete transfer functions follow from ``C adj(zI - Phi) (Gamma0 - Gamma1/h + z Gamma1/h)``.
    """
    h = check_positive("time step", time_step_s, "s")
    w = np.asarray(frequencies_rad_s, dtype=float)
    if np.any(w <= 0):
        raise TrackvibError("modal frequencies must be > 0 and the damping ratio in [0, 1)")
    z = damping_per_mode(damping_ratio, w.size)
    sigma = z * w
    wd = w * np.sqrt(1 - z * z)
    decay = np.exp(-sigma * h)
    c, s = np.cos(wd * h), np.sin(wd * h)
    p11 = decay * (c + sigma / wd * s)
    p12 = decay * s / wd
    p21 = -w**2 * p12
    p22 = decay * (c - sigma / wd * s)
    w2 = w**2
    # A^-1 = [[-2 z w, -1], [w^2, 0]] / w^2 ;  B = [0, 1]
    g0 = np.stack([(-2 * z * w * p12 - (p22 - 1)) / w2, p12], axis=1)          # A^-1 (Phi - I) B
    r = g0 - np.stack([np.zeros_like(w), np.full_like(w, h)], axis=1)           # Gamma0 - h B
    g1 = np.stack([(-2 * z * w * r[:, 0] - r[:, 1]) / w2, r[:, 0]], axis=1)     # A^-1 (...)
    g = g0 - g1 / h
    f = g1 / h
    a = np.stack([np.ones_like(w), -(p11 + p22), p11 * p22 - p12 * p21], axis=1)
    b_x1 = np.stack([f[:, 0], g[:, 0] - p22 * f[:, 0] + p12 * f[:, 1], -p22 * g[:, 0] + p12 * g[:, 1]], axis=1)
    b_x2 = np.stack([f[:, 1], p21 * f[:, 0] + g[:, 1] - p11 * f[:, 1], p21 * g[:, 0] - p11 * g[:, 1]], axis=1)
    return DiscreteModalFilters(h, b_x1, b_x2, a)


def discretise_modes_expm(frequencies_rad_s, damping_ratio, time_step_s: float) -> DiscreteModalFilters:
    """Reference implementation of :func:`discretise_modes` from the exponential of the augmented
    matrix ``[[A, B, 0], [0, 0, 1], [0, 0, 0]] h`` (used by the tests as an independent check)."""
    h = check_positive("time step", time_step_s, "s")
    w = np.asarray(frequencies_rad_s, dtype=float)
    n = len(w)
    aug = np.zeros((n, 4, 4))
    aug[:, 0, 1] = 1.0
    aug[:, 1, 0] = -w**2
    aug[:, 1, 1] = -2 * damping_per_mode(damping_ratio, n) * w
    aug[:, 1, 2] = 1.0
    aug[:, 2, 3] = 1.0
    e = scipy.linalg.expm(aug * h)
    phi, g0, g1 = e[:, :2, :2], e[:, :2, 2], e[:, :2, 3]
    g, f = g0 - g1 / h, g1 / h
    p11, p12, p21, p22 = phi[:, 0, 0], phi[:, 0, 1], phi[:, 1, 0], phi[:, 1, 1]
    a = np.stack([np.ones(n), -(p11 + p22), p11 * p22 - p12 * p21], axis=1)
    b_x1 = np.stack([f[:, 0], g[:, 0] - p22 * f[:, 0] + p12 * f[:, 1], -p22 * g[:, 0] + p12 * g[:, 1]], axis=1)
    b_x2 = np.stack([f[:, 1], p21 * f[:, 0] + g[:, 1] - p11 * f[:, 1], p21 * g[:, 0] - p11 * g[:, 1]], axis=1)
    return DiscreteModalFilters(h, b_x1, b_x2, a)


def _steady_zi(b: np.ndarray, a: np.ndarray, u0: float) -> np.ndarray:
    """Initial state of a transposed direct-form-II biquad at steady state for constant input ``u0``."""
    gain = b.sum() / a.sum()
    y = gain * u0
    z1 = b[2] * u0 - a[2] * y
    z0 = b[1] * u0 - a[1] * y + z1
    return np.array([z0, z1])


@dataclass(frozen=True)
class TimeResponse:
    """Outputs of a time simulation.

    Attributes
    ----------
    time_s : ndarray (T,)
    outputs : ndarray (n_outputs, T)
        Rows as ``output_names`` (mid-span V of every span in m, then the dynamic tensions in N).
    filtered_coordinates : ndarray (N, T)
        ``b~ = b + G q`` (the filter states); :attr:`modal_coordinates` gives ``b``.
    inputs_m : ndarray (6, T)
    inertia_participation : ndarray (N, 6)
    output_names : tuple of str
    """

    time_s: np.ndarray
    outputs: np.ndarray
    filtered_coordinates: np.ndarray
    inputs_m: np.ndarray
    inertia_participation: np.ndarray
    output_names: tuple

    @property
    def modal_coordinates(self) -> np.ndarray:
        """Modal coordinates b_j(t) of eq (29), shape (N, T)."""
        return self.filtered_coordinates - self.inertia_participation @ self.inputs_m

    @property
    def midspan_transverse_m(self) -> np.ndarray:
        """Mid-span transverse displacement of every span, shape (n_spans, T), m."""
        return split_outputs(self.outputs, axis=0)[0]

    @property
    def dynamic_tension_n(self) -> np.ndarray:
        """Dynamic tension of every span, shape (n_spans, T), N."""
        return split_outputs(self.outputs, axis=0)[1]


def second_derivative(signal, time_step_s: float, window_s: float = 0.011, polyorder: int = 3) -> np.ndarray:
    """Robust second time derivative of sampled signals (last axis): Savitzky-Golay.

    A local cubic least-squares fit over ``window_s`` (odd number of samples, at least
    ``polyorder + 2``) differentiated twice: exact for cubics, and it does not amplify sample
    noise like repeated finite differences.  Used for the ``R q''`` term when the input
    accelerations are not supplied (smooth histories should supply them).
    """
    from scipy.signal import savgol_filter

    h = check_positive("time step", time_step_s, "s")
    x = np.asarray(signal, dtype=float)
    n = int(round(check_positive("window", window_s, "s") / h))
    n = max(n, polyorder + 2)
    n += 1 - n % 2
    if x.shape[-1] < n:
        raise TrackvibError(f"signal too short for the derivative window ({x.shape[-1]} < {n} samples)")
    return savgol_filter(x, n, polyorder, deriv=2, delta=h, axis=-1, mode="interp")


def simulate(model: ModalForcedModel, time_step_s: float, inputs_m: np.ndarray,
             filters: DiscreteModalFilters | None = None, accelerations_m_s2: np.ndarray | None = None,
             acceleration_term: bool = True, input_matrix: np.ndarray | None = None,
             steady_harmonic: tuple | None = None) -> TimeResponse:
    """Response of the N-mode model to sampled boundary displacements.

    Parameters
    ----------
    model : ModalForcedModel
    time_step_s : float
        Uniform sample interval of ``inputs_m``, s.
    inputs_m : ndarray, shape (6, T), or (k, T) with ``input_matrix``
        Boundary displacements q(t) (rows as :data:`continuum.inputs.INPUTS`), m; taken as
        piecewise linear between samples (first-order hold; exact for such inputs).
    filters : DiscreteModalFilters, optional
        Precomputed :func:`discretise_modes` for this model and step.
    accelerations_m_s2 : ndarray, shape of ``inputs_m``, optional
        Their second derivatives, for the model's second mode-acceleration term ``R q''``
        (:attr:`continuum.modal.ModalForcedModel.acceleration_output`); if the model has that
        term and this is None, they come from :func:`second_derivative`.
    acceleration_term : bool
        False leaves ``R q''`` out.
    input_matrix : ndarray (6, k), optional
        ``q = input_matrix @ inputs_m``: few signals driving the six inputs (e.g. the roadarm
        angles with :func:`continuum.inputs.roadarm_input_matrix`); saves work and memory.
    steady_harmonic : (ndarray (10,) complex, float), optional
        ``(Y, Omega)``: add the steady-state harmonic output ``Re(Y e^{i Omega t})`` (e.g. the
        polygonal action of a vehicle running at constant speed), by superposition.

    Returns
    -------
    TimeResponse
        ``inputs_m`` there holds the signals as given.
    """
    s = np.asarray(inputs_m, dtype=float)
    n_in = len(model.input_names)
    mix = np.eye(n_in) if input_matrix is None else np.asarray(input_matrix, dtype=float)
    if mix.ndim != 2 or mix.shape[0] != n_in:
        raise TrackvibError(f"input_matrix must have shape ({n_in}, k), got {mix.shape}")
    if s.ndim != 2 or s.shape[0] != mix.shape[1] or s.shape[1] < 2:
        raise TrackvibError(f"inputs must have shape ({mix.shape[1]}, T >= 2), got {s.shape}")
    if not np.isfinite(s.sum()):
        raise TrackvibError("inputs must be finite (in m)")
    w = model.frequencies_rad_s
    z = damping_per_mode(model.damping_ratio, len(w))    # scalar, or one zeta per mode
    zj = np.broadcast_to(z, w.shape)
    if filters is None:
        filters = discretise_modes(w, z, time_step_s)
    g = model.inertia_participation @ mix                     # (N, k)
    p = model.stiffness_participation @ mix
    n0 = (w**2)[:, None] * g - p          # coefficient of s^0 in the numerator, (N, k)
    n1 = (2 * z * w)[:, None] * g         # coefficient of s^1
    proportional = not np.any(p)
    acc = None
    if acceleration_term and model.has_acceleration_term:
        acc = second_derivative(s, filters.time_step_s) if accelerations_m_s2 is None else \
            np.asarray(accelerations_m_s2, dtype=float)
        if acc.shape != s.shape:
            raise TrackvibError(f"accelerations must have the shape of the inputs {s.shape}, got {acc.shape}")
    # per-mode filter coefficients; initial states: at rest in the static configuration of s[:, 0]
    if proportional:   # n1 = (2 zeta / w) n0: one filter (2 zeta w s + w^2) / w^2 on r0 = n0 s
        num = [(filters.b_displacement[j] + (2 * zj[j] / w[j]) * filters.b_velocity[j],) for j in range(len(w))]
        drive = [(n0,)] * len(w)
    else:
        num = [(filters.b_displacement[j], filters.b_velocity[j]) for j in range(len(w))]
        drive = [(n0, n1)] * len(w)
    zi = [[_steady_zi(bb, filters.a[j], float(nn[j] @ s[:, 0])) for bb, nn in zip(num[j], drive[j])]
          for j in range(len(w))]
    # y = C_s q + C_m (b~ - G q) + R q'' = (C_s - C_m G) q + C_m b~ + R q''
    feed = (model.static_output @ mix) - model.modal_output @ g
    acc_out = None if acc is None else model.acceleration_output @ mix
    harmonic = None
    if steady_harmonic is not None:
        amp = np.asarray(steady_harmonic[0], dtype=complex)
        if amp.shape != (model.modal_output.shape[0],):
            raise TrackvibError(f"steady_harmonic amplitudes must have shape ({model.modal_output.shape[0]},)")
        harmonic = (np.column_stack([amp.real, -amp.imag]), None, float(steady_harmonic[1]))
    # one stacked operand X = [q-signals; modal coordinates; accelerations; cos; sin] (contiguous
    # rows) so that every output comes from a single matrix product y = C X
    n_t = s.shape[1]
    n_s, n_m = s.shape[0], len(w)
    n_a = 0 if acc is None else acc.shape[0]
    n_h = 0 if harmonic is None else 2
    x = np.empty((n_s + n_m + n_a + n_h, n_t))
    x[:n_s] = s
    beta = x[n_s:n_s + n_m]
    r = [n0 @ s] if proportional else [n0 @ s, n1 @ s]
    for j in range(n_m):                # loop over modes only; lfilter runs the time recursion
        a = filters.a[j]
        beta[j], _ = scipy.signal.lfilter(num[j][0], a, r[0][j], zi=zi[j][0])
        if not proportional:
            beta[j] += scipy.signal.lfilter(num[j][1], a, r[1][j], zi=zi[j][1])[0]
    blocks = [feed, model.modal_output]
    if acc is not None:
        x[n_s + n_m:n_s + n_m + n_a] = acc
        blocks.append(acc_out)
    if harmonic is not None:
        # cos/sin of Omega t without per-sample trigonometry: one block of rotor values, rotated
        # by the exact block start angle (angle-addition formula), error ~1e-16 per sample
        omega_dt = harmonic[2] * filters.time_step_s
        ph = omega_dt * np.arange(min(_BLOCK, n_t))
        base_c, base_s = np.cos(ph), np.sin(ph)
        for k0 in range(0, n_t, _BLOCK):
            m = min(_BLOCK, n_t - k0)
            c0, s0 = math.cos(omega_dt * k0), math.sin(omega_dt * k0)
            np.multiply(base_c[:m], c0, out=x[-2, k0:k0 + m])
            x[-2, k0:k0 + m] -= s0 * base_s[:m]
            np.multiply(base_s[:m], c0, out=x[-1, k0:k0 + m])
            x[-1, k0:k0 + m] += s0 * base_c[:m]
        blocks.append(harmonic[0])
    y = np.hstack(blocks) @ x
    t = np.arange(n_t) * filters.time_step_s
    return TimeResponse(t, y, beta, s, g, model.output_names)
