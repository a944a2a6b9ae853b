"""CLI contract of ``trackvib modes/frf --model multibody`` (shared/notes/cli.md)."""
import importlib.util

import pytest


def test_modes_test_span_json_keys(cli_json):
    r = cli_json("modes", "--model", "multibody", "--case", "test-span")
    assert r["pitches"] == 7
    assert isinstance(r["static_tension_n"], float)
    assert r["static_tension_n"] == pytest.approx(66818.0, rel=1e-3)
    assert len(r["frequencies_hz"]) == len(r["kind"]) > 0
    assert r["frequencies_hz"] == sorted(r["frequencies_hz"]) and max(r["frequencies_hz"]) < 150.0
    assert set(r["kind"]) <= {"transverse", "longitudinal"}
    assert "longitudinal" in r["kind"]
    # pin-sampled shapes: one row per mode, one value per pin, normalised to a +1 peak component
    assert len(r["shape_transverse"]) == len(r["frequencies_hz"]) and len(r["pin_x_m"]) == r["pitches"] + 1
    for v, u in zip(r["shape_transverse"], r["shape_longitudinal"]):
        assert max(max(v), max(u)) == pytest.approx(1.0) and min(min(v), min(u)) >= -1.0 - 1e-12


def test_modes_options_change_the_model(cli_json):
    r = cli_json("modes", "--model", "multibody", "--case", "test-span", "--pitches", "10", "--span-length", "2.0",
                 "--tension", "50000", "--bending-stiffness", "1500", "--fmax", "60")
    assert r["pitches"] == 10 and max(r["frequencies_hz"]) < 60.0
    assert r["static_tension_n"] == pytest.approx(50000.0, rel=1e-3)
    assert r["bending_stiffness_nm_per_rad"] == 1500.0


def test_modes_is_deterministic(cli):
    a = cli("modes", "--model", "multibody", "--case", "test-span", "--json")
    b = cli("modes", "--model", "multibody", "--case", "test-span", "--json")
    assert a == b and a[0] == 0


def test_frf_test_span_json_keys(cli_json):
    r = cli_json("frf", "--model", "multibody", "--case", "test-span", "--points", "141")
    n = len(r["frequency_hz"])
    assert n == 141 and r["frequency_hz"][0] == 0.0 and r["frequency_hz"][-1] == pytest.approx(140.0)
    for key in ("accelerance_transverse_m_s2_per_n", "accelerance_longitudinal_m_s2_per_n"):
        assert len(r[key]) == n and min(r[key]) >= 0.0


def test_frf_plot_is_written(cli, tmp_path):
    out = tmp_path / "fig5.png"
    code, _, err = cli("frf", "--model", "multibody", "--case", "test-span", "--points", "50", "--plot", out)
    assert code == 0, err
    assert out.stat().st_size > 1000


@pytest.mark.parametrize("argv, word", [
    (("modes", "--case", "test-span", "--pitches", "1"), "--pitches"),
    (("modes", "--case", "test-span", "--tension", "0"), "--tension"),
    (("modes", "--case", "test-span", "--span-length", "-1"), "--span-length"),
    (("modes", "--case", "test-span", "--bending-stiffness", "-1"), "--bending-stiffness"),
    (("modes", "--case", "test-span", "--fmax", "0"), "--fmax"),
    (("frf", "--case", "test-span", "--input", "front-roadwheel"), "--input"),
    (("frf", "--case", "test-span", "--direction", "transverse"), "--direction"),
    (("frf", "--case", "test-span", "--damping", "1.5"), "--damping"),
    (("frf", "--case", "test-span", "--fmin", "50", "--fmax", "10"), "--fmin"),
])
def test_bad_input_is_one_line_exit_2(cli, argv, word):
    code, out, err = cli(argv[0], "--model", "multibody", *argv[1:], "--json")
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error:") and word in err and err.count("\n") == 1


def test_circuit_dispatch():
    from argparse import Namespace
    from comparisons.commands import modes_multibody
    from continuum.shared.errors import TrackvibError
    if importlib.util.find_spec("comparisons.commands.circuit_multibody") is None:
        with pytest.raises(TrackvibError, match="multibody circuit not available yet"):
            modes_multibody.run(Namespace(case="circuit"))
    else:
        assert callable(modes_multibody.circuit_command().modes)
