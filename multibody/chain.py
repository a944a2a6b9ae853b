"""Pin-jointed bushing chain in exudyn: rigid 2-D pitches joined at their pins by bushing springs.

Change the bushing here: every pin joint of every multibody model (test-span rig, closed circuit,
running track) is made by :func:`join_pitch_ends` with a :class:`Bushing` of :func:`bushing_from_track`.

The multibody reference for the paper's track strand (the continuum of eqs (1)-(12) is its
long-wave limit).  The chain lives in the vertical x-y plane (y up, gravity -y by default).

Model
-----
* Pitch i (i = 0 .. N-1) is an exudyn ``NodeRigidBody2D`` + ``ObjectRigidBody2D`` from pin i to
  pin i+1: mass m = rho * L_pitch, rotational inertia of a uniform bar m L_pitch^2 / 12 about its
  centre (both overridable), gravity as ``LoadMassProportional``.  Its ODE2 coordinates are the
  displacements (dx, dy, dtheta) of the centre and angle from the *reference* placement.
* Pin j joins the right end of pitch j-1 and the left end of pitch j (``MarkerBodyPosition`` at
  local x = -+L_pitch/2) with a **radial bushing** ``ObjectConnectorCartesianSpringDamper``,
  stiffness [k, k, 0], damping [c, c, 0] (a spring connector, not an ideal revolute joint: exudyn's
  linearisation gives the geometric stiffness of tension only through spring connectors), plus a
  **bending spring** ``ObjectConnectorCoordinateSpringDamper`` on the two rotation coordinates:
  moment k_t (phi - phi_rest), phi = relative angle of pitch j to pitch j-1 (k_t = 0 allowed:
  the spring is then omitted).
* Open chain: N pitches, pins 0..N, N-1 inner bushings; the end pins 0 and N are free until a
  support is attached.  Closed chain: N pitches, pins 0..N-1, pin 0 joins pitch N-1 to pitch 0.
* **Axial compliance / end pins.**  ``bushing_from_track`` sets k = EA / L_pitch, so a closed loop of
  N pitches (N bushings) has exactly the continuum's compliance N L_pitch / EA.  An open chain has
  N-1 inner bushings; the support helpers give each *end* bushing the stiffness
  ``end_pin_stiffness_factor`` * k (default 2, data/bushing.toml), so the two ends add one inner
  bushing's compliance and an N-pitch span again has N L_pitch / EA.

Public API (stable; the closed circuit is built on it)
------------------------------------------------------
``Bushing`` (dataclass), ``load_bushing_defaults() -> dict``,
``bushing_from_track(track, pitch_length_m, bending_stiffness_nm_per_rad=None, stiffness_factor=1.0)``,
``joint_bushing(track, pitch_a_m, pitch_b_m, bending_stiffness_nm_per_rad=None)`` (the pin shared by
two chains), ``join_pitch_ends(mbs, bushing, end_a, end_b, rest_angle_rad=None) -> PinJoint`` (the
one place where a pin joint is made: inner pins of :func:`add_chain`, the circuit's segment joints),
``join_chains(mbs, chain_a, chain_b, bushing) -> PinJoint``, ``hidden()`` (exudyn "not drawn"),
``add_chain(mbs, pin_positions, track, bushing, *, closed=False, pitch_length_m=None,
pitch_mass_kg=None, pitch_inertia_kg_m2=None, gravity_m_s2=None, bending_rest_angle_rad=None,
reference_poses=None) -> Chain``,
``Chain`` (indices + ``pin_marker``, ``pin_positions``, ``pitch_poses``, ``bushing_forces``,
``ode2_indices``, ``pin_jacobian``, ``pin_positions_reference``), ``ground_marker(mbs, position)``,
``wrap_angle(a)``,
``attach_pin_to_ground(mbs, chain, pin, position=None, stiffness_n_per_m=None, damping_n_s_per_m=None)``,
``attach_pin_to_marker(mbs, chain, pin, marker, stiffness_n_per_m=None, damping_n_s_per_m=None, side="auto")``,
``add_moving_point(mbs, position, mass_kg=1.0) -> MovingPoint`` (a point whose x, y are prescribed
by ``CoordinateConstraint``s: constant offsets for statics, ``MovingPoint.prescribe`` for time
histories) and ``attach_pin_to_moving_point(mbs, chain, pin, point, ...)``.
Attach an end pin to a wheel with ``attach_pin_to_marker`` and a ``MarkerBodyPosition`` on the
wheel body (no-slip wrap = one such bushing per wrapped pin).

Units: SI (m, kg, N, N/m, N s/m, N m/rad, N m s/rad, rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive
from continuum.shared.params import TrackProperties
from continuum.shared.tables import table

_BUSHING_FILE = "bushing.toml"


def hidden() -> dict:
    """exudyn visualisation settings of an item that is never drawn (the models run headless)."""
    return {"show": False, "drawSize": -1.0, "color": [-1.0, -1.0, -1.0, -1.0]}


_HIDDEN = hidden()


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Bushing:
    """Bushing (pin joint) between two pitches.

    Parameters
    ----------
    radial_stiffness_n_per_m : float
        Radial (translational, isotropic in the plane) stiffness k, N/m.
    radial_damping_n_s_per_m : float
        Radial viscous damping c, N s/m.
    bending_stiffness_nm_per_rad : float
        Bending (torsional) stiffness k_t about the pin axis, N m/rad; 0 = free pin.
    bending_damping_nm_s_per_rad : float
        Bending viscous damping c_t, N m s/rad.
    """

    radial_stiffness_n_per_m: float
    radial_damping_n_s_per_m: float = 0.0
    bending_stiffness_nm_per_rad: float = 0.0
    bending_damping_nm_s_per_rad: float = 0.0

    def __post_init__(self):
        check_positive("bushing radial stiffness", self.radial_stiffness_n_per_m, "N/m")
        check_nonnegative("bushing radial damping", self.radial_damping_n_s_per_m, "N s/m")
        check_nonnegative("bending stiffness (k_t)", self.bending_stiffness_nm_per_rad, "N m/rad")
        check_nonnegative("bending damping", self.bending_damping_nm_s_per_rad, "N m s/rad")

    def scaled(self, radial_factor: float) -> "Bushing":
        """The same bushing with radial stiffness and damping multiplied by ``radial_factor``."""
        check_positive("radial stiffness factor", radial_factor)
        return replace(self, radial_stiffness_n_per_m=self.radial_stiffness_n_per_m * radial_factor,
                       radial_damping_n_s_per_m=self.radial_damping_n_s_per_m * radial_factor)


def load_bushing_defaults() -> dict:
    """Numeric defaults of ``data/bushing.toml`` (keys without ``_source``).

    Returns
    -------
    dict
        ``end_pin_stiffness_factor`` (-), ``bending_stiffness_nm_per_rad`` (N m/rad),
        ``bending_rest_angle_rad`` (rad), ``radial_damping_time_constant_s`` (s),
        ``bending_damping_time_constant_s`` (s), ``radial_stiffness_rule`` (str).
    """
    keys = ("radial_stiffness_rule", "end_pin_stiffness_factor", "bending_stiffness_nm_per_rad",
            "bending_rest_angle_rad", "radial_damping_time_constant_s", "bending_damping_time_constant_s")
    t = table(_BUSHING_FILE, "bushing").require(*keys)
    out = {k: t[k] for k in keys}
    if out["radial_stiffness_rule"] != "ea_over_pitch":
        raise TrackvibError(f"data file {_BUSHING_FILE}: unknown radial_stiffness_rule "
                            f"{out['radial_stiffness_rule']!r}; valid: ea_over_pitch")
    check_positive("end_pin_stiffness_factor", out["end_pin_stiffness_factor"])
    check_nonnegative("bending_stiffness_nm_per_rad", out["bending_stiffness_nm_per_rad"], "N m/rad")
    check_nonnegative("radial_damping_time_constant_s", out["radial_damping_time_constant_s"], "s")
    check_nonnegative("bending_damping_time_constant_s", out["bending_damping_time_constant_s"], "s")
    return out


def bushing_from_track(track: TrackProperties, pitch_length_m: float,
                       bending_stiffness_nm_per_rad: float | None = None,
                       stiffness_factor: float = 1.0) -> Bushing:
    """Bushing giving the chain the strand's axial compliance: k = factor * EA / L_pitch.

    Parameters
    ----------
    track : TrackProperties
        Strand properties (EA in N).
    pitch_length_m : float
        Pin-to-pin pitch length, m.
    bending_stiffness_nm_per_rad : float, optional
        k_t, N m/rad (default from data/bushing.toml).
    stiffness_factor : float
        Multiplier of the radial stiffness (e.g. 1e4 for a nearly inextensible study chain).

    Returns
    -------
    Bushing
        With damping c = tau k, c_t = tau_t k_t (time constants from data/bushing.toml).
    """
    check_positive("pitch_length_m", pitch_length_m, "m")
    check_positive("stiffness_factor", stiffness_factor)
    d = load_bushing_defaults()
    kt = d["bending_stiffness_nm_per_rad"] if bending_stiffness_nm_per_rad is None else bending_stiffness_nm_per_rad
    kt = check_nonnegative("bending stiffness (k_t)", kt, "N m/rad")
    k = stiffness_factor * track.ea_n / pitch_length_m
    return Bushing(radial_stiffness_n_per_m=k,
                   radial_damping_n_s_per_m=d["radial_damping_time_constant_s"] * k,
                   bending_stiffness_nm_per_rad=kt,
                   bending_damping_nm_s_per_rad=d["bending_damping_time_constant_s"] * kt)


def joint_bushing(track: TrackProperties, pitch_a_m: float, pitch_b_m: float,
                  bending_stiffness_nm_per_rad: float | None = None) -> Bushing:
    """Bushing of the pin shared by two chains of pitch lengths ``pitch_a_m`` and ``pitch_b_m`` (m).

    Each adjoining pitch contributes half its compliance, so the pin is the bushing of a pitch of
    the mean length: k = 2 EA / (l_a + l_b) (the rule of :func:`bushing_from_track`).
    """
    return bushing_from_track(track, 0.5 * (pitch_a_m + pitch_b_m), bending_stiffness_nm_per_rad)


@dataclass(frozen=True)
class PinJoint:
    """Connectors of one bushing: radial ``CartesianSpringDamper`` and bending spring (None if k_t = 0)."""

    radial: int
    bending: int | None = None


def join_pitch_ends(mbs, bushing: Bushing, end_a: tuple, end_b: tuple, rest_angle_rad: float | None = None) -> PinJoint:
    """Join two pitch ends by a bushing: the one place where a pin joint is made.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    bushing : Bushing
    end_a, end_b : tuple (position marker, rotation marker, reference angle in rad)
        The pitch end before / after the pin: its ``MarkerBodyPosition`` at the pin, the
        ``MarkerNodeCoordinate`` of the pitch rotation and the pitch's reference angle.
    rest_angle_rad : float, optional
        Relative angle phi_rest at which the bending spring is unstressed (default data/bushing.toml).

    Returns
    -------
    PinJoint
        Radial connector (marker order [a, b]) and the bending spring, moment
        k_t (phi - phi_rest) with phi the angle of pitch b relative to pitch a (omitted when
        k_t = c_t = 0).
    """
    import exudyn.itemInterface as ei
    (pos_a, rot_a, angle_a), (pos_b, rot_b, angle_b) = end_a, end_b
    k, c = bushing.radial_stiffness_n_per_m, bushing.radial_damping_n_s_per_m
    kt, ct = bushing.bending_stiffness_nm_per_rad, bushing.bending_damping_nm_s_per_rad
    radial = mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[pos_a, pos_b], stiffness=[k, k, 0.0], damping=[c, c, 0.0], visualization=_HIDDEN))
    if kt == 0 and ct == 0:
        return PinJoint(radial)
    rest = load_bushing_defaults()["bending_rest_angle_rad"] if rest_angle_rad is None else rest_angle_rad
    # coordinate markers measure displacements from the reference:
    # phi = (theta_ref_b - theta_ref_a) + (q_b - q_a)
    d_ref = float(wrap_angle(angle_b - angle_a))
    bend = mbs.AddObject(ei.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[rot_a, rot_b], stiffness=kt, damping=ct, offset=float(rest) - d_ref, visualization=_HIDDEN))
    return PinJoint(radial, bend)


def join_chains(mbs, chain_a: "Chain", chain_b: "Chain", bushing: Bushing,
                rest_angle_rad: float | None = None) -> PinJoint:
    """Join the last pin of open chain ``chain_a`` to pin 0 of open chain ``chain_b`` by ``bushing``.

    The radial connector is recorded as a support of ``chain_b``'s pin 0 (see
    :meth:`Chain.bushing_forces`).  Use :func:`joint_bushing` for the bushing of the shared pin.
    """
    end_a = (chain_a.right_markers[-1], chain_a.rotation_markers[-1], chain_a.reference_poses[-1, 2])
    end_b = (chain_b.pin_marker(0), chain_b.rotation_markers[0], chain_b.reference_poses[0, 2])
    joint = join_pitch_ends(mbs, bushing, end_a, end_b, rest_angle_rad)
    chain_b.supports.setdefault(0, []).append(joint.radial)
    return joint


# ----------------------------------------------------------------------------- the chain
@dataclass
class Chain:
    """Item indices and geometry of a chain built by :func:`add_chain`.

    Attributes
    ----------
    nodes, bodies : list of int
        ``NodeRigidBody2D`` / ``ObjectRigidBody2D`` of pitch i.
    left_markers, right_markers : list of int
        ``MarkerBodyPosition`` at the left (local x = -L/2) / right (+L/2) pin of pitch i.
    rotation_markers : list of int
        ``MarkerNodeCoordinate`` of the rotation coordinate of pitch i.
    bushings : dict int -> int
        Pin number -> radial ``CartesianSpringDamper`` of an inner pin (open: pins 1..N-1; closed:
        0..N-1, pin 0 joining pitch N-1 to pitch 0).
    bending_springs : dict int -> int
        Pin number -> bending ``CoordinateSpringDamper`` (empty when k_t = 0).
    supports : dict int -> list of int
        Pin number -> support connectors added by the attach helpers.
    reference_poses : ndarray (N, 3)
        Reference centre x, y (m) and angle (rad) of each pitch.
    """

    nodes: list
    bodies: list
    left_markers: list
    right_markers: list
    rotation_markers: list
    mass_markers: list
    bushings: dict
    bending_springs: dict
    supports: dict
    reference_poses: np.ndarray
    pitch_length_m: float
    pitch_mass_kg: float
    pitch_inertia_kg_m2: float
    bushing: Bushing
    closed: bool
    gravity_m_s2: float
    end_pin_stiffness_factor: float = 2.0
    _ode2: np.ndarray | None = field(default=None, repr=False)

    @property
    def n_pitches(self) -> int:
        return len(self.nodes)

    @property
    def n_pins(self) -> int:
        """N + 1 for an open chain, N for a closed one."""
        return self.n_pitches if self.closed else self.n_pitches + 1

    def pin_marker(self, pin: int, side: str = "auto") -> int:
        """Marker of pin ``pin``: on pitch ``pin`` (side 'left'/'auto') or pitch ``pin-1`` ('right').

        For an open chain the last pin N exists only on the right end of pitch N-1.
        """
        pin = check_int("pin", pin, 0, self.n_pins - 1)
        n = self.n_pitches
        if side == "right" or (side == "auto" and not self.closed and pin == n):
            i = (pin - 1) % n
            if not self.closed and pin == 0:
                raise TrackvibError("pin 0 of an open chain has no right-hand pitch side")
            return self.right_markers[i]
        if side not in ("left", "auto"):
            raise TrackvibError(f"unknown pin side {side!r}; valid: auto, left, right")
        if pin >= n:
            raise TrackvibError(f"pin {pin} of an open chain has no left-hand pitch side")
        return self.left_markers[pin]

    def ode2_indices(self, mbs) -> np.ndarray:
        """Global ODE2 indices (N, 3) of (dx, dy, dtheta) of each pitch (after ``mbs.Assemble``)."""
        if self._ode2 is None or len(self._ode2) != self.n_pitches:
            self._ode2 = np.array([mbs.systemData.GetObjectLTGODE2(b) for b in self.bodies], dtype=int)
        return self._ode2

    def pitch_poses(self, mbs, configuration=None, coordinates=None) -> np.ndarray:
        """Centre x, y (m) and angle (rad) of each pitch, shape (N, 3).

        Parameters
        ----------
        configuration : exudyn.ConfigurationType, optional
            Default Current.
        coordinates : ndarray, optional
            A full ODE2 coordinate vector to use instead of the stored configuration.
        """
        if coordinates is None:
            import exudyn as exu
            cfg = exu.ConfigurationType.Current if configuration is None else configuration
            coordinates = mbs.systemData.GetODE2Coordinates(cfg)
        q = np.asarray(coordinates)[self.ode2_indices(mbs)]
        return self.reference_poses + q

    def pin_positions(self, mbs, configuration=None, coordinates=None) -> np.ndarray:
        """Pin positions, m: (N+1, 2) open / (N, 2) closed; an inner pin is the mean of its two
        pitch-end points (they differ by the bushing deflection)."""
        pose = self.pitch_poses(mbs, configuration, coordinates)
        half = 0.5 * self.pitch_length_m
        e = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
        left = pose[:, :2] - half * e
        right = pose[:, :2] + half * e
        if self.closed:
            return 0.5 * (left + np.roll(right, 1, axis=0))
        pins = np.empty((self.n_pitches + 1, 2))
        pins[0] = left[0]
        pins[-1] = right[-1]
        pins[1:-1] = 0.5 * (left[1:] + right[:-1])
        return pins

    def bushing_forces(self, mbs, configuration=None) -> dict:
        """Force vector (N, 2-array) of every radial connector (inner bushings and supports).

        Returns
        -------
        dict
            pin -> list of 2-arrays: exudyn's connector force k (p1 - p0 - offset) (+ damping),
            i.e. the force the spring exerts on its *first* marker, in N.
        """
        import exudyn as exu
        cfg = exu.ConfigurationType.Current if configuration is None else configuration
        out = {}
        for pin, obj in self.bushings.items():
            out.setdefault(pin, []).append(np.asarray(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force,
                                                                          configuration=cfg))[:2])
        for pin, objs in self.supports.items():
            for obj in objs:
                out.setdefault(pin, []).append(np.asarray(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force,
                                                                              configuration=cfg))[:2])
        return out

    def pin_jacobian(self, mbs, pin: int, configuration=None) -> np.ndarray:
        """(2, n_ode2) matrix mapping small ODE2 increments to the (x, y) displacement (m) of pin ``pin``
        (linearised at ``configuration``, default Current; inner pins = mean of the two pitch ends).

        Use it to sample mode shapes or harmonic responses at the pins.
        """
        pin = check_int("pin", pin, 0, self.n_pins - 1)
        pose = self.pitch_poses(mbs, configuration)
        idx = self.ode2_indices(mbs)
        n_ode2 = mbs.systemData.ODE2Size()
        half = 0.5 * self.pitch_length_m
        n = self.n_pitches
        ends = []  # (pitch, sign): sign +1 right end, -1 left end
        if self.closed:
            ends = [((pin - 1) % n, 1.0), (pin, -1.0)]
        elif pin == 0:
            ends = [(0, -1.0)]
        elif pin == n:
            ends = [(n - 1, 1.0)]
        else:
            ends = [(pin - 1, 1.0), (pin, -1.0)]
        jac = np.zeros((2, n_ode2))
        for i, sign in ends:
            th = pose[i, 2]
            w = 1.0 / len(ends)
            jac[0, idx[i, 0]] += w
            jac[1, idx[i, 1]] += w
            jac[0, idx[i, 2]] += -w * sign * half * math.sin(th)
            jac[1, idx[i, 2]] += w * sign * half * math.cos(th)
        return jac

    def pin_positions_reference(self) -> np.ndarray:
        """Pin positions (m) of the reference placement (no system state needed)."""
        half = 0.5 * self.pitch_length_m
        pose = self.reference_poses
        e = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
        left, right = pose[:, :2] - half * e, pose[:, :2] + half * e
        if self.closed:
            return 0.5 * (left + np.roll(right, 1, axis=0))
        return np.vstack([left[:1], 0.5 * (left[1:] + right[:-1]), right[-1:]])

    @property
    def end_pin_stiffness_n_per_m(self) -> float:
        """Default stiffness of an end-pin (support) bushing, N/m."""
        return self.end_pin_stiffness_factor * self.bushing.radial_stiffness_n_per_m


def wrap_angle(a):
    """Angle(s) wrapped to [-pi, pi), rad."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def add_chain(mbs, pin_positions, track: TrackProperties, bushing: Bushing, *, closed: bool = False,
              pitch_length_m: float | None = None, pitch_mass_kg: float | None = None,
              pitch_inertia_kg_m2: float | None = None, gravity_m_s2: float | None = None,
              bending_rest_angle_rad=None, reference_poses=None) -> Chain:
    """Add N rigid pitches joined by bushings to ``mbs`` (not assembled).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    pin_positions : array (N+1, 2) for an open chain, (N, 2) for a closed one, m
        Reference pin positions.  Pitch i is placed at the midpoint of pins i, i+1 and along their
        chord; if the chord differs from ``pitch_length_m`` the bushings start deflected (use this
        to start statics close to a tensioned shape).
    track : TrackProperties
        rho (kg/m) for the pitch mass, g (m/s^2) for gravity.
    bushing : Bushing
        Inner-pin bushing (see :func:`bushing_from_track`).
    closed : bool
        Join pitch N-1 to pitch 0 (pin 0).
    pitch_length_m : float, optional
        Pin-to-pin length of each rigid pitch, m; default the mean pin-to-pin distance.
    pitch_mass_kg : float, optional
        Default rho * L_pitch.
    pitch_inertia_kg_m2 : float, optional
        About the pitch centre; default uniform bar m L_pitch^2 / 12.
    gravity_m_s2 : float, optional
        Default ``track.gravity_m_s2``; 0 switches gravity off.  Acts in -y.
    bending_rest_angle_rad : float or array, optional
        Relative angle phi_rest (rad) at which each bending spring is unstressed (one value or one
        per bending spring in pin order); default from data/bushing.toml (0 = straight).
    reference_poses : array (N, 3), optional
        Explicit reference centre x, y (m) and angle (rad) of each pitch, overriding the placement
        from ``pin_positions`` (which then only fixes N and the default pitch length).

    Returns
    -------
    Chain
    """
    import exudyn.itemInterface as ei

    pins = np.asarray(pin_positions, dtype=float)
    if pins.ndim != 2 or pins.shape[1] != 2:
        raise TrackvibError(f"pin_positions must have shape (pins, 2), got {pins.shape}")
    if not np.all(np.isfinite(pins)):
        raise TrackvibError("pin_positions must be finite")
    n = len(pins) if closed else len(pins) - 1
    check_int("pitches", n, 2 if not closed else 3)
    nxt = np.roll(pins, -1, axis=0)[:n] if closed else pins[1:]
    chords = nxt - pins[:n]
    chord_len = np.hypot(chords[:, 0], chords[:, 1])
    if np.any(chord_len <= 0):
        raise TrackvibError("pin_positions: two consecutive pins coincide")
    ell = float(np.mean(chord_len)) if pitch_length_m is None else check_positive("pitch_length_m", pitch_length_m, "m")
    mass = track.density_kg_per_m * ell if pitch_mass_kg is None else check_positive("pitch_mass_kg", pitch_mass_kg, "kg")
    inertia = mass * ell ** 2 / 12.0 if pitch_inertia_kg_m2 is None else check_positive(
        "pitch_inertia_kg_m2", pitch_inertia_kg_m2, "kg m^2")
    g = track.gravity_m_s2 if gravity_m_s2 is None else check_nonnegative("gravity_m_s2", gravity_m_s2, "m/s^2")
    defaults = load_bushing_defaults()
    n_bend = n if closed else n - 1
    rest = defaults["bending_rest_angle_rad"] if bending_rest_angle_rad is None else bending_rest_angle_rad
    rest = np.broadcast_to(np.asarray(rest, dtype=float), (n_bend,)) if np.ndim(rest) == 0 else np.asarray(rest, float)
    if rest.shape != (n_bend,):
        raise TrackvibError(f"bending_rest_angle_rad must be one value or {n_bend} values, got {rest.shape}")

    if reference_poses is None:
        centres = pins[:n] + 0.5 * chords
        angles = np.arctan2(chords[:, 1], chords[:, 0])
        if closed:  # unwrap so consecutive angles differ by less than pi
            angles = np.unwrap(angles)
        poses = np.column_stack([centres, angles])
    else:
        poses = np.array(reference_poses, dtype=float)
        if poses.shape != (n, 3) or not np.all(np.isfinite(poses)):
            raise TrackvibError(f"reference_poses must be finite with shape ({n}, 3), got {poses.shape}")
    half = 0.5 * ell

    nodes, bodies, lm, rm, rotm, massm = [], [], [], [], [], []
    for i in range(n):
        nd = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=[float(v) for v in poses[i]],
                                            visualization=_HIDDEN))
        body = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=nd, mass=mass, inertia=inertia,
                                                  visualization={"show": False, "graphicsDataUserFunction": 0,
                                                                 "graphicsData": []}))
        nodes.append(nd)
        bodies.append(body)
        lm.append(mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body, localPosition=[-half, 0.0, 0.0])))
        rm.append(mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body, localPosition=[half, 0.0, 0.0])))
        rotm.append(mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nd, coordinate=2)))
        mm = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=body))
        massm.append(mm)
        if g > 0:
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=mm, loadVector=[0.0, -g, 0.0]))

    bushings, bending = {}, {}
    joints = [(j, j - 1, j) for j in range(1, n)]  # (pin, pitch before, pitch after)
    if closed:
        joints = [(0, n - 1, 0)] + joints
    for pin, a, b in joints:
        joint = join_pitch_ends(mbs, bushing, (rm[a], rotm[a], poses[a, 2]), (lm[b], rotm[b], poses[b, 2]),
                                rest_angle_rad=float(rest[pin - 1] if not closed else rest[pin]))  # pin order
        bushings[pin] = joint.radial
        if joint.bending is not None:
            bending[pin] = joint.bending
    return Chain(nodes=nodes, bodies=bodies, left_markers=lm, right_markers=rm, rotation_markers=rotm,
                 mass_markers=massm, bushings=bushings, bending_springs=bending, supports={},
                 reference_poses=poses, pitch_length_m=ell, pitch_mass_kg=mass, pitch_inertia_kg_m2=inertia,
                 bushing=bushing, closed=closed, gravity_m_s2=g,
                 end_pin_stiffness_factor=float(defaults["end_pin_stiffness_factor"]))


# ----------------------------------------------------------------------------- supports


def ground_marker(mbs, position) -> int:
    """A ``MarkerBodyPosition`` on a new ``ObjectGround`` at ``position`` (x, y in m)."""
    import exudyn.itemInterface as ei
    x, y = (float(v) for v in position)
    gnd = mbs.AddObject(ei.ObjectGround(referencePosition=[x, y, 0.0],
                                        visualization={"show": False, "graphicsDataUserFunction": 0,
                                                       "graphicsData": []}))
    return mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=gnd, localPosition=[0.0, 0.0, 0.0]))


def attach_pin_to_marker(mbs, chain: Chain, pin: int, marker: int, stiffness_n_per_m: float | None = None,
                         damping_n_s_per_m: float | None = None, side: str = "auto") -> int:
    """Join pin ``pin`` of the chain to ``marker`` (ground, moving point or wheel) by a bushing.

    Parameters
    ----------
    stiffness_n_per_m : float, optional
        Default ``chain.end_pin_stiffness_n_per_m`` (2k: an end pin's half of the chain compliance).
    damping_n_s_per_m : float, optional
        Default the same factor times the inner bushing damping.

    Returns
    -------
    int
        The ``CartesianSpringDamper`` (marker order [support, pin]: its force output is the force on
        the support side, i.e. the spring pulls the pin with -force).
    """
    import exudyn.itemInterface as ei
    k = chain.end_pin_stiffness_n_per_m if stiffness_n_per_m is None else check_positive(
        "support stiffness", stiffness_n_per_m, "N/m")
    c = chain.end_pin_stiffness_factor * chain.bushing.radial_damping_n_s_per_m if damping_n_s_per_m is None \
        else check_nonnegative("support damping", damping_n_s_per_m, "N s/m")
    obj = mbs.AddObject(ei.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[marker, chain.pin_marker(pin, side)], stiffness=[k, k, 0.0], damping=[c, c, 0.0],
        visualization=_HIDDEN))
    chain.supports.setdefault(pin, []).append(obj)
    return obj


def attach_pin_to_ground(mbs, chain: Chain, pin: int, position=None, stiffness_n_per_m: float | None = None,
                         damping_n_s_per_m: float | None = None) -> int:
    """Fix pin ``pin`` to ground at ``position`` (default: its reference position) by a bushing."""
    if position is None:
        position = chain.pin_positions_reference()[pin]
    return attach_pin_to_marker(mbs, chain, pin, ground_marker(mbs, position), stiffness_n_per_m,
                                damping_n_s_per_m)


@dataclass
class MovingPoint:
    """A point (``NodePoint2D`` + ``MassPoint2D``) whose x and y are prescribed.

    Attributes
    ----------
    node, body, marker : int
        Node, mass point and its ``MarkerBodyPosition`` (attach pins or springs to ``marker``).
    constraints : tuple of int
        ``CoordinateConstraint`` of x and y: coordinate = offset (m, displacement from ``position``).
    reference_position : ndarray (2,)
    """

    node: int
    body: int
    marker: int
    constraints: tuple
    reference_position: np.ndarray

    def ode2_indices(self, mbs) -> np.ndarray:
        """Global ODE2 indices of the point's (x, y) displacement (after Assemble)."""
        return np.array(mbs.systemData.GetObjectLTGODE2(self.body), dtype=int)

    def set_offset(self, mbs, displacement) -> None:
        """Prescribe a constant displacement (dx, dy), m, from the reference position."""
        for con, d in zip(self.constraints, displacement):
            mbs.SetObjectParameter(con, "offset", float(d))

    def prescribe(self, mbs, displacement_x=None, displacement_y=None) -> None:
        """Prescribe time histories u(t) (callables of t in s -> m) of x and/or y.

        Uses the constraints' ``offsetUserFunction`` (Python; fine for short checks).  Call
        ``mbs.Assemble()`` afterwards.  ``None`` leaves that direction at its constant offset.
        """
        for con, fn in zip(self.constraints, (displacement_x, displacement_y)):
            if fn is None:
                continue
            mbs.SetObjectParameter(con, "offsetUserFunction", lambda mbs_, t, item, off, fn=fn: float(fn(t)))


def add_moving_point(mbs, position, mass_kg: float = 1.0) -> MovingPoint:
    """A point at ``position`` (m) held by x and y ``CoordinateConstraint``s to ground.

    Its mass (kg) only keeps the mass matrix regular; its coordinates are prescribed, and
    :mod:`multibody.linear` removes them from the free coordinates.
    """
    import exudyn.itemInterface as ei
    x, y = (float(v) for v in position)
    check_positive("moving point mass", mass_kg, "kg")
    nd = mbs.AddNode(ei.NodePoint2D(referenceCoordinates=[x, y], visualization=_HIDDEN))
    body = mbs.AddObject(ei.ObjectMassPoint2D(nodeNumber=nd, mass=mass_kg,
                                              visualization={"show": False, "graphicsData": []}))
    marker = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    gnode = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[x, y, 0.0], visualization=_HIDDEN))
    cons = []
    for coord in (0, 1):
        mg = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=gnode, coordinate=coord))
        mp = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nd, coordinate=coord))
        # constraint: q_mp * factor1 - q_mg = offset  (q_mg = 0 for ground)
        cons.append(mbs.AddObject(ei.ObjectConnectorCoordinate(markerNumbers=[mg, mp], offset=0.0,
                                                               visualization=_HIDDEN)))
    return MovingPoint(node=nd, body=body, marker=marker, constraints=tuple(cons),
                       reference_position=np.array([x, y]))


def attach_pin_to_moving_point(mbs, chain: Chain, pin: int, point: MovingPoint,
                               stiffness_n_per_m: float | None = None,
                               damping_n_s_per_m: float | None = None) -> int:
    """Join pin ``pin`` to a :class:`MovingPoint` by an end bushing (see :func:`attach_pin_to_marker`)."""
    return attach_pin_to_marker(mbs, chain, pin, point.marker, stiffness_n_per_m, damping_n_s_per_m)
