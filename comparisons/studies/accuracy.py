"""Study "Accuracy vs lambda/L_pitch": continuum-vs-multibody span frequencies (paper sec 3.2 claim).

The paper's claim (sec 3.2, ``data/test_span.toml``): the continuum is accurate to within 10 % when
lambda >= 2.5 L_pitch, lambda = distance between nodes (span mode n: lambda = L/n).

For spans of N = 3 ... 60 pitches (pitch p, span length N p, the test-span tension, gravity on: the
spans sag as the rig does) every transverse mode n = 1 ... N-1 of the exudyn pinned-bushing chain
(:mod:`multibody.rig`) is paired with mode n of the paper's quasi-static continuum span
(Irvine's closed form, :func:`continuum.span.irvine_frequencies_hz`) at the same span length and
tension; e = f_continuum / f_multibody - 1 at lambda / L_pitch = N / n.  Two families:

* ``kt0``: k_t = 0, pitch of the inferred test span (``data/test_span.toml``): pure discreteness.
* ``identified``: the k_t and pitch (span length / 7) identified by the Table 1 study (read from its
  results when it ran, else identified here): discreteness + bending.

Overlaid: the dispersion law of the straight periodic chain (:mod:`comparisons.dispersion_law`).
The lambda / L_pitch beyond which every |e| stays below 10 %, 5 % and 1 %
(:func:`comparisons.dispersion_law.crossing_ratio`) is reported per family, beside the law's
prediction and the paper's claim.  The spans are independent cases run through ``ctx.sweeper``
(Dask when available); each builds its exudyn model inside the worker.
"""
from __future__ import annotations

import math

import numpy as np

from comparisons import dispersion_law as dl
from continuum.shared import params
from continuum.shared.errors import TrackvibError, check_int, check_nonnegative, check_positive

KEY = "accuracy"
TITLE = "Accuracy vs lambda/L_pitch: continuum vs multibody spans of 3-60 pitches"

THRESHOLDS = (0.10, 0.05, 0.01)
#: lambda / L_pitch bin edges of the report's envelope table (the claim's 2.5 is an edge).
ENVELOPE_EDGES = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 7.0, 10.0, 15.0, 20.0, 30.0, 61.0)
PITCHES_FULL = tuple(range(3, 61))
PITCHES_QUICK = (3, 4, 5, 6, 7, 8, 10, 12, 15, 20, 25, 30, 40, 60)


def span_case(pitches: int, pitch_m: float, bending_stiffness_nm_per_rad: float = 0.0,
              tension_n: float | None = None, family: str = "") -> dict:
    """A picklable description of one span of the sweep (see :func:`span_errors`)."""
    return {"pitches": check_int("pitches", pitches, 2), "pitch_m": check_positive("pitch_m", pitch_m, "m"),
            "bending_stiffness_nm_per_rad": check_nonnegative("bending stiffness", bending_stiffness_nm_per_rad,
                                                              "N m/rad"),
            "tension_n": tension_n, "family": family}


def span_errors(case: dict) -> dict:
    """Continuum and multibody transverse frequencies of one span, paired by mode number.

    Module-level (picklable) sweeper function; the exudyn model is built here, in the worker.

    Parameters
    ----------
    case : dict
        From :func:`span_case`: ``pitches`` N, ``pitch_m`` p (span length N p, m),
        ``bending_stiffness_nm_per_rad``, ``tension_n`` (None: test-span default), ``family``.

    Returns
    -------
    dict
        ``family``, ``pitches``, ``span_length_m``, ``pitch_m``, ``tension_n``, ``modes`` (n = 1..N-1),
        ``lambda_over_pitch`` (N/n), ``multibody_hz``, ``continuum_hz``, ``error`` (f_c/f_mb - 1),
        ``node_counts`` (multibody inner nodes; n - 1 expected), ``pitch_mass_kg``.
    """
    from comparisons import cases
    from continuum.span import SpanElement, irvine_frequencies_hz
    from multibody.rig import build_test_span, span_modes

    n_p = case["pitches"]
    length = n_p * case["pitch_m"]
    kt = case["bending_stiffness_nm_per_rad"]
    # pitches through build_test_span (it moves the accelerometer pin inside short spans)
    sp = cases.test_span(span_length_m=length, static_tension_n=case["tension_n"])
    model = build_test_span(sp, pitches=n_p, bending_stiffness_nm_per_rad=kt)
    sp = model.params
    tension = model.params.static_tension_n
    p = length / n_p
    m = model.chain.pitch_mass_kg
    # highest transverse mode (lambda -> p): w^2 -> 12 (T p + 4 k_t) / (m p^2); 40 % margin
    w_top = math.sqrt(12.0 * (tension * p + 4.0 * kt) / (m * p * p))
    modes = span_modes(model, fmax_hz=1.4 * w_top / (2 * math.pi))
    tr = [(float(f), int(c)) for f, k, c in zip(modes.frequencies_hz, modes.kinds, modes.node_counts)
          if k == "transverse"]
    if len(tr) < n_p - 1:
        raise TrackvibError(f"accuracy sweep: {n_p}-pitch span has {len(tr)} transverse modes below "
                            f"{1.4 * w_top / (2 * math.pi):.4g} Hz, expected {n_p - 1}")
    tr = tr[:n_p - 1]
    f_mb = np.array([f for f, _ in tr])
    span = SpanElement.from_track(sp.track, tension, length)
    f_c, _ = irvine_frequencies_hz(span, 1.02 * (n_p - 1) * span.transverse_wave_speed_m_s / (2 * length) + 1e-9)
    if len(f_c) < n_p - 1:
        raise TrackvibError(f"accuracy sweep: continuum span of {length:.4g} m has fewer than {n_p - 1} modes")
    f_c = f_c[:n_p - 1]
    n = np.arange(1, n_p)
    return {"family": case["family"], "pitches": n_p, "span_length_m": length, "pitch_m": p, "tension_n": tension,
            "bending_stiffness_nm_per_rad": kt, "pitch_mass_kg": m, "modes": n.tolist(),
            "lambda_over_pitch": (n_p / n).tolist(), "multibody_hz": f_mb.tolist(), "continuum_hz": f_c.tolist(),
            "error": (f_c / f_mb - 1.0).tolist(), "node_counts": [c for _, c in tr]}


def span_errors_batch(cases: list) -> list:
    """:func:`span_errors` over a batch of cases (one sweeper task: amortises the per-task overhead)."""
    return [span_errors(c) for c in cases]


def _cost(case) -> float:
    """Relative cost estimate of a span case (build + statics + banded eigen-solve ~ N^1.2)."""
    return 1.0 + case["pitches"] ** 1.2


def batches(cases: list, n_batches: int) -> list:
    """Split ``cases`` into ``n_batches`` batches of nearly equal estimated cost (longest-first greedy).

    Returns a list of lists of indices into ``cases`` (every index exactly once).
    """
    n_batches = max(1, min(int(n_batches), len(cases)))
    order = sorted(range(len(cases)), key=lambda i: -_cost(cases[i]))
    load = [0.0] * n_batches
    out = [[] for _ in range(n_batches)]
    for i in order:
        j = min(range(n_batches), key=load.__getitem__)
        out[j].append(i)
        load[j] += _cost(cases[i])
    return [sorted(b) for b in out if b]


def long_span_check(pitches: int, pitch_m: float, mode: int = 2) -> dict:
    """Source of the long-span error: one span mode with gravity on / off and both continuum variants.

    Returns e = f_continuum / f_multibody - 1 of span mode ``mode`` (k_t = 0) for: the sagged span
    against the quasi-static continuum (``e_quasi_static``) and the dynamic-stretching continuum
    (``e_dynamic``), and the straight span (gravity off) against the taut string (``e_no_gravity``),
    beside the straight-chain law (``e_law``).
    """
    from comparisons import cases
    from continuum.modes import test_span_modes
    from multibody.rig import build_test_span, span_modes

    length = pitches * pitch_m
    sp = cases.test_span(span_length_m=length)
    c = math.sqrt(sp.static_tension_n / sp.track.density_kg_per_m)
    fmax = (mode + 1.5) * c / (2 * length)
    out = {"pitches": pitches, "mode": mode, "lambda_over_pitch": pitches / mode}
    f_mb = {}
    for label, g in (("gravity", None), ("no_gravity", 0.0)):
        model = build_test_span(pitches=pitches, span_length_m=length, gravity_m_s2=g, bending_stiffness_nm_per_rad=0.0)
        modes = span_modes(model, fmax)
        f_mb[label] = [f for f, k in zip(modes.frequencies_hz, modes.kinds) if k == "transverse"][mode - 1]
    for st in ("quasi-static", "dynamic"):
        f_c = test_span_modes(sp, fmax, stretching=st, certify=False)
        f_t = [f for f, k in zip(f_c.frequencies_hz, f_c.kind) if k == "transverse"][mode - 1]
        out[f"e_{st.replace('-', '_')}"] = float(f_t / f_mb["gravity"] - 1)
    out["e_no_gravity"] = float(mode * c / (2 * length) / f_mb["no_gravity"] - 1)
    out["e_law"] = float(dl.predicted_error(pitches / mode, sp.static_tension_n, pitch_m))
    return out


def sweep(families: dict, pitch_counts, sweeper=None, tasks_per_worker: int = 8) -> dict:
    """Run every (family, N) span; returns family -> list of :func:`span_errors` results (in N order).

    Parameters
    ----------
    families : dict name -> {"pitch_m": float, "bending_stiffness_nm_per_rad": float}
    pitch_counts : sequence of int (>= 2)
    sweeper : continuum.shared.sweep.Sweeper, optional
        Serial when None or serial; on Dask the spans go out in ``tasks_per_worker`` x workers
        cost-balanced batches (one span takes 5-70 ms, comparable to the per-task overhead).
        Measured on 2 workers (full sweep, 2.5 s serial): 1, 2, 4, 8, 16 batches per worker give
        speed-ups 1.24, 1.40, 1.63, 1.76, 1.67 -- 8 is the default.
    """
    from continuum.shared.sweep import run_cases

    cases = [span_case(n, f["pitch_m"], f["bending_stiffness_nm_per_rad"], f.get("tension_n"), name)
             for name, f in families.items() for n in pitch_counts]
    if sweeper is None or getattr(sweeper, "mode", "serial") == "serial":
        out = run_cases(span_errors, cases, sweeper, desc="accuracy: spans")
    else:
        workers = sweeper.workers or len(sweeper.client().scheduler_info()["workers"]) or 1
        groups = batches(cases, tasks_per_worker * workers)
        parts = run_cases(span_errors_batch, [[cases[i] for i in g] for g in groups], sweeper,
                          desc="accuracy: span batches")
        out = [None] * len(cases)
        for g, part in zip(groups, parts):
            for i, r in zip(g, part):
                out[i] = r
    by_family = {name: [] for name in families}
    for r in out:
        by_family[r["family"]].append(r)
    return by_family


def samples(results: list) -> tuple:
    """Flatten span results to arrays (lambda/p, e, N, n, node-count ok)."""
    r = np.concatenate([np.asarray(x["lambda_over_pitch"]) for x in results])
    e = np.concatenate([np.asarray(x["error"]) for x in results])
    big_n = np.concatenate([np.full(len(x["modes"]), x["pitches"]) for x in results])
    n = np.concatenate([np.asarray(x["modes"]) for x in results])
    ok = np.concatenate([np.asarray(x["node_counts"]) == np.asarray(x["modes"]) - 1 for x in results])
    return r, e, big_n, n, ok


def crossings(lambda_over_pitch, errors, thresholds=THRESHOLDS) -> dict:
    """{"10": ratio, "5": ..., "1": ...} from :func:`comparisons.dispersion_law.crossing_ratio`."""
    return {f"{100 * t:g}": dl.crossing_ratio(lambda_over_pitch, errors, t) for t in thresholds}


def _family_parameters(ctx) -> tuple:
    """(families dict, note on where the identified k_t came from)."""
    base = params.load_test_span()
    p0 = base.span_length_m / base.pitches
    res = ctx.results.get("table1") if ctx is not None else None
    if res is not None and not getattr(res, "missing", None) and \
            "identified_bending_stiffness_nm_per_rad" in getattr(res, "results", {}):
        kt = float(res.results["identified_bending_stiffness_nm_per_rad"])
        length = float(res.results["identified_span_length_m"])
        note = "k_t and span length from the Table 1 study of this report"
    else:
        from comparisons.studies import table1
        ident = table1.identify(table1.measured_table1(), table1.measurement_sigmas())
        kt, length = ident.bending_stiffness_nm_per_rad, ident.span_length_m
        note = "k_t and span length identified here (the Table 1 study did not run)"
    fams = {"kt0": {"pitch_m": p0, "bending_stiffness_nm_per_rad": 0.0},
            "identified": {"pitch_m": length / base.pitches, "bending_stiffness_nm_per_rad": kt}}
    return fams, note


def run(ctx):
    import pandas as pd

    from comparisons.report import StudyResult

    base = params.load_test_span()
    meta = params.load_test_span_meta()
    claim_ratio = float(meta["continuum_accuracy_claim_lambda_over_pitch"])
    claim_error = float(meta["continuum_accuracy_claim_error"])
    families, note = _family_parameters(ctx)
    counts = PITCHES_QUICK if ctx.quick else PITCHES_FULL
    by_family = sweep(families, counts, ctx.sweeper)

    rows, measured, predicted, claim = [], {}, {}, {}
    for name, results in by_family.items():
        fam = families[name]
        r, e, big_n, n, ok = samples(results)
        law = dl.predicted_error(r, base.static_tension_n, fam["pitch_m"], fam["bending_stiffness_nm_per_rad"])
        for i in range(r.size):
            rows.append({"family": name, "pitches": int(big_n[i]), "mode": int(n[i]), "lambda_over_pitch": r[i],
                         "error": e[i], "law_error": law[i], "node_count_ok": bool(ok[i])})
        measured[name] = crossings(r, e)
        predicted[name] = {f"{100 * t:g}": dl.predicted_crossing_ratio(t, base.static_tension_n, fam["pitch_m"],
                                                                       fam["bending_stiffness_nm_per_rad"])
                           for t in THRESHOLDS}
        beyond = r >= claim_ratio
        long_wave = r >= 20.0
        claim[name] = {"max_error_long_wave": float(np.max(e[long_wave])) if np.any(long_wave) else float("nan"),
                       "max_abs_error_beyond_claim": float(np.max(np.abs(e[beyond]))),
                       "holds": bool(np.max(np.abs(e[beyond])) < claim_error),
                       "max_abs_law_deviation": float(np.max(np.abs(e - law))),
                       "node_count_mismatches": int(np.count_nonzero(~ok))}
    df = pd.DataFrame(rows)
    cross_rows = []
    for name in by_family:
        for t in THRESHOLDS:
            k = f"{100 * t:g}"
            cross_rows.append({"family": name, "threshold": t, "lambda_over_pitch_measured": measured[name][k],
                               "lambda_over_pitch_law": predicted[name][k],
                               "pitch_m": families[name]["pitch_m"],
                               "bending_stiffness_nm_per_rad": families[name]["bending_stiffness_nm_per_rad"]})
    cross_df = pd.DataFrame(cross_rows)
    env_df = envelope(df, families, base.static_tension_n)
    spot = long_span_check(max(counts), families["kt0"]["pitch_m"])
    grid = np.geomspace(1.0, 3.0, 4001)
    law0 = np.abs(dl.predicted_error(grid, base.static_tension_n, families["kt0"]["pitch_m"]))
    law_peak, law_peak_at, law_at_one = float(law0.max()), float(grid[np.argmax(law0)]), float(law0[0])

    m0, mi = measured["kt0"], measured["identified"]
    kt_id = families["identified"]["bending_stiffness_nm_per_rad"]
    findings = (
        f"Spans of {min(counts)}-{max(counts)} pitches, all {len(df) // 2} transverse modes per family "
        f"(e = f_continuum/f_multibody - 1; the chain is stiffer at short lambda, e < 0). Pure discreteness "
        f"(k_t = 0): |e| stays below 10 % / 5 % / 1 % for lambda/L_pitch beyond {m0['10']:.2f} / {m0['5']:.2f} / "
        f"{m0['1']:.2f} (dispersion law: {predicted['kt0']['10']:.2f} / {predicted['kt0']['5']:.2f} / "
        f"{predicted['kt0']['1']:.2f}). With the identified bushing bending stiffness k_t = {kt_id:.0f} N m/rad "
        f"({note}): {mi['10']:.2f} / {mi['5']:.2f} / {mi['1']:.2f} (law {predicted['identified']['10']:.2f} / "
        f"{predicted['identified']['5']:.2f} / {predicted['identified']['1']:.2f}). The paper's claim (within "
        f"{100 * claim_error:.0f} % when lambda >= {claim_ratio:g} L_pitch) "
        f"{'holds' if claim['kt0']['holds'] else 'fails'} for pure discreteness (largest |e| beyond it "
        f"{100 * claim['kt0']['max_abs_error_beyond_claim']:.1f} %) and "
        f"{'holds' if claim['identified']['holds'] else 'fails'} with the identified k_t "
        f"({100 * claim['identified']['max_abs_error_beyond_claim']:.1f} %). The sagged spans follow the straight-chain "
        f"law to within {100 * claim['kt0']['max_abs_law_deviation']:.2f} % (k_t = 0) and "
        f"{100 * claim['identified']['max_abs_law_deviation']:.2f} % (identified) in e: sag, finite bushing stiffness "
        f"and the continuum's quasi-static stretching are second-order here, except on the longest spans: for lambda >= "
        f"20 L_pitch the continuum lies above the chain by up to {100 * claim['kt0']['max_error_long_wave']:.2f} % "
        f"(a sign change the straight-chain law cannot give; it moves the sampled 1 % crossing below the law's). Its "
        f"source is sag, not discreteness: for {spot['pitches']} pitches, mode {spot['mode']}, e = "
        f"{100 * spot['e_quasi_static']:+.2f} % against the quasi-static continuum, {100 * spot['e_dynamic']:+.2f} % against "
        f"the dynamic-stretching continuum (longitudinal inertia), and {100 * spot['e_no_gravity']:+.3f} % with gravity "
        f"off (law {100 * spot['e_law']:+.3f} %). |e| is not monotonic near lambda = "
        f"L_pitch (for k_t = 0 the law peaks at {100 * law_peak:.1f} % at lambda = {law_peak_at:.2f} L_pitch and "
        f"returns to {100 * law_at_one:.1f} % at lambda = L_pitch), so a crossing is the lambda beyond which every "
        f"mode stays within the bound."
        + (f" Node-count mismatches (multibody mode not having n - 1 nodes): "
           f"{claim['kt0']['node_count_mismatches']} / {claim['identified']['node_count_mismatches']}."
           if claim["kt0"]["node_count_mismatches"] or claim["identified"]["node_count_mismatches"] else ""))
    results = {
        "lambda_over_pitch_at_error": {"kt0": m0, "identified": mi},
        "accuracy": {"dispersion_law_lambda_over_pitch_at_error": predicted, "claim": claim,
                     "claim_lambda_over_pitch": claim_ratio, "claim_error": claim_error,
                     "families": {k: dict(v) for k, v in families.items()}, "identified_source": note,
                     "pitch_counts": list(counts), "long_span_check": spot},
    }
    from continuum.shared.metrics import json_clean
    results["accuracy_errors"] = df.to_dict(orient="records")
    return StudyResult(KEY, TITLE, findings=findings, tables={"crossings": cross_df, "envelope": env_df},
                       figures={"error_vs_lambda": _figure(df, families, base, claim_ratio, claim_error)},
                       results=json_clean(results))


def envelope(df, families, tension_n, edges=ENVELOPE_EDGES):
    """Largest |e| per lambda/L_pitch bin and family, beside the law's |e| at the bin's lower edge.

    Bins are [edge_i, edge_i+1); the largest |e| of a bin is what a claim "within x % for
    lambda >= edge_i" has to beat there.
    """
    import pandas as pd

    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        row = {"lambda_over_pitch_from": lo, "lambda_over_pitch_to": hi}
        for name, fam in families.items():
            d = df[(df["family"] == name) & (df["lambda_over_pitch"] >= lo) & (df["lambda_over_pitch"] < hi)]
            row[f"modes_{name}"] = int(len(d))
            row[f"max_abs_error_{name}"] = float(np.abs(d["error"]).max()) if len(d) else float("nan")
            row[f"law_abs_error_at_from_{name}"] = float(abs(dl.predicted_error(
                lo, tension_n, fam["pitch_m"], fam["bending_stiffness_nm_per_rad"])))
        rows.append(row)
    return pd.DataFrame(rows)


def _figure(df, families, base, claim_ratio, claim_error):
    from comparisons.output import pyplot
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    grid = np.geomspace(1.0, max(80.0, float(df["lambda_over_pitch"].max())), 600)
    for (name, fam), color in zip(families.items(), ("C0", "C3")):
        d = df[df["family"] == name]
        label = "k_t = 0" if name == "kt0" else f"k_t = {fam['bending_stiffness_nm_per_rad']:.0f} N m/rad"
        ax.loglog(d["lambda_over_pitch"], np.maximum(np.abs(d["error"]), 1e-6), "o", ms=3, color=color,
                  mfc="none", label=f"exudyn chain vs continuum, {label}")
        law = dl.predicted_error(grid, base.static_tension_n, fam["pitch_m"], fam["bending_stiffness_nm_per_rad"])
        ax.loglog(grid, np.abs(law), "-", color=color, lw=1, label=f"dispersion law, {label}")
    for t in THRESHOLDS:
        ax.axhline(t, color="0.8", lw=0.7)
    ax.axvline(claim_ratio, color="k", ls="--", lw=0.8, label=f"paper: within {100 * claim_error:.0f} % for "
                                                              f"lambda >= {claim_ratio:g} L_pitch")
    ax.set_xlabel("lambda / L_pitch (lambda = L / n, distance between nodes)")
    ax.set_ylabel("|f_continuum / f_multibody - 1|")
    ax.set_ylim(1e-4, 1.0)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
