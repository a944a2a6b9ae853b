"""Closed multibody circuit: statics (tension, sag, force balance), modes, refinement vs the continuum.

Tolerances and why
------------------
* Force balance of a free-span pitch / a wheel: exact identities of the static solution, checked
  to 1e-6 of P0 (Newton tolerance 1e-9 relative on ~1e8 N/m bushings).
* Tension along a span: a chain under gravity has T - rho g y = const; the spread of T must stay
  within rho g (y_max - y_min) of the span (+1 N).
* Sag: pins on the parabola -w cos(theta) s (L - s) / (2 T_mean) within 3 % of the sag (the
  tension varies along inclined spans by up to 1.5 %).
* Refinement (gravity off, so the continuum's uniform tension is exact): the error against the
  continuum circuit on the same realised geometry falls by >= 2.5x per halving of the pitch
  (second order gives 4x) and is below 0.5 % at 156 pitches for the first 8 modes.
"""
import dataclasses
import math

import numpy as np
import pytest

from continuum.shared.errors import TrackvibError
from continuum.shared.params import load_circuit, load_track
from multibody import circuit as cc
from multibody import circuit_response as cr
from multibody import linear as li


@pytest.fixture(scope="module")
def model():
    m = cc.build_circuit()
    cc.solve_static(m)
    return m


@pytest.fixture(scope="module")
def circuit_modes(model):
    return cc.modes(model, 20.0)


def _case(static_tension_n=None, gravity_m_s2=None):
    """The circuit case with P0 and/or g replaced."""
    c = load_circuit()
    if gravity_m_s2 is not None:
        c = dataclasses.replace(c, track=dataclasses.replace(c.track, gravity_m_s2=gravity_m_s2))
    return c if static_tension_n is None else dataclasses.replace(c, static_tension_n=static_tension_n)


def _forces(m, obj):
    return cc._force(m.mbs, obj)


def test_tensioner_reaches_p0_and_tension_is_uniform_within_sag_variation(model):
    st = model.static
    p0 = load_circuit().static_tension_n
    assert st.target_tension_n == pytest.approx(p0, rel=2e-5)
    assert abs(st.tensioner_offset_m) < 0.01  # the reference pre-stretch is already close
    w = load_track().weight_n_per_m
    for span in cc.SPANS:
        t, pins = st.tension_n[span], st.pin_positions_m[span]
        spread = w * (pins[:, 1].max() - pins[:, 1].min())
        assert t.max() - t.min() <= 1.01 * spread + 1.0  # pitch mass rho*l vs pin rise: 0.1 %
        # T - w y is constant along a hanging chain (discrete: within a few N)
        assert np.ptp(t - w * pins[:, 1]) < 0.01 * spread + 5.0
        assert abs(st.mean_tension_n[span - 1] - p0) < 0.03 * p0


def test_free_span_pitches_are_in_force_balance(model):
    # each free-span pitch carries only its two bushings and its weight: horizontal bushing force
    # constant along the span, vertical forces differ by one pitch weight
    for span in cc.SPANS:
        k = cc.SEGMENTS.index(f"span{span}")
        chain = model.chains[k]
        f_in, f_out = cc.span_end_forces(model, span)
        forces = [f_in] + [_forces(model, chain.bushings[j]) for j in range(1, chain.n_pitches)] + [f_out]
        f = np.array(forces)  # force on the first marker = pull towards the next pitch
        weight = chain.pitch_mass_kg * model.gravity_m_s2
        np.testing.assert_allclose(f[1:, 0], f[:-1, 0], atol=1e-6 * model.static_tension_n)
        np.testing.assert_allclose(f[1:, 1] - f[:-1, 1], weight, atol=1e-6 * model.static_tension_n)


def test_wheels_are_in_force_and_moment_balance(model):
    g = model.gravity_m_s2
    for name in cc.WHEELS:
        w = model.wheels[name]
        # free rotation: attachment forces have no moment about the axle
        moment = 0.0
        total = np.zeros(2)
        phi = float(model.mbs.systemData.GetODE2Coordinates()[model.mbs.systemData.GetObjectLTGODE2(w.body)[2]])
        rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        for conn, arm0 in w.attachments:
            arm = rot @ arm0   # the wheel has turned by phi in statics
            f = _forces(model, conn)  # force on the wheel marker
            total += f
            moment += arm[0] * f[1] - arm[1] * f[0]
        assert abs(moment) < 1e-6 * model.static_tension_n * w.radius_m
        if name.startswith("roller"):
            continue
        k = cc.SEGMENTS.index(name)
        chain = model.chains[k]
        f_in = _forces(model, model.joints[k - 1].connector)    # pull of the arc's first pitch on the span
        f_out = _forces(model, model.joints[k].connector)       # pull of the next span on the arc's last pitch
        weight = np.array([0.0, -chain.pitch_mass_kg * g * chain.n_pitches])
        np.testing.assert_allclose(total, -f_in + f_out + weight, atol=1e-6 * model.static_tension_n)
        # and the tensions on both sides of a free wheel differ only by the wrapped weight's moment
        assert abs(np.hypot(*f_in) - np.hypot(*f_out)) < chain.pitch_mass_kg * g * chain.n_pitches + 1.0


def test_static_sag_is_the_parabola(model):
    st = model.static
    w = load_track().weight_n_per_m
    for i, span in enumerate(cc.SPANS):
        pins = st.pin_positions_m[span]
        d = pins[-1] - pins[0]
        length = np.hypot(*d)
        t = d / length
        n = np.array([-t[1], t[0]]) * np.sign(t[0])
        s = (pins - pins[0]) @ t
        v = (pins - pins[0]) @ n
        parab = -w * abs(t[0]) * s * (length - s) / (2 * st.mean_tension_n[i])
        assert np.max(np.abs(v - parab)) < 0.03 * np.max(np.abs(parab))
        assert st.midspan_sag_m[i] > 0
    # span 3 (the longest): rho g L^2 / (8 P0) = 22.7 mm
    assert st.midspan_sag_m[2] == pytest.approx(0.0227, rel=0.02)


def test_same_equilibrium_from_a_perturbed_start(model):
    other = cc.build_circuit(options=cc.CircuitOptions(start_perturbation_m=0.02, seed=3))
    cc.solve_static(other)
    for span in cc.SPANS:
        np.testing.assert_allclose(other.static.pin_positions_m[span], model.static.pin_positions_m[span], atol=1e-6)
    assert other.static.tensioner_offset_m == pytest.approx(model.static.tensioner_offset_m, abs=1e-6)


def test_fundamental_in_span3_and_paper_band(circuit_modes):
    m = circuit_modes
    assert m.pitches == 78
    assert m.dominant_span[0] == 3 and m.kinds[0] == "transverse"
    assert m.frequencies_hz[0] == pytest.approx(3.7, rel=0.02)  # paper sec 4.2: 3.7 Hz
    below12 = m.frequencies_hz < 12.0
    assert below12.sum() == 8  # paper: the eighth mode near 12 Hz
    assert all(k == "transverse" for k, b in zip(m.kinds, below12) if b)
    # the upper run's longitudinal mode lies near the top of the band (quasi-static stretching omits it)
    longitudinal = [f for f, k in zip(m.frequencies_hz, m.kinds) if k == "longitudinal"]
    assert len(longitudinal) >= 1 and 12.0 < longitudinal[0] < 20.0
    fr = m.kinetic_energy_fractions
    np.testing.assert_allclose(fr.sum(axis=1), 1.0, atol=1e-12)
    df = m.to_frame()
    assert list(df.columns[:3]) == ["frequency_hz", "kind", "dominant_span"] and len(df) == len(m.frequencies_hz)


def test_modes_are_mass_orthonormal_and_sparse_matches_dense():
    mdl = cc.build_circuit(options=cc.CircuitOptions(pitches=156))
    cc.solve_static(mdl)
    system = cc.linearize(mdl)
    sparse = cc.lowest_modes(system, 20.0)      # > 400 free coordinates: shift-invert Lanczos
    dense = li.linear_modes(system, fmax_hz=20.0)
    n = int(np.sum(dense.frequencies_hz < 20.0))
    assert np.sum(sparse.frequencies_hz < 20.0) == n
    np.testing.assert_allclose(sparse.frequencies_hz[:n], dense.frequencies_hz[:n], rtol=1e-8)
    phi = sparse.shapes[system.free][:, :n]
    mff = system.block("mass", "free", "free")
    np.testing.assert_allclose(phi.T @ mff @ phi, np.eye(n), atol=1e-8)


def test_mode_shapes_match_continuum_mac(circuit_modes, model):
    from continuum.modes import circuit_modes as continuum_modes
    cm = continuum_modes(cc.equivalent_circuit_parameters(model), 20.0, stretching="dynamic")
    mb = circuit_modes

    def sampled(j, continuum):
        out = []
        for span in cc.SPANS:
            s, _, v = mb.pin_shapes[span]
            out.append(cm.fields(j, span, s)[1] if continuum else v[:, j])
        return np.concatenate(out)

    a = np.array([sampled(j, False) for j in range(8)])
    b = np.array([sampled(j, True) for j in range(min(10, cm.n_modes))])
    mac = (a @ b.T) ** 2 / np.outer(np.sum(a * a, axis=1), np.sum(b * b, axis=1))
    for j in range(8):
        if mb.kinetic_energy_fractions[j, :5].max() < 0.9:
            continue  # the span 4/5 pair near 11.1 Hz is nearly degenerate: its mixing depends on detuning
        k = int(np.argmax(mac[j]))
        assert mac[j, k] > 0.98, (j, mac[j])
        assert mb.frequencies_hz[j] == pytest.approx(cm.frequencies_hz[k], rel=0.02)


def _continuum_reference(gravity):
    from continuum.modes import circuit_modes as continuum_modes
    p = cc.equivalent_circuit_parameters(gravity_m_s2=gravity)
    return continuum_modes(p, 20.0, stretching="dynamic").frequencies_hz


def test_pitch_refinement_converges_to_continuum_fast():
    fc = _continuum_reference(0.0)[:8]
    errors = []
    for n in (78, 156):
        mdl = cc.build_circuit(_case(gravity_m_s2=0.0), cc.CircuitOptions(pitches=n))
        cc.solve_static(mdl)
        f = cc.modes(mdl, 20.0).frequencies_hz[:8]
        errors.append(np.abs(f / fc - 1))
    e78, e156 = errors
    assert np.all(e156 < 0.005)
    assert np.all(e78 / e156 > 2.5), e78 / e156


@pytest.mark.slow
def test_pitch_refinement_second_order_with_and_without_gravity():
    for gravity in (0.0, 9.81):
        fc = _continuum_reference(gravity)[:8]
        errors, tension = [], []
        for n in (78, 156, 312):
            mdl = cc.build_circuit(_case(gravity_m_s2=gravity), cc.CircuitOptions(pitches=n))
            cc.solve_static(mdl)
            m = cc.modes(mdl, 20.0)
            # first-order tension correction: the continuum has one P0, the chain T - rho g y = const
            t_dom = np.array([mdl.static.mean_tension_n[s - 1] for s in m.dominant_span[:8]])
            corr = np.sqrt(t_dom / mdl.static.target_tension_n)
            errors.append(np.abs(m.frequencies_hz[:8] / (fc * corr) - 1))
        e = np.array(errors)
        if gravity == 0.0:
            assert np.all(e[0] / e[1] > 2.5) and np.all(e[1] / e[2] > 2.5), e
            assert np.all(e[2] < 0.0015)
        else:
            # modes 0-4 are each dominated by one span (the tension correction applies); modes
            # 5-7 form a cluster (10.9-11.1 Hz) whose pairing by index is not reliable
            assert np.all(e[2][:5] < 0.003), e
            assert np.all(e[2] < e[0]), e


def test_zero_tension_transverse_stiffness_vanishes():
    # no gravity, no pretension: every inner pin of a free span is a transverse mechanism
    mdl = cc.build_circuit(cc.untensioned(_case(gravity_m_s2=0.0)), cc.CircuitOptions(tensioner=False))
    cc.solve_static(mdl)
    system = cc.linearize(mdl)
    m = li.linear_modes(system)
    expected = sum(mdl.span_chain(s).n_pitches - 1 for s in cc.SPANS)
    scale = m.omega2.max()
    assert np.sum(np.abs(m.omega2) < 1e-9 * scale) == expected
    # a bending stiffness k_t removes the mechanisms (bushing bending carries transverse load)
    bent = cc.build_circuit(cc.untensioned(_case(gravity_m_s2=0.0)),
                            cc.CircuitOptions(tensioner=False, bending_stiffness_nm_per_rad=500.0))
    cc.solve_static(bent)
    mb = li.linear_modes(cc.linearize(bent))
    assert np.sum(np.abs(mb.omega2) < 1e-9 * scale) == 0
    # tension restores them: frequencies scale with sqrt(P) (gravity off, transverse decoupled)
    f = []
    for p in (62364.0, 62364.0 / 4):
        t = cc.build_circuit(_case(static_tension_n=p, gravity_m_s2=0.0))
        cc.solve_static(t)
        f.append(cc.modes(t, 20.0).frequencies_hz[:4])
    np.testing.assert_allclose(f[0] / f[1], 2.0, rtol=2e-3)


def test_static_limit_of_the_frf_matches_a_nonlinear_static_solve(model):
    # independent method: displace the front roadwheel by a small delta along t1, solve statics
    # again (nonlinear), difference quotient of mid-span displacement and tension
    system = cc.linearize(model)
    lin = cr.harmonic_response(model, [0.0], amplitude_m=1.0, system=system)
    delta = 1e-5
    other = cc.build_circuit()
    cc.solve_static(other)
    base_t = {s: other.static.mean_tension_n[s - 1] for s in cc.SPANS}
    base_pins = {s: other.static.pin_positions_m[s].copy() for s in cc.SPANS}
    t1 = np.array(other.geometry.span_tangents[0])
    fr = other.wheels["front_roadwheel"]
    for con, comp in zip(fr.constraints[:2], t1):
        other.mbs.SetObjectParameter(con, "offset", float(delta * comp))
    li.solve_statics(other.mbs, relative_tolerance=1e-10, settings=cc._sparse_settings())
    for s in cc.SPANS:
        pins, tension = cc.span_pins_and_tension(other, s)
        d_t = (np.mean(tension) - base_t[s]) / delta
        assert d_t < 0  # moving the front end towards the idler (along +t1) slackens the loop
        assert abs(d_t) == pytest.approx(lin.dynamic_tension_amplitude_n[s][0], rel=1e-3)
    # span 3 mid-span displacement
    pins3, _ = cc.span_pins_and_tension(other, 3)
    _, tv, nv = cc._span_axes(model, 3)
    mid = len(pins3) // 2
    dv = (pins3[mid] - base_pins[3][mid]) @ nv / delta
    s3, _, v3 = cc.span_pin_motion(model, 3, cr.modal_displacement(system, li.linear_modes(system), [0.0],
                                                                     cr.input_vector(model, system), 0.05)[0])
    assert abs(v3[mid]) == pytest.approx(abs(dv), rel=1e-3)


def test_vectorised_modal_frf_equals_linear_modal_frf(model):
    system = cc.linearize(model)
    modes = li.linear_modes(system)
    u = cr.input_vector(model, system, "front-roadwheel", "longitudinal", 0.01)
    f = [0.5, 3.7, 11.0]
    ref = li.modal_frf(system, modes, f, u, 0.05).displacement
    np.testing.assert_allclose(cr.modal_displacement(system, modes, f, u, 0.05), ref, rtol=1e-10, atol=1e-14)


def test_harmonic_response_span3_resonance(model):
    r = cr.harmonic_response(model, np.linspace(3.0, 4.5, 151))
    a3 = r.midspan_transverse_amplitude_m[3]
    f_peak = r.frequency_hz[np.argmax(a3)]
    assert f_peak == pytest.approx(3.71, abs=0.02)
    assert all(np.all(r.midspan_transverse_amplitude_m[s] >= 0) for s in cc.SPANS)
    assert a3.max() > max(r.midspan_transverse_amplitude_m[s].max() for s in (1, 2, 4, 5))


def test_bad_input_is_rejected_with_the_cause(monkeypatch):
    with pytest.raises(TrackvibError, match="pitches"):
        cc.CircuitOptions(pitches=5)
    with pytest.raises(TrackvibError, match="bending stiffness"):
        cc.CircuitOptions(bending_stiffness_nm_per_rad=-1.0)
    with pytest.raises(TrackvibError, match="P0"):
        cc.build_circuit(_case(static_tension_n=1e7))
    with pytest.raises(TrackvibError, match="slack"):
        cc.build_circuit(cc.untensioned())
    # a tensioner with (almost) no travel cannot take up the sag
    defaults = cc.load_circuit_multibody_defaults()
    monkeypatch.setattr(cc, "load_circuit_multibody_defaults", lambda: {**defaults, "tensioner_travel_m": 1e-7})
    mdl = cc.build_circuit()
    with pytest.raises(TrackvibError, match="tensioner cannot reach P0"):
        cc.solve_static(mdl)


def test_wrong_static_state_is_detected():
    # far too much gravity for the pretension: the sag and the tension spread are not a
    # small-sag tensioned state any more -> the static solve fails or is rejected
    with pytest.raises(TrackvibError, match="static"):
        mdl = cc.build_circuit(_case(gravity_m_s2=2000.0), cc.CircuitOptions(tensioner=False))
        cc.solve_static(mdl)


def test_cli_modes_and_frf(cli_json, cli):
    out = cli_json("modes", "--model", "multibody", "--case", "circuit", "--fmax", "12")
    assert len(out["frequencies_hz"]) == len(out["kind"]) == len(out["dominant_span"]) == 8
    assert out["dominant_span"][0] == 3 and len(out["static_tension_n"]) == 5 and out["pitches"] == 78
    frf = cli_json("frf", "--model", "multibody", "--points", "5", "--fmax", "4")
    assert frf["frequency_hz"] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert set(frf["midspan_transverse_amplitude_m"]) == {"1", "2", "3", "4", "5"}
    assert all(len(v) == 5 for v in frf["dynamic_tension_amplitude_n"].values())
    code, _, err = cli("frf", "--model", "multibody", "--input", "actuator")
    assert code == 2 and "front-roadwheel" in err
    code, _, err = cli("modes", "--model", "multibody", "--case", "circuit", "--pitches", "3")
    assert code == 2 and "--pitches" in err


def test_time_integration_confirms_the_linear_response_at_resonance():
    # 1 mm at the span-3 resonance, mass-proportional damping (5 % at the drive) in both the
    # time integration and the linear direct solve: the resonant span and every span's tension
    # agree within 1 % (residual transients of the lighter-damped higher modes, a few per mille)
    r = cr.time_domain_check(3.71, 1.0e-3, steps_per_period=100)
    dv, dt = r.relative_difference("midspan"), r.relative_difference("tension")
    assert abs(dv[3]) < 0.01, dv
    assert all(abs(dt[s]) < 0.01 for s in cc.SPANS), dt
    assert r.linear_midspan_amplitude_m[3] > 10 * max(r.linear_midspan_amplitude_m[s] for s in (1, 5))


@pytest.mark.slow
def test_time_integration_small_amplitude_at_several_frequencies():
    for f in (2.0, 5.5, 10.6):
        r = cr.time_domain_check(f, 1.0e-3, steps_per_period=100)
        dv, dt = r.relative_difference("midspan"), r.relative_difference("tension")
        big = max(cc.SPANS, key=lambda s: r.linear_midspan_amplitude_m[s])
        assert abs(dv[big]) < 0.01, (f, dv)
        assert all(abs(dt[s]) < 0.01 for s in cc.SPANS), (f, dt)


def test_cli_plots(cli, tmp_path):
    for cmd in (("modes", "--model", "multibody", "--case", "circuit", "--fmax", "8"),
                ("frf", "--model", "multibody", "--points", "9")):
        path = tmp_path / f"{cmd[0]}.png"
        code, _, err = cli(*cmd, "--plot", path)
        assert code == 0, err
        assert path.stat().st_size > 10000


def test_roadarm_motion_uses_the_geometry_constants(model):
    # d(offset)/d(alpha) at alpha = 0 projected on span 1 (5) tangent / upward normal = k_u, k_v
    g = model.geometry
    d = 1e-6
    for side, span, ku, kv in (("front", 0, g.k_u1, g.k_v1), ("rear", 4, g.k_u5, g.k_v5)):
        rate = (model.roadwheel_offset(side, d) - model.roadwheel_offset(side, -d)) / (2 * d)
        assert rate @ np.array(g.span_tangents[span]) == pytest.approx(ku, abs=1e-8)
        assert rate @ np.array(g.span_normals[span]) == pytest.approx(kv, abs=1e-8)
    # a small static roadarm rotation = superposition of the tangent and normal input responses
    system = cc.linearize(model)
    modes = li.linear_modes(system)
    lon = cr.modal_displacement(system, modes, [0.0], cr.input_vector(model, system, direction="longitudinal"), 0.05)[0]
    tra = cr.modal_displacement(system, modes, [0.0], cr.input_vector(model, system, direction="transverse"), 0.05)[0]
    expected = {s: g.k_u1 * cc.midspan_dynamic_tension(model, s, lon) + g.k_v1 * cc.midspan_dynamic_tension(model, s, tra)
                for s in cc.SPANS}
    other = cc.build_circuit()
    cc.solve_static(other)
    base = {s: other.static.tension_n[s].copy() for s in cc.SPANS}
    alpha = 1e-5
    cc.set_roadarm_angle(other, "front", alpha)
    li.solve_statics(other.mbs, relative_tolerance=1e-10, settings=cc._sparse_settings())
    for s in cc.SPANS:
        _, t = cc.span_pins_and_tension(other, s)
        chain = other.span_chain(s)
        mid = max(1, min(chain.n_pitches - 1, int(round(chain.n_pitches / 2))))
        assert (t[mid] - base[s][mid]) / alpha == pytest.approx(expected[s], rel=2e-3)
