"""The multibody's realised static circuit as a :class:`continuum.corrections.RealisedCircuit`.

The ``geometry`` and ``boundary`` corrections of the continuum (issue 16) need the multibody's
static state; the continuum never imports the multibody, so this harness module fills the
record: the exudyn circuit of :mod:`multibody.circuit` is built and brought to static
equilibrium (tensioner iteration, ~2 s), and its realised chords, inclinations, per-span mean
static tensions, wrapped-pitch inertias and the static kinks over the support rollers are read
from it.  The circuit's sprocket is free (it is held only in the running track).

Roadwheel kinematics (issue 15, "boundary conditions like the continuum's", item 1)
-------------------------------------------------------------------------------------
k_u, k_v of eqs (17)-(18) are the derivatives, per radian of roadarm angle, of the material
displacement of the upper run's end (along / normal to span 1 resp. span 5) at the tangent point
on the roadwheel.  The direction taken here is **multibody -> continuum**: the values are derived
from the kinematics the multibody model imposes on its roadwheel (:func:`roadwheel_kinematics`):

* ``"held"`` (the multibody circuit, :func:`multibody.circuit.set_roadarm_angle`): the wheel
  translates on the arc about the roadarm pivot, its rotation held, the wrapped track moves with
  it; the end moves with the wheel centre, k = d c / d alpha . (t, n), which is exactly the
  paper's eqs (17)-(18) (``continuum.shared.geometry``: 0.088 / 0.441 / -0.443 / 0.079 m/rad);
* ``"rolling"`` (the running track): the wheel rolls on the held lower run, so it also turns by
  d phi = -d c_x / r and pays the wrapped track out or in at the tangent point: k_u gains
  -d c_x / d alpha = +0.225 m/rad at both roadwheels (the trailing arm moves the lifting wheel
  rearward), k_v is unchanged: k_u1 = 0.313, k_u5 = -0.218 m/rad, which is the running track's
  effective upper-run dL/d alpha = -0.30 (front) / -0.23 (rear) m/rad within its own geometry.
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


ROADWHEEL_KINEMATICS = ("held", "rolling")


def roadwheel_kinematics(geometry=None, roadwheels: str = "held") -> dict:
    """k_u1, k_v1, k_u5, k_v5 (m/rad) of the roadwheel motion the multibody imposes (module docstring).

    ``roadwheels``: ``"held"`` (rotation held, the multibody circuit = the paper's eqs 17-18) or
    ``"rolling"`` (rolling on the held lower run, the running track).  Derivatives at the static
    roadarm angle, from the roadarm pivots, wheel centres, radii and span tangents of ``geometry``.
    """
    from continuum.shared.errors import TrackvibError
    from continuum.shared.geometry import load_geometry
    import numpy as np
    if roadwheels not in ROADWHEEL_KINEMATICS:
        raise TrackvibError(f"roadwheel kinematics must be one of {', '.join(ROADWHEEL_KINEMATICS)}, "
                            f"got {roadwheels!r}")
    g = load_geometry() if geometry is None else geometry
    out = {}
    for k, (name, span, key) in enumerate(((LAYOUT.roadwheels[0], 1, "1"), (LAYOUT.roadwheels[1], LAYOUT.n_spans, "5"))):
        j = LAYOUT.wheel_index(name)
        c, r = np.array(g.wheel_centres_m[j]), float(g.wheel_radii_m[j])
        arm = c - np.array(g.roadarm_pivots_m[k])
        dc = np.array([arm[1], -arm[0]])          # d/d alpha of the centre (rotation -alpha about the pivot)
        t = np.array(g.span_tangents[span - 1])
        nrm = np.array([-t[1], t[0]])
        nrm = nrm if nrm[1] > 0 else -nrm
        rim = dc
        if roadwheels == "rolling":
            p = np.array(g.span_start_points_m[0] if k == 0 else g.span_end_points_m[-1])
            dphi = -dc[0] / r                     # no slip on the stationary lower run (contact below the centre)
            rim = dc + dphi * np.array([-(p - c)[1], (p - c)[0]])
        out[f"k_u{key}"] = float(rim @ t)
        out[f"k_v{key}"] = float(rim @ nrm)
    return out


def realised_circuit(circuit=None, options=None, roadwheels: str = "held", sprocket: str = "free") -> RealisedCircuit:
    """Build the multibody circuit, solve its statics and return its :class:`RealisedCircuit`.

    ``roadwheels``: the roadwheel kinematics k_u, k_v (:func:`roadwheel_kinematics`; the circuit's
    are ``"held"``); ``sprocket``: ``"free"`` (the multibody circuit) or ``"driven"`` (the running track).
    """
    from multibody.circuit import build_circuit, solve_static, wrapped_track_inertias_kg_m2
    model = build_circuit(circuit, options)
    static = solve_static(model)
    return RealisedCircuit(span_lengths_m=static.span_lengths_m, span_inclinations_rad=static.span_inclinations_rad,
                           static_tensions_n=static.mean_tension_n,
                           wrapped_inertias_kg_m2=tuple(float(x) for x in wrapped_track_inertias_kg_m2(model)),
                           sprocket=sprocket, roller_kinks_rad=roller_kinks_rad(static),
                           **roadwheel_kinematics(model.geometry, roadwheels))


#: The corrections that make the continuum "like" the multibody circuit (``--like multibody``).
LIKE_MULTIBODY = ("geometry", "wrap-inertia", "boundary")


def like_multibody(circuit=None, corrections=None):
    """``(corrections, realised)`` of ``--like multibody``: :data:`LIKE_MULTIBODY` plus ``corrections``,
    with the realised circuit of the multibody circuit built from ``circuit`` (same P0, EA, rho, g, inertias)."""
    from continuum.corrections import parse_corrections
    cs = parse_corrections(corrections) | frozenset(LIKE_MULTIBODY)
    return cs, realised_circuit(circuit)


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


__all__ = ["realised_circuit", "roller_kinks_rad", "corrections_flag", "roadwheel_kinematics", "like_multibody",
           "LIKE_MULTIBODY", "ROADWHEEL_KINEMATICS"]
