"""Paper reproduction: verdict rules, and the continuum-side claims computed from the model."""
import math

from comparisons.studies import paper_reproduction as pr


def test_verdict_rules():
    assert pr._verdict(3.75, 3.7) == "reproduced"            # 1.4 % < 3 %
    assert pr._verdict(3.9, 3.7) == "differs"                # 5.4 %
    assert pr._verdict(None, 3.7) == "not available"
    assert pr._verdict(math.nan, 3.7) == "not available"
    assert pr._in_range(0.05, 0.038, 0.076) == "reproduced" and pr._in_range(0.1, 0.038, 0.076) == "differs"


def test_standalone_run_computes_continuum_claims_and_marks_the_rest():
    from comparisons.report import ReportContext
    res = pr.run(ReportContext(quick=True, progress=False))
    rows = {r["claim"]: r for r in res.results["paper_reproduction"]}
    fund = rows["circuit fundamental"]
    assert abs(float(fund["trackvib_continuum"]) / 3.7 - 1) < 0.03 and fund["verdict"] == "reproduced"
    assert rows["Fig 9: span 5 largest"]["trackvib_continuum"] == 5
    assert rows["Fig 9: span 5 largest"]["reference_verdict"] == "not run"    # no forced study: no running track
    # without the other studies the dependent claims say so instead of inventing a value
    assert rows["massless track bandwidth below 3 Hz"]["verdict"] == "not available"
    assert rows["Table 1 measured f1"]["verdict"] == "not available"


def test_two_modes_claim_is_judged_on_truncation_with_the_multibody_beside_it():
    """'Two modes suffice' is a truncation claim: the verdict uses the converged-continuum rows;
    a failing multibody row (modelling error) shows in the multibody column, not in the verdict."""
    from comparisons.report import ReportContext, StudyResult
    rows = [{"input": "bump roadarm", "speed_mph": 11.0, "span": 3, "reference": "converged continuum",
             "peak_error": -0.0005, "rms_error": 1e-5, "suffices": True},
            {"input": "bump roadarm", "speed_mph": 11.0, "span": 3, "reference": "multibody",
             "peak_error": -0.28, "rms_error": 0.29, "suffices": False}]
    ctx = ReportContext(quick=True, progress=False)
    ctx.results["modecount"] = StudyResult("modecount", "m", findings="", results={"two_modes_suffice": rows})
    res = {r["claim"]: r for r in pr.run(ctx).results["paper_reproduction"]}
    row = res["bump course: two modes suffice (span 3)"]
    assert row["verdict"] == "reproduced" and row["trackvib_continuum"] == "yes" and row["trackvib_multibody"] == "no"
    rows[0]["suffices"] = False
    res = {r["claim"]: r for r in pr.run(ctx).results["paper_reproduction"]}
    assert res["bump course: two modes suffice (span 3)"]["verdict"] == "differs"
