"""Boundary inputs of the forced circuit and the maps onto them: roadarm motion and polygonal action.

Paper equations: the inhomogeneous boundary conditions (17)-(22) (roadarm constants k_u, k_v of
eqs 17-18, polygonal displacements of eqs 19-22), the polygonal-action amplitude (A11) and the
pitch-passing frequency (23).  The model outputs (mid-span V and dynamic tension of every span)
are named here too, so that every forced-response module reads one list.  Span counts, wheel
names and polygonal sites come from the loop layout (:data:`continuum.shared.layout.LAYOUT`).

Sign conventions (the ONE place they are written down; both models use them)
--------------------------------------------------------------------------------
* Spans are numbered along the circuit: front roadwheel -> span 1 -> idler (wheel 1) -> span 2
  -> roller 1 (wheel 2) -> span 3 -> roller 2 (wheel 3) -> span 4 -> sprocket (wheel 4) -> span 5
  -> rear roadwheel (``data/layout.toml``).  ``S_i`` runs from 0 at the start of span i to
  ``L_i`` at its end.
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
(sprocket), ``U_5(L_5)``, ``V_5(L_5)``: the longitudinal and transverse motion of the two
roadwheels and the transverse motion of every other polygonal site (the wheels the track wraps;
the support rollers are fixed axles).  Roadarm motion and polygonal action are maps onto ``q``
(:func:`roadarm_input_matrix`, :func:`polygonal_phasors`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .shared.errors import TrackvibError, check_band, check_choice, check_finite, check_int, check_nonnegative, \
    check_positive
from .shared.geometry import load_geometry
from .shared.layout import LAYOUT
from .shared.params import load_fig8

#: Number of free spans of the circuit (``data/layout.toml``).
N_SPANS = LAYOUT.n_spans

#: Polygonal-action sites in circuit order (CLI spelling, ``data/layout.toml``).
POLYGONAL_SITES = LAYOUT.polygonal_sites

#: The two roadwheels that bound the upper circuit, CLI spelling (front, rear).
ROADWHEEL_INPUTS = tuple(w.replace("_", "-") for w in LAYOUT.roadwheels)

#: Directions of a roadwheel input: along the end span's tangent (U) or its normal (V).
DIRECTIONS = ("longitudinal", "transverse")


def _wheel(site: str) -> str:
    """Loop-wheel name of a site in CLI spelling (``front-roadwheel`` -> ``front_roadwheel``)."""
    return site.replace("-", "_")


def _input_names() -> tuple:
    """Names of the boundary inputs: U and V of the front roadwheel, V of the sites between the
    roadwheels (idler, sprocket), U and V of the rear roadwheel."""
    front, rear = LAYOUT.roadwheels
    inner = tuple(_wheel(s) for s in POLYGONAL_SITES if _wheel(s) not in LAYOUT.roadwheels)
    return (f"{front}_longitudinal_m", f"{front}_transverse_m", *(f"{w}_transverse_m" for w in inner),
            f"{rear}_longitudinal_m", f"{rear}_transverse_m")


#: The prescribed boundary displacements q (m), in this order (for the paper's layout:
#: U_1(0), V_1(0), V_1(L_1) = V_2(0) idler, V_4(L_4) = V_5(0) sprocket, U_5(L_5), V_5(L_5)).
INPUTS = _input_names()
N_INPUTS = len(INPUTS)


#: Sprocket conditions of the forced response and the circuit modes: ``free`` (the paper, eqs 13-16:
#: the sprocket turns with its inertia) or ``driven`` (rotation prescribed, as the running multibody's
#: speed-driven sprocket: ``U = 0`` at the sprocket on both adjacent spans).
SPROCKET_CONDITIONS = ("free", "driven")


def held_wheels_for(sprocket: str = "free") -> tuple:
    """Wheel numbers (1-based, :class:`continuum.circuit.SpanChain`) whose rotation is held.

    ``sprocket``: ``"free"`` -> ``()`` (the paper); ``"driven"`` -> the sprocket's wheel number.

    Raises
    ------
    TrackvibError
        One line naming ``sprocket`` and its valid values.
    """
    check_choice("sprocket", sprocket, SPROCKET_CONDITIONS)
    return () if sprocket == "free" else (LAYOUT.upper_wheels.index(LAYOUT.sprocket) + 1,)


def input_index(wheel: str, direction: str) -> int:
    """Index in :data:`INPUTS` of the ``direction`` motion of loop wheel ``wheel``."""
    return INPUTS.index(f"{wheel}_{direction}_m")


#: Polygonal-action site -> the boundary input it drives (its transverse displacement).
POLYGONAL_INPUT = {site: input_index(_wheel(site), "transverse") for site in POLYGONAL_SITES}

#: CLI input/direction -> boundary input index.
HARMONIC_INPUT = {(road, direction): input_index(_wheel(road), direction)
                  for road in ROADWHEEL_INPUTS for direction in DIRECTIONS}

#: Inputs of the "vehicle" view of the model: roadarm angles and the polygonal sites.
VEHICLE_INPUTS = ("roadarm_front_rad", "roadarm_rear_rad") + tuple(f"polygonal_{_wheel(s)}_m"
                                                                   for s in POLYGONAL_SITES)


def prescribed_span_ends() -> tuple:
    """The span ends each boundary input prescribes, in :data:`INPUTS` order (eqs 17-22).

    Returns
    -------
    tuple of tuples of (span, end, component)
        ``span`` 1..n, ``end`` ``"start"`` (S = 0) or ``"end"`` (S = L), ``component`` ``"U"`` or
        ``"V"``; the input of a wheel between two spans prescribes V at both (``V_i(L_i) = V_{i+1}(0)``).
    """
    front, rear = LAYOUT.roadwheels
    ends = {f"{front}_longitudinal_m": ((1, "start", "U"),), f"{front}_transverse_m": ((1, "start", "V"),),
            f"{rear}_longitudinal_m": ((N_SPANS, "end", "U"),), f"{rear}_transverse_m": ((N_SPANS, "end", "V"),)}
    for name in INPUTS:
        if name not in ends:   # a wheel between spans: V at the end of one and the start of the next
            arriving, leaving = LAYOUT.spans_over(name[:-len("_transverse_m")])
            ends[name] = ((arriving, "end", "V"), (leaving, "start", "V"))
    return tuple(ends[name] for name in INPUTS)


def output_names() -> tuple:
    """Names of the model outputs: mid-span V of every span (m), then the dynamic tension of every span (N)."""
    return tuple(f"span{i}_midspan_transverse_m" for i in LAYOUT.spans) + tuple(
        f"span{i}_dynamic_tension_n" for i in LAYOUT.spans)


# ----------------------------------------------------------------------------- roadarm inputs
def harmonic_input_index(input: str, direction: str) -> int:
    """Boundary-input index for a harmonic roadwheel input (``front-roadwheel``/``rear-roadwheel``,
    ``longitudinal`` = along the end span's tangent, ``transverse`` = along its normal)."""
    check_choice("input", input, ROADWHEEL_INPUTS)
    check_choice("direction", direction, DIRECTIONS)
    return HARMONIC_INPUT[(input, direction)]


def roadarm_input_matrix(k_u1: float, k_v1: float, k_u5: float, k_v5: float) -> np.ndarray:
    """Map ``[alpha_1, alpha_5]`` (rad) onto the six boundary inputs q (m), eqs (17)-(18).

    Returns
    -------
    ndarray, shape (6, 2)
        ``q = G @ [alpha_1, alpha_5]``; the k's are in m/rad.
    """
    front, rear = LAYOUT.roadwheels
    g = np.zeros((N_INPUTS, 2))
    g[input_index(front, "longitudinal"), 0] = check_finite("k_u1", k_u1, "m/rad")
    g[input_index(front, "transverse"), 0] = check_finite("k_v1", k_v1, "m/rad")
    g[input_index(rear, "longitudinal"), 1] = check_finite("k_u5", k_u5, "m/rad")
    g[input_index(rear, "transverse"), 1] = check_finite("k_v5", k_v5, "m/rad")
    return g


def _geometry(geometry):
    return load_geometry() if geometry is None else geometry


def roadarm_matrix_from_geometry(geometry=None) -> np.ndarray:
    """:func:`roadarm_input_matrix` with the k_u, k_v of the track geometry (eqs 17-18)."""
    geometry = _geometry(geometry)
    return roadarm_input_matrix(geometry.k_u1, geometry.k_v1, geometry.k_u5, geometry.k_v5)


# ----------------------------------------------------------------------------- polygonal action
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
    """Polygonal action at the sites (circuit order :data:`POLYGONAL_SITES`).

    Attributes
    ----------
    radius_m : tuple of float
        Wheel radius at each site (front roadwheel, idler, sprocket, rear roadwheel), m.
    distance_m : tuple of float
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


def polygonal_sites_from_geometry(geometry=None) -> PolygonalSites:
    """Polygonal-action sites of the track geometry (radii and fractional pitch counts)."""
    geometry = _geometry(geometry)
    radii = tuple(geometry.wheel_radius(_wheel(site)) for site in POLYGONAL_SITES)
    counts = np.concatenate([[0.0], np.cumsum(geometry.site_pitch_counts)])
    return PolygonalSites.from_pitch_counts(radii, counts, geometry.pitch_length_m)


def vehicle_input_matrix(geometry=None) -> np.ndarray:
    """Map the :data:`VEHICLE_INPUTS` (alpha_1, alpha_5 in rad; the polygonal-site
    displacements in m) onto the six boundary inputs: ``q = T @ u``, shape (6, 6).

    The polygonal displacement at a roadwheel adds to that roadwheel's transverse input
    (eqs 17-22 prescribe V_1(0) = k_v1 alpha_1 + k_pfr cos(...)).
    """
    t = np.zeros((N_INPUTS, len(VEHICLE_INPUTS)))
    t[:, :2] = roadarm_matrix_from_geometry(geometry)
    for k, site in enumerate(POLYGONAL_SITES):
        t[POLYGONAL_INPUT[site], 2 + k] = 1.0
    return t


# ----------------------------------------------------------------------------- excitation checks
def check_amplitude(value) -> float:
    """Input amplitude: finite and >= 0 (m)."""
    return check_nonnegative("amplitude", value, "m")


def default_amplitude(value=None) -> float:
    """Validated amplitude (m); None gives the Fig 8 amplitude of ``data/excitations.toml``."""
    if value is None:
        value = load_fig8().amplitude_m
    return check_amplitude(value)


def check_frequencies(fmin, fmax, points) -> np.ndarray:
    """Validate a band and point count; return the frequency grid (Hz)."""
    lo, hi = check_band(fmin, fmax)
    n = check_int("points", points, 2)
    return np.linspace(lo, hi, n)


def check_speed_range(vmin_mph, vmax_mph, points) -> np.ndarray:
    """Validate a speed range (mph, both > 0, vmin < vmax) and point count; return speeds (mph)."""
    lo = check_positive("vmin-mph", vmin_mph, "mph")
    hi = check_positive("vmax-mph", vmax_mph, "mph")
    if lo >= hi:
        raise TrackvibError(f"vmin-mph must be < vmax-mph (0 < vmin-mph < vmax-mph), got {lo:g} >= {hi:g}")
    n = check_int("points", points, 2)
    return np.linspace(lo, hi, n)


# ----------------------------------------------------------------------------- support-roller sites
def roller_kink_amplitude(kink_rad, pitch_length_m):
    """Amplitude of the chain-height change over a support roller, m.

    Links resting on a roller alternate pin-on-top and link-on-top; with the run kinked by
    ``kappa`` over the roller the pin path rises and falls by ``(L_p / 2) tan(kappa / 2)`` peak to
    peak once per pitch passed, taken here as a harmonic of amplitude ``(L_p / 4) tan(kappa / 2)``
    at the pitch-passing frequency (23) (as (A11) is for the wrapped wheels).  0 for a straight run.
    """
    k = np.asarray(kink_rad, dtype=float)
    if np.any(~np.isfinite(k)) or np.any(k < 0) or np.any(k >= np.pi):
        raise TrackvibError(f"roller kink must lie in [0, pi) (in rad), got {kink_rad!r}")
    return check_positive("pitch length", pitch_length_m, "m") / 4.0 * np.tan(k / 2.0)


@dataclass(frozen=True)
class RollerSites:
    """Polygonal action at the support rollers (``LAYOUT.rollers`` order).

    Attributes
    ----------
    kink_rad : tuple of float
        Static kink (wrap angle) of the run over each roller, rad.
    distance_m : tuple of float
        Track length along the circuit from the front-roadwheel site to the point where the run
        meets each roller (end of the arriving span), m.
    pitch_length_m : float
    """

    kink_rad: tuple
    distance_m: tuple
    pitch_length_m: float

    @property
    def names(self) -> tuple:
        """Input names of the roller sites (appended after :data:`INPUTS`)."""
        return tuple(f"{r}_transverse_m" for r in LAYOUT.rollers)

    def phasors(self, pitch_length_m=None) -> np.ndarray:
        """Complex amplitudes ``k_r e^{i 2 pi frac(n_r)}`` of the roller inputs, m."""
        p = self.pitch_length_m if pitch_length_m is None else pitch_length_m
        n = np.asarray(self.distance_m) / p
        return roller_kink_amplitude(np.asarray(self.kink_rad), p) * np.exp(2j * np.pi * (n - np.floor(n)))


def static_roller_kinks(params, geometry=None) -> tuple:
    """Static kink of the sagged run over each support roller, rad.

    The chord-tangent geometry turns the run by the roller's wrap angle; the sagged spans on either
    side meet the roller with their parabola end slopes ``K_i L_i / 2`` (both bend the run the same
    way), so ``kappa = theta_wrap + (K_a L_a + K_b L_b) / 2`` with ``K_i = rho g cos(theta_i) / P0``
    (paper values: 4.62 deg / 4.95 deg; the multibody's static pitch directions next to the roller
    pins give 4.38 / 4.71 deg, half a pitch in from the contact, i.e. minus K L_p / 2 per side).
    """
    geometry = _geometry(geometry)
    weight, p0 = params.track.weight_n_per_m, params.static_tension_n
    out = []
    for roller in LAYOUT.rollers:
        a, b = LAYOUT.spans_over(roller)
        end_slopes = sum(weight * np.cos(params.span_inclinations_rad[i - 1]) / p0 * params.span_lengths_m[i - 1] / 2
                         for i in (a, b))
        out.append(float(geometry.wrap_angles_rad[geometry.wheel_names.index(roller)] + end_slopes))
    return tuple(out)


def roller_sites_from_geometry(geometry=None, kink_rad=None, params=None) -> RollerSites:
    """Roller sites of the track geometry: kinks ``kink_rad``, else :func:`static_roller_kinks` of
    ``params`` (else the bare wrap angles); distances from the segment lengths (spans and wrap arcs
    in loop order)."""
    geometry = _geometry(geometry)
    seg = np.asarray(geometry.segment_lengths_m)
    distances = []
    for roller in LAYOUT.rollers:
        k = geometry.wheel_names.index(roller)          # loop index; segment 2k - 1 is span k's
        distances.append(float(seg[:2 * k - 1].sum()))
    if kink_rad is not None:
        kinks = tuple(float(x) for x in kink_rad)
    elif params is not None:
        kinks = static_roller_kinks(params, geometry)
    else:
        kinks = tuple(geometry.wrap_angles_rad[geometry.wheel_names.index(r)] for r in LAYOUT.rollers)
    return RollerSites(kinks, tuple(distances), geometry.pitch_length_m)
