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

Two verdicts per claim, in separate columns:

* ``verdict`` -- *paper claim reproduced by the continuum*: ``reproduced`` (the paper's continuum,
  as trackvib implements it, gives the paper's value within the stated tolerance), ``differs``
  (outside it), ``anomaly`` (the paper's own numbers are inconsistent, see
  data/inconsistencies.csv), ``not available``.  Tolerances: 3 % on frequencies (the paper quotes
  2-3 digits; our inferred geometry and span length are uncertain at that level), the paper's own
  ranges where it gives one.
* ``reference_verdict`` -- *continuum agrees with the reference* (the exudyn multibody model):
  ``agrees`` / ``disagrees`` (3 % on frequencies, 20 % on amplitudes, equality on spans, orders
  and yes/no answers, the same conclusion on threshold claims), ``by construction`` (the multibody
  was fitted to the value, so agreement proves nothing), ``not run`` (the multibody result is not
  in this report, e.g. the running track in ``--quick``).  A Fig 9 claim that disagrees but whose
  continuum values lie inside the running track's engagement band (the forced study's
  ``engagement_*`` columns: the reference's own spread when its engagement model changes,
  measured by the contact-sensitivity section) is ``disagrees (within the reference's engagement
  uncertainty)`` (:data:`WITHIN_ENGAGEMENT`), not a firm disagreement; its note says the
  engagement-aware verdict, or that the spread was not measured in this run.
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
#: Tolerance of the continuum-vs-reference verdict on amplitudes (peaks, resonant amplitudes).
AMP_RTOL = 0.20
#: Reference verdict of a Fig 9 claim that disagrees within the running track's engagement band.
WITHIN_ENGAGEMENT = "disagrees (within the reference's engagement uncertainty)"


def _verdict(value, target, rtol=FREQ_RTOL):
    if value is None or not np.isfinite(value):
        return "not available"
    return "reproduced" if abs(value / target - 1.0) <= rtol else "differs"


def _in_range(value, lo, hi):
    if value is None or not np.isfinite(value):
        return "not available"
    return "reproduced" if lo <= value <= hi else "differs"


def _agree(value, reference, rtol=FREQ_RTOL):
    """Continuum-vs-reference verdict: numbers within ``rtol``, anything else equal."""
    if reference is None or (isinstance(reference, float) and not np.isfinite(reference)):
        return "not run"
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "not available"
    if isinstance(value, (int, float)) and isinstance(reference, (int, float)) and not isinstance(value, bool) \
            and not isinstance(reference, bool) and rtol is not None:
        return "agrees" if abs(float(value) / float(reference) - 1.0) <= rtol else "disagrees"
    return "agrees" if value == reference else "disagrees"


def _same_conclusion(cont_ok, mb_ok):
    """Threshold claims: the reference agrees when it reaches the same conclusion on the claim."""
    if mb_ok is None:
        return "not run"
    if cont_ok is None:
        return "not available"
    return "agrees" if bool(cont_ok) == bool(mb_ok) else "disagrees"


def _study(ctx, key):
    res = ctx.results.get(key)
    return None if res is None or res.missing else res.results


class _Claims(list):
    """The rows of the claims table."""

    def add(self, claim, source, paper, value, verdict, note="", multibody=None, reference=None, unit="",
            paper_range=None):
        """One claim: ``verdict`` = reproduced by the continuum; ``reference`` = the continuum-vs-
        multibody verdict (computed with :func:`_agree` when not given); ``paper_range`` =
        (low, high) numbers of the paper's value (defaults to the value itself when numeric)."""
        if reference is None:
            reference = _agree(value, multibody)
        if paper_range is None:
            paper_range = (paper, paper) if isinstance(paper, (int, float)) else (None, None)
        self.append({"claim": claim, "source": source, "unit": unit, "paper_value": paper,
                     "paper_low": paper_range[0], "paper_high": paper_range[1],
                     "trackvib_continuum": _native(value), "trackvib_multibody": _native(multibody),
                     "verdict": verdict, "reference_verdict": reference, "note": note})


def _native(v):
    """Numbers as Python numbers, non-finite as None; lists and strings as they are."""
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        return float(v) if np.isfinite(v) else None
    if isinstance(v, (list, tuple)):
        return [_native(x) for x in v]
    return v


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
        mb = row["multibody_hz"] if row else None
        note = ("no uniform sagged span gives f1 < f2/2 (I3)" if r.mode == 1 else
                "antisymmetric modes are exact multiples: f4 = 2 f2 (I4)" if r.mode == 4 else
                f"inferred span length {meta['span_length_m']:g} m")
        if row and mb is not None and c is not None and abs(mb / r.paper_theory_hz - 1) < abs(c / r.paper_theory_hz - 1):
            note += (f"; the paper's {r.paper_theory_hz:g} Hz is closer to the pinned chain's {mb:.2f} Hz "
                     f"(k_t = 0) than to the continuum's {c:.2f} Hz")
        claims.add(f"Table 1 theory f{r.mode}", "Table 1", r.paper_theory_hz, c,
                   "anomaly" if r.mode in (1, 4) and row else _verdict(c, r.paper_theory_hz), note,
                   multibody=mb, unit="Hz")
    for r in theory.itertuples():
        row = _table1_row(t1, "transverse", r.mode)
        ident = row["multibody_identified_hz"] if row else None
        c = row["continuum_hz"] if row else None
        claims.add(f"Table 1 measured f{r.mode}", "Table 1", r.measured_hz, c,
                   _verdict(c, r.measured_hz, 0.05) if row else "not available",
                   "continuum (the paper's model) against the measurement (5 %); multibody column: the chain with "
                   "span length and k_t identified from these measured frequencies, so its agreement with the "
                   "measurement is by construction", multibody=ident,
                   reference=("by construction" if row else "not run"), unit="Hz")
    lrow = _table1_row(t1, "longitudinal")
    f_long = float(meta["longitudinal_measured_hz"])
    claims.add("first longitudinal mode of the test span", "sec 3.2, Fig 5(b)", f_long,
               lrow["continuum_hz"] if lrow else None, _verdict(lrow["multibody_hz"] if lrow else None, f_long, 0.05),
               "fixed-fixed rod interpretation; the quasi-static model has no longitudinal mode. In the modelled rig "
               "the accelerance per load-cell force peaks at the force-driven rod frequencies c/4L and 3c/4L, not at "
               "the fixed-fixed c/2L", multibody=lrow["multibody_hz"] if lrow else None, unit="Hz")
    lam = ((_study(ctx, "accuracy") or {}).get("lambda_over_pitch_at_error", {}))
    ratio = float(meta["continuum_accuracy_claim_lambda_over_pitch"])
    err = float(meta["continuum_accuracy_claim_error"])
    for fam, label in (("kt0", "k_t = 0"), ("identified", "identified k_t")):
        x = (lam.get(fam) or {}).get(f"{100 * err:g}")
        v = "not available" if x is None else ("reproduced" if x <= ratio else "differs")
        claims.add(f"continuum within {100 * err:g} % when lambda >= {ratio:g} L_pitch ({label})", "sec 3.2", ratio,
                   None, v,
                   f"value: lambda/L_pitch where |e| crosses {100 * err:g} % against the multibody; the claim holds "
                   f"if <= {ratio:g}; a claim about the continuum-vs-reference error itself, so both verdicts coincide",
                   multibody=x, unit="lambda/L_pitch",
                   reference="not run" if x is None else ("agrees" if x <= ratio else "disagrees"))


def _circuit_claims(ctx, claims, cm):
    """Step 2: the circuit fundamental, its span, the eighth mode."""
    meta = params.load_circuit_meta()
    mb_rows = (_study(ctx, "circuit") or {}).get("circuit", [])
    mb_first = next((r for r in mb_rows if r.get("multibody_hz") is not None), None)
    claims.add("circuit fundamental", "sec 4.2, 4.4.3", float(meta["fundamental_hz"]), float(cm.frequencies_hz[0]),
               _verdict(float(cm.frequencies_hz[0]), float(meta["fundamental_hz"])),
               f"dominant span {int(cm.dominant_span[0])} (paper: span 3); summary's '~3 Hz' is inconsistency I2",
               multibody=mb_first["multibody_hz"] if mb_first else None, unit="Hz")
    claims.add("fundamental localised in span 3", "sec 4.2, Fig 7", 3, int(cm.dominant_span[0]),
               "reproduced" if int(cm.dominant_span[0]) == 3 else "differs", "span with most kinetic energy",
               multibody=int(mb_first["dominant_span"]) if mb_first else None, unit="span")
    n8 = float(cm.frequencies_hz[7]) if cm.n_modes >= 8 else math.nan
    mb_freqs = [r["multibody_hz"] for r in mb_rows if r.get("multibody_hz") is not None]
    claims.add("eighth circuit mode", "sec 4.3", float(meta["eighth_mode_hz"]), n8,
               _verdict(n8, float(meta["eighth_mode_hz"]), 0.10), "'approximately 12 Hz' (10 % tolerance)",
               multibody=mb_freqs[7] if len(mb_freqs) >= 8 else None, unit="Hz")


def _forced_rows(ctx, case):
    """Mid-span rows of the forced study for ``case`` ("fig8" / "fig9"), keyed by span (empty if absent)."""
    rows = (_study(ctx, "forced") or {}).get("forced_peaks", [])
    return {int(r["span"]): r for r in rows if r.get("case") == case and r.get("quantity") == "midspan_transverse_m"}


def _mb(row, key):
    v = None if row is None else row.get(key)
    return float(v) if v is not None and np.isfinite(v) else None


def _fig8_claims(ctx, claims, circuit, cm):
    """Step 3: Fig 8 -- span 3 at the fundamental, resonances ordered by span length."""
    meta = params.load_circuit_meta()
    peaks = _fig8_peaks(circuit)
    mbr = _forced_rows(ctx, "fig8")
    span3_f, span3_a = peaks[2]
    claims.add("Fig 8: span 3 dominates the first resonance, at the fundamental", "sec 4.4.1",
               float(meta["fundamental_hz"]), span3_f, _verdict(span3_f, float(cm.frequencies_hz[0]), 0.01),
               f"largest span-3 peak {100 * span3_a:.1f} cm for the {100 * params.load_fig8().amplitude_m:.3g} cm "
               f"input (linear); verdict: within 1 % of the continuum fundamental {cm.frequencies_hz[0]:.3f} Hz "
               "(resonances coincide with natural frequencies); multibody: its span-3 peak frequency",
               multibody=_mb(mbr.get(3), "multibody_peak_frequency_hz"), unit="Hz")
    spans = range(LAYOUT.n_spans)
    order = sorted(spans, key=lambda s: -circuit.span_lengths_m[s])
    peak_f = [peaks[s][0] for s in order]
    mb_f = {s: _mb(mbr.get(s + 1), "multibody_peak_frequency_hz") for s in spans}
    mb_order = ([s + 1 for s in sorted(spans, key=lambda s: mb_f[s])]
                if all(v is not None for v in mb_f.values()) else None)
    claims.add("Fig 8: resonances ordered by decreasing span length", "sec 4.4.1", [3, 4, 2, 1, 5],
               [s + 1 for s in sorted(spans, key=lambda s: peaks[s][0])],
               "reproduced" if peak_f == sorted(peak_f) else "differs",
               "spans ordered by the frequency of their largest peak", multibody=mb_order, unit="span order")


def _engagement_band(row):
    """(low, high) of a forced ``fig9`` record's engagement band, m, or None when it has none."""
    lo, hi = _mb(row, "engagement_p05_m"), _mb(row, "engagement_p95_m")
    return None if lo is None or hi is None else (lo, hi)


def fig9_amplitudes_within_engagement(values_m, rows, spans):
    """Whether every span's continuum value lies inside its engagement band.

    Parameters
    ----------
    values_m : sequence of float
        Continuum amplitude per span index (0-based), m.
    rows : dict
        Forced ``fig9`` records by span number (1-based) with ``engagement_p05_m`` /
        ``engagement_p95_m``.
    spans : sequence of int
        The 0-based span indices the claim is about.

    Returns
    -------
    bool or None
        None when a span has no engagement band (spread not measured, no multibody run).
    """
    bands = [_engagement_band(rows.get(s + 1)) for s in spans]
    if any(b is None for b in bands):
        return None
    return all(lo <= float(values_m[s]) <= hi for s, (lo, hi) in zip(spans, bands))


def fig9_order_within_engagement(rows, span, largest=True):
    """Whether ``span`` (1-based) can be the largest (``largest``) or smallest multibody span
    within the engagement bands: its band reaches past every other span's band edge.  None when
    a span has no band."""
    bands = {s: _engagement_band(rows.get(s)) for s in range(1, LAYOUT.n_spans + 1)}
    if any(b is None for b in bands.values()):
        return None
    others = [b for s, b in bands.items() if s != span]
    if largest:
        return bands[span][1] >= max(lo for lo, _ in others)
    return bands[span][0] <= min(hi for _, hi in others)


def _engagement_reference(ref, within):
    """The reference verdict with the engagement distinction: a disagreement inside the
    reference's engagement band is :data:`WITHIN_ENGAGEMENT`."""
    return WITHIN_ENGAGEMENT if ref == "disagrees" and within else ref


def _engagement_note(ctx, within, inside, outside, extra="") -> str:
    """The note's clause on the engagement-aware verdict of a Fig 9 claim: ``inside`` / ``outside``
    (what holds against the engagement band, ``within`` True / False), then ``extra``; or that the
    spread was not measured in this run."""
    spread = ((_study(ctx, "forced") or {}).get("forced") or {}).get("fig9_engagement")
    if spread is None or spread.get("not_measured"):
        why = "forced study absent" if spread is None else spread["not_measured"]
        return (f"; the reference's engagement-model spread was not measured in this run ({why}), so this reference "
                "verdict carries no engagement uncertainty")
    if within is None:
        return "; engagement-aware verdict: n/a (no running-track band for every span)"
    from comparisons.studies.forced import engagement_spread_text
    return (f"; against the reference's engagement-model spread ({engagement_spread_text(spread)} of the largest span "
            f"amplitude, the forced study's engagement band) {inside if within else outside}{extra}")


def _bump_engagement_reference(ref, note, eng, have_multibody):
    """The bump-peak reference verdict with the engagement distinction (forced study's
    ``bump_engagement``): a disagreement with the production engagement's ensemble while the continuum lies inside the
    reference's engagement range over the contact-sensitivity window is :data:`WITHIN_ENGAGEMENT`."""
    if not have_multibody:
        return ref, note
    if eng.get("not_measured") or "verdict" not in eng:
        why = eng.get("not_measured") or "no engagement range"
        return ref, note + f"; the reference's engagement-model range was not measured in this run ({why})"
    from comparisons.studies.forced import ENGAGEMENT_INSIDE
    within = eng["verdict"] == ENGAGEMENT_INSIDE
    return (_engagement_reference(ref, within),
            note + (f"; against the reference's engagement-model range over the first {eng['window_s']:g} s of the "
                    f"course ({100 * eng['low_m']:.1f}-{100 * eng['high_m']:.1f} cm, the forced study's bump "
                    f"engagement range) the continuum's {100 * eng['continuum_peak_m']:.1f} cm is "
                    + ("inside" if within else "outside")))


def _fig9_claims(ctx, claims, circuit):
    """Step 4: Fig 9 -- resonant amplitude range, span 5 largest, span 3 very small.  The multibody
    column is the running track at each span's resonance speed (forced study, full report)."""
    f9 = params.load_fig9()
    lo, hi = f9.resonant_amplitude_min_m, f9.resonant_amplitude_max_m
    amax, vmax = _fig9_maxima(circuit)
    big = [s for s in range(LAYOUT.n_spans) if s != 2]
    mbr = _forced_rows(ctx, "fig9")
    mb_amp = [_mb(mbr.get(s + 1), "multibody_peak_m") for s in range(LAYOUT.n_spans)]
    have_mb = all(v is not None for v in mb_amp)
    mb_arr = np.array(mb_amp, dtype=float) if have_mb else None
    run_note = "" if have_mb else ("; multibody running track not run in this report ("
                                   + str((_study(ctx, "forced") or {}).get("forced", {}).get(
                                       "multibody_running_missing") or "forced study absent") + ")")
    in_range = amax[big].min() >= lo * 0.8 and amax[big].max() <= hi * 1.25
    ref = "not run"
    within = None
    if have_mb:
        errs = [abs(amax[s] / mb_arr[s] - 1) for s in big]
        ref = "agrees" if max(errs) <= AMP_RTOL else "disagrees"
        within = fig9_amplitudes_within_engagement(amax, mbr, big)
    eng_note = _engagement_note(
        ctx, within, "the continuum's resonant amplitudes of spans 1, 2, 4, 5 all lie inside it",
        "at least one of the continuum's resonant amplitudes lies outside it",
        f"; the {100 * AMP_RTOL:g} % tolerance does not include that spread") if have_mb else ""
    claims.add(f"Fig 9: resonant amplitudes {100 * lo:.1f}-{100 * hi:.1f} cm", "sec 4.4.2", [lo, hi],
               [float(amax[big].min()), float(amax[big].max())],
               "reproduced" if in_range else "differs",
               "spans 1, 2, 4, 5 (span 3 is the isolated one); 20 % margin on the paper's range; reference verdict: "
               f"every span's resonant amplitude within {100 * AMP_RTOL:g} % of the multibody running track" + run_note
               + eng_note,
               multibody=[float(mb_arr[big].min()), float(mb_arr[big].max())] if have_mb else None,
               reference=_engagement_reference(ref, within), unit="m", paper_range=(lo, hi))
    for claim, paper, cont_span, largest, note in (
            ("Fig 9: span 5 largest", 5, int(np.argmax(amax)) + 1, True,
             f"largest amplitude {100 * amax.max():.1f} cm at {vmax[np.argmax(amax)]:.2f} mph"),
            ("Fig 9: span 3 very small", 3, int(np.argmin(amax)) + 1, False, f"span 3 at most {100 * amax[2]:.2f} cm")):
        mb_span = (int(np.argmax(mb_arr) if largest else np.argmin(mb_arr)) + 1) if have_mb else None
        ref = _agree(cont_span, mb_span)
        within = fig9_order_within_engagement(mbr, cont_span, largest) if have_mb else None
        word = "largest" if largest else "smallest"
        eng_note = _engagement_note(ctx, within, f"span {cont_span} can be the {word} multibody span within it",
                                    f"span {cont_span} cannot be the {word} multibody span even within it") \
            if have_mb else ""
        claims.add(claim, "sec 4.4.2", paper, cont_span, "reproduced" if cont_span == paper else "differs",
                   note + run_note + eng_note, multibody=mb_span, reference=_engagement_reference(ref, within),
                   unit="span")


def _forced_claims(ctx, claims):
    """Step 5: forced-study values -- massless bandwidth, bump peak and energy, two modes suffice."""
    from comparisons import cases
    forced = _study(ctx, "forced") or {}
    info = (forced.get("forced") or {}).get("massless_bandwidth") or {}
    by = info.get("lowest_by_comparison_hz") or {}
    cbw = by.get("continuum massless vs continuum")
    mbw = by.get("multibody quasi-static vs multibody")
    bound = cases.massless_paper_bandwidth_hz()
    tol = cases.massless_tolerance()
    claims.add(f"massless track bandwidth below {bound:g} Hz", "sec 4.2", bound, cbw,
               "not available" if cbw is None else ("reproduced" if cbw < bound else "differs"),
               f"frequency where a massless (spring) track departs {100 * tol:g} % from the dynamic response: continuum "
               "column the continuum's massless track against the continuum, multibody column the multibody's own "
               "quasi-static response against the multibody",
               multibody=mbw, unit="Hz", paper_range=(0.0, bound),
               reference=_same_conclusion(None if cbw is None else cbw < bound, None if mbw is None else mbw < bound))
    bump = forced.get("bump_span3_peak_m") or {}
    bc = params.load_bump_course()
    cval, mval = bump.get("continuum"), bump.get("multibody")
    csame = bump.get("continuum_same_window")
    band = bump.get("multibody_band_m")
    if band and mval is not None:
        # ensemble of the running track: agreement = inside its 5-95 % band (forced study's verdict)
        inside = bump.get("verdict", "inside band" if band[0] <= (csame or cval) <= band[2] else "outside band")
        ref = "agrees" if inside == "inside band" else "disagrees"
        ref_note = (f"reference verdict: continuum inside the multibody ensemble's 5-95 % band "
                    f"{band[0]:.3f}-{band[2]:.3f} m ({bump.get('members', '?')} members; multibody column: median)")
    else:
        ref = _agree(csame if csame is not None else cval, mval, AMP_RTOL)
        ref_note = (f"reference verdict: continuum within {100 * AMP_RTOL:g} % of the multibody running track over "
                    "the same window")
    ref, ref_note = _bump_engagement_reference(ref, ref_note, bump.get("engagement") or {}, mval is not None)
    claims.add("Fig 11: span-3 peak about 5 in", "sec 4.4.3", bc.span3_peak_m, cval,
               _verdict(cval, bc.span3_peak_m, 0.5) if cval is not None else "not available",
               "roadarm histories from trackvib's own vehicle model (the paper's came from TACOM): 50 % tolerance; "
               + ref_note, multibody=mval, unit="m", reference=ref)
    energy = forced.get("bump_span3_energy_below_5hz") or {}
    ce, me = energy.get("continuum"), energy.get("multibody")
    split = cases.bump_energy_split_hz()
    claims.add(f"Fig 11: span-3 energy below {split:g} Hz", "sec 4.4.3, Fig 11", "most", ce,
               "not available" if ce is None else ("reproduced" if ce > 0.5 else "differs"),
               f"fraction of the span-3 variance (Welch PSD) below {split:g} Hz; 'most' read as > 50 %", multibody=me,
               unit="fraction", paper_range=(0.5, 1.0),
               reference=_same_conclusion(None if ce is None else ce > 0.5, None if me is None else me > 0.5))
    mc = _study(ctx, "modecount") or {}
    two = [r for r in mc.get("two_modes_suffice", []) if str(r.get("input", "")).startswith("bump")]
    if two:
        # the paper's claim is about modal truncation: judged against the converged continuum;
        # the multibody rows (modelling error included) give the reference verdict
        trunc = [r for r in two if r.get("span") == 3 and r.get("reference") != "multibody"]
        mb = [r for r in two if r.get("span") == 3 and r.get("reference") == "multibody"]
        ok = bool(trunc) and all(bool(r.get("suffices")) for r in trunc)
        mb_ok = None if not mb else ("yes" if all(bool(r.get("suffices")) for r in mb) else "no")
        value = "yes" if ok else "no"
        ref, note = _two_modes_engagement_reference(_agree(value, mb_ok), (mc.get("modecount") or {}).get(
            "bump_engagement"), mb_ok)
        claims.add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", value,
                   "reproduced" if ok else "differs",
                   "criterion: peak and RMS within 10 % (modecount study); continuum column: against the converged "
                   "continuum (truncation, the paper's claim); multibody column: the same criterion against the "
                   "running track, which adds the continuum's modelling error" + note, multibody=mb_ok, unit="yes/no",
                   reference=ref)
    else:
        claims.add("bump course: two modes suffice (span 3)", "sec 4.4.3, 5", "yes", None, "not available",
                   "modecount study has no bump rows", unit="yes/no", reference="not run")


def _two_modes_engagement_reference(ref, eng, mb_ok):
    """The reference verdict of "two modes suffice (span 3)" with the engagement distinction: when
    two modes miss the running track's production ensemble (``mb_ok`` "no") but the two-mode
    continuum's span-3 peak lies inside the reference's engagement-model range (modecount study's
    ``bump_engagement``), :data:`WITHIN_ENGAGEMENT`; returns (verdict, note clause)."""
    if mb_ok is None:
        return ref, ""
    if eng is None or eng.get("not_measured") or "3" not in (eng.get("spans") or {}):
        why = "modecount study absent" if eng is None else eng.get("not_measured") or "no span-3 range"
        return ref, f"; the reference's engagement-model range was not measured in this run ({why})"
    from comparisons.studies.forced import ENGAGEMENT_INSIDE
    d = eng["spans"]["3"]
    within = d["verdict"] == ENGAGEMENT_INSIDE
    return (_engagement_reference(ref, within and mb_ok == "no"),
            f"; against the reference's engagement-model range over the first {eng['window_s']:g} s of the course "
            f"({100 * d['low_m']:.1f}-{100 * d['high_m']:.1f} cm, every engagement build's ensemble) the "
            f"{eng['modes']}-mode continuum's span-3 peak {100 * d['continuum_peak_m']:.1f} cm is "
            + ("inside" if within else "outside"))


def _text(v) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return (" - " if len(v) == 2 and all(isinstance(x, float) for x in v) else ", ").join(_text(x) for x in v)
    return str(v)


def _number(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) else math.nan


def _claims_table(claims):
    """The claims for the page and the CSV: numbers in numeric columns (ranges as low/high), the
    values also as text (orders, yes/no, ranges) for reading; the two verdicts side by side."""
    import pandas as pd
    rows = []
    for c in claims:
        cv, mv = c["trackvib_continuum"], c["trackvib_multibody"]
        rows.append({
            "claim": c["claim"], "source": c["source"], "unit": c["unit"],
            "paper": _text(c["paper_value"]),
            "paper_low": _number(c["paper_low"]), "paper_high": _number(c["paper_high"]),
            "continuum": _text(cv),
            "continuum_value": _number(cv) if not isinstance(cv, list) else math.nan,
            "multibody": _text(mv) if mv is not None else "",
            "multibody_value": _number(mv) if not isinstance(mv, list) else math.nan,
            "reproduced_by_continuum": c["verdict"], "continuum_agrees_with_reference": c["reference_verdict"],
            "note": c["note"]})
    return pd.DataFrame(rows)


def verdict_counts(records) -> dict:
    """Counts of the two verdicts and of their combinations (for the summary); a disagreement within
    the reference's engagement uncertainty (:data:`WITHIN_ENGAGEMENT`) is counted apart from the
    firm ``disagrees``."""
    out = {"claims": len(records), "reproduced_by_continuum": {}, "continuum_vs_reference": {}, "both": 0,
           "reproduced_but_reference_disagrees": 0, "reproduced_reference_not_run": 0,
           "reproduced_reference_disagrees_within_engagement": 0}
    for r in records:
        out["reproduced_by_continuum"][r["verdict"]] = out["reproduced_by_continuum"].get(r["verdict"], 0) + 1
        rv = r["reference_verdict"]
        out["continuum_vs_reference"][rv] = out["continuum_vs_reference"].get(rv, 0) + 1
        if r["verdict"] == "reproduced":
            out["both"] += rv == "agrees"
            out["reproduced_but_reference_disagrees"] += rv == "disagrees"
            out["reproduced_reference_not_run"] += rv == "not run"
            out["reproduced_reference_disagrees_within_engagement"] += rv == WITHIN_ENGAGEMENT
    return out


def _fig9_engagement_sentence(ctx) -> str:
    """One sentence on what the Fig 9 reference verdicts rest on: the engagement spread measured
    (and used) or not measured in this run ('' without a forced study)."""
    spread = ((_study(ctx, "forced") or {}).get("forced") or {}).get("fig9_engagement")
    if spread is None:
        return ""
    if spread.get("not_measured"):
        return (f" The Fig 9 reference verdicts carry no engagement-model uncertainty: it was not measured in this run "
                f"({spread['not_measured']}).")
    from comparisons.studies.forced import engagement_spread_text
    return (f" The Fig 9 reference verdicts are also judged against the running track's engagement-model spread "
            f"({engagement_spread_text(spread)} of the largest span amplitude): a disagreement inside it reads "
            f"'{WITHIN_ENGAGEMENT}'.")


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
    _fig8_claims(ctx, claims, circuit, cm)
    _fig9_claims(ctx, claims, circuit)
    _forced_claims(ctx, claims)
    df = _claims_table(claims)
    n = verdict_counts(claims)
    rc, rr = n["reproduced_by_continuum"], n["continuum_vs_reference"]
    summary = (f"{n['claims']} numbers the paper states, two verdicts each. Reproduced by the paper's continuum: "
               + ", ".join(f"{k} {v}" for k, v in rc.items())
               + ". Continuum against the multibody reference: " + ", ".join(f"{k} {v}" for k, v in rr.items())
               + f". Both verdicts positive for {n['both']} claims; {n['reproduced_but_reference_disagrees']} "
               "claims the continuum reproduces are contradicted by the multibody"
               + (f", {n['reproduced_reference_disagrees_within_engagement']} disagree with it only within the "
                  "reference's own engagement-model uncertainty (Fig 9 running track)"
                  if n["reproduced_reference_disagrees_within_engagement"] else "")
               + f", and {n['reproduced_reference_not_run']} have no multibody result in this run."
               + _fig9_engagement_sentence(ctx))
    findings = (f"Frequencies use a {100 * FREQ_RTOL:g} % tolerance against the paper and against the reference, "
                f"amplitudes {100 * AMP_RTOL:g} % against the reference, unless a row says otherwise. Table 1 "
                "measured rows: the multibody's agreement with the measurement is by construction (its span length "
                "and bushing stiffness were fitted to those frequencies), so the reference column there says so. "
                "The paper's own inconsistencies are listed below (data/inconsistencies.csv) and no code is tuned "
                "to them.")
    results = {"paper_reproduction": [dict(c) for c in claims],
               "paper_reproduction_counts": n}
    return StudyResult(KEY, TITLE, summary=summary, findings=findings,
                       tables={"claims": df, "inconsistencies": params.load_inconsistencies()}, results=results,
                       shown={"claims": ["claim", "reproduced_by_continuum", "continuum_agrees_with_reference",
                                         "paper", "continuum", "multibody", "unit", "source", "note"]},
                       settings=[f"verdict against the paper: {100 * FREQ_RTOL:g} % on frequencies unless a row states "
                                 "its own tolerance or range", f"verdict against the reference: {100 * FREQ_RTOL:g} % on "
                                 f"frequencies, {100 * AMP_RTOL:g} % on amplitudes, equality on spans / orders / yes-no, "
                                 "the same conclusion on threshold claims",
                                 "each row's multibody value comes from the study named in its source (k_t, pitch and "
                                 "damping as stated there)"])
