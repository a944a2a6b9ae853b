"""Bump-course terrain and the exact wheel-radius filter (multibody/terrain.py).

Reference checks: the course against its data (heights, spacing, trapezoid), the filter against
closed forms (flat road, a vertical step, the ramp and corners of a trapezoid) and against an
independent brute-force maximisation on a fine grid; invariants (never below the profile, touches
it, slope = derivative of the height).
"""
import math

import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_bump_course
from multibody.terrain import TerrainProfile, bump_course_profile, obstacle_feet_m, trapezoid_vertices

R = 0.32  # a roadwheel-sized radius for the closed-form cases (any positive value would do)


def brute_filtered(profile, x, radius, points=4001):
    """Independent method: max of z(s) + sqrt(R^2 - (s - x)^2) over s on a grid, refined once
    around the coarse maximiser (a lower bound of the exact maximum)."""
    out = []
    for xq in np.atleast_1d(x):
        f = lambda s: profile.height_m(s) + np.sqrt(np.maximum(radius ** 2 - (s - xq) ** 2, 0.0))
        s = np.linspace(xq - radius, xq + radius, points)
        best = s[np.argmax(f(s))]
        step = s[1] - s[0]
        fine = np.linspace(max(xq - radius, best - 2 * step), min(xq + radius, best + 2 * step), points)
        out.append(max(np.max(f(s)), np.max(f(fine))) - radius)
    return np.array(out)


# ----------------------------------------------------------------------------- the course
def test_course_geometry_follows_the_data():
    course = load_bump_course()
    prof = bump_course_profile(course, length_m=5 * course.obstacle_spacing_m, first_obstacle_m=3.0)
    feet = obstacle_feet_m(prof)
    assert feet.size == 6
    np.testing.assert_allclose(np.diff(feet), course.obstacle_spacing_m, rtol=0, atol=1e-12)
    assert feet[0] == 3.0
    ramp, top = course.obstacle_ramp_length_m, course.obstacle_top_length_m
    for i, foot in enumerate(feet):
        height = course.obstacle_heights_m[i % 2]  # alternating 4.5 in / 6 in
        mid_top = foot + ramp + top / 2
        assert prof.height_m(mid_top)[0] == pytest.approx(height, abs=1e-15)
        assert prof.height_m(foot + ramp / 2)[0] == pytest.approx(height / 2, abs=1e-12)   # up-ramp
        assert prof.height_m(foot + 1.5 * ramp + top)[0] == pytest.approx(height / 2, abs=1e-12)  # down-ramp
        assert prof.height_m(foot + 2 * ramp + top + 0.01)[0] == 0.0  # paved road between obstacles
    assert prof.height_m(-100.0)[0] == 0.0 and prof.height_m(1e4)[0] == 0.0
    # the default course covers the 90 s drive
    full = bump_course_profile(course)
    assert full.x_m[-1] >= course.speed_m_s * course.duration_s - course.obstacle_spacing_m
    assert set(np.round(full.z_m, 6)) == {0.0, *np.round(course.obstacle_heights_m, 6)}


# ----------------------------------------------------------------------------- filter: closed forms
def test_flat_road_filter_is_the_road():
    prof = TerrainProfile([0.0], [0.0])
    x = np.linspace(-5, 5, 101)
    h, s = prof.filtered_height_and_slope(x, R)
    assert np.all(h == 0.0) and np.all(s == 0.0)
    raised = TerrainProfile([-1.0, 1.0], [0.2, 0.2])
    np.testing.assert_allclose(raised.filtered_height_m(x, R), 0.2, atol=1e-15)


def test_vertical_step_closed_form():
    """Step up of height h < R at x = 0: the wheel rides the corner on an arc from
    x = -sqrt(2 R h - h^2), then the top; filtered height = h + sqrt(R^2 - x^2) - R on the arc."""
    h = 0.1
    prof = TerrainProfile([0.0, 0.0], [0.0, h])
    x_touch = -math.sqrt(2 * R * h - h * h)
    x = np.array([-1.0, x_touch - 1e-3, x_touch + 1e-3, -0.1, -0.01, 0.0, 0.05, 1.0])
    expected = np.where(x >= 0, h, np.maximum(0.0, h + np.sqrt(np.maximum(R * R - x * x, 0)) - R))
    expected[0] = 0.0
    np.testing.assert_allclose(prof.filtered_height_m(x, R), expected, rtol=0, atol=1e-14)
    assert prof.filtered_height_m(x_touch - 1e-3, R)[0] == 0.0
    assert prof.filtered_height_m(x_touch + 1e-3, R)[0] > 0.0
    # arc slope = x / sqrt(R^2 - x^2) (negative of the usual sign: the wheel climbs as x grows)
    xs = -0.1
    assert prof.filtered_slope(xs, R)[0] == pytest.approx(-xs / math.sqrt(R * R - xs * xs), rel=1e-12)


def test_single_trapezoid_closed_forms():
    """Gentle trapezoid (slope m = 0.1): on the ramp the filter is the ramp raised by
    R (sqrt(1 + m^2) - 1); on the top it is the top; near the top's convex corner it is the arc
    about the corner; at the concave foot the flat road and the raised ramp meet."""
    h, ramp, top = 0.1, 1.0, 2.0
    m = h / ramp
    prof = TerrainProfile(*zip(*trapezoid_vertices(0.0, h, ramp, top)))
    raise_ = R * (math.sqrt(1 + m * m) - 1)
    shift = m * R / math.sqrt(1 + m * m)  # tangency point ahead of the wheel centre
    x_ramp = np.array([0.3, 0.5, 0.8])
    np.testing.assert_allclose(prof.filtered_height_m(x_ramp, R), m * x_ramp + raise_, rtol=0, atol=1e-14)
    np.testing.assert_allclose(prof.filtered_slope(x_ramp, R), m, atol=1e-14)
    x_top = np.array([1.5, 2.0, 2.5])
    np.testing.assert_allclose(prof.filtered_height_m(x_top, R), h, atol=1e-15)
    # convex corner at x = ramp: for ramp - shift < x < ramp the wheel rests on the corner
    for x in (ramp - 0.5 * shift, ramp - 0.1 * shift):
        arc = h + math.sqrt(R * R - (ramp - x) ** 2) - R
        assert prof.filtered_height_m(x, R)[0] == pytest.approx(arc, abs=1e-14)
    # concave foot: flat until the raised ramp line reaches 0 at x = -raise_/m
    x_meet = -raise_ / m
    assert prof.filtered_height_m(x_meet - 1e-4, R)[0] == 0.0
    assert prof.filtered_height_m(x_meet + 1e-4, R)[0] == pytest.approx(m * 1e-4, rel=1e-9)
    # symmetric down-ramp
    far = 2 * ramp + top
    np.testing.assert_allclose(prof.filtered_height_m(far - x_ramp, R), m * x_ramp + raise_, atol=1e-14)


# ----------------------------------------------------------------------------- filter: invariants
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_filter_matches_brute_force_and_bounds_the_profile(seed):
    rng = np.random.default_rng(seed)
    xv = np.cumsum(rng.uniform(0.0, 0.4, 25))
    xv[7] = xv[6]  # one vertical step
    zv = rng.uniform(0.0, 0.2, xv.size)
    prof = TerrainProfile(xv, zv)
    x = np.linspace(xv[0] - 0.5, xv[-1] + 0.5, 301)
    exact = prof.filtered_height_m(x, R)
    brute = brute_filtered(prof, x, R)
    # the brute force maximises over a subset of s: it may only be lower, by at most
    # |df/ds| x fine step (|df/ds| < ~30 here, fine step 2 x 2R/4000 / 4000 = 8e-8 m)
    assert np.all(exact >= brute - 1e-12)
    np.testing.assert_allclose(exact, brute, rtol=0, atol=3e-6)
    # never below the profile beneath the wheel centre
    assert np.all(exact >= prof.height_m(x) - 1e-12)
    # the comparison above is also the "touches / never penetrates" check: brute is the value of
    # z(s) + sqrt(R^2 - (s-x)^2) at actual profile points, within 3e-6 m of its true maximum, so the
    # circle of the exact filter neither floats above nor cuts into the profile by more than that


def test_filtered_slope_is_the_derivative():
    course = load_bump_course()
    prof = bump_course_profile(course, length_m=2 * course.obstacle_spacing_m, first_obstacle_m=1.0)
    x = np.linspace(0.0, 3.5, 35001)
    h, s = prof.filtered_height_and_slope(x, R)
    fd = np.gradient(h, x)
    smooth = np.abs(np.diff(s, 2, prepend=s[0], append=s[-1])) < 1e-6  # away from corners of the envelope
    np.testing.assert_allclose(fd[1:-1][smooth[1:-1]], s[1:-1][smooth[1:-1]], atol=1e-6)


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("x, z", [([0.0, 1.0, 0.5], [0, 0, 0]), ([0.0, np.nan], [0, 0]), ([0.0, 1.0], [0.0]),
                                  ([0.0, 0.0, 0.0], [0, 1, 2])])
def test_bad_profile_raises(x, z):
    with pytest.raises(TrackvibError):
        TerrainProfile(x, z)


def test_bad_queries_and_courses_raise():
    prof = TerrainProfile([0.0, 1.0], [0.0, 0.1])
    with pytest.raises(TrackvibError, match="radius"):
        prof.filtered_height_m(0.5, 0.0)
    with pytest.raises(TrackvibError, match="finite"):
        prof.filtered_height_m(np.inf, R)
    import dataclasses
    course = load_bump_course()
    with pytest.raises(TrackvibError, match="obstacle footprint"):
        bump_course_profile(dataclasses.replace(course, obstacle_spacing_m=1.0))
    with pytest.raises(TrackvibError, match="length_m"):
        bump_course_profile(course, length_m=-1.0)
    with pytest.raises(TrackvibError, match="ramp"):
        bump_course_profile(dataclasses.replace(course, obstacle_ramp_length_m=0.0))
