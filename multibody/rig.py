"""The test-span rig: the 7-pitch test span of paper sec 3 (Table 1, Fig 5) as an exudyn pin-jointed bushing chain.

Rig: N rigid pitches (:mod:`multibody.chain`; mass :func:`pitch_mass_kg`, rho per unit length of
the tensioned strand) between a fixed pin (left, at the origin) and the
actuator / load-cell pin (right, at (L, 0)); "span length" L is the chord between these two end
pins.  Each end pin is an end bushing of stiffness 2k (k = EA / L_pitch), so the span has the
strand's axial compliance L / EA.  Gravity -y; the span sags.

Statics.  The actuator sets the static tension T (load-cell force along the chord = the horizontal
tension H of the continuum).  At fixed chord L and tension T the pitch length is the unknown:
:func:`discrete_catenary` gives the exact equilibrium of the same links for k_t = 0 (the
"catenary of the same links": pin forces (-H, W (N/2 - i)), pitch i along the sum of its two pin
forces, bushings deflected by force / stiffness) and :func:`pitch_length_for_span` the pitch
length whose chord is L.  Exudyn's static solver then solves the actual model from that shape
(with k_t > 0 the pitch length is corrected until the load cell reads T), and the solved state is
checked (:func:`_check_static_state`): tension within ``TENSION_TOLERANCE`` (0.1 %), the shape on
the catenary (k_t = 0) or not folded and not sagging more than it (k_t > 0).

Linear analysis (:mod:`multibody.linear`) about the static state: modes (kind, node count; the
first longitudinal mode: the paper measured ~110 Hz), the Fig 5 accelerance (transverse and
longitudinal acceleration of the pin between pitches 2 and 3 per load-cell force, actuator moving
along the chord; modal damping zeta on all the span's modes, the actuator coordinates
partitioned out), checked by small-amplitude time integration (:func:`time_domain_accelerance`).
The tension sweep of sec 3.1 is a study: :func:`comparisons.studies.table1.tension_sweep`.

Public API
----------
``build_test_span(params=None, *, pitches, span_length_m, tension_n, bending_stiffness_nm_per_rad,
stiffness_factor=1.0, gravity_m_s2, harmonic_actuator=False, pitch_inertia_kg_m2) -> TestSpan``;
``span_modes(model, fmax_hz=None) -> SpanModes`` (``.pin_shapes(model)``, ``.first_longitudinal_hz``);
``accelerance(model, frequencies_hz, damping_ratio, method="modal"|"direct") -> dict``;
``time_domain_accelerance(frequency_hz, amplitude_m=1e-4, periods=8, steps_per_period=200, **build)``;
closed forms ``discrete_catenary``, ``pitch_length_for_span``, ``pitch_mass_kg``, ``midspan_sag``.

Units: SI (m, N, kg, s, Hz, N m/rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive, check_range
from continuum.shared.params import TestSpanParameters, load_test_span

from . import chain as ch
from . import linear as li

TENSION_TOLERANCE = 1e-3  # relative: a static state whose load-cell tension misses T by more is rejected


# ----------------------------------------------------------------------------- discrete catenary
def discrete_catenary(n_pitches: int, pitch_length_m: float, pitch_weight_n: float, horizontal_tension_n: float,
                      inner_stiffness_n_per_m: float, end_stiffness_n_per_m: float) -> dict:
    """Exact static shape of N rigid pinned pitches with radial bushings (k_t = 0), symmetric span.

    The left support point is the origin.  Pitch i (weight W at its centre) carries at its left end
    the force F_i = (-H, V_i), V_i = W (N/2 - i); moment balance puts its axis along
    (2H, -(V_i + V_{i+1})); each bushing deflects by its force over its stiffness.

    Parameters
    ----------
    n_pitches : int
    pitch_length_m : float
    pitch_weight_n : float
        W = m g of one pitch, N (0 = straight chain).
    horizontal_tension_n : float
        H, N.
    inner_stiffness_n_per_m, end_stiffness_n_per_m : float
        Radial stiffness of inner and end bushings, N/m.

    Returns
    -------
    dict
        ``left_ends``, ``right_ends`` (N, 2) pitch end points, ``angles_rad`` (N,), ``pins`` (N+1, 2)
        (inner pins: mean of the two pitch ends; end pins: the support points), ``support_right``
        (2,) = the right support (actuator) position, ``pin_forces`` (N+1, 2) = F_i.
    """
    n = check_int("pitches", n_pitches, 1)
    h = check_positive("horizontal tension", horizontal_tension_n, "N")
    w = check_nonnegative("pitch weight", pitch_weight_n, "N")
    v = w * (n / 2.0 - np.arange(n + 1))
    forces = np.column_stack([-h * np.ones(n + 1), v])
    theta = np.arctan2(-(v[:-1] + v[1:]), 2.0 * h)
    e = pitch_length_m * np.column_stack([np.cos(theta), np.sin(theta)])
    gaps = np.column_stack([np.full(n + 1, h), -v]) / np.concatenate(
        [[end_stiffness_n_per_m], np.full(n - 1, inner_stiffness_n_per_m), [end_stiffness_n_per_m]])[:, None]
    # left end of pitch i = gap at pin 0 + axes of pitches < i + inner gaps at pins 1..i
    left = gaps[0] + np.vstack([[0.0, 0.0], np.cumsum(e[:-1] + gaps[1:n], axis=0)])
    right = left + e
    support_right = right[-1] + gaps[n]
    pins = np.vstack([[0.0, 0.0], 0.5 * (left[1:] + right[:-1]), support_right])
    return {"left_ends": left, "right_ends": right, "angles_rad": theta, "pins": pins,
            "support_right": support_right, "pin_forces": forces}


def pitch_mass_kg(pitch_length_m: float, tension_n: float, ea_n: float, density_kg_per_m: float,
                  stiffness_factor: float = 1.0) -> float:
    """Mass of one pitch, kg: rho times the pitch's share of the *tensioned* strand.

    rho (Table 3) is taken per unit length of the static, tensioned strand, as in the continuum
    linearised about that state.  A rigid pitch of length L_pitch plus its bushing stretched by
    T / k occupies L_pitch (1 + T / (factor EA)), so m = rho L_pitch (1 + T / (factor EA)).
    (Using rho L_pitch instead makes every chain frequency higher by sqrt(1 + T/EA), 0.3 % at
    66.8 kN: a definition offset, not discreteness.)
    """
    return density_kg_per_m * pitch_length_m * (1.0 + tension_n / (stiffness_factor * ea_n))


def pitch_length_for_span(span_length_m: float, n_pitches: int, horizontal_tension_n: float, ea_n: float,
                          density_kg_per_m: float, gravity_m_s2: float, stiffness_factor: float = 1.0,
                          end_pin_stiffness_factor: float = 2.0) -> float:
    """Pitch length L_pitch (m) whose discrete catenary at tension H has chord ``span_length_m``.

    Bushing stiffness k = factor EA / L_pitch, end bushings end_factor * k, pitch weight
    :func:`pitch_mass_kg` * g: a fixed-point iteration on L_pitch (converges to round-off in a few
    steps).
    """
    ell = span_length_m / n_pitches
    for _ in range(50):
        k = stiffness_factor * ea_n / ell
        mass = pitch_mass_kg(ell, horizontal_tension_n, ea_n, density_kg_per_m, stiffness_factor)
        cat = discrete_catenary(n_pitches, ell, mass * gravity_m_s2, horizontal_tension_n,
                                k, end_pin_stiffness_factor * k)
        chord = cat["support_right"][0]
        new = ell * span_length_m / chord
        if abs(new - ell) < 1e-15 * ell:
            return new
        ell = new
    return ell


def midspan_sag(pins) -> float:
    """Drop (m, > 0 for a sagging span) of the pin polyline at the middle of the chord between the
    first and last pin (for odd N the middle pitch's centre)."""
    p = np.asarray(pins, dtype=float)
    a, b = p[0], p[-1]
    chord = b - a
    length = math.hypot(*chord)
    t = chord / length
    nrm = np.array([-t[1], t[0]])
    s = (p - a) @ t
    y = (p - a) @ nrm
    return float(-np.interp(0.5 * length, s, y))


# ----------------------------------------------------------------------------- the rig
@dataclass
class TestSpan:
    """An assembled, statically solved test span.

    Attributes
    ----------
    system_container, mbs : exudyn objects (keep the container alive with the system)
    chain : multibody.chain.Chain
    actuator : multibody.chain.MovingPoint
        Right end pin; its x coordinate carries the prescribed (actuator) motion.
    load_cell : int
        The actuator end bushing (its force is the load-cell force).
    params : TestSpanParameters
    stiffness_factor : float
        Radial bushing stiffness relative to EA / L_pitch.
    static_tension_n : float
        Load-cell force along the chord in the solved state, N.
    static_sag_m : float
        Mid-span sag of the solved state below the chord, m.
    catenary_sag_m : float
        Sag of the discrete catenary of the same links (k_t = 0), m.
    harmonic : dict or None
        Amplitude / angular frequency of the actuator's harmonic motion (time integration only).
    """

    system_container: object
    mbs: object
    chain: ch.Chain
    actuator: ch.MovingPoint
    load_cell: int
    params: TestSpanParameters
    stiffness_factor: float
    static_tension_n: float
    static_sag_m: float
    catenary_sag_m: float
    harmonic: dict | None = None
    sensors: dict | None = None
    catenary_pins: np.ndarray | None = None

    @property
    def pitches(self) -> int:
        return self.chain.n_pitches

    @property
    def accelerometer_pin(self) -> int:
        """Pin between pitch ``accelerometer_after_pitch`` and the next (counted from the fixed end)."""
        return self.params.accelerometer_after_pitch

    def load_cell_tension_n(self, configuration=None) -> float:
        """Chord-direction component of the load-cell force, N (positive in tension)."""
        import exudyn as exu
        cfg = exu.ConfigurationType.Current if configuration is None else configuration
        # connector markers [actuator, pitch end]: output k (p_pitch - p_actuator) = -(pull on the chain)
        return float(-np.asarray(self.mbs.GetObjectOutput(self.load_cell, exu.OutputVariableType.Force,
                                                          configuration=cfg))[0])

    def linear_system(self) -> li.LinearSystem:
        """Linearisation about the static state, actuator x and y prescribed (partitioned out)."""
        return li.linearized_system(self.mbs, prescribed_coordinates=self.actuator.ode2_indices(self.mbs))


def _span_parameters(params, pitches, span_length_m, tension_n) -> TestSpanParameters:
    p = load_test_span() if params is None else params
    changes = {}
    if pitches is not None:
        changes["pitches"] = check_int("pitches", pitches, 2)
        if p.accelerometer_after_pitch > changes["pitches"] - 1:
            changes["accelerometer_after_pitch"] = changes["pitches"] - 1
    if span_length_m is not None:
        changes["span_length_m"] = check_positive("span length", span_length_m, "m")
    if tension_n is not None:
        changes["static_tension_n"] = check_positive("tension", tension_n, "N")
    return replace(p, **changes) if changes else p


def build_test_span(params: TestSpanParameters | None = None, *, pitches: int | None = None,
                    span_length_m: float | None = None, tension_n: float | None = None,
                    bending_stiffness_nm_per_rad: float | None = None, stiffness_factor: float = 1.0,
                    gravity_m_s2: float | None = None, harmonic_actuator: bool = False,
                    pitch_inertia_kg_m2: float | None = None) -> TestSpan:
    """Build the test span in exudyn, solve its statics and check the state.

    Parameters
    ----------
    params : TestSpanParameters, optional
        Default ``continuum.shared.params.load_test_span()``; the keyword overrides replace its fields.
    pitches : int, optional
        Number of pitches N >= 2 at the same span length (pitch ~ L / N).
    span_length_m : float, optional
        Chord between the end pins, m.
    tension_n : float, optional
        Static (load-cell) tension, N.
    bending_stiffness_nm_per_rad : float, optional
        Bushing k_t, N m/rad (default data/bushing.toml).
    stiffness_factor : float
        Radial bushing stiffness relative to EA / L_pitch (1 = the strand's EA).
    gravity_m_s2 : float, optional
        Default the track's g; 0 gives a straight chain.
    harmonic_actuator : bool
        Give the actuator x constraint an offset user function a cos(w t) (for
        :func:`time_domain_accelerance`; a = 0 during statics).
    pitch_inertia_kg_m2 : float, optional
        Default uniform bar.

    Raises
    ------
    TrackvibError
        Bad input, a failed static solve, or a converged state whose tension or sag is wrong.
    """
    p = _span_parameters(params, pitches, span_length_m, tension_n)
    stiffness_factor = check_positive("stiffness factor", stiffness_factor)
    if bending_stiffness_nm_per_rad is not None:
        check_nonnegative("bending stiffness", bending_stiffness_nm_per_rad, "N m/rad")
    track = p.track
    g = track.gravity_m_s2 if gravity_m_s2 is None else check_nonnegative("gravity_m_s2", gravity_m_s2, "m/s^2")
    n, length, tension = p.pitches, p.span_length_m, p.static_tension_n
    end_factor = ch.load_bushing_defaults()["end_pin_stiffness_factor"]
    ell = pitch_length_for_span(length, n, tension, track.ea_n, track.density_kg_per_m, g, stiffness_factor,
                                end_factor)

    for attempt in range(6):
        model = _assemble(p, ell, stiffness_factor, bending_stiffness_nm_per_rad, g, end_factor,
                          harmonic_actuator, pitch_inertia_kg_m2)
        li.solve_statics(model.mbs)
        h = model.load_cell_tension_n()
        if abs(h - tension) <= 1e-7 * tension or model.chain.bushing.bending_stiffness_nm_per_rad == 0.0:
            break
        # bending moments shift the tension slightly: stretch of the pitch changes H by ~ -k_eff dL
        ell *= 1.0 + (h - tension) / (stiffness_factor * track.ea_n)
    _check_static_state(model, tension)
    return model


def _assemble(p, ell, stiffness_factor, kt, g, end_factor, harmonic_actuator, pitch_inertia):
    import exudyn as exu
    track = p.track
    n, length, tension = p.pitches, p.span_length_m, p.static_tension_n
    k = stiffness_factor * track.ea_n / ell
    mass = pitch_mass_kg(ell, tension, track.ea_n, track.density_kg_per_m, stiffness_factor)
    cat = discrete_catenary(n, ell, mass * g, tension, k, end_factor * k)
    # exact end points of the catenary; the chord error of pitch_length_for_span is ~1e-15 L
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    bushing = ch.bushing_from_track(track, ell, bending_stiffness_nm_per_rad=kt, stiffness_factor=stiffness_factor)
    # reference placement: pitches on the catenary (bushing gaps included)
    ref_pins = np.vstack([cat["left_ends"][:1], 0.5 * (cat["left_ends"][1:] + cat["right_ends"][:-1]),
                          cat["right_ends"][-1:]])
    # each pitch exactly on its catenary position (centre, angle)
    poses = np.column_stack([0.5 * (cat["left_ends"] + cat["right_ends"]), cat["angles_rad"]])
    chain = ch.add_chain(mbs, ref_pins, track, bushing, pitch_length_m=ell, pitch_mass_kg=mass, gravity_m_s2=g,
                         pitch_inertia_kg_m2=pitch_inertia, reference_poses=poses)
    ch.attach_pin_to_ground(mbs, chain, 0, position=[0.0, 0.0])
    actuator = ch.add_moving_point(mbs, [length, 0.0], mass_kg=chain.pitch_mass_kg)
    load_cell = ch.attach_pin_to_moving_point(mbs, chain, n, actuator)
    harmonic = None
    sensors = None
    if harmonic_actuator:
        harmonic = {"amplitude_m": 0.0, "omega_rad_s": 0.0}

        def offset(mbs_, t, item, l_off, h=harmonic):
            return h["amplitude_m"] * math.cos(h["omega_rad_s"] * t)

        def offset_t(mbs_, t, item, l_off, h=harmonic):
            return -h["amplitude_m"] * h["omega_rad_s"] * math.sin(h["omega_rad_s"] * t)

        mbs.SetObjectParameter(actuator.constraints[0], "offsetUserFunction", offset)
        mbs.SetObjectParameter(actuator.constraints[0], "offsetUserFunction_t", offset_t)
        import exudyn.itemInterface as ei
        j = p.accelerometer_after_pitch
        sensors = {
            "left_pitch": mbs.AddSensor(ei.SensorNode(nodeNumber=chain.nodes[j - 1], storeInternal=True,
                                                      writeToFile=False,
                                                      outputVariableType=exu.OutputVariableType.Coordinates)),
            "right_pitch": mbs.AddSensor(ei.SensorNode(nodeNumber=chain.nodes[j], storeInternal=True,
                                                       writeToFile=False,
                                                       outputVariableType=exu.OutputVariableType.Coordinates)),
            "load_cell": mbs.AddSensor(ei.SensorObject(objectNumber=load_cell, storeInternal=True, writeToFile=False,
                                                       outputVariableType=exu.OutputVariableType.Force)),
        }
    mbs.Assemble()
    model = TestSpan(system_container=sc, mbs=mbs, chain=chain, actuator=actuator, load_cell=load_cell, params=p,
                     stiffness_factor=stiffness_factor, static_tension_n=float("nan"), static_sag_m=float("nan"),
                     catenary_sag_m=midspan_sag(cat["pins"]), harmonic=harmonic, sensors=sensors,
                     catenary_pins=cat["pins"])
    return model


def _check_static_state(model: TestSpan, tension_n: float) -> None:
    """Reject a converged but wrong static state (raises TrackvibError naming the symptom).

    * load-cell tension within ``TENSION_TOLERANCE`` of the target;
    * k_t = 0: every pin on the discrete catenary of the same links (1e-6 of the span length);
    * k_t > 0 (no closed form): the chain must not fold back (pin x increasing, |pitch angle| <
      pi/2) and, under gravity, sag in (0, 1.01 x the pinned chain's sag] (straight-unstressed
      bending springs only stiffen the span).
    """
    h = model.load_cell_tension_n()
    length = model.params.span_length_m
    pins = model.chain.pin_positions(model.mbs)
    polyline = np.vstack([[0.0, 0.0], pins[1:-1], [length, 0.0]])
    sag = midspan_sag(polyline)
    where = "multibody test-span statics converged to a wrong state"
    if not (math.isfinite(h) and abs(h - tension_n) <= TENSION_TOLERANCE * tension_n):
        raise TrackvibError(f"{where}: load-cell tension {h:.6g} N differs from the target {tension_n:.6g} N by "
                            f"more than {TENSION_TOLERANCE:.1%}")
    theta = model.chain.pitch_poses(model.mbs)[:, 2]
    if np.any(np.diff(polyline[:, 0]) <= 0) or np.any(np.abs(theta) >= 0.5 * math.pi):
        raise TrackvibError(f"{where}: the chain folds back (a pitch points backwards)")
    if model.chain.bushing.bending_stiffness_nm_per_rad == 0.0:
        dev = float(np.max(np.abs(pins[1:-1] - model.catenary_pins[1:-1]))) if len(pins) > 2 else 0.0
        if dev > 1e-6 * length:
            raise TrackvibError(f"{where}: pins are {dev:.3g} m off the catenary of the same links")
    elif model.chain.gravity_m_s2 > 0:
        ref = model.catenary_sag_m
        if not (0.0 < sag <= 1.01 * ref):
            raise TrackvibError(f"{where}: mid-span sag {sag:.4g} m outside (0, {1.01 * ref:.4g}] m (the pinned "
                                "chain's sag)")
    model.static_tension_n = h
    model.static_sag_m = sag


# ----------------------------------------------------------------------------- modes
@dataclass
class SpanModes:
    """Modes of the test span below ``fmax_hz``.

    Attributes
    ----------
    frequencies_hz : ndarray
    kinds : list of str ("transverse" / "longitudinal")
    node_counts : list of int
        Inner nodes of the dominant pin displacement component.
    longitudinal_fraction : ndarray
        Share of kinetic energy along the pitch axes.
    shapes : ndarray (n_ode2, n)
    """

    frequencies_hz: np.ndarray
    kinds: list
    node_counts: list
    longitudinal_fraction: np.ndarray
    shapes: np.ndarray

    def pin_shapes(self, model: "TestSpan") -> tuple[np.ndarray, np.ndarray]:
        """Shapes sampled at the pins: (transverse, longitudinal) arrays (n_modes, n_pins), m.

        Transverse = normal to the chord (y), longitudinal = along it (x); each mode scaled so that
        its largest pin displacement component is +1 (deterministic sign).
        """
        jac = np.stack([model.chain.pin_jacobian(model.mbs, j) for j in range(model.chain.n_pins)])  # (P, 2, n)
        disp = np.einsum("pcn,nm->mpc", jac, self.shapes)          # (modes, pins, 2)
        flat = disp.reshape(len(disp), -1)
        if len(flat):
            peak = flat[np.arange(len(flat)), np.argmax(np.abs(flat), axis=1)]
            disp = disp / peak[:, None, None]
        return disp[:, :, 1], disp[:, :, 0]

    @property
    def first_longitudinal_hz(self) -> float | None:
        for f, k in zip(self.frequencies_hz, self.kinds):
            if k == "longitudinal":
                return float(f)
        return None


def span_modes(model: TestSpan, fmax_hz: float | None = None, system: li.LinearSystem | None = None) -> SpanModes:
    """Linearised modes about the static state (all if ``fmax_hz`` is None), classified."""
    system = model.linear_system() if system is None else system
    modes = li.linear_modes(system, fmax_hz=fmax_hz)
    kinds, nodes, frac = li.classify_modes(model.chain, model.mbs, modes.shapes)
    return SpanModes(frequencies_hz=modes.frequencies_hz, kinds=kinds, node_counts=nodes,
                     longitudinal_fraction=frac, shapes=modes.shapes)


# ----------------------------------------------------------------------------- Fig 5 accelerance
def accelerometer_operator(model: TestSpan) -> np.ndarray:
    """(2, n_ode2) map from ODE2 increments to the accelerometer pin's (x, y) displacement."""
    return model.chain.pin_jacobian(model.mbs, model.accelerometer_pin)


def accelerance(model: TestSpan, frequencies_hz, damping_ratio: float | None = None, method: str = "modal",
                system: li.LinearSystem | None = None) -> dict:
    """Fig 5 accelerance: accelerometer acceleration per load-cell force, actuator moving along the chord.

    Parameters
    ----------
    frequencies_hz : array, Hz
    damping_ratio : float
        Modal damping ratio on every mode of the span (``method="modal"``).
    method : "modal" or "direct"
        ``direct`` uses the physical bushing damping matrix (the model that time integration runs).

    Returns
    -------
    dict
        ``frequency_hz``, ``transverse`` and ``longitudinal`` complex accelerance (m/s^2 per N),
        ``load_cell_force_per_m`` (complex N per m of actuator motion).
    """
    system = model.linear_system() if system is None else system
    f = np.asarray(frequencies_hz, dtype=float)
    u = np.zeros(len(system.prescribed))
    u[list(system.prescribed).index(int(model.actuator.ode2_indices(model.mbs)[0]))] = 1.0
    if method == "modal":
        zeta = check_range("damping", damping_ratio, 0.0, 1.0)
        resp = li.modal_frf(system, li.linear_modes(system), f, u, zeta)
    elif method == "direct":
        resp = li.direct_frf(system, f, u)
    else:
        raise TrackvibError(f"unknown FRF method {method!r}; valid: modal, direct")
    acc = resp.acceleration @ accelerometer_operator(model).T          # (nf, 2): x, y
    # load-cell force along the chord: the spring force on the actuator x coordinate
    force = resp.reaction[:, list(system.prescribed).index(int(model.actuator.ode2_indices(model.mbs)[0]))]
    # K x on the actuator coordinate = minus the spring's pull on it (-T): i.e. the tension increment
    with np.errstate(divide="ignore", invalid="ignore"):
        return {"frequency_hz": f, "longitudinal": acc[:, 0] / force, "transverse": acc[:, 1] / force,
                "load_cell_force_per_m": force}


def time_domain_accelerance(frequency_hz: float, amplitude_m: float = 1e-4, periods: int = 8,
                            steps_per_period: int = 200, **build_kwargs) -> dict:
    """Accelerance at one frequency from exudyn time integration (nonlinear model, small amplitude).

    The actuator moves as u(t) = a cos(w t) along the chord.  The state starts on the linear
    steady state (:func:`accelerance` ``method="direct"``, physical bushing damping) so no
    start-up transient needs to decay; the last ``periods // 2`` periods are fitted by least squares
    (sin, cos, mean) to get the complex amplitudes of the accelerometer displacement and load-cell
    force; accelerance = -w^2 X / F.

    Parameters
    ----------
    frequency_hz : float
    amplitude_m : float
        Actuator amplitude a (m), <= 1 mm (small-amplitude check).
    periods, steps_per_period : int
        Simulated periods and implicit trapezoidal (generalized-alpha, rho_inf = 1) steps per period.
    build_kwargs
        Passed to :func:`build_test_span`.

    Returns
    -------
    dict
        ``frequency_hz``, ``transverse``, ``longitudinal`` (complex, m/s^2 per N, from the time run),
        ``linear_transverse``, ``linear_longitudinal`` (the same from the direct linear FRF).
    """
    import exudyn as exu
    f = check_positive("frequency", frequency_hz, "Hz")
    a = check_range("amplitude", amplitude_m, 0.0, 1e-3, low_open=True, high_open=False, unit="m")
    periods = check_int("periods", periods, 2)
    steps_per_period = check_int("steps_per_period", steps_per_period, 10)
    model = build_test_span(harmonic_actuator=True, **build_kwargs)
    mbs = model.mbs
    system = model.linear_system()
    lin = accelerance(model, [f], method="direct", system=system)
    u = np.zeros(len(system.prescribed))
    ix = int(model.actuator.ode2_indices(mbs)[0])
    u[list(system.prescribed).index(ix)] = a
    resp = li.direct_frf(system, [f], u)
    w = 2 * math.pi * f
    x0 = resp.displacement[0].real                 # u = Re(a e^{iwt}) = a cos(w t)
    v0 = (1j * w * resp.displacement[0]).real
    q_static = np.asarray(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
    mbs.systemData.SetODE2Coordinates(q_static + x0, exu.ConfigurationType.Initial)
    mbs.systemData.SetODE2Coordinates_t(v0, exu.ConfigurationType.Initial)
    model.harmonic["amplitude_m"] = a
    model.harmonic["omega_rad_s"] = w

    s = li.quiet_settings(exu.SimulationSettings())
    period = 1.0 / f
    s.timeIntegration.endTime = periods * period
    s.timeIntegration.numberOfSteps = periods * steps_per_period
    s.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    s.timeIntegration.newton.useModifiedNewton = False
    s.timeIntegration.newton.relativeTolerance = 1e-10
    s.timeIntegration.newton.absoluteTolerance = 1e-12
    s.solution.sensors.writePeriod = period / steps_per_period
    with li.quiet_exudyn():
        ok = mbs.SolveDynamic(s)
    if not ok:
        raise TrackvibError(f"multibody time integration failed at {f:g} Hz")
    data = {k: np.asarray(mbs.GetSensorStoredData(v)) for k, v in model.sensors.items()}
    t = data["load_cell"][:, 0]
    # accelerometer pin = mean of the right end of pitch j-1 and the left end of pitch j
    half = 0.5 * model.chain.pitch_length_m
    j = model.accelerometer_pin
    ref = model.chain.reference_poses
    pl = ref[j - 1] + data["left_pitch"][:, 1:4]
    pr = ref[j] + data["right_pitch"][:, 1:4]
    pin = 0.5 * (pl[:, :2] + half * np.column_stack([np.cos(pl[:, 2]), np.sin(pl[:, 2])])
                 + pr[:, :2] - half * np.column_stack([np.cos(pr[:, 2]), np.sin(pr[:, 2])]))
    tension = -data["load_cell"][:, 1]
    window = t >= t[-1] - (periods // 2) * period - 1e-12
    basis = np.column_stack([np.cos(w * t[window]), np.sin(w * t[window]), np.ones(window.sum())])

    def amp(y):
        c, s_, _ = np.linalg.lstsq(basis, y[window], rcond=None)[0]
        return c - 1j * s_          # y ~ Re(A e^{iwt})

    fx, fy, ft = amp(pin[:, 0]), amp(pin[:, 1]), amp(tension)
    return {"frequency_hz": f, "amplitude_m": a,
            "longitudinal": -w ** 2 * fx / ft, "transverse": -w ** 2 * fy / ft,
            "linear_longitudinal": complex(lin["longitudinal"][0]), "linear_transverse": complex(lin["transverse"][0]),
            "load_cell_amplitude_n": abs(ft)}
