"""``trackvib modes --model continuum``: contract keys, defaults, round trips against the API, bad input."""
import json
import math

import numpy as np
import pytest

from continuum import modes
from continuum.shared import params


def test_circuit_json_contract(cli_json):
    out = cli_json("modes", "--model", "continuum", "--case", "circuit")
    assert out["fmax_hz"] == 20.0 and out["stretching"] == "quasi-static"
    f = out["frequencies_hz"]
    assert len(f) == len(out["kind"]) == len(out["dominant_span"]) > 0
    assert f == sorted(f) and f[-1] < 20.0
    assert set(out["dominant_span"]) <= {1, 2, 3, 4, 5}
    api = modes.circuit_modes(params.load_circuit(), 20.0)
    np.testing.assert_allclose(f, api.frequencies_hz, rtol=1e-13)
    assert out["kind"] == list(api.kind)
    assert sorted(out["dynamic_tension_n_per_m"]) == ["1", "2", "3", "4", "5"]


def test_same_inputs_identical_json(cli):
    a = cli("modes", "--model", "continuum", "--case", "circuit", "--fmax", "12", "--json")
    b = cli("modes", "--model", "continuum", "--case", "circuit", "--fmax", "12", "--json")
    assert a[0] == 0 and a[1] == b[1]
    out = json.loads(a[1])
    assert len(out["frequencies_hz"]) == 8  # paper sec 4.3: eight modes up to ~12 Hz


def test_dynamic_variant_adds_longitudinal(cli_json):
    qs = cli_json("modes", "--model", "continuum", "--case", "circuit")
    dyn = cli_json("modes", "--model", "continuum", "--case", "circuit", "--stretching", "dynamic")
    assert "longitudinal" not in qs["kind"] and "longitudinal" in dyn["kind"]
    assert len(dyn["frequencies_hz"]) == len(qs["frequencies_hz"]) + dyn["kind"].count("longitudinal")


def test_test_span_defaults_and_overrides(cli_json):
    out = cli_json("modes", "--model", "continuum", "--case", "test-span")
    assert out["fmax_hz"] == 150.0 and "dominant_span" not in out
    assert out["frequencies_hz"][-1] < 150.0 and len(out["frequencies_hz"]) >= 4
    tsp = params.load_test_span()
    assert out["span_length_m"] == tsp.span_length_m and out["static_tension_n"] == tsp.static_tension_n
    # quadrupled tension, doubled length: taut-string value unchanged, sag parameter smaller
    over = cli_json("modes", "--model", "continuum", "--case", "test-span", "--tension",
                    4 * tsp.static_tension_n, "--span-length", 2 * tsp.span_length_m, "--fmax", 40)
    assert over["static_tension_n"] == 4 * tsp.static_tension_n
    assert over["irvine_lambda_sq"] < out["irvine_lambda_sq"]
    c = math.sqrt(tsp.static_tension_n / tsp.track.density_kg_per_m)
    assert abs(over["frequencies_hz"][1] - 2 * c / (2 * tsp.span_length_m)) < 1e-9  # antisymmetric: exact


def test_table_and_plot(cli, tmp_path):
    code, out, err = cli("modes", "--model", "continuum", "--case", "circuit")
    assert code == 0 and "frequency_hz" in out and "3.705" in out
    png = tmp_path / "modes.png"
    code, _, err = cli("modes", "--model", "continuum", "--case", "circuit", "--plot", png)
    assert code == 0, err
    assert png.stat().st_size > 10_000
    png2 = tmp_path / "span.png"
    assert cli("modes", "--model", "continuum", "--case", "test-span", "--fmax", "40", "--plot", png2)[0] == 0
    assert png2.exists()


@pytest.mark.parametrize("argv,needle", [
    (["--case", "test-span", "--tension", "0"], "--tension"),
    (["--case", "test-span", "--tension", "nan"], "--tension"),
    (["--case", "test-span", "--span-length", "-1"], "--span-length"),
    (["--case", "test-span", "--span-length", "inf"], "--span-length"),
    (["--case", "circuit", "--fmax", "0"], "--fmax"),
    (["--case", "circuit", "--fmax", "-2"], "--fmax"),
    (["--case", "circuit", "--fmax", "nan"], "--fmax"),
    (["--case", "circuit", "--pitches", "80"], "--pitches"),
    (["--case", "test-span", "--bending-stiffness", "100"], "--bending-stiffness"),
    (["--case", "circuit", "--span-length", "2"], "--span-length"),
    (["--case", "circuit", "--tension", "0"], "--tension"),
    (["--case", "wheel"], "--case"),
    (["--case", "circuit", "--stretching", "elastic"], "--stretching"),
])
def test_bad_input_exit_2_one_line(cli, tmp_path, argv, needle):
    png = tmp_path / "x.png"
    code, out, err = cli("modes", "--model", "continuum", *argv, "--plot", png)
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error: ") and err.count("\n") == 1 and needle in err
    assert not png.exists()
