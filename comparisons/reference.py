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
(statics, modes and Fig 8 peaks of the exudyn circuit).
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from continuum.shared.errors import TrackvibError
from continuum.shared.metrics import refined_peak


def reference_dir() -> Path:
    """Folder of the reference files (source tree or installed ``trackvib_data.reference``)."""
    from continuum.shared.params import data_dir
    return data_dir() / "reference"


@dataclass(frozen=True)
class Tolerance:
    """Comparison tolerance of one key: ``|a - b| <= atol + rtol |b|``; ``why`` states the reason."""

    rtol: float
    atol: float
    why: str

    def to_dict(self) -> dict:
        return {"rtol": self.rtol, "atol": self.atol, "why": self.why}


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


SETS = {"continuum_test_span": continuum_test_span, "continuum_circuit": continuum_circuit,
        "continuum_forced": continuum_forced, "multibody_test_span": multibody_test_span,
        "multibody_circuit": multibody_circuit}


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


def compare(stored: dict, fresh: dict) -> list:
    """Differences between a stored and a freshly computed set: list of one-line messages."""
    problems = []
    sv, fv, tol = stored["values"], fresh["values"], stored["tolerances"]
    for key in sorted(set(sv) | set(fv)):
        if key not in fv:
            problems.append(f"{key}: in the reference, no longer computed")
            continue
        if key not in sv:
            problems.append(f"{key}: computed, not in the reference (rewrite the references)")
            continue
        a, b = fv[key], sv[key]
        t = tol.get(key, {"rtol": 0.0, "atol": 0.0})
        if isinstance(b, list) and b and isinstance(b[0], (str, bool)) or isinstance(b, (str, bool)) \
                or (isinstance(b, int) and not isinstance(b, bool)) or (isinstance(b, list) and b and
                                                                         isinstance(b[0], int) and
                                                                         not isinstance(b[0], bool)):
            if a != b:
                problems.append(f"{key}: {a!r} != reference {b!r}")
            continue
        av, bv = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
        if av.shape != bv.shape:
            problems.append(f"{key}: {av.size} values, reference has {bv.size}")
            continue
        bad = np.abs(av - bv) > t["atol"] + t["rtol"] * np.abs(bv)
        if np.any(bad):
            i = int(np.argmax(bad))
            problems.append(f"{key}[{i}]: {av[i]:.12g} vs reference {bv[i]:.12g} "
                            f"(rtol {t['rtol']:g}, atol {t['atol']:g}; {int(bad.sum())} of {bad.size} differ)")
    return problems


def check(names=None) -> dict:
    """Recompute and compare the stored sets; {name: [problems]}."""
    return {name: compare(read(name), compute(name)) for name in names or SETS}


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
