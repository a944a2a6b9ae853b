"""Exact discretisation of the modal equations (paper eq 29): closed form vs matrix exponential,
steady state vs frequency response, linearity and superposition."""
import numpy as np
import pytest

from continuum import forcing, timeresponse
from continuum.shared import params


@pytest.fixture(scope="module")
def model():
    # static correction without the acceleration term: the time stepper needs q only
    return forcing.model_for(params.load_circuit(), modes=8, damping=0.05, residual_inertia=False)


def test_closed_form_discretisation_matches_matrix_exponential():
    # the closed-form FOH hold integrals equal those read off expm of the augmented matrix;
    # tolerance 1e-8: the closed form loses ~eps/(w h)^3 to cancellation at w h = 3e-3
    w = 2 * np.pi * np.array([0.5, 3.7, 12.0, 90.0])
    for zeta in (0.0, 0.05, 0.7):
        a = timeresponse.discretise_modes(w, zeta, 1e-3)
        b = timeresponse.discretise_modes_expm(w, zeta, 1e-3)
        for key in ("a", "b_displacement", "b_velocity"):
            x, y = getattr(a, key), getattr(b, key)
            np.testing.assert_allclose(x, y, rtol=1e-8, atol=1e-8 * np.abs(y).max())


def test_discretisation_is_exact_for_piecewise_linear_input():
    # ramp input u = t into x'' + 2 z w x' + w^2 x = u from rest: closed-form solution
    w, z, h = 2 * np.pi * 3.0, 0.05, 0.01
    t = np.arange(0, 2, h)
    d = timeresponse.discretise_modes([w], z, h)
    from scipy.signal import lfilter
    x = lfilter(d.b_displacement[0], d.a[0], t)
    wd = w * np.sqrt(1 - z * z)
    exact = (t - 2 * z / w + np.exp(-z * w * t) * (2 * z / w * np.cos(wd * t)
             + (2 * z * z - 1) / wd * np.sin(wd * t))) / w**2
    np.testing.assert_allclose(x, exact, atol=1e-12 * np.abs(exact).max())


@pytest.mark.parametrize("b, f_hz", [(0, 3.7), (1, 5.5), (3, 8.0), (4, 11.0)])
def test_steady_state_equals_frequency_response(model, b, f_hz):
    # pure harmonic boundary input, started from rest: after 30 s (decay e^{-zeta w1 t} < 1e-15)
    # the response is the steady state H(f) Q. The first-order hold of the sampled sine differs
    # from the sine by ~(w h)^2 / 12 = 1.4e-4 at 11 Hz, 1 kHz: tolerance 1e-3 of the peak output
    h = 1e-3
    t = np.arange(0, 32, h)
    q = np.zeros((6, len(t)))
    q[b] = 0.01 * np.sin(2 * np.pi * f_hz * t)
    r = timeresponse.simulate(model, h, q)
    phasor = np.zeros(6, complex)
    phasor[b] = 0.01 * np.exp(-0.5j * np.pi)
    y = np.real(model.harmonic_amplitudes(f_hz, phasor)[0][:, None] * np.exp(2j * np.pi * f_hz * t))
    tail = t > 30
    scale = np.abs(y[:, tail]).max(axis=1, keepdims=True)
    err = np.abs(r.outputs[:, tail] - y[:, tail]) / scale
    assert err.max() < 1e-3


def test_linearity_and_superposition(model):
    rng = np.random.default_rng(3)
    h = 2e-3
    t = np.arange(0, 5, h)
    q1 = np.cumsum(rng.normal(size=(6, len(t))), axis=1) * 1e-4
    q2 = np.sin(np.outer(np.arange(1, 7), t)) * 1e-3
    r1 = timeresponse.simulate(model, h, q1).outputs
    r2 = timeresponse.simulate(model, h, q2).outputs
    r12 = timeresponse.simulate(model, h, 2.0 * q1 - 3.0 * q2).outputs
    np.testing.assert_allclose(r12, 2.0 * r1 - 3.0 * r2, atol=1e-10 * np.abs(r12).max())


def test_constant_input_is_static_from_the_start(model):
    # starts at rest in the static configuration of the first sample: a constant q gives the
    # static (massless) response at every step
    h = 1e-3
    q = np.tile(np.array([0.01, 0.002, 0.0, 0.001, -0.005, 0.003])[:, None], (1, 500))
    r = timeresponse.simulate(model, h, q)
    expected = model.static_output @ q[:, 0]
    np.testing.assert_allclose(r.outputs, np.tile(expected[:, None], (1, 500)), atol=1e-9 * np.abs(expected).max())
    np.testing.assert_allclose(r.modal_coordinates, 0, atol=1e-12)


def test_bad_inputs_raise():
    from continuum.shared.errors import TrackvibError
    m = forcing.ModalForcedModel(np.array([10.0]), 0.05, np.ones((1, 6)), np.zeros((1, 6)), np.zeros((10, 6)),
                                 np.zeros((10, 1)), True)
    with pytest.raises(TrackvibError, match="inputs"):
        timeresponse.simulate(m, 1e-3, np.zeros((5, 10)))
    with pytest.raises(TrackvibError, match="time step"):
        timeresponse.simulate(m, 0.0, np.zeros((6, 10)))


def test_acceleration_term_steady_state_and_robust_derivative():
    # full model (static correction + second mode-acceleration term R q''): steady state equals
    # the FRF with the term, both with the exact q'' and with the Savitzky-Golay q''
    m = forcing.model_for(params.load_circuit(), modes=8, damping=0.05)
    assert m.has_acceleration_term
    h, f_hz = 1e-3, 9.0
    t = np.arange(0, 32, h)
    q = np.zeros((6, len(t)))
    q[0] = 0.01 * np.cos(2 * np.pi * f_hz * t)
    acc = -(2 * np.pi * f_hz) ** 2 * q
    phasor = np.zeros(6, complex)
    phasor[0] = 0.01
    y = np.real(m.harmonic_amplitudes(f_hz, phasor)[0][:, None] * np.exp(2j * np.pi * f_hz * t))
    tail = t > 30
    scale = np.abs(y[:, tail]).max(axis=1, keepdims=True)
    for a in (acc, None):
        r = timeresponse.simulate(m, h, q, accelerations_m_s2=a)
        assert (np.abs(r.outputs[:, tail] - y[:, tail]) / scale).max() < 1e-3
    # the derivative itself: cubic fit over 11 ms of a 9 Hz sine, error ~ (w T)^2 / 10 ~ 4e-3
    d2 = timeresponse.second_derivative(q[0], h)
    assert np.abs(d2[100:-100] - acc[0, 100:-100]).max() < 1e-2 * np.abs(acc[0]).max()


def test_roadarm_response_harmonic_alpha_and_polygonal_superposition():
    # a smooth synthetic roadarm history (issue 3: the vehicle model is its own issue):
    # alpha_1 = A sin(w t) ramped in, alpha_5 = 0; after the ramp and 30 s of decay the response
    # is H(f) G [A, 0] plus the polygonal steady state Re(H(Omega) Q e^{i Omega t}) -- checked
    # against the frequency-domain model to 1e-3 of the peak (FOH error ~ (w h)^2 / 12).
    circuit = params.load_circuit()
    model = forcing.model_for(circuit, 8)
    h, f_hz, amp = 1e-3, 4.2, 0.02
    t = np.arange(0, 34, h)
    ramp = np.minimum(t / 2.0, 1.0)
    alpha = amp * ramp * np.sin(2 * np.pi * f_hz * t)
    speed = 2.0
    r = forcing.roadarm_time_response(circuit, t, alpha, np.zeros_like(t), speed_m_s=speed, model=model)
    g = forcing.roadarm_matrix_from_geometry()
    sites = forcing.polygonal_sites_from_geometry()
    y_alpha = model.harmonic_amplitudes(f_hz, g @ np.array([amp * np.exp(-0.5j * np.pi), 0.0]))[0]
    omega = forcing.polygonal_frequency_rad_s(speed, sites.pitch_length_m)
    y_poly = model.harmonic_amplitudes(omega / (2 * np.pi), forcing.polygonal_phasors(sites))[0]
    expected = np.real(y_alpha[:, None] * np.exp(2j * np.pi * f_hz * t) + y_poly[:, None] * np.exp(1j * omega * t))
    got = np.vstack([r.midspan_transverse_m, r.dynamic_tension_n])
    tail = t > 32
    scale = np.abs(expected[:, tail]).max(axis=1, keepdims=True)
    assert (np.abs(got[:, tail] - expected[:, tail]) / scale).max() < 1e-3
    assert r.polygonal_frequency_hz == pytest.approx(speed / sites.pitch_length_m)
    # without a speed: roadarm motion only; polygonal part = difference, exactly periodic
    r0 = forcing.roadarm_time_response(circuit, t, alpha, np.zeros_like(t), model=model)
    diff = got - np.vstack([r0.midspan_transverse_m, r0.dynamic_tension_n])
    np.testing.assert_allclose(diff, np.real(y_poly[:, None] * np.exp(1j * omega * t)),
                               atol=1e-9 * np.abs(y_poly).max())


def test_roadarm_response_rejects_bad_histories():
    from continuum.shared.errors import TrackvibError
    circuit = params.load_circuit()
    t = np.array([0.0, 0.001, 0.003, 0.004])
    with pytest.raises(TrackvibError, match="time_s"):
        forcing.roadarm_time_response(circuit, t, np.zeros(4), np.zeros(4))
    t = np.arange(4) * 1e-3
    with pytest.raises(TrackvibError, match="roadarm angles"):
        forcing.roadarm_time_response(circuit, t, np.zeros(3), np.zeros(4))
    with pytest.raises(TrackvibError, match="speed"):
        forcing.roadarm_time_response(circuit, np.arange(40) * 1e-3, np.zeros(40), np.zeros(40), speed_m_s=-1.0)


def test_block_size_does_not_change_the_result(model, monkeypatch):
    # the steady harmonic is built per block by angle addition (no per-sample trigonometry): any
    # block size gives Re(Y e^{i Omega t}) up to round-off, added to the response without it
    rng = np.random.default_rng(5)
    h = 1e-3
    q = np.cumsum(rng.normal(size=(6, 10007)), axis=1) * 1e-5
    amp = rng.normal(size=10) + 1j * rng.normal(size=10)
    omega = 2 * np.pi * 24.97
    monkeypatch.setattr(timeresponse, "_BLOCK", 10**7)
    one = timeresponse.simulate(model, h, q, steady_harmonic=(amp, omega)).outputs
    monkeypatch.setattr(timeresponse, "_BLOCK", 1000)
    many = timeresponse.simulate(model, h, q, steady_harmonic=(amp, omega)).outputs
    np.testing.assert_allclose(many, one, rtol=0, atol=1e-12 * np.abs(one).max())
    plain = timeresponse.simulate(model, h, q).outputs
    t = np.arange(q.shape[1]) * h
    exact = plain + np.real(amp[:, None] * np.exp(1j * omega * t)[None, :])
    np.testing.assert_allclose(many, exact, rtol=0, atol=1e-12 * np.abs(exact).max())


def test_per_mode_damping_matches_the_coupled_stepping_and_keeps_the_scalar_default():
    """One zeta per mode (issue 16: the bump course with the multibody's zeta(omega)): the biquad
    stepping equals the independent complex-mode stepping of :func:`simulate_coupled` (zero
    coupling) with the same damping; an array of equal ratios is bit-identical to the scalar."""
    from continuum import forcing, modal
    from continuum.modalcoupling import CoupledForcedModel, ModalCoupling, simulate_coupled
    from continuum.shared import params as pm
    c = pm.load_circuit()
    m = forcing.model_for(c, 6, 0.05)
    t = np.arange(0.0, 3.0, 1e-3)
    q = np.vstack([0.02 * np.sin(2 * np.pi * 3.1 * t) * (t > 0.2), 0.01 * np.sin(2 * np.pi * 7.3 * t)])
    g = forcing.roadarm_matrix_from_geometry()
    from continuum.shared.errors import TrackvibError
    from continuum.timeresponse import simulate
    same = simulate(modal.with_mode_damping(m, np.full(6, 0.05)), 1e-3, q, input_matrix=g)
    ref = simulate(m, 1e-3, q, input_matrix=g)
    assert np.array_equal(same.outputs, ref.outputs)
    zeta = np.array([0.05, 0.027, 0.026, 0.019, 0.011, 0.02])
    mz = modal.with_mode_damping(m, zeta)
    a = simulate(mz, 1e-3, q, input_matrix=g)
    zero = np.zeros((6, 6))
    b = simulate_coupled(CoupledForcedModel(mz, ModalCoupling(zero, zero, np.zeros((6, 6)), np.zeros((6, 6)))),
                         1e-3, q, input_matrix=g)
    scale = np.abs(b.outputs).max(axis=1, keepdims=True)
    assert np.abs(a.outputs - b.outputs).max() / scale.max() < 1e-8
    assert not np.allclose(a.outputs, ref.outputs, rtol=1e-3)   # the damping did change something
    with pytest.raises(TrackvibError):
        modal.with_mode_damping(m, np.full(5, 0.05))
    with pytest.raises(TrackvibError):
        modal.with_mode_damping(m, np.full(6, 1.5))
