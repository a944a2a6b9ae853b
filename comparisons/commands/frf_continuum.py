"""``trackvib frf --model continuum``: harmonic frequency response of the continuum model.

``--case circuit`` (paper sec 4.4.1, Fig 8): harmonic roadwheel displacement (``--input``
front-/rear-roadwheel, ``--direction`` longitudinal = along the end span's tangent, transverse =
along its normal) of ``--amplitude`` m; mid-span transverse amplitude and dynamic tension
amplitude of each span from the ``--modes``-mode expansion with modal damping ``--damping``
(static + mode-acceleration correction, :mod:`continuum.forcing`).

``--case test-span`` (paper sec 3, Fig 5): accelerance of the fixed-fixed span at the
accelerometers per load-cell force for the actuator's longitudinal motion, closed form
(:func:`continuum.direct.test_span_accelerance`, no modal truncation; ``--damping`` zeta enters
as the hysteretic loss factor 2 zeta; ``--modes`` does not apply).

``--corrections a,b`` (circuit): issue 16's corrections (:mod:`continuum.corrections`; geometry and
boundary from the multibody statics through :mod:`comparisons.realised`), ``--speed-mph`` the track speed of
``transport`` (default at rest).
"""
from __future__ import annotations

import numpy as np

from comparisons import cases
from continuum.shared.errors import TrackvibError, check_choice, check_int, check_nonnegative
from continuum.shared.layout import LAYOUT
from continuum.shared.params import load_test_span_meta

#: Default band tops, Hz: Fig 8 (14 Hz) and the test-span measurement band (140 Hz), from data/.
DEFAULT_FMAX_HZ = {"circuit": cases.fig8().frequency_max_hz,
                   "test-span": float(load_test_span_meta()["frequency_band_max_hz"])}
DEFAULT_INPUT = {"circuit": "front-roadwheel", "test-span": "actuator"}


def _spanmap(array_f_by_5) -> dict:
    return LAYOUT.span_map([float(x) for x in array_f_by_5[:, i]] for i in range(LAYOUT.n_spans))


def run(args) -> dict:
    from comparisons import cases
    from continuum import forcing

    case = check_choice("--case", args.case, DEFAULT_FMAX_HZ)
    inp = DEFAULT_INPUT[case] if args.input is None else args.input
    amplitude = forcing.check_amplitude(args.amplitude)
    fmax = DEFAULT_FMAX_HZ[case] if args.fmax is None else args.fmax
    f = forcing.check_frequencies(args.fmin, fmax, args.points)
    damping = forcing.check_damping(args.damping)
    modes = check_int("--modes", args.modes, 1)
    if case == "test-span":
        if getattr(args, "corrections", None) or getattr(args, "speed_mph", None) is not None \
                or getattr(args, "sprocket", None) is not None:
            raise TrackvibError("--corrections, --speed-mph and --sprocket apply to --case circuit only")
        check_choice("--input for --case test-span", inp, ("actuator",))
        if args.direction != "longitudinal":
            raise TrackvibError("--direction for --case test-span must be longitudinal (the actuator moves along the span)")
        return _test_span(f, damping, amplitude)
    check_choice("--input for --case circuit", inp, ("front-roadwheel", "rear-roadwheel"))
    circuit, _ = cases.circuit_from_flags(args)
    from comparisons.realised import corrections_flag
    cs, realised = corrections_flag(args)
    from continuum.corrections import sprocket_condition
    sprocket = sprocket_condition(cs, realised, args.sprocket)
    speed = None
    if getattr(args, "speed_mph", None) is not None:
        from continuum.shared import params
        speed = params.MPH * check_nonnegative("--speed-mph", args.speed_mph, "mph")
    r = forcing.harmonic_response(circuit, f, inp, args.direction, amplitude, modes, damping,
                                  corrections=cs, track_speed_m_s=speed, realised=realised,
                                  sprocket=args.sprocket)
    if cs:
        from continuum.corrections import corrected_model, ordered
        cm = corrected_model(circuit, cs, modes, damping, speed, realised=realised)
        basis_w = cm.model.base.frequencies_rad_s if hasattr(cm.model, "base") else cm.model.frequencies_rad_s
    else:
        basis_w = forcing.circuit_basis(circuit, modes, sprocket=sprocket).frequencies_rad_s
    out = {
        "model": "continuum",
        "case": "circuit",
        "input": inp,
        "direction": args.direction,
        "amplitude_m": amplitude,
        "modes": int(modes),
        "damping": damping,
        "sprocket": sprocket,
        "mode_frequencies_hz": [float(w / (2 * np.pi)) for w in basis_w],
        "frequency_hz": [float(x) for x in f],
        "midspan_transverse_amplitude_m": _spanmap(np.abs(r.midspan_transverse_m)),
        "dynamic_tension_amplitude_n": _spanmap(np.abs(r.dynamic_tension_n)),
    }
    if cs:
        out["corrections"] = list(ordered(cs))
        if speed is not None:
            out["track_speed_m_s"] = float(speed)
    return out


def _test_span(f, damping, amplitude):
    from continuum import direct
    from continuum.shared import params

    ts = params.load_test_span()
    positive = f > 0
    tr = np.zeros(len(f), complex)
    lo = np.zeros(len(f), complex)
    if positive.any():
        tr[positive], lo[positive] = direct.test_span_accelerance(ts, f[positive], 2 * damping)
    return {
        "model": "continuum",
        "case": "test-span",
        "input": "actuator",
        "direction": "longitudinal",
        "amplitude_m": amplitude,
        "damping": damping,
        "method": "closed form, quasi-static stretching, hysteretic loss factor 2*damping (no modal truncation)",
        "span_length_m": float(ts.span_length_m),
        "static_tension_n": float(ts.static_tension_n),
        "accelerometer_position_m": float(ts.accelerometer_after_pitch * ts.pitch_length_m),
        "frequency_hz": [float(x) for x in f],
        "accelerance_transverse_m_s2_per_n": [float(x) for x in np.abs(tr)],
        "accelerance_longitudinal_m_s2_per_n": [float(x) for x in np.abs(lo)],
    }


def table(result) -> str:
    if result["case"] == "test-span":
        lines = [f"continuum test-span accelerance per load-cell force ({result['method']})",
                 f"{'frequency_hz':>12s} {'transverse':>14s} {'longitudinal':>14s}"]
        step = max(1, len(result["frequency_hz"]) // 40)
        for k in range(0, len(result["frequency_hz"]), step):
            lines.append(f"{result['frequency_hz'][k]:12.4g} {result['accelerance_transverse_m_s2_per_n'][k]:14.4e} "
                         f"{result['accelerance_longitudinal_m_s2_per_n'][k]:14.4e}")
        return "\n".join(lines)
    f = np.array(result["frequency_hz"])
    lines = [f"continuum circuit FRF: {result['amplitude_m']:g} m {result['direction']} at the {result['input']}, "
             f"{result['modes']} modes, damping {result['damping']:g}",
             "span  peak mid-span amplitude (m)  at (Hz)   peak dynamic tension (N)  at (Hz)"]
    for s in LAYOUT.span_keys:
        v = np.array(result["midspan_transverse_amplitude_m"][s])
        t = np.array(result["dynamic_tension_amplitude_n"][s])
        lines.append(f"{s:>4s}  {v.max():27.4g}  {f[v.argmax()]:7.3f}   {t.max():24.4g}  {f[t.argmax()]:7.3f}")
    return "\n".join(lines)


def plot(result, args):
    from comparisons.output import pyplot
    plt = pyplot()

    f = result["frequency_hz"]
    if result["case"] == "test-span":
        fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        axes[0].semilogy(f, result["accelerance_transverse_m_s2_per_n"])
        axes[0].set_ylabel("transverse (m/s^2/N)")
        axes[1].semilogy(f, result["accelerance_longitudinal_m_s2_per_n"])
        axes[1].set_ylabel("longitudinal (m/s^2/N)")
        axes[1].set_xlabel("frequency (Hz)")
        axes[0].set_title("continuum test span: accelerance per load-cell force (cf. Fig 5)")
        fig.tight_layout()
        return fig
    fig, axes = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for s in LAYOUT.span_keys:
        axes[0].plot(f, np.array(result["midspan_transverse_amplitude_m"][s]) * 100, label=f"span {s}")
        axes[1].plot(f, np.array(result["dynamic_tension_amplitude_n"][s]) / 1e3, label=f"span {s}")
    for fm in result["mode_frequencies_hz"]:
        if fm <= f[-1]:
            axes[0].axvline(fm, color="0.85", lw=0.8, zorder=0)
    axes[0].set_ylabel("mid-span transverse amplitude (cm)")
    axes[1].set_ylabel("dynamic tension amplitude (kN)")
    axes[1].set_xlabel("frequency (Hz)")
    axes[0].legend()
    axes[0].set_title(f"continuum: {result['amplitude_m'] * 100:.3g} cm {result['direction']} at the "
                      f"{result['input']} ({result['modes']} modes; cf. Fig 8)")
    fig.tight_layout()
    return fig
