"""Pitch-wheel engagement: the belt path around the wheels and the seat (contact) logic.

Polygonal action is not prescribed anywhere: pins are rigidly spaced (rigid pitches + stiff
bushings), and a pin *seats* on a wheel where it meets the wheel's pitch circle.  The chordal
rise and fall of the free spans then follows from the polygon geometry of the seated pins.

Seat model (the no-slip / traction mechanism)
---------------------------------------------
Traction is given by **seat springs that engage and release as pitches wrap** (an equivalent of
sprocket teeth / no-slip wrap).  (The alternative, physical contact with friction in exudyn's C++,
is ``engagement = "contact"`` of :mod:`multibody.running`, built by :mod:`multibody.contact`.)
The seat model:

* **Engage** (contact): a free pin whose distance to a wheel centre drops to the pitch radius R
  while approaching (radial velocity <= 0) is seated: an isotropic spring-damper (stiffness
  k_seat) joins the pin to the point of the wheel where it touched (projected onto the pitch
  circle, fixed in the wheel frame).  From then on the pin rotates with the wheel (no slip).
  This is also the no-penetration contact of free pins next to a wheel.
* **Release** (unilateral): a seated pin is released when its seat spring *pulls* it towards the
  wheel by more than ``release_force_n`` (the chain tension lifts it off: the departure point of
  the wrap emerges from the force balance, not from a prescribed angle), or when it leaves the
  wheel's safety sector (static wrap arc widened by ``margin`` pitch angles).
* **Ground** (lower run): a pin between the rear and front roadwheel bottoms that comes down to
  the ground line (y = 0) is held vertically (frictionless: free to slide along the ground, so
  the sprocket is the only prescribed speed); released when the ground would pull it down.

All decisions are taken once per time step (``preStepUserFunction``) from the state at the
start of the step; the springs themselves are exudyn connectors (C++), so the Newton iterations
see the exact seat stiffness.

Belt path: the static reference path is the belt around the loop wheels (external tangents +
arcs, every wheel on the left of increasing S, data/geometry.toml conventions); the ground run is
the tangent from the rear to the front roadwheel.  :func:`polygon_pins` walks the path with a
constant chord (the pins of a taut polygonal chain: pins on arcs lie on the pitch circles).

Public API
----------
``BeltPath`` (``point(s)``, ``length_m``, ``arcs``, ``lines``, ``distance_to_path(points)``),
``belt_path(centres, radii) -> BeltPath``, ``polygon_pins(path, chord_m, n_pins, s0_m=0.0)``,
``SeatState`` and ``update_seats(...)`` (the per-step decision, pure numpy).
Units: SI (m, rad, N).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from continuum.shared.errors import TrackvibError

TWO_PI = 2.0 * math.pi


def _rot90(v):
    return np.array([-v[1], v[0]])


def external_tangent(c_a, r_a, c_b, r_b):
    """Tangent from circle a to circle b with both circles on the left of the travel direction.

    Returns
    -------
    p_a, p_b : ndarray (2,)
        Tangent points on a and b, m.
    t : ndarray (2,)
        Unit travel direction a -> b.
    """
    c_a, c_b = np.asarray(c_a, float), np.asarray(c_b, float)
    d = c_b - c_a
    dist = float(np.hypot(*d))
    if dist <= abs(r_b - r_a):
        raise TrackvibError("belt path: one wheel lies inside another (no external tangent)")
    beta = math.atan2(d[1], d[0])
    gam = math.acos((r_b - r_a) / dist)
    for psi in (beta + gam, beta - gam):
        n = np.array([math.cos(psi), math.sin(psi)])  # left normal of t (towards the centres)
        t = np.array([n[1], -n[0]])
        if t @ d > 0:
            p_a, p_b = c_a - r_a * n, c_b - r_b * n
            return p_a, p_b, (p_b - p_a) / np.hypot(*(p_b - p_a))
    raise TrackvibError("belt path: no external tangent found")


@dataclass
class BeltPath:
    """Closed belt path: alternating straight runs and arcs, in loop (S) order.

    Attributes
    ----------
    lines : list of (start (2,), end (2,))
        Straight runs; line i ends on wheel i+1 (mod n) and starts on wheel i.
    arcs : list of (centre (2,), radius, angle_start, angle_end)
        Wrap arc on wheel i (counter-clockwise from angle_start to angle_end > angle_start), rad.
    starts_m : ndarray
        Arclength where each piece starts, pieces ordered line0, arc1, line1, arc2, ..., arc0.
    length_m : float
    """

    lines: list
    arcs: list
    pieces: list
    starts_m: np.ndarray
    length_m: float

    def point(self, s_m: float) -> np.ndarray:
        """Point at arclength s (m, taken modulo the loop length) from the start of line 0."""
        s = float(s_m) % self.length_m
        k = int(np.searchsorted(self.starts_m, s, side="right") - 1)
        kind, data = self.pieces[k]
        ds = s - self.starts_m[k]
        if kind == "line":
            p0, p1 = data
            return p0 + ds * (p1 - p0) / np.hypot(*(p1 - p0))
        c, r, a0, _ = data
        a = a0 + ds / r
        return c + r * np.array([math.cos(a), math.sin(a)])

    def piece_of(self, s_m: float) -> tuple:
        """(kind, index of the line/wheel) at arclength s."""
        s = float(s_m) % self.length_m
        k = int(np.searchsorted(self.starts_m, s, side="right") - 1)
        return self.pieces[k][0], self.piece_index[k]

    def distance_to_path(self, points) -> np.ndarray:
        """Distance (m) of each point (n, 2) to the path."""
        p = np.asarray(points, float)
        best = np.full(len(p), np.inf)
        for p0, p1 in self.lines:
            d = p1 - p0
            u = np.clip(((p - p0) @ d) / (d @ d), 0.0, 1.0)
            best = np.minimum(best, np.hypot(*(p - (p0 + u[:, None] * d)).T))
        for c, r, a0, a1 in self.arcs:
            rel = p - c
            ang = np.arctan2(rel[:, 1], rel[:, 0])
            inside = ((ang - a0) % TWO_PI) <= (a1 - a0)
            radial = np.abs(np.hypot(*rel.T) - r)
            e0 = c + r * np.array([math.cos(a0), math.sin(a0)])
            e1 = c + r * np.array([math.cos(a1), math.sin(a1)])
            ends = np.minimum(np.hypot(*(p - e0).T), np.hypot(*(p - e1).T))
            best = np.minimum(best, np.where(inside, radial, ends))
        return best


def belt_path(centres, radii) -> BeltPath:
    """Belt around the wheels ``centres`` (n, 2) / ``radii`` (n,) in loop order (S increasing).

    Line i runs from wheel i to wheel i+1 (mod n); arc i is the wrap on wheel i.  The path starts
    at the start of line 0 (the tangent point where span 1 leaves the front roadwheel).
    """
    c = np.asarray(centres, float)
    r = np.asarray(radii, float)
    n = len(c)
    lines = [external_tangent(c[i], r[i], c[(i + 1) % n], r[(i + 1) % n]) for i in range(n)]
    arcs = []
    for i in range(n):
        p_in = lines[(i - 1) % n][1]   # line i-1 ends on wheel i
        p_out = lines[i][0]            # line i starts on wheel i
        a0 = math.atan2(*(p_in - c[i])[::-1])
        a1 = math.atan2(*(p_out - c[i])[::-1])
        a1 = a0 + (a1 - a0) % TWO_PI
        arcs.append((c[i], float(r[i]), a0, a1))
    pieces, index, starts, s = [], [], [], 0.0
    for i in range(n):
        p0, p1, _ = lines[i]
        pieces.append(("line", (p0, p1)))
        index.append(i)
        starts.append(s)
        s += float(np.hypot(*(p1 - p0)))
        j = (i + 1) % n
        cj, rj, a0, a1 = arcs[j]
        pieces.append(("arc", arcs[j]))
        index.append(j)
        starts.append(s)
        s += rj * (a1 - a0)
    path = BeltPath(lines=[(l[0], l[1]) for l in lines], arcs=arcs, pieces=pieces,
                    starts_m=np.array(starts), length_m=s)
    path.piece_index = index
    return path


def polygon_pins(path: BeltPath, chord_m: float, n_pins: int, s0_m: float = 0.0):
    """Walk ``path`` placing pins at constant Euclidean spacing ``chord_m``.

    Returns
    -------
    pins : ndarray (n_pins, 2)
    s : ndarray (n_pins + 1,)
        Arclength of each pin and of the (n_pins+1)-th point that closes the loop when it equals
        ``s0_m + path.length_m``.
    """
    s = [float(s0_m)]
    pins = [path.point(s0_m)]
    for _ in range(n_pins):
        p = pins[-1]
        f = lambda x: float(np.hypot(*(path.point(x) - p))) - chord_m  # noqa: E731
        lo, hi = s[-1] + 0.999 * chord_m, s[-1] + 1.8 * chord_m
        s_new = scipy.optimize.brentq(f, lo, hi, xtol=1e-13)
        s.append(s_new)
        pins.append(path.point(s_new))
    return np.array(pins[:-1]), np.array(s)


# ----------------------------------------------------------------------------- seat logic
@dataclass
class SeatState:
    """Per-pin engagement state.

    Attributes
    ----------
    wheel : ndarray of int (n_pins,)
        Wheel the pin is seated on, -1 if none.
    ground : ndarray of bool (n_pins,)
        Pin held on the ground.
    armed : ndarray of bool (n_pins, n_wheels)
        Pin may seat on the wheel (False after a release until it has moved away).
    """

    wheel: np.ndarray
    ground: np.ndarray
    armed: np.ndarray = None

    def __post_init__(self):
        if self.armed is None:
            self.armed = np.ones((len(self.wheel), 6), dtype=bool)


def update_seats(state: SeatState, pins, pin_vel, centres, centre_vel, radii, angles, anchors_world,
                 sectors, ground_band_x, release_deflection_m, ground_release_deflection_m,
                 rearm_distance_m: float = 0.0, ground_height=None):
    """Decide engage / release for every pin (pure numpy; the caller applies the changes).

    Parameters
    ----------
    pins, pin_vel : ndarray (n, 2)
        Pin positions (m) and velocities (m/s).
    centres, centre_vel : ndarray (w, 2)
        Wheel centres and their velocities.
    radii : ndarray (w,)
        Pitch radii, m.
    angles : ndarray (w,)
        Wheel rotation angles (unused here; anchors are given in the world frame), rad.
    anchors_world : ndarray (n, 2)
        Current world position of each seated pin's anchor (rows of unseated pins ignored).
    sectors : ndarray (w, 2)
        Allowed sector (angle_start, angle_end) of each wheel, rad (start < end, CCW).
    ground_band_x : (x_min, x_max)
        Ground contact band, m.
    release_deflection_m, ground_release_deflection_m : float
        Release when the seat spring pulls the pin towards the wheel/ground by more than this.
    rearm_distance_m : float
        A pin released from a wheel may seat on it again only after it has been farther than
        R + rearm_distance_m from its centre (``state.armed``): no release/re-seat chatter at
        the departure point.
    ground_height : ndarray (n,), optional
        Height of the ground under each pin, m (default 0: the static ground line y = 0).

    Returns
    -------
    engage : list of (pin, wheel, anchor_world (2,))
    release : list of pin
    ground_on, ground_off : list of pin
    """
    engage, release, g_on, g_off = [], [], [], []
    wheel, armed = state.wheel, state.armed
    seated = wheel >= 0
    # --- seated pins: release on tensile contact or outside the sector
    js = seated.nonzero()[0]
    if len(js):
        release = _seat_releases(js, wheel[js], pins[js], anchors_world[js], centres, sectors,
                                 release_deflection_m)
        if release:
            armed[release, wheel[release]] = False
    # --- free pins: contact with wheels
    dx = pins[:, 0:1] - centres[:, 0]                           # (n, w) pin - centre, m
    dy = pins[:, 1:2] - centres[:, 1]
    d = np.hypot(dx, dy)
    armed |= d > radii + rearm_distance_m
    touch = d <= radii
    touch &= armed
    touch[js] = False
    cand_j, cand_w = touch.nonzero()
    for j, w in zip(cand_j.tolist(), cand_w.tolist()):
        r = np.array((dx[j, w], dy[j, w]))
        if (pin_vel[j] - centre_vel[w]) @ r > 0.0:        # moving away: no contact
            continue
        ang = math.atan2(r[1], r[0])
        if (ang - sectors[w, 0]) % TWO_PI > sectors[w, 1] - sectors[w, 0]:
            continue
        if any(e[0] == j for e in engage):
            continue
        engage.append((j, w, centres[w] + radii[w] * r / d[j, w]))
    # --- ground
    g_on, g_off = _ground_switches(state.ground, seated, pins, pin_vel, ground_band_x, ground_release_deflection_m,
                                   ground_height, {e[0] for e in engage})
    return engage, release, g_on, g_off


def _seat_releases(js, w, pins, anchors, centres, sectors, release_deflection_m) -> list:
    """Seated pins ``js`` (on wheels ``w``) to release: the seat spring pulls the pin towards the wheel
    by more than ``release_deflection_m`` (m) on the departure half of the sector, or the pin left the
    sector.  ``pins`` / ``anchors`` are the rows of those pins (m)."""
    rel = pins - centres[w]
    d = np.hypot(rel[:, 0], rel[:, 1])
    u = rel / d[:, None]
    pull = np.einsum("nk,nk->n", pins - anchors, u)      # > 0: spring pulls the pin in
    ang = np.arctan2(rel[:, 1], rel[:, 0])
    sec = sectors[w]
    a_in = (ang - sec[:, 0]) % TWO_PI                      # angle into the sector from its start, rad
    width = sec[:, 1] - sec[:, 0]
    # tension lifts a pin off only on the departure side (travel is clockwise, -S: pins
    # arrive at the sector end and depart at its start); arrival rebounds do not release
    out = (pull > release_deflection_m) & (a_in <= 0.5 * width)
    out |= ~(a_in <= width)
    return js[out].tolist()


def _ground_switches(ground, seated, pins, pin_vel, ground_band_x, ground_release_deflection_m, ground_height,
                     engaging) -> tuple:
    """(ground_on, ground_off) pin lists of :func:`update_seats`; ``engaging``: set of the pins seating
    on a wheel this step (they leave the ground, and do not land on it)."""
    x_lo, x_hi = ground_band_x
    x = pins[:, 0]
    lift = pins[:, 1] if ground_height is None else pins[:, 1] - ground_height   # height above the ground, m
    # the few pins on the ground, one by one: lifted off, out of the band, or seated
    g_off = [j for j in ground.nonzero()[0].tolist()
             if lift[j] > ground_release_deflection_m or x[j] < x_lo or x[j] > x_hi or seated[j]]
    cand = ~(ground | seated) & (lift <= 0.0) & (pin_vel[:, 1] <= 0.0) & (x >= x_lo) & (x <= x_hi)
    g_on = [j for j in cand.nonzero()[0].tolist() if j not in engaging]
    # a pin seating on a wheel leaves the ground
    for j in engaging:
        if ground[j] and j not in g_off:
            g_off.append(j)
    return g_on, g_off


def link_contacts(active, left, right, centres, radii, release_deflection_m):
    """Frictionless contact of the pitch links (segments) with the support rollers.

    A support roller touches the track's links, not its pins (2-degree wrap, a pitch longer than
    the roller's arc): a pitch whose segment comes within the pitch radius R of a roller centre
    is pushed out along the centre -> closest-point line (a distance spring, normal force only),
    released when that spring would pull (unilateral).

    Parameters
    ----------
    active : ndarray of int (n_pitches, r)
        1 where pitch i is in contact with roller k.
    left, right : ndarray (n_pitches, 2)
        Pitch end points, m.
    centres : ndarray (r, 2), radii : ndarray (r,)
    release_deflection_m : float

    Returns
    -------
    engage, release : list of (pitch, roller)
    local_x : ndarray (n_pitches, r)
        Closest point of each pitch to each roller, as the local coordinate along the pitch from
        its centre (m), for updating the contact markers.
    """
    d = right - left                                        # (n, 2)
    ell2 = np.einsum("nk,nk->n", d, d)
    rel = centres[None, :, :] - left[:, None, :]            # (n, r, 2)
    u = (np.einsum("nrk,nk->nr", rel, d) / ell2[:, None]).clip(0.0, 1.0)
    closest_x = left[:, 0:1] + u * d[:, 0:1]                  # (n, r) closest point of pitch i to roller k, m
    closest_y = left[:, 1:2] + u * d[:, 1:2]
    dist = np.hypot(closest_x - centres[:, 0], closest_y - centres[:, 1])
    local_x = (u - 0.5) * np.sqrt(ell2)[:, None]
    new = dist < radii
    new &= active == 0
    lost = dist > radii + release_deflection_m
    lost &= active == 1
    engage = list(zip(*(ix.tolist() for ix in new.nonzero())))
    release = list(zip(*(ix.tolist() for ix in lost.nonzero())))
    return engage, release, local_x
