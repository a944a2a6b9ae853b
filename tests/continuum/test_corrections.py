"""Issue 16's corrections of the continuum: closed-form and limiting-case checks, each with its tolerance."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from continuum import forcing
from continuum.corrections import (CORRECTIONS, IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD, RealisedCircuit,
                                   corrected_model, corrected_parameters, parse_corrections,
                                   with_wheel_inertias, wrapped_track_inertias)
from continuum.direct import direct_frequency_response
from continuum.inputs import roller_kink_amplitude, roller_sites_from_geometry
from continuum.modal import model_for
from continuum.modalcoupling import (CoupledForcedModel, ModalCoupling, bending_matrix, legendre_derivative_matrices,
                                     simulate_coupled, transport_matrices)
from continuum.modes import circuit_modes
from continuum.shared.errors import TrackvibError
from continuum.shared.geometry import load_geometry
from continuum.shared.params import load_circuit
from continuum.timeresponse import simulate

P = load_circuit()
F = np.linspace(0.5, 14.0, 271)


# ----------------------------------------------------------------------------- names
def test_parse_names_and_error():
    assert parse_corrections(None) == frozenset()
    assert parse_corrections("") == frozenset()
    assert parse_corrections("none") == frozenset()
    assert parse_corrections("bending, transport") == {"bending", "transport"}
    assert parse_corrections(["wrap-inertia"]) == {"wrap-inertia"}
    with pytest.raises(TrackvibError) as e:
        parse_corrections("bending,sag")
    msg = str(e.value)
    assert "--corrections" in msg and "'sag'" in msg and "\n" not in msg
    for name in CORRECTIONS:
        assert name in msg


def test_no_correction_is_the_paper_model():
    """corrections=None/'' takes the unchanged code path: bit-identical."""
    a = forcing.harmonic_response(P, F)
    b = forcing.harmonic_response(P, F, corrections="")
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)
    assert np.array_equal(a.dynamic_tension_n, b.dynamic_tension_n)


# ----------------------------------------------------------------------------- wrap inertia
def test_wrap_inertia_hand_formula():
    """rho r^3 theta per upper wheel, to 1e-12 relative (idler: 133 * 0.32^3 * wrap)."""
    g = load_geometry()
    added = wrapped_track_inertias(P, g)
    for w, a in zip(P.wheels, added):
        theta = g.wrap_angles_rad[g.wheel_names.index(w.name)]
        assert a == pytest.approx(133.0 * w.radius_m ** 3 * theta, rel=1e-12)
    assert added[0] == pytest.approx(133.0 * 0.32 ** 3 * g.wrap_angles_rad[1], rel=1e-12)
    q = corrected_parameters(P, "wrap-inertia", g)
    for w0, w1, a in zip(P.wheels, q.wheels, added):
        assert w1.inertia_kg_m2 == pytest.approx(w0.inertia_kg_m2 + a, rel=1e-14)


def test_infinite_wheel_inertia_is_a_held_wheel():
    """I_sprocket = 1e7 kg m^2 against the held (driven) sprocket: every elastic mode below 20 Hz
    within 1e-6 relative (the huge wheel adds one rigid-like mode below 0.1 Hz)."""
    held = circuit_modes(P, 20.0, held_wheels=(4,))
    big = circuit_modes(with_wheel_inertias(P, (0, 0, 0, 1e7)), 20.0, certify=False)
    f_big = big.frequencies_hz[big.frequencies_hz > 1.0]
    np.testing.assert_allclose(f_big, held.frequencies_hz, rtol=1e-6)
    assert np.abs(held.wheel_rotations_rad[3]).max() < 1e-10
    held_d = circuit_modes(P, 20.0, "dynamic", held_wheels=(4,))
    big_d = circuit_modes(with_wheel_inertias(P, (0, 0, 0, 1e7)), 20.0, "dynamic", certify=False)
    # the longitudinal mode near 19.4 Hz converges as 1/I: 1.2e-6 at 1e7 kg m^2
    np.testing.assert_allclose(big_d.frequencies_hz[big_d.frequencies_hz > 1.0], held_d.frequencies_hz, rtol=5e-6)


# ----------------------------------------------------------------------------- dynamic stretching
def test_dynamic_modal_against_direct():
    """Dynamic stretching: the 40-mode modal model (undamped) against the direct BVP solve, away from
    resonances: mid-span V of every span within 1 % of the span's largest value; dynamic tensions
    within 12 % (measured 1-11 %: the dynamic model has no static-residual term for the unretained
    longitudinal modes, which are not quasi-static in the band; the quasi-static model with its
    mode-acceleration terms reaches 3e-4 here)."""
    f = np.array([1.0, 2.5, 4.5, 6.3, 9.0, 12.5])
    model = model_for(P, 40, damping=0.0, stretching="dynamic")
    h_modal = model.frequency_response(f)
    h_direct = direct_frequency_response(P, f, 0.0, stretching="dynamic")
    for b in (0, 1):     # front roadwheel longitudinal and transverse
        err = np.abs(h_modal[:, :, b] - h_direct[:, :, b]).max(axis=0) / np.abs(h_direct[:, :, b]).max(axis=0)
        assert err[:5].max() < 0.01, err
        assert err[5:].max() < 0.12, err


def test_dynamic_tends_to_quasi_static_for_stiff_taut_track():
    """EA x 1e6 with the sag made small (g = 0.1 m/s^2): dynamic and quasi-static solves agree to 1e-5
    (nominal: > 10 %).  With the real sag the gap stops at ~1-2 % whatever EA: U = K int V keeps a
    longitudinal inertia that the quasi-static model drops for any EA."""
    f = np.array([1.0, 2.5, 4.5, 6.3, 9.0, 12.5])

    def gap(params):
        a = direct_frequency_response(params, f, 0.0, stretching="dynamic")
        b = direct_frequency_response(params, f, 0.0)
        return max((np.abs(a[:, :, k] - b[:, :, k]).max(axis=0) / np.abs(b[:, :, k]).max(axis=0)).max()
                   for k in (0, 1))
    stiff = dataclasses.replace(P, track=dataclasses.replace(P.track, ea_n=P.track.ea_n * 1e6, gravity_m_s2=0.1))
    sagged = dataclasses.replace(P, track=dataclasses.replace(P.track, ea_n=P.track.ea_n * 1e6))
    assert gap(P) > 0.1
    assert gap(stiff) < 1e-5
    assert 0.005 < gap(sagged) < 0.03


# ----------------------------------------------------------------------------- transport
def _string_modes(n_modes, length, rho, nq=64):
    x, w = np.polynomial.legendre.leggauss(nq)
    s = (x + 1) * length / 2
    w = w * length / 2
    k = np.arange(1, n_modes + 1)[:, None] * math.pi / length
    norm = math.sqrt(2.0 / (rho * length))
    return (norm * np.sin(k * s))[:, None], (norm * k * np.cos(k * s))[:, None], \
        (-norm * k * k * np.sin(k * s))[:, None], w[None], k[:, 0]


def _quadratic_eig(k, g):
    n = k.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-k, -g]])
    lam = np.linalg.eigvals(a)
    return np.sort(lam.imag[lam.imag > 0])


def test_moving_string_closed_form():
    """Taut string moving at V = 0.3 c: the Galerkin frequencies on stationary modes tend to
    n pi c / L (1 - V^2/c^2); first 3 modes within 1e-4 with 40 modes (error falls with modes)."""
    length, rho, p0 = 2.95, 133.0, 62364.0
    c = math.sqrt(p0 / rho)
    v = 0.3 * c
    errs = []
    for n in (10, 20, 40):
        psi, dpsi, _, w, k = _string_modes(n, length, rho, nq=200)
        gyro, cent = transport_matrices(rho, v, psi, dpsi, w)
        kk = np.diag(p0 * k * k / rho) + cent
        om = _quadratic_eig(kk, gyro)[:3]
        exact = np.arange(1, 4) * math.pi * c / length * (1 - v * v / c / c)
        errs.append(np.abs(om / exact - 1).max())
    assert errs[-1] < 1e-4
    assert errs[0] > errs[-1]


def test_transport_at_zero_speed_is_uncorrected():
    cm = corrected_model(P, "transport", 8, track_speed_m_s=0.0)
    assert not isinstance(cm.model, CoupledForcedModel)
    a = forcing.harmonic_response(P, F, corrections="transport", track_speed_m_s=0.0)
    b = forcing.harmonic_response(P, F)
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)


def test_transport_at_11_mph():
    """At 4.92 m/s (V/c = 0.227) the first 8 circuit frequencies drop by (V/c)^2 = 5.16 % each,
    within 0.3 percentage points (moving-string factor; 16-mode projection basis)."""
    cm = corrected_model(P, "transport", 8, track_speed_m_s=4.92)
    assert cm.model.mode_count == 16
    f0 = cm.model.base.frequencies_rad_s[:8] / (2 * math.pi)
    f1 = cm.model.natural_frequencies_hz()[:8]
    drop = 1 - f1 / f0
    c = math.sqrt(P.static_tension_n / P.track.density_kg_per_m)
    np.testing.assert_allclose(drop, (4.92 / c) ** 2, atol=0.003)


def test_coupled_simulation_matches_uncoupled_stepper():
    """Zero coupling through the coupled time stepper equals continuum.timeresponse.simulate (1e-9 rel)."""
    model = model_for(P, 6)
    n, m = model.mode_count, len(model.input_names)
    zero = CoupledForcedModel(model, ModalCoupling(np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, m)),
                                                   np.zeros((n, m))))
    h = 1e-3
    t = np.arange(3000) * h
    q = np.zeros((m, t.size))
    q[0] = 0.01 * np.sin(2 * np.pi * 3.1 * t) * (t > 0.2)
    q[2] = 0.005 * np.sin(2 * np.pi * 7.3 * t) ** 2
    a = simulate(model, h, q).outputs
    b = simulate_coupled(zero, h, q).outputs
    assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max()


def test_coupled_simulation_steady_state_matches_frequency_response():
    """Transport + bending: a long harmonic run settles to the coupled FRF amplitude (1e-3 rel)."""
    cm = corrected_model(P, "transport,bending", 6, track_speed_m_s=4.92)
    model = cm.model
    h, f = 1e-3, 4.0
    t = np.arange(int(20 / h)) * h
    q = np.zeros((len(model.input_names), t.size))
    q[1] = 0.01 * np.sin(2 * np.pi * f * t)
    y = simulate_coupled(model, h, q).outputs
    hf = model.frequency_response(f)[0][:, 1] * 0.01
    expect = (hf[:, None] * np.exp(1j * 2 * np.pi * f * t)[None]).imag
    tail = t > 15
    assert np.abs(y[:5, tail] - expect[:5, tail]).max() < 1e-3 * np.abs(expect[:5, tail]).max()


# ----------------------------------------------------------------------------- bending
def test_derivative_matrices():
    d1, d2 = legendre_derivative_matrices(48, 2.0)
    x, _ = np.polynomial.legendre.leggauss(48)
    s = x + 1
    np.testing.assert_allclose(d1 @ np.sin(3 * s), 3 * np.cos(3 * s), atol=1e-9)
    np.testing.assert_allclose(d2 @ np.sin(3 * s), -9 * np.sin(3 * s), atol=1e-7)


def test_pinned_beam_string_closed_form():
    """Pinned taut beam-string: f_n = (n/2L) sqrt((P + EI (n pi/L)^2)/rho) to 1e-10 (string modes exact)."""
    length, rho, p0 = 2.95, 133.0, 62364.0
    ei = IDENTIFIED_BENDING_STIFFNESS_NM_PER_RAD * 0.197
    psi, _, ddpsi, w, k = _string_modes(6, length, rho, nq=80)
    kk = np.diag(p0 * k * k / rho) + bending_matrix(ei, ddpsi, w)
    f = np.sqrt(np.sort(np.linalg.eigvalsh(kk))) / (2 * math.pi)
    n = np.arange(1, 7)
    exact = n / (2 * length) * np.sqrt((p0 + ei * (n * math.pi / length) ** 2) / rho)
    np.testing.assert_allclose(f, exact, rtol=1e-10)


def test_bending_zero_stiffness_is_uncorrected():
    a = forcing.harmonic_response(P, F, corrections="bending", bending_stiffness_nm_per_rad=0.0)
    b = forcing.harmonic_response(P, F)
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)


def test_bending_raises_frequencies():
    cm = corrected_model(P, "bending", 8)
    f0 = cm.model.base.frequencies_rad_s / (2 * math.pi)
    f1 = cm.model.natural_frequencies_hz()
    assert np.all(f1 >= f0 * (1 - 1e-12))


# ----------------------------------------------------------------------------- roller sites
def test_roller_amplitude_by_hand():
    """(L/4) tan(kappa/2): 3.85 deg over 0.197 m pitch -> 1.654 mm (3.31 mm peak to peak)."""
    a = roller_kink_amplitude(math.radians(3.85), 0.197)
    assert a == pytest.approx(0.197 / 4 * math.tan(math.radians(3.85) / 2), rel=1e-14)
    assert 2 * a == pytest.approx(3.31e-3, abs=0.01e-3)
    assert roller_kink_amplitude(0.0, 0.197) == 0.0


def test_static_roller_kink_by_hand():
    """kappa = wrap + (K_a L_a + K_b L_b)/2, K = rho g cos(theta)/P0 (1e-12 rel); 4.62 / 4.95 deg here."""
    from continuum.inputs import static_roller_kinks
    g = load_geometry()
    kinks = static_roller_kinks(P, g)
    w = P.track.weight_n_per_m / P.static_tension_n
    th, L = P.span_inclinations_rad, P.span_lengths_m
    for k, (a, b), roller in zip(kinks, ((1, 2), (2, 3)), ("roller1", "roller2")):
        hand = g.wrap_angles_rad[g.wheel_names.index(roller)] + w * (math.cos(th[a]) * L[a] + math.cos(th[b]) * L[b]) / 2
        assert k == pytest.approx(hand, rel=1e-12)
    assert math.degrees(kinks[0]) == pytest.approx(4.62, abs=0.01)
    assert math.degrees(kinks[1]) == pytest.approx(4.95, abs=0.01)


def test_roller_phases_from_pitch_counts():
    """Both rollers' phase = 2 pi frac(pitch count to the roller): span 1 + idler arc + span 2
    (roller 1), + roller-1 arc + span 3 (roller 2)."""
    g = load_geometry()
    r = roller_sites_from_geometry(g)
    seg = np.asarray(g.segment_pitch_counts)
    counts = [seg[:3].sum(), seg[:5].sum()]
    for ph, n, kink in zip(r.phasors(), counts, r.kink_rad):
        assert abs(ph) == pytest.approx(roller_kink_amplitude(kink, g.pitch_length_m), rel=1e-12)
        assert np.angle(ph) % (2 * math.pi) == pytest.approx(2 * math.pi * (n % 1.0), abs=1e-9)


def test_straight_run_over_roller_adds_nothing():
    """kappa = 0 at both rollers: the polygonal response equals the uncorrected one (1e-12 rel)."""
    realised = dataclasses.replace(RealisedCircuit.from_paper(P), roller_kinks_rad=(0.0, 0.0))
    v = np.linspace(0.5, 3.0, 12)
    a = forcing.polygonal_response(P, v, corrections="roller-sites", realised=realised)
    b = forcing.polygonal_response(P, v)
    assert np.abs(a.midspan_transverse_m - b.midspan_transverse_m).max() <= \
        1e-12 * np.abs(b.midspan_transverse_m).max()
    k = forcing.polygonal_response(P, v, corrections="roller-sites")
    assert np.abs(k.midspan_transverse_m[:, 2]).max() > np.abs(b.midspan_transverse_m[:, 2]).max()


# ----------------------------------------------------------------------------- geometry, boundary
def test_realised_paper_circuit_reproduces_uncorrected():
    """geometry + boundary with the paper's own numbers: identical harmonic and roadarm responses."""
    realised = RealisedCircuit.from_paper(P)
    a = forcing.harmonic_response(P, F, corrections="geometry,boundary", realised=realised)
    b = forcing.harmonic_response(P, F)
    np.testing.assert_allclose(a.midspan_transverse_m, b.midspan_transverse_m, rtol=0, atol=1e-15)
    t = np.arange(2000) * 1e-3
    alpha = 0.05 * np.sin(2 * np.pi * 1.5 * t) ** 2
    ra = forcing.roadarm_time_response(P, t, alpha, -alpha, corrections="geometry,boundary", realised=realised)
    rb = forcing.roadarm_time_response(P, t, alpha, -alpha)
    np.testing.assert_allclose(ra.midspan_transverse_m, rb.midspan_transverse_m, rtol=0, atol=1e-15)


def test_realised_corrections_need_data():
    with pytest.raises(TrackvibError, match="realised"):
        forcing.harmonic_response(P, F, corrections="geometry")


def test_compliant_contacts_refused_in_forced_response():
    """The driven sprocket is in the forced response (tests/continuum/test_driven_sprocket.py); the
    compliant wheel contacts stay modes-only, refused with a one-line error."""
    realised = dataclasses.replace(RealisedCircuit.from_paper(P), contact_lengths_m=(0.01,) * 10)
    with pytest.raises(TrackvibError, match="circuit modes only"):
        forcing.harmonic_response(P, F, corrections="boundary", realised=realised)


# ----------------------------------------------------------------------------- measured input
def test_measured_input_with_kinematic_motion_reproduces_uncorrected():
    """Fed q = G alpha (eqs 17-18), the measured-input response equals the roadarm response (1e-10 rel)."""
    t = np.arange(3000) * 1e-3
    af = 0.05 * np.sin(2 * np.pi * 1.2 * t) ** 2
    ar = -0.03 * np.sin(2 * np.pi * 0.7 * t) ** 2
    rb = forcing.roadarm_time_response(P, t, af, ar)
    q = forcing.roadarm_matrix_from_geometry() @ np.vstack([af, ar])
    ra = forcing.measured_input_response(P, t, q)
    scale = np.abs(rb.midspan_transverse_m).max()
    assert np.abs(ra.midspan_transverse_m - rb.midspan_transverse_m).max() <= 1e-10 * scale
    assert np.abs(ra.dynamic_tension_n - rb.dynamic_tension_n).max() <= 1e-8 * np.abs(rb.dynamic_tension_n).max()


def test_measured_input_shape_error():
    with pytest.raises(TrackvibError, match="measured boundary motion"):
        forcing.measured_input_response(P, np.arange(10) * 1e-3, np.zeros((2, 10)))


def test_all_cheap_corrections_run():
    t = np.arange(2000) * 1e-3
    alpha = 0.05 * np.sin(2 * np.pi * 1.5 * t) ** 2
    r = forcing.roadarm_time_response(P, t, alpha, -alpha, speed_m_s=4.92,
                                      corrections="wrap-inertia,dynamic-stretching,roller-sites,transport,bending")
    assert np.all(np.isfinite(r.midspan_transverse_m))


def test_transport_time_stepping_truncation():
    """Transport + bending, 20 s of bump-like roadarm input: stepping the 8 lowest complex pairs of
    the 16-mode coupled model (the rest quasi-static) against stepping all 16: mid-span V within
    2 % of each span's peak (measured <= 1.3 %), tensions within 0.1 %."""
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_continuum_forced.py"
    spec = importlib.util.spec_from_file_location("bench_forced_for_test", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    t, af, ar, aaf, aar = mod.synthetic_roadarm(20.0)
    cm = corrected_model(P, "transport,bending", 8, track_speed_m_s=4.92)
    assert cm.dynamic_modes == 8 and cm.model.mode_count == 16
    g = forcing.roadarm_matrix_from_geometry()
    a, aa = np.vstack([af, ar]), np.vstack([aaf, aar])
    full = simulate_coupled(cm.model, 1e-3, a, input_matrix=g, accelerations_m_s2=aa).outputs
    cut = simulate_coupled(cm.model, 1e-3, a, input_matrix=g, accelerations_m_s2=aa, dynamic_modes=8).outputs
    err = np.abs(full - cut).max(axis=1) / np.abs(full).max(axis=1)
    assert err[:5].max() < 0.02 and err[5:].max() < 1e-3, err


def test_corrected_circuit_modes_driven_sprocket_and_identity():
    """corrected_circuit_modes: the paper's realised circuit reproduces circuit_modes exactly; a
    driven sprocket equals SpanChain held_wheels=(4,); forced-only corrections are refused."""
    from continuum.corrections import corrected_circuit_modes
    base = circuit_modes(P, 20.0)
    same = corrected_circuit_modes(P, 20.0, "geometry,boundary", RealisedCircuit.from_paper(P))
    assert np.array_equal(same.frequencies_hz, base.frequencies_hz)
    driven = dataclasses.replace(RealisedCircuit.from_paper(P), sprocket="driven")
    held = corrected_circuit_modes(P, 20.0, "boundary", driven)
    np.testing.assert_array_equal(held.frequencies_hz, circuit_modes(P, 20.0, held_wheels=(4,)).frequencies_hz)
    with pytest.raises(TrackvibError, match="forced response"):
        corrected_circuit_modes(P, 20.0, "bending")
