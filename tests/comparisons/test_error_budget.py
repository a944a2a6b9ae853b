"""Checks of the error-budget study (comparisons/studies/error_budget.py) with stand-in multibody results.

The multibody is replaced by simple stand-ins (a scaled continuum FRF, made-up running-track
amplitudes, damping and an ensemble band) so that the bookkeeping is checked fast: the row
structure, that a cumulative row with one correction is that correction's alone row, that no
correction reproduces the forced study's own numbers bit for bit, and the bending projection's
limiting case (EI = 0 gives the corrected modes back).
"""
from types import SimpleNamespace

import numpy as np
import pytest

from comparisons.studies import error_budget as eb
from comparisons.studies import forced
from continuum import forcing
from continuum.corrections import RealisedCircuit
from continuum.shared import params

ORDER = ("geometry", "wrap-inertia", "roller-sites")


@pytest.fixture(scope="module")
def setup():
    circuit = params.load_circuit()
    real = RealisedCircuit.from_paper(circuit)
    damping = {"frequency_hz": [3.7, 5.5, 7.6, 11.0, 15.3, 20.0], "damping_ratio": [0.05, 0.05, 0.027, 0.026, 0.019, 0.011]}
    t = np.arange(0.0, 2.0, 1e-3)
    a = 0.03 * np.sin(2 * np.pi * 1.3 * t) * (t > 0.3)
    hist = SimpleNamespace(time_s=t, alpha_front_rad=a, alpha_rear_rad=0.5 * a, alpha_front_accel_rad_s2=None,
                           alpha_rear_accel_rad_s2=None, speed_m_s=4.9)
    ev = eb.Evaluator(circuit, real, circuit.modal_damping_ratio, True, damping, hist, 1.5)
    return circuit, real, ev, damping, hist


def test_configurations_structure():
    rows = eb.configurations(ORDER)
    assert rows[0] == ("paper", eb.PAPER, frozenset())
    cum = [r for r in rows if r[0] == "cumulative"]
    alone = [r for r in rows if r[0] == "alone"]
    assert [r[1] for r in cum] == ["+geometry", "+wrap-inertia", "+roller-sites"]
    assert cum[-1][2] == frozenset(ORDER) and [len(r[2]) for r in cum] == [1, 2, 3]
    assert [r[2] for r in alone] == [frozenset([c]) for c in ORDER]
    assert eb.configurations()[len(eb.CUMULATIVE_ORDER)][2] == frozenset(eb.CUMULATIVE_ORDER)


def test_fig8_rows_cumulative_vs_alone_and_paper_bit_identical(setup):
    circuit, real, ev, _, _ = setup
    f = np.linspace(0.0, 14.0, 57)
    paper = forcing.harmonic_response(circuit, f, "front-roadwheel", "longitudinal", params.load_fig8().amplitude_m,
                                      forced.CONTINUUM_MODES, circuit.modal_damping_ratio)
    mb = {"midspan_transverse_m": 1.1 * paper.midspan_transverse_m, "dynamic_tension_n": 0.5 * paper.dynamic_tension_n}
    rows = eb.fig8_rows(ev, eb.configurations(ORDER), f, mb)
    assert len(rows) == 5 * (1 + 2 * len(ORDER))
    ref = forced._fig8_rows(f, paper, {k: v for k, v in mb.items()}, 3.7)
    by = {(r["configuration"], r["span"]): r for r in rows}
    for r in ref:
        q = "continuum_peak_m" if r["quantity"] == "midspan_transverse_m" else "continuum_tension_peak_n"
        assert by[(eb.PAPER, r["span"])][q] == r["continuum_peak"]          # bit-identical
        e = "peak_amplitude_error" if q == "continuum_peak_m" else "tension_peak_error"
        assert by[(eb.PAPER, r["span"])][e] == r["peak_error"]
    for s in range(1, 6):
        assert by[(eb.PAPER, s)]["peak_amplitude_error"] == pytest.approx(1 / 1.1 - 1, abs=1e-12)
        one, alone = by[("+geometry", s)], by[("geometry", s)]
        assert {k: v for k, v in one.items() if k not in ("mode", "configuration")} == \
            {k: v for k, v in alone.items() if k not in ("mode", "configuration")}
        assert by[("+roller-sites", s)]["corrections"] == "geometry,wrap-inertia,roller-sites"


def test_fig9_rows_same_speed_is_the_forced_study_s_with_the_multibody_damping(setup):
    circuit, real, ev, damping, _ = setup
    v = np.linspace(0.5, 7.0, 27)
    running = [{"span": s, "speed_mph": 1.0 + 0.7 * s, "amplitude_m": [0.01 * s] * 5} for s in (1, 3)]
    rows = eb.fig9_rows(ev, eb.configurations(ORDER[:1]), v, running)
    assert sorted({r["span"] for r in rows}) == [1, 3] and len(rows) == 2 * 3
    model, sites = forced._polygonal_model(circuit, circuit.modal_damping_ratio, damping, sprocket="free")  # paper
    for r in (r for r in rows if r["configuration"] == eb.PAPER):
        ac = forced.continuum_polygonal_amplitudes(model, sites, 1.0 + 0.7 * r["span"])[r["span"] - 1]
        assert r["continuum_same_speed_m"] == ac
        assert r["multibody_peak_m"] == 0.01 * r["span"]
    pr = forcing.polygonal_response(circuit, v * params.MPH, forced.CONTINUUM_MODES, circuit.modal_damping_ratio,
                                    band_samples=2)
    r1 = next(r for r in rows if r["configuration"] == eb.PAPER and r["span"] == 1)
    assert (r1["continuum_resonance_mph"], r1["continuum_peak_m"]) == forced.refined_peak(v, np.abs(pr.midspan_transverse_m[:, 0]))


def test_bump_rows_against_a_stand_in_band(setup):
    circuit, real, ev, damping, hist = setup
    band = {k: {"median": m, "p05": 0.5 * m, "p95": 2 * m, "members": [m]} for k, m in
            (("peak_m", 0.01), ("rms_m", 0.003), ("tension_p01_n", 4e4), ("tension_p99_n", 9e4))}
    ensemble = {str(s): band for s in range(1, 6)}
    rows = eb.bump_rows(ev, eb.configurations(ORDER[:1]), ensemble)
    labels = [r["configuration"] for r in rows[::5]]
    assert labels == [eb.PAPER + ", 5 %", eb.PAPER, "+geometry", "geometry"]
    assert {r["damping"] for r in rows if r["configuration"] == eb.PAPER} == {"multibody zeta(omega)"}
    # the scalar-damped paper row is the forced study's continuum on the same window
    cont = forcing.roadarm_time_response(circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad, 4.9,
                                         modes=forced.CONTINUUM_MODES, damping=circuit.modal_damping_ratio)
    w = hist.time_s <= 1.5 + 1e-9
    for r in rows[:5]:
        i = r["span"] - 1
        assert r["continuum_peak"] == float(np.abs(cont.midspan_transverse_m[i, w]).max())
        assert r["peak_error"] == pytest.approx(r["continuum_peak"] / 0.01 - 1, rel=1e-12)
        assert r["peak_verdict"] in ("inside band", "outside band")
        p01 = circuit.static_tension_n + np.percentile(cont.dynamic_tension_n[i, w], 1.0)
        assert r["continuum_tension_p01"] == pytest.approx(p01, rel=1e-12)
    cum = [r for r in rows if r["configuration"] == "+geometry"]
    alone = [r for r in rows if r["configuration"] == "geometry"]
    assert [r["continuum_rms"] for r in cum] == [r["continuum_rms"] for r in alone]


def test_summary_and_goal_keys():
    import pandas as pd
    rows8 = [{"output": "fig8", "configuration": c, "span": s, "peak_frequency_error": e, "peak_amplitude_error": 2 * e,
              "tension_peak_error": -e} for c, e in ((eb.PAPER, 0.05), ("+bending", 0.005)) for s in (1, 2)]
    summ = eb.summary(pd.DataFrame(rows8), None, None, None, "+bending")
    o = summ["outputs"]["fig8_peak_frequency"]
    assert o["paper_max_abs_error"] == 0.05 and o["corrected_max_abs_error"] == 0.005
    assert summ["goal"] == {"fig8_peak_frequency_within_1pct": True, "fig8_peak_amplitude_within_10pct": True}


def test_bending_projection_without_stiffness_gives_the_modes_back():
    from continuum.corrections import corrected_circuit_modes
    circuit = params.load_circuit()
    base = corrected_circuit_modes(circuit, 20.0, None, certify=False)
    pm = eb.ProjectedModes(base, 0.0)
    assert pm.n_modes == base.n_modes
    assert np.allclose(pm.frequencies_hz, base.frequencies_hz, rtol=1e-9)
    s = np.linspace(0.0, base.chain.spans[2].length_m, 7)
    u0, v0, _ = base.fields(0, 3, s)
    _, v1, _ = pm.fields(0, 3, s)
    assert abs(np.dot(v0, v1)) / (np.linalg.norm(v0) * np.linalg.norm(v1)) == pytest.approx(1.0, abs=1e-9)
    stiff = eb.ProjectedModes(corrected_circuit_modes(circuit, 40.0, None, certify=False), 2791.0 * 0.1524)
    assert stiff.frequencies_hz[0] > base.frequencies_hz[0]


def _kinematic_run(span, speed_mph, sites, cm=None):
    """A stand-in running-track resonance run whose 'measured' boundary motion is the continuum's
    own kinematic polygonal input (eqs 19-23, rollers under roller-sites)."""
    q = forcing.polygonal_phasors(sites) if cm is None else cm.polygonal_phasors(sites)
    q = np.concatenate([q, np.zeros(8 - len(q))])
    return {"span": span, "speed_mph": speed_mph, "pitch_passing_hz": speed_mph * params.MPH / sites.pitch_length_m,
            "amplitude_m": [0.01] * 5, "site_input_phasor_re_m": q.real.tolist(), "site_input_phasor_im_m": q.imag.tolist()}


def test_fig9_measured_input_with_the_kinematic_input_is_the_same_speed_row(setup):
    """measured-input fed with the kinematic boundary motion reproduces the kinematic rows (1e-12)."""
    from continuum.corrections import corrected_model
    circuit, real, ev, _, _ = setup
    sites = forcing.polygonal_sites_from_geometry()
    cs = frozenset(["roller-sites"])
    cm = corrected_model(circuit, cs, forced.CONTINUUM_MODES)
    v = np.linspace(0.5, 7.0, 14)
    runs = [_kinematic_run(1, 2.3, sites, cm), dict(_kinematic_run(3, 3.1, sites, cm))]
    del runs[1]["site_input_phasor_re_m"]                          # span 3's run has no site motion
    configs = [("cumulative", "+roller-sites", cs)]
    measured = [("alone", eb.MEASURED, frozenset([eb.MEASURED])),
                ("cumulative", "+" + eb.MEASURED, cs | {eb.MEASURED})]
    rows = eb.fig9_rows(ev, [("paper", eb.PAPER, frozenset())] + configs, v, runs, measured)
    by = {(r["configuration"], r["span"]): r for r in rows}
    for kin, mea in ((eb.PAPER, eb.MEASURED), ("+roller-sites", "+" + eb.MEASURED)):
        assert by[(mea, 1)]["status"] == "run"
        assert by[(mea, 1)]["continuum_same_speed_m"] == pytest.approx(by[(kin, 1)]["continuum_same_speed_m"],
                                                                      rel=1e-12)
        assert np.isnan(by[(mea, 1)]["peak_amplitude_error"])
        assert by[(mea, 3)]["status"].startswith("not run: ")
    import pandas as pd
    split = eb.input_split(pd.DataFrame(rows), "same_speed_error", "+roller-sites")
    s1 = next(r for r in split if r["span"] == 1)
    assert s1["paper_input_model_factor"] == pytest.approx(1.0, rel=1e-12)
    assert s1["corrected_input_model_factor"] == pytest.approx(1.0, rel=1e-12)
    assert 3 not in [r["span"] for r in split]


def test_bump_measured_input_rows_run_or_say_why(setup):
    circuit, real, _, damping, hist = setup
    band = {k: {"median": m, "p05": 0.5 * m, "p95": 2 * m, "members": [m]} for k, m in
            (("peak_m", 0.01), ("rms_m", 0.003), ("tension_p01_n", 4e4), ("tension_p99_n", 9e4))}
    ensemble = {str(s): band for s in range(1, 6)}
    measured = [("alone", eb.MEASURED, frozenset([eb.MEASURED]))]
    ev0 = eb.Evaluator(circuit, real, circuit.modal_damping_ratio, True, damping, hist, 1.5, mb_bump={"time_s": hist.time_s})
    rows = eb.bump_rows(ev0, [], ensemble, measured=measured)
    assert {r["status"] for r in rows if r["configuration"] == eb.MEASURED} == {
        "not run: the bump-course member has no measured boundary-site motion (bump_cases(..., sample_sites=True))"}
    # a stand-in member whose measured motion is the kinematic roadarm input alone (no polygon):
    # the measured row is the continuum stepped from the same rest state, so it equals the
    # kinematic response of the same model (both exact first-order-hold steppers)
    g = forcing.roadarm_matrix_from_geometry()
    q = g @ np.vstack([hist.alpha_front_rad, hist.alpha_rear_rad])
    mb = {"time_s": hist.time_s, "site_time_s": hist.time_s, "site_inputs_m": np.vstack([q, np.zeros((2, q.shape[1]))])}
    ev1 = eb.Evaluator(circuit, real, circuit.modal_damping_ratio, True, damping, hist, 1.5, mb_bump=mb)
    out = ev1("bump", frozenset([eb.MEASURED]), True)
    model, _, _ = ev1._bump_model(frozenset(), True, hist.speed_m_s)
    ref = forcing.roadarm_time_response(circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad, None,
                                        model=model)
    w = hist.time_s <= 1.5 + 1e-9
    assert np.allclose(out["peak_m"], np.abs(ref.midspan_transverse_m[:, w]).max(axis=1), rtol=1e-9)
    rows = eb.bump_rows(ev1, [], ensemble, measured=measured)
    assert {r["status"] for r in rows if r["configuration"] == eb.MEASURED} == {"run"}


def test_budget_table_file_is_error_budget_csv(tmp_path):
    import pandas as pd
    from comparisons import report
    from comparisons.report import StudyResult
    s = StudyResult(eb.KEY, eb.TITLE, findings="x", tables=eb.budget_tables(pd.DataFrame({"a": [1]})))
    out = report.write_report([s], tmp_path / "r", {"git_revision": "r", "versions": {}, "inputs": []})
    assert (out / "tables" / "error_budget.csv").exists()
    assert not (out / "tables" / "error_budget_budget.csv").exists()
    assert report.table_file("forced", "bump_peaks") == "forced_bump_peaks.csv"     # other studies unchanged
    assert "tables/error_budget.csv" in (out / "report.md").read_text()
