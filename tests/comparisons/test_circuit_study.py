"""Circuit study: MAC pairing machinery on hand cases, and the real comparison's headline."""
import numpy as np
import pytest

from comparisons.studies import circuit as study


def test_mac_identity_and_scale_invariance():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(40, 3))
    mac = study.mac_matrix(a, -3.0 * a)
    assert np.allclose(np.diag(mac), 1.0, atol=1e-12)
    assert np.all(mac <= 1.0 + 1e-12)


def test_pairing_recovers_a_permutation_and_rejects_unrelated():
    q, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(30, 5)))
    perm = [3, 0, 4, 1, 2]
    pairs = study.pair_modes(study.mac_matrix(q, q[:, perm]))
    assert sorted(pairs) == sorted((p, j) for j, p in enumerate(perm))
    assert study.pair_modes(study.mac_matrix(q[:, :2], q[:, 2:4])) == []   # orthogonal: MAC 0


def test_subspace_mac_sees_through_mixing_of_near_double_modes():
    q, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(30, 2)))
    c, s = np.cos(0.7), np.sin(0.7)
    mixed = q @ np.array([[c, -s], [s, c]])                  # same subspace, shapes mixed
    assert study.mac_matrix(q, mixed).max() < 0.7
    assert study.subspace_mac(q, mixed) == pytest.approx(1.0, abs=1e-12)


def test_circuit_study_pairs_the_fundamental():
    import multibody.circuit  # noqa: F401  (part of the package: a broken import must fail, not skip)
    from comparisons.report import ReportContext
    res = study.run(ReportContext(quick=True, progress=False))
    rows = res.results["circuit"]
    first = rows[0]
    # multibody (78 pitches) and continuum fundamentals agree to < 1 %: the span-3 mode has
    # lambda = 2.95 m = 15 pitches, where discreteness costs ~0.1 % (dispersion law)
    assert first["dominant_span"] == 3 and first["continuum_dominant_span"] == 3
    assert abs(first["continuum_hz"] / first["multibody_hz"] - 1) < 0.01
    assert first["mac"] > 0.99
    # the quasi-static continuum has no longitudinal mode; the multibody has one below 20 Hz
    kinds = [r["kind"] for r in rows if r["multibody_hz"] is not None]
    assert "longitudinal" in kinds
    assert all(r["continuum_hz"] is None for r in rows
               if r["multibody_hz"] is not None and r["kind"] == "longitudinal")


def test_rest_statics_table_holds_every_model_to_the_funicular_law():
    """The report's rest-statics table (circuit, running seats, running contact): the law per model
    (tolerances of tests/multibody/test_rest_sag.py), tensions against the circuit's, and its sentence."""
    from multibody import circuit as mc
    model = mc.build_circuit()
    rest = study.rest_statics_table(model, mc.solve_static(model))
    assert sorted(set(rest["model"])) == ["circuit", "running (contact)", "running (seats)"]
    assert len(rest) == 15
    assert (rest["max_pin_deviation_m"] < 5e-5).all()
    assert (rest["station_error_fraction"].abs() < 0.015).all()
    assert np.all(rest[rest["model"] == "circuit"]["tension_vs_circuit_fraction"] == 0.0)
    running = rest[rest["model"] != "circuit"]
    assert (running[running["span"] < 5]["tension_vs_circuit_fraction"].abs() < 0.02).all()
    text = study.rest_statics_text(rest)
    assert "funicular law" in text and "(seats)" in text and "(contact)" in text
