"""``trackvib frf --model multibody``: harmonic response of the exudyn chain models.

``--case test-span`` (input ``actuator``, longitudinal actuator motion at the right end): the
Fig 5 accelerance, i.e. acceleration of the accelerometer pin (between pitches 2 and 3) per
load-cell force, transverse and longitudinal, from the linearised span with modal damping
``--damping`` on all of its modes (:func:`multibody.rig.accelerance`); default 0-140 Hz.
``--case circuit``: dispatched to :mod:`comparisons.commands.circuit_multibody` (``frf(args)``).
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError, check_band, check_int, check_positive, check_range
from continuum.shared.params import load_test_span_meta

from .modes_multibody import circuit_command, test_span_inputs


def _peaks(freq, mag) -> list:
    """Frequencies (Hz) of the interior local maxima of a magnitude curve."""
    m = np.asarray(mag)
    i = np.nonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:]))[0] + 1
    return [float(freq[k]) for k in i]


def run(args) -> dict:
    if args.case == "circuit":
        return circuit_command().frf(args)
    from multibody import rig as ts

    if args.input not in (None, "actuator"):
        raise TrackvibError(f"--input {args.input!r} is not an input of the test span; valid: actuator")
    if args.direction != "longitudinal":
        raise TrackvibError("--direction: the test-span actuator moves along the chord; valid: longitudinal")
    check_positive("--amplitude", args.amplitude, "m")
    meta = load_test_span_meta()
    fmax = float(meta["frequency_band_max_hz"]) if args.fmax is None else args.fmax
    fmin, fmax = check_band(args.fmin, fmax, "--fmin", "--fmax")
    points = check_int("--points", args.points, 2)
    zeta = check_range("--damping", args.damping, 0.0, 1.0)
    model = ts.build_test_span(**test_span_inputs(args))
    freq = np.linspace(fmin, fmax, points)
    acc = ts.accelerance(model, freq, zeta)
    tr, lo = np.abs(acc["transverse"]), np.abs(acc["longitudinal"])
    bad = ~(np.isfinite(tr) & np.isfinite(lo))
    if np.any(bad):
        raise TrackvibError(f"accelerance is unbounded at {freq[bad][0]:.6g} Hz (undamped resonance or zero "
                            "load-cell force); use --damping > 0 or another frequency grid")
    return {
        "model": "multibody",
        "case": "test-span",
        "input": "actuator",
        "direction": "longitudinal",
        "damping_ratio": float(zeta),
        "damping_model": "modal damping on every mode of the linearised span (actuator coordinates prescribed)",
        "pitches": int(model.pitches),
        "static_tension_n": float(model.static_tension_n),
        "accelerometer_after_pitch": int(model.accelerometer_pin),
        "frequency_hz": [float(f) for f in freq],
        "accelerance_transverse_m_s2_per_n": [float(v) for v in tr],
        "accelerance_longitudinal_m_s2_per_n": [float(v) for v in lo],
        "transverse_peaks_hz": _peaks(freq, tr),
        "longitudinal_peaks_hz": _peaks(freq, lo),
    }


def plot(result, args):
    if result.get("case") != "test-span":
        mod = circuit_command()
        if not hasattr(mod, "plot_frf"):
            raise TrackvibError("--plot is not available for frf --model multibody --case circuit")
        return mod.plot_frf(result, args)
    from comparisons.output import pyplot
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    f = np.asarray(result["frequency_hz"])
    for ax, key, name in ((axes[0], "accelerance_transverse_m_s2_per_n", "transverse"),
                          (axes[1], "accelerance_longitudinal_m_s2_per_n", "longitudinal")):
        y = np.asarray(result[key])
        ax.semilogy(f[y > 0], y[y > 0], lw=1.2)
        ax.set_ylabel(f"{name}, m/s² per N")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].set_xlabel("frequency, Hz")
    axes[0].set_title(f"multibody test span (Fig 5): {result['pitches']} pitches, "
                      f"T = {result['static_tension_n'] / 1e3:.1f} kN, zeta = {result['damping_ratio']:g}")
    fig.tight_layout()
    return fig
