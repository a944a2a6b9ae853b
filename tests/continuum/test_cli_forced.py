"""CLI round trips: ``frf``, ``polygonal``, ``bump`` for ``--model continuum`` and ``export``."""
import json

import numpy as np
import pytest

from continuum import forcing, statespace
from continuum.shared import params

SPANS = ["1", "2", "3", "4", "5"]


def test_frf_defaults_and_round_trip(cli_json):
    out = cli_json("frf", "--model", "continuum", "--points", "141")
    f = out["frequency_hz"]
    assert len(f) == 141 and f[0] == 0.0 and f[-1] == 14.0
    assert sorted(out["midspan_transverse_amplitude_m"]) == SPANS
    assert sorted(out["dynamic_tension_amplitude_n"]) == SPANS
    assert out["modes"] == 8 and out["amplitude_m"] == 0.0305 and out["damping"] == 0.05
    api = forcing.harmonic_response(params.load_circuit(), np.array(f))
    for s in SPANS:
        np.testing.assert_allclose(out["midspan_transverse_amplitude_m"][s],
                                   np.abs(api.midspan_transverse_m[:, int(s) - 1]), rtol=1e-12)
        np.testing.assert_allclose(out["dynamic_tension_amplitude_n"][s],
                                   np.abs(api.dynamic_tension_n[:, int(s) - 1]), rtol=1e-12)
    # Fig 8: the first resonance (the fundamental, ~3.7 Hz) is dominated by span 3
    v3 = np.array(out["midspan_transverse_amplitude_m"]["3"])
    assert abs(f[int(v3.argmax())] - out["mode_frequencies_hz"][0]) < 0.1


def test_frf_linear_in_amplitude_and_identical_json(cli):
    a = cli("frf", "--model", "continuum", "--points", "11", "--amplitude", "0.01", "--json")
    b = cli("frf", "--model", "continuum", "--points", "11", "--amplitude", "0.01", "--json")
    c = cli("frf", "--model", "continuum", "--points", "11", "--amplitude", "0.02", "--json")
    assert a[0] == 0 and a[1] == b[1]
    ja, jc = json.loads(a[1]), json.loads(c[1])
    np.testing.assert_allclose(np.array(jc["midspan_transverse_amplitude_m"]["3"]),
                               2 * np.array(ja["midspan_transverse_amplitude_m"]["3"]), rtol=1e-13)


def test_frf_rear_transverse_and_mode_count(cli_json):
    one = cli_json("frf", "--model", "continuum", "--input", "rear-roadwheel", "--direction", "transverse",
                   "--modes", "1", "--points", "21")
    assert one["modes"] == 1 and len(one["mode_frequencies_hz"]) == 1
    assert min(one["midspan_transverse_amplitude_m"]["5"]) > 0


def test_frf_test_span_accelerance(cli_json):
    out = cli_json("frf", "--model", "continuum", "--case", "test-span", "--points", "281")
    f = np.array(out["frequency_hz"])
    assert f[-1] == 140.0 and out["input"] == "actuator"
    tr = np.array(out["accelerance_transverse_m_s2_per_n"])
    lo = np.array(out["accelerance_longitudinal_m_s2_per_n"])
    assert tr.shape == lo.shape == f.shape and tr[0] == 0.0
    # first transverse peak near the taut-string frequency of the inferred span (7.2 Hz, Table 1)
    band = (f > 3) & (f < 10)
    assert abs(f[band][tr[band].argmax()] - 7.2) < 0.5


def test_polygonal_defaults_and_band(cli_json):
    out = cli_json("polygonal", "--model", "continuum", "--points", "57")
    v = out["speed_mph"]
    assert len(v) == 57 and v[0] == 0.2 and v[-1] == 7.0
    amp = {s: np.array(out["midspan_transverse_amplitude_m"][s]) for s in SPANS}
    lo = {s: np.array(out["pitch_band_min_m"][s]) for s in SPANS}
    hi = {s: np.array(out["pitch_band_max_m"][s]) for s in SPANS}
    for s in SPANS:   # the nominal pitch is inside the +-2 % band
        assert np.all(lo[s] <= amp[s] * (1 + 1e-12)) and np.all(amp[s] <= hi[s] * (1 + 1e-12))
    # Fig 9's qualitative claims: span 5 responds most, span 3 (isolated from the sites) least
    peaks = {s: amp[s].max() for s in SPANS}
    assert max(peaks, key=peaks.get) == "5" and min(peaks, key=peaks.get) == "3"


def test_bump_short_run(cli_json):
    out = cli_json("bump", "--model", "continuum", "--duration", "1.5", "--sample-rate", "100")
    t = out["time_s"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(1.5) and len(t) == 151
    assert len(out["roadarm_front_rad"]) == len(out["roadarm_rear_rad"]) == len(t)
    assert sorted(out["midspan_transverse_m"]) == SPANS and all(len(out["midspan_transverse_m"][s]) == len(t)
                                                                for s in SPANS)
    for key in ("peak_m", "rms_m", "dynamic_tension_peak_n"):
        assert sorted(out[key]) == SPANS and all(out[key][s] >= 0 for s in SPANS)
    for s in SPANS:
        assert out["peak_m"][s] >= max(abs(x) for x in out["midspan_transverse_m"][s]) - 1e-12
        assert out["rms_m"][s] <= out["peak_m"][s]
    assert out["polygonal_frequency_hz"] == pytest.approx(11 * 0.44704 / 0.197, rel=1e-3)
    for s in SPANS:  # clearance = data clearance - largest upward displacement (from the 1 kHz signal)
        up = max(out["midspan_transverse_m"][s])
        assert out["hull_clearance_m"] - out["peak_m"][s] - 1e-12 <= out["min_clearance_m"][s] <= out["hull_clearance_m"] - up + 1e-12


def test_export_round_trip(cli_json, tmp_path):
    path = tmp_path / "rom.npz"
    out = cli_json("export", "--modes", "3", "--out", str(path))
    assert out["modes"] == 3 and out["states"] == 6
    sys = statespace.load_npz(path)
    with np.load(path) as z:
        for key in ("A", "B", "C", "D", "input_names", "output_names", "frequencies_hz", "roadarm_input_matrix",
                    "vehicle_input_matrix", "vehicle_input_names"):
            assert key in z.files
        np.testing.assert_allclose(z["frequencies_hz"], out["frequencies_hz"], rtol=1e-14)
        # vehicle view: a unit front roadarm angle moves U_1(0) by k_u1 and V_1(0) by k_v1;
        # a unit idler polygonal displacement is the idler transverse input
        from continuum.shared.geometry import load_geometry
        g = load_geometry()
        tv = z["vehicle_input_matrix"]
        np.testing.assert_allclose(tv[:, 0], [g.k_u1, g.k_v1, 0, 0, 0, 0])
        np.testing.assert_allclose(tv[:, 3], [0, 0, 1, 0, 0, 0])
    # the exported system reproduces the API's 3-mode FRF (without the R q'' term)
    model = forcing.model_for(params.load_circuit(), 3)
    f = np.linspace(0.1, 14, 50)
    h = statespace.frequency_response_from_matrices(sys.A, sys.B, sys.C, sys.D, f)
    np.testing.assert_allclose(h, model.frequency_response(f, acceleration_term=False), rtol=1e-9, atol=1e-9)
    assert not list(tmp_path.glob(".rom.npz.*"))   # no temporary left behind


@pytest.mark.parametrize("argv, name", [
    (("frf", "--model", "continuum", "--amplitude", "-1"), "amplitude"),
    (("frf", "--model", "continuum", "--amplitude", "nan"), "amplitude"),
    (("frf", "--model", "continuum", "--fmin", "5", "--fmax", "5"), "fmin"),
    (("frf", "--model", "continuum", "--points", "1"), "points"),
    (("frf", "--model", "continuum", "--modes", "0"), "modes"),
    (("frf", "--model", "continuum", "--modes", "100000"), "modes"),
    (("frf", "--model", "continuum", "--damping", "1"), "damping"),
    (("frf", "--model", "continuum", "--damping", "-0.01"), "damping"),
    (("frf", "--model", "continuum", "--input", "actuator"), "input"),
    (("frf", "--model", "continuum", "--case", "test-span", "--input", "front-roadwheel"), "input"),
    (("polygonal", "--model", "continuum", "--vmin-mph", "0"), "vmin-mph"),
    (("polygonal", "--model", "continuum", "--vmin-mph", "5", "--vmax-mph", "4"), "vmin-mph"),
    (("polygonal", "--model", "continuum", "--points", "1"), "points"),
    (("bump", "--model", "continuum", "--duration", "0"), "duration"),
    (("bump", "--model", "continuum", "--duration", "-3"), "duration"),
    (("bump", "--model", "continuum", "--sample-rate", "0"), "sample-rate"),
    (("export", "--modes", "0"), "modes"),
    (("export", "--out", "model.txt"), "out"),
])
def test_bad_input_exit_2_names_parameter(cli, argv, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = cli(*argv)
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error:") and name in err and err.count("\n") == 1
    assert not list(tmp_path.iterdir())   # nothing written
