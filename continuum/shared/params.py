"""Typed parameter objects and the one loader of ``data/`` (paper Table 1, Table 3, sec 4.4).

Every number of the paper that the code uses comes through this module; no paper value is
hard-coded elsewhere.  The objects validate themselves on construction (SI units), so an
override such as ``dataclasses.replace(p, static_tension_n=-1)`` fails with a
:class:`~continuum.shared.errors.TrackvibError` naming the parameter.

This module is part of the shared parameter layer :mod:`continuum.shared` (errors, tables, layout,
params, geometry, sweep) that both models import and that imports neither.  Every file is read
through :mod:`continuum.shared.tables` (errors name the file and key); span and wheel counts come
from the loop layout :data:`continuum.shared.layout.LAYOUT`.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from .errors import TrackvibError, check_int, check_nonnegative, check_positive, check_range
from .layout import LAYOUT
from .tables import Table, table, csv_float, data_dir, read_csv, read_toml  # noqa: F401 (re-exported)


# ----------------------------------------------------------------------------- parameter objects
@dataclass(frozen=True)
class TrackProperties:
    """Properties of the track strand (uniform along the circuit).

    Parameters
    ----------
    ea_n : float
        Axial stiffness EA of the strand, N.
    density_kg_per_m : float
        Mass per unit length rho, kg/m.
    pitch_length_m : float
        Pin-to-pin length of one pitch, m (inferred, see data/track.toml).
    gravity_m_s2 : float
        Gravitational acceleration g, m/s^2.
    """

    ea_n: float
    density_kg_per_m: float
    pitch_length_m: float
    gravity_m_s2: float = 9.81

    def __post_init__(self):
        check_positive("ea_n (EA)", self.ea_n, "N")
        check_positive("density_kg_per_m (rho)", self.density_kg_per_m, "kg/m")
        check_positive("pitch_length_m", self.pitch_length_m, "m")
        check_nonnegative("gravity_m_s2", self.gravity_m_s2, "m/s^2")

    @property
    def weight_n_per_m(self) -> float:
        """Weight per unit length rho*g, N/m."""
        return self.density_kg_per_m * self.gravity_m_s2


@dataclass(frozen=True)
class Wheel:
    """A circuit wheel that the upper run wraps (idler, support roller, sprocket).

    Parameters
    ----------
    name : str
        One of the upper loop wheels of ``data/layout.toml`` (``idler``, ``roller1``, ``roller2``,
        ``sprocket``).
    index : int
        Wheel number i of eqs (13)-(16): wheel i sits between span i and span i+1 (1 .. n_spans - 1).
    radius_m : float
        Radius r_i at the track pitch line, m.
    inertia_kg_m2 : float
        Polar moment of inertia I_i about the axle, kg m^2.
    """

    name: str
    index: int
    radius_m: float
    inertia_kg_m2: float

    def __post_init__(self):
        check_int(f"wheel {self.name} index", self.index, 1, len(LAYOUT.upper_wheels))
        check_positive(f"wheel {self.name} radius_m", self.radius_m, "m")
        check_positive(f"wheel {self.name} inertia_kg_m2", self.inertia_kg_m2, "kg m^2")


@dataclass(frozen=True)
class CircuitParameters:
    """The upper track circuit of paper sec 4: five spans and four wheels (Table 3; counts from ``data/layout.toml``).

    Parameters
    ----------
    track : TrackProperties
    static_tension_n : float
        Static tension P0 of the upper run, N.
    span_lengths_m : tuple of n_spans float
        Free span lengths L_1..L_5 between tangent points, m.
    span_inclinations_rad : tuple of n_spans float
        Chord inclination theta_i of each span to the horizontal, rad (from the geometry).
        The equilibrium curvature is K_i = rho g cos(theta_i) / P0.
    wheels : tuple of n_spans - 1 Wheel
        Idler, roller 1, roller 2, sprocket (the upper loop wheels, in circuit order).
    modal_damping_ratio : float
        Modal damping ratio zeta in [0, 1).
    """

    track: TrackProperties
    static_tension_n: float
    span_lengths_m: tuple
    span_inclinations_rad: tuple
    wheels: tuple
    modal_damping_ratio: float = 0.05

    def __post_init__(self):
        check_positive("static_tension_n (P0)", self.static_tension_n, "N")
        object.__setattr__(self, "span_lengths_m", tuple(float(x) for x in self.span_lengths_m))
        object.__setattr__(self, "span_inclinations_rad", tuple(float(x) for x in self.span_inclinations_rad))
        n = LAYOUT.n_spans
        if len(self.span_lengths_m) != n or len(self.span_inclinations_rad) != n:
            raise TrackvibError(f"a circuit needs exactly {n} span lengths and {n} span inclinations")
        for i, (length, theta) in enumerate(zip(self.span_lengths_m, self.span_inclinations_rad), 1):
            check_positive(f"span {i} length_m", length, "m")
            check_range(f"span {i} inclination_rad", theta, -1.5707963267948966, 1.5707963267948966,
                        low_open=True, high_open=True, unit="rad")
        if len(self.wheels) != len(LAYOUT.upper_wheels):
            raise TrackvibError(f"a circuit needs exactly {len(LAYOUT.upper_wheels)} wheels "
                                f"({', '.join(LAYOUT.upper_wheels)})")
        check_range("modal_damping_ratio (damping)", self.modal_damping_ratio, 0.0, 1.0)

    @property
    def wheel_radii_m(self) -> tuple:
        return tuple(w.radius_m for w in self.wheels)

    @property
    def wheel_inertias_kg_m2(self) -> tuple:
        return tuple(w.inertia_kg_m2 for w in self.wheels)


@dataclass(frozen=True)
class TestSpanParameters:
    """The 7-pitch test span of paper sec 3 (Table 1, Fig 5).

    Parameters
    ----------
    track : TrackProperties
        Strand properties (EA, rho); ``track.pitch_length_m`` is the *circuit* pitch and is not
        used here: the test-span pitch is ``span_length_m / pitches``.
    static_tension_n : float
        Static tension set by the actuator, N.
    span_length_m : float
        Chord between the end pins, m (inferred: see data/test_span.toml).
    pitches : int
        Number of pitches (>= 2).
    accelerometer_after_pitch : int
        Accelerometers sit between pitch ``accelerometer_after_pitch`` and the next, counted
        from the fixed (left) end.
    """

    __test__ = False  # not a pytest test class

    track: TrackProperties
    static_tension_n: float
    span_length_m: float
    pitches: int = 7
    accelerometer_after_pitch: int = 2

    def __post_init__(self):
        check_positive("static_tension_n (tension)", self.static_tension_n, "N")
        check_positive("span_length_m (span length)", self.span_length_m, "m")
        check_int("pitches", self.pitches, 2)
        check_int("accelerometer_after_pitch", self.accelerometer_after_pitch, 1, self.pitches - 1)

    @property
    def pitch_length_m(self) -> float:
        """Pin-to-pin length of one test-span pitch, m."""
        return self.span_length_m / self.pitches


@dataclass(frozen=True)
class HarmonicExcitation:
    """Fig 8: harmonic boundary displacement (amplitude m, band Hz)."""

    amplitude_m: float
    frequency_min_hz: float
    frequency_max_hz: float
    input: str
    direction: str


@dataclass(frozen=True)
class PolygonalExcitation:
    """Fig 9: polygonal action on flat terrain over a speed range (mph)."""

    speed_min_mph: float
    speed_max_mph: float
    resonant_amplitude_min_m: float
    resonant_amplitude_max_m: float
    sites: tuple


@dataclass(frozen=True)
class BumpCourse:
    """Figs 10-11: trapezoidal obstacles on a paved road at constant speed."""

    speed_mph: float
    obstacle_heights_m: tuple
    obstacle_spacing_m: float
    obstacle_top_length_m: float
    obstacle_ramp_length_m: float
    duration_s: float
    span3_peak_m: float
    fundamental_hz: float
    pitch_passing_hz: float
    hull_clearance_m: float

    @property
    def speed_m_s(self) -> float:
        return self.speed_mph * MPH


MPH = 0.44704  # m/s per mph (exact)


# ----------------------------------------------------------------------------- loaders
@lru_cache(maxsize=None)
def load_track() -> TrackProperties:
    """Strand properties from ``data/track.toml`` (Table 3 + inferred pitch)."""
    t = table("track.toml", "track").require("ea_n", "density_kg_per_m", "pitch_length_m", "gravity_m_s2")
    return TrackProperties(ea_n=t["ea_n"], density_kg_per_m=t["density_kg_per_m"],
                           pitch_length_m=t["pitch_length_m"], gravity_m_s2=t["gravity_m_s2"])


def _numbered_rows(file: str, column: str, numbers: tuple, required: tuple) -> list:
    """Rows of ``data/<file>`` sorted by the integer ``column``, which must hold exactly ``numbers``."""
    rows = read_csv(file, (column,) + required)
    try:
        rows = sorted(rows, key=lambda r: int(r[column]))
        found = [int(r[column]) for r in rows]
    except ValueError:
        found = None
    if found != list(numbers):
        raise TrackvibError(f"data file {data_dir() / file}: column {column!r} must hold "
                            f"{numbers[0]}..{numbers[-1]} (data/layout.toml)")
    return rows


@lru_cache(maxsize=None)
def load_span_lengths() -> tuple:
    """Table 3 span lengths L_1..L_5, m (``data/spans.csv``; spans of ``data/layout.toml``)."""
    rows = _numbered_rows("spans.csv", "span", LAYOUT.spans, ("length_m",))
    return tuple(check_positive(f"spans.csv span {r['span']} length_m", csv_float(r, "length_m", "spans.csv"), "m")
                 for r in rows)


@lru_cache(maxsize=None)
def load_wheels() -> tuple:
    """Idler, rollers and sprocket from ``data/wheels.csv`` (Table 3): the upper loop wheels of
    ``data/layout.toml``, in circuit order."""
    indices = tuple(range(1, len(LAYOUT.upper_wheels) + 1))
    rows = _numbered_rows("wheels.csv", "index", indices, ("wheel", "radius_m", "inertia_kg_m2"))
    wheels = tuple(Wheel(r["wheel"], int(r["index"]), csv_float(r, "radius_m", "wheels.csv"),
                         csv_float(r, "inertia_kg_m2", "wheels.csv")) for r in rows)
    if tuple(w.name for w in wheels) != LAYOUT.upper_wheels:
        raise TrackvibError(f"data file {data_dir() / 'wheels.csv'}: wheels by index must be "
                            f"{', '.join(LAYOUT.upper_wheels)} (data/layout.toml)")
    return wheels


def load_circuit(span_inclinations_rad=None) -> CircuitParameters:
    """The paper's circuit (Table 3), span inclinations from the track geometry.

    Parameters
    ----------
    span_inclinations_rad : sequence of n_spans float, optional
        Override the inclinations (rad); by default they come from ``data/geometry.toml``.
    """
    c = table("track.toml", "circuit").require("static_tension_n", "modal_damping_ratio")
    if span_inclinations_rad is None:
        # the solved geometry file (data/geometry.toml, written by continuum.shared.geometry)
        span_inclinations_rad = table("geometry.toml", "geometry")["span_inclinations_rad"]
    return CircuitParameters(
        track=load_track(),
        static_tension_n=c["static_tension_n"],
        span_lengths_m=load_span_lengths(),
        span_inclinations_rad=tuple(span_inclinations_rad),
        wheels=load_wheels(),
        modal_damping_ratio=c["modal_damping_ratio"],
    )


def load_test_span() -> TestSpanParameters:
    """The 7-pitch test span (``data/test_span.toml``)."""
    t = table("test_span.toml", "test_span").require("static_tension_n", "span_length_m", "pitches",
                                                      "accelerometer_after_pitch")
    return TestSpanParameters(track=load_track(), static_tension_n=t["static_tension_n"],
                              span_length_m=t["span_length_m"], pitches=t["pitches"],
                              accelerometer_after_pitch=t["accelerometer_after_pitch"])


def load_test_span_meta() -> Table:
    """Raw ``[test_span]`` table (tension range, 110 Hz longitudinal, accuracy claim...); a
    :class:`~continuum.shared.tables.Table`, so a missing key names the file."""
    return table("test_span.toml", "test_span")


def load_circuit_meta() -> Table:
    """Raw ``[circuit]`` table of ``data/track.toml`` (paper claims: 3.7 Hz, 8 modes to 12 Hz)."""
    return table("track.toml", "circuit")


def load_table1():
    """Table 1 as a DataFrame: mode, kind, measured_hz, paper_theory_hz, source."""
    import pandas as pd
    read_csv("table1.csv", ("mode", "kind", "measured_hz", "paper_theory_hz", "source"))
    return pd.read_csv(data_dir() / "table1.csv")


def load_inconsistencies():
    """The paper's known inconsistencies as a DataFrame (``data/inconsistencies.csv``)."""
    import pandas as pd
    read_csv("inconsistencies.csv", ("id", "item", "paper_value", "consistent_value", "note"))
    return pd.read_csv(data_dir() / "inconsistencies.csv")


def load_fig8() -> HarmonicExcitation:
    """Fig 8 harmonic excitation (``[fig8]`` of ``data/excitations.toml``)."""
    e = table("excitations.toml", "fig8").require("amplitude_m", "frequency_min_hz", "frequency_max_hz",
                                                   "input", "direction")
    return HarmonicExcitation(e["amplitude_m"], e["frequency_min_hz"], e["frequency_max_hz"],
                              e["input"], e["direction"])


def load_fig9() -> PolygonalExcitation:
    """Fig 9 polygonal excitation (``[fig9]`` of ``data/excitations.toml``)."""
    e = table("excitations.toml", "fig9").require("speed_min_mph", "speed_max_mph", "resonant_amplitude_min_m",
                                                   "resonant_amplitude_max_m", "sites")
    return PolygonalExcitation(e["speed_min_mph"], e["speed_max_mph"], e["resonant_amplitude_min_m"],
                               e["resonant_amplitude_max_m"], tuple(e["sites"]))


def load_bump_course() -> BumpCourse:
    """Figs 10-11 bump course (``[bump]`` of ``data/excitations.toml``)."""
    keys = ("speed_mph", "obstacle_heights_m", "obstacle_spacing_m", "obstacle_top_length_m",
            "obstacle_ramp_length_m", "duration_s", "span3_peak_m", "fundamental_hz",
            "pitch_passing_hz", "hull_clearance_m")
    e = table("excitations.toml", "bump").require(*keys)
    vals = {k: e[k] for k in keys}
    vals["obstacle_heights_m"] = tuple(vals["obstacle_heights_m"])
    return BumpCourse(**vals)
