"""The Ritz model (independent method) converges from above to the roots of R(w) and certifies them."""
import math

import numpy as np
import pytest

from continuum.shared import params
from continuum.circuit import SpanChain, natural_frequencies
from continuum.shared.errors import TrackvibError
from continuum.galerkin import certify_roots, galerkin_frequencies, galerkin_matrices
from continuum.span import SpanElement, irvine_frequencies_hz


@pytest.fixture(scope="module")
def chain():
    return SpanChain.from_circuit(params.load_circuit())


@pytest.mark.parametrize("stretching", ["quasi-static", "dynamic"])
def test_ritz_converges_from_above(chain, stretching):
    roots = natural_frequencies(chain, 20.0, stretching)
    errors = []
    for n in (6, 12, 24):
        wg = galerkin_frequencies(chain, n, stretching)[: roots.size]
        rel = wg / roots - 1
        assert np.all(rel > -1e-10)  # Rayleigh-Ritz: upper bounds, index by index
        errors.append(np.max(rel))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-5  # converged: the certification tolerance 1e-4 has margin
    # the convergence rate of a sine series with a kink in V'' at the ends: ~ N^-3
    assert errors[1] / errors[2] > 4


def test_matrices_symmetric_positive(chain):
    for stretching in ("quasi-static", "dynamic"):
        k, m = galerkin_matrices(chain, 8, stretching)
        np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-9 * np.max(np.abs(k)))
        np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-12 * np.max(np.abs(m)))
        assert np.linalg.eigvalsh(k).min() > 0 and np.linalg.eigvalsh(m).min() > 0


def test_single_span_ritz_tends_to_irvine():
    tsp = params.load_test_span()
    span = SpanElement.from_track(tsp.track, tsp.static_tension_n, tsp.span_length_m)
    f, _ = irvine_frequencies_hz(span, 100.0)
    wg = galerkin_frequencies(SpanChain((span,)), 60, "quasi-static")[: f.size]
    rel = wg / (2 * math.pi * f) - 1
    assert np.all(rel > -1e-12) and np.max(rel) < 1e-6


@pytest.mark.parametrize("stretching", ["quasi-static", "dynamic"])
def test_certification_accepts_the_complete_list(chain, stretching):
    roots = natural_frequencies(chain, 20.0, stretching)
    ritz = certify_roots(chain, roots, 20.0, stretching)
    assert ritz.size == roots.size


def test_certification_rejects_missing_or_duplicated_roots(chain):
    roots = natural_frequencies(chain, 20.0)
    cluster = int(np.flatnonzero(roots / (2 * math.pi) > 11.0)[0])  # inside the 10.9-11.1 Hz cluster
    with pytest.raises(TrackvibError, match="could not be certified"):
        certify_roots(chain, np.delete(roots, cluster), 20.0)
    with pytest.raises(TrackvibError, match="could not be certified"):
        certify_roots(chain, np.insert(roots, cluster, roots[cluster]), 20.0)
    with pytest.raises(TrackvibError, match="could not be certified"):
        certify_roots(chain, roots[:-1], 20.0)
