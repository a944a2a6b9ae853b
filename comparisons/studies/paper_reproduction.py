"""Study: every number the paper states beside trackvib's value and a verdict.

Runs last: the continuum-side values of the circuit and forced cases are computed here (they
cost milliseconds); the multibody-side values, the Table 1 identification, the lambda/L_pitch
crossing, the massless bandwidth and the two-mode verdicts are read from the studies that ran
before (``ctx.results``).  A claim whose study is missing gets the verdict ``not available``.

Each group of claims is one step (:func:`_table1_claims`, :func:`_circuit_claims`,
:func:`_fig8_claims`, :func:`_fig9_claims`, :func:`_forced_claims`); the paper's numbers come from
``data/`` (test_span.toml, track.toml, excitations.toml), the peaks from the benchmark's one peak
rule (:func:`continuum.shared.metrics.refined_peak`) on the canonical Fig 8 / Fig 9 grids of
:mod:`comparisons.cases`.

Verdicts: ``reproduced`` (within the stated tolerance of the paper's value), ``differs``
(outside it), ``anomaly`` (the paper's own numbers are inconsistent, see data/inconsistencies.csv),
``not available``.  Tolerances: 3 % on frequencies (the paper quotes 2-3 digits; our inferred
geometry and span length are uncertain at that level), the paper's own ranges where it gives one.
"""
from __future__ import annotations

import math

import numpy as np

from continuum.shared import params
from continuum.shared.layout import LAYOUT

KEY = "paper_reproduction"
TITLE = "Paper reproduction: every stated number beside trackvib's"
#: Verdict tolerance on frequencies (trackvib's choice; the paper quotes 2-3 digits).
FREQ_RTOL = 0.03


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


class _Claims(list):
    """The rows of the claims table."""

    def add(self, claim, source, paper, value, verdict, note="", multibody=None):
        self.append({"claim": claim, "source": source, "paper_value": paper,
                     "trackvib_continuum": value, "trackvib_multibody": multibody,
                     "verdict": verdict, "note": note})


def _fig8_peaks(circuit_params):
    """Continuum Fig 8 (3.05 cm longitudinal at the front roadwheel): peak per span on the canonical grid."""
    from comparisons import cases
    from continuum import forcing as fo
    f = cases.fig8_frequencies_hz()
    amp = np.abs(fo.harmonic_response(circuit_params, f).midspan_transverse_m)
    return [cases.fig8_peak(f, amp[:, s]) for s in range(LAYOUT.n_spans)]


def _fig9_maxima(circuit_params):
    """Continuum Fig 9: resonant (peak) steady mid-span amplitude per span over the CLI speeds
    (0.2-7 mph) and its speed, mph."""
    from comparisons import cases
    from continuum import forcing as fo
    v = cases.fig9_speeds_mph("continuum")
    amp = np.abs(fo.polygonal_response(circuit_params, v * params.MPH, band_samples=2).midspan_transverse_m)
    peaks = [cases.fig8_peak(v, amp[:, s]) for s in range(LAYOUT.n_spans)]
    return np.array([p[1] for p in peaks]), np.array([p[0] for p in peaks])


def _table1_row(t1, kind, mode=None):
    return next((x for x in (t1 or {}).get("table1", [])
                 if x["kind"] == kind and (mode is None or x["mode"] == mode)), None)


def _table1_claims(ctx, claims):
    """Step 1: Table 1 (theory and measured), the 110 Hz longitudinal mode, the 2.5 L_pitch claim."""
    t1 = _study(ctx, "table1")
    meta = params.load_test_span_meta()
    theory = params.load_table1()
    theory = theory[theory.kind == "transverse"].sort_values("mode")
    for r in theory.itertuples():
        row = _table1_row(t1, "transverse", r.mode)
        c = row["continuum_hz"] if row else None
        claims.add(f"Table 1 theory f{r.mode}", "Table 1", r.paper_theory_hz, c,
                   "anomaly" if r.mode in (1, 4) and row else _verdict(c, r.paper_theory_hz),
                   ("no uniform sagged span gives f1 < f2/2 (I3)" if r.mode == 1 else
                    "antisymmetric modes are exact multiples: f4 = 2 f2 (I4)" if r.mode == 4 else
                    f"inferred span length {meta['span_length_m']:g} m"),
                   multibody=row["multibody_hz"] if row else None)
    for r in theory.itertuples():
        row = _table1_row(t1, "transverse", r.mode)
        ident = row["multibody_identified_hz"] if row else None
        claims.add(f"Table 1 measured f{r.mode}", "Table 1", r.measured_hz, row["continuum_hz"] if row else None,
                   _verdict(ident, r.measured_hz, 0.05) if row else "not available",
                   "verdict on the multibody with identified L and k_t (5 %); the continuum column is the paper's model",
                   multibody=ident)
    lrow = _table1_row(t1, "longitudinal")
    f_long = float(meta["longitudinal_measured_hz"])
    claims.add("first longitudinal mode of the test span", "sec 3.2, Fig 5(b)", f_long,
               lrow["continuum_hz"] if lrow else None, _verdict(lrow["multibody_hz"] if lrow else None, f_long, 0.05),
               "fixed-fixed rod interpretation; the quasi-static model has no longitudinal mode. In the modelled rig "
               "the accelerance per load-cell force peaks at the force-driven rod frequencies c/4L and 3c/4L, not at "
               "the fixed-fixed c/2L", multibody=lrow["multibody_hz"] if lrow else None)
    lam = ((_study(ctx, "accuracy") or {}).get("lambda_over_pitch_at_error", {}))
    ratio = float(meta["continuum_accuracy_claim_lambda_over_pitch"])
    err = float(meta["continuum_accuracy_claim_error"])
    for fam, label in (("kt0", "k_t = 0"), ("identified", "identified k_t")):
        x = (lam.get(fam) or {}).get(f"{100 * err:g}")
        claims.add(f"continuum within {100 * err:g} % when lambda >= {ratio:g} L_pitch ({label})", "sec 3.2", ratio,
                   None, "not available" if x is None else ("reproduced" if x <= ratio else "differs"),
                   f"value: lambda/L_pitch where |e| crosses {100 * err:g} % (multibody reference); the claim holds "
                   f"if <= {ratio:g}", multibody=x)


def _circuit_claims(ctx, claims, cm):
    """Step 2: the circuit fundamental, its span, the eighth mode."""
    meta = params.load_circuit_meta()
    mb_rows = (_study(ctx, "circuit") or {}).get("circuit", [])
    mb_first = next((r for r in mb_rows if r.get("multibody_hz") is not None), None)
    claims.add("circuit fundamental", "sec 4.2, 4.4.3", float(meta["fundamental_hz"]), float(cm.frequencies_hz[0]),
               _verdict(float(cm.frequencies_hz[0]), float(meta["fundamental_hz"])),
               f"dominant span {int(cm.dominant_span[0])} (paper: span 3); summary's '~3 Hz' is inconsistency I2",
               multibody=mb_first["multibody_hz"] if mb_first else None)
    claims.add("fundamental localised in span 3", "sec 4.2, Fig 7", 3, int(cm.dominant_span[0]),
               "reproduced" if int(cm.dominant_span[0]) == 3 else "differs", "span with most kinetic energy",
               multibody=mb_first["dominant_span"] if mb_first else None)
    n8 = float(cm.frequencies_hz[7]) if cm.n_modes >= 8 else math.nan
    mb_freqs = [r["multibody_hz"] for r in mb_rows if r.get("multibody_hz") is not None]
    claims.add("eighth circuit mode", "sec 4.3", float(meta["eighth_mode_hz"]), n8,
               _verdict(n8, float(meta["eighth_mode_hz"]), 0.10), "'approximately 12 Hz' (10 % tolerance)",
               multibody=mb_freqs[7] if len(mb_freqs) >= 8 else None)


def _fig8_claims(claims, circuit, cm):
    """Step 3: Fig 8 -- span 3 at the fundamental, resonances ordered by span length."""
    meta = params.load_circuit_meta()
    peaks = _fig8_peaks(circuit)
    span3_f, span3_a = peaks[2]
    claims.add("Fig 8: span 3 dominates the first resonance, at the fundamental", "sec 4.4.1",
               float(meta["fundamental_hz"]), span3_f, _verdict(span3_f, float(cm.frequencies_hz[0]), 0.01),
               f"largest span-3 peak {100 * span3_a:.1f} cm for the {100 * params.load_fig8().amplitude_m:.3g} cm "
               f"input (linear); verdict: within 1 % of the continuum fundamental {cm.frequencies_hz[0]:.3f} Hz "
               "(resonances coincide with natural frequencies)")
    spans = range(LAYOUT.n_spans)
    order = sorted(spans, key=lambda s: -circuit.span_lengths_m[s])
    peak_f = [peaks[s][0] for s in order]
    claims.add("Fig 8: resonances ordered by decreasing span length", "sec 4.4.1", "3,4,2,1,5",
               ",".join(str(s + 1) for s in sorted(spans, key=lambda s: peaks[s][0])),
               "reproduced" if peak_f == sorted(peak_f) else "differs",
               "spans ordered by the frequency of their largest peak")


def _fig9_claims(claims, circuit):
    """Step 4: Fig 9 -- resonant amplitude range, span 5 largest, span 3 very small."""
    f9 = params.load_fig9()
    lo, hi = f9.resonant_amplitude_min_m, f9.resonant_amplitude_max_m
    amax, vmax = _fig9_maxima(circuit)
    big = [s for s in range(LAYOUT.n_spans) if s != 2]
    claims.add(f"Fig 9: resonant amplitudes {100 * lo:.1f}-{100 * hi:.1f} cm", "sec 4.4.2", f"{lo:g}-{hi:g}",
               f"{amax[big].min():.3f}-{amax[big].max():.3f}",
               "reproduced" if amax[big].min() >= lo * 0.8 and amax[big].max() <= hi * 1.25 else "differs",
               "spans 1, 2, 4, 5 (span 3 is the isolated one); 20 % margin on the paper's range")
    claims.add("Fig 9: span 5 largest", "sec 4.4.2", 5, int(np.argmax(amax)) + 1,
               "reproduced" if int(np.argmax(amax)) == 4 else "differs",
               f"largest amplitude {100 * amax.max():.1f} cm at {vmax[np.argmax(amax)]:.2f} mph")
    claims.add("Fig 9: span 3 very small", "sec 4.4.2", 3, int(np.argmin(amax)) + 1,
               "reproduced" if int(np.argmin(amax)) == 2 else "differs", f"span 3 at most {100 * amax[2]:.2f} cm")


def _forced_claims(ctx, claims):
    """Step 5: forced-study values -- massless bandwidth, bump peak and energy, two modes suffice."""
    from comparisons import cases
    forced = _study(ctx, "forced") or {}
    mbw = forced.get("massless_bandwidth_hz")
    bound = cases.massless_paper_bandwidth_hz()
    tol = cases.massless_tolerance()
    claims.add(f"massless track bandwidth below {bound:g} Hz", "sec 4.2", bound, mbw,
               "not available" if mbw is None else ("reproduced" if mbw < bound else "differs"),
               f"frequency where a massless (spring) track departs {100 * tol:g} % from the reference")
    bump = forced.get("bump_span3_peak_m") or {}
    bc = params.load_bump_course()
    cval, mval = bump.get("continuum"), bump.get("multibody")
    claims.add("Fig 11: span-3 peak about 5 in", "sec 4.4.3", bc.span3_peak_m, cval,
               _verdict(cval, bc.span3_peak_m, 0.5) if cval is not None else "not available",
               "roadarm histories from trackvib's own vehicle model (the paper's came from TACOM): 50 % tolerance",
               multibody=mval)
    energy = forced.get("bump_span3_energy_below_5hz") or {}
    ce, me = energy.get("continuum"), energy.get("multibody")
    split = cases.bump_energy_split_hz()
    claims.add(f"Fig 11: span-3 energy below {split:g} Hz", "sec 4.4.3, Fig 11", "most", ce,
               "not available" if ce is None else ("reproduced" if ce > 0.5 else "differs"),
               f"fraction of the span-3 variance (Welch PSD) below {split:g} Hz; 'most' read as > 50 %", multibody=me)
    mc = _study(ctx, "modecount") or {}
    two = [r for r in mc.get("two_modes_suffice", []) if str(r.get("input", "")).startswith("bump")]
    if two:
        # the paper's claim is about modal truncation: judged against the converged continuum;
        # the multibody rows (modelling error included) are reported beside it
        trunc = [r for r in two if r.get("span") == 3 and r.get("reference") != "multibody"]
        mb = [r for r in two if r.get("span") == 3 and r.get("reference") == "multibody"]
        ok = bool(trunc) and all(bool(r.get("suffices")) for r in trunc)
        mb_ok = None if not mb else ("yes" if all(bool(r.get("suffices")) for r in mb) else "no")
        claims.add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", "yes" if ok else "no",
                   "reproduced" if ok else "differs",
                   "criterion: peak and RMS within 10 % of the converged continuum (truncation, the paper's claim; "
                   "modecount study); multibody column: the same criterion against the running track, which adds the "
                   "continuum's modelling error", multibody=mb_ok)
    else:
        claims.add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", None, "not available",
                   "modecount study has no bump rows")


def _claims_table(claims):
    """The claims as a DataFrame with the values printed as text."""
    import pandas as pd
    df = pd.DataFrame(claims)
    df["paper_value"] = df["paper_value"].astype(str)
    for col in ("trackvib_continuum", "trackvib_multibody"):
        df[col] = df[col].map(lambda v: "" if v is None or (isinstance(v, float) and not np.isfinite(v))
                              else (f"{v:.4g}" if isinstance(v, float) else str(v)))
    return df


def run(ctx):
    """Every stated number of the paper: one step per group of claims, then the table."""
    from comparisons import cases
    from comparisons.report import StudyResult
    from continuum.modes import circuit_modes

    circuit = cases.circuit()
    cm = circuit_modes(circuit, 20.0)
    claims = _Claims()
    _table1_claims(ctx, claims)
    _circuit_claims(ctx, claims, cm)
    _fig8_claims(claims, circuit, cm)
    _fig9_claims(claims, circuit)
    _forced_claims(ctx, claims)
    df = _claims_table(claims)
    counts = df["verdict"].value_counts().to_dict()
    findings = (f"{len(df)} stated numbers checked: " + ", ".join(f"{n} {k}" for k, n in counts.items())
                + f". Frequencies use a {100 * FREQ_RTOL:g} % tolerance unless a row says otherwise. The paper's own "
                "inconsistencies are listed below (data/inconsistencies.csv) and no code is tuned to them.")
    results = {"paper_reproduction": df.to_dict("records")}
    return StudyResult(KEY, TITLE, findings=findings,
                       tables={"claims": df, "inconsistencies": params.load_inconsistencies()}, results=results)
