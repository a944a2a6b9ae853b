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


def fig8() -> params.HarmonicExcitation:
    """Fig 8: 3.05 cm harmonic longitudinal input at the front roadwheel, 0-14 Hz."""
    return params.load_fig8()


def fig9() -> params.PolygonalExcitation:
    """Fig 9: polygonal action, 0-7 mph."""
    return params.load_fig9()


def bump() -> params.BumpCourse:
    """Figs 10-11: bump course at 11 mph for 90 s."""
    return params.load_bump_course()
