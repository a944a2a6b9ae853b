"""Study: every number the paper states beside trackvib's value and a verdict.

Runs last: the continuum-side values of the circuit and forced cases are computed here (they
cost milliseconds); the multibody-side values, the Table 1 identification, the lambda/L_pitch
crossing, the massless bandwidth and the two-mode verdicts are read from the studies that ran
before (``ctx.results``).  A claim whose study is missing gets the verdict ``not available``.

Verdicts: ``reproduced`` (within the stated tolerance of the paper's value), ``differs``
(outside it), ``anomaly`` (the paper's own numbers are inconsistent, see data/inconsistencies.csv),
``not available``.  Tolerances: 3 % on frequencies (the paper quotes 2-3 digits; our inferred
geometry and span length are uncertain at that level), the paper's own ranges where it gives one.
"""
from __future__ import annotations

import math

import numpy as np

KEY = "paper_reproduction"
TITLE = "Paper reproduction: every stated number beside trackvib's"
FREQ_RTOL = 0.03
MPH = 0.44704


def _verdict(value, target, rtol=FREQ_RTOL):
    if value is None or not np.isfinite(value):
        return "not available"
    return "reproduced" if abs(value / target - 1.0) <= rtol else "differs"


def _in_range(value, lo, hi):
    if value is None or not np.isfinite(value):
        return "not available"
    return "reproduced" if lo <= value <= hi else "differs"


def _study(ctx, key):
    res = ctx.results.get(key)
    return None if res is None or res.missing else res.results


def _fig8_peaks(circuit_params):
    """Continuum Fig 8 (3.05 cm longitudinal at the front roadwheel): largest peak per span."""
    from scipy.signal import find_peaks
    from continuum import forcing as fo
    f = np.linspace(0.05, 14.0, 1401)
    amp = np.abs(fo.harmonic_response(circuit_params, f).midspan_transverse_m)
    out = []
    for s in range(5):
        pk, _ = find_peaks(amp[:, s])
        i = pk[np.argmax(amp[pk, s])] if len(pk) else int(np.argmax(amp[:, s]))
        out.append((float(f[i]), float(amp[i, s])))
    return out


def _fig9_maxima(circuit_params):
    """Continuum Fig 9: largest steady mid-span amplitude per span over 0.2-7 mph, and its speed."""
    from continuum import forcing as fo
    v = np.linspace(0.2, 7.0, 281) * MPH
    amp = np.abs(fo.polygonal_response(circuit_params, v, band_samples=2).midspan_transverse_m)
    return amp.max(axis=0), v[amp.argmax(axis=0)] / MPH


def run(ctx):
    import pandas as pd
    from comparisons import cases
    from comparisons.report import StudyResult
    from continuum.shared import params
    from continuum.modes import circuit_modes

    rows = []

    def add(claim, source, paper, value, verdict, note="", multibody=None):
        rows.append({"claim": claim, "source": source, "paper_value": paper,
                     "trackvib_continuum": value, "trackvib_multibody": multibody,
                     "verdict": verdict, "note": note})

    meta = params.load_circuit_meta()
    circuit = cases.circuit()
    cm = circuit_modes(circuit, 20.0)
    mb_rows = (_study(ctx, "circuit") or {}).get("circuit", [])
    mb_first = next((r for r in mb_rows if r.get("multibody_hz") is not None), None)

    # --- Table 1 and the test span
    t1 = _study(ctx, "table1")
    table1 = params.load_table1()
    theory = table1[table1.kind == "transverse"].sort_values("mode")
    for j, r in enumerate(theory.itertuples()):
        row = next((x for x in (t1 or {}).get("table1", []) if x["kind"] == "transverse" and x["mode"] == r.mode), None)
        c = row["continuum_hz"] if row else None
        add(f"Table 1 theory f{r.mode}", "Table 1", r.paper_theory_hz, c,
            "anomaly" if r.mode in (1, 4) and row else _verdict(c, r.paper_theory_hz),
            ("no uniform sagged span gives f1 < f2/2 (I3)" if r.mode == 1 else
             "antisymmetric modes are exact multiples: f4 = 2 f2 (I4)" if r.mode == 4 else
             "inferred span length 1.5565 m"),
            multibody=row["multibody_hz"] if row else None)
    for r in theory.itertuples():
        row = next((x for x in (t1 or {}).get("table1", []) if x["kind"] == "transverse" and x["mode"] == r.mode), None)
        ident = row["multibody_identified_hz"] if row else None
        add(f"Table 1 measured f{r.mode}", "Table 1", r.measured_hz, row["continuum_hz"] if row else None,
            _verdict(ident, r.measured_hz, 0.05) if row else "not available",
            "verdict on the multibody with identified L and k_t (5 %); the continuum column is the paper's model",
            multibody=ident)
    lrow = next((x for x in (t1 or {}).get("table1", []) if x["kind"] == "longitudinal"), None)
    add("first longitudinal mode of the test span", "sec 3.2, Fig 5(b)", 110.0,
        lrow["continuum_hz"] if lrow else None, _verdict(lrow["multibody_hz"] if lrow else None, 110.0, 0.05),
        "fixed-fixed rod interpretation; the quasi-static model has no longitudinal mode. In the modelled rig "
        "the accelerance per load-cell force peaks at the force-driven rod frequencies c/4L and 3c/4L, not at "
        "the fixed-fixed c/2L", multibody=lrow["multibody_hz"] if lrow else None)
    acc = _study(ctx, "accuracy")
    lam = (acc or {}).get("lambda_over_pitch_at_error", {})
    for fam, label in (("kt0", "k_t = 0"), ("identified", "identified k_t")):
        x = (lam.get(fam) or {}).get("10")
        add(f"continuum within 10 % when lambda >= 2.5 L_pitch ({label})", "sec 3.2", 2.5, None,
            "not available" if x is None else ("reproduced" if x <= 2.5 else "differs"),
            "value: lambda/L_pitch where |e| crosses 10 % (multibody reference); the claim holds if <= 2.5",
            multibody=x)

    # --- circuit
    add("circuit fundamental", "sec 4.2, 4.4.3", float(meta["fundamental_hz"]), float(cm.frequencies_hz[0]),
        _verdict(float(cm.frequencies_hz[0]), float(meta["fundamental_hz"])),
        f"dominant span {int(cm.dominant_span[0])} (paper: span 3); summary's '~3 Hz' is inconsistency I2",
        multibody=mb_first["multibody_hz"] if mb_first else None)
    add("fundamental localised in span 3", "sec 4.2, Fig 7", 3, int(cm.dominant_span[0]),
        "reproduced" if int(cm.dominant_span[0]) == 3 else "differs", "span with most kinetic energy",
        multibody=mb_first["dominant_span"] if mb_first else None)
    n8 = float(cm.frequencies_hz[7]) if cm.n_modes >= 8 else math.nan
    mb_freqs = [r["multibody_hz"] for r in mb_rows if r.get("multibody_hz") is not None]
    add("eighth circuit mode", "sec 4.3", float(meta["eighth_mode_hz"]), n8,
        _verdict(n8, float(meta["eighth_mode_hz"]), 0.10), "'approximately 12 Hz' (10 % tolerance)",
        multibody=mb_freqs[7] if len(mb_freqs) >= 8 else None)

    # --- Fig 8
    peaks = _fig8_peaks(circuit)
    span3_f, span3_a = peaks[2]
    add("Fig 8: span 3 dominates the first resonance, at the fundamental", "sec 4.4.1",
        float(meta["fundamental_hz"]), span3_f, _verdict(span3_f, float(cm.frequencies_hz[0]), 0.01),
        f"largest span-3 peak {100 * span3_a:.1f} cm for the 3.05 cm input (linear); verdict: within 1 % of the "
        f"continuum fundamental {cm.frequencies_hz[0]:.3f} Hz (resonances coincide with natural frequencies)")
    order = sorted(range(5), key=lambda s: -circuit.span_lengths_m[s])
    peak_f = [peaks[s][0] for s in order]
    add("Fig 8: resonances ordered by decreasing span length", "sec 4.4.1", "3,4,2,1,5",
        ",".join(str(s + 1) for s in sorted(range(5), key=lambda s: peaks[s][0])),
        "reproduced" if peak_f == sorted(peak_f) else "differs",
        "spans ordered by the frequency of their largest peak")

    # --- Fig 9
    amax, vmax = _fig9_maxima(circuit)
    big = [s for s in range(5) if s != 2]
    add("Fig 9: resonant amplitudes 3.8-7.6 cm", "sec 4.4.2", "0.038-0.076",
        f"{amax[big].min():.3f}-{amax[big].max():.3f}",
        "reproduced" if amax[big].min() >= 0.038 * 0.8 and amax[big].max() <= 0.076 * 1.25 else "differs",
        "spans 1, 2, 4, 5 (span 3 is the isolated one); 20 % margin on the paper's range")
    add("Fig 9: span 5 largest", "sec 4.4.2", 5, int(np.argmax(amax)) + 1,
        "reproduced" if int(np.argmax(amax)) == 4 else "differs",
        f"largest amplitude {100 * amax.max():.1f} cm at {vmax[np.argmax(amax)]:.2f} mph")
    add("Fig 9: span 3 very small", "sec 4.4.2", 3, int(np.argmin(amax)) + 1,
        "reproduced" if int(np.argmin(amax)) == 2 else "differs", f"span 3 at most {100 * amax[2]:.2f} cm")

    # --- forced-study values (bump, massless, two modes)
    forced = _study(ctx, "forced") or {}
    mbw = forced.get("massless_bandwidth_hz")
    add("massless track bandwidth below 3 Hz", "sec 4.2", 3.0, mbw,
        "not available" if mbw is None else ("reproduced" if mbw < 3.0 else "differs"),
        "frequency where a massless (spring) track departs 10 % from the reference")
    bump = forced.get("bump_span3_peak_m") or {}
    bc = params.load_bump_course()
    cval, mval = bump.get("continuum"), bump.get("multibody")
    add("Fig 11: span-3 peak about 5 in", "sec 4.4.3", bc.span3_peak_m, cval,
        _verdict(cval, bc.span3_peak_m, 0.5) if cval is not None else "not available",
        "roadarm histories from trackvib's own vehicle model (the paper's came from TACOM): 50 % tolerance",
        multibody=mval)
    energy = forced.get("bump_span3_energy_below_5hz") or {}
    ce, me = energy.get("continuum"), energy.get("multibody")
    add("Fig 11: span-3 energy below 5 Hz", "sec 4.4.3, Fig 11", "most", ce,
        "not available" if ce is None else ("reproduced" if ce > 0.5 else "differs"),
        "fraction of the span-3 variance (Welch PSD) below 5 Hz; 'most' read as > 50 %", multibody=me)
    mc = _study(ctx, "modecount") or {}
    two = [r for r in mc.get("two_modes_suffice", []) if str(r.get("input", "")).startswith("bump")]
    if two:
        # the paper's claim is about modal truncation: judged against the converged continuum;
        # the multibody rows (modelling error included) are reported beside it
        trunc = [r for r in two if r.get("span") == 3 and r.get("reference") != "multibody"]
        mb = [r for r in two if r.get("span") == 3 and r.get("reference") == "multibody"]
        ok = bool(trunc) and all(bool(r.get("suffices")) for r in trunc)
        mb_ok = None if not mb else ("yes" if all(bool(r.get("suffices")) for r in mb) else "no")
        add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", "yes" if ok else "no",
            "reproduced" if ok else "differs",
            "criterion: peak and RMS within 10 % of the converged continuum (truncation, the paper's claim; "
            "modecount study); multibody column: the same criterion against the running track, which adds the "
            "continuum's modelling error", multibody=mb_ok)
    else:
        add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", None, "not available",
            "modecount study has no bump rows")

    df = pd.DataFrame(rows)
    df["paper_value"] = df["paper_value"].astype(str)
    for col in ("trackvib_continuum", "trackvib_multibody"):
        df[col] = df[col].map(lambda v: "" if v is None or (isinstance(v, float) and not np.isfinite(v))
                              else (f"{v:.4g}" if isinstance(v, float) else str(v)))
    counts = df["verdict"].value_counts().to_dict()
    findings = (f"{len(df)} stated numbers checked: " + ", ".join(f"{n} {k}" for k, n in counts.items())
                + f". Frequencies use a {100 * FREQ_RTOL:g} % tolerance unless a row says otherwise. The paper's own "
                "inconsistencies are listed below (data/inconsistencies.csv) and no code is tuned to them.")
    results = {"paper_reproduction": df.to_dict("records")}
    return StudyResult(KEY, TITLE, findings=findings,
                       tables={"claims": df, "inconsistencies": params.load_inconsistencies()}, results=results)
