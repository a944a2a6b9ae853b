"""Reduced-order model export: the state-space realisation reproduces the modal FRF."""
import numpy as np
import pytest

from continuum import forcing, statespace
from continuum.shared import params


@pytest.fixture(scope="module")
def model():
    return forcing.model_for(params.load_circuit(), modes=8, damping=0.05)


def test_state_space_reproduces_the_frf(model):
    # C (iwI - A)^-1 B + D equals the modal FRF (without R q'', which a proper system with
    # displacement inputs cannot carry; it is exported separately) to round-off
    f = np.linspace(0.0, 20.0, 201)
    h_ss = statespace.frequency_response_from_matrices(*statespace.state_space_matrices(model), f)
    h = model.frequency_response(f, acceleration_term=False)
    err = np.abs(h_ss - h).max(axis=0) / np.abs(h).max(axis=0)      # per output/input pair
    assert err.max() < 1e-10


def test_scipy_state_space_and_npz_round_trip(model, tmp_path):
    sys = statespace.to_state_space(model)
    assert sys.A.shape == (16, 16) and sys.B.shape == (16, 6) and sys.C.shape == (10, 16)
    assert sys.input_names == forcing.INPUTS and len(sys.output_names) == 10
    # the poles are the damped modal poles -zeta w +- i w sqrt(1 - zeta^2)
    poles = np.sort_complex(np.linalg.eigvals(sys.A))
    w = model.frequencies_rad_s
    expected = np.sort_complex(np.concatenate([-0.05 * w + 1j * w * np.sqrt(1 - 0.0025),
                                               -0.05 * w - 1j * w * np.sqrt(1 - 0.0025)]))
    np.testing.assert_allclose(poles, expected, rtol=1e-10)
    path = tmp_path / "rom.npz"
    statespace.save_npz(model, path)
    back = statespace.load_npz(path)
    np.testing.assert_array_equal(back.A, sys.A)
    np.testing.assert_array_equal(back.D, sys.D)
    assert back.input_names == sys.input_names and back.output_names == sys.output_names
    with np.load(path) as z:
        np.testing.assert_allclose(z["frequencies_hz"], w / (2 * np.pi))
        np.testing.assert_array_equal(z["D_acceleration"], model.acceleration_output)


def test_time_simulation_of_the_export_matches_the_modal_stepper(model):
    # scipy's own discretisation of the exported (A, B, C, D) vs the modal lfilter stepper
    import scipy.signal
    from continuum import timeresponse
    h = 1e-3
    t = np.arange(0, 3, h)
    q = np.zeros((6, len(t)))
    q[1] = 0.01 * np.sin(2 * np.pi * 4.0 * t) * np.minimum(t, 1.0)
    a, b, c, d = statespace.state_space_matrices(model)
    disc = scipy.signal.cont2discrete((a, b, c, d), h, method="foh")
    _, y_ss, _ = scipy.signal.dlsim(disc[:4] + (h,), q.T)   # reference only (slow per-step loop)
    r = timeresponse.simulate(model, h, q, acceleration_term=False)
    np.testing.assert_allclose(r.outputs.T, y_ss, atol=1e-9 * np.abs(y_ss).max())
