"""Massless (spring-only) track baseline and its bandwidth (paper sec 4.2: 'less than 3 Hz')."""
import numpy as np
import pytest

from continuum import direct, forcing, massless
from continuum.shared import params


@pytest.fixture(scope="module")
def circuit():
    return params.load_circuit()


def test_massless_response_is_the_zero_frequency_limit_of_the_continuum(circuit):
    f = np.array([0.0, 2.0, 10.0])
    h0 = massless.massless_frequency_response(circuit, f)
    # frequency independent, equal to the direct BVP solve at f = 0 (closed-form statics) and
    # to the modal model's static limit
    np.testing.assert_allclose(h0[1], h0[0])
    np.testing.assert_allclose(h0[0], direct.direct_frequency_response(circuit, [0.0])[0], rtol=1e-14)
    m = forcing.model_for(circuit, modes=8)
    np.testing.assert_allclose(m.frequency_response([0.0])[0], h0[0], rtol=1e-12, atol=1e-12)


def test_first_exceedance_interpolates():
    f = np.array([0.0, 1.0, 2.0, 3.0])
    assert massless.first_exceedance_hz(f, [0.0, 0.05, 0.15, 0.5], 0.1) == pytest.approx(1.5)
    assert massless.first_exceedance_hz(f, [0.0, 0.0, 0.0, 0.0], 0.1) == float("inf")


def test_massless_bandwidth_below_the_fundamental(circuit):
    # a massless model errs by 1/(1 - (f/f1)^2) - 1 near an isolated mode: 10 % at f = 0.30 f1.
    # Its bandwidth for span 3 (the fundamental's span) must therefore lie below ~0.3 * 3.7 Hz
    # and well below 3 Hz; every span's bandwidth is below the fundamental
    f = np.linspace(0.0, 14.0, 1401)
    cont = forcing.harmonic_response(circuit, f, modes=8)
    ml = massless.massless_harmonic_response(circuit, f)
    bw = massless.massless_bandwidth(ml, cont, 0.10)
    f1 = forcing.circuit_basis(circuit, 1).frequencies_rad_s[0] / (2 * np.pi)
    assert bw.loc[bw.span == 3, "midspan_transverse_bandwidth_hz"].item() < 0.35 * f1
    assert (bw[["midspan_transverse_bandwidth_hz", "dynamic_tension_bandwidth_hz"]].to_numpy() < f1).all()
    assert (bw[["midspan_transverse_bandwidth_hz", "dynamic_tension_bandwidth_hz"]].to_numpy() > 0).all()
