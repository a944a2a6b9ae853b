"""Circuit matrix R(w) (eqs 13-16, 24) and complete root finding."""
import math

import numpy as np
import pytest

from continuum.shared import params
from continuum.circuit import (SpanChain, chain_matrix, circuit_matrix, column, eigenvalue_count,
                               natural_frequencies, null_vectors, rear_rows, span_fields, wheel_rotations,
                               wheel_rows)
from continuum.shared.errors import TrackvibError

HORIZONTAL = (0.0,) * 5


@pytest.fixture(scope="module")
def circuit():
    return params.load_circuit(span_inclinations_rad=HORIZONTAL)


@pytest.fixture(scope="module")
def chain(circuit):
    return SpanChain.from_circuit(circuit)


@pytest.fixture(scope="module")
def roots(chain):
    return natural_frequencies(chain, 20.0)


def test_two_independent_counts_agree(chain, roots):
    # closed-form (Irvine J0 + 4x4 wheel stiffness) vs. subdivision (J0 = 0, assembled pieces):
    # different matrices, different refinement functions, same roots to 1e-10.
    sub = natural_frequencies(chain, 20.0, method="subdivision")
    np.testing.assert_allclose(sub, roots, rtol=1e-10)
    probe = np.linspace(0.5, 2 * math.pi * 20, 97)
    np.testing.assert_array_equal(eigenvalue_count(chain, probe),
                                  eigenvalue_count(chain, probe, method="subdivision"))


def test_roots_make_r_singular(chain, roots):
    for w in roots:
        sv = np.linalg.svd(chain_matrix(chain, w), compute_uv=False)
        assert sv[-1] / sv[0] < 1e-11
    mids = 0.5 * (roots[1:] + roots[:-1])
    for w in mids:
        sv = np.linalg.svd(chain_matrix(chain, w), compute_uv=False)
        assert sv[-1] / sv[0] > 1e-7


def test_count_is_complete_and_steps_at_roots(chain, roots):
    assert len(roots) == eigenvalue_count(chain, 2 * math.pi * 20.0)
    np.testing.assert_array_equal(eigenvalue_count(chain, roots * (1 + 1e-9)), np.arange(1, len(roots) + 1))
    np.testing.assert_array_equal(eigenvalue_count(chain, roots * (1 - 1e-9)), np.arange(len(roots)))


def test_antisymmetric_span_modes_are_exact_roots(chain, roots):
    # F = 0, V = sin(2 n pi S / L): an exact circuit mode with the wheels at rest
    for s in chain.spans:
        f = s.transverse_wave_speed_m_s / s.length_m
        if f < 20:
            assert np.min(np.abs(roots / (2 * math.pi) / f - 1)) < 1e-13


def test_near_triple_cluster_resolved(roots):
    # 10.9-11.1 Hz holds three distinct roots (the det sign-change trap); all are found
    f = roots / (2 * math.pi)
    cluster = f[(f > 10.8) & (f < 11.2)]
    assert len(cluster) == 3
    assert np.all(np.diff(cluster) > 1e-3)


def test_layout_by_direct_solve(circuit, chain):
    # prescribe U1(0) = 1 cm, V5(L5) = 2 mm through the documented rows; check every condition
    w = 2 * math.pi * 6.3
    r = circuit_matrix(circuit, w)
    assert r.shape == (20, 20)
    b = np.zeros(20)
    b[0] = 0.01
    b[rear_rows()["V"]] = 0.002
    a = np.linalg.solve(r, b)
    u1, v1, _ = span_fields(chain, w, a, 1, [0.0, chain.spans[0].length_m])
    assert math.isclose(u1[0], 0.01, rel_tol=1e-12) and abs(v1[0]) < 1e-14 and abs(v1[1]) < 1e-14
    u5, v5, _ = span_fields(chain, w, a, 5, chain.spans[4].length_m)
    assert abs(u5) < 1e-14 and math.isclose(v5, 0.002, rel_tol=1e-12)
    theta = wheel_rotations(chain, w, a)
    for i in range(1, 5):
        ui, _, ei = span_fields(chain, w, a, i, chain.spans[i - 1].length_m)
        uj, vj, ej = span_fields(chain, w, a, i + 1, 0.0)
        assert abs(ui - uj) < 1e-14 and abs(vj) < 1e-14
        m = circuit.wheels[i - 1].inertia_kg_m2 / circuit.wheels[i - 1].radius_m ** 2
        # eq (14): I theta'' = r EA (eps_{i+1} - eps_i), theta = U_{i+1}(0) / r
        assert math.isclose(-w ** 2 * m * uj, circuit.track.ea_n * (ej - ei), rel_tol=1e-9, abs_tol=1e-9)
        assert math.isclose(theta[i - 1], uj / circuit.wheels[i - 1].radius_m, rel_tol=1e-12)
    assert wheel_rows(4) == {"V_end": 14, "V_start": 15, "U_continuity": 16, "moment": 17}
    assert column(3, "F") == 10 and column(5, "dV0", "dynamic") == 19


def test_dynamic_layout_matches_quasi_static_rows(circuit, chain):
    # same rows, different unknowns: the dynamic solve satisfies the same prescribed values
    w = 2 * math.pi * 4.1
    b = np.zeros(20)
    b[1] = 0.003
    a = np.linalg.solve(circuit_matrix(circuit, w, "dynamic"), b)
    _, v1, _ = span_fields(chain, w, a, 1, 0.0, "dynamic")
    assert math.isclose(v1, 0.003, rel_tol=1e-10)


def test_null_vector(chain, roots):
    a, _ = null_vectors(chain, roots[0])
    r = chain_matrix(chain, roots[0])
    assert np.linalg.norm(r @ a) < 1e-12 * np.linalg.norm(r) * np.linalg.norm(a)


def test_bad_input(chain, circuit):
    with pytest.raises(TrackvibError, match="fmax"):
        natural_frequencies(chain, -1.0)
    with pytest.raises(TrackvibError, match="omega"):
        circuit_matrix(circuit, 0.0)
    with pytest.raises(TrackvibError, match="stretching"):
        circuit_matrix(circuit, 1.0, "elastic")
    with pytest.raises(TrackvibError, match="wheel 2 inertia"):
        SpanChain(chain.spans, chain.wheel_radii_m, (0.38, 0.0, 0.11, 0.41))
    with pytest.raises(TrackvibError, match="wheel 1 radius"):
        SpanChain(chain.spans, (float("nan"), 0.13, 0.13, 0.34), chain.wheel_inertias_kg_m2)
