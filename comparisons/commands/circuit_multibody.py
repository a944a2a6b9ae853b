"""``--model multibody --case circuit`` for ``trackvib modes`` and ``trackvib frf``.

Dispatched from :mod:`comparisons.commands.modes_multibody` / ``frf_multibody``: ``modes(args)``
builds the closed exudyn circuit (:mod:`multibody.circuit`), tensions it to P0, and lists its
linearised modes below ``--fmax`` (default 20 Hz); ``frf(args)`` returns the harmonic response to
roadwheel motion (:mod:`multibody.circuit_response`, default Fig 8: front roadwheel,
longitudinal, 3.05 cm, 0-14 Hz, 1401 points, 5 % modal damping on all multibody modes).
``modes_table``, ``frf_table``, ``plot_modes`` and ``plot_frf`` render the results.
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError, check_band, check_int, check_positive, check_range
from continuum.shared.layout import LAYOUT

CIRCUIT_FMAX_HZ = 20.0  # contract default (shared/notes/cli.md)


def _case(args) -> tuple:
    """(CircuitParameters, CircuitOptions) of the flags (:func:`comparisons.cases.circuit_from_flags`)."""
    from comparisons.cases import circuit_from_flags
    from multibody.circuit import CircuitOptions

    circuit, options = circuit_from_flags(args)
    return circuit, CircuitOptions(**options)


def _static(model) -> dict:
    st = model.static
    return {
        "static_tension_n": [float(t) for t in st.mean_tension_n],
        "static_tension_min_n": [float(t) for t in st.min_tension_n],
        "static_tension_max_n": [float(t) for t in st.max_tension_n],
        "static_midspan_sag_m": [float(s) for s in st.midspan_sag_m],
        "tensioner_offset_m": float(st.tensioner_offset_m),
        "target_tension_n": float(model.static_tension_n),
        "pitches": int(model.pitch_count),
        "bending_stiffness_nm_per_rad": float(model.chains[0].bushing.bending_stiffness_nm_per_rad),
    }


def modes(args) -> dict:
    """JSON result of ``trackvib modes --model multibody --case circuit``."""
    from multibody import circuit as cc

    fmax = CIRCUIT_FMAX_HZ if getattr(args, "fmax", None) is None else check_positive("--fmax", args.fmax, "Hz")
    model = cc.build_circuit(*_case(args))
    cc.solve_static(model)
    m = cc.modes(model, fmax)
    out = {"model": "multibody", "case": "circuit", "fmax_hz": float(fmax),
           "frequencies_hz": [float(f) for f in m.frequencies_hz], "kind": list(m.kinds),
           "dominant_span": [int(s) for s in m.dominant_span],
           "longitudinal_fraction": [float(x) for x in m.longitudinal_fraction]}
    out.update(_static(model))
    # shapes at the pins (for plots and MAC): static pin positions and the displacement along
    # each span's upward normal, per mode (mass-normalised, m per sqrt(kg))
    out["static_pin_positions_m"] = {str(s): [[float(x), float(y)] for x, y in model.static.pin_positions_m[s]]
                                     for s in cc.SPANS}
    out["span_normals"] = {str(s): [float(v) for v in cc._span_axes(model, s)[2]] for s in cc.SPANS}
    out["shape_transverse"] = [{str(s): [float(v) for v in m.pin_shapes[s][2][:, j]] for s in cc.SPANS}
                               for j in range(len(m.frequencies_hz))]
    return out


def modes_table(result: dict) -> str:
    lines = [f"multibody circuit: {result['pitches']} pitches, k_t = {result['bending_stiffness_nm_per_rad']:g} N m/rad, "
             f"tensioner offset {result['tensioner_offset_m'] * 1e3:+.3f} mm",
             "span  static_tension_n  midspan_sag_mm"]
    for s, (t, sag) in enumerate(zip(result["static_tension_n"], result["static_midspan_sag_m"]), 1):
        lines.append(f"{s:>4d}  {t:>16.1f}  {sag * 1e3:>14.3f}")
    lines.append(f"{'mode':>4s} {'frequency_hz':>13s} {'kind':>13s} {'span':>5s}")
    for i, (f, k, s) in enumerate(zip(result["frequencies_hz"], result["kind"], result["dominant_span"]), 1):
        lines.append(f"{i:>4d} {f:>13.4f} {k:>13s} {s:>5d}")
    return "\n".join(lines)


def frf(args) -> dict:
    """JSON result of ``trackvib frf --model multibody --case circuit``."""
    from continuum.shared.params import load_fig8
    from multibody import circuit as cc
    from multibody import circuit_response as cr

    fig8 = load_fig8()
    inp = "front-roadwheel" if getattr(args, "input", None) is None else args.input
    if inp not in cr.INPUTS:
        raise TrackvibError(f"--input {inp!r} is not an input of the circuit; valid: {', '.join(cr.INPUTS)}")
    direction = getattr(args, "direction", "longitudinal") or "longitudinal"
    amplitude = check_positive("--amplitude", getattr(args, "amplitude", fig8.amplitude_m), "m")
    fmax = fig8.frequency_max_hz if getattr(args, "fmax", None) is None else args.fmax
    fmin, fmax = check_band(getattr(args, "fmin", 0.0), fmax, "--fmin", "--fmax")
    points = check_int("--points", getattr(args, "points", 1401), 2, 100000)
    zeta = check_range("--damping", getattr(args, "damping", 0.05), 0.0, 1.0)
    model = cc.build_circuit(*_case(args))
    cc.solve_static(model)
    freq = np.linspace(fmin, fmax, points)
    r = cr.harmonic_response(model, freq, amplitude_m=amplitude, damping_ratio=zeta, input=inp, direction=direction)
    v, t = r.midspan_transverse_amplitude_m, r.dynamic_tension_amplitude_n
    if not all(np.all(np.isfinite(v[s])) and np.all(np.isfinite(t[s])) for s in cc.SPANS):
        raise TrackvibError("harmonic response is unbounded (undamped resonance on the grid); use --damping > 0")
    out = {"model": "multibody", "case": "circuit", "input": inp, "direction": direction,
           "amplitude_m": float(amplitude), "damping": float(zeta), "modes": "all",
           "frequency_hz": [float(x) for x in freq],
           "midspan_transverse_amplitude_m": {str(s): [float(x) for x in v[s]] for s in cc.SPANS},
           "dynamic_tension_amplitude_n": {str(s): [float(x) for x in t[s]] for s in cc.SPANS}}
    out.update(_static(model))
    return out


def frf_table(result: dict) -> str:
    f = np.asarray(result["frequency_hz"])
    lines = [f"multibody circuit FRF: {result['input']} {result['direction']}, amplitude {result['amplitude_m']:g} m, "
             f"damping {result['damping']:g} (modal, all modes), {result['pitches']} pitches",
             "span  peak_midspan_m  at_hz  peak_dyn_tension_n  at_hz"]
    for s in LAYOUT.span_keys:
        a = np.asarray(result["midspan_transverse_amplitude_m"][s])
        t = np.asarray(result["dynamic_tension_amplitude_n"][s])
        lines.append(f"{s:>4s}  {a.max():>14.5g}  {f[a.argmax()]:>5.2f}  {t.max():>18.6g}  {f[t.argmax()]:>5.2f}")
    return "\n".join(lines)


def plot_modes(result: dict, args=None, max_modes: int = 8):
    """Fig 7 analogue: the first modes drawn on the static upper run (transverse pin motion)."""
    from matplotlib.figure import Figure

    n = min(max_modes, len(result["frequencies_hz"]))
    fig = Figure(figsize=(10, 1.3 + 1.25 * max(n, 1)))
    pins = {s: np.asarray(p) for s, p in result["static_pin_positions_m"].items()}
    normals = {s: np.asarray(v) for s, v in result["span_normals"].items()}
    for j in range(max(n, 1)):
        ax = fig.add_subplot(max(n, 1), 1, j + 1)
        for s, p in pins.items():
            ax.plot(p[:, 0], p[:, 1], color="0.7", lw=1)
        if j < n:
            shape = result["shape_transverse"][j]
            peak = max(max(abs(v) for v in vals) for vals in shape.values()) or 1.0
            scale = 0.15 / peak
            for s, p in pins.items():
                v = np.asarray(shape[s]) * scale
                q = p + np.outer(v, normals[s])
                ax.plot(q[:, 0], q[:, 1], "o-", ms=2, lw=1.2)
            ax.set_ylabel(f"{result['frequencies_hz'][j]:.2f} Hz\nspan {result['dominant_span'][j]}", fontsize=7)
        ax.set_aspect("equal")
        ax.set_yticks([])
        ax.tick_params(labelsize=7)
    fig.axes[0].set_title(f"multibody circuit modes ({result['pitches']} pitches): transverse pin motion on the "
                          "static upper run (scaled)", fontsize=9)
    fig.axes[-1].set_xlabel("x forward (m)")
    fig.tight_layout()
    return fig


def plot_frf(result: dict, args=None):
    """Mid-span transverse amplitude and dynamic tension vs frequency (Fig 8 analogue)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6.5))
    ax1, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2, sharex=None)
    f = result["frequency_hz"]
    for s in LAYOUT.span_keys:
        ax1.semilogy(f, result["midspan_transverse_amplitude_m"][s], label=f"span {s}")
        ax2.semilogy(f, result["dynamic_tension_amplitude_n"][s], label=f"span {s}")
    ax1.set_ylabel("mid-span transverse amplitude (m)")
    ax2.set_ylabel("dynamic tension amplitude (N)")
    ax2.set_xlabel("frequency (Hz)")
    ax1.set_title(f"multibody circuit ({result['pitches']} pitches): {result['input']} {result['direction']} "
                  f"{result['amplitude_m']:g} m, zeta = {result['damping']:g}", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
