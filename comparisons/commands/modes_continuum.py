"""``trackvib modes --model continuum``: natural frequencies of the continuum model (paper secs 2-4.2).

``--case circuit``: the five-span upper circuit (Table 3, geometry inclinations), default
``--fmax`` 20 Hz, ``--tension`` overrides P0 (as for the multibody circuit, through
:func:`comparisons.cases.circuit_from_flags`); ``--case test-span``: the fixed-fixed 7-pitch test span, default 150 Hz,
``--span-length`` / ``--tension`` override the inferred length and the 66 818 N tension.
``--stretching quasi-static`` (the paper's model) or ``dynamic`` (longitudinal inertia kept).
Every mode below ``--fmax`` is listed (exact count, certified against the Ritz model).

``--corrections`` (circuit): geometry, wrap-inertia, boundary, dynamic-stretching of issue 16
(:func:`continuum.corrections.corrected_circuit_modes`; geometry/boundary from :mod:`comparisons.realised`).
``--like multibody`` (circuit): the continuum given the multibody circuit's static geometry, wrapped
inertias and wheel conditions, i.e. ``geometry,wrap-inertia,boundary`` (plus any ``--corrections``)
from the multibody circuit of the same parameters (:func:`comparisons.realised.like_multibody`).
"""
from __future__ import annotations

import dataclasses

from continuum.shared.errors import TrackvibError, check_choice, check_positive

DEFAULT_FMAX_HZ = {"circuit": 20.0, "test-span": 150.0}  # contract defaults (shared/notes/cli.md)
MULTIBODY_ONLY = (("pitches", "--pitches"), ("bending_stiffness", "--bending-stiffness"))


def compute(args):
    """Validate ``args`` and return the :class:`continuum.modes.CircuitModes`."""
    from continuum import modes
    from continuum.shared import params
    from continuum.span import check_stretching

    case = check_choice("--case", args.case, DEFAULT_FMAX_HZ)
    stretching = check_stretching(args.stretching)
    for attr, flag in MULTIBODY_ONLY:
        if getattr(args, attr, None) is not None:
            raise TrackvibError(f"{flag} applies to --model multibody only (the continuum model has no pitches "
                                "or bushing bending stiffness)")
    fmax = DEFAULT_FMAX_HZ[case] if args.fmax is None else check_positive("--fmax", args.fmax, "Hz")
    if case == "circuit":
        from comparisons.cases import circuit_from_flags
        circuit, _ = circuit_from_flags(args)  # multibody-only flags were refused above
        return _corrected_circuit_modes(args, circuit, fmax, stretching)
    if getattr(args, "corrections", None):
        raise TrackvibError("--corrections applies to --case circuit only")
    if getattr(args, "like", None):
        raise TrackvibError("--like applies to --case circuit only")
    span = params.load_test_span()
    changes = {}
    if getattr(args, "span_length", None) is not None:
        changes["span_length_m"] = check_positive("--span-length", args.span_length, "m")
    if getattr(args, "tension", None) is not None:
        changes["static_tension_n"] = check_positive("--tension", args.tension, "N")
    if changes:
        span = dataclasses.replace(span, **changes)
    return modes.test_span_modes(span, fmax, stretching)


def _corrected_circuit_modes(args, circuit, fmax, stretching):
    """Circuit modes with ``--corrections`` (:func:`continuum.corrections.corrected_circuit_modes`)."""
    from continuum import modes
    from continuum.corrections import corrected_circuit_modes, parse_corrections
    cs = parse_corrections(getattr(args, "corrections", None))
    like = getattr(args, "like", None)
    if like is not None:
        from comparisons.realised import like_multibody
        check_choice("--like", like, ("multibody",))
        cs, realised = like_multibody(circuit, cs)
        return corrected_circuit_modes(circuit, fmax, cs, realised, stretching)
    if not cs:
        return modes.circuit_modes(circuit, fmax, stretching)
    from comparisons.realised import corrections_flag
    from continuum.corrections import MODE_CORRECTIONS, ordered
    other = [c for c in ordered(cs) if c not in MODE_CORRECTIONS]
    if other:   # refuse before building the multibody statics
        corrected_circuit_modes(circuit, fmax, cs)
    cs, realised = corrections_flag(args)
    return corrected_circuit_modes(circuit, fmax, cs, realised, stretching)


def run(args) -> dict:
    m = compute(args)
    out = {
        "model": "continuum",
        "case": m.case,
        "stretching": m.stretching,
        "fmax_hz": float(m.fmax_hz),
        "frequencies_hz": [float(f) for f in m.frequencies_hz],
        "kind": list(m.kind),
    }
    if m.case == "circuit":
        out["dominant_span"] = [int(s) for s in m.dominant_span]
        if getattr(args, "like", None):
            out["like"] = args.like
            from comparisons.realised import LIKE_MULTIBODY
            from continuum.corrections import ordered, parse_corrections
            out["corrections"] = list(ordered(parse_corrections(getattr(args, "corrections", None))
                                              | frozenset(LIKE_MULTIBODY)))
    out["modal_mass_kg"] = [float(x) for x in m.modal_masses_kg]
    out["dynamic_tension_n_per_m"] = {str(i + 1): [float(x) for x in m.tension_amplitude_n[:, i]]
                                      for i in range(m.chain.n_spans)}
    if m.case == "circuit":
        out["static_tension_n"] = float(m.chain.spans[0].tension_n)
    if m.case == "test-span":
        sp = m.chain.spans[0]
        out["span_length_m"] = float(sp.length_m)
        out["static_tension_n"] = float(sp.tension_n)
        out["irvine_lambda_sq"] = float(sp.irvine_lambda_sq)
    return out


def table(result) -> str:
    lines = [f"continuum {result['case']} modes below {result['fmax_hz']:g} Hz ({result['stretching']} stretching)"]
    if result["case"] == "test-span":
        lines.append(f"span {result['span_length_m']:.5g} m, tension {result['static_tension_n']:.6g} N, "
                     f"Irvine lambda^2 = {result['irvine_lambda_sq']:.4g}")
    head = f"{'mode':>4s} {'frequency_hz':>13s} {'kind':>13s}"
    if "dominant_span" in result:
        head += f" {'span':>5s}"
    lines.append(head + f" {'modal_mass_kg':>14s}")
    for j, f in enumerate(result["frequencies_hz"]):
        row = f"{j + 1:4d} {f:13.5f} {result['kind'][j]:>13s}"
        if "dominant_span" in result:
            row += f" {result['dominant_span'][j]:5d}"
        lines.append(row + f" {result['modal_mass_kg'][j]:14.5g}")
    return "\n".join(lines)


def plot(result, args):
    from continuum.plots import plot_circuit_modes
    return plot_circuit_modes(compute(args), n=4)
