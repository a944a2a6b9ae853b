"""Bump-course terrain and its wheel-radius filter (paper sec 4.4.3, Figs 10-11).

The paper's course is a paved road with trapezoidal obstacles 4.5 in and 6 in high, spaced about
35 ft apart, driven at 11 mph for 90 s (``data/excitations.toml`` ``[bump]``; the trapezoid's ramp
and top lengths are ASSUMED there).  This module builds that road as a piecewise-linear profile
z(x) and computes the *wheel-radius filtered* profile: the path of the centre of a rigid circle of
radius R rolling over z(x) without penetrating it,

    c(x) = max_{|s - x| <= R} [ z(s) + sqrt(R^2 - (s - x)^2) ],

returned as the "filtered height" c(x) - R (the height of the lowest point of the rolling wheel).
For a piecewise-linear z the maximum is taken exactly (no grid search): on every linear piece
z(s) + sqrt(R^2 - (s-x)^2) is concave in s, so its maximum over the piece is either at the
tangency point s* = x + m R / sqrt(1 + m^2) (value: the line raised by R sqrt(1 + m^2)) when s*
lies on the piece, or at one of the piece's vertices (a circular arc of radius R about the
vertex).  s* always lies inside the window |s - x| < R, so the window's ends never decide it.
Vertical pieces (steps) are covered by their end vertices.  Everything is vectorised over x.

Frame: x along the road in the direction of travel (m), z up (m); the flat road is z = 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.shared.errors import TrackvibError, check_nonnegative, check_positive
from continuum.shared.params import BumpCourse, load_bump_course


@dataclass(frozen=True)
class TerrainProfile:
    """A piecewise-linear ground profile z(x), flat (constant) beyond its end vertices.

    Parameters
    ----------
    x_m : array of float
        Vertex abscissae along the road, m; non-decreasing (two equal values make a vertical step).
    z_m : array of float
        Vertex heights, m.
    """

    x_m: np.ndarray
    z_m: np.ndarray

    def __post_init__(self):
        x = np.asarray(self.x_m, dtype=float).ravel()
        z = np.asarray(self.z_m, dtype=float).ravel()
        if x.size < 1 or x.size != z.size:
            raise TrackvibError(f"terrain profile needs equally many x_m and z_m vertices (>= 1), "
                                f"got {x.size} and {z.size}")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise TrackvibError("terrain profile vertices x_m, z_m must be finite numbers (m)")
        if np.any(np.diff(x) < 0):
            raise TrackvibError("terrain profile x_m must be non-decreasing (m)")
        for k in range(x.size - 2):
            if x[k] == x[k + 2]:
                raise TrackvibError("terrain profile x_m: at most two vertices may share an abscissa (a step)")
        x.setflags(write=False)
        z.setflags(write=False)
        object.__setattr__(self, "x_m", x)
        object.__setattr__(self, "z_m", z)

    # ------------------------------------------------------------------ raw profile
    def height_m(self, x) -> np.ndarray:
        """Profile height z(x), m (at a step: the value on its right side)."""
        x = _query(x)
        xv, zv = self.x_m, self.z_m
        # index of the piece [xv[j], xv[j+1]) containing x; -1 / n-1 are the flat ends
        j = np.searchsorted(xv, x, side="right") - 1
        jj = np.clip(j, 0, xv.size - 2) if xv.size > 1 else np.zeros_like(j)
        if xv.size == 1:
            return np.full_like(x, zv[0])
        dx = xv[jj + 1] - xv[jj]
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(dx > 0, (x - xv[jj]) / np.where(dx > 0, dx, 1.0), 1.0)
        z = zv[jj] + np.clip(frac, 0.0, 1.0) * (zv[jj + 1] - zv[jj])
        z = np.where(j < 0, zv[0], z)
        return np.where(j >= xv.size - 1, zv[-1], z)

    # ------------------------------------------------------------------ rolling-wheel envelope
    def wheel_centre_height_m(self, x, radius_m: float) -> np.ndarray:
        """Height of the centre of a rigid wheel of radius R resting on the profile above x, m."""
        return self._envelope(x, radius_m)[0]

    def filtered_height_m(self, x, radius_m: float) -> np.ndarray:
        """Wheel-radius filtered profile c(x) - R (the lowest point of the rolling wheel), m."""
        return self._envelope(x, radius_m)[0] - float(radius_m)

    def filtered_slope(self, x, radius_m: float) -> np.ndarray:
        """Slope dc/dx of the filtered profile, - (one-sided where the envelope has a corner)."""
        return self._envelope(x, radius_m)[1]

    def filtered_height_and_slope(self, x, radius_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Filtered height c(x) - R (m) and its slope dc/dx (-) in one pass."""
        c, slope = self._envelope(x, radius_m)
        return c - float(radius_m), slope

    def _envelope(self, x, radius_m):
        r = check_positive("wheel radius_m", radius_m, "m")
        x = _query(x)
        xv, zv = self.x_m, self.z_m
        n = xv.size
        # candidate vertices: those inside the window [x - R, x + R]
        i0 = np.searchsorted(xv, x - r, side="left")
        i1 = np.searchsorted(xv, x + r, side="right")
        k = int(np.max(i1 - i0)) if x.size else 0
        best = np.full(x.shape, -np.inf)
        best_slope = np.zeros(x.shape)
        if k > 0:
            idx = i0[:, None] + np.arange(k)[None, :]
            valid = idx < i1[:, None]
            idx = np.minimum(idx, n - 1)
            dv = xv[idx] - x[:, None]
            root = np.sqrt(np.maximum(r * r - dv * dv, 0.0))
            val = np.where(valid, zv[idx] + root, -np.inf)
            pick = np.argmax(val, axis=1)
            rows = np.arange(x.size)
            best = val[rows, pick]
            dsel, rsel = dv[rows, pick], root[rows, pick]
            with np.errstate(divide="ignore", invalid="ignore"):
                best_slope = np.where(rsel > 0, dsel / np.where(rsel > 0, rsel, 1.0), np.sign(dsel) * np.inf)
        # candidate pieces: padded list [-inf, x0], [x0, x1], ..., [x_{n-1}, +inf]; the pieces that
        # meet the window are padded indices i0 .. i1 (k + 1 of them)
        seg_a = np.concatenate(([-np.inf], xv))
        seg_b = np.concatenate((xv, [np.inf]))
        seg_xref = np.concatenate(([xv[0]], xv))
        seg_zref = np.concatenate(([zv[0]], zv))
        dx = np.diff(xv)
        vertical = np.concatenate(([False], dx == 0, [False]))
        with np.errstate(divide="ignore", invalid="ignore"):
            m_inner = np.where(dx > 0, np.diff(zv) / np.where(dx > 0, dx, 1.0), 0.0)
        seg_m = np.concatenate(([0.0], m_inner, [0.0]))
        sidx = i0[:, None] + np.arange(k + 1)[None, :]
        svalid = (sidx <= i1[:, None]) & (sidx <= n)
        sidx = np.minimum(sidx, n)
        m = seg_m[sidx]
        root1 = np.sqrt(1.0 + m * m)
        s_star = x[:, None] + m * r / root1
        inside = svalid & ~vertical[sidx] & (s_star >= seg_a[sidx]) & (s_star <= seg_b[sidx])
        line = seg_zref[sidx] + m * (x[:, None] - seg_xref[sidx]) + r * root1
        sval = np.where(inside, line, -np.inf)
        spick = np.argmax(sval, axis=1)
        rows = np.arange(x.size)
        sbest = sval[rows, spick]
        use_seg = sbest >= best
        centre = np.where(use_seg, sbest, best)
        slope = np.where(use_seg, m[rows, spick], best_slope)
        if not np.all(np.isfinite(centre)):  # cannot happen: the piece under x always qualifies
            raise TrackvibError("terrain envelope failed (non-finite); check the profile vertices")
        return centre, slope

    @property
    def length_m(self) -> float:
        """Distance between the first and the last vertex, m."""
        return float(self.x_m[-1] - self.x_m[0])


def _query(x) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(arr)):
        raise TrackvibError("terrain query position x must be finite (m)")
    return arr.ravel()


# ----------------------------------------------------------------------------- the bump course
def trapezoid_vertices(start_m: float, height_m: float, ramp_m: float, top_m: float) -> tuple:
    """Four vertices (foot, top start, top end, foot) of one trapezoidal obstacle, m."""
    return ((start_m, 0.0), (start_m + ramp_m, height_m), (start_m + ramp_m + top_m, height_m),
            (start_m + 2 * ramp_m + top_m, 0.0))


def bump_course_profile(course: BumpCourse | None = None, length_m: float | None = None,
                        first_obstacle_m: float = 0.0) -> TerrainProfile:
    """The paved bump course as a :class:`TerrainProfile`.

    Obstacles alternate between the heights of ``course.obstacle_heights_m`` (4.5 in first, then
    6 in, ...), their feet ``course.obstacle_spacing_m`` apart, each a symmetric trapezoid with
    ramps of ``obstacle_ramp_length_m`` and a flat top of ``obstacle_top_length_m``.

    Parameters
    ----------
    course : BumpCourse, optional
        Course parameters; default ``continuum.shared.params.load_bump_course()``.
    length_m : float, optional
        Road length to cover from ``first_obstacle_m``, m; default: the distance driven in
        ``course.duration_s`` at ``course.speed_m_s``.
    first_obstacle_m : float
        Abscissa of the foot of the first obstacle's leading ramp, m.
    """
    course = load_bump_course() if course is None else course
    spacing = check_positive("obstacle_spacing_m", course.obstacle_spacing_m, "m")
    ramp = check_positive("obstacle_ramp_length_m", course.obstacle_ramp_length_m, "m")
    top = check_nonnegative("obstacle_top_length_m", course.obstacle_top_length_m, "m")
    heights = [check_nonnegative("obstacle height_m", h, "m") for h in course.obstacle_heights_m]
    if not heights:
        raise TrackvibError("obstacle_heights_m needs at least one height (m)")
    if 2 * ramp + top >= spacing:
        raise TrackvibError(f"obstacle footprint 2*ramp + top = {2 * ramp + top:g} m must be shorter than "
                            f"obstacle_spacing_m = {spacing:g} m")
    if length_m is None:
        length_m = course.speed_m_s * course.duration_s
    length_m = check_positive("course length_m", length_m, "m")
    first = float(first_obstacle_m)
    count = int(np.floor(length_m / spacing)) + 1
    pts = []
    for i in range(count):
        pts.extend(trapezoid_vertices(first + i * spacing, heights[i % len(heights)], ramp, top))
    xs, zs = zip(*pts)
    return TerrainProfile(np.array(xs), np.array(zs))


def obstacle_feet_m(profile: TerrainProfile) -> np.ndarray:
    """Abscissae where obstacles start (leading ramp foot), m: every fourth vertex of a course."""
    return profile.x_m[0::4].copy()
