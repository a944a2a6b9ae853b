"""Checks of the sensitivity study (comparisons/studies/sensitivity.py), quick settings.

References: an undamped natural frequency does not depend on the modal damping (exact); nearly
horizontal spans make the curvature K = rho g cos(theta)/P0 insensitive to +-2 deg; a resonance
peak dominated by one mode scales as 1/zeta (SDOF); a bending stiffness can only stiffen the chain.
"""
import json

import numpy as np
import pytest

from comparisons.report import ReportContext, StudyResult
from comparisons.studies import sensitivity
from continuum import forcing
from continuum.shared import params

KT = 2500.0


@pytest.fixture(scope="module")
def quick_result():
    from comparisons.studies import forced
    mp = pytest.MonkeyPatch()
    mp.setitem(forced.BUMP_DURATION_S, True, 8.0)
    mp.setitem(sensitivity.FIG9_POINTS, True, 131)
    ctx = ReportContext(quick=True, progress=False)
    # k_t as the Table 1 study would hand it over (saves the identification here)
    ctx.results["table1"] = StudyResult("table1", "t", results={"identified_bending_stiffness_nm_per_rad": KT,
                                                                "identified_span_length_m": 1.55})
    try:
        yield sensitivity.run(ctx)
    finally:
        mp.undo()


def _row(df, output, inp, model=None):
    d = df[(df["output"] == output) & (df["input"] == inp)]
    if model is not None:
        d = d[d["model"] == model]
    assert len(d) == 1, (output, inp, model)
    return d.iloc[0]


def _all_rows(result):
    import pandas as pd
    return pd.DataFrame(result.results["sensitivity"])


def test_tables_one_unit_per_column(quick_result):
    """The CSV tables: one per output unit, every row of the study in exactly one, value columns
    named by their unit and numeric, the input ends split by input unit (NaN where another unit)."""
    rows = _all_rows(quick_result)
    tables = quick_result.tables
    assert set(tables) <= {name for name, _ in sensitivity.UNIT_TABLES} and "tornado" not in tables
    assert sum(len(t) for t in tables.values()) == len(rows)
    suffix = {"tornado_frequencies": "hz", "tornado_peaks": "m", "tornado_errors": "fraction",
              "tornado_wavelength": "ratio"}
    for name, t in tables.items():
        for end in ("low", "nominal", "high"):
            assert t[f"value_{end}_{suffix[name]}"].dtype.kind == "f", name
        assert not any(c in t.columns for c in ("value_low", "input_unit", "output_unit", "low", "high"))
        inputs = [c for c in t.columns if c.startswith("input_low_")]
        # every row has its input ends in exactly one unit column pair
        assert (t[inputs].notna().sum(axis=1) == 1).all(), name
    r = tables["tornado_peaks"].set_index(["output", "input", "model"]).loc[
        ("Fig 8 span-3 peak (m)", "modal damping", "continuum")]
    assert (r["input_low_ratio"], r["input_high_ratio"]) == sensitivity.DAMPING_RANGE
    assert r["change_low_fraction"] == pytest.approx(r["value_low_m"] / r["value_nominal_m"] - 1, rel=1e-12)


def test_json_rows(quick_result):
    res = json.loads(json.dumps(quick_result.results, allow_nan=False))
    rows = res["sensitivity"]
    assert len(rows) >= 20
    for r in rows:
        assert set(r) == {"input", "input_low", "input_high", "input_unit", "output", "output_unit", "value_low",
                          "value_nominal", "value_high", "model", "note"}
        assert isinstance(r["input_low"], (int, float)) and isinstance(r["input_high"], (int, float))
    assert {r["input"] for r in rows} == {"pitch length", "test-span length", "span inclinations",
                                          "bushing bending k_t", "modal damping"}
    assert res["sensitivity_details"]["bending_stiffness_identified_nm_per_rad"] == KT


def test_fundamental_ignores_damping_and_barely_moves_with_inclination(quick_result):
    df = _all_rows(quick_result)
    f1 = forcing.circuit_basis(params.load_circuit(), 1).frequencies_rad_s[0] / (2 * np.pi)
    damp = _row(df, "circuit fundamental (Hz)", "modal damping", "continuum")
    assert damp["value_nominal"] == pytest.approx(f1, rel=1e-9)
    assert damp["value_low"] == damp["value_nominal"] == damp["value_high"]
    incl = _row(df, "circuit fundamental (Hz)", "span inclinations", "continuum")
    # the spans are within ~10 deg of horizontal: cos changes by < 0.6 % and K enters the
    # symmetric modes only through lambda^2 ~ K^2: well below 0.5 %
    assert abs(incl["value_high"] / incl["value_nominal"] - 1) < 5e-3
    assert abs(incl["value_low"] / incl["value_nominal"] - 1) < 5e-3


def test_fig8_peak_scales_as_one_over_damping(quick_result):
    df = _all_rows(quick_result)
    r = _row(df, "Fig 8 span-3 peak (m)", "modal damping", "continuum")
    # SDOF resonance peak ~ 1 / (2 zeta sqrt(1 - zeta^2)): ratio 0.07/0.03 = 2.33 (+ small static part)
    assert r["value_low"] / r["value_high"] == pytest.approx(0.07 / 0.03, rel=0.1)
    assert r["value_low"] > r["value_nominal"] > r["value_high"]


def test_bending_stiffness_stiffens_the_multibody(quick_result):
    df = _all_rows(quick_result)
    r = _row(df, "test-span f4 error e (continuum/multibody - 1)", "bushing bending k_t")
    # a stiffer chain raises f_multibody: e = f_c / f_mb - 1 falls
    assert r["value_high"] < r["value_low"] < 0
    d = df[(df["output"] == "circuit fundamental (Hz)") & (df["input"] == "bushing bending k_t")]
    if len(d):
        assert d.iloc[0]["value_high"] > d.iloc[0]["value_low"]
    lam = _row(df, "lambda/L_pitch at 10 % error (dispersion law)", "bushing bending k_t")
    assert lam["value_high"] > lam["value_low"] > 1.0     # bending moves the 10 % crossing to longer lambda
