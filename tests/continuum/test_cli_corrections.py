"""CLI: ``--corrections`` of ``frf``/``polygonal``/``bump``/``modes`` for ``--model continuum`` (issue 16)."""
import numpy as np

from continuum import forcing
from continuum.shared import params


def test_frf_corrections_round_trip(cli_json):
    out = cli_json("frf", "--model", "continuum", "--points", "41", "--corrections", "bending,wrap-inertia")
    assert out["corrections"] == ["wrap-inertia", "bending"]
    api = forcing.harmonic_response(params.load_circuit(), np.array(out["frequency_hz"]),
                                    corrections="wrap-inertia,bending")
    np.testing.assert_allclose(out["midspan_transverse_amplitude_m"]["3"],
                               np.abs(api.midspan_transverse_m[:, 2]), rtol=1e-12)


def test_frf_without_corrections_has_no_key(cli_json):
    out = cli_json("frf", "--model", "continuum", "--points", "11")
    assert "corrections" not in out


def test_frf_transport_speed(cli_json):
    out = cli_json("frf", "--model", "continuum", "--points", "21", "--corrections", "transport", "--speed-mph", "11")
    assert out["track_speed_m_s"] == 11 * params.MPH


def test_polygonal_roller_sites(cli_json):
    out = cli_json("polygonal", "--model", "continuum", "--points", "12", "--corrections", "roller-sites")
    assert len(out["roller_amplitudes_m"]) == 2 and all(a > 0 for a in out["roller_amplitudes_m"])


def test_unknown_correction_one_line_error(cli):
    code, stdout, stderr = cli("frf", "--model", "continuum", "--corrections", "sag", "--json")[:3]
    assert code == 2 and stdout == ""
    line = stderr.strip()
    assert "\n" not in line and "--corrections" in line and "roller-sites" in line


def test_measured_input_has_no_cli_source(cli):
    code, _, stderr = cli("bump", "--model", "continuum", "--corrections", "measured-input", "--json")[:3]
    assert code == 2 and "measured-input" in stderr and "\n" not in stderr.strip()


def test_corrections_refused_for_multibody(cli):
    code, _, stderr = cli("frf", "--model", "multibody", "--corrections", "bending", "--json")[:3]
    assert code == 2 and "--model continuum only" in stderr


def test_modes_circuit_corrections(cli_json):
    out = cli_json("modes", "--model", "continuum", "--case", "circuit", "--corrections", "wrap-inertia")
    base = cli_json("modes", "--model", "continuum", "--case", "circuit")
    # the wrapped track (~10 / 12 kg m^2 on idler / sprocket) lowers the frequencies that move the wheels
    assert len(out["frequencies_hz"]) == len(base["frequencies_hz"])
    assert all(a <= b + 1e-9 for a, b in zip(out["frequencies_hz"], base["frequencies_hz"]))


def test_modes_forced_only_correction_refused(cli):
    code, _, stderr = cli("modes", "--model", "continuum", "--case", "circuit", "--corrections", "transport",
                          "--json")[:3]
    assert code == 2 and "forced response" in stderr


def test_realised_multibody_circuit_close_to_paper():
    """comparisons.realised: the multibody's static circuit is the paper's within a few mm / 2 % P0,
    and its roller kinks match the continuum's sagged-run kinks minus half a pitch of sag slope (0.01 deg)."""
    import math
    from comparisons.realised import realised_circuit
    from continuum.inputs import static_roller_kinks
    p = params.load_circuit()
    r = realised_circuit()
    np.testing.assert_allclose(r.span_lengths_m, p.span_lengths_m, atol=0.005)
    np.testing.assert_allclose(r.static_tensions_n, p.static_tension_n, rtol=0.02)
    half_pitch = p.track.weight_n_per_m / p.static_tension_n * p.track.pitch_length_m / 2
    for k_mb, k_c, (a, b) in zip(r.roller_kinks_rad, static_roller_kinks(p), ((2, 3), (3, 4))):
        expect = k_c - half_pitch * (math.cos(p.span_inclinations_rad[a - 1]) + math.cos(p.span_inclinations_rad[b - 1]))
        assert math.degrees(abs(k_mb - expect)) < 0.01
    assert r.wrapped_inertias_kg_m2[0] > 5 and r.sprocket == "free"


def test_frf_geometry_correction_from_multibody(cli_json):
    out = cli_json("frf", "--model", "continuum", "--points", "11", "--corrections", "geometry,boundary")
    assert out["corrections"] == ["geometry", "boundary"]
