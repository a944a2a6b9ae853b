"""The Fig 9 verdicts against the running track with the reference's engagement-model uncertainty
(comparisons.studies.forced.engagement_*, paper_reproduction, summary): the band rule, the labels,
the not-measured path and the unchanged ±2 % columns, from stand-in results (no running-track
simulation: the real sections take minutes)."""
import math

import numpy as np
import pytest

from comparisons.report import ReportContext, StudyResult
from comparisons.studies import contact_sensitivity as cs
from comparisons.studies import forced
from comparisons.studies import paper_reproduction as pr
from comparisons import summary as sm

SEATS = "seats (no-slip ties)"


def sensitivity_records():
    """A stand-in of results["running_contact_sensitivity"]["fig9"]: change_vs_nominal per variant
    and speed (the nominal is 0; one failed run is NaN)."""
    changes = {4.2: {"stiffness x0.3": 0.74, "nominal": 0.0, "stiffness x3": 0.26, "friction -50 %": 0.011,
                     "friction +50 %": 0.018, SEATS: 0.62},
               11.0: {"stiffness x0.3": 0.42, "nominal": 0.0, "stiffness x3": 0.41, "friction -50 %": math.nan,
                      "friction +50 %": 0.012, SEATS: 0.59}}
    return {"fig9": [{"speed_mph": v, "variant": n, "engagement": "seats" if n == SEATS else "contact",
                      "change_vs_nominal": c} for v, by in changes.items() for n, c in by.items()]}


@pytest.fixture
def spread():
    return forced.engagement_spread(sensitivity_records())


# ============================================================================= the band rule
def test_spread_is_the_largest_change_per_speed_over_every_engagement_variant(spread):
    assert spread["not_measured"] is None
    by = {b["speed_mph"]: b for b in spread["by_speed"]}
    assert sorted(by) == [4.2, 11.0]
    assert by[4.2]["fraction"] == pytest.approx(0.74) and by[4.2]["variant"] == "stiffness x0.3"
    assert by[11.0]["fraction"] == pytest.approx(0.59) and by[11.0]["variant"] == SEATS     # the seats count
    assert by[4.2]["variants"] == 5 and by[11.0]["variants"] == 4     # nominal and the failed run left out


def test_band_fraction_comes_from_the_nearest_sensitivity_speed(spread):
    near = forced.engagement_band_fraction
    assert near(spread, 1.2)["sensitivity_speed_mph"] == 4.2 and near(spread, 1.2)["fraction"] == pytest.approx(0.74)
    assert near(spread, 9.0)["sensitivity_speed_mph"] == 11.0 and near(spread, 9.0)["fraction"] == pytest.approx(0.59)
    assert near(spread, 30.0)["fraction"] == pytest.approx(0.59)
    tie = near(spread, 7.6)                                       # equidistant: the larger of the two
    assert tie["fraction"] == pytest.approx(0.74) and tie["variant"] == "stiffness x0.3"
    assert near(spread, float("nan")) is None and near(None, 4.2) is None


def _amplitude_records(amp):
    def rec(name, a):
        r = {"speed_mph": 4.2, "variant": name, "engagement": "seats" if name == SEATS else "contact",
             "change_vs_nominal": 0.0 if name == "nominal" else max(abs(x - y) for x, y in zip(a, amp["nominal"])) / 17}
        r.update({f"amplitude_span{i}_m": 1e-3 * x for i, x in enumerate(a, start=1)})
        return r
    return [rec(n, a) for n, a in amp.items()]


AMP = {"nominal": [16, 6, 2, 3, 17], "stiffness x0.3": [30, 6, 2, 3, 18], SEATS: [10, 5, 1, 3, 20]}


def test_spread_is_centred_on_the_production_engagement_contact():
    """The Fig 9 runs are the production engagement's (data/running.toml: contact): the spread is
    each other build's distance from the contact nominal (the seats count as a build)."""
    got = forced.engagement_spread({"fig9": _amplitude_records(AMP)}, production="contact")
    b = got["by_speed"][0]
    assert got["production"] == "contact" and b["reference"] == "contact nominal" and b["variants"] == 2
    assert b["fraction"] == pytest.approx(14 / 17) and b["variant"] == "stiffness x0.3"    # not 20/20
    default = forced.engagement_spread({"fig9": _amplitude_records(AMP)})
    from multibody.running import load_running_parameters
    assert default["production"] == load_running_parameters().engagement


def test_spread_is_centred_on_the_seats_when_they_are_the_production_engagement():
    """With the seats as the production engagement the spread is each contact build's distance from
    the seats (the contact nominal counts as a build), not from the contact nominal."""
    got = forced.engagement_spread({"fig9": _amplitude_records(AMP)}, production="seats")["by_speed"][0]
    assert got["reference"] == "seats" and got["variants"] == 2
    assert got["fraction"] == pytest.approx(20 / 20) and got["variant"] == "stiffness x0.3"   # not 14/17
    two = {k: AMP[k] for k in ("nominal", SEATS)}
    only_nominal = forced.engagement_spread({"fig9": _amplitude_records(two)}, production="seats")
    assert only_nominal["by_speed"][0]["fraction"] == pytest.approx(6 / 20)
    with pytest.raises(Exception, match="production engagement"):
        forced.engagement_spread({"fig9": []}, production="glue")


def test_band_is_never_narrower_than_the_phase_band():
    tiny = forced.engagement_spread({"fig9": [{"speed_mph": 4.2, "variant": "friction +50 %",
                                               "change_vs_nominal": 0.005}]})
    assert forced.engagement_band_fraction(tiny, 4.2)["fraction"] == forced.FIG9_RELATIVE_BAND


def test_spread_from_the_real_contact_sensitivity_table():
    """The column names forced reads are the ones the contact-sensitivity section writes."""
    def flat(case):
        ks, seats = case["stiffness_factor"], case.get("engagement") == "seats"
        return dict(speed_mph=case["speed_mph"], engagement=case.get("engagement", "contact"), stiffness_factor=ks,
                    friction_factor=case["friction_factor"], amplitude_m=[0.01 * ks, 0.02, 0.03, 0.01,
                                                                         0.005 + (0.006 if seats else 0.0)])
    cases = cs.fig9_cases()
    df = cs.fig9_table(cases, [flat(c) for c in cases])
    ctx = ReportContext(quick=False, progress=False)
    ctx.results[forced.CONTACT_SENSITIVITY_STUDY] = StudyResult(cs.KEY, "t", results={cs.KEY: {
        "fig9": df.to_dict("records")}})
    got = forced.engagement_spread(forced.contact_sensitivity_results(ctx))
    assert [b["fraction"] for b in got["by_speed"]] == pytest.approx([0.02 / 0.03] * len(cs.FIG9_SPEEDS_MPH))
    assert {b["variant"] for b in got["by_speed"]} == {"stiffness x3"}
    assert "judges its Fig 9 verdicts against the running track also against this spread: the largest change per " \
           "speed, ±66.7 % at 4.2 mph [stiffness x3]" in cs.engagement_use_sentence(df)


# ============================================================================= labels
def test_verdict_labels_and_band_edges(spread):
    band = forced.engagement_band_fraction(spread, 1.0)             # 0.74 from 4.2 mph
    amps = [0.01, 0.02, 0.1, 0.03, 0.04]                            # half-width 0.74 x 0.1 = 0.074
    inside = forced.engagement_columns(0.05, amps, 2, band)
    assert inside["engagement_verdict"] == forced.ENGAGEMENT_INSIDE == "inside engagement band"
    assert (inside["engagement_p05_m"], inside["engagement_p95_m"]) == pytest.approx((0.026, 0.174))
    assert inside["engagement_distance_m"] == 0.0 and inside["engagement_band_fraction"] == pytest.approx(0.74)
    assert inside["engagement_sensitivity_speed_mph"] == 4.2 and inside["engagement_variant"] == "stiffness x0.3"
    out = forced.engagement_columns(0.2, amps, 2, band)
    assert out["engagement_verdict"] == forced.ENGAGEMENT_OUTSIDE == "outside engagement band"
    assert out["engagement_distance_m"] == pytest.approx(0.026)
    assert forced.engagement_columns(0.05, None, 2, band)["engagement_verdict"] == "n/a"


def test_not_measured_path_says_why_and_invents_no_number():
    for sens, why in (({"skipped": "quick"}, "--quick"), (None, "did not run"),
                      ({"fig9": [{"speed_mph": 4.2, "variant": "stiffness x3", "change_vs_nominal": math.nan}]},
                       "no engagement variant")):
        sp = forced.engagement_spread(sens)
        assert sp["by_speed"] == [] and why in sp["not_measured"]
        assert forced.engagement_band_fraction(sp, 4.2) is None
        cols = forced.engagement_columns(0.05, [0.01] * 5, 0, forced.engagement_band_fraction(sp, 4.2))
        assert cols["engagement_verdict"] == forced.ENGAGEMENT_NOT_MEASURED == "engagement spread not measured"
        assert all(math.isnan(cols[k]) for k in ("engagement_p05_m", "engagement_p95_m", "engagement_band_fraction"))
        text = forced.engagement_sentence([], [], sp)
        assert "not measured in this run" in text and text.count(". ") == 0 and text.endswith(".")
    quick = ReportContext(quick=True, progress=False)
    quick.results[forced.CONTACT_SENSITIVITY_STUDY] = cs.run(quick)       # the real quick section, nothing run
    assert "--quick" in forced.engagement_spread(forced.contact_sensitivity_results(quick))["not_measured"]


def test_engagement_sentence_counts_both_verdicts(spread):
    rows9 = [{"same_speed_verdict": "outside band", "engagement_verdict": forced.ENGAGEMENT_INSIDE},
             {"same_speed_verdict": "inside band", "engagement_verdict": forced.ENGAGEMENT_INSIDE},
             {"same_speed_verdict": float("nan"), "engagement_verdict": "n/a"}]          # no run: not counted
    sweep = [{"verdict": "outside band", "engagement_verdict": forced.ENGAGEMENT_OUTSIDE}]
    text = forced.engagement_sentence(rows9, sweep, spread)
    assert "inside the ±2 % band, which covers only the sprocket-phase spread" in text
    assert "at 1 of 2 same-speed resonance (speed, span) points and 0 of 1 sweep" in text
    assert "engagement-model spread (±74 % at 4.2 mph [stiffness x0.3], ±59 % at 11 mph" in text
    assert "inside at 2 of 2 same-speed resonance points and 0 of 1 sweep points." in text


# ============================================================================= the ±2 % columns unchanged
def _without_engagement(rows):
    return [{k: v for k, v in r.items() if not k.startswith("engagement_")} for r in rows]


def _same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for k in x:
            assert (x[k] == y[k]) or (isinstance(x[k], float) and math.isnan(x[k]) and math.isnan(y[k])), k


def test_phase_band_columns_do_not_change_with_the_engagement_spread(spread):
    from comparisons.studies.running import verdict
    from continuum import forcing
    from continuum.shared import params
    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    amps = [0.004, 0.006, 0.003, 0.005, 0.02]
    running = [{"kind": "polygonal", "span": 5, "speed_mph": 4.8, "amplitude_m": amps, "simulated_s": 10.0},
               {"kind": "polygonal", "span": None, "speed_mph": 9.0, "pitch_passing_hz": 20.0, "amplitude_m": amps,
                "simulated_s": 10.0}]
    v = np.linspace(0.5, 7.0, 31)
    pol = forcing.polygonal_response(circuit, v * params.MPH, forced.CONTINUUM_MODES, zeta, band_samples=2)
    old9 = forced._fig9_rows(circuit, zeta, v, pol, running)
    new9 = forced._fig9_rows(circuit, zeta, v, pol, running, spread=spread)
    _same(_without_engagement(old9), _without_engagement(new9))
    r5 = new9[4]
    assert r5["same_speed_verdict"] == verdict(r5["continuum_at_multibody_speed"], forced.fig9_band(amps)[4])["verdict"]
    assert r5["band_fraction_of_largest_span"] == forced.FIG9_RELATIVE_BAND == 0.02
    assert r5["engagement_band_fraction"] == pytest.approx(0.74)          # 4.8 mph: nearest 4.2
    assert r5["engagement_p95_m"] == pytest.approx(0.02 + 0.74 * 0.02)
    assert old9[4]["engagement_verdict"] == forced.ENGAGEMENT_NOT_MEASURED
    assert new9[0]["engagement_verdict"] == "n/a"                          # span 1: no run at its resonance
    old_s = forced._fig9_sweep_rows(circuit, zeta, running)
    new_s = forced._fig9_sweep_rows(circuit, zeta, running, spread=spread)
    _same(_without_engagement(old_s), _without_engagement(new_s))
    assert [r["engagement_band_fraction"] for r in new_s] == pytest.approx([0.59] * 5)   # 9 mph: nearest 11
    for r in new_s:
        inside = r["engagement_p05_m"] <= r["continuum_amplitude_m"] <= r["engagement_p95_m"]
        assert r["engagement_verdict"] == (forced.ENGAGEMENT_INSIDE if inside else forced.ENGAGEMENT_OUTSIDE)
    assert forced.engagement_sentence(new9, new_s, spread).startswith("Fig 9 against the running track")


def test_contact_sensitivity_runs_before_forced():
    from comparisons.studies import ORDER
    assert ORDER.index("contact_sensitivity") < ORDER.index("forced") < ORDER.index("paper_reproduction")


# ============================================================================= paper reproduction, summary
AMAX = np.array([0.05, 0.04, 0.002, 0.045, 0.06])       # continuum resonant amplitude per span, m
MB = [0.03, 0.05, 0.02, 0.03, 0.04]                     # running track: span 2 largest, +50-67 % errors


def _claims(monkeypatch, sens):
    """The Fig 9 claims with stand-in forced results whose engagement band comes from ``sens``."""
    sp = forced.engagement_spread(sens)
    peaks = []
    for s in range(5):
        band = forced.engagement_band_fraction(sp, 4.0)
        peaks.append({"case": "fig9", "span": s + 1, "quantity": "midspan_transverse_m", "multibody_peak_m": MB[s],
                      **forced.engagement_columns(float(AMAX[s]), MB, s, band)})
    ctx = ReportContext(quick=False, progress=False)
    ctx.results["forced"] = StudyResult("forced", "f", results={"forced_peaks": peaks,
                                                                  "forced": {"fig9_engagement": sp}})
    monkeypatch.setattr(pr, "_fig9_maxima", lambda circuit: (AMAX, np.full(5, 3.0)))
    claims = pr._Claims()
    pr._fig9_claims(ctx, claims, None)
    return {c["claim"]: c for c in claims}


def test_fig9_disagreement_inside_the_engagement_band_is_not_firm(monkeypatch):
    c = _claims(monkeypatch, sensitivity_records())                       # band ±74 % of 0.05 m
    amp = c["Fig 9: resonant amplitudes 3.8-7.6 cm"]
    assert amp["reference_verdict"] == pr.WITHIN_ENGAGEMENT == "disagrees (within the reference's engagement uncertainty)"
    assert "all lie inside it" in amp["note"] and "20 % tolerance does not include that spread" in amp["note"]
    big = c["Fig 9: span 5 largest"]
    assert big["trackvib_multibody"] == 2 and big["reference_verdict"] == pr.WITHIN_ENGAGEMENT
    assert "span 5 can be the largest multibody span within it" in big["note"]
    assert c["Fig 9: span 3 very small"]["reference_verdict"] == "agrees"
    counts = pr.verdict_counts(list(c.values()))
    assert counts["reproduced_but_reference_disagrees"] == 0
    assert counts["reproduced_reference_disagrees_within_engagement"] == 2


def test_fig9_disagreement_outside_the_engagement_band_stays_firm(monkeypatch):
    narrow = {"fig9": [{"speed_mph": 4.2, "variant": "friction +50 %", "change_vs_nominal": 0.05}]}
    c = _claims(monkeypatch, narrow)                                      # band ±5 % of 0.05 m
    amp = c["Fig 9: resonant amplitudes 3.8-7.6 cm"]
    assert amp["reference_verdict"] == "disagrees" and "lies outside it" in amp["note"]
    assert c["Fig 9: span 5 largest"]["reference_verdict"] == "disagrees"


def test_fig9_reference_verdict_unchanged_when_the_spread_is_not_measured(monkeypatch):
    c = _claims(monkeypatch, {"skipped": "quick"})
    amp = c["Fig 9: resonant amplitudes 3.8-7.6 cm"]
    assert amp["reference_verdict"] == "disagrees"
    assert "engagement-model spread was not measured in this run (--quick" in amp["note"]


def test_scorecard_lists_the_within_engagement_claims_apart():
    ctx = ReportContext(quick=False, progress=False)
    rows = [{"claim": "a", "verdict": "reproduced", "reference_verdict": "disagrees"},
            {"claim": "Fig 9: span 5 largest", "verdict": "reproduced", "reference_verdict": pr.WITHIN_ENGAGEMENT},
            {"claim": "c", "verdict": "reproduced", "reference_verdict": "agrees"}]
    ctx.results["paper_reproduction"] = StudyResult("paper_reproduction", "p", results={
        "paper_reproduction": rows, "paper_reproduction_counts": pr.verdict_counts(rows)})
    counts = sm.scorecard_counts(ctx)
    assert counts["contradicted_claims"] == ["a"] and counts["within_engagement_claims"] == ["Fig 9: span 5 largest"]
    text = sm.scorecard_sentence(counts)
    assert "1 is contradicted by it (a), 1 more disagree only within the reference's engagement-model uncertainty, " \
           "so not firmly (Fig 9: span 5 largest)" in text


def test_validity_row_says_both_fig9_verdicts(spread):
    rows = [{"same_speed_verdict": "outside band", "engagement_verdict": forced.ENGAGEMENT_INSIDE},
            {"same_speed_verdict": "outside band", "engagement_verdict": forced.ENGAGEMENT_OUTSIDE},
            {"same_speed_verdict": "inside band", "engagement_verdict": forced.ENGAGEMENT_INSIDE}]
    text = sm.fig9_engagement_text(rows, spread)
    assert "1 of 3 spans inside the ±2 % band (the reference's phase spread only), 2 of 3 inside its " \
           "engagement-model spread (±74 % at 4.2 mph" in text
    assert "not measured in this run (--quick" in sm.fig9_engagement_text(rows, forced.engagement_spread({"skipped": "quick"}))
    assert sm.fig9_engagement_text([], spread) == ""


# ============================================================================= the bump course
def _bump_sensitivity():
    def build(p05, p95):
        return {"usable_members": 4, "spans": {str(s): {"peak_m": {"p05": p05 * s, "median": 0.5 * (p05 + p95) * s,
                                                                  "p95": p95 * s}} for s in range(1, 6)}}
    return {"bump": {"nominal": build(0.010, 0.011), "stiffness x3": build(0.015, 0.016), SEATS: build(0.030, 0.040)},
            "conditions": {"bump": {"window_s": 10.0}}}


def test_bump_engagement_range_spans_every_build_over_the_window():
    from types import SimpleNamespace
    t = np.linspace(0.0, 20.0, 2001)
    # the continuum peaks at 0.02 m inside the window and 0.5 m after it: only the window counts
    v = np.where(t <= 10.0, 0.02 * np.sin(t), 0.5)
    eng = forced.bump_engagement(_bump_sensitivity(), SimpleNamespace(time_s=t), SimpleNamespace(midspan_transverse_m=[v] * 5))
    assert eng["not_measured"] is None and eng["window_s"] == 10.0 and len(eng["builds"]) == 3
    s1, s3 = eng["spans"]["1"], eng["spans"]["3"]
    assert s1["low_m"] == pytest.approx(0.010) and s1["high_m"] == pytest.approx(0.040)
    assert s1["continuum_peak_m"] == pytest.approx(0.02, rel=1e-3) and s1["verdict"] == forced.ENGAGEMENT_INSIDE
    assert s3["low_m"] == pytest.approx(0.030) and s3["verdict"] == forced.ENGAGEMENT_OUTSIDE   # 0.02 < 0.03
    assert "span 3 2.0 cm outside [3.0, 12.0]" in forced.bump_engagement_text(eng)


def test_bump_engagement_not_measured_paths():
    from types import SimpleNamespace
    hist = SimpleNamespace(time_s=np.linspace(0.0, 20.0, 11))
    cont = SimpleNamespace(midspan_transverse_m=[np.zeros(11)] * 5)
    assert "--quick" in forced.bump_engagement({"skipped": "quick"}, hist, cont)["not_measured"]
    assert forced.bump_engagement(None, hist, cont)["not_measured"]
    assert forced.bump_engagement(_bump_sensitivity(), hist, None)["not_measured"]
    short = SimpleNamespace(time_s=np.linspace(0.0, 5.0, 11))              # course shorter than the window
    assert forced.bump_engagement(_bump_sensitivity(), short, cont)["not_measured"]


def test_bump_peak_claim_is_within_engagement_when_the_range_holds_it():
    eng_in = {"verdict": forced.ENGAGEMENT_INSIDE, "window_s": 10.0, "low_m": 0.016, "high_m": 0.124,
              "continuum_peak_m": 0.09}
    ref, note = pr._bump_engagement_reference("disagrees", "n", eng_in, True)
    assert ref == pr.WITHIN_ENGAGEMENT and "inside" in note and "1.6-12.4 cm" in note
    ref, _ = pr._bump_engagement_reference("disagrees", "n", dict(eng_in, verdict=forced.ENGAGEMENT_OUTSIDE), True)
    assert ref == "disagrees"
    assert pr._bump_engagement_reference("agrees", "n", eng_in, True)[0] == "agrees"
    ref, note = pr._bump_engagement_reference("disagrees", "n", {"not_measured": "--quick skips it"}, True)
    assert ref == "disagrees" and "not measured" in note
    assert pr._bump_engagement_reference("not run", "n", {}, False) == ("not run", "n")


# ============================================================================= two modes, bump course
def _range(spans):
    return {"window_s": 1.0, "not_measured": None,
            "spans": {str(s): {"low_m": lo, "high_m": hi} for s, (lo, hi) in spans.items()}}


def test_two_mode_continuum_against_the_engagement_range():
    """modecount.bump_engagement_two_modes: the 2-mode continuum beside the running track over the
    range's window, inside / outside per span; too short a course and a missing range say why."""
    from comparisons.studies import modecount as mc
    from continuum.shared import params
    circuit = params.load_circuit()
    hist = forced.truncated_histories(forced.bump_histories(None), 1.0)
    wide = mc.bump_engagement_two_modes(circuit, 0.05, hist, _range({s: (0.0, 1.0) for s in range(1, 6)}))
    assert wide["not_measured"] is None and wide["modes"] == 2 and wide["window_s"] == 1.0
    peaks = {s: d["continuum_peak_m"] for s, d in wide["spans"].items()}
    assert all(d["verdict"] == forced.ENGAGEMENT_INSIDE for d in wide["spans"].values())
    assert all(p > 0 for p in peaks.values())
    off = mc.bump_engagement_two_modes(circuit, 0.05, hist, _range(
        {s: (peaks[str(s)] * 1.01, peaks[str(s)] * 2) for s in range(1, 6)}))
    assert all(d["verdict"] == forced.ENGAGEMENT_OUTSIDE for d in off["spans"].values())
    # the same peaks as the forced study's continuum with two modes (one definition)
    v = forced.continuum_bump(circuit, hist, model=forced.running_like_bump_model(circuit, 0.05, modes=2))
    assert peaks["3"] == pytest.approx(float(np.abs(v.midspan_transverse_m[2]).max()), rel=1e-12)
    short = dict(_range({s: (0.0, 1.0) for s in range(1, 6)}), window_s=5.0)
    assert "shorter" in mc.bump_engagement_two_modes(circuit, 0.05, hist, short)["not_measured"]
    assert "did not run" in mc.bump_engagement_two_modes(circuit, 0.05, hist, None)["not_measured"]
    assert mc.bump_engagement_two_modes(circuit, 0.05, hist, {"not_measured": "--quick"})["not_measured"] == "--quick"


def test_two_modes_claim_reads_the_engagement_range():
    """'bump course: two modes suffice (span 3)': two modes missing the production ensemble but
    inside the engagement range is 'disagrees (within ...)'; outside stays 'disagrees'."""
    def eng(verdict):
        return {"modes": 2, "window_s": 10.0, "not_measured": None,
                "spans": {"3": {"continuum_peak_m": 0.05, "low_m": 0.016, "high_m": 0.124, "verdict": verdict}}}
    ref, note = pr._two_modes_engagement_reference("disagrees", eng(forced.ENGAGEMENT_INSIDE), "no")
    assert ref == pr.WITHIN_ENGAGEMENT and "1.6-12.4 cm" in note and "inside" in note
    ref, note = pr._two_modes_engagement_reference("disagrees", eng(forced.ENGAGEMENT_OUTSIDE), "no")
    assert ref == "disagrees" and "outside" in note
    assert pr._two_modes_engagement_reference("agrees", eng(forced.ENGAGEMENT_INSIDE), "yes")[0] == "agrees"
    ref, note = pr._two_modes_engagement_reference("disagrees", {"not_measured": "--quick skips it"}, "no")
    assert ref == "disagrees" and "not measured" in note and "--quick" in note
    assert pr._two_modes_engagement_reference("not run", None, None) == ("not run", "")


# ============================================================================= damping like for like
def test_matched_damping_pairs_modes_of_the_same_span():
    """forced.matched_damping: with the running track's mode labels and the continuum's span shares
    a continuum mode takes the zeta of the nearest multibody mode of its own span; a lower-run or
    longitudinal mode never lends its damping; without labels: nearest in frequency (old rule)."""
    mb = {"frequency_hz": [3.69, 6.90, 7.41, 7.61, 8.76, 10.51],
          "damping_ratio": [0.053, 0.060, 0.029, 0.191, 0.010, 0.054],
          "dominant": ["span3", "span2", "span3", "longitudinal", "lower run", "span1"]}
    f = 2 * np.pi * np.array([3.70, 7.34, 7.58, 9.0, 12.0])
    share = np.zeros((5, 5))
    share[0, 2] = share[1, 1] = share[2, 2] = share[3, 0] = share[4, 4] = 1.0    # spans 3, 2, 3, 1, 5
    z = forced.matched_damping(f, mb, share)
    assert z.tolist() == [0.053, 0.060, 0.029, 0.054, 0.054]    # span 5 has no mode: nearest span mode (10.51)
    assert forced.matched_damping(f, mb).tolist() == [0.053, 0.029, 0.191, 0.010, 0.054]
    assert forced.matched_damping(f, {k: v for k, v in mb.items() if k != "dominant"}, share).tolist() == \
        forced.matched_damping(f, mb).tolist()
