"""``--like multibody``: the continuum given the multibody circuit's statics, against the multibody (issue 15)."""
import json

import numpy as np
import pytest

from comparisons.studies import circuit as study


@pytest.fixture(scope="module")
def pair():
    from multibody import circuit as mc
    model = mc.build_circuit()
    mc.solve_static(model)
    return model, mc.modes(model, study.FMAX_HZ)


def test_like_for_like_first_eight_transverse_modes(pair):
    """First eight transverse modes pair by MAC and differ by <= discreteness (dispersion law) + 0.5 %, <= 2 %."""
    model, mmodes = pair
    table = study.like_for_like_table(study.like_multibody_modes(), mmodes, model)
    assert len(table) == study.LIKE_MODES
    assert table["passed"].all(), table.to_string()
    assert (table["error"].abs() <= table["allowance"]).all()
    assert (table["allowance"] <= study.LIKE_CAP).all()
    # paired one to one; individual MAC > 0.99 except inside the near-double span-4/5 cluster at
    # 11.12 Hz, whose common subspace still agrees
    assert table["multibody_mode"].is_unique
    assert (table["cluster_subspace_mac"] > 0.99).all()
    assert (table["mac"] > 0.99).sum() >= 6
    # spans 2-4 well below 1 % of discreteness at their fundamentals, 5-pitch spans ~1.6 %
    first = table[table["lambda_over_pitch"] > 6.5]
    assert (first["discreteness"].abs() < 0.01).all()


def test_cli_like_multibody_json(capsys):
    from comparisons.cli import run
    assert run(["modes", "--model", "continuum", "--case", "circuit", "--like", "multibody", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["like"] == "multibody"
    assert out["corrections"] == ["geometry", "wrap-inertia", "boundary"]
    assert out["frequencies_hz"][0] == pytest.approx(3.70, abs=0.02)
    # = the explicit corrections
    assert run(["modes", "--model", "continuum", "--case", "circuit", "--corrections",
                "geometry,wrap-inertia,boundary", "--json"]) == 0
    explicit = json.loads(capsys.readouterr().out)
    assert np.array_equal(explicit["frequencies_hz"], out["frequencies_hz"])


def test_cli_like_refusals():
    from comparisons.cli import run
    from continuum.shared.errors import TrackvibError
    with pytest.raises(TrackvibError, match="--like applies to --model continuum"):
        run(["modes", "--model", "multibody", "--case", "circuit", "--like", "multibody"])
    with pytest.raises(TrackvibError, match="--like applies to --case circuit"):
        run(["modes", "--model", "continuum", "--case", "test-span", "--like", "multibody"])


def test_roadwheel_kinematics_held_is_the_paper_and_rolling_adds_the_payout():
    from comparisons.realised import roadwheel_kinematics
    from continuum.shared.geometry import load_geometry
    g = load_geometry()
    held, rolling = roadwheel_kinematics(g, "held"), roadwheel_kinematics(g, "rolling")
    for k in ("k_u1", "k_v1", "k_u5", "k_v5"):
        assert held[k] == pytest.approx(getattr(g, k), abs=1e-12)
    # rolling on the held lower run: the wheel turns by -dc_x/r and pays out dc_x at the tangent
    assert rolling["k_u1"] == pytest.approx(0.313, abs=1e-3)
    assert rolling["k_u5"] == pytest.approx(-0.218, abs=1e-3)
    assert rolling["k_u1"] - held["k_u1"] == pytest.approx(rolling["k_u5"] - held["k_u5"], rel=1e-9)
    assert rolling["k_v1"] == pytest.approx(held["k_v1"], abs=1e-12)
