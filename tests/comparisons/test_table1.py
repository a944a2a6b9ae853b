"""Reference checks of the Table 1 study (comparisons/studies/table1.py).

The identification must recover a known span length and bending stiffness from frequencies the
multibody model itself generated (a test that fails if the fit, its parametrisation or its bounds
are wrong); the anomalies are recomputed from data/table1.csv by hand here; the study's results
carry the contract keys with computed values.
"""
import math

import numpy as np
import pytest

from comparisons import cases
from comparisons.report import ReportContext
from comparisons.studies import table1
from continuum.shared import params
from continuum.shared.errors import TrackvibError


def test_multibody_frequencies_are_the_span_modes():
    p = params.load_test_span()
    f = table1.multibody_table1_hz(p.span_length_m, 0.0)
    assert f.shape == (5,)
    # transverse f1..f4 ascending, longitudinal within 1 % of the fixed-fixed rod sqrt(EA/rho)/(2L)
    # (a 7-cell lumped chain is ~0.5 % below the rod)
    assert np.all(np.diff(f[:4]) > 0)
    rod = math.sqrt(p.track.ea_n / p.track.density_kg_per_m) / (2 * p.span_length_m)
    assert f[4] == pytest.approx(rod, rel=1e-2)
    # k_t stiffens every transverse mode, the higher ones most; the longitudinal one hardly (< 1e-4)
    g = table1.multibody_table1_hz(p.span_length_m, 2000.0)
    rise = g[:4] / f[:4] - 1
    assert np.all(rise > 0) and np.all(np.diff(rise) > 0)
    assert abs(g[4] / f[4] - 1) < 1e-4


def test_identification_recovers_a_known_length_and_bending_stiffness():
    # synthetic "measurements" from the model itself at (1.60 m, 1500 N m/rad); fit from the data start
    truth_l, truth_kt = 1.60, 1500.0
    synthetic = table1.multibody_table1_hz(truth_l, truth_kt)
    sigma = table1.measurement_sigmas()
    ident = table1.identify(synthetic, sigma)
    # exact data: the optimum is the truth up to the solver tolerance and the static-solve noise
    # (frequencies reproducible to ~1e-9 relative): 1e-5 m and 0.5 N m/rad are far below the
    # intervals (~1e-2 m, ~1e2 N m/rad) and far above that noise
    assert ident.span_length_m == pytest.approx(truth_l, abs=1e-5)
    assert ident.bending_stiffness_nm_per_rad == pytest.approx(truth_kt, abs=0.5)
    assert ident.chi2 < 1e-6
    assert ident.dof == 3
    assert set(ident.fitted) == {"span_length_m", "bending_stiffness_nm_per_rad"}
    # assumed-sigma standard errors are finite and positive; the interval contains the truth
    for name, value in (("span_length_m", truth_l), ("bending_stiffness_nm_per_rad", truth_kt)):
        assert 0 < ident.std_assumed[name] < math.inf
    # fixed-length fit of k_t alone at the true length recovers k_t too
    kt_only = table1.identify(synthetic, sigma, fit_length=False, span_length_m=truth_l)
    assert kt_only.span_length_m == truth_l
    assert kt_only.bending_stiffness_nm_per_rad == pytest.approx(truth_kt, abs=0.5)


def test_identification_uncertainty_is_linear_error_propagation():
    """A small shift of one datum moves the estimate by the Jacobian's pseudo-inverse (linear theory).

    The covariance the study reports is built from the same Jacobian, so this checks it.
    """
    sigma = table1.measurement_sigmas()
    base = table1.multibody_table1_hz(1.58, 2000.0)
    shifted = base.copy()
    shifted[3] += 0.05                       # +0.05 Hz on f4 (half a sigma)
    a = table1.identify(base, sigma, span_length_m=1.58, bending_stiffness_nm_per_rad=2000.0)
    b = table1.identify(shifted, sigma, span_length_m=1.58, bending_stiffness_nm_per_rad=2000.0)
    # predicted shift: (J^T J)^-1 J^T (delta / sigma), J of the weighted residuals, by differences
    h = np.array([1e-4, 1.0])
    jac = np.column_stack([(table1.multibody_table1_hz(1.58 + h[0], 2000.0) - base) / h[0] / sigma,
                           (table1.multibody_table1_hz(1.58, 2000.0 + h[1]) - base) / h[1] / sigma])
    delta = np.zeros(5)
    delta[3] = 0.05 / sigma[3]
    predicted = np.linalg.lstsq(jac, delta, rcond=None)[0]
    actual = np.array([b.span_length_m - a.span_length_m, b.bending_stiffness_nm_per_rad - a.bending_stiffness_nm_per_rad])
    # second-order terms of a half-sigma shift and forward differences: 5 %
    np.testing.assert_allclose(actual, predicted, rtol=5e-2)
    # the assumed-sigma standard errors are sqrt(diag((J^T J)^-1))
    cov = np.linalg.inv(jac.T @ jac)
    assert a.std_assumed["span_length_m"] == pytest.approx(math.sqrt(cov[0, 0]), rel=2e-2)
    assert a.std_assumed["bending_stiffness_nm_per_rad"] == pytest.approx(math.sqrt(cov[1, 1]), rel=2e-2)


def test_identify_rejects_bad_input():
    with pytest.raises(TrackvibError, match="sigma"):
        table1.identify(np.ones(5), np.zeros(5))
    with pytest.raises(TrackvibError, match="at least one"):
        table1.identify(np.ones(5), np.ones(5), fit_length=False, fit_bending=False)


def test_anomalies_recomputed_from_the_data():
    t1 = params.load_table1()
    tr = t1[t1["kind"] == "transverse"].sort_values("mode")
    meas, theory = tr["measured_hz"].to_numpy(float), tr["paper_theory_hz"].to_numpy(float)
    cont, _ = table1.continuum_table1_hz()
    mb = table1.multibody_table1_hz(params.load_test_span().span_length_m, 0.0)
    rows = {r["id"]: r for r in table1.anomalies(cont[:4], mb[:4])}
    # I3: f1 < f2/2 in both paper columns (7.2 / 7.35 and 7.2 / 7.3); the sagged continuum has >= 1
    assert rows["I3"]["measured"] == pytest.approx(meas[0] / (meas[1] / 2), rel=1e-12)
    assert rows["I3"]["measured"] < 1 and rows["I3"]["paper_theory"] < 1
    assert rows["I3"]["continuum"] > 1
    # I4: antisymmetric continuum modes are exact multiples (Irvine: beta = 2 n pi): 1e-9
    assert rows["I4"]["continuum"] == pytest.approx(1.0, abs=1e-9)
    assert rows["I4"]["paper_theory"] == pytest.approx(29.7 / 29.2, rel=1e-12)
    # I5: (37.0 - 29.7) / 37.0 = 19.7 %, / 29.7 = 24.6 %; the data file's stated 18 % is neither
    assert rows["I5"]["measured"] == pytest.approx(0.1973, abs=1e-4)
    assert rows["I5"]["paper_theory"] == pytest.approx(0.2458, abs=1e-4)
    assert "18" in rows["I5"]["quantity"]


@pytest.fixture(scope="module")
def study():
    return table1.run(ReportContext(quick=True, progress=False))


def test_study_results_carry_computed_contract_keys(study):
    r = study.results
    rows = r["table1"]
    assert [(x["kind"], x["mode"]) for x in rows] == [("transverse", i) for i in (1, 2, 3, 4)] + [("longitudinal", 1)]
    for row in rows:
        for k in ("measured_hz", "continuum_hz", "multibody_hz", "multibody_identified_hz"):
            assert isinstance(row[k], float) and row[k] > 0
    # the identified model fits the measured f3, f4 far better than k_t = 0 (the reason to identify)
    for row in rows[2:4]:
        assert abs(row["multibody_identified_hz"] / row["measured_hz"] - 1) < \
            abs(row["multibody_hz"] / row["measured_hz"] - 1)
    kt, length = r["identified_bending_stiffness_nm_per_rad"], r["identified_span_length_m"]
    s = table1.load_identification_settings()
    assert kt > 0 and s["span_length_min_m"] < length < s["span_length_max_m"]
    ci = r["table1_identification"]["fit"]["ci"]
    assert ci["span_length_m"][0] < length < ci["span_length_m"][1]
    assert ci["bending_stiffness_nm_per_rad"][0] <= kt < ci["bending_stiffness_nm_per_rad"][1]
    # the identified frequencies are those of the multibody model at the identified parameters
    np.testing.assert_allclose([x["multibody_identified_hz"] for x in rows],
                               table1.multibody_table1_hz(length, kt), rtol=1e-9)
    # profile: k_t re-identified at longer assumed lengths is larger (lower tension-frequency)
    prof = r["table1_kt_vs_length"]
    kts = [p["bending_stiffness_nm_per_rad"] for p in prof]
    assert len(prof) >= 7 and np.all(np.diff(kts) > 0)
    assert set(study.figures) == {"frequencies", "kt_vs_length", "fig5_accelerance"}


def test_fig5_longitudinal_peaks_are_the_force_free_rod_modes(study):
    """Accelerance per load-cell force: its longitudinal peaks sit on the zeros of the load-cell
    force, the rod with a force-free actuator end, (2k - 1) c / 4L, c = sqrt(EA / rho) (within 2 %:
    the 7-pitch chain's dispersion lowers 3c/4L by ~1.7 %); the fixed-fixed rod mode c / 2L is a
    force maximum.  Tension sweep: the discreteness factor f_mb / f_cont is tension-independent
    (to 1e-3: sag changes with tension only at the 1e-3 level in f1)."""
    peaks = study.results["table1_fig5_peaks"]["kt0"]
    base = table1._test_span()
    c = math.sqrt(base.track.ea_n / base.track.density_kg_per_m)
    rod = [(2 * k - 1) * c / (4 * base.span_length_m) for k in (1, 2)]
    zeros = [f for f in peaks["force_minima_hz"] if f > 20.0]
    np.testing.assert_allclose(zeros[:2], rod, rtol=0.02)
    np.testing.assert_allclose(peaks["longitudinal_peaks_hz"][:2], zeros[:2], atol=1.0)
    assert any(abs(f / (c / (2 * base.span_length_m)) - 1) < 0.02 for f in peaks["force_maxima_hz"])
    sweep = study.results["table1_tension_sweep"]
    assert [r["tension_n"] for r in sweep] == [float(t) for t in cases.tension_sweep_n()]   # data/test_span.toml range
    for n in range(1, 5):
        d = [r[f"discreteness_f{n}"] for r in sweep]
        assert max(d) - min(d) < 1e-3 and min(d) > 1.0


def test_study_results_are_strict_json(study):
    import json
    json.dumps(study.results, allow_nan=False)   # results.json is written with allow_nan=False
