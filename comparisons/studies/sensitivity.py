"""Study "Sensitivity": tornado table of the headline numbers to the inferred inputs.

The paper leaves several inputs unstated (paper-notes: "must be inferred"); this study moves each
one over its plausible range, all others at their ``data/`` values, and records every headline
number at the low end, nominal and high end:

======================  ===================================================  =====================
input                   range                                                 enters
======================  ===================================================  =====================
pitch length            0.98 / 1.02 x the inferred 0.197 m                    polygonal amplitude
                                                                              (A11), frequency (23)
                                                                              and phases; the
                                                                              dispersion law
test-span length        0.95 / 1.05 x the inferred 1.5565 m (pitch L/7)       test span, both models
span inclinations       -2 / +2 deg added to every span                       continuum curvature
                                                                              K = rho g cos(theta)/P0
bushing bending k_t     0 / the Table 1 identified value (nominal: data/,     multibody, the law
                        0 = pinned)
modal damping           0.03 / 0.07 (nominal 0.05)                            forced responses
======================  ===================================================  =====================

Headline numbers: the circuit fundamental (continuum and multibody), the span-3 Fig 8 peak
(continuum and multibody), the Fig 9 span-5 resonant amplitude and the bump-course span-3 peak
(continuum), the test-span errors e_n = f_continuum / f_multibody - 1 of f1-f4, and
lambda / L_pitch at 10 % error from the dispersion law (:mod:`comparisons.dispersion_law`).  An
input that does not enter an output's model (e.g. the pitch in the continuum circuit modes, or
damping in an undamped natural frequency) is listed once with equal values and the note
"does not enter": that zero is a property of the model, not a measurement.  The multibody
circuit's geometry (pitch, inclinations) is solved from ``data/geometry.toml`` with an integer
pitch count, so pitch and inclination are not varied there.  Independent exudyn cases run
through ``ctx.sweeper``.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from comparisons import cases
from continuum.shared import params
from continuum.shared.errors import TrackvibError
from continuum.shared.metrics import json_clean, refined_peak

KEY = "sensitivity"
TITLE = "Sensitivity of the headline numbers to the inferred inputs (tornado)"

PITCH_FRACTION = 0.02
TEST_SPAN_FRACTION = 0.05
INCLINATION_DEG = 2.0
DAMPING_RANGE = (0.03, 0.07)
#: Fine grid around the circuit fundamental for the span-3 Fig 8 peak, Hz.
FIG8_PEAK_BAND_HZ = (3.0, 4.4)
FIG8_PEAK_POINTS = 281
FIG9_POINTS = {True: 261, False: 651}
CONTINUUM_MODES = cases.continuum_modes()
NOT_IN_MODEL = "does not enter"


# ----------------------------------------------------------------------------- exudyn cases (workers)
def multibody_circuit_case(case: dict) -> dict:
    """Multibody circuit fundamental and span-3 Fig 8 peak for several damping ratios (one k_t).

    Module-level and picklable; the exudyn model is built here.  Returns ``fundamental_hz``,
    ``span3_peak_m`` {damping: m}, or ``{"error": message}``.
    """
    from multibody import circuit as cc
    from multibody import circuit_response as cr
    from multibody import linear as li

    try:
        model = cc.build_circuit(options=cc.CircuitOptions(bending_stiffness_nm_per_rad=case["bending_stiffness_nm_per_rad"]))
        cc.solve_static(model)
        system = cc.linearize(model)
        modes = li.linear_modes(system)
        low = cc.modes(model, 20.0, system)
        f = np.linspace(*case["band_hz"], case["points"])
        u = cr.input_vector(model, system, "front-roadwheel", "longitudinal", case["amplitude_m"])
        peaks = {}
        for zeta in case["dampings"]:
            disp = cr.modal_displacement(system, modes, f, u, zeta)
            v3 = np.abs(np.asarray(cc.midspan_transverse(model, 3, disp.T)))
            peaks[zeta] = refined_peak(f, v3)[1]
    except TrackvibError as exc:
        return {"error": f"multibody circuit failed: {exc}"}
    return {"fundamental_hz": float(low.frequencies_hz[0]), "span3_peak_m": peaks}


def test_span_case(case: dict) -> dict:
    """Continuum vs multibody test-span frequencies (f1-f4) at one span length and k_t."""
    from comparisons.studies import accuracy

    base = params.load_test_span()
    length = case["span_length_m"]
    out = accuracy.span_errors(accuracy.span_case(base.pitches, length / base.pitches,
                                                  case["bending_stiffness_nm_per_rad"]))
    return {"error": out["error"][:4], "multibody_hz": out["multibody_hz"][:4], "continuum_hz": out["continuum_hz"][:4]}


test_span_case.__test__ = False  # not a pytest test


def dispatch(case: dict) -> dict:
    """One sweeper entry point for the independent exudyn cases of this study."""
    if case["kind"] == "circuit":
        return multibody_circuit_case(case)
    return test_span_case(case)


# ----------------------------------------------------------------------------- continuum headlines
def continuum_headlines(circuit, zeta, pitch_m, quick, hist=None) -> dict:
    """Continuum headline numbers for one parameter set.

    Returns ``fundamental_hz``, ``fig8_span3_peak_m``, ``fig9_span5_peak_m`` and (with ``hist``)
    ``bump_span3_peak_m``.
    """
    from comparisons.studies.forced import continuum_bump
    from continuum import forcing

    fig8 = cases.fig8()
    fig9 = cases.fig9()
    model = forcing.model_for(circuit, CONTINUUM_MODES, zeta)
    f1 = float(model.frequencies_rad_s[0] / (2 * np.pi))
    f = np.linspace(*FIG8_PEAK_BAND_HZ, FIG8_PEAK_POINTS)
    b = forcing.harmonic_input_index("front-roadwheel", "longitudinal")
    v3 = np.abs(model.frequency_response(f, "viscous")[:, 2, b]) * fig8.amplitude_m
    base_sites = forcing.polygonal_sites_from_geometry()
    sites = forcing.PolygonalSites(base_sites.radius_m, base_sites.distance_m, float(pitch_m))
    v_mph = np.linspace(cases.fig9_study_speed_min_mph(), fig9.speed_max_mph, FIG9_POINTS[bool(quick)])
    a5 = np.abs(model.harmonic_amplitudes(v_mph * params.MPH / pitch_m, forcing.polygonal_phasors(sites))[:, 4])
    out = {"fundamental_hz": f1, "fig8_span3_peak_m": refined_peak(f, v3)[1],
           "fig9_span5_peak_m": refined_peak(v_mph, a5)[1]}
    if hist is not None:
        r = continuum_bump(circuit, hist, CONTINUUM_MODES, zeta, sites=sites, model=model)
        out["bump_span3_peak_m"] = float(np.abs(r.midspan_transverse_m[2]).max())
    return out


def identified_bending_stiffness(ctx) -> tuple:
    """(k_t N m/rad, source note): from the Table 1 study's results when it ran, else identified here."""
    res = ctx.results.get("table1") if ctx is not None else None
    if res is not None and not getattr(res, "missing", None) and \
            "identified_bending_stiffness_nm_per_rad" in getattr(res, "results", {}):
        return float(res.results["identified_bending_stiffness_nm_per_rad"]), "Table 1 study of this report"
    from comparisons.studies import table1
    ident = table1.identify(table1.measured_table1(), table1.measurement_sigmas())
    return float(ident.bending_stiffness_nm_per_rad), "identified here (the Table 1 study did not run)"


# ----------------------------------------------------------------------------- the study
def _row(inp, low, high, output, lo, nom, hi, model, note=""):
    return {"input": inp, "low": low, "high": high, "output": output, "value_low": lo, "value_nominal": nom,
            "value_high": hi, "model": model, "note": note}


@dataclasses.dataclass
class _Nominal:
    """The nominal inputs of the study (data/ values and the identified k_t)."""

    circuit: object
    zeta: float
    pitch_m: float
    span: object
    kt_nm_per_rad: float
    kt_identified_nm_per_rad: float
    kt_source: str

    @property
    def span_length_m(self) -> float:
        return self.span.span_length_m

    @property
    def span_lengths_m(self) -> tuple:
        """(low, nominal, high) test-span lengths, m."""
        L = self.span_length_m
        return (1 - TEST_SPAN_FRACTION) * L, L, (1 + TEST_SPAN_FRACTION) * L

    @property
    def kt_labels(self) -> tuple:
        return "0", f"{self.kt_identified_nm_per_rad:.4g} N m/rad"


def _nominal(ctx) -> _Nominal:
    """Step 1: the nominal parameter set."""
    from multibody.chain import load_bushing_defaults

    circuit = params.load_circuit()
    kt_id, kt_source = identified_bending_stiffness(ctx)
    return _Nominal(circuit=circuit, zeta=circuit.modal_damping_ratio, pitch_m=circuit.track.pitch_length_m,
                    span=params.load_test_span(),
                    kt_nm_per_rad=float(load_bushing_defaults()["bending_stiffness_nm_per_rad"]),
                    kt_identified_nm_per_rad=kt_id, kt_source=kt_source)


def _bump_histories(ctx, notes):
    """Step 2: the vehicle's bump-course histories (None, with a note, when not available)."""
    from comparisons.studies import forced
    try:
        return forced.bump_histories(forced.BUMP_DURATION_S[bool(ctx.quick)])
    except TrackvibError as exc:
        notes.append(f"bump course: {exc}")
        return None


def _exudyn_cases(ctx, nom: _Nominal) -> tuple:
    """Step 3: the independent exudyn cases through the sweeper.

    Returns (multibody circuit at k_t = 0, at the identified k_t, {(L, k_t): test-span errors}).
    """
    from continuum.shared.sweep import run_cases

    fig8 = cases.fig8()
    circ_cases = [{"kind": "circuit", "bending_stiffness_nm_per_rad": kt, "band_hz": FIG8_PEAK_BAND_HZ,
                   "points": FIG8_PEAK_POINTS, "amplitude_m": fig8.amplitude_m,
                   "dampings": (DAMPING_RANGE[0], nom.zeta, DAMPING_RANGE[1])}
                  for kt in (0.0, nom.kt_identified_nm_per_rad)]
    length0, kt0 = nom.span_length_m, nom.kt_nm_per_rad
    span_cases = [{"kind": "test-span", "span_length_m": L, "bending_stiffness_nm_per_rad": kt0}
                  for L in nom.span_lengths_m]
    span_cases.append({"kind": "test-span", "span_length_m": length0,
                       "bending_stiffness_nm_per_rad": nom.kt_identified_nm_per_rad})
    if kt0 != 0.0:
        span_cases.append({"kind": "test-span", "span_length_m": length0, "bending_stiffness_nm_per_rad": 0.0})
    out = run_cases(dispatch, circ_cases + span_cases, ctx.sweeper, desc="sensitivity: exudyn cases")
    ts = dict(zip([(c["span_length_m"], c["bending_stiffness_nm_per_rad"]) for c in span_cases], out[2:]))
    return out[0], out[1], ts


def _continuum_rows(ctx, nom: _Nominal, hist) -> list:
    """Step 4: continuum headlines at the nominal set and each input's low/high (in process)."""
    circuit, zeta0, pitch0, quick = nom.circuit, nom.zeta, nom.pitch_m, ctx.quick
    nominal = continuum_headlines(circuit, zeta0, pitch0, quick, hist)
    incl = np.asarray(circuit.span_inclinations_rad)
    d = math.radians(INCLINATION_DEG)
    c_lo = continuum_headlines(dataclasses.replace(circuit, span_inclinations_rad=tuple(incl - d)), zeta0, pitch0,
                               quick, hist)
    c_hi = continuum_headlines(dataclasses.replace(circuit, span_inclinations_rad=tuple(incl + d)), zeta0, pitch0,
                               quick, hist)
    z_lo = continuum_headlines(circuit, DAMPING_RANGE[0], pitch0, quick, hist)
    z_hi = continuum_headlines(circuit, DAMPING_RANGE[1], pitch0, quick, hist)
    p_lo = continuum_headlines(circuit, zeta0, (1 - PITCH_FRACTION) * pitch0, quick, hist)
    p_hi = continuum_headlines(circuit, zeta0, (1 + PITCH_FRACTION) * pitch0, quick, hist)

    rows = []
    names = {"fundamental_hz": "circuit fundamental (Hz)", "fig8_span3_peak_m": "Fig 8 span-3 peak (m)",
             "fig9_span5_peak_m": "Fig 9 span-5 resonant amplitude (m)", "bump_span3_peak_m": "bump span-3 peak (m)"}
    pitch_lbl = (f"{(1 - PITCH_FRACTION) * pitch0:.4g} m", f"{(1 + PITCH_FRACTION) * pitch0:.4g} m")
    incl_lbl = (f"-{INCLINATION_DEG:g} deg", f"+{INCLINATION_DEG:g} deg")
    damp_lbl = (f"{DAMPING_RANGE[0]:g}", f"{DAMPING_RANGE[1]:g}")
    for key, label in names.items():
        if key not in nominal:
            continue
        rows.append(_row("span inclinations", *incl_lbl, label, c_lo[key], nominal[key], c_hi[key], "continuum"))
        rows.append(_row("modal damping", *damp_lbl, label, z_lo[key], nominal[key], z_hi[key], "continuum",
                         NOT_IN_MODEL + " (undamped natural frequency)" if key == "fundamental_hz" else ""))
        rows.append(_row("pitch length", *pitch_lbl, label, p_lo[key], nominal[key], p_hi[key], "continuum",
                         NOT_IN_MODEL if key in ("fundamental_hz", "fig8_span3_peak_m") else ""))
    return rows


def _multibody_rows(nom: _Nominal, mb_kt0, mb_ktid, notes) -> list:
    """Step 5: multibody circuit rows (k_t and damping)."""
    if "error" in mb_kt0 or "error" in mb_ktid:
        notes.append("multibody circuit: " + (mb_kt0.get("error") or mb_ktid.get("error")))
        return []
    zeta0 = nom.zeta
    kt_lbl = nom.kt_labels
    damp_lbl = (f"{DAMPING_RANGE[0]:g}", f"{DAMPING_RANGE[1]:g}")
    mb_nom = mb_kt0 if nom.kt_nm_per_rad == 0.0 else None
    if mb_nom is None:
        notes.append("data/ k_t is not 0: the multibody nominal column is the k_t = 0 case")
        mb_nom = mb_kt0
    pk0, pki = mb_kt0["span3_peak_m"], mb_ktid["span3_peak_m"]
    return [
        _row("bushing bending k_t", *kt_lbl, "circuit fundamental (Hz)", mb_kt0["fundamental_hz"],
             mb_nom["fundamental_hz"], mb_ktid["fundamental_hz"], "multibody"),
        _row("modal damping", *damp_lbl, "circuit fundamental (Hz)", mb_nom["fundamental_hz"],
             mb_nom["fundamental_hz"], mb_nom["fundamental_hz"], "multibody",
             NOT_IN_MODEL + " (undamped natural frequency)"),
        _row("bushing bending k_t", *kt_lbl, "Fig 8 span-3 peak (m)", pk0[zeta0], mb_nom["span3_peak_m"][zeta0],
             pki[zeta0], "multibody"),
        _row("modal damping", *damp_lbl, "Fig 8 span-3 peak (m)", mb_nom["span3_peak_m"][DAMPING_RANGE[0]],
             mb_nom["span3_peak_m"][zeta0], mb_nom["span3_peak_m"][DAMPING_RANGE[1]], "multibody"),
    ]


def _test_span_rows(nom: _Nominal, ts) -> list:
    """Step 6: test-span error rows (span length and k_t)."""
    length0, kt0, kt_id = nom.span_length_m, nom.kt_nm_per_rad, nom.kt_identified_nm_per_rad
    lengths = nom.span_lengths_m
    nom_ts = ts[(length0, kt0)]
    lo_ts = ts[(lengths[0], kt0)]
    hi_ts = ts[(lengths[2], kt0)]
    kt_lo_ts = ts[(length0, 0.0)] if (length0, 0.0) in ts else nom_ts
    kt_hi_ts = ts[(length0, kt_id)]
    len_lbl = (f"{lengths[0]:.4g} m", f"{lengths[2]:.4g} m")
    rows = []
    for n in range(4):
        out_name = f"test-span f{n + 1} error e (continuum/multibody - 1)"
        rows.append(_row("test-span length", *len_lbl, out_name, lo_ts["error"][n], nom_ts["error"][n],
                         hi_ts["error"][n], "both"))
        rows.append(_row("bushing bending k_t", *nom.kt_labels, out_name, kt_lo_ts["error"][n], nom_ts["error"][n],
                         kt_hi_ts["error"][n], "both"))
    return rows


def _dispersion_law_rows(nom: _Nominal) -> list:
    """Step 7: the dispersion law's lambda/L_pitch crossing (k_t and pitch)."""
    from comparisons import dispersion_law as dl
    kt0, kt_id = nom.kt_nm_per_rad, nom.kt_identified_nm_per_rad
    t_span = nom.span.static_tension_n
    p_ts = nom.span_length_m / nom.span.pitches

    def law(pitch, kt):
        return dl.predicted_crossing_ratio(0.10, t_span, pitch, kt)

    lam_nom = law(p_ts, kt0)
    p_lbl = (f"{(1 - PITCH_FRACTION) * p_ts:.4g} m", f"{(1 + PITCH_FRACTION) * p_ts:.4g} m")
    return [
        _row("bushing bending k_t", *nom.kt_labels, "lambda/L_pitch at 10 % error (dispersion law)", law(p_ts, 0.0),
             lam_nom, law(p_ts, kt_id), "law"),
        _row("pitch length", *p_lbl, "lambda/L_pitch at 10 % error (dispersion law)",
             law((1 - PITCH_FRACTION) * p_ts, kt0), lam_nom, law((1 + PITCH_FRACTION) * p_ts, kt0), "law",
             NOT_IN_MODEL + " (at k_t = 0 the law depends on lambda/L_pitch only)" if kt0 == 0.0 else ""),
        _row("pitch length", *p_lbl, "lambda/L_pitch at 10 % error (dispersion law, identified k_t)",
             law((1 - PITCH_FRACTION) * p_ts, kt_id), law(p_ts, kt_id), law((1 + PITCH_FRACTION) * p_ts, kt_id),
             "law"),
    ]


def run(ctx):
    """The tornado: nominal set, bump histories, exudyn cases, then one row block per model."""
    import pandas as pd

    from comparisons.report import StudyResult

    notes = []
    nom = _nominal(ctx)
    hist = _bump_histories(ctx, notes)
    mb_kt0, mb_ktid, ts = _exudyn_cases(ctx, nom)
    rows = (_continuum_rows(ctx, nom, hist) + _multibody_rows(nom, mb_kt0, mb_ktid, notes)
            + _test_span_rows(nom, ts) + _dispersion_law_rows(nom))
    df = pd.DataFrame(rows)
    df["swing"] = df.apply(_swing, axis=1)
    findings = _findings(df, nom.kt_identified_nm_per_rad, nom.kt_source, notes, hist)
    df = _numeric_inputs(df)
    results = {"sensitivity": _records(df[["input", "input_low", "input_high", "input_unit", "output", "output_unit",
                                          "value_low", "value_nominal", "value_high", "model", "note"]]),
               "sensitivity_details": {"bending_stiffness_identified_nm_per_rad": nom.kt_identified_nm_per_rad,
                                       "bending_stiffness_source": nom.kt_source,
                                       "bending_stiffness_nominal_nm_per_rad": nom.kt_nm_per_rad,
                                       "pitch_length_m": nom.pitch_m,
                                       "test_span_length_m": nom.span_length_m, "notes": notes,
                                       "bump_duration_s": None if hist is None else float(hist.time_s[-1])}}
    q = df[~df["output"].map(_is_error_output) & (df["note"] == "")].sort_values("swing", ascending=False)
    top = q.iloc[0] if len(q) else None
    summary = ("Each inferred input (span inclinations, modal damping, pitch, bushing bending stiffness k_t, test-span "
               "length) is moved over its range with the others at their data/ values. "
               + (f"The largest swing is {top['output']} ({top['model']}) to {top['input']}: "
                  f"{100 * top['swing']:.0f} %. " if top is not None else "")
               + "Modal damping dominates every forced peak; k_t dominates the test-span errors and the "
                 "wavelength at which the continuum stays within 10 %; the natural frequencies hardly move.")
    settings = [f"nominal: data/ values; modal damping {nom.zeta:g} (range 0.03-0.07), pitch {nom.pitch_m:g} m "
                f"(±{100 * PITCH_FRACTION:g} %), inclinations ±{INCLINATION_DEG:g} deg, test-span length "
                f"{nom.span_length_m:g} m (±{100 * TEST_SPAN_FRACTION:g} %)",
                f"k_t: nominal {nom.kt_nm_per_rad:g} N m/rad (data/bushing.toml) against the identified "
                f"{nom.kt_identified_nm_per_rad:.4g} N m/rad ({nom.kt_source})",
                "one input at a time; the continuum and multibody rows use their own models (column model)"]
    captions = {"tornado": "Tornado: the change of each headline number (top, % from nominal) and of each test-span "
                           "frequency error (bottom, percentage points) when one inferred input goes to the low (blue) "
                           "or high (red) end of its range. Look at the longest bars: those inputs decide the "
                           "number; labels read output | input (model)."}
    return StudyResult(KEY, TITLE, summary=summary, findings=findings, tables=unit_tables(df),
                       figures={"tornado": _figure(df)}, results=results, settings=settings, captions=captions)


def _split_value(text):
    """'0.1931 m' -> (0.1931, 'm'); '-2 deg' -> (-2.0, 'deg'); '0.03' -> (0.03, '')."""
    parts = str(text).strip().split(None, 1)
    try:
        return float(parts[0]), (parts[1] if len(parts) > 1 else "")
    except (ValueError, IndexError):
        return float("nan"), str(text)


def _numeric_inputs(df):
    """The input range as numbers (``input_low``, ``input_high``) and one unit (``input_unit``); the
    output unit split from the output name ("Fig 8 span-3 peak (m)" -> "m")."""
    import re
    df = df.copy()
    lo = df["low"].map(_split_value)
    hi = df["high"].map(_split_value)
    df.insert(1, "input_low", [v for v, _ in lo])
    df.insert(2, "input_high", [v for v, _ in hi])
    df.insert(3, "input_unit", [uh or ul for (_, ul), (_, uh) in zip(lo, hi)])
    units = [re.search(r"\(([^()]*)\)$", str(o)) for o in df["output"]]
    df["output_unit"] = [m.group(1) if m and len(m.group(1)) <= 8 else ("fraction" if "error e" in str(o) else "")
                         for m, o in zip(units, df["output"])]
    return df


#: column-name suffix of each unit of the tornado (inputs and outputs); "" = dimensionless ratio
UNIT_SUFFIX = {"Hz": "hz", "m": "m", "deg": "deg", "N m/rad": "nm_per_rad", "fraction": "fraction", "": "ratio"}
#: the tornado's tables, one per output unit: (table name, output unit)
UNIT_TABLES = (("tornado_frequencies", "Hz"), ("tornado_peaks", "m"), ("tornado_errors", "fraction"),
               ("tornado_wavelength", ""))


def unit_tables(df) -> dict:
    """The tornado as tables a script can read: one per output unit (:data:`UNIT_TABLES`), every
    number column in one unit named by its suffix: ``value_low_hz`` .., the input ends
    ``input_low_<unit>`` / ``input_high_<unit>`` (one column pair per input unit present; empty
    where a row's input has another unit; ``_ratio`` = dimensionless), and the change from nominal
    ``change_low_fraction`` / ``change_high_fraction`` (of nominal for quantities, absolute for errors)."""
    import pandas as pd
    out = {}
    for name, unit in UNIT_TABLES:
        sub = df[df["output_unit"] == unit]
        if not len(sub):
            continue
        suffix = UNIT_SUFFIX[unit]
        t = pd.DataFrame({"output": sub["output"], "model": sub["model"], "input": sub["input"]})
        for u in dict.fromkeys(sub["input_unit"]):
            mine = sub["input_unit"] == u
            for end in ("low", "high"):
                t[f"input_{end}_{UNIT_SUFFIX.get(u, 'ratio')}"] = sub[f"input_{end}"].where(mine)
        for end in ("low", "nominal", "high"):
            t[f"value_{end}_{suffix}"] = sub[f"value_{end}"]
        for end in ("low", "high"):
            t[f"change_{end}_fraction"] = (sub[f"value_{end}"] - sub["value_nominal"]) if unit == "fraction" else \
                (sub[f"value_{end}"] / sub["value_nominal"] - 1.0)
        t["note"] = sub["note"]
        out[name] = t.reset_index(drop=True)
    return out


def _is_error_output(name: str) -> bool:
    return "error e" in name


def _swing(r) -> float:
    """Largest change from nominal: relative (fraction) for quantities, absolute for errors."""
    lo, nom, hi = r["value_low"], r["value_nominal"], r["value_high"]
    if _is_error_output(r["output"]):
        return float(max(abs(lo - nom), abs(hi - nom)))
    if not np.isfinite(nom) or nom == 0:
        return float("nan")
    return float(max(abs(lo / nom - 1), abs(hi / nom - 1)))


def _records(df):
    """A DataFrame's rows as strict-JSON records."""
    return json_clean(df.to_dict("records"))


def _findings(df, kt_id, kt_source, notes, hist):
    q = df[~df["output"].map(_is_error_output) & (df["note"] == "")].sort_values("swing", ascending=False)
    e = df[df["output"].map(_is_error_output)].sort_values("swing", ascending=False)
    parts = [f"Each inferred input moved over its range with the others at their data/ values (k_t identified = "
             f"{kt_id:.4g} N m/rad, {kt_source})."]
    if len(q):
        top = q.head(5)
        parts.append("Largest relative swings: " + "; ".join(
            f"{r['output']}, {r['model']}, to {r['input']} ({r['low']} / {r['high']}): {r['value_low']:.4g} / {r['value_nominal']:.4g} / "
            f"{r['value_high']:.4g} ({100 * r['swing']:.1f} %)" for _, r in top.iterrows()) + ".")
    f1 = df[(df["output"] == "circuit fundamental (Hz)") & (df["model"] == "continuum")].set_index("input")
    if len(f1):
        parts.append(f"The continuum fundamental ({f1.loc['span inclinations', 'value_nominal']:.3f} Hz) moves by "
                     f"{100 * f1.loc['span inclinations', 'swing']:.2g} % for ±{INCLINATION_DEG:g} deg of inclination and "
                     "not at all with damping or pitch (neither enters the undamped continuum modes).")
    if len(e):
        r = e.iloc[0]
        parts.append(f"Test-span errors: the largest change is {100 * r['swing']:.1f} percentage points of "
                     f"{r['output'].split(' error')[0]} to the {r['input']}; the k_t rows show how much of the "
                     "3rd/4th-mode error the bending stiffness carries.")
    lam = df[df["output"] == "lambda/L_pitch at 10 % error (dispersion law)"].set_index("input")
    if len(lam):
        li = df[df["output"] == "lambda/L_pitch at 10 % error (dispersion law, identified k_t)"]
        parts.append(f"lambda/L_pitch at 10 % (dispersion law): {lam.loc['bushing bending k_t', 'value_low']:.3g} with "
                     f"k_t = 0, {lam.loc['bushing bending k_t', 'value_high']:.3g} with the identified k_t"
                     + (f"; ±{100 * PITCH_FRACTION:g} % pitch moves the latter by {100 * li['swing'].iloc[0]:.2g} % "
                        "(k_t / (T L_pitch^2) changes)" if len(li) else "") + ".")
    if hist is not None:
        parts.append(f"Bump peaks from a {hist.time_s[-1]:.0f} s course.")
    if notes:
        parts.append("Not available / notes: " + "; ".join(notes) + ".")
    return " ".join(parts)


def _figure(df):
    from comparisons.output import pyplot
    plt = pyplot()

    d = df[df["note"] == ""].copy()
    err = d[d["output"].map(_is_error_output)].sort_values("swing")
    qty = d[~d["output"].map(_is_error_output)].sort_values("swing")
    fig, axes = plt.subplots(2, 1, figsize=(10, 0.3 * (len(qty) + len(err)) + 3.0),
                             gridspec_kw={"height_ratios": [max(1, len(qty)), max(1, len(err))]})
    for ax, sub, scale, xlabel in ((axes[0], qty, "rel", "change from nominal (%)"),
                                   (axes[1], err, "abs", "change of e from nominal (percentage points)")):
        labels = [f"{r['output']} | {r['input']} ({r['model']})" for _, r in sub.iterrows()]
        y = np.arange(len(sub))
        if scale == "rel":
            lo = 100 * (sub["value_low"] / sub["value_nominal"] - 1)
            hi = 100 * (sub["value_high"] / sub["value_nominal"] - 1)
        else:
            lo = 100 * (sub["value_low"] - sub["value_nominal"])
            hi = 100 * (sub["value_high"] - sub["value_nominal"])
        ax.barh(y, lo, color="C0", label="low end of the input")
        ax.barh(y, hi, color="C3", alpha=0.7, label="high end of the input")
        ax.set_yticks(y)
        ax.set_yticklabels(labels, fontsize=7)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel(xlabel)
        ax.grid(True, axis="x", alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower right")
    axes[0].set_title("headline quantities", fontsize=9)
    axes[1].set_title("test-span errors f1-f4", fontsize=9)
    fig.suptitle("Tornado: headline numbers vs the inferred inputs (one at a time)")
    fig.tight_layout()
    return fig
