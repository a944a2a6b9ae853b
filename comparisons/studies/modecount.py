"""Study "Mode count": continuum error vs retained modes, and when two modes suffice (paper sec 4.4).

The paper concludes that "two modes suffice" for the bump-course response.  Here the question is
asked for every forced case, with the criterion stated up front:

    **N modes suffice** for an (input, speed, span) when the peak *and* the RMS of the mid-span
    transverse displacement of the N-mode continuum are both within 10 % of the reference.

References (the ``reference`` column says which one a row uses):

* ``multibody``: the exudyn reference -- the linearised circuit FRF (harmonic inputs, 5 % modal
  damping on its own modes) from :mod:`comparisons.studies.forced`; the running track at its
  simulated speeds (polygonal; steady sinusoid, so the RMS ratio equals the amplitude ratio) and
  on the bump-course window, when the forced study ran them (full report only).
* ``converged continuum``: the continuum without modal truncation -- the direct frequency-domain
  BVP solve (:func:`continuum.direct.direct_frequency_response`, hysteretic loss factor 2 zeta,
  compared with the N-mode model under the same hysteretic damping) for the harmonic and
  polygonal inputs; for the bump course the modal model with every mode below
  ``continuum.forcing.MODE_SEARCH_FMAX_HZ`` (76 modes).  It isolates the truncation error; the
  multibody rows add the modelling error (``all_modes_*`` columns: the error of the converged /
  all-below-20-Hz continuum against the same reference).  Beside the running track (polygonal and
  bump ``multibody`` rows) the N-mode continuum has the running track's driven sprocket
  (:data:`comparisons.studies.forced.RUNNING_SPROCKET`, rotation held) and, on the bump course, its
  rolling roadwheels' k_u, k_v (:func:`comparisons.studies.forced.running_like_bump_model`, 5 %
  damping as the rest of the table); the ``converged continuum``
  rows and the Fig 8 circuit rows keep the paper's free sprocket.  In the "which modes" map the
  corrected continuum's ``boundary`` takes the running track's conditions beside it
  (:func:`comparisons.studies.error_budget.running_realised`), the paper's continuum stays free.

**Engagement range** (results ``modecount.bump_engagement``, :func:`bump_engagement_two_modes`):
the running track's answer depends on its engagement model more than on its chaos (the
contact-sensitivity section), so the two-mode continuum beside the running track (its conditions
and zeta(omega), as the forced study's ``bump_engagement``) is also judged against the reference's
engagement-model range over the contact-sensitivity window: its peak per span inside or outside
[lowest p05, highest p95] of the engagement builds' ensembles.  The paper-reproduction claim "bump
course: two modes suffice (span 3)" reads it when the two-mode continuum misses the production
ensemble.

Inputs: harmonic front-roadwheel longitudinal (Fig 8) and transverse, 0-14 Hz (peak and RMS over
the frequency grid of the amplitude curve); polygonal action in speed bands (peak and RMS over the
speed grid of the band); bump course with the vehicle's roadarm histories (peak and RMS over
time), at the course speed (and half of it in the full report).  Retained modes: 1, 2, 3, 4, 6, 8
and all below 20 Hz (12), every continuum model with the static (residual-flexibility) correction.
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared import metrics, params
from continuum.shared.errors import TrackvibError
from continuum.shared.layout import LAYOUT

KEY = "modecount"
TITLE = "Mode count: continuum error vs retained modes; when do two modes suffice"

CRITERION = 0.10
MODE_COUNTS = (1, 2, 3, 4, 6, 8)
ALL_BELOW_HZ = 20.0
POLYGONAL_BANDS_MPH = ((0.5, 2.0), (2.0, 4.0), (4.0, 7.0))
POLYGONAL_POINTS = {True: 141, False: 561}
#: Bump-course speeds as fractions of the course speed.
BUMP_SPEED_FACTORS = {True: (1.0,), False: (0.5, 1.0)}
#: Span numbers 1 .. n of the loop layout (data/layout.toml).
SPANS = LAYOUT.spans


def mode_counts(circuit) -> tuple:
    """(1, 2, 3, 4, 6, 8, n20) with n20 the number of continuum modes below 20 Hz."""
    from continuum.modes import circuit_modes
    n20 = circuit_modes(circuit, ALL_BELOW_HZ, certify=False).n_modes
    return tuple(sorted(set(m for m in MODE_COUNTS if m <= n20) | {n20})), n20


def peak_rms(amplitude, axis=0):
    """Peak and RMS of |amplitude| along ``axis``."""
    a = np.abs(np.asarray(amplitude))
    return a.max(axis=axis), metrics.rms(a, axis=axis)


def _errors(n_peak, n_rms, ref_peak, ref_rms):
    """Relative errors (model - reference) / reference of the peak and the RMS."""
    return metrics.relative_error(n_peak, ref_peak), metrics.relative_error(n_rms, ref_rms)


# ----------------------------------------------------------------------------- harmonic
def harmonic_rows(circuit, zeta, f, direction, counts, n20, mb):
    """Rows for one harmonic front-roadwheel input; ``mb`` the multibody FRF dict or None."""
    from continuum import direct, forcing

    b = forcing.harmonic_input_index("front-roadwheel", direction)
    direct_h = direct.direct_frequency_response(circuit, f, 2 * zeta)[:, :5, b]
    ref_c = peak_rms(direct_h)
    ref_m = peak_rms(mb["midspan_transverse_m"]) if mb is not None else None
    name = f"harmonic front-roadwheel {direction}"
    rows = []
    for n in counts:
        model = forcing.model_for(circuit, n, zeta)
        h_hyst = model.frequency_response(f, "hysteretic")[:, :5, b]
        h_visc = model.frequency_response(f, "viscous")[:, :5, b]
        pc, rc = peak_rms(h_hyst)
        pv, rv = peak_rms(h_visc)
        for i, s in enumerate(SPANS):
            pe, re = _errors(pc[i], rc[i], ref_c[0][i], ref_c[1][i])
            rows.append({"input": name, "speed_mph": None, "span": s, "modes": n, "reference": "converged continuum",
                         "peak_error": pe, "rms_error": re})
            if ref_m is not None:
                pe, re = _errors(pv[i], rv[i], ref_m[0][i], ref_m[1][i])
                rows.append({"input": name, "speed_mph": None, "span": s, "modes": n, "reference": "multibody",
                             "peak_error": pe, "rms_error": re})
    return rows


# ----------------------------------------------------------------------------- polygonal
def polygonal_rows(circuit, zeta, quick, counts, running):
    """Rows for polygonal action: speed bands against the direct solve, simulated speeds against
    the running multibody track (``running``: polygonal results of the forced study)."""
    from continuum import direct, forcing

    sites = forcing.polygonal_sites_from_geometry()
    q = forcing.polygonal_phasors(sites)
    lo, hi = POLYGONAL_BANDS_MPH[0][0], POLYGONAL_BANDS_MPH[-1][1]
    v_mph = np.linspace(lo, hi, POLYGONAL_POINTS[bool(quick)])
    f = v_mph * params.MPH / sites.pitch_length_m
    ref = direct.direct_frequency_response(circuit, f, 2 * zeta)[:, :5, :] @ q
    rows = []
    mb = [r for r in running if "error" not in r]
    from comparisons.studies.forced import RUNNING_SPROCKET
    for n in counts:
        model = forcing.model_for(circuit, n, zeta)
        a_h = model.harmonic_amplitudes(f, q, "hysteretic")[:, :5]
        model_run = forcing.model_for(circuit, n, zeta, sprocket=RUNNING_SPROCKET) if mb else None
        for band in POLYGONAL_BANDS_MPH:
            m = (v_mph >= band[0] - 1e-9) & (v_mph <= band[1] + 1e-9)
            pr_n, rr_n = peak_rms(a_h[m])
            pr_r, rr_r = peak_rms(ref[m])
            for i, s in enumerate(SPANS):
                pe, re = _errors(pr_n[i], rr_n[i], pr_r[i], rr_r[i])
                rows.append({"input": "polygonal", "speed_mph": f"{band[0]:g}-{band[1]:g}", "span": s, "modes": n,
                             "reference": "converged continuum", "peak_error": pe, "rms_error": re})
        for r in mb:
            v = r["speed_mph"] * params.MPH
            a_v = np.abs(model_run.harmonic_amplitudes(v / sites.pitch_length_m, q, "viscous")[0, :5])
            for i, s in enumerate(SPANS):
                e = float(a_v[i] / r["amplitude_m"][i] - 1.0) if r["amplitude_m"][i] > 0 else float("nan")
                rows.append({"input": "polygonal", "speed_mph": round(float(r["speed_mph"]), 3), "span": s, "modes": n,
                             "reference": "multibody", "peak_error": e, "rms_error": e})
    return rows


# ----------------------------------------------------------------------------- bump
def bump_rows(circuit, zeta, hist, counts, mb_bump):
    """Rows for the bump course at the histories' speed; ``mb_bump`` the running-track window or None."""
    from comparisons.studies.forced import continuum_bump, running_like_bump_model
    from continuum import forcing

    from continuum.modes import circuit_modes

    speed_mph = round(float(hist.speed_m_s / params.MPH), 3)
    basis_all = circuit_modes(circuit, forcing.MODE_SEARCH_FMAX_HZ, certify=False).n_modes
    conv = continuum_bump(circuit, hist, basis_all, zeta).midspan_transverse_m      # (5, T)
    ref_c = peak_rms(conv, axis=1)
    window = None
    if mb_bump is not None:
        window = hist.time_s <= float(mb_bump["time_s"][-1]) + 1e-9
        ref_m = peak_rms(np.asarray(mb_bump["midspan_transverse_m"]), axis=1)
    rows = []
    for n in counts:
        v = continuum_bump(circuit, hist, n, zeta).midspan_transverse_m
        pn, rn = peak_rms(v, axis=1)
        for i, s in enumerate(SPANS):
            pe, re = _errors(pn[i], rn[i], ref_c[0][i], ref_c[1][i])
            rows.append({"input": "bump roadarm", "speed_mph": speed_mph, "span": s, "modes": n,
                         "reference": "converged continuum", "peak_error": pe, "rms_error": re})
        if window is not None:      # beside the running track: its driven sprocket and rolling roadwheels
            v_run = continuum_bump(circuit, hist, model=running_like_bump_model(circuit, zeta, modes=n))
            pw, rw = peak_rms(v_run.midspan_transverse_m[:, window], axis=1)
            for i, s in enumerate(SPANS):
                pe, re = _errors(pw[i], rw[i], ref_m[0][i], ref_m[1][i])
                rows.append({"input": "bump roadarm", "speed_mph": speed_mph, "span": s, "modes": n,
                             "reference": "multibody", "peak_error": pe, "rms_error": re})
    return rows, basis_all


# ----------------------------------------------------------------------------- the study
def _speed_key(v) -> str:
    """Group key of a speed cell (None/nan for the harmonic inputs, a band label, or mph)."""
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "none"
    return str(v)


#: Retained modes of the paper's "two modes suffice" claim.
TWO_MODES = 2


def bump_engagement_two_modes(circuit, zeta, hist, engagement, mb_damping=None, modes=TWO_MODES) -> dict:
    """The ``modes``-mode continuum beside the running track against the reference's engagement range.

    Parameters
    ----------
    circuit : CircuitParameters
    zeta : float
        Modal damping ratio where the running track's zeta(omega) is not given.
    hist : RoadarmHistories-like
        The bump course from its start (at least the range's window long).
    engagement : dict or None
        The forced study's ``bump_engagement`` (``spans`` -> {``low_m``, ``high_m``}, ``window_s``,
        ``not_measured``); None when the forced study is absent.
    mb_damping : dict, optional
        The running track's damping check (zeta(omega) per mode, as the forced study's continuum).
    modes : int
        Retained modes (>= 1).

    Returns
    -------
    dict
        ``modes``, ``window_s``, ``spans``: {"1".."5": {``continuum_peak_m``, ``low_m``, ``high_m``,
        ``verdict``}} (m), ``not_measured`` (None or why).
    """
    from comparisons.studies.forced import continuum_bump, range_verdicts, running_like_bump_model
    out = {"modes": int(modes), "window_s": None, "spans": {}, "not_measured": None}
    if engagement is None or engagement.get("not_measured") or not engagement.get("spans"):
        out["not_measured"] = ("the forced study did not run" if engagement is None
                               else engagement.get("not_measured") or "no engagement range")
        return out
    window = float(engagement["window_s"])
    if float(hist.time_s[-1]) < window - 1e-9:
        out["not_measured"] = f"the course here ({float(hist.time_s[-1]):g} s) is shorter than the range's window"
        return out
    v = continuum_bump(circuit, hist, model=running_like_bump_model(circuit, zeta, mb_damping, modes=modes))
    ranges = {k: (e["low_m"], e["high_m"]) for k, e in engagement["spans"].items()}
    out.update(spans=range_verdicts(ranges, hist, v, window), window_s=window)
    return out


def bump_engagement_text(eng) -> str:
    """The findings sentence on :func:`bump_engagement_two_modes` ('' when not measured)."""
    if eng is None or eng.get("not_measured"):
        return ""
    parts = [f"span {s} {100 * d['continuum_peak_m']:.1f} cm {d['verdict'].split(' ')[0]} "
             f"[{100 * d['low_m']:.1f}, {100 * d['high_m']:.1f}]" for s, d in eng["spans"].items()]
    return (f" Bump course, {eng['modes']} modes beside the running track against the reference's engagement-model "
            f"range (first {eng['window_s']:g} s of the course, every engagement build's ensemble, the forced "
            "study's bump_engagement): " + "; ".join(parts) + " cm.")


def two_mode_table(df, n20):
    """"When do two modes suffice": one row per (input, speed, span, reference) at N = 2, with the
    all-modes error against the same reference beside it."""
    key = ["input", "speed_mph", "span", "reference"]
    d = df.copy()
    d["speed_key"] = d["speed_mph"].map(_speed_key)
    two = d[d["modes"] == 2]
    full = d[d["modes"] == n20].set_index(["input", "speed_key", "span", "reference"])
    rows = []
    for _, r in two.iterrows():
        ref = full.loc[(r["input"], r["speed_key"], r["span"], r["reference"])]
        rows.append({"input": r["input"], "speed_mph": r["speed_mph"], "span": int(r["span"]),
                     "reference": r["reference"], "peak_error": float(r["peak_error"]),
                     "rms_error": float(r["rms_error"]),
                     "suffices": bool(abs(r["peak_error"]) <= CRITERION and abs(r["rms_error"]) <= CRITERION),
                     f"all_{n20}_modes_peak_error": float(ref["peak_error"]),
                     f"all_{n20}_modes_rms_error": float(ref["rms_error"])})
    import pandas as pd
    return pd.DataFrame(rows, columns=key + ["peak_error", "rms_error", "suffices", f"all_{n20}_modes_peak_error",
                                             f"all_{n20}_modes_rms_error"])


def minimum_modes(df, counts):
    """Fewest retained modes meeting the criterion per (input, speed, span, reference) (None: not met
    by any count)."""
    rows = []
    d = df.copy()
    d["speed_key"] = d["speed_mph"].map(_speed_key)
    for (inp, sk, span, ref), g in d.groupby(["input", "speed_key", "span", "reference"], sort=False):
        g = g.sort_values("modes")
        ok = g[(g["peak_error"].abs() <= CRITERION) & (g["rms_error"].abs() <= CRITERION)]["modes"].tolist()
        # the smallest N from which every larger count also meets it
        need = None
        for n in sorted(g["modes"]):
            if all(m in ok for m in g["modes"] if m >= n):
                need = int(n)
                break
        rows.append({"input": inp, "speed_mph": g["speed_mph"].iloc[0], "span": int(span), "reference": ref,
                     "modes_needed": need})
    import pandas as pd
    return pd.DataFrame(rows)


def run(ctx):
    import pandas as pd

    from comparisons.report import StudyResult
    from comparisons.studies import forced

    circuit = params.load_circuit()
    zeta = circuit.modal_damping_ratio
    counts, n20 = mode_counts(circuit)
    notes = []
    f = forced.fig8_frequencies(ctx.quick)
    specs = [forced.multibody_frf_case_spec(f, direction=d, damping=zeta) for d in ("longitudinal", "transverse")]
    mbs = forced.multibody_frfs(specs, ctx.sweeper)
    rows = []
    for d, mb in zip(("longitudinal", "transverse"), mbs):
        if "error" in mb:
            notes.append(f"harmonic {d}: {mb['error']} (converged-continuum reference only)")
            mb = None
        rows += harmonic_rows(circuit, zeta, f, d, counts, n20, mb)
    running = forced.cached_running_polygonal()
    if not running:
        notes.append("polygonal: multibody running track not run in this report (full report only), "
                     "converged-continuum reference only")
    rows += polygonal_rows(circuit, zeta, ctx.quick, counts, running)
    n_all = None
    try:
        course = params.load_bump_course()
        mb_bump = forced.cached_running_bump()
        if mb_bump is not None and "error" in mb_bump:
            mb_bump = None
        if mb_bump is None:
            notes.append("bump: multibody running track over the bump course not run in this report, "
                         "converged-continuum reference only")
        for k in BUMP_SPEED_FACTORS[bool(ctx.quick)]:
            hist = forced.bump_histories(forced.BUMP_DURATION_S[bool(ctx.quick)],
                                         None if k == 1.0 else k * course.speed_mph)
            r, n_all = bump_rows(circuit, zeta, hist, counts, mb_bump if k == 1.0 else None)
            rows += r
    except TrackvibError as exc:
        notes.append(f"bump: {exc}")
    df = pd.DataFrame(rows)
    two = two_mode_table(df, n20)
    need = minimum_modes(df, counts)
    findings = _findings(df, two, need, counts, n20, n_all, notes)
    which, change = _which_modes(ctx, circuit, zeta, f, mbs[0], running, notes)
    if which is not None:
        findings += " " + _which_findings(which, change)
    eng2 = _bump_engagement(ctx, circuit, zeta)
    findings += bump_engagement_text(eng2)
    results = {"two_modes_suffice": _records(two[["input", "speed_mph", "span", "reference", "peak_error",
                                                  "rms_error", "suffices"]]),
               "modecount": {"criterion": f"peak and RMS of the mid-span transverse displacement within "
                                          f"{100 * CRITERION:.0f} % of the reference",
                             "mode_counts": list(counts), "modes_below_20_hz": n20,
                             "bump_converged_modes": n_all, "notes": notes, "bump_engagement": eng2,
                             "modes_needed": _records(need),
                             "which_modes": None if which is None else _records(which),
                             "which_modes_change": None if which is None else _records(change)}}
    summary, settings, captions = _page_text(two, counts, n20, zeta)
    tables = {"two_modes_suffice": _speed_columns(two), "modes_needed": _speed_columns(need),
              "error_vs_modes": _speed_columns(df)}
    if which is not None:
        tables.update(which_modes=_speed_columns(which), which_modes_change=_speed_columns(change))
    return StudyResult(KEY, TITLE, summary=summary, findings=findings, tables=tables,
                       figures={"error_vs_modes": _figure(df, counts)}, results=results, settings=settings,
                       captions=captions, linked=("error_vs_modes", "which_modes"))


def _bump_engagement(ctx, circuit, zeta):
    """:func:`bump_engagement_two_modes` from the forced study's results (None-safe)."""
    from comparisons.studies import forced
    res = getattr(ctx, "results", {}).get("forced")
    eng = None if res is None or getattr(res, "missing", None) else (res.results.get("forced") or {}).get("bump_engagement")
    if eng is None or eng.get("not_measured"):
        return bump_engagement_two_modes(circuit, zeta, None, eng)
    try:
        hist = forced.truncated_histories(forced.bump_histories(None), float(eng["window_s"]))
        return bump_engagement_two_modes(circuit, zeta, hist, eng, forced._DAMPING_CACHE.get("d"))
    except TrackvibError as exc:
        return {"modes": TWO_MODES, "window_s": None, "spans": {}, "not_measured": str(exc)}


def _speed_columns(df):
    """For the CSV: the speed cell (a number, a band label "0.5-2" or empty) as two numeric
    columns ``speed_low_mph`` / ``speed_high_mph`` (equal for a single speed)."""
    if "speed_mph" not in df:
        return df

    def bounds(v):
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return math.nan, math.nan
        if isinstance(v, str) and "-" in v.strip("-"):
            a, b = v.split("-", 1)
            return float(a), float(b)
        return float(v), float(v)

    out = df.copy()
    lo_hi = [bounds(v) for v in out["speed_mph"]]
    i = list(out.columns).index("speed_mph")
    out = out.drop(columns=["speed_mph"])
    out.insert(i, "speed_high_mph", [b for _, b in lo_hi])
    out.insert(i, "speed_low_mph", [a for a, _ in lo_hi])
    return out


def _page_text(two, counts, n20, zeta):
    """Opening sentences, settings and caption of the section."""
    def share(ref):
        d = two[two["reference"] == ref]
        return int(d["suffices"].astype(bool).sum()), len(d)
    a, n = share("converged continuum")
    b, m = share("multibody")
    s3 = two[(two["span"] == 3) & (two["reference"] == "converged continuum")]
    summary = (f"Two retained modes reproduce the converged continuum (peak and RMS within {100 * CRITERION:.0f} %) in "
               f"{a} of {n} cases, mostly span 3 at its own resonance"
               + (f" ({int(s3['suffices'].astype(bool).sum())} of {len(s3)} span-3 cases)" if len(s3) else "")
               + "; the other spans need more modes. "
               + (f"Against the multibody, two modes suffice in {b} of {m} cases: the modelling error, not the "
                  "truncation, decides there." if m else "No multibody reference rows in this run.")
               + " The paper's 'two modes suffice' is a span-3 statement.")
    settings = [f"continuum: the paper's model with 1-{max(counts)} retained modes ({n20} below 20 Hz), "
                f"{100 * zeta:g} % modal damping; reference 'converged continuum' = all modes kept",
                "reference 'multibody': the Fig 8 linearised circuit (and the running track in the full report), with "
                "the forced study's k_t, pitch and damping; beside the running track the continuum's sprocket is "
                "driven (rotation held) and, on the bump course, its roadwheels roll, as the running track's"]
    captions = {"error_vs_modes": "Peak error of the mid-span displacement against the number of retained modes, per "
                                  "span and input. Look at how fast each curve reaches the ±10 % band: span 3 at "
                                  "once, the short spans only with many modes; against the multibody some never do."}
    return summary, settings, captions


def _which_modes(ctx, circuit, zeta, f, mb, running, notes):
    """The issue-16 map from the forced study's cached multibody results (never runs the multibody)."""
    import pandas as pd
    from comparisons.studies import error_budget, forced
    try:
        realised = error_budget.realised()
    except TrackvibError as exc:
        notes.append(f"which modes: realised circuit unavailable ({exc})")
        return None, None
    mb8 = None if "error" in mb else mb["midspan_transverse_m"] * params.load_fig8().amplitude_m
    mb_bump = forced.cached_running_bump()
    ensemble = None if mb_bump is None else mb_bump.get("ensemble")
    mb_damping = forced._DAMPING_CACHE.get("d") if running else None
    hist, window = None, None
    try:
        hist = forced.bump_histories(forced.BUMP_DURATION_S[bool(ctx.quick)])
        window = None if mb_bump is None else float(mb_bump["time_s"][-1])
    except TrackvibError as exc:
        notes.append(f"which modes, bump: {exc}")
    run_real = None
    if running or ensemble is not None:
        try:
            run_real = error_budget.running_realised()
        except TrackvibError as exc:
            notes.append(f"which modes: the running track's realised circuit unavailable ({exc}), circuit's used")
    df = pd.DataFrame(which_modes_rows(circuit, zeta, ctx.quick, realised, f, mb8, running, hist, ensemble,
                                       mb_damping, window, run_real))
    return df, which_modes_change(df)


def _records(df):
    out = []
    for rec in df.to_dict("records"):
        clean = {}
        for k, v in rec.items():
            if isinstance(v, (np.floating, float)):
                v = float(v) if np.isfinite(v) else None
            elif isinstance(v, np.integer):
                v = int(v)
            elif isinstance(v, np.bool_):
                v = bool(v)
            clean[k] = v
        out.append(clean)
    return out


def _findings(df, two, need, counts, n20, n_all, notes):
    parts = [f"Criterion (stated before the numbers): N modes suffice when the peak and the RMS of the mid-span "
             f"transverse displacement are both within {100 * CRITERION:.0f} % of the reference. Modes retained: "
             f"{', '.join(str(c) for c in counts)} ({n20} = all below {ALL_BELOW_HZ:g} Hz)."]
    for ref in ("converged continuum", "multibody"):
        t = two[two["reference"] == ref]
        if not len(t):
            continue
        by_input = []
        for inp, g in t.groupby("input", sort=False):
            fails = g[~g["suffices"]]
            desc = f"{inp}: {int(g['suffices'].sum())}/{len(g)}"
            if len(fails):
                worst = fails.iloc[int(np.argmax(np.maximum(fails["peak_error"].abs(), fails["rms_error"].abs())))]
                desc += (f" (worst span {worst['span']}" + (f" at {worst['speed_mph']} mph" if worst["speed_mph"] is not None else "")
                         + f": peak {100 * worst['peak_error']:+.0f} %, RMS {100 * worst['rms_error']:+.0f} %)")
            by_input.append(desc)
        parts.append(f"Two modes suffice against the {ref} in " + "; ".join(by_input) + " cases.")
    t = two[two["reference"] == "multibody"]
    if len(t):
        col = f"all_{n20}_modes_peak_error"
        bad = t[(t[col].abs() > CRITERION)]
        if len(bad):
            parts.append(f"Against the multibody, {len(bad)} of {len(t)} cases fail even with all {n20} modes "
                         f"(modelling error, not truncation): more modes cannot make two modes suffice there.")
    c = df[(df["reference"] == "converged continuum") & (df["modes"] == n20)]
    if len(c):
        worst = {inp: 100 * float(np.nanmax(np.maximum(g["peak_error"].abs(), g["rms_error"].abs())))
                 for inp, g in c.groupby("input", sort=False)}
        parts.append(f"With all {n20} modes below {ALL_BELOW_HZ:g} Hz the largest |error| against the converged "
                     "continuum is " + ", ".join(f"{v:.2g} % ({k})" for k, v in worst.items())
                     + (f"; the bump reference keeps {n_all} modes and its pitch passing (~25 Hz at the course speed) "
                        f"drives modes above {ALL_BELOW_HZ:g} Hz" if n_all else "") + ".")
    s3 = two[(two["span"] == 3)]
    if len(s3):
        parts.append("Span 3 (the paper's 'two modes suffice' case): "
                     + "; ".join(f"{r['input']}" + (f" {r['speed_mph']} mph" if r["speed_mph"] is not None and
                                                  str(r["speed_mph"]) != "nan" else "")
                                 + f" vs {r['reference']} {'yes' if r['suffices'] else 'no'} "
                                   f"({100 * r['peak_error']:+.1f} % / {100 * r['rms_error']:+.1f} %)"
                                 for _, r in s3.iterrows()) + ".")
    nc = need[need["reference"] == "converged continuum"]
    if len(nc):
        worst = nc["modes_needed"].fillna(10 ** 6).max()
        parts.append("Modes needed against the converged continuum range from "
                     f"{int(nc['modes_needed'].min())} to "
                     + (f"{int(worst)}" if worst < 10 ** 6 else f"more than {n20}") + " (table modes_needed).")
    if notes:
        parts.append("Not available / notes: " + "; ".join(notes) + ".")
    return " ".join(parts)


def _figure(df, counts):
    from comparisons.output import pyplot
    plt = pyplot()

    inputs = list(dict.fromkeys(df["input"]))
    fig, axes = plt.subplots(1, len(inputs), figsize=(4.0 * len(inputs), 4.2), sharey=True, squeeze=False)
    for ax, inp in zip(axes[0], inputs):
        d = df[df["input"] == inp]
        for ref, ls in (("converged continuum", "-"), ("multibody", "--")):
            dr = d[d["reference"] == ref]
            if not len(dr):
                continue
            for i, s in enumerate(SPANS):
                g = dr[dr["span"] == s].groupby("modes")
                err = g.apply(lambda x: np.nanmax(np.maximum(x["peak_error"].abs(), x["rms_error"].abs())))
                ax.semilogy(err.index, np.maximum(err.to_numpy(float), 1e-5), ls, color=f"C{i}", marker="o", ms=3,
                            label=f"span {s}, vs {ref}" if inp == inputs[0] else None)
        ax.axhline(CRITERION, color="k", lw=0.8)
        ax.set_title(inp, fontsize=9)
        ax.set_xlabel("retained modes")
        ax.set_xticks(list(counts))
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("worst |peak or RMS error| over speeds")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Continuum error vs retained modes (solid: vs converged continuum; dashed: vs multibody)")
    fig.tight_layout()
    return fig


# ============================================================================= two modes, again (issue 16)
#: The corrected continuum of the "which modes" map: every correction of the error budget.
def corrected_set():
    from comparisons.studies.error_budget import CUMULATIVE_ORDER
    return frozenset(CUMULATIVE_ORDER)


def subset_model(model, sel):
    """The forced model keeping only the modes ``sel`` (indices of its basis), the others dropped.

    A dropped mode keeps its quasi-static part (the static lifting is exact quasi-statically, and
    the mode-acceleration term ``R`` takes over the dropped modes' ``-G q'' / w^2``); a coupled
    model keeps the ``sel`` block of its coupling matrices (a Galerkin truncation).
    """
    import dataclasses
    from continuum.modalcoupling import CoupledForcedModel, ModalCoupling
    sel = np.asarray(sorted(int(j) for j in sel), dtype=int)
    if isinstance(model, CoupledForcedModel):
        c = model.coupling
        ix = np.ix_(sel, sel)
        return CoupledForcedModel(subset_model(model.base, sel),
                                  ModalCoupling(c.gyroscopic[ix], c.stiffness[ix], c.input_stiffness[sel],
                                                c.input_velocity[sel]))
    drop = np.setdiff1d(np.arange(model.mode_count), sel)
    acc = model.acceleration_output
    if acc is not None and len(drop):
        w2 = model.frequencies_rad_s[drop] ** 2
        acc = acc - model.modal_output[:, drop] @ (model.inertia_participation[drop] / w2[:, None])
    z = model.damping_ratio if np.ndim(model.damping_ratio) == 0 else np.asarray(model.damping_ratio)[sel]
    share = None if getattr(model, "span_energy_share", None) is None else model.span_energy_share[sel]
    return dataclasses.replace(model, frequencies_rad_s=model.frequencies_rad_s[sel], damping_ratio=z,
                               span_energy_share=share,
                               inertia_participation=model.inertia_participation[sel],
                               stiffness_participation=model.stiffness_participation[sel],
                               modal_output=model.modal_output[:, sel], acceleration_output=acc)


def modes_needed(evaluate, candidates, criterion=CRITERION) -> list:
    """Which modes each span needs: per span the smallest set of ``candidates`` (basis indices) whose
    response meets the criterion against the response with all candidates.

    ``evaluate(sel) -> (peak (n_spans,), rms (n_spans,))``.  Modes are ranked per span by the error
    of dropping each one alone from the full set (most important first); the answer is the
    shortest prefix of that ranking that meets the criterion (all candidates at worst).

    Returns
    -------
    list (n_spans) of (sorted tuple of mode indices, peak error, rms error of that set)
    """
    cand = list(candidates)
    full_p, full_r = evaluate(cand)
    drop_err = []
    for j in cand:
        p, r = evaluate([k for k in cand if k != j])
        drop_err.append(np.maximum(np.abs(p / full_p - 1), np.abs(r / full_r - 1)))
    drop_err = np.array(drop_err)                     # (n_cand, n_spans)
    out = []
    for i in range(len(full_p)):
        order = [cand[k] for k in np.argsort(-drop_err[:, i], kind="stable")]
        for n in range(1, len(order) + 1):
            sel = order[:n]
            p, r = evaluate(sel)
            ep, er = float(p[i] / full_p[i] - 1), float(r[i] / full_r[i] - 1)
            if (abs(ep) <= criterion and abs(er) <= criterion) or n == len(order):
                out.append((tuple(sorted(sel)), ep, er))
                break
    return out


class _Variant:
    """The paper's or the corrected continuum with every basis mode below ``ALL_BELOW_HZ``."""

    def __init__(self, circuit, cs, realised, zeta, speed_m_s, mb_damping):
        from comparisons.studies import forced
        from continuum import forcing
        from continuum.corrections import corrected_model, corrected_parameters
        from continuum.modal import circuit_basis, with_mode_damping
        self.cs, self.realised = cs, realised
        stretching = "dynamic" if "dynamic-stretching" in cs else "quasi-static"
        p = corrected_parameters(circuit, cs, realised=realised) if cs else circuit
        n20 = int(np.sum(circuit_basis(p, 24, stretching).frequencies_rad_s / (2 * np.pi) < ALL_BELOW_HZ))
        if cs:
            self.cm = corrected_model(circuit, cs, n20, zeta, speed_m_s, realised=realised)
            model = self.cm.model
        else:
            self.cm = None
            model = forcing.model_for(circuit, n20, zeta)
        if mb_damping is not None:
            model = with_mode_damping(model, forced.matched_damping_for(model, mb_damping))
        self.model = model
        f = model.frequencies_rad_s / (2 * np.pi)
        self.candidates = [int(j) for j in np.flatnonzero(f < ALL_BELOW_HZ)]
        self.frequencies_hz = f

    def wrap(self, sel):
        """A prebuilt model for :func:`continuum.forcing.roadarm_time_response`."""
        sub = subset_model(self.model, sel)
        if self.cm is None:
            return sub
        import dataclasses
        return dataclasses.replace(self.cm, model=sub, parts=None, dynamic_modes=None)

    def phasors(self, sites):
        from continuum import forcing
        return forcing.polygonal_phasors(sites) if self.cm is None else self.cm.polygonal_phasors(sites)

    def describe(self, sel) -> str:
        return ", ".join(f"{j + 1} ({self.frequencies_hz[j]:.2f} Hz)" for j in sel)


def which_modes_rows(circuit, zeta, quick, realised, f, mb8, running, hist, ensemble, mb_damping, window_s,
                     running_realised=None):
    """The "which modes are needed" map (issue 16) for the paper's and the corrected continuum.

    Per input (harmonic front-roadwheel longitudinal 0-14 Hz; polygonal action at the running-track
    speeds; the bump course), speed and span: the modes needed against the same continuum with
    every mode below 20 Hz (:func:`modes_needed`), and that all-modes continuum against the
    multibody (linearised circuit FRF, running track, bump ensemble median and band).
    ``realised``: the multibody circuit's realised circuit (harmonic rows); ``running_realised``: the
    running track's (polygonal and bump rows; default ``realised``).
    """
    from comparisons.studies.running import verdict
    from continuum import forcing
    sites = forcing.polygonal_sites_from_geometry()
    run_real = realised if running_realised is None else running_realised
    rows = []
    variants = {"paper": frozenset(), "corrected": corrected_set()}
    for name, cs in variants.items():
        # harmonic (5 % modal damping on every mode, as the Fig 8 comparison)
        var = _Variant(circuit, cs, realised, zeta, 0.0, None)
        b = forcing.harmonic_input_index("front-roadwheel", "longitudinal")
        amp = params.load_fig8().amplitude_m

        def ev_h(sel, var=var):
            h = np.abs(subset_model(var.model, sel).frequency_response(f)[:, :len(SPANS), b]) * amp
            return h.max(axis=0), metrics.rms(h, axis=0)
        need = modes_needed(ev_h, var.candidates)
        ref = None if mb8 is None else (np.abs(mb8).max(axis=0), metrics.rms(np.abs(mb8), axis=0))
        full = ev_h(var.candidates)
        for i, s in enumerate(SPANS):
            row = {"input": "harmonic front-roadwheel longitudinal", "speed_mph": None, "span": s, "continuum": name}
            row.update(_need_cols(var, need[i]))
            if ref is not None:
                row.update(all_modes_peak_error=float(full[0][i] / ref[0][i] - 1),
                           all_modes_rms_error=float(full[1][i] / ref[1][i] - 1), reference="multibody circuit FRF")
            rows.append(row)
        # polygonal action at the running-track speeds (the multibody's zeta(omega) per mode)
        for r in sorted((r for r in running if "error" not in r), key=lambda r: r["speed_mph"]):
            v = r["speed_mph"] * params.MPH
            var = _Variant(circuit, cs, run_real, zeta, v, mb_damping)
            model_v = var.model      # at this track speed, with the multibody's zeta(omega)
            q = var.phasors(sites)

            def ev_p(sel, model_v=model_v, v=v, q=q):
                a = np.abs(subset_model(model_v, sel).harmonic_amplitudes(v / sites.pitch_length_m, q)[0][:len(SPANS)])
                return a, a / np.sqrt(2)
            need = modes_needed(ev_p, var.candidates)
            full = ev_p(var.candidates)[0]
            for i, s in enumerate(SPANS):
                row = {"input": "polygonal", "speed_mph": round(float(r["speed_mph"]), 3), "span": s, "continuum": name}
                row.update(_need_cols(var, need[i]))
                am = float(r["amplitude_m"][i])
                row.update(all_modes_peak_error=float(full[i] / am - 1) if am > 0 else float("nan"),
                           all_modes_rms_error=float(full[i] / am - 1) if am > 0 else float("nan"),
                           reference="running track")
                rows.append(row)
        # bump course
        if hist is not None:
            var = _Variant(circuit, cs, run_real, zeta, hist.speed_m_s, mb_damping)
            w = hist.time_s <= (hist.time_s[-1] if window_s is None else window_s) + 1e-9

            def ev_b(sel, var=var):
                r = forcing.roadarm_time_response(
                    circuit, hist.time_s, hist.alpha_front_rad, hist.alpha_rear_rad, speed_m_s=hist.speed_m_s,
                    alpha_front_accel_rad_s2=hist.alpha_front_accel_rad_s2,
                    alpha_rear_accel_rad_s2=hist.alpha_rear_accel_rad_s2, model=var.wrap(sel),
                    realised=run_real if var.cs else None)
                x = r.midspan_transverse_m[:, w]
                return np.abs(x).max(axis=1), metrics.rms(x, axis=1)
            need = modes_needed(ev_b, var.candidates)
            full = ev_b(var.candidates)
            for i, s in enumerate(SPANS):
                row = {"input": "bump roadarm", "speed_mph": round(float(hist.speed_m_s / params.MPH), 3), "span": s,
                       "continuum": name}
                row.update(_need_cols(var, need[i]))
                if ensemble is not None:
                    e = ensemble[str(s)]
                    vp, vr = verdict(float(full[0][i]), e["peak_m"]), verdict(float(full[1][i]), e["rms_m"])
                    row.update(all_modes_peak_error=vp["error_vs_median"], all_modes_rms_error=vr["error_vs_median"],
                               reference="ensemble median", all_modes_peak_verdict=vp["verdict"],
                               all_modes_rms_verdict=vr["verdict"])
                rows.append(row)
    return rows


def _need_cols(var, need) -> dict:
    sel, ep, er = need
    return {"modes_needed": len(sel), "modes": var.describe(sel), "mode_indices": " ".join(str(j + 1) for j in sel),
            "two_suffice": len(sel) <= 2, "subset_peak_error": ep, "subset_rms_error": er,
            "candidate_modes": len(var.candidates)}


def which_modes_change(df):
    """Per (input, speed, span): the paper's and the corrected continuum's needed modes, and whether they differ."""
    import pandas as pd
    rows = []
    d = df.copy()
    d["speed_key"] = d["speed_mph"].map(_speed_key)
    for (inp, sk, span), g in d.groupby(["input", "speed_key", "span"], sort=False):
        p = g[g["continuum"] == "paper"]
        c = g[g["continuum"] == "corrected"]
        if not len(p) or not len(c):
            continue
        rows.append({"input": inp, "speed_mph": g["speed_mph"].iloc[0], "span": int(span),
                     "paper_modes": p["modes"].iloc[0], "corrected_modes": c["modes"].iloc[0],
                     "paper_count": int(p["modes_needed"].iloc[0]), "corrected_count": int(c["modes_needed"].iloc[0]),
                     "count_changes": bool(p["modes_needed"].iloc[0] != c["modes_needed"].iloc[0]),
                     "set_changes": bool(p["mode_indices"].iloc[0] != c["mode_indices"].iloc[0])})
    return pd.DataFrame(rows)


def _which_findings(df, ch) -> str:
    if not len(df):
        return ""
    parts = [f"Two modes, again (issue 16): which modes each case needs (peak and RMS within {100 * CRITERION:.0f} % of the "
             f"same continuum with every mode below {ALL_BELOW_HZ:g} Hz; modes ranked by the error of dropping each), "
             "for the paper's and the corrected continuum (all corrections of the error budget)."]
    for name in ("paper", "corrected"):
        d = df[df["continuum"] == name]
        parts.append(f"{name}: two modes suffice in {int(d['two_suffice'].sum())}/{len(d)} cases, needed "
                     f"{int(d['modes_needed'].min())}-{int(d['modes_needed'].max())} modes.")
    if len(ch):
        parts.append(f"The needed set changes between the two in {int(ch['set_changes'].sum())}/{len(ch)} cases, the "
                     f"count in {int(ch['count_changes'].sum())} (table which_modes_change).")
    d = df[(df["continuum"] == "corrected") & df.get("all_modes_peak_error", df["span"] * np.nan).notna()]
    if len(d):
        ok = d[(d["all_modes_peak_error"].abs() <= CRITERION) & (d["all_modes_rms_error"].abs() <= CRITERION)]
        parts.append(f"Against the multibody the corrected continuum with all its modes meets the criterion in "
                     f"{len(ok)}/{len(d)} cases: elsewhere no mode count suffices (modelling error).")
    return " ".join(parts)
