"""Forced response of the continuum circuit: the user API (paper sec 4.4, Figs 8, 9, 11).

The responses to the three excitations of the paper, each built from the N-mode model:

* :func:`harmonic_response` -- harmonic roadwheel displacement (sec 4.4.1, Fig 8);
  :func:`mode_count_convergence` -- its peaks versus the number of retained modes;
* :func:`polygonal_response` -- polygonal action versus vehicle speed, with a pitch-length band
  (sec 4.4.2, Fig 9; amplitude (A11), frequency (23), phases of eqs 19-22);
* :func:`roadarm_time_response` -- roadarm histories alpha_1(t), alpha_5(t) (eqs 17-18) with the
  polygonal action superposed (sec 4.4.3, Fig 11).

Sprocket condition: every response takes ``sprocket="free"`` (default, the paper: the sprocket
turns with its inertia, eqs 13-16) or ``"driven"`` (rotation held, as the running multibody's
speed-driven sprocket: ``U = 0`` at the sprocket on spans 4 and 5 in the modes, the liftings and
the direct solve; its polygonal input keeps its transverse displacement).  Under the
``boundary`` correction the realised circuit's condition is used.

The pieces live one concept per module, and this module re-exports their public names so that
``from continuum.forcing import ...`` keeps working:

* :mod:`continuum.inputs` -- the six boundary inputs, the sign conventions of both models, the
  roadarm and polygonal maps onto the inputs (eqs 17-23, A11), the model outputs;
* :mod:`continuum.lifting` -- the static and App. A liftings (A1-A10) and the static correction;
* :mod:`continuum.modal` -- modal basis and the N-mode forced model (eqs 25-30, modal damping);
* :mod:`continuum.responses` -- the result records;
* :mod:`continuum.timeresponse` -- exact time stepping (eq 29); :mod:`continuum.direct` -- the
  independent direct solve; :mod:`continuum.statespace` -- the state-space export.
"""
from __future__ import annotations

import numpy as np

from .inputs import (DIRECTIONS, HARMONIC_INPUT, INPUTS, N_INPUTS, N_SPANS, POLYGONAL_INPUT, POLYGONAL_SITES,
                     ROADWHEEL_INPUTS, VEHICLE_INPUTS, PolygonalSites, check_amplitude, check_frequencies,
                     check_speed_range, default_amplitude, harmonic_input_index, input_index, output_names,
                     polygonal_amplitude, polygonal_frequency_rad_s, polygonal_phasors,
                     polygonal_sites_from_geometry, prescribed_span_ends, roadarm_input_matrix,
                     roadarm_matrix_from_geometry, vehicle_input_matrix)
from .lifting import (Lifting, inertia_residual_lifting, interpolation_lifting, span_curvatures, static_lifting,
                      static_solution)
from .modal import (_BASIS_CACHE, DAMPING_MODELS, MODE_SEARCH_FMAX_HZ, ModalBasis, ModalForcedModel,  # noqa: F401
                    build_forced_model, check_damping, circuit_basis, gauss_nodes, modal_basis, model_for)
from .responses import HarmonicResponse, PolygonalResponse, RoadarmResponse, split_outputs
from .shared.errors import TrackvibError, check_int, check_positive, check_range
from .shared.geometry import load_geometry
from .shared.layout import LAYOUT
from .timeresponse import second_derivative, simulate
from .corrections import CorrectedModel, corrected_model, parse_corrections, roadarm_matrix, sprocket_condition
from .modalcoupling import CoupledForcedModel, simulate_coupled

__all__ = [
    # responses (this module)
    "harmonic_response", "mode_count_convergence", "polygonal_response", "roadarm_time_response",
    "measured_input_response",
    # result records (continuum.responses)
    "HarmonicResponse", "PolygonalResponse", "RoadarmResponse",
    # inputs and maps (continuum.inputs)
    "INPUTS", "N_INPUTS", "N_SPANS", "POLYGONAL_SITES", "POLYGONAL_INPUT", "HARMONIC_INPUT", "ROADWHEEL_INPUTS",
    "DIRECTIONS", "VEHICLE_INPUTS", "PolygonalSites", "output_names", "input_index", "prescribed_span_ends",
    "harmonic_input_index", "roadarm_input_matrix", "roadarm_matrix_from_geometry", "polygonal_amplitude",
    "polygonal_frequency_rad_s", "polygonal_phasors", "polygonal_sites_from_geometry", "vehicle_input_matrix",
    "check_amplitude", "default_amplitude", "check_frequencies", "check_speed_range",
    # liftings (continuum.lifting)
    "Lifting", "span_curvatures", "static_solution", "static_lifting", "interpolation_lifting",
    "inertia_residual_lifting",
    # modal basis and forced model (continuum.modal)
    "ModalBasis", "ModalForcedModel", "DAMPING_MODELS", "MODE_SEARCH_FMAX_HZ", "gauss_nodes", "modal_basis",
    "circuit_basis", "build_forced_model", "check_damping", "model_for",
]


def harmonic_response(params, frequency_hz, input: str = "front-roadwheel", direction: str = "longitudinal",
                      amplitude_m: float | None = None, modes: int = 8, damping: float | None = None,
                      damping_model: str = "viscous", static_correction: bool = True,
                      residual_inertia: bool = True, corrections=None, track_speed_m_s: float | None = None,
                      realised=None, bending_stiffness_nm_per_rad: float | None = None,
                      sprocket: str | None = None) -> HarmonicResponse:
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
    corrections : str or set, optional
        Corrections of :mod:`continuum.corrections` (``"a,b"``); None = the paper's model.
    track_speed_m_s : float, optional
        Track speed relative to the hull for ``transport`` (None: at rest), m/s.
    realised : continuum.corrections.RealisedCircuit, optional
        For ``geometry`` and ``boundary``.
    bending_stiffness_nm_per_rad : float, optional
        k_t for ``bending`` (default the identified value).
    sprocket : {"free", "driven"}, optional
        Sprocket condition: ``free`` (default, the paper: it turns with its inertia, eqs 13-16)
        or ``driven`` (rotation held, ``U = 0`` at the sprocket on spans 4 and 5; its polygonal
        input keeps its transverse displacement).  Under ``boundary`` the realised circuit's
        condition rules (:func:`continuum.corrections.sprocket_condition`).
    """
    b = harmonic_input_index(input, direction)
    amp = default_amplitude(amplitude_m)
    cs = parse_corrections(corrections)
    if cs:
        if track_speed_m_s is None:
            track_speed_m_s = 0.0   # at rest: transport has no effect (the paper's basis, exactly)
        model = corrected_model(params, cs, modes, damping, track_speed_m_s, realised=realised,
                                bending_stiffness_nm_per_rad=bending_stiffness_nm_per_rad, sprocket=sprocket).model
    else:
        model = model_for(params, modes, damping, static_correction, residual_inertia,
                          sprocket=sprocket_condition(cs, None, sprocket))
    h = model.frequency_response(frequency_hz, damping_model)[:, :, b] * amp
    v_mid, tension = split_outputs(h)
    return HarmonicResponse(np.atleast_1d(np.asarray(frequency_hz, float)), v_mid, tension,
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
        for i, span in enumerate(LAYOUT.spans):
            row[f"midspan_peak_m_span{span}"] = float(np.abs(r.midspan_transverse_m[:, i]).max())
            row[f"tension_peak_n_span{span}"] = float(np.abs(r.dynamic_tension_n[:, i]).max())
        if reference is not None:
            for i, span in enumerate(LAYOUT.spans):
                rv = reference.midspan_transverse_m[:, i]
                rt = reference.dynamic_tension_n[:, i]
                row[f"midspan_error_span{span}"] = float(np.abs(r.midspan_transverse_m[:, i] - rv).max()
                                                          / np.abs(rv).max())
                row[f"tension_error_span{span}"] = float(np.abs(r.dynamic_tension_n[:, i] - rt).max()
                                                         / np.abs(rt).max())
        rows.append(row)
    return pd.DataFrame(rows)


def polygonal_response(params, speed_m_s, modes: int = 8, damping: float | None = None,
                       sites: PolygonalSites | None = None, pitch_band_fraction: float = 0.02,
                       band_samples: int = 21, corrections=None, realised=None,
                       bending_stiffness_nm_per_rad: float | None = None,
                       sprocket: str | None = None) -> PolygonalResponse:
    """Mid-span amplitude of every span under polygonal action at each vehicle speed.

    The polygonal sites are driven at ``Omega = 2 pi V / L_pitch`` with (A11) amplitudes and the
    fractional-pitch phases; the pitch-length band recomputes all three for
    ``band_samples`` pitch lengths in ``(1 +- pitch_band_fraction) L_pitch``.
    ``corrections`` (:mod:`continuum.corrections`): ``transport`` uses each speed as the track
    speed; ``roller-sites`` adds the support-roller inputs.  ``sprocket``: as
    :func:`harmonic_response` (``driven``: the sprocket's polygonal input stays transverse).
    """
    v = np.atleast_1d(np.asarray(speed_m_s, dtype=float))
    if np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise TrackvibError("speed must be positive and finite (in m/s)")
    band = check_range("pitch band fraction", pitch_band_fraction, 0.0, 0.5)
    n_band = check_int("band samples", band_samples, 2)
    sites = polygonal_sites_from_geometry() if sites is None else sites
    p0 = sites.pitch_length_m
    cs = parse_corrections(corrections)
    if cs:
        return _corrected_polygonal(params, v, modes, damping, sites, band, n_band, cs, realised,
                                    bending_stiffness_nm_per_rad, sprocket)
    model = model_for(params, modes, damping, sprocket=sprocket_condition(cs, None, sprocket))

    def amplitudes(pitch):
        f = v / pitch
        q = polygonal_phasors(sites, pitch)
        return split_outputs(model.harmonic_amplitudes(f, q))[0]

    nominal = amplitudes(p0)
    env = np.stack([np.abs(amplitudes(p)) for p in np.linspace((1 - band) * p0, (1 + band) * p0, n_band)])
    return PolygonalResponse(v, v / p0, nominal, env.min(axis=0), env.max(axis=0), p0, band, model.mode_count)


def _corrected_polygonal(params, v, modes, damping, sites, band, n_band, cs, realised, kt, sprocket=None):
    """:func:`polygonal_response` with corrections (one model per speed under ``transport``)."""
    cm = corrected_model(params, cs, modes, damping, None, realised=realised, bending_stiffness_nm_per_rad=kt,
                         sprocket=sprocket)
    p0 = sites.pitch_length_m
    pitches = np.concatenate([[p0], np.linspace((1 - band) * p0, (1 + band) * p0, n_band)])   # nominal, band
    q = np.stack([cm.polygonal_phasors(sites, p) for p in pitches])                             # (P, n_inputs)

    def spans(model, speeds):      # mid-span amplitudes (speeds, pitches, spans), one FRF call
        f = (speeds[:, None] / pitches[None, :]).ravel()
        h = model.frequency_response(f)[:, :N_SPANS].reshape(len(speeds), len(pitches), N_SPANS, -1)
        return np.einsum("vpob,pb->vpo", h, q)
    if "transport" in cs:          # the track speed is the vehicle speed: one model per speed
        y = np.concatenate([spans(cm.model_at(vk), np.array([vk])) for vk in v])
    else:
        y = spans(cm.model, v)
    nominal = y[:, 0]
    env = np.abs(np.moveaxis(y[:, 1:], 1, 0))
    return PolygonalResponse(v, v / p0, nominal, env.min(axis=0), env.max(axis=0), p0, band, cm.model.mode_count)


def roadarm_time_response(params, time_s, alpha_front_rad, alpha_rear_rad, speed_m_s=None,
                          alpha_front_accel_rad_s2=None, alpha_rear_accel_rad_s2=None, modes: int = 8,
                          damping: float | None = None, geometry=None, model: ModalForcedModel | None = None,
                          sites: PolygonalSites | None = None, corrections=None, realised=None,
                          bending_stiffness_nm_per_rad: float | None = None,
                          sprocket: str | None = None) -> RoadarmResponse:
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
    model : ModalForcedModel or continuum.corrections.CorrectedModel, optional
        Prebuilt model (skips the mode computation); a ModalForcedModel only without ``corrections``,
        a CorrectedModel carries its own.
    corrections, realised, bending_stiffness_nm_per_rad
        As :func:`harmonic_response`; ``transport`` takes ``speed_m_s`` as the track speed.
    sprocket : {"free", "driven"}, optional
        As :func:`harmonic_response`, for a model built here (a prebuilt ``model`` carries its own).
    """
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
    cs = parse_corrections(corrections)
    cm = None
    if isinstance(model, CorrectedModel):   # prebuilt corrected model: its corrections (and realised circuit) rule
        cm, cs = model, model.corrections
        realised = cm.realised if realised is None else realised
        model = cm.model_at(speed_m_s)
    elif cs:
        if model is not None:
            raise TrackvibError("roadarm_time_response: pass either a prebuilt ModalForcedModel or corrections, "
                                "not both (a prebuilt CorrectedModel carries its corrections)")
        cm = corrected_model(params, cs, modes, damping, speed_m_s, geometry, realised, bending_stiffness_nm_per_rad,
                             sprocket)
        model = cm.model
    if model is not None and cm is None and sprocket is not None:
        raise TrackvibError("roadarm_time_response: a prebuilt model carries its own sprocket condition; "
                            "pass sprocket= only when the model is built here")
    model = model_for(params, modes, damping, sprocket=sprocket_condition(cs, None, sprocket)) \
        if model is None else model
    geometry = load_geometry() if geometry is None else geometry
    g = roadarm_matrix_from_geometry(geometry) if cm is None else cm.pad_inputs(roadarm_matrix(cs, geometry,
                                                                                               realised))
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
        q_poly = polygonal_phasors(sites) if cm is None else cm.polygonal_phasors(sites)
        y_poly = model.harmonic_amplitudes(f_poly, q_poly)[0]     # (n_outputs,)
        harmonic = (y_poly * np.exp(1j * omega * t[0]), omega)   # simulate counts time from t[0]
    if isinstance(model, CoupledForcedModel):
        r = simulate_coupled(model, h, a, accelerations_m_s2=aa, input_matrix=g, steady_harmonic=harmonic,
                             dynamic_modes=None if cm is None else cm.dynamic_modes)
    else:
        r = simulate(model, h, a, accelerations_m_s2=aa, input_matrix=g, steady_harmonic=harmonic)
    v_mid, tension = split_outputs(r.outputs, axis=0)
    return RoadarmResponse(t, a[0], a[1], v_mid, tension,
                           None if speed_m_s is None else float(speed_m_s), f_poly, model.mode_count)


def measured_input_response(params, time_s, boundary_m, modes: int = 8, damping: float | None = None,
                            corrections=None, track_speed_m_s: float | None = None, realised=None,
                            boundary_accel_m_s2=None, bending_stiffness_nm_per_rad: float | None = None,
                            sprocket: str | None = None) -> RoadarmResponse:
    """Response to given boundary motion at every site (the ``measured-input`` correction).

    Instead of the kinematic input model of eqs (17)-(23), the six boundary inputs of
    :data:`INPUTS` (and, under ``roller-sites``, the two roller inputs after them) are prescribed
    directly, e.g. the multibody's measured transverse and longitudinal pin-path motion where
    each span leaves a wheel.

    Parameters
    ----------
    time_s : array (T,)
        Uniform sample times, s.
    boundary_m : array (n_inputs, T)
        Boundary displacements q(t), rows as the model's ``input_names``, m.
    boundary_accel_m_s2 : array (n_inputs, T), optional
        q''(t) for the mode-acceleration term (default: differentiated).
    corrections, track_speed_m_s, realised, bending_stiffness_nm_per_rad
        Further corrections of the response model (``measured-input`` itself is implied).
    sprocket : {"free", "driven"}, optional
        As :func:`harmonic_response`.

    Returns
    -------
    RoadarmResponse
        With the roadarm fields NaN (not used).
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise TrackvibError("time_s must be a 1-D array of at least 2 samples (in s)")
    h = float(t[1] - t[0])
    if h <= 0 or np.ptp(np.diff(t)) > 1e-6 * h:
        raise TrackvibError("time_s must be uniformly increasing (in s)")
    cs = parse_corrections(corrections) - {"measured-input"}
    model = corrected_model(params, cs, modes, damping, track_speed_m_s, realised=realised,
                            bending_stiffness_nm_per_rad=bending_stiffness_nm_per_rad, sprocket=sprocket).model if cs \
        else model_for(params, modes, damping, sprocket=sprocket_condition(cs, None, sprocket))
    q = np.asarray(boundary_m, dtype=float)
    if q.shape != (len(model.input_names), t.size) or not np.isfinite(q.sum()):
        raise TrackvibError(f"measured boundary motion must be finite with shape ({len(model.input_names)}, "
                            f"{t.size}) (rows: {', '.join(model.input_names)}; in m), got {q.shape}")
    run = simulate_coupled if isinstance(model, CoupledForcedModel) else simulate
    r = run(model, h, q, accelerations_m_s2=boundary_accel_m_s2)
    v_mid, tension = split_outputs(r.outputs, axis=0)
    nan = np.full(t.shape, np.nan)
    return RoadarmResponse(t, nan, nan, v_mid, tension, None, None, model.mode_count)
