"""Pitch-plane tracked vehicle in exudyn: roadarm histories alpha_1(t), alpha_5(t) of the bump course.

The paper (sec 4.4.3, Figs 10-11) drove its track model through the roadarm boundary conditions
(17)-(18) with front and rear roadarm motions computed by an external tracked-vehicle code over a
bump course.  This module generates those histories with an exudyn multibody model:

* hull: one rigid body (half the sprung mass and half the pitch inertia: one side of a
  symmetric vehicle), bounce and pitch free, forward position held by a constraint (the road
  moves under the vehicle at the constant speed V, which is equivalent to driving at V);
* seven trailing roadarms (one rigid body each, roadwheel mass lumped at the wheel centre),
  pinned to the hull by stiff preloaded spring pins (``CartesianSpringDamper``, 1e9 N/m: unlike an
  ideal ``RevoluteJoint2D`` they carry the arms' load stiffness into exudyn's linearisation, which
  the frequency checks need); each torsion bar is a ``CoordinateSpringDamper``
  between the hull's and the arm's rotation coordinates, preloaded so that the geometry of
  ``data/geometry.toml`` is the static equilibrium; rotary dampers where the vehicle has them;
* wheel-terrain contact: a unilateral penalty spring-damper per roadwheel acting vertically at
  the wheel centre against the **wheel-radius filtered** road (:mod:`multibody.terrain`).  It is
  a ``CoordinateSpringDamper`` between a ground coordinate and the wheel's vertical coordinate
  with the spring-force user function ``max(0, k p + c p_t)`` (penetration p), compiled as an
  exudyn symbolic (C++) user function (:func:`contact_force_python` is the same law in Python).
  The road height under each wheel and its rate are evaluated once per time step (pre-step
  function) at the wheel's predicted end-of-step position from an exact envelope table and passed
  through the connector's offset; the contact law itself is evaluated inside the Newton
  iteration, so lift-off and touch-down are implicit.  Why this
  choice: the filtered profile of a rigid wheel is exactly what a point follower on c(x) sees,
  the vertical force through the wheel centre keeps the frictionless contact of the paper's
  track-on-pavement case simple, and one vectorised terrain lookup per step is cheap.  The
  track itself is not modelled (no bridging).
* time integration: exudyn generalized-alpha, fixed step (``data/vehicle.toml`` ``[solver]``).

Sign convention (used by the continuum forcing of eqs (17)-(18))
----------------------------------------------------------------
``alpha`` of a roadarm is its rotation **relative to the hull**, measured from the static
equilibrium, **positive when the roadwheel moves UP relative to the hull** (jounce), rad.  For a
small alpha the wheel centre moves by l_arm * alpha along ``o`` = the unit vector perpendicular to
the arm (``continuum.shared.geometry.TrackGeometry.roadarm_motion_directions``); with the trailing arms
of the geometry o points up and rearward.  alpha_front is station 1 (front roadwheel, alpha_1 of
the paper), alpha_rear is station 7 (rear roadwheel, alpha_5 of the paper).
Hull bounce is positive up (m), hull pitch positive nose-up (rad), both from static equilibrium.
Frame: x forward (direction of travel), y up, origin on the ground below the static front wheel.
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive, check_range
from continuum.shared.params import BumpCourse, load_bump_course, load_track
from continuum.shared.tables import table

from .terrain import TerrainProfile, bump_course_profile

VEHICLE_FILE = "vehicle.toml"
#: roadarm pivot pins: stiff spring connectors (numerical device, not vehicle data): the pin
#: deflection under the ~36 kN static arm load is 36 um, the pin mode (~400 Hz) is far above the
#: hull and wheel-hop modes and is damped by the pin damper and the integrator
PIVOT_STIFFNESS_N_PER_M = 1.0e9
PIVOT_DAMPING_N_S_PER_M = 2.0e4


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class VehicleParameters:
    """One side of the pitch-plane vehicle (SI units; frame in the module docstring).

    Parameters
    ----------
    hull_mass_kg : float
        Half of the sprung mass (one side), kg.
    hull_pitch_inertia_kg_m2 : float
        Half of the hull pitch inertia about the centre of gravity, kg m^2.
    hull_cg_m : (float, float)
        Static position of the hull centre of gravity, m.
    roadwheel_centres_m : tuple of (x, y)
        Static roadwheel centres, front to rear, m.
    roadarm_pivots_m : tuple of (x, y)
        Roadarm pivots on the hull, one per station, m.
    roadwheel_radius_m : float
        Rolling radius used for the wheel-radius filter of the road, m.
    station_mass_kg : float
        Mass lumped at each wheel centre (roadwheel + 1/3 roadarm), kg.
    station_inertia_kg_m2 : float
        Polar inertia of each station body about the wheel centre, kg m^2.
    torsion_stiffness_nm_per_rad : float
        Torsion-bar rate at each pivot, N m/rad.
    damper_rates_nm_s_per_rad : tuple of float
        Rotary damper rate per station (0 where there is none), N m s/rad.
    contact_stiffness_n_per_m, contact_damping_n_s_per_m : float
        Wheel-road penalty contact per station, N/m and N s/m.
    gravity_m_s2 : float
        Gravitational acceleration, m/s^2.
    first_obstacle_m : float
        Road abscissa of the first obstacle's foot, measured from the static front wheel, m.
    time_step_s : float
        Largest integration step, s.
    spectral_radius : float
        Generalized-alpha spectral radius at infinity, in [0, 1].
    jounce_travel_m : float
        Roadwheel travel above static before the (not modelled) bump stop, m; reported only.
    """

    hull_mass_kg: float
    hull_pitch_inertia_kg_m2: float
    hull_cg_m: tuple
    roadwheel_centres_m: tuple
    roadarm_pivots_m: tuple
    roadwheel_radius_m: float
    station_mass_kg: float
    station_inertia_kg_m2: float
    torsion_stiffness_nm_per_rad: float
    damper_rates_nm_s_per_rad: tuple
    contact_stiffness_n_per_m: float
    contact_damping_n_s_per_m: float
    gravity_m_s2: float = 9.81
    first_obstacle_m: float = 5.0
    time_step_s: float = 1e-3
    spectral_radius: float = 0.9
    jounce_travel_m: float = 0.381

    def __post_init__(self):
        check_positive("hull_mass_kg", self.hull_mass_kg, "kg")
        check_positive("hull_pitch_inertia_kg_m2", self.hull_pitch_inertia_kg_m2, "kg m^2")
        cg = tuple(float(v) for v in self.hull_cg_m)
        if len(cg) != 2 or not all(math.isfinite(v) for v in cg):
            raise TrackvibError("hull_cg_m must be two finite numbers (x, y) in m")
        object.__setattr__(self, "hull_cg_m", cg)
        wheels = _points("roadwheel_centres_m", self.roadwheel_centres_m)
        pivots = _points("roadarm_pivots_m", self.roadarm_pivots_m)
        check_int("number of roadwheel stations", len(wheels), 2)
        if len(pivots) != len(wheels):
            raise TrackvibError(f"roadarm_pivots_m needs one pivot per roadwheel ({len(wheels)}), got {len(pivots)}")
        for i, (w, p) in enumerate(zip(wheels, pivots), 1):
            if math.hypot(p[0] - w[0], p[1] - w[1]) <= 0 or p[0] == w[0]:
                raise TrackvibError(f"station {i}: the roadarm pivot must differ horizontally from the wheel centre")
        object.__setattr__(self, "roadwheel_centres_m", wheels)
        object.__setattr__(self, "roadarm_pivots_m", pivots)
        check_positive("roadwheel_radius_m", self.roadwheel_radius_m, "m")
        check_positive("station_mass_kg", self.station_mass_kg, "kg")
        check_positive("station_inertia_kg_m2", self.station_inertia_kg_m2, "kg m^2")
        check_positive("torsion_stiffness_nm_per_rad", self.torsion_stiffness_nm_per_rad, "N m/rad")
        dampers = tuple(check_nonnegative(f"damper rate of station {i}", c, "N m s/rad")
                        for i, c in enumerate(self.damper_rates_nm_s_per_rad, 1))
        if len(dampers) != len(wheels):
            raise TrackvibError(f"damper_rates_nm_s_per_rad needs one rate per station ({len(wheels)}), got {len(dampers)}")
        object.__setattr__(self, "damper_rates_nm_s_per_rad", dampers)
        check_positive("contact_stiffness_n_per_m", self.contact_stiffness_n_per_m, "N/m")
        check_nonnegative("contact_damping_n_s_per_m", self.contact_damping_n_s_per_m, "N s/m")
        check_positive("gravity_m_s2", self.gravity_m_s2, "m/s^2")
        check_range("first_obstacle_m", self.first_obstacle_m, -1e9, 1e9, unit="m")
        check_range("time_step_s", self.time_step_s, 0.0, 0.01, low_open=True, high_open=False, unit="s")
        check_range("spectral_radius", self.spectral_radius, 0.0, 1.0, high_open=False)
        check_positive("jounce_travel_m", self.jounce_travel_m, "m")
        if self.static_arm_load_n <= 0:
            raise TrackvibError("the hull weight must load the roadarms (static arm load <= 0)")

    # -------------------------------------------------------------- derived static quantities
    @property
    def station_count(self) -> int:
        """Number of roadwheel stations (per side)."""
        return len(self.roadwheel_centres_m)

    @property
    def arm_vectors_m(self) -> np.ndarray:
        """Pivot -> wheel-centre vectors (r_x, r_y) per station, m (static, hull level)."""
        return np.array(self.roadwheel_centres_m) - np.array(self.roadarm_pivots_m)

    @property
    def arm_signs(self) -> np.ndarray:
        """s_i = sign(r_x): alpha_i = s_i * (arm rotation - hull rotation) is positive for wheel up."""
        return np.sign(self.arm_vectors_m[:, 0])

    @property
    def static_arm_load_n(self) -> float:
        """Net upward force N on each roadarm at static equilibrium (hull weight / stations), N."""
        return self.hull_mass_kg * self.gravity_m_s2 / self.station_count

    @property
    def static_wheel_load_n(self) -> float:
        """Road reaction on each roadwheel at static equilibrium, N."""
        return self.static_arm_load_n + self.station_mass_kg * self.gravity_m_s2

    @property
    def static_contact_deflection_m(self) -> float:
        """Static penalty-contact deflection of each wheel, m."""
        return self.static_wheel_load_n / self.contact_stiffness_n_per_m

    @property
    def static_torsion_torques_nm(self) -> np.ndarray:
        """Torque of each torsion bar on its arm at static equilibrium (CCW positive), N m."""
        return -self.static_arm_load_n * self.arm_vectors_m[:, 0]


def _points(name, pts) -> tuple:
    out = []
    for p in pts:
        q = tuple(float(v) for v in p)
        if len(q) != 2 or not all(math.isfinite(v) for v in q):
            raise TrackvibError(f"{name}: every point must be two finite numbers (x, y) in m, got {p!r}")
        out.append(q)
    return tuple(out)


@lru_cache(maxsize=None)
def load_vehicle() -> VehicleParameters:
    """The vehicle of ``data/vehicle.toml`` on the track geometry of ``data/geometry.toml``.

    Derived here (documented in the data file): the lumped station mass, the track mass
    (track density x loop length), the sprung mass, the centre of gravity above the centroid of
    the roadwheel centres, and the pivots of stations 2-6 (the front roadarm's length and angle).
    """
    from continuum.shared.geometry import load_geometry

    hull, station = table(VEHICLE_FILE, "hull"), table(VEHICLE_FILE, "station")
    course, solver = table(VEHICLE_FILE, "course"), table(VEHICLE_FILE, "solver")
    geo = load_geometry()
    wheels = np.array(geo.roadwheel_centres_m, dtype=float)
    n = len(wheels)
    front_arm = np.array(geo.roadarm_pivots_m[0]) - np.array(geo.roadwheel_centres_m[0])
    rear_arm = np.array(geo.roadarm_pivots_m[1]) - np.array(geo.roadwheel_centres_m[-1])
    wheel_to_pivot = [front_arm] * (n - 1) + [rear_arm]
    pivots = [tuple(w + a) for w, a in zip(wheels, wheel_to_pivot)]

    station_mass = float(station["roadwheel_mass_kg"]) + float(station["roadarm_mass_kg"]) / 3.0
    track_mass_per_side = load_track().density_kg_per_m * geo.loop_length_m
    combat = check_positive("hull.combat_mass_kg", hull["combat_mass_kg"], "kg")
    sprung = combat - 2.0 * track_mass_per_side - 2.0 * n * station_mass
    k_gyr = check_positive("hull.pitch_radius_of_gyration_m", hull["pitch_radius_of_gyration_m"], "m")
    damper_stations = [check_int("station.damper_stations entry", s, 1, n) for s in station["damper_stations"]]
    rate = float(station["damper_rate_nm_s_per_rad"])
    dampers = tuple(rate if (i + 1) in damper_stations else 0.0 for i in range(n))
    return VehicleParameters(
        hull_mass_kg=sprung / 2.0,
        hull_pitch_inertia_kg_m2=sprung * k_gyr ** 2 / 2.0,
        hull_cg_m=(float(np.mean(wheels[:, 0])), float(hull["cg_height_m"])),
        roadwheel_centres_m=tuple(map(tuple, wheels)),
        roadarm_pivots_m=tuple(pivots),
        roadwheel_radius_m=geo.roadwheel_radius_m,
        station_mass_kg=station_mass,
        station_inertia_kg_m2=station["station_inertia_kg_m2"],
        torsion_stiffness_nm_per_rad=station["torsion_bar_stiffness_nm_per_rad"],
        damper_rates_nm_s_per_rad=dampers,
        contact_stiffness_n_per_m=station["contact_stiffness_n_per_m"],
        contact_damping_n_s_per_m=station["contact_damping_n_s_per_m"],
        gravity_m_s2=load_track().gravity_m_s2,
        first_obstacle_m=course["first_obstacle_m"],
        time_step_s=solver["time_step_s"],
        spectral_radius=solver["spectral_radius"],
        jounce_travel_m=station["jounce_travel_m"],
    )


# ----------------------------------------------------------------------------- hand calculation
def suspension_rates_n_per_m(p: VehicleParameters) -> np.ndarray:
    """Vertical rate of each torsion-bar roadarm at the wheel centre, N/m.

    k_v = (k_theta + N r_y) / r_x^2 with (r_x, r_y) the pivot->wheel vector and N the static arm
    load: the torsion-bar rate through the horizontal lever r_x plus the load (geometric) term of
    a preloaded arm whose lever changes as it rotates (negative for a wheel below its pivot).
    """
    r = p.arm_vectors_m
    return (p.torsion_stiffness_nm_per_rad + p.static_arm_load_n * r[:, 1]) / r[:, 0] ** 2


def hand_hull_matrices(p: VehicleParameters) -> tuple[np.ndarray, np.ndarray]:
    """Hull (bounce y, pitch theta) stiffness and mass matrices from the spring rates and geometry.

    Each station is a vertical spring k_eff = (k_v^-1 + k_c^-1)^-1 (suspension in series with the
    contact) at the wheel's distance d_i = x_wheel - x_cg ahead of the centre of gravity.  The
    preloaded arms add load (geometric) terms, derived from the torsion-bar energy with the wheel
    held on rigid ground (r = pivot->wheel vector, w = cg->wheel vector, N = static arm load):

        K_yy = sum k_eff
        K_yt = sum k_eff d - N sum r_y / r_x                   (the wheels slide along the road)
        K_tt = sum k_eff d^2 + N sum (w_y - 2 r_y d / r_x)     (w_y < 0: 'inverted pendulum')

    The station masses move horizontally with the hull (the wheel follows the road, the arm
    swings): dx/dy = r_y / r_x, dx/dtheta = -w_y + r_y d / r_x, which adds
    m_s [dx/dq_a dx/dq_b] to the hull mass matrix diag(m, J).  Vertical station motion (a few %
    of the hull's) and the pin compliance are neglected.
    """
    k_v = suspension_rates_n_per_m(p)
    k_eff = 1.0 / (1.0 / k_v + 1.0 / p.contact_stiffness_n_per_m)
    w = np.array(p.roadwheel_centres_m) - np.array(p.hull_cg_m)
    r = p.arm_vectors_m
    d = w[:, 0]
    load = p.static_arm_load_n
    lean = r[:, 1] / r[:, 0]
    k_yy = np.sum(k_eff)
    k_yt = np.sum(k_eff * d) - load * np.sum(lean)
    k_tt = np.sum(k_eff * d * d) + load * np.sum(w[:, 1] - 2.0 * lean * d)
    dx_dy, dx_dt = lean, -w[:, 1] + lean * d
    m = p.station_mass_kg
    mass = np.array([[p.hull_mass_kg + m * np.sum(dx_dy ** 2), m * np.sum(dx_dy * dx_dt)],
                     [m * np.sum(dx_dy * dx_dt), p.hull_pitch_inertia_kg_m2 + m * np.sum(dx_dt ** 2)]])
    return np.array([[k_yy, k_yt], [k_yt, k_tt]]), mass


def hand_hull_frequencies_hz(p: VehicleParameters) -> dict:
    """Hull bounce and pitch natural frequencies from :func:`hand_hull_matrices`, Hz.

    det(K - w^2 M) = 0; each root is labelled by its dominant motion (kinetic-energy share).

    Returns
    -------
    dict with ``bounce_hz``, ``pitch_hz``, ``bounce_stiffness_n_per_m``, ``pitch_stiffness_nm_per_rad``.
    """
    import scipy.linalg

    stiff, mass = hand_hull_matrices(p)
    vals, vecs = scipy.linalg.eigh(stiff, mass)
    omegas = np.sqrt(vals)
    share_bounce = vecs[0] ** 2 * mass[0, 0] / (vecs[0] ** 2 * mass[0, 0] + vecs[1] ** 2 * mass[1, 1])
    ib = int(np.argmax(share_bounce))
    return {"bounce_hz": float(omegas[ib] / (2 * math.pi)), "pitch_hz": float(omegas[1 - ib] / (2 * math.pi)),
            "bounce_stiffness_n_per_m": float(stiff[0, 0]), "pitch_stiffness_nm_per_rad": float(stiff[1, 1])}


def hand_static_sag_m(p: VehicleParameters, extra_force_n: float) -> tuple[float, float]:
    """Hull sinkage (m, positive down) and pitch (rad, nose-up) under an extra downward force at
    the centre of gravity, linear in the force (:func:`hand_hull_matrices`)."""
    stiff, _ = hand_hull_matrices(p)
    y, theta = np.linalg.solve(stiff, np.array([-float(extra_force_n), 0.0]))
    return float(-y), float(theta)


# ----------------------------------------------------------------------------- road lookup table
class RoadTable:
    """Exact wheel-radius filtered road sampled on a fine grid for per-step lookups.

    The envelope (:meth:`TerrainProfile.filtered_height_and_slope`, exact) is tabulated every
    ``step_m``; lookups interpolate linearly.  Interpolation error of the height is at most
    step^2 / (8 R) on the circular arcs (0.4 um for 1 mm and R = 0.32 m) and at most
    step * (slope jump) / 4 within one grid step of the envelope's corners (the concave ramp feet:
    0.13 mm for 1 mm and the 6 in / 0.3 m ramp, over 0.2 ms of travel at 11 mph); the slope is
    smeared over that one grid step.
    """

    def __init__(self, profile: TerrainProfile, radius_m: float, x_min_m: float, x_max_m: float,
                 step_m: float = 1e-3):
        check_positive("road table step_m", step_m, "m")
        if not x_max_m > x_min_m:
            raise TrackvibError("road table needs x_max_m > x_min_m (m)")
        count = int(math.ceil((x_max_m - x_min_m) / step_m)) + 1
        self.x0 = float(x_min_m)
        self.step = float(step_m)
        grid = self.x0 + self.step * np.arange(count)
        # evaluate in chunks to bound memory
        heights, slopes = np.empty(count), np.empty(count)
        for start in range(0, count, 200_000):
            sl = slice(start, min(count, start + 200_000))
            heights[sl], slopes[sl] = profile.filtered_height_and_slope(grid[sl], radius_m)
        self.grid = grid
        self.height = heights
        self.slope = slopes
        self._packed = heights + 1j * slopes

    def lookup(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Filtered height (m) and slope (-) at positions ``x`` (held constant beyond the table)."""
        return np.interp(x, self.grid, self.height), np.interp(x, self.grid, self.slope)

    def lookup_complex(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Same as :meth:`lookup` in one interpolation pass (height + i slope)."""
        z = np.interp(x, self.grid, self._packed)
        return z.real, z.imag


# ----------------------------------------------------------------------------- the exudyn model
@dataclass
class VehicleModel:
    """An assembled exudyn pitch-plane vehicle (see :func:`build_vehicle`)."""

    params: VehicleParameters
    SC: object
    mbs: object
    hull_node: int
    arm_nodes: list
    hull_body: int
    contact_objects: list
    torsion_objects: list
    joint_objects: list
    speed_m_s: float
    road: RoadTable | None
    hull_force_load: int = -1
    symbolic_contact: object = None
    simulated: bool = False

    def station_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """ODE2 indices of (x, y, phi) of the hull and of each arm body (for state vectors)."""
        idx_h = np.array(self.mbs.systemData.GetNodeLTGODE2(self.hull_node))
        idx_a = np.array([self.mbs.systemData.GetNodeLTGODE2(nd) for nd in self.arm_nodes])
        return idx_h, idx_a


def contact_force_python(mbs, t, item, deltaL, deltaL_t, stiffness, damping, offset):
    """Unilateral penalty contact of a roadwheel (spring-force user function, N).

    ``deltaL`` = wheel-centre rise from static (m), ``offset`` = delta0 + road rise + (c/k) * road
    rate (set each step), so that k (offset - deltaL) - c deltaL_t = k p + c p_t with the
    penetration p = delta0 + road rise - wheel rise.  Compressive only (no adhesion); the returned
    value is the connector force (the wheel is pushed up by -return).
    """
    force = stiffness * (offset - deltaL) - damping * deltaL_t
    return -force if force > 0.0 else 0.0


def _contact_force_symbolic(mbs, t, item, deltaL, deltaL_t, stiffness, damping, offset):
    import exudyn as exu

    force = stiffness * (offset - deltaL) - damping * deltaL_t
    return -exu.symbolic.max(force, 0.0)


def _use_symbolic_contact(mbs, contacts):
    from exudyn.utilities import CreateSymbolicUserFunction

    sym = CreateSymbolicUserFunction(mbs, _contact_force_symbolic, "springForceUserFunction", contacts[0])
    for obj in contacts:
        mbs.SetObjectParameter(obj, "springForceUserFunction", sym)
    return sym  # the handle must outlive the system (kept by the VehicleModel)


def build_vehicle(params: VehicleParameters | None = None, profile: TerrainProfile | None = None,
                  speed_m_s: float = 0.0, duration_s: float = 0.0, extra_hull_force_n: float = 0.0,
                  hull_start_offset=(0.0, 0.0), symbolic_contact: bool = True) -> VehicleModel:
    """Assemble the exudyn model of :class:`VehicleParameters` on a road.

    The reference configuration is the static equilibrium on flat road (the geometry of
    ``data/geometry.toml``): torsion-bar preloads and contact deflections are set from the static
    loads, so the model starts at rest in equilibrium.

    Parameters
    ----------
    params : VehicleParameters, optional
        Default :func:`load_vehicle`.
    profile : TerrainProfile, optional
        Road under the vehicle, road abscissa 0 at the static front wheel; ``None`` = flat road.
    speed_m_s : float
        Constant forward speed V, m/s (>= 0).
    duration_s : float
        Time span the road table must cover, s.
    extra_hull_force_n : float
        Additional downward force at the hull centre of gravity (static-sag checks), N.
    hull_start_offset : (float, float)
        Initial hull (bounce m, pitch rad) offset from equilibrium (statics checks).
    symbolic_contact : bool
        Evaluate the contact law as an exudyn symbolic (C++) user function instead of Python
        (same law, :func:`contact_force_python`; about 2x faster overall).
    """
    import exudyn as exu
    import exudyn.itemInterface as ei

    p = load_vehicle() if params is None else params
    speed = check_nonnegative("speed_m_s", speed_m_s, "m/s")
    duration = check_nonnegative("duration_s", duration_s, "s")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = p.gravity_m_s2
    cg = np.array(p.hull_cg_m)

    ground = mbs.AddObject(ei.ObjectGround())
    ground_node = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground_coord = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))

    dy0, dth0 = (float(v) for v in hull_start_offset)
    hull_node = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[cg[0], cg[1], 0.0],
                                               initialCoordinates=[0.0, dy0, dth0],
                                               initialVelocities=[0.0, 0.0, 0.0]))
    hull_body = mbs.AddObject(ei.ObjectRigidBody2D(mass=p.hull_mass_kg,
                                                   inertia=p.hull_pitch_inertia_kg_m2,
                                                   nodeNumber=hull_node))
    m_hull_mass = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=hull_body))
    mbs.AddLoad(ei.LoadMassProportional(markerNumber=m_hull_mass, loadVector=[0.0, -g, 0.0]))
    m_hull_x = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=hull_node, coordinate=0))
    m_hull_rot = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=hull_node, coordinate=2))
    mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[m_ground_coord, m_hull_x]))
    hull_force_load = -1
    if extra_hull_force_n:
        m_hull_pos = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=hull_body, localPosition=[0.0, 0.0, 0.0]))
        hull_force_load = mbs.AddLoad(ei.LoadForceVector(markerNumber=m_hull_pos,
                                                         loadVector=[0.0, -float(extra_hull_force_n), 0.0]))

    k_c, c_c = p.contact_stiffness_n_per_m, p.contact_damping_n_s_per_m
    delta0 = p.static_contact_deflection_m

    arm_nodes, contacts, torsions, joints = [], [], [], []
    torques = p.static_torsion_torques_nm
    for i, (w, piv) in enumerate(zip(p.roadwheel_centres_m, p.roadarm_pivots_m)):
        # hull offset moves the arms rigidly with the hull
        rel = np.array(w) - cg
        rot = np.array([[math.cos(dth0), -math.sin(dth0)], [math.sin(dth0), math.cos(dth0)]])
        start = rot @ rel - rel + np.array([0.0, dy0])
        node = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[w[0], w[1], 0.0],
                                              initialCoordinates=[start[0], start[1], dth0],
                                              initialVelocities=[0.0, 0.0, 0.0]))
        body = mbs.AddObject(ei.ObjectRigidBody2D(mass=p.station_mass_kg,
                                                  inertia=p.station_inertia_kg_m2, nodeNumber=node))
        m_mass = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=body))
        mbs.AddLoad(ei.LoadMassProportional(markerNumber=m_mass, loadVector=[0.0, -g, 0.0]))
        m_hull_piv = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=hull_body,
                                                         localPosition=[piv[0] - cg[0], piv[1] - cg[1], 0.0]))
        m_arm_piv = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body,
                                                        localPosition=[piv[0] - w[0], piv[1] - w[1], 0.0]))
        # the pivot is a stiff spring pin, not an ideal RevoluteJoint2D: exudyn's linearisation then
        # carries the geometric (load) stiffness of the preloaded arms (see hand_hull_frequencies_hz)
        joints.append(mbs.AddObject(ei.CartesianSpringDamper(
            markerNumbers=[m_hull_piv, m_arm_piv], stiffness=[PIVOT_STIFFNESS_N_PER_M] * 2 + [0.0],
            damping=[PIVOT_DAMPING_N_S_PER_M] * 2 + [0.0],
            offset=[0.0, -p.static_arm_load_n / PIVOT_STIFFNESS_N_PER_M, 0.0])))  # preloaded pin
        m_arm_rot = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=2))
        # spring force f = k (dq - offset) + c dq_t acts against dq = phi_arm - phi_hull:
        # torque on the arm = -f = k*offset at equilibrium -> offset = T_static / k
        torsions.append(mbs.AddObject(ei.CoordinateSpringDamper(
            markerNumbers=[m_hull_rot, m_arm_rot], stiffness=p.torsion_stiffness_nm_per_rad,
            damping=p.damper_rates_nm_s_per_rad[i], offset=float(torques[i] / p.torsion_stiffness_nm_per_rad))))
        m_arm_y = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=1))
        # contact: offset = delta0 + road height + (c/k) road rate, set every step (pre-step)
        obj = mbs.AddObject(ei.CoordinateSpringDamper(markerNumbers=[m_ground_coord, m_arm_y],
                                                      stiffness=k_c, damping=c_c, offset=delta0,
                                                      springForceUserFunction=contact_force_python))
        contacts.append(obj)
        arm_nodes.append(node)

    keep = _use_symbolic_contact(mbs, contacts) if symbolic_contact else None
    road = None
    if profile is not None:
        wheel_x = np.array(p.roadwheel_centres_m)[:, 0]
        road = RoadTable(profile, p.roadwheel_radius_m, float(wheel_x.min()) - 1.0,
                         float(wheel_x.max()) + speed * duration + 2.0)
    mbs.Assemble()
    model = VehicleModel(p, SC, mbs, hull_node, arm_nodes, hull_body, contacts, torsions, joints,
                         speed, road, hull_force_load, keep)
    return model


def _simulation_settings(p: VehicleParameters, end_time_s: float, step_s: float, write_period_s: float):
    import exudyn as exu

    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = float(end_time_s)
    ss.timeIntegration.numberOfSteps = int(round(end_time_s / step_s))
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.generalizedAlpha.spectralRadius = p.spectral_radius
    ss.timeIntegration.newton.useModifiedNewton = True
    # forces are 1e4..1e5 N: a residual of 0.1 N is 1e-6 relative; tighter goals only chase
    # round-off of the stiff pins and trigger needless step reductions (results agree to 1e-7 rad)
    ss.timeIntegration.newton.relativeTolerance = 1e-6
    ss.timeIntegration.newton.absoluteTolerance = 1e-1
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = float(write_period_s)
    ss.show.computationTime = False
    ss.show.statistics = False
    return ss


def solve_statics(model: VehicleModel, use_current_as_initial: bool = True) -> np.ndarray:
    """Static equilibrium of the model (on its road at t = 0); returns the ODE2 coordinates.

    If ``use_current_as_initial`` the solved state becomes the initial state, so that a following
    linearisation (``ComputeODE2Eigenvalues``) is about the equilibrium.
    """
    import exudyn as exu

    mbs = model.mbs
    ss = exu.SimulationSettings()
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.newton.relativeTolerance = 1e-10
    ss.staticSolver.newton.absoluteTolerance = 1e-6
    ss.staticSolver.numberOfLoadSteps = 1
    ss.staticSolver.stabilizerODE2term = 0.0
    ss.solution.file.write = False
    ok = mbs.SolveStatic(ss)
    if not ok:
        raise TrackvibError("vehicle statics did not converge; check the vehicle parameters")
    if use_current_as_initial:
        mbs.systemData.SetSystemState(mbs.systemData.GetSystemState(exu.ConfigurationType.Current),
                                      exu.ConfigurationType.Initial)
    return np.array(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current))


def static_state(params: VehicleParameters | None = None, extra_hull_force_n: float = 0.0,
                 hull_start_offset=(0.0, 0.0)) -> dict:
    """Solve the statics on flat road; hull bounce (m, up), pitch (rad), alphas (rad), wheel loads (N)."""
    p = load_vehicle() if params is None else params
    model = build_vehicle(p, None, extra_hull_force_n=extra_hull_force_n, hull_start_offset=hull_start_offset)
    q = solve_statics(model)
    ih, ia = model.station_coordinates()
    alpha = p.arm_signs * (q[ia[:, 2]] - q[ih[2]])
    loads = [model.mbs.GetObjectOutput(obj, _output_type("Force")) for obj in model.contact_objects]
    return {"hull_bounce_m": float(q[ih[1]]), "hull_pitch_rad": float(q[ih[2]]),
            "alpha_rad": alpha, "wheel_loads_n": -np.array(loads, dtype=float)}


def _output_type(name):
    import exudyn as exu
    return getattr(exu.OutputVariableType, name)


def natural_frequencies_hz(params: VehicleParameters | None = None, count: int = 4) -> np.ndarray:
    """Lowest undamped natural frequencies of the vehicle on flat road (exudyn linearisation), Hz.

    Statics first, then ``ComputeODE2Eigenvalues`` about the equilibrium with the joint
    constraints projected out.  The lowest two are hull bounce and pitch, the next ones the
    wheel-hop modes.
    """
    import exudyn as exu

    p = load_vehicle() if params is None else params
    check_int("count", count, 1)
    model = build_vehicle(p, None)
    solve_statics(model)
    ss = exu.SimulationSettings()
    vals, _ = model.mbs.ComputeODE2Eigenvalues(ss, useSparseSolver=False, ignoreAlgebraicEquations=False,
                                               useAbsoluteValues=True)
    vals = np.sort(np.asarray(vals, dtype=float))
    freqs = np.sqrt(np.abs(vals)) / (2 * math.pi)
    freqs = freqs[freqs > 1e-3]  # drop the (near-)zero values of constrained directions
    return freqs[:count]


# ----------------------------------------------------------------------------- time simulation
@dataclass(frozen=True)
class RoadarmHistories:
    """Roadarm and hull histories of a bump-course run (sign conventions: module docstring).

    Attributes
    ----------
    time_s : array
        Sample times, s (uniform, from 0).
    alpha_front_rad, alpha_rear_rad : array
        Roadarm angles alpha_1 (front, station 1) and alpha_5 (rear, last station), rad;
        positive = roadwheel up relative to the hull, zero at static equilibrium.
    alpha_front_rate_rad_s, alpha_rear_rate_rad_s : array
        Their time derivatives (integrator velocities), rad/s.
    alpha_front_accel_rad_s2, alpha_rear_accel_rad_s2 : array
        Their second derivatives (integrator accelerations), rad/s^2.
    hull_bounce_m, hull_pitch_rad : array
        Hull centre-of-gravity bounce (up) and pitch (nose-up) from static equilibrium.
    station_alpha_rad : array, shape (samples, stations)
        Roadarm angles of all stations, front to rear, rad.
    speed_m_s : float
        Forward speed, m/s.
    max_jounce_m : float
        Largest wheel-centre rise relative to the hull over all stations, m.
    jounce_travel_m : float
        Travel to the (not modelled) bump stop, m; compare with ``max_jounce_m``.
    lift_off_fraction : float
        Fraction of (sample, station) pairs with the roadwheel off the road.
    """

    time_s: np.ndarray
    alpha_front_rad: np.ndarray
    alpha_rear_rad: np.ndarray
    alpha_front_rate_rad_s: np.ndarray
    alpha_rear_rate_rad_s: np.ndarray
    alpha_front_accel_rad_s2: np.ndarray
    alpha_rear_accel_rad_s2: np.ndarray
    hull_bounce_m: np.ndarray
    hull_pitch_rad: np.ndarray
    station_alpha_rad: np.ndarray
    speed_m_s: float
    max_jounce_m: float
    jounce_travel_m: float
    lift_off_fraction: float

    @property
    def sample_rate_hz(self) -> float:
        """Output sampling rate, Hz."""
        return float(1.0 / (self.time_s[1] - self.time_s[0])) if self.time_s.size > 1 else float("nan")

    def to_frame(self):
        """The histories as a pandas DataFrame indexed by ``time_s``."""
        import pandas as pd

        cols = {name: getattr(self, name) for name in (
            "alpha_front_rad", "alpha_rear_rad", "alpha_front_rate_rad_s", "alpha_rear_rate_rad_s",
            "alpha_front_accel_rad_s2", "alpha_rear_accel_rad_s2", "hull_bounce_m", "hull_pitch_rad")}
        for j in range(self.station_alpha_rad.shape[1]):
            cols[f"alpha_station{j + 1}_rad"] = self.station_alpha_rad[:, j]
        return pd.DataFrame(cols, index=pd.Index(self.time_s, name="time_s"))


def _step_size(sample_rate_hz: float, max_step_s: float) -> float:
    """Largest step <= max_step_s that divides the sampling period an integer number of times."""
    period = 1.0 / sample_rate_hz
    return period / max(1, math.ceil(period / max_step_s - 1e-9))


def simulate(model: VehicleModel, duration_s: float, sample_rate_hz: float = 1000.0,
             progress: bool = False) -> RoadarmHistories:
    """Integrate a freshly built :class:`VehicleModel` over its road for ``duration_s`` (once).

    The road under each wheel is looked up once per step (pre-step function) at the wheel's
    predicted end-of-step abscissa x_wheel + x_dot h + V (t + h); its rate is slope * (V + x_dot).
    """
    import exudyn as exu
    import exudyn.itemInterface as ei

    duration = check_positive("duration_s", duration_s, "s")
    fs = check_positive("sample_rate_hz", sample_rate_hz, "Hz")
    if fs * duration < 2:
        raise TrackvibError(f"sample_rate_hz x duration_s must give at least 2 samples, got {fs * duration:g}")
    p, mbs = model.params, model.mbs
    if model.simulated:
        raise TrackvibError("this VehicleModel has already been simulated: build a new one per run (build_vehicle)")
    model.simulated = True
    h = _step_size(fs, p.time_step_s)
    speed = model.speed_m_s
    road = model.road
    idx_h, idx_a = model.station_coordinates()
    ix = idx_a[:, 0]
    wheel_x = np.array(p.roadwheel_centres_m)[:, 0]
    contacts = list(model.contact_objects)
    delta0 = p.static_contact_deflection_m
    damp_ratio = p.contact_damping_n_s_per_m / p.contact_stiffness_n_per_m
    set_param = mbs.SetObjectParameter
    if road is not None:
        h0, _ = road.lookup(wheel_x)
        if np.max(np.abs(h0)) > 1e-12:
            raise TrackvibError("the road must be flat (height 0) under the wheels at t = 0")
    from tqdm import tqdm

    bar = tqdm(total=round(duration, 6), unit="s", file=sys.stderr, disable=not progress,
               desc="vehicle bump run", bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}<{remaining}]")
    tick = [0.0]

    last_offsets = [delta0] * len(contacts)
    sys_data = mbs.systemData

    def pre_step(mbs_, t):
        if road is not None:
            vx = sys_data.GetODE2Coordinates_t()[ix]
            x = wheel_x + sys_data.GetODE2Coordinates()[ix] + vx * h + speed * (t + h)
            height, slope = road.lookup_complex(x)
            rate = slope * (speed + vx)
            for i, off in enumerate((delta0 + height + damp_ratio * rate).tolist()):
                if off != last_offsets[i]:  # flat road: nothing to update
                    set_param(contacts[i], "offset", off)
                    last_offsets[i] = off
        if progress and t - tick[0] >= 0.25:
            bar.update(t - tick[0])
            tick[0] = t
        return True

    mbs.SetPreStepUserFunction(pre_step)
    sensors = {}
    for kind in ("Coordinates", "Coordinates_t", "Coordinates_tt"):
        sensors[kind] = [mbs.AddSensor(ei.SensorNode(nodeNumber=nd, storeInternal=True, writeToFile=False,
                                                     outputVariableType=_output_type(kind)))
                         for nd in [model.hull_node] + list(model.arm_nodes)]
    sensors["contact"] = [mbs.AddSensor(ei.SensorObject(objectNumber=obj, storeInternal=True, writeToFile=False,
                                                        outputVariableType=_output_type("Force")))
                          for obj in model.contact_objects]
    mbs.Assemble()
    ss = _simulation_settings(p, duration, h, 1.0 / fs)
    try:
        ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    finally:
        bar.update(max(0.0, duration - tick[0]))
        bar.close()
    if not ok:
        raise TrackvibError("vehicle time integration failed (Newton did not converge)")

    count = int(round(duration * fs)) + 1
    def stacked(kind):
        arrs = [np.asarray(mbs.GetSensorStoredData(s)) for s in sensors[kind]]
        return arrs[0][:count, 0], np.stack([a[:count, 1:] for a in arrs], axis=1)  # (t, node, coord)

    t, q = stacked("Coordinates")
    _, v = stacked("Coordinates_t")
    _, a = stacked("Coordinates_tt")
    sgn = p.arm_signs
    alpha = sgn[None, :] * (q[:, 1:, 2] - q[:, :1, 2])
    alpha_t = sgn[None, :] * (v[:, 1:, 2] - v[:, :1, 2])
    alpha_tt = sgn[None, :] * (a[:, 1:, 2] - a[:, :1, 2])
    forces = np.stack([np.asarray(mbs.GetSensorStoredData(s))[:count, 1] for s in sensors["contact"]], axis=1)
    r = p.arm_vectors_m
    rel = alpha * sgn[None, :]  # relative arm rotation
    jounce = r[None, :, 0] * np.sin(rel) + r[None, :, 1] * (np.cos(rel) - 1.0)
    result = RoadarmHistories(
        time_s=t - t[0], alpha_front_rad=alpha[:, 0], alpha_rear_rad=alpha[:, -1],
        alpha_front_rate_rad_s=alpha_t[:, 0], alpha_rear_rate_rad_s=alpha_t[:, -1],
        alpha_front_accel_rad_s2=alpha_tt[:, 0], alpha_rear_accel_rad_s2=alpha_tt[:, -1],
        hull_bounce_m=q[:, 0, 1], hull_pitch_rad=q[:, 0, 2], station_alpha_rad=alpha,
        speed_m_s=speed, max_jounce_m=float(np.max(jounce)), jounce_travel_m=p.jounce_travel_m,
        lift_off_fraction=float(np.mean(forces >= 0.0)))
    if not all(np.all(np.isfinite(getattr(result, f))) for f in ("alpha_front_rad", "alpha_rear_rad", "hull_bounce_m")):
        raise TrackvibError("vehicle time integration produced non-finite values")
    return result


def roadarm_histories(course: BumpCourse | None = None, duration_s: float | None = None,
                      sample_rate_hz: float = 1000.0, progress: bool = True,
                      params: VehicleParameters | None = None) -> RoadarmHistories:
    """Roadarm histories alpha_1(t), alpha_5(t) of the vehicle driving the bump course.

    At t = 0 the vehicle is at rest in static equilibrium on flat road (bounce, pitch, alpha = 0)
    and already moving at the course speed; the foot of the first (4.5 in) obstacle lies
    ``params.first_obstacle_m`` ahead of the front roadwheel, the obstacles alternate 4.5 in /
    6 in every ``course.obstacle_spacing_m``.  Sign conventions: module docstring (alpha > 0 =
    roadwheel up relative to the hull).

    Parameters
    ----------
    course : BumpCourse, optional
        Course (speed, obstacles, duration); default ``continuum.shared.params.load_bump_course()``.
    duration_s : float, optional
        Simulated time, s; default ``course.duration_s`` (90 s).
    sample_rate_hz : float
        Output sampling rate, Hz (the integration step divides the sampling period).
    progress : bool
        Show a tqdm progress bar on stderr.
    params : VehicleParameters, optional
        Default :func:`load_vehicle`.

    Returns
    -------
    RoadarmHistories
        Nothing is written to disk.
    """
    course = load_bump_course() if course is None else course
    p = load_vehicle() if params is None else params
    duration = course.duration_s if duration_s is None else duration_s
    duration = check_positive("duration_s", duration, "s")
    check_positive("sample_rate_hz", sample_rate_hz, "Hz")
    speed = check_positive("course speed_m_s", course.speed_m_s, "m/s")
    profile = bump_course_profile(course, length_m=speed * duration + 20.0, first_obstacle_m=p.first_obstacle_m)
    model = build_vehicle(p, profile, speed_m_s=speed, duration_s=duration)
    return simulate(model, duration, sample_rate_hz, progress=progress)


def roadarm_psd(hist: RoadarmHistories, segment_s: float = 10.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Welch power spectral densities of alpha_front and alpha_rear, rad^2/Hz.

    Returns (frequency_hz, psd_front, psd_rear); Hann segments of ``segment_s`` (clipped to the
    record), 50 % overlap.
    """
    from scipy.signal import welch

    check_positive("segment_s", segment_s, "s")
    fs = hist.sample_rate_hz
    nper = int(min(hist.time_s.size, max(16, round(segment_s * fs))))
    f, p_front = welch(hist.alpha_front_rad, fs=fs, nperseg=nper)
    _, p_rear = welch(hist.alpha_rear_rad, fs=fs, nperseg=nper)
    return f, p_front, p_rear


def plot_roadarm_histories(hist: RoadarmHistories, fmax_hz: float = 30.0):
    """Fig 10 analog: roadarm angle histories (a) and their power spectral density (b) -> Figure."""
    from matplotlib.figure import Figure

    check_positive("fmax_hz", fmax_hz, "Hz")
    fig = Figure(figsize=(10, 6.5), constrained_layout=True)
    ax_t, ax_f = fig.subplots(2, 1)
    ax_t.plot(hist.time_s, np.degrees(hist.alpha_front_rad), lw=0.8, label=r"front roadarm $\alpha_1$")
    ax_t.plot(hist.time_s, np.degrees(hist.alpha_rear_rad), lw=0.8, alpha=0.8, label=r"rear roadarm $\alpha_5$")
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("roadarm angle (deg, + wheel up)")
    ax_t.set_title(f"(a) bump course at {hist.speed_m_s:.2f} m/s: roadarm angles (exudyn pitch-plane vehicle)")
    ax_t.legend(loc="upper right", fontsize=8)
    ax_t.grid(alpha=0.3)
    f, pf, pr = roadarm_psd(hist)
    keep = (f > 0) & (f <= fmax_hz)
    ax_f.semilogy(f[keep], pf[keep], lw=1.0, label=r"$\alpha_1$")
    ax_f.semilogy(f[keep], pr[keep], lw=1.0, alpha=0.8, label=r"$\alpha_5$")
    ax_f.set_xlabel("frequency (Hz)")
    ax_f.set_ylabel(r"PSD (rad$^2$/Hz)")
    ax_f.set_title("(b) power spectral density (Welch)")
    ax_f.legend(loc="upper right", fontsize=8)
    ax_f.grid(alpha=0.3, which="both")
    return fig
