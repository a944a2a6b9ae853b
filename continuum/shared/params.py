"""Typed parameter objects and the one loader of ``data/`` (paper Table 1, Table 3, sec 4.4).

Every number of the paper that the code uses comes through this module; no paper value is
hard-coded elsewhere.  The objects validate themselves on construction (SI units), so an
override such as ``dataclasses.replace(p, static_tension_n=-1)`` fails with a
:class:`~continuum.shared.errors.TrackvibError` naming the parameter.

This module (with :mod:`continuum.shared.errors` and :mod:`continuum.shared.geometry`) is the parameter layer
shared by both models: :mod:`multibody` imports these three and nothing else of ``continuum``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from .errors import TrackvibError, check_int, check_nonnegative, check_positive, check_range
from .tables import Table, table, csv_float, data_dir, read_csv, read_toml  # noqa: F401 (re-exported)


def _get(table: dict, key: str, file: str):
    return Table(table, file, None)[key]


_float = csv_float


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
        ``idler``, ``roller1``, ``roller2`` or ``sprocket``.
    index : int
        Wheel number i of eqs (13)-(16): wheel i sits between span i and span i+1.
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
        check_int(f"wheel {self.name} index", self.index, 1, 4)
        check_positive(f"wheel {self.name} radius_m", self.radius_m, "m")
        check_positive(f"wheel {self.name} inertia_kg_m2", self.inertia_kg_m2, "kg m^2")


@dataclass(frozen=True)
class CircuitParameters:
    """The upper track circuit of paper sec 4: five spans and four wheels (Table 3).

    Parameters
    ----------
    track : TrackProperties
    static_tension_n : float
        Static tension P0 of the upper run, N.
    span_lengths_m : tuple of 5 float
        Free span lengths L_1..L_5 between tangent points, m.
    span_inclinations_rad : tuple of 5 float
        Chord inclination theta_i of each span to the horizontal, rad (from the geometry).
        The equilibrium curvature is K_i = rho g cos(theta_i) / P0.
    wheels : tuple of 4 Wheel
        Idler, roller 1, roller 2, sprocket (in circuit order).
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
        if len(self.span_lengths_m) != 5 or len(self.span_inclinations_rad) != 5:
            raise TrackvibError("a circuit needs exactly 5 span lengths and 5 span inclinations")
        for i, (length, theta) in enumerate(zip(self.span_lengths_m, self.span_inclinations_rad), 1):
            check_positive(f"span {i} length_m", length, "m")
            check_range(f"span {i} inclination_rad", theta, -1.5707963267948966, 1.5707963267948966,
                        low_open=True, high_open=True, unit="rad")
        if len(self.wheels) != 4:
            raise TrackvibError("a circuit needs exactly 4 wheels (idler, roller1, roller2, sprocket)")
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
    t = _get(read_toml("track.toml"), "track", "track.toml")
    return TrackProperties(
        ea_n=_get(t, "ea_n", "track.toml"),
        density_kg_per_m=_get(t, "density_kg_per_m", "track.toml"),
        pitch_length_m=_get(t, "pitch_length_m", "track.toml"),
        gravity_m_s2=_get(t, "gravity_m_s2", "track.toml"),
    )


@lru_cache(maxsize=None)
def load_span_lengths() -> tuple:
    """Table 3 span lengths L_1..L_5, m (``data/spans.csv``)."""
    rows = read_csv("spans.csv", ("span", "length_m"))
    rows = sorted(rows, key=lambda r: int(r["span"]))
    if [int(r["span"]) for r in rows] != [1, 2, 3, 4, 5]:
        raise TrackvibError(f"data file {data_dir() / 'spans.csv'}: column 'span' must hold 1..5")
    return tuple(check_positive(f"spans.csv span {r['span']} length_m", _float(r, "length_m", "spans.csv"), "m")
                 for r in rows)


@lru_cache(maxsize=None)
def load_wheels() -> tuple:
    """Idler, rollers and sprocket from ``data/wheels.csv`` (Table 3)."""
    rows = read_csv("wheels.csv", ("wheel", "index", "radius_m", "inertia_kg_m2"))
    wheels = [Wheel(r["wheel"], int(r["index"]), _float(r, "radius_m", "wheels.csv"),
                    _float(r, "inertia_kg_m2", "wheels.csv")) for r in rows]
    wheels.sort(key=lambda w: w.index)
    if [w.index for w in wheels] != [1, 2, 3, 4]:
        raise TrackvibError(f"data file {data_dir() / 'wheels.csv'}: column 'index' must hold 1..4")
    return tuple(wheels)


def load_circuit(span_inclinations_rad=None) -> CircuitParameters:
    """The paper's circuit (Table 3), span inclinations from the track geometry.

    Parameters
    ----------
    span_inclinations_rad : sequence of 5 float, optional
        Override the inclinations (rad); by default they come from ``data/geometry.toml``.
    """
    c = _get(read_toml("track.toml"), "circuit", "track.toml")
    if span_inclinations_rad is None:
        # the solved geometry file (data/geometry.toml, written by continuum.shared.geometry)
        span_inclinations_rad = table("geometry.toml", "geometry")["span_inclinations_rad"]
    return CircuitParameters(
        track=load_track(),
        static_tension_n=_get(c, "static_tension_n", "track.toml"),
        span_lengths_m=load_span_lengths(),
        span_inclinations_rad=tuple(span_inclinations_rad),
        wheels=load_wheels(),
        modal_damping_ratio=_get(c, "modal_damping_ratio", "track.toml"),
    )


def load_test_span() -> TestSpanParameters:
    """The 7-pitch test span (``data/test_span.toml``)."""
    t = _get(read_toml("test_span.toml"), "test_span", "test_span.toml")
    return TestSpanParameters(
        track=load_track(),
        static_tension_n=_get(t, "static_tension_n", "test_span.toml"),
        span_length_m=_get(t, "span_length_m", "test_span.toml"),
        pitches=_get(t, "pitches", "test_span.toml"),
        accelerometer_after_pitch=_get(t, "accelerometer_after_pitch", "test_span.toml"),
    )


def load_test_span_meta() -> dict:
    """Raw ``[test_span]`` table (tension range, 110 Hz longitudinal, accuracy claim...)."""
    return dict(_get(read_toml("test_span.toml"), "test_span", "test_span.toml"))


def load_circuit_meta() -> dict:
    """Raw ``[circuit]`` table of ``data/track.toml`` (paper claims: 3.7 Hz, 8 modes to 12 Hz)."""
    return dict(_get(read_toml("track.toml"), "circuit", "track.toml"))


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
    e = _get(read_toml("excitations.toml"), "fig8", "excitations.toml")
    return HarmonicExcitation(e["amplitude_m"], e["frequency_min_hz"], e["frequency_max_hz"],
                              e["input"], e["direction"])


def load_fig9() -> PolygonalExcitation:
    e = _get(read_toml("excitations.toml"), "fig9", "excitations.toml")
    return PolygonalExcitation(e["speed_min_mph"], e["speed_max_mph"], e["resonant_amplitude_min_m"],
                               e["resonant_amplitude_max_m"], tuple(e["sites"]))


def load_bump_course() -> BumpCourse:
    e = _get(read_toml("excitations.toml"), "bump", "excitations.toml")
    keys = ("speed_mph", "obstacle_heights_m", "obstacle_spacing_m", "obstacle_top_length_m",
            "obstacle_ramp_length_m", "duration_s", "span3_peak_m", "fundamental_hz",
            "pitch_passing_hz", "hull_clearance_m")
    vals = {k: _get(e, k, "excitations.toml") for k in keys}
    vals["obstacle_heights_m"] = tuple(vals["obstacle_heights_m"])
    return BumpCourse(**vals)
