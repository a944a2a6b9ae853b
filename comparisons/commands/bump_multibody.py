"""``trackvib bump --model multibody``: bump-course response of the multibody running track (Figs 10-11).

The roadarm histories alpha_1(t), alpha_5(t) come from the exudyn pitch-plane vehicle of
:mod:`multibody.vehicle` driving the bump course of ``data/excitations.toml`` (the same histories
that drive ``bump --model continuum``).  They are prescribed on the front and rear roadwheels of
the running track of :mod:`multibody.running` (alpha > 0 lifts the wheel relative to the hull),
which runs at the course speed with its polygonal action emerging from pitch engagement.

The running track first ramps up to speed and settles (``settle_time_s`` of ``data/running.toml``:
speed ramp, running tensioner, decay); the vehicle's time axis starts there, and everything
reported (``time_s`` from 0) is the bump run after that settling.  Dynamic tension = station
bushing tension minus its mean over the reported window.  The hull clearance is the data
parameter ``[bump] hull_clearance_m`` minus the largest upward mid-span displacement.
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError, check_positive

SPANS = ("1", "2", "3", "4", "5")


def _inputs(args):
    duration = check_positive("--duration", args.duration, "s")
    rate = check_positive("--sample-rate", args.sample_rate, "Hz")
    if rate > 1e5:
        raise TrackvibError(f"--sample-rate must lie in (0, 100000] (in Hz), got {args.sample_rate!r}")
    return duration, rate


def run(args) -> dict:
    from continuum.shared import params
    from multibody import running
    from multibody.vehicle import roadarm_histories

    duration, rate = _inputs(args)
    course = params.load_bump_course()
    hist = roadarm_histories(course, duration_s=duration, sample_rate_hz=1000.0, progress=True)
    track = running.build_running_track()
    settle = float(track.params.settle_time_s)
    internal_rate = max(float(track.params.sample_rate_hz), rate)

    dt = float(track.params.time_step_s)
    front = running.prescribed_roadarm(hist.time_s, hist.alpha_front_rad, hist.alpha_front_rate_rad_s, settle, dt)
    rear = running.prescribed_roadarm(hist.time_s, hist.alpha_rear_rad, hist.alpha_rear_rate_rad_s, settle, dt)
    res = running.simulate(track, hist.speed_m_s, settle + duration, roadarm_front=front, roadarm_rear=rear,
                           progress=True, sample_rate_hz=internal_rate)
    t_rel = res.time_s - settle
    keep = t_rel >= -1e-9
    t_rel = t_rel[keep]
    if t_rel.size < 2:
        raise TrackvibError("multibody bump run produced no samples after the settling time")
    v = res.midspan_transverse_m[keep]          # (nt, 5)
    ten = res.station_tension_n[keep]
    dyn = ten - ten.mean(axis=0)
    t_out = np.arange(0.0, duration + 0.5 / rate, 1.0 / rate)
    t_out = t_out[t_out <= min(duration, t_rel[-1]) + 1e-12]

    def resample(t, x):
        return [float(val) for val in np.interp(t_out, t, x)]

    clearance = float(course.hull_clearance_m)
    return {
        "model": "multibody",
        "duration_s": duration,
        "sample_rate_hz": rate,
        "speed_m_s": float(hist.speed_m_s),
        "course_speed_mph": float(course.speed_mph),
        "pitch_passing_hz": float(res.pitch_passing_hz),
        "settle_time_s": settle,
        "time_s": [float(x) for x in t_out],
        "roadarm_front_rad": resample(hist.time_s, hist.alpha_front_rad),
        "roadarm_rear_rad": resample(hist.time_s, hist.alpha_rear_rad),
        "midspan_transverse_m": {s: resample(t_rel, v[:, i]) for i, s in enumerate(SPANS)},
        "peak_m": {s: float(np.abs(v[:, i]).max()) for i, s in enumerate(SPANS)},
        "rms_m": {s: float(np.sqrt(np.mean(v[:, i] ** 2))) for i, s in enumerate(SPANS)},
        "dynamic_tension_peak_n": {s: float(np.abs(dyn[:, i]).max()) for i, s in enumerate(SPANS)},
        "hull_clearance_m": clearance,
        "min_clearance_m": {s: float(clearance - v[:, i].max()) for i, s in enumerate(SPANS)},
        "vehicle_max_jounce_m": float(hist.max_jounce_m),
    }


def table(result) -> str:
    lines = [f"multibody bump course: {result['duration_s']:g} s at {result['speed_m_s']:.4g} m/s "
             f"(after {result['settle_time_s']:g} s of settling), pitch passing {result['pitch_passing_hz']:.4g} Hz",
             "span     peak_m      rms_m   dynamic_tension_peak_n   min_clearance_m"]
    for s in SPANS:
        lines.append(f"{s:>4s} {result['peak_m'][s]:10.4g} {result['rms_m'][s]:10.4g} "
                     f"{result['dynamic_tension_peak_n'][s]:24.6g} {result['min_clearance_m'][s]:17.4g}")
    return "\n".join(lines)


def plot(result, args):
    from matplotlib.figure import Figure

    t = np.array(result["time_s"])
    fig = Figure(figsize=(8, 6), constrained_layout=True)
    axes = fig.subplots(2, 1, sharex=True)
    axes[0].plot(t, np.degrees(result["roadarm_front_rad"]), label="front roadarm")
    axes[0].plot(t, np.degrees(result["roadarm_rear_rad"]), label="rear roadarm")
    axes[0].set_ylabel("roadarm angle (deg)")
    axes[0].legend()
    for s in SPANS:
        axes[1].plot(t, np.array(result["midspan_transverse_m"][s]) * 100, lw=0.7, label=f"span {s}")
    axes[1].axhline(result["hull_clearance_m"] * 100, color="k", ls="--", lw=0.8, label="hull clearance")
    axes[1].set_ylabel("mid-span transverse (cm)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(ncol=3, fontsize=8)
    axes[0].set_title("multibody running track on the bump course (cf. Figs 10-11)")
    return fig
