"""The rendered quick report: summary first, two verdicts, Fig 7 / Fig 10 with captions,
provenance metadata, tables a script can read, terminal output and help texts (issue 17)."""
import csv
import json
import re

import pytest

from comparisons import provenance, report
from comparisons.studies.paper_reproduction import WITHIN_ENGAGEMENT

#: Column-name endings that carry a unit: such a column must parse as numbers.
UNIT_SUFFIXES = ("_m", "_n", "_hz", "_s", "_mph", "_rad", "_nm_per_rad", "_m_s2_per_n", "_kg", "_deg", "_fraction",
                 "_ratio")


#: the quick report's multibody bump ensemble shortened for this test (documented parameters of
#: comparisons.studies.running; the same as tests/comparisons/test_forced_study.py: cached members shared)
TEST_QUICK_MEMBERS, TEST_QUICK_WINDOW_S = 3, 1.5


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    from comparisons.studies import running as running_study
    out = tmp_path_factory.mktemp("rep") / "r"
    mp = pytest.MonkeyPatch()
    mp.setitem(running_study.REPORT_MEMBERS, True, TEST_QUICK_MEMBERS)
    mp.setitem(running_study.REPORT_WINDOW_S, True, TEST_QUICK_WINDOW_S)
    try:
        summary = report.make_report(out, quick=True, progress=False, command="trackvib report --quick --out r")
    finally:
        mp.undo()
    return out, summary


def test_running_track_rows_carry_their_conditions(quick_report):
    """Every multibody running number (validity row, headline, forced section) states N members, dt,
    simulated duration, the lead-in discarded and its 5-95 % band (issue 14 item 6)."""
    out, _ = quick_report
    res = json.loads((out / "results.json").read_text())
    from continuum.shared.params import MPH, load_bump_course
    from multibody import running as rn
    dt = rn.production_time_step_s(rn.load_running_parameters(), load_bump_course().speed_mph * MPH)
    fields = (f"N = {TEST_QUICK_MEMBERS} members", f"dt = {dt:g} s", "s simulated", "s lead-in discarded",
              "band = 5-95 %")
    bump = next(r for r in res["summary"]["validity"] if r["key"] == "bump")
    head = next(h for h in res["summary"]["headlines"] if h["quantity"].startswith("bump-course"))
    page = (out / "index.html").read_text()
    forced = page[page.index(">Forced response"):]
    for text in (bump["conditions"], head["uncertainty"], forced):
        for word in fields:
            assert word in text, (word, text[:300])
    assert "±30 %" not in page and "30 % band" not in page          # the old fixed band is gone
    # the table of the bump numbers carries them per row
    with open(out / "tables" / "forced_bump_peaks.csv") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        assert int(r["ensemble_members"]) == TEST_QUICK_MEMBERS and float(r["multibody_time_step_s"]) == dt   # the 11 mph step
        assert float(r["multibody_lead_in_discarded_s"]) == 4.5 and float(r["multibody_simulated_s"]) > 4.5
        assert r["band_percentiles"] == "5-95" and float(r["multibody_peak_p05_m"]) <= float(r["multibody_peak_p95_m"])


def test_summary_comes_first_with_the_validity_table(quick_report):
    out, _ = quick_report
    page = (out / "index.html").read_text()
    h2 = re.findall(r"<h2[^>]*>(.*?)</h2>", page)
    assert h2[0].startswith("Summary"), h2[:3]
    first = page.split("<h2", 2)[1]          # the summary section, up to the next heading
    assert "Validity" in first and "<table" in first and "Headline numbers" in first
    for row in ("test-span frequencies", "circuit natural frequencies", "Fig 8 harmonic", "Fig 9 polygonal",
                "bump course"):
        assert row in first, row
    res = json.loads((out / "results.json").read_text())
    # the corrected-continuum column carries the error budget's worst errors where it ran (circuit, Fig 8
    # in the quick report; the running-track rows need the multibody running track of the full report)
    validity = {r["key"]: r["corrected_continuum"] for r in res["summary"]["validity"]}
    for key in ("circuit", "fig8"):
        assert validity[key] == res["error_budget"]["validity"][key], key
    assert "worst |e|" in validity["circuit"] and "peak frequency" in validity["fig8"]
    assert 5 <= len(res["summary"]["headlines"]) <= 8
    assert all(isinstance(h["value"], (int, float)) for h in res["summary"]["headlines"])
    md = (out / "report.md").read_text()
    assert md.index("## Summary") < md.index("## Contents") < md.index("## Table 1")


def test_every_scorecard_row_has_both_verdicts(quick_report):
    out, _ = quick_report
    res = json.loads((out / "results.json").read_text())
    rows = res["paper_reproduction"]
    assert rows
    for r in rows:
        assert r["verdict"] in ("reproduced", "differs", "anomaly", "not available"), r
        assert r["reference_verdict"] in ("agrees", "disagrees", WITHIN_ENGAGEMENT, "by construction", "not run",
                                          "not available"), r
    by = {r["claim"]: r for r in rows}
    # Table 1 measured f3/f4: the continuum does not reproduce them; the chain's agreement is by construction
    assert by["Table 1 measured f3"]["verdict"] == "differs"
    assert by["Table 1 measured f4"]["reference_verdict"] == "by construction"
    # Fig 9 rows name the missing multibody run (quick) instead of leaving the column empty
    assert by["Fig 9: span 5 largest"]["reference_verdict"] == "not run"
    with open(out / "tables" / "paper_reproduction_claims.csv") as fh:
        cols = next(csv.reader(fh))
    assert "reproduced_by_continuum" in cols and "continuum_agrees_with_reference" in cols
    counts = res["paper_reproduction_counts"]
    assert counts["claims"] == len(rows)
    page = (out / "index.html").read_text()
    assert f"Paper-reproduction scorecard ({len(rows)} stated numbers)" in page


def test_fig7_and_fig10_with_captions(quick_report):
    out, _ = quick_report
    figs = {p.name for p in (out / "figures").iterdir()}
    assert {"circuit_fig7_continuum.png", "circuit_fig7_multibody.png", "forced_fig10_roadarm.png"} <= figs
    page = (out / "index.html").read_text()
    caps = dict(re.findall(r"<figcaption><b>Figure ([^<]+)\.</b> (.*?)</figcaption>", page))
    assert len(caps) == len(figs)
    for key in ("circuit/fig7_continuum", "circuit/fig7_multibody", "forced/fig10_roadarm"):
        assert "Look at" in caps[key] and "Fig" in caps[key], key
    assert all(len(c) > 40 for c in caps.values()), caps   # a sentence, not a file name
    assert "continuum_equivalent_dynamic" not in "".join(caps.values())


def test_metadata_and_provenance(quick_report):
    out, _ = quick_report
    meta = json.loads((out / "results.json").read_text())["metadata"]
    for key in ("command", "quick", "elapsed_s", "workers", "scheduler", "threads", "git_revision",
                "code_sha256", "inputs_sha256", "date"):
        assert key in meta, key
    assert meta["quick"] is True and meta["command"].startswith("trackvib report")
    assert isinstance(meta["elapsed_s"], float) and meta["elapsed_s"] > 0
    assert meta["git_revision"] != "unknown"
    threads = meta["threads"]       # a dict, not a sentence
    assert threads["name"] == "one-blas-thread" and set(threads["env"].values()) == {"1"}
    assert threads["pools"] and all(p["num_threads"] == 1 for p in threads["pools"])
    assert threads["workers"] == meta["workers"] and threads["scheduler"] == meta["scheduler"]
    assert len(meta["code_sha256"]) == 64 and len(meta["inputs_sha256"]) == 64
    assert all(len(r["sha256"]) == 64 for r in meta["inputs"])
    page = (out / "index.html").read_text()
    for word in ("quick", "command", "elapsed", "scheduler", "workers", "threads", "git revision", "exudyn"):
        assert word in page, word


def test_git_revision_of_a_non_editable_install(monkeypatch):
    """Without a checkout (site-packages), the revision setuptools-scm recorded at build time is used."""
    monkeypatch.setattr(provenance, "_checkout_revision", lambda: None)
    assert provenance.git_revision() != "unknown"


def test_tables_a_script_can_read(quick_report):
    out, _ = quick_report
    bad = []
    for path in sorted((out / "tables").glob("*.csv")):
        with open(path) as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            continue
        assert "at_unit" not in rows[0], path.name
        for col in rows[0]:
            if col.endswith(UNIT_SUFFIXES):
                for r in rows:
                    v = r[col]
                    if v == "":
                        continue
                    try:
                        float(v)
                    except ValueError:
                        bad.append((path.name, col, v))
    assert not bad, bad[:10]
    # the sensitivity tornado: one table per output unit, value columns named by their unit
    heads = {p.name: next(csv.reader(open(p))) for p in (out / "tables").glob("sensitivity_tornado_*.csv")}
    assert {"sensitivity_tornado_frequencies.csv", "sensitivity_tornado_peaks.csv"} <= set(heads)
    assert "value_low_hz" in heads["sensitivity_tornado_frequencies.csv"]
    assert "value_nominal_m" in heads["sensitivity_tornado_peaks.csv"]
    assert not any(c in ("value_low", "input_unit", "output_unit") for h in heads.values() for c in h)
    # results.json forced_peaks: every number key in one unit (no key in m or N / Hz or mph by row)
    peaks = json.loads((out / "results.json").read_text())["forced_peaks"]
    keys = {k for r in peaks for k in r}
    assert not keys & {"continuum_at", "continuum_peak", "multibody_at", "multibody_peak", "at_unit"}, keys
    tension = [r for r in peaks if r["case"] == "fig8" and r["quantity"] == "dynamic_tension_n"]
    assert tension and all("continuum_peak_n" in r and "continuum_peak_m" not in r for r in tension)
    assert all(isinstance(r[k], (int, float)) for r in peaks for k in r if k.endswith(UNIT_SUFFIXES) and r[k] is not None)
    page = (out / "index.html").read_text()
    assert "overflow-x:auto" in page
    assert "modecount_error_vs_modes.csv" in page                 # the long table is linked ...
    assert page.count("<tr>") < 700                               # ... not inlined


def test_terminal_prints_index_last(tmp_path, monkeypatch, capsys):
    from comparisons import cli
    from comparisons.commands import report as cmd

    fake = {"out": str(tmp_path), "index": str(tmp_path / "index.html"), "studies": ["a"], "missing": {},
            "elapsed_s": 1.0}
    monkeypatch.setattr(cmd, "make_report", lambda *a, **k: fake)
    assert cli.run(["report", "--out", str(tmp_path), "--workers", "1"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == str(tmp_path / "index.html")


def test_every_flag_has_help_with_default():
    from comparisons.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    missing = []
    for name, p in sub.choices.items():
        for a in p._actions:
            if not a.option_strings or a.dest == "help":
                continue
            switch = a.nargs == 0      # an on/off flag (--json, --quick): off unless given
            if not a.help or (not switch and "default" not in a.help and "required" not in a.help):
                missing.append(f"{name} {a.option_strings[0]}")
    assert not missing, missing


def test_fig9_and_bump_rows_take_the_multibody_running_track_when_present():
    """With running-track results in the forced study, the Fig 9 / bump rows get a reference verdict
    (full report), and the bump peak is judged against the ensemble band."""
    from comparisons.report import ReportContext, StudyResult
    from comparisons.studies import paper_reproduction as pr

    amp = {1: 0.075, 2: 0.049, 3: 0.02, 4: 0.046, 5: 0.2}       # span 5 far off, span 3 responds
    rows = [{"case": "fig9", "span": s, "quantity": "midspan_transverse_m", "continuum_peak_speed_mph": 1.0,
             "continuum_peak_m": 0.05, "multibody_peak_speed_mph": 1.0, "multibody_peak_m": a} for s, a in amp.items()]
    forced = {"forced_peaks": rows, "forced": {},
              "bump_span3_peak_m": {"continuum": 0.107, "continuum_same_window": 0.107, "multibody": 0.12,
                                    "multibody_band_m": [0.09, 0.12, 0.15], "members": 8, "verdict": "inside band"}}
    ctx = ReportContext(quick=True, progress=False)
    ctx.results["forced"] = StudyResult("forced", "f", results=forced)
    by = {r["claim"]: r for r in pr.run(ctx).results["paper_reproduction"]}
    assert by["Fig 9: span 5 largest"]["trackvib_multibody"] == 5
    assert by["Fig 9: span 5 largest"]["reference_verdict"] == "agrees"
    assert by["Fig 9: resonant amplitudes 3.8-7.6 cm"]["reference_verdict"] == "disagrees"
    assert by["Fig 11: span-3 peak about 5 in"]["reference_verdict"] == "agrees"


def test_fig11_ripple_with_a_multibody_run():
    import numpy as np
    from comparisons.studies import forced

    hist = forced.bump_histories(forced.BUMP_DURATION_S[True])
    cont = forced.continuum_bump(forced.params.load_circuit(), hist)
    t = np.arange(0, 10, 0.002)
    fpp = hist.speed_m_s / forced.params.load_circuit().track.pitch_length_m
    v = np.zeros((5, t.size))
    v[2] = 0.003 * np.sin(2 * np.pi * fpp * t) + 0.05 * np.sin(2 * np.pi * 3.7 * t)
    r = forced._ripple(hist, cont, {"time_s": t, "midspan_transverse_m": v})
    assert r["multibody_amplitude_m"] == pytest.approx(0.003, rel=0.05)
    assert r["continuum_amplitude_m"] < 0.1 * r["multibody_amplitude_m"]
    assert "multibody running track, whose pitches also ride over the rollers" in forced._ripple_text(r)
