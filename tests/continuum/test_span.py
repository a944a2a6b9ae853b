"""Span element eqs (1)-(12) against Irvine's closed form, the taut string and internal identities."""
import math

import numpy as np
import pytest

from continuum.shared import params
from continuum.circuit import SpanChain, chain_matrix, natural_frequencies
from continuum.shared.errors import TrackvibError
from continuum.span import (SpanElement, clamped_mode_count, end_stiffness, irvine_frequencies_hz,
                            quasi_static_axial_factor, taut_string_frequencies_hz)


def _test_span(curvature_scale=1.0, length=None):
    tsp = params.load_test_span()
    span = SpanElement.from_track(tsp.track, tsp.static_tension_n, length or tsp.span_length_m)
    return SpanElement(span.length_m, span.tension_n, span.ea_n, span.density_kg_per_m,
                       span.curvature_per_m * curvature_scale)


@pytest.mark.parametrize("curvature_scale", [1.0, 3.0, 10.0])
def test_fixed_fixed_span_reproduces_irvine(curvature_scale):
    # The element (transfer-matrix subdivision count + refinement) and Irvine's transcendental
    # equation are independent computations of the same model: agreement to 1e-8 relative.
    span = _test_span(curvature_scale)
    f_irvine, symmetric = irvine_frequencies_hz(span, 150.0)
    w = natural_frequencies(SpanChain((span,)), 150.0, method="subdivision")
    assert len(w) == len(f_irvine) >= 8
    np.testing.assert_allclose(w / (2 * math.pi), f_irvine, rtol=1e-8)
    # antisymmetric modes sit exactly at the even taut-string values
    string = taut_string_frequencies_hz(span, 40)
    np.testing.assert_allclose(f_irvine[~symmetric], string[1::2][: (~symmetric).sum()], rtol=1e-14)
    # sag raises the symmetric modes above the odd string values
    assert np.all(f_irvine[symmetric] > string[0::2][: symmetric.sum()])


def test_r_matrix_singular_at_irvine_roots():
    span = _test_span()
    chain = SpanChain((span,))
    f, _ = irvine_frequencies_hz(span, 150.0)
    for fk in f:
        sv = np.linalg.svd(chain_matrix(chain, 2 * math.pi * fk), compute_uv=False)
        assert sv[-1] / sv[0] < 1e-10
    sv = np.linalg.svd(chain_matrix(chain, math.pi * (f[0] + f[1])), compute_uv=False)
    assert sv[-1] / sv[0] > 1e-3


def test_irvine_tends_to_taut_string():
    # lambda_I^2 -> 0: the symmetric roots tend to the odd string values, error O(lambda_I^2)
    errors = []
    for scale in (1e-1, 1e-2, 1e-3):
        span = _test_span(scale)
        f, _ = irvine_frequencies_hz(span, 60.0)
        string = taut_string_frequencies_hz(span, len(f))
        errors.append(np.max(np.abs(f / string - 1)))
    assert errors[2] < 1e-5
    assert 50 < errors[1] / errors[2] < 150  # lambda^2 scales 100x per step
    span = _test_span(0.0)
    assert span.irvine_lambda_sq == 0.0
    f, _ = irvine_frequencies_hz(span, 60.0)
    np.testing.assert_allclose(f, taut_string_frequencies_hz(span, len(f)), rtol=1e-14)


def test_irvine_lambda_definition():
    span = _test_span()
    track = params.load_track()
    k = track.density_kg_per_m * track.gravity_m_s2 / span.tension_n
    expected = (k * span.length_m) ** 2 * span.ea_n / span.tension_n
    assert math.isclose(span.irvine_lambda_sq, expected, rel_tol=1e-14)
    inclined = SpanElement.from_track(track, span.tension_n, span.length_m, 0.5)
    assert math.isclose(inclined.irvine_lambda_sq, expected * math.cos(0.5) ** 2, rel_tol=1e-14)


@pytest.mark.parametrize("stretching", ["quasi-static", "dynamic"])
def test_end_stiffness_symmetric(stretching):
    # the transfer matrix of the self-adjoint span is symplectic: its end stiffness is symmetric
    k = end_stiffness(_test_span(5.0), np.array([3.0, 40.0, 200.0]), stretching)
    scale = np.max(np.abs(k), axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(k / scale, np.swapaxes(k, 1, 2) / scale, atol=1e-10)


def test_quasi_static_axial_stiffness_two_ways():
    # closed-form EA / (L D(w)) equals the transfer-matrix end stiffness with V clamped
    span = _test_span(3.0)
    w = np.array([1e-3, 5.0, 30.0, 70.0])
    d, _ = quasi_static_axial_factor(span, w)
    k = end_stiffness(span, w, "quasi-static")
    np.testing.assert_allclose(k[:, 0, 0], span.ea_n / (span.length_m * d), rtol=1e-9)
    np.testing.assert_allclose(k[:, 0, 2], -span.ea_n / (span.length_m * d), rtol=1e-9)
    # static limit: the sag-reduced stiffness EA / (L (1 + lambda^2/12))
    assert math.isclose(d[0], 1 + span.irvine_lambda_sq / 12, rel_tol=1e-6)


def test_clamped_count_matches_irvine_list():
    span = _test_span(3.0)
    f, symmetric = irvine_frequencies_hz(span, 150.0)
    probe = np.concatenate([f * (1 - 1e-9), f * (1 + 1e-9)])
    anti, sym = clamped_mode_count(span, 2 * math.pi * probe)
    expected = np.searchsorted(f, probe)
    np.testing.assert_array_equal(anti + sym, expected)


@pytest.mark.parametrize("field,value", [("length_m", 0.0), ("tension_n", -1.0), ("ea_n", float("nan")),
                                         ("density_kg_per_m", float("inf")), ("curvature_per_m", -1e-3)])
def test_bad_span_parameters(field, value):
    kw = dict(length_m=1.5, tension_n=6e4, ea_n=1e7, density_kg_per_m=133.0, curvature_per_m=0.02)
    kw[field] = value
    with pytest.raises(TrackvibError, match=field.split("_")[0]):
        SpanElement(**kw)


def test_bad_fmax_and_stretching():
    span = _test_span()
    with pytest.raises(TrackvibError, match="fmax"):
        irvine_frequencies_hz(span, 0.0)
    with pytest.raises(TrackvibError, match="stretching"):
        natural_frequencies(SpanChain((span,)), 10.0, stretching="static")


@pytest.mark.parametrize("stretching", ["quasi-static", "dynamic"])
def test_closed_form_transfer_matrix_equals_expm(stretching):
    # exp(M S) = g(M^2) + M h(M^2) (span.transfer_matrix) vs scipy's Pade expm, 1e-11 relative
    from scipy.linalg import expm
    from continuum.span import state_matrix, transfer_matrix
    span = _test_span(3.0, length=2.95)
    w = np.array([1e-5, 0.3, 6.0, 40.0, 300.0, 3000.0])
    t = transfer_matrix(span, w, span.length_m, stretching)
    e = expm(state_matrix(span, w, stretching) * span.length_m)
    scale = np.max(np.abs(e), axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(t / scale, e / scale, atol=1e-11)
