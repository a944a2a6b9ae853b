"""``trackvib bump --model continuum``: bump-course response of the continuum model (Figs 10-11).

The roadarm histories alpha_1(t), alpha_5(t) come from the pitch-plane vehicle of
:mod:`multibody.vehicle` driving the bump course of ``data/excitations.toml`` (this harness
module is the only place where the two models meet); they drive the ``--modes``-mode continuum
model through eqs (17)-(18), with the polygonal action of the course speed superposed
(eqs 19-23), stepped exactly at 1 kHz (:mod:`continuum.timeresponse`).  Outputs are resampled
to ``--sample-rate``; peaks and RMS values are taken from the 1 kHz signals.  The smallest
clearance to the hull is ``[bump] hull_clearance_m`` (data/excitations.toml) minus the largest
upward (V > 0) mid-span displacement, as for ``--model multibody``.

``--corrections a,b``: issue 16's corrections (:mod:`continuum.corrections`); ``transport`` at the course speed.
"""
from __future__ import annotations

import numpy as np

from comparisons import cases
from continuum.shared import metrics
from continuum.shared.errors import TrackvibError, check_int, check_positive
from continuum.shared.layout import LAYOUT

#: Internal time-response sampling, Hz (1 kHz, data/excitations.toml).
INTERNAL_RATE_HZ = cases.bump_time_response_rate_hz()


def _histories(duration_s: float, rate_hz: float):
    from multibody.vehicle import roadarm_histories
    return roadarm_histories(duration_s=duration_s, sample_rate_hz=rate_hz, progress=False)


def run(args) -> dict:
    from comparisons.commands import refuse_multibody_flags
    refuse_multibody_flags(args)
    from continuum import forcing
    from continuum.shared import params

    duration = check_positive("--duration", args.duration, "s")
    rate = check_positive("--sample-rate", args.sample_rate, "Hz")
    modes = check_int("--modes", args.modes, 1)
    if rate > 1e5:
        raise TrackvibError(f"--sample-rate must lie in (0, 100000] (in Hz), got {args.sample_rate!r}")
    internal = max(INTERNAL_RATE_HZ, rate)
    course = params.load_bump_course()
    hist = _histories(duration, internal)
    from comparisons.realised import corrections_flag
    cs, realised = corrections_flag(args)
    from continuum.corrections import sprocket_condition
    sprocket = sprocket_condition(cs, realised, args.sprocket)
    r = forcing.roadarm_time_response(
        params.load_circuit(), hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad,
        speed_m_s=hist.speed_m_s, alpha_front_accel_rad_s2=hist.alpha_front_accel_rad_s2,
        alpha_rear_accel_rad_s2=hist.alpha_rear_accel_rad_s2, modes=modes,
        damping=params.load_circuit().modal_damping_ratio, corrections=cs, realised=realised, sprocket=args.sprocket)
    t_out = np.arange(0.0, hist.time_s[-1] + 0.5 / rate, 1.0 / rate)
    t_out = t_out[t_out <= hist.time_s[-1] + 1e-12]

    def resample(x):
        return [float(v) for v in np.interp(t_out, r.time_s, x)]

    v = r.midspan_transverse_m
    out = {
        "model": "continuum",
        "modes": int(modes),
        "sprocket": sprocket,
        "duration_s": duration,
        "sample_rate_hz": rate,
        "speed_m_s": float(hist.speed_m_s),
        "course_speed_mph": float(course.speed_mph),
        "polygonal_frequency_hz": r.polygonal_frequency_hz,
        "time_s": [float(x) for x in t_out],
        "roadarm_front_rad": resample(r.alpha_front_rad),
        "roadarm_rear_rad": resample(r.alpha_rear_rad),
        "midspan_transverse_m": {str(i + 1): resample(v[i]) for i in range(LAYOUT.n_spans)},
        "peak_m": {str(i + 1): float(np.abs(v[i]).max()) for i in range(LAYOUT.n_spans)},
        "rms_m": {str(i + 1): metrics.rms(v[i]) for i in range(LAYOUT.n_spans)},
        "dynamic_tension_peak_n": {str(i + 1): float(np.abs(r.dynamic_tension_n[i]).max()) for i in range(LAYOUT.n_spans)},
        "hull_clearance_m": float(course.hull_clearance_m),
        "min_clearance_m": {str(i + 1): float(course.hull_clearance_m - v[i].max()) for i in range(LAYOUT.n_spans)},
    }
    if cs:
        from continuum.corrections import ordered
        out["corrections"] = list(ordered(cs))
    return out


def table(result) -> str:
    lines = [f"continuum bump course: {result['duration_s']:g} s at {result['speed_m_s']:.4g} m/s, "
             f"{result['modes']} modes, polygonal action at {result['polygonal_frequency_hz']:.4g} Hz",
             "span     peak_m      rms_m   dynamic_tension_peak_n"]
    for s in LAYOUT.span_keys:
        lines.append(f"{s:>4s} {result['peak_m'][s]:10.4g} {result['rms_m'][s]:10.4g} "
                     f"{result['dynamic_tension_peak_n'][s]:24.6g}")
    return "\n".join(lines)


def plot(result, args):
    from comparisons.output import pyplot
    plt = pyplot()

    t = np.array(result["time_s"])
    v3 = np.array(result["midspan_transverse_m"]["3"])
    fig, axes = plt.subplots(3, 1, figsize=(8, 8))
    axes[0].plot(t, result["roadarm_front_rad"], label="front roadarm")
    axes[0].plot(t, result["roadarm_rear_rad"], label="rear roadarm")
    axes[0].set_ylabel("roadarm angle (rad)")
    axes[0].legend(fontsize=8)
    for s in LAYOUT.span_keys:
        axes[1].plot(t, np.array(result["midspan_transverse_m"][s]) * 100, lw=0.6, label=f"span {s}")
    axes[1].set_ylabel("mid-span transverse (cm)")
    axes[1].legend(ncol=5, fontsize=8)
    k = int(np.abs(v3).argmax())            # zoom on the span-3 peak (cf. Fig 11b)
    window = (t >= t[k] - 1.0) & (t <= t[k] + 1.0)
    axes[2].plot(t[window], v3[window] * 100, color="C2", lw=0.9)
    axes[2].set_ylabel("span 3 (cm), zoom")
    axes[2].set_xlabel("time (s)")
    axes[0].set_title(f"continuum bump course ({result['modes']} modes; cf. Figs 10-11); "
                      f"polygonal action {result['polygonal_frequency_hz']:.3g} Hz")
    fig.tight_layout()
    return fig
