"""Reference checks of the accuracy-vs-lambda study and the dispersion law (comparisons/dispersion_law.py).

References: the taut string and the beam-string (small-x limits of the law, closed forms), the
exudyn chain with 1e4-times stiffer bushings (where the law is exact to ~T/(k p)), hand-computed
crossings of a power law, and the law's own crossing from dense samples.
"""
import math

import numpy as np
import pytest

from comparisons import dispersion_law as dl
from comparisons.studies import accuracy
from continuum.shared.sweep import Sweeper, dask_available
from continuum.shared import params
from continuum.shared.errors import TrackvibError


# ----------------------------------------------------------------------------- crossing interpolation
def test_crossing_of_a_power_law_is_exact():
    # |e| = 0.2 / r is a straight line in (log r, log |e|): the crossing is 0.2 / threshold exactly
    r = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    e = -0.2 / r
    assert dl.crossing_ratio(r, e, 0.07) == pytest.approx(0.2 / 0.07, rel=1e-12)
    assert dl.crossing_ratio(r[::-1], e[::-1], 0.07) == pytest.approx(0.2 / 0.07, rel=1e-12)  # order-free
    assert dl.crossing_ratio(r, e, 0.05) == pytest.approx(4.0, rel=1e-12)                      # on a sample


def test_crossing_is_the_last_violation_and_edge_cases():
    # non-monotonic: dips below 10 % at r = 1 and 1.5, then rises above again at 2 -> the crossing is
    # after r = 2 (0.12 -> 0.06 at r = 4: log-linear, 0.12 * (r/2)^-1 = 0.10 at r = 2.4)
    r = [1.0, 1.5, 2.0, 4.0]
    e = [0.05, 0.09, 0.12, 0.06]
    assert dl.crossing_ratio(r, e, 0.10) == pytest.approx(2.4, rel=1e-12)
    assert dl.crossing_ratio(r, e, 0.5) == 1.0                   # never reached: smallest sampled ratio
    assert math.isnan(dl.crossing_ratio(r, [0.2, 0.2, 0.2, 0.2], 0.1))  # still violated at the end
    with pytest.raises(TrackvibError, match="equal length"):
        dl.crossing_ratio([1.0, 2.0], [0.1], 0.1)
    with pytest.raises(TrackvibError, match="threshold"):
        dl.crossing_ratio([1.0], [0.1], 0.0)


# ----------------------------------------------------------------------------- the law
def test_law_small_x_limit_is_the_string_and_the_beam_string():
    tension, rho, p = 66818.0, 133.0, 0.22
    r = np.array([50.0, 100.0, 400.0])
    k = math.pi / (r * p)
    w = dl.chain_omega_rad_s(r, tension, rho * p, p)
    w_string = math.sqrt(tension / rho) * k
    # e = -x^2/24 + O(x^4), x = pi / r: relative difference to the string ~ x^2 / 24 < 2e-4
    np.testing.assert_allclose(w / w_string - 1, (math.pi / r) ** 2 / 24, rtol=2e-2)
    # with bending: w^2 -> (T k^2 + k_t p k^4) / rho (beam of EI = k_t p), corrections O(x^2)
    kt = 3000.0
    wb = dl.chain_omega_rad_s(r, tension, rho * p, p, kt)
    beam_string = np.sqrt((tension * k ** 2 + kt * p * k ** 4) / rho)
    np.testing.assert_allclose(wb / beam_string - 1, 0.0, atol=2e-3 * (50.0 / r).max())
    # predicted error is independent of the mass and equals string / chain - 1
    np.testing.assert_allclose(dl.predicted_error(r, tension, p, kt), w_string / wb - 1, rtol=1e-12)


def test_law_at_lambda_equal_pitch_and_bad_input():
    # x = pi: w^2 = 12 (T p + 4 k_t) / (m p^2) (tan -> inf): e = pi / sqrt(12) - 1 for k_t = 0
    assert float(dl.predicted_error(1.0, 66818.0, 0.22)) == pytest.approx(math.pi / math.sqrt(12) - 1, rel=1e-6)
    with pytest.raises(TrackvibError, match="lambda_over_pitch"):
        dl.chain_omega_rad_s(0.5, 1.0, 1.0, 1.0)
    with pytest.raises(TrackvibError, match="k_t"):
        dl.chain_omega_rad_s(2.0, 1.0, 1.0, 1.0, -1.0)


def test_predicted_crossing_matches_dense_samples_of_the_law():
    r = np.geomspace(1.0, 200.0, 20001)
    for kt in (0.0, 2500.0):
        e = dl.predicted_error(r, 66818.0, 0.2224, kt)
        for t in (0.10, 0.05, 0.01):
            assert dl.predicted_crossing_ratio(t, 66818.0, 0.2224, kt) == \
                pytest.approx(dl.crossing_ratio(r, e, t), rel=1e-4)


@pytest.mark.parametrize("kt", [0.0, 2500.0])
def test_law_equals_the_exudyn_chain_with_stiff_bushings(kt):
    """Straight chain (g = 0), bushings 1e4 x stiffer: every transverse mode within 1e-5 of the law."""
    from multibody.rig import build_test_span, span_modes

    p = params.load_test_span()
    n = 9
    model = build_test_span(pitches=n, gravity_m_s2=0.0, stiffness_factor=1e4, bending_stiffness_nm_per_rad=kt)
    modes = span_modes(model)
    f = np.array([v for v, k in zip(modes.frequencies_hz, modes.kinds) if k == "transverse"])[:n - 1]
    pitch = p.span_length_m / n
    ratio = n / np.arange(1, n)
    law = dl.chain_omega_rad_s(ratio, p.static_tension_n, model.chain.pitch_mass_kg, pitch, kt) / (2 * math.pi)
    # residual bushing compliance ~ T / (k p) = 6e-7 (and rigid length vs period): 1e-5
    np.testing.assert_allclose(f, law, rtol=1e-5)


# ----------------------------------------------------------------------------- the sweep
def test_one_span_case_pairs_modes_by_node_count_and_follows_the_law():
    p = params.load_test_span()
    pitch = p.span_length_m / p.pitches
    res = accuracy.span_errors(accuracy.span_case(6, pitch, 0.0))
    assert res["modes"] == [1, 2, 3, 4, 5]
    assert res["node_counts"] == [0, 1, 2, 3, 4]
    np.testing.assert_allclose(res["lambda_over_pitch"], 6 / np.arange(1, 6))
    e = np.array(res["error"])
    law = dl.predicted_error(np.array(res["lambda_over_pitch"]), p.static_tension_n, pitch)
    # sagged span, real bushings vs the straight-chain law: the seen deviation is < 0.6 % in e
    np.testing.assert_allclose(e, law, atol=1e-2)
    assert np.all(e < 0)  # the chain is stiffer than the continuum


@pytest.mark.slow
@pytest.mark.skipif(not dask_available(), reason="dask.distributed not installed")
def test_dask_sweep_identical_to_serial():
    p = params.load_test_span()
    fams = {"kt0": {"pitch_m": p.span_length_m / 7, "bending_stiffness_nm_per_rad": 0.0},
            "identified": {"pitch_m": 0.23, "bending_stiffness_nm_per_rad": 2000.0}}
    serial = accuracy.sweep(fams, (3, 5, 8), None)
    with Sweeper("dask", workers=2) as s:
        parallel = accuracy.sweep(fams, (3, 5, 8), s)
    assert parallel == serial


def test_batches_cover_every_case_once_and_balance_the_cost():
    cases = [accuracy.span_case(n, 0.2, 0.0) for n in range(3, 61)] * 2
    groups = accuracy.batches(cases, 8)
    flat = sorted(i for g in groups for i in g)
    assert flat == list(range(len(cases)))
    loads = [sum(accuracy._cost(cases[i]) for i in g) for g in groups]
    # longest-first greedy: imbalance below the largest single case
    assert max(loads) - min(loads) <= max(accuracy._cost(c) for c in cases)
    assert sorted(accuracy.batches(cases[:3], 8)) == [[0], [1], [2]]   # never more batches than cases


def test_study_quick_results(monkeypatch):
    """The study end to end (quick subset): contract keys, strict JSON, crossings near the law's."""
    import json

    from comparisons.report import ReportContext
    # the Table 1 result is replaced by fixed values (k_t, L) to keep this test short and to check that
    # the study takes them from ctx.results; the identification is tested in test_table1.py
    class Res:
        missing = None
        results = {"identified_bending_stiffness_nm_per_rad": 2500.0, "identified_span_length_m": 1.6}
    monkeypatch.setattr(accuracy, "PITCHES_QUICK", (3, 5, 8, 12, 20, 40))
    res = accuracy.run(ReportContext(quick=True, progress=False, results={"table1": Res()}))
    json.dumps(res.results, allow_nan=False)
    cross = res.results["lambda_over_pitch_at_error"]
    assert set(cross) == {"kt0", "identified"}
    law = res.results["accuracy"]["dispersion_law_lambda_over_pitch_at_error"]
    for fam in ("kt0", "identified"):
        assert set(cross[fam]) == {"10", "5", "1"}
        # sampled crossings sit near the law's (sag, bushing compliance, quasi-static stretching are
        # second order; the samples are discrete): 10 % relative at the 10 % and 5 % levels
        for k in ("10", "5"):
            assert cross[fam][k] == pytest.approx(law[fam][k], rel=0.1)
        assert cross[fam]["10"] < cross[fam]["5"] < cross[fam]["1"]
    # bending makes the continuum worse: the identified family needs longer wavelengths
    assert cross["identified"]["10"] > cross["kt0"]["10"]
    assert res.results["accuracy"]["families"]["identified"]["bending_stiffness_nm_per_rad"] == 2500.0
    assert res.results["accuracy"]["families"]["identified"]["pitch_m"] == pytest.approx(1.6 / 7)
