"""Circuit and test-span modes: orthogonality, classification, variants, scaling, properties."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from continuum import modes
from continuum.shared import params
from continuum.circuit import SpanChain
from continuum.shared.errors import TrackvibError
from continuum.span import SpanElement, irvine_frequencies_hz


@pytest.fixture(scope="module")
def circuit():
    return params.load_circuit()


@pytest.fixture(scope="module")
def qs(circuit):
    return modes.circuit_modes(circuit, 20.0)


@pytest.fixture(scope="module")
def dyn(circuit):
    return modes.circuit_modes(circuit, 20.0, "dynamic")


def test_fundamental_is_span3_and_near_its_fixed_fixed_value(qs, circuit):
    # paper sec 4.2: fundamental ~3.7 Hz in span 3, close to the fixed-fixed span L3 (weak coupling)
    assert qs.dominant_span[0] == 3 and qs.kind[0] == "transverse"
    l3 = SpanElement.from_track(circuit.track, circuit.static_tension_n, circuit.span_lengths_m[2],
                                circuit.span_inclinations_rad[2])
    f_fixed, _ = irvine_frequencies_hz(l3, 5.0)
    # clamping the wheels (u = 0) is a constraint: it can only raise the fundamental (Rayleigh);
    # the free wheels and stretchable neighbours relieve span 3's stretching, so it lies above
    # the taut-string value and within 3 % below the fixed-fixed span
    string = l3.transverse_wave_speed_m_s / (2 * l3.length_m)
    assert string < qs.frequencies_hz[0] < f_fixed[0] < 1.03 * qs.frequencies_hz[0]
    # dominant span owns most of the kinetic energy of a low mode (localised modes, Fig 7)
    assert qs.kinetic_energy_fractions[0, 2] > 0.99


@pytest.mark.parametrize("which", ["qs", "dyn"])
def test_orthogonal_in_kinetic_energy_product(which, request):
    m = request.getfixturevalue(which)
    o = m.orthogonality()
    off = o - np.diag(np.diag(o))
    assert np.max(np.abs(off)) <= 1e-8
    np.testing.assert_allclose(np.diag(m.mass_matrix()), m.modal_masses_kg, rtol=1e-10)


def test_unweighted_product_is_not_orthogonal(qs):
    # the printed eq (28) (no rho, no wheel inertia, G instead of theta) is not the orthogonality
    # relation: with rho = const the V part alone differs from the weighted one by the wheel terms
    chain = qs.chain
    xg, wg = np.polynomial.legendre.leggauss(64)
    gram = np.zeros((qs.n_modes, qs.n_modes))
    for i, sp in enumerate(chain.spans):
        s = 0.5 * sp.length_m * (xg + 1)
        v = np.array([qs.fields(j, i + 1, s)[1] for j in range(qs.n_modes)])
        gram += (v * 0.5 * sp.length_m * wg) @ v.T
    gram += qs.wheel_rotations_rad.T @ qs.wheel_rotations_rad
    d = np.sqrt(np.diag(gram))
    assert np.max(np.abs(gram / np.outer(d, d) - np.eye(qs.n_modes))) > 1e-6


def test_normalisation_and_shape_access(qs):
    peak = np.max(np.abs(np.concatenate(qs.sampled_v_m + qs.sampled_u_m, 0)), axis=0)
    np.testing.assert_allclose(peak, 1.0, rtol=1e-12)
    for j in (0, 4):
        for span in (1, 3):
            s = qs.sample_positions_m[span - 1]
            u, v, t = qs.fields(j, span, s)
            np.testing.assert_allclose(v, qs.sampled_v_m[span - 1][:, j], atol=1e-13)
            np.testing.assert_allclose(t, qs.sampled_tension_n[span - 1][:, j], rtol=1e-10, atol=1e-6)
    # boundary conditions of the shapes: V = 0 at every span end, U continuous over the wheels
    for i in range(5):
        _, v, _ = qs.fields(0, i + 1, [0.0, qs.chain.spans[i].length_m])
        assert np.max(np.abs(v)) < 1e-12
    frame = qs.to_frame()
    assert list(frame.columns[:5]) == ["mode", "frequency_hz", "kind", "dominant_span", "modal_mass_kg"]
    assert len(frame) == qs.n_modes


def test_quasi_static_tension_uniform_and_antisymmetric_modes_tension_free(qs):
    for i in range(5):
        t = qs.sampled_tension_n[i]
        np.testing.assert_allclose(t, np.broadcast_to(t[:1], t.shape), rtol=1e-12, atol=1e-9)
    # the antisymmetric span-3 mode (string value 2 c / (2 L3)) carries no dynamic tension
    c = qs.chain.spans[2].transverse_wave_speed_m_s
    j = int(np.argmin(np.abs(qs.frequencies_hz - c / qs.chain.spans[2].length_m)))
    assert np.max(qs.tension_amplitude_n[j]) < 1e-6 * np.max(qs.tension_amplitude_n[0])


def test_quasi_static_vs_dynamic_stretching(qs, dyn):
    # transverse frequencies nearly equal; the dynamic variant adds longitudinal modes only
    assert set(qs.kind) == {"transverse"}
    trans = np.array([k == "transverse" for k in dyn.kind])
    assert trans.sum() == qs.n_modes and (~trans).sum() >= 1
    rel = dyn.frequencies_hz[trans] / qs.frequencies_hz - 1
    assert np.max(np.abs(rel)) < 2e-3
    # first longitudinal mode of the ~8.4 m upper run, below the rod estimate c_l / (2 L_total)
    total = sum(s.length_m for s in dyn.chain.spans)
    f_long = dyn.frequencies_hz[~trans][0]
    assert 0.5 * dyn.chain.spans[0].longitudinal_wave_speed_m_s / (2 * total) < f_long \
        < dyn.chain.spans[0].longitudinal_wave_speed_m_s / (2 * total)


def test_test_span_modes_table1_case():
    tsp = params.load_test_span()
    m = modes.test_span_modes(tsp, 40.0)
    f, _ = irvine_frequencies_hz(SpanChain.from_test_span(tsp).spans[0], 40.0)
    np.testing.assert_allclose(m.frequencies_hz, f, rtol=1e-10)
    assert set(m.dominant_span) == {1}


def test_test_span_dynamic_longitudinal_mode_near_rod():
    # the first longitudinal mode of the fixed-fixed test span is the rod mode c_l / (2 L) (paper: ~110 Hz
    # measured); quasi-static stretching has no such mode
    tsp = params.load_test_span()
    m = modes.test_span_modes(tsp, 120.0, "dynamic")
    longi = m.frequencies_hz[np.array(m.kind) == "longitudinal"]
    rod = math.sqrt(tsp.track.ea_n / tsp.track.density_kg_per_m) / (2 * tsp.span_length_m)
    assert longi.size == 1 and abs(longi[0] / rod - 1) < 0.01
    assert "longitudinal" not in modes.test_span_modes(tsp, 120.0).kind


def _scaled_circuit(circuit, tension_factor=1.0, density_factor=1.0, length_factor=1.0, gravity=1e-7):
    track = dataclasses.replace(circuit.track, density_kg_per_m=circuit.track.density_kg_per_m * density_factor,
                                gravity_m_s2=gravity)
    return dataclasses.replace(circuit, track=track, static_tension_n=circuit.static_tension_n * tension_factor,
                               span_lengths_m=tuple(x * length_factor for x in circuit.span_lengths_m))


def test_scaling_in_the_taut_limit(circuit):
    # lambda_I^2 -> 0 (tiny gravity): f ~ sqrt(P0 / rho) / L; modes are the span string modes
    base = modes.circuit_modes(_scaled_circuit(circuit), 20.0, certify=False)
    scaled = modes.circuit_modes(_scaled_circuit(circuit, 4.0, 0.25, 2.0), 40.0, certify=False)
    # sqrt(4 / 0.25) / 2 = 2: every frequency doubles
    np.testing.assert_allclose(scaled.frequencies_hz[: base.n_modes], 2 * base.frequencies_hz, rtol=1e-9)
    strings = np.sort([n * s.transverse_wave_speed_m_s / (2 * s.length_m)
                       for s in base.chain.spans for n in range(1, 20)])
    np.testing.assert_allclose(base.frequencies_hz, strings[: base.n_modes], rtol=1e-9)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tension=st.floats(2e4, 2e5), density=st.floats(40.0, 300.0), ea=st.floats(1e6, 5e7),
       lengths=st.lists(st.floats(0.4, 3.5), min_size=5, max_size=5),
       inclinations=st.lists(st.floats(-1.0, 1.0), min_size=5, max_size=5),
       inertias=st.lists(st.floats(0.02, 1.5), min_size=4, max_size=4),
       radii=st.lists(st.floats(0.08, 0.5), min_size=4, max_size=4))
def test_property_random_valid_circuits(circuit, tension, density, ea, lengths, inclinations, inertias, radii):
    track = dataclasses.replace(circuit.track, ea_n=ea, density_kg_per_m=density)
    wheels = tuple(dataclasses.replace(w, inertia_kg_m2=i, radius_m=r)
                   for w, i, r in zip(circuit.wheels, inertias, radii))
    p = dataclasses.replace(circuit, track=track, static_tension_n=tension, span_lengths_m=tuple(lengths),
                            span_inclinations_rad=tuple(inclinations), wheels=wheels)
    # any valid circuit, checked against values computed independently of the root finder:
    from continuum.circuit import natural_frequencies

    qs = modes.circuit_modes(p, 12.0, "quasi-static")
    dyn = modes.circuit_modes(p, 12.0, "dynamic")
    # (1) the closed-form (Wittrick-Williams) count and the transfer-matrix subdivision count are two
    # independent isolations of the same roots: equal to the refinement accuracy (~1e-12): 1e-8
    sub = natural_frequencies(qs.chain, 12.0, "quasi-static", method="subdivision") / (2 * math.pi)
    assert sub.size == qs.n_modes
    np.testing.assert_allclose(sub, qs.frequencies_hz, rtol=1e-8)
    # (2) the shapes (null vectors at the roots) are orthogonal in the kinetic-energy product, a
    # property the roots alone do not give (a wrong root gives a non-orthogonal vector); the paper
    # circuit reaches 1e-8 up to 100 Hz (test below); random circuits 1e-6
    for m in (qs, dyn):
        if m.n_modes:
            assert np.max(np.abs(m.orthogonality() - np.eye(m.n_modes))) <= 1e-6
    # (3) Courant-Fischer: quasi-static stretching is the dynamic model with the longitudinal inertia
    # removed (same stiffness, less mass), so the j-th dynamic frequency never exceeds the j-th
    # quasi-static one, and the dynamic model has at least as many modes below the band top
    assert dyn.n_modes >= qs.n_modes
    assert np.all(dyn.frequencies_hz[: qs.n_modes] <= qs.frequencies_hz * (1 + 1e-9))


@pytest.mark.parametrize("fmax", [0.0, -3.0, float("nan"), float("inf")])
def test_bad_fmax(circuit, fmax):
    with pytest.raises(TrackvibError, match="fmax"):
        modes.circuit_modes(circuit, fmax)


@pytest.mark.parametrize("field,value", [("static_tension_n", 0.0), ("static_tension_n", float("nan"))])
def test_bad_circuit_parameters(circuit, field, value):
    with pytest.raises(TrackvibError, match="tension"):
        dataclasses.replace(circuit, **{field: value})


def test_bad_variant(circuit):
    with pytest.raises(TrackvibError, match="stretching"):
        modes.circuit_modes(circuit, 10.0, "semi-dynamic")


def test_orthogonality_holds_up_to_100_hz(circuit):
    # 76 modes incl. a veering span-2/span-4 pair 8e-8 apart and many antisymmetric span modes,
    # whose A_i column of R vanishes at the root (column normalisation would destroy them)
    m = modes.circuit_modes(circuit, 100.0, certify=False)
    assert m.n_modes > 70
    assert np.max(np.abs(m.orthogonality() - np.eye(m.n_modes))) <= 1e-8
    # an antisymmetric span-3 mode: V = sin(2 pi S / L3) in span 3 only, no tension, wheels at rest
    c, l3 = m.chain.spans[2].transverse_wave_speed_m_s, m.chain.spans[2].length_m
    j = int(np.argmin(np.abs(m.frequencies_hz - c / l3)))
    s = np.linspace(0, l3, 11)
    _, v, t = m.fields(j, 3, s)
    exact = np.sin(2 * np.pi * s / l3)
    amp = v @ exact / (exact @ exact)
    np.testing.assert_allclose(v, amp * exact, atol=1e-10)
    assert 0.99 < abs(amp) < 1.01  # peak-normalised on the 51-point sampling grid
    assert np.max(np.abs(m.wheel_rotations_rad[:, j])) < 1e-10 and np.max(np.abs(t)) < 1e-3


def test_exactly_repeated_roots(circuit):
    # spans 2 and 4 of equal length: their antisymmetric modes coincide exactly (multiplicity 2);
    # the count resolves both, the shapes are independent and mass-orthogonal
    p = dataclasses.replace(circuit, span_lengths_m=(1.03, 1.7, 2.95, 1.7, 0.98))
    m = modes.circuit_modes(p, 20.0)
    c = m.chain.spans[1].transverse_wave_speed_m_s / 1.7
    hits = np.flatnonzero(np.abs(m.frequencies_hz / c - 1) < 1e-12)
    assert hits.size == 2
    assert np.max(np.abs(m.orthogonality() - np.eye(m.n_modes))) <= 1e-8
    assert set(m.dominant_span[hits]) == {2, 4}


@settings(max_examples=15, deadline=None)
@given(length=st.floats(0.3, 4.0), tension=st.floats(1e4, 3e5), density=st.floats(20.0, 400.0),
       ea=st.floats(5e5, 1e8), inclination=st.floats(-1.2, 1.2))
def test_property_single_span_matches_irvine(length, tension, density, ea, inclination):
    # any valid span: the element (subdivision count + refinement) reproduces Irvine to 1e-8
    track = dataclasses.replace(params.load_track(), ea_n=ea, density_kg_per_m=density)
    span = SpanElement.from_track(track, tension, length, inclination)
    fmax = 6.5 * span.transverse_wave_speed_m_s / (2 * length)  # about six modes
    chain = SpanChain((span,))
    from continuum.circuit import natural_frequencies
    w = natural_frequencies(chain, fmax, method="subdivision")
    f, _ = irvine_frequencies_hz(span, fmax)
    assert w.size == f.size
    np.testing.assert_allclose(w / (2 * math.pi), f, rtol=1e-8)


def test_no_spurious_root_at_the_band_top():
    """Regression (found by hypothesis): fmax = 6.5 c / 2L made the subdivision pieces sit at
    a h = pi / 2 exactly at the band top, where the count came out one too high and a spurious
    root was returned at fmax.  The element must give exactly Irvine's six roots."""
    track = dataclasses.replace(params.load_track(), ea_n=29386382.140625, density_kg_per_m=20.000000000000004)
    length = 3.1261148452837615
    span = SpanElement.from_track(track, 275068.756135422, length, 1.125)
    fmax = 6.5 * span.transverse_wave_speed_m_s / (2 * length)
    from continuum.circuit import natural_frequencies
    w = natural_frequencies(SpanChain((span,)), fmax, method="subdivision")
    f, _ = irvine_frequencies_hz(span, fmax)
    assert w.size == f.size == 6
    np.testing.assert_allclose(w / (2 * math.pi), f, rtol=1e-8)
