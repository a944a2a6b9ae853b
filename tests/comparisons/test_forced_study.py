"""Checks of the forced-response study (comparisons/studies/forced.py), quick settings.

References: exact Gaussian/sinusoid recoveries for the numerical helpers; the single-mode
(SDOF) estimate of the massless-track bandwidth of span 3 (its mid-span response is dominated by
the circuit fundamental); the continuum fundamental for the Fig 8 span-3 peak; JSON keys.
"""
import json
import math

import numpy as np
import pytest

from comparisons.report import ReportContext
from comparisons.studies import forced
from continuum import forcing
from continuum.shared import params


#: the quick report's multibody bump ensemble, shortened for the tests (documented parameters of
#: comparisons.studies.running; the same in test_report_page.py, so the cached members are shared)
TEST_QUICK_MEMBERS, TEST_QUICK_WINDOW_S = 3, 1.5


@pytest.fixture(scope="module")
def quick_result():
    from comparisons.studies import running as running_study
    mp = pytest.MonkeyPatch()
    mp.setitem(running_study.REPORT_MEMBERS, True, TEST_QUICK_MEMBERS)
    mp.setitem(running_study.REPORT_WINDOW_S, True, TEST_QUICK_WINDOW_S)
    try:
        yield forced.run(ReportContext(quick=True, progress=False))
    finally:
        mp.undo()


def test_quick_runs_the_bump_ensemble_with_its_conditions(quick_result):
    """--quick runs the multibody bump ensemble (short window) but not the Fig 9 speed sweep; every
    running number carries N, dt, simulated duration, lead-in discarded and band."""
    res = quick_result.results
    ens = res["forced"]["bump_ensemble"]
    assert ens is not None and ens["usable_members"] == TEST_QUICK_MEMBERS
    cond = ens["conditions"]
    from continuum.shared.params import MPH, load_bump_course
    from multibody import running as rn
    dt = rn.production_time_step_s(rn.load_running_parameters(), load_bump_course().speed_mph * MPH)
    # the contact engagement (default) runs at the data step at 11 mph (the seats would halve it)
    assert dt == (2.5e-4 if rn.load_running_parameters().engagement == "seats" else 5e-4)
    assert cond["members"] == TEST_QUICK_MEMBERS and cond["time_step_s"] == dt
    assert cond["lead_in_s"] == 4.5 and cond["window_s"] == pytest.approx(TEST_QUICK_WINDOW_S, abs=0.01)
    # longest member: lead-in + its course delay (< one pitch-passing period, ~0.04 s) + window
    assert 4.5 + TEST_QUICK_WINDOW_S - 0.01 <= cond["simulated_s"] <= 4.5 + TEST_QUICK_WINDOW_S + 0.05
    assert res["bump_span3_peak_m"]["verdict"] in ("inside band", "outside band")
    assert res["bump_span3_peak_m"]["conditions"] == cond
    assert not res["forced"]["running_polygonal"]                       # Fig 9 sweep: full report only
    assert "Fig 9" in res["forced"]["multibody_running_missing"]
    text = " ".join(quick_result.settings) + quick_result.summary
    for word in (f"N = {TEST_QUICK_MEMBERS} members", f"dt = {dt:g} s", "s simulated", "4.5 s lead-in discarded",
                 "band = 5-95 %"):
        assert word in text, word


def test_refined_peak_recovers_a_gaussian_vertex():
    # the study uses the benchmark's one peak rule (log-parabola, continuum.shared.metrics)
    x = np.linspace(0.0, 1.0, 11)
    y = 3.0 * np.exp(-((x - 0.537) / 0.3) ** 2)
    xp, yp = forced.refined_peak(x, y)
    assert xp == pytest.approx(0.537, abs=1e-12)
    assert yp == pytest.approx(3.0, abs=1e-12)
    # at the edge of the grid: the grid value
    assert forced.refined_peak(x, x) == (1.0, 1.0)


def test_first_harmonic_amplitude_of_a_synthetic_signal():
    t = np.arange(0.0, 3.0, 1e-3)
    sig = 0.2 + 0.03 * np.cos(2 * np.pi * 7.0 * t + 0.4) + 0.01 * np.sin(2 * np.pi * 21.0 * t) + 0.5 * np.exp(-5 * t)
    # transient 0.5 e^-5t is < 1e-4 after 1.8 s; the 21 Hz harmonic is orthogonal over whole 7 Hz periods
    assert forced.first_harmonic_amplitude(t, sig, 7.0, 1.8) == pytest.approx(0.03, rel=5e-3)


def test_json_keys_and_types(quick_result):
    res = json.loads(json.dumps(quick_result.results, allow_nan=False))
    bw = res["massless_bandwidth_hz"]
    assert isinstance(bw, float)
    # independent value: the single-mode (SDOF) estimate r f1 of the first 10 % departure of a
    # quasi-static response, r sqrt(r^2 + 4 zeta^2) = 0.10 (see the span-3 test below), at the
    # fundamental of the reference model the headline is defined on (multibody when available);
    # the other modes add ~ (f / f_j)^2 of static content and the headline is the lowest over
    # spans and outputs: 15 %
    zeta = params.load_circuit().modal_damping_ratio
    r = float(np.sqrt((-4 * zeta ** 2 + math.sqrt(16 * zeta ** 4 + 4 * 0.1 ** 2)) / 2))
    if res["forced"]["massless_bandwidth"]["reference"] == "multibody":
        f1 = res["forced"]["multibody_fig8"]["modes_hz"][0]
    else:
        f1 = forcing.circuit_basis(params.load_circuit(), 1).frequencies_rad_s[0] / (2 * np.pi)
    assert bw == pytest.approx(r * f1, rel=0.15)
    rows = res["forced_peaks"]
    assert {r["case"] for r in rows} >= {"fig8", "fig9"}
    assert all(r["span"] in (1, 2, 3, 4, 5) for r in rows)
    assert res["forced"]["massless_bandwidth"]["reference"] in ("multibody", "continuum")


def test_fig8_span3_peak_at_the_continuum_fundamental(quick_result):
    circuit = params.load_circuit()
    f1 = forcing.circuit_basis(circuit, 1).frequencies_rad_s[0] / (2 * np.pi)
    df = quick_result.tables["fig8_midspan_peaks"]    # one unit per column (m); tension in fig8_tension_peaks
    row = df[df["span"] == 3].iloc[0]
    # 5 % damping moves a displacement resonance by f1 (sqrt(1 - 2 zeta^2) - 1) = -0.25 %;
    # neighbouring modes a little more: 1 %
    assert row["continuum_peak_hz"] == pytest.approx(f1, rel=0.01)
    assert row["continuum_peak_m"] > 0.05      # span 3 is the resonant span of Fig 8 (paper: ~15 cm)
    if np.isfinite(row["multibody_peak_hz"]):
        # both models' fundamentals agree to < 1 % (circuit study): the peaks to 3 %
        assert abs(row["peak_frequency_error"]) < 0.03
    assert "dynamic_tension_n" not in set(df.columns) and "continuum_peak_n" in quick_result.tables["fig8_tension_peaks"]


def test_massless_bandwidth_of_span3_matches_the_single_mode_estimate(quick_result):
    # span-3 mid-span response ~ H_s / (1 - r^2 + 2 i zeta r): the static approximation has the
    # complex error |r^2 - 2 i zeta r| = r sqrt(r^2 + 4 zeta^2) = 0.10 at r = f / f1
    zeta = params.load_circuit().modal_damping_ratio
    r = float(np.sqrt((-4 * zeta ** 2 + math.sqrt(16 * zeta ** 4 + 4 * 0.1 ** 2)) / 2))
    f1 = forcing.circuit_basis(params.load_circuit(), 1).frequencies_rad_s[0] / (2 * np.pi)
    df = quick_result.tables["massless_bandwidth"]
    row = df[(df["comparison"] == "continuum massless vs continuum") & (df["span"] == 3)].iloc[0]
    # other modes add ~ (f / f_j)^2 of static content: 15 %
    assert row["midspan_transverse_bandwidth_hz"] == pytest.approx(r * f1, rel=0.15)
    assert row["midspan_transverse_static_error"] == pytest.approx(0.0, abs=1e-9)   # exact static solution


def test_bump_rows_are_sane(quick_result):
    df = quick_result.tables.get("bump_peaks")
    if df is None:
        pytest.skip("vehicle model not available")
    assert np.all(df["continuum_peak_m"] > df["continuum_rms_m"])
    assert np.all(df["continuum_rms_m"] > 0)
    assert np.all(np.isfinite(df["continuum_tension_peak_n"]))
    # the page's table opens with the comparison against the ensemble band, then its conditions
    assert list(df.columns[:6]) == ["span", "continuum_window_peak_m", "multibody_peak_median_m",
                                    "multibody_peak_p05_m", "multibody_peak_p95_m", "peak_verdict"]
    assert "case" not in df.columns


def test_fig9_sweep_rows_against_the_continuum_at_the_same_speed():
    """A running-track sweep point whose amplitudes are the continuum's own at that speed (with the
    running track's driven sprocket) gives e = 0 in every span; resonance points (``span`` set) and
    failed runs are left out."""
    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    model = forcing.model_for(circuit, forced.CONTINUUM_MODES, zeta, sprocket=forced.RUNNING_SPROCKET)
    sites = forcing.polygonal_sites_from_geometry()
    v = 3.0
    exact = np.abs(model.harmonic_amplitudes(v * params.MPH / sites.pitch_length_m, forcing.polygonal_phasors(sites))[0])
    running = [{"kind": "polygonal", "span": None, "speed_mph": v, "pitch_passing_hz": 6.8, "amplitude_m": list(exact)},
               {"kind": "polygonal", "span": 3, "speed_mph": 1.6, "pitch_passing_hz": 3.7, "amplitude_m": [1.0] * 5},
               {"error": "running track failed: test"}]
    rows = forced._fig9_sweep_rows(circuit, zeta, running)
    assert [r["span"] for r in rows] == [1, 2, 3, 4, 5]
    assert all(r["speed_mph"] == v and abs(r["error"]) < 1e-12 for r in rows)
    twice = [dict(running[0], amplitude_m=list(2 * exact))]
    assert all(r["error"] == pytest.approx(-0.5) for r in forced._fig9_sweep_rows(circuit, zeta, twice))


def test_bump_rows_clearance_is_the_data_clearance_minus_the_upward_peak(quick_result):
    rows = quick_result.tables["bump_peaks"].set_index("span")
    c = params.load_bump_course().hull_clearance_m
    assert np.all(rows["continuum_min_clearance_m"] <= c + 1e-12)
    assert np.all(rows["continuum_min_clearance_m"] >= c - rows["continuum_peak_m"] - 1e-12)


def test_energy_fraction_below_splits_two_sines():
    """2 Hz sine of amplitude 3 + 20 Hz sine of amplitude 1: variance fractions 9/10 and 1/10
    (Welch, Hann, 10 s segments of a 60 s signal: leakage < 1e-3 of the split)."""
    t = np.arange(0.0, 60.0, 1e-3)
    x = 3.0 * np.sin(2 * np.pi * 2.0 * t) + np.sin(2 * np.pi * 20.0 * t + 0.3)
    assert forced.energy_fraction_below(t, x, 5.0) == pytest.approx(0.9, abs=2e-3)


def test_paper_claim_values_are_published(quick_result):
    r = quick_result.results
    assert r["bump_span3_peak_m"]["continuum"] > 0
    e = r["bump_span3_energy_below_5hz"]
    assert e["split_hz"] == 5.0 and 0.0 <= e["continuum"] <= 1.0


def forced_members():
    from comparisons.studies.running import report_members
    return report_members(False)


def test_running_track_paths_of_the_full_study(monkeypatch):
    """The full-report branches that use the running track (Fig 9 points and sweep, the 90 s bump
    window, tension range, clearance wording), exercised with stand-in running results (the real
    runs take minutes): a bump stand-in equal to the continuum's own response gives e = 0."""
    circuit = params.load_circuit()
    state = {}

    def fake_running(cases, sweeper=None):
        out = []
        for c in cases:
            if c["kind"] == "polygonal":
                v = c.get("speed_mph", 2.0 + (c.get("span") or 0) * 0.5)
                out.append({"kind": "polygonal", "span": c.get("span"), "speed_mph": v, "pitch_passing_hz": 5.0,
                            "span_fundamental_hz": 5.0, "amplitude_m": [0.01] * 5, "tension_amplitude_n": [1e3] * 5,
                            "wall_time_s": 1.0})
            else:      # bump-course ensemble members, all equal to the continuum + 30 cm
                assert c["kind"] == "bump-member" and c["about"] == "running"
                hist = state["hist"]
                cont = forced.continuum_bump(circuit, hist, forced.CONTINUUM_MODES, 0.05)
                v = cont.midspan_transverse_m + 0.3      # +30 cm: a span above the hull clearance
                m = {"kind": "bump-member", "member": c["member"], "wall_time_s": 1.0,
                     "peak_m": np.abs(v).max(axis=1).tolist(), "rms_m": np.sqrt(np.mean(v ** 2, axis=1)).tolist(),
                     "tension_p01_n": [0.0] * 5, "tension_p99_n": [2e5] * 5,
                     "energy_below_5hz_fraction": [0.5] * 5,
                     "tension_min_n": [0.0] * 5, "tension_max_n": [2e5] * 5}
                if c["series_rate_hz"]:
                    m.update(time_s=hist.time_s.tolist(), midspan_transverse_m=v.tolist(),
                             tension_n=cont.dynamic_tension_n.tolist())
                out.append(m)
        return out

    real_bump = forced._bump

    def bump(ctx, circuit_, zeta):
        hist, cont = real_bump(ctx, circuit_, zeta)
        state["hist"] = hist
        return hist, cont

    monkeypatch.setattr(forced, "_bump", bump)
    monkeypatch.setattr(forced, "running_results", fake_running)
    monkeypatch.setattr(forced, "running_available", lambda: None)

    # quick mode runs only the short bump ensemble: run the full-mode branch (Fig 9 sweep) on short grids
    class _Ctx:
        quick = False
        sweeper = None
        progress = False
        results = {}

    monkeypatch.setattr(forced, "fig8_frequencies", lambda quick: np.linspace(0.0, 14.0, 141))
    monkeypatch.setattr(forced, "FIG9_POINTS", {True: 61, False: 61})
    monkeypatch.setattr(forced, "BUMP_DURATION_S", {True: 6.0, False: 6.0})
    r = forced.run(_Ctx())
    assert "fig9_multibody_sweep" in r.tables and len(r.tables["fig9_multibody_sweep"]) == 8 * 5
    assert {"bump", "bump_psd", "bump_zoom", "fig9"} <= set(r.figures)
    rows = r.tables["bump_peaks"].set_index("span")
    assert np.all(rows["multibody_min_clearance_m"] < 0)
    assert "negative: that span would strike the hull" in r.findings
    assert "station tensions range over 0.0-200 kN" in r.findings
    assert r.results["bump_span3_peak_m"]["multibody"] == pytest.approx(rows.loc[3, "multibody_window_peak_m"])
    # judged against the ensemble band (identical stand-in members: a zero-width band)
    assert r.results["bump_span3_peak_m"]["members"] == forced_members()
    assert set(rows["peak_verdict"]) <= {"inside band", "outside band"}
    assert "outside band by" in r.findings and "median" in r.findings


def test_running_track_comparisons_give_the_continuum_the_driven_sprocket():
    """Beside the running track the continuum has its driven sprocket (issue 15): the Fig 9 errors
    and same-speed column come from the driven model (its zeta(omega)), the paper's free-sprocket
    sweep stays in ``continuum_peak`` and ``paper_*``; on the bump course the window values come
    from the running-like response, the paper's stay as ``paper_window_*`` (exact bookkeeping)."""
    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    damping = {"frequency_hz": [3.7, 5.5, 7.6, 11.0], "damping_ratio": [0.05, 0.04, 0.03, 0.02]}
    v = np.linspace(0.5, 7.0, 61)
    pr = forcing.polygonal_response(circuit, v * params.MPH, forced.CONTINUUM_MODES, zeta, band_samples=2)
    running = [{"kind": "polygonal", "span": 5, "speed_mph": 4.8, "amplitude_m": [0.02] * 5}]
    rows = {r["span"]: r for r in forced._fig9_rows(circuit, zeta, v, pr, running, damping)}
    r5 = rows[5]
    driven = forcing.polygonal_response(circuit, v * params.MPH, forced.CONTINUUM_MODES, zeta, band_samples=2,
                                        sprocket="driven")
    assert (r5["continuum_at"], r5["continuum_peak"]) == forced.refined_peak(v, np.abs(pr.midspan_transverse_m[:, 4]))
    assert (r5["driven_continuum_at"], r5["driven_continuum_peak"]) == forced.refined_peak(
        v, np.abs(driven.midspan_transverse_m[:, 4]))
    assert r5["peak_error"] == forced.relative_error(r5["driven_continuum_peak"], 0.02)
    assert r5["paper_peak_error"] == forced.relative_error(r5["continuum_peak"], 0.02)
    like = forced.running_like_model(circuit, zeta, damping)
    assert like.sprocket == "driven"
    sites = forcing.polygonal_sites_from_geometry()
    assert r5["continuum_at_multibody_speed"] == forced.continuum_polygonal_amplitudes(like, sites, 4.8)[4]
    free = forced.running_like_model(circuit, zeta, damping, sprocket="free")
    assert r5["free_sprocket_at_multibody_speed"] == forced.continuum_polygonal_amplitudes(free, sites, 4.8)[4]
    # bump-course window: the running-like continuum against the multibody, the paper's kept beside it;
    # the running-like bump model is the boundary correction with the running track's conditions
    bump_cm = forced.running_like_bump_model(circuit, zeta, damping)
    real = bump_cm.realised
    assert bump_cm.model.sprocket == "driven" and real.sprocket == "driven"
    assert (real.k_u1, real.k_u5) == pytest.approx((0.313, -0.218), abs=1e-3)      # rolling (comparisons.realised)
    np.testing.assert_array_equal(bump_cm.model.damping_ratio, like.damping_ratio)
    hist = forced.bump_histories(forced.BUMP_DURATION_S[True])
    paper = forced.continuum_bump(circuit, hist)
    cont_like = forced.continuum_bump(circuit, hist, model=bump_cm)
    ref = forcing.roadarm_time_response(circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad,
                                        speed_m_s=hist.speed_m_s, alpha_front_accel_rad_s2=hist.alpha_front_accel_rad_s2,
                                        alpha_rear_accel_rad_s2=hist.alpha_rear_accel_rad_s2, corrections="boundary",
                                        realised=real, damping=zeta)
    # without zeta(omega) the prebuilt model is the boundary correction itself (its realised k_u, k_v map
    # the roadarm angles): equal to round-off
    cont5 = forced.continuum_bump(circuit, hist, model=forced.running_like_bump_model(circuit, zeta))
    scale = np.abs(ref.midspan_transverse_m).max()
    assert np.abs(cont5.midspan_transverse_m - ref.midspan_transverse_m).max() <= 1e-12 * scale
    assert not np.array_equal(ref.midspan_transverse_m, cont_like.midspan_transverse_m)
    mb = {"time_s": hist.time_s[hist.time_s <= 4.0], "midspan_transverse_m": paper.midspan_transverse_m[:, hist.time_s <= 4.0],
          "tension_n": paper.dynamic_tension_n[:, hist.time_s <= 4.0]}
    rows_b = {r["span"]: r for r in forced._bump_rows(hist, paper, mb, None, cont_like, "sprocket driven")}
    w = hist.time_s <= 4.0 + 1e-9
    for i, s in enumerate(forced.SPANS):
        assert rows_b[s]["continuum_window_peak_m"] == float(np.abs(cont_like.midspan_transverse_m[i, w]).max())
        assert rows_b[s]["paper_window_peak_m"] == float(np.abs(paper.midspan_transverse_m[i, w]).max())
        assert rows_b[s]["continuum_peak_m"] == float(np.abs(paper.midspan_transverse_m[i]).max())
        assert rows_b[s]["window_continuum"] == "sprocket driven"
