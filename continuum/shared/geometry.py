"""Track geometry of the example vehicle, shared by the continuum and the multibody model.

The paper gives only the five free upper-span lengths and the wheel radii (Table 3); the wheel
centres, the roadwheels, the roadarms and the closed loop are solved here from the documented
assumptions of ``data/geometry_assumptions.toml`` so that the spans between tangent points have
the Table-3 lengths (Fig 6, sec 4.1).  The module provides

* the span inclinations theta_i (equilibrium curvature K_i = rho g cos(theta_i)/P0, eqs (3), (11)),
* the roadarm constants k_u1, k_v1, k_u5, k_v5 of eqs (17)-(18),
* the pitch count of the closed loop and the fractional pitch counts between the polygonal-action
  sites used for the phases of eqs (19)-(22) / App. A.

Frame and sign conventions (also in ``data/README.md``)
------------------------------------------------------
* x forward (direction of travel), y up, origin on the ground below the front roadwheel centre;
  the lower run's pitch line lies on the ground (y = 0).
* The loop is traversed counter-clockwise in this view: span 1 runs from the front roadwheel
  (S = 0) up to the idler, spans 2-4 rearward over the rollers, span 5 from the sprocket down to
  the rear roadwheel; every wheel lies on the left of the direction of travel.
* ``span_tangents[i]`` is the unit vector of increasing S (direction of U_i);
  ``span_normals[i]`` is the unit normal with a positive vertical component: the side of the
  centre of the sag curvature, which is the positive V_i of eqs (1)-(2) (the dynamic strain
  U_,S - K V of eq (15) drops when the span moves towards its centre of curvature).
* ``span_inclinations_rad[i]`` = asin(t_y): chord angle to the horizontal, positive when the span
  rises in the direction of increasing S (span 1 > 0, span 5 < 0).
* Roadarm angle alpha > 0 when the roadwheel centre moves up.  ``k_u = l_arm * o.t`` and
  ``k_v = l_arm * o.n`` (m/rad) with o the unit direction of the wheel-centre motion for
  d(alpha) > 0; the span end point is taken to move with the wheel centre (the paper's definition).

Regenerate ``data/geometry.toml`` and ``data/geometry.png`` with
``python -m continuum.shared.geometry --write``.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import TrackvibError, check_int, check_positive, check_range
from .layout import LAYOUT
from .params import load_span_lengths, load_track, load_wheels
from .tables import Table, data_dir, read_toml, table

ASSUMPTIONS_FILE = "geometry_assumptions.toml"
GEOMETRY_FILE = "geometry.toml"
PLOT_FILE = "geometry.png"
REGENERATE_COMMAND = "python -m continuum.shared.geometry --write"

#: wheels the loop wraps, in loop order starting at the front roadwheel
LOOP_WHEELS = LAYOUT.loop_wheels
#: polygonal-action sites of eqs (19)-(22), in order along the upper run
SITES = LAYOUT.polygonal_sites
#: loop segments in loop order, starting at the span-1 tangent point on the front roadwheel
SEGMENTS = tuple(x for i, w in enumerate(LAYOUT.loop_wheels[1:], start=1)
                 for x in (f"span{i}", f"{w}_arc")) + ("lower_run", f"{LAYOUT.loop_wheels[0]}_arc")

_TWO_PI = 2.0 * math.pi
#: number of free spans; loop index of the idler (its height closes the loop)
_N_SPANS = LAYOUT.n_spans
_IDLER = LAYOUT.wheel_index(LAYOUT.idler)


# ----------------------------------------------------------------------------- assumptions
@dataclass(frozen=True)
class GeometryAssumptions:
    """Inputs of the geometry solve (SI units).

    Parameters
    ----------
    span_lengths_m : tuple of n_spans float
        Free span lengths L_1..L_5 between tangent points (Table 3), m.
    wheel_radii_m : tuple of n_spans - 1 float
        Radii of the upper loop wheels (idler, roller 1, roller 2, sprocket) at the pitch line (Table 3), m.
    pitch_length_m : float
        Pin-to-pin pitch length (inferred), m.
    roadwheel_count : int
        Roadwheels per side (>= 2), equally spaced on the lower run.
    roadwheel_radius_m : float
        Roadwheel radius at the track pitch line, m.
    roadwheel_centre_height_m : float
        Height of the roadwheel centres above the lower-run pitch line (= radius on flat ground), m.
    idler_centre_height_m : float
        Height of the idler centre above the ground, m.
    roller_deflection_rad : tuple of float
        Angle by which the upper run turns over each roller of ``LAYOUT.rollers`` (their wrap angles), rad.
    pitch_count : int
        Number of pitches of the closed loop; the loop length is solved to pitch_count * pitch.
    roadarm_length_m : tuple of 2 float
        Front and rear roadarm lengths (pivot to wheel centre), m.
    roadarm_static_angle_rad : tuple of 2 float
        Static angle of the front and rear (trailing) roadarms below the horizontal, rad.
    initial_guess_rad : tuple of 3 float
        Starting span-1 angle, idler wrap, sprocket wrap of the Newton solve, rad.
    """

    span_lengths_m: tuple
    wheel_radii_m: tuple
    pitch_length_m: float
    roadwheel_count: int
    roadwheel_radius_m: float
    roadwheel_centre_height_m: float
    idler_centre_height_m: float
    roller_deflection_rad: tuple
    pitch_count: int
    roadarm_length_m: tuple
    roadarm_static_angle_rad: tuple
    initial_guess_rad: tuple

    def __post_init__(self):
        for name in ("span_lengths_m", "wheel_radii_m", "roller_deflection_rad", "roadarm_length_m",
                     "roadarm_static_angle_rad", "initial_guess_rad"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        if len(self.span_lengths_m) != _N_SPANS:
            raise TrackvibError(f"geometry: span_lengths_m needs exactly {_N_SPANS} values (spans 1..{_N_SPANS})")
        if len(self.wheel_radii_m) != len(LAYOUT.upper_wheels):
            raise TrackvibError(f"geometry: wheel_radii_m needs exactly {len(LAYOUT.upper_wheels)} values "
                                f"({', '.join(LAYOUT.upper_wheels)})")
        for i, length in enumerate(self.span_lengths_m, 1):
            check_positive(f"span {i} length_m", length, "m")
        for name, r in zip(LAYOUT.upper_wheels, self.wheel_radii_m):
            check_positive(f"{name} radius_m", r, "m")
        check_positive("pitch_length_m", self.pitch_length_m, "m")
        check_int("roadwheels.count", self.roadwheel_count, 2)
        check_positive("roadwheels.radius_m", self.roadwheel_radius_m, "m")
        check_positive("roadwheels.centre_height_m", self.roadwheel_centre_height_m, "m")
        check_positive("idler.centre_height_m", self.idler_centre_height_m, "m")
        if len(self.roller_deflection_rad) != len(LAYOUT.rollers):
            raise TrackvibError(f"geometry: rollers.deflection_deg needs exactly {len(LAYOUT.rollers)} values "
                                f"({', '.join(LAYOUT.rollers)})")
        for i, d in enumerate(self.roller_deflection_rad, 1):
            check_range(f"roller {i} deflection angle (rad)", d, 0.0, math.pi / 2, low_open=True, unit="rad")
        check_int("loop.pitch_count", self.pitch_count, 10)
        for side, length, angle in zip(("front", "rear"), self.roadarm_length_m, self.roadarm_static_angle_rad):
            check_positive(f"{side} roadarm length_m", length, "m")
            check_range(f"{side} roadarm static angle (rad)", angle, -math.pi / 2, math.pi / 2,
                        low_open=True, high_open=True, unit="rad")
        if len(self.roadarm_length_m) != 2 or len(self.roadarm_static_angle_rad) != 2:
            raise TrackvibError("geometry: roadarms need exactly 2 lengths and 2 angles (front, rear)")
        if len(self.initial_guess_rad) != 3:
            raise TrackvibError("geometry: initial guess needs 3 angles (span 1, idler wrap, sprocket wrap)")


def load_assumptions() -> GeometryAssumptions:
    """Read ``data/geometry_assumptions.toml`` plus Table-3 lengths/radii and the pitch length."""
    a = table(ASSUMPTIONS_FILE)
    rw = a.sub("roadwheels").require("count", "radius_m", "centre_height_m")
    idler = a.sub("idler").require("centre_height_m")
    rollers = a.sub("rollers").require("deflection_deg")
    loop = a.sub("loop").require("pitch_count")
    arms = a.sub("roadarms").require("length_m", "static_angle_deg")
    solve = a.sub("solve").require("initial_span1_angle_deg", "initial_idler_wrap_deg", "initial_sprocket_wrap_deg")
    return GeometryAssumptions(
        span_lengths_m=load_span_lengths(),
        wheel_radii_m=tuple(w.radius_m for w in load_wheels()),
        pitch_length_m=load_track().pitch_length_m,
        roadwheel_count=rw["count"],
        roadwheel_radius_m=rw["radius_m"],
        roadwheel_centre_height_m=rw["centre_height_m"],
        idler_centre_height_m=idler["centre_height_m"],
        roller_deflection_rad=tuple(math.radians(d) for d in rollers["deflection_deg"]),
        pitch_count=loop["pitch_count"],
        roadarm_length_m=tuple(arms["length_m"]),
        roadarm_static_angle_rad=tuple(math.radians(d) for d in arms["static_angle_deg"]),
        initial_guess_rad=(math.radians(solve["initial_span1_angle_deg"]),
                           math.radians(solve["initial_idler_wrap_deg"]),
                           math.radians(solve["initial_sprocket_wrap_deg"])),
    )


# ----------------------------------------------------------------------------- the geometry
@dataclass(frozen=True)
class TrackGeometry:
    """Solved track geometry (SI units; frame and signs in the module docstring).

    Attributes
    ----------
    wheel_names : tuple of str
        Loop wheels in loop order (``LOOP_WHEELS``).
    wheel_centres_m : tuple of (x, y)
        Centres of the loop wheels, m.
    wheel_radii_m : tuple of float
        Pitch-line radii of the loop wheels, m.
    wrap_angles_rad : tuple of float
        Angle the track turns on each loop wheel (its wrap angle), rad; they sum to 2 pi.
    wrap_arc_lengths_m : tuple of float
        radius * wrap angle per loop wheel, m.
    roadwheel_centres_m : tuple of (x, y)
        All roadwheel centres, front to rear, m.
    roadwheel_radius_m, roadwheel_spacing_m : float
        Roadwheel pitch-line radius and centre spacing, m.
    span_start_points_m, span_end_points_m : tuple of n_spans (x, y)
        Tangent points where span i leaves / meets its wheels (S_i = 0 / S_i = L_i), m.
    span_lengths_m : tuple of n_spans float
        Distances between the tangent points, m.
    span_inclinations_rad : tuple of n_spans float
        asin(t_y) per span, rad (positive when rising with increasing S).
    span_tangents, span_normals : tuple of n_spans (x, y)
        Unit vectors of U_i (increasing S) and of positive V_i (upward normal), -.
    lower_run_length_m : float
        Straight ground run between the rear and the front roadwheel, m.
    loop_length_m : float
        Closed-loop length (all straight runs + all wrap arcs), m.
    pitch_length_m : float
        Pitch length, m.
    pitch_count : float
        loop_length_m / pitch_length_m (an integer by construction), -.
    segment_lengths_m, segment_pitch_counts : tuple of 2 n_spans + 2 float
        Lengths and fractional pitch counts of the loop segments ``SEGMENTS``.
    site_pitch_counts : tuple of (number of sites - 1) float
        Fractional pitch counts between consecutive polygonal-action sites ``SITES`` counted over
        the free spans between them (App. A: "pitches which lie in adjacent track spans"):
        L_1/p, (L_2 + roller arcs + L_3 + L_4)/p, L_5/p.
    site_phases_rad : tuple of float (one per site)
        2 pi * frac(cumulative site pitch count) relative to the front roadwheel, in [0, 2 pi).
    roadarm_pivots_m : tuple of 2 (x, y)
        Front and rear roadarm pivots, m.
    roadarm_lengths_m : tuple of 2 float
        Front and rear roadarm lengths, m.
    roadarm_static_angles_rad : tuple of 2 float
        Static roadarm angles below the horizontal (trailing arms), rad.
    roadarm_motion_directions : tuple of 2 (x, y)
        Unit direction o_f, o_r of the wheel-centre motion for increasing alpha (wheel up), -.
    k_u1, k_v1, k_u5, k_v5 : float
        Roadarm constants of eqs (17)-(18), m/rad.
    solve_residual : float
        Largest residual of the closure equations at the solution (m or rad).
    """

    wheel_names: tuple
    wheel_centres_m: tuple
    wheel_radii_m: tuple
    wrap_angles_rad: tuple
    wrap_arc_lengths_m: tuple
    roadwheel_centres_m: tuple
    roadwheel_radius_m: float
    roadwheel_spacing_m: float
    span_start_points_m: tuple
    span_end_points_m: tuple
    span_lengths_m: tuple
    span_inclinations_rad: tuple
    span_tangents: tuple
    span_normals: tuple
    lower_run_length_m: float
    loop_length_m: float
    pitch_length_m: float
    pitch_count: float
    segment_lengths_m: tuple
    segment_pitch_counts: tuple
    site_pitch_counts: tuple
    site_phases_rad: tuple
    roadarm_pivots_m: tuple
    roadarm_lengths_m: tuple
    roadarm_static_angles_rad: tuple
    roadarm_motion_directions: tuple
    k_u1: float
    k_v1: float
    k_u5: float
    k_v5: float
    solve_residual: float

    def wheel_centre(self, name: str) -> np.ndarray:
        """Centre (x, y) of a loop wheel by name, m."""
        return np.array(self.wheel_centres_m[self._index(name)])

    def wheel_radius(self, name: str) -> float:
        """Pitch-line radius of a loop wheel by name, m."""
        return self.wheel_radii_m[self._index(name)]

    def _index(self, name: str) -> int:
        if name not in self.wheel_names:
            raise TrackvibError(f"unknown wheel {name!r}; valid: {', '.join(self.wheel_names)}")
        return self.wheel_names.index(name)

    @property
    def pitch_count_int(self) -> int:
        """Nearest integer pitch count of the loop."""
        return int(round(self.pitch_count))

    def span_point(self, span: int, s_m: float) -> np.ndarray:
        """Point on the chord of span ``span`` (1..n_spans) at distance ``s_m`` from its start, m."""
        check_int("span", span, 1, _N_SPANS)
        return np.array(self.span_start_points_m[span - 1]) + s_m * np.array(self.span_tangents[span - 1])

    def span_start_arclengths_m(self) -> tuple:
        """Loop arclength from the span-1 start (front roadwheel tangent point) to each span start, m."""
        cum = np.concatenate([[0.0], np.cumsum(self.segment_lengths_m)])
        return tuple(float(cum[2 * i]) for i in range(_N_SPANS))


# ----------------------------------------------------------------------------- construction
def _rot90(t: np.ndarray) -> np.ndarray:
    return np.array([-t[1], t[0]])


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _walk(unknowns, a: GeometryAssumptions) -> dict:
    """Lay out the loop from span-1 angle, idler wrap and sprocket wrap (rad)."""
    theta1, w_idler, w_sprocket = (float(u) for u in unknowns)
    radii = (a.roadwheel_radius_m,) + a.wheel_radii_m + (a.roadwheel_radius_m,)
    turn_on = {LAYOUT.idler: w_idler, LAYOUT.sprocket: w_sprocket, **dict(zip(LAYOUT.rollers, a.roller_deflection_rad))}
    turns = tuple(turn_on[w] for w in LAYOUT.upper_wheels)   # turn on the wheel before span i + 1
    centres = [np.array([0.0, a.roadwheel_centre_height_m])]
    starts, ends, tangents = [], [], []
    heading = theta1
    for i in range(_N_SPANS):
        if i > 0:
            heading += turns[i - 1]
        t = _unit(heading)
        start = centres[i] - radii[i] * _rot90(t)  # wheel on the left of the direction of travel
        end = start + a.span_lengths_m[i] * t
        centres.append(end + radii[i + 1] * _rot90(t))
        starts.append(start)
        ends.append(end)
        tangents.append(t)
    w_rear = _TWO_PI - heading  # turn back to the horizontal lower run (heading 0 mod 2 pi)
    wraps = (theta1, *turns, w_rear)
    lower_run = float(centres[0][0] - centres[-1][0])
    arcs = tuple(r * w for r, w in zip(radii, wraps))
    loop = float(sum(a.span_lengths_m) + lower_run + sum(arcs))
    return dict(centres=centres, radii=radii, starts=starts, ends=ends, tangents=tangents,
                wraps=wraps, arcs=arcs, lower_run=lower_run, loop=loop)


def _residuals(unknowns, a: GeometryAssumptions) -> np.ndarray:
    w = _walk(unknowns, a)
    return np.array([
        w["centres"][_IDLER][1] - a.idler_centre_height_m,       # idler at its assumed height
        w["centres"][-1][1] - a.roadwheel_centre_height_m,       # rear roadwheel on the ground run
        w["loop"] - a.pitch_count * a.pitch_length_m,            # integer number of pitches
    ])


def solve_geometry(assumptions: GeometryAssumptions | None = None) -> TrackGeometry:
    """Solve the loop geometry from the assumptions (scipy ``fsolve`` on three closure equations).

    Parameters
    ----------
    assumptions : GeometryAssumptions, optional
        Defaults to :func:`load_assumptions`.

    Returns
    -------
    TrackGeometry

    Raises
    ------
    TrackvibError
        If the loop cannot close (no solution, negative wrap or run lengths, overlapping wheels,
        crossing spans).
    """
    from scipy.optimize import fsolve

    a = load_assumptions() if assumptions is None else assumptions
    rise = a.idler_centre_height_m - a.roadwheel_centre_height_m
    reach = a.span_lengths_m[_IDLER - 1] + a.wheel_radii_m[_IDLER - 1] + a.roadwheel_radius_m
    if abs(rise) >= reach:
        raise TrackvibError(f"track geometry cannot close: idler.centre_height_m {a.idler_centre_height_m:g} m is "
                            f"out of reach of span 1 (valid: within {reach:.4g} m of the roadwheel centre height "
                            f"{a.roadwheel_centre_height_m:g} m)")
    sol, info, ier, msg = fsolve(_residuals, np.array(a.initial_guess_rad), args=(a,), full_output=True,
                                 xtol=1e-13)
    res = _residuals(sol, a)
    residual = float(np.max(np.abs(res)))
    if ier != 1 or residual > 1e-9:
        raise TrackvibError(f"track geometry cannot close: the closure solve did not converge "
                            f"(residual {residual:.3g}; {' '.join(msg.split())}); check data/{ASSUMPTIONS_FILE}")
    w = _walk(sol, a)
    _validate(w, a)
    return _assemble(w, a, residual)


def _validate(w: dict, a: GeometryAssumptions) -> None:
    names = LOOP_WHEELS
    for name, wrap in zip(names, w["wraps"]):
        if not 0.0 < wrap < math.pi + 1e-9:
            raise TrackvibError(f"track geometry cannot close: wrap angle on the {name} is "
                                f"{math.degrees(wrap):.3g} deg (valid: 0 < wrap <= 180 deg, the wheel must carry the track)")
    if w["lower_run"] <= 0:
        raise TrackvibError(f"track geometry cannot close: lower run length {w['lower_run']:.4g} m "
                            "(the rear roadwheel must lie behind the front roadwheel)")
    spacing = w["lower_run"] / (a.roadwheel_count - 1)
    if spacing <= 2 * a.roadwheel_radius_m:
        raise TrackvibError(f"track geometry cannot close: roadwheel spacing {spacing:.4g} m is not larger "
                            f"than the roadwheel diameter {2 * a.roadwheel_radius_m:.4g} m (wheels intersect)")
    circles = [(c, r, n) for c, r, n in zip(w["centres"], w["radii"], names)]
    circles += [(np.array([w["centres"][0][0] - k * spacing, a.roadwheel_centre_height_m]),
                 a.roadwheel_radius_m, f"roadwheel {k + 1}") for k in range(1, a.roadwheel_count - 1)]
    for i in range(len(circles)):
        for j in range(i + 1, len(circles)):
            (ci, ri, ni), (cj, rj, nj) = circles[i], circles[j]
            if np.hypot(*(ci - cj)) <= ri + rj:
                raise TrackvibError(f"track geometry cannot close: the {ni} and the {nj} intersect "
                                    f"(centre distance {np.hypot(*(ci - cj)):.4g} m <= {ri + rj:.4g} m)")
    segments = list(zip(w["starts"], w["ends"]))
    segments.append((np.array([w["centres"][-1][0], 0.0]), np.array([w["centres"][0][0], 0.0])))
    for i in range(len(segments)):
        for j in range(i + 1, len(segments)):
            if j - i in (1, len(segments) - 1):
                continue  # neighbours meet only through a wheel arc
            if _segments_cross(*segments[i], *segments[j]):
                label = lambda k: f"span {k + 1}" if k < _N_SPANS else "the lower run"
                raise TrackvibError(f"track geometry cannot close: {label(i)} crosses {label(j)}")


def _segments_cross(p1, p2, q1, q2) -> bool:
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return d1 * d2 < 0 and d3 * d4 < 0


def _upward_normal(t: np.ndarray) -> np.ndarray:
    n = _rot90(t)
    if abs(n[1]) < 1e-12:
        raise TrackvibError("track geometry: a vertical span has no upward normal (inclination must be < 90 deg)")
    return n if n[1] > 0 else -n


#: loop indices of the polygonal-action sites (CLI spelling -> loop wheel)
_SITE_WHEELS = tuple(LAYOUT.wheel_index(site.replace("-", "_")) for site in SITES)


def _free_length_between(span_lengths_m, arcs_m, i: int, j: int) -> float:
    """Track length from loop wheel i to loop wheel j (i < j) along the upper run: the spans
    i+1 .. j and the wrap arcs of the wheels strictly between, summed in loop order, m."""
    total = span_lengths_m[i]
    for k in range(i + 1, j):
        total = total + arcs_m[k] + span_lengths_m[k]
    return total


def _assemble(w: dict, a: GeometryAssumptions, residual: float) -> TrackGeometry:
    p = a.pitch_length_m
    spacing = w["lower_run"] / (a.roadwheel_count - 1)
    front = w["centres"][0]
    roadwheels = tuple((float(front[0] - k * spacing), float(a.roadwheel_centre_height_m))
                       for k in range(a.roadwheel_count))
    tangents = [np.asarray(t) for t in w["tangents"]]
    normals = [_upward_normal(t) for t in tangents]
    seg = []
    for i in range(_N_SPANS):
        seg.append(a.span_lengths_m[i])
        seg.append(w["arcs"][i + 1])
    seg.append(w["lower_run"])
    seg.append(w["arcs"][0])
    seg_counts = tuple(s / p for s in seg)
    site_counts = tuple(_free_length_between(a.span_lengths_m, w["arcs"], i, j) / p
                        for i, j in zip(_SITE_WHEELS, _SITE_WHEELS[1:]))
    cum = np.concatenate([[0.0], np.cumsum(site_counts)])
    phases = tuple(float(_TWO_PI * (c - math.floor(c))) for c in cum)
    # roadarms: trailing arms, pivot forward of and above the wheel centre
    pivots, motions = [], []
    for centre, length, beta in zip((w["centres"][0], w["centres"][-1]), a.roadarm_length_m,
                                    a.roadarm_static_angle_rad):
        pivots.append(centre + length * np.array([math.cos(beta), math.sin(beta)]))
        motions.append(np.array([-math.sin(beta), math.cos(beta)]))  # perpendicular to the arm, upward
    k_u1 = a.roadarm_length_m[0] * float(motions[0] @ tangents[0])
    k_v1 = a.roadarm_length_m[0] * float(motions[0] @ normals[0])
    k_u5 = a.roadarm_length_m[1] * float(motions[1] @ tangents[-1])
    k_v5 = a.roadarm_length_m[1] * float(motions[1] @ normals[-1])
    pair = lambda v: (float(v[0]), float(v[1]))
    return TrackGeometry(
        wheel_names=LOOP_WHEELS,
        wheel_centres_m=tuple(pair(c) for c in w["centres"]),
        wheel_radii_m=tuple(float(r) for r in w["radii"]),
        wrap_angles_rad=tuple(float(x) for x in w["wraps"]),
        wrap_arc_lengths_m=tuple(float(x) for x in w["arcs"]),
        roadwheel_centres_m=roadwheels,
        roadwheel_radius_m=float(a.roadwheel_radius_m),
        roadwheel_spacing_m=float(spacing),
        span_start_points_m=tuple(pair(s) for s in w["starts"]),
        span_end_points_m=tuple(pair(e) for e in w["ends"]),
        span_lengths_m=tuple(float(np.hypot(*(e - s))) for s, e in zip(w["starts"], w["ends"])),
        span_inclinations_rad=tuple(float(math.asin(t[1])) for t in tangents),
        span_tangents=tuple(pair(t) for t in tangents),
        span_normals=tuple(pair(n) for n in normals),
        lower_run_length_m=float(w["lower_run"]),
        loop_length_m=float(w["loop"]),
        pitch_length_m=float(p),
        pitch_count=float(w["loop"] / p),
        segment_lengths_m=tuple(float(s) for s in seg),
        segment_pitch_counts=tuple(float(c) for c in seg_counts),
        site_pitch_counts=tuple(float(c) for c in site_counts),
        site_phases_rad=phases,
        roadarm_pivots_m=tuple(pair(v) for v in pivots),
        roadarm_lengths_m=tuple(float(x) for x in a.roadarm_length_m),
        roadarm_static_angles_rad=tuple(float(x) for x in a.roadarm_static_angle_rad),
        roadarm_motion_directions=tuple(pair(v) for v in motions),
        k_u1=k_u1, k_v1=k_v1, k_u5=k_u5, k_v5=k_v5,
        solve_residual=residual,
    )


# ----------------------------------------------------------------------------- storage
_SCALARS = ("roadwheel_radius_m", "roadwheel_spacing_m", "lower_run_length_m", "loop_length_m",
            "pitch_length_m", "pitch_count", "k_u1", "k_v1", "k_u5", "k_v5", "solve_residual")
_ARRAYS = tuple(f for f in TrackGeometry.__dataclass_fields__ if f not in _SCALARS + ("wheel_names",))


def _fmt(value) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return repr(float(value))


def geometry_to_toml(g: TrackGeometry) -> str:
    """Serialise a geometry as TOML text (full float precision) with a provenance header."""
    lines = [
        "# Track geometry of the example vehicle, SOLVED from data/geometry_assumptions.toml.",
        f"# Do not edit: regenerate with   {REGENERATE_COMMAND}",
        "# Frame: x forward, y up, origin on the ground below the front roadwheel centre (m).",
        "# Conventions (continuum/shared/geometry.py, data/README.md): span tangents point along increasing S",
        "# (front roadwheel -> rear roadwheel along the upper run); span normals are the upward normals",
        "# (positive V of eqs (1)-(2)); inclination = asin(t_y), positive when rising with S;",
        "# roadarm alpha > 0 moves the wheel centre up; k_u = l_arm o.t, k_v = l_arm o.n in m/rad.",
        "# Wheel lists follow wheel_names; segment lists follow segment_names; sites follow site_names.",
        "",
        "[geometry]",
        f"wheel_names = {_fmt(g.wheel_names)}",
        f"segment_names = {_fmt(SEGMENTS)}",
        f"site_names = {_fmt(SITES)}",
    ]
    for name in _SCALARS:
        lines.append(f"{name} = {_fmt(getattr(g, name))}")
    for name in _ARRAYS:
        lines.append(f"{name} = {_fmt(getattr(g, name))}")
    lines += ["", "[derived_for_reading]",
              "# rounded copies for humans; the loader ignores this table",
              f"span_inclinations_deg = {_fmt([round(math.degrees(t), 4) for t in g.span_inclinations_rad])}",
              f"wrap_angles_deg = {_fmt([round(math.degrees(t), 4) for t in g.wrap_angles_rad])}",
              f"pitch_count_int = {g.pitch_count_int}"]
    return "\n".join(lines) + "\n"


def _tuplify(v):
    if isinstance(v, list):
        return tuple(_tuplify(x) for x in v)
    return v


def geometry_from_toml(parsed: dict) -> TrackGeometry:
    """Build a :class:`TrackGeometry` from the parsed ``data/geometry.toml``."""
    try:
        g = Table(parsed, GEOMETRY_FILE, None).sub("geometry").require(*TrackGeometry.__dataclass_fields__)
    except TrackvibError as exc:
        raise TrackvibError(f"{exc}; regenerate with {REGENERATE_COMMAND}") from None
    kwargs = {name: _tuplify(g[name]) for name in TrackGeometry.__dataclass_fields__}
    if tuple(g.get("wheel_names", ())) != LOOP_WHEELS or tuple(g.get("segment_names", ())) != SEGMENTS:
        raise TrackvibError(f"data file {data_dir() / GEOMETRY_FILE}: unexpected wheel or segment names; "
                            f"regenerate with {REGENERATE_COMMAND}")
    return TrackGeometry(**kwargs)


@lru_cache(maxsize=None)
def load_geometry() -> TrackGeometry:
    """The stored geometry ``data/geometry.toml`` (cached)."""
    return geometry_from_toml(read_toml(GEOMETRY_FILE))


# ----------------------------------------------------------------------------- drawing
def plot_geometry(g: TrackGeometry):
    """Draw the loop, wheels, roadarms and span labels; returns a matplotlib Figure."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    fig = Figure(figsize=(12, 4.2))
    ax = fig.add_subplot(1, 1, 1)
    for (x, y) in g.roadwheel_centres_m:
        ax.add_patch(Circle((x, y), g.roadwheel_radius_m, fill=False, color="0.4", lw=1))
    for name, c, r in zip(g.wheel_names, g.wheel_centres_m, g.wheel_radii_m):
        ax.add_patch(Circle(c, r, fill=False, color="tab:blue" if "roadwheel" not in name else "0.2", lw=1.5))
        if "roadwheel" not in name:
            ax.annotate(name, c, ha="center", va="center", fontsize=8, color="tab:blue")
    # track: spans, arcs, lower run
    ends = [np.array(e) for e in g.span_end_points_m]
    for i in range(_N_SPANS):
        upper = 0 < i < _N_SPANS - 1   # between two upper wheels (not a span to a roadwheel)
        s, e = np.array(g.span_start_points_m[i]), ends[i]
        ax.plot([s[0], e[0]], [s[1], e[1]], color="tab:red", lw=2)
        side = np.array(g.span_normals[i]) * (1.0 if upper else -1.0)  # outside the loop
        mid = 0.5 * (s + e) + 0.1 * side
        ax.annotate(f"span {i + 1}: {g.span_lengths_m[i]:.2f} m, {math.degrees(g.span_inclinations_rad[i]):+.1f}°",
                    mid, ha="center", va="bottom" if side[1] > 0 else "top", fontsize=7, color="tab:red",
                    rotation=0 if upper else math.degrees(g.span_inclinations_rad[i]))
    for k, (c, r, wrap) in enumerate(zip(g.wheel_centres_m, g.wheel_radii_m, g.wrap_angles_rad)):
        start = np.array(g.span_end_points_m[k - 1]) if k > 0 else np.array([c[0], 0.0])
        a0 = math.atan2(start[1] - c[1], start[0] - c[0])
        ang = a0 + np.linspace(0.0, wrap, 60)
        ax.plot(c[0] + r * np.cos(ang), c[1] + r * np.sin(ang), color="tab:red", lw=2)
    xf, xr = g.roadwheel_centres_m[0][0], g.roadwheel_centres_m[-1][0]
    ax.plot([xr, xf], [0.0, 0.0], color="tab:red", lw=2)
    ax.axhline(0.0, color="0.6", lw=0.8, ls=":")
    for pivot, centre in zip(g.roadarm_pivots_m, (g.wheel_centres_m[0], g.wheel_centres_m[-1])):
        ax.plot([pivot[0], centre[0]], [pivot[1], centre[1]], color="tab:green", lw=3)
        ax.plot(*pivot, "o", color="tab:green")
    ax.set_title(f"Track geometry (solved from data/geometry_assumptions.toml): {g.pitch_count:.0f} pitches of "
                 f"{g.pitch_length_m * 1e3:.0f} mm, loop {g.loop_length_m:.3f} m, roadwheel spacing "
                 f"{g.roadwheel_spacing_m:.3f} m\nroadarms (green): k_u1 = {g.k_u1:+.3f}, k_v1 = {g.k_v1:+.3f}, "
                 f"k_u5 = {g.k_u5:+.3f}, k_v5 = {g.k_v5:+.3f} m/rad", fontsize=8)
    ax.set_xlabel("x forward (m)")
    ax.set_ylabel("y up (m)")
    ax.set_aspect("equal")
    ax.autoscale_view()
    top = max(c[1] + r for c, r in zip(g.wheel_centres_m, g.wheel_radii_m))
    ax.set_ylim(-0.25, top + 0.3)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- command line
def write_geometry(g: TrackGeometry | None = None) -> TrackGeometry:
    """Solve (if needed) and write ``data/geometry.toml`` and ``data/geometry.png`` atomically."""
    import os
    import tempfile

    import matplotlib
    matplotlib.use("Agg")

    g = solve_geometry() if g is None else g
    folder = data_dir()
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".toml.tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(geometry_to_toml(g))
    os.replace(tmp, folder / GEOMETRY_FILE)
    fig = plot_geometry(g)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".png")
    os.close(fd)
    fig.savefig(tmp, dpi=130)
    os.replace(tmp, folder / PLOT_FILE)
    load_geometry.cache_clear()
    return g


def summary(g: TrackGeometry) -> str:
    """A readable table of the solved geometry."""
    rows = [f"{'wheel':<16}{'x (m)':>9}{'y (m)':>9}{'r (m)':>8}{'wrap (deg)':>12}"]
    for n, c, r, w in zip(g.wheel_names, g.wheel_centres_m, g.wheel_radii_m, g.wrap_angles_rad):
        rows.append(f"{n:<16}{c[0]:>9.4f}{c[1]:>9.4f}{r:>8.3f}{math.degrees(w):>12.3f}")
    rows.append(f"{'span':<6}{'L (m)':>8}{'theta (deg)':>13}{'pitches':>9}")
    for i in range(_N_SPANS):
        rows.append(f"{i + 1:<6}{g.span_lengths_m[i]:>8.4f}{math.degrees(g.span_inclinations_rad[i]):>13.3f}"
                    f"{g.span_lengths_m[i] / g.pitch_length_m:>9.3f}")
    rows.append(f"loop {g.loop_length_m:.4f} m = {g.pitch_count:.6f} pitches; lower run {g.lower_run_length_m:.4f} m;"
                f" roadwheel spacing {g.roadwheel_spacing_m:.4f} m")
    rows.append(f"k_u1 {g.k_u1:+.4f}  k_v1 {g.k_v1:+.4f}  k_u5 {g.k_u5:+.4f}  k_v5 {g.k_v5:+.4f} m/rad")
    rows.append("site pitch counts " + ", ".join(f"{c:.4f}" for c in g.site_pitch_counts)
                + "; phases (deg) " + ", ".join(f"{math.degrees(p):.1f}" for p in g.site_phases_rad))
    return "\n".join(rows)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m continuum.shared.geometry", description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write data/geometry.toml and data/geometry.png")
    args = parser.parse_args(argv)
    g = write_geometry() if args.write else solve_geometry()
    print(summary(g))


if __name__ == "__main__":
    main()
