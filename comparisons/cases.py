"""The canonical cases of the paper, defined once and reused by tests, the CLI, the studies and the references.

Every case is built from ``data/`` through :mod:`continuum.shared.params`; overrides go through
``dataclasses.replace`` so they are validated like the defaults.  Holds the test span, the
circuit, and the canonical excitations (``data/excitations.toml``): the Fig 8 frequency grid and
its peak rule, the Fig 9 speeds (CLI: 0.2-7 mph, 281 continuum / 14 multibody points; report
grids), the bump course (90 s, 200 Hz output), the massless-track tolerance and the test-span
tension sweep.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from continuum.shared import metrics, params, tables
from continuum.shared.errors import TrackvibError

def test_span(span_length_m=None, static_tension_n=None, pitches=None) -> params.TestSpanParameters:
    """The 7-pitch test span of Table 1 (inferred length 1.5565 m, 66 818 N)."""
    base = params.load_test_span()
    changes = {k: v for k, v in (("span_length_m", span_length_m), ("static_tension_n", static_tension_n),
                                 ("pitches", pitches)) if v is not None}
    return dataclasses.replace(base, **changes) if changes else base


test_span.__test__ = False  # not a pytest test


def circuit(static_tension_n=None, span_inclinations_rad=None, **track_changes) -> params.CircuitParameters:
    """The upper circuit of Table 3 on the track geometry of ``data/geometry.toml``."""
    base = params.load_circuit(span_inclinations_rad=span_inclinations_rad)
    if track_changes:
        base = dataclasses.replace(base, track=dataclasses.replace(base.track, **track_changes))
    if static_tension_n is not None:
        base = dataclasses.replace(base, static_tension_n=static_tension_n)
    return base


def circuit_from_flags(args) -> tuple:
    """The circuit case and the multibody options of the CLI flags: the one mapping of every command.

    ``--tension`` (N) replaces P0 of :func:`circuit`, the same object the continuum and the
    multibody circuit take; ``--pitches`` and ``--bending-stiffness`` (N m/rad) are multibody
    choices (keyword arguments of :class:`multibody.circuit.CircuitOptions`); ``--span-length``
    is refused (the circuit's spans come from the geometry).

    Parameters
    ----------
    args : argparse.Namespace
        Absent attributes and ``None`` mean "default".

    Returns
    -------
    (CircuitParameters, dict)
        The case and the ``CircuitOptions`` keyword arguments.
    """
    from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive

    if getattr(args, "span_length", None) is not None:
        raise TrackvibError("--span-length applies to --case test-span only (the circuit's spans come from "
                            "data/geometry.toml)")
    tension = getattr(args, "tension", None)
    case = circuit(static_tension_n=None if tension is None else check_positive("--tension", tension, "N"))
    options = {}
    if getattr(args, "pitches", None) is not None:
        options["pitches"] = check_int("--pitches", args.pitches, 20, 5000)
    if getattr(args, "bending_stiffness", None) is not None:
        options["bending_stiffness_nm_per_rad"] = check_nonnegative("--bending-stiffness", args.bending_stiffness,
                                                                    "N m/rad")
    return case, options


# ============================================================================= canonical excitations
# The Fig 8 / Fig 9 grids and peak rule, the bump course and the test-span tension sweep, read
# once from data/excitations.toml and used by the CLI defaults, the studies, the references and
# the tests.
EXCITATIONS_FILE = "excitations.toml"


def _excitation(section: str) -> tables.Table:
    return tables.table(EXCITATIONS_FILE, section)


def fig8() -> params.HarmonicExcitation:
    """Fig 8: 3.05 cm harmonic longitudinal input at the front roadwheel, 0-14 Hz."""
    return params.load_fig8()


def fig8_points(quick: bool = False) -> int:
    """Points of the Fig 8 frequency grid: 1401 (CLI default, full report), 281 (``--quick`` report)."""
    return int(_excitation("fig8")["points_quick" if quick else "points"])


def fig8_frequencies_hz(points: int | None = None, quick: bool = False) -> np.ndarray:
    """The Fig 8 frequency grid, Hz: ``points`` (default :func:`fig8_points`) evenly over 0-14 Hz."""
    f8 = fig8()
    return np.linspace(f8.frequency_min_hz, f8.frequency_max_hz, fig8_points(quick) if points is None else points)


#: The Fig 8 (and Fig 9) peak rule: grid maximum refined by a log-parabola (``[fig8] peak_rule``).
fig8_peak = metrics.refined_peak


def fig9() -> params.PolygonalExcitation:
    """Fig 9: polygonal action, 0-7 mph."""
    return params.load_fig9()


def fig9_points(model: str = "continuum") -> int:
    """CLI default points of the Fig 9 speed sweep: 281 (continuum), 14 (multibody running track)."""
    if model not in ("continuum", "multibody"):
        raise TrackvibError(f"fig9_points: model must be continuum or multibody, got {model!r}")
    return int(_excitation("fig9")[f"points_{model}"])


def fig9_speed_range_mph() -> tuple:
    """(lowest, highest) speed of the CLI Fig 9 sweep, mph: 0.2-7."""
    return float(_excitation("fig9").number("sweep_speed_min_mph")), float(fig9().speed_max_mph)


def fig9_speeds_mph(model: str = "continuum", points: int | None = None) -> np.ndarray:
    """The CLI Fig 9 speeds, mph: 0.2-7 mph, 281 (continuum) or 14 (multibody) points."""
    lo, hi = fig9_speed_range_mph()
    return np.linspace(lo, hi, fig9_points(model) if points is None else points)


def fig9_study_speed_min_mph() -> float:
    """Lowest speed of the report's Fig 9 grids (forced, sensitivity studies), mph: 0.5."""
    return _excitation("fig9").number("study_speed_min_mph")


def fig9_study_points(quick: bool = False) -> int:
    """Points of the forced study's Fig 9 speed grid: 651 (full report), 131 (``--quick``)."""
    return int(_excitation("fig9")["study_points_quick" if quick else "study_points"])


def fig9_multibody_sweep_mph() -> tuple:
    """Speeds of the report's running-track Fig 9 sweep, mph (8 evenly over 0.5-7)."""
    n = int(_excitation("fig9")["study_multibody_sweep_points"])
    return tuple(float(v) for v in np.linspace(fig9_study_speed_min_mph(), fig9().speed_max_mph, n))


def bump() -> params.BumpCourse:
    """Figs 10-11: bump course at 11 mph for 90 s."""
    return params.load_bump_course()


def bump_duration_s(quick: bool = False) -> float:
    """Bump-course duration, s: 90 (paper, CLI default, full report), 20 (``--quick`` report)."""
    return _excitation("bump").number("study_duration_quick_s") if quick else float(bump().duration_s)


def bump_sample_rate_hz() -> float:
    """CLI output sampling of the bump course, Hz: 200."""
    return _excitation("bump").number("sample_rate_hz")


def bump_time_response_rate_hz() -> float:
    """Sampling of the vehicle histories and the continuum time response, Hz: 1000."""
    return _excitation("bump").number("time_response_rate_hz")


def bump_energy_split_hz() -> float:
    """Fig 11 claim: the span-3 response energy lies below this frequency, Hz: 5."""
    return _excitation("bump").number("energy_split_hz")


def massless_tolerance() -> float:
    """Relative (complex) departure defining the massless-track bandwidth: 0.10."""
    return _excitation("massless").number("tolerance")


def massless_paper_bandwidth_hz() -> float:
    """The paper's bound on the massless-track bandwidth, Hz: 3."""
    return _excitation("massless").number("paper_bandwidth_hz")


def continuum_modes() -> int:
    """Retained continuum modes of the paper's forced cases: 8 (``data/track.toml``)."""
    return int(params.load_circuit_meta()["modes_retained"])


def modal_damping_ratio() -> float:
    """Modal damping ratio of the paper's forced cases, both models: 0.05 (``data/track.toml``)."""
    return float(params.load_circuit_meta()["modal_damping_ratio"])


def tension_sweep_n() -> np.ndarray:
    """Static tensions of the test-span tension sweep, N: evenly over the tested range of
    ``data/test_span.toml`` (44 545-89 091 N, sec 3.1), ``[tension_sweep] points`` of them."""
    ts = tables.table("test_span.toml", "test_span")
    return np.linspace(ts.number("tension_min_n"), ts.number("tension_max_n"), int(_excitation("tension_sweep")["points"]))


def tension_sweep_fmax_hz() -> float:
    """Highest mode frequency of the tension sweep, Hz: 150."""
    return _excitation("tension_sweep").number("fmax_hz")
