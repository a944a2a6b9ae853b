"""The canonical cases of the paper, defined once and reused by tests, the CLI and the report.

Every case is built from ``data/`` through :mod:`continuum.shared.params`; overrides go through
``dataclasses.replace`` so they are validated like the defaults.
"""
from __future__ import annotations

import dataclasses

from continuum.shared import params

#: Names of the cases the CLI and report know.
CASES = ("test-span", "circuit", "fig8", "fig9", "bump")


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


def fig8() -> params.HarmonicExcitation:
    """Fig 8: 3.05 cm harmonic longitudinal input at the front roadwheel, 0-14 Hz."""
    return params.load_fig8()


def fig9() -> params.PolygonalExcitation:
    """Fig 9: polygonal action, 0-7 mph."""
    return params.load_fig9()


def bump() -> params.BumpCourse:
    """Figs 10-11: bump course at 11 mph for 90 s."""
    return params.load_bump_course()
