"""Optional corrections of the paper's continuum model (issue 16): names, parsing, and how each one changes the model.

Default = no correction = the paper's model, bit-identical (the corrected code path is not entered).
Nothing here is fitted to the multibody: every correction comes from geometry or physics.

=====================  =========================================================================
``wrap-inertia``       the track wrapped on each upper wheel adds ``rho r^3 theta_wrap`` to its
                       inertia (wrap angles of :class:`continuum.shared.geometry.TrackGeometry`,
                       or ``RealisedCircuit.wrapped_inertias_kg_m2``)
``dynamic-stretching`` longitudinal inertia kept (eqs 1-2 without the eq 4 simplification) in the
                       modal basis and forced model (:mod:`continuum.modes`, :mod:`continuum.modal`)
``transport``          axially moving spans (track speed = vehicle speed relative to the hull):
                       gyroscopic and centripetal terms in the stationary modes
                       (:mod:`continuum.modalcoupling`)
``bending``            bushing bending stiffness as ``EI = k_t L_pitch`` (beam-string,
                       :mod:`continuum.modalcoupling`); k_t defaults to
                       :data:`IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD`
``roller-sites``       polygonal action at the support rollers, ``(L_p/2) tan(kappa/2)`` peak to
                       peak (:func:`continuum.inputs.roller_kink_amplitude`), kappa the static kink
                       of the sagged run (:func:`continuum.inputs.static_roller_kinks`), as two further
                       transverse boundary inputs (:func:`continuum.lifting.wheel_transverse_lifting`)
``geometry``           the realised static geometry of a :class:`RealisedCircuit` (span lengths,
                       inclinations, tension: the length-weighted mean of the per-span tensions)
``boundary``           the realised roadwheel kinematics k_u, k_v of a :class:`RealisedCircuit`, its
                       sprocket condition (``driven``: rotation held in the modes, the liftings and
                       the direct solve, :func:`continuum.inputs.held_wheels_for`) and (circuit
                       modes only) its wheel-contact compliance
``measured-input``     the model driven by given boundary motion at every site
                       (:func:`continuum.forcing.measured_input_response`) instead of eqs (19)-(23)
=====================  =========================================================================

``geometry``, ``boundary`` and ``measured-input`` need data from the caller (the comparisons layer
fills a :class:`RealisedCircuit` from the multibody's static state; the continuum never imports the
multibody).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .inputs import SPROCKET_CONDITIONS, held_wheels_for
from .shared.errors import TrackvibError, check_finite, check_int, check_positive
from .shared.layout import LAYOUT

#: Correction names, in the order of issue 16's list (CLI spelling).
CORRECTIONS = ("geometry", "wrap-inertia", "boundary", "dynamic-stretching", "roller-sites", "transport",
               "bending", "measured-input")

#: Corrections that need a :class:`RealisedCircuit` (or measured boundary motion) from the caller.
NEEDS_REALISED = ("geometry", "boundary")
NEEDS_MEASURED = ("measured-input",)

#: Corrections that need the track (vehicle) speed.
NEEDS_SPEED = ("transport",)

#: Under ``transport`` the model keeps this many times the requested modes (see :func:`corrected_model`).
TRANSPORT_BASIS_FACTOR = 2

#: Bushing bending stiffness of the Table 1 identification (the report's identified k_t on the
#: exudyn test span, ~2 791 N m/rad; data/bushing.toml keeps k_t = 0 for the multibody default).
IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD = 2791.0


def parse_corrections(value) -> frozenset:
    """The set of corrections named by ``value``: None/"" (none), ``"a,b"`` or an iterable of names.

    Raises
    ------
    TrackvibError
        One line naming ``--corrections`` and the valid names.
    """
    if value is None:
        return frozenset()
    if isinstance(value, (set, frozenset, tuple, list)):
        names = [str(v).strip() for v in value]
    else:
        names = [v.strip() for v in str(value).split(",")]
    names = [n for n in names if n and n != "none"]
    bad = [n for n in names if n not in CORRECTIONS]
    if bad:
        raise TrackvibError(f"--corrections: unknown correction {bad[0]!r}; valid: {', '.join(CORRECTIONS)} "
                            f"(comma-separated, or none)")
    return frozenset(names)


def ordered(corrections) -> tuple:
    """The corrections of a set in :data:`CORRECTIONS` order."""
    return tuple(c for c in CORRECTIONS if c in corrections)


# ----------------------------------------------------------------------------- realised circuit
# SPROCKET_CONDITIONS: imported from continuum.inputs (one definition).


@dataclass(frozen=True)
class RealisedCircuit:
    """The static state and boundary conditions of a realised (e.g. multibody) circuit, SI units.

    Filled by the caller (``comparisons.realised``); every field is per span / per upper wheel in
    ``data/layout.toml`` order.

    Attributes
    ----------
    span_lengths_m, span_inclinations_rad : tuple (n_spans,)
    static_tensions_n : tuple (n_spans,)
        Static tension of each span, N (the continuum uses one P0: their length-weighted mean).
    wrapped_inertias_kg_m2 : tuple (n_upper_wheels,) or None
        Inertia of the track wrapped on each upper wheel, kg m^2 (None: rho r^3 theta from geometry).
    k_u1, k_v1, k_u5, k_v5 : float or None
        Effective roadwheel kinematics (m/rad) of eqs (17)-(18) (None: the geometry's).
    sprocket : {"free", "driven"}
        Sprocket condition (``driven`` = rotation prescribed).
    roller_kinks_rad : tuple (n_rollers,) or None
        Static kink of the run over each support roller, rad (None: geometry wrap angles).
    contact_lengths_m : tuple (2 n_spans,) or None
        Longitudinal compliance EA / k_c of the track's hold on the wheels at the start and end of
        every span, m (:attr:`continuum.circuit.SpanChain.contact_lengths_m`; None: rigid, the
        paper).  Used under ``boundary`` in the circuit modes; the forced response refuses it.
    """

    span_lengths_m: tuple
    span_inclinations_rad: tuple
    static_tensions_n: tuple
    wrapped_inertias_kg_m2: tuple | None = None
    k_u1: float | None = None
    k_v1: float | None = None
    k_u5: float | None = None
    k_v5: float | None = None
    sprocket: str = "free"
    roller_kinks_rad: tuple | None = None
    contact_lengths_m: tuple | None = None

    def __post_init__(self):
        n = LAYOUT.n_spans
        for name in ("span_lengths_m", "span_inclinations_rad", "static_tensions_n"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != n:
                raise TrackvibError(f"realised circuit: {name} needs {n} values, got {len(v)}")
            object.__setattr__(self, name, v)
        for i, (length, p) in enumerate(zip(self.span_lengths_m, self.static_tensions_n), 1):
            check_positive(f"realised span {i} length", length, "m")
            check_positive(f"realised span {i} static tension", p, "N")
        if self.sprocket not in SPROCKET_CONDITIONS:
            raise TrackvibError(f"realised circuit: sprocket must be one of {', '.join(SPROCKET_CONDITIONS)}, "
                                f"got {self.sprocket!r}")

    @property
    def mean_tension_n(self) -> float:
        """Length-weighted mean static tension, N (exactly the common value when all are equal)."""
        if len(set(self.static_tensions_n)) == 1:
            return self.static_tensions_n[0]
        lengths = np.asarray(self.span_lengths_m)
        return float(np.dot(lengths, self.static_tensions_n) / lengths.sum())

    @classmethod
    def from_paper(cls, params, geometry=None) -> "RealisedCircuit":
        """The paper's own circuit as a realised circuit (the ``geometry``/``boundary`` identity check)."""
        from .shared.geometry import load_geometry
        geometry = load_geometry() if geometry is None else geometry
        n = LAYOUT.n_spans
        return cls(params.span_lengths_m, params.span_inclinations_rad, (params.static_tension_n,) * n,
                   None, geometry.k_u1, geometry.k_v1, geometry.k_u5, geometry.k_v5, "free", None)


# ----------------------------------------------------------------------------- wrap inertia
def wrapped_track_inertias(params, geometry=None) -> tuple:
    """Inertia of the track wrapped on each upper wheel, ``rho r^3 theta_wrap`` (kg m^2).

    The wrapped arc (mass ``rho r theta``) lies at the pitch radius r and turns with the wheel.
    Radii from ``params``, wrap angles from the geometry.
    """
    from .shared.geometry import load_geometry
    geometry = load_geometry() if geometry is None else geometry
    rho = params.track.density_kg_per_m
    out = []
    for wheel in params.wheels:
        theta = geometry.wrap_angles_rad[geometry.wheel_names.index(wheel.name)]
        out.append(rho * wheel.radius_m ** 3 * theta)
    return tuple(out)


def with_wheel_inertias(params, added_kg_m2) -> object:
    """``params`` with ``added_kg_m2`` added to each upper wheel's inertia."""
    wheels = tuple(dataclasses.replace(w, inertia_kg_m2=w.inertia_kg_m2 + float(a))
                   for w, a in zip(params.wheels, added_kg_m2))
    return dataclasses.replace(params, wheels=wheels)


def with_realised_geometry(params, realised: RealisedCircuit) -> object:
    """``params`` with the realised span lengths, inclinations and (mean) static tension."""
    return dataclasses.replace(params, span_lengths_m=realised.span_lengths_m,
                               span_inclinations_rad=realised.span_inclinations_rad,
                               static_tension_n=realised.mean_tension_n)


def roadarm_matrix(corrections, geometry=None, realised: RealisedCircuit | None = None):
    """Roadarm map of eqs (17)-(18), with the realised k_u, k_v under ``boundary``."""
    from .inputs import roadarm_input_matrix, roadarm_matrix_from_geometry
    from .shared.geometry import load_geometry
    if "boundary" not in corrections:
        return roadarm_matrix_from_geometry(geometry)
    realised = require_realised(corrections, realised)
    geometry = load_geometry() if geometry is None else geometry
    ks = [getattr(geometry, k) if getattr(realised, k) is None else getattr(realised, k)
          for k in ("k_u1", "k_v1", "k_u5", "k_v5")]
    return roadarm_input_matrix(*ks)


def require_realised(corrections, realised):
    need = [c for c in ordered(corrections) if c in NEEDS_REALISED]
    if need and realised is None:
        raise TrackvibError(f"--corrections {','.join(need)} needs the realised circuit (realised=, e.g. from "
                            f"comparisons.realised.realised_circuit)")
    return realised


def corrected_parameters(params, corrections, geometry=None, realised: RealisedCircuit | None = None):
    """Circuit parameters under the ``geometry`` and ``wrap-inertia`` corrections (others unchanged)."""
    corrections = parse_corrections(corrections)
    realised = require_realised(corrections, realised)
    out = params
    if "geometry" in corrections:
        out = with_realised_geometry(out, realised)
    if "wrap-inertia" in corrections:
        if realised is not None and realised.wrapped_inertias_kg_m2 is not None:
            added = realised.wrapped_inertias_kg_m2
        else:
            added = wrapped_track_inertias(out, geometry)
        out = with_wheel_inertias(out, added)
    if "boundary" in corrections and realised.contact_lengths_m is not None:
        raise TrackvibError("--corrections boundary: compliant wheel contacts (realised contact_lengths_m) are "
                            "available in the circuit modes only (continuum.circuit SpanChain.contact_lengths_m; "
                            "the forced response's static liftings and residual terms assume a rigid hold): "
                            "pass a realised circuit with contact_lengths_m=None")
    return out


def sprocket_condition(corrections, realised: RealisedCircuit | None = None, sprocket: str | None = None) -> str:
    """The sprocket condition of a forced model: ``realised.sprocket`` under ``boundary``, else
    ``sprocket`` (default ``"free"``, the paper).

    Raises
    ------
    TrackvibError
        If ``sprocket`` is not one of :data:`SPROCKET_CONDITIONS`, or contradicts the realised
        circuit's condition under ``boundary``.
    """
    corrections = parse_corrections(corrections)
    if sprocket is not None and sprocket not in SPROCKET_CONDITIONS:
        raise TrackvibError(f"sprocket must be one of {', '.join(SPROCKET_CONDITIONS)}, got {sprocket!r}")
    if "boundary" in corrections:
        realised = require_realised(corrections, realised)
        if sprocket is not None and sprocket != realised.sprocket:
            raise TrackvibError(f"sprocket {sprocket!r} contradicts --corrections boundary, whose realised circuit "
                                f"has sprocket {realised.sprocket!r} (pass one of them)")
        return realised.sprocket
    return "free" if sprocket is None else sprocket


# ----------------------------------------------------------------------------- the corrected model
@dataclass(frozen=True)
class CorrectedModel:
    """A forced-response model with corrections, and what its inputs need.

    Attributes
    ----------
    model : ModalForcedModel or continuum.modalcoupling.CoupledForcedModel
    parts : continuum.modalcoupling.CouplingParts or None
        Transport/bending operators (``model_at(speed)`` rescales the transport part).
    roller_sites : continuum.inputs.RollerSites or None
        The support-roller sites (``roller-sites``): inputs appended after :data:`INPUTS`.
    params : CircuitParameters
        The corrected parameters.
    corrections : frozenset
    dynamic_modes : int or None
        Complex mode pairs stepped dynamically in the time response (the requested N; the rest of
        the enlarged ``transport`` basis enters quasi-statically), None: all.
    realised : RealisedCircuit or None
        The realised circuit the model was built with (its k_u, k_v map the roadarm angles under
        ``boundary`` when the prebuilt model is passed to the time response).
    """

    model: object
    parts: object
    roller_sites: object
    params: object
    corrections: frozenset
    dynamic_modes: int | None = None
    realised: RealisedCircuit | None = None

    def model_at(self, track_speed_m_s: float | None):
        """The model at a track speed (``transport``: material velocity -V along S), else ``model``."""
        from .modalcoupling import couple
        if self.parts is None:
            return self.model
        base = self.model.base if hasattr(self.model, "base") else self.model
        c = 0.0 if ("transport" not in self.corrections or track_speed_m_s is None) else -float(track_speed_m_s)
        return couple(base, self.parts.at(c))

    def pad_inputs(self, matrix):
        """Extend a (6, k) input matrix / (6,) phasor with zero rows for the roller inputs."""
        m = np.asarray(matrix)
        if self.roller_sites is None:
            return m
        extra = len(self.roller_sites.names)
        return np.concatenate([m, np.zeros((extra,) + m.shape[1:], dtype=m.dtype)])

    def polygonal_phasors(self, sites, pitch_length_m=None):
        """Boundary-input phasors of polygonal action (wrapped wheels, plus the rollers under ``roller-sites``)."""
        from .inputs import polygonal_phasors
        q = self.pad_inputs(polygonal_phasors(sites, pitch_length_m))
        if self.roller_sites is not None:
            q[-len(self.roller_sites.names):] = self.roller_sites.phasors(pitch_length_m)
        return q


def corrected_model(params, corrections, modes: int = 8, damping: float | None = None,
                    track_speed_m_s: float | None = None, geometry=None, realised: RealisedCircuit | None = None,
                    bending_stiffness_nm_per_rad: float | None = None, sprocket: str | None = None) -> CorrectedModel:
    """The N-mode forced model of ``params`` with ``corrections`` applied (see the module docstring).

    Under ``transport`` the model has ``TRANSPORT_BASIS_FACTOR * modes`` modes (the moving spans'
    modes are combinations of stationary ones beyond the first N).  The sprocket condition is
    :func:`sprocket_condition` (``boundary``: the realised one; else ``sprocket``, default free).
    """
    from .inputs import roller_sites_from_geometry
    from .lifting import concatenate_liftings, static_lifting, wheel_transverse_lifting
    from .modal import build_forced_model, check_damping, circuit_basis
    from .modalcoupling import bending_stiffness_ei, coupling_parts
    corrections = parse_corrections(corrections)
    p = corrected_parameters(params, corrections, geometry, realised)
    zeta = check_damping(p.modal_damping_ratio if damping is None else damping)
    stretching = "dynamic" if "dynamic-stretching" in corrections else "quasi-static"
    moving = "transport" in corrections and track_speed_m_s != 0.0
    if moving:
        # the gyroscopic coupling links each span's mode n to its n +- 1 partners, which an N-mode
        # circuit basis mostly lacks: project on TRANSPORT_BASIS_FACTOR * N stationary modes
        # (measured at 11 mph: first 8 frequencies -5.2 ... -5.3 % with 16 modes, converged to
        # 0.1 %, against -5.2 ... +1.6 % with 8); at exactly zero speed the paper's basis is kept
        modes = TRANSPORT_BASIS_FACTOR * check_int("modes", modes, 1)
    requested = modes // TRANSPORT_BASIS_FACTOR if moving else modes
    condition = sprocket_condition(corrections, realised, sprocket)
    held = held_wheels_for(condition)
    basis = circuit_basis(p, modes, stretching, condition)
    rollers = extra = None
    if "roller-sites" in corrections:
        kinks = None if realised is None else realised.roller_kinks_rad
        rollers = roller_sites_from_geometry(geometry, kinks, p)
        extra = (wheel_transverse_lifting(p, LAYOUT.rollers, held), rollers.names)
    model = build_forced_model(basis, p, zeta, extra_inputs=extra)
    parts = None
    if "transport" in corrections or "bending" in corrections:
        lifting = static_lifting(p, held) if extra is None else concatenate_liftings(static_lifting(p, held),
                                                                                     extra[0])
        ei = 0.0
        if "bending" in corrections:
            kt = IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD if bending_stiffness_nm_per_rad is None \
                else bending_stiffness_nm_per_rad
            ei = bending_stiffness_ei(kt, p.track.pitch_length_m)
        parts = coupling_parts(basis, lifting, ei)
    out = CorrectedModel(model, parts, rollers, p, corrections, requested if moving else None, realised)
    if parts is not None:
        if "transport" in corrections and track_speed_m_s is None:
            track_speed_m_s = None   # harmonic response at rest: the caller passes the speed
        out = dataclasses.replace(out, model=out.model_at(track_speed_m_s))
    return out


def check_speed(value) -> float:
    return check_finite("speed", value, "m/s")


#: Corrections that change the circuit's natural modes (the others act on the forced response).
MODE_CORRECTIONS = ("geometry", "wrap-inertia", "boundary", "dynamic-stretching")


def corrected_circuit_modes(params, fmax_hz: float = 20.0, corrections=None, realised: RealisedCircuit | None = None,
                            stretching: str = "quasi-static", geometry=None, certify: bool = True):
    """:func:`continuum.modes.circuit_modes` with the corrections of :data:`MODE_CORRECTIONS`.

    ``dynamic-stretching`` sets the stretching; ``boundary`` with ``realised.sprocket == "driven"``
    holds the sprocket (a rotation-fixed wheel of :class:`continuum.circuit.SpanChain`; not
    Ritz-certified), as the forced response does (:func:`corrected_model`).  Forced-response
    corrections are refused with a one-line error.
    """
    from .modes import circuit_modes
    cs = parse_corrections(corrections)
    other = [c for c in ordered(cs) if c not in MODE_CORRECTIONS]
    if other:
        raise TrackvibError(f"--corrections {','.join(other)} for modes: valid here {', '.join(MODE_CORRECTIONS)} "
                            f"(the others act on the forced response: frf, polygonal, bump)")
    realised = require_realised(cs, realised)
    held, contact = (), ()
    if "boundary" in cs:
        held = held_wheels_for(realised.sprocket)
    if "boundary" in cs and realised.contact_lengths_m is not None:
        contact = tuple(realised.contact_lengths_m)
        realised = dataclasses.replace(realised, contact_lengths_m=None)   # in the circuit itself
    p = corrected_parameters(params, cs, geometry, realised)
    if "dynamic-stretching" in cs:
        stretching = "dynamic"
    return circuit_modes(p, fmax_hz, stretching, certify, held_wheels=held, contact_lengths_m=contact)
