"""Study "Table 1, three ways": measured vs continuum vs multibody 7-pitch test span (paper sec 3, Table 1).

* **Continuum**: the paper's quasi-static span (eqs (1)-(12); Irvine's closed form,
  :func:`continuum.span.irvine_frequencies_hz`) for the transverse modes f1-f4; it has no
  longitudinal mode, so the longitudinal row uses the dynamic-stretching continuum
  (:func:`continuum.modes.test_span_modes`, ``stretching="dynamic"``) when that module is present.
* **Multibody**: the exudyn pin-jointed bushing chain (:mod:`multibody.rig`), with k_t = 0
  (pure pinned chain) at the inferred span length, and with the span length L and the bushing
  bending stiffness k_t **identified** from the five measured frequencies (f1-f4 and the
  ~110 Hz longitudinal mode, which mainly fixes L: the fixed-fixed rod value sqrt(EA/rho)/(2L)).
* **Identification**: weighted least squares (``scipy.optimize.least_squares``, trust-region
  reflective, bounds k_t >= 0) of the residuals r_i = (f_i(L, k_t) - f_i,measured) / sigma_i with
  the assumed measurement standard deviations sigma_i of ``data/identification.toml``.
  Covariance from the central-difference Jacobian J of r at the optimum: C = (J^T J)^-1 for the
  assumed sigmas, and C * chi^2 / (m - p) scaled by the residual variance (the interval reported;
  it widens the assumed-sigma one when the model cannot fit the data to the assumed accuracy);
  two-sided intervals with Student t, m - p degrees of freedom.
* **k_t vs assumed length**: k_t re-identified at fixed span lengths (a profile), through the
  sweeper.
* **Anomalies** I3-I5 of ``data/inconsistencies.csv`` recomputed from the Table 1 data and beside
  the same quantities in both models.
* **Fig 5 analogue**: accelerance per load-cell force of the multibody span (actuator along the
  chord, 2 % modal damping), k_t = 0 and identified; its peaks beside the zeros/maxima of the
  load-cell force (which peak a "longitudinal mode" read from such a curve is).
* **Tension sweep** over the tested range of ``data/test_span.toml`` (sec 3.1: 10 000-20 000 lbs,
  44 545-89 091 N in the paper's SI): f1-f4 of both models and their ratio (discreteness
  factor) at each tension.

Results keys: ``table1`` (rows), ``identified_bending_stiffness_nm_per_rad``,
``identified_span_length_m`` (floats), ``table1_identification`` (intervals, method, sigmas, the
k_t = 0 and fixed-length fits), ``table1_kt_vs_length`` (rows), ``table1_anomalies`` (rows),
``table1_fig5_peaks``, ``table1_tension_sweep`` (rows).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from comparisons import cases
from continuum.shared import params
from continuum.shared.errors import TrackvibError, check_nonnegative, check_positive
from continuum.shared.metrics import json_clean, relative_error
from continuum.shared.tables import Table, table

KEY = "table1"
TITLE = "Table 1, three ways: measured vs continuum vs multibody test span"

#: Internal scale of k_t in the fit (N m/rad per unit parameter): keeps both parameters O(1).
KT_SCALE_NM_PER_RAD = 1000.0
N_TRANSVERSE = 4


# ----------------------------------------------------------------------------- settings
def load_identification_settings() -> dict:
    """Numeric settings of ``data/identification.toml`` (keys without ``_source``).

    Returns
    -------
    dict
        ``transverse_sigma_hz``, ``longitudinal_sigma_hz`` (Hz), ``initial_bending_stiffness_nm_per_rad``,
        ``longitudinal_sigma_tight_hz``, ``span_length_min_m``, ``span_length_max_m``, ``confidence_level``, ``profile_span_length_min_m``,
        ``profile_span_length_max_m``, ``profile_points``, ``profile_points_quick``.
    """
    out = {}
    for section in ("measurement_uncertainty", "fit"):
        out.update(table("identification.toml", section).numbers())
    out = Table(out, "identification.toml", None)   # a missing key names the file
    for k in ("transverse_sigma_hz", "longitudinal_sigma_hz", "longitudinal_sigma_tight_hz", "span_length_min_m", "span_length_max_m",
              "profile_span_length_min_m", "profile_span_length_max_m"):
        check_positive(k, out[k])
    check_nonnegative("initial_bending_stiffness_nm_per_rad", out["initial_bending_stiffness_nm_per_rad"], "N m/rad")
    return out


def measured_table1():
    """Measured frequencies (Hz) in fit order: transverse f1..f4, then the first longitudinal."""
    t1 = params.load_table1()
    tr = t1[t1["kind"] == "transverse"].sort_values("mode")
    lo = t1[t1["kind"] == "longitudinal"].sort_values("mode")
    if len(tr) < N_TRANSVERSE or len(lo) < 1:
        raise TrackvibError("data file table1.csv: needs transverse modes 1-4 and a longitudinal mode")
    return np.concatenate([tr["measured_hz"].to_numpy(float)[:N_TRANSVERSE], lo["measured_hz"].to_numpy(float)[:1]])


def measurement_sigmas(settings=None) -> np.ndarray:
    """Assumed standard deviations (Hz) in fit order (see ``data/identification.toml``)."""
    s = load_identification_settings() if settings is None else settings
    return np.array([s["transverse_sigma_hz"]] * N_TRANSVERSE + [s["longitudinal_sigma_hz"]])


# ----------------------------------------------------------------------------- the two models
def multibody_table1_hz(span_length_m: float, bending_stiffness_nm_per_rad: float = 0.0,
                        tension_n: float | None = None, pitches: int | None = None) -> np.ndarray:
    """Multibody test span: transverse f1..f4 and the first longitudinal frequency, Hz (shape (5,)).

    Parameters
    ----------
    span_length_m : float
        Chord between the end pins, m.
    bending_stiffness_nm_per_rad : float
        Bushing k_t, N m/rad.
    tension_n : float, optional
        Static tension, N (default data/test_span.toml).
    pitches : int, optional
        Pitch count (default 7).
    """
    from multibody.rig import build_test_span, span_modes

    model = build_test_span(span_length_m=span_length_m, tension_n=tension_n, pitches=pitches,
                            bending_stiffness_nm_per_rad=bending_stiffness_nm_per_rad)
    track = model.params.track
    rod_hz = math.sqrt(track.ea_n / track.density_kg_per_m) / (2.0 * model.params.span_length_m)
    modes = span_modes(model, fmax_hz=1.5 * rod_hz)
    tr = [float(f) for f, k in zip(modes.frequencies_hz, modes.kinds) if k == "transverse"][:N_TRANSVERSE]
    lo = modes.first_longitudinal_hz
    if len(tr) < N_TRANSVERSE or lo is None:
        raise TrackvibError(f"multibody test span (L = {span_length_m:.4g} m, k_t = {bending_stiffness_nm_per_rad:.4g}"
                            " N m/rad): fewer than 4 transverse modes or no longitudinal mode below 1.5x the rod value")
    return np.array(tr + [lo])


def _continuum_span(span_params):
    from continuum.span import SpanElement
    return SpanElement.from_track(span_params.track, span_params.static_tension_n, span_params.span_length_m)


def continuum_table1_hz(span_length_m: float | None = None) -> tuple:
    """Continuum test span: quasi-static f1..f4 and the dynamic-stretching first longitudinal, Hz.

    Returns
    -------
    (frequencies_hz, longitudinal_source) : ndarray (5,), str
        The longitudinal entry is nan (source "not available") when :mod:`continuum.modes`
        is not installed: the paper's quasi-static model has no longitudinal mode.
    """
    from continuum.span import irvine_frequencies_hz

    sp_params = _test_span(span_length_m)
    span = _continuum_span(sp_params)
    fmax = 1.05 * N_TRANSVERSE * span.transverse_wave_speed_m_s / (2 * span.length_m)
    tr, _ = irvine_frequencies_hz(span, fmax)
    if len(tr) < N_TRANSVERSE:
        raise TrackvibError("continuum test span: fewer than 4 transverse modes found")
    lo, source = continuum_longitudinal_hz(sp_params)
    return np.concatenate([tr[:N_TRANSVERSE], [lo]]), source


def continuum_longitudinal_hz(span_params) -> tuple:
    """First longitudinal mode of the dynamic-stretching continuum span, Hz, and its source label."""
    try:
        from continuum.modes import test_span_modes
    except ImportError:
        return float("nan"), "not available (continuum.modes missing)"
    span = _continuum_span(span_params)
    rod_hz = span.longitudinal_wave_speed_m_s / (2 * span.length_m)
    modes = test_span_modes(span_params, fmax_hz=1.1 * rod_hz, stretching="dynamic")
    for f, k in zip(modes.frequencies_hz, modes.kind):
        if k == "longitudinal":
            return float(f), "dynamic stretching (continuum.modes)"
    return float("nan"), "not found below 1.1x the rod value"


def _test_span(span_length_m=None):
    from comparisons import cases
    return cases.test_span(span_length_m=span_length_m)


# ----------------------------------------------------------------------------- identification
@dataclass
class Identification:
    """Result of a weighted least-squares fit of the test span to the measured frequencies.

    Attributes
    ----------
    span_length_m, bending_stiffness_nm_per_rad : float
        Estimates (a fixed parameter keeps its given value).
    fitted : tuple of str
        Names of the fitted parameters (``"span_length_m"``, ``"bending_stiffness_nm_per_rad"``).
    std_assumed, std_scaled : dict name -> float
        Standard errors from (J^T J)^-1 with the assumed sigmas, and scaled by chi^2 / dof.
    ci : dict name -> (low, high)
        Two-sided interval at ``confidence_level`` from ``std_scaled`` (Student t, dof).
    chi2 : float
        Sum of squared weighted residuals.
    dof : int
        Data points minus fitted parameters.
    model_hz, residual_hz : ndarray
        Model frequencies at the optimum and model - measured, Hz (fit order).
    evaluations : int
        Model evaluations of the optimiser.
    correlation : float
        Correlation coefficient of the L and k_t estimates (nan unless both are fitted).
    """

    span_length_m: float
    bending_stiffness_nm_per_rad: float
    fitted: tuple
    std_assumed: dict = field(default_factory=dict)
    std_scaled: dict = field(default_factory=dict)
    ci: dict = field(default_factory=dict)
    chi2: float = float("nan")
    dof: int = 0
    confidence_level: float = 0.95
    model_hz: np.ndarray = None
    residual_hz: np.ndarray = None
    evaluations: int = 0
    correlation: float = float("nan")

    @property
    def reduced_chi2(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else float("nan")

    def to_dict(self) -> dict:
        return {"span_length_m": self.span_length_m, "bending_stiffness_nm_per_rad": self.bending_stiffness_nm_per_rad,
                "fitted": list(self.fitted), "std_assumed_sigma": dict(self.std_assumed),
                "std_residual_scaled": dict(self.std_scaled),
                "ci": {k: [float(a), float(b)] for k, (a, b) in self.ci.items()},
                "confidence_level": self.confidence_level, "chi2": self.chi2, "dof": self.dof,
                "reduced_chi2": self.reduced_chi2, "model_hz": [float(v) for v in self.model_hz],
                "residual_hz": [float(v) for v in self.residual_hz], "evaluations": self.evaluations,
                "correlation_length_kt": self.correlation}


_NAMES = ("span_length_m", "bending_stiffness_nm_per_rad")


def identify(measured_hz, sigma_hz, *, fit_length: bool = True, fit_bending: bool = True,
             span_length_m: float | None = None, bending_stiffness_nm_per_rad: float | None = None,
             model=None, settings: dict | None = None) -> Identification:
    """Fit span length and/or k_t of the multibody test span to measured frequencies.

    Parameters
    ----------
    measured_hz, sigma_hz : array (5,)
        Measured frequencies and their standard deviations, Hz, in the order of ``model``'s output
        (transverse f1..f4, first longitudinal).
    fit_length, fit_bending : bool
        Which parameters to fit (at least one); the other is held at its given value.
    span_length_m, bending_stiffness_nm_per_rad : float, optional
        Start values (fitted) or fixed values (not fitted); default the inferred length of
        ``data/test_span.toml`` and the initial k_t of ``data/identification.toml``.
    model : callable(span_length_m, bending_stiffness_nm_per_rad) -> array (5,), optional
        Default :func:`multibody_table1_hz`.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student_t

    s = load_identification_settings() if settings is None else settings
    model = multibody_table1_hz if model is None else model
    meas = np.asarray(measured_hz, dtype=float)
    sig = np.asarray(sigma_hz, dtype=float)
    if meas.shape != sig.shape or np.any(sig <= 0):
        raise TrackvibError("sigma_hz must match measured_hz in shape and be > 0")
    if not (fit_length or fit_bending):
        raise TrackvibError("identify: fit at least one of span length and bending stiffness")
    length0 = _test_span().span_length_m if span_length_m is None else check_positive("span_length_m", span_length_m, "m")
    kt0 = (s["initial_bending_stiffness_nm_per_rad"] if bending_stiffness_nm_per_rad is None
           else check_nonnegative("bending_stiffness_nm_per_rad", bending_stiffness_nm_per_rad, "N m/rad"))
    mask = np.array([fit_length, fit_bending])
    full0 = np.array([length0, kt0 / KT_SCALE_NM_PER_RAD])
    lo = np.array([s["span_length_min_m"], 0.0])[mask]
    hi = np.array([s["span_length_max_m"], np.inf])[mask]
    x0 = np.clip(full0[mask], lo, np.where(np.isfinite(hi), hi, np.inf))
    count = [0]

    def unpack(x):
        full = full0.copy()
        full[mask] = x
        return full[0], full[1] * KT_SCALE_NM_PER_RAD

    def frequencies(x):
        count[0] += 1
        length, kt = unpack(x)
        return np.asarray(model(length, kt), dtype=float)

    def residual(x):
        return (frequencies(x) - meas) / sig

    sol = least_squares(residual, x0, bounds=(lo, hi), diff_step=1e-4, x_scale=np.array([0.01, 0.1])[mask],
                        xtol=1e-10, ftol=1e-10, gtol=1e-10)
    x = sol.x
    jac = _central_jacobian(residual, x, lo, steps=np.array([1e-4, 1e-3])[mask])
    r = residual(x)
    chi2 = float(r @ r)
    dof = meas.size - int(mask.sum())
    cov = np.linalg.pinv(jac.T @ jac)
    scale = np.array([1.0, KT_SCALE_NM_PER_RAD])[mask]
    std_a = np.sqrt(np.clip(np.diag(cov), 0, None)) * scale
    std_s = std_a * math.sqrt(chi2 / dof) if dof > 0 else std_a * float("nan")
    level = float(s.get("confidence_level", 0.95))
    tq = float(student_t.ppf(0.5 + level / 2, dof)) if dof > 0 else float("nan")
    length, kt = unpack(x)
    values = {"span_length_m": length, "bending_stiffness_nm_per_rad": kt}
    names = [n for n, m in zip(_NAMES, mask) if m]
    ci = {}
    for n, sd in zip(names, std_s):
        low = values[n] - tq * sd
        if n == "bending_stiffness_nm_per_rad":
            low = max(low, 0.0)  # physical bound
        ci[n] = (low, values[n] + tq * sd)
    corr = float(cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1])) if mask.all() else float("nan")
    f = frequencies(x)
    return Identification(span_length_m=length, bending_stiffness_nm_per_rad=kt, fitted=tuple(names),
                          std_assumed=dict(zip(names, map(float, std_a))), std_scaled=dict(zip(names, map(float, std_s))),
                          ci=ci, chi2=chi2, dof=dof, confidence_level=level, model_hz=f, residual_hz=f - meas,
                          evaluations=count[0], correlation=corr)


def _central_jacobian(fun, x, lower, steps):
    """d fun / d x by central differences (one-sided at a lower bound)."""
    f0 = fun(x)
    jac = np.empty((f0.size, x.size))
    for j in range(x.size):
        h = steps[j] * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        if x[j] - h >= lower[j]:
            xm[j] -= h
            jac[:, j] = (fun(xp) - fun(xm)) / (2 * h)
        else:
            jac[:, j] = (fun(xp) - f0) / h
    return jac


def _profile_case(case: dict) -> dict:
    """k_t identified at one fixed (assumed) span length (sweeper case; module level: picklable)."""
    ident = identify(case["measured_hz"], case["sigma_hz"], fit_length=False, fit_bending=True,
                     span_length_m=case["span_length_m"], bending_stiffness_nm_per_rad=case["kt_start"],
                     settings=case["settings"])
    return {"span_length_m": case["span_length_m"], "bending_stiffness_nm_per_rad": ident.bending_stiffness_nm_per_rad,
            "kt_ci_low": ident.ci["bending_stiffness_nm_per_rad"][0],
            "kt_ci_high": ident.ci["bending_stiffness_nm_per_rad"][1],
            "kt_std_assumed": ident.std_assumed["bending_stiffness_nm_per_rad"], "chi2": ident.chi2,
            **{f"f{i + 1}_residual_hz": float(v) for i, v in enumerate(ident.residual_hz[:N_TRANSVERSE])},
            "longitudinal_residual_hz": float(ident.residual_hz[N_TRANSVERSE])}


def bending_stiffness_vs_length(lengths_m, measured_hz=None, sigma_hz=None, sweeper=None, settings=None) -> list:
    """k_t re-identified at each assumed span length (rows; see :func:`_profile_case`)."""
    from continuum.shared.sweep import run_cases

    s = load_identification_settings() if settings is None else settings
    meas = measured_table1() if measured_hz is None else np.asarray(measured_hz, float)
    sig = measurement_sigmas(s) if sigma_hz is None else np.asarray(sigma_hz, float)
    cases = [{"span_length_m": float(length), "measured_hz": meas, "sigma_hz": sig, "settings": s,
              "kt_start": s["initial_bending_stiffness_nm_per_rad"]} for length in lengths_m]
    return run_cases(_profile_case, cases, sweeper, desc="table1: k_t vs length")


# ----------------------------------------------------------------------------- anomalies
def _percent_in(text) -> float:
    m = re.search(r"([0-9.]+)\s*%", str(text))
    return float(m.group(1)) / 100 if m else float("nan")


def anomalies(continuum_hz, multibody_hz) -> list:
    """I3-I5 of ``data/inconsistencies.csv`` recomputed from Table 1, beside both models.

    ``continuum_hz`` / ``multibody_hz``: transverse f1..f4 (Hz) of the continuum and the k_t = 0
    multibody at the inferred length.
    """
    t1 = params.load_table1()
    tr = t1[t1["kind"] == "transverse"].sort_values("mode")
    meas = tr["measured_hz"].to_numpy(float)
    theory = tr["paper_theory_hz"].to_numpy(float)
    inc = params.load_inconsistencies().set_index("id")
    c, m = np.asarray(continuum_hz, float), np.asarray(multibody_hz, float)
    rows = []
    rows.append({"id": "I3", "quantity": "f1 / (f2/2)", "measured": meas[0] / (meas[1] / 2),
                 "paper_theory": theory[0] / (theory[1] / 2), "continuum": c[0] / (c[1] / 2),
                 "multibody_kt0": m[0] / (m[1] / 2),
                 "note": "a uniform sagged continuum span has f1 >= f2/2 (sag raises symmetric modes only); "
                         "both paper columns are below 1; the pinned chain is too (discreteness stiffens f2 more)"})
    rows.append({"id": "I4", "quantity": "f4 / (2 f2)", "measured": meas[3] / (2 * meas[1]),
                 "paper_theory": theory[3] / (2 * theory[1]), "continuum": c[3] / (2 * c[1]),
                 "multibody_kt0": m[3] / (2 * m[1]),
                 "note": "antisymmetric continuum modes are exact multiples (ratio 1); the theory column is not"})
    stated = _percent_in(inc.loc["I5", "paper_value"]) if "I5" in inc.index else float("nan")
    rows.append({"id": "I5", "quantity": "mode-4 error (paper states %.0f %%)" % (100 * stated),
                 "measured": (meas[3] - theory[3]) / meas[3], "paper_theory": (meas[3] - theory[3]) / theory[3],
                 "continuum": (meas[3] - c[3]) / meas[3], "multibody_kt0": (meas[3] - m[3]) / meas[3],
                 "note": "columns: (measured - theory)/measured, (measured - theory)/theory, and the models' "
                         "errors relative to the measurement; neither paper ratio gives the stated value"})
    rows.append({"id": "I5b", "quantity": "mode-3 error (for comparison)",
                 "measured": (meas[2] - theory[2]) / meas[2], "paper_theory": (meas[2] - theory[2]) / theory[2],
                 "continuum": (meas[2] - c[2]) / meas[2], "multibody_kt0": (meas[2] - m[2]) / meas[2],
                 "note": "not an anomaly: the paper's mode-3 percentage is compared with these two ratios in the paper "
                         "reproduction study"})
    return rows


# ----------------------------------------------------------------------------- the study

#: Fig 5 analogue: frequency grid (Hz) and modal damping of the accelerance.  The tension sweep
#: (sec 3.1: the span was tested at 10 000-20 000 lbs) is :func:`comparisons.cases.tension_sweep_n`
#: (the range of data/test_span.toml, 44 545-89 091 N).
FIG5_FREQUENCIES_HZ = (1.0, 160.0, 3181)
FIG5_DAMPING = 0.02


def fig5_accelerance(span_length_m: float, bending_stiffness_nm_per_rad: float = 0.0) -> dict:
    """Accelerance per load-cell force of the multibody test span (Fig 5 analogue) and its peaks.

    Returns
    -------
    dict
        ``frequency_hz``, ``transverse``, ``longitudinal`` (|m/s^2 per N|), ``load_cell_force_per_m``
        (|N per m|) and the peak frequencies ``transverse_peaks_hz``, ``longitudinal_peaks_hz``,
        ``force_minima_hz`` (zeros of the load-cell force), ``force_maxima_hz``.
    """
    from scipy.signal import find_peaks

    from multibody.rig import accelerance, build_test_span

    model = build_test_span(span_length_m=span_length_m, bending_stiffness_nm_per_rad=bending_stiffness_nm_per_rad)
    f = np.linspace(*FIG5_FREQUENCIES_HZ)
    a = accelerance(model, f, damping_ratio=FIG5_DAMPING)
    out = {"frequency_hz": f}
    for k in ("transverse", "longitudinal", "load_cell_force_per_m"):
        out[k] = np.abs(a[k])
    for k in ("transverse", "longitudinal"):
        y = out[k]
        pk, _ = find_peaks(y, prominence=0.05 * np.nanmax(y))
        out[f"{k}_peaks_hz"] = [float(v) for v in f[pk]]
    force = out["load_cell_force_per_m"]
    out["force_minima_hz"] = [float(v) for v in f[find_peaks(-force)[0]]]
    out["force_maxima_hz"] = [float(v) for v in f[find_peaks(force)[0]]]
    return out


def tension_sweep_rows(span_length_m: float) -> list:
    """f1-f4 and the first longitudinal mode of both models at the tensions of sec 3.1."""
    from continuum.modes import test_span_modes

    def continuum(span_params, fmax):
        m = test_span_modes(span_params, fmax, certify=False)
        return [float(v) for v, k in zip(m.frequencies_hz, m.kind) if k == "transverse"][:N_TRANSVERSE]

    rows = []
    tensions = [float(t) for t in cases.tension_sweep_n()]
    for r in tension_sweep(tensions, cases.tension_sweep_fmax_hz(), continuum, span_length_m=span_length_m):
        tr = [v for v, k in zip(r["frequencies_hz"], r["kind"]) if k == "transverse"][:N_TRANSVERSE]
        lo = next((v for v, k in zip(r["frequencies_hz"], r["kind"]) if k == "longitudinal"), float("nan"))
        row = {"tension_n": r["tension_n"], "static_tension_n": r["static_tension_n"], "longitudinal_hz": lo}
        for n in range(N_TRANSVERSE):
            row[f"multibody_f{n + 1}_hz"] = tr[n] if n < len(tr) else float("nan")
            row[f"continuum_f{n + 1}_hz"] = r["continuum_hz"][n] if n < len(r["continuum_hz"]) else float("nan")
            row[f"discreteness_f{n + 1}"] = row[f"multibody_f{n + 1}_hz"] / row[f"continuum_f{n + 1}_hz"]
        rows.append(row)
    return rows


def _figure_fig5(acc0, acc_id, meas):
    from comparisons.output import pyplot
    plt = pyplot()

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for acc, ls, lab in ((acc0, "-", "k_t = 0"), (acc_id, "--", "identified L, k_t")):
        axes[0].semilogy(acc["frequency_hz"], acc["transverse"], ls, lw=0.9, label=lab)
        axes[1].semilogy(acc["frequency_hz"], acc["longitudinal"], ls, lw=0.9, label=lab)
        axes[2].semilogy(acc["frequency_hz"], acc["load_cell_force_per_m"], ls, lw=0.9, label=lab)
    for k, ax in enumerate(axes):
        for j, v in enumerate(meas):
            ax.axvline(v, color="0.6", lw=0.6, ls=":")
            if k == 0:   # label each measured natural frequency once, at the top of the first panel
                ax.text(v, 1.0, f" {v:g} Hz", transform=ax.get_xaxis_transform(), rotation=90, va="top",
                        ha="left", fontsize=7, color="0.35")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("transverse\n(m/s² per N)")
    axes[1].set_ylabel("longitudinal\n(m/s² per N)")
    axes[2].set_ylabel("load-cell force\n(N per m)")
    axes[2].set_xlabel("frequency (Hz); dotted lines: measured natural frequencies (Table 1, 110 Hz longitudinal)")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"Fig 5 analogue: multibody test span, actuator along the chord, {100 * FIG5_DAMPING:g} % modal damping")
    fig.tight_layout()
    return fig


@dataclass
class _Fits:
    """The identifications of the study (all on the multibody test span)."""

    full: Identification               # L and k_t, assumed sigmas
    kt_only: Identification            # k_t at the inferred L
    length_only: Identification        # L with k_t = 0
    tight: Identification              # L and k_t, tight longitudinal sigma
    transverse_only: Identification    # L and k_t from f1-f4 alone
    sigma_tight_hz: np.ndarray


#: Mode labels (kind, mode number) in fit order.
LABELS = [("transverse", i + 1) for i in range(N_TRANSVERSE)] + [("longitudinal", 1)]


def _identifications(meas, sig, base, s) -> _Fits:
    """Step 1: the joint fit and its variants (fixed L, k_t = 0, tight longitudinal sigma, transverse only)."""
    sig_tight = sig.copy()
    sig_tight[N_TRANSVERSE] = s["longitudinal_sigma_tight_hz"]
    return _Fits(
        full=identify(meas, sig, settings=s),
        kt_only=identify(meas, sig, fit_length=False, span_length_m=base.span_length_m, settings=s),
        length_only=identify(meas, sig, fit_bending=False, bending_stiffness_nm_per_rad=0.0, settings=s),
        tight=identify(meas, sig_tight, settings=s),
        transverse_only=identify(meas[:N_TRANSVERSE], sig[:N_TRANSVERSE], settings=s,
                                 model=lambda length, kt: multibody_table1_hz(length, kt)[:N_TRANSVERSE]),
        sigma_tight_hz=sig_tight)


def _frequency_table(meas, sig, cont, mb0, fits: _Fits):
    """Step 2: Table 1 three ways (measured, paper theory, continuum, multibody k_t = 0 and identified)."""
    import pandas as pd
    t1 = params.load_table1()
    theory = np.concatenate([t1[t1["kind"] == "transverse"].sort_values("mode")["paper_theory_hz"].to_numpy(float)[:4],
                             [float("nan")]])
    mb_id = fits.full.model_hz
    cont_id, _ = continuum_table1_hz(fits.full.span_length_m)
    rows = []
    for j, (kind, mode) in enumerate(LABELS):
        rows.append({"mode": mode, "kind": kind, "measured_hz": meas[j], "paper_theory_hz": theory[j],
                     "continuum_hz": cont[j], "multibody_hz": mb0[j], "multibody_identified_hz": mb_id[j],
                     "continuum_identified_length_hz": cont_id[j],
                     "continuum_error": relative_error(cont[j], meas[j]),
                     "multibody_error": relative_error(mb0[j], meas[j]),
                     "multibody_identified_error": relative_error(mb_id[j], meas[j]),
                     "sigma_hz": sig[j]})
    return pd.DataFrame(rows)


def _fits_table(fits: _Fits):
    """Step 3: one row per identification (estimates, intervals, chi2, residuals)."""
    import pandas as pd
    out = []
    for name, f in (("L and k_t", fits.full), ("k_t at inferred L", fits.kt_only), ("L with k_t = 0", fits.length_only),
                    (f"L and k_t, longitudinal sigma {fits.sigma_tight_hz[N_TRANSVERSE]:g} Hz", fits.tight)):
        out.append({"fit": name, "span_length_m": f.span_length_m,
                    "span_length_ci_low": f.ci.get("span_length_m", (np.nan, np.nan))[0],
                    "span_length_ci_high": f.ci.get("span_length_m", (np.nan, np.nan))[1],
                    "bending_stiffness_nm_per_rad": f.bending_stiffness_nm_per_rad,
                    "kt_ci_low": f.ci.get("bending_stiffness_nm_per_rad", (np.nan, np.nan))[0],
                    "kt_ci_high": f.ci.get("bending_stiffness_nm_per_rad", (np.nan, np.nan))[1],
                    "chi2": f.chi2, "dof": f.dof,
                    **{f"{k}_{m}_residual_hz": float(v) for (k, m), v in zip(LABELS, f.residual_hz)}})
    return pd.DataFrame(out)


def _profile(ctx, s, base, full, meas, sig):
    """Step 4: k_t re-identified at fixed span lengths (through the sweeper); (lengths, DataFrame)."""
    import pandas as pd
    n_prof = int(s["profile_points_quick"] if ctx.quick else s["profile_points"])
    lengths = np.linspace(s["profile_span_length_min_m"], s["profile_span_length_max_m"], n_prof)
    lengths = np.unique(np.round(np.concatenate([lengths, [base.span_length_m, full.span_length_m]]), 6))
    return lengths, pd.DataFrame(bending_stiffness_vs_length(lengths, meas, sig, ctx.sweeper, s))


def _identification_findings(base, meas, sig, cont, mb0, lsource, fits: _Fits, lengths, prof_df, anom) -> str:
    """Step 5: the paragraph on discreteness, the identification and the anomalies."""
    full, tight, transverse_only = fits.full, fits.tight, fits.transverse_only
    sig_tight = fits.sigma_tight_hz
    ci_l = full.ci["span_length_m"]
    ci_k = full.ci["bending_stiffness_nm_per_rad"]
    pitch_id = full.span_length_m / base.pitches
    rod_length = math.sqrt(base.track.ea_n / base.track.density_kg_per_m) / (2 * meas[N_TRANSVERSE])
    kt_free_length = transverse_only.span_length_m
    return (
        f"With k_t = 0 at the inferred span length {base.span_length_m:.4g} m the pinned chain gives "
        f"f1-f4 = {', '.join(f'{v:.2f}' for v in mb0[:4])} Hz against the measured "
        f"{', '.join(f'{v:.1f}' for v in meas[:4])} Hz and the continuum's {', '.join(f'{v:.2f}' for v in cont[:4])} Hz: "
        f"discreteness alone closes {100 * (mb0[3] - cont[3]) / (meas[3] - cont[3]):.0f} % of the continuum's mode-4 gap "
        f"and {100 * (mb0[2] - cont[2]) / (meas[2] - cont[2]):.0f} % of the mode-3 gap. "
        f"The longitudinal mode is {mb0[4]:.1f} Hz (multibody) / {cont[4]:.1f} Hz (continuum, {lsource}) against the "
        f"measured {meas[4]:.0f} Hz. Fitting span length and bushing bending stiffness together (weighted least squares "
        f"on the multibody model; assumed sigma {sig[0]:g} Hz transverse, {sig[4]:g} Hz longitudinal) gives "
        f"L = {full.span_length_m:.4f} m ({100 * full.confidence_level:.0f} % CI {ci_l[0]:.3f}-{ci_l[1]:.3f} m; pitch "
        f"{pitch_id:.4f} m) and k_t = {full.bending_stiffness_nm_per_rad:.0f} N m/rad (CI {ci_k[0]:.0f}-{ci_k[1]:.0f}; "
        f"the two estimates are correlated, r = {full.correlation:.2f}); "
        f"intervals from the Jacobian scaled by the residual variance (chi2 = {full.chi2:.1f} on {full.dof} dof, "
        f"reduced {full.reduced_chi2:.1f}"
        f"{': the model cannot meet the assumed accuracy' if full.reduced_chi2 > 2 else ''}). Residuals (model - measured): "
        f"{', '.join(f'{v:+.2f}' for v in full.residual_hz)} Hz. The {meas[N_TRANSVERSE]:.0f} Hz longitudinal mode and the transverse set "
        f"disagree on the length: the rod value sqrt(EA/rho)/(2L) = {meas[N_TRANSVERSE]:.0f} Hz needs L = "
        f"{rod_length:.3f} m, the transverse modes "
        f"{kt_free_length:.3f} m (fitted to f1-f4 alone, k_t = {transverse_only.bending_stiffness_nm_per_rad:.0f} N m/rad); "
        f"jointly {full.span_length_m:.3f} m: with the assumed sigmas the "
        f"{'transverse modes win' if abs(full.span_length_m - rod_length) > abs(full.span_length_m - kt_free_length) else 'longitudinal mode wins'}"
        f" (weighting the longitudinal mode "
        f"with sigma {sig_tight[N_TRANSVERSE]:g} Hz gives L = {tight.span_length_m:.3f} m, k_t = "
        f"{tight.bending_stiffness_nm_per_rad:.0f} N m/rad, chi2 = {tight.chi2:.0f}). The identified k_t grows with the "
        f"assumed length (from {prof_df['bending_stiffness_nm_per_rad'].iloc[0]:.0f} N m/rad at {lengths[0]:.3f} m to "
        f"{prof_df['bending_stiffness_nm_per_rad'].iloc[-1]:.0f} at {lengths[-1]:.3f} m), so k_t is only as well known as "
        f"the length. Anomalies recomputed: measured f1/(f2/2) = {anom[0]['measured']:.3f}, theory "
        f"{anom[0]['paper_theory']:.3f} (continuum {anom[0]['continuum']:.4f} >= 1, pinned chain "
        f"{anom[0]['multibody_kt0']:.3f}); theory f4/(2 f2) = {anom[1]['paper_theory']:.3f}; the mode-4 error is "
        f"{100 * anom[2]['measured']:.1f} % of measured or {100 * anom[2]['paper_theory']:.1f} % of theory, not the stated "
        f"{anom[2]['quantity'].split('states ')[1].rstrip(')')}.")


def _fig5_table(acc0, acc_id):
    """Step 6: the Fig 5 analogue's peaks and load-cell force extrema, one row per feature
    (model, feature, index, frequency_hz): no lists packed into a cell."""
    import pandas as pd
    rows = []
    for lab, a in (("k_t = 0", acc0), ("identified L, k_t", acc_id)):
        for feature, key in (("transverse accelerance peak", "transverse_peaks_hz"),
                             ("longitudinal accelerance peak", "longitudinal_peaks_hz"),
                             ("load-cell force minimum", "force_minima_hz"),
                             ("load-cell force maximum", "force_maxima_hz")):
            rows += [{"model": lab, "feature": feature, "index": i + 1, "frequency_hz": float(v)}
                     for i, v in enumerate(a[key])]
    return pd.DataFrame(rows)


def _fig5_sweep_findings(acc0, mb0, meas, sweep_df) -> str:
    """Step 7: the paragraph on the Fig 5 analogue and the tension sweep."""
    disc = sweep_df[[f"discreteness_f{n + 1}" for n in range(N_TRANSVERSE)]].to_numpy()
    spread = float(np.max(disc.max(axis=0) - disc.min(axis=0)))
    high = [v for v in acc0["longitudinal_peaks_hz"] if v > 0.5 * mb0[4]]
    tensions = sweep_df["tension_n"].to_numpy()
    return (
        f" Fig 5 analogue (accelerance per load-cell force, actuator along the chord, k_t = 0): the transverse "
        f"accelerance peaks at {', '.join(f'{v:.1f}' for v in acc0['transverse_peaks_hz'][:4])} Hz (the span's "
        f"transverse modes), but the longitudinal one peaks at {', '.join(f'{v:.1f}' for v in acc0['longitudinal_peaks_hz'])} Hz, "
        f"the zeros of the load-cell force ({', '.join(f'{v:.1f}' for v in acc0['force_minima_hz'] if v > 20)} Hz: the span "
        f"with a force-free actuator end, about c/4L and 3c/4L), while the fixed-fixed longitudinal mode "
        f"{mb0[4]:.1f} Hz is a maximum of the force and no peak of the accelerance; read from a Fig 5-type curve, "
        f"the measured {meas[N_TRANSVERSE]:.0f} Hz is therefore ambiguous"
        f"{f' (the nearest accelerance peak is {min(high, key=lambda v: abs(v - meas[N_TRANSVERSE])):.0f} Hz)' if high else ''}. "
        f"Tension sweep {tensions[0] / 1000:.1f}-{tensions[-1] / 1000:.1f} kN (sec 3.1): the multibody/continuum "
        f"ratio of f1-f4 (the discreteness factor) varies by at most {spread:.4f} over the sweep "
        f"(mode-4 factor {disc[:, -1].mean():.3f}): discreteness, not tension, sets the Table 1 errors.")


def _results(table, sig, lsource, fits: _Fits, prof_df, anom_df, acc0, acc_id, sweep_df) -> dict:
    """Step 8: the study's results.json entries."""
    full = fits.full
    return {
        "table1": _records(table[["mode", "kind", "measured_hz", "paper_theory_hz", "continuum_hz", "multibody_hz",
                                  "multibody_identified_hz", "continuum_identified_length_hz"]]),
        "identified_bending_stiffness_nm_per_rad": float(full.bending_stiffness_nm_per_rad),
        "identified_span_length_m": float(full.span_length_m),
        "table1_identification": {
            "method": "weighted least squares on the exudyn test span (scipy least_squares, TRF, k_t >= 0); "
                      "covariance (J^T J)^-1 from the central-difference Jacobian of the weighted residuals, "
                      "scaled by chi2/dof; Student-t intervals",
            "assumed_sigma_hz": [float(v) for v in sig], "longitudinal_source": lsource,
            "fit": full.to_dict(), "kt_at_inferred_length": fits.kt_only.to_dict(),
            "length_with_kt0": fits.length_only.to_dict(), "tight_longitudinal_sigma": fits.tight.to_dict(),
            "transverse_only": fits.transverse_only.to_dict()},
        "table1_kt_vs_length": _records(prof_df),
        "table1_anomalies": _records(anom_df),
        "table1_fig5_peaks": {lab: {k: a[k] for k in ("transverse_peaks_hz", "longitudinal_peaks_hz", "force_minima_hz",
                                                      "force_maxima_hz")} for lab, a in (("kt0", acc0), ("identified", acc_id))},
        "table1_tension_sweep": _records(sweep_df),
    }


def run(ctx):
    """Table 1 three ways: identify, tabulate, profile k_t, Fig 5 analogue and tension sweep, findings."""
    import pandas as pd

    from comparisons.report import StudyResult

    s = load_identification_settings()
    meas = measured_table1()
    sig = measurement_sigmas(s)
    base = _test_span()
    cont, lsource = continuum_table1_hz()
    mb0 = multibody_table1_hz(base.span_length_m, 0.0)
    fits = _identifications(meas, sig, base, s)
    table = _frequency_table(meas, sig, cont, mb0, fits)
    fits_df = _fits_table(fits)
    lengths, prof_df = _profile(ctx, s, base, fits.full, meas, sig)
    anom = anomalies(cont[:4], mb0[:4])
    anom_df = pd.DataFrame(anom)
    findings = _identification_findings(base, meas, sig, cont, mb0, lsource, fits, lengths, prof_df, anom)
    acc0 = fig5_accelerance(base.span_length_m, 0.0)
    acc_id = fig5_accelerance(fits.full.span_length_m, fits.full.bending_stiffness_nm_per_rad)
    fig5_df = _fig5_table(acc0, acc_id)
    sweep_df = pd.DataFrame(tension_sweep_rows(base.span_length_m))
    findings += _fig5_sweep_findings(acc0, mb0, meas, sweep_df)
    figures = {"frequencies": _figure_frequencies(table, base.static_tension_n),
               "kt_vs_length": _figure_profile(prof_df, fits.full, base),
               "fig5_accelerance": _figure_fig5(acc0, acc_id, meas)}
    results = _results(table, sig, lsource, fits, prof_df, anom_df, acc0, acc_id, sweep_df)
    summary, settings, captions = _page_text(base, meas, cont, mb0, fits)
    return StudyResult(KEY, TITLE, summary=summary, findings=findings,
                       tables={"frequencies": table, "fits": fits_df, "kt_vs_length": prof_df, "anomalies": anom_df,
                               "fig5_peaks": fig5_df, "tension_sweep": sweep_df},
                       figures=figures, results=json_clean(results), settings=settings, captions=captions,
                       linked=("fig5_peaks",))


def _page_text(base, meas, cont, mb0, fits):
    """Opening sentences, per-model settings and figure captions of the section."""
    m = np.asarray(meas[:4], dtype=float)
    c = np.asarray(cont[:4], dtype=float)
    b = np.asarray(mb0[:4], dtype=float)
    ec = c / m - 1
    summary = (f"The paper's continuum matches the measured f1 and f2 within {100 * max(abs(ec[0]), abs(ec[1])):.0f} % "
               f"but is {100 * -ec[2]:.0f} % and {100 * -ec[3]:.0f} % low on f3 and f4 "
               f"({c[2]:.1f} and {c[3]:.1f} Hz against {m[2]:g} and {m[3]:g} Hz). "
               f"The pinned chain (k_t = 0) closes about half of that gap by discreteness alone "
               f"({b[2]:.2f}, {b[3]:.2f} Hz; the paper's theory f3 = 23.2 Hz equals the chain's {b[2]:.2f} Hz, not "
               f"the continuum's {c[2]:.1f} Hz); fitting span length and bushing bending stiffness gives "
               f"L = {fits.full.span_length_m:.3f} m and k_t = {fits.full.bending_stiffness_nm_per_rad:.0f} N m/rad, "
               "with wide, correlated intervals.")
    settings = [f"continuum: the paper's test-span model, span length {base.span_length_m:g} m (inferred, not "
                f"stated), tension {base.static_tension_n:g} N, quasi-static stretching for f1-f4 (the longitudinal "
                "mode from dynamic stretching)",
                "multibody 'k_t = 0': the pinned exudyn chain on the same span length; 'identified': span length and "
                "k_t fitted to the measured frequencies (so its agreement with them is by construction)",
                "undamped natural frequencies; Fig 5 analogue with the modal damping stated in its title"]
    captions = {
        "frequencies": "Each model's f1-f4 divided by the measured value (1 = exact). Look at modes 3 and 4: the "
                       "continuum falls away, the pinned chain sits between, the identified chain on the line "
                       "(fitted to it).",
        "kt_vs_length": "The bushing bending stiffness k_t identified at each assumed span length (band: 95 % CI) "
                        "and the fit's chi² (dotted). Look at the slope: k_t is only as well known as the length.",
        "fig5_accelerance": "Fig 5 analogue: transverse and longitudinal accelerance and load-cell force of the "
                            "multibody test span driven along the chord; dotted lines labelled with the measured "
                            "natural frequencies. Look at where the transverse peaks sit against the labels, and at the "
                            "longitudinal peaks, which are force zeros, not the fixed-fixed rod mode.",
    }
    return summary, settings, captions


def _records(df) -> list:
    """A DataFrame's rows as strict-JSON records."""
    return json_clean(df.to_dict(orient="records"))


def _figure_frequencies(table, tension_n):
    from comparisons.output import pyplot
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4))
    tr = table[table["kind"] == "transverse"]
    x = tr["mode"].to_numpy()
    for col, mk, lab in (("measured_hz", "ko", "measured"), ("paper_theory_hz", "kx", "paper theory"),
                         ("continuum_hz", "s", "continuum (quasi-static)"), ("multibody_hz", "^", "multibody k_t = 0"),
                         ("multibody_identified_hz", "v", "multibody identified L, k_t")):
        ax.plot(x, tr[col].to_numpy() / tr["measured_hz"].to_numpy(), mk, label=lab, mfc="none" if mk != "ko" else None)
    ax.axhline(1.0, color="0.7", lw=0.8)
    ax.set_xticks(x)
    ax.set_xlabel("transverse mode n")
    ax.set_ylabel("frequency / measured")
    ax.set_title(f"Test span, Table 1 ({tension_n / 1000:.1f} kN static tension)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _figure_profile(prof_df, full, base):
    from comparisons.output import pyplot
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(7, 4))
    L = prof_df["span_length_m"].to_numpy()
    ax.fill_between(L, prof_df["kt_ci_low"], prof_df["kt_ci_high"], color="C0", alpha=0.2, label="95 % CI at fixed L")
    ax.plot(L, prof_df["bending_stiffness_nm_per_rad"], "C0o-", label="k_t identified at assumed L")
    lo, hi = full.ci["span_length_m"]
    klo, khi = full.ci["bending_stiffness_nm_per_rad"]
    ax.errorbar([full.span_length_m], [full.bending_stiffness_nm_per_rad],
                xerr=[[full.span_length_m - lo], [hi - full.span_length_m]],
                yerr=[[full.bending_stiffness_nm_per_rad - klo], [khi - full.bending_stiffness_nm_per_rad]],
                fmt="C3s", capsize=3, label="joint fit (L, k_t)")
    ax.axvline(base.span_length_m, color="0.5", ls="--", lw=0.8, label="inferred L (data)")
    ax.set_xlabel("assumed span length L, m")
    ax.set_ylabel("k_t, N m/rad")
    ax2 = ax.twinx()
    ax2.plot(L, prof_df["chi2"], "C2:", label="chi2")
    ax2.set_ylabel("chi2 of the fixed-L fit", color="C2")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def tension_sweep(tensions_n, fmax_hz: float = 150.0, continuum_modes=None, **build_kwargs) -> list:
    """Frequencies vs static tension (paper sec 3.1: 10-20 klbf, 44.5-89.1 kN).

    Parameters
    ----------
    tensions_n : sequence of float, N
    fmax_hz : float
    continuum_modes : callable(span_params, fmax_hz) -> sequence of Hz, optional
        Continuum reference (e.g. ``continuum.modes.test_span_modes``) evaluated at each tension.

    Returns
    -------
    list of dict
        ``tension_n``, ``static_tension_n``, ``frequencies_hz``, ``kind``, ``continuum_hz``.
    """
    from multibody.rig import build_test_span, span_modes

    rows = []
    for tension in tensions_n:
        model = build_test_span(tension_n=tension, **build_kwargs)
        modes = span_modes(model, fmax_hz)
        row = {"tension_n": float(tension), "static_tension_n": model.static_tension_n,
               "frequencies_hz": [float(v) for v in modes.frequencies_hz], "kind": list(modes.kinds)}
        if continuum_modes is not None:
            row["continuum_hz"] = [float(v) for v in continuum_modes(model.params, fmax_hz)]
        rows.append(row)
    return rows
