"""Frozen reference results of the canonical cases (regression references, ``data/reference/*.json``).

``python -m comparisons.reference --write [SET ...]`` recomputes the reference sets and writes one
JSON file per set; ``python -m comparisons.reference --check [SET ...]`` recomputes and compares
(exit 1 on a difference); ``tests/comparisons/test_regression.py`` does the same in the test run.
A change in either model that moves a frozen number beyond its tolerance is caught; when the move
is intended, rewrite the references with ``--write`` and say why in the commit.

Each file holds ``{"set", "description", "command", "values": {key: value}, "tolerances": {key:
{"rtol", "atol", "why"}}}``; values are floats, lists of floats, ints or strings (strings and ints
compare exactly, numbers by ``|a - b| <= atol + rtol |b|`` elementwise with equal lengths).  No
timestamps or revisions: rewriting unchanged models leaves the files byte-identical.

Sets (see :data:`SETS`): ``continuum_test_span``, ``continuum_circuit``, ``continuum_forced``
(Fig 8 and Fig 9 peaks of the 8-mode continuum), ``multibody_test_span``, ``multibody_circuit``
(statics, modes and Fig 8 peaks of the exudyn circuit), and the report's headlines:
``continuum_circuit_shapes`` / ``multibody_circuit_shapes`` (mode shapes at fixed points, compared
by MAC), ``continuum_bump`` (Fig 11: bump-course RMS and peak per span), ``vehicle`` (hull and
wheel-hop frequencies, roadarm statistics over the course), ``table1_identification`` (L, k_t and
their intervals), ``accuracy_crossings`` (lambda/L_pitch at 10, 5, 1 %).

The folder is ``data/reference`` unless ``$TRACKVIB_REFERENCE_DIR`` names another one.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from continuum.shared.errors import TrackvibError
from continuum.shared.metrics import refined_peak


#: environment variable naming another folder of reference files (tests, a user's own frozen copy)
REFERENCE_DIR_ENV = "TRACKVIB_REFERENCE_DIR"


def reference_dir() -> Path:
    """Folder of the reference files: ``$TRACKVIB_REFERENCE_DIR`` when set, else the source tree's or
    the installed ``trackvib_data.reference``."""
    import os

    override = os.environ.get(REFERENCE_DIR_ENV)
    if override:
        return Path(override)
    from continuum.shared.params import data_dir
    return data_dir() / "reference"


@dataclass(frozen=True)
class Tolerance:
    """Comparison tolerance of one key: ``|a - b| <= atol + rtol |b|``; ``why`` states the reason."""

    rtol: float
    atol: float
    why: str
    #: ``"mac"``: the value is a list of mode shapes (lists of numbers); each passes when
    #: ``1 - MAC(new, ref) <= atol`` (sign and scale free); ``""``: elementwise as above
    compare: str = ""

    def to_dict(self) -> dict:
        out = {"rtol": self.rtol, "atol": self.atol, "why": self.why}
        if self.compare:
            out["compare"] = self.compare
        return out


EXACT = Tolerance(0.0, 0.0, "discrete result (kind, count, span number): must not change")


# ----------------------------------------------------------------------------- helpers
def _floats(values) -> list:
    return [float(v) for v in np.asarray(values, dtype=float).ravel()]


#: The benchmark's one peak rule (log-parabola refinement), see :func:`continuum.shared.metrics.refined_peak`.
_peak = refined_peak


# ----------------------------------------------------------------------------- the sets
def continuum_test_span() -> tuple:
    """The 7-pitch test span, continuum: quasi-static and dynamic-stretching modes."""
    from comparisons import cases
    from continuum.modes import test_span_modes
    from continuum.span import SpanElement, irvine_frequencies_hz

    p = cases.test_span()
    span = SpanElement.from_track(p.track, p.static_tension_n, p.span_length_m)
    irvine, symmetric = irvine_frequencies_hz(span, 150.0)
    dyn = test_span_modes(p, 100.0, stretching="dynamic")
    values = {"quasi_static_frequencies_hz": _floats(irvine),
              "quasi_static_symmetric": [bool(s) for s in symmetric],
              "dynamic_frequencies_hz": _floats(dyn.frequencies_hz),
              "dynamic_kinds": list(dyn.kind),
              "irvine_lambda_sq": float(span.irvine_lambda_sq)}
    tol = {"quasi_static_frequencies_hz": Tolerance(1e-9, 0.0, "closed form, roots by brentq to 1e-15: 1e-9 leaves "
                                                    "room for libm differences only"),
           "quasi_static_symmetric": EXACT,
           "dynamic_frequencies_hz": Tolerance(1e-8, 0.0, "exact transfer-matrix roots refined to ~1e-12 relative; "
                                               "1e-8 for platform differences in the matrix exponential"),
           "dynamic_kinds": EXACT,
           "irvine_lambda_sq": Tolerance(1e-12, 0.0, "closed form of the data")}
    return values, tol, "Continuum 7-pitch test span (data/test_span.toml): Irvine quasi-static frequencies < 150 Hz, " \
                        "dynamic-stretching modes < 100 Hz (continuum.modes.test_span_modes)"


def continuum_circuit() -> tuple:
    """The circuit of Table 3, continuum: modes below 20 Hz, both stretching variants."""
    from comparisons import cases
    from continuum.modes import circuit_modes

    params = cases.circuit()
    qs = circuit_modes(params, 20.0)
    dyn = circuit_modes(params, 20.0, stretching="dynamic")
    values = {"quasi_static_frequencies_hz": _floats(qs.frequencies_hz), "quasi_static_kinds": list(qs.kind),
              "quasi_static_dominant_span": [int(v) for v in qs.dominant_span],
              "dynamic_frequencies_hz": _floats(dyn.frequencies_hz), "dynamic_kinds": list(dyn.kind),
              "dynamic_dominant_span": [int(v) for v in dyn.dominant_span]}
    root = Tolerance(1e-8, 0.0, "roots of R(w) with exact (Wittrick-Williams) counting, refined to ~1e-12 relative; "
                                "1e-8 for platform differences (geometry solved by fsolve to ~1e-15)")
    tol = {"quasi_static_frequencies_hz": root, "dynamic_frequencies_hz": root,
           "quasi_static_kinds": EXACT, "quasi_static_dominant_span": EXACT,
           "dynamic_kinds": EXACT, "dynamic_dominant_span": EXACT}
    return values, tol, "Continuum circuit (Table 3, data/geometry.toml): all modes < 20 Hz, quasi-static and " \
                        "dynamic stretching (continuum.modes.circuit_modes)"


def continuum_forced() -> tuple:
    """Fig 8 and Fig 9 peaks of the paper's 8-mode continuum (5 % modal damping)."""
    from comparisons import cases
    from continuum import forcing
    from continuum.shared.params import MPH

    params = cases.circuit()
    f8 = cases.fig8()
    freq = np.linspace(f8.frequency_min_hz, f8.frequency_max_hz, 1401)[1:]
    h = forcing.harmonic_response(params, freq, input=f8.input, direction=f8.direction, amplitude_m=f8.amplitude_m,
                                  modes=8, damping=params.modal_damping_ratio)
    f9 = cases.fig9()
    speeds = np.linspace(f9.speed_min_mph, f9.speed_max_mph, 701)
    speeds = speeds[speeds > 0] * MPH
    pol = forcing.polygonal_response(params, speeds, modes=8, damping=params.modal_damping_ratio)
    values = {}
    for name, x, y in (("fig8_midspan", freq, h.midspan_transverse_m), ("fig8_tension", freq, h.dynamic_tension_n),
                       ("fig9_midspan", speeds, pol.midspan_transverse_m)):
        peaks = [_peak(x, y[:, i]) for i in range(5)]
        unit_x = "speed_m_s" if name.startswith("fig9") else "frequency_hz"
        unit_y = "n" if name.endswith("tension") else "m"
        values[f"{name}_peak_{unit_x}"] = [p[0] for p in peaks]
        values[f"{name}_peak_amplitude_{unit_y}"] = [p[1] for p in peaks]
    why = ("8-mode modal response on a fixed grid, peak refined by a log-parabola (continuous in the data); "
           "1e-6 relative: far above round-off, far below any modelling change")
    tol = {k: Tolerance(1e-6, 0.0, why) for k in values}
    return values, tol, "Continuum forced response, 8 modes, 5 % damping: peak frequency/speed and amplitude per span " \
                        "of Fig 8 (mid-span transverse and dynamic tension, 3.05 cm longitudinal front-roadwheel input, " \
                        "1400 points to 14 Hz) and Fig 9 (mid-span transverse, polygonal action, 700 speeds to 7 mph)"


def multibody_test_span() -> tuple:
    """The 7-pitch test span, exudyn chain: statics and modes at k_t = 0 and k_t = 2000 N m/rad."""
    from multibody.rig import build_test_span, span_modes

    values = {}
    for label, kt in (("kt0", 0.0), ("kt2000", 2000.0)):
        model = build_test_span(bending_stiffness_nm_per_rad=kt)
        modes = span_modes(model, 150.0)
        values[f"{label}_frequencies_hz"] = _floats(modes.frequencies_hz)
        values[f"{label}_kinds"] = list(modes.kinds)
        values[f"{label}_node_counts"] = [int(v) for v in modes.node_counts]
        values[f"{label}_static_tension_n"] = float(model.static_tension_n)
        values[f"{label}_static_sag_m"] = float(model.static_sag_m)
    freq = Tolerance(1e-6, 0.0, "linearised about an exudyn static state solved to a 1e-8 relative Newton residual; "
                                "the eigen-solve is exact to ~1e-12: 1e-6 covers solver-path differences")
    tol = {}
    for label in ("kt0", "kt2000"):
        tol[f"{label}_frequencies_hz"] = freq
        tol[f"{label}_kinds"] = EXACT
        tol[f"{label}_node_counts"] = EXACT
        tol[f"{label}_static_tension_n"] = Tolerance(1e-6, 0.0, "load-cell tension of the solved state (target met "
                                                               "to 1e-7 by the pitch-length correction)")
        tol[f"{label}_static_sag_m"] = Tolerance(1e-6, 0.0, "sag of the solved state; Newton tolerance 1e-8")
    return values, tol, "Multibody 7-pitch test span (multibody.test_span): static tension, sag and all modes < 150 Hz " \
                        "at k_t = 0 and 2000 N m/rad"


def multibody_circuit() -> tuple:
    """The exudyn circuit (multibody.circuit): statics, modes < 20 Hz, Fig 8 harmonic-response peaks."""
    from multibody import circuit as cc
    from multibody import circuit_response as cr

    model = cc.build_circuit()
    static = cc.solve_static(model)
    modes = cc.modes(model, 20.0)
    h = cr.harmonic_response(model)
    values = {"pitches": int(model.pitch_count),
              "mean_tension_n": _floats(static.mean_tension_n), "midspan_sag_m": _floats(static.midspan_sag_m),
              "frequencies_hz": _floats(modes.frequencies_hz), "kinds": list(modes.kinds),
              "dominant_span": [int(v) for v in modes.dominant_span]}
    for name, data, unit in (("fig8_midspan", h.midspan_transverse_amplitude_m, "m"),
                             ("fig8_tension", h.dynamic_tension_amplitude_n, "n")):
        peaks = [_peak(h.frequency_hz, data[s]) for s in cc.SPANS]
        values[f"{name}_peak_frequency_hz"] = [p[0] for p in peaks]
        values[f"{name}_peak_amplitude_{unit}"] = [p[1] for p in peaks]
    state = Tolerance(1e-6, 0.0, "exudyn static state (Newton residual 1e-8 relative, tensioner secant to the target "
                                 "mean tension) and sparse shift-invert eigen-solve (tol 1e-12): 1e-6 covers "
                                 "solver-path differences")
    peak = Tolerance(1e-5, 0.0, "modal superposition over all modes, 5 % damping, 1401 frequencies to 14 Hz; peak "
                                "refined by a log-parabola: 1e-5 (inherits the 1e-6 of the modes, amplified near the "
                                "peak)")
    tol = {"pitches": EXACT, "mean_tension_n": state, "midspan_sag_m": state, "frequencies_hz": state,
           "kinds": EXACT, "dominant_span": EXACT}
    tol.update({k: peak for k in values if k.startswith("fig8_")})
    return values, tol, "Multibody circuit (multibody.circuit on data/geometry.toml, data/circuit_multibody.toml): " \
                        "pitch count, mean static tension and mid-span sag per span, modes < 20 Hz (kind, dominant " \
                        "span), Fig 8 peaks per span (3.05 cm longitudinal front-roadwheel input, 5 % modal damping)"


# ----------------------------------------------------------------------------- headline sets (issue 18)
def _unit_shapes(columns) -> list:
    """Shape columns (n_points, n_modes) -> list of shapes, each scaled to max |x| = 1 with its
    largest component positive (a deterministic file; the comparison is by MAC, sign-free)."""
    a = np.asarray(columns, dtype=float)
    out = []
    for j in range(a.shape[1]):
        col = a[:, j]
        k = int(np.argmax(np.abs(col)))
        out.append(_floats(col / col[k]))
    return out


#: fractions of each free span at which the frozen circuit mode shapes are sampled
SHAPE_FRACTIONS = tuple(i / 10 for i in range(11))


def continuum_circuit_shapes() -> tuple:
    """Mode shapes of the continuum circuit (Table 3, quasi-static), sampled at fixed points."""
    from comparisons import cases
    from continuum.modes import circuit_modes

    m = circuit_modes(cases.circuit(), 20.0)
    v_blocks, u_blocks = [], []
    for span in range(1, 6):
        s = np.asarray(SHAPE_FRACTIONS) * m.chain.spans[span - 1].length_m
        v = np.empty((s.size, m.n_modes))
        u = np.empty_like(v)
        for j in range(m.n_modes):
            u[:, j], v[:, j], _ = m.fields(j, span, s)
        v_blocks.append(v)
        u_blocks.append(u)
    radii = np.array([w.radius_m for w in cases.circuit().wheels])
    arcs = m.wheel_rotations_rad * radii[:, None]          # wheel rim motion r theta, m
    values = {"frequencies_hz": _floats(m.frequencies_hz),
              "shapes": _unit_shapes(np.vstack(v_blocks + u_blocks + [arcs]))}
    mac = Tolerance(0.0, 1e-10, "1 - MAC against the frozen shape (sign and scale free); shapes are null vectors of "
                                "R(w) at roots refined to ~1e-12: a 1e-8 change of one span length moves 1 - MAC by "
                                "< 1e-15 (measured), 1 % by 1e-6 (V) to 2e-5 (U): 1e-10 (a shape direction change "
                                "of 1e-5 rad) lies between; the closest mode pair below 20 Hz is 0.3 % apart, so the "
                                "shapes do not mix under round-off")
    values_tol = {"frequencies_hz": Tolerance(1e-8, 0.0, "as continuum_circuit: exact roots refined to ~1e-12"),
                  "shapes": mac}
    return values, values_tol, ("Continuum circuit mode shapes (quasi-static, all modes < 20 Hz), one vector per mode: "
                                "transverse V of spans 1-5, then longitudinal U of spans 1-5, at 11 equally spaced "
                                "fractions of each span, then the rim motions r theta of the idler, rollers and "
                                "sprocket (m); compared by MAC")


@lru_cache(maxsize=1)
def _multibody_circuit_modes():
    from multibody import circuit as cc

    model = cc.build_circuit()
    cc.solve_static(model)
    return model, cc.modes(model, 20.0)


def multibody_circuit_shapes() -> tuple:
    """Mode shapes of the exudyn circuit at its pins (transverse and longitudinal, every free span)."""
    from comparisons.studies.circuit import multibody_pin_shapes

    _, modes = _multibody_circuit_modes()
    shapes = multibody_pin_shapes(modes)
    values = {"frequencies_hz": _floats(modes.frequencies_hz), "kinds": list(modes.kinds),
              "pin_counts": [int(len(modes.pin_shapes[s][0])) for s in range(1, 6)],
              "shapes": _unit_shapes(shapes)}
    mac = Tolerance(0.0, 1e-8, "1 - MAC against the frozen pin shape; eigenvectors of the shift-invert solve "
                               "(tol 1e-12) about a static state solved to 1e-8; the closest pair (11.119 / 11.125 Hz, "
                               "5e-4 apart) mixes by ~delta / 5e-4 under a relative stiffness perturbation delta, "
                               "1 - MAC ~ 4e6 delta^2: 1e-8 tolerates delta = 5e-5 (the statics are good to 1e-8) and "
                               "is a shape direction change of 1e-4 rad")
    tol = {"frequencies_hz": Tolerance(1e-6, 0.0, "as multibody_circuit (Newton 1e-8, shift-invert 1e-12)"),
           "kinds": EXACT, "pin_counts": EXACT, "shapes": mac}
    return values, tol, ("Multibody circuit mode shapes (all modes < 20 Hz), one vector per mode: transverse V of the "
                         "static pins of spans 1-5, then longitudinal U (comparisons.studies.circuit."
                         "multibody_pin_shapes); compared by MAC")


#: Welch PSD bands of the roadarm angles, Hz: hull pitch/bounce (0.6-0.9 Hz), obstacle passing,
#: track/span band, wheel hop (15.5 Hz), above
ROADARM_BANDS_HZ = (0.0, 2.0, 5.0, 10.0, 20.0, 50.0)


def _band_energies(f, p, edges=ROADARM_BANDS_HZ) -> list:
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (f >= lo) & (f < hi)
        out.append(float(np.trapezoid(p[m], f[m])))
    return out


#: window (s) and sampling (Hz) of the ``first_window_*`` roadarm statistics of the vehicle set
FIRST_WINDOW_S = 1.5
FIRST_WINDOW_RATE_HZ = 200.0

_NEWTON = ("the exudyn run uses a modified-Newton relative tolerance of 1e-6, so a different platform or BLAS may "
           "change the iterates at that level (~1e-7 rad on alpha, data/vehicle.toml); the run is not chaotic: a "
           "1e-10 relative change of the contact stiffness moves every output by <= 1e-10 relative (measured)")


def vehicle() -> tuple:
    """Pitch-plane vehicle: hull and wheel-hop frequencies, roadarm statistics over the bump course."""
    from comparisons.studies import forced
    from multibody.vehicle import natural_frequencies_hz, roadarm_psd

    freqs = np.sort(natural_frequencies_hz(count=3))
    hist = forced.bump_histories()            # the report's full course, 1000 Hz (cached per process)
    f, p_front, p_rear = roadarm_psd(hist)
    values = {"hull_pitch_hz": float(freqs[0]), "hull_bounce_hz": float(freqs[1]), "wheel_hop_hz": float(freqs[2]),
              "course_duration_s": float(hist.time_s[-1]), "speed_m_s": float(hist.speed_m_s)}
    for name, a in (("alpha_front", hist.alpha_front_rad), ("alpha_rear", hist.alpha_rear_rad)):
        values[f"{name}_rms_rad"] = float(np.sqrt(np.mean(a ** 2)))
        values[f"{name}_peak_rad"] = float(np.max(np.abs(a)))
    values["alpha_front_psd_band_energy_rad2"] = _band_energies(f, p_front)
    values["alpha_rear_psd_band_energy_rad2"] = _band_energies(f, p_rear)
    # the first FIRST_WINDOW_S of the course at 200 Hz (the front wheel over the first obstacle): the
    # independent value of the short `trackvib bump --model multibody` run in the tests
    step = int(round(hist.sample_rate_hz / FIRST_WINDOW_RATE_HZ))
    first = hist.time_s <= FIRST_WINDOW_S + 1e-9
    for name, a in (("alpha_front", hist.alpha_front_rad), ("alpha_rear", hist.alpha_rear_rad)):
        w = a[first][::step]
        values[f"first_window_{name}_rms_rad"] = float(np.sqrt(np.mean(w ** 2)))
        values[f"first_window_{name}_peak_rad"] = float(np.max(np.abs(w)))
    values["hull_bounce_rms_m"] = float(np.sqrt(np.mean(hist.hull_bounce_m ** 2)))
    values["hull_pitch_rms_rad"] = float(np.sqrt(np.mean(hist.hull_pitch_rad ** 2)))
    values["max_jounce_m"] = float(hist.max_jounce_m)
    values["lift_off_fraction"] = float(hist.lift_off_fraction)
    freq = Tolerance(1e-6, 0.0, "exudyn linearisation about a static state solved by Newton (1e-9 of the geometry) "
                                "and a dense eigen-solve: round-off only; the hand 2-dof model agrees to 0.5 % "
                                "(tests/multibody/test_vehicle.py)")
    time_tol = Tolerance(1e-4, 0.0, _NEWTON + "; 1e-4 relative is 100 x the Newton level and still 1/300 of the "
                                    "3 % a +4 % torsion-bar change moves the hull bounce")
    tol = {k: time_tol for k in values}
    tol.update({"hull_pitch_hz": freq, "hull_bounce_hz": freq, "wheel_hop_hz": freq,
                "course_duration_s": Tolerance(1e-12, 0.0, "data/excitations.toml course, sampled at 1000 Hz"),
                "speed_m_s": Tolerance(1e-12, 0.0, "data/excitations.toml course speed"),
                "lift_off_fraction": Tolerance(0.0, 1e-4, "fraction of (sample, station) pairs off the road: one pair "
                                                          "flipping at a touch-down instant moves it by 1/(7 x 90001) "
                                                          "= 1.6e-6; 1e-4 absolute allows ~60 such flips")})
    band = ", ".join(f"{a:g}-{b:g}" for a, b in zip(ROADARM_BANDS_HZ[:-1], ROADARM_BANDS_HZ[1:]))
    return values, tol, ("Pitch-plane vehicle (multibody/vehicle.py, data/vehicle.toml): exudyn hull pitch, bounce "
                         "and wheel-hop frequencies; over the whole bump course (the report's, 1000 Hz sampling) "
                         "roadarm alpha_1 / alpha_5 RMS and peak (also over the first 1.5 s at 200 Hz: the front "
                         "wheel over the first obstacle), Welch PSD (10 s Hann segments) energies in the "
                         f"bands {band} Hz, hull bounce/pitch RMS, largest jounce, lift-off fraction")


def continuum_bump() -> tuple:
    """The continuum over the bump course driven by the vehicle's roadarm histories (Fig 11 headlines)."""
    from comparisons.report import ReportContext
    from comparisons.studies import forced

    circuit = params_circuit()
    hist, cont = forced._bump(ReportContext(quick=False, progress=False), circuit, circuit.modal_damping_ratio)
    rows = forced._bump_rows(hist, cont, None)
    values = {"duration_s": float(hist.time_s[-1])}
    for key in ("continuum_rms_m", "continuum_peak_m", "continuum_tension_peak_n", "continuum_min_clearance_m"):
        values[f"{key[len('continuum_'):]}"] = [float(r[key]) for r in rows]
    values["span3_energy_below_5hz_fraction"] = float(
        forced._span3_energy_below(cont, None, forced.BUMP_ENERGY_SPLIT_HZ)["continuum"])
    lin = Tolerance(1e-4, 0.0, "the continuum is linear in the roadarm histories (modal superposition, exact "
                               "discretisation): it inherits their reproducibility; " + _NEWTON)
    tol = {k: lin for k in values}
    tol["duration_s"] = Tolerance(1e-12, 0.0, "data/excitations.toml course, sampled at 1000 Hz")
    return values, tol, ("Continuum bump course (comparisons/studies/forced.py, 8 modes, 5 % damping, polygonal "
                         "action at the course speed): per span 1-5 the mid-span transverse RMS and peak |v|, peak "
                         "dynamic tension and smallest hull clearance over the whole course; span-3 energy fraction "
                         "below 5 Hz")


def params_circuit():
    from comparisons import cases
    return cases.circuit()


@lru_cache(maxsize=1)
def _table1_identification():
    from comparisons.studies import table1
    return table1.identify(table1.measured_table1(), table1.measurement_sigmas())


def table1_identification() -> tuple:
    """Table 1 identification: span length L and bushing k_t fitted to the measured frequencies."""
    ident = _table1_identification()
    values = {"span_length_m": float(ident.span_length_m),
              "bending_stiffness_nm_per_rad": float(ident.bending_stiffness_nm_per_rad),
              "span_length_ci_m": _floats(ident.ci["span_length_m"]),
              "bending_stiffness_ci_nm_per_rad": _floats(ident.ci["bending_stiffness_nm_per_rad"]),
              "span_length_std_assumed_m": float(ident.std_assumed["span_length_m"]),
              "bending_stiffness_std_assumed_nm_per_rad": float(ident.std_assumed["bending_stiffness_nm_per_rad"]),
              "chi2": float(ident.chi2), "dof": int(ident.dof), "model_hz": _floats(ident.model_hz)}
    est = Tolerance(1e-5, 0.0, "least-squares optimum (xtol 1e-10) of frequencies reproducible to ~1e-9: two start "
                               "values (k_t 2500 N m/rad, L 1.62 m) give estimates within 6e-7 (k_t) and 7e-8 (L); "
                               "1e-5 is ~10 x that and 1e-4 of the intervals' half width")
    ci = Tolerance(1e-5, 0.0, "Student-t interval from the central-difference Jacobian at the optimum: the two start "
                              "values give interval ends within 1.2e-6; 1e-5 ~ 10 x")
    tol = {k: est for k in values}
    tol.update({"span_length_ci_m": ci, "bending_stiffness_ci_nm_per_rad": ci,
                "span_length_std_assumed_m": ci, "bending_stiffness_std_assumed_nm_per_rad": ci,
                "chi2": Tolerance(1e-6, 0.0, "the minimum of the objective is flat: start values change it by 1e-11"),
                "dof": EXACT,
                "model_hz": Tolerance(1e-6, 0.0, "model frequencies at the optimum: estimates to 1e-5 move them by "
                                                 "< 1e-6 (f ~ L^-1, k_t enters weakly)")})
    return values, tol, ("Table 1 identification (comparisons/studies/table1.py identify): span length and bushing "
                         "bending stiffness fitted to the five measured frequencies (data/table1.csv, sigmas of "
                         "data/identification.toml), 95 % intervals scaled by the residual variance, chi2, model "
                         "frequencies at the optimum")


def accuracy_crossings() -> tuple:
    """lambda/L_pitch crossings of the accuracy study (full sweep, 3-60 pitches), both families."""
    from comparisons.report import ReportContext
    from comparisons.studies import accuracy

    ident = _table1_identification()

    class _Table1:
        missing = None
        results = {"identified_bending_stiffness_nm_per_rad": float(ident.bending_stiffness_nm_per_rad),
                   "identified_span_length_m": float(ident.span_length_m)}

    families, _ = accuracy._family_parameters(ReportContext(quick=False, progress=False, results={"table1": _Table1()}))
    by_family = accuracy.sweep(families, accuracy.PITCHES_FULL)
    values = {}
    for name, res in by_family.items():
        r, e, *_ = accuracy.samples(res)
        cross = accuracy.crossings(r, e)
        values[f"{name}_lambda_over_pitch_at_error"] = [float(cross[f"{100 * t:g}"]) for t in accuracy.THRESHOLDS]
        values[f"{name}_max_abs_error"] = float(np.max(np.abs(e)))
        values[f"{name}_samples"] = int(r.size)
    cross = Tolerance(1e-6, 0.0, "the crossing is interpolated (or a sample ratio) between samples of e reproducible "
                                 "to ~1e-9 (exudyn statics 1e-8 and eigen-solve, Irvine roots); it jumps only when "
                                 "a sample's |e| crosses a threshold, and the closest sample is 4.6e-4 relative away "
                                 "from its threshold")
    tol = {k: (EXACT if k.endswith("_samples") else cross) for k in values}
    return values, tol, ("Accuracy vs lambda/L_pitch (comparisons/studies/accuracy.py, full sweep 3-60 pitches): "
                         "lambda/L_pitch beyond which every |e| < 10 %, 5 %, 1 %, for k_t = 0 and for the Table 1 "
                         "identified k_t and pitch; largest |e| and sample count per family")


SETS = {"continuum_test_span": continuum_test_span, "continuum_circuit": continuum_circuit,
        "continuum_forced": continuum_forced, "multibody_test_span": multibody_test_span,
        "multibody_circuit": multibody_circuit, "continuum_circuit_shapes": continuum_circuit_shapes,
        "multibody_circuit_shapes": multibody_circuit_shapes, "continuum_bump": continuum_bump,
        "vehicle": vehicle, "table1_identification": table1_identification,
        "accuracy_crossings": accuracy_crossings}


# ----------------------------------------------------------------------------- read / write / compare
def compute(name: str) -> dict:
    """Recompute reference set ``name``: {"set", "description", "command", "values", "tolerances"}."""
    if name not in SETS:
        raise TrackvibError(f"unknown reference set {name!r}; valid: {', '.join(SETS)}")
    values, tol, description = SETS[name]()
    if set(values) != set(tol):
        raise TrackvibError(f"reference set {name}: every value needs a tolerance")
    return {"set": name, "description": description, "command": "python -m comparisons.reference --write",
            "values": values, "tolerances": {k: tol[k].to_dict() for k in values}}


def path_of(name: str) -> Path:
    return reference_dir() / f"{name}.json"


def write(names=None) -> list:
    """Recompute and write the sets (all by default), atomically; returns the written paths."""
    from comparisons.output import write_text

    out = []
    for name in names or SETS:
        data = compute(name)
        path = path_of(name)
        write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")
        path.chmod(0o644)
        out.append(path)
    return out


def read(name: str) -> dict:
    """The stored reference set ``name`` (TrackvibError if missing)."""
    path = path_of(name)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise TrackvibError(f"reference file {path} is missing: run python -m comparisons.reference --write {name}") \
            from None


def _diff(key, message, value=None, reference=None, index=None, t=None, metric=None) -> dict:
    t = t or {}
    return {"key": key, "index": index, "value": value, "reference": reference, "rtol": t.get("rtol"),
            "atol": t.get("atol"), "compare": t.get("compare", "value"), "metric": metric, "message": message}


def _is_exact(b) -> bool:
    if isinstance(b, (str, bool)) or (isinstance(b, int) and not isinstance(b, bool)):
        return True
    return isinstance(b, list) and bool(b) and (isinstance(b[0], (str, bool)) or
                                                (isinstance(b[0], int) and not isinstance(b[0], bool)))


def differences(stored: dict, fresh: dict) -> list:
    """Differences between a stored and a freshly computed set, one dict per differing key.

    Each: ``key``, ``index`` (element or shape number, None for the whole key), ``value`` (new),
    ``reference`` (stored), ``rtol``, ``atol``, ``compare`` ("value" or "mac"), ``metric`` (1 - MAC
    for shapes), ``message`` (one line naming all of them).  Empty when the set passes.
    """
    out = []
    sv, fv, tol = stored["values"], fresh["values"], stored["tolerances"]
    for key in sorted(set(sv) | set(fv)):
        t = tol.get(key, {"rtol": 0.0, "atol": 0.0})
        if key not in fv:
            out.append(_diff(key, f"{key}: in the reference, no longer computed", reference=sv[key], t=t))
            continue
        if key not in sv:
            out.append(_diff(key, f"{key}: computed, not in the reference (rewrite the references)", value=fv[key]))
            continue
        a, b = fv[key], sv[key]
        if t.get("compare") == "mac":
            out.extend(_compare_mac(key, a, b, t))
            continue
        if _is_exact(b):
            if a != b:
                out.append(_diff(key, f"{key}: {a!r} != reference {b!r} (must be equal)", a, b, t=t))
            continue
        av, bv = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
        if av.shape != bv.shape:
            out.append(_diff(key, f"{key}: {av.size} values, reference has {bv.size}", a, b, t=t))
            continue
        allowed = t["atol"] + t["rtol"] * np.abs(bv)
        bad = np.abs(av - bv) > allowed
        if np.any(bad):
            with np.errstate(divide="ignore", invalid="ignore"):
                excess = np.where(bad, np.abs(av - bv) / np.where(allowed > 0, allowed, np.inf), -1.0)
                excess = np.where(bad & (allowed == 0), np.inf, excess)
            i = int(np.argmax(excess))
            scalar = not isinstance(b, list)
            name = key if scalar else f"{key}[{i}]"
            out.append(_diff(key, f"{name}: {av[i]:.12g} vs reference {bv[i]:.12g} "
                                  f"(rtol {t['rtol']:g}, atol {t['atol']:g}; {int(bad.sum())} of {bad.size} differ)",
                             float(av[i]), float(bv[i]), None if scalar else i, t))
    return out


def compare(stored: dict, fresh: dict) -> list:
    """Differences between a stored and a freshly computed set: list of one-line messages."""
    return [d["message"] for d in differences(stored, fresh)]


def mac(a, b) -> float:
    """Modal assurance criterion |a . b|^2 / (|a|^2 |b|^2) of two shape vectors (1 = same direction)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    den = float(a @ a) * float(b @ b)
    return float((a @ b) ** 2 / den) if den > 0 else (1.0 if not a.any() and not b.any() else 0.0)


def _compare_mac(key, fresh, stored, t) -> list:
    if len(fresh) != len(stored):
        return [_diff(key, f"{key}: {len(fresh)} shapes, reference has {len(stored)}", t=t)]
    bad = []
    for j, (a, b) in enumerate(zip(fresh, stored)):
        if len(a) != len(b):
            return [_diff(key, f"{key}[{j}]: shape of {len(a)} points, reference has {len(b)}", index=j, t=t)]
        loss = 1.0 - mac(a, b)
        if loss > t["atol"]:
            bad.append((j, loss))
    if not bad:
        return []
    j, loss = max(bad, key=lambda x: x[1])
    return [_diff(key, f"{key}[{j}]: 1 - MAC = {loss:.3g} vs the reference shape (tolerance {t['atol']:g}; "
                       f"{len(bad)} of {len(stored)} shapes differ)", index=j, t=t, metric=float(loss))]


def check(names=None) -> dict:
    """Recompute and compare the stored sets; {name: [problems]}."""
    return {name: compare(read(name), compute(name)) for name in names or SETS}


def check_detailed(names=None) -> dict:
    """Recompute and compare the stored sets: {name: {"description", "keys", "differences"}} with
    :func:`differences` per set (empty list = the set passes)."""
    out = {}
    for name in names or SETS:
        stored = read(name)
        fresh = compute(name)
        out[name] = {"description": stored.get("description", ""), "keys": len(stored["values"]),
                     "differences": differences(stored, fresh)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m comparisons.reference", description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help="recompute and write data/reference/<set>.json")
    g.add_argument("--check", action="store_true", help="recompute and compare with the stored files")
    ap.add_argument("sets", nargs="*", help=f"sets (default all): {', '.join(SETS)}")
    args = ap.parse_args(argv)
    try:
        names = args.sets or list(SETS)
        for n in names:
            if n not in SETS:
                raise TrackvibError(f"unknown reference set {n!r}; valid: {', '.join(SETS)}")
        if args.write:
            for path in write(names):
                print(f"wrote {path}")
            return 0
        failed = False
        for name, problems in check(names).items():
            print(f"{name}: {'ok' if not problems else 'DIFFERS'}")
            for p in problems:
                print(f"  {p}")
            failed |= bool(problems)
        return 1 if failed else 0
    except TrackvibError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
