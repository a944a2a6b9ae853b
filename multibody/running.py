"""Running multibody track: polygonal action that emerges from pitches seating on the wheels.

The closed circuit of data/geometry.toml (78 pitches around front roadwheel, idler, two support
rollers, sprocket, rear roadwheel; lower run on the ground) is driven by the sprocket at the
track speed V (relative to the hull).  Nothing of the continuum's kinematic polygonal input
(eqs (19)-(23), (A11)) is prescribed: pins are rigidly spaced, seat on the pitch circles where
they meet them (:mod:`multibody.engagement`), and the chordal rise/fall of every span follows
from that polygon geometry.  Pitch passing is at Omega = 2 pi V / L (L the running pin spacing).

Model
-----
* Chain: :func:`multibody.chain.add_chain`, closed, N = 78 rigid pitches of L_b = 0.197 m
  (data/track.toml), bushings k = EA / L_b (data/bushing.toml, radial damping tau k).
* Wheels: rigid ``RigidBody2D`` with Table-3 inertias (roadwheels: data/running.toml), centres
  held by ``CoordinateConstraint`` s (locked axles; the front and rear roadwheel centres follow
  prescribed roadarm angles alpha(t) for the bump course), idler, rollers and roadwheels **free to
  rotate**; the **sprocket angle is the only prescribed speed** (smooth ramp to
  omega = V phi_s / L, phi_s = 2 asin(L / 2 R_s) its pitch angle).  Middle roadwheels are not
  modelled: they are tangent to the ground-held lower run and carry the hull load, which this
  hull-frame track model does not include.
* Engagement (``engagement``, data/running.toml): ``"contact"`` (the default) = physical contact in
  exudyn's C++, below ("Physical contact"); ``"seats"`` (the former default, kept as the alternative
  engagement build of the contact sensitivity study) = seat springs (2 k) that engage on contact and
  release when the chain lifts the pin off (unilateral), switched once per step in a
  ``preStepUserFunction``; ground: frictionless vertical support of the lower-run pins (see
  :mod:`multibody.engagement`).  The static state is always found with the seat springs first (then
  the contact statics).  With prescribed
  roadarm angles the ground line under the lower run moves with the roadwheels relative to the
  hull (linear between the rear and front roadwheel-centre heights): the hull-frame picture of
  the lower run lying on the terrain under the wheels, so a rebounding roadwheel does not press
  the chain into a hull-fixed ground.
* Pretension: the initial polygon is the taut chain (uniform chord L_b (1 + P0/EA)) around the
  belt path, closed by sliding the idler (tensioner); statics with gravity and the secant
  iteration of the idler position (:mod:`multibody.tensioner`, shared with the closed circuit) set
  the length-weighted mean free-span tension to P0, then the
  idler is locked.  In the running state an integral tensioner re-adjusts the idler during the
  first seconds (``tensioner_lock_time_s``) so that the *running* mean free-span tension is P0,
  then locks it (the recalibration the issue asks for).
* Damping in the time simulation: bushing and seat dashpots c = tau k (physical, high
  frequency) plus a Rayleigh-alpha (mass-proportional) damping of the **transverse** motion of
  free-span pitches: each pin in span i gets a dashpot c_i = 2 zeta omega_i m_pitch along the span
  normal (a distance damper to a far ground point, so it never drags the chain along its path),
  with omega_i the lowest linearised transverse mode dominated by span i: that mode gets zeta =
  5 % (checked by the damped eigenvalues, :func:`damping_check`); higher modes of a span get
  zeta omega_i / omega.
* Integration: exudyn generalized-alpha, fixed step, spectral radius 0.8.

Physical contact (``engagement = "contact"``, the default)
----------------------------------------------------------
Instead of the seat springs, exudyn's C++ contact carries the engagement
(:func:`_add_physical_contacts`, :mod:`multibody.contact`): every pin is a circle
(``pin_contact_radius_m``) with one ``ObjectContactSphereSphere`` per partner: the rims (R - r_p) of
idler and roadwheels and the sprocket gap bottom, the ``sprocket_teeth`` tooth circles between the pin
seats (the drive passes through the tooth normal forces), and a ground circle of
``ground_sphere_radius_m`` whose top is the lower run's pin-centre line and which turns at V / R_g
(it turns with the track travel and the ground tilt; centre and slope from the end-of-step
roadwheel centres, no lag); each pitch's link is an ``ObjectContactCurveCircles`` segment on the rollers.
Normal force k (-g) - d dg/dt, regularised Coulomb friction (``friction_regularisation_m_s``: see
data/running.toml for why it is large).  A broad phase in the pre-step (every ``contact_broad_phase_steps``-th step,
:class:`multibody.contact.CandidatePairs`) keeps active only pairs within
``contact_activation_band_m`` (exudyn differentiates every active contact numerically); it decides
no contact (``late`` counts activations of already-touching pairs and stays 0).  Statics: the seat
statics, then the contacts on and the statics again with the contacts (wheels locked, a tangential
holder at one sprocket pin during the statics only, the tensioner to P0), so the static tension and
sag are the contact equilibrium's.  The Python pre-step keeps the drive, the ground pose, the broad
phase, the region dampers (every 8th step), the running tensioner and the sampling.  Lower run
(``ground_contact``): ``"held"`` (default) = frictionless ground circle plus the seat model's co-moving
longitudinal dashpots on the lower-run pins (flat and bump course); ``"friction"`` = Coulomb friction
against the turning ground circle, flat ground only.  The roller links are frictionless (exudyn's
curve contact gives its circles no friction torque).  Measured in benchmarks/README.md (running
track, contact section).

Measurements
------------
Mid-span transverse displacement of each span at a point **fixed in space** (the midpoint of
the static span chord; the chain moves through it): the crossing of the chain (pins joined by
straight pitches) with the line through the station along the span normal, minus its static
value.  Tension: bushing force of the pitch crossing the station.  Steady amplitude: the
first-harmonic (Omega) amplitude by least squares over a whole number of pitch periods, plus the
half peak-to-peak.

Convergence study (``python -m comparisons.studies.running --convergence``)
----------------------------------------------------------------------------
Steady amplitudes at 1.6 and 5 mph with dt = 1e-3, 5e-4, 2.5e-4 (and 1.25e-4 at 5 mph) s: the
measured table is in benchmarks/README.md.  With the 6 s steady window, halving 5e-4 s changes
every span's amplitude by <= 1.5 % of the largest (criterion 2 %); a 2 s window left a 2-4 %
scatter without a trend in the step (transient beat in the fit window), hence ``window_min_s`` = 6 s.
The studies (speed sweep, convergence, phase spread, bump ensembles) live in
:mod:`comparisons.studies.running`; this module is the model only.

Public API
----------
``load_running_parameters() -> RunningParameters``;
``build_running_track(circuit=None, params=None, *, bending_stiffness_nm_per_rad=None) -> RunningTrack``
(``circuit``: the :class:`~continuum.shared.params.CircuitParameters` the continuum takes; P0 from it);
``simulate(track, speed_m_s, duration_s, *, roadarm_front=None, roadarm_rear=None, progress=False,
ramp_time_s=None, tensioner_lock_time_s=None) -> RunningResult``;
``steady_amplitudes(result, start_s) -> dict``; ``run_speed_case(case: dict) -> dict``;
``prescribed_roadarm(time_s, alpha_rad, rate_rad_s, start_s, time_step_s) -> callable``;
``pitch_passing_hz(track, speed_m_s)``.
Units: SI (m, s, N, rad); speeds in m/s unless named ``_mph``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from continuum.shared.errors import TrackvibError, check_choice, check_int, check_nonnegative, check_positive, check_range
from continuum.shared.layout import LAYOUT
from continuum.shared.params import MPH, CircuitParameters, load_circuit, load_track
from continuum.shared.tables import table

from . import tensioner as tn
from .chain import Bushing, add_chain, bushing_from_track
from .chain import hidden as _hidden
from .engagement import TWO_PI, SeatState, belt_path, link_contacts, polygon_pins, update_seats
from .linear import linear_modes, linearized_system, quiet_exudyn, quiet_settings, solve_statics
from .wheels import add_wheel, ground_coordinate_markers

_FILE = "running.toml"
#: engagement models (RunningParameters.engagement)
ENGAGEMENTS = ("seats", "contact")
#: lower run of engagement = "contact" (RunningParameters.ground_contact)
GROUND_CONTACTS = ("held", "friction")
#: free spans 1..n (data/layout.toml)
SPANS = LAYOUT.spans
#: loop wheels (data/layout.toml order = data/geometry.toml order); line i of the belt runs from
#: wheel i to wheel i+1
WHEELS = LAYOUT.loop_wheels
IDLER, SPROCKET = LAYOUT.wheel_index(LAYOUT.idler), LAYOUT.wheel_index(LAYOUT.sprocket)
FRONT_RW, REAR_RW = LAYOUT.wheel_index(LAYOUT.roadwheels[0]), LAYOUT.wheel_index(LAYOUT.roadwheels[1])
ROLLERS = LAYOUT.roller_indices
#: the belt line from the rear to the front roadwheel (after the free spans)
LOWER_RUN_LINE = LAYOUT.n_spans

# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class RunningParameters:
    """Parameters of data/running.toml (SI units; meanings and sources in that file)."""

    roadwheel_inertia_kg_m2: float
    wheel_translational_mass_kg: float
    seat_stiffness_factor: float
    seat_damping_time_constant_s: float
    release_force_n: float
    ground_release_force_n: float
    rearm_distance_m: float
    ground_longitudinal_damping_n_s_per_m: float
    engagement_margin_pitch_angles: float
    tensioner_direction: tuple
    tensioner_travel_m: float
    tension_relative_tolerance: float
    tensioner_max_iterations: int
    span_tension_spread: float
    running_tensioner_time_constant_s: float
    damping_ratio: float
    damper_lever_m: float
    time_step_s: float
    max_advance_per_step_m: float
    spectral_radius: float
    ramp_time_s: float
    tensioner_lock_time_s: float
    settle_time_s: float
    window_min_s: float
    sample_rate_hz: float
    pin_path_band_m: float
    engagement: str = "contact"
    pin_contact_radius_m: float = 0.005
    rim_contact_stiffness_n_per_m: float = 2.0e6
    rim_contact_damping_n_s_per_m: float = 4.0e3
    tooth_contact_stiffness_n_per_m: float = 2.0e7
    tooth_contact_damping_n_s_per_m: float = 2.0e3
    friction_coefficient: float = 0.5
    friction_regularisation_m_s: float = 2.0
    sprocket_teeth: int = 11
    tooth_radius_m: float = 0.07
    tooth_friction_coefficient: float = 0.0
    roller_friction_coefficient: float = 0.0
    ground_sphere_radius_m: float = 1.0e5
    contact_activation_band_m: float = 0.05
    ground_contact: str = "held"
    rim_reference_stiffness_n_per_m: float = 2.0e6
    contact_broad_phase_steps: int = 2
    newton_contractivity: float = 0.1
    newton_relative_tolerance: float = 1e-4
    ground_contact_damping_n_s_per_m: float = 4.0e3
    discontinuous_tolerance_n: float = 100.0
    seat_newton_relative_tolerance: float = 1e-6

    def __post_init__(self):
        for name in ("roadwheel_inertia_kg_m2", "wheel_translational_mass_kg", "seat_stiffness_factor",
                     "ground_longitudinal_damping_n_s_per_m",
                     "tensioner_travel_m", "tension_relative_tolerance", "span_tension_spread",
                     "running_tensioner_time_constant_s",
                     "damper_lever_m", "time_step_s", "max_advance_per_step_m", "ramp_time_s", "settle_time_s", "window_min_s",
                     "sample_rate_hz", "pin_path_band_m"):
            check_positive(name, getattr(self, name))
        for name in ("seat_damping_time_constant_s", "release_force_n", "ground_release_force_n",
                     "rearm_distance_m", "engagement_margin_pitch_angles",
                     "tensioner_lock_time_s"):
            check_nonnegative(name, getattr(self, name))
        check_int("tensioner_max_iterations", self.tensioner_max_iterations, 1)
        check_choice("engagement", self.engagement, ENGAGEMENTS)
        check_choice("ground_contact", self.ground_contact, GROUND_CONTACTS)
        for name in ("pin_contact_radius_m", "rim_contact_stiffness_n_per_m", "tooth_contact_stiffness_n_per_m",
                     "friction_regularisation_m_s", "tooth_radius_m", "ground_sphere_radius_m",
                     "contact_activation_band_m", "rim_reference_stiffness_n_per_m", "discontinuous_tolerance_n"):
            check_positive(name, getattr(self, name))
        for name in ("rim_contact_damping_n_s_per_m", "tooth_contact_damping_n_s_per_m",
                     "ground_contact_damping_n_s_per_m", "friction_coefficient",
                     "tooth_friction_coefficient", "roller_friction_coefficient"):
            check_nonnegative(name, getattr(self, name))
        check_int("sprocket_teeth", self.sprocket_teeth, 3)
        check_int("contact_broad_phase_steps", self.contact_broad_phase_steps, 1)
        check_range("newton_contractivity", self.newton_contractivity, 0.0, 1.0)
        check_range("newton_relative_tolerance", self.newton_relative_tolerance, 0.0, 1.0, low_open=True)
        check_range("seat_newton_relative_tolerance", self.seat_newton_relative_tolerance, 0.0, 1.0, low_open=True)
        check_range("damping_ratio", self.damping_ratio, 0.0, 0.5)
        check_range("spectral_radius", self.spectral_radius, 0.0, 1.0)
        d = np.asarray(self.tensioner_direction, float)
        if d.shape != (2,) or not np.isclose(np.hypot(*d), 1.0):
            raise TrackvibError("running.toml: tensioner_direction must be a unit 2-vector")

    def replace(self, **kw) -> "RunningParameters":
        from dataclasses import replace
        return replace(self, **kw)

    @property
    def tensioner(self) -> tn.Tensioner:
        """The static tensioner settings (:mod:`multibody.tensioner`)."""
        return tn.Tensioner(direction=self.tensioner_direction, travel_m=self.tensioner_travel_m,
                            relative_tolerance=self.tension_relative_tolerance,
                            max_iterations=self.tensioner_max_iterations, span_tension_spread=self.span_tension_spread)


@lru_cache(maxsize=None)
def load_running_parameters() -> RunningParameters:
    """The defaults of ``data/running.toml``."""
    names = tuple(RunningParameters.__dataclass_fields__)
    tab = table(_FILE, "running").require(*names)
    values = {n: tab[n] for n in names}
    values["tensioner_direction"] = tuple(float(v) for v in values["tensioner_direction"])
    for n in ("sprocket_teeth", "contact_broad_phase_steps"):
        values[n] = int(values[n])
    return RunningParameters(**values)


# ----------------------------------------------------------------------------- the model
@dataclass
class RunningTrack:
    """A built running circuit (exudyn system in its static equilibrium + bookkeeping).

    Attributes (selection)
    ----------------------
    system_container, mbs : exudyn objects
    chain : multibody.chain.Chain
    path : engagement.BeltPath
        Static belt path with the final idler position.
    wheel_centres_m, wheel_radii_m : ndarray (6, 2), (6,)
    idler_offset_m : float
        Idler slide position of the static equilibrium (along ``tensioner_direction``).
    static_tension_n : ndarray (5,)
        Mean static bushing tension of the pitches of each free span, N.
    static_midspan_sag_m : ndarray (5,)
        Static sag at each span station (chord midpoint to chain, along the normal), m.
    span_fundamental_hz : ndarray (5,)
        Lowest linearised transverse mode dominated by each span (damping calibration), Hz.
    """

    system_container: object
    mbs: object
    params: RunningParameters
    chain: object
    path: object
    wheel_centres_m: np.ndarray
    wheel_radii_m: np.ndarray
    wheel_nodes: list
    wheel_bodies: list
    axle_constraints: list          # (cx, cy) per wheel
    sprocket_constraint: int
    static_locks: dict              # wheel -> rotation lock constraint (statics only)
    seat_markers: np.ndarray        # (6, n_pins) marker on wheel w for pin j
    seat_connectors: np.ndarray     # (6, n_pins)
    ground_connectors: np.ndarray   # (n_pins,)
    damper_markers: np.ndarray      # (n_pins,) ground marker of the pin's transverse damper
    damper_connectors: np.ndarray   # (n_pins,)
    state: SeatState
    anchors_local: np.ndarray       # (n_pins, 2) anchor of the seated pin in its wheel frame
    damper_span: np.ndarray         # (n_pins,) span (1..5) of the active damper, 0 none
    idler_offset_m: float
    stations_m: np.ndarray          # (5, 2)
    span_tangents: np.ndarray       # (5, 2)
    span_normals: np.ndarray        # (5, 2)
    span_lengths_m: np.ndarray
    static_station_offset_m: np.ndarray = None
    static_tension_n: np.ndarray = None
    static_midspan_sag_m: np.ndarray = None
    span_fundamental_hz: np.ndarray = None
    span_damper_n_s_per_m: np.ndarray = None
    sectors: np.ndarray = None
    ground_release_m: float = 0.0
    seat_release_m: float = 0.0
    tension_stiffness_n_per_m: float = 1.0
    idler_axle_offset_m: np.ndarray = None
    link_markers: np.ndarray = None      # (n_pitches, 2) contact point marker of pitch i on roller k
    long_markers: np.ndarray = None      # (n_pins,) ground marker of the pin's co-moving longitudinal damper
    long_connectors: np.ndarray = None   # (n_pins,)
    long_region: np.ndarray = None       # (n_pins,) 1..5 span, 6 lower run, 0 off
    longitudinal_fundamental_hz: float = None
    longitudinal_damper_n_s_per_m: float = 0.0
    transport_speed_m_s: float = 0.0
    link_connectors: np.ndarray = None   # (n_pitches, 2) distance spring roller k -> pitch i
    link_active: np.ndarray = None       # (n_pitches, 2) 1 = in contact
    roadarm: dict = field(default_factory=dict)
    contact: dict = None                 # engagement = "contact": exudyn contact objects (_add_physical_contacts)
    circuit: CircuitParameters = None    # the case (P0, track, wheel inertias) the track was built from
    _idx: dict = field(default_factory=dict)
    _running_pitch: float = None

    @property
    def n_pins(self) -> int:
        return self.chain.n_pitches

    @property
    def running_pitch_m(self) -> float:
        """Mean static pin spacing (the stretched pitch), m (fixed at the static equilibrium)."""
        if self._running_pitch is None:
            pins = self.pin_positions(np.asarray(self.mbs.systemData.GetODE2Coordinates(
                __import__("exudyn").ConfigurationType.Initial)))
            self._running_pitch = float(np.mean(np.hypot(*(np.roll(pins, -1, 0) - pins).T)))
        return self._running_pitch

    # -- fast state access (after Assemble)
    def indices(self):
        if not self._idx:
            mbs = self.mbs
            ch = self.chain.ode2_indices(mbs)
            wl = np.array([mbs.systemData.GetObjectLTGODE2(b) for b in self.wheel_bodies], dtype=int)
            self._idx.update(chain=ch, wheel=wl)
        return self._idx

    def pin_positions(self, q=None):
        """Pin points (left end of pitch j = the seated marker), m, (n, 2)."""
        if q is None:
            q = np.asarray(self.mbs.systemData.GetODE2Coordinates())
        return _pin_points(self, q)


def _pin_points(track, q, v=None):
    """Pin points (left end of every pitch), m, (n, 2); with the ODE2 velocities ``v`` also the pin
    velocities, m/s, (n, 2)."""
    if v is None:
        return _pitch_ends(track, q, right=False)
    pins, vel = _pitch_ends(track, q, v, right=False)
    return pins, vel


def _pitch_ends(track, q, v=None, right=True):
    """Left and right end points of every pitch, m, (n, 2) each, from the ODE2 coordinates ``q``.

    With the ODE2 velocities ``v`` (m/s, rad/s) the velocities of the left ends (the pins, m/s, (n, 2))
    follow the end points; ``right = False`` leaves the right ends out.  Element by element the same
    floating-point operations as ``pose[:, :2] -/+ half * (cos, sin)`` and
    ``v[:, :2] - half * omega * (-sin, cos)`` (x - (-y) is x + y exactly).
    """
    idx = track.indices()["chain"]
    pose = track.chain.reference_poses + q[idx]
    half = 0.5 * track.chain.pitch_length_m
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    hc, hs = half * c, half * s
    x, y = pose[:, 0], pose[:, 1]
    left = np.empty((len(pose), 2))
    np.subtract(x, hc, out=left[:, 0])
    np.subtract(y, hs, out=left[:, 1])
    out = [left]
    if right:
        ends = np.empty((len(pose), 2))
        np.add(x, hc, out=ends[:, 0])
        np.add(y, hs, out=ends[:, 1])
        out.append(ends)
    if v is not None:
        vv = v[idx]
        h_omega = half * vv[:, 2]
        vel = np.empty((len(pose), 2))
        np.add(vv[:, 0], h_omega * s, out=vel[:, 0])          # v_x - h_omega * (-sin), exactly
        np.subtract(vv[:, 1], h_omega * c, out=vel[:, 1])
        out.append(vel)
    return out[0] if len(out) == 1 else tuple(out)


def bushing_tensions(track, q, ends=None) -> np.ndarray:
    """Spring force magnitude (N) of the bushing at every pin j (pitch j-1 -> pitch j); ``ends``:
    the (left, right) pitch ends of ``q`` (:func:`_pitch_ends`, m) when already computed."""
    left, right = _pitch_ends(track, q) if ends is None else ends
    gap = left - np.concatenate((right[-1:], right[:-1]))     # right end of pitch j - 1 (np.roll by 1)
    return track.chain.bushing.radial_stiffness_n_per_m * np.hypot(gap[:, 0], gap[:, 1])


def _rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def _wheel_inertias(circuit: CircuitParameters, params: RunningParameters) -> list:
    """Inertias (kg m^2) of the loop wheels in loop order: roadwheels from ``params``, the circuit's
    wheels (idler, rollers, sprocket) from ``circuit.wheels``."""
    upper = dict(zip(LAYOUT.upper_wheels, circuit.wheel_inertias_kg_m2))
    return [upper.get(name, params.roadwheel_inertia_kg_m2) for name in WHEELS]


def build_running_track(circuit: CircuitParameters | None = None, params: RunningParameters | None = None, *,
                        bending_stiffness_nm_per_rad: float | None = None) -> RunningTrack:
    """Build the running circuit, tension it to P0 statically and lock the idler.

    Parameters
    ----------
    circuit : CircuitParameters, optional
        The case, as the continuum takes it (default :func:`continuum.shared.params.load_circuit`):
        P0 = ``circuit.static_tension_n``, EA, rho, pitch and g from ``circuit.track``, the
        idler / roller / sprocket inertias from ``circuit.wheels``.
    params : RunningParameters, optional
        Running-track choices, default :func:`load_running_parameters`.
    bending_stiffness_nm_per_rad : float, optional
        Bushing bending stiffness k_t (default data/bushing.toml).

    Returns
    -------
    RunningTrack
        Assembled, in static equilibrium (Current = Initial), damping calibrated.

    Raises
    ------
    TrackvibError
        If the polygon cannot close within the tensioner travel, statics fail, or the tension
        cannot reach the target.
    """
    import exudyn as exu
    from continuum.shared.geometry import load_geometry

    c = load_circuit() if circuit is None else circuit
    p = load_running_parameters() if params is None else params
    geo = load_geometry()
    track = c.track
    p0 = check_positive("static_tension_n (P0)", c.static_tension_n, "N")
    n = geo.pitch_count_int
    pitch = track.pitch_length_m
    centres0 = np.array(geo.wheel_centres_m, float)
    radii = np.array(geo.wheel_radii_m, float)
    tdir = np.array(p.tensioner_direction)
    chord = pitch * (1.0 + p0 / track.ea_n)

    def closure(offset):
        c = centres0.copy()
        c[IDLER] += offset * tdir
        path = belt_path(c, radii)
        _, s = polygon_pins(path, chord, n)
        return s[-1] - path.length_m

    import scipy.optimize
    lo, hi = -p.tensioner_travel_m, p.tensioner_travel_m
    try:
        offset = scipy.optimize.brentq(closure, lo, hi, xtol=1e-12)
    except ValueError:
        raise TrackvibError(f"running track: the {n}-pitch polygon cannot close with the idler within "
                            f"+-{p.tensioner_travel_m} m of its geometric position (tensioner_travel_m)") from None
    centres = centres0.copy()
    centres[IDLER] += offset * tdir
    path = belt_path(centres, radii)
    pins, s_pins = polygon_pins(path, chord, n)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    kt = bending_stiffness_nm_per_rad
    bushing = bushing_from_track(track, pitch, kt)
    if bushing.bending_stiffness_nm_per_rad == 0.0:
        bushing = Bushing(bushing.radial_stiffness_n_per_m, bushing.radial_damping_n_s_per_m, 0.0, 0.0)
    chain = add_chain(mbs, pins, track, bushing, closed=True, pitch_length_m=pitch)
    track_rw = _add_wheels(mbs, p, centres, _wheel_inertias(c, p))
    tr = _add_contacts(mbs, p, chain, track_rw, path, pins, s_pins, radii, centres, geo)
    if p.engagement == "contact":
        tr.contact = _add_physical_contacts(mbs, p, chain, track_rw, pins, radii, centres, tr.state, p0)
    tr.system_container = SC
    tr.circuit = c
    tr.idler_offset_m = float(offset)
    mbs.Assemble()
    _static_tensioner(tr, p0, track.ea_n)
    _calibrate_damping(tr)
    if p.engagement == "contact":
        _activate_physical_contacts(tr)
    return tr


def _add_physical_contacts(mbs, p, chain, wh, pins, radii, centres, state, tension_n) -> dict:
    """The physical contacts of ``engagement = "contact"`` (inactive until
    :func:`_activate_physical_contacts`), one ``ObjectContactSphereSphere`` per (pin, partner) pair
    (:mod:`multibody.contact`; a pin is a circle of ``pin_contact_radius_m`` at its pin point):

    * the rims (radius R - r_p + delta_R) of the idler and both roadwheels, ``rim_contact_*``,
      friction ``friction_coefficient``; delta_R = F_pin (1 / k - 1 / k_ref) (:func:`rim_raise_m`)
      is 0 at the reference stiffness ``rim_reference_stiffness_n_per_m`` and keeps the loaded
      wrap where the reference stiffness puts it at another stiffness k (contact sensitivity);
    * the sprocket: its gap bottom (radius R_s - r_p) and ``sprocket_teeth`` teeth (circles of
      ``tooth_radius_m`` on the pitch circle midway between the pin seats, the seats centred on the
      static pins of the wrap), ``tooth_contact_*``, friction ``tooth_friction_coefficient``;
    * the ground: a circle of ``ground_sphere_radius_m`` whose top is the pin-centre line y = 0
      minus r_p, on a body whose centre and rotation are prescribed per step (it turns at V / R_g,
      so its surface moves rearward at the track speed), ``rim_contact_*``, friction only with
      ``ground_contact = "friction"``;
    * the support rollers: each pitch's link segment (inner side) against both rollers
      (``ObjectContactCurveCircles``, one segment per pitch, so one circle at a time), ``rim_contact_*``,
      ``roller_friction_coefficient`` (0: exudyn's curve contact applies no friction torque to its
      circles, so friction would make the rollers skids).
    """
    import exudyn as exu
    import exudyn.itemInterface as ei
    from . import contact as ct
    n = chain.n_pitches
    half = 0.5 * chain.pitch_length_m
    rp = p.pin_contact_radius_m
    mu, vreg = p.friction_coefficient, p.friction_regularisation_m_s
    pin_m = [mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=chain.bodies[j], localPosition=[-half, 0.0, 0.0]))
             for j in range(n)]

    def centre_marker(body, local=(0.0, 0.0)):
        return mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=body, localPosition=[float(local[0]), float(local[1]), 0.0]))

    pairs = dict(objects=[], pins=[], partners=[], local=[], radii=[], k=[], d=[])

    def pin_contacts(marker, radius, k, d, friction, partner, local=(0.0, 0.0)):
        objs = [ct.add_sphere_contact(mbs, marker, pin_m[j], radius, rp, k, d, friction, vreg, active=False)
                for j in range(n)]
        pairs["objects"] += objs
        pairs["pins"] += list(range(n))
        pairs["partners"] += [partner] * n
        pairs["local"] += [list(local)] * n
        pairs["radii"] += [radius + rp] * n
        pairs["k"] += [k] * n
        pairs["d"] += [d] * n
        return objs

    objects = {}
    for w in (FRONT_RW, IDLER, REAR_RW):
        raise_m = rim_raise_m(p, tension_n, chain.pitch_length_m, float(radii[w]))
        objects[w] = pin_contacts(centre_marker(wh["bodies"][w]), radii[w] - rp + raise_m,
                                  p.rim_contact_stiffness_n_per_m, p.rim_contact_damping_n_s_per_m, mu, w)
    ks, ds, mus = p.tooth_contact_stiffness_n_per_m, p.tooth_contact_damping_n_s_per_m, p.tooth_friction_coefficient
    rs = float(radii[SPROCKET])
    ct.tooth_clearance_m(rs, p.sprocket_teeth, rp, p.tooth_radius_m)
    phase = ct.seat_phase_rad(pins, centres[SPROCKET], rs, p.sprocket_teeth)
    objects[SPROCKET] = pin_contacts(centre_marker(wh["bodies"][SPROCKET]), rs - rp, ks, ds, mus, SPROCKET)
    teeth = []
    for a in ct.tooth_angles_rad(phase, p.sprocket_teeth):
        local = (rs * math.cos(a), rs * math.sin(a))
        teeth += pin_contacts(centre_marker(wh["bodies"][SPROCKET], local), p.tooth_radius_m, ks, ds, mus, SPROCKET,
                              local)
    # rollers: link segment of each pitch against both rollers (contactModel 0: force per unit
    # segment length, so k_c = k / L_b)
    roller_m = [centre_marker(wh["bodies"][w]) for w in ROLLERS]
    link_seg = np.array([[half, 0.0, -half, 0.0]])     # rollers lie on the left (inside) of the pitch
    ell = 2.0 * half
    links = []
    for i in range(n):
        ml = centre_marker(chain.bodies[i])
        gd = mbs.AddNode(ei.NodeGenericData(initialCoordinates=[-1.0, 0.0, 0.0], numberOfDataCoordinates=3))
        links.append(mbs.AddObject(ei.ObjectContactCurveCircles(
            markerNumbers=[ml] + roller_m, nodeNumber=gd, circlesRadii=[float(radii[w]) for w in ROLLERS],
            segmentsData=exu.MatrixContainer(link_seg), contactStiffness=p.rim_contact_stiffness_n_per_m / ell,
            contactDamping=p.rim_contact_damping_n_s_per_m / ell, dynamicFriction=p.roller_friction_coefficient,
            frictionProportionalZone=vreg, activeConnector=False,
            visualization={"show": False, "color": [-1.0, -1.0, -1.0, -1.0]})))
    # ground: a large circle on a body held by coordinate constraints (offsets prescribed per step)
    gm = ground_coordinate_markers(mbs)
    rg = p.ground_sphere_radius_m
    c0 = ct.ground_sphere_centre([0.5 * (centres[REAR_RW, 0] + centres[FRONT_RW, 0]), 0.0], 0.0, rp, rg)
    gnode = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[float(c0[0]), float(c0[1]), 0.0],
                                           visualization=_hidden()))
    gbody = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=gnode, mass=1.0, inertia=1.0,
                                               visualization={"show": False, "graphicsDataUserFunction": 0,
                                                              "graphicsData": []}))
    gcons = []
    for cc in range(3):
        mk = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=gnode, coordinate=cc))
        gcons.append(mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[gm[cc], mk], offset=0.0,
                                                                visualization=_hidden())))
    ground = pin_contacts(centre_marker(gbody), rg, p.rim_contact_stiffness_n_per_m,
                          p.ground_contact_damping_n_s_per_m, mu if p.ground_contact == "friction" else 0.0, -1)
    # statics hold: frictionless at rest, the chain could slide around the loop inside the tooth
    # clearance (singular statics); a tangential distance spring (lever ``damper_lever_m``) from the
    # sprocket to its middle static pin holds it there during the contact statics only
    on_s = np.nonzero(state.wheel == SPROCKET)[0]
    j_h = int(on_s[len(on_s) // 2])
    rel = pins[j_h] - centres[SPROCKET]
    tang = np.array([-rel[1], rel[0]]) / math.hypot(*rel)
    mh = centre_marker(wh["bodies"][SPROCKET], rel + p.damper_lever_m * tang)
    mp = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=chain.bodies[j_h], localPosition=[-half, 0.0, 0.0]))
    holder = mbs.AddObject(ei.ObjectConnectorSpringDamper(
        markerNumbers=[mh, mp], referenceLength=p.damper_lever_m, stiffness=chain.bushing.radial_stiffness_n_per_m,
        damping=0.0, activeConnector=False, visualization=_hidden()))
    return dict(objects=objects, teeth=teeth, links=links, ground=ground, ground_constraints=gcons,
                ground_centre=c0, ground_body=gbody, seat_phase_rad=phase, pin_markers=pin_m, static_holder=holder,
                candidates=ct.CandidatePairs(pairs["objects"], pairs["pins"], pairs["partners"], pairs["local"],
                                             pairs["radii"], p.contact_activation_band_m, pairs["k"], pairs["d"]),
                links_active=np.ones(n, dtype=bool))


def rim_raise_m(params: RunningParameters, tension_n: float, pitch_m: float, radius_m: float) -> float:
    """Raise of a rim contact circle above R - r_p, m: F_pin (1 / k - 1 / k_ref).

    A pin wrapped on a rim of radius R at tension T presses on it with F_pin = T L / R (the chord
    turn 2 T sin(L / 2R)); at the rim stiffness k it sinks F_pin / k.  The rim circle is placed so
    that it sinks as far as at the reference stiffness k_ref (``rim_reference_stiffness_n_per_m``):
    0 at k = k_ref, and at stiffness x0.3 / x3 of the sensitivity study the loaded wrap, the belt
    length and with them the static geometry stay those of the reference (without it, x0.3 sinks
    the idler wrap ~7 cm and the static tensioner would have to move the idler +0.22 m: the study
    would measure a geometry change, not the contact stiffness).

    Parameters
    ----------
    params : RunningParameters
    tension_n : float
        Static track tension T (P0), N.
    pitch_m, radius_m : float
        Pitch length L and wheel pitch radius R, m.
    """
    f_pin = 2.0 * tension_n * math.sin(0.5 * pitch_m / radius_m)
    return f_pin * (1.0 / params.rim_contact_stiffness_n_per_m - 1.0 / params.rim_reference_stiffness_n_per_m)


def _contact_gaps_to_data(mbs, cont):
    """:func:`multibody.contact.gaps_to_data` for every sphere contact (not the roller links)."""
    from .contact import gaps_to_data
    links = set(cont["links"])
    gaps_to_data(mbs, [o for o in _contact_objects(cont) if o not in links])


def _contact_candidates(tr, q, pins):
    """Broad phase (:class:`multibody.contact.CandidatePairs`): keep active only the sphere contacts
    within ``contact_activation_band_m`` and the roller-link contacts of pitches within it of a roller."""
    cont = tr.contact
    idx_w = tr.indices()["wheel"]
    centres = tr.wheel_centres_m + q[idx_w[:, :2]]
    ig = tr.mbs.systemData.GetObjectLTGODE2(cont["ground_body"])
    cg = cont["ground_centre"] + q[list(ig[:2])]
    cand = cont["candidates"]
    cand.update(tr.mbs, cand.gaps(pins, centres, q[idx_w[:, 2]], cg))
    mid = 0.5 * (pins + np.roll(pins, -1, axis=0))
    band = cand.band_m + 0.5 * tr.chain.pitch_length_m
    d = np.hypot(*(mid[:, None, :] - centres[None, list(ROLLERS), :]).transpose(2, 0, 1))
    want = np.any(d < tr.wheel_radii_m[list(ROLLERS)][None, :] + band, axis=1)
    for i in np.nonzero(want != cont["links_active"])[0]:
        tr.mbs.SetObjectParameter(int(cont["links"][i]), "activeConnector", bool(want[i]))
    cont["links_active"] = want


def _contact_objects(cont) -> list:
    """Every contact object of ``engagement = "contact"``."""
    out = [o for objs in cont["objects"].values() for o in objs]
    return out + cont["teeth"] + cont["links"] + cont["ground"]


def _activate_physical_contacts(tr):
    """Switch from the static seat springs to the physical contacts (after the seat statics and the
    damping calibration): seat, ground and roller-link springs off, contacts on, then the statics
    again with the contacts (free wheels locked: friction carries no force at rest, the sprocket
    teeth hold the chain along its path) and the static tensioner to P0, so that the running track
    starts from the contact equilibrium (its static tension and sag are those of the contacts)."""
    mbs = tr.mbs
    for con in np.concatenate([tr.seat_connectors[tr.seat_connectors >= 0].ravel(), tr.ground_connectors,
                               tr.link_connectors.ravel()]):
        mbs.SetObjectParameter(int(con), "activeConnector", False)
    for obj in _contact_objects(tr.contact):
        mbs.SetObjectParameter(int(obj), "activeConnector", True)
    tr.link_active[...] = 0
    q = np.asarray(mbs.systemData.GetODE2Coordinates())
    _contact_regions(tr, q, tr.pin_positions(q))
    _contact_gaps_to_data(mbs, tr.contact)
    holder = tr.contact["static_holder"]
    mbs.SetObjectParameter(holder, "activeConnector", True)
    tr.idler_offset_m -= float(tr.idler_axle_offset_m @ np.asarray(tr.params.tensioner_direction))
    _static_tensioner(tr, tr.circuit.static_tension_n, tr.circuit.track.ea_n, lock_all=True)
    mbs.SetObjectParameter(holder, "activeConnector", False)
    _contact_gaps_to_data(mbs, tr.contact)
    q = np.asarray(mbs.systemData.GetODE2Coordinates())
    pins = tr.pin_positions(q)
    _contact_regions(tr, q, pins)
    _contact_candidates(tr, q, pins)
    _update_dampers(tr, pins, force=True)


def _add_wheels(mbs, p, centres, inertias):
    """Loop wheels on held axles (one ground node): the sprocket's rotation held (it is driven),
    the others' lockable (statics locks wheels that carry no pin)."""
    gm = ground_coordinate_markers(mbs)
    nodes, bodies, axles, locks = [], [], [], {}
    sprocket = None
    for w, (c, inertia) in enumerate(zip(centres, inertias)):
        wheel = add_wheel(mbs, c, inertia, p.wheel_translational_mass_kg,
                          rotation="held" if w == SPROCKET else "lockable", ground_markers=gm)
        nodes.append(wheel.node)
        bodies.append(wheel.body)
        axles.append(wheel.axle)
        if w == SPROCKET:
            sprocket = wheel.rotation
        else:
            locks[w] = wheel.rotation
    return dict(nodes=nodes, bodies=bodies, axles=axles, sprocket=sprocket, locks=locks)


def _add_contacts(mbs, p, chain, wh, path, pins, s_pins, radii, centres, geo):
    import exudyn.itemInterface as ei
    n = chain.n_pitches
    kb = chain.bushing.radial_stiffness_n_per_m
    ks = p.seat_stiffness_factor * kb
    cs = p.seat_damping_time_constant_s * ks
    n_w = len(WHEELS)
    seat_m = np.zeros((n_w, n), dtype=int)
    seat_c = np.zeros((n_w, n), dtype=int)
    state = SeatState(wheel=-np.ones(n, dtype=int), ground=np.zeros(n, dtype=bool))
    anchors = np.zeros((n, 2))
    # initial seats: pins on the arcs of the static polygon
    tol = 1e-9
    for j in range(n):
        kind, idx = path.piece_of(s_pins[j] + tol)
        kind_b, idx_b = path.piece_of(s_pins[j] - tol)
        if kind == "arc":
            state.wheel[j] = idx
        elif kind_b == "arc":
            state.wheel[j] = idx_b
        elif kind == "line" and idx == LOWER_RUN_LINE:
            state.ground[j] = True
    seat_m[...] = -1
    seat_c[...] = -1
    for w in range(n_w):
        if w in ROLLERS:
            continue
        for j in range(n):
            local = pins[j] - centres[w] if state.wheel[j] == w else np.zeros(2)
            seat_m[w, j] = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=wh["bodies"][w],
                                                               localPosition=[float(local[0]), float(local[1]), 0.0]))
            seat_c[w, j] = mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[int(seat_m[w, j]), chain.pin_marker(j)], stiffness=[ks, ks, 0.0],
                damping=[cs, cs, 0.0], activeConnector=bool(state.wheel[j] == w), visualization=_hidden()))
            if state.wheel[j] == w:
                anchors[j] = local
    # support rollers: frictionless link contact (distance springs roller centre -> closest point)
    left = np.array(pins)
    right = np.roll(left, -1, axis=0)
    link_m = -np.ones((n, len(ROLLERS)), dtype=int)
    link_c = -np.ones((n, len(ROLLERS)), dtype=int)
    link_on = np.zeros((n, len(ROLLERS)), dtype=int)
    _, _, local_x = link_contacts(link_on, left, right, centres[list(ROLLERS)], radii[list(ROLLERS)], 0.0)
    for k, w in enumerate(ROLLERS):
        mc = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=wh["bodies"][w], localPosition=[0.0, 0.0, 0.0]))
        for i in range(n):
            seg = right[i] - left[i]
            uu = np.clip((centres[w] - left[i]) @ seg / (seg @ seg), 0.0, 1.0)
            dist = np.hypot(*(left[i] + uu * seg - centres[w]))
            on = dist < radii[w] + 1e-6
            link_on[i, k] = int(on)
            link_m[i, k] = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=chain.bodies[i],
                                                               localPosition=[float(local_x[i, k]), 0.0, 0.0]))
            link_c[i, k] = mbs.AddObject(ei.ObjectConnectorSpringDamper(
                markerNumbers=[mc, int(link_m[i, k])], referenceLength=float(radii[w]), stiffness=ks, damping=cs,
                activeConnector=bool(on), visualization=_hidden()))
    gnd = mbs.AddObject(ei.ObjectGround(referencePosition=[0.0, 0.0, 0.0],
                                        visualization={"show": False, "graphicsDataUserFunction": 0,
                                                       "graphicsData": []}))
    g0 = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=gnd, localPosition=[0.0, 0.0, 0.0]))
    ground_c = np.array([mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[g0, chain.pin_marker(j)], stiffness=[0.0, ks, 0.0], damping=[0.0, cs, 0.0],
        activeConnector=bool(state.ground[j]), visualization=_hidden())) for j in range(n)])
    # stations, spans (the first lines of the belt)
    stations, tangents, normals, lengths = [], [], [], []
    for i in range(len(SPANS)):
        a, b = path.lines[i]
        t = (b - a) / np.hypot(*(b - a))
        nrm = np.array([-t[1], t[0]])
        if nrm[1] < 0:
            nrm = -nrm
        stations.append(0.5 * (a + b))
        tangents.append(t)
        normals.append(nrm)
        lengths.append(float(np.hypot(*(b - a))))
    stations, tangents, normals = np.array(stations), np.array(tangents), np.array(normals)
    dmark = np.zeros(n, dtype=int)
    dconn = np.zeros(n, dtype=int)
    for j in range(n):
        dmark[j] = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=gnd, localPosition=[0.0, 0.0, 0.0]))
        dconn[j] = mbs.AddObject(ei.ObjectConnectorSpringDamper(
            markerNumbers=[int(dmark[j]), chain.pin_marker(j)], referenceLength=p.damper_lever_m, stiffness=0.0,
            damping=0.0, activeConnector=False, visualization=_hidden()))
    lmark = np.zeros(n, dtype=int)
    lconn = np.zeros(n, dtype=int)
    for j in range(n):
        lmark[j] = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=gnd, localPosition=[0.0, 0.0, 0.0]))
        lconn[j] = mbs.AddObject(ei.ObjectConnectorSpringDamper(
            markerNumbers=[int(lmark[j]), chain.pin_marker(j)], referenceLength=p.damper_lever_m, stiffness=0.0,
            damping=0.0, activeConnector=False, visualization=_hidden()))
    # safety sectors: static wrap arc +- margin pitch angles
    sectors = np.zeros((n_w, 2))
    for w, (c, r, a0, a1) in enumerate(path.arcs):
        phi = 2.0 * math.asin(min(1.0, chain.pitch_length_m / (2.0 * r)))
        m = p.engagement_margin_pitch_angles * phi
        sectors[w] = (a0 - m, a1 + m) if w not in ROLLERS else (0.0, -1.0)  # rollers: link contact only
    # roadwheels: the lower run meets them at the bottom; allow the whole lower half
    tr = RunningTrack(system_container=None, mbs=mbs, params=p, chain=chain, path=path,
                      wheel_centres_m=np.array(centres, float), wheel_radii_m=np.array(radii, float),
                      wheel_nodes=wh["nodes"], wheel_bodies=wh["bodies"], axle_constraints=wh["axles"],
                      sprocket_constraint=wh["sprocket"], static_locks=wh["locks"], seat_markers=seat_m,
                      seat_connectors=seat_c, ground_connectors=ground_c, damper_markers=dmark,
                      damper_connectors=dconn, state=state, anchors_local=anchors,
                      damper_span=np.zeros(n, dtype=int), idler_offset_m=0.0, stations_m=stations,
                      span_tangents=tangents, span_normals=normals, span_lengths_m=np.array(lengths),
                      sectors=sectors, long_markers=lmark, long_connectors=lconn, link_markers=link_m, link_connectors=link_c, link_active=link_on)
    a5, b5 = path.lines[LOWER_RUN_LINE]
    tr.region_origin = np.vstack([stations, 0.5 * (a5 + b5)])
    tr.region_tangent = np.vstack([tangents, (b5 - a5) / np.hypot(*(b5 - a5))])
    tr.seat_release_m = p.release_force_n / ks
    tr.ground_release_m = p.ground_release_force_n / ks
    tr.roadarm = dict(pivots=np.array(geo.roadarm_pivots_m), lengths=np.array(geo.roadarm_lengths_m),
                      directions=np.array(geo.roadarm_motion_directions))
    return tr


# ----------------------------------------------------------------------------- measurements
def span_of_points(track, pts) -> np.ndarray:
    """Free span (1..5) whose chord region contains each point, 0 if none (on a wheel/ground)."""
    n_spans = len(SPANS)
    a = np.empty((n_spans, len(pts)))                 # along the span tangent from the station, m
    b = np.empty((n_spans, len(pts)))                 # along the span normal, m
    for i in range(n_spans):
        rel = pts - track.stations_m[i]
        a[i] = rel @ track.span_tangents[i]
        b[i] = rel @ track.span_normals[i]
    inside = np.abs(a) < 0.5 * track.span_lengths_m[:n_spans, None]
    inside &= np.abs(b) < 0.25
    # the first span whose region holds the point
    return np.where(inside.any(axis=0), inside.argmax(axis=0) + 1, 0)


def station_crossings(track, pins) -> np.ndarray:
    """Normal coordinate (m) of the chain at each span station (5,), NaN if not found.

    The chain polygon (pins joined by straight pitches) is intersected with the line through the
    station along the span normal.
    """
    n_spans = len(SPANS)
    out = np.full(n_spans, np.nan)
    nxt = np.concatenate((pins[1:], pins[:1]))           # the next pin of each pitch (np.roll by -1)
    a0, a1, b0, b1 = np.empty((4, n_spans, len(pins)))   # tangent / normal coordinates of both pitch ends, m
    for i in range(n_spans):
        c, t, nrm = track.stations_m[i], track.span_tangents[i], track.span_normals[i]
        r0, r1 = pins - c, nxt - c
        a0[i], a1[i] = r0 @ t, r1 @ t
        b0[i], b1[i] = r0 @ nrm, r1 @ nrm
    cross = (np.sign(a0) != np.sign(a1)) & (np.abs(b0) < 0.5) & (np.abs(a0) < 0.5) & (np.abs(a1) < 0.5)
    first = cross.argmax(axis=1)                          # the first crossing pitch of each station
    for i in cross.any(axis=1).nonzero()[0].tolist():
        k = first[i]
        f = a0[i, k] / (a0[i, k] - a1[i, k])
        out[i] = b0[i, k] + f * (b1[i, k] - b0[i, k])
    return out


def station_tensions(track, q, pins, ten=None) -> np.ndarray:
    """Bushing tension (N) at each span station: mean of the two bushings of the crossing pitch.

    ``ten``: the bushing tensions of ``q`` (:func:`bushing_tensions`, N) when already computed.
    """
    if ten is None:
        ten = bushing_tensions(track, q)
    out = np.full(len(SPANS), np.nan)
    for i in range(len(SPANS)):
        rel = pins - track.stations_m[i]
        a = rel @ track.span_tangents[i]
        b = rel @ track.span_normals[i]
        near = np.abs(b) < 0.5
        if near.any():
            j = near.nonzero()[0][np.argmin(np.abs(a[near]))]
            out[i] = 0.5 * (ten[j] + ten[(j + 1) % len(ten)])
    return out


def _span_mean_tension(track, q, pins, ten=None, span=None) -> float:
    """Length-weighted mean bushing tension of the pins inside the five free spans, N.

    ``ten`` (:func:`bushing_tensions` of ``q``, N) and ``span`` (:func:`span_of_points` of ``pins``):
    when already computed.
    """
    if ten is None:
        ten = bushing_tensions(track, q)
    sp = span_of_points(track, pins) if span is None else span
    means = np.full(len(SPANS), np.nan)
    for k, i in enumerate(SPANS):
        inside = ten[sp == i]
        if len(inside):
            means[k] = np.add.reduce(inside) / len(inside)     # np.mean's sum and division
    weighted = means * track.span_lengths_m
    weighted[np.isnan(weighted)] = 0.0                     # np.nansum: the NaNs as zeros, then the sum
    return float(np.add.reduce(weighted) / np.add.reduce(track.span_lengths_m[np.isfinite(means)])), means


# ----------------------------------------------------------------------------- statics
#: static-solve settings of :func:`_static_tensioner`, tried in order
STATIC_FALLBACKS = (dict(relative_tolerance=1e-9), dict(relative_tolerance=1e-8),
                    dict(relative_tolerance=1e-8, stabilizer=1e2, load_steps=4))


def _static_tensioner(tr, p0, ea, lock_all=False):
    """Tension the static chain to P0 (:func:`multibody.tensioner.tension_to_target`), then free the wheels
    (``lock_all``: every lockable wheel locked during the statics, as with frictional contact)."""
    mbs = tr.mbs
    p = tr.params
    # lock wheels that carry no pin (free rotation would be singular in statics)
    for w, con in tr.static_locks.items():
        mbs.SetObjectParameter(con, "activeConnector", lock_all or not np.any(tr.state.wheel == w))
    cx, cy = tr.axle_constraints[IDLER]
    tdir = np.array(p.tensioner_direction)
    k_est = 2.0 * ea / (tr.chain.n_pitches * tr.chain.pitch_length_m)  # idler slide -> tension, N/m
    last = {}

    def tension_at(x):
        mbs.SetObjectParameter(cx, "offset", float(x * tdir[0]))
        mbs.SetObjectParameter(cy, "offset", float(x * tdir[1]))
        # stiff contacts (tooth x3: 6e7 N/m) put the residual's round-off floor (~3e-4 N) above 1e-9
        # of the initial residual: the Newton stalls there, converged, so 1e-8 is accepted; a start
        # with open rim gaps (rims lowered by rim_raise_m < 0) needs the stabilised Newton.  The
        # first setting that converged is kept for the later slide positions.
        for level, kw in enumerate(STATIC_FALLBACKS):
            if level < last.get("level", 0):
                continue
            try:
                solve_statics(mbs, **kw)
                last["level"] = level
                break
            except TrackvibError:
                if level == len(STATIC_FALLBACKS) - 1:
                    raise
        q = np.asarray(mbs.systemData.GetODE2Coordinates())
        pins = tr.pin_positions(q)
        t_mean, means = _span_mean_tension(tr, q, pins)
        last.update(pins=pins, means=means)
        return t_mean

    result = tn.tension_to_target(tension_at, p0, k_est, p.tensioner, base_offset_m=tr.idler_offset_m,
                                  who="running track")
    x, means, pins = result.offset_m, last["means"], last["pins"]
    tn.check_span_tensions(means, p0, p.tensioner, who="running track")
    for con in tr.static_locks.values():
        mbs.SetObjectParameter(con, "activeConnector", False)
    tr.idler_offset_m += x
    tr.idler_axle_offset_m = x * tdir
    tr.tension_stiffness_n_per_m = float(result.slope_n_per_m)
    tr.static_tension_n = means
    off = station_crossings(tr, pins)
    if not np.all(np.isfinite(off)):
        raise TrackvibError("running track: a span station is not crossed by the static chain")
    tr.static_station_offset_m = off
    tr.static_midspan_sag_m = -off


def _prescribed_coordinates(tr):
    """ODE2 indices held by constraints (removed from the linearisation, which ignores the
    algebraic equations): wheel centres, the sprocket's rotation, locked pinless wheels and, with
    ``engagement = "contact"``, the ground circle's body (prescribed; free, its 1 kg would carry
    the lower run in a spurious 2.4 Hz mode)."""
    idx = tr.indices()["wheel"]
    out = list(idx[:, :2].ravel()) + [int(idx[SPROCKET, 2])]
    out += [int(idx[w, 2]) for w in tr.static_locks if not np.any(tr.state.wheel == w)]
    if tr.contact is not None:
        out += [int(i) for i in tr.mbs.systemData.GetObjectLTGODE2(tr.contact["ground_body"])]
    return out


def _calibrate_damping(tr):
    """Per-span transverse dashpot c_i = 2 zeta omega_i m_pitch from the linearised modes of the
    seat statics (also for ``engagement = "contact"``, before the contacts go on: there the free
    length of the short spans 1 and 5 depends on which end pins touch a rim at the static pin
    phase, e.g. span 5 spans 4 pitches at 13.6 Hz against the seats' 6 pitches at 9.4 Hz, while the
    seat statics' free spans are those of the wrap sectors, the continuum's tangent-point spans)."""
    from continuum.shared.sweep import single_threaded
    mbs = tr.mbs
    q0 = np.asarray(mbs.systemData.GetODE2Coordinates())
    pins = tr.pin_positions(q0)
    # the lower run is held along the ground by its co-moving dashpots in the running model: for
    # the undamped calibration modes hold it by stiff x springs (temporarily, at zero force)
    ks = tr.params.seat_stiffness_factor * tr.chain.bushing.radial_stiffness_n_per_m
    held = np.nonzero(tr.state.ground)[0]
    for j in held:
        mbs.SetObjectParameter(int(tr.ground_connectors[j]), "stiffness", [ks, ks, 0.0])
        mbs.SetObjectParameter(int(tr.ground_connectors[j]), "offset", [float(pins[j, 0]), 0.0, 0.0])
    try:
        # the calibrated dampers feed a chaotic simulation: one BLAS thread, whatever the caller's
        # thread settings (continuum.shared.sweep thread policy), so the bits never depend on them
        with single_threaded():
            sysl = linearized_system(mbs, _prescribed_coordinates(tr))
            modes = linear_modes(sysl, fmax_hz=40.0)
    finally:
        for j in held:
            mbs.SetObjectParameter(int(tr.ground_connectors[j]), "stiffness", [0.0, ks, 0.0])
            mbs.SetObjectParameter(int(tr.ground_connectors[j]), "offset", [0.0, 0.0, 0.0])
    span = span_of_points(tr, pins)
    idx = tr.indices()["chain"]
    m = tr.chain.pitch_mass_kg
    f_span = np.full(5, np.nan)
    for k, f in enumerate(modes.frequencies_hz):
        if f < 0.2:
            continue
        sh = modes.shapes[:, k]
        # kinetic energy of transverse (span-normal) pitch motion per span
        e = np.zeros(6)
        e_long = 0.0
        for j in range(tr.n_pins):
            d = sh[idx[j, :2]]
            s = span[j]
            if s:
                e[s] += (d @ tr.span_normals[s - 1]) ** 2
                e_long += (d @ tr.span_tangents[s - 1]) ** 2
        tot = e[1:].sum()
        if tot <= e_long:
            continue
        s = int(np.argmax(e[1:])) + 1
        if e[s] > 0.5 * tot and np.isnan(f_span[s - 1]):
            f_span[s - 1] = f
        if np.all(np.isfinite(f_span)):
            break
    if not np.all(np.isfinite(f_span)):
        raise TrackvibError(f"running track: no transverse mode found for every span below 40 Hz ({f_span})")
    tr.span_fundamental_hz = f_span
    tr.span_damper_n_s_per_m = 2.0 * tr.params.damping_ratio * 2.0 * math.pi * f_span * m
    # lowest longitudinal mode: most pin kinetic energy along the chain (spans + lower run)
    reg = _regions(tr, pins)
    f_long = None
    for k, f in enumerate(modes.frequencies_hz):
        if f < 0.2:
            continue
        sh = modes.shapes[:, k]
        d = sh[idx[:, :2]]
        tot = float(np.sum(d * d))
        along = 0.0
        for j in range(tr.n_pins):
            if reg[j] > 0:
                along += float(d[j] @ tr.region_tangent[reg[j] - 1]) ** 2
        if along > 0.5 * tot:
            f_long = float(f)
            break
    tr.longitudinal_fundamental_hz = f_long
    if f_long is not None:
        tr.longitudinal_damper_n_s_per_m = 2.0 * tr.params.damping_ratio * 2.0 * math.pi * f_long * m
    _update_dampers(tr, pins, force=True)


def _regions(tr, pins, span=None):
    """Region of every pin: free span 1..5, 6 = lower run on the ground, 0 = seated on a wheel;
    ``span``: :func:`span_of_points` of ``pins`` when already computed (not modified)."""
    reg = span_of_points(tr, pins) if span is None else span.copy()
    reg[tr.state.wheel >= 0] = 0
    reg[tr.state.ground] = 6
    return reg


def _update_dampers(tr, pins, force=False, span=None):
    """Switch each pin's transverse and longitudinal dashpots to the region it is in (or off).

    Transverse: distance damper to a far point on the span normal (rate of the normal motion).
    Longitudinal (co-moving): distance damper to a far point behind on the span tangent, with
    ``velocityOffset`` = the transport rate, so it damps only deviations from the steady transport
    speed (no drag on the running chain).  ``span``: :func:`span_of_points` of ``pins`` when already
    computed (the regions are then those of :func:`_regions`)."""
    mbs = tr.mbs
    reg = _regions(tr, pins, span)
    if tr.long_region is None:
        tr.long_region = np.full(tr.n_pins, -1, dtype=int)
    lever = tr.params.damper_lever_m
    tspan = np.where(reg == 6, 0, reg)
    changed = np.arange(tr.n_pins) if force else np.nonzero(tspan != tr.damper_span)[0]
    for j in changed:
        s = int(tspan[j])
        con = int(tr.damper_connectors[j])
        if s == 0:
            mbs.SetObjectParameter(con, "activeConnector", False)
        else:
            anchor = tr.stations_m[s - 1] + lever * tr.span_normals[s - 1]
            mbs.SetMarkerParameter(int(tr.damper_markers[j]), "localPosition", [float(anchor[0]), float(anchor[1]), 0.0])
            mbs.SetObjectParameter(con, "damping", float(tr.span_damper_n_s_per_m[s - 1]))
            mbs.SetObjectParameter(con, "activeConnector", True)
        tr.damper_span[j] = s
    if tr.longitudinal_damper_n_s_per_m <= 0:
        return
    changed = np.arange(tr.n_pins) if force else np.nonzero(reg != tr.long_region)[0]
    for j in changed:
        s = int(reg[j])
        con = int(tr.long_connectors[j])
        if s == 0 or (s == 6 and tr.contact is not None and tr.params.ground_contact == "friction"):
            # contact with ground friction: the friction holds the lower run
            mbs.SetObjectParameter(con, "activeConnector", False)
        else:
            c, t = tr.region_origin[s - 1], tr.region_tangent[s - 1]
            anchor = c - lever * t
            mbs.SetMarkerParameter(int(tr.long_markers[j]), "localPosition", [float(anchor[0]), float(anchor[1]), 0.0])
            c_long = tr.params.ground_longitudinal_damping_n_s_per_m if s == 6 else tr.longitudinal_damper_n_s_per_m
            mbs.SetObjectParameter(con, "damping", float(c_long))
            mbs.SetObjectParameter(con, "velocityOffset", float(-tr.transport_speed_m_s))
            mbs.SetObjectParameter(con, "activeConnector", True)
        tr.long_region[j] = s


def _contact_regions(tr, q, pins, band_m: float = 0.02):
    """``engagement = "contact"``: classify the pins (``state.wheel`` / ``state.ground``) from the
    geometry, for the region dampers and ``seated_count`` only (the contact forces are exudyn's): on a
    wheel (not a roller) when within ``band_m`` of its pitch circle inside its sector, on the ground
    when between the roadwheels within ``band_m`` of the line through their centre heights."""
    idx_w = tr.indices()["wheel"]
    centres = tr.wheel_centres_m + q[idx_w[:, :2]]
    rel = pins[:, None, :] - centres[None, :, :]
    d = np.hypot(rel[..., 0], rel[..., 1])
    ang = np.arctan2(rel[..., 1], rel[..., 0])
    inside = ((ang - tr.sectors[None, :, 0]) % TWO_PI) <= (tr.sectors[None, :, 1] - tr.sectors[None, :, 0])
    on = (d < tr.wheel_radii_m[None, :] + band_m) & inside
    on[:, list(ROLLERS)] = False
    wheel = np.where(on.any(axis=1), np.argmin(np.where(on, d, np.inf), axis=1), -1)
    x_lo, x_hi = centres[REAR_RW, 0], centres[FRONT_RW, 0]
    dy_r, dy_f = q[idx_w[REAR_RW, 1]], q[idx_w[FRONT_RW, 1]]
    gh = dy_r + np.clip((pins[:, 0] - x_lo) / (x_hi - x_lo), 0.0, 1.0) * (dy_f - dy_r)
    ground = (wheel < 0) & (pins[:, 0] >= x_lo) & (pins[:, 0] <= x_hi) & (pins[:, 1] - gh < band_m)
    tr.state.wheel[:] = wheel
    tr.state.ground[:] = ground


def _set_transport_speed(tr, speed_m_s):
    """Update the co-moving longitudinal dampers to the current transport speed (m/s)."""
    tr.transport_speed_m_s = float(speed_m_s)
    if tr.longitudinal_damper_n_s_per_m <= 0 or tr.long_region is None:
        return
    for j in np.nonzero(tr.long_region > 0)[0]:
        tr.mbs.SetObjectParameter(int(tr.long_connectors[j]), "velocityOffset", float(-speed_m_s))


#: ``damping_check`` labels of a mode's dominant motion (besides ``"span1"`` .. ``"span5"``).
MODE_REGIONS = ("longitudinal", "lower run", "seated")


def damping_check(tr) -> dict:
    """Damped eigenvalues of the linearised static system (with the running dampers).

    Returns
    -------
    dict
        ``frequency_hz`` and ``damping_ratio`` of the lowest complex modes (ascending), the
        calibrated ``span_fundamental_hz``, and per mode ``dominant``: where most of its pin
        motion is (squared displacement of the pitch bodies): ``"span1"`` .. ``"span5"`` (normal
        to that free span), ``"longitudinal"`` (along the free spans), ``"lower run"`` (the pins
        on the ground) or ``"seated"`` (pins on the wheels), :data:`MODE_REGIONS`.
    """
    import scipy.linalg
    from continuum.shared.sweep import single_threaded
    with single_threaded():
        return _damped_modes(tr, scipy.linalg)


def _damped_modes(tr, linalg) -> dict:
    sysl = linearized_system(tr.mbs, _prescribed_coordinates(tr))
    f = sysl.free
    M = sysl.mass[np.ix_(f, f)]
    K = sysl.stiffness[np.ix_(f, f)]
    D = sysl.damping[np.ix_(f, f)]
    n = len(f)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam, vec = linalg.eig(a)
    keep = np.nonzero(lam.imag > 2 * math.pi * 0.2)[0]
    keep = keep[np.argsort(np.abs(lam[keep]))][:20]
    lam = lam[keep]
    return {"frequency_hz": (np.abs(lam) / (2 * math.pi)).tolist(),
            "damping_ratio": (-lam.real / np.abs(lam)).tolist(),
            "span_fundamental_hz": tr.span_fundamental_hz.tolist(),
            "dominant": _mode_regions(tr, f, vec[:n, keep])}


def _mode_regions(tr, free, shapes) -> list:
    """Where each mode's pin motion is (:func:`damping_check` ``dominant``): ``shapes`` (n_free,
    modes) on the free coordinates ``free``, complex."""
    q0 = np.asarray(tr.mbs.systemData.GetODE2Coordinates())
    reg = _regions(tr, tr.pin_positions(q0))
    chain = tr.indices()["chain"][:, :2]
    out = []
    for k in range(shapes.shape[1]):
        x = np.zeros(len(q0), complex)
        x[free] = shapes[:, k]
        out.append(_mode_region(x[chain], reg, tr.span_normals, tr.span_tangents))
    return out


def _mode_region(d, reg, normals, tangents) -> str:
    """The region label of one mode from its pitch displacements ``d`` (n_pins, 2), complex, and
    the pins' regions ``reg`` (:func:`_regions`)."""
    share = {}
    for s in SPANS:
        on = reg == s
        share[f"span{s}"] = float(np.sum(np.abs(d[on] @ normals[s - 1]) ** 2))
        share["longitudinal"] = share.get("longitudinal", 0.0) + float(np.sum(np.abs(d[on] @ tangents[s - 1]) ** 2))
    share["lower run"] = float(np.sum(np.abs(d[reg == 6]) ** 2))
    share["seated"] = float(np.sum(np.abs(d[reg == 0]) ** 2))
    return max(share, key=share.get)


# ----------------------------------------------------------------------------- driving
def pitch_passing_hz(track: RunningTrack, speed_m_s: float) -> float:
    """Pitch-passing frequency V / L_run (Hz) for track speed V (m/s)."""
    return float(speed_m_s) / track.running_pitch_m


def _ramp_angle(t, omega, t_ramp):
    """Angle (rad) of a smooth ramp 0 -> omega over t_ramp (zero acceleration at both ends)."""
    if t_ramp <= 0:
        return omega * t
    if t < t_ramp:
        x = t / t_ramp
        return omega * t_ramp * (0.5 * x * x + (math.cos(2 * math.pi * x) - 1.0) / (4 * math.pi ** 2))
    return omega * (0.5 * t_ramp + (t - t_ramp))


def _ramp_rate(t, t_ramp):
    """Speed fraction (0..1) of the smooth ramp at time t (s)."""
    if t_ramp <= 0 or t >= t_ramp:
        return 1.0
    x = t / t_ramp
    return x - math.sin(2 * math.pi * x) / (2 * math.pi)


def _roadwheel_centre(track, which, alpha):
    """Wheel-centre displacement (m) of roadarm ``which`` (0 front, 1 rear) at alpha (rad, > 0 up).

    The arm turns about its pivot (data/geometry.toml); the sense of rotation is the one whose
    initial motion is the data's ``roadarm_motion_directions`` (wheel up for alpha > 0).
    """
    piv = track.roadarm["pivots"][which]
    length = track.roadarm["lengths"][which]
    w = FRONT_RW if which == 0 else REAR_RW
    c0 = track.wheel_centres_m[w]
    ang0 = math.atan2(c0[1] - piv[1], c0[0] - piv[0])
    o = track.roadarm["directions"][which]
    sgn = 1.0 if (-math.sin(ang0) * o[0] + math.cos(ang0) * o[1]) >= 0 else -1.0
    ang = ang0 + sgn * alpha
    return piv + length * np.array([math.cos(ang), math.sin(ang)]) - c0


def prescribed_roadarm(time_s, alpha_rad, rate_rad_s, start_s: float, time_step_s: float):
    """Roadarm angle history as a callable t -> alpha for :func:`simulate` (bump course).

    The samples (e.g. the vehicle's alpha(t) and its rate) are joined by a cubic Hermite spline
    (C1: no velocity jumps at the samples; linear interpolation of 250 Hz samples puts a velocity
    kink every 4 ms into the prescribed axle motion and measurably raises the chain's broadband
    response), evaluated once on the integration grid; the callable interpolates that grid.
    alpha = 0 before ``start_s`` (the steady-running lead-in), the last value after the end.

    Parameters
    ----------
    time_s, alpha_rad, rate_rad_s : array
        Sample times from the history's start (s), angles (rad, > 0 lifts the wheel), rates (rad/s).
    start_s : float
        Simulation time at which the history's t = 0 is reached, s.
    time_step_s : float
        Integration step, s (grid of the pre-evaluation).
    """
    from scipy.interpolate import CubicHermiteSpline

    t = np.asarray(time_s, dtype=float)
    a = np.asarray(alpha_rad, dtype=float)
    spline = CubicHermiteSpline(t, a, np.asarray(rate_rad_s, dtype=float))
    h = check_positive("time_step_s", time_step_s, "s") / 2.0
    grid = np.arange(t[0], t[-1] + h / 2, h)
    values = spline(grid)
    last = float(a[-1])

    def alpha(sim_t: float) -> float:
        return float(np.interp(sim_t - start_s, grid, values, left=0.0, right=last))
    return alpha


def _perturbed_input(fn, delay_s, scale):
    """t -> scale * fn(t - delay_s) (0 for a missing input)."""
    if fn is None:
        return lambda t: 0.0
    if delay_s == 0.0 and scale == 1.0:
        return fn
    return lambda t: scale * float(fn(t - delay_s))


@dataclass
class RunningResult:
    """Time histories of a running simulation (sampled at ``sample_rate_hz``).

    Attributes
    ----------
    time_s : ndarray (nt,)
    midspan_transverse_m : ndarray (nt, 5)
        Transverse displacement at each fixed span station relative to the static shape, m
        (positive along the upward span normal).
    station_tension_n : ndarray (nt, 5)
    mean_span_tension_n : ndarray (nt,)
        Length-weighted mean free-span bushing tension, N.
    kinetic_energy_j : ndarray (nt,)
    max_path_deviation_m : ndarray (nt,)
        Largest pin distance from the static belt path, m.
    seated_count : ndarray (nt, 6)
        Pins seated on each wheel.
    speed_m_s, pitch_passing_hz, time_step_s : float
    idler_offset_m : float
        Idler position after the running tensioner locked (relative to its static position), m.
    steps, wall_time_s : int, float
    site_transverse_m, site_longitudinal_m : ndarray (nt, 10) or None
        With ``simulate(..., sample_sites=True)``: the measured boundary motion V and U at the
        continuum's boundary sites (:data:`multibody.sites.SITES` order, definitions in
        :mod:`multibody.sites`), m; else None.
    """

    time_s: np.ndarray
    midspan_transverse_m: np.ndarray
    station_tension_n: np.ndarray
    mean_span_tension_n: np.ndarray
    kinetic_energy_j: np.ndarray
    max_path_deviation_m: np.ndarray
    seated_count: np.ndarray
    roadarm_front_rad: np.ndarray
    roadarm_rear_rad: np.ndarray
    speed_m_s: float
    pitch_passing_hz: float
    time_step_s: float
    idler_offset_m: float
    steps: int
    wall_time_s: float
    engagements: int
    site_transverse_m: np.ndarray | None = None
    site_longitudinal_m: np.ndarray | None = None


def simulate(track: RunningTrack, speed_m_s: float, duration_s: float, *, roadarm_front=None,
             roadarm_rear=None, progress: bool = False, ramp_time_s: float | None = None,
             tensioner_lock_time_s: float | None = None, time_step_s: float | None = None,
             sample_rate_hz: float | None = None, newton_tolerance: float | None = None,
             sprocket_delay_s: float = 0.0, roadarm_delay_s: float = 0.0,
             roadarm_scale: float = 1.0, sample_sites: bool = False, monitor=None) -> RunningResult:
    """Run the track from its static state: sprocket ramp to ``speed_m_s``, then steady running.

    Parameters
    ----------
    track : RunningTrack
        Freshly built (static state; it is consumed: build a new one per run).
    speed_m_s : float
        Track (vehicle) speed V relative to the hull, m/s, > 0.
    duration_s : float
        Simulated time, s.
    roadarm_front, roadarm_rear : callable t -> alpha (rad), optional
        Prescribed roadarm angles (alpha > 0 lifts the wheel); default 0 (flat ground).
    progress : bool or callable
        True: tqdm bar on stderr; a callable ``progress(done_steps, total_steps)``: called every
        200 steps; False (default): the step-progress callback of the sweep case running this
        simulation, if any (:func:`continuum.shared.sweep.step_progress`; it never changes numbers).
    newton_tolerance : float, optional
        Relative Newton tolerance of exudyn's step (default data/running.toml
        ``newton_relative_tolerance`` for the contact, ``seat_newton_relative_tolerance`` for the seats).
    ramp_time_s, tensioner_lock_time_s, time_step_s, sample_rate_hz : float, optional
        Defaults from data/running.toml; ``tensioner_lock_time_s`` = 0 disables the running
        tensioner; ``time_step_s`` defaults to :func:`production_time_step_s` at this speed (given
        explicitly, it is used as is).
    sprocket_delay_s, roadarm_delay_s, roadarm_scale : float
        Ensemble-member perturbations (physically meaningless, see
        :mod:`comparisons.studies.running`): the sprocket ramp starts ``sprocket_delay_s`` later
        (pitch phase relative to the clock, the tensioner lock and the steady window); the roadarm
        histories are applied ``roadarm_delay_s`` later (course phase relative to the sprocket's pitch
        phase) and scaled by ``roadarm_scale`` (e.g. 1 + 1e-9: an input perturbation).  Defaults: none.
    sample_sites : bool
        Also sample the boundary-site motion (``site_transverse_m``, ``site_longitudinal_m``,
        :mod:`multibody.sites`); reads the state only, so the run is unchanged.  Default off.
    monitor : callable, optional
        ``monitor(t, q, qd)`` called at every sample step after the model's own pre-step work, with
        the sample's time label t (s) and the start-of-step coordinates and velocities (exudyn ODE2
        order); it must only read (e.g. :func:`multibody.contact_power.power_terms`), so the run
        is unchanged.

    Raises
    ------
    TrackvibError
        On a non-finite state or a pin leaving the loop (with cause and what to try).
    """
    import time
    import exudyn as exu

    p = track.params
    v = check_positive("speed", speed_m_s, "m/s")
    t_end = check_positive("duration", duration_s, "s")
    dt = production_time_step_s(p, v) if time_step_s is None else check_positive("time_step_s", time_step_s, "s")
    t_ramp = p.ramp_time_s if ramp_time_s is None else check_nonnegative("ramp_time_s", ramp_time_s, "s")
    t_lock = p.tensioner_lock_time_s if tensioner_lock_time_s is None else check_nonnegative(
        "tensioner_lock_time_s", tensioner_lock_time_s, "s")
    fs = p.sample_rate_hz if sample_rate_hz is None else check_positive("sample_rate_hz", sample_rate_hz, "Hz")
    t_sp = check_nonnegative("sprocket_delay_s", sprocket_delay_s, "s")
    t_ra = check_nonnegative("roadarm_delay_s", roadarm_delay_s, "s")
    scale = check_positive("roadarm_scale", roadarm_scale, "")
    newton_tolerance = (newton_relative_tolerance(p) if newton_tolerance is None else
                        check_range("newton_tolerance", newton_tolerance, 0.0, 1.0, low_open=True))
    n_steps = int(round(t_end / dt))
    if track.contact is not None and p.ground_contact == "friction" and (roadarm_front or roadarm_rear):
        raise TrackvibError("running track: ground_contact = 'friction' needs flat ground (a tilting ground circle "
                            "of ground_sphere_radius_m swings its centre by R_g dtheta/dt, which the slip velocity "
                            "cannot resolve); use ground_contact = 'held' with roadarm histories")
    stepper = _RunningStep(track, v, dt, t_ramp, t_lock, t_sp, fs,
                           _perturbed_input(roadarm_front, t_ra, scale), _perturbed_input(roadarm_rear, t_ra, scale),
                           moving_arms=roadarm_front is not None or roadarm_rear is not None)
    if sample_sites:
        from .sites import site_frame
        stepper.sites = site_frame(track)
    if progress and not callable(progress):
        from tqdm import tqdm
        stepper.bar = tqdm(total=n_steps, desc=f"running track {v / MPH:.2f} mph", unit="step", leave=False,
                           mininterval=0.5)
    else:
        from continuum.shared.sweep import step_counter
        stepper.bar = step_counter(n_steps, progress)
    mbs = track.mbs
    mbs.SetPreStepUserFunction(stepper if monitor is None else _monitored(stepper, monitor))
    s = _simulation_settings(exu, p, n_steps, dt, newton_tolerance)
    if track.contact is not None:
        # fixed step: exudyn's contact would otherwise stop at its recommended (smaller) step size
        s.timeIntegration.discontinuous.useRecommendedStepSize = False
        s.timeIntegration.discontinuous.iterationTolerance = float(p.discontinuous_tolerance_n)
    t0 = time.perf_counter()
    try:
        with quiet_exudyn():
            ok = mbs.SolveDynamic(s, showHints=False, showCausingItems=False)
    except Exception as exc:
        if stepper.error:
            raise TrackvibError(f"running track: {stepper.error}") from None
        raise TrackvibError(f"running track: exudyn time integration failed ({str(exc).splitlines()[0]}); "
                            f"try a smaller time step (now {dt:g} s)") from None
    finally:
        if stepper.bar is not None:
            stepper.bar.close()
        mbs.SetPreStepUserFunction(0)
    wall = time.perf_counter() - t0
    if stepper.error:
        raise TrackvibError(f"running track: {stepper.error}")
    if not ok:
        raise TrackvibError(f"running track: exudyn time integration did not converge; try a smaller time step "
                            f"(now {dt:g} s)")
    return stepper.result(wall)


def _monitored(stepper, monitor):
    """The pre-step ``stepper`` followed, on its sample steps, by ``monitor(t, q, qd)``."""
    def step(mbs_, t):
        k = stepper.step
        ok = stepper(mbs_, t)
        if ok and k % stepper.sample_every == 0:
            monitor(t, np.asarray(mbs_.systemData.GetODE2Coordinates()),
                    np.asarray(mbs_.systemData.GetODE2Coordinates_t()))
        return ok
    return step


def production_time_step_s(params: RunningParameters, speed_m_s: float) -> float:
    """The integration step of a run at ``speed_m_s``, s: ``time_step_s / n`` with ``n`` the smallest
    integer for which the track advances at most ``max_advance_per_step_m`` per step.

    The seat engagement is decided once per step, so its error grows with the advance V dt per step
    (data/running.toml ``max_advance_per_step_m``: measured converged at 1.12 mm per step, not at
    2.46 mm): 5e-4 s up to 5.59 mph, 2.5e-4 s up to 11.2 mph.  An explicit ``time_step_s`` of
    :func:`simulate` bypasses the rule (convergence studies).  The rule is the seats' only:
    ``engagement = "contact"`` decides nothing per step and is converged at ``time_step_s`` at
    11 mph (benchmarks/README.md, physical contact: 0.85 % on halving).
    """
    v = check_positive("speed", speed_m_s, "m/s")
    h = float(params.time_step_s)
    if params.engagement != "seats":
        return h
    n = max(1, math.ceil(v * h / float(params.max_advance_per_step_m) - 1e-9))
    return h / n


def newton_relative_tolerance(params: RunningParameters) -> float:
    """exudyn's relative Newton tolerance of a running simulation with ``params`` (data/running.toml):
    ``newton_relative_tolerance`` for the contact engagement, ``seat_newton_relative_tolerance`` for
    the seats (whose Python seat switching reacts to a looser state: the sources give the A/B)."""
    return float(params.newton_relative_tolerance if params.engagement == "contact"
                 else params.seat_newton_relative_tolerance)


def _simulation_settings(exu, p, n_steps, dt, newton_tolerance):
    """exudyn settings of the running simulation: fixed-step generalized-alpha, modified Newton
    (Jacobian renewed when an iteration contracts the residual by less than ``newton_contractivity``)."""
    s = exu.SimulationSettings()
    quiet_settings(s)
    s.timeIntegration.numberOfSteps = n_steps
    s.timeIntegration.endTime = n_steps * dt
    s.timeIntegration.generalizedAlpha.spectralRadius = p.spectral_radius
    s.timeIntegration.newton.useModifiedNewton = True
    s.timeIntegration.newton.relativeTolerance = newton_tolerance
    s.timeIntegration.newton.absoluteTolerance = 1e-2
    s.timeIntegration.adaptiveStep = False
    s.timeIntegration.verboseMode = 0
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.timeIntegration.newton.modifiedNewtonContractivity = float(p.newton_contractivity)
    return s


class _RunningStep:
    """The pre-step function of :func:`simulate`, called by exudyn once per step with the state
    at the start of the step and the time argument t already advanced to the step's end (exudyn
    ``CSolverBase::InitializeStep``: ``UpdateCurrentTime`` precedes the pre-step call).  The model's
    clock is that argument: prescribed motions are set for t + dt and samples carry the start-of-step
    state with the label t, so inputs and outputs share one clock that runs one step (dt) ahead of
    exudyn's -- a shift of the whole record, no lag between input and response.  In named steps: :meth:`_drive` (prescribed sprocket angle, transport speed of
    the co-moving dampers, roadarm wheel centres, all at the end of the step), :meth:`_seats`
    (seat and ground engagement from the start-of-step state), :meth:`_rollers` (roller link
    contacts), dampers to the pins' regions, :meth:`_tensioner` (integral on the mean free-span
    tension until the lock time) and :meth:`_sample` (records, pin-path check).  Returning False
    stops the integration (``error`` says why)."""

    def __init__(self, track, v, dt, t_ramp, t_lock, t_sp, fs, ra_f, ra_r, moving_arms):
        p = track.params
        self.track, self.v, self.dt, self.t_ramp, self.t_lock, self.t_sp = track, v, dt, t_ramp, t_lock, t_sp
        self.ra_f, self.ra_r, self.moving_arms = ra_f, ra_r, moving_arms
        self.sample_every = max(1, int(round(1.0 / (fs * dt))))
        self.ell = track.running_pitch_m
        r_s = track.wheel_radii_m[SPROCKET]
        phi_s = 2.0 * math.asin(self.ell / (2.0 * r_s))
        self.contact = track.contact is not None
        self.broad_phase_every = int(p.contact_broad_phase_steps)
        if self.contact:
            phi_s = 2.0 * math.pi / p.sprocket_teeth   # one pitch per tooth
        self.omega = -v * phi_s / self.ell      # clockwise: upper run forward, lower run rearward
        self.p0 = float(np.sum(track.static_tension_n * track.span_lengths_m) / np.sum(track.span_lengths_m))
        self.gain = 1.0 / (p.running_tensioner_time_constant_s * track.tension_stiffness_n_per_m)
        self.tdir = np.array(p.tensioner_direction)
        self.x_idler = 0.0
        self.idx_w = track.indices()["wheel"]
        self.ch_idx = track.indices()["chain"]
        self.ground_offset = np.zeros(len(track.ground_connectors))   # y offset set on each ground connector
        self.disp = {}                          # end-of-step roadwheel-centre displacements (set by _drive)
        self.rec = {k: [] for k in ("t", "v", "ten", "tmean", "ke", "dev", "seat", "af", "ar")}
        self.step, self.engagements, self.error = 0, 0, None
        self.dev = 0.0
        self.bar = None
        self.n_steps = None
        self.sites = None                       # multibody.sites.SiteFrame when sampling the sites

    # -- the step
    def __call__(self, mbs_, t):
        k = self.step
        self.step = k + 1
        q = np.asarray(mbs_.systemData.GetODE2Coordinates())
        qd = np.asarray(mbs_.systemData.GetODE2Coordinates_t())
        if not (np.isfinite(q).all() and np.isfinite(qd).all()):
            self.error = (f"non-finite state at t = {t:.4f} s: the integration diverged; "
                          f"try a smaller time step (now {self.dt:g} s) or a softer seat (seat_stiffness_factor)")
            return False
        self._drive(mbs_, t, k)
        if self.contact:
            pins = None
            if k % self.broad_phase_every == 0:
                pins = _pin_points(self.track, q)
                _contact_candidates(self.track, q, pins)
            if k % 8 == 0:
                if pins is None:
                    pins = _pin_points(self.track, q)
                _contact_regions(self.track, q, pins)
                _update_dampers(self.track, pins)
        sample = k % self.sample_every == 0
        tens_step = t < self.t_lock and k % 4 == 0
        ten = span = None
        if not self.contact:
            pins, right, centres, switched = self._seats(mbs_, q, qd)
            self._rollers(mbs_, pins, right, centres)
            if sample or tens_step:
                span = span_of_points(self.track, pins)
                ten = bushing_tensions(self.track, q, ends=(pins, right))
            if switched or k % 8 == 0:
                _update_dampers(self.track, pins, span=span)
        if pins is None and (sample or tens_step):
            pins = _pin_points(self.track, q)
        t_mean = self._tensioner(mbs_, t, k, q, pins, sample, ten=ten, span=span)
        if sample and not self._sample(t, q, qd, pins, t_mean, ten=ten):
            return False
        if self.bar is not None and k % 200 == 0:
            self.bar.update(min(200, self.bar.total - self.bar.n))
        return True

    def _drive(self, mbs_, t, k):
        """Prescribed motions at the end of the step."""
        track, t_next = self.track, t + self.dt
        t_drive = max(0.0, t_next - self.t_sp)
        mbs_.SetObjectParameter(track.sprocket_constraint, "offset", float(_ramp_angle(t_drive, self.omega, self.t_ramp)))
        if t <= self.t_ramp + self.t_sp + self.dt and k % 4 == 0:
            _set_transport_speed(track, self.v * _ramp_rate(t_drive, self.t_ramp))
        disp = {}
        if self.moving_arms:
            for which, fn in ((0, self.ra_f), (1, self.ra_r)):
                d = _roadwheel_centre(track, which, float(fn(t_next)))
                w = FRONT_RW if which == 0 else REAR_RW
                disp[w] = d
                mbs_.SetObjectParameter(track.axle_constraints[w][0], "offset", float(d[0]))
                mbs_.SetObjectParameter(track.axle_constraints[w][1], "offset", float(d[1]))
        self.disp = disp
        if self.contact:
            # the terrain under the lower run, in the hull frame: the ground circle turns by the track
            # travel / R_g (its top moves rearward at the track speed) and its top follows the
            # pin-centre line through the end-of-step roadwheel-centre heights (no lag); when the
            # line tilts by theta the circle turns by theta as well (its centre swings by R_g theta:
            # without the turn its surface would slide along the line at R_g dtheta/dt)
            cont, rg = track.contact, track.params.ground_sphere_radius_m
            travel = float(_ramp_angle(t_drive, self.v, self.t_ramp))
            gx, gy, gr = cont["ground_constraints"]
            if not self.moving_arms:
                mbs_.SetObjectParameter(gr, "offset", travel / rg)
            else:
                from .contact import ground_sphere_centre
                c = track.wheel_centres_m
                x_r, x_f = c[REAR_RW, 0] + disp[REAR_RW][0], c[FRONT_RW, 0] + disp[FRONT_RW][0]
                h_r, h_f = disp[REAR_RW][1], disp[FRONT_RW][1]
                slope = (h_f - h_r) / (x_f - x_r)
                x_m = float(cont["ground_centre"][0])     # a hull-fixed x: no sliding of the line point
                cg = ground_sphere_centre([x_m, h_r + (x_m - x_r) * slope], slope, track.params.pin_contact_radius_m,
                                          rg) - cont["ground_centre"]
                mbs_.SetObjectParameter(gx, "offset", float(cg[0]))
                mbs_.SetObjectParameter(gy, "offset", float(cg[1]))
                mbs_.SetObjectParameter(gr, "offset", travel / rg + math.atan(slope))

    def _seats(self, mbs_, q, qd):
        """Seat and ground engagement switched from the start-of-step state; returns (pins, right
        pitch ends, wheel centres, whether anything switched), positions in m."""
        track, idx_w, state = self.track, self.idx_w, self.track.state
        anchors_local = track.anchors_local
        pins, right, pvel = _pitch_ends(track, q, qd)
        centres = track.wheel_centres_m + q[idx_w[:, :2]]
        cvel = qd[idx_w[:, :2]]
        ang = q[idx_w[:, 2]]
        seated = (state.wheel >= 0).nonzero()[0]
        anchors_world = np.zeros_like(pins)
        if len(seated):
            ws = state.wheel[seated]
            ca, sa = np.cos(ang[ws]), np.sin(ang[ws])
            al = anchors_local[seated]
            ax, ay = al[:, 0], al[:, 1]
            cw = centres[ws]
            anchors_world[seated, 0] = cw[:, 0] + (ca * ax - sa * ay)
            anchors_world[seated, 1] = cw[:, 1] + (sa * ax + ca * ay)
        x_lo = centres[REAR_RW, 0]
        x_hi = centres[FRONT_RW, 0]
        gh = None
        if self.moving_arms:
            # the ground under the lower run moves with the roadwheels relative to the hull: linear
            # between the rear and front roadwheel-centre heights (no middle roadwheels modelled), at
            # the end of the step (the prescribed axle positions of :meth:`_drive`), as the ground
            # circle of the contact engagement: no lag of a step behind the wheels
            (dx_r, dy_r), (dx_f, dy_f) = self.disp[REAR_RW], self.disp[FRONT_RW]
            xg_r = track.wheel_centres_m[REAR_RW, 0] + dx_r
            xg_f = track.wheel_centres_m[FRONT_RW, 0] + dx_f
            gh = dy_r + np.clip((pins[:, 0] - xg_r) / (xg_f - xg_r), 0.0, 1.0) * (dy_f - dy_r)
        p = track.params
        engage, release, g_on, g_off = update_seats(
            state, pins, pvel, centres, cvel, track.wheel_radii_m, ang, anchors_world, track.sectors, (x_lo, x_hi),
            track.seat_release_m, track.ground_release_m, p.rearm_distance_m, ground_height=gh)
        seat_c, seat_m, ground_c = track.seat_connectors, track.seat_markers, track.ground_connectors
        for j in release:
            mbs_.SetObjectParameter(int(seat_c[state.wheel[j], j]), "activeConnector", False)
            state.wheel[j] = -1
        for j, w, a_world in engage:
            local = _rot(-ang[w]) @ (a_world - centres[w])
            anchors_local[j] = local
            mbs_.SetMarkerParameter(int(seat_m[w, j]), "localPosition", [float(local[0]), float(local[1]), 0.0])
            mbs_.SetObjectParameter(int(seat_c[w, j]), "activeConnector", True)
            state.wheel[j] = w
            self.engagements += 1
        for j in g_off:
            mbs_.SetObjectParameter(int(ground_c[j]), "activeConnector", False)
            state.ground[j] = False
        for j in g_on:
            mbs_.SetObjectParameter(int(ground_c[j]), "activeConnector", True)
            state.ground[j] = True
        if gh is not None:
            on = np.nonzero(state.ground & (np.abs(gh - self.ground_offset) > 1e-7))[0]
            for j in on:
                mbs_.SetObjectParameter(int(ground_c[j]), "offset", [0.0, float(gh[j]), 0.0])
            self.ground_offset[on] = gh[on]
        return pins, right, centres, bool(release or engage or g_on or g_off)

    def _rollers(self, mbs_, left, right, centres):
        """Link (pitch-body) contacts on the support rollers, from the pitch end points ``left``,
        ``right`` (n, 2) and the wheel centres (6, 2) of the start-of-step state, m."""
        track = self.track
        radii = track.wheel_radii_m
        rollers = list(ROLLERS)
        l_eng, l_rel, local_x = link_contacts(track.link_active, left, right, centres[rollers],
                                              radii[rollers], track.seat_release_m)
        for i, kk in l_rel:
            mbs_.SetObjectParameter(int(track.link_connectors[i, kk]), "activeConnector", False)
            track.link_active[i, kk] = 0
        for i, kk in l_eng:
            mbs_.SetObjectParameter(int(track.link_connectors[i, kk]), "activeConnector", True)
            track.link_active[i, kk] = 1
        markers = track.link_markers
        for i, kk in zip(*(ix.tolist() for ix in track.link_active.nonzero())):
            mbs_.SetMarkerParameter(int(markers[i, kk]), "localPosition", [float(local_x[i, kk]), 0.0, 0.0])

    def _tensioner(self, mbs_, t, k, q, pins, sample, ten=None, span=None):
        """Running tensioner (integral on the mean free-span tension, every 4th step), then locked;
        returns the mean free-span tension when it was computed (tensioner or sampling step).
        ``ten``, ``span``: this step's bushing tensions (N) and pin spans, when already computed."""
        track, dt = self.track, self.dt
        tens_step = t < self.t_lock and k % 4 == 0
        t_mean = None
        if tens_step or sample:
            t_mean, _ = _span_mean_tension(track, q, pins, ten=ten, span=span)
        if tens_step:
            self.x_idler += self.gain * 4 * dt * (self.p0 - t_mean)
            off = track.idler_axle_offset_m + self.x_idler * self.tdir
            cx, cy = track.axle_constraints[IDLER]
            mbs_.SetObjectParameter(cx, "offset", float(off[0]))
            mbs_.SetObjectParameter(cy, "offset", float(off[1]))
        return t_mean

    def _sample(self, t, q, qd, pins, t_mean, ten=None):
        """Record one output sample; False (with ``error``) when a pin left the loop.  ``ten``: this
        step's bushing tensions (N), when already computed."""
        track, rec, state = self.track, self.rec, self.track.state
        p = track.params
        cr = station_crossings(track, pins)
        rec["t"].append(t)
        rec["v"].append(cr - track.static_station_offset_m)
        rec["ten"].append(station_tensions(track, q, pins, ten=ten))
        rec["tmean"].append(t_mean)
        vv = qd[self.ch_idx]
        mass, inertia = track.chain.pitch_mass_kg, track.chain.pitch_inertia_kg_m2
        rec["ke"].append(0.5 * mass * float(np.sum(vv[:, :2] ** 2)) + 0.5 * inertia * float(np.sum(vv[:, 2] ** 2)))
        if len(rec["dev"]) % 8 == 0:
            self.dev = float(np.max(track.path.distance_to_path(pins)))
        dev = self.dev
        rec["dev"].append(dev)
        rec["seat"].append(np.bincount(state.wheel[state.wheel >= 0], minlength=6))
        rec["af"].append(float(self.ra_f(t)))
        rec["ar"].append(float(self.ra_r(t)))
        if self.sites is not None:
            from .sites import site_readings
            b, lab, along = site_readings(self.sites, pins, q[self.idx_w[:, :2]])
            rec.setdefault("site_b", []).append(b)
            rec.setdefault("site_lab", []).append(lab)
            rec.setdefault("site_t", []).append(along)
            # transport of the material (m): the sprocket angle of this state in pitches x L_run
            rec.setdefault("site_x", []).append(float(_ramp_angle(max(0.0, t - self.t_sp), self.v, self.t_ramp)))
        if dev > p.pin_path_band_m:
            j = int(np.argmax(track.path.distance_to_path(pins)))
            self.error = (f"pin {j} left the loop at t = {t:.3f} s ({dev:.3f} m from the belt path, band "
                          f"{p.pin_path_band_m} m): a pin passed a wheel or jumped a seat; try a smaller "
                          f"time step (now {self.dt:g} s) or a longer speed ramp (ramp_time_s)")
            return False
        return True

    def result(self, wall_s) -> RunningResult:
        arr = {k: np.array(v) for k, v in self.rec.items()}
        sites = {}
        if self.sites is not None and "site_b" in arr:
            from .sites import site_motion
            sv, su = site_motion(self.sites, arr["site_b"], arr["site_lab"], arr["site_x"], arr["site_t"])
            sites = dict(site_transverse_m=sv, site_longitudinal_m=su)
        return RunningResult(time_s=arr["t"], midspan_transverse_m=arr["v"], station_tension_n=arr["ten"],
                             mean_span_tension_n=arr["tmean"], kinetic_energy_j=arr["ke"],
                             max_path_deviation_m=arr["dev"], seated_count=arr["seat"],
                             roadarm_front_rad=arr["af"], roadarm_rear_rad=arr["ar"], speed_m_s=self.v,
                             pitch_passing_hz=self.v / self.ell, time_step_s=self.dt, idler_offset_m=self.x_idler,
                             steps=self.step, wall_time_s=wall_s, engagements=self.engagements, **sites)


# ----------------------------------------------------------------------------- analysis
def steady_window(result: RunningResult, start_s: float, min_length_s: float = 0.0) -> np.ndarray:
    """Boolean mask of the samples in a whole number of pitch periods from ``start_s`` to the end."""
    t = result.time_s
    period = 1.0 / result.pitch_passing_hz
    avail = t[-1] - start_s
    n_per = int(math.floor(avail / period + 1e-9))
    if n_per < 1 or avail < min_length_s - 1e-9:
        raise TrackvibError(f"steady window from {start_s:.2f} s holds no full pitch period "
                            f"({period:.3f} s) in a {t[-1]:.2f} s run: increase duration_s")
    t1 = t[-1]
    t0 = t1 - n_per * period
    return (t >= t0 - 1e-12) & (t < t1 - 1e-12)


def harmonic_amplitude(time_s, signal, frequency_hz) -> np.ndarray:
    """Least-squares amplitude of the harmonic at ``frequency_hz`` (mean removed), per column."""
    from continuum.shared.metrics import first_harmonic_amplitude
    return first_harmonic_amplitude(time_s, signal, frequency_hz)


def steady_amplitudes(result: RunningResult, start_s: float) -> dict:
    """Steady-state measures of a run over whole pitch periods after ``start_s``.

    Returns
    -------
    dict
        ``midspan_transverse_amplitude_m`` (5,): amplitude of the pitch-passing harmonic Omega;
        ``midspan_half_peak_to_peak_m`` (5,); ``midspan_mean_m`` (5,) (mean shift of the running
        shape from the static one); ``tension_mean_n``, ``tension_amplitude_n`` (5,) at the
        stations; ``mean_span_tension_n``; ``window_s`` (t0, t1).
    """
    m = steady_window(result, start_s)
    t = result.time_s[m]
    v = result.midspan_transverse_m[m]
    ten = result.station_tension_n[m]
    if not np.all(np.isfinite(v)):
        raise TrackvibError("running track: a span station lost the chain in the steady window")
    f = result.pitch_passing_hz
    return {
        "midspan_transverse_amplitude_m": harmonic_amplitude(t, v, f),
        "midspan_half_peak_to_peak_m": 0.5 * (v.max(axis=0) - v.min(axis=0)),
        "midspan_mean_m": v.mean(axis=0),
        "tension_mean_n": ten.mean(axis=0),
        "tension_amplitude_n": harmonic_amplitude(t, ten, f),
        "tension_half_peak_to_peak_n": 0.5 * (ten.max(axis=0) - ten.min(axis=0)),
        "mean_span_tension_n": float(np.mean(result.mean_span_tension_n[m])),
        "window_s": (float(t[0]), float(t[-1])),
    }


def spectrum(result: RunningResult, start_s: float, column: int = 2):
    """One-sided amplitude spectrum (Hann window) of the mid-span displacement of span column+1.

    Returns
    -------
    frequency_hz, amplitude_m : ndarray
    """
    m = result.time_s >= start_s
    y = result.midspan_transverse_m[m, column]
    y = y - y.mean()
    n = len(y)
    dt = float(np.median(np.diff(result.time_s)))
    win = np.hanning(n)
    amp = 2.0 * np.abs(np.fft.rfft(y * win)) / np.sum(win)
    return np.fft.rfftfreq(n, dt), amp


def case_duration_s(speed_m_s: float, params: RunningParameters | None = None, pitch_m: float | None = None) -> tuple:
    """(duration, steady start) of a steady-state speed case, s: settle time + a window of whole
    pitch periods at least ``window_min_s`` and 4 periods long."""
    p = load_running_parameters() if params is None else params
    period = (load_track().pitch_length_m if pitch_m is None else pitch_m) / speed_m_s
    n_per = max(4, math.ceil(p.window_min_s / period))
    return p.settle_time_s + n_per * period * 1.001 + 2 * p.time_step_s, p.settle_time_s


def run_speed_case(case: dict) -> dict:
    """Steady running at one speed (module-level and picklable for :func:`continuum.shared.sweep.run_cases`).

    Parameters
    ----------
    case : dict
        ``speed_mph`` (required); optional ``time_step_s``, ``settle_time_s``, ``window_min_s``,
        ``release_force_n``, ``seat_stiffness_factor``, ``spectral_radius``, ``damping_ratio``,
        ``bending_stiffness_nm_per_rad``, ``progress``, ``sprocket_delay_s`` (phase perturbation:
        the run and its steady window are lengthened / shifted by it).

    Returns
    -------
    dict
        Plain floats/lists: ``speed_mph``, ``speed_m_s``, ``pitch_passing_hz``, the keys of
        :func:`steady_amplitudes` as lists, ``wall_time_s``, ``simulated_s``, ``time_step_s``.
    """
    speed = check_positive("speed_mph", case["speed_mph"], "mph") * MPH
    over = {k: case[k] for k in ("time_step_s", "settle_time_s", "window_min_s", "release_force_n",
                                 "seat_stiffness_factor", "spectral_radius", "damping_ratio") if k in case}
    p = load_running_parameters().replace(**over) if over else load_running_parameters()
    tr = build_running_track(params=p, bending_stiffness_nm_per_rad=case.get("bending_stiffness_nm_per_rad"))
    duration, start = case_duration_s(speed, p, tr.running_pitch_m)
    delay = float(case.get("sprocket_delay_s", 0.0))
    res = simulate(tr, speed, duration + delay, progress=bool(case.get("progress", False)), sprocket_delay_s=delay,
                   time_step_s=case.get("time_step_s"))   # explicit: as given; else production_time_step_s
    start += delay
    st = steady_amplitudes(res, start)
    out = {"speed_mph": float(case["speed_mph"]), "speed_m_s": float(speed),
           "pitch_passing_hz": float(res.pitch_passing_hz), "time_step_s": float(res.time_step_s),
           "simulated_s": float(duration), "wall_time_s": float(res.wall_time_s),
           "idler_running_adjustment_m": float(res.idler_offset_m)}
    for k, v in st.items():
        out[k] = [float(x) for x in np.atleast_1d(v)]
    out["mean_span_tension_n"] = float(st["mean_span_tension_n"])
    return out
