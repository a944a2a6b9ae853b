"""Study: circuit modes below 20 Hz, continuum (quasi-static and dynamic stretching) vs multibody.

Modes are paired by their shapes, not by their order: the modal assurance criterion (MAC) of the
pin-sampled shapes (V and U of every free span at the multibody's static pin positions, the
continuum evaluated at the same fractions of each span) is maximised by an assignment
(Hungarian algorithm) and a pair is accepted when MAC >= ``MAC_MIN``.  Modes without a partner
(e.g. the longitudinal mode of the upper run, which the quasi-static model does not have) are
listed as unmatched rows, never forced into pairs.

A third continuum column is the continuum fed with the multibody's own realised geometry (static
span chords and inclinations, plus the rotary inertia of the track wrapped on the wheels, which
eq (14) omits): its error against the multibody is the modelling error proper, the difference to
the nominal continuum is the geometry/inertia mismatch.  In the full (non-quick) report a pitch
refinement (pitch halved and quartered on the same geometry) shows where the multibody converges:
its pitch -> 0 limit (Richardson extrapolation with the observed order) is a continuous chain that
still carries the multibody's static tension distribution, longitudinal inertia and wrapped-track
inertia, so it lies a fraction of a percent from the quasi-static continuum of the same layout;
errors there use the report's convention e = f_continuum / f_multibody - 1.

Figures: ``frequencies`` (paired frequencies and errors), ``fig7_continuum`` and
``fig7_multibody`` (the paper's Fig 7: the first mode shapes drawn on the track geometry).

Like for like (issue 15, "boundary conditions like the continuum's", items 4-5):

* ``like_for_like`` table / results key ``circuit_like_for_like``: the ``--like multibody``
  continuum (the multibody's static geometry, wrapped inertias, wheel conditions:
  :func:`comparisons.realised.like_multibody`) against the multibody, first eight transverse
  modes, each within the dispersion law's discreteness at its lambda / L_pitch + 0.5 % (<= 2 %).
* ``longitudinal`` table / results key ``circuit_longitudinal``: the upper run's longitudinal
  mode.  The 9 % gap (continuum with rigid wheel contact 16.73 Hz against 15.31 Hz) is the
  compliance of the multibody's hold of the track on the wheels: a span end pitch is joined to the
  wrap arc by a joint bushing that carries the wrap pitch's half too, and the wrap pins are held by
  attachments of only 2 EA / l (a ladder of stiffness ~2.7 EA / l).  A 1-D longitudinal pitch-chain
  model of the multibody (same masses, bushings, attachments) gives 15.34 Hz against 15.31, so
  the roadwheels' wrap and the lower run's hold enter only through these attachments; stiffening
  the attachments 500x moves the multibody to 15.79 Hz.  The continuum given the holds' compliance
  (:attr:`continuum.circuit.SpanChain.contact_lengths_m`, computed from the multibody's pitch
  lengths and attachment factor, nothing fitted) gives 15.40 / 15.84 Hz: +0.6 / +0.3 %.
"""
from __future__ import annotations

import math

import numpy as np

KEY = "circuit"
TITLE = "Circuit modes: continuum vs multibody (below 20 Hz)"
FMAX_HZ = 20.0
MAC_MIN = 0.6


def mac_matrix(a, b) -> np.ndarray:
    """MAC_jk = |a_j . b_k|^2 / (|a_j|^2 |b_k|^2) for shape columns of ``a`` (n, p) and ``b`` (n, q)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    num = (a.T @ b) ** 2
    den = np.outer(np.sum(a * a, axis=0), np.sum(b * b, axis=0))
    return num / den


def pair_modes(mac: np.ndarray, mac_min: float = MAC_MIN) -> list:
    """Pairs (i, j) maximising the total MAC, keeping only pairs with MAC >= ``mac_min``."""
    from scipy.optimize import linear_sum_assignment
    rows, cols = linear_sum_assignment(-mac)
    return [(int(i), int(j)) for i, j in zip(rows, cols) if mac[i, j] >= mac_min]


def continuum_pin_shapes(cmodes, pin_shapes) -> np.ndarray:
    """Continuum shapes [V; U] at the multibody pins (same fraction of each span): (n_pins_total*2, k)."""
    blocks_v, blocks_u = [], []
    for span in range(1, 6):
        s_mb = np.asarray(pin_shapes[span][0])
        frac = s_mb / s_mb[-1]
        s = frac * cmodes.chain.spans[span - 1].length_m
        v = np.empty((len(s), cmodes.n_modes))
        u = np.empty_like(v)
        for m in range(cmodes.n_modes):
            u[:, m], v[:, m], _ = cmodes.fields(m, span, s)
        blocks_v.append(v)
        blocks_u.append(u)
    return np.vstack(blocks_v + blocks_u)


def multibody_pin_shapes(mmodes) -> np.ndarray:
    """Multibody shapes [V; U] at the pins of the free spans: (n_pins_total*2, k)."""
    v = [np.asarray(mmodes.pin_shapes[s][2]) for s in range(1, 6)]
    u = [np.asarray(mmodes.pin_shapes[s][1]) for s in range(1, 6)]
    return np.vstack(v + u)


def subspace_mac(a, b) -> float:
    """Mean squared cosine of the principal angles between the column spaces of ``a`` and ``b``.

    For one column each it is the MAC; for clusters of near-double modes (whose individual shapes
    mix differently in two models) it measures whether the two models span the same subspace.
    """
    qa, _ = np.linalg.qr(np.asarray(a, dtype=float))
    qb, _ = np.linalg.qr(np.asarray(b, dtype=float))
    sv = np.linalg.svd(qa.T @ qb, compute_uv=False)
    return float(np.mean(sv ** 2))


def _clusters(freqs, members, rel_gap):
    """Groups of ``members`` (indices into freqs) whose neighbouring frequencies differ < rel_gap."""
    out = []
    for j in sorted(members, key=lambda k: freqs[k]):
        if out and freqs[j] / freqs[out[-1][-1]] - 1.0 < rel_gap:
            out[-1].append(j)
        else:
            out.append([j])
    return out


def compare(cmodes, mmodes, cluster_gap: float = 0.03, window: float = 0.05) -> tuple:
    """Pair one continuum mode set with the multibody modes by shape.

    Returns ``(pairs, mac, how)``: pairs (i_continuum, j_multibody), the MAC matrix, and per pair
    ``"mac"`` (individual shapes, MAC >= MAC_MIN) or ``"subspace"`` (a cluster of near-double
    modes, within ``cluster_gap`` of each other, spanning the same subspace as the same number of
    unpaired continuum modes within ``window`` in frequency: subspace MAC >= MAC_MIN; paired in
    frequency order, the pair's MAC entry is the cluster's subspace MAC).
    """
    xc = continuum_pin_shapes(cmodes, mmodes.pin_shapes)
    xm = multibody_pin_shapes(mmodes)
    mac = mac_matrix(xc, xm)
    pairs = pair_modes(mac)
    how = {p: "mac" for p in pairs}
    fc, fm = np.asarray(cmodes.frequencies_hz), np.asarray(mmodes.frequencies_hz)
    free_c = set(range(len(fc))) - {i for i, _ in pairs}
    free_m = set(range(len(fm))) - {j for _, j in pairs}
    for cluster in _clusters(fm, free_m, cluster_gap):
        lo, hi = fm[cluster[0]] * (1 - window), fm[cluster[-1]] * (1 + window)
        cand = sorted((i for i in free_c if lo <= fc[i] <= hi), key=lambda i: fc[i])
        if len(cand) != len(cluster) or len(cluster) < 2:
            continue
        value = subspace_mac(xc[:, cand], xm[:, cluster])
        if value >= MAC_MIN:
            for i, j in zip(cand, cluster):
                pairs.append((i, j))
                how[(i, j)] = "subspace"
                mac[i, j] = value
            free_c -= set(cand)
    return pairs, mac, how


def comparison_table(cm_sets: dict, mmodes):
    """One row per multibody mode (+ unmatched continuum modes) with every continuum variant."""
    import pandas as pd
    rows = [{"multibody_hz": float(f), "kind": k, "dominant_span": int(d)}
            for f, k, d in zip(mmodes.frequencies_hz, mmodes.kinds, mmodes.dominant_span)]
    extra = []
    for label, cm in cm_sets.items():
        pairs, mac, how = compare(cm, mmodes)
        matched = {j: i for i, j in pairs}
        for j, row in enumerate(rows):
            i = matched.get(j)
            row[f"{label}_hz"] = float(cm.frequencies_hz[i]) if i is not None else math.nan
            row[f"{label}_error"] = (float(cm.frequencies_hz[i] / row["multibody_hz"] - 1.0)
                                     if i is not None else math.nan)
            row[f"{label}_mac"] = float(mac[i, j]) if i is not None else math.nan
            row[f"{label}_pairing"] = how[(i, j)] if i is not None else "unmatched"
            if i is None:  # say how close the nearest-shape candidate came
                row[f"{label}_best_mac"] = float(mac[:, j].max()) if mac.shape[0] else math.nan
            if i is not None and label == "continuum":
                row["continuum_kind"] = cm.kind[i]
                row["continuum_dominant_span"] = int(cm.dominant_span[i])
        for i in sorted(set(range(cm.n_modes)) - set(matched.values())):
            extra.append({"multibody_hz": math.nan, "kind": cm.kind[i], "dominant_span": int(cm.dominant_span[i]),
                          "unmatched_model": label, f"{label}_hz": float(cm.frequencies_hz[i])})
    df = pd.DataFrame(rows + extra)
    return df


# ----------------------------------------------------------------------------- like for like (issue 15 item 4)
#: The like-for-like check: the first ``LIKE_MODES`` transverse modes, allowance = the dispersion
#: law's discreteness at the mode's lambda / L_pitch + ``LIKE_MARGIN``, never more than ``LIKE_CAP``.
LIKE_MODES = 8
LIKE_MARGIN = 0.005
LIKE_CAP = 0.02


def like_for_like_table(cmodes, mmodes, model):
    """The first :data:`LIKE_MODES` transverse modes of the ``--like multibody`` continuum against
    the multibody circuit, paired by shape (:func:`compare`: both sampled at the multibody's static
    pin stations of every free span, the continuum at the same chord fractions of its realised spans).

    Per pair: lambda = c / (2 f) of the dominant span (c = sqrt(T / rho) with that span's static
    tension, f the continuum frequency: the string's node distance at that frequency), its ratio to
    the span's pitch, the discreteness e_d the dispersion law predicts for it
    (:func:`comparisons.dispersion_law.predicted_error`, the multibody's k_t), the allowance
    min(|e_d| + LIKE_MARGIN, LIKE_CAP) and the error e = f_c / f_mb - 1.  ``passed`` when the pair
    exists (both modes among the first LIKE_MODES transverse of their model) and |e| <= allowance.
    """
    import pandas as pd
    from comparisons.dispersion_law import predicted_error
    from multibody import circuit as mc
    pairs, mac, how = compare(cmodes, mmodes)
    to_mb = dict(pairs)
    c_tr = [i for i, k in enumerate(cmodes.kind) if k == "transverse"][:LIKE_MODES]
    m_tr = [j for j, k in enumerate(mmodes.kinds) if k == "transverse"][:LIKE_MODES]
    rho = model.circuit.track.density_kg_per_m
    kt = model.chains[0].bushing.bending_stiffness_nm_per_rad
    xc = continuum_pin_shapes(cmodes, mmodes.pin_shapes)
    xm = multibody_pin_shapes(mmodes)
    fm_all = np.asarray(mmodes.frequencies_hz)
    rows = []
    for n, i in enumerate(c_tr, 1):
        j = to_mb.get(i)
        cluster_mac = math.nan
        if j is not None:   # near-double modes (within 1 %) mix differently: their common subspace
            group = [(a, b) for a, b in pairs if abs(fm_all[b] / fm_all[j] - 1.0) < 0.01]
            cluster_mac = subspace_mac(xc[:, [a for a, _ in group]], xm[:, [b for _, b in group]])
        span = int(cmodes.dominant_span[i])
        seg = model.segments[mc.SEGMENTS.index(f"span{span}")]
        tension = float(model.static.mean_tension_n[span - 1])
        fc = float(cmodes.frequencies_hz[i])
        lam = math.sqrt(tension / rho) / (2.0 * fc)
        ratio = lam / seg.loaded_pitch_m
        disc = float(predicted_error(max(ratio, 1.0), tension, seg.loaded_pitch_m, kt))
        allowance = min(abs(disc) + LIKE_MARGIN, LIKE_CAP)
        fm = float(mmodes.frequencies_hz[j]) if j is not None else math.nan
        err = fc / fm - 1.0 if j is not None else math.nan
        rows.append({"mode": n, "continuum_hz": fc, "multibody_hz": fm, "multibody_mode": (j + 1) if j is not None else None,
                     "mac": float(mac[i, j]) if j is not None else math.nan,
                     "pairing": how[(i, j)] if j is not None else "unmatched",
                     "cluster_subspace_mac": cluster_mac, "dominant_span": span, "pitch_m": float(seg.loaded_pitch_m),
                     "lambda_over_pitch": ratio, "discreteness": disc, "allowance": allowance, "error": err,
                     "passed": bool(j is not None and j in m_tr and abs(err) <= allowance)})
    return pd.DataFrame(rows)


def like_multibody_modes(fmax_hz: float = FMAX_HZ, stretching: str = "quasi-static", circuit=None):
    """The ``--like multibody`` continuum circuit modes (``trackvib modes --model continuum --case
    circuit --like multibody``)."""
    from comparisons import cases
    from comparisons.realised import like_multibody
    from continuum.corrections import corrected_circuit_modes
    circuit = cases.circuit() if circuit is None else circuit
    cs, realised = like_multibody(circuit)
    return corrected_circuit_modes(circuit, fmax_hz, cs, realised, stretching)


# ----------------------------------------------------------------------------- the longitudinal mode (item 5)
#: Attachment stiffness factor of the "stiff hold" experiment (x EA / l_wrap; the default is 2).
STIFF_ATTACHMENT_FACTOR = 1000.0
LONGITUDINAL_TOLERANCE = 0.02


def _longitudinal_hz(freqs, kinds) -> float:
    f = [float(x) for x, k in zip(freqs, kinds) if k == "longitudinal"]
    return f[0] if f else math.nan


def longitudinal_table(mmodes=None, circuit=None):
    """The upper run's longitudinal mode, like for like: which difference owns the continuum-multibody gap.

    Controlled experiments (nothing fitted): the multibody with its default wheel holds and with
    attachments ``STIFF_ATTACHMENT_FACTOR`` x stiffer; the dynamic-stretching continuum of the paper,
    with the realised geometry and wrapped inertias (rigid wheel contact), and with the compliance of
    the multibody's wheel holds of each multibody variant (:func:`comparisons.realised.contact_lengths_m`:
    the joint bushing's wrap half plus the attachment ladder, per span end).  ``error`` is against the
    multibody variant named in ``against``.
    """
    import pandas as pd
    from comparisons import cases
    from comparisons.realised import like_multibody
    from continuum.corrections import corrected_circuit_modes
    from continuum.modes import circuit_modes
    from multibody import circuit as mc
    circuit = cases.circuit() if circuit is None else circuit
    if mmodes is None:
        mmodes = mc.circuit_modes(circuit, None, FMAX_HZ)
    stiff_opts = mc.CircuitOptions(attachment_stiffness_factor=STIFF_ATTACHMENT_FACTOR)
    stiff = mc.circuit_modes(circuit, stiff_opts, FMAX_HZ)
    mb = {"default": _longitudinal_hz(mmodes.frequencies_hz, mmodes.kinds),
          "stiff": _longitudinal_hz(stiff.frequencies_hz, stiff.kinds)}
    rows = [{"model": "multibody", "variant": "default wheel holds (attachments 2 EA/l)", "against": "default",
             "frequency_hz": mb["default"]},
            {"model": "multibody", "variant": f"wheel holds x{STIFF_ATTACHMENT_FACTOR / 2:g} stiffer",
             "against": "stiff", "frequency_hz": mb["stiff"]}]

    def cont(label, against, cs=None, realised=None, params=circuit):
        m = (corrected_circuit_modes(params, FMAX_HZ, cs, realised, "dynamic") if cs
             else circuit_modes(params, FMAX_HZ, "dynamic"))
        rows.append({"model": "continuum", "variant": label, "against": against,
                     "frequency_hz": _longitudinal_hz(m.frequencies_hz, m.kind)})

    cont("paper (nominal geometry, Table-3 inertias)", "default")
    cs, rigid = like_multibody(circuit, contact=False)
    cont("realised geometry + wrapped inertia, rigid wheel contact", "default", cs, rigid)
    cs, real = like_multibody(circuit)
    cont("--like multibody (+ compliance of the default wheel holds)", "default", cs, real)
    cs, real_stiff = like_multibody(circuit, options=stiff_opts)
    cont("realised + compliance of the stiff wheel holds", "stiff", cs, real_stiff)
    df = pd.DataFrame(rows)
    df["error"] = [r["frequency_hz"] / mb[r["against"]] - 1.0 for r in rows]
    df["within_tolerance"] = [bool(abs(e) <= LONGITUDINAL_TOLERANCE) for e in df["error"]]
    # one number per cell (issue 17): the largest and the mean extra contact length of the holds
    extra = [None, None, None, None, np.asarray(real.contact_lengths_m, float),
             np.asarray(real_stiff.contact_lengths_m, float)]
    df["contact_length_max_m"] = [None if c is None else float(c.max()) for c in extra]
    df["contact_length_mean_m"] = [None if c is None else float(c[c > 0].mean()) for c in extra]
    return df


def rest_statics_table(model, static):
    """Rest statics like for like: the multibody circuit and the running track (seats and contact)
    against the funicular law of their own end-pin chords and tensions (:mod:`multibody.rest_sag`),
    one row per model and span, with ``tension_vs_circuit_fraction`` (the span tension over the
    circuit's, minus 1)."""
    import pandas as pd
    from multibody import running as rn
    from multibody.rest_sag import circuit_rest_sags, running_rest_sags
    frames = [circuit_rest_sags(model, static)]
    for engagement in ("seats", "contact"):
        track = rn.build_running_track(params=rn.load_running_parameters().replace(engagement=engagement))
        frames.append(running_rest_sags(track))
    df = pd.concat(frames, ignore_index=True)
    circuit_tension = df[df["model"] == "circuit"].set_index("span")["tension_n"]
    df["tension_vs_circuit_fraction"] = df["tension_n"] / df["span"].map(circuit_tension) - 1.0
    return df


def rest_statics_text(rest) -> str:
    """One finding sentence on :func:`rest_statics_table`."""
    run = rest[rest["model"] != "circuit"]
    upper = run[run["span"] < 5]["tension_vs_circuit_fraction"].abs().max()
    s5 = run[run["span"] == 5].set_index("model")["tension_vs_circuit_fraction"]
    return (f" Rest statics like for like (`multibody.rest_sag`): every model's free pins lie within "
            f"{1e6 * rest['max_pin_deviation_m'].max():.0f} um of the funicular law w cos(theta) x (L - x) / (2 T) "
            f"of its own end-pin chord and tension (station error at most "
            f"{100 * rest['station_error_fraction'].abs().max():.2f} %); the running track carries the circuit's "
            f"tension within {100 * upper:.1f} % in spans 1-4, span 5 "
            + " / ".join(f"{100 * v:+.1f} % ({m.split('(')[-1].rstrip(')')})" for m, v in s5.items())
            + " (a pin-polygon corner where the track meets the frictionless ground at rest, benchmarks/README.md "
            "\"rest statics\").")


def _refinement_case(pitches):
    """Module-level (picklable) worker: multibody circuit frequencies for one pitch count."""
    from multibody import circuit as mc
    m = mc.circuit_modes(options=mc.CircuitOptions(pitches=pitches), fmax_hz=12.0)
    return [float(f) for f in m.frequencies_hz]


def run(ctx):
    from comparisons import cases
    from comparisons.report import StudyResult
    from multibody import circuit as mc
    from continuum.shared.sweep import run_cases
    from continuum.modes import circuit_modes

    model = mc.build_circuit()
    static = mc.solve_static(model)
    mmodes = mc.modes(model, FMAX_HZ)
    nominal = cases.circuit()
    equivalent = mc.equivalent_circuit_parameters(model, geometry="static")
    cm_sets = {
        "continuum": circuit_modes(nominal, FMAX_HZ, "quasi-static"),
        "continuum_dynamic": circuit_modes(nominal, FMAX_HZ, "dynamic"),
        "continuum_equivalent": circuit_modes(equivalent, FMAX_HZ, "quasi-static"),
        "continuum_equivalent_dynamic": circuit_modes(equivalent, FMAX_HZ, "dynamic"),
    }
    df = comparison_table(cm_sets, mmodes)
    like = like_for_like_table(like_multibody_modes(FMAX_HZ), mmodes, model)
    longi = longitudinal_table(mmodes, nominal)
    rest = rest_statics_table(model, static)
    tables = {"modes": df, "static": static.to_frame(), "like_for_like": like, "longitudinal": longi,
              "rest_statics": rest}
    figures = {"frequencies": _figure(df)}
    figures.update(_figures_fig7(cm_sets["continuum"], model, mmodes))

    matched = df[np.isfinite(df["multibody_hz"]) & np.isfinite(df["continuum_hz"])]
    unmatched = df[~np.isfinite(df["multibody_hz"]) | ~np.isfinite(df["continuum_hz"])]
    max_err = float(np.nanmax(np.abs(matched["continuum_error"]))) if len(matched) else math.nan
    max_err_eq = float(np.nanmax(np.abs(df["continuum_equivalent_error"])))
    findings = (
        f"The multibody circuit ({mmodes.pitches} pitches, static tension "
        f"{min(static.mean_tension_n):.0f}–{max(static.mean_tension_n):.0f} N over the spans) has "
        f"{len(mmodes.frequencies_hz)} modes below {FMAX_HZ:g} Hz; the quasi-static continuum has "
        f"{cm_sets['continuum'].n_modes}, the dynamic-stretching continuum {cm_sets['continuum_dynamic'].n_modes}. "
        f"Fundamental: continuum {cm_sets['continuum'].frequencies_hz[0]:.3f} Hz (span "
        f"{cm_sets['continuum'].dominant_span[0]}), multibody {mmodes.frequencies_hz[0]:.3f} Hz (span "
        f"{mmodes.dominant_span[0]}). {len(matched)} multibody modes pair by shape with a quasi-static continuum mode (MAC >= {MAC_MIN}, near-double clusters by subspace MAC); the largest "
        f"|error| of a paired quasi-static continuum mode is {100 * max_err:.1f} %, and "
        f"{100 * max_err_eq:.1f} % for the continuum fed with the multibody's realised geometry and the "
        f"wrapped-track inertia. Longitudinal mode of the upper run: multibody "
        f"{_first_longitudinal(mmodes.frequencies_hz, mmodes.kinds)}, dynamic-stretching continuum "
        f"{_first_longitudinal(cm_sets['continuum_dynamic'].frequencies_hz, cm_sets['continuum_dynamic'].kind)} "
        f"(with the wrapped-track inertia and realised geometry "
        f"{_first_longitudinal(cm_sets['continuum_equivalent_dynamic'].frequencies_hz, cm_sets['continuum_equivalent_dynamic'].kind)}); "
        f"the quasi-static model has none. Unmatched modes: {_describe_unmatched(unmatched)}."
    )
    n_pass = int(like["passed"].sum())
    findings += (f" Like for like (`modes --model continuum --case circuit --like multibody`: the multibody's "
                 f"static geometry, wrapped inertias, same wheel conditions): {n_pass} of {len(like)} first "
                 f"transverse modes pair by MAC (min {np.nanmin(like['mac']):.3f}) within the dispersion law's "
                 f"discreteness + {100 * LIKE_MARGIN:g} % (capped at {100 * LIKE_CAP:g} %); errors "
                 + ", ".join(f"{100 * e:+.2f}" for e in like["error"]) + " %.")
    lf = longi.set_index("variant")["frequency_hz"]
    le = longi.set_index("variant")["error"]
    findings += (f" Longitudinal mode like for like: multibody {lf.iloc[0]:.2f} Hz; the continuum with the realised "
                 f"geometry and wrapped inertia but rigid wheel contact {lf.iloc[3]:.2f} Hz ({100 * le.iloc[3]:+.1f} %); "
                 f"the gap is owned by the compliance of the multibody's hold of the track on the wheels "
                 f"(each span end: half a joint bushing of the wrap pitch plus the attachment ladder, "
                 f"{100 * (lf.iloc[1] / lf.iloc[0] - 1):+.1f} % in the multibody when the attachments are made "
                 f"{STIFF_ATTACHMENT_FACTOR / 2:g}x stiffer): with it the continuum gives {lf.iloc[4]:.2f} Hz "
                 f"({100 * le.iloc[4]:+.2f} %), {lf.iloc[5]:.2f} Hz against the stiff-hold multibody "
                 f"({100 * le.iloc[5]:+.2f} %).")
    findings += rest_statics_text(rest)
    rows = [dict(_json_row(r), continuum_hz=_finite(r.get("continuum_hz")), mac=_finite(r.get("continuum_mac")))
            for r in df.to_dict("records")]
    results = {"circuit": rows,
               "circuit_static_tension_n": [float(t) for t in static.mean_tension_n],
               "circuit_static_sag_m": [float(s) for s in static.midspan_sag_m],
               "circuit_like_for_like": [_json_row(r) for r in like.to_dict("records")],
               "circuit_longitudinal": [_json_row(r) for r in longi.to_dict("records")],
               "circuit_rest_statics": [_json_row(r) for r in rest.to_dict("records")]}

    if not ctx.quick:
        pitch_counts = [mmodes.pitches, 2 * mmodes.pitches, 4 * mmodes.pitches]
        freqs = run_cases(_refinement_case, pitch_counts, ctx.sweeper, desc="circuit refinement")
        layout = circuit_modes(mc.equivalent_circuit_parameters(geometry="layout"), 12.0)
        ref_df = _refinement_table(pitch_counts, freqs, layout.frequencies_hz,
                                   cm_sets["continuum"].frequencies_hz)
        tables["refinement"] = ref_df
        results["circuit_refinement"] = [_json_row(r) for r in ref_df.to_dict("records")]
        lim = ref_df["limit_error"].to_numpy()
        lim = lim[np.isfinite(lim)]
        findings += (f" Pitch refinement ({pitch_counts[0]}, {pitch_counts[1]}, {pitch_counts[2]} pitches on the same "
                     "layout): the multibody frequencies converge with observed order "
                     + ", ".join(f"{o:.2f}" for o in ref_df["observed_order"] if np.isfinite(o))
                     + " to their pitch -> 0 limit (Richardson extrapolation), not to the continuum: against the "
                     f"limit the quasi-static continuum of the same layout (fundamental "
                     f"{layout.frequencies_hz[0]:.3f} Hz; the nominal continuum's is "
                     f"{cm_sets['continuum'].frequencies_hz[0]:.3f} Hz, the layout differs slightly) keeps e = "
                     + (f"{100 * lim.min():+.2f} % to {100 * lim.max():+.2f} %" if lim.size else "n/a")
                     + " (e = f_continuum / f_multibody - 1, per mode in table refinement): a chain with vanishing "
                     "pitch still has the multibody's span-to-span static tension differences, its longitudinal "
                     "inertia and the track wrapped on the wheels, which the quasi-static continuum of eq (14) "
                     "does not, so refinement removes the discreteness error only.")
    settings = [
        f"multibody: {mmodes.pitches} pitches of the circuit (pitch {cases.circuit().track.pitch_length_m:g} m), "
        f"bushing bending stiffness k_t = {_kt(model):g} N m/rad (the circuit default, not the Table 1 "
        "identified value), static equilibrium under gravity tensioned to P0, realised geometry from the statics",
        f"continuum: the paper's quasi-static model on the nominal geometry of data/ (P0 = "
        f"{cases.circuit().static_tension_n:g} N uniform); 'dynamic stretching' keeps the longitudinal inertia; "
        "'multibody geometry' = the continuum fed with the multibody's static chords, inclinations and "
        "wrapped-track inertia",
        "undamped natural frequencies (no damping enters this section); modes paired by shape (MAC >= "
        f"{MAC_MIN}), e = f_continuum / f_multibody - 1",
    ]
    summary = (f"The paper's continuum reproduces the multibody circuit frequencies below {FMAX_HZ:g} Hz within "
               f"{100 * max_err:.1f} % (fundamental {cm_sets['continuum'].frequencies_hz[0]:.3f} Hz vs "
               f"{mmodes.frequencies_hz[0]:.3f} Hz, both localised in span {mmodes.dominant_span[0]}). "
               f"The one multibody mode it lacks is the longitudinal mode of the upper run "
               f"({_first_longitudinal(mmodes.frequencies_hz, mmodes.kinds)}), which only the dynamic-stretching "
               "continuum has. Figure fig7 draws the first modes of both models on the track.")
    captions = {
        "frequencies": "Left: each paired continuum frequency against the multibody frequency (on the dotted "
                       "diagonal = equal). Right: the error e = f_continuum / f_multibody − 1 in %, per continuum "
                       "variant. Look at how close to 0 the points stay: all paired modes within a few percent.",
        "fig7_continuum": "Paper's Fig 7, continuum: the first four circuit modes drawn on the track geometry "
                          "(peak displacement scaled; each span a colour). Look at which span moves: the fundamental "
                          "is localised in span 3, the next modes in the other long spans.",
        "fig7_multibody": "Paper's Fig 7, multibody: the first four circuit modes of the exudyn chain, transverse "
                          "pin motion drawn on its static upper run (scaled). Look at which span moves in each "
                          "mode and compare with the continuum figure: the same spans move in the same order.",
    }
    return StudyResult(KEY, TITLE, summary=summary, findings=findings, tables=tables, figures=figures,
                       results=results, settings=settings, captions=captions)


def _kt(model) -> float:
    try:
        return float(model.chains[0].bushing.bending_stiffness_nm_per_rad)
    except (AttributeError, IndexError):
        return float("nan")


def _figures_fig7(cmodes, model, mmodes, n=4) -> dict:
    """Fig 7 analogues of both models (first ``n`` modes on the track geometry)."""
    from comparisons.commands.circuit_multibody import modes_result, plot_modes
    from continuum.plots import plot_circuit_modes

    out = {"fig7_continuum": plot_circuit_modes(cmodes, n=n)}
    out["fig7_multibody"] = plot_modes(modes_result(model, mmodes, FMAX_HZ), max_modes=n)
    return out


def _first_longitudinal(freqs, kinds) -> str:
    f = [float(x) for x, k in zip(freqs, kinds) if k == "longitudinal"]
    return f"{f[0]:.2f} Hz" if f else "none below the band edge"


def _describe_unmatched(df) -> str:
    parts = []
    for r in df.to_dict("records"):
        if np.isfinite(r["multibody_hz"]):
            parts.append(f"{r['kind']} {r['multibody_hz']:.2f} Hz (multibody only)")
        else:
            label = r["unmatched_model"]
            parts.append(f"{r['kind']} {r[label + '_hz']:.2f} Hz (only in {label})")
    return ", ".join(parts) or "none"


def _refinement_table(pitch_counts, freqs, continuum_hz, nominal_hz=None):
    """Per mode: multibody frequencies at the pitch counts, the continuum of the same layout, the
    errors e = f_continuum / f_multibody - 1 (the report's convention), the observed order of
    convergence and the Richardson limit of the multibody (pitch -> 0) with the continuum's error
    against it."""
    import pandas as pd
    n = min(min(len(f) for f in freqs), len(continuum_hz))
    rows = []
    for m in range(n):
        fs = [f[m] for f in freqs]
        d1, d2 = fs[1] - fs[0], fs[2] - fs[1]
        order = math.log2(abs(d1) / abs(d2)) if abs(d1) > 0 and abs(d2) > 0 else math.nan
        p = order if np.isfinite(order) and order > 0.5 else 2.0
        limit = fs[2] + d2 / (2.0 ** p - 1.0)
        row = {"mode": m + 1, "continuum_layout_hz": float(continuum_hz[m])}
        if nominal_hz is not None and m < len(nominal_hz):
            row["continuum_nominal_hz"] = float(nominal_hz[m])
        for pc, f in zip(pitch_counts, fs):
            row[f"multibody_{pc}_hz"] = f
            row[f"error_{pc}"] = continuum_hz[m] / f - 1.0
        row["observed_order"] = order
        row["multibody_limit_hz"] = limit
        row["limit_error"] = continuum_hz[m] / limit - 1.0
        rows.append(row)
    return pd.DataFrame(rows)


def _finite(v):
    return float(v) if v is not None and np.isfinite(v) else None


def _json_row(r: dict) -> dict:
    out = {}
    for k, v in r.items():
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        elif isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out


#: Legend words of the continuum variants (column prefixes of the modes table).
LEGEND = {"continuum": "continuum (paper: quasi-static, nominal geometry)",
          "continuum_dynamic": "continuum, dynamic stretching",
          "continuum_equivalent": "continuum on the multibody's geometry",
          "continuum_equivalent_dynamic": "continuum on the multibody's geometry, dynamic stretching"}


def _figure(df):
    from comparisons.output import pyplot
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    mb = df["multibody_hz"]
    for label, marker in (("continuum", "o"), ("continuum_dynamic", "s"), ("continuum_equivalent", "^"),
                          ("continuum_equivalent_dynamic", "v")):
        a1.plot(mb, df[f"{label}_hz"], marker, label=LEGEND[label], alpha=0.8)
        a2.plot(mb, 100 * df[f"{label}_error"], marker, label=LEGEND[label], alpha=0.8)
    lim = [0, FMAX_HZ]
    a1.plot(lim, lim, "k:", lw=1)
    a1.set_xlabel("multibody frequency (Hz)")
    a1.set_ylabel("continuum frequency (Hz)")
    a1.legend(fontsize=7)
    a2.axhline(0, color="k", lw=0.8)
    a2.set_xlabel("multibody frequency (Hz)")
    a2.set_ylabel("error e = f_continuum / f_multibody − 1 (%)")
    a2.set_title("paired modes (MAC >= %.1f)" % MAC_MIN)
    fig.tight_layout()
    return fig
