"""The closed multibody track circuit: ~80 rigid pitches around idler, rollers, sprocket and roadwheels.

The multibody reference for the continuum circuit of paper sec 4 (eqs (13)-(16): wheels free to
rotate with the Table-3 inertias, no slip on the wheels, ends of the upper run at the front and
rear roadwheels, lower run suppressed), built on the geometry of ``data/geometry.toml`` with the
chain builder :mod:`multibody.chain` and linearised with :mod:`multibody.linear`.

Model (choices in ``data/circuit_multibody.toml``)
--------------------------------------------------
* **Pitches.**  The loop is cut into its segments (5 free spans, the wrap arcs on front roadwheel,
  idler, sprocket and rear roadwheel, the ground run); each segment is an open chain
  (:func:`multibody.chain.add_chain`) of an integer number of equal pitches, so the pins sit
  exactly at the tangent points and the free spans have their geometric lengths.  Consecutive
  segments share their end pin through the chain's bushing of a pitch of the mean length
  (:func:`multibody.chain.joint_bushing`: 2 EA/(l_a + l_b); :func:`multibody.chain.join_chains`).
  Each bushing has k = EA / l (loaded pitch l); the rigid pitch is l (1 - P0/EA) long, so at
  tension P0 the pin spacing is l; mass rho * l per pitch (rho per unit loaded length, as the
  continuum's rho per unit static arc length).  A support roller carries one pin at the middle
  of its 2-deg wrap arc.
* **Wheels.**  Idler, rollers, sprocket (:func:`multibody.wheels.add_wheel`): rigid bodies with
  the inertias of ``circuit.wheels`` (Table 3), free to rotate;
  their axles are held by coordinate constraints (locked).  Every wrapped pin is held to its
  wheel by an isotropic bushing (2k) at its reference position: the track moves with the wheel
  while wrapped (no slip).  Note that the wrapped pitches add their own rotary inertia
  (rho * arc * r^2, about 10 kg m^2 on idler and sprocket, much more than Table 3's 0.38/0.41).
* **Roadwheels and lower run.**  Front and rear roadwheels are rigid bodies whose x, y and
  rotation are prescribed by coordinate constraints (roadarm angle -> centre offset by
  :meth:`CircuitModel.roadwheel_offset`; zero for the modes).  Their wrapped pins are held to
  them; the ground-run pins are held to the ground by bushings: the lower run does not vibrate
  (the paper's assumption (3)).
* **Pretension.**  The idler sits on a horizontal slide.  Its offset is iterated
  (:func:`multibody.tensioner.tension_to_target`, secant) until the length-weighted mean static
  tension of the free spans under gravity equals P0 = ``circuit.static_tension_n``, then the
  slide is locked (the offset becomes a fixed constraint offset).
* **Linearisation** about the static state (:func:`multibody.linear.linearized_system`), with the
  wheel axles and the roadwheel coordinates as prescribed (held) coordinates.

Public API
----------
``CircuitOptions`` (multibody-only choices); ``loop_layout(geometry, pitches) -> list[Segment]``;
``build_circuit(circuit=None, options=None, geometry=None) -> CircuitModel`` (``circuit``: the
:class:`~continuum.shared.params.CircuitParameters` the continuum takes, default data/);
``untensioned(circuit=None)`` (P0 = 0 for the stress-free checks, multibody only);
``solve_static(model) -> StaticState`` (``.to_frame()``: tension and sag per span);
``linearize(model) -> LinearSystem``; ``lowest_modes(system, fmax_hz) -> linear.Modes``;
``modes(model, fmax_hz=20.0, system=None) -> CircuitModes`` (``.to_frame()``);
``circuit_modes(circuit=None, options=None, fmax_hz=20.0) -> CircuitModes`` (build + statics + modes);
``span_pin_motion(model, span, shape)``, ``midspan_transverse(model, span, shape)``,
``midspan_dynamic_tension(model, span, shape)`` (sampling of ODE2 vectors at the pins);
``span_pins_and_tension(model, span)``, ``span_end_forces(model, span)``;
``wrapped_track_inertias_kg_m2(model)``, ``continuous_wrapped_inertias_kg_m2(geometry=None)``,
``layout_span_chords(geometry=None)``, ``equivalent_circuit_parameters(model=None, geometry="layout",
...)`` (the continuum parameters of the geometry the multibody realises, for comparisons);
``CircuitModel.roadwheel_offset(side, alpha_rad)`` (roadarm angle -> roadwheel centre offset),
``set_roadarm_angle(model, side, alpha_rad)``, ``prescribe_roadarm(model, side, alpha_of_t)``.

Units: SI throughout (m, N, kg, kg m^2, rad, Hz).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive
from continuum.shared.geometry import TrackGeometry, load_geometry
from continuum.shared.layout import LAYOUT
from continuum.shared.params import CircuitParameters, load_circuit
from continuum.shared.tables import Table, table

from . import chain as ch
from . import linear as li
from . import tensioner as tn
from .wheels import add_wheel

_DATA_FILE = "circuit_multibody.toml"
#: free spans 1..n, the circuit's free wheels and the roadwheels (aliases of data/layout.toml)
SPANS = LAYOUT.spans
WHEELS = LAYOUT.upper_wheels
ROADWHEELS = LAYOUT.roadwheels
ROLLERS = LAYOUT.rollers


def _segments() -> tuple:
    """Loop segments in loop order: free spans, the wrap arcs of the wrapped (non-roller) wheels,
    the rear roadwheel, the lower run, the front roadwheel.  A roller carries the pin between the
    spans it separates."""
    out = []
    for span in SPANS:
        out.append(f"span{span}")
        end = LAYOUT.span_ends(span)[1]
        if end not in ROLLERS and end != LAYOUT.roadwheels[1]:
            out.append(end)
    return (*out, LAYOUT.roadwheels[1], "lower_run", LAYOUT.roadwheels[0])


#: loop segments in loop order (the rollers carry one pin each, between spans 2/3 and 3/4)
SEGMENTS = _segments()


# ----------------------------------------------------------------------------- options
def load_circuit_multibody_defaults() -> Table:
    """Numeric modelling choices of ``data/circuit_multibody.toml`` (keys without ``_source``)."""
    t = table(_DATA_FILE, "circuit_multibody")
    t.require("attachment_stiffness_factor", "wheel_translational_mass_kg", *tn.KEYS)
    return Table(t.numbers(), t.file, t.section)


@dataclass(frozen=True)
class CircuitOptions:
    """Multibody-only choices of the circuit (defaults from ``data/``).

    The physics (P0, EA, rho, g, wheel inertias) is the :class:`CircuitParameters` that the
    continuum takes too; see :func:`build_circuit`.

    Parameters
    ----------
    pitches : int, optional
        Pitch count of the closed loop (default: the geometry's, 78).  Refinement studies use
        2x and 4x (pitch halved, quartered) on the same geometry.
    bending_stiffness_nm_per_rad : float, optional
        Bushing bending stiffness k_t, N m/rad (default data/bushing.toml).
    tensioner : bool
        Run the tensioner iteration (else the loop keeps the reference pre-stretch).
    start_perturbation_m : float
        Random transverse perturbation (m, amplitude) of the free-span pins in the reference
        configuration, to test that statics finds the same equilibrium.
    seed : int
        Seed of the perturbation.
    attachment_stiffness_factor : float, optional
        Stiffness of the bushing that holds a wrapped / ground-run pin, in units of the pitch's
        k = EA / l (default data/circuit_multibody.toml, 2).  For controlled experiments (the
        compliance the attachments add to the track's longitudinal path, issue 15 item 5).
    """

    pitches: int | None = None
    bending_stiffness_nm_per_rad: float | None = None
    tensioner: bool = True
    start_perturbation_m: float = 0.0
    seed: int = 0
    attachment_stiffness_factor: float | None = None

    def __post_init__(self):
        if self.pitches is not None:
            check_int("pitches", self.pitches, 20, 5000)
        if self.bending_stiffness_nm_per_rad is not None:
            check_nonnegative("bending stiffness (k_t)", self.bending_stiffness_nm_per_rad, "N m/rad")
        check_nonnegative("start_perturbation_m", self.start_perturbation_m, "m")
        if self.attachment_stiffness_factor is not None:
            check_positive("attachment_stiffness_factor", self.attachment_stiffness_factor, "")


# ----------------------------------------------------------------------------- layout
@dataclass(frozen=True)
class Segment:
    """One loop segment: reference pins (n+1, 2) of an open chain of n equal pitches.

    ``support`` is None for a free span, a wheel name for a wrap arc / roller, or ``"ground"``.
    ``span`` is the span number (1..5) for free spans, else 0.
    """

    name: str
    pins: np.ndarray
    support: str | None
    span: int
    loaded_pitch_m: float


def _largest_remainder(exact, total, minimum=2):
    exact = np.asarray(exact, float)
    n = np.maximum(np.floor(exact).astype(int), minimum)
    while n.sum() < total:
        rem = exact - n
        n[int(np.argmax(rem))] += 1
    while n.sum() > total:
        rem = exact - n
        cand = np.where(n > minimum, rem, np.inf)
        n[int(np.argmin(cand))] -= 1
    return n


def loop_layout(geometry: TrackGeometry, pitches: int) -> list:
    """Reference pin positions of every loop segment on the tangent geometry (no sag).

    Parameters
    ----------
    geometry : TrackGeometry
    pitches : int
        Pitch count of the closed loop.  Free spans and wrap arcs get the nearest integer of
        segment length / (loop length / pitches), at least 2 (the chain builder's minimum); the
        ground run (held on the ground) takes the remainder.

    Returns
    -------
    list of Segment
        In ``SEGMENTS`` order; the last pin of each is the first pin of the next.
    """
    g = geometry
    check_int("pitches", pitches, 20)
    c = {n: np.array(x) for n, x in zip(g.wheel_names, g.wheel_centres_m)}
    r = dict(zip(g.wheel_names, g.wheel_radii_m))
    wrap = dict(zip(g.wheel_names, g.wrap_angles_rad))
    starts = [np.array(p) for p in g.span_start_points_m]
    ends = [np.array(p) for p in g.span_end_points_m]

    def angle(name, p):
        d = p - c[name]
        return math.atan2(d[1], d[0])

    def arc(name, a0, w, n):
        a = a0 + w * np.arange(n + 1) / n
        return c[name] + r[name] * np.column_stack([np.cos(a), np.sin(a)])

    def arriving(name):  # end point of the free span that arrives at loop wheel ``name``
        return ends[LAYOUT.wheel_index(name) - 1]

    # a roller carries one pin, at the middle of its wrap arc
    roller_pin = {}
    for name in ROLLERS:
        a_mid = angle(name, arriving(name)) + 0.5 * wrap[name]
        roller_pin[name] = c[name] + r[name] * np.array([math.cos(a_mid), math.sin(a_mid)])
    front, rear = ROADWHEELS
    fr_bottom = np.array([c[front][0], c[front][1] - r[front]])
    rr_bottom = np.array([c[rear][0], c[rear][1] - r[rear]])
    straight = {}
    for span in SPANS:
        w_from, w_to = LAYOUT.span_ends(span)
        straight[f"span{span}"] = (roller_pin.get(w_from, starts[span - 1]), roller_pin.get(w_to, ends[span - 1]), span)
    straight["lower_run"] = (rr_bottom, fr_bottom, 0)
    arcs = {name: (name, arriving(name)) for name in SEGMENTS if name in LAYOUT.loop_wheels and name != front}
    arcs[front] = (front, fr_bottom)
    lengths = []
    for name in SEGMENTS:
        if name in straight:
            a, b, _ = straight[name]
            lengths.append(float(np.hypot(*(b - a))))
        else:
            lengths.append(r[arcs[name][0]] * wrap[arcs[name][0]])
    pitch = sum(lengths) / pitches
    exact = np.array(lengths) / pitch
    # free spans and wrap arcs: nearest integer (>= 2); the ground run (held, no dynamics) takes
    # up the remainder so that the loop keeps ``pitches`` pitches
    counts = np.maximum(np.rint(exact).astype(int), 2)
    ground = SEGMENTS.index("lower_run")
    counts[ground] = pitches - (counts.sum() - counts[ground])
    if counts[ground] < 2:
        counts = _largest_remainder(exact, pitches)
    segments = []
    for name, n, length in zip(SEGMENTS, counts, lengths):
        if name in straight:
            a, b, span = straight[name]
            pins = a + np.outer(np.arange(n + 1) / n, b - a)
            support = "ground" if name == "lower_run" else None
            loaded = length / n
        else:
            wheel, p0 = arcs[name]
            w = wrap[wheel]
            pins = arc(wheel, angle(wheel, p0), w, n)
            span, support = 0, wheel
            loaded = 2 * r[wheel] * math.sin(w / (2 * n))
        segments.append(Segment(name=name, pins=pins, support=support, span=span, loaded_pitch_m=float(loaded)))
    # the roller pins: the pin shared by span 2/3 (3/4) is held by roller 1 (2)
    return segments


# ----------------------------------------------------------------------------- model
@dataclass
class Wheel:
    """A wheel body: node, body, coordinate constraints (x, y[, rotation]) and centre."""

    name: str
    node: int
    body: int
    constraints: tuple
    centre: np.ndarray
    inertia_kg_m2: float
    radius_m: float
    attachments: list = field(default_factory=list)  # (connector, pin position local)


@dataclass
class Joint:
    """Bushing joining the last pitch of segment ``a`` to the first pitch of segment ``a+1``."""

    a: int
    b: int
    connector: int
    stiffness_n_per_m: float
    bending: int | None = None


@dataclass
class CircuitModel:
    """An assembled exudyn circuit with its bookkeeping (see :func:`build_circuit`)."""

    system_container: object
    mbs: object
    options: CircuitOptions
    circuit: CircuitParameters
    geometry: TrackGeometry
    segments: list
    chains: list
    joints: list
    wheels: dict
    static_tension_n: float
    gravity_m_s2: float
    tensioner_offset_m: float = 0.0
    static: "StaticState | None" = None
    _prescribed: np.ndarray | None = None
    _frame_cache: list | None = None

    @property
    def pitch_count(self) -> int:
        return int(sum(c.n_pitches for c in self.chains))

    def span_chain(self, span: int):
        """The open chain of free span ``span`` (1..5)."""
        check_int("span", span, 1, 5)
        return self.chains[SEGMENTS.index(f"span{span}")]

    def prescribed_coordinates(self) -> np.ndarray:
        """ODE2 indices held by constraints: wheel axles (x, y), roadwheels (x, y, rotation)."""
        if self._prescribed is None:
            idx = []
            for w in self.wheels.values():
                lt = self.mbs.systemData.GetObjectLTGODE2(w.body)
                idx.extend(lt[:len(w.constraints)])
            self._prescribed = np.array(sorted(idx), dtype=int)
        return self._prescribed

    def roadwheel_ode2(self, name: str) -> np.ndarray:
        """ODE2 indices (x, y, rotation) of a roadwheel body."""
        return np.array(self.mbs.systemData.GetObjectLTGODE2(self.wheels[name].body), dtype=int)

    def roadwheel_offset(self, side: str, alpha_rad: float) -> np.ndarray:
        """Centre displacement (dx, dy), m, of the front/rear roadwheel for roadarm angle alpha
        (rad, > 0 lifts the wheel; exact rotation about the pivot of data/geometry.toml)."""
        k = {"front": 0, "rear": 1}[side]
        pivot = np.array(self.geometry.roadarm_pivots_m[k])
        centre = np.array(self.geometry.wheel_centres_m[LAYOUT.wheel_index(ROADWHEELS[k])])
        arm = centre - pivot
        c, s = math.cos(-alpha_rad), math.sin(-alpha_rad)
        return pivot + np.array([c * arm[0] - s * arm[1], s * arm[0] + c * arm[1]]) - centre


def set_roadarm_angle(model: CircuitModel, side: str, alpha_rad: float) -> None:
    """Hold the front/rear roadwheel at the position of roadarm angle ``alpha_rad`` (static offset).

    Call :func:`multibody.linear.solve_statics` (or a time integration) afterwards.  The wheel
    translates along the arc about the roadarm pivot; its rotation stays held (the lower run
    does not move).
    """
    name = dict(zip(("front", "rear"), ROADWHEELS)).get(side)
    if name is None:
        raise TrackvibError(f"unknown roadarm side {side!r}; valid: front, rear")
    offset = model.roadwheel_offset(side, float(alpha_rad))
    for con, d in zip(model.wheels[name].constraints[:2], offset):
        model.mbs.SetObjectParameter(con, "offset", float(d))


def prescribe_roadarm(model: CircuitModel, side: str, alpha_of_t) -> None:
    """Prescribe a roadarm angle history alpha(t) (callable, s -> rad) for a time integration.

    Sets the roadwheel constraints' ``offsetUserFunction`` (exact arc about the pivot); call
    ``model.mbs.Assemble()`` afterwards and restore the static state as the initial state.
    """
    name = dict(zip(("front", "rear"), ROADWHEELS)).get(side)
    if name is None:
        raise TrackvibError(f"unknown roadarm side {side!r}; valid: front, rear")
    for k, con in enumerate(model.wheels[name].constraints[:2]):
        model.mbs.SetObjectParameter(
            con, "offsetUserFunction",
            lambda mbs_, t, item, off, k=k: float(model.roadwheel_offset(side, float(alpha_of_t(t)))[k]))


def _add_wheel(mbs, name, centre, inertia, radius, mass, hold_rotation):
    body = add_wheel(mbs, centre, inertia, mass, rotation="held" if hold_rotation else "free")
    cons = body.axle + ((body.rotation,) if hold_rotation else ())
    return Wheel(name=name, node=body.node, body=body.body, constraints=cons, centre=body.centre,
                 inertia_kg_m2=float(inertia), radius_m=float(radius))


def _pitch_end_reference(chain, pin: int) -> np.ndarray:
    """Reference position of the pitch end that ``chain.pin_marker(pin)`` marks."""
    pose = chain.reference_poses
    half = 0.5 * chain.pitch_length_m
    if pin == chain.n_pitches:
        i, sign = pin - 1, 1.0
    else:
        i, sign = pin, -1.0
    return pose[i, :2] + sign * half * np.array([math.cos(pose[i, 2]), math.sin(pose[i, 2])])


def _sagged(pins: np.ndarray, weight_n_per_m: float, tension_n: float) -> np.ndarray:
    """Pins of a straight span moved to the parabolic sag v = -w cos(theta) s (L - s) / (2 T)."""
    if weight_n_per_m == 0 or tension_n == 0:
        return pins
    d = pins[-1] - pins[0]
    length = float(np.hypot(*d))
    t = d / length
    n = np.array([-t[1], t[0]])
    if n[1] < 0:
        n = -n
    s = (pins - pins[0]) @ t
    v = -weight_n_per_m * abs(t[0]) * s * (length - s) / (2 * tension_n)
    return pins + np.outer(v, n)


def untensioned(circuit: CircuitParameters | None = None) -> CircuitParameters:
    """``circuit`` with P0 = 0: the stress-free reference loop of the multibody's zero-tension checks.

    :class:`CircuitParameters` refuses P0 <= 0 (the continuum needs P0 > 0); the multibody circuit
    can be built stress-free (rigid pitches of the loaded length, no tensioner, gravity 0, see
    :func:`build_circuit`), so this copy bypasses that one check.  Use it only with
    :func:`build_circuit`.
    """
    import copy
    out = copy.copy(load_circuit() if circuit is None else circuit)
    object.__setattr__(out, "static_tension_n", 0.0)
    return out


def _check_circuit(c: CircuitParameters) -> tuple:
    """(P0, g) of the circuit, validated for the multibody: 0 <= P0 < EA/2, no slack loop under gravity."""
    p0 = check_nonnegative("static_tension_n (P0)", c.static_tension_n, "N")
    grav = c.track.gravity_m_s2
    if p0 >= 0.5 * c.track.ea_n:
        raise TrackvibError(f"static_tension_n (P0) must be < EA/2 = {0.5 * c.track.ea_n:g} N, got {p0:g}")
    if p0 == 0 and grav > 0:
        raise TrackvibError("static_tension_n (P0) = 0 with gravity: a slack track has no static state near the "
                            "reference; use a track with gravity_m_s2=0 for the zero-tension check")
    if len(c.wheels) != len(WHEELS):
        raise TrackvibError(f"the multibody circuit needs {len(WHEELS)} wheels ({', '.join(WHEELS)}), "
                            f"got {len(c.wheels)}")
    return float(p0), float(grav)


def build_circuit(circuit: CircuitParameters | None = None, options: CircuitOptions | None = None,
                  geometry: TrackGeometry | None = None) -> CircuitModel:
    """Build and assemble the closed circuit (reference: tensioned at P0, spans on their parabolic sag).

    Parameters
    ----------
    circuit : CircuitParameters, optional
        The case, as the continuum takes it (default :func:`continuum.shared.params.load_circuit`):
        P0 = ``circuit.static_tension_n`` (0 allowed with gravity 0, see :func:`untensioned`),
        EA, rho and g from ``circuit.track``, wheel inertias from ``circuit.wheels``.  The span
        lengths and inclinations come from ``geometry`` (the multibody realises the geometry).
    options : CircuitOptions, optional
        Multibody-only choices (pitches, k_t, tensioner, start perturbation).
    geometry : TrackGeometry, optional
        Default :func:`continuum.shared.geometry.load_geometry`.

    Returns
    -------
    CircuitModel
        Assembled, not yet in static equilibrium (call :func:`solve_static`).
    """
    import exudyn as exu
    import exudyn.itemInterface as ei

    c = load_circuit() if circuit is None else circuit
    o = CircuitOptions() if options is None else options
    g = load_geometry() if geometry is None else geometry
    p0, grav = _check_circuit(c)
    track = c.track
    inertias = c.wheel_inertias_kg_m2
    defaults = load_circuit_multibody_defaults()
    pitches = g.pitch_count_int if o.pitches is None else o.pitches
    segments = loop_layout(g, pitches)

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    mass = float(defaults["wheel_translational_mass_kg"])
    wheels = {}
    centres = dict(zip(g.wheel_names, g.wheel_centres_m))
    radii = dict(zip(g.wheel_names, g.wheel_radii_m))
    for name, inertia in zip(WHEELS, inertias):
        wheels[name] = _add_wheel(mbs, name, centres[name], inertia, radii[name], mass, hold_rotation=False)
    for name in ROADWHEELS:
        wheels[name] = _add_wheel(mbs, name, centres[name], mass * radii[name] ** 2 / 2, radii[name], mass,
                                  hold_rotation=True)

    rng = np.random.default_rng(o.seed)
    weight = track.density_kg_per_m * grav
    chains, unperturbed = [], []
    for seg in segments:
        pins = seg.pins
        if seg.span:
            pins = _sagged(pins, weight, p0)
        unperturbed.append(pins)
        if seg.span:
            if o.start_perturbation_m > 0:
                d = pins[-1] - pins[0]
                nrm = np.array([-d[1], d[0]]) / np.hypot(*d)
                bump = rng.uniform(-1.0, 1.0, len(pins)) * o.start_perturbation_m
                bump[[0, -1]] = 0.0
                pins = pins + np.outer(bump, nrm)
        bushing = ch.bushing_from_track(track, seg.loaded_pitch_m, o.bending_stiffness_nm_per_rad)
        rigid = seg.loaded_pitch_m - p0 / bushing.radial_stiffness_n_per_m
        chains.append(ch.add_chain(mbs, pins, track, bushing, pitch_length_m=rigid,
                                   pitch_mass_kg=track.density_kg_per_m * seg.loaded_pitch_m))

    # joints between consecutive segments (closing the loop): the chain's bushing of a pitch of
    # the mean length of the two adjoining pitches
    joints = []
    n_seg = len(segments)
    for a in range(n_seg):
        b = (a + 1) % n_seg
        bushing = ch.joint_bushing(track, segments[a].loaded_pitch_m, segments[b].loaded_pitch_m,
                                   o.bending_stiffness_nm_per_rad)
        joint = ch.join_chains(mbs, chains[a], chains[b], bushing)
        joints.append(Joint(a=a, b=b, connector=joint.radial, stiffness_n_per_m=bushing.radial_stiffness_n_per_m,
                            bending=joint.bending))

    # wrapped pins to their wheels, ground-run pins to the ground (no slip)
    factor = float(defaults["attachment_stiffness_factor"] if o.attachment_stiffness_factor is None
                   else o.attachment_stiffness_factor)

    def hold(chain_, pin, support, pos=None):
        pos = _pitch_end_reference(chain_, pin) if pos is None else pos
        k = factor * chain_.bushing.radial_stiffness_n_per_m
        c = factor * chain_.bushing.radial_damping_n_s_per_m
        if support == "ground":
            marker = ch.ground_marker(mbs, pos)
        else:
            w = wheels[support]
            marker = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=w.body,
                                                         localPosition=[float(pos[0] - w.centre[0]),
                                                                        float(pos[1] - w.centre[1]), 0.0]))
        conn = ch.attach_pin_to_marker(mbs, chain_, pin, marker, stiffness_n_per_m=k, damping_n_s_per_m=c)
        if support != "ground":
            wheels[support].attachments.append((conn, pos - wheels[support].centre))

    for seg, chain_ in zip(segments, chains):
        if seg.support is not None:
            for pin in range(chain_.n_pitches + 1):
                hold(chain_, pin, seg.support)
    for roller in ROLLERS:
        span = LAYOUT.spans_over(roller)[1]
        # the roller holds the left end of the span's first pitch, placed from the unperturbed
        # pins so that a perturbed start has the same supports
        k = SEGMENTS.index(f"span{span}")
        p_a, p_b = unperturbed[k][0], unperturbed[k][1]
        e = (p_b - p_a) / np.hypot(*(p_b - p_a))
        hold(chains[k], 0, roller, 0.5 * (p_a + p_b) - 0.5 * chains[k].pitch_length_m * e)
    mbs.Assemble()
    return CircuitModel(system_container=sc, mbs=mbs, options=o, circuit=c, geometry=g, segments=segments, chains=chains,
                        joints=joints, wheels=wheels, static_tension_n=p0, gravity_m_s2=grav)


# ----------------------------------------------------------------------------- statics
@dataclass(frozen=True)
class StaticState:
    """Static equilibrium of the tensioned circuit.

    Attributes
    ----------
    tension_n : dict span -> ndarray
        Bushing tension at every pin of the free span (both end joints included), N.
    pin_positions_m : dict span -> ndarray (n+1, 2)
        Static pin positions of the free span, m.
    mean_tension_n, min_tension_n, max_tension_n : tuple of 5 float
        Per span, N.
    target_tension_n : float
        Length-weighted mean over the five spans (= P0 after the tensioner), N.
    midspan_sag_m : tuple of 5 float
        Distance of the static track below the chord between the span's end pins at mid-chord, m.
    parabolic_sag_m : tuple of 5 float
        rho g cos(theta) L^2 / (8 T_mean) with the realised chord, m (small-sag closed form).
    span_lengths_m, span_inclinations_rad : tuple of 5 float
        Realised chords between the end pins, m / rad (asin of the chord's rise along S).
    tensioner_offset_m : float
        Idler slide offset from the geometric position, m (+ = along the slide direction).
    tensioner_iterations : int
    """

    tension_n: dict
    pin_positions_m: dict
    mean_tension_n: tuple
    min_tension_n: tuple
    max_tension_n: tuple
    target_tension_n: float
    midspan_sag_m: tuple
    parabolic_sag_m: tuple
    span_lengths_m: tuple
    span_inclinations_rad: tuple
    tensioner_offset_m: float
    tensioner_iterations: int

    def to_frame(self):
        """Per-span table (pandas DataFrame)."""
        import pandas as pd
        return pd.DataFrame({"span": list(SPANS), "length_m": self.span_lengths_m,
                             "inclination_deg": [math.degrees(t) for t in self.span_inclinations_rad],
                             "mean_tension_n": self.mean_tension_n, "min_tension_n": self.min_tension_n,
                             "max_tension_n": self.max_tension_n, "midspan_sag_m": self.midspan_sag_m,
                             "parabolic_sag_m": self.parabolic_sag_m})


def _force(mbs, obj):
    import exudyn as exu
    return np.asarray(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force))[:2]


def span_end_forces(model: CircuitModel, span: int):
    """Force vectors (N) pulling the span's first pitch backwards and its last pitch forwards.

    ``f_in`` is the force on the first marker of the incoming joint (the previous segment's last
    pitch end), plus, for spans 3 and 4 whose first pin is held by a roller, the roller
    attachment's force on the roller: i.e. minus the total force on the span's first pitch end.
    ``f_out`` is the outgoing joint's force on the span's last pitch end.
    """
    k = SEGMENTS.index(f"span{span}")
    f_in = _force(model.mbs, model.joints[k - 1].connector)
    roller = LAYOUT.span_ends(span)[0]
    if roller in ROLLERS:
        f_in = f_in + _force(model.mbs, model.wheels[roller].attachments[0][0])
    return f_in, _force(model.mbs, model.joints[k].connector)


def span_pins_and_tension(model: CircuitModel, span: int):
    """Static pin positions (n+1, 2) and bushing tension (n+1,) of a free span (end pins included)."""
    k = SEGMENTS.index(f"span{span}")
    chain_ = model.chains[k]
    pins = chain_.pin_positions(model.mbs)
    t_in = np.hypot(*span_end_forces(model, span)[0])
    t_out = np.hypot(*_force(model.mbs, model.joints[k].connector))
    inner = [np.hypot(*_force(model.mbs, chain_.bushings[j])) for j in range(1, chain_.n_pitches)]
    return pins, np.array([t_in, *inner, t_out])


def _static_summary(model: CircuitModel, iterations: int) -> StaticState:
    tension, positions, lengths, incl, sag, parab = {}, {}, [], [], [], []
    weight = model.circuit.track.density_kg_per_m * model.gravity_m_s2
    for span in SPANS:
        pins, t = span_pins_and_tension(model, span)
        tension[span], positions[span] = t, pins
        d = pins[-1] - pins[0]
        length = float(np.hypot(*d))
        tv = d / length
        nv = np.array([-tv[1], tv[0]])
        nv = nv if nv[1] > 0 else -nv
        s = (pins - pins[0]) @ tv
        v = (pins - pins[0]) @ nv
        sag.append(float(-np.interp(0.5 * length, s, v)))
        lengths.append(length)
        incl.append(float(math.asin(tv[1])))
        parab.append(weight * abs(tv[0]) * length ** 2 / (8 * float(np.mean(t))) if np.mean(t) > 0 else math.inf)
    means = tuple(float(np.mean(tension[s])) for s in SPANS)
    target = float(np.dot(means, lengths) / sum(lengths))
    return StaticState(tension_n=tension, pin_positions_m=positions, mean_tension_n=means,
                       min_tension_n=tuple(float(np.min(tension[s])) for s in SPANS),
                       max_tension_n=tuple(float(np.max(tension[s])) for s in SPANS),
                       target_tension_n=target, midspan_sag_m=tuple(sag), parabolic_sag_m=tuple(parab),
                       span_lengths_m=tuple(lengths), span_inclinations_rad=tuple(incl),
                       tensioner_offset_m=model.tensioner_offset_m, tensioner_iterations=iterations)


def _set_tensioner(model: CircuitModel, offset_m: float, direction) -> None:
    idler = model.wheels[LAYOUT.idler]
    for con, d in zip(idler.constraints, direction):
        model.mbs.SetObjectParameter(con, "offset", float(offset_m * d))
    model.tensioner_offset_m = float(offset_m)


def _target_tension(model: CircuitModel) -> float:
    means, lengths = [], []
    for span in SPANS:
        pins, t = span_pins_and_tension(model, span)
        means.append(float(np.mean(t)))
        lengths.append(float(np.hypot(*(pins[-1] - pins[0]))))
    return float(np.dot(means, lengths) / sum(lengths))


def _sparse_settings():
    import exudyn as exu
    s = exu.SimulationSettings()
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    return s


def _statics(model: CircuitModel) -> None:
    li.solve_statics(model.mbs, relative_tolerance=1e-9, max_iterations=60, settings=_sparse_settings())


def solve_static(model: CircuitModel) -> StaticState:
    """Static equilibrium under gravity with the tensioner iteration, then lock the idler.

    The idler slide offset d is iterated (secant, first slope from the belt-length derivative
    EA (t_1 - t_2).s / L_upper) until the target tension equals P0 within the relative tolerance
    of ``data/circuit_multibody.toml``.  The state is then validated: every free-span tension
    positive and within ``span_tension_spread`` (10 %) of the target, mid-span sag of each span within 30 % of the
    parabolic closed form and below the chord (with k_t > 0 the bushing moments at the wraps bend
    the span ends, and only |sag| < 10 x parabolic + 5 cm is required).

    Raises
    ------
    TrackvibError
        Static solve failure, a tensioner that cannot reach P0 within its travel, or a state that
        fails the validation (a spurious equilibrium).
    """
    tensioner = tn.Tensioner.from_table(load_circuit_multibody_defaults())
    p0 = model.static_tension_n
    if p0 == 0 and model.gravity_m_s2 == 0:
        # stress-free, weightless reference: it is the equilibrium (the stiffness is singular there)
        import exudyn as exu
        state = model.mbs.systemData.GetSystemState(exu.ConfigurationType.Current)
        model.mbs.systemData.SetSystemState(state, exu.ConfigurationType.Initial)
        model.static = _static_summary(model, 0)
        model._frame_cache = None
        return model.static
    iterations = 0
    if model.options.tensioner and p0 > 0:
        direction = np.array(tensioner.direction)

        def tension_at(offset_m):
            _set_tensioner(model, offset_m, direction)
            _statics(model)
            return _target_tension(model)

        g = model.geometry
        t1, t2 = np.array(g.span_tangents[0]), np.array(g.span_tangents[1])
        upper = sum(g.span_lengths_m) + sum(g.wrap_arc_lengths_m[1:-1])  # spans + upper wheels' wraps
        slope = model.circuit.track.ea_n * float((t1 - t2) @ direction) / upper  # N per m of slide
        iterations = tn.tension_to_target(tension_at, p0, slope, tensioner, who="multibody circuit").iterations
    else:
        _statics(model)
    state = _static_summary(model, iterations)
    _validate_static(model, state)
    model.static = state
    model._frame_cache = None
    return state


def _validate_static(model: CircuitModel, state: StaticState) -> None:
    p_ref = state.target_tension_n
    spread = float(load_circuit_multibody_defaults()["span_tension_spread"])
    for i, span in enumerate(SPANS):
        t = state.tension_n[span]
        if not np.all(np.isfinite(t)) or np.min(t) <= 0:
            raise TrackvibError(f"multibody static solve landed on a wrong state: span {span} is not in tension "
                                f"(min {np.min(t):.4g} N)")
        if model.static_tension_n > 0 and (np.max(np.abs(t - p_ref)) > spread * p_ref):
            raise TrackvibError(f"multibody static solve landed on a wrong state: span {span} tension "
                                f"{np.min(t):.5g}..{np.max(t):.5g} N differs from {p_ref:.5g} N by more than "
                                f"{100 * spread:g} % (span_tension_spread)")
        if model.gravity_m_s2 > 0 and model.static_tension_n > 0:
            sag, parab = state.midspan_sag_m[i], state.parabolic_sag_m[i]
            if model.chains[0].bushing.bending_stiffness_nm_per_rad > 0:
                # bushing bending moments at the wraps bend the span ends: only a gross check
                bad = abs(sag) > 10.0 * parab + 0.05
            else:
                bad = sag <= 0 or abs(sag - parab) > 0.3 * parab
            if bad:
                raise TrackvibError(f"multibody static solve landed on a wrong state: span {span} mid-span sag "
                                    f"{sag:.4g} m vs parabolic {parab:.4g} m")


# ----------------------------------------------------------------------------- linearisation and modes
def linearize(model: CircuitModel) -> li.LinearSystem:
    """M, K, D about the static state (wheel axles and roadwheels held)."""
    if model.static is None:
        solve_static(model)
    return li.linearized_system(model.mbs, model.prescribed_coordinates())


@dataclass(frozen=True)
class _ChainFrame:
    """Static pose data of one chain for vectorised sampling of ODE2 vectors."""

    idx: np.ndarray      # (N, 3) ODE2 indices
    cos: np.ndarray      # (N,)
    sin: np.ndarray      # (N,)
    half: float


def _frames(model: CircuitModel) -> list:
    cached = getattr(model, "_frame_cache", None)
    if cached is None:
        q = model.mbs.systemData.GetODE2Coordinates()
        cached = []
        for chain_ in model.chains:
            pose = chain_.pitch_poses(model.mbs, coordinates=q)
            cached.append(_ChainFrame(idx=chain_.ode2_indices(model.mbs), cos=np.cos(pose[:, 2]),
                                      sin=np.sin(pose[:, 2]), half=0.5 * chain_.pitch_length_m))
        model._frame_cache = cached
    return cached


def _ends(frame: _ChainFrame, shapes: np.ndarray, sign: float) -> np.ndarray:
    """Displacement (N, 2, k) of the left (sign -1) / right (+1) pitch ends for shapes (n_ode2, k)."""
    q = shapes[frame.idx]  # (N, 3, k)
    dx = q[:, 0] - sign * frame.half * frame.sin[:, None] * q[:, 2]
    dy = q[:, 1] + sign * frame.half * frame.cos[:, None] * q[:, 2]
    return np.stack([dx, dy], axis=1)


def _as_matrix(shape):
    a = np.asarray(shape)
    return (a[:, None], True) if a.ndim == 1 else (a, False)


def _span_axes(model: CircuitModel, span: int):
    pins = model.static.pin_positions_m[span]
    d = pins[-1] - pins[0]
    tv = d / np.hypot(*d)
    nv = np.array([-tv[1], tv[0]])
    return pins, tv, (nv if nv[1] > 0 else -nv)


def span_pin_motion(model: CircuitModel, span: int, shape):
    """Pin displacements of a free span along its static chord (U) and upward normal (V).

    Parameters
    ----------
    shape : ndarray (n_ode2,) or (n_ode2, k), real or complex
        ODE2 displacement vector(s) (mode shapes or harmonic amplitudes).

    Returns
    -------
    s_m : ndarray (n+1,)
        Distance of each static pin from the span's first pin along the chord, m.
    u, v : ndarray (n+1,) or (n+1, k)
        Pin displacement along the chord / the upward normal (units of ``shape``); inner pins are
        the mean of their two pitch ends.
    """
    if model.static is None:
        solve_static(model)
    shapes, single = _as_matrix(shape)
    frame = _frames(model)[SEGMENTS.index(f"span{span}")]
    left, right = _ends(frame, shapes, -1.0), _ends(frame, shapes, 1.0)
    disp = np.concatenate([left[:1], 0.5 * (left[1:] + right[:-1]), right[-1:]], axis=0)  # (n+1, 2, k)
    pins, tv, nv = _span_axes(model, span)
    u = np.einsum("pik,i->pk", disp, tv)
    v = np.einsum("pik,i->pk", disp, nv)
    s = (pins - pins[0]) @ tv
    return (s, u[:, 0], v[:, 0]) if single else (s, u, v)


def midspan_transverse(model: CircuitModel, span: int, shape):
    """Displacement along the upward normal at mid-chord (linear interpolation between pins)."""
    s, _, v = span_pin_motion(model, span, shape)
    half = 0.5 * s[-1]
    j = int(np.clip(np.searchsorted(s, half) - 1, 0, len(s) - 2))
    w = (half - s[j]) / (s[j + 1] - s[j])
    return (1 - w) * v[j] + w * v[j + 1]


def midspan_dynamic_tension(model: CircuitModel, span: int, shape):
    """Linearised tension change (N per unit of ``shape``) of the bushing nearest mid-span."""
    if model.static is None:
        solve_static(model)
    shapes, single = _as_matrix(shape)
    k = SEGMENTS.index(f"span{span}")
    chain_ = model.chains[k]
    frame = _frames(model)[k]
    n = chain_.n_pitches
    pin = max(1, min(n - 1, int(round(n / 2))))
    stat = _force(model.mbs, chain_.bushings[pin])
    e = stat / np.linalg.norm(stat)
    rel = _ends(frame, shapes, -1.0)[pin] - _ends(frame, shapes, 1.0)[pin - 1]  # (2, k)
    out = chain_.bushing.radial_stiffness_n_per_m * (e @ rel)
    return out[0] if single else out


@dataclass(frozen=True, eq=False)
class CircuitModes:
    """Linearised modes of the multibody circuit below ``fmax_hz``.

    Attributes
    ----------
    frequencies_hz : ndarray (n,)
    kinds : tuple of str
        ``transverse`` / ``longitudinal`` (kinetic energy of motion along the pitch axes + wheel
        rotation vs. normal motion + pitch rotation).
    dominant_span : tuple of int
        Free span (1..5) whose pitches carry the most kinetic energy.
    kinetic_energy_fractions : ndarray (n, n_spans + 2)
        Share of spans 1..n_spans, the wheels (rotation + wrapped pitches) and the rest (ground run,
        roadwheel wraps) in the kinetic energy of each mode.
    longitudinal_fraction : ndarray (n,)
    shapes : ndarray (n_ode2, n)
        Mass-normalised shapes (ODE2 coordinates).
    pin_shapes : dict span -> (s_m, U (n_pins, n), V (n_pins, n))
        Shapes sampled at the pins of each free span (for MAC against the continuum).
    static : StaticState
    pitches : int
    """

    frequencies_hz: np.ndarray
    kinds: tuple
    dominant_span: tuple
    kinetic_energy_fractions: np.ndarray
    longitudinal_fraction: np.ndarray
    shapes: np.ndarray
    pin_shapes: dict
    static: StaticState
    pitches: int
    omega2: np.ndarray = None

    def to_frame(self):
        """One row per mode (pandas DataFrame)."""
        import pandas as pd
        df = pd.DataFrame({"frequency_hz": self.frequencies_hz, "kind": list(self.kinds),
                           "dominant_span": list(self.dominant_span),
                           "longitudinal_fraction": self.longitudinal_fraction})
        for k, name in enumerate([f"ke_span{s}" for s in SPANS] + ["ke_wheels", "ke_other"]):
            df[name] = self.kinetic_energy_fractions[:, k]
        return df


def _energies(model: CircuitModel, shapes):
    """Kinetic-energy shares (k, n_spans + 2: spans, wheels, other) and longitudinal shares (k,) of shapes."""
    shapes = np.asarray(shapes)
    n = len(SPANS)
    parts = np.zeros((shapes.shape[1], n + 2))
    along = np.zeros(shapes.shape[1])
    for seg, chain_, frame in zip(model.segments, model.chains, _frames(model)):
        q = shapes[frame.idx]  # (N, 3, k)
        t = frame.cos[:, None] * q[:, 0] + frame.sin[:, None] * q[:, 1]
        nrm = -frame.sin[:, None] * q[:, 0] + frame.cos[:, None] * q[:, 1]
        m, j = chain_.pitch_mass_kg, chain_.pitch_inertia_kg_m2
        e_along = m * np.sum(t ** 2, axis=0)
        e = e_along + m * np.sum(nrm ** 2, axis=0) + j * np.sum(q[:, 2] ** 2, axis=0)
        along += e_along
        col = seg.span - 1 if seg.span else (n if seg.support in WHEELS else n + 1)
        parts[:, col] += e
    for name in WHEELS:
        w = model.wheels[name]
        rot = shapes[model.mbs.systemData.GetObjectLTGODE2(w.body)[2]]
        parts[:, n] += w.inertia_kg_m2 * rot ** 2
        along += w.inertia_kg_m2 * rot ** 2
    total = parts.sum(axis=1)
    return parts / total[:, None], along / total


def modes(model: CircuitModel, fmax_hz: float = 20.0, system: li.LinearSystem | None = None) -> CircuitModes:
    """Modes of the (statically solved) circuit below ``fmax_hz`` with kind, dominant span, pin shapes."""
    check_positive("fmax (Hz)", fmax_hz, "Hz")
    if model.static is None:
        solve_static(model)
    system = linearize(model) if system is None else system
    m = lowest_modes(system, fmax_hz)
    keep = m.frequencies_hz < fmax_hz
    freqs, shapes, w2 = m.frequencies_hz[keep], m.shapes[:, keep], m.omega2[keep]
    fractions, longf = _energies(model, shapes)
    kinds = tuple("longitudinal" if lf > 0.5 else "transverse" for lf in longf)
    dom = tuple(int(np.argmax(p[:len(SPANS)])) + 1 for p in fractions)
    pin_shapes = {span: span_pin_motion(model, span, shapes) for span in SPANS}
    return CircuitModes(frequencies_hz=freqs, kinds=kinds, dominant_span=dom,
                        kinetic_energy_fractions=fractions, longitudinal_fraction=longf, shapes=shapes,
                        pin_shapes=pin_shapes,
                        static=model.static, pitches=model.pitch_count, omega2=w2)


def lowest_modes(system: li.LinearSystem, fmax_hz: float) -> li.Modes:
    """Every mode below ``fmax_hz`` by sparse shift-invert Lanczos (scipy ``eigsh``, sigma < 0).

    The free mass matrix of the pitch bodies is diagonal, so the problem is brought to standard
    form D^-1/2 K D^-1/2.  The k eigenvalues nearest to a negative shift are the k lowest; k is
    doubled until the highest returned one lies above ``fmax_hz`` (completeness).  Small systems
    (< 400 free coordinates) use the dense solver of :func:`multibody.linear.linear_modes`.

    Raises
    ------
    TrackvibError
        If the stiffness is indefinite (a wrong static state).
    """
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    mff = system.block("mass", "free", "free")
    diag = np.diag(mff)
    n = len(diag)
    if n < 400 or np.any(diag <= 0) or np.any(mff - np.diag(diag)):
        return li.linear_modes(system, fmax_hz=fmax_hz)
    kff = system.block("stiffness", "free", "free")
    dinv = 1.0 / np.sqrt(diag)
    a = 0.5 * (kff + kff.T) * dinv[:, None] * dinv[None, :]
    a = sp.csc_matrix(np.where(np.abs(a) > 1e-14 * np.abs(a).max(), a, 0.0))
    w2_max = (2 * np.pi * fmax_hz) ** 2
    sigma = -1.0e-3 * w2_max
    k = min(n - 2, 32)
    while True:
        w2, y = spla.eigsh(a, k=k, sigma=sigma, which="LM", tol=1e-12)
        order = np.argsort(w2)
        w2, y = w2[order], y[:, order]
        if w2[-1] > w2_max or k >= n - 2:
            break
        k = min(n - 2, 2 * k)
    if w2[0] < -1e-6 * w2_max:
        raise TrackvibError(f"multibody linearised stiffness is indefinite (omega^2 = {w2[0]:.3g}): "
                            "the static state is not a stable equilibrium")
    full = np.zeros((system.mass.shape[0], len(w2)))
    full[system.free] = y * dinv[:, None]
    return li.Modes(frequencies_hz=np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), omega2=w2, shapes=full)


def circuit_modes(circuit: CircuitParameters | None = None, options: CircuitOptions | None = None,
                  fmax_hz: float = 20.0) -> CircuitModes:
    """Build the circuit of ``circuit`` (see :func:`build_circuit`), solve statics (tensioner),
    linearise and return the modes below ``fmax_hz``."""
    check_positive("fmax (Hz)", fmax_hz, "Hz")
    model = build_circuit(circuit, options)
    solve_static(model)
    return modes(model, fmax_hz)


def wrapped_track_inertias_kg_m2(model: CircuitModel) -> tuple:
    """Rotary inertia of the pitches wrapped on idler, roller 1, roller 2, sprocket about the axle, kg m^2."""
    out = []
    for name in WHEELS:
        total = 0.0
        for seg, chain_ in zip(model.segments, model.chains):
            if seg.support != name:
                continue
            centre = model.wheels[name].centre
            d = chain_.reference_poses[:, :2] - centre
            total += float(np.sum(chain_.pitch_mass_kg * np.sum(d ** 2, axis=1) + chain_.pitch_inertia_kg_m2))
        out.append(total)
    return tuple(out)


def layout_span_chords(geometry: TrackGeometry | None = None) -> tuple:
    """Pin-to-pin chords (m) and inclinations (rad) of the free spans on the reference layout.

    Independent of the pitch count: the end pins are the tangent points of the geometry, except
    that spans 2-4 end at the roller pins (middle of the 2-deg roller arcs), so spans 2, 3, 4 are
    about 2.3 / 4.5 / 2.3 mm longer than Table 3.
    """
    g = load_geometry() if geometry is None else geometry
    segs = loop_layout(g, g.pitch_count_int)
    lengths, incl = [], []
    for seg in segs:
        if seg.span:
            d = seg.pins[-1] - seg.pins[0]
            lengths.append(float(np.hypot(*d)))
            incl.append(float(math.asin(d[1] / np.hypot(*d))))
    return tuple(lengths), tuple(incl)


def continuous_wrapped_inertias_kg_m2(geometry: TrackGeometry | None = None,
                                      density_kg_per_m: float | None = None) -> tuple:
    """rho r^3 w: rotary inertia of the track wrapped on idler, rollers, sprocket (continuous limit), kg m^2.

    The rollers carry a single pin in the multibody model: 0.  ``density_kg_per_m`` defaults to
    the track of data/track.toml.
    """
    g = load_geometry() if geometry is None else geometry
    rho = load_circuit().track.density_kg_per_m if density_kg_per_m is None else density_kg_per_m
    out = []
    for name in WHEELS:
        k = g.wheel_names.index(name)
        out.append(0.0 if name in ROLLERS else rho * g.wheel_radii_m[k] ** 3 * g.wrap_angles_rad[k])
    return tuple(out)


def equivalent_circuit_parameters(model: CircuitModel | None = None, *, geometry: str = "layout",
                                  include_wrapped_inertia: bool = True, gravity_m_s2: float | None = None,
                                  static_tension_n: float | None = None,
                                  wheel_inertias_kg_m2: tuple | None = None) -> CircuitParameters:
    """Continuum circuit parameters of the geometry the multibody model realises (like-for-like).

    Parameters
    ----------
    model : CircuitModel, optional
        Needed for ``geometry="static"``; its circuit supplies gravity, tension and inertias.
    geometry : {"layout", "static"}
        ``layout``: the reference pin-to-pin chords (:func:`layout_span_chords`, independent of
        the pitch count: the fixed target of a pitch-refinement study); ``static``: the chords
        between the span end pins in the model's static state (include the small deflections of
        the wheel attachments).
    include_wrapped_inertia : bool
        Add the rotary inertia of the wrapped track (continuous limit rho r^3 w), which the
        paper's eq (14) omits but the multibody carries.
    gravity_m_s2, static_tension_n, wheel_inertias_kg_m2 : optional
        Overrides (default: the model's circuit, else data/); a zero override is kept (and then
        refused by :class:`CircuitParameters` where the continuum cannot take it).
    """
    base = model.circuit if model is not None else load_circuit()
    if geometry == "static":
        if model is None:
            raise TrackvibError("equivalent_circuit_parameters: geometry 'static' needs a model")
        if model.static is None:
            solve_static(model)
        lengths, incl = model.static.span_lengths_m, model.static.span_inclinations_rad
    elif geometry == "layout":
        lengths, incl = layout_span_chords(model.geometry if model is not None else None)
    else:
        raise TrackvibError(f"unknown geometry {geometry!r}; valid: layout, static")
    inertias = base.wheel_inertias_kg_m2 if wheel_inertias_kg_m2 is None else tuple(wheel_inertias_kg_m2)
    if include_wrapped_inertia:
        inertias = [i + j for i, j in zip(inertias, continuous_wrapped_inertias_kg_m2(
            model.geometry if model is not None else None, base.track.density_kg_per_m))]
    wheels = tuple(replace(w, inertia_kg_m2=float(i)) for w, i in zip(base.wheels, inertias))
    grav = base.track.gravity_m_s2 if gravity_m_s2 is None else gravity_m_s2
    tension = base.static_tension_n if static_tension_n is None else static_tension_n
    return replace(base, track=replace(base.track, gravity_m_s2=float(grav)), static_tension_n=float(tension),
                   span_lengths_m=tuple(lengths), span_inclinations_rad=tuple(incl), wheels=wheels)
