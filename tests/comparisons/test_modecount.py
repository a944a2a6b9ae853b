"""Checks of the mode-count study (comparisons/studies/modecount.py), quick settings.

References: the direct BVP solve is the continuum without truncation, so with the static
(residual-flexibility) correction the N-mode error against it must fall towards 0 as N grows;
hand-made tables for the criterion bookkeeping; JSON keys.
"""
import json

import numpy as np
import pandas as pd
import pytest

from comparisons.report import ReportContext
from comparisons.studies import modecount
from continuum.shared import params


@pytest.fixture(scope="module")
def quick_result():
    mp = pytest.MonkeyPatch()
    from comparisons.studies import forced
    mp.setitem(forced.FIG8_POINTS, True, 141)            # 0.1 Hz grid: enough for peaks/RMS of 5 % damping
    mp.setitem(modecount.POLYGONAL_POINTS, True, 66)
    mp.setitem(forced.BUMP_DURATION_S, True, 8.0)        # three obstacle passes
    try:
        yield modecount.run(ReportContext(quick=True, progress=False))
    finally:
        mp.undo()


def test_error_against_the_direct_solve_falls_towards_zero():
    circuit = params.load_circuit()
    counts, n20 = modecount.mode_counts(circuit)
    assert n20 == 12 and counts[-1] == 12 and counts[:2] == (1, 2)
    f = np.linspace(0.0, 14.0, 141)
    df = pd.DataFrame(modecount.harmonic_rows(circuit, 0.05, f, "longitudinal", counts, n20, None))
    worst = df.groupby("modes").apply(lambda g: np.max(np.maximum(g["peak_error"].abs(), g["rms_error"].abs())))
    assert worst.loc[1] > 0.3                 # one mode misses spans 1, 2, 4, 5 entirely
    assert worst.loc[12] < 1e-3               # modes above 20 Hz only add (f/f_j)^2-small content
    assert worst.loc[12] < worst.loc[8] < worst.loc[2]


def test_minimum_modes_bookkeeping():
    rows = []
    for n, e in ((1, 0.5), (2, 0.05), (3, 0.2), (4, 0.01), (6, 0.0)):
        rows.append({"input": "x", "speed_mph": None, "span": 1, "modes": n, "reference": "r", "peak_error": e,
                     "rms_error": -e})
    need = modecount.minimum_modes(pd.DataFrame(rows), (1, 2, 3, 4, 6))
    # 2 meets it but 3 does not: the count from which every larger one meets it is 4
    assert need["modes_needed"].tolist() == [4]


def test_peak_rms():
    p, r = modecount.peak_rms(np.array([[3.0, -1.0], [4.0, 1.0]]))
    assert p.tolist() == [4.0, 1.0]
    assert r.tolist() == pytest.approx([np.sqrt(12.5), 1.0])


def test_json_rows_follow_the_criterion(quick_result):
    res = json.loads(json.dumps(quick_result.results, allow_nan=False))
    rows = res["two_modes_suffice"]
    assert rows
    for r in rows:
        assert set(r) == {"input", "speed_mph", "span", "reference", "peak_error", "rms_error", "suffices"}
        assert r["reference"] in ("multibody", "converged continuum")
        assert r["suffices"] == (abs(r["peak_error"]) <= 0.1 and abs(r["rms_error"]) <= 0.1)
    inputs = {r["input"] for r in rows}
    assert {"harmonic front-roadwheel longitudinal", "harmonic front-roadwheel transverse", "polygonal"} <= inputs
    harmonic = [r for r in rows if r["input"].startswith("harmonic")]
    assert all(r["speed_mph"] is None for r in harmonic)
    # span 3 is dominated by the fundamental: two modes carry its Fig 8 response (vs the direct solve)
    s3 = [r for r in rows if r["input"] == "harmonic front-roadwheel longitudinal" and r["span"] == 3
          and r["reference"] == "converged continuum"]
    assert s3[0]["suffices"]


def test_subset_model_keeps_all_or_drops_quasi_statically():
    """All modes kept: the model itself; a dropped mode leaves its quasi-static part (the response
    at 0 Hz is unchanged, and far below the dropped mode the change is small)."""
    from comparisons.studies.modecount import subset_model
    from continuum import forcing
    m = forcing.model_for(params.load_circuit(), 6, 0.05)
    f = np.array([0.0, 1.0, 3.7, 9.0])
    assert np.array_equal(subset_model(m, range(6)).frequency_response(f), m.frequency_response(f))
    sub = subset_model(m, [0, 1, 2, 3, 4])
    h, hs = m.frequency_response(f), sub.frequency_response(f)
    assert np.allclose(hs[0], h[0], rtol=1e-12, atol=1e-15)
    assert sub.mode_count == 5 and sub.acceleration_output.shape == m.acceleration_output.shape


def test_modes_needed_picks_the_modes_that_carry_each_span():
    """Synthetic evaluate: span 0 is carried by mode 2 alone, span 1 by modes 0 and 3 equally."""
    from comparisons.studies.modecount import modes_needed
    weights = np.array([[0.01, 1.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])   # (mode, span)

    def evaluate(sel):
        a = 1.0 + weights[list(sel)].sum(axis=0)
        return a, a
    need = modes_needed(evaluate, [0, 1, 2, 3])
    assert need[0][0] == (2,)
    assert need[1][0] == (0, 3)


def test_bump_engagement_says_why_it_is_missing(quick_result):
    """Without the forced study's engagement range (here: modecount run alone) the results carry the
    engagement check as not measured, with the reason, and no invented numbers."""
    eng = quick_result.results["modecount"]["bump_engagement"]
    assert eng["not_measured"] and eng["spans"] == {} and eng["modes"] == modecount.TWO_MODES
