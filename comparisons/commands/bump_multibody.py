"""``trackvib bump --model multibody``: bump-course response of the multibody running track (Figs 10-11).

The roadarm histories alpha_1(t), alpha_5(t) come from the exudyn pitch-plane vehicle of
:mod:`multibody.vehicle` driving the bump course of ``data/excitations.toml`` (the same histories
that drive ``bump --model continuum``).  They are prescribed on the front and rear roadwheels of
the running track of :mod:`multibody.running` (alpha > 0 lifts the wheel relative to the hull),
which runs at the course speed with its polygonal action emerging from pitch engagement.

The running track first ramps up to speed and settles (``settle_time_s`` of ``data/running.toml``:
speed ramp, running tensioner, decay); the vehicle's time axis starts there, and everything
reported (``time_s`` from 0) is the bump run after that settling.

``--ensemble N`` runs N members (:func:`comparisons.studies.running.bump_ensemble`: course phase
relative to the sprocket's pitch phase and a 1e-9 relative input perturbation) over the sweeper
(``--workers N``, 0 = serial in this process; ``--scheduler ADDRESS``) and adds the JSON key
``ensemble`` (per span: median, 5 / 95 % percentiles and the member values of the peak, RMS,
1 / 99 % tension percentiles and the energy fraction below 5 Hz); the other keys are those of
the first usable member (member 0 unless it failed).  The bump course is chaotic: a single run's
peak is one member, not a reference value.  Dynamic tension = station
bushing tension minus its mean over the reported window.  The hull clearance is the data
parameter ``[bump] hull_clearance_m`` minus the largest upward mid-span displacement.
"""
from __future__ import annotations

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_positive

SPANS = ("1", "2", "3", "4", "5")


def _inputs(args):
    duration = check_positive("--duration", args.duration, "s")
    rate = check_positive("--sample-rate", args.sample_rate, "Hz")
    if rate > 1e5:
        raise TrackvibError(f"--sample-rate must lie in (0, 100000] (in Hz), got {args.sample_rate!r}")
    return duration, rate


def run(args) -> dict:
    from comparisons.commands.polygonal_multibody import sweeper_from_args
    from comparisons.studies import running as study
    from continuum.shared import params
    from continuum.shared.sweep import run_cases, thread_policy
    from multibody.vehicle import roadarm_histories

    duration, rate = _inputs(args)
    members = getattr(args, "ensemble", None)
    if members is not None:
        members = check_int("--ensemble", members, 1)
        if members < study.MIN_USABLE:
            raise TrackvibError(f"--ensemble {members}: ensemble statistics need >= {study.MIN_USABLE} members")
    sweeper = sweeper_from_args(args, default_workers=0 if members is None else None)  # one run: in process
    try:
        course = params.load_bump_course()
        hist = roadarm_histories(course, duration_s=duration, sample_rate_hz=1000.0, progress=not args.json)
        if members is None:
            # the single run is member 0 of the ensemble (unperturbed), on the same code path
            member = run_cases(study.bump_member, study.bump_cases(hist, duration, 1, series_rate_hz=rate), sweeper)[0]
            ensemble = None
            if "error" in member:
                raise TrackvibError(member["error"])
        else:
            ensemble, results = study.bump_ensemble(hist, duration, members, sweeper, series_rate_hz=rate)
            member = next((r for r in results if "error" not in r), None)
        policy = thread_policy(sweeper)
    finally:
        sweeper.close()
    t_out = np.asarray(member["time_s"]) if "time_s" in member else np.zeros(0)

    def resample(t, x):
        return [float(val) for val in np.interp(t_out, t, x)]

    clearance = float(course.hull_clearance_m)
    out = {
        "model": "multibody",
        "duration_s": duration,
        "sample_rate_hz": rate,
        "speed_m_s": float(hist.speed_m_s),
        "course_speed_mph": float(course.speed_mph),
        "pitch_passing_hz": float(member["pitch_passing_hz"]),
        "settle_time_s": float(member["settle_time_s"]),
        "time_step_s": float(member["time_step_s"]),
        "member": int(member["member"]),
        "time_s": [float(x) for x in t_out],
        "roadarm_front_rad": resample(hist.time_s, hist.alpha_front_rad),
        "roadarm_rear_rad": resample(hist.time_s, hist.alpha_rear_rad),
        "midspan_transverse_m": ({s: [float(x) for x in member["midspan_transverse_m"][i]] for i, s in enumerate(SPANS)}
                                 if "midspan_transverse_m" in member else {}),
        "peak_m": {s: float(member["peak_m"][i]) for i, s in enumerate(SPANS)},
        "rms_m": {s: float(member["rms_m"][i]) for i, s in enumerate(SPANS)},
        "dynamic_tension_peak_n": {s: float(member["dynamic_tension_peak_n"][i]) for i, s in enumerate(SPANS)},
        "hull_clearance_m": clearance,
        "min_clearance_m": {s: float(clearance - member["max_upward_m"][i]) for i, s in enumerate(SPANS)},
        "vehicle_max_jounce_m": float(hist.max_jounce_m),
        "threads": policy,
    }
    if ensemble is not None:
        out["ensemble"] = ensemble
    return out


def table(result) -> str:
    lines = [f"multibody bump course: {result['duration_s']:g} s at {result['speed_m_s']:.4g} m/s "
             f"(after {result['settle_time_s']:g} s of settling), pitch passing {result['pitch_passing_hz']:.4g} Hz",
             f"member {result['member']}:",
             "span     peak_m      rms_m   dynamic_tension_peak_n   min_clearance_m"]
    for s in SPANS:
        lines.append(f"{s:>4s} {result['peak_m'][s]:10.4g} {result['rms_m'][s]:10.4g} "
                     f"{result['dynamic_tension_peak_n'][s]:24.6g} {result['min_clearance_m'][s]:17.4g}")
    ens = result.get("ensemble")
    if ens:
        lines.append(f"ensemble: {ens['usable_members']} of {ens['members']} members usable "
                     f"({ens['perturbation']})")
        for f in ens["failed"]:
            lines.append(f"  member {f['member']} failed: {f['cause']}")
        lines.append("span   peak_m median [p05, p95]          rms_m median [p05, p95]")
        for s in SPANS:
            pk, rm = ens[s]["peak_m"], ens[s]["rms_m"]
            lines.append(f"{s:>4s}   {pk['median']:.4g} [{pk['p05']:.4g}, {pk['p95']:.4g}]"
                         f"          {rm['median']:.4g} [{rm['p05']:.4g}, {rm['p95']:.4g}]")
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
        if s in result["midspan_transverse_m"]:
            axes[1].plot(t, np.array(result["midspan_transverse_m"][s]) * 100, lw=0.7, label=f"span {s}")
    axes[1].axhline(result["hull_clearance_m"] * 100, color="k", ls="--", lw=0.8, label="hull clearance")
    axes[1].set_ylabel("mid-span transverse (cm)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(ncol=3, fontsize=8)
    axes[0].set_title("multibody running track on the bump course (cf. Figs 10-11)")
    return fig
