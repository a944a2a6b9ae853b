"""Data files load into validated parameter objects; bad values and files are rejected by name."""
import dataclasses
import math

import pytest

from continuum.shared import params
from continuum.shared.errors import TrackvibError


def test_table3_values_in_si():
    track = params.load_track()
    assert track.ea_n == 11.1e6 and track.density_kg_per_m == 133.0
    assert params.load_span_lengths() == (1.03, 1.43, 2.95, 1.98, 0.98)
    wheels = params.load_wheels()
    assert [w.name for w in wheels] == ["idler", "roller1", "roller2", "sprocket"]
    assert [w.radius_m for w in wheels] == [0.32, 0.13, 0.13, 0.34]
    assert [w.inertia_kg_m2 for w in wheels] == [0.38, 0.11, 0.11, 0.41]


def test_paper_conversions_are_within_one_percent_of_exact():
    # The paper converts at ~4.4545 N/lbf; the exact factor is 4.4482 N/lbf (inconsistency I1).
    lbf, ft, lb = 4.4482216152605, 0.3048, 0.45359237
    assert math.isclose(params.load_test_span().static_tension_n, 15000 * lbf, rel_tol=2e-3)
    assert math.isclose(params.load_track().density_kg_per_m, 90 * lb / ft, rel_tol=1e-2)
    rows = params.read_csv("spans.csv", ("length_m", "length_ft"))
    for r in rows:
        assert math.isclose(float(r["length_m"]), float(r["length_ft"]) * ft, rel_tol=5e-3)


def test_table1_and_inferred_test_span_length():
    t1 = params.load_table1()
    transverse = t1[t1.kind == "transverse"]
    assert list(transverse.measured_hz) == [7.2, 14.7, 25.3, 37.0]
    span = params.load_test_span()
    # the inferred length reproduces the taut-string f1 = 7.2 Hz by construction
    c = math.sqrt(span.static_tension_n / span.track.density_kg_per_m)
    assert math.isclose(c / (2 * span.span_length_m), 7.2, rel_tol=1e-4)
    assert span.pitches == 7


def test_excitations():
    assert params.load_fig8().amplitude_m == 0.0305
    bump = params.load_bump_course()
    assert math.isclose(bump.speed_m_s, 4.91744)
    assert bump.obstacle_heights_m == (0.1143, 0.1524)


@pytest.mark.parametrize("field,value", [("ea_n", 0), ("density_kg_per_m", -1.0),
                                         ("pitch_length_m", float("nan")), ("ea_n", float("inf"))])
def test_bad_track_values_name_the_parameter(field, value):
    with pytest.raises(TrackvibError, match=field):
        dataclasses.replace(params.load_track(), **{field: value})


def test_bad_test_span_values():
    span = params.load_test_span()
    with pytest.raises(TrackvibError, match="pitches"):
        dataclasses.replace(span, pitches=1)
    with pytest.raises(TrackvibError, match="tension"):
        dataclasses.replace(span, static_tension_n=0.0)


def test_missing_column_names_file_and_column(tmp_path, monkeypatch):
    (tmp_path / "spans.csv").write_text("span,len_ft\n1,3\n")
    from continuum.shared import tables
    monkeypatch.setattr(tables, "data_dir", lambda: tmp_path)
    with pytest.raises(TrackvibError, match=r"spans.csv.*length_m"):
        tables.read_csv("spans.csv", ("span", "length_m"))


@pytest.fixture
def data_copy(tmp_path, monkeypatch):
    """A writable copy of data/ that every table reader reads from."""
    import shutil

    from continuum.shared import tables
    folder = tmp_path / "data"
    shutil.copytree(tables.data_dir(), folder)
    monkeypatch.setattr(tables, "data_dir", lambda: folder)
    return folder


def _drop_line(path, start):
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(line for line in lines if not line.startswith(start)))


def test_missing_toml_key_names_file_section_and_key(data_copy):
    _drop_line(data_copy / "track.toml", "static_tension_n")
    with pytest.raises(TrackvibError, match=r"track\.toml in \[circuit\]: missing key 'static_tension_n'"):
        params.load_circuit()
    _drop_line(data_copy / "excitations.toml", "amplitude_m")
    with pytest.raises(TrackvibError, match=r"excitations\.toml in \[fig8\]: missing key 'amplitude_m'"):
        params.load_fig8()


def test_missing_geometry_assumption_names_file_section_and_key(data_copy):
    from continuum.shared import geometry
    _drop_line(data_copy / "geometry_assumptions.toml", "pitch_count =")
    with pytest.raises(TrackvibError, match=r"geometry_assumptions\.toml in \[loop\]: missing key 'pitch_count'"):
        geometry.load_assumptions()


def test_wheels_must_match_the_layout(data_copy):
    path = data_copy / "wheels.csv"
    path.write_text(path.read_text().replace("roller1,2", "roller9,2"))
    with pytest.raises(TrackvibError, match=r"wheels\.csv.*idler, roller1, roller2, sprocket"):
        params.load_wheels.__wrapped__()
    path.write_text(path.read_text().replace("roller9,2", "roller1,7"))
    with pytest.raises(TrackvibError, match=r"wheels\.csv: column 'index' must hold 1\.\.4"):
        params.load_wheels.__wrapped__()


def test_span_numbers_must_match_the_layout(data_copy):
    path = data_copy / "spans.csv"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-1]))     # drop span 5
    with pytest.raises(TrackvibError, match=r"spans\.csv: column 'span' must hold 1\.\.5"):
        params.load_span_lengths.__wrapped__()
