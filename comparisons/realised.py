"""The multibody's realised static circuit as a :class:`continuum.corrections.RealisedCircuit`.

The ``geometry`` and ``boundary`` corrections of the continuum (issue 16) need the multibody's
static state; the continuum never imports the multibody, so this harness module fills the
record: the exudyn circuit of :mod:`multibody.circuit` is built and brought to static
equilibrium (tensioner iteration, ~2 s), and its realised chords, inclinations, per-span mean
static tensions, wrapped-pitch inertias and the static kinks over the support rollers are read
from it.  The circuit's sprocket is free (it is held only in the running track).

Two sets of boundary conditions, one path (:func:`realised_circuit` with ``roadwheels=``,
``sprocket=``): the multibody *circuit*'s (roadwheels held, sprocket free: the ``--like
multibody`` modes and the Fig 8 comparison) and the *running track*'s
(:func:`running_realised_circuit`: roadwheels rolling, sprocket driven; every ``boundary``
comparison with the running track).  Under ``boundary`` the continuum's forced response takes
the realised sprocket (held in the modal basis, the liftings and the direct solve) and k_u, k_v.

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


def realised_circuit(circuit=None, options=None, roadwheels: str = "held", sprocket: str = "free",
                     contact: bool = False) -> RealisedCircuit:
    """Build the multibody circuit, solve its statics and return its :class:`RealisedCircuit`.

    ``roadwheels``: the roadwheel kinematics k_u, k_v (:func:`roadwheel_kinematics`; the circuit's
    are ``"held"``); ``sprocket``: ``"free"`` (the multibody circuit) or ``"driven"`` (the running
    track); ``contact``: also the compliance of the multibody's wheel holds (:func:`contact_lengths_m`;
    circuit modes only).
    """
    from multibody.circuit import build_circuit, solve_static, wrapped_track_inertias_kg_m2
    model = build_circuit(circuit, options)
    static = solve_static(model)
    return RealisedCircuit(span_lengths_m=static.span_lengths_m, span_inclinations_rad=static.span_inclinations_rad,
                           static_tensions_n=static.mean_tension_n,
                           wrapped_inertias_kg_m2=tuple(float(x) for x in wrapped_track_inertias_kg_m2(model)),
                           sprocket=sprocket, roller_kinks_rad=roller_kinks_rad(static),
                           contact_lengths_m=contact_lengths_m(model) if contact else None,
                           **roadwheel_kinematics(model.geometry, roadwheels))


#: The running track's boundary conditions (:mod:`multibody.running`): roadwheels rolling on the held
#: lower run, sprocket driven at prescribed speed.
RUNNING_CONDITIONS = {"roadwheels": "rolling", "sprocket": "driven"}


def running_realised_circuit(circuit=None, options=None) -> RealisedCircuit:
    """:func:`realised_circuit` with the running track's boundary conditions (:data:`RUNNING_CONDITIONS`):
    the static geometry, wrapped inertias and roller kinks of the multibody circuit, the rolling
    roadwheel kinematics (k_u1 0.313, k_u5 -0.218 m/rad) and the driven sprocket.  The realised
    circuit of every ``boundary`` comparison with the running track (Fig 9, bump course)."""
    return realised_circuit(circuit, options, **RUNNING_CONDITIONS)


#: The corrections that make the continuum "like" the multibody circuit (``--like multibody``).
LIKE_MULTIBODY = ("geometry", "wrap-inertia", "boundary")


def like_multibody(circuit=None, corrections=None, options=None, contact: bool = True):
    """``(corrections, realised)`` of ``--like multibody``: :data:`LIKE_MULTIBODY` plus ``corrections``,
    with the realised circuit of the multibody circuit built from ``circuit`` (same P0, EA, rho, g,
    inertias): static geometry, wrapped inertias, its wheel conditions (roadwheels held, sprocket
    free, and with ``contact`` the compliance of its wheel holds, :func:`contact_lengths_m`)."""
    from continuum.corrections import parse_corrections
    cs = parse_corrections(corrections) | frozenset(LIKE_MULTIBODY)
    return cs, realised_circuit(circuit, options, contact=contact)


#: Commands whose multibody is the running track (``polygonal``, ``bump``): their ``boundary``
#: takes the running track's conditions (:func:`running_realised_circuit`), the others the circuit's.
RUNNING_COMMANDS = ("polygonal", "bump")


def corrections_flag(args):
    """The parsed ``--corrections`` of a continuum command and the realised circuit it needs (or None).

    The realised circuit has the boundary conditions of the multibody the command runs with
    ``--model multibody``: the running track's for :data:`RUNNING_COMMANDS` (sprocket driven,
    roadwheels rolling), the multibody circuit's otherwise (sprocket free, roadwheels held).
    ``measured-input`` needs measured boundary histories that no CLI source provides: one-line error.
    """
    from continuum.corrections import NEEDS_MEASURED, NEEDS_REALISED, ordered, parse_corrections
    from continuum.shared.errors import TrackvibError
    cs = parse_corrections(getattr(args, "corrections", None))
    measured = [c for c in ordered(cs) if c in NEEDS_MEASURED]
    if measured:
        raise TrackvibError("--corrections measured-input needs measured boundary motion at every site, which the "
                            "command line has no source for (use continuum.forcing.measured_input_response)")
    realised = None
    if any(c in NEEDS_REALISED for c in cs):
        running = getattr(args, "command", None) in RUNNING_COMMANDS
        realised = running_realised_circuit() if running else realised_circuit()
    return cs, realised


__all__ = ["realised_circuit", "roller_kinks_rad", "corrections_flag", "roadwheel_kinematics", "like_multibody",
           "LIKE_MULTIBODY", "ROADWHEEL_KINEMATICS", "RUNNING_CONDITIONS", "running_realised_circuit"]


# ----------------------------------------------------------------------------- wheel-contact compliance
def contact_lengths_m(model) -> tuple:
    """Longitudinal compliance of the multibody's hold of the track at every span end, as EA / k_c (m).

    For :attr:`continuum.circuit.SpanChain.contact_lengths_m` (start and end of each span).  In the
    multibody circuit (:func:`multibody.circuit.build_circuit`) a span's end pitch is joined to the
    first pitch of the wheel's wrap arc by a joint bushing k_j = 2 EA / (l_span + l_wrap), and each
    wrap pin is held to the wheel (or, on the roadwheels, to the held roadwheel) by an attachment of
    ``attachment_stiffness_factor`` x EA / l_wrap.  The span's own n pitches carry n - 1 bushings,
    (L - l_span) / EA, so relative to the continuum's L / EA each end adds
    (l_wrap / 2) / EA + 1 / K_w, K_w the static stiffness of the wrap's attachment ladder seen from
    the joint with the wheel held (a 1-D static solve of the wrap chain: inner bushings EA / l_wrap
    between rigid pitches, the attachments to ground; the far end of the wrap left free, which
    neglects the ladder's coupling to the next span, < 1 % of K_w after 2 pitches).  Rollers carry
    one pin of the track itself (no wrap arc): 0.  Nothing is fitted: pitch lengths, counts and the
    attachment factor of the built model.
    """
    import numpy as np
    from multibody import circuit as mc
    ea = model.circuit.track.ea_n
    from multibody.circuit import load_circuit_multibody_defaults
    factor = (float(load_circuit_multibody_defaults()["attachment_stiffness_factor"])
              if model.options.attachment_stiffness_factor is None else model.options.attachment_stiffness_factor)

    def ladder(seg, from_end: bool) -> float:
        n = len(seg.pins) - 1
        k = ea / seg.loaded_pitch_m
        kk = np.zeros((n, n))
        for p in range(n - 1):
            kk[p, p] += k
            kk[p + 1, p + 1] += k
            kk[p, p + 1] -= k
            kk[p + 1, p] -= k
        for pin in range(n + 1):
            kk[min(pin, n - 1), min(pin, n - 1)] += factor * k
        f = np.zeros(n)
        f[n - 1 if from_end else 0] = 1.0
        x = np.linalg.solve(kk, f)
        return float(x[n - 1 if from_end else 0]) * ea   # EA / K_w, m

    out = []
    segs = model.segments
    for span in mc.SPANS:
        k = mc.SEGMENTS.index(f"span{span}")
        for nb, from_end in ((segs[k - 1], True), (segs[(k + 1) % len(segs)], False)):
            if nb.support is None:       # a roller pin / another span: the track itself
                out.append(0.0)
            else:
                out.append(0.5 * nb.loaded_pitch_m + ladder(nb, from_end))
    return tuple(out)
