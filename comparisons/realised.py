"""The multibody's realised static circuit as a :class:`continuum.corrections.RealisedCircuit`.

The ``geometry`` and ``boundary`` corrections of the continuum (issue 16) need the multibody's
static state; the continuum never imports the multibody, so this harness module fills the
record: the exudyn circuit of :mod:`multibody.circuit` is built and brought to static
equilibrium (tensioner iteration, ~2 s), and its realised chords, inclinations, per-span mean
static tensions, wrapped-pitch inertias and the static kinks over the support rollers are read
from it.  The roadwheel kinematics k_u, k_v are left to the geometry (the stationary circuit's
roadwheels do not move; the running track's effective values are a study of their own), and the
circuit's sprocket is free (it is held only in the running track).
"""
from __future__ import annotations

import math


from continuum.corrections import RealisedCircuit
from continuum.shared.layout import LAYOUT


def _pitch_angle(d) -> float:
    return math.atan2(float(d[1]), float(d[0]))


def roller_kinks_rad(static) -> tuple:
    """Static kink of the pin path over each support roller: the turn between the last pitch of
    the arriving span and the first pitch of the leaving span, rad."""
    out = []
    for roller in LAYOUT.rollers:
        a, b = LAYOUT.spans_over(roller)
        pa, pb = static.pin_positions_m[a], static.pin_positions_m[b]
        turn = _pitch_angle(pb[1] - pb[0]) - _pitch_angle(pa[-1] - pa[-2])
        out.append(abs(math.remainder(turn, 2 * math.pi)))
    return tuple(out)


def realised_circuit(circuit=None, options=None) -> RealisedCircuit:
    """Build the multibody circuit, solve its statics and return its :class:`RealisedCircuit`."""
    from multibody.circuit import build_circuit, solve_static, wrapped_track_inertias_kg_m2
    model = build_circuit(circuit, options)
    static = solve_static(model)
    return RealisedCircuit(span_lengths_m=static.span_lengths_m, span_inclinations_rad=static.span_inclinations_rad,
                           static_tensions_n=static.mean_tension_n,
                           wrapped_inertias_kg_m2=tuple(float(x) for x in wrapped_track_inertias_kg_m2(model)),
                           sprocket="free", roller_kinks_rad=roller_kinks_rad(static))


def corrections_flag(args):
    """The parsed ``--corrections`` of a continuum command and the realised circuit it needs (or None).

    ``measured-input`` needs measured boundary histories that no CLI source provides: one-line error.
    """
    from continuum.corrections import NEEDS_MEASURED, NEEDS_REALISED, ordered, parse_corrections
    from continuum.shared.errors import TrackvibError
    cs = parse_corrections(getattr(args, "corrections", None))
    measured = [c for c in ordered(cs) if c in NEEDS_MEASURED]
    if measured:
        raise TrackvibError("--corrections measured-input needs measured boundary motion at every site, which the "
                            "command line has no source for (use continuum.forcing.measured_input_response)")
    realised = realised_circuit() if any(c in NEEDS_REALISED for c in cs) else None
    return cs, realised


__all__ = ["realised_circuit", "roller_kinks_rad", "corrections_flag"]
