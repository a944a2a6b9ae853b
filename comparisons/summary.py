"""The summary that opens the report: when can the continuum replace the multibody model?

Built from the studies that ran (``ctx.results``), never from copied numbers:

* :func:`validity_table` -- one row per use of the model (test-span / circuit frequencies, Fig 8
  harmonic, Fig 9 polygonal, bump course): the accuracy the paper's continuum achieves against the
  multibody reference (errors as fractions, e = continuum / multibody - 1), the corrected
  continuum (from an ``error_budget`` study when one ran, else "not yet computed"), and the
  conditions (lambda/L_pitch, band, modes retained, speed).
* :func:`headline_table` -- 5-8 headline numbers, each with its uncertainty (a confidence
  interval, the sensitivity range of the tornado study, or the spread between the models).
* :func:`scorecard_counts` -- the two verdicts of the paper-reproduction study, counted; a Fig 9
  disagreement inside the running track's engagement band ("disagrees (within the reference's
  engagement uncertainty)") is listed apart, not as a contradiction.

The Fig 9 validity row and headline also say what the running-track reference's own
engagement-model spread is (forced study, ``forced.fig9_engagement``), or that it was not measured.

Wavelength: the paper's lambda is the distance between nodes (sec 3.2), so mode n of a span of
N pitches has lambda/L_pitch = N/n.
"""
from __future__ import annotations

import math

import numpy as np

NOT_YET = "not yet computed"
#: Said once under the validity table when no error-budget study ran.
NOT_YET_NOTE = ("Corrected continuum: not yet computed — the error-budget study (the continuum with the "
                "corrections of its error budget) is not in this report.")


def _res(ctx, key):
    r = ctx.results.get(key)
    return None if r is None or getattr(r, "missing", None) else r.results


def _pct(x, digits=1) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{100 * x:+.{digits}f} %"


def _finite(values):
    out = [float(v) for v in values if v is not None and np.isfinite(v)]
    return out


def _corrected(ctx, row_key) -> str:
    """The corrected continuum's accuracy for a validity row, from the error-budget study if present."""
    eb = _res(ctx, "error_budget")
    if eb is None:
        return NOT_YET
    budget = eb.get("error_budget", eb)
    for key in ("validity", "corrected_accuracy", "corrected"):
        val = budget.get(key) if isinstance(budget, dict) else None
        if isinstance(val, dict) and row_key in val:
            v = val[row_key]
            return v if isinstance(v, str) else ", ".join(f"{k} {x}" for k, x in v.items()) if isinstance(v, dict) \
                else str(v)
    return "see the error-budget section"


def _kt_default() -> str:
    try:
        from multibody.chain import load_bushing_defaults
        return f"{float(load_bushing_defaults()['bending_stiffness_nm_per_rad']):g} N m/rad"
    except Exception:  # noqa: BLE001 - text only
        return "default"


def validity_table(ctx):
    """DataFrame of the validity rows (see the module docstring)."""
    import pandas as pd
    from comparisons import cases
    from continuum.shared import params

    rows = []

    def add(key, use, accuracy, worst, conditions):
        rows.append({"use": use, "paper_continuum_accuracy": accuracy, "worst_abs_error": worst,
                     "corrected_continuum": _corrected(ctx, key), "conditions": conditions, "key": key})

    # -- test span
    t1 = _res(ctx, "table1") or {}
    meta = params.load_test_span_meta()
    npitch = int(meta["pitches"])
    tr = [r for r in t1.get("table1", []) if r.get("kind") == "transverse"]
    if tr:
        e_mb = [r["continuum_hz"] / r["multibody_hz"] - 1 for r in tr if r.get("multibody_hz")]
        e_ms = [r["continuum_hz"] / r["measured_hz"] - 1 for r in tr]
        modes = [int(r["mode"]) for r in tr]
        add("test_span", "test-span frequencies (Table 1, f1-f4)",
            "vs pinned chain (k_t = 0): " + ", ".join(_pct(e) for e in e_mb)
            + "; vs measured: " + ", ".join(_pct(e) for e in e_ms),
            max(abs(e) for e in e_mb) if e_mb else math.nan,
            f"{npitch}-pitch span; lambda/L_pitch = {npitch / modes[0]:g} (f{modes[0]}) down to "
            f"{npitch / modes[-1]:g} (f{modes[-1]}); 0-{max(r['measured_hz'] for r in tr):.0f} Hz")
    else:
        add("test_span", "test-span frequencies (Table 1, f1-f4)", "not run", math.nan, "")
    acc = _res(ctx, "accuracy") or {}
    lam = acc.get("lambda_over_pitch_at_error") or {}
    if lam:
        k0, kid = lam.get("kt0", {}), lam.get("identified", {})
        add("accuracy", "any span: frequency error vs wavelength (3-60 pitch spans)",
            f"|e| < 10 % / 5 % / 1 % for lambda/L_pitch above {k0.get('10', math.nan):.2f} / "
            f"{k0.get('5', math.nan):.2f} / {k0.get('1', math.nan):.2f} (k_t = 0); "
            f"{kid.get('10', math.nan):.2f} / {kid.get('5', math.nan):.2f} / {kid.get('1', math.nan):.2f} "
            "(identified k_t)", math.nan,
            "lambda = distance between nodes; the paper's claim: 10 % at lambda >= 2.5 L_pitch")
    # -- circuit
    circ = _res(ctx, "circuit") or {}
    crow = [r for r in circ.get("circuit", []) if r.get("multibody_hz") is not None
            and r.get("continuum_error") is not None]
    if crow:
        errs = [r["continuum_error"] for r in crow]
        worst = max(errs, key=abs)
        add("circuit", "circuit natural frequencies (below 20 Hz)",
            f"fundamental {_pct(crow[0]['continuum_error'], 2)}; {len(crow)} paired modes, worst {_pct(worst)}",
            abs(worst), f"{len(crow)} modes paired by shape (MAC); 0-20 Hz; multibody k_t = {_kt_default()}")
    else:
        add("circuit", "circuit natural frequencies (below 20 Hz)", "not run", math.nan, "")
    # -- forced
    forced = _res(ctx, "forced") or {}
    peaks = forced.get("forced_peaks", [])
    f8 = [r for r in peaks if r.get("case") == "fig8" and r.get("quantity") == "midspan_transverse_m"]
    f8t = [r for r in peaks if r.get("case") == "fig8" and r.get("quantity") == "dynamic_tension_n"]
    fmeta = forced.get("forced", {})
    modes = fmeta.get("continuum_modes", cases.continuum_modes())
    zeta = fmeta.get("damping_ratio", cases.modal_damping_ratio())
    if f8 and _finite(r.get("peak_error") for r in f8):
        pe = _finite(r.get("peak_error") for r in f8)
        fe = _finite(r.get("peak_frequency_error") for r in f8)
        te = _finite(r.get("peak_error") for r in f8t)
        s3 = next((r for r in f8 if int(r["span"]) == 3), None)
        add("fig8", "Fig 8 harmonic roadwheel input (mid-span peaks)",
            f"peak frequency {_pct(min(fe, key=abs))} to {_pct(max(fe, key=abs))}; peak amplitude "
            f"{_pct(min(pe), 0)} to {_pct(max(pe), 0)} (span 3 {_pct(s3.get('peak_error'), 0) if s3 else 'n/a'}); "
            f"peak dynamic tension {_pct(min(te), 0)} to {_pct(max(te), 0)}",
            max(abs(e) for e in pe),
            f"0-14 Hz; {modes} continuum modes; {100 * zeta:g} % modal damping in both; 3.05 cm input; multibody k_t = {_kt_default()}")
    else:
        add("fig8", "Fig 8 harmonic roadwheel input (mid-span peaks)", "multibody not run", math.nan,
            f"0-14 Hz; {modes} modes")
    f9 = [r for r in peaks if r.get("case") == "fig9"]
    missing_run = fmeta.get("multibody_running_missing")
    if missing_run:
        missing_run = str(missing_run).split(" (")[0].split(";")[0]
    e9 = _finite(r.get("peak_error") for r in f9)
    vlo, vhi = cases.fig9_study_speed_min_mph(), params.load_fig9().speed_max_mph
    pitch = params.load_circuit().track.pitch_length_m
    cond9 = (f"{vlo:g}-{vhi:g} mph (pitch passing "
             + (f"{vlo * params.MPH / pitch:.1f}-{vhi * params.MPH / pitch:.1f} Hz" if pitch else "v/L_pitch")
             + f"); {modes} modes; {100 * zeta:g} % damping")
    if e9:
        same = _finite(r.get("same_speed_error") for r in f9)
        add("fig9", "Fig 9 polygonal action (steady resonant amplitude)",
            f"resonant amplitude {_pct(min(e9), 0)} to {_pct(max(e9), 0)}"
            + (f"; at the same speed {_pct(min(same), 0)} to {_pct(max(same), 0)}" if same else "")
            + fig9_engagement_text(f9, fmeta.get("fig9_engagement")),
            max(abs(e) for e in e9), cond9 + "; multibody: running track (emergent polygonal action), "
            + _fig9_conditions())
    else:
        add("fig9", "Fig 9 polygonal action (steady resonant amplitude)",
            f"multibody not run: {missing_run or 'forced study absent'}", math.nan, cond9)
    bump = forced.get("bump_span3_peak_m") or {}
    bdur = fmeta.get("bump_duration_s")
    condb = (f"bump course at {cases.bump().speed_mph:g} mph"
             + (f", {bdur:g} s" if bdur else "") + f"; {modes} modes; roadarm histories of trackvib's vehicle model")
    if bump.get("multibody") is not None:
        c = bump.get("continuum_same_window") or bump.get("continuum")
        e = c / bump["multibody"] - 1
        band = bump.get("multibody_band_m")
        txt = f"span-3 peak {_pct(e, 0)}"
        if band:
            txt += (f" against the ensemble median ({bump.get('members', '?')} members); "
                    f"{bump.get('verdict', '')} {band[0]:.3f}-{band[2]:.3f} m (5-95 %)")
        add("bump", "bump course (span-3 peak, Fig 11)", txt, abs(e),
            condb + "; multibody: running track, prescribed roadarm angles"
            + (f"; {_running_conditions(bump.get('conditions'))}" if bump.get("conditions") else ""))
    else:
        add("bump", "bump course (span-3 peak, Fig 11)",
            f"multibody not run: {missing_run or 'forced study absent'}", math.nan, condb)
    return pd.DataFrame(rows)


def fig9_engagement_text(rows, spread) -> str:
    """The validity row's clause on the Fig 9 same-speed verdicts: inside the ±2 % band (the
    reference's phase spread only) and inside its engagement band (the forced study's
    ``engagement_verdict``), or that the engagement spread was not measured in this run.

    Parameters
    ----------
    rows : list of dict
        The forced study's ``fig9`` records (``same_speed_verdict``, ``engagement_verdict``).
    spread : dict or None
        results.json ``forced.fig9_engagement`` (:func:`comparisons.studies.forced.engagement_spread`).
    """
    from comparisons.studies import forced as fs
    judged = [r for r in rows if r.get("same_speed_verdict") in ("inside band", "outside band")]
    if not judged:
        return ""
    phase = sum(r["same_speed_verdict"] == "inside band" for r in judged)
    txt = (f"; same-speed verdicts: {phase} of {len(judged)} spans inside the ±{100 * fs.FIG9_RELATIVE_BAND:g} % band "
           "(the reference's phase spread only)")
    if spread is None or spread.get("not_measured"):
        why = "" if spread is None else f" ({spread['not_measured']})"
        return txt + f"; the reference's engagement-model spread was not measured in this run{why}"
    inside = sum(r.get("engagement_verdict") == fs.ENGAGEMENT_INSIDE for r in judged)
    return (txt + f", {inside} of {len(judged)} inside its engagement-model spread ("
            + fs.engagement_spread_text(spread) + " of the largest span amplitude)")


def _running_conditions(cond) -> str:
    from comparisons.studies.running import conditions_text
    return conditions_text(cond)


def _fig9_conditions() -> str:
    from comparisons.studies.forced import fig9_conditions_text
    return fig9_conditions_text()


def _multibody_bump_note(bump) -> str:
    band = bump.get("multibody_band_m")
    if not band:
        return f"; multibody {bump['multibody']:.3f} m (one run, no band)"
    cond = bump.get("conditions") or {}
    window = cond.get("window_s")
    same = bump.get("continuum_same_window")
    return ((f"; over the multibody's window ({window:g} s of the course)" if window else "; multibody")
            + (f": continuum {same:.3f} m against" if same is not None else ":")
            + f" multibody median {band[1]:.3f} m, 5-95 % band {band[0]:.3f}-{band[2]:.3f} m "
            f"({_running_conditions(cond)})")


def _tornado(ctx, output, model):
    """(low, high) of a tornado output over every input (sensitivity study), or None."""
    rows = [r for r in (_res(ctx, "sensitivity") or {}).get("sensitivity", [])
            if r.get("output") == output and r.get("model") == model]
    vals = _finite(v for r in rows for v in (r.get("value_low"), r.get("value_high")))
    return (min(vals), max(vals)) if vals else None


def headline_table(ctx):
    """DataFrame of the headline numbers: quantity, value, low, high, unit, uncertainty (what the range is)."""
    import pandas as pd

    rows = []

    def add(q, value, lo, hi, unit, what):
        rows.append({"quantity": q, "value": value, "low": lo, "high": hi, "unit": unit, "uncertainty": what})

    t1 = _res(ctx, "table1") or {}
    fit = (t1.get("table1_identification") or {}).get("fit") or {}
    if fit:
        ci = fit.get("ci", {})
        lo, hi = ci.get("bending_stiffness_nm_per_rad", [math.nan, math.nan])
        add("bushing bending stiffness k_t identified from Table 1", fit["bending_stiffness_nm_per_rad"], lo, hi,
            "N m/rad", f"95 % CI (residual-scaled), correlated with the span length (r = "
            f"{fit.get('correlation_length_kt', math.nan):.2f})")
        lo, hi = ci.get("span_length_m", [math.nan, math.nan])
        add("test-span length identified from Table 1", fit["span_length_m"], lo, hi, "m", "95 % CI")
    acc = _res(ctx, "accuracy") or {}
    lam = acc.get("lambda_over_pitch_at_error") or {}
    if lam:
        a, b = lam.get("kt0", {}).get("10"), lam.get("identified", {}).get("10")
        add("lambda/L_pitch beyond which the continuum is within 10 % of the chain", a,
            min(_finite([a, b])), max(_finite([a, b])), "lambda/L_pitch",
            "range: k_t = 0 (value) to the identified k_t (high)")
    circ = _res(ctx, "circuit") or {}
    crow = [r for r in circ.get("circuit", []) if r.get("multibody_hz") is not None and r.get("continuum_hz")]
    if crow:
        c, m = crow[0]["continuum_hz"], crow[0]["multibody_hz"]
        rng = _tornado(ctx, "circuit fundamental (Hz)", "multibody")
        add("circuit fundamental (span 3), continuum", c, min(c, m, *(rng or ())), max(c, m, *(rng or ())), "Hz",
            f"range: the multibody {m:.3f} Hz"
            + (f" and its k_t sensitivity (up to {rng[1]:.3f} Hz with the identified k_t)" if rng else ""))
    forced = _res(ctx, "forced") or {}
    peaks = forced.get("forced_peaks", [])
    s3 = next((r for r in peaks if r.get("case") == "fig8" and r.get("quantity") == "midspan_transverse_m"
               and int(r["span"]) == 3), None)
    if s3:
        rng = _tornado(ctx, "Fig 8 span-3 peak (m)", "continuum")
        mb = s3.get("multibody_peak_m")
        add("Fig 8 span-3 mid-span peak (3.05 cm input), continuum", s3["continuum_peak_m"],
            rng[0] if rng else math.nan, rng[1] if rng else math.nan, "m",
            "range: modal damping 3-7 % (tornado)" + (f"; multibody {mb:.3f} m" if mb is not None and np.isfinite(mb)
                                                      else ""))
    f9 = [r for r in peaks if r.get("case") == "fig9"]
    if f9:
        r5 = max(f9, key=lambda r: r["continuum_peak_m"])
        rng = _tornado(ctx, "Fig 9 span-5 resonant amplitude (m)", "continuum")
        add(f"Fig 9 largest resonant amplitude (span {int(r5['span'])}), continuum", r5["continuum_peak_m"],
            rng[0] if rng else math.nan, rng[1] if rng else math.nan, "m",
            "range: modal damping 3-7 % and pitch +-2 % (tornado)"
            + _engagement_headline_note((forced.get("forced") or {}).get("fig9_engagement")))
    bump = forced.get("bump_span3_peak_m") or {}
    if bump.get("continuum") is not None:
        rng = _tornado(ctx, "bump span-3 peak (m)", "continuum")
        add("bump-course span-3 peak, continuum", bump["continuum"], rng[0] if rng else math.nan,
            rng[1] if rng else math.nan, "m", "range: modal damping 3-7 % (tornado); paper about 0.127 m"
            + (_multibody_bump_note(bump) if bump.get("multibody") is not None else ""))
    mbw = forced.get("massless_bandwidth_hz")
    if mbw is not None:
        by = ((forced.get("forced") or {}).get("massless_bandwidth") or {}).get("lowest_by_comparison_hz", {})
        vals = _finite(by.values())
        add("massless-track bandwidth (10 % departure)", mbw, min(vals) if vals else math.nan,
            max(vals) if vals else math.nan, "Hz", "range over the three comparisons; paper: < 3 Hz")
    return pd.DataFrame(rows)


def _engagement_headline_note(spread) -> str:
    """The Fig 9 headline's note on the running-track reference's own engagement-model spread."""
    if spread is None:
        return ""
    if spread.get("not_measured"):
        return "; the running-track reference's engagement-model spread: not measured in this run"
    from comparisons.studies.forced import engagement_spread_text
    return (f"; the running-track reference's own engagement-model spread (how far it moves when its engagement "
            f"model changes, contact-sensitivity section): {engagement_spread_text(spread)} of the largest span amplitude")


def scorecard_counts(ctx) -> dict | None:
    res = _res(ctx, "paper_reproduction")
    if res is None or "paper_reproduction_counts" not in res:
        return None
    out = dict(res["paper_reproduction_counts"])
    from comparisons.studies.paper_reproduction import WITHIN_ENGAGEMENT
    rows = res.get("paper_reproduction", [])
    out["contradicted_claims"] = [r["claim"] for r in rows
                                  if r["verdict"] == "reproduced" and r["reference_verdict"] == "disagrees"]
    out["within_engagement_claims"] = [r["claim"] for r in rows
                                       if r["verdict"] == "reproduced" and r["reference_verdict"] == WITHIN_ENGAGEMENT]
    return out


def _within_engagement_clause(counts) -> str:
    """The scorecard's clause on the disagreements within the reference's engagement uncertainty
    (not counted as contradictions)."""
    names = counts.get("within_engagement_claims") or []
    if not names:
        return ""
    return (f", {len(names)} more disagree only within the reference's engagement-model uncertainty, so not firmly "
            f"({'; '.join(names)})")


def scorecard_sentence(counts) -> str:
    if not counts:
        return "Paper-reproduction scorecard: not run."
    rc, rr = counts["reproduced_by_continuum"], counts["continuum_vs_reference"]
    return (f"Paper-reproduction scorecard ({counts['claims']} stated numbers): {rc.get('reproduced', 0)} reproduced "
            f"by the paper's continuum ({rc.get('differs', 0)} differ, {rc.get('anomaly', 0)} paper anomalies); of the "
            f"reproduced ones {counts['both']} also agree with the multibody reference, "
            f"{counts['reproduced_but_reference_disagrees']} "
            f"{'is' if counts['reproduced_but_reference_disagrees'] == 1 else 'are'} contradicted by it"
            + (f" ({'; '.join(counts['contradicted_claims'])})" if counts.get("contradicted_claims") else "")
            + _within_engagement_clause(counts)
            + " and "
            f"{counts['reproduced_reference_not_run']} have no multibody result in this run. Continuum vs reference "
            "over all claims: " + ", ".join(f"{k} {v}" for k, v in rr.items()) + ".")
