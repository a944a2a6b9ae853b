"""Direct frequency-domain solve of the inhomogeneous circuit BVP (paper eqs 17-24)."""
import numpy as np
import pytest

from continuum import direct, forcing
from continuum.shared import params
from continuum.circuit import SpanChain, circuit_matrix


@pytest.fixture(scope="module")
def circuit():
    return params.load_circuit()


def test_complex_matrix_equals_circuit_matrix_at_real_frequencies(circuit):
    # the complex-frequency rows used for hysteretic damping are the circuit module's R(w): exact
    chain = SpanChain.from_circuit(circuit)
    for w in (0.7, 23.0, 75.0, 400.0):
        r = circuit_matrix(circuit, w)
        np.testing.assert_allclose(direct.complex_circuit_matrix(chain, w).real, r, rtol=0, atol=1e-12 * abs(r).max())


def test_rhs_rows_prescribe_each_boundary_value(circuit):
    # the solution for unit input j has exactly that boundary value (eqs 17-22)
    chain = SpanChain.from_circuit(circuit)
    w = 2 * np.pi * 4.3
    a = np.linalg.solve(direct.complex_circuit_matrix(chain, w), direct.right_hand_sides())
    from continuum.circuit import span_fields
    L = circuit.span_lengths_m
    u1, v1, _ = span_fields(chain, w, a.real, 1, 0.0)
    _, v1e, _ = span_fields(chain, w, a.real, 1, L[0])
    _, v4e, _ = span_fields(chain, w, a.real, 4, L[3])
    u5, v5, _ = span_fields(chain, w, a.real, 5, L[4])
    np.testing.assert_allclose(np.vstack([u1, v1, v1e, v4e, u5, v5]), np.eye(6), atol=1e-12)


def test_low_frequency_limit_is_the_static_lifting(circuit):
    # as w -> 0 the BVP solution tends to the closed-form static solution; the difference is the
    # inertial O(w^2) term: at 1e-3 Hz, (w / w1)^2 ~ 1e-7
    h = direct.direct_frequency_response(circuit, [0.0, 1e-3])
    assert np.abs(h[1] - h[0]).max() <= 1e-6 * np.abs(h[0]).max()


@pytest.mark.parametrize("eta", [0.0, 0.1])
def test_reciprocity_of_the_longitudinal_roadwheel_inputs(circuit, eta):
    # Maxwell-Betti: the boundary force at the rear roadwheel per unit front motion equals the one
    # at the front per unit rear motion. Along +S the force on the track is -T_1 at S_1 = 0 and
    # +T_5 at S_5 = L_5, so T_5 / U_1(0) = -T_1 / U_5(L_5) at every frequency (with or without
    # hysteretic damping); the direct solve does not use symmetry, so this is a real check.
    f = np.linspace(0.3, 20, 41)
    h = direct.direct_frequency_response(circuit, f, eta)
    np.testing.assert_allclose(h[:, 9, 0], -h[:, 5, 4], rtol=1e-9)


def test_test_span_accelerance_closed_form_static_and_resonance():
    ts = params.load_test_span()
    # low frequency: quasi-static stretch, V(S) = C F (cos aS + tan(aL/2) sin aS - 1) -> parabola
    # eps EA K S (L - S) / (2 P0); accelerance -> -w^2 V / (EA F)
    f = 0.05
    tr, lo = direct.test_span_accelerance(ts, [f])
    k = ts.track.weight_n_per_m / ts.static_tension_n
    s = 2 * ts.pitch_length_m
    v_per_strain = ts.track.ea_n * k * s * (ts.span_length_m - s) / (2 * ts.static_tension_n)
    w = 2 * np.pi * f
    assert tr[0].real == pytest.approx(-w**2 * v_per_strain / ts.track.ea_n, rel=1e-5)
    # per load-cell FORCE the response peaks where the dynamic tension vanishes with V != 0: a
    # transverse shape with eps = 0 and V(0) = V(L) = 0, i.e. the taut-string frequency
    # sqrt(P0/rho)/(2L) -- not the (sag-raised) Irvine frequency of the displacement-driven span
    from continuum.span import SpanElement, irvine_frequencies_hz, taut_string_frequencies_hz
    sp = SpanElement.from_track(ts.track, ts.static_tension_n, ts.span_length_m)
    grid = np.linspace(2, 12, 4001)
    mag = np.abs(direct.test_span_accelerance(ts, grid, 0.01)[0])
    # grid step 2.5 mHz; the 1 % loss factor shifts the peak by far less than that
    assert grid[np.argmax(mag)] == pytest.approx(taut_string_frequencies_hz(sp, 1)[0], abs=0.005)
    freqs, symmetric = irvine_frequencies_hz(sp, 12.0)
    assert freqs[symmetric][0] - grid[np.argmax(mag)] > 0.02  # and the two are distinguishable


def test_modal_expansion_converges_to_the_direct_solve(circuit):
    # Same damping in both (hysteretic, eta = 2 zeta = 0.1). Error = max over 0.5-14 Hz of
    # |H_modal - H_direct| / max |H_direct|, per output/input pair, worst pair reported.
    # With the static correction and the second mode-acceleration term the error falls with N
    # (the unretained modes act quasi-statically) -- measured: N=8: V 6e-2, T 2e-2 (mode 9 at
    # 14.7 Hz is just outside the band); N=30: V 9e-5, T 4e-4; N=60: V 5e-6, T 4e-4 (floor: the
    # wheel/stretch modes near 400 Hz beyond the 4th-order term).  Without the correction (the
    # paper's App. A form) the tensions stay wrong by several times whatever N.
    f = np.linspace(0.5, 14.0, 28)
    h = direct.direct_frequency_response(circuit, f, 0.1)

    def worst(model):
        e = np.abs(model.frequency_response(f, "hysteretic") - h).max(axis=0) / np.abs(h).max(axis=0)
        return e[:5].max(), e[5:].max()

    basis = forcing.circuit_basis(circuit, 60)
    err = {n: worst(forcing.build_forced_model(basis.truncate(n), circuit, 0.05)) for n in (8, 30, 60)}
    assert err[30][0] < err[8][0] / 100 and err[60][0] < err[30][0]
    assert err[60][0] < 1e-4                   # mid-span displacements
    assert err[30][1] < 1e-3 and err[60][1] < 1e-3   # dynamic tensions
    uncorrected = worst(forcing.build_forced_model(basis, circuit, 0.05, static_correction=False))
    assert uncorrected[1] > 1.0                # the App. A tension trap of paper-notes
    assert uncorrected[0] < 1e-2               # ... while its displacements do converge


def test_modal_model_is_reciprocal(circuit):
    # the same Maxwell-Betti identity for the N-mode model (any N, with the corrections)
    f = np.linspace(0.3, 14, 30)
    for n in (3, 8):
        h = forcing.model_for(circuit, n).frequency_response(f)
        np.testing.assert_allclose(h[:, 9, 0], -h[:, 5, 4], rtol=1e-10)


def test_dynamic_stretching_modal_converges_to_direct(circuit):
    # dynamic stretching (longitudinal inertia kept): undamped direct solve through
    # circuit_matrix(..., "dynamic") vs the 20-mode expansion at frequencies between resonances.
    # Measured here: worst mid-span error 1.5e-2 of the peak with 20 modes, 0.19 with 8;
    # tensions converge slowly (0.17 at 20 modes, 0.06 at 40) -- the longitudinal run modes
    # above the band carry them, and the inertia residual term exists for quasi-static
    # stretching only.
    f = np.array([1.0, 2.5, 4.5, 6.5, 9.0, 12.5])
    h = direct.direct_frequency_response(circuit, f, 0.0, "dynamic")
    basis = forcing.circuit_basis(circuit, 20, "dynamic")
    assert basis.longitudinal_at_nodes is not None
    np.testing.assert_allclose(basis.mass_matrix(), np.eye(20), atol=1e-9)

    def worst_v(n):
        hm = forcing.build_forced_model(basis.truncate(n), circuit, 0.0).frequency_response(f)
        return (np.abs(hm - h).max(axis=0) / np.abs(h).max(axis=0))[:5].max()
    assert worst_v(20) < 0.03 and worst_v(20) < worst_v(8) / 5


def test_mode_count_convergence_table(circuit):
    f = np.linspace(0.5, 14, 28)
    ref = direct.direct_harmonic_response(circuit, f, loss_factor=0.1)
    table = forcing.mode_count_convergence(circuit, f, (1, 2, 4, 8), reference=ref)
    assert list(table.modes) == [1, 2, 4, 8]
    err3 = table["midspan_error_span3"].to_numpy()
    # the fundamental (span 3) is mode 1: span 3 is right to 6 % of its peak with 1 mode (the
    # rest is the other modes' share there); measured errors per span drop when the mode
    # localised in that span joins (span 4: mode 2, span 2: mode 4, spans 1, 5: modes 5-8)
    assert err3.max() < 0.07 and err3[-1] < 2e-3
    worst = table[[c for c in table if c.startswith("midspan_error")]].max(axis=1).to_numpy()
    assert worst[0] > 0.9 and worst[-1] < 0.01


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=12, deadline=None)
@given(tension=st.floats(2e4, 2e5), ea=st.floats(2e6, 5e7), theta1=st.floats(0.0, 1.2),
       theta5=st.floats(-1.2, 0.0), f_hz=st.floats(0.2, 25.0))
def test_property_static_limit_and_reciprocity_on_random_circuits(tension, ea, theta1, theta5, f_hz):
    # for any valid circuit: (a) the closed-form static lifting is the w -> 0 limit of the
    # BVP (difference O((w/w1)^2), ~1e-7 at 1 mHz); (b) Maxwell-Betti T_5/U_1(0) = -T_1/U_5(L_5)
    # holds at an arbitrary frequency (1e-8: R is well conditioned off resonance; the
    # hysteretic damping keeps it so at a resonance)
    import dataclasses
    base = params.load_circuit()
    incl = (theta1,) + tuple(base.span_inclinations_rad[1:4]) + (theta5,)
    c = dataclasses.replace(base, static_tension_n=tension, span_inclinations_rad=incl,
                            track=dataclasses.replace(base.track, ea_n=ea))
    h = direct.direct_frequency_response(c, [0.0, 1e-3, f_hz], 0.1)
    assert np.abs(h[1] - h[0]).max() <= 1e-5 * np.abs(h[0]).max()
    assert h[2, 9, 0] == pytest.approx(-h[2, 5, 4], rel=1e-8)
