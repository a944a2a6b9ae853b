"""Reference checks of the exudyn 7-pitch test span (multibody/rig.py, the test-span rig).

References: the discrete catenary of the same links (closed form), the parabola of the same load,
exudyn's own eigen-solver, the dispersion law of a periodic chain of rigid pinned pitches, the
continuum span (Irvine closed form, continuum/span.py), the full-modal-expansion identity and
time integration of the nonlinear model.  Each tolerance is stated with its reason.
"""
import math

import numpy as np
import pytest

import exudyn as exu

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_test_span
from continuum.span import SpanElement, irvine_frequencies_hz
from multibody import chain as ch
from multibody import linear as li
from comparisons.studies import table1  # the tension sweep study of sec 3.1
from multibody import rig as ts


@pytest.fixture(scope="module")
def span():
    return ts.build_test_span()


def _transverse(modes):
    return np.array([f for f, k in zip(modes.frequencies_hz, modes.kinds) if k == "transverse"])


def periodic_chain_hz(n_pitches, tension_n, pitch_mass_kg, pitch_m, kt, n):
    """Dispersion law of N rigid pinned uniform pitches under tension (issue 4), mode n (lambda = L/n)."""
    x = math.pi * np.asarray(n) / n_pitches
    t2 = np.tan(x / 2) ** 2
    w2 = 4 * t2 / (pitch_mass_kg * pitch_m ** 2) * (tension_n * pitch_m + 4 * kt * np.sin(x / 2) ** 2) / (1 + t2 / 3)
    return np.sqrt(w2) / (2 * math.pi)


# ----------------------------------------------------------------------------- statics
def test_static_state_is_the_discrete_catenary_of_the_same_links(span):
    p = span.params
    assert span.pitches == 7
    # tension: Newton tolerance 1e-8 relative on the residual -> far below the 0.1 % check
    assert span.static_tension_n == pytest.approx(p.static_tension_n, rel=1e-7)
    ell = span.chain.pitch_length_m
    k = span.chain.bushing.radial_stiffness_n_per_m
    cat = ts.discrete_catenary(7, ell, span.chain.pitch_mass_kg * p.track.gravity_m_s2, p.static_tension_n, k, 2 * k)
    pins = span.chain.pin_positions(span.mbs)
    # the pitch-end points agree with the closed form to the Newton tolerance (1e-8 of the 66.8 kN
    # residual over k = 5e7 N/m -> ~1e-11 m); 1e-9 m leaves margin
    np.testing.assert_allclose(pins[1:-1], cat["pins"][1:-1], atol=1e-9)
    np.testing.assert_allclose(cat["support_right"], [p.span_length_m, 0.0], atol=1e-12)   # chord = L
    assert span.static_sag_m == pytest.approx(span.catenary_sag_m, rel=1e-7)
    # every bushing carries H horizontally (pin forces (-H, W (N/2 - i)))
    for pin, forces in span.chain.bushing_forces(span.mbs).items():
        for f in forces:
            assert abs(f[0]) == pytest.approx(p.static_tension_n, rel=1e-7)


def test_catenary_pins_lie_on_the_parabola_of_the_same_load():
    # loads W at the pitch centres, uniform in x to O(T/EA): the funicular polygon's vertices lie on
    # y = -w x (L - x) / (2H), w = W / p.  Deviation ~ sag * (T/EA) (non-uniform x spacing): 1e-3.
    p = load_test_span()
    h, length, n = p.static_tension_n, p.span_length_m, 8
    ell = ts.pitch_length_for_span(length, n, h, p.track.ea_n, p.track.density_kg_per_m, p.track.gravity_m_s2)
    mass = ts.pitch_mass_kg(ell, h, p.track.ea_n, p.track.density_kg_per_m)
    k = p.track.ea_n / ell
    cat = ts.discrete_catenary(n, ell, mass * p.track.gravity_m_s2, h, k, 2 * k)
    x, y = cat["pins"][:, 0], cat["pins"][:, 1]
    w = mass * p.track.gravity_m_s2 / (length / n)
    parabola = -w * x * (length - x) / (2 * h)
    sag = w * length ** 2 / (8 * h)
    assert np.max(np.abs(y - parabola)) < 1e-3 * sag
    assert ts.midspan_sag(cat["pins"]) == pytest.approx(sag, rel=1e-3)


def test_statics_from_a_straight_start_reach_the_same_equilibrium(span):
    """Load steps + stabiliser from the straight, unsagged chain: same state as from the catenary."""
    p = span.params
    track = p.track
    ell, n = span.chain.pitch_length_m, 7
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    x = np.linspace(0.0, p.span_length_m, n + 1)
    chain = ch.add_chain(mbs, np.column_stack([x, 0 * x]), track, ch.bushing_from_track(track, ell),
                         pitch_length_m=ell, pitch_mass_kg=span.chain.pitch_mass_kg)
    ch.attach_pin_to_ground(mbs, chain, 0, [0.0, 0.0])
    point = ch.add_moving_point(mbs, [p.span_length_m, 0.0])
    ch.attach_pin_to_moving_point(mbs, chain, n, point)
    mbs.Assemble()
    li.solve_statics(mbs, load_steps=10, stabilizer=1e2)
    np.testing.assert_allclose(chain.pin_positions(mbs), span.chain.pin_positions(span.mbs), atol=1e-9)


def test_wrong_static_state_and_bad_input_are_rejected(span):
    with pytest.raises(TrackvibError, match="wrong state.*tension"):
        ts._check_static_state(span, 1.01 * span.params.static_tension_n)
    with pytest.raises(TrackvibError, match="pitches"):
        ts.build_test_span(pitches=1)
    with pytest.raises(TrackvibError, match="tension"):
        ts.build_test_span(tension_n=-1.0)
    with pytest.raises(TrackvibError, match="span length"):
        ts.build_test_span(span_length_m=0.0)
    with pytest.raises(TrackvibError, match="bending stiffness"):
        ts.build_test_span(bending_stiffness_nm_per_rad=-5.0)


# ----------------------------------------------------------------------------- modes
def test_modes_classified_and_equal_to_exudyns_eigensolver(span):
    modes = ts.span_modes(span, 150.0)
    assert modes.kinds == ["transverse"] * 6 + ["longitudinal"]
    assert modes.node_counts == [0, 1, 2, 3, 4, 5, 0]
    # independent solver: exudyn's ComputeODE2Eigenvalues with the actuator coordinates removed;
    # both are dense/banded LAPACK on the same matrices: 1e-8 relative
    ref = li.exudyn_frequencies_hz(span.mbs, span.actuator.ode2_indices(span.mbs))
    np.testing.assert_allclose(modes.frequencies_hz, ref[:len(modes.frequencies_hz)], rtol=1e-8)
    # first longitudinal: the fixed-fixed rod sqrt(EA/rho)/(2L) = 92.8 Hz; a 7-cell lumped chain is
    # lower by ~ (pi/N)^2/24 ~ 0.8 % at most -> 1 %
    rod = math.sqrt(span.params.track.ea_n / span.params.track.density_kg_per_m) / (2 * span.params.span_length_m)
    assert modes.first_longitudinal_hz == pytest.approx(rod, rel=1e-2)


@pytest.mark.parametrize("kt", [0.0, 2000.0])
@pytest.mark.parametrize("n", [7, 12])
def test_dispersion_law_of_the_periodic_chain(n, kt):
    p = load_test_span()
    # 1e4 x stiffer bushings: pins nearly inextensible; residual ~ T/(k p) = 6e-7 -> 1e-5 for ALL modes
    stiff = ts.build_test_span(pitches=n, gravity_m_s2=0.0, stiffness_factor=1e4, bending_stiffness_nm_per_rad=kt)
    f = _transverse(ts.span_modes(stiff))[:n - 1]
    ref = periodic_chain_hz(n, p.static_tension_n, stiff.chain.pitch_mass_kg, p.span_length_m / n, kt,
                            np.arange(1, n))
    np.testing.assert_allclose(f, ref, rtol=1e-5)
    # real bushing stiffness: shear compliance of the pins and rigid length != period (T/EA = 0.6 %)
    real = ts.build_test_span(pitches=n, gravity_m_s2=0.0, bending_stiffness_nm_per_rad=kt)
    f = _transverse(ts.span_modes(real))[:n - 1]
    ref = periodic_chain_hz(n, p.static_tension_n, real.chain.pitch_mass_kg, p.span_length_m / n, kt,
                            np.arange(1, n))
    np.testing.assert_allclose(f, ref, rtol=5e-3)


def test_convergence_to_the_continuum_span_at_second_order():
    """k_t = 0, fixed span length: chain -> quasi-static continuum (Irvine) as the pitch shrinks."""
    p = load_test_span()
    cont, _ = irvine_frequencies_hz(SpanElement.from_track(p.track, p.static_tension_n, p.span_length_m), 40.0)
    errors = {}
    for n in (8, 16, 32, 128):
        f = _transverse(ts.span_modes(ts.build_test_span(pitches=n, bending_stiffness_nm_per_rad=0.0), 45.0))
        errors[n] = f[:len(cont)] / cont - 1
    # the chain is stiffer at short wavelength (discreteness): positive errors
    assert np.all(errors[8] > 0)
    for coarse, fine in ((8, 16), (16, 32)):
        order = np.log2(errors[coarse] / errors[fine])
        assert np.all((order > 1.8) & (order < 2.2)), order
    # plateau: with pitches of L/128 the discreteness error ((pi n / N)^2 / 12 ~ 2e-4 for mode 1)
    # meets the continuum's own approximations (quasi-static stretching, chord-measured strain,
    # shallow-sag curvature: O(1e-5 .. 1e-4)); the mode-1 error stops halving at second order
    assert np.all(np.abs(errors[128]) < 1e-3)
    assert abs(errors[32][0] / errors[128][0]) < 16 * 0.9


# ----------------------------------------------------------------------------- Fig 5
def test_full_modal_expansion_equals_the_direct_solve(span):
    # zeta = 0 and D = 0: sum over ALL modes of phi phi^T / (w_j^2 - w^2) is (K - w^2 M)^-1 exactly
    system = span.linear_system()
    undamped = li.LinearSystem(system.mass, system.stiffness, 0 * system.damping, system.free, system.prescribed,
                               system.stiffness_asymmetry)
    f = np.array([3.0, 11.0, 40.0, 75.0, 133.0])
    u = np.zeros(len(system.prescribed))
    u[0] = 1.0
    modal = li.modal_frf(undamped, li.linear_modes(undamped), f, u, 0.0)
    direct = li.direct_frf(undamped, f, u)
    np.testing.assert_allclose(modal.displacement, direct.displacement, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(modal.reaction, direct.reaction, rtol=1e-8)
    # quasi-static limit: the load cell sees the span's axial stiffness EA/L reduced by sag
    # (Irvine: EA/L / (1 + lambda^2/12)); measured 0.6 % apart at 7 pitches (discreteness of the sag
    # stiffening, O(1/N^2) of lambda^2/12 = 1.3 %): 1 %
    lam2 = SpanElement.from_track(span.params.track, span.params.static_tension_n,
                                  span.params.span_length_m).irvine_lambda_sq
    k_static = span.params.track.ea_n / span.params.span_length_m / (1 + lam2 / 12)
    r0 = li.direct_frf(undamped, [0.0], u).reaction[0, 0].real
    assert r0 == pytest.approx(k_static, rel=1e-2)


@pytest.mark.parametrize("frequency_hz", [10.0, 70.0])
def test_time_integration_confirms_the_linear_accelerance(frequency_hz):
    # 0.1 mm actuator amplitude (1 % tension change); trapezoidal rule with 200 steps/period has
    # a phase error (w h)^2/12 ~ 1e-4; nonlinearity ~ amplitude/sag-level effects: 3e-3 relative
    r = ts.time_domain_accelerance(frequency_hz, amplitude_m=1e-4)
    for key in ("transverse", "longitudinal"):
        assert abs(r[key] / r[f"linear_{key}"] - 1) < 3e-3, (key, r)


def test_accelerance_is_per_load_cell_force_and_damped(span):
    f = np.linspace(0.0, 140.0, 281)
    a = ts.accelerance(span, f, 0.05)
    assert a["transverse"][0] == 0 and np.all(np.isfinite(a["transverse"]))
    # longitudinal accelerance -> (1 / m_total-like) rises towards the longitudinal resonances;
    # the transverse response to a longitudinal input exists only through the sag (g = 0: none)
    flat = ts.build_test_span(gravity_m_s2=0.0)
    b = ts.accelerance(flat, f[1:], 0.05)
    assert np.max(np.abs(b["transverse"])) < 1e-6 * np.max(np.abs(a["transverse"]))


def test_tension_sweep_antisymmetric_mode_scales_with_sqrt_tension():
    meta = load_test_span()
    rows = table1.tension_sweep([44545.0, 89091.0], fmax_hz=20.0)
    f_lo, f_hi = rows[0]["frequencies_hz"][1], rows[1]["frequencies_hz"][1]   # mode 2, antisymmetric
    # taut-string scaling f ~ sqrt(T); the chain's discreteness factor is tension-independent and
    # the pitch mass changes by T/EA (0.4 %): 1e-2
    assert f_hi / f_lo == pytest.approx(math.sqrt(89091.0 / 44545.0), rel=1e-2)
    assert all(abs(r["static_tension_n"] - r["tension_n"]) < 1e-6 * r["tension_n"] for r in rows)
    assert meta.pitches == 7


def test_tension_sweep_against_the_continuum_discreteness_factor_is_tension_independent():
    # both models in the sweep (paper sec 3.1 range): the chain/continuum ratio of each mode is the
    # discreteness factor of the periodic chain, a function of x = pi n / N only; sag (which varies
    # with T) changes it by < 1e-3 (measured 4e-4).  Mode 2 (antisymmetric, no sag effect) equals the
    # dispersion-law factor sqrt(4 tan^2(x/2) / (x^2 (1 + tan^2(x/2)/3))) to 1e-3 (T/EA, sag).
    modes = pytest.importorskip("continuum.modes")
    rows = table1.tension_sweep([44545.0, 66818.0, 89091.0], fmax_hz=40.0,
                            continuum_modes=lambda sp, f: modes.test_span_modes(sp, f, "quasi-static").frequencies_hz)
    ratios = np.array([np.array(r["frequencies_hz"][:4]) / np.array(r["continuum_hz"][:4]) for r in rows])
    assert np.all(np.ptp(ratios, axis=0) < 1e-3), ratios
    x = 2 * math.pi / 7
    t2 = math.tan(x / 2) ** 2
    assert ratios[:, 1] == pytest.approx(math.sqrt(4 * t2 / (x * x * (1 + t2 / 3))), rel=1e-3)
