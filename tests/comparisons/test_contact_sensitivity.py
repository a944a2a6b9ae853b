"""The report section running_contact_sensitivity (comparisons/studies/contact_sensitivity.py, issue 15):
its assembly with the running-track simulations replaced by deterministic stand-ins (the real runs
are minutes each), the quick path, and one tiny real flat-ground case."""
import json

import numpy as np
import pytest

from comparisons.report import ReportContext
from comparisons.studies import contact_sensitivity as cs
from comparisons.studies import running as rs


def fake_flat(case):
    """Stand-in of contact_sensitivity_case: amplitudes that depend on the variant's factors."""
    ks, kf = case["stiffness_factor"], case["friction_factor"]
    seats = case.get("engagement") == "seats"
    a = [0.01 * ks, 0.02, 0.03 * kf, 0.01, 0.005 + (0.006 if seats else 0.0)]
    return dict(speed_mph=case["speed_mph"], engagement=case.get("engagement", "contact"), stiffness_factor=ks,
                friction_factor=kf, amplitude_m=a, tension_amplitude_n=[1.0] * 5, mean_span_tension_n=6.2e4,
                idler_offset_m=0.067 + 0.001 * ks, static_tension_n=[6.2e4] * 5, time_step_s=5e-4,
                simulated_s=10.5, settle_time_s=4.5, window_s=6.0, wall_time_s=1.0)


#: per-variant bump peak of span 3, m, (members: value + 0.001 k); "friction -50 %" fails 3 of 4 members
PEAK3 = {"nominal": 0.10, "friction -50 %": 0.1, "stiffness x0.3": 0.101, "stiffness x3": 0.2, "friction +50 %": 0.1015,
         "seats (no-slip ties)": 0.12}


def fake_member(case):
    """Stand-in of bump_member: span 3 peak from PEAK3, others fixed; deterministic in the member."""
    k, name = int(case["member"]), case["variant"]
    if name == "friction -50 %" and k > 0:
        return {"member": k, "error": "Newton did not converge at t = 5.2 s"}
    p3 = PEAK3[name] + 0.001 * k
    vals = {"peak_m": [0.05, 0.02, p3, 0.03, 0.04], "rms_m": [0.01] * 5, "tension_p01_n": [1e3] * 5,
            "tension_p99_n": [1.0e5 + 1e3 * k] * 5, "energy_below_5hz_fraction": [0.9] * 5}
    return {"member": k, **vals, "time_step_s": 5e-4, "settle_time_s": 4.5, "duration_s": 2.0,
            "simulated_s": 6.5 + 0.01 * k, "wall_time_s": 1.0}


class Hist:
    speed_m_s = 4.9
    time_s = np.linspace(0.0, 2.0, 11)
    alpha_front_rad = alpha_rear_rad = alpha_front_rate_rad_s = alpha_rear_rate_rad_s = np.zeros(11)


@pytest.fixture
def stand_ins(monkeypatch):
    monkeypatch.setattr(rs, "contact_sensitivity_case", fake_flat)
    monkeypatch.setattr(rs, "bump_member", fake_member)
    monkeypatch.setattr(cs, "bump_histories", lambda course_s=None: Hist())
    monkeypatch.setattr(cs, "BUMP_MEMBERS", 4)


@pytest.fixture
def section(stand_ins):
    return cs.run(ReportContext(quick=False, progress=False))


def test_fig9_rows_per_variant_and_speed_with_the_seats_reference(section):
    df = section.tables["fig9"]
    names = [v[0] for v in rs.CONTACT_VARIANTS] + [rs.SEATS_REFERENCE[0]]
    for v in cs.FIG9_SPEEDS_MPH:
        assert list(df[df["speed_mph"] == v]["variant"]) == names
    seats = df[df["engagement"] == "seats"]
    assert len(seats) == len(cs.FIG9_SPEEDS_MPH) and set(seats["variant"]) == {rs.SEATS_REFERENCE[0]}
    ch = dict(zip(df["variant"], df["change_vs_nominal"]))
    assert ch["nominal"] == 0.0
    assert ch["stiffness x3"] == pytest.approx(0.02 / 0.03)         # span 1: 0.03 - 0.01 over the largest 0.03
    assert ch["friction -50 %"] == pytest.approx(0.015 / 0.03)
    assert ch[rs.SEATS_REFERENCE[0]] == pytest.approx(0.006 / 0.03)   # the seats are not mistaken for the nominal
    assert dict(zip(df["variant"], df["verdict"]))["nominal"] == "inside band"
    assert dict(zip(df["variant"], df["verdict"]))["stiffness x3"] == "outside band"
    assert np.allclose(df["idler_offset_m"], 0.067 + 0.001 * df["stiffness_factor"])
    f = section.results[cs.KEY]["fig9_finding"]
    assert f["largest_variant"]["variant"] == "stiffness x3"
    assert f["seats"]["change_vs_nominal"] == pytest.approx(0.2)


def test_bump_verdicts_against_the_nominal_band(section):
    stats = section.results[cs.KEY]["bump"]
    nom = stats["nominal"]["spans"]["3"]["peak_m"]
    assert nom["median"] == pytest.approx(0.1015) and nom["p05"] < 0.1015 < nom["p95"]
    dfb = section.tables["bump"].set_index(["variant", "span"])
    assert dfb.loc[("stiffness x0.3", 3), "peak_verdict"] == "inside band"      # 0.1025 in [0.10015, 0.10285]
    assert dfb.loc[("stiffness x3", 3), "peak_verdict"] == "outside band"
    hi = nom["p95"]
    assert dfb.loc[("stiffness x3", 3), "peak_distance_m"] == pytest.approx(0.2015 - hi)
    assert dfb.loc[("stiffness x3", 3), "peak_change_vs_nominal_fraction"] == pytest.approx(0.2015 / 0.1015 - 1)
    assert dfb.loc[("nominal", 3), "peak_verdict"] == "inside band"
    for key in rs.ENSEMBLE_KEYS:                     # every ensemble output in the CSV
        base, unit = key.rpartition("_")[0], "_" + key.rpartition("_")[2]
        assert f"{base}_median{unit}" in dfb.columns and f"{base}_p95{unit}" in dfb.columns
    fb = section.results[cs.KEY]["bump_finding"]["peak"]
    assert fb["largest_variant"]["variant"] == "stiffness x3"
    assert fb["largest_variant"]["change_of_largest"] == pytest.approx(0.1 / 0.1015)
    assert fb["seats"]["change_of_largest"] == pytest.approx(0.02 / 0.1015)
    assert "stiffness x3" in section.results[cs.KEY]["finding"]["bump"]


def test_variant_with_too_few_members_is_missing_with_its_reason(section):
    v = section.results[cs.KEY]["bump"]["friction -50 %"]
    assert v["usable_members"] == 1 < rs.MIN_USABLE and "spans" not in v
    assert "only 1 of 4 members usable" in v["missing"] and "Newton did not converge" in v["missing"]
    assert [f["member"] for f in v["failed"]] == [1, 2, 3]
    rows = section.tables["bump"]
    mine = rows[rows["variant"] == "friction -50 %"]
    assert len(mine) == 5 and mine["peak_median_m"].isna().all() and (mine["peak_verdict"] == "n/a").all()
    assert "friction -50 %" in section.summary and "friction -50 %: statistics missing" in section.findings


def test_results_are_json_and_carry_their_conditions(section):
    res = section.results[cs.KEY]
    text = json.dumps(res, allow_nan=False)
    assert "NaN" not in text
    cond = res["conditions"]
    assert cond["bump"]["members"] == 4 and cond["bump"]["time_step_s"] == 5e-4
    assert cond["bump"]["lead_in_s"] == 4.5 and cond["fig9"]["settle_discarded_s"] == 4.5
    assert "N = 4 members" in res["finding"]["bump"] and "band = 5-95 %" in res["finding"]["bump"]
    assert set(res["finding"]) == {"fig9", "bump"}
    assert section.captions.keys() == section.figures.keys() and "Look at" in section.captions["contact_sensitivity"]
    ov = section.tables["overview"].set_index("variant")
    assert ov.loc["friction -50 %", "usable_members"] == "1 of 4"
    assert ov.loc["stiffness x3", "fig9_change_11mph_fraction"] == pytest.approx(0.02 / 0.03)
    assert 2 <= section.summary.count(". ") + 1 <= 5


def test_failed_flat_run_is_reported_not_averaged():
    """A flat-ground case that failed keeps its row (NaN amplitudes, its error); with the nominal failed
    no change is computed at that speed."""
    cases = cs.fig9_cases((4.2,))
    results = [fake_flat(c) for c in cases]
    bad = [n for n, c in enumerate(cases) if c["variant"] == "stiffness x3"][0]
    results[bad] = {k: results[bad][k] for k in ("speed_mph", "engagement", "stiffness_factor", "friction_factor")}
    results[bad]["error"] = "static tensioner: no convergence"
    df = cs.fig9_table(cases, results)
    row = df[df["variant"] == "stiffness x3"].iloc[0]
    assert np.isnan(row["amplitude_span1_m"]) and np.isnan(row["change_vs_nominal"]) and row["verdict"] == "n/a"
    f = cs.fig9_finding(df)
    assert f["largest_variant"]["variant"] == "friction -50 %"
    assert "stiffness x3 at 4.2 mph (static tensioner: no convergence)" in cs.fig9_finding_text(f)
    nominal = [n for n, c in enumerate(cases) if c["variant"] == "nominal"][0]
    results[nominal] = dict(speed_mph=4.2, engagement="contact", stiffness_factor=1.0, friction_factor=1.0,
                            error="Newton did not converge")
    assert cs.fig9_table(cases, results)["change_vs_nominal"].isna().all()


def test_quick_runs_nothing(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("the quick report must not simulate")
    monkeypatch.setattr(cs, "run_all", boom)
    monkeypatch.setattr(cs, "bump_histories", boom)
    res = cs.run(ReportContext(quick=True, progress=False))
    assert res.results == {cs.KEY: {"skipped": "quick"}}
    assert "only in the full report" in res.summary and not res.figures and not res.tables
    assert f"{len(cs.fig9_cases()) + len(cs.variants()) * cs.BUMP_MEMBERS} running-track simulations" in res.summary
    json.dumps(res.results, allow_nan=False)


def test_section_is_in_the_report_order():
    from comparisons.studies import ORDER
    mod = cs.__name__.rpartition(".")[2]             # ORDER lists module names; the results key is KEY
    # before forced, which reads its engagement-model spread for the Fig 9 verdicts
    assert ORDER.index(mod) == ORDER.index("circuit") + 1 == ORDER.index("forced") - 1


def test_seats_case_refuses_contact_factors():
    from continuum.shared.errors import TrackvibError
    with pytest.raises(TrackvibError, match="stiffness_factor"):
        rs.contact_sensitivity_case({"speed_mph": 11.0, "stiffness_factor": 3.0, "friction_factor": 1.0,
                                     "engagement": "seats"})
    with pytest.raises(TrackvibError, match="engagement"):
        rs.contact_sensitivity_case({"speed_mph": 11.0, "stiffness_factor": 1.0, "friction_factor": 1.0,
                                     "engagement": "glue"})


def test_contact_overrides_scale_stiffness_damping_and_friction():
    from multibody.running import load_running_parameters
    p = load_running_parameters()
    o = rs.contact_overrides(3.0, 0.5)
    assert o["engagement"] == "contact"
    assert o["rim_contact_damping_n_s_per_m"] == 3.0 * p.rim_contact_damping_n_s_per_m
    assert o["tooth_contact_stiffness_n_per_m"] == 3.0 * p.tooth_contact_stiffness_n_per_m
    assert o["friction_coefficient"] == 0.5 * p.friction_coefficient


def test_real_contact_case_at_11_mph_is_short_and_complete():
    """One real flat-ground contact run (~10 s: 0.5 s ramp, 1 s settling, 4 pitch periods of window):
    the case returns amplitudes, its build's rest state and its conditions."""
    from continuum.shared.params import load_circuit
    r = rs.contact_sensitivity_case({"speed_mph": 11.0, "stiffness_factor": 1.0, "friction_factor": 1.0,
                                     "overrides": {"ramp_time_s": 0.5, "tensioner_lock_time_s": 0.0,
                                                   "settle_time_s": 1.0, "window_min_s": 0.3}})
    assert "error" not in r, r.get("error")
    assert r["engagement"] == "contact" and r["time_step_s"] == 5e-4 and r["settle_time_s"] == 1.0
    a = np.asarray(r["amplitude_m"])
    assert a.shape == (5,) and np.all(np.isfinite(a)) and np.all(a > 0) and a.max() < 0.05
    p0 = load_circuit().static_tension_n
    assert np.mean(r["static_tension_n"]) == pytest.approx(p0, rel=0.01)
    assert abs(r["idler_offset_m"]) < 0.15                     # within the tensioner travel
    assert r["window_s"] >= 4 / (11.0 * 0.44704 / 0.1975) * 0.99 and r["simulated_s"] > r["settle_time_s"]


def test_bump_members_measure_what_the_forced_ensemble_measures():
    """The engagement range and the production ensemble share one definition: every bump member of
    this section is about the pre-bump running mean (``about="running"``, as the forced section's
    ensemble), each build with its own overrides, the seats with theirs."""
    from comparisons.studies import forced
    hist = forced.SimpleHistories(forced.truncated_histories(forced.bump_histories(None), 0.5), cs.HISTORY_EVERY)
    cases = cs.bump_cases(hist, members=2)
    assert cases and all(c["about"] == "running" for c in cases)
    assert {c["variant"] for c in cases} == {v[0] for v in cs.variants()}
    seats = [c for c in cases if c["engagement"] == "seats"]
    assert seats and all(dict(c["overrides"])["engagement"] == "seats" for c in seats)
