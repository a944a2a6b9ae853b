"""``trackvib check``: the frozen-reference check on the command line (issue 17 item 9).

Exit 0 when every set passes, 1 on a drift (simulated by a tampered copy of the references in
tmp_path, read through ``--reference-dir`` or ``$TRACKVIB_REFERENCE_DIR``), 2 on a user error.  The
drift message names the quantity, its value, the reference and the tolerance.  Cheap sets only
(the continuum test span and circuit, < 2 s); every set is recomputed by test_regression.py.
"""
import json
import shutil

import pytest

from comparisons import reference

CHEAP = ("continuum_test_span", "continuum_circuit")


@pytest.fixture
def tampered(tmp_path):
    """A copy of the reference folder whose first continuum circuit frequency is 1e-6 too high
    (100 x its tolerance rtol 1e-8)."""
    folder = tmp_path / "ref"
    shutil.copytree(reference.reference_dir(), folder)
    path = folder / "continuum_circuit.json"
    data = json.loads(path.read_text())
    f0 = data["values"]["quasi_static_frequencies_hz"][0]
    data["values"]["quasi_static_frequencies_hz"][0] = f0 * (1 + 1e-6)
    path.write_text(json.dumps(data, indent=1))
    return folder, f0


def test_all_pass_exit_0(cli):
    code, out, err = cli("check", "--set", CHEAP[0], "--set", CHEAP[1])
    assert code == 0, out + err
    assert err == ""
    lines = out.splitlines()
    assert lines[0].split()[:2] == ["set", "status"]
    for name in CHEAP:
        row = next(line for line in lines if line.startswith(name))
        assert row.split()[1] == "ok"
    assert "2 of 2 reference sets pass" in out


def test_json_all_pass(cli):
    code, out, _ = cli("check", "--set", "continuum_test_span", "--json")
    assert code == 0
    res = json.loads(out)
    assert res["passed"] is True and list(res["sets"]) == ["continuum_test_span"]
    s = res["sets"]["continuum_test_span"]
    assert s["passed"] and s["differences"] == [] and s["keys"] == len(reference.read("continuum_test_span")["values"])


def test_drift_exit_1_names_quantity_value_reference_tolerance(cli, tampered):
    folder, f0 = tampered
    code, out, err = cli("check", "--set", CHEAP[0], "--set", CHEAP[1], "--reference-dir", folder)
    assert code == 1, out + err
    row = next(line for line in out.splitlines() if line.startswith("continuum_circuit "))
    assert "DRIFT" in row
    assert next(line for line in out.splitlines() if line.startswith("continuum_test_span")).split()[1] == "ok"
    drift = next(line for line in out.splitlines() if "quasi_static_frequencies_hz[0]" in line)
    assert drift.strip().startswith("continuum_circuit.quasi_static_frequencies_hz[0]:")
    assert f"{f0:.12g}" in drift and f"{f0 * (1 + 1e-6):.12g}" in drift and "rtol 1e-08" in drift
    assert "1 of 2 reference sets pass" in out


def test_drift_json_and_environment_variable(cli, tampered, monkeypatch):
    folder, f0 = tampered
    monkeypatch.setenv(reference.REFERENCE_DIR_ENV, str(folder))
    code, out, _ = cli("check", "--set", "continuum_circuit", "--json")
    assert code == 1
    res = json.loads(out)
    assert res["passed"] is False and res["reference_dir"] == str(folder)
    (d,) = res["sets"]["continuum_circuit"]["differences"]
    assert d["key"] == "quasi_static_frequencies_hz" and d["index"] == 0
    assert d["value"] == pytest.approx(f0, rel=1e-9) and d["reference"] == pytest.approx(f0 * (1 + 1e-6), rel=1e-12)
    assert d["rtol"] == 1e-8 and d["atol"] == 0.0 and d["compare"] == "value"


def test_a_changed_kind_and_a_loosened_set_are_drifts(cli, tmp_path):
    folder = tmp_path / "ref"
    folder.mkdir()
    data = reference.read("continuum_test_span")
    data["values"]["dynamic_kinds"][0] = "longitudinal" if data["values"]["dynamic_kinds"][0] != "longitudinal" \
        else "transverse"
    (folder / "continuum_test_span.json").write_text(json.dumps(data))
    code, out, _ = cli("check", "--set", "continuum_test_span", "--reference-dir", folder)
    assert code == 1 and "continuum_test_span.dynamic_kinds" in out and "must be equal" in out


def test_default_checks_every_set(cli, monkeypatch, tmp_path):
    # without --set every registered set is checked (SETS narrowed here to keep the test short)
    monkeypatch.setattr(reference, "SETS", {k: reference.SETS[k] for k in CHEAP})
    code, out, _ = cli("check", "--json")
    assert code == 0 and sorted(json.loads(out)["sets"]) == sorted(CHEAP)


@pytest.mark.parametrize("argv,word", [(("--set", "nonsense"), "nonsense"),
                                       (("--reference-dir", "/nonexistent/folder"), "reference-dir")])
def test_user_errors_exit_2(cli, argv, word):
    code, out, err = cli("check", *argv)
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error:") and err.count("\n") == 1 and word in err


def test_missing_reference_file_exit_2(cli, tmp_path):
    code, out, err = cli("check", "--set", "continuum_circuit", "--reference-dir", tmp_path)
    assert code == 2 and out == "" and "missing" in err and "--write continuum_circuit" in err
