"""Boundary inputs, liftings and polygonal action (paper eqs 17-23, App. A (A1)-(A11))."""
import math

import numpy as np
import pytest

from continuum import forcing
from continuum.shared import params
from continuum.shared.errors import TrackvibError
from continuum.shared.geometry import load_geometry


@pytest.fixture(scope="module")
def circuit():
    return params.load_circuit()


def test_polygonal_amplitude_closed_form():
    # (A11): k_p = R (1 - cos(asin(p / 2R))) / 2 = (R - sqrt(R^2 - p^2/4)) / 2, the half difference
    # of circumscribed and inscribed radii of the pitch polygon; hand values to 1e-15.
    r, p = 0.32, 0.197
    inscribed = math.sqrt(r * r - p * p / 4)
    assert forcing.polygonal_amplitude(r, p) == pytest.approx((r - inscribed) / 2, rel=1e-13)
    # small-pitch limit: k_p -> p^2 / (16 R)
    assert forcing.polygonal_amplitude(10.0, 1e-3) == pytest.approx(1e-6 / 160, rel=1e-6)
    # a pitch equal to the diameter: the polygon degenerates, k_p = R / 2
    assert forcing.polygonal_amplitude(0.5, 1.0) == pytest.approx(0.25, rel=1e-14)
    with pytest.raises(TrackvibError, match="pitch_length_m"):
        forcing.polygonal_amplitude(0.1, 0.3)


def test_polygonal_frequency_eq23():
    # 11 mph over a 0.197 m pitch: 4.917 m/s / 0.197 m = 24.96 Hz (the paper's ~25 Hz)
    w = forcing.polygonal_frequency_rad_s(11 * params.MPH, 0.197)
    assert w / (2 * math.pi) == pytest.approx(11 * 0.44704 / 0.197, rel=1e-14)


def test_polygonal_phases_follow_fractional_pitch_counts():
    g = load_geometry()
    sites = forcing.PolygonalSites.from_pitch_counts(
        (g.roadwheel_radius_m, g.wheel_radius("idler"), g.wheel_radius("sprocket"), g.roadwheel_radius_m),
        np.concatenate([[0.0], np.cumsum(g.site_pitch_counts)]), g.pitch_length_m)
    np.testing.assert_allclose(sites.phases_rad(), g.site_phases_rad, atol=1e-12)
    # integer number of pitches -> in phase, odd number of half pitches -> pi (App. A)
    s = forcing.PolygonalSites.from_pitch_counts((0.3,) * 4, (0.0, 3.0, 7.5, 9.5), 0.2)
    np.testing.assert_allclose(s.phases_rad(), [0, 0, math.pi, math.pi], atol=1e-12)
    q = forcing.polygonal_phasors(s)
    assert abs(q[1]) == pytest.approx(forcing.polygonal_amplitude(0.3, 0.2))
    assert q[0] == 0 and q[4] == 0     # no longitudinal polygonal input


def test_static_lifting_satisfies_boundary_values_and_compatibility(circuit):
    lift = forcing.static_lifting(circuit)
    L = np.asarray(circuit.span_lengths_m)
    # unit input b is the prescribed value at its boundary; every other boundary value is 0
    v_first = lift.transverse(1, 0.0)[:, 0]
    v_last = lift.transverse(5, L[4])[:, 0]
    u_first = lift.longitudinal(1, 0.0)[:, 0]
    u_last = lift.longitudinal(5, L[4])[:, 0]
    np.testing.assert_allclose(v_first, [0, 1, 0, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(v_last, [0, 0, 0, 0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(u_first, [1, 0, 0, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(u_last, [0, 0, 0, 0, 1, 0], atol=1e-14)
    # U continuous over every wheel (eq 13); statics: the same strain in every span (eq 14, no torque)
    for i in range(1, 5):
        np.testing.assert_allclose(lift.longitudinal(i, L[i - 1])[:, 0], lift.longitudinal(i + 1, 0.0)[:, 0],
                                   atol=1e-14)
    np.testing.assert_allclose(lift.strain, lift.strain[:, :1] * np.ones((1, 5)), rtol=1e-14)
    # P0 V'' + EA K eps = 0 in every span: bulge = EA K eps / (2 P0)
    ea, p0 = circuit.track.ea_n, circuit.static_tension_n
    np.testing.assert_allclose(lift.bulge_per_m2, ea * lift.curvature_per_m * lift.strain / (2 * p0), rtol=1e-14)


def test_static_lifting_taut_string_limit(circuit):
    # no sag (g = 0): a longitudinal boundary motion u stretches the run uniformly, eps = u / sum L,
    # and moves no span transversely
    import dataclasses
    taut = dataclasses.replace(circuit, track=dataclasses.replace(circuit.track, gravity_m_s2=0.0))
    lift = forcing.static_lifting(taut)
    total = sum(circuit.span_lengths_m)
    np.testing.assert_allclose(lift.strain[4], 1 / total, rtol=1e-14)
    np.testing.assert_allclose(lift.strain[0], -1 / total, rtol=1e-14)
    np.testing.assert_allclose(lift.midspan_transverse()[[0, 4]], 0, atol=1e-15)


def test_interpolation_lifting_puts_the_stretch_in_span_1(circuit):
    # App. A (A6): U_1 = U_1* + k_u1 alpha (1 - S/L_1): all the prescribed stretch in span 1
    lift = forcing.interpolation_lifting(circuit)
    L = circuit.span_lengths_m
    assert lift.strain[0, 0] == pytest.approx(-1 / L[0])
    np.testing.assert_allclose(lift.strain[0, 1:], 0, atol=0)
    np.testing.assert_allclose(lift.wheel_displacement, 0, atol=0)
    assert lift.strain[4, 4] == pytest.approx(1 / L[4])


def test_roadarm_input_matrix_maps_alpha_to_boundary_values():
    g = forcing.roadarm_input_matrix(0.1, 0.4, -0.4, 0.08)
    np.testing.assert_allclose(g @ [1.0, 0.0], [0.1, 0.4, 0, 0, 0, 0])
    np.testing.assert_allclose(g @ [0.0, 1.0], [0, 0, 0, 0, -0.4, 0.08])


@pytest.mark.parametrize("call, name", [
    (lambda: forcing.check_amplitude(-1.0), "amplitude"),
    (lambda: forcing.check_amplitude(float("nan")), "amplitude"),
    (lambda: forcing.check_frequencies(5.0, 5.0, 10), "fmin"),
    (lambda: forcing.check_frequencies(0.0, 14.0, 1), "points"),
    (lambda: forcing.check_damping(1.0), "damping"),
    (lambda: forcing.check_damping(-0.1), "damping"),
    (lambda: forcing.check_speed_range(0.0, 7.0, 10), "vmin-mph"),
    (lambda: forcing.harmonic_input_index("idler", "longitudinal"), "input"),
])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(TrackvibError, match=name):
        call()


def test_span_energy_share_names_each_modes_span():
    """ModalForcedModel.span_energy_share: rows sum to 1 and name the span of each mode the same
    way as continuum.modes (its kinetic-energy dominant span), for the free and the driven sprocket."""
    from continuum import forcing as fc
    from continuum.modes import circuit_modes
    from continuum.shared.params import load_circuit
    from continuum.inputs import held_wheels_for
    c = load_circuit()
    for sprocket in ("free", "driven"):
        m = fc.model_for(c, 8, 0.05, sprocket=sprocket)
        share = m.span_energy_share
        assert share.shape == (8, 5) and np.allclose(share.sum(axis=1), 1.0, atol=1e-12)
        modes = circuit_modes(c, 14.0, certify=False, held_wheels=held_wheels_for(sprocket))
        for j, fj in enumerate(m.frequencies_rad_s / (2 * np.pi)):
            k = int(np.argmin(np.abs(modes.frequencies_hz - fj)))
            assert abs(modes.frequencies_hz[k] / fj - 1) < 1e-9
            if np.max(share[j]) > 0.6:            # a clearly one-span mode
                assert np.argmax(share[j]) + 1 == modes.dominant_span[k]
