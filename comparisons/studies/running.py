"""Running-track studies (moved out of :mod:`multibody.running`): Fig 9 speed sweep, time-step
convergence, flat-ground phase spread and the bump-course ensemble.

Ensembles (issue 14)
--------------------
With engagement switching the bump course has sensitive dependence on initial conditions (a 1e-9
relative roadarm perturbation diverges within ~1 s after the first obstacle), so a single run's
peak is not a reference value.  :func:`bump_ensemble` runs N members that differ only by
physically meaningless perturbations (:data:`PERTURBATION`): member k (0 .. N-1) applies the
course ``k / N`` of a pitch-passing period later relative to the sprocket's pitch phase
(``roadarm_delay_s`` of :func:`multibody.running.simulate`; its reporting window starts as much
later, so every member reports the same span of the course) and scales the roadarm inputs by
(1 + 1e-9 k).  Member 0 is the unperturbed run.  Each output is reported as
``{"median", "p05", "p95", "members": [...]}`` over the usable members (linear-interpolated
percentiles, :func:`numpy.percentile`); a member that diverges or loses a pin is listed in
``failed`` with its cause; fewer than :data:`MIN_USABLE` usable members is an error.

Per member and span (over the reported window, after the settling time): ``peak_m`` = max |v|,
``rms_m`` (v about the static shape), ``tension_p01_n`` / ``tension_p99_n`` = 1st / 99th
percentile of the station bushing tension, ``energy_below_5hz_fraction`` = share of the variance
of v (Welch PSD, 10 s Hann segments, mean removed) below 5 Hz.

Command line: ``python -m comparisons.studies.running --convergence [--speeds ..] [--steps ..]``
or ``--phases [--speeds ..]`` (flat-ground phase spread).
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared.errors import TrackvibError, check_int, check_positive

SPANS = (1, 2, 3, 4, 5)
MIN_USABLE = 3
INPUT_PERTURBATION = 1e-9
PERTURBATION = ("member k of N: course (roadarm histories) applied k/N of a pitch-passing period later relative "
                "to the sprocket's pitch phase (reporting window shifted with it), roadarm inputs scaled by "
                "(1 + 1e-9 k); member 0 unperturbed")
ENSEMBLE_KEYS = ("peak_m", "rms_m", "tension_p01_n", "tension_p99_n", "energy_below_5hz_fraction")
ENERGY_SPLIT_HZ = 5.0


# ============================================================================= Fig 9 speed sweep
def polygonal_sweep(speeds_mph, sweeper=None, **case) -> "pandas.DataFrame":
    """Steady mid-span amplitude per span over speeds (Fig 9 analog), one exudyn run per speed.

    Parameters
    ----------
    speeds_mph : sequence of float
    sweeper : continuum.shared.sweep.Sweeper, optional
        Serial by default; Dask for parallel runs.
    **case
        Extra keys of :func:`multibody.running.run_speed_case` (e.g. ``time_step_s``,
        ``damping_ratio``, ``sprocket_delay_s``).

    Returns
    -------
    pandas.DataFrame
        One row per speed: ``speed_mph``, ``pitch_passing_hz``, ``amplitude_span1_m`` ..
        ``amplitude_span5_m`` (pitch-passing harmonic), ``half_ptp_span1_m`` .., and
        ``mean_span_tension_n``.
    """
    import pandas as pd
    from continuum.shared.sweep import run_cases
    from multibody.running import run_speed_case
    speeds = [check_positive("speed_mph", s, "mph") for s in speeds_mph]
    cases = [dict(case, speed_mph=float(s)) for s in speeds]
    results = run_cases(run_speed_case, cases, sweeper, desc="polygonal multibody")
    rows = [{"speed_mph": r["speed_mph"], "pitch_passing_hz": r["pitch_passing_hz"],
             **span_columns("amplitude", r["midspan_transverse_amplitude_m"]),
             **span_columns("half_ptp", r["midspan_half_peak_to_peak_m"]),
             "mean_span_tension_n": r["mean_span_tension_n"], "wall_time_s": r["wall_time_s"]} for r in results]
    return pd.DataFrame(rows)


def span_columns(name, values) -> dict:
    """``{name}_span1_m`` .. ``{name}_span5_m`` from five per-span values."""
    return {f"{name}_span{i}_m": values[i - 1] for i in SPANS}


def convergence_study(speeds_mph=(1.6, 5.0), time_steps_s=(1e-3, 5e-4, 2.5e-4), sweeper=None) -> "pandas.DataFrame":
    """Time-step convergence of the steady amplitudes (the study behind ``time_step_s``).

    Each speed is run at each step; for each step but the smallest, ``change_on_halving`` is the
    largest change of a span's steady pitch-passing amplitude when the step is halved, relative to
    the largest span amplitude at that speed (the 2 % criterion of data/running.toml).  Measured
    table: benchmarks/README.md ("Running track: time-step convergence").

    Returns
    -------
    pandas.DataFrame
        One row per (speed, step): ``speed_mph``, ``time_step_s``, ``amplitude_span1_m`` ..
        ``amplitude_span5_m``, ``mean_span_tension_n``, ``wall_time_s``, ``rtf`` (wall time per
        simulated second) and ``change_on_halving`` (NaN for the smallest step).
    """
    import pandas as pd
    from continuum.shared.sweep import run_cases
    from multibody.running import run_speed_case
    steps = sorted((check_positive("time_step_s", h, "s") for h in time_steps_s), reverse=True)
    cases = [{"speed_mph": float(v), "time_step_s": float(h)} for v in speeds_mph for h in steps]
    results = run_cases(run_speed_case, cases, sweeper, desc="running-track step convergence")
    df = pd.DataFrame([{"speed_mph": r["speed_mph"], "time_step_s": r["time_step_s"],
                        **span_columns("amplitude", r["midspan_transverse_amplitude_m"]),
                        "mean_span_tension_n": r["mean_span_tension_n"], "wall_time_s": r["wall_time_s"],
                        "rtf": r["wall_time_s"] / r["simulated_s"]} for r in results])
    cols = [f"amplitude_span{i}_m" for i in SPANS]
    change = np.full(len(df), np.nan)
    for v, g in df.groupby("speed_mph"):
        g = g.sort_values("time_step_s", ascending=False)
        a = g[cols].to_numpy()
        for k in range(len(g) - 1):
            if math.isclose(g["time_step_s"].iloc[k + 1] * 2.0, g["time_step_s"].iloc[k], rel_tol=1e-9):
                change[g.index[k]] = float(np.max(np.abs(a[k] - a[k + 1])) / np.max(np.abs(a[k + 1])))
    df["change_on_halving"] = change
    return df


def phase_spread(speeds_mph, phases=3, sweeper=None, **case) -> "pandas.DataFrame":
    """Is the flat-ground steady amplitude chaotic?  Each speed run with the sprocket ramp started
    k / phases of a pitch-passing period later (k = 0 .. phases-1, ``sprocket_delay_s``).

    Returns
    -------
    pandas.DataFrame
        One row per speed: ``speed_mph``, ``amplitude_span{i}_m`` (median over phases) and
        ``spread_span{i}`` = (max - min) / max over the phases of the pitch-passing amplitude,
        ``spread_max`` (over spans, relative to the largest span amplitude at that speed).
    """
    import pandas as pd
    from continuum.shared.sweep import run_cases
    from multibody.running import run_speed_case
    from continuum.shared.params import MPH, load_track
    check_int("phases", phases, 1)
    pitch = load_track().pitch_length_m
    cases = []
    for v in speeds_mph:
        f_pp = check_positive("speed_mph", v, "mph") * MPH / pitch
        cases += [dict(case, speed_mph=float(v), sprocket_delay_s=k / (phases * f_pp)) for k in range(phases)]
    res = run_cases(run_speed_case, cases, sweeper, desc="flat-ground phase spread")
    rows = []
    for i, v in enumerate(speeds_mph):
        a = np.array([r["midspan_transverse_amplitude_m"] for r in res[i * phases:(i + 1) * phases]])
        row = {"speed_mph": float(v), **span_columns("amplitude", np.median(a, axis=0))}
        for s in SPANS:
            col = a[:, s - 1]
            row[f"spread_span{s}"] = float((col.max() - col.min()) / col.max()) if col.max() > 0 else 0.0
        row["spread_max"] = float(np.max(a.max(axis=0) - a.min(axis=0)) / a.max())
        row["wall_time_s"] = float(sum(r["wall_time_s"] for r in res[i * phases:(i + 1) * phases]))
        rows.append(row)
    return pd.DataFrame(rows)


# ============================================================================= bump-course ensemble
def energy_fraction_below(time_s, signal, split_hz=ENERGY_SPLIT_HZ, segment_s=10.0) -> float:
    """Fraction of the signal's variance (Welch PSD, Hann, 50 % overlap) below ``split_hz``."""
    from scipy.signal import welch
    t = np.asarray(time_s, float)
    y = np.asarray(signal, float)
    if t.size < 16:
        return float("nan")
    fs = 1.0 / float(np.median(np.diff(t)))
    nper = int(min(t.size, max(16, round(segment_s * fs))))
    f, p = welch(y - y.mean(), fs=fs, nperseg=nper)
    total = np.trapezoid(p, f)
    return float(np.trapezoid(p[f <= split_hz], f[f <= split_hz]) / total) if total > 0 else float("nan")


def member_perturbation(member: int, members: int, pitch_passing_hz: float) -> dict:
    """:func:`multibody.running.simulate` keywords of ensemble member ``member`` (see :data:`PERTURBATION`)."""
    return {"roadarm_delay_s": member / (members * pitch_passing_hz),
            "roadarm_scale": 1.0 + INPUT_PERTURBATION * member}


def bump_member(case: dict) -> dict:
    """One ensemble member on prescribed roadarm histories (module-level, picklable).

    Parameters
    ----------
    case : dict
        ``member``, ``members``, ``speed_m_s``, ``duration_s`` (reported window after settling),
        roadarm samples ``time_s``, ``alpha_front_rad``, ``alpha_front_rate_rad_s``,
        ``alpha_rear_rad``, ``alpha_rear_rate_rad_s``; optional ``overrides`` (RunningParameters
        fields, e.g. ``settle_time_s``, ``ramp_time_s``, ``tensioner_lock_time_s``,
        ``time_step_s`` for short tests), ``series_rate_hz`` (return resampled time series),
        ``about``: ``"static"`` (default: v about the static shape, tension fluctuation about
        its window mean, as ``trackvib bump``) or ``"running"`` (v and tension about their means
        over the last second of steady running before the window, as the report compares them
        with the continuum).

    Returns
    -------
    dict
        ``member``, per-span lists of :data:`ENSEMBLE_KEYS`, ``dynamic_tension_peak_n``,
        ``max_upward_m``, ``tension_min_n``, ``tension_max_n``, ``pitch_passing_hz``,
        ``wall_time_s``, perturbation keys; with ``series_rate_hz`` also ``time_s``,
        ``midspan_transverse_m`` and ``tension_n`` (5 lists each); or
        ``{"member", "error"}`` when the member diverged or lost a pin.
    """
    from multibody import running as rn

    k = int(case["member"])
    try:
        over = dict(case.get("overrides") or {})
        p = rn.load_running_parameters()
        if over:
            p = p.replace(**over)
        track = rn.build_running_track(params=p)
        speed = float(case["speed_m_s"])
        f_pp = rn.pitch_passing_hz(track, speed)
        pert = member_perturbation(k, int(case["members"]), f_pp)
        settle = float(p.settle_time_s)
        start = settle + pert["roadarm_delay_s"]
        duration = float(case["duration_s"])
        t_h = np.asarray(case["time_s"], float)
        dt = over.get("time_step_s")        # explicit override: as given; else the production step at this speed
        h = rn.production_time_step_s(p, speed) if dt is None else float(dt)
        front = rn.prescribed_roadarm(t_h, case["alpha_front_rad"], case["alpha_front_rate_rad_s"], settle, h)
        rear = rn.prescribed_roadarm(t_h, case["alpha_rear_rad"], case["alpha_rear_rate_rad_s"], settle, h)
        rate = max(float(p.sample_rate_hz), float(case.get("series_rate_hz") or 0.0))
        res = rn.simulate(track, speed, start + duration, roadarm_front=front, roadarm_rear=rear,
                          sample_rate_hz=rate, time_step_s=dt, sample_sites=bool(case.get("sample_sites")), **pert)
    except TrackvibError as exc:
        return {"member": k, "error": str(exc)}
    t_all = res.time_s - start
    keep = t_all >= -1e-9
    t_rel = t_all[keep]
    v = res.midspan_transverse_m[keep]
    ten = res.station_tension_n[keep]
    if t_rel.size < 2 or not (np.all(np.isfinite(v)) and np.all(np.isfinite(ten))):
        return {"member": k, "error": "a span station lost the chain (non-finite mid-span samples)"}
    about = case.get("about", "static")
    if about == "running":
        # fluctuation about the steady running state: the mean of the last second before the window
        pre = (t_all >= -1.0) & (t_all < -1e-9)
        if not np.any(pre):
            return {"member": k, "error": "no steady-running samples before the bump window (settle_time_s < 1 s)"}
        v = v - res.midspan_transverse_m[pre].mean(axis=0)
        ten_ref = res.station_tension_n[pre].mean(axis=0)
    elif about == "static":
        ten_ref = ten.mean(axis=0)
    else:
        raise TrackvibError(f"bump member: 'about' must be 'static' or 'running', got {about!r}")
    out = {"member": k, **pert, "pitch_passing_hz": float(f_pp), "wall_time_s": float(res.wall_time_s),
           "settle_time_s": settle, "time_step_s": float(res.time_step_s), "duration_s": duration,
           "simulated_s": float(start + duration),
           "peak_m": np.abs(v).max(axis=0).tolist(),
           "rms_m": np.sqrt(np.mean(v ** 2, axis=0)).tolist(),
           "tension_p01_n": np.percentile(ten, 1.0, axis=0).tolist(),
           "tension_p99_n": np.percentile(ten, 99.0, axis=0).tolist(),
           "energy_below_5hz_fraction": [energy_fraction_below(t_rel, v[:, i]) for i in range(5)],
           "about": about,
           "dynamic_tension_peak_n": np.abs(ten - ten_ref).max(axis=0).tolist(),
           "tension_min_n": ten.min(axis=0).tolist(), "tension_max_n": ten.max(axis=0).tolist(),
           "max_upward_m": v.max(axis=0).tolist()}
    rate_out = case.get("series_rate_hz")
    if rate_out:
        t_out = np.arange(0.0, duration + 0.5 / rate_out, 1.0 / rate_out)
        t_out = t_out[t_out <= min(duration, t_rel[-1]) + 1e-12]
        out["time_s"] = t_out.tolist()
        out["midspan_transverse_m"] = [np.interp(t_out, t_rel, v[:, i]).tolist() for i in range(5)]
        out["tension_n"] = [np.interp(t_out, t_rel, ten[:, i] - ten_ref[i]).tolist() for i in range(5)]
    if res.site_transverse_m is not None:
        out.update(_site_series(res, t_all, about, rate_out or float(p.sample_rate_hz)))
    return out


def _site_series(res, t_all, about, rate_hz) -> dict:
    """The measured boundary motion at the continuum's inputs and roller sites
    (:func:`multibody.sites.continuum_inputs`, 8 rows, m) over the WHOLE run (from the static start,
    so that a continuum driven by it starts from rest), times relative to the bump window start,
    resampled at ``rate_hz``; about the mean of the last second before the window with
    ``about = "running"`` (as the mid-span displacement), else about the static state.  Samples where
    a site lost the chain are bridged linearly (``site_gap_fraction``); above 1 % of them:
    ``site_error`` instead."""
    from multibody.sites import continuum_inputs
    q = continuum_inputs(res.site_transverse_m, res.site_longitudinal_m, rollers=True)
    gaps = ~np.isfinite(q)
    if gaps.any():      # a site lost the chain (crossing outside multibody.sites.CROSSING_BAND_M): bridge it
        if gaps.mean() > 0.01 or gaps.all(axis=1).any():
            return {"site_error": f"a boundary site lost the chain in {100 * gaps.mean():.1f} % of the samples"}
        for row, bad in zip(q, gaps):
            row[bad] = np.interp(t_all[bad], t_all[~bad], row[~bad])
    if about == "running":
        pre = (t_all >= -1.0) & (t_all < -1e-9)
        q = q - q[:, pre].mean(axis=1, keepdims=True)
    t_out = np.arange(t_all[0], t_all[-1] + 0.5 / rate_hz, 1.0 / rate_hz)
    t_out = t_out[t_out <= t_all[-1] + 1e-12]
    return {"site_time_s": t_out.tolist(), "site_inputs_m": [np.interp(t_out, t_all, row).tolist() for row in q],
            "site_gap_fraction": float(gaps.mean())}


def band(values) -> dict:
    """``{"median", "p05", "p95", "members"}`` of a list of member values."""
    a = np.asarray(values, float)
    return {"median": float(np.median(a)), "p05": float(np.percentile(a, 5.0)),
            "p95": float(np.percentile(a, 95.0)), "members": [float(x) for x in a]}


def ensemble_statistics(results, members: int) -> dict:
    """The JSON ``ensemble`` object of member results (see module docstring); raises if fewer than
    :data:`MIN_USABLE` members are usable."""
    ok = [r for r in results if "error" not in r]
    failed = [{"member": int(r["member"]), "cause": r["error"]} for r in results if "error" in r]
    if len(ok) < MIN_USABLE:
        causes = "; ".join(f"member {f['member']}: {f['cause']}" for f in failed) or "none failed"
        raise TrackvibError(f"ensemble: only {len(ok)} of {members} members usable (need >= {MIN_USABLE}): {causes}")
    out = {"members": int(members), "perturbation": PERTURBATION, "usable_members": len(ok), "failed": failed,
           "conditions": ensemble_conditions(ok, members)}
    for i, s in enumerate(SPANS):
        out[str(s)] = {key: band([r[key][i] for r in ok]) for key in ENSEMBLE_KEYS}
    return out


def ensemble_conditions(ok, members) -> dict:
    """The conditions every ensemble number rests on (issue 14: N, dt, duration, transient, band):
    ``members`` / ``usable_members``, ``time_step_s``, ``lead_in_s`` (steady-running lead-in
    discarded: sprocket ramp, tensioner lock and settling, ``settle_time_s``), ``window_s``
    (reported course), ``simulated_s`` (longest member: lead-in + its course delay + window) and
    ``band`` (percentiles of the members)."""
    def one(key):
        vals = sorted({round(float(r[key]), 9) for r in ok if key in r})
        return vals[-1] if vals else None
    return {"members": int(members), "usable_members": len(ok), "time_step_s": one("time_step_s"),
            "lead_in_s": one("settle_time_s"), "window_s": one("duration_s"),
            "simulated_s": max((round(float(r["simulated_s"]), 9) for r in ok if "simulated_s" in r), default=None),
            "band": "5-95 % of the members (linear-interpolated percentiles)"}


def conditions_text(cond: dict | None) -> str:
    """One phrase for a number of the multibody running track: N, dt, simulated duration, transient
    discarded and the band (from :func:`ensemble_conditions`); empty without conditions."""
    if not cond:
        return ""
    def s(x, fmt):
        return "?" if x is None else format(x, fmt)
    n, ok = cond.get("members"), cond.get("usable_members")
    return (f"N = {ok if ok == n else f'{ok} usable of {n}'} members, dt = {s(cond.get('time_step_s'), 'g')} s, "
            f"{s(cond.get('simulated_s'), '.2f')} s simulated ({s(cond.get('lead_in_s'), 'g')} s lead-in discarded, "
            f"{s(cond.get('window_s'), 'g')} s of course reported), band = 5-95 % of the members")


def bump_cases(hist, duration_s, members, overrides=None, series_rate_hz=None, about="static",
               sample_sites: bool = False) -> list:
    """Member case descriptions for :func:`bump_member` from roadarm histories ``hist``
    (:class:`multibody.vehicle.RoadarmHistories`-like: ``time_s``, ``speed_m_s``, alpha and rates);
    ``sample_sites``: member 0 also returns the measured boundary-site motion (``site_time_s``,
    ``site_inputs_m``, :mod:`multibody.sites`), as it alone returns the time series."""
    n = check_int("--ensemble", members, 1)
    base = {"members": n, "speed_m_s": float(hist.speed_m_s), "duration_s": float(duration_s),
            "time_s": np.asarray(hist.time_s, float).tolist(),
            "alpha_front_rad": np.asarray(hist.alpha_front_rad, float).tolist(),
            "alpha_front_rate_rad_s": np.asarray(hist.alpha_front_rate_rad_s, float).tolist(),
            "alpha_rear_rad": np.asarray(hist.alpha_rear_rad, float).tolist(),
            "alpha_rear_rate_rad_s": np.asarray(hist.alpha_rear_rate_rad_s, float).tolist(),
            "overrides": tuple(sorted(dict(overrides or {}).items())), "about": about}   # hashable (report cache)
    cases = [dict(base, member=k, series_rate_hz=series_rate_hz if k == 0 else None) for k in range(n)]
    if sample_sites:
        cases[0]["sample_sites"] = True
    return cases


def bump_ensemble(hist, duration_s, members, sweeper=None, overrides=None, series_rate_hz=None):
    """Run the bump-course ensemble; returns (``ensemble`` dict, member results list)."""
    from continuum.shared.sweep import run_cases
    cases = bump_cases(hist, duration_s, members, overrides, series_rate_hz)
    results = run_cases(bump_member, cases, sweeper, desc="running-track bump ensemble")
    return ensemble_statistics(results, len(cases)), results


#: ensemble members of the report's bump-course case (full / --quick); ``trackvib report --ensemble N``
#: sets :data:`REPORT_ENSEMBLE`.  Tests may shorten the quick case (e.g. 3 members, 1.5 s window).
REPORT_MEMBERS = {False: 8, True: 4}
REPORT_ENSEMBLE: int | None = None
#: reported window of the report's multibody bump ensemble, s of the course after the steady lead-in
#: (None = the whole course the continuum runs: 90 s full).  --quick: 2.0 s = the first obstacle under
#: the front roadwheel (the roadarms leave 0 at 1.0 s) and 1 s of response after it, so that 4 members
#: of 4.5 + 2.0 s cost ~1 min on 2 cores (the quick report stays under ~2.5 min); the Fig 9 multibody
#: speed sweep is full-report only.
REPORT_WINDOW_S = {False: None, True: 2.0}


def report_members(quick: bool) -> int:
    """Ensemble size of the report (``REPORT_ENSEMBLE`` if set, else 8 full / 4 quick)."""
    return int(REPORT_ENSEMBLE) if REPORT_ENSEMBLE is not None else REPORT_MEMBERS[bool(quick)]


def report_window_s(quick: bool) -> float | None:
    """Reported bump-course window of the report's multibody ensemble, s (None: the whole course)."""
    w = REPORT_WINDOW_S[bool(quick)]
    return None if w is None else float(w)


def verdict(value, stats: dict) -> dict:
    """Continuum ``value`` judged against a multibody band ``stats``: ``inside band`` or
    ``outside band`` with the distance to the nearer band edge (0 inside) and relative to the
    median."""
    lo, hi, med = stats["p05"], stats["p95"], stats["median"]
    inside = lo <= value <= hi
    dist = 0.0 if inside else (lo - value if value < lo else value - hi)
    return {"continuum": float(value), "multibody_median": float(med), "multibody_p05": float(lo),
            "multibody_p95": float(hi), "members": len(stats["members"]),
            "verdict": "inside band" if inside else "outside band", "distance": float(dist),
            "error_vs_median": float(value / med - 1.0) if med else float("nan")}


# ============================================================================= contact sensitivity
#: variants of running_contact_sensitivity: (name, contact stiffness factor, friction factor)
CONTACT_VARIANTS = (("stiffness x0.3", 0.3, 1.0), ("nominal", 1.0, 1.0), ("stiffness x3", 3.0, 1.0),
                    ("friction -50 %", 1.0, 0.5), ("friction +50 %", 1.0, 1.5))


def contact_overrides(stiffness_factor, friction_factor, params=None) -> dict:
    """:class:`multibody.running.RunningParameters` replacements of one contact variant.

    Parameters
    ----------
    stiffness_factor : float
        Scales the rim and tooth contact stiffness (N/m) and damping (N s/m) together, so their
        time constants stay.
    friction_factor : float
        Scales ``friction_coefficient`` (rims, ground) and ``roller_friction_coefficient``.
    params : RunningParameters, optional
        The base (default: data/running.toml).

    Returns
    -------
    dict
        ``engagement = "contact"`` and the six scaled fields (SI units).
    """
    from multibody import running as rn
    p = rn.load_running_parameters() if params is None else params
    ks = check_positive("stiffness_factor", stiffness_factor, "")
    kf = check_positive("friction_factor", friction_factor, "")
    return dict(engagement="contact",
                rim_contact_stiffness_n_per_m=ks * p.rim_contact_stiffness_n_per_m,
                rim_contact_damping_n_s_per_m=ks * p.rim_contact_damping_n_s_per_m,
                tooth_contact_stiffness_n_per_m=ks * p.tooth_contact_stiffness_n_per_m,
                tooth_contact_damping_n_s_per_m=ks * p.tooth_contact_damping_n_s_per_m,
                friction_coefficient=kf * p.friction_coefficient,
                roller_friction_coefficient=kf * p.roller_friction_coefficient)


def _case_parameters(case: dict, engagement: str):
    """RunningParameters of one :func:`contact_sensitivity_case` (see there)."""
    from multibody import running as rn
    p = rn.load_running_parameters()
    ks = check_positive("stiffness_factor", case["stiffness_factor"], "")
    kf = check_positive("friction_factor", case["friction_factor"], "")
    if engagement == "contact":
        over = contact_overrides(ks, kf, p)
    elif ks != 1.0 or kf != 1.0:
        raise TrackvibError(f"contact_sensitivity_case: engagement 'seats' has no contact stiffness or friction; "
                            f"stiffness_factor and friction_factor must be 1, got {ks:g}, {kf:g}")
    else:
        over = {"engagement": "seats"}
    over.update(dict(case.get("overrides") or {}))
    if "time_step_s" in case:
        over["time_step_s"] = float(case["time_step_s"])
    return p.replace(**over), ks, kf


def contact_sensitivity_case(case: dict) -> dict:
    """One steady flat-ground run of a contact variant (module-level, picklable).

    Parameters
    ----------
    case : dict
        ``speed_mph``, ``stiffness_factor`` (scales rim and tooth contact stiffness and damping
        together, so their time constants stay), ``friction_factor`` (scales the rim, ground and
        roller friction coefficients); optional ``engagement`` (``"contact"``, default, or
        ``"seats"``: the alternative engagement (no-slip seat ties), both factors 1, run at its own
        :func:`multibody.running.production_time_step_s`), ``time_step_s`` (replaces the base step
        ``RunningParameters.time_step_s``), ``overrides`` (further RunningParameters fields, dict
        or tuple of pairs, e.g. ``settle_time_s``, ``window_min_s`` for short tests).

    Returns
    -------
    dict
        ``speed_mph``, ``engagement``, the two factors, ``amplitude_m`` (5,) (pitch-passing
        harmonic at the span stations), ``tension_amplitude_n`` (5,), ``mean_span_tension_n``,
        ``idler_offset_m`` (static idler offset of the build, m), ``static_tension_n`` (5,) (static
        span tensions, N), ``time_step_s``, ``simulated_s``, ``settle_time_s`` (discarded) and
        ``window_s`` (steady window, s), ``wall_time_s``; or ``error`` when the build or run failed.
    """
    from multibody import running as rn
    from continuum.shared.params import MPH
    from continuum.shared.errors import check_choice
    engagement = check_choice("engagement", case.get("engagement", "contact"), rn.ENGAGEMENTS)
    p, ks, kf = _case_parameters(case, engagement)
    speed = check_positive("speed_mph", case["speed_mph"], "mph") * MPH
    out = {"speed_mph": float(case["speed_mph"]), "engagement": engagement, "stiffness_factor": ks,
           "friction_factor": kf}
    try:
        tr = rn.build_running_track(params=p)
        out.update(idler_offset_m=float(tr.idler_offset_m),
                   static_tension_n=[float(x) for x in np.atleast_1d(tr.static_tension_n)])
        duration, start = rn.case_duration_s(speed, p, tr.running_pitch_m)
        res = rn.simulate(tr, speed, duration)
        st = rn.steady_amplitudes(res, start)
    except TrackvibError as exc:
        return dict(out, error=str(exc))
    t0, t1 = st["window_s"]
    return dict(out, amplitude_m=[float(x) for x in st["midspan_transverse_amplitude_m"]],
                tension_amplitude_n=[float(x) for x in st["tension_amplitude_n"]],
                mean_span_tension_n=float(st["mean_span_tension_n"]), time_step_s=float(res.time_step_s),
                simulated_s=float(duration), settle_time_s=float(start), window_s=float(t1 - t0),
                wall_time_s=float(res.wall_time_s))


#: the seat engagement (the former default, no-slip seat ties) as the alternative engagement build of the
#: contact sensitivity (name, stiffness factor, friction factor)
SEATS_REFERENCE = ("seats (no-slip ties)", 1.0, 1.0)


def contact_sensitivity_cases(speeds_mph, variants=CONTACT_VARIANTS, seats_reference=False) -> tuple:
    """(cases, variant names) of :func:`contact_sensitivity_case` per speed and variant; with
    ``seats_reference`` one more case per speed, ``engagement = "seats"`` (:data:`SEATS_REFERENCE`)."""
    cases, names = [], []
    for v in speeds_mph:
        for name, ks, kf in variants:
            cases.append({"speed_mph": float(v), "stiffness_factor": float(ks), "friction_factor": float(kf)})
            names.append(name)
        if seats_reference:
            cases.append({"speed_mph": float(v), "stiffness_factor": 1.0, "friction_factor": 1.0,
                          "engagement": "seats"})
            names.append(SEATS_REFERENCE[0])
    return cases, names


def contact_sensitivity_table(names, results) -> "pandas.DataFrame":
    """The table of :func:`running_contact_sensitivity` from variant names and case results."""
    import pandas as pd
    nan5 = [float("nan")] * len(SPANS)
    rows = []
    for name, r in zip(names, results):
        rows.append({"speed_mph": r["speed_mph"], "variant": name, "engagement": r.get("engagement", "contact"),
                     "stiffness_factor": r["stiffness_factor"], "friction_factor": r["friction_factor"],
                     **span_columns("amplitude", r.get("amplitude_m", nan5)),
                     "mean_span_tension_n": r.get("mean_span_tension_n", float("nan")),
                     "idler_offset_m": r.get("idler_offset_m", float("nan")),
                     **{f"static_tension_span{i}_n": x for i, x in zip(SPANS, r.get("static_tension_n", nan5))},
                     "time_step_s": r.get("time_step_s", float("nan")),
                     "simulated_s": r.get("simulated_s", float("nan")),
                     "settle_discarded_s": r.get("settle_time_s", float("nan")),
                     "window_s": r.get("window_s", float("nan")),
                     "wall_time_s": r.get("wall_time_s", float("nan")), "error": r.get("error", "")})
    df = pd.DataFrame(rows)
    df["change_vs_nominal"] = change_vs_nominal(df)
    return df


def change_vs_nominal(df) -> np.ndarray:
    """Per row: the largest span-amplitude change from the nominal contact variant (factors 1, 1,
    engagement contact) at the same speed, relative to the nominal's largest span amplitude (NaN
    where the row or the nominal has no amplitudes)."""
    cols = [f"amplitude_span{i}_m" for i in SPANS]
    change = np.full(len(df), np.nan)
    eng = df["engagement"] if "engagement" in df else np.full(len(df), "contact")
    for v, g in df.groupby("speed_mph"):
        nom = g[(g["stiffness_factor"] == 1.0) & (g["friction_factor"] == 1.0) & (eng[g.index] == "contact")]
        if len(nom) == 1 and np.all(np.isfinite(nom[cols].to_numpy(float))):
            a0 = nom[cols].to_numpy(float)[0]
            for i in g.index:
                change[i] = float(np.max(np.abs(df.loc[i, cols].to_numpy(float) - a0)) / np.max(np.abs(a0)))
    return change


def running_contact_sensitivity(speeds_mph=(4.2, 11.0), sweeper=None, variants=CONTACT_VARIANTS,
                                seats_reference=False) -> "pandas.DataFrame":
    """Fig 9 steady amplitudes of the contact engagement at contact stiffness x0.3, x1, x3 and
    friction -/+50 % (issue 15, results.json key ``running_contact_sensitivity``; the report section
    is :mod:`comparisons.studies.contact_sensitivity`).

    Parameters
    ----------
    speeds_mph : sequence of float
        Track speeds, mph.
    sweeper : continuum.shared.sweep.Sweeper, optional
        Execution (default serial).
    variants : sequence of (name, stiffness factor, friction factor)
    seats_reference : bool
        Also one ``engagement = "seats"`` run per speed (variant :data:`SEATS_REFERENCE`).

    Returns
    -------
    pandas.DataFrame
        One row per (speed, variant): ``speed_mph``, ``variant``, ``engagement``,
        ``stiffness_factor``, ``friction_factor``, ``amplitude_span1_m`` .. ``amplitude_span5_m``,
        ``mean_span_tension_n``, ``idler_offset_m``, ``static_tension_span1_n`` .., ``time_step_s``,
        ``simulated_s``, ``settle_discarded_s``, ``window_s``, ``wall_time_s``, ``error`` (empty when
        the run succeeded), ``change_vs_nominal`` (:func:`change_vs_nominal`).
    """
    from continuum.shared.sweep import run_cases
    cases, names = contact_sensitivity_cases(speeds_mph, variants, seats_reference)
    results = run_cases(contact_sensitivity_case, cases, sweeper, desc="contact sensitivity")
    return contact_sensitivity_table(names, results)


# ============================================================================= command line
def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python -m comparisons.studies.running",
                                 description="running-track studies (time-step convergence, flat-ground phase spread)")
    ap.add_argument("--convergence", action="store_true", help="time-step convergence of the steady amplitudes")
    ap.add_argument("--phases", type=int, default=None, help="flat-ground phase spread with this many phases")
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.6, 5.0], help="speeds, mph")
    ap.add_argument("--steps", type=float, nargs="+", default=[1e-3, 5e-4, 2.5e-4], help="time steps, s")
    ap.add_argument("--workers", type=int, default=None, help="Dask workers (0 = serial)")
    args = ap.parse_args(argv)
    if not args.convergence and args.phases is None:
        ap.error("nothing to do: pass --convergence or --phases N")
    from continuum.shared.sweep import Sweeper, apply_thread_policy
    apply_thread_policy()
    import pandas as pd
    with Sweeper.default(workers=args.workers, progress=True) as sw:
        df = (convergence_study(args.speeds, args.steps, sw) if args.convergence
              else phase_spread(args.speeds, args.phases, sw))
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(df.to_string(index=False, float_format=lambda x: f"{x:.5g}"))


if __name__ == "__main__":
    main()
