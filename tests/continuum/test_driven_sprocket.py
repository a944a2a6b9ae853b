"""The driven sprocket (rotation held) in the continuum's forced response: reference checks.

A driven sprocket (the running multibody's speed-driven sprocket, issue 15) holds ``U = 0`` at the
sprocket on spans 4 and 5 (:func:`continuum.inputs.held_wheels_for`).  Checks: the limit of a free
sprocket of huge inertia, the modal expansion against the direct boundary-value solve, the forced
basis against the held-wheel circuit modes, closed forms of the static lifting, the isolation of
span 5 from the front inputs, the time stepping against the frequency response, the ``boundary``
correction, and the free default bit-identical to the frozen reference.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from continuum import direct, forcing
from continuum.corrections import RealisedCircuit, corrected_model, sprocket_condition, with_wheel_inertias
from continuum.inputs import INPUTS, held_wheels_for, input_index, roadarm_matrix_from_geometry
from continuum.lifting import span_curvatures, static_lifting
from continuum.modal import circuit_basis, model_for
from continuum.modes import circuit_modes
from continuum.shared.errors import TrackvibError
from continuum.shared.layout import LAYOUT
from continuum.shared.params import load_circuit

P = load_circuit()
SPROCKET = held_wheels_for("driven")[0]          # wheel number of the sprocket (4: between spans 4 and 5)
FRONT_U = input_index(LAYOUT.roadwheels[0], "longitudinal")
REAR_U = input_index(LAYOUT.roadwheels[1], "longitudinal")


def _stretch_lengths(params):
    """``d_i = L_i (1 + lambda_i^2 / 12)``: a span's stretch per unit dynamic strain (Irvine), m."""
    L = np.asarray(params.span_lengths_m)
    k = span_curvatures(params)
    return L * (1 + params.track.ea_n * k**2 * L**2 / params.static_tension_n / 12)


def _relative_error(h, ref):
    """Largest |h - ref| per output kind (mid-span V, tension) and input, over frequencies and spans,
    relative to the largest |ref| of that kind and input: shape (2, n_inputs)."""
    out = []
    for kind in (slice(0, 5), slice(5, 10)):
        scale = np.abs(ref[:, kind]).max(axis=(0, 1))
        out.append(np.abs(h[:, kind] - ref[:, kind]).max(axis=(0, 1)) / scale)
    return np.array(out)


def test_held_wheels_for_names_the_sprocket_and_rejects_bad_values():
    assert held_wheels_for("free") == ()
    assert LAYOUT.upper_wheels[SPROCKET - 1] == LAYOUT.sprocket
    with pytest.raises(TrackvibError) as e:
        held_wheels_for("locked")
    assert "sprocket" in str(e.value) and "driven" in str(e.value) and "\n" not in str(e.value)


def test_static_lifting_closed_form_with_the_sprocket_held():
    """Held sprocket: a unit front-roadwheel displacement U_1(0) = 1 m (towards +S: slackens) is
    shared by spans 1-4 only, uniform strain -1 / sum_{1..4} d_i; a unit rear U_5(L_5) strains
    span 5 alone by +1 / d_5; U = 0 at the sprocket (1e-12 relative)."""
    lift = static_lifting(P, (SPROCKET,))
    d = _stretch_lengths(P)
    np.testing.assert_allclose(lift.strain[FRONT_U, :4], -1 / d[:4].sum(), rtol=1e-12)
    assert lift.strain[FRONT_U, 4] == 0.0
    np.testing.assert_allclose(lift.strain[REAR_U, 4], 1 / d[4], rtol=1e-12)
    assert np.all(lift.strain[REAR_U, :4] == 0.0)
    assert np.all(lift.u_end[:, SPROCKET - 1] == 0.0) and np.all(lift.u_start[:, SPROCKET] == 0.0)
    np.testing.assert_allclose(lift.u_end[FRONT_U, 3], 0.0, atol=1e-12)   # spans 1-4 closed on the held wheel
    # the free circuit: one uniform strain -1 / sum d_i over all five spans
    np.testing.assert_allclose(static_lifting(P).strain[FRONT_U], -1 / d.sum(), rtol=1e-12)


def test_heavy_free_sprocket_tends_to_the_driven_one():
    """A free sprocket of I x 1e6 against the held one, 2-14 Hz, hysteretic eta = 0.1 (direct solve,
    and the 9-mode modal model against the 8-mode driven one).

    Tolerance from the inertia ratio: the heavy sprocket is a mass I / r^2 on the stretch stiffness
    k = EA (1 / sum_{1..4} d_i + 1 / d_5), with its own mode at f_s = sqrt(k r^2 / I) / 2 pi
    (0.30 Hz at 1e6); above it the wheel is mass-controlled and moves by (f_s / f)^2 of the stretch
    it would take if free, so every output differs by at most (f_s / f_min)^2 of its peak
    (0.023; measured 0.021 for the tensions, 1e-2 for mid-span V).  At 1e8 the error falls as 1 / I
    (ratio 1e-2, measured 0.98e-2)."""
    f = np.linspace(2.0, 14.0, 121)
    d = _stretch_lengths(P)
    k = P.track.ea_n * (1 / d[:4].sum() + 1 / d[4])
    sprocket = P.wheels[SPROCKET - 1]
    driven = direct.direct_frequency_response(P, f, 0.1, sprocket="driven")
    errors = {}
    for factor in (1e6, 1e8):
        inertia = sprocket.inertia_kg_m2 * factor
        heavy = with_wheel_inertias(P, [0.0] * (SPROCKET - 1) + [inertia - sprocket.inertia_kg_m2])
        f_s = np.sqrt(k * sprocket.radius_m**2 / inertia) / (2 * np.pi)
        errors[factor] = _relative_error(direct.direct_frequency_response(heavy, f, 0.1), driven).max()
        assert errors[factor] <= (f_s / f[0]) ** 2, (factor, errors[factor], (f_s / f[0]) ** 2)
        if factor == 1e6:
            modal_driven = model_for(P, 8, sprocket="driven").frequency_response(f, "hysteretic")
            modal_heavy = model_for(heavy, 9).frequency_response(f, "hysteretic")   # + the heavy wheel's mode
            assert _relative_error(modal_heavy, modal_driven).max() <= (f_s / f[0]) ** 2
    assert errors[1e8] / errors[1e6] == pytest.approx(1e-2, rel=0.1)


def test_modal_converges_to_the_direct_solve_with_the_sprocket_driven():
    """Fig 8 band (0.5-14 Hz), every boundary input, 30 modes with the static correction and the
    residual inertia term, hysteretic loss factor 2 zeta: mid-span V within 1e-4 and dynamic
    tension within 1e-3 of the peak of each kind (measured 2e-6 / 3e-4), as for the free sprocket
    (tests/continuum/test_direct.py); 8 modes are 100x worse than 30 on V."""
    f = np.linspace(0.5, 14.0, 271)
    eta = 2 * P.modal_damping_ratio
    ref = direct.direct_frequency_response(P, f, eta, sprocket="driven")
    err30 = _relative_error(model_for(P, 30, sprocket="driven").frequency_response(f, "hysteretic"), ref)
    err8 = _relative_error(model_for(P, 8, sprocket="driven").frequency_response(f, "hysteretic"), ref)
    assert err30[0].max() < 1e-4 and err30[1].max() < 1e-3, err30
    assert err30[0].max() < err8[0].max() / 100
    # the Fig 8 harmonic response through the user API agrees the same way
    m = forcing.harmonic_response(P, f, modes=30, damping_model="hysteretic", sprocket="driven")
    d = direct.direct_harmonic_response(P, f, sprocket="driven")
    scale = np.abs(d.midspan_transverse_m).max()
    assert np.abs(m.midspan_transverse_m - d.midspan_transverse_m).max() < 1e-4 * scale


def test_held_sprocket_isolates_span_5_from_the_front_and_spans_1_to_4_from_the_rear():
    """With U = 0 at the sprocket, span 5 is a fixed-ended span: the front roadwheel and idler
    inputs do not reach it, nor the rear roadwheel inputs spans 1-4 (exactly zero, direct and modal)."""
    f = np.linspace(0.5, 14.0, 28)
    front = [INPUTS.index(n) for n in INPUTS if not n.startswith(("sprocket", LAYOUT.roadwheels[1]))]
    rear = [INPUTS.index(n) for n in INPUTS if n.startswith(LAYOUT.roadwheels[1])]
    for h in (direct.direct_frequency_response(P, f, 0.1, sprocket="driven"),
              model_for(P, 8, sprocket="driven").frequency_response(f)):
        scale = np.abs(h).max(axis=(0, 2))                  # per output
        assert np.all(np.abs(h[:, [4, 9]][:, :, front]) <= 1e-12 * scale[[4, 9], None])
        assert np.all(np.abs(h[:, [0, 1, 2, 3, 5, 6, 7, 8]][:, :, rear]) <= 1e-12 * scale[[0, 1, 2, 3, 5, 6, 7, 8],
                                                                                              None])
    # the sprocket's polygonal (transverse) input drives both adjacent spans
    h = model_for(P, 8, sprocket="driven").frequency_response(f)[:, :, input_index(LAYOUT.sprocket, "transverse")]
    assert np.abs(h[:, 3]).max() > 1e-2 and np.abs(h[:, 4]).max() > 1e-2


def test_driven_forced_basis_has_the_held_circuit_modes():
    """circuit_basis(sprocket='driven') = circuit_modes(held_wheels=(sprocket,)) below 20 Hz
    (the same roots, 1e-12), mass-normalised (1e-10), with no sprocket rotation; the free basis
    differs (the wheel moves in it)."""
    held = circuit_modes(P, 20.0, held_wheels=(SPROCKET,))
    basis = circuit_basis(P, held.n_modes, sprocket="driven")
    np.testing.assert_allclose(basis.frequencies_rad_s, held.omegas_rad_s, rtol=1e-12)
    np.testing.assert_allclose(basis.mass_matrix(), np.eye(basis.count), atol=1e-10)
    assert np.abs(basis.wheel_displacement[:, SPROCKET - 1]).max() < 1e-12
    model = model_for(P, 8, sprocket="driven")
    assert model.sprocket == "driven" and model.held_wheels == (SPROCKET,)
    np.testing.assert_allclose(model.frequencies_rad_s, held.omegas_rad_s[:8], rtol=1e-12)
    free = model_for(P, 8)
    assert free.sprocket == "free" and np.abs(free.frequencies_rad_s - model.frequencies_rad_s).max() > 1e-3


def test_driven_time_response_reaches_the_frequency_response():
    """Harmonic front roadarm input alpha = 0.01 sin(2 pi 3 t), 8 modes, 5 % damping, sprocket
    driven: after 12 s (transients decay as exp(-zeta w_1 t) = 1e-6) the stepped mid-span V and
    tension over the last period equal |H(3 Hz) G| within 1e-3 of each span's amplitude; span 5
    stays at rest."""
    t = np.arange(0, 12.0, 1e-3)
    w = 2 * np.pi * 3.0
    af, aaf = 0.01 * np.sin(w * t), -0.01 * w**2 * np.sin(w * t)
    zero = np.zeros_like(t)
    r = forcing.roadarm_time_response(P, t, af, zero, alpha_front_accel_rad_s2=aaf, alpha_rear_accel_rad_s2=zero,
                                      sprocket="driven")
    model = model_for(P, 8, sprocket="driven")
    y = model.frequency_response(3.0)[0] @ roadarm_matrix_from_geometry()[:, 0] * 0.01
    last = t >= t[-1] - 1 / 3.0
    for i in range(4):
        amp = np.abs(r.midspan_transverse_m[i, last]).max()
        assert amp == pytest.approx(abs(y[i]), rel=1e-3)
        assert np.abs(r.dynamic_tension_n[i, last]).max() == pytest.approx(abs(y[5 + i]), rel=1e-3)
    assert np.abs(r.midspan_transverse_m[4]).max() == 0.0 and np.abs(r.dynamic_tension_n[4]).max() == 0.0


def test_boundary_correction_uses_the_realised_sprocket():
    """``boundary`` with the paper's realised circuit and sprocket 'driven' = sprocket='driven'
    exactly (k_u, k_v are the geometry's); a contradicting explicit sprocket and compliant contacts
    are refused with one-line errors."""
    f = np.linspace(0.5, 14.0, 54)
    driven = dataclasses.replace(RealisedCircuit.from_paper(P), sprocket="driven")
    a = forcing.harmonic_response(P, f, corrections="boundary", realised=driven)
    b = forcing.harmonic_response(P, f, sprocket="driven")
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)
    assert np.array_equal(a.dynamic_tension_n, b.dynamic_tension_n)
    assert corrected_model(P, "boundary", realised=driven).model.sprocket == "driven"
    assert sprocket_condition("boundary", driven) == "driven" and sprocket_condition(None) == "free"
    with pytest.raises(TrackvibError) as e:
        forcing.harmonic_response(P, f, corrections="boundary", realised=driven, sprocket="free")
    assert "contradicts" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(TrackvibError, match="contact_lengths_m"):
        forcing.harmonic_response(P, f, corrections="boundary",
                                  realised=dataclasses.replace(driven, contact_lengths_m=(0.01,) * 10))
    # the polygonal response and the roadarm response take the realised condition too
    v = np.array([1.0, 2.0, 3.0])
    pa = forcing.polygonal_response(P, v, corrections="boundary", realised=driven)
    pb = forcing.polygonal_response(P, v, sprocket="driven")
    np.testing.assert_allclose(pa.midspan_transverse_m, pb.midspan_transverse_m, rtol=1e-12)


def test_free_default_is_bit_identical_to_the_frozen_reference():
    """sprocket='free' is the default code path (array_equal), and the default's Fig 8 / Fig 9 peaks
    equal data/reference/continuum_forced.json (computed by main's code) to round-off (1e-12)."""
    from comparisons import reference
    f = np.linspace(0.5, 14.0, 54)
    a = forcing.harmonic_response(P, f)
    b = forcing.harmonic_response(P, f, sprocket="free")
    assert np.array_equal(a.midspan_transverse_m, b.midspan_transverse_m)
    assert np.array_equal(a.dynamic_tension_n, b.dynamic_tension_n)
    stored = reference.read("continuum_forced")["values"]
    fresh = reference.compute("continuum_forced")["values"]
    for key, value in stored.items():
        np.testing.assert_allclose(fresh[key], value, rtol=1e-12, err_msg=key)
