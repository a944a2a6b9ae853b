"""Modal basis and the N-mode forced-response model of the circuit (paper eqs 25-30, with modal damping).

The modes ``psi_j`` of :func:`continuum.modes.circuit_modes` are mass-normalised in the
kinetic-energy inner product
``M(x, y) = sum_i rho int V_i^x V_i^y dS + sum_k I_k theta_k^x theta_k^y`` (not the unweighted
printed eq 28) and evaluated at Gauss nodes (:class:`ModalBasis`).  With a lifting ``Phi`` of the
boundary inputs (:mod:`continuum.lifting`) the modal coordinates obey
``b_j'' + 2 zeta w_j b_j' + w_j^2 b_j = -G_j q'' - P_j q`` with ``G_j = M(psi_j, Phi)`` and
``P_j = K(psi_j, Phi) = sum_i EA L_i eps_i(psi_j) eps_i(Phi)`` (zero for the static lifting), and
the outputs are ``y = C_static q + C_modal b + R q''`` (:class:`ModalForcedModel`, assembled by
:func:`build_forced_model`; :func:`model_for` builds it from the circuit parameters).  With
dynamic stretching the inner product also carries ``rho int U^x U^y`` (the static lifting's U
field enters G); the inertia residual term ``R`` is quasi-static-stretching only.

A driven sprocket (``sprocket="driven"``, :func:`continuum.inputs.held_wheels_for`) holds the
sprocket's rotation in the modes (:func:`continuum.modes.circuit_modes` ``held_wheels``) and in
the static and residual liftings (one uniform strain per segment between held wheels), so
``K(psi_j, Phi_s) = 0`` and the static limit stay exact; :attr:`ModalBasis.held_wheels` carries
the condition from the basis to the model.

The frequency response is here (:meth:`ModalForcedModel.frequency_response`); the time stepping
is :mod:`continuum.timeresponse`, the state-space export :mod:`continuum.statespace`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .inputs import INPUTS, N_SPANS, held_wheels_for, output_names
from .lifting import Lifting, concatenate_liftings, inertia_residual_lifting, interpolation_lifting, static_lifting
from .modes import circuit_modes
from .shared.errors import TrackvibError, check_choice, check_int, check_range


@dataclass(frozen=True)
class ModalBasis:
    """N mass-normalised circuit modes in the form the forced response needs.

    Attributes
    ----------
    frequencies_rad_s : ndarray (N,)
    quadrature_s_m, quadrature_w_m : ndarray (n_spans, nq)
        Gauss-Legendre nodes and weights on each span.
    transverse_at_nodes : ndarray (N, n_spans, nq)
        Mode shape V_i(S) at the nodes (m per unit modal amplitude).
    midspan_transverse : ndarray (N, n_spans)
        V_i(L_i/2).
    strain : ndarray (N, n_spans)
        Dynamic strain eps_i (tension / EA) per unit modal amplitude.
    wheel_displacement : ndarray (N, n_spans - 1)
        ``r_k theta_k`` per unit modal amplitude, m.
    density_kg_per_m : float
    wheel_inertias_kg_m2, wheel_radii_m : ndarray (n_spans - 1,)
    ea_n : float
    span_lengths_m : ndarray (n_spans,)
    longitudinal_at_nodes : ndarray (N, n_spans, nq) or None
        U_i(S) at the nodes; only for dynamic stretching (quasi-static stretching is massless
        longitudinally, eq 4), else None.
    stretching : str
    held_wheels : tuple of int
        Wheels whose rotation is held in these modes (a driven sprocket,
        :func:`continuum.inputs.held_wheels_for`); the liftings of the forced model hold them too.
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
    held_wheels: tuple = ()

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
                          self.wheel_radii_m, self.ea_n, self.span_lengths_m, lon, self.stretching,
                          self.held_wheels)

    def span_energy_share(self) -> np.ndarray:
        """Share of each mode's transverse kinetic energy per span, (N, n_spans), rows sum to 1
        (rho int V_i^2 dS per span over the sum)."""
        e = np.einsum("jiq,iq->ji", self.transverse_at_nodes ** 2, self.quadrature_w_m)
        tot = e.sum(axis=1, keepdims=True)
        return np.divide(e, tot, out=np.zeros_like(e), where=tot > 0)

    def mass_products(self, lifting: Lifting) -> np.ndarray:
        """Kinetic-energy inner products ``M(psi_j, Phi_b)``, shape (N, n_inputs) (kg per unit amplitude)."""
        phi = np.stack([lifting.transverse(i + 1, self.quadrature_s_m[i]) for i in range(N_SPANS)],
                       axis=1)                                                  # (n_inputs, n_spans, nq)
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
        """``K(psi_j, Phi_b) = sum_i EA L_i eps_i(psi_j) eps_i(Phi_b)``, shape (N, n_inputs) (N/m per unit amplitude).

        The P0 part vanishes: Phi is linear plus, for the static lifting, a parabola whose
        P0 work is cancelled exactly by the EA K term (:mod:`continuum.lifting`).  Only valid for the
        App. A lifting (bulge 0); for the static lifting the product is identically zero.
        """
        if lifting.kind == "static":
            # P0 int psi' Phi' = int psi EA K eps (parabola) -> combined product is EA eps (u5 - u0)(psi) = 0
            return np.zeros((self.count, lifting.strain.shape[0]))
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
    """Gauss-Legendre nodes and weights on each span, shapes (n_spans, n)."""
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
        raise TrackvibError(f"the forced response needs the {N_SPANS}-span circuit of data/layout.toml, "
                            f"got {chain.n_spans} spans")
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
                      radii, ea, lengths, u_nodes, modes.stretching, tuple(chain.held_wheels))


_BASIS_CACHE: dict = {}


def circuit_basis(params, n_modes: int, stretching: str = "quasi-static", sprocket: str = "free") -> ModalBasis:
    """The first ``n_modes`` mass-normalised circuit modes (cached per parameters).

    Modes are computed with :func:`continuum.modes.circuit_modes` on a band widened until it
    holds ``n_modes`` modes; at most :data:`MODE_SEARCH_FMAX_HZ`.  ``sprocket``: ``"free"``
    (the paper) or ``"driven"`` (rotation held, :func:`continuum.inputs.held_wheels_for`).
    """
    n_req = check_int("modes", n_modes, 1)
    held = held_wheels_for(sprocket)
    key = (params, stretching) if not held else (params, stretching, held)
    cached = _BASIS_CACHE.get(key)
    if cached is not None and cached.count >= n_req:
        return cached.truncate(n_req)
    fmax = 20.0
    while True:
        modes = circuit_modes(params, fmax, stretching, certify=False, held_wheels=held)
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
    """The N-mode forced-response model ``q (n_inputs = 6 boundary inputs) -> y (n_outputs = 10)``.

    Inputs as :data:`continuum.inputs.INPUTS`, outputs as :func:`continuum.inputs.output_names`
    (mid-span V of every span, then its dynamic tension: ``n_outputs = 2 n_spans``).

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
    inertia_participation : ndarray (N, n_inputs)   (G)
    stiffness_participation : ndarray (N, n_inputs) (P; zero with the static correction)
    static_output : ndarray (n_outputs, n_inputs)
    modal_output : ndarray (n_outputs, N)
    static_correction : bool
    acceleration_output : ndarray (n_outputs, n_inputs)    (R, output per m/s^2 of input acceleration)
    input_names, output_names : tuple of str
    held_wheels : tuple of int
        Wheels held in the basis and liftings (a driven sprocket; ``()``: the paper's free wheels).
    span_energy_share : ndarray (N, n_spans) or None
        Share of each mode's transverse kinetic energy per span (rows sum to 1), from the basis's
        shapes; None when built without a basis.  Which span a mode belongs to (the damping like
        for like of :func:`comparisons.studies.forced.matched_damping` pairs modes by it).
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
    held_wheels: tuple = ()
    span_energy_share: np.ndarray | None = None

    @property
    def sprocket(self) -> str:
        """``"driven"`` when the sprocket's rotation is held in this model, else ``"free"``."""
        return "driven" if held_wheels_for("driven")[0] in self.held_wheels else "free"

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
        # modal amplitude per unit input: (w^2 G - P) / den   -> (F, N, n_inputs); hysteretic damping
        # scales the whole stiffness operator, so also the stiffness forcing P of the App. A form
        stiff = 1.0 if damping_model == "viscous" else 1 + 2j * z
        num = w[:, None, None] ** 2 * self.inertia_participation[None] - stiff * self.stiffness_participation[None]
        b = num / den[:, :, None]
        h = self.static_output[None] + np.einsum("on,fnb->fob", self.modal_output, b)
        if acceleration_term and self.has_acceleration_term:
            h = h - (w**2 / stiff)[:, None, None] * self.acceleration_output[None]
        return h

    def harmonic_amplitudes(self, frequency_hz, input_phasor, damping_model="viscous") -> np.ndarray:
        """Complex output amplitudes for inputs ``q = Re(Q e^{i w t})``: shape (F, n_outputs).

        ``input_phasor`` is (n_inputs,) or (F, n_inputs) (complex, m)."""
        h = self.frequency_response(frequency_hz, damping_model)
        q = np.asarray(input_phasor, dtype=complex)
        if q.ndim == 1:
            return h @ q
        return np.einsum("fob,fb->fo", h, q)


def build_forced_model(basis: ModalBasis, params, damping_ratio: float | None = None,
                       static_correction: bool = True, residual_inertia: bool = True,
                       extra_inputs: tuple | None = None) -> ModalForcedModel:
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
    extra_inputs : (Lifting, tuple of str), optional
        Static lifting of further boundary inputs and their names, appended after :data:`INPUTS`
        (e.g. the support-roller transverse inputs of :func:`continuum.lifting.roller_lifting`);
        static correction only; built with the basis's ``held_wheels``.

    The wheels held in ``basis`` (:attr:`ModalBasis.held_wheels`, a driven sprocket) are held in
    the liftings too.
    """
    zeta = check_damping(params.modal_damping_ratio if damping_ratio is None else damping_ratio)
    if not static_correction and basis.stretching != "quasi-static":
        raise TrackvibError("the uncorrected App. A form (static_correction=False) needs quasi-static stretching")
    held = tuple(basis.held_wheels)
    # App. A (A1-A10) leaves every wheel unmoved: it satisfies a held wheel as it stands
    lifting = static_lifting(params, held) if static_correction else interpolation_lifting(params)
    names = INPUTS
    if extra_inputs is not None:
        if not static_correction:
            raise TrackvibError("extra boundary inputs need the static correction")
        lifting = concatenate_liftings(lifting, extra_inputs[0])
        names = INPUTS + tuple(extra_inputs[1])
    g = basis.mass_products(lifting)
    p = basis.stiffness_products(lifting)
    ea = params.track.ea_n
    c_static = np.vstack([lifting.midspan_transverse().T, ea * lifting.strain.T])      # (n_outputs, n_inputs)
    c_modal = np.vstack([basis.midspan_transverse.T, ea * basis.strain.T])             # (n_outputs, N)
    acc = None
    if static_correction and residual_inertia and basis.stretching == "quasi-static":
        res = inertia_residual_lifting(params, lifting, held)
        c_res = np.vstack([res.midspan_transverse().T, ea * res.strain.T])             # (n_outputs, n_inputs)
        acc = -(c_res - c_modal @ (g / basis.frequencies_rad_s[:, None] ** 2))
    return ModalForcedModel(np.asarray(basis.frequencies_rad_s, float), zeta, g, p, c_static, c_modal,
                            bool(static_correction), acc, names, held_wheels=held,
                            span_energy_share=basis.span_energy_share())


def check_damping(value) -> float:
    """Modal damping ratio in [0, 1)."""
    return check_range("damping", value, 0.0, 1.0)


def with_mode_damping(model, damping_ratios):
    """``model`` with one viscous damping ratio per mode (e.g. a reference's zeta(omega)).

    ``model`` is a :class:`ModalForcedModel` or a coupled model with a ``base`` (its coupling
    kept); ``damping_ratios`` (N,) in [0, 1).  The frequency response, the time stepping
    (:func:`continuum.timeresponse.simulate`) and the coupled model accept the array; a scalar
    default is untouched elsewhere.
    """
    import dataclasses
    if hasattr(model, "base"):
        return dataclasses.replace(model, base=with_mode_damping(model.base, damping_ratios))
    z = np.asarray(damping_ratios, dtype=float)
    if z.shape != (model.mode_count,):
        raise TrackvibError(f"per-mode damping needs one ratio per mode ({model.mode_count}), got shape {z.shape}")
    for v in z:
        check_damping(float(v))
    return dataclasses.replace(model, damping_ratio=z)


def model_for(params, modes: int = 8, damping: float | None = None, static_correction: bool = True,
              residual_inertia: bool = True, stretching: str = "quasi-static",
              sprocket: str = "free") -> ModalForcedModel:
    """The N-mode forced-response model of a circuit (modes from :func:`circuit_basis`);
    ``damping`` defaults to ``params.modal_damping_ratio``; ``sprocket``: ``"free"`` (the paper,
    eqs 13-16) or ``"driven"`` (rotation held: ``U = 0`` at the sprocket on spans 4 and 5; the
    polygonal input there keeps its transverse displacement)."""
    zeta = check_damping(params.modal_damping_ratio if damping is None else damping)
    basis = circuit_basis(params, modes, stretching, sprocket)
    return build_forced_model(basis, params, zeta, static_correction, residual_inertia)
