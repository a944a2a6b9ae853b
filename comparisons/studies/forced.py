"""Study "Forced response": Fig 8 (harmonic roadwheel), Fig 9 (polygonal action), Fig 11 (bump course).

Both models on the same axes at matched damping (5 % modal damping, ``data/track.toml``):

* **Fig 8** (paper sec 4.4.1): longitudinal harmonic motion of the front roadwheel along the span-1
  tangent, 0-14 Hz.  Continuum: :func:`continuum.forcing.harmonic_response` (8 modes, static
  correction, viscous modal damping).  Multibody: the linearised exudyn circuit
  (:mod:`multibody.circuit`, :mod:`multibody.circuit_response`) with 5 % modal damping on *all*
  of its own modes, complex outputs from its public pieces (``input_vector``,
  ``modal_displacement``, ``midspan_transverse``, ``midspan_dynamic_tension``).  Both linear: the
  response per metre of input is scaled to the paper's 3.05 cm (amplitude effects are another
  study, see paper-notes).  Peak frequency and amplitude per span (parabolic refinement of the
  grid maximum) and the peak dynamic tension; e = continuum / multibody - 1.
* **Massless-track baseline** (paper: valid "below about 3 Hz"): the frequency where the
  quasi-static (massless) response departs by more than 10 % (complex relative error
  ``|H_massless - H| / |H|``) from the dynamic response, per span and output, three ways:
  (a) the continuum's massless track (:func:`continuum.massless.massless_frequency_response`, the
  exact static solution of the sagged circuit) against the multibody -- this mixes the track
  inertia with any *static* mismatch of the two models; (b) the multibody's own quasi-static
  response (its 0 Hz FRF, i.e. a massless model with the reference's statics) against the
  multibody: the track-inertia effect alone, the paper's notion; (c) the continuum's massless
  track against the continuum.  ``massless_bandwidth_hz`` is (b) when the multibody is available
  (lowest over spans and both outputs), else (c), and ``massless_bandwidth`` says which.
* **Fig 9** (sec 4.4.2): polygonal action 0.5-7 mph, continuum
  (:func:`continuum.forcing.polygonal_response`, band for +-2 % pitch) against the running
  multibody track (:mod:`multibody.running`: polygonal action *emerging* from pitch-wheel
  engagement), simulated at the speeds where the pitch passing hits each span's lowest multibody
  transverse mode (the running model's ``span_fundamental_hz``) and at the sweep speeds
  ``FIG9_MULTIBODY_SWEEP_MPH`` (table ``fig9_multibody_sweep``: both models at the same speed);
  the steady amplitude is the first-harmonic (pitch-passing) amplitude fitted by least squares
  over whole pitch periods after the settling time of ``data/running.toml``.  The running track
  costs ~30 s of one worker per speed, so it runs only in the full report.
  Two verdicts per running-track point: ``same_speed_verdict`` / ``verdict`` against the
  ±``FIG9_RELATIVE_BAND`` band (the sprocket-phase spread and step convergence of the production
  engagement, data/running.toml ``engagement``), and ``engagement_verdict`` against that
  band widened to the reference's engagement-model spread measured by the contact-sensitivity
  section, which runs before this one (``ENGAGEMENT_BAND_RULE``, :func:`engagement_spread`;
  ``engagement spread not measured`` when it did not run, e.g. ``--quick``).
* **Fig 11** (sec 4.4.3): the bump course; roadarm histories alpha_1(t), alpha_5(t) from the
  pitch-plane vehicle (:func:`multibody.vehicle.roadarm_histories`), driving the continuum
  (eqs 17-18, polygonal action at the course speed superposed) for the whole course, and, in the
  full report, the running multibody track with the same prescribed roadarm angles over the
  whole course (``BUMP_MULTIBODY_WINDOW_S`` = None; a number truncates it; ``--quick``: the
  ensemble over the first ``comparisons.studies.running.REPORT_WINDOW_S[True]`` = 2.0 s), started after a
  steady-running lead-in; both compared on that window (multibody fluctuation about its pre-bump
  running mean).  Smallest clearance to the hull: ``hull_clearance_m`` of data/excitations.toml
  minus the largest upward mid-span displacement.

**Same condition in both models beside the running track** (issue 15): the running track drives
its sprocket at prescribed speed, so every continuum compared with it (Fig 9 same-speed column,
resonance peaks and speed sweep; the bump-course window) has the sprocket driven
(``RUNNING_SPROCKET``, rotation held: :func:`continuum.inputs.held_wheels_for`) and, at equal speed
and on the bump course, the running track's damping zeta(omega) mode by mode
(:func:`matched_damping`, 5 % if its damping check is unavailable); on the bump course also its
rolling roadwheels' k_u, k_v (:func:`running_like_bump_model`: the ``boundary`` correction with
:func:`running_realised_paper_circuit`).  The paper's continuum (free sprocket, 5 %) stays in its own columns:
``continuum_at`` / ``continuum_peak`` (Fig 9, the paper's figure), ``paper_*`` (its errors
against the running track), and the whole-course bump ``continuum_peak_m`` / ``continuum_rms_m``.
Fig 8 compares with the multibody *circuit*, whose sprocket is free like the paper's.

Shared, cached computations (the multibody FRFs, the running cases, the vehicle histories) are
also used by the ``modecount`` and ``sensitivity`` studies: each is computed once per process.
"""
from __future__ import annotations

import numpy as np

from comparisons import cases
from continuum.shared import metrics, params
from continuum.shared.layout import LAYOUT
from continuum.shared.errors import TrackvibError

KEY = "forced"
TITLE = "Forced response: Fig 8 harmonic, Fig 9 polygonal, Fig 11 bump course (continuum vs multibody)"

# The study's settings: canonical excitations and grids of comparisons.cases (data/excitations.toml,
# data/track.toml).  Module constants so that tests can shorten them (monkeypatch).
#: Relative error defining the massless-track bandwidth (paper: "< 3 Hz").
MASSLESS_TOLERANCE = cases.massless_tolerance()
#: Paper's bound on the massless-track bandwidth, Hz (sec 5: massless models "below about 3 Hz").
PAPER_MASSLESS_BANDWIDTH_HZ = cases.massless_paper_bandwidth_hz()
#: Retained continuum modes of this study (the paper's 8 modes up to ~12 Hz; the CLI default).
CONTINUUM_MODES = cases.continuum_modes()
#: Sprocket condition of the continuum beside the running track (its sprocket speed is prescribed).
RUNNING_SPROCKET = "driven"
#: Modal damping ratio of both models (the paper's 5 %).
MODAL_DAMPING = cases.modal_damping_ratio()
FIG8_POINTS = {True: cases.fig8_points(quick=True), False: cases.fig8_points(quick=False)}
FIG9_POINTS = {True: cases.fig9_study_points(quick=True), False: cases.fig9_study_points(quick=False)}
FIG9_SPEED_MIN_MPH = cases.fig9_study_speed_min_mph()
BAND_SAMPLES = {True: 9, False: 21}
#: Bump-course duration of the continuum run, s (quick: a shorter course, same obstacles; None: the
#: whole course).
BUMP_DURATION_S = {True: cases.bump_duration_s(quick=True), False: None}
#: Vehicle / continuum time-response sampling, Hz.
BUMP_RATE_HZ = cases.bump_time_response_rate_hz()
#: Multibody running-track bump window (seconds of the course; None = the whole course) and
#: steady lead-in.  The full report runs the whole 90 s course (~5 min of one worker).
BUMP_MULTIBODY_WINDOW_S = None
#: Multibody running-track speed sweep of Fig 9 (full report), mph, beside the five span-resonance
#: speeds.
FIG9_MULTIBODY_SWEEP_MPH = cases.fig9_multibody_sweep_mph()
#: Span numbers 1 .. n of the loop layout (data/layout.toml).
SPANS = LAYOUT.spans


# ============================================================================= small numerics
# The benchmark's one definition of each measure (continuum.shared.metrics), under the names the
# studies and tests use.
refined_peak = metrics.refined_peak
first_harmonic_amplitude = metrics.first_harmonic_amplitude
relative_error = metrics.relative_error
psd = metrics.psd


def energy_fraction_below(time_s, signal, split_hz) -> float:
    """Fraction of the signal's variance (Welch PSD) below ``split_hz`` (Hz)."""
    return metrics.band_energy_fraction(time_s, signal, split_hz)


def _fmt(x, digits=3):
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


# ============================================================================= multibody circuit FRF (cached)
_MB_FRF_CACHE: dict = {}


def multibody_frf_case(case: dict) -> dict:
    """Linear multibody circuit response per metre of roadwheel input (module-level, picklable).

    Parameters
    ----------
    case : dict
        ``input`` ("front-roadwheel"/"rear-roadwheel"), ``direction`` ("longitudinal"/"transverse"),
        ``frequencies_hz`` (list, Hz), ``damping`` (modal ratio on every multibody mode),
        ``bending_stiffness_nm_per_rad`` (None: data/ default).

    Returns
    -------
    dict
        ``frequency_hz`` (F,), ``midspan_transverse_m``, ``dynamic_tension_n`` (complex (F, 5), per m
        of input), ``modes_hz``, ``kinds``, ``dominant_span`` (modes below 20 Hz),
        ``static_tension_n`` (5,), ``pitches``.  On failure ``{"error": message}``.
    """
    from multibody import circuit as cc
    from multibody import circuit_response as cr
    from multibody import linear as li

    try:
        f = np.asarray(case["frequencies_hz"], float)
        model = cc.build_circuit(options=cc.CircuitOptions(bending_stiffness_nm_per_rad=case.get("bending_stiffness_nm_per_rad")))
        cc.solve_static(model)
        system = cc.linearize(model)
        modes = li.linear_modes(system)
        u = cr.input_vector(model, system, case["input"], case["direction"], 1.0)
        disp = cr.modal_displacement(system, modes, f, u, float(case["damping"]))
        shapes = disp.T
        v = np.stack([np.asarray(cc.midspan_transverse(model, s, shapes)) for s in cc.SPANS], axis=1)
        t = np.stack([np.asarray(cc.midspan_dynamic_tension(model, s, shapes)) for s in cc.SPANS], axis=1)
        low = cc.modes(model, 20.0, system)
    except TrackvibError as exc:
        return {"error": f"multibody circuit failed: {exc}"}
    return {"frequency_hz": f, "midspan_transverse_m": v, "dynamic_tension_n": t,
            "modes_hz": np.asarray(low.frequencies_hz, float), "kinds": tuple(low.kinds),
            "dominant_span": tuple(low.dominant_span), "static_tension_n": tuple(model.static.mean_tension_n),
            "pitches": int(model.pitch_count)}


def _key(case: dict):
    return tuple(sorted((k, tuple(v) if isinstance(v, (list, tuple, np.ndarray)) else v) for k, v in case.items()))


def multibody_frf_case_spec(frequencies_hz, input="front-roadwheel", direction="longitudinal", damping=MODAL_DAMPING,
                            bending_stiffness_nm_per_rad=None) -> dict:
    """Picklable description of one multibody FRF case (see :func:`multibody_frf_case`)."""
    return {"input": input, "direction": direction, "frequencies_hz": [float(x) for x in frequencies_hz],
            "damping": float(damping), "bending_stiffness_nm_per_rad": bending_stiffness_nm_per_rad}


def cached_map(fn, cases, sweeper=None, desc=None, cache=None) -> list:
    """``[fn(c) for c in cases]`` through the sweeper, memoised per case description in ``cache``."""
    from continuum.shared.sweep import run_cases

    cache = _MB_FRF_CACHE if cache is None else cache
    keys = [(fn.__name__, _key(c)) for c in cases]
    todo = [c for c, k in zip(cases, keys) if k not in cache]
    todo_keys = [k for c, k in zip(cases, keys) if k not in cache]
    if todo:
        # deduplicate
        uniq = {}
        for c, k in zip(todo, todo_keys):
            uniq.setdefault(k, c)
        out = run_cases(fn, list(uniq.values()), sweeper, desc=desc)
        for k, r in zip(uniq.keys(), out):
            cache[k] = r
    return [cache[k] for k in keys]


def multibody_frfs(specs, sweeper=None) -> list:
    """Cached multibody FRFs for a list of :func:`multibody_frf_case_spec` descriptions."""
    return cached_map(multibody_frf_case, specs, sweeper, desc="multibody circuit FRF")


# ============================================================================= running track (cached)
_RUNNING_CACHE: dict = {}


def running_available() -> str | None:
    """None if the running multibody track can be used, else the reason."""
    try:
        from multibody import running  # noqa: F401
    except ImportError as exc:
        return f"multibody running track not available ({exc})"
    if not hasattr(running, "simulate") or not hasattr(running, "build_running_track"):
        return "multibody running track not available (multibody.running has no simulate/build_running_track)"
    return None


def running_case(case: dict) -> dict:
    """One running-track simulation (module-level, picklable; exudyn built in the worker).

    Parameters
    ----------
    case : dict
        ``kind``: ``"polygonal"`` (steady running; ``span`` s: the speed at which the pitch passing
        equals the span's lowest multibody transverse mode, or ``speed_mph``) or ``"bump"``
        (``speed_mph``, roadarm samples ``time_s``, ``alpha_front_rad``, ``alpha_rear_rad`` and their
        rates ``alpha_front_rate_rad_s``, ``alpha_rear_rate_rad_s`` (cubic Hermite,
        :func:`multibody.running.prescribed_roadarm`), started after ``lead_in_s`` of steady running)
        or ``"bump-member"`` (one bump-course ensemble member,
        :func:`comparisons.studies.running.bump_member`: what the report runs).

    Returns
    -------
    dict
        polygonal: ``speed_mph``, ``pitch_passing_hz``, ``amplitude_m`` (5,), ``tension_amplitude_n``
        (5,), ``span``, ``span_fundamental_hz``; bump: ``time_s`` (from the bump start),
        ``midspan_transverse_m`` (5, T) and ``tension_n`` (5, T) about the pre-bump running means;
        both ``wall_time_s``.  On failure ``{"error": message}``.
    """
    from multibody import running as rn

    if case["kind"] == "bump-member":
        from comparisons.studies.running import bump_member
        return dict(bump_member(case), kind="bump-member")
    try:
        p = rn.load_running_parameters()
        track = rn.build_running_track()
        pitch = track.running_pitch_m
        if case["kind"] == "polygonal":
            if case.get("span") is not None:
                f_res = float(track.span_fundamental_hz[case["span"] - 1])
                speed = f_res * pitch
            else:
                speed = float(case["speed_mph"]) * params.MPH
                f_res = float("nan")
            window = max(p.window_min_s, 4.0 * pitch / speed)
            duration = p.settle_time_s + window
            res = rn.simulate(track, speed, duration, sample_sites=True)
            f_pp = res.pitch_passing_hz
            amp = [first_harmonic_amplitude(res.time_s, res.midspan_transverse_m[:, i], f_pp, p.settle_time_s)
                   for i in range(5)]
            ten = [first_harmonic_amplitude(res.time_s, res.station_tension_n[:, i], f_pp, p.settle_time_s)
                   for i in range(5)]
            return {"kind": "polygonal", "span": case.get("span"), "speed_mph": speed / params.MPH,
                    "pitch_passing_hz": f_pp, "span_fundamental_hz": f_res, "amplitude_m": amp,
                    "tension_amplitude_n": ten, "wall_time_s": res.wall_time_s, "simulated_s": duration,
                    **_site_phasors(res, f_pp, p.settle_time_s)}
        # bump course with prescribed roadarm angles
        speed = float(case["speed_mph"]) * params.MPH
        t_h = np.asarray(case["time_s"], float)
        lead = float(case["lead_in_s"])
        h = rn.production_time_step_s(p, speed)
        front = rn.prescribed_roadarm(t_h, case["alpha_front_rad"], case["alpha_front_rate_rad_s"], lead, h)
        rear = rn.prescribed_roadarm(t_h, case["alpha_rear_rad"], case["alpha_rear_rate_rad_s"], lead, h)

        res = rn.simulate(track, speed, lead + float(t_h[-1]), roadarm_front=front, roadarm_rear=rear)
        pre = (res.time_s >= lead - 1.0) & (res.time_s < lead)
        after = res.time_s >= lead
        v = res.midspan_transverse_m - res.midspan_transverse_m[pre].mean(axis=0)
        tn = res.station_tension_n - res.station_tension_n[pre].mean(axis=0)
        return {"kind": "bump", "speed_mph": speed / params.MPH, "time_s": res.time_s[after] - lead,
                "midspan_transverse_m": v[after].T, "tension_n": tn[after].T, "wall_time_s": res.wall_time_s,
                "station_tension_min_n": res.station_tension_n[after].min(axis=0),
                "station_tension_max_n": res.station_tension_n[after].max(axis=0),
                "simulated_s": lead + float(t_h[-1])}
    except TrackvibError as exc:
        return {"error": f"running track failed: {exc}"}


def _site_phasors(res, f_pp, start_s) -> dict:
    """First harmonic (f_pp) of the measured boundary motion at the continuum's inputs and roller
    sites (:func:`multibody.sites.continuum_inputs`, 8 rows), m, over the steady window: keys
    ``site_input_phasor_re_m``, ``site_input_phasor_im_m`` (empty when a site lost the chain)."""
    from multibody.sites import continuum_inputs, harmonic_phasors
    q = continuum_inputs(res.site_transverse_m, res.site_longitudinal_m, rollers=True)
    if not np.all(np.isfinite(q[:, res.time_s >= start_s])):
        return {}
    ph = harmonic_phasors(res.time_s, q.T, f_pp, start_s)
    return {"site_input_phasor_re_m": ph.real.tolist(), "site_input_phasor_im_m": ph.imag.tolist()}


def running_results(cases, sweeper=None) -> list:
    """Cached :func:`running_case` results."""
    return cached_map(running_case, cases, sweeper, desc="multibody running track", cache=_RUNNING_CACHE)


def cached_running_polygonal() -> list:
    """Polygonal running results already computed in this process (never triggers a run)."""
    return [r for r in _RUNNING_CACHE.values() if r.get("kind") == "polygonal"]


def cached_running_bump() -> dict | None:
    """The bump running result already computed in this process, if any (the first usable
    ensemble member in the :func:`running_case` ``"bump"`` layout, with the whole ``ensemble``
    statistics under the key ``ensemble`` when the report ran one)."""
    members = [r for r in _RUNNING_CACHE.values() if r.get("kind") == "bump-member"]
    if members:
        from comparisons.studies.running import ensemble_statistics
        out = member_as_bump(members)
        if out is not None:
            try:
                out["ensemble"] = ensemble_statistics(members, len(members))
            except TrackvibError:
                pass
        return out
    for r in _RUNNING_CACHE.values():
        if r.get("kind") == "bump":
            return r


def member_as_bump(members) -> dict | None:
    """The first usable ensemble member with time series, as a :func:`running_case` ``"bump"`` result."""
    m = next((r for r in members if "error" not in r and "time_s" in r), None)
    if m is None:
        return None
    return {"kind": "bump", "member": m["member"], "time_s": np.asarray(m["time_s"]),
            "midspan_transverse_m": np.asarray(m["midspan_transverse_m"]), "tension_n": np.asarray(m["tension_n"]),
            "station_tension_min_n": np.asarray(m["tension_min_n"]),
            "station_tension_max_n": np.asarray(m["tension_max_n"]), "wall_time_s": m["wall_time_s"],
            **({"site_time_s": np.asarray(m["site_time_s"]), "site_inputs_m": np.asarray(m["site_inputs_m"])}
               if "site_inputs_m" in m else {})}
    return None


# ============================================================================= bump histories (cached)
_HIST_CACHE: dict = {}


def bump_histories(duration_s=None, speed_mph=None):
    """Vehicle roadarm histories of the bump course (cached per duration and speed).

    Returns :class:`multibody.vehicle.RoadarmHistories` sampled at ``BUMP_RATE_HZ``.
    """
    import dataclasses

    from multibody.vehicle import roadarm_histories
    course = params.load_bump_course()
    if speed_mph is not None:
        course = dataclasses.replace(course, speed_mph=float(speed_mph))
    dur = course.duration_s if duration_s is None else float(duration_s)
    key = (dur, course.speed_mph)
    if key not in _HIST_CACHE:
        _HIST_CACHE[key] = roadarm_histories(course, duration_s=dur, sample_rate_hz=BUMP_RATE_HZ, progress=False)
    return _HIST_CACHE[key]


def continuum_bump(circuit, hist, modes=CONTINUUM_MODES, damping=MODAL_DAMPING, sites=None, model=None):
    """Continuum response to roadarm histories (+ polygonal action at the course speed)."""
    from continuum import forcing
    return forcing.roadarm_time_response(
        circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad, speed_m_s=hist.speed_m_s,
        alpha_front_accel_rad_s2=hist.alpha_front_accel_rad_s2, alpha_rear_accel_rad_s2=hist.alpha_rear_accel_rad_s2,
        modes=modes, damping=damping, sites=sites, model=model)


def truncated_histories(hist, duration_s):
    """The first ``duration_s`` of a RoadarmHistories (same class, fewer samples)."""
    import dataclasses
    m = hist.time_s <= duration_s + 1e-9
    changes = {name: getattr(hist, name)[m] for name in (
        "time_s", "alpha_front_rad", "alpha_rear_rad", "alpha_front_rate_rad_s", "alpha_rear_rate_rad_s",
        "alpha_front_accel_rad_s2", "alpha_rear_accel_rad_s2", "hull_bounce_m", "hull_pitch_rad",
        "station_alpha_rad")}
    return dataclasses.replace(hist, **changes)


# ============================================================================= the study
def fig8_frequencies(quick: bool) -> np.ndarray:
    """The Fig 8 grid of this study, Hz: the canonical grid with ``FIG8_POINTS[quick]`` points."""
    return cases.fig8_frequencies_hz(FIG8_POINTS[bool(quick)])


def _fig8(ctx, circuit, zeta):
    """Fig 8 data: continuum, massless and (if available) multibody complex responses."""
    from continuum import forcing, massless

    fig8 = cases.fig8()
    f = fig8_frequencies(ctx.quick)
    amp = fig8.amplitude_m
    cont = forcing.harmonic_response(circuit, f, "front-roadwheel", "longitudinal", amp, CONTINUUM_MODES, zeta)
    ml = massless.massless_harmonic_response(circuit, f, "front-roadwheel", "longitudinal", amp)
    mb = multibody_frfs([multibody_frf_case_spec(f, damping=zeta)], ctx.sweeper)[0]
    if "error" in mb:
        return f, cont, ml, None, mb["error"]
    mb = dict(mb)
    mb["midspan_transverse_m"] = mb["midspan_transverse_m"] * amp
    mb["dynamic_tension_n"] = mb["dynamic_tension_n"] * amp
    return f, cont, ml, mb, None


def _fig8_rows(f, cont, mb, fundamental_hz):
    """Peak rows per span and quantity; ``*_at_fundamental`` are the amplitudes at the circuit
    fundamental (the span-3 resonance, where the paper's Fig 8 peaks), interpolated on the grid."""
    rows = []
    for i, s in enumerate(SPANS):
        for q, cq, mq, unit in (("midspan_transverse", cont.midspan_transverse_m, None, "m"),
                                ("dynamic_tension", cont.dynamic_tension_n, None, "n")):
            fc, ac = refined_peak(f, np.abs(cq[:, i]))
            row = {"case": "fig8", "span": s, "quantity": f"{q}_{unit}", "continuum_at": fc, "at_unit": "Hz",
                   "continuum_peak": ac, "fundamental_hz": fundamental_hz,
                   "continuum_at_fundamental": float(np.interp(fundamental_hz, f, np.abs(cq[:, i])))}
            if mb is not None:
                key = "midspan_transverse_m" if q == "midspan_transverse" else "dynamic_tension_n"
                fm, am = refined_peak(f, np.abs(mb[key][:, i]))
                a1 = float(np.interp(fundamental_hz, f, np.abs(mb[key][:, i])))
                row.update(multibody_at=fm, multibody_peak=am, at_error=relative_error(fc, fm),
                           peak_error=relative_error(ac, am), multibody_at_fundamental=a1,
                           at_fundamental_error=relative_error(row["continuum_at_fundamental"], a1))
            else:
                row.update(multibody_at=float("nan"), multibody_peak=float("nan"), at_error=float("nan"),
                           peak_error=float("nan"), multibody_at_fundamental=float("nan"),
                           at_fundamental_error=float("nan"))
            rows.append(row)
    return rows


def bandwidth_table(f, reference_v, reference_t, candidate_v, candidate_t, label, tol=MASSLESS_TOLERANCE):
    """Per-span bandwidths of a quasi-static candidate against a dynamic reference (complex, (F, 5))."""
    from continuum.massless import first_exceedance_hz

    rows = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, s in enumerate(SPANS):
            out = {"comparison": label, "span": s}
            for name, ref, cand in (("midspan_transverse", reference_v, candidate_v),
                                    ("dynamic_tension", reference_t, candidate_t)):
                e = np.abs(cand[:, i] - ref[:, i]) / np.abs(ref[:, i])
                out[f"{name}_static_error"] = float(np.nan_to_num(e[0], nan=np.inf))
                out[f"{name}_bandwidth_hz"] = first_exceedance_hz(f, np.nan_to_num(e, nan=np.inf), tol)
            rows.append(out)
    return rows


def _massless(f, cont, ml, mb):
    """Bandwidth rows (three comparisons) and the headline value with its definition."""
    rows = bandwidth_table(f, cont.midspan_transverse_m, cont.dynamic_tension_n, ml.midspan_transverse_m,
                           ml.dynamic_tension_n, "continuum massless vs continuum")
    if mb is not None:
        rows += bandwidth_table(f, mb["midspan_transverse_m"], mb["dynamic_tension_n"], ml.midspan_transverse_m,
                                ml.dynamic_tension_n, "continuum massless vs multibody")
        k0 = int(np.argmin(np.abs(f)))
        qs_v = np.broadcast_to(mb["midspan_transverse_m"][k0], mb["midspan_transverse_m"].shape)
        qs_t = np.broadcast_to(mb["dynamic_tension_n"][k0], mb["dynamic_tension_n"].shape)
        rows += bandwidth_table(f, mb["midspan_transverse_m"], mb["dynamic_tension_n"], qs_v, qs_t,
                                "multibody quasi-static vs multibody")
    import pandas as pd
    df = pd.DataFrame(rows)

    def lowest(label):
        d = df[df["comparison"] == label]
        vals = np.concatenate([d["midspan_transverse_bandwidth_hz"].to_numpy(), d["dynamic_tension_bandwidth_hz"].to_numpy()])
        return float(np.min(vals))

    summary = {lab: lowest(lab) for lab in df["comparison"].unique()}
    if mb is not None:
        head = summary["multibody quasi-static vs multibody"]
        definition = (f"lowest frequency (over spans {SPANS[0]}-{SPANS[-1]}, mid-span transverse and dynamic tension) "
                      f"where the quasi-static response departs by > {100 * MASSLESS_TOLERANCE:g} % (complex) from the "
                      "multibody FRF, the quasi-static "
                      "response being the multibody's own 0 Hz response (track inertia only)")
        reference = "multibody"
    else:
        head = summary["continuum massless vs continuum"]
        definition = ("multibody FRF missing: lowest frequency where the continuum massless track departs by "
                      f"> {100 * MASSLESS_TOLERANCE:g} % (complex) from the continuum FRF")
        reference = "continuum"
    return df, head, {"definition": definition, "reference": reference, "tolerance": MASSLESS_TOLERANCE,
                      "lowest_by_comparison_hz": summary, "paper_bound_hz": PAPER_MASSLESS_BANDWIDTH_HZ}


def _fig9(ctx, circuit, zeta):
    from continuum import forcing

    fig9 = params.load_fig9()
    v_mph = np.linspace(max(FIG9_SPEED_MIN_MPH, fig9.speed_min_mph), fig9.speed_max_mph, FIG9_POINTS[bool(ctx.quick)])
    pr = forcing.polygonal_response(circuit, v_mph * params.MPH, CONTINUUM_MODES, zeta,
                                    band_samples=BAND_SAMPLES[bool(ctx.quick)])
    return v_mph, pr


def continuum_polygonal_amplitudes(model, sites, speed_mph) -> np.ndarray:
    """Steady mid-span amplitudes (5,) of the continuum's polygonal action at one speed, m
    (``model`` from ``forcing.model_for``, ``sites`` from ``forcing.polygonal_sites_from_geometry``)."""
    from continuum import forcing

    f_pp = speed_mph * params.MPH / sites.pitch_length_m
    return np.abs(model.harmonic_amplitudes(f_pp, forcing.polygonal_phasors(sites))[0])


def _polygonal_model(circuit, zeta, mb_damping=None, sprocket=RUNNING_SPROCKET):
    """Continuum polygonal model beside the running track: sprocket ``sprocket`` (default driven,
    as the running track's); with ``mb_damping`` (:func:`running_damping`) each continuum mode
    gets the damping ratio of the multibody running-track mode nearest in frequency (damping like
    for like: the running track's physical dashpots cannot give 5 % on every mode)."""
    from continuum import forcing
    return running_like_model(circuit, zeta, mb_damping, sprocket), forcing.polygonal_sites_from_geometry()


def running_like_model(circuit, zeta, mb_damping=None, sprocket=RUNNING_SPROCKET, modes=None):
    """The continuum's forced model under the running track's conditions: sprocket ``sprocket``
    (driven) and, with ``mb_damping``, the running track's zeta(omega) per mode (else ``zeta``)."""
    from continuum import forcing
    from continuum.modal import with_mode_damping
    model = forcing.model_for(circuit, CONTINUUM_MODES if modes is None else modes, zeta, sprocket=sprocket)
    if mb_damping is not None:
        model = with_mode_damping(model, matched_damping_for(model, mb_damping))
    return model


def running_realised_paper_circuit(circuit):
    """The paper's circuit (nominal geometry of data/) with the running track's boundary conditions
    (:data:`comparisons.realised.RUNNING_CONDITIONS`): sprocket driven, the rolling roadwheels'
    k_u, k_v from the geometry (:func:`comparisons.realised.roadwheel_kinematics`; no multibody run)."""
    import dataclasses
    from comparisons.realised import RUNNING_CONDITIONS, roadwheel_kinematics
    from continuum.corrections import RealisedCircuit
    return dataclasses.replace(RealisedCircuit.from_paper(circuit), sprocket=RUNNING_CONDITIONS["sprocket"],
                               **roadwheel_kinematics(None, RUNNING_CONDITIONS["roadwheels"]))


def running_like_bump_model(circuit, zeta, mb_damping=None, modes=None):
    """The continuum beside the running track on the bump course: the ``boundary`` correction with
    :func:`running_realised_paper_circuit` (driven sprocket, rolling roadwheels' k_u, k_v) and, with
    ``mb_damping``, the running track's zeta(omega) per mode; a prebuilt
    :class:`continuum.corrections.CorrectedModel` for :func:`continuum_bump`."""
    import dataclasses
    from continuum.corrections import corrected_model
    from continuum.modal import with_mode_damping
    cm = corrected_model(circuit, "boundary", CONTINUUM_MODES if modes is None else modes, zeta,
                         realised=running_realised_paper_circuit(circuit))
    if mb_damping is not None:
        cm = dataclasses.replace(cm, model=with_mode_damping(cm.model, matched_damping_for(cm.model, mb_damping)))
    return cm


def matched_damping(frequencies_rad_s, mb_damping, span_energy_share=None) -> np.ndarray:
    """Per continuum mode: zeta of its multibody running-track mode.

    With the running track's mode labels (``mb_damping["dominant"]``, :func:`multibody.running.damping_check`)
    and the continuum's ``span_energy_share`` (N, 5) (:attr:`continuum.modal.ModalForcedModel.span_energy_share`),
    a continuum mode is paired with the multibody mode nearest in frequency **among those
    dominated by the same span** (the span holding most of its transverse energy), so that neither
    a lower-run, wrap or longitudinal mode of the multibody (the continuum holds its lower run and
    has no such modes) nor another span's mode lends it its damping (e.g. the contact's
    idler-rotation / longitudinal mode at 7.61 Hz, 19 %, lies nearer the continuum's span-2
    fundamental at 7.58 Hz than the contact's span-2 fundamental at 6.90 Hz, 6.0 %; the continuum's
    span-5 fundamental at 11.05 Hz would take span 3's 11.20 Hz overtone, 2.3 %, instead of span 5's
    13.66 Hz mode, 4.4 %); without a same-span mode, among every span-dominated one.  Without
    labels or shares: the mode nearest in frequency (all modes)."""
    f_mb = np.asarray(mb_damping["frequency_hz"], float)
    z_mb = np.asarray(mb_damping["damping_ratio"], float)
    f = np.asarray(frequencies_rad_s, float) / (2 * np.pi)
    labels = mb_damping.get("dominant")
    if labels is None or span_energy_share is None:
        return np.array([z_mb[np.argmin(np.abs(f_mb - fk))] for fk in f])
    labels = np.asarray(labels, dtype=object)
    spans = np.argmax(np.asarray(span_energy_share, float), axis=1) + 1
    any_span = np.array([str(x).startswith("span") for x in labels])
    out = []
    for fk, sk in zip(f, spans):
        cand = np.nonzero(labels == f"span{sk}")[0]
        if not len(cand):
            cand = np.nonzero(any_span)[0] if any_span.any() else np.arange(len(f_mb))
        out.append(z_mb[cand[np.argmin(np.abs(f_mb[cand] - fk))]])
    return np.array(out)


def matched_damping_for(model, mb_damping) -> np.ndarray:
    """:func:`matched_damping` of a forced model (a coupled model: its base's modes and shares)."""
    base = getattr(model, "base", model)
    return matched_damping(model.frequencies_rad_s, mb_damping, getattr(base, "span_energy_share", None))


_DAMPING_CACHE: dict = {}


def running_damping() -> dict:
    """Damped eigenvalues of the linearised running track (``multibody.running.damping_check``
    of a freshly built track, one BLAS thread): ``frequency_hz``, ``damping_ratio`` (cached)."""
    if "d" not in _DAMPING_CACHE:
        from continuum.shared.sweep import single_threaded
        from multibody import running as rn
        with single_threaded():
            _DAMPING_CACHE["d"] = rn.damping_check(rn.build_running_track())
    return _DAMPING_CACHE["d"]


#: Fig 9 multibody band: the flat-ground steady amplitude is not chaotic (measured with
#: comparisons.studies.running.phase_spread, 3 sprocket phases; benchmarks/README.md): the contact
#: engagement (production) at 1.43, 4.21, 7.0, 11 mph, full case duration (6 s window): spread 0.86 %,
#: 0.69 %, 0.37 %, 0.72 % of the largest span amplitude, step halving 0.85 % (11 mph) and <= 0.2 %
#: (4 mph); the seats at 1.43, 4.21, 7.0 mph, 3 s window: 0.42 %, 0.32 %, 1.1 %, step halving 1.5 %.
#: Its band is the run's value +- this width relative to the largest span amplitude at that speed:
#: 2 % covers the largest measured phase spread and step convergence of either engagement.
FIG9_RELATIVE_BAND = 0.02


def fig9_band(amplitudes) -> list:
    """Band stats of one steady run's span amplitudes (5,) (see :data:`FIG9_RELATIVE_BAND`)."""
    a = np.asarray(amplitudes, float)
    half = FIG9_RELATIVE_BAND * float(np.max(np.abs(a)))
    return [{"median": float(x), "p05": float(x - half), "p95": float(x + half), "members": [float(x)]} for x in a]


# ----------------------------------------------------------------------------- engagement-aware band
#: ``ctx.results`` key (module name in ``ORDER``) of the contact-sensitivity section, which runs
#: before this one.
CONTACT_SENSITIVITY_STUDY = "contact_sensitivity"
#: results.json key of that section's numbers.
CONTACT_SENSITIVITY_KEY = "running_contact_sensitivity"
#: The rule of the engagement-aware Fig 9 band (the ``engagement_*`` columns).
ENGAGEMENT_BAND_RULE = (
    "half-width = engagement_band_fraction x the run's largest span amplitude, centred on the run's value (a run "
    "of the production engagement, data/running.toml engagement); engagement_band_fraction = the largest change "
    "from the production build of another engagement build of the contact-sensitivity section (contact nominal, "
    "contact stiffness x0.3 / x3, friction -/+50 %, seats: largest span-amplitude difference over the production "
    "build's largest span amplitude; change_vs_nominal where the production build's row has no amplitudes) at its "
    "speed nearest the Fig 9 point (on a tie the "
    f"larger of the two speeds' fractions), never below the ±{100 * FIG9_RELATIVE_BAND:g} % phase band "
    "(FIG9_RELATIVE_BAND)")
#: Verdict labels of the engagement-aware band.
ENGAGEMENT_INSIDE, ENGAGEMENT_OUTSIDE = "inside engagement band", "outside engagement band"
ENGAGEMENT_NOT_MEASURED = "engagement spread not measured"


def contact_sensitivity_results(ctx):
    """The contact-sensitivity section's results.json entry from ``ctx.results`` (None when that
    section did not run before this one or is missing)."""
    res = getattr(ctx, "results", {}).get(CONTACT_SENSITIVITY_STUDY)
    if res is None or getattr(res, "missing", None):
        return None
    return res.results.get(CONTACT_SENSITIVITY_KEY)


def engagement_spread(sensitivity, production=None) -> dict:
    """The running track's engagement-model spread per contact-sensitivity speed.

    Parameters
    ----------
    sensitivity : dict or None
        The ``running_contact_sensitivity`` results entry (its ``fig9`` records: ``speed_mph``,
        ``variant``, ``engagement``, ``amplitude_span{1..5}_m``, ``change_vs_nominal``);
        ``{"skipped": "quick"}`` in --quick; None when the section did not run.
    production : str, optional
        The engagement of the Fig 9 runs the band is centred on (``"contact"`` / ``"seats"``;
        default: data/running.toml ``engagement``).  Its build is the contact nominal for
        ``"contact"``, the seats row for ``"seats"``.

    Returns
    -------
    dict
        ``by_speed``: [{``speed_mph``, ``fraction`` (the largest change from the production build of
        another engagement build at that speed, fraction of the production build's largest span
        amplitude; without amplitudes of the production build: the largest change_vs_nominal of a
        non-nominal variant, fraction of the contact nominal's), ``variant`` (the one that gives
        it), ``variants`` (how many counted), ``reference`` ("contact nominal" / "seats")}],
        ascending speed; ``not_measured``: None, or why the spread is not available in this run;
        ``rule``; ``production``.
    """
    from multibody.running import ENGAGEMENTS, load_running_parameters
    from continuum.shared.errors import check_choice
    production = check_choice("production engagement", production or load_running_parameters().engagement,
                              ENGAGEMENTS)
    out = {"by_speed": [], "not_measured": None, "rule": ENGAGEMENT_BAND_RULE, "production": production}
    if sensitivity is None:
        out["not_measured"] = "the contact-sensitivity section did not run in this report"
        return out
    if "skipped" in sensitivity:
        out["not_measured"] = ("--quick skips the contact-sensitivity section" if sensitivity["skipped"] == "quick"
                               else f"the contact-sensitivity section was skipped ({sensitivity['skipped']})")
        return out
    from comparisons.studies.contact_sensitivity import NOMINAL
    records = sensitivity.get("fig9", [])
    rows = [r for r in records if r.get("variant") != NOMINAL
            and r.get("change_vs_nominal") is not None and np.isfinite(r["change_vs_nominal"])]
    for v in sorted({float(r["speed_mph"]) for r in records}):
        ref = _production_record(records, v, production)
        if ref is not None:
            # the Fig 9 runs are the production engagement's: the spread is how far another
            # engagement build lies from it
            ref_a = _amplitudes(ref)
            at = [(r, _change_from(r, ref_a)) for r in records if float(r["speed_mph"]) == v and r is not ref]
            at = [(r, c) for r, c in at if c is not None]
            reference = _build_name(production)
        else:
            at = [(r, float(r["change_vs_nominal"])) for r in rows if float(r["speed_mph"]) == v]
            reference = _build_name("contact")
        if not at:
            continue
        top, frac = max(at, key=lambda rc: rc[1])
        out["by_speed"].append({"speed_mph": v, "fraction": frac, "variant": str(top["variant"]), "variants": len(at),
                                "reference": reference})
    if not out["by_speed"]:
        out["not_measured"] = "no engagement variant of the contact-sensitivity section produced amplitudes"
    return out


def production_engagement_name() -> str:
    """``"contact engagement"`` / ``"seat engagement"``: the running track's production engagement
    (data/running.toml ``engagement``), for the page's sentences."""
    from multibody.running import load_running_parameters
    return "contact engagement" if load_running_parameters().engagement == "contact" else "seat engagement"


def _build_name(engagement):
    return "contact nominal" if engagement == "contact" else "seats"


def _amplitudes(record):
    a = np.array([record.get(f"amplitude_span{i}_m", np.nan) for i in SPANS], float)
    return a if np.all(np.isfinite(a)) else None


def _production_record(records, speed_mph, production):
    """The contact-sensitivity record of the production build at ``speed_mph`` (the contact nominal
    for ``"contact"``, the seats for ``"seats"``) when it has non-zero amplitudes, else None."""
    from comparisons.studies.contact_sensitivity import NOMINAL
    for r in records:
        if float(r["speed_mph"]) != speed_mph or r.get("engagement", "contact") != production:
            continue
        if production == "contact" and r.get("variant") != NOMINAL:
            continue
        a = _amplitudes(r)
        if a is not None and np.max(np.abs(a)) > 0:
            return r
    return None


def _change_from(record, reference):
    """Largest span-amplitude difference of ``record`` from ``reference`` (5,) over the reference's
    largest span amplitude."""
    a = _amplitudes(record)
    return None if a is None else float(np.max(np.abs(a - reference)) / np.max(np.abs(reference)))


def engagement_band_fraction(spread, speed_mph) -> dict | None:
    """The engagement band at a Fig 9 point (:data:`ENGAGEMENT_BAND_RULE`).

    Parameters
    ----------
    spread : dict or None
        :func:`engagement_spread`.
    speed_mph : float
        Track speed of the Fig 9 point, mph.

    Returns
    -------
    dict or None
        ``fraction`` (half-width over the run's largest span amplitude, >= FIG9_RELATIVE_BAND),
        ``sensitivity_speed_mph`` (the contact-sensitivity speed it comes from), ``variant``; None
        when the spread is not measured.
    """
    by = [] if spread is None else spread.get("by_speed", [])
    if not by or speed_mph is None or not np.isfinite(speed_mph):
        return None
    gap = min(abs(b["speed_mph"] - speed_mph) for b in by)
    near = [b for b in by if abs(b["speed_mph"] - speed_mph) <= gap + 1e-9]
    top = max(near, key=lambda b: b["fraction"])
    return {"fraction": max(float(top["fraction"]), FIG9_RELATIVE_BAND),
            "sensitivity_speed_mph": float(top["speed_mph"]), "variant": top["variant"]}


def engagement_columns(continuum_m, amplitudes_m, span_index, band) -> dict:
    """The engagement-aware verdict columns of one Fig 9 (speed, span) point.

    Parameters
    ----------
    continuum_m : float
        The continuum amplitude judged, m.
    amplitudes_m : sequence of float or None
        The running track's span amplitudes of that run, m (None: no multibody run).
    span_index : int
        Index of the span in ``amplitudes_m``.
    band : dict or None
        :func:`engagement_band_fraction` (None: spread not measured).

    Returns
    -------
    dict
        ``engagement_p05_m``, ``engagement_p95_m`` (band edges, m), ``engagement_verdict``
        (:data:`ENGAGEMENT_INSIDE` / :data:`ENGAGEMENT_OUTSIDE` / :data:`ENGAGEMENT_NOT_MEASURED`,
        ``n/a`` without a multibody run), ``engagement_distance_m`` (to the nearer edge, 0
        inside), ``engagement_band_fraction``, ``engagement_sensitivity_speed_mph``,
        ``engagement_variant``.
    """
    nan = float("nan")
    out = {"engagement_p05_m": nan, "engagement_p95_m": nan,
           "engagement_verdict": ENGAGEMENT_NOT_MEASURED if band is None else "n/a",
           "engagement_distance_m": nan, "engagement_band_fraction": nan,
           "engagement_sensitivity_speed_mph": nan, "engagement_variant": ""}
    if band is None:
        return out
    out.update(engagement_band_fraction=band["fraction"], engagement_sensitivity_speed_mph=band["sensitivity_speed_mph"],
               engagement_variant=band["variant"])
    if amplitudes_m is None:
        return out
    from comparisons.studies.running import verdict
    a = np.asarray(amplitudes_m, float)
    half = band["fraction"] * float(np.max(np.abs(a)))
    x = float(a[span_index])
    vd = verdict(float(continuum_m), {"median": x, "p05": x - half, "p95": x + half, "members": [x]})
    out.update(engagement_p05_m=vd["multibody_p05"], engagement_p95_m=vd["multibody_p95"],
               engagement_verdict=ENGAGEMENT_INSIDE if vd["verdict"] == "inside band" else ENGAGEMENT_OUTSIDE,
               engagement_distance_m=vd["distance"])
    return out


def engagement_columns_without_run(spread) -> dict:
    """:func:`engagement_columns` of a Fig 9 row without a running-track run: NaN numbers, the
    verdict ``n/a`` when the spread is measured, else :data:`ENGAGEMENT_NOT_MEASURED`."""
    out = engagement_columns(float("nan"), None, 0, None)
    if spread is not None and spread.get("by_speed"):
        out["engagement_verdict"] = "n/a"
    return out


def _percent(fraction) -> str:
    return f"{100 * fraction:.3g} %"


def engagement_spread_text(spread) -> str:
    """The measured spread per contact-sensitivity speed, e.g. ``±74.2 % at 4.2 mph [stiffness x0.3],
    ±59 % at 11 mph [seats (no-slip ties)]`` (the variant that gives it in brackets)."""
    return ", ".join(f"±{_percent(b['fraction'])} at {b['speed_mph']:g} mph [{b['variant']}]"
                     for b in spread["by_speed"])


def engagement_sentence(rows9, sweep, spread) -> str:
    """The page's sentence on the Fig 9 verdicts against the running track: the ±2 % verdict (the
    phase spread only) and the engagement-aware one, counted over the same-speed resonance points
    ``rows9`` (``same_speed_verdict``) and the sweep points ``sweep`` (``verdict``); when the spread
    is not measured, one sentence that says so."""
    band = _percent(FIG9_RELATIVE_BAND)
    if spread is None or spread.get("not_measured"):
        why = "the contact-sensitivity section did not run" if spread is None else spread["not_measured"]
        return (f"The running track's engagement-model uncertainty was not measured in this run ({why}), so no Fig 9 "
                f"verdict here is widened by it: the ±{band} band covers only the sprocket-phase spread and step "
                f"convergence of the {production_engagement_name()}.")
    groups = [(label, rows, col) for label, rows, col in
              (("same-speed resonance", [r for r in rows9 if r.get("same_speed_verdict") in ("inside band", "outside band")],
                "same_speed_verdict"), ("sweep", list(sweep), "verdict")) if rows]
    spread_txt = engagement_spread_text(spread)
    if not groups:
        return (f"The running track's engagement-model spread is {spread_txt} of the largest span amplitude "
                "(contact-sensitivity section), but no running-track Fig 9 point is in this run.")
    phase = " and ".join(f"{sum(r[col] == 'inside band' for r in rows)} of {len(rows)} {label} (speed, span) points"
                         for label, rows, col in groups)
    eng = " and ".join(f"{sum(r['engagement_verdict'] == ENGAGEMENT_INSIDE for r in rows)} of {len(rows)} {label} points"
                       for label, rows, _ in groups)
    return (f"Fig 9 against the running track: the continuum is inside the ±{band} band, which covers only the "
            f"sprocket-phase spread and step convergence of the {production_engagement_name()}, at {phase}; against the reference's "
            f"engagement-model spread ({spread_txt} of the largest span amplitude, contact-sensitivity section) it is "
            f"inside at {eng}.")


def _span_engagement_text(row) -> str:
    """Per-span addition to the Fig 9 findings: the engagement band and its verdict ('' when the
    spread is not measured: the summary says so once)."""
    vd = row.get("engagement_verdict")
    if vd not in (ENGAGEMENT_INSIDE, ENGAGEMENT_OUTSIDE):
        return ""
    return (f"; against the engagement band ±{_percent(row['engagement_band_fraction'])} "
            f"[{100 * row['engagement_p05_m']:.2f}, {100 * row['engagement_p95_m']:.2f}] cm: {vd}"
            + ("" if vd == ENGAGEMENT_INSIDE else f" by {100 * row['engagement_distance_m']:.2f} cm"))


def _sweep_engagement_text(ds) -> str:
    """The sweep's engagement-aware count for the findings."""
    judged = ds[ds["engagement_verdict"].isin([ENGAGEMENT_INSIDE, ENGAGEMENT_OUTSIDE])]
    if not len(judged):
        return (f"the engagement-model spread is not measured in this run, so only the ±{_percent(FIG9_RELATIVE_BAND)} "
                "phase band judges the sweep")
    fr = judged["engagement_band_fraction"]
    rng = _percent(fr.min()) if fr.min() == fr.max() else f"{100 * fr.min():.3g}-{_percent(fr.max())}"
    return (f"against the reference's engagement-model spread (±{rng} of the largest span amplitude) the continuum "
            f"is inside at {int((judged['engagement_verdict'] == ENGAGEMENT_INSIDE).sum())} of {len(judged)} points")


def _fig9_sweep_rows(circuit, zeta, running, mb_damping=None, spread=None):
    """Running-track speed-sweep points (no span resonance) beside the continuum at the same speed,
    judged against the multibody band (:func:`fig9_band`: ``verdict``, the phase spread) and
    against the engagement-aware band (:func:`engagement_columns` of ``spread``,
    :func:`engagement_spread`; None: not measured)."""
    from comparisons.studies.running import verdict
    pts = [r for r in running if r.get("span") is None and "error" not in r]
    if not pts:
        return []
    model, sites = _polygonal_model(circuit, zeta, mb_damping)
    free_model, _ = _polygonal_model(circuit, zeta, mb_damping, sprocket="free")
    rows = []
    for r in sorted(pts, key=lambda r: r["speed_mph"]):
        ac = continuum_polygonal_amplitudes(model, sites, r["speed_mph"])
        a_free = continuum_polygonal_amplitudes(free_model, sites, r["speed_mph"])
        bands = fig9_band(r["amplitude_m"])
        eng = engagement_band_fraction(spread, float(r["speed_mph"]))
        for i, s in enumerate(SPANS):
            am = float(r["amplitude_m"][i])
            vd = verdict(float(ac[i]), bands[i])
            rows.append({"speed_mph": float(r["speed_mph"]), "pitch_passing_hz": float(r["pitch_passing_hz"]),
                         "span": s, "multibody_amplitude_m": am, "continuum_amplitude_m": float(ac[i]),
                         "error": relative_error(float(ac[i]), am), "multibody_p05_m": vd["multibody_p05"],
                         "multibody_p95_m": vd["multibody_p95"], "verdict": vd["verdict"],
                         "distance_m": vd["distance"], "free_sprocket_amplitude_m": float(a_free[i]),
                         **fig9_condition_columns(r),
                         **engagement_columns(float(ac[i]), r["amplitude_m"], i, eng)})
    return rows


#: first columns of the bump table: the comparison a reader looks for, then its conditions
BUMP_TABLE_FIRST = ("span", "continuum_window_peak_m", "multibody_peak_median_m", "multibody_peak_p05_m",
                    "multibody_peak_p95_m", "peak_verdict", "peak_error_vs_median", "ensemble_members",
                    "multibody_time_step_s", "multibody_simulated_s", "multibody_lead_in_discarded_s",
                    "multibody_window_reported_s", "band_percentiles")


def bump_table(dfb):
    """The bump-course table for the page: the window comparison against the ensemble band and its
    conditions first, then the rest (the constant ``case`` column dropped)."""
    first = [c for c in BUMP_TABLE_FIRST if c in dfb.columns]
    rest = [c for c in dfb.columns if c not in first and c != "case"]
    return dfb[first + rest]


def fig9_condition_columns(r) -> dict:
    """Conditions of one multibody Fig 9 number (table columns): runs, dt, simulated duration,
    settling discarded; the band is +-FIG9_RELATIVE_BAND of the largest span amplitude."""
    return {"multibody_runs": 1, "multibody_time_step_s": _running_time_step_s(r.get("speed_mph")),
            "multibody_simulated_s": float(r.get("simulated_s", float("nan"))),
            "multibody_settle_discarded_s": params_running_settle(),
            "band_fraction_of_largest_span": FIG9_RELATIVE_BAND}


def bump_condition_columns(ensemble) -> dict:
    """Conditions of the multibody bump-ensemble numbers (table columns): members, dt, longest
    simulated duration, lead-in discarded, reported window; the band is 5-95 % of the members."""
    c = ensemble.get("conditions") or {}
    return {"ensemble_members": int(ensemble["usable_members"]), "multibody_time_step_s": c.get("time_step_s"),
            "multibody_simulated_s": c.get("simulated_s"), "multibody_lead_in_discarded_s": c.get("lead_in_s"),
            "multibody_window_reported_s": c.get("window_s"), "band_percentiles": "5-95"}


def _fig9_rows(circuit, zeta, v_mph, pr, running, mb_damping=None, spread=None):
    """Per-span Fig 9 rows.  ``continuum_at`` / ``continuum_peak``: the paper's continuum (free
    sprocket, ``pr``); ``driven_continuum_at`` / ``driven_continuum_peak``: the same sweep with the
    running track's driven sprocket (same damping ``zeta``), which ``at_error`` / ``peak_error``
    compare with the running track (``paper_at_error`` / ``paper_peak_error``: the paper's); the
    same-speed column has the driven sprocket and the running track's zeta(omega)
    (``free_sprocket_at_multibody_speed``: the same with the paper's free sprocket).
    ``same_speed_verdict`` judges it against the ±FIG9_RELATIVE_BAND phase band, the
    ``engagement_*`` columns against the engagement-aware band (:func:`engagement_columns` of
    ``spread``, :func:`engagement_spread`; None: not measured)."""
    from comparisons.studies.running import verdict
    from continuum import forcing
    rows = []
    by_span = {r["span"]: r for r in running if r.get("span") is not None and "error" not in r}
    model, sites = _polygonal_model(circuit, zeta, mb_damping)
    free_model, _ = _polygonal_model(circuit, zeta, mb_damping, sprocket="free")
    driven = forcing.polygonal_response(circuit, np.asarray(v_mph) * params.MPH, CONTINUUM_MODES, zeta,
                                        band_samples=2, sprocket=RUNNING_SPROCKET)
    for i, s in enumerate(SPANS):
        vc, ac = refined_peak(v_mph, np.abs(pr.midspan_transverse_m[:, i]))
        vd_, ad = refined_peak(v_mph, np.abs(driven.midspan_transverse_m[:, i]))
        row = {"case": "fig9", "span": s, "quantity": "midspan_transverse_m", "continuum_at": vc, "at_unit": "mph",
               "continuum_peak": ac, "multibody_at": float("nan"), "multibody_peak": float("nan"),
               "at_error": float("nan"), "peak_error": float("nan"), "continuum_at_multibody_speed": float("nan"),
               "same_speed_error": float("nan"), "driven_continuum_at": vd_, "driven_continuum_peak": ad,
               "continuum_sprocket": RUNNING_SPROCKET}
        r = by_span.get(s)
        row.update(engagement_columns_without_run(spread))
        if r is not None:
            am = float(r["amplitude_m"][i])
            ac_same = float(continuum_polygonal_amplitudes(model, sites, r["speed_mph"])[i])
            vd = verdict(ac_same, fig9_band(r["amplitude_m"])[i])
            row.update(multibody_at=r["speed_mph"], multibody_peak=am, at_error=relative_error(vd_, r["speed_mph"]),
                       peak_error=relative_error(ad, am), paper_at_error=relative_error(vc, r["speed_mph"]),
                       paper_peak_error=relative_error(ac, am), continuum_at_multibody_speed=ac_same,
                       same_speed_error=relative_error(ac_same, am), multibody_p05=vd["multibody_p05"],
                       multibody_p95=vd["multibody_p95"], same_speed_verdict=vd["verdict"],
                       same_speed_distance=vd["distance"],
                       free_sprocket_at_multibody_speed=float(
                           continuum_polygonal_amplitudes(free_model, sites, r["speed_mph"])[i]),
                       **fig9_condition_columns(r),
                       **engagement_columns(ac_same, r["amplitude_m"], i,
                                            engagement_band_fraction(spread, float(r["speed_mph"]))))
        rows.append(row)
    return rows


def _bump(ctx, circuit, zeta):
    hist = bump_histories(BUMP_DURATION_S[bool(ctx.quick)])
    cont = continuum_bump(circuit, hist, CONTINUUM_MODES, zeta)
    return hist, cont


def _bump_rows(hist, cont, mb_bump, ensemble=None, like=None, like_label=None):
    """Per-span bump-course rows; clearance = data ``hull_clearance_m`` minus the largest upward
    mid-span displacement (V > 0 towards the hull in both models).  ``multibody_window_*`` are
    those of one member (the first usable); with ``ensemble`` the continuum's window peak and RMS
    are judged against the ensemble band (``*_median``, ``*_p05``, ``*_p95``, ``*_verdict``
    ``inside band`` / ``outside band``, ``*_distance`` to the nearer band edge, ``*_error_vs_median``).

    ``cont`` is the paper's continuum (free sprocket, scalar damping: the whole-course
    ``continuum_peak_m`` / ``continuum_rms_m`` / clearance); ``like`` (optional) the continuum under the
    running track's conditions (:func:`running_like_model`), which then gives every ``continuum_window_*``
    value compared with the multibody; the paper's window values stay as ``paper_window_*``;
    ``like_label`` (column ``window_continuum``) says which continuum that is."""
    rows = []
    if like is None:
        like, like_label = cont, "paper: free sprocket, scalar damping"
    clearance = float(params.load_bump_course().hull_clearance_m)
    window = None
    if mb_bump is not None:
        window = hist.time_s <= float(mb_bump["time_s"][-1]) + 1e-9
    for i, s in enumerate(SPANS):
        v = cont.midspan_transverse_m[i]
        tn = cont.dynamic_tension_n[i]
        row = {"case": "bump", "span": s, "duration_s": float(hist.time_s[-1]), "continuum_peak_m": float(np.abs(v).max()),
               "continuum_rms_m": metrics.rms(v),
               "continuum_tension_peak_n": float(np.abs(tn).max()),
               "continuum_min_clearance_m": float(clearance - v.max())}
        if mb_bump is not None:
            vw, tw = like.midspan_transverse_m[i][window], like.dynamic_tension_n[i][window]
            row.update(paper_window_peak_m=float(np.abs(v[window]).max()), paper_window_rms_m=metrics.rms(v[window]),
                       window_continuum=like_label)
            mv, mt = np.asarray(mb_bump["midspan_transverse_m"][i]), np.asarray(mb_bump["tension_n"][i])
            row.update(window_s=float(mb_bump["time_s"][-1]),
                       continuum_window_peak_m=float(np.abs(vw).max()),
                       multibody_window_peak_m=float(np.abs(mv).max()),
                       peak_error=relative_error(float(np.abs(vw).max()), float(np.abs(mv).max())),
                       continuum_window_rms_m=metrics.rms(vw),
                       multibody_window_rms_m=metrics.rms(mv),
                       rms_error=relative_error(metrics.rms(vw), metrics.rms(mv)),
                       continuum_window_tension_peak_n=float(np.abs(tw).max()),
                       multibody_window_tension_peak_n=float(np.abs(mt).max()),
                       tension_peak_error=relative_error(float(np.abs(tw).max()), float(np.abs(mt).max())),
                       multibody_min_clearance_m=float(clearance - mv.max()))
            if "station_tension_min_n" in mb_bump:
                row.update(multibody_tension_min_n=float(mb_bump["station_tension_min_n"][i]),
                           multibody_tension_max_n=float(mb_bump["station_tension_max_n"][i]))
            if ensemble is not None:
                from comparisons.studies.running import verdict
                row.update(bump_condition_columns(ensemble))
                for name, key, value in (("peak", "peak_m", row["continuum_window_peak_m"]),
                                         ("rms", "rms_m", row["continuum_window_rms_m"])):
                    vd = verdict(value, ensemble[str(s)][key])
                    paper = verdict(row[f"paper_window_{key}"], ensemble[str(s)][key])
                    row[f"paper_{name}_error_vs_median"] = paper["error_vs_median"]
                    row.update({f"multibody_{name}_median_m": vd["multibody_median"],
                                f"multibody_{name}_p05_m": vd["multibody_p05"],
                                f"multibody_{name}_p95_m": vd["multibody_p95"],
                                f"{name}_verdict": vd["verdict"], f"{name}_distance_m": vd["distance"],
                                f"{name}_error_vs_median": vd["error_vs_median"]})
        rows.append(row)
    return rows


#: Fig 11 claim: the span-3 response energy lies below this frequency, Hz (sec 4.4.3).
BUMP_ENERGY_SPLIT_HZ = cases.bump_energy_split_hz()


#: How the bump-course verdict carries the reference's engagement uncertainty.
BUMP_ENGAGEMENT_RULE = (
    "the contact-sensitivity section's bump ensembles of every engagement build (contact nominal, stiffness "
    "x0.3 / x3, friction -/+50 %, seats) over its first window_s of the course, v about the pre-bump running mean "
    "(the definition of this section's ensemble); the "
    "reference's range per span = [lowest p05, highest p95] of the builds' peaks; the continuum (the running "
    "track's conditions) over the same course window is inside or outside that range")


def bump_engagement(sensitivity, hist, continuum) -> dict:
    """The bump-course peak range of the reference over its engagement builds (:data:`BUMP_ENGAGEMENT_RULE`).

    Parameters
    ----------
    sensitivity : dict or None
        The ``running_contact_sensitivity`` results entry (``bump``: build -> ensemble statistics with
        ``spans`` -> ``peak_m`` {p05, median, p95}; ``conditions["bump"]["window_s"]``); ``{"skipped": ...}``
        in --quick; None when the section did not run.
    hist : RoadarmHistories-like
        The course the continuum ran (``time_s`` from 0 at the course start).
    continuum : response record or None
        The continuum under the running track's conditions (``midspan_transverse_m`` (5, n)).

    Returns
    -------
    dict
        ``spans``: {"1".."5": {``continuum_peak_m``, ``low_m``, ``high_m``, ``verdict``}} (m);
        ``window_s``, ``builds``; ``not_measured``: None or why; ``rule``.
    """
    out = {"spans": {}, "window_s": None, "builds": [], "not_measured": None, "rule": BUMP_ENGAGEMENT_RULE}
    if sensitivity is None or "skipped" in sensitivity:
        out["not_measured"] = ("the contact-sensitivity section did not run in this report" if sensitivity is None
                               else "--quick skips the contact-sensitivity section"
                               if sensitivity["skipped"] == "quick" else f"skipped ({sensitivity['skipped']})")
        return out
    builds = {n: st for n, st in (sensitivity.get("bump") or {}).items()
              if isinstance(st, dict) and st.get("usable_members") and st.get("spans")}
    window = ((sensitivity.get("conditions") or {}).get("bump") or {}).get("window_s")
    if not builds or window is None or continuum is None or float(hist.time_s[-1]) < float(window) - 1e-9:
        out["not_measured"] = ("no engagement build has a bump ensemble" if not builds else
                               "no continuum beside the running track over the contact-sensitivity window")
        return out
    ranges = {str(s): (min(float(st["spans"][str(s)]["peak_m"]["p05"]) for st in builds.values()),
                       max(float(st["spans"][str(s)]["peak_m"]["p95"]) for st in builds.values())) for s in SPANS}
    out.update(spans=range_verdicts(ranges, hist, continuum, window), window_s=float(window), builds=list(builds))
    return out


def range_verdicts(ranges, hist, continuum, window_s) -> dict:
    """Per span: the continuum's peak |v| over the first ``window_s`` of ``hist`` against the
    reference's range ``ranges[span] = (low_m, high_m)``: {"1".."5": {``continuum_peak_m``,
    ``low_m``, ``high_m``, ``verdict``}} (:data:`ENGAGEMENT_INSIDE` / :data:`ENGAGEMENT_OUTSIDE`)."""
    w = np.asarray(hist.time_s) <= float(window_s) + 1e-9
    out = {}
    for i, s in enumerate(SPANS):
        lo, hi = (float(x) for x in ranges[str(s)])
        c = float(np.abs(np.asarray(continuum.midspan_transverse_m[i])[w]).max())
        out[str(s)] = {"continuum_peak_m": c, "low_m": lo, "high_m": hi,
                       "verdict": ENGAGEMENT_INSIDE if lo <= c <= hi else ENGAGEMENT_OUTSIDE}
    return out


def bump_engagement_text(eng) -> str:
    """The findings sentence on :func:`bump_engagement` (empty when no running-track bump ran)."""
    if eng["not_measured"] is not None:
        if "continuum beside" in eng["not_measured"]:
            return ""
        return (f" Bump course: the reference's engagement-model range was not measured in this run "
                f"({eng['not_measured']}), so the bump verdicts carry only the {production_engagement_name()}'s ensemble band.")
    parts = [f"span {s} {100 * d['continuum_peak_m']:.1f} cm {d['verdict'].split(' ')[0]} "
             f"[{100 * d['low_m']:.1f}, {100 * d['high_m']:.1f}]" for s, d in eng["spans"].items()]
    return (f" Bump course against the reference's engagement-model range (the {len(eng['builds'])} engagement "
            f"builds of the contact-sensitivity section over the first {eng['window_s']:g} s of the course, "
            f"lowest p05 to highest p95 of their peaks, about the pre-bump running mean; continuum under the running "
            f"track's conditions over the same window): " + "; ".join(parts) + " cm.")


def _span3_peak(rows_b) -> dict:
    """Span-3 bump peak |v| of both models (continuum over the whole course; multibody over its window)."""
    r = next((r for r in rows_b if r["span"] == 3), None)
    if r is None:
        return {"continuum": None, "multibody": None}
    mb = r.get("multibody_window_peak_m")
    out = {"continuum": float(r["continuum_peak_m"]), "multibody": None if mb is None else float(mb),
           "continuum_same_window": r.get("continuum_window_peak_m")}
    if "multibody_peak_median_m" in r:
        out.update(multibody=float(r["multibody_peak_median_m"]), multibody_single_member=float(mb),
                   multibody_band_m=[float(r["multibody_peak_p05_m"]), float(r["multibody_peak_median_m"]),
                                     float(r["multibody_peak_p95_m"])],
                   members=int(r["ensemble_members"]), verdict=r["peak_verdict"], distance_m=float(r["peak_distance_m"]))
    return out


def _span3_energy_below(cont, mb_bump, split_hz) -> dict:
    out = {"split_hz": split_hz, "continuum": None, "multibody": None}
    if cont is not None:
        out["continuum"] = energy_fraction_below(cont.time_s, cont.midspan_transverse_m[2], split_hz)
    if mb_bump is not None and "error" not in mb_bump:
        out["multibody"] = energy_fraction_below(mb_bump["time_s"], mb_bump["midspan_transverse_m"][2], split_hz)
    return out


def run(ctx):
    import pandas as pd

    from comparisons.report import StudyResult

    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    notes = []
    # ---------------------------------------------------------------- Fig 8 + massless
    f, cont8, ml8, mb8, mb8_missing = _fig8(ctx, circuit, zeta)
    if mb8_missing:
        notes.append(f"Fig 8 multibody: {mb8_missing}.")
    if mb8 is not None:
        fundamental = float(mb8["modes_hz"][0])
    else:
        from continuum import forcing
        fundamental = float(forcing.circuit_basis(circuit, 1).frequencies_rad_s[0] / (2 * np.pi))
    rows8 = _fig8_rows(f, cont8, mb8, fundamental)
    bw_df, bw_head, bw_info = _massless(f, cont8, ml8, mb8)
    # ---------------------------------------------------------------- running track (full report only)
    run_missing = running_available()
    running = []
    mb_bump = None
    hist, cont_b = None, None
    bump_missing = None
    try:
        hist, cont_b = _bump(ctx, circuit, zeta)
    except TrackvibError as exc:
        bump_missing = str(exc)
        notes.append(f"Bump course: {exc}.")
    from comparisons.studies import running as running_study
    n_members = running_study.report_members(ctx.quick)
    ensemble = None
    fig9_missing = None
    if run_missing is None and ctx.quick:
        # --quick: the bump ensemble over a short window (running_study.REPORT_WINDOW_S); no Fig 9 sweep
        fig9_missing = ("multibody Fig 9 running-track speed sweep skipped in --quick (minutes of simulation "
                        "per speed); run the full report")
    window_s = running_study.report_window_s(ctx.quick) if BUMP_MULTIBODY_WINDOW_S is None else BUMP_MULTIBODY_WINDOW_S
    if run_missing is None:
        cases = [] if ctx.quick else [{"kind": "polygonal", "span": s} for s in SPANS]
        cases += [] if ctx.quick else [{"kind": "polygonal", "speed_mph": v} for v in FIG9_MULTIBODY_SWEEP_MPH]
        if hist is not None:
            short = hist if window_s is None else truncated_histories(hist, window_s)
            sub = SimpleHistories(short, 4)
            cases += [dict(c, kind="bump-member") for c in running_study.bump_cases(
                sub, float(sub.time_s[-1]), n_members, series_rate_hz=BUMP_MEMBER_SERIES_HZ, about="running",
                sample_sites=True)]
        out = running_results(cases, ctx.sweeper)
        errs = [r["error"] for r in out if "error" in r and r.get("kind") != "bump-member"]
        if errs:
            notes.append("Running track: " + "; ".join(sorted(set(errs))) + ".")
        running = [r for r in out if r.get("kind") == "polygonal"]
        members = [r for r in out if r.get("kind") == "bump-member"]
        if members:
            try:
                ensemble = running_study.ensemble_statistics(members, len(members))
            except TrackvibError as exc:
                notes.append(f"Bump-course ensemble: {exc}.")
            else:
                for f_ in ensemble["failed"]:
                    notes.append(f"Bump-course ensemble member {f_['member']} failed: {f_['cause']}.")
            mb_bump = member_as_bump(members) if ensemble is not None else None
    else:
        notes.append(f"Fig 9 / Fig 11 multibody: {run_missing}.")
    if fig9_missing:
        notes.append(f"Fig 9 multibody: {fig9_missing}.")
        run_missing = fig9_missing
    # ---------------------------------------------------------------- Fig 9
    v_mph, pr = _fig9(ctx, circuit, zeta)
    mb_damping = None
    if running:
        try:
            mb_damping = running_damping()
        except TrackvibError as exc:
            notes.append(f"Running-track damping check: {exc}.")
    spread = engagement_spread(contact_sensitivity_results(ctx))
    rows9 = _fig9_rows(circuit, zeta, v_mph, pr, running, mb_damping, spread)
    from continuum.corrections import RealisedCircuit
    cont_like = None
    if cont_b is not None and mb_bump is not None:
        # beside the running track: its boundary conditions (driven sprocket, rolling roadwheels)
        # and its zeta(omega) mode by mode
        like_cm = running_like_bump_model(circuit, zeta, mb_damping)
        cont_like = continuum_bump(circuit, hist, model=like_cm)
    ks, paper_ks = running_realised_paper_circuit(circuit), RealisedCircuit.from_paper(circuit)
    like_label = (f"the running track's conditions: sprocket {RUNNING_SPROCKET}, roadwheels rolling (k_u1 "
                  f"{ks.k_u1:.3f}, k_u5 {ks.k_u5:.3f} m/rad against the paper's eqs 17-18 {paper_ks.k_u1:.3f}, "
                  f"{paper_ks.k_u5:.3f}), "
                  + ("its zeta(omega) mode by mode" if mb_damping is not None
                     else f"{100 * zeta:g} % scalar damping (running-track damping check unavailable)"))
    rows_b = _bump_rows(hist, cont_b, mb_bump, ensemble, cont_like, like_label) if cont_b is not None else []

    df8 = pd.DataFrame(rows8)
    df9 = pd.DataFrame(rows9)
    dfb = pd.DataFrame(rows_b)
    peaks = peak_records(rows8, rows9, rows_b)
    findings = _findings(df8, df9, dfb, bw_df, bw_head, bw_info, mb8, running, mb_bump, hist, notes, ctx)
    sweep = _fig9_sweep_rows(circuit, zeta, running, mb_damping, spread)
    if sweep:
        ds = pd.DataFrame(sweep)
        worst = ds.loc[ds["error"].abs().idxmax()]
        inside = int((ds["verdict"] == "inside band").sum())
        findings += (f" Multibody speed sweep ({len(ds) // len(SPANS)} speeds, "
                     f"{ds['speed_mph'].min():g}-{ds['speed_mph'].max():g} mph, table fig9_multibody_sweep; one run "
                     f"per speed, dt {_running_time_step()} s, {params_running_settle():g} s of settling discarded, "
                     f"steady window >= {_running_window():g} s; not chaotic on flat ground, band +-"
                     f"{100 * FIG9_RELATIVE_BAND:g} % of the largest span amplitude; continuum with the running track's "
                     f"driven sprocket and its zeta(omega) mode by mode): continuum inside the band (the phase spread only) at {inside} of {len(ds)} (speed, span) points; "
                     f"median |e| of the continuum at the same speed {100 * ds['error'].abs().median():.0f} %, "
                     f"largest {100 * worst['error']:+.0f} % (span {int(worst['span'])} at {worst['speed_mph']:.2f} mph, "
                     f"{worst['verdict']} by {100 * worst['distance_m']:.2f} cm); "
                     + _sweep_engagement_text(ds) + ".")
    bump_eng = bump_engagement(contact_sensitivity_results(ctx), hist, cont_like)
    if mb_bump is not None:
        findings += bump_engagement_text(bump_eng)
    figures = {"fig8": _figure_fig8(f, cont8, ml8, mb8), "fig9": _figure_fig9(v_mph, pr, running)}
    if cont_b is not None:
        figures["bump"] = _figure_bump(hist, cont_b, mb_bump)
        figures["bump_psd"] = _figure_bump_psd(hist, cont_b, mb_bump)
        figures["bump_zoom"] = _figure_bump_zoom(hist, cont_b, mb_bump)
    tables = {"fig8_peaks": df8, "massless_bandwidth": bw_df, "fig9_peaks": df9}
    if sweep:
        tables["fig9_multibody_sweep"] = engagement_after(pd.DataFrame(sweep), "distance_m")
    if len(dfb):
        tables["bump_peaks"] = bump_table(dfb)
    results = {
        "bump_span3_peak_m": dict(_span3_peak(rows_b), engagement=dict(
            bump_eng["spans"].get("3") or {}, window_s=bump_eng["window_s"], not_measured=bump_eng["not_measured"])),
        "bump_span3_energy_below_5hz": _span3_energy_below(cont_b, mb_bump, BUMP_ENERGY_SPLIT_HZ),
        "massless_bandwidth_hz": float(bw_head),
        "forced_peaks": _clean(peaks),
        "forced": {
            "continuum_modes": CONTINUUM_MODES, "damping_ratio": zeta,
            "fig8_amplitude_m": params.load_fig8().amplitude_m, "fig8_points": len(f),
            "massless_bandwidth": bw_info,
            "multibody_fig8": None if mb8 is None else {"pitches": mb8["pitches"],
                                                        "static_tension_n": list(mb8["static_tension_n"]),
                                                        "modes_hz": list(mb8["modes_hz"])},
            "multibody_fig8_missing": mb8_missing,
            "multibody_running_missing": run_missing,
            "running_polygonal": _clean([{k: r[k] for k in ("span", "speed_mph", "pitch_passing_hz",
                                                           "span_fundamental_hz", "amplitude_m",
                                                           "tension_amplitude_n", "wall_time_s")} for r in running]),
            "bump_missing": bump_missing,
            "bump_duration_s": None if hist is None else float(hist.time_s[-1]),
            "bump_multibody_window_s": None if mb_bump is None else float(mb_bump["time_s"][-1]),
            "bump_ensemble": ensemble,
            "running_sprocket": {"continuum_beside_running_track": RUNNING_SPROCKET, "paper_continuum": "free",
                                 "fig8_continuum": "free (the multibody circuit's sprocket is free)"},
            "bump_continuum_damping": None if cont_like is None else (
                "multibody zeta(omega) per mode (nearest running-track mode), sprocket driven" if mb_damping is not None
                else f"{100 * zeta:g} % scalar (running-track damping check unavailable), sprocket driven"),
            "running_damping": None if mb_damping is None else {
                "choice": "continuum given the multibody's zeta(omega): each continuum mode gets the damping ratio "
                          "of the running-track mode nearest in frequency (Fig 9 same speed and sweep, bump-course "
                          "window); physical dashpots cannot give 5 % on every running-track mode",
                "multibody_frequency_hz": mb_damping["frequency_hz"],
                "multibody_damping_ratio": mb_damping["damping_ratio"]},
            "running_threads": _thread_policy(ctx),
            "notes": notes,
            "fig9_engagement": spread,
            "bump_engagement": bump_eng,
        },
    }
    extra = report_extras(df8, df9, hist, cont_b, mb_bump, mb8, running, run_missing, zeta, circuit,
                          fig9_engagement=engagement_sentence(rows9, sweep, spread))
    extra["settings"].append(f"Fig 9 engagement-aware band (engagement_* columns): {ENGAGEMENT_BAND_RULE}")
    if ensemble is not None:     # every multibody running number with its conditions (issue 14 item 6)
        cond = running_study.conditions_text(ensemble.get("conditions"))
        results["bump_span3_peak_m"]["conditions"] = ensemble.get("conditions")
        extra["settings"].append(f"multibody bump-course ensemble (table bump_peaks, Fig 11): {cond}")
        extra["summary"] += f" Multibody bump numbers: median and 5-95 % band of the ensemble ({cond})."
    if running:
        extra["settings"].append(f"multibody Fig 9 points: {fig9_conditions_text()}")
    tables = {**extra["tables"], **{k: v for k, v in tables.items() if k not in ("fig8_peaks", "fig9_peaks")}}
    figures.update(extra["figures"])
    results["forced"]["fig11_ripple"] = extra["ripple"]
    findings += " " + extra["ripple_text"]
    return StudyResult(KEY, TITLE, summary=extra["summary"], findings=findings, tables=tables, figures=figures,
                       results=results, settings=extra["settings"], captions=extra["captions"])


# ============================================================================= report page
#: Pitch-passing band of the Fig 11 ripple check, Hz (either side of the course's pitch passing).
RIPPLE_HALF_BAND_HZ = 5.0


def _renamed(row, names) -> dict:
    return {names.get(k, k): v for k, v in row.items() if k != "at_unit"}


def peak_records(rows8, rows9, rows_b) -> list:
    """results.json ``forced_peaks``: one record per (case, span, quantity), every number key in one
    unit named by its suffix (no key in m or N, Hz or mph depending on the row): Fig 8
    ``continuum_peak_frequency_hz``, ``continuum_peak_m`` (mid-span) or ``continuum_peak_n``
    (dynamic tension), ``multibody_*`` alike, ``*_at_fundamental_m|n``; Fig 9
    ``continuum_peak_speed_mph``, ``continuum_peak_m``, ``continuum_at_multibody_speed_m``,
    ``multibody_p05_m`` / ``multibody_p95_m``; bump ``continuum_peak_m``, ``continuum_rms_m``,
    ``multibody_peak_m`` (one member's window).  Errors are fractions (no suffix)."""
    out = []
    for r in rows8:
        u = "m" if r["quantity"] == "midspan_transverse_m" else "n"
        out.append(_renamed(r, {"continuum_at": "continuum_peak_frequency_hz", "continuum_peak": f"continuum_peak_{u}",
                                "multibody_at": "multibody_peak_frequency_hz", "multibody_peak": f"multibody_peak_{u}",
                                "at_error": "peak_frequency_error",
                                "continuum_at_fundamental": f"continuum_at_fundamental_{u}",
                                "multibody_at_fundamental": f"multibody_at_fundamental_{u}"}))
    for r in rows9:
        out.append(_renamed(r, {"continuum_at": "continuum_peak_speed_mph", "continuum_peak": "continuum_peak_m",
                                "multibody_at": "multibody_peak_speed_mph", "multibody_peak": "multibody_peak_m",
                                "at_error": "peak_speed_error",
                                "continuum_at_multibody_speed": "continuum_at_multibody_speed_m",
                                "multibody_p05": "multibody_p05_m", "multibody_p95": "multibody_p95_m",
                                "same_speed_distance": "same_speed_distance_m"}))
    for r in rows_b:
        out.append({"case": "bump", "span": r["span"], "quantity": "midspan_transverse_m",
                    "continuum_peak_m": r["continuum_peak_m"], "continuum_rms_m": r["continuum_rms_m"],
                    "multibody_peak_m": r.get("multibody_window_peak_m", float("nan")),
                    "peak_error": r.get("peak_error", float("nan")), "rms_error": r.get("rms_error", float("nan"))})
    return out


def _unit_tables(df8, df9) -> dict:
    """The Fig 8 / Fig 9 peak tables with one unit per column (m and N rows split)."""
    out = {}
    for q, unit in (("midspan_transverse_m", "m"), ("dynamic_tension_n", "n")):
        d = df8[df8["quantity"] == q]
        if not len(d):
            continue
        t = {"span": d["span"].to_numpy(),
             "continuum_peak_hz": d["continuum_at"].to_numpy(), f"continuum_peak_{unit}": d["continuum_peak"].to_numpy(),
             "multibody_peak_hz": d["multibody_at"].to_numpy(), f"multibody_peak_{unit}": d["multibody_peak"].to_numpy(),
             "peak_frequency_error": d["at_error"].to_numpy(), "peak_error": d["peak_error"].to_numpy(),
             "fundamental_hz": d["fundamental_hz"].to_numpy(),
             f"continuum_at_fundamental_{unit}": d["continuum_at_fundamental"].to_numpy(),
             f"multibody_at_fundamental_{unit}": d["multibody_at_fundamental"].to_numpy(),
             "at_fundamental_error": d["at_fundamental_error"].to_numpy()}
        import pandas as pd
        out["fig8_midspan_peaks" if unit == "m" else "fig8_tension_peaks"] = pd.DataFrame(t)
    if len(df9):
        out["fig9_peaks"] = df9.drop(columns=[c for c in ("case", "quantity", "at_unit") if c in df9]).rename(columns={
            "continuum_at": "continuum_peak_speed_mph", "continuum_peak": "continuum_peak_m",
            "multibody_at": "multibody_peak_speed_mph", "multibody_peak": "multibody_peak_m",
            "at_error": "peak_speed_error", "continuum_at_multibody_speed": "continuum_at_multibody_speed_m",
            "multibody_p05": "multibody_p05_m", "multibody_p95": "multibody_p95_m",
            "same_speed_distance": "same_speed_distance_m"})
        out["fig9_peaks"] = engagement_after(out["fig9_peaks"], "same_speed_distance_m")
    return out


def engagement_after(df, anchor):
    """``df`` with the ``engagement_*`` columns moved right after ``anchor`` (the ±2 % verdict's
    last column), so the two verdicts sit side by side; at the end when ``anchor`` is absent."""
    eng = [c for c in df.columns if str(c).startswith("engagement_")]
    rest = [c for c in df.columns if c not in eng]
    k = rest.index(anchor) + 1 if anchor in rest else len(rest)
    return df[rest[:k] + eng + rest[k:]]


def _ripple(hist, cont, mb_bump) -> dict:
    """Fig 11's 25 Hz ripple on span 3: pitch-passing amplitude and band energy of both models."""
    out = {"pitch_passing_hz": None, "continuum_amplitude_m": None, "continuum_band_fraction": None,
           "multibody_amplitude_m": None, "multibody_band_fraction": None, "band_hz": None}
    if cont is None:
        return out
    fpp = hist.speed_m_s / params.load_circuit().track.pitch_length_m
    lo, hi = fpp - RIPPLE_HALF_BAND_HZ, fpp + RIPPLE_HALF_BAND_HZ
    out.update(pitch_passing_hz=float(fpp), band_hz=[float(lo), float(hi)])
    v3 = cont.midspan_transverse_m[2]
    out["continuum_amplitude_m"] = first_harmonic_amplitude(cont.time_s, v3, fpp)
    out["continuum_band_fraction"] = metrics.band_energy_fraction(cont.time_s, v3, hi, lo)
    out["continuum_span1_amplitude_m"] = first_harmonic_amplitude(cont.time_s, cont.midspan_transverse_m[0], fpp)
    if mb_bump is not None and "error" not in mb_bump:
        tm, vm = np.asarray(mb_bump["time_s"]), np.asarray(mb_bump["midspan_transverse_m"][2])
        out["multibody_amplitude_m"] = first_harmonic_amplitude(tm, vm, fpp)
        out["multibody_band_fraction"] = metrics.band_energy_fraction(tm, vm, hi, lo, segment_s=4.0)
    return out


def _ripple_text(r) -> str:
    if r.get("continuum_amplitude_m") is None:
        return ""
    t = (f"Fig 11 ripple: the paper's span-3 trace carries a ~25 Hz ripple (pitch passing, here "
         f"{r['pitch_passing_hz']:.1f} Hz). In the continuum it is practically absent: span-3 amplitude at the pitch "
         f"passing {1000 * r['continuum_amplitude_m']:.2f} mm ({100 * r['continuum_band_fraction']:.2g} % of the "
         f"span-3 variance within ±{RIPPLE_HALF_BAND_HZ:g} Hz; span 1, next to the front roadwheel, "
         f"{1000 * r['continuum_span1_amplitude_m']:.2f} mm), because the continuum's polygonal input acts only at the "
         "front roadwheel, idler, sprocket and rear roadwheel (eq 23), none of which bounds span 3 (between the support "
         "rollers), and a 25 Hz excitation far above span 3's 3.7 Hz fundamental is transmitted weakly")
    if r.get("multibody_amplitude_m") is not None:
        t += (f"; the multibody running track, whose pitches also ride over the rollers, shows "
              f"{1000 * r['multibody_amplitude_m']:.2f} mm ({100 * r['multibody_band_fraction']:.2g} % of its variance "
              "in the band)")
    else:
        t += "; the multibody running track (where the pitches also ride over the rollers) is not in this run"
    return t + "."


def _fig10_caption(hist) -> str:
    if hist is None:
        return "Paper's Fig 10: roadarm angle histories (not available in this run)."
    course = params.load_bump_course()
    dur = float(hist.time_s[-1])
    n_obst = int(hist.speed_m_s * dur // course.obstacle_spacing_m)
    low = metrics.band_energy_fraction(hist.time_s, hist.alpha_front_rad, BUMP_ENERGY_SPLIT_HZ)
    return (f"Paper's Fig 10: (a) front and rear roadarm angles over {dur:.0f} s of the bump course (about {n_obst} "
            f"obstacles, {course.obstacle_spacing_m:g} m apart) from trackvib's pitch-plane vehicle; these histories "
            "drive both track models. (b) their power spectral density. Look at the rear wheel repeating the front "
            "wheel's excursions a wheelbase later, and at the spectrum: "
            f"{100 * low:.0f} % of the front roadarm's variance lies below {BUMP_ENERGY_SPLIT_HZ:g} Hz (hull bounce, "
            "pitch and the obstacle passing rate); the rest is wheel hop and the pitch-passing content.")


def report_extras(df8, df9, hist, cont_b, mb_bump, mb8, running, run_missing, zeta, circuit,
                  fig9_engagement="") -> dict:
    """What the report page needs beyond the numbers: unit-clean tables, Fig 10, the Fig 11 ripple,
    the opening sentences (``fig9_engagement``, :func:`engagement_sentence`, after the Fig 9 one),
    the settings each model uses and the figure captions."""
    tables = _unit_tables(df8, df9)
    figures = {}
    if hist is not None:
        from multibody.vehicle import plot_roadarm_histories
        figures["fig10_roadarm"] = plot_roadarm_histories(hist)
    ripple = _ripple(hist, cont_b, mb_bump)
    d = df8[df8["quantity"] == "midspan_transverse_m"].set_index("span")
    d9 = df9.set_index("span")
    s3 = d.loc[3]
    parts = []
    if mb8 is not None and np.isfinite(s3["multibody_peak"]):
        parts.append(f"Fig 8: the continuum puts every span resonance within "
                     f"{100 * np.nanmax(np.abs(d['at_error'])):.1f} % of the multibody's frequency, but the peak "
                     f"amplitudes differ by {100 * np.nanmin(d['peak_error']):+.0f} % to "
                     f"{100 * np.nanmax(d['peak_error']):+.0f} % (span 3, the paper's resonance: "
                     f"{100 * s3['peak_error']:+.0f} %), and the dynamic tension, which the multibody drives towards "
                     "its longitudinal mode, is badly underestimated except in span 3.")
    else:
        parts.append(f"Fig 8: continuum span-3 peak {100 * s3['continuum_peak']:.1f} cm at "
                     f"{s3['continuum_at']:.2f} Hz; the multibody FRF is not available.")
    p9 = (f"Fig 9: the continuum's largest polygonal resonance is span {int(d9['continuum_peak'].idxmax())} "
          f"({100 * d9['continuum_peak'].max():.1f} cm) and span 3 hardly responds")
    ok = [r for r in running if "error" not in r]
    p9 += (", beside the multibody running track in the table." if ok else
           f"; the multibody running track is not in this run ({run_missing}).")
    parts.append(p9)
    if fig9_engagement:
        parts.append(fig9_engagement)
    if cont_b is not None:
        pb = (f"Bump course: continuum span-3 peak {100 * float(np.abs(cont_b.midspan_transverse_m[2]).max()):.1f} cm "
              f"(paper ≈ {100 * params.load_bump_course().span3_peak_m:.1f} cm)")
        pb += (", against the multibody running track below." if mb_bump is not None else
               "; no multibody running track in this run.")
        parts.append(pb)
    try:
        from multibody.chain import load_bushing_defaults
        kt_txt = f"{float(load_bushing_defaults()['bending_stiffness_nm_per_rad']):g} N m/rad from data/bushing.toml"
    except Exception:  # noqa: BLE001 - settings text only
        kt_txt = "the data/bushing.toml default"
    pitches = mb8["pitches"] if mb8 is not None else "the default number of"
    settings = [
        f"continuum: the paper's quasi-static model, nominal geometry of data/, P0 = {circuit.static_tension_n:g} N, "
        f"{CONTINUUM_MODES} modes (static correction), {100 * zeta:g} % viscous modal damping",
        f"multibody Fig 8: the linearised exudyn circuit, {pitches} pitches of "
        f"{circuit.track.pitch_length_m:g} m, bushing bending stiffness k_t = {kt_txt}, not the Table 1 identified "
        f"value; {100 * zeta:g} % modal damping on all its modes, realised static geometry",
        "multibody Fig 9 / Fig 11: the running track (pitch-wheel engagement, same k_t and pitch), steady "
        "first-harmonic amplitude after the settling time of data/running.toml; bump course driven by the "
        "roadarm angles of trackvib's pitch-plane vehicle (multibody.vehicle), not the paper's TACOM histories",
        f"continuum beside the running track (Fig 9 errors, same-speed and sweep columns, bump-course window): "
        f"sprocket {RUNNING_SPROCKET} (rotation held, as the running track's prescribed sprocket speed) and, at equal "
        f"speed and on the bump course, the running track's zeta(omega) mode by mode, on the bump course also its "
        f"rolling roadwheels' k_u, k_v (comparisons.realised.roadwheel_kinematics); the paper's free-sprocket "
        f"{100 * zeta:g} % continuum keeps its own columns (continuum_peak, paper_*)",
        "e = continuum / multibody − 1 (fractions in the tables)",
    ]
    captions = {
        "fig8": "Paper's Fig 8: mid-span transverse amplitude (left, cm) and dynamic tension (right, kN) per span for "
                "the 3.05 cm longitudinal harmonic motion of the front roadwheel. Look at the peak positions (span "
                "resonances, the same in both models) and heights (where the models differ); the dashed massless "
                "track shows where inertia starts to matter.",
        "fig9": "Paper's Fig 9: steady mid-span amplitude vs vehicle speed under polygonal action; the band is the "
                "continuum with the pitch ±2 %, dots the multibody running track when it ran. Look at which span "
                "resonates at which speed: span 5 largest, span 3 nearly still.",
        "bump": "Paper's Fig 11: mid-span transverse displacement of each span over the bump course. Look at the "
                "bursts after each obstacle and their decay, and at the fast pitch-passing ripple (≈ 25 Hz) on the "
                "spans that end at the sprocket, idler or a driven roadwheel (1, 5, less 2 and 4) but not on span 3; "
                "the multibody (red, when it ran) beside the continuum.",
        "bump_psd": "Spectrum of the span-3 displacement over the bump course. Look for the span-3 fundamental "
                    "(≈ 3.7 Hz, where most energy lies) and for a pitch-passing line near 25 Hz: absent in the "
                    "continuum (its polygonal input does not reach span 3).",
        "bump_zoom": "Paper's Fig 11(b): span 3 in a 4 s window around its largest continuum excursion. Look at the "
                     "dominant period (the 3.7 Hz fundamental) and at the absence of a 25 Hz ripple in the continuum.",
        "fig10_roadarm": _fig10_caption(hist),
    }
    return {"tables": tables, "figures": figures, "ripple": metrics.json_clean(ripple),
            "ripple_text": _ripple_text(ripple), "summary": " ".join(parts), "settings": settings,
            "captions": captions}


#: output sampling of the report's bump-course ensemble members (the running model's own rate)
BUMP_MEMBER_SERIES_HZ = 400.0


class SimpleHistories:
    """Roadarm histories subsampled by ``every`` (the running track's prescribed input: Hermite
    with the exact rates, so 250 Hz of a 1 kHz history suffices)."""

    def __init__(self, hist, every=1):
        self.speed_m_s = float(hist.speed_m_s)
        for name in ("time_s", "alpha_front_rad", "alpha_rear_rad", "alpha_front_rate_rad_s", "alpha_rear_rate_rad_s"):
            setattr(self, name, np.asarray(getattr(hist, name))[::every])


def _thread_policy(ctx) -> dict:
    from continuum.shared.sweep import thread_policy
    return thread_policy(getattr(ctx, "sweeper", None))


def fig9_conditions_text() -> str:
    """Conditions of the multibody Fig 9 numbers: one run per speed, dt, settling discarded, window, band."""
    return (f"one run per speed (flat ground is not chaotic: 3 phases agree to ~1 %), dt = {_running_time_step()} s, "
            f"{params_running_settle():g} s settling discarded, steady window >= {_running_window():g} s "
            f"(whole pitch periods), band = +-{100 * FIG9_RELATIVE_BAND:g} % of the largest span amplitude")


def _running_window() -> float:
    from multibody import running as rn
    return float(rn.load_running_parameters().window_min_s)


def _running_time_step_s(speed_mph) -> float:
    """The running track's production integration step at ``speed_mph``, s (NaN without a speed)."""
    from multibody import running as rn
    if speed_mph is None:
        return float("nan")
    return float(rn.production_time_step_s(rn.load_running_parameters(), float(speed_mph) * params.MPH))


def _running_time_step(speed_mph=None) -> str:
    """The running track's integration step as text, s: at ``speed_mph`` (the production step of
    :func:`multibody.running.production_time_step_s`) or, without a speed, its speed rule."""
    from multibody import running as rn
    p = rn.load_running_parameters()
    if speed_mph is not None:
        return f"{_running_time_step_s(speed_mph):g}"
    v_max = p.max_advance_per_step_m / p.time_step_s / params.MPH
    return (f"{p.time_step_s:g} (up to {v_max:.2f} mph; halved above, <= "
            f"{1e3 * p.max_advance_per_step_m:g} mm of track advance per step)")


def params_running_settle() -> float:
    """Steady-running lead-in of the bump run: the running model's settle time (data/running.toml)."""
    from multibody import running as rn
    return float(rn.load_running_parameters().settle_time_s)


_clean = metrics.json_clean


def _longitudinal_note(mb) -> str:
    lon = [f for f, k in zip(mb["modes_hz"], mb["kinds"]) if k == "longitudinal"]
    if lon:
        return (f"the multibody has a longitudinal mode at {lon[0]:.1f} Hz, which the quasi-static continuum "
                "lacks, and its tension rises towards it")
    return "no longitudinal multibody mode below 20 Hz"


def _findings(df8, df9, dfb, bw_df, bw_head, bw_info, mb8, running, mb_bump, hist, notes, ctx):
    parts = []
    d = df8[df8["quantity"] == "midspan_transverse_m"].set_index("span")
    t = df8[df8["quantity"] == "dynamic_tension_n"].set_index("span")
    if mb8 is not None:
        parts.append(
            f"Fig 8 ({100 * cases.fig8().amplitude_m:.3g} cm longitudinal at the front roadwheel, linear models, "
            f"{100 * MODAL_DAMPING:g} % modal damping each on its own modes): mid-span peak frequency errors per span {SPANS[0]}-{SPANS[-1]} "
            + ", ".join(f"{100 * d.loc[s, 'at_error']:+.1f} %" for s in SPANS)
            + "; peak amplitude errors " + ", ".join(f"{100 * d.loc[s, 'peak_error']:+.0f} %" for s in SPANS)
            + f" (span 3: continuum {100 * d.loc[3, 'continuum_peak']:.1f} cm at {d.loc[3, 'continuum_at']:.2f} Hz, "
              f"multibody {100 * d.loc[3, 'multibody_peak']:.1f} cm at {d.loc[3, 'multibody_at']:.2f} Hz); "
              "peak dynamic tension errors " + ", ".join(f"{100 * t.loc[s, 'peak_error']:+.0f} %" for s in SPANS)
            + " (multibody tension peaks at " + ", ".join(f"{t.loc[s, 'multibody_at']:.1f}" for s in SPANS) + " Hz: "
            + _longitudinal_note(mb8)
            + "; the quasi-static continuum has one uniform dynamic tension); at the fundamental "
              f"{d.loc[3, 'fundamental_hz']:.2f} Hz the dynamic tension errors are "
            + ", ".join(f"{100 * t.loc[s, 'at_fundamental_error']:+.0f} %" for s in SPANS) + ".")
    else:
        parts.append(f"Fig 8: continuum only (span 3 peak {100 * d.loc[3, 'continuum_peak']:.1f} cm at "
                     f"{d.loc[3, 'continuum_at']:.2f} Hz); multibody FRF not available.")
    summ = bw_info["lowest_by_comparison_hz"]
    txt = (f"Massless-track baseline ({100 * MASSLESS_TOLERANCE:g} % complex departure): {bw_head:.2f} Hz "
           f"({'track inertia alone, multibody quasi-static vs multibody' if bw_info['reference'] == 'multibody' else 'vs the continuum, multibody missing'}) "
           f"against the paper's < {PAPER_MASSLESS_BANDWIDTH_HZ:g} Hz; continuum massless vs continuum "
           f"{summ['continuum massless vs continuum']:.2f} Hz")
    if "continuum massless vs multibody" in summ:
        cm = bw_df[bw_df["comparison"] == "continuum massless vs multibody"]
        txt += (f"; the continuum's massless track against the multibody departs from {summ['continuum massless vs multibody']:.2f} Hz "
                f"because the two models' static responses already differ by up to "
                f"{100 * max(cm['midspan_transverse_static_error'].max(), cm['dynamic_tension_static_error'].max()):.0f} % at 0 Hz")
    parts.append(txt + ".")
    d9 = df9.set_index("span")
    peak_span = int(d9["continuum_peak"].idxmax())
    low_span = int(d9["continuum_peak"].idxmin())
    f9 = params.load_fig9()
    p9 = (f"Fig 9 (polygonal action {FIG9_SPEED_MIN_MPH:g}-{f9.speed_max_mph:g} mph): continuum resonant amplitudes "
          + ", ".join(f"span {s} {100 * d9.loc[s, 'continuum_peak']:.1f} cm at {d9.loc[s, 'continuum_at']:.2f} mph" for s in SPANS)
          + f" (largest span {peak_span}, smallest span {low_span}; paper: "
          f"{100 * f9.resonant_amplitude_min_m:.1f}-{100 * f9.resonant_amplitude_max_m:.1f} cm, span 5 largest, span 3 small)")
    ok = [r for r in running if "error" not in r]
    if ok:
        p9 += ("; multibody running track at each span's resonance speed, against the continuum with the running "
               "track's driven sprocket (resonant peak at 5 %: driven "
               + ", ".join(f"{100 * d9.loc[s, 'driven_continuum_peak']:.1f}" for s in SPANS)
               + " cm against the paper's free sprocket above; same-speed column also with the running track's "
               "zeta(omega) mode by mode): "
               + ", ".join(f"span {s} {100 * d9.loc[s, 'multibody_peak']:.1f} cm at {d9.loc[s, 'multibody_at']:.2f} mph "
                           f"(e {100 * d9.loc[s, 'peak_error']:+.0f} %, same-speed e {100 * d9.loc[s, 'same_speed_error']:+.0f} %: "
                           f"continuum {100 * d9.loc[s, 'continuum_at_multibody_speed']:.2f} cm vs band "
                           f"[{100 * d9.loc[s, 'multibody_p05']:.2f}, {100 * d9.loc[s, 'multibody_p95']:.2f}] cm, "
                           f"{d9.loc[s, 'same_speed_verdict']}"
                           + ("" if d9.loc[s, 'same_speed_verdict'] == "inside band"
                              else f" by {100 * d9.loc[s, 'same_speed_distance']:.2f} cm")
                           + _span_engagement_text(d9.loc[s]) + ")"
                           for s in SPANS if np.isfinite(d9.loc[s, 'multibody_peak'])))
        if np.isfinite(d9.loc[3, "multibody_peak"]) and d9.loc[3, "multibody_peak"] > 5 * d9.loc[3, "continuum_at_multibody_speed"]:
            p9 += (f". Span 3 (between the two support rollers) responds in the multibody "
                   f"({100 * d9.loc[3, 'multibody_peak']:.1f} cm) but hardly in the continuum, whose kinematic polygonal "
                   f"input acts only at the front roadwheel, idler, sprocket and rear roadwheel (eq 23): in the "
                   f"multibody the pitches also ride over the rollers as a polygon")
    else:
        p9 += "; multibody running track not available in this run"
    parts.append(p9 + ".")
    if len(dfb):
        db = dfb.set_index("span")
        pb = (f"Bump course ({db.loc[3, 'duration_s']:.0f} s at {hist.speed_m_s / params.MPH:.1f} mph, vehicle roadarm "
              f"histories): continuum span 3 peak {100 * db.loc[3, 'continuum_peak_m']:.1f} cm, RMS "
              f"{100 * db.loc[3, 'continuum_rms_m']:.1f} cm (paper: peak ≈ "
              f"{100 * params.load_bump_course().span3_peak_m:.1f} cm)")
        pb += (f"; smallest clearance to the hull {100 * db['continuum_min_clearance_m'].min():.1f} cm "
               f"(span {int(db['continuum_min_clearance_m'].idxmin())}, of a static "
               f"{100 * params.load_bump_course().hull_clearance_m:.0f} cm)")
        if mb_bump is not None and "multibody_peak_median_m" in db:
            dt_run = _running_time_step(params.load_bump_course().speed_mph)
            pb += (f"; over {db.loc[3, 'window_s']:.0f} s of the course (after {params_running_settle():g} s of steady "
                   f"running, discarded; dt {dt_run} s) the multibody running track is chaotic, so it is an "
                   f"ensemble of {int(db.loc[3, 'ensemble_members'])} members (comparisons.studies.running.PERTURBATION); "
                   f"the continuum beside it: "
                   + f"{db.loc[3, 'window_continuum']}"
                   + " (the paper's free-sprocket 5 % continuum: peaks "
                   + ", ".join(f"{100 * db.loc[s_, 'paper_window_peak_m']:.1f}" for s_ in SPANS) + " cm): "
                   + "; ".join(f"span {s_} peak continuum {100 * db.loc[s_, 'continuum_window_peak_m']:.1f} cm vs multibody "
                               f"median {100 * db.loc[s_, 'multibody_peak_median_m']:.1f} cm "
                               f"[5-95 % {100 * db.loc[s_, 'multibody_peak_p05_m']:.1f}, "
                               f"{100 * db.loc[s_, 'multibody_peak_p95_m']:.1f}]: {db.loc[s_, 'peak_verdict']}"
                               + ("" if db.loc[s_, 'peak_verdict'] == "inside band"
                                  else f" by {100 * db.loc[s_, 'peak_distance_m']:.1f} cm")
                               + f", RMS {100 * db.loc[s_, 'continuum_window_rms_m']:.2f} vs "
                               f"{100 * db.loc[s_, 'multibody_rms_median_m']:.2f} cm "
                               f"[{100 * db.loc[s_, 'multibody_rms_p05_m']:.2f}, {100 * db.loc[s_, 'multibody_rms_p95_m']:.2f}]: "
                               f"{db.loc[s_, 'rms_verdict']}" for s_ in SPANS)
                   + f"; smallest clearance (member {int(mb_bump.get('member', 0))}) "
                   f"{100 * db['multibody_min_clearance_m'].min():.1f} cm (span "
                   f"{int(db['multibody_min_clearance_m'].idxmin())}"
                   f"{'; negative: that span would strike the hull, which neither model contains' if db['multibody_min_clearance_m'].min() < 0 else ''})")
            if "multibody_tension_min_n" in db:
                p0 = params.load_circuit().static_tension_n
                pb += (f"; the multibody station tensions range over {db['multibody_tension_min_n'].min() / 1000:.1f}-"
                       f"{db['multibody_tension_max_n'].max() / 1000:.0f} kN ({db['multibody_tension_min_n'].min() / p0:.2f}-"
                       f"{db['multibody_tension_max_n'].max() / p0:.1f} P0): roadwheel jounce and rebound change the "
                       f"loop length by centimetres, so spans slacken and snap taut -- a nonlinearity the linear "
                       f"continuum (P0 + dynamic tension, continuum peak dynamic tension "
                       f"{db['continuum_tension_peak_n'].max() / 1000:.0f} kN) does not have")
        else:
            pb += "; multibody running track over the bump course not available in this run"
        parts.append(pb + ".")
    if notes:
        parts.append("Not available / notes: " + " ".join(notes))
    return " ".join(parts)


# ============================================================================= figures
def _plt():
    from comparisons.output import pyplot
    plt = pyplot()
    return plt


def _figure_fig8(f, cont, ml, mb):
    plt = _plt()
    fig, axes = plt.subplots(5, 2, figsize=(10, 11), sharex=True)
    for i, s in enumerate(SPANS):
        ax, axt = axes[i]
        ax.plot(f, 100 * np.abs(cont.midspan_transverse_m[:, i]), "C0", lw=1.2, label=f"continuum ({CONTINUUM_MODES} modes)")
        axt.plot(f, np.abs(cont.dynamic_tension_n[:, i]) / 1e3, "C0", lw=1.2)
        if mb is not None:
            ax.plot(f, 100 * np.abs(mb["midspan_transverse_m"][:, i]), "C3", lw=1.0, label="multibody (linearised)")
            axt.plot(f, np.abs(mb["dynamic_tension_n"][:, i]) / 1e3, "C3", lw=1.0)
        ax.plot(f, 100 * np.abs(ml.midspan_transverse_m[:, i]), "k--", lw=0.8, label="massless track")
        axt.plot(f, np.abs(ml.dynamic_tension_n[:, i]) / 1e3, "k--", lw=0.8)
        ax.set_ylabel(f"span {s}\nmid-span (cm)")
        axt.set_ylabel("dyn. tension (kN)")
        ax.set_yscale("log")
        axt.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        axt.grid(True, which="both", alpha=0.3)
    _natural_frequency_lines(axes, f, mb)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("frequency (Hz); dotted: multibody natural frequencies")
    axes[-1, 1].set_xlabel("frequency (Hz)")
    fig.suptitle(f"Fig 8: {100 * cases.fig8().amplitude_m:.3g} cm longitudinal harmonic input at the front roadwheel, "
                 f"{100 * MODAL_DAMPING:g} % modal damping")
    fig.tight_layout()
    return fig


def _natural_frequency_lines(axes, f, mb, merge_hz=0.35):
    """Dotted vertical lines at the multibody's natural frequencies in the band; labels (Hz) on the
    top row, one per cluster of modes closer than ``merge_hz``."""
    if mb is None or "modes_hz" not in mb:
        return
    fmax = float(np.max(f))
    freqs = sorted(float(x) for x in mb["modes_hz"] if x <= fmax)
    for fn in freqs:
        for ax in axes.ravel():
            ax.axvline(fn, color="0.55", lw=0.6, ls=":")
    clusters = []
    for fn in freqs:
        if clusters and fn - clusters[-1][-1] < merge_hz:
            clusters[-1].append(fn)
        else:
            clusters.append([fn])
    for c in clusters:
        label = f"{c[0]:.2f}" if len(c) == 1 else f"{c[0]:.2f}-{c[-1]:.2f} ({len(c)})"
        for ax in axes[0]:
            ax.text(float(np.mean(c)), 1.0, label, rotation=90, va="bottom", ha="center", fontsize=6, color="0.35",
                    transform=ax.get_xaxis_transform())


def _figure_fig9(v_mph, pr, running):
    plt = _plt()
    fig, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    ok = [r for r in running if "error" not in r]
    for i, s in enumerate(SPANS):
        ax = axes[i]
        ax.fill_between(v_mph, 100 * pr.band_min_m[:, i], 100 * pr.band_max_m[:, i], color="C0", alpha=0.2,
                        label=f"continuum, pitch ±{100 * pr.pitch_band_fraction:g} %")
        ax.plot(v_mph, 100 * np.abs(pr.midspan_transverse_m[:, i]), "C0", lw=1.2, label="continuum")
        if ok:
            ax.plot([r["speed_mph"] for r in ok], [100 * r["amplitude_m"][i] for r in ok], "C3o", ms=5,
                    label="multibody running track")
        ax.set_ylabel(f"span {s}\namplitude (cm)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("vehicle speed (mph)")
    fig.suptitle(f"Fig 9: polygonal action, steady mid-span amplitude, {100 * MODAL_DAMPING:g} % damping")
    fig.tight_layout()
    return fig


def _figure_bump(hist, cont, mb_bump):
    plt = _plt()
    fig, axes = plt.subplots(5, 1, figsize=(10, 11), sharex=True)
    for i, s in enumerate(SPANS):
        ax = axes[i]
        if mb_bump is not None:   # drawn first: the continuum stays visible on top
            ax.plot(mb_bump["time_s"], 100 * np.asarray(mb_bump["midspan_transverse_m"][i]), "C3", lw=0.4,
                    alpha=0.7, label="multibody running track")
        ax.plot(cont.time_s, 100 * cont.midspan_transverse_m[i], "C0", lw=0.5, label=f"continuum ({CONTINUUM_MODES} modes)")
        ax.set_ylabel(f"span {s}\nmid-span (cm)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"Fig 11: bump course at {hist.speed_m_s / params.MPH:.1f} mph, mid-span transverse displacement")
    fig.tight_layout()
    return fig


#: Half width of the bump zoom window around the continuum's span-3 peak, s (cf. Fig 11b).
BUMP_ZOOM_HALF_S = 2.0


def _figure_bump_zoom(hist, cont, mb_bump):
    """Span 3 in a window around the continuum's largest span-3 excursion, both models."""
    plt = _plt()
    v3 = cont.midspan_transverse_m[2]
    k = int(np.argmax(np.abs(v3)))
    t0, t1 = cont.time_s[k] - BUMP_ZOOM_HALF_S, cont.time_s[k] + BUMP_ZOOM_HALF_S
    fig, ax = plt.subplots(figsize=(9, 3.8))
    if mb_bump is not None:
        tm = np.asarray(mb_bump["time_s"])
        m = (tm >= t0) & (tm <= t1)
        ax.plot(tm[m], 100 * np.asarray(mb_bump["midspan_transverse_m"][2])[m], "C3", lw=0.8, label="multibody running track")
    m = (cont.time_s >= t0) & (cont.time_s <= t1)
    ax.plot(cont.time_s[m], 100 * v3[m], "C0", lw=1.0, label=f"continuum ({CONTINUUM_MODES} modes)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("span 3 mid-span (cm)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Fig 11b analog: span 3 around its largest continuum excursion (t = {cont.time_s[k]:.2f} s)")
    fig.tight_layout()
    return fig


def _figure_bump_psd(hist, cont, mb_bump):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    fc, pc = psd(cont.time_s, cont.midspan_transverse_m[2])
    ax.semilogy(fc, pc, "C0", lw=1, label="continuum, whole course")
    if mb_bump is not None:
        fm, pm = psd(mb_bump["time_s"], np.asarray(mb_bump["midspan_transverse_m"][2]), segment_s=4.0)
        ax.semilogy(fm, pm, "C3", lw=1, label="multibody running track, window")
    ax.set_xlim(0, 40)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of span-3 mid-span displacement (m²/Hz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Fig 11 analog: span 3 spectrum (fundamental ≈ 3.7 Hz, pitch passing ≈ 25 Hz)")
    fig.tight_layout()
    return fig
