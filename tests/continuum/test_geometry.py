"""Track geometry (data/geometry.toml): Table-3 spans between tangent points, closed loop, roadarm constants.

Tolerances: the geometry is solved to a closure residual <= 1e-9 (m, rad) and stored at full float
precision, so identities are checked to 1e-9 and the stored-vs-fresh comparison to 1e-12 relative.
"""
import dataclasses
import math

import numpy as np
import pytest

from continuum.shared import geometry as G
from continuum.shared import params
from continuum.shared.errors import TrackvibError

TOL = 1e-9


@pytest.fixture(scope="module")
def g():
    return G.load_geometry()


def test_spans_reproduce_table3_lengths(g):
    table3 = params.load_span_lengths()
    for i in range(5):
        chord = np.hypot(*(np.subtract(g.span_end_points_m[i], g.span_start_points_m[i])))
        assert chord == pytest.approx(table3[i], abs=TOL)
        assert g.span_lengths_m[i] == pytest.approx(table3[i], abs=TOL)


def test_external_tangent_closed_form(g):
    # independent of the construction: the external tangent between circles (c_a, r_a), (c_b, r_b)
    # has length sqrt(D^2 - (r_b - r_a)^2)
    for i in range(5):
        ca, cb = np.array(g.wheel_centres_m[i]), np.array(g.wheel_centres_m[i + 1])
        ra, rb = g.wheel_radii_m[i], g.wheel_radii_m[i + 1]
        d = np.hypot(*(cb - ca))
        assert math.sqrt(d * d - (rb - ra) ** 2) == pytest.approx(params.load_span_lengths()[i], abs=TOL)


def test_tangent_points_are_on_the_wheels_and_perpendicular_to_radii(g):
    for i in range(5):
        t = np.array(g.span_tangents[i])
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-12)
        for point, k in ((g.span_start_points_m[i], i), (g.span_end_points_m[i], i + 1)):
            radius = np.subtract(point, g.wheel_centres_m[k])
            assert np.linalg.norm(radius) == pytest.approx(g.wheel_radii_m[k], abs=TOL)
            assert float(radius @ t) == pytest.approx(0.0, abs=TOL)
        # the chord runs along the tangent
        chord = np.subtract(g.span_end_points_m[i], g.span_start_points_m[i])
        assert chord[0] * t[1] - chord[1] * t[0] == pytest.approx(0.0, abs=TOL)


def test_normals_are_upward_and_inclinations_signed_along_s(g):
    for i in range(5):
        t, n = np.array(g.span_tangents[i]), np.array(g.span_normals[i])
        assert float(t @ n) == pytest.approx(0.0, abs=1e-12) and n[1] > 0
        assert g.span_inclinations_rad[i] == pytest.approx(math.asin(t[1]), abs=1e-12)
    assert g.span_inclinations_rad[0] > 0 > g.span_inclinations_rad[4]  # span 1 climbs to the idler, span 5 falls
    assert params.load_circuit().span_inclinations_rad == g.span_inclinations_rad


def test_loop_length_is_spans_plus_arcs_and_an_integer_pitch_count(g):
    assert sum(g.wrap_angles_rad) == pytest.approx(2 * math.pi, abs=TOL)
    assert all(w > 0 for w in g.wrap_angles_rad)
    arcs = sum(r * w for r, w in zip(g.wheel_radii_m, g.wrap_angles_rad))
    assert g.loop_length_m == pytest.approx(sum(g.span_lengths_m) + g.lower_run_length_m + arcs, abs=TOL)
    assert sum(g.segment_lengths_m) == pytest.approx(g.loop_length_m, abs=TOL)
    assert g.pitch_count == pytest.approx(g.pitch_count_int, abs=TOL)
    assert 70 <= g.pitch_count_int <= 90  # "on the order of 80 chain links"
    assert g.pitch_length_m == params.load_track().pitch_length_m
    # lower run: straight on the ground between the rear and front roadwheel bottoms, 7 wheels equally spaced
    assert len(g.roadwheel_centres_m) == 7
    xs = [c[0] for c in g.roadwheel_centres_m]
    assert np.allclose(np.diff(xs), -g.roadwheel_spacing_m, atol=1e-12)
    assert g.lower_run_length_m == pytest.approx(6 * g.roadwheel_spacing_m, abs=TOL)
    assert g.roadwheel_centres_m[0] == g.wheel_centres_m[0] and g.roadwheel_centres_m[-1] == pytest.approx(g.wheel_centres_m[5])


def test_site_pitch_counts_and_phases(g):
    p = g.pitch_length_m
    L = g.span_lengths_m
    assert g.site_pitch_counts[0] == pytest.approx(L[0] / p, abs=1e-12)
    assert g.site_pitch_counts[2] == pytest.approx(L[4] / p, abs=1e-12)
    inner = L[1] + L[2] + L[3] + g.wrap_arc_lengths_m[2] + g.wrap_arc_lengths_m[3]
    assert g.site_pitch_counts[1] == pytest.approx(inner / p, abs=1e-12)
    # the sites' counts plus the idler, sprocket, roadwheel arcs and the lower run close the loop
    rest = (g.wrap_arc_lengths_m[1] + g.wrap_arc_lengths_m[4] + g.wrap_arc_lengths_m[5] + g.wrap_arc_lengths_m[0]
            + g.lower_run_length_m) / p
    assert sum(g.site_pitch_counts) + rest == pytest.approx(g.pitch_count, abs=TOL)
    cum = np.cumsum([0.0, *g.site_pitch_counts])
    for phase, c in zip(g.site_phases_rad, cum):
        assert 0 <= phase < 2 * math.pi
        assert math.cos(phase) == pytest.approx(math.cos(2 * math.pi * c), abs=1e-9)


def test_roadarm_constants_by_finite_rotation(g):
    # rotate each roadarm about its pivot by a small d(alpha) (wheel up) and project the wheel-centre
    # displacement on the span tangent and upward normal: central difference, error O(d^2) ~ 1e-10
    d = 1e-5
    for side, span, ku, kv in ((0, 0, g.k_u1, g.k_v1), (1, 4, g.k_u5, g.k_v5)):
        pivot = np.array(g.roadarm_pivots_m[side])
        centre = np.array(g.wheel_centres_m[0 if side == 0 else 5])
        arm = centre - pivot
        assert np.linalg.norm(arm) == pytest.approx(g.roadarm_lengths_m[side], abs=1e-12)

        def moved(angle):  # clockwise rotation lifts a trailing-arm wheel (pivot ahead of it)
            c, s = math.cos(-angle), math.sin(-angle)
            return pivot + np.array([c * arm[0] - s * arm[1], s * arm[0] + c * arm[1]])
        velocity = (moved(d) - moved(-d)) / (2 * d)
        assert velocity[1] > 0  # alpha > 0 lifts the wheel
        assert ku == pytest.approx(float(velocity @ np.array(g.span_tangents[span])), abs=1e-8)
        assert kv == pytest.approx(float(velocity @ np.array(g.span_normals[span])), abs=1e-8)
        assert math.hypot(ku, kv) == pytest.approx(g.roadarm_lengths_m[side], abs=1e-12)


def test_stored_geometry_equals_fresh_solve(g):
    fresh = G.solve_geometry()
    for field in dataclasses.fields(G.TrackGeometry):
        stored, new = getattr(g, field.name), getattr(fresh, field.name)
        if field.name == "solve_residual":
            assert stored <= 1e-9 and new <= 1e-9
        elif isinstance(stored, tuple) and stored and isinstance(stored[0], str):
            assert stored == new
        else:
            np.testing.assert_allclose(np.array(stored, float), np.array(new, float), rtol=1e-12, atol=1e-12,
                                       err_msg=field.name)


def test_toml_round_trip_is_exact(g):
    import tomllib
    again = G.geometry_from_toml(tomllib.loads(G.geometry_to_toml(g)))
    assert again == g


def test_no_wheels_intersect_and_wheels_are_ordered(g):
    names = dict(zip(g.wheel_names, g.wheel_centres_m))
    assert names["idler"][0] > names["front_roadwheel"][0]        # idler at the front
    assert names["sprocket"][0] < names["rear_roadwheel"][0]              # sprocket behind the rear roadwheel
    assert names["roller1"][0] > names["roller2"][0] > names["sprocket"][0]
    circles = list(zip(g.wheel_centres_m[1:5], g.wheel_radii_m[1:5])) + [(c, g.roadwheel_radius_m) for c in g.roadwheel_centres_m]
    for i in range(len(circles)):
        for j in range(i + 1, len(circles)):
            assert np.hypot(*np.subtract(circles[i][0], circles[j][0])) > circles[i][1] + circles[j][1]


@pytest.mark.parametrize("change,match", [
    (dict(pitch_count=60), "cannot close"),
    (dict(pitch_count=90), "cannot close"),
    (dict(idler_centre_height_m=3.0), "idler.centre_height_m"),
    (dict(roadwheel_count=9), "wheels intersect"),
    (dict(roller_deflection_rad=(0.5, 0.5)), "wrap angle on the sprocket"),
])
def test_geometry_that_cannot_close_is_rejected(change, match):
    a = G.load_assumptions()
    with pytest.raises(TrackvibError, match=match) as info:
        G.solve_geometry(dataclasses.replace(a, **change))
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("change,match", [
    (dict(roadwheel_radius_m=0.0), "roadwheels.radius_m"),
    (dict(roller_deflection_rad=(-0.01, 0.02)), "roller 1 deflection"),
    (dict(pitch_count=80.5), "pitch_count"),
    (dict(span_lengths_m=(1.0, 1.0, 1.0, 1.0)), "5 values"),
])
def test_bad_assumptions_name_the_parameter(change, match):
    with pytest.raises(TrackvibError, match=match):
        dataclasses.replace(G.load_assumptions(), **change)


def test_malformed_geometry_file_names_the_key():
    with pytest.raises(TrackvibError, match="k_u1"):
        table = {"geometry": {k: v for k, v in vars(G.load_geometry()).items() if k != "k_u1"}}
        G.geometry_from_toml(table)


def test_plot_draws(g):
    fig = G.plot_geometry(g)
    assert fig.axes and len(fig.axes[0].lines) >= 12
