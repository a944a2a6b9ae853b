"""The coupled stepper's fast pieces (continuum/modalcoupling.py) against their plain forms.

* The column-blocked output product equals the plain product (1e-14 relative: BLAS kernels of
  different widths may round differently).
* The steady harmonic's phase table equals exp(i Omega t) to 1e-11 over 90 s (the rounding of
  Omega t itself, ~14 000 rad at 25 Hz, is 2e-12).
* The modal coordinates computed on first access equal those of the plain product, and a
  response whose coordinates were never asked for gives the same outputs.
"""
import numpy as np
import pytest

from continuum import forcing, modalcoupling
from continuum.corrections import corrected_model
from continuum.shared import params


def test_blocked_product_is_the_plain_product():
    rng = np.random.default_rng(1)
    a, xs = rng.normal(size=(10, 22)), rng.normal(size=(22, 10007))
    ref = a @ xs
    assert np.abs(modalcoupling._blocked_product(a, xs, 2048) - ref).max() <= 1e-14 * np.abs(ref).max()


def test_rotation_table():
    t = np.arange(90001) * 1e-3
    w = 2 * np.pi * 24.96
    assert np.abs(modalcoupling._rotation(w, 1e-3, t.size) - np.exp(1j * w * t)).max() < 1e-11


def test_deferred_modal_coordinates():
    circuit = params.load_circuit()
    cm = corrected_model(circuit, "transport,bending", 6, track_speed_m_s=4.9)
    h = 1e-3
    t = np.arange(4000) * h
    q = np.zeros((len(cm.model.input_names), t.size))
    q[0] = 0.01 * np.sin(2 * np.pi * 2.3 * t) * (t > 0.1)
    r1 = modalcoupling.simulate_coupled(cm.model, h, q, dynamic_modes=3)
    r2 = modalcoupling.simulate_coupled(cm.model, h, q, dynamic_modes=3)
    b = r1.filtered_coordinates
    assert b.shape == (cm.model.mode_count, t.size) and b is r1.filtered_coordinates   # computed once
    assert np.array_equal(r1.outputs, r2.outputs)
    d = r2.__dict__["_filtered"]
    assert np.array_equal(b, d.rows @ d.xs)
    m = r1.modal_coordinates
    assert np.allclose(m, b - r1.inertia_participation @ r1.inputs_m, rtol=0, atol=1e-15 * np.abs(b).max())
    with pytest.raises(Exception):
        r1.outputs = None                                                               # still frozen
    assert forcing.N_INPUTS == 6
