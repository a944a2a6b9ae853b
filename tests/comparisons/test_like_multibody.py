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
    # the explicit corrections (rigid wheel contact): the same transverse modes within 0.1 %
    assert run(["modes", "--model", "continuum", "--case", "circuit", "--corrections",
                "geometry,wrap-inertia,boundary", "--json"]) == 0
    explicit = json.loads(capsys.readouterr().out)
    assert len(explicit["frequencies_hz"]) == len(out["frequencies_hz"])
    assert np.allclose(explicit["frequencies_hz"], out["frequencies_hz"], rtol=1e-3)


def test_longitudinal_mode_like_for_like():
    """The 9 % gap of the longitudinal mode is the multibody's compliant wheel hold: with it, < 2 %."""
    table = study.longitudinal_table().set_index("variant")
    rigid = table.loc["realised geometry + wrapped inertia, rigid wheel contact"]
    assert rigid["error"] > 0.08                       # the gap of issue 15 item 5
    like = table[table.index.str.startswith("--like")].iloc[0]
    assert abs(like["error"]) < study.LONGITUDINAL_TOLERANCE
    stiff = table[(table["model"] == "continuum") & (table["against"] == "stiff")].iloc[0]
    assert abs(stiff["error"]) < study.LONGITUDINAL_TOLERANCE
    mb = table[table["model"] == "multibody"]["frequency_hz"]
    assert mb.iloc[1] / mb.iloc[0] - 1 > 0.02           # the hold's compliance moves the multibody too


def test_contact_compliance_limits():
    """Contact lengths -> 0 give the rigid chain; the rows and the count agree (roots found by subdivision)."""
    from continuum.circuit import SpanChain, chain_matrix
    from continuum.modes import circuit_modes
    from continuum.shared.params import load_circuit
    p = load_circuit()
    rigid = circuit_modes(p, 20.0, "dynamic", certify=False)
    tiny = circuit_modes(p, 20.0, "dynamic", certify=False, contact_lengths_m=(1e-7,) * 10)
    assert np.allclose(rigid.frequencies_hz, tiny.frequencies_hz, rtol=1e-6)
    soft = circuit_modes(p, 20.0, "dynamic", certify=False, contact_lengths_m=(0.1,) * 10)
    chain = SpanChain.from_circuit(p, (), (0.1,) * 10)
    for w in soft.omegas_rad_s:   # every root is a singular point of R(w)
        sv = np.linalg.svd(chain_matrix(chain, w, "dynamic"), compute_uv=False)
        assert sv[-1] < 1e-8 * sv[0]
    with pytest.raises(Exception, match="contact_lengths_m needs"):
        SpanChain.from_circuit(p, (), (0.1,) * 3)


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
