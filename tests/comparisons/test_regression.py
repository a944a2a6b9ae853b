"""Regression tests: recompute the canonical cases and compare with data/reference/*.json.

The references are written by ``python -m comparisons.reference --write`` (data/reference/README.md:
what each set holds and why each tolerance).  A model change that moves a frozen number beyond its
tolerance fails here; rewrite the references only for an intended change.
"""
import copy

import pytest

from comparisons import reference


@pytest.mark.parametrize("name", sorted(reference.SETS))
def test_reference_set_unchanged(name):
    stored = reference.read(name)
    fresh = reference.compute(name)
    assert stored["set"] == name
    problems = reference.compare(stored, fresh)
    assert not problems, f"{name} moved:\n" + "\n".join(problems)
    # the tolerances are the documented ones (a loosened tolerance is a change too)
    assert stored["tolerances"] == fresh["tolerances"]


def test_every_stored_value_has_a_stated_tolerance():
    for name in reference.SETS:
        stored = reference.read(name)
        assert set(stored["values"]) == set(stored["tolerances"])
        for key, tol in stored["tolerances"].items():
            assert tol["why"] and tol["rtol"] >= 0 and tol["atol"] >= 0, (name, key)


def test_comparison_catches_moved_numbers_and_changed_kinds():
    stored = {"values": {"f_hz": [1.0, 2.0], "kinds": ["transverse", "longitudinal"], "n": [0, 1]},
              "tolerances": {"f_hz": {"rtol": 1e-6, "atol": 0.0}, "kinds": {"rtol": 0, "atol": 0},
                             "n": {"rtol": 0, "atol": 0}}}
    assert reference.compare(stored, copy.deepcopy(stored)) == []
    fresh = copy.deepcopy(stored)
    fresh["values"]["f_hz"][1] *= 1 + 2e-6           # beyond rtol 1e-6
    assert any(p.startswith("f_hz[1]") for p in reference.compare(stored, fresh))
    fresh = copy.deepcopy(stored)
    fresh["values"]["f_hz"][1] *= 1 + 5e-7           # within
    assert reference.compare(stored, fresh) == []
    fresh = copy.deepcopy(stored)
    fresh["values"]["f_hz"].append(3.0)              # a new mode appeared
    assert any("2 values" in p or "3 values" in p for p in reference.compare(stored, fresh))
    fresh = copy.deepcopy(stored)
    fresh["values"]["kinds"][0] = "longitudinal"
    fresh["values"]["n"][1] = 2
    problems = reference.compare(stored, fresh)
    assert any(p.startswith("kinds") for p in problems) and any(p.startswith("n:") for p in problems)
    fresh = copy.deepcopy(stored)
    del fresh["values"]["n"]
    assert any("no longer computed" in p for p in reference.compare(stored, fresh))


def test_peak_refinement_is_exact_for_a_gaussian():
    # log of a Gaussian is a parabola: the 3-point refinement recovers its centre and height exactly
    import numpy as np
    x = np.linspace(0.0, 10.0, 101)
    y = 3.0 * np.exp(-((x - 4.237) / 1.3) ** 2)
    xp, yp = reference._peak(x, y)
    assert xp == pytest.approx(4.237, rel=1e-12)
    assert yp == pytest.approx(3.0, rel=1e-12)


def test_mac_comparison_is_sign_and_scale_free_and_catches_a_changed_shape():
    import numpy as np
    shape = np.sin(np.linspace(0.0, np.pi, 21))
    other = np.sin(np.linspace(0.0, 2 * np.pi, 21))
    tol = {"shapes": {"rtol": 0.0, "atol": 1e-10, "compare": "mac", "why": "test"}}
    stored = {"values": {"shapes": [list(shape), list(other)]}, "tolerances": tol}
    same = {"values": {"shapes": [list(-3.0 * shape), list(0.5 * other)]}}
    assert reference.compare(stored, same) == []
    # a shape rotated by 1e-4 rad towards another direction: 1 - MAC = 1e-8 > 1e-10
    mixed = np.cos(1e-4) * shape / np.linalg.norm(shape) + np.sin(1e-4) * other / np.linalg.norm(other)
    problems = reference.compare(stored, {"values": {"shapes": [list(mixed), list(other)]}})
    assert len(problems) == 1 and problems[0].startswith("shapes[0]: 1 - MAC = 1e-08")
    assert "shapes" in reference.compare(stored, {"values": {"shapes": [list(shape)]}})[0]   # a mode lost
    assert reference.mac(shape, other) == pytest.approx(0.0, abs=1e-12)


def test_headline_sets_are_registered():
    # every headline of the report has a frozen reference (issue 18)
    for name in ("vehicle", "table1_identification", "accuracy_crossings", "continuum_circuit_shapes",
                 "multibody_circuit_shapes", "continuum_bump"):
        assert name in reference.SETS
        assert reference.path_of(name).exists()


def test_peak_refinement_edge_cases_return_the_grid_value():
    # found by mutation testing (benchmarks/README.md): the fall-backs of the log-parabola refinement
    import numpy as np
    x = np.linspace(0.0, 1.0, 11)
    assert reference._peak(x, np.exp(x)) == (1.0, float(np.exp(1.0)))            # maximum at the last sample
    assert reference._peak(x, np.exp(-x)) == (0.0, 1.0)                            # ... at the first
    assert 0.1 < reference._peak(x[:3], [1.0, 2.0, 1.5])[0] < 0.15                # 3 samples: refined
    xs = np.array([0.0, 1.0, 1.5, 3.0])                                           # uneven spacing: grid value
    assert reference._peak(xs, [1.0, 3.0, 2.0, 1.0]) == (1.0, 3.0)
    assert reference._peak(np.arange(4), [-1.0, -5.0, 2.0, 0.5])[1] > 5.0 - 1e-12  # magnitudes: |-5| counts
    xp, yp = reference._peak([0.0, 0.5, 1.0], np.array([1.0, 2.0, 1.5]) * 1e-3)
    assert 0.5 < xp < 1.0 and yp > 2e-3                                           # tiny values refined too


def test_mac_of_small_and_zero_shapes():
    import numpy as np
    a = np.array([1.0, 2.0, 0.0]) * 1e-4
    assert reference.mac(a, 2 * a) == pytest.approx(1.0, abs=1e-12)               # |a|^2 |b|^2 ~ 1e-15
    assert reference.mac(a, np.array([0.0, 0.0, 1e-4])) == pytest.approx(0.0, abs=1e-12)
    assert reference.mac(np.zeros(3), np.zeros(3)) == 1.0                          # both zero: same shape
    assert reference.mac(np.zeros(3), a) == 0.0 and reference.mac(a, np.zeros(3)) == 0.0
    assert reference.mac([1, 2, 0], [2, 4, 0]) == pytest.approx(1.0)               # integer input
