"""Benchmarks of the continuum with issue 16's corrections.

* ``continuum_bump_90s_corrected_s`` (target 0.02 s, issue 16): the 90 s bump of
  ``continuum_bump_90s_s`` (:mod:`bench_continuum_forced`: 90 001 samples at 1 kHz, 8 modes,
  polygonal action at 11 mph) with every cheap correction -- ``wrap-inertia``,
  ``dynamic-stretching``, ``roller-sites``, ``transport``, ``bending`` -- on a prebuilt
  :class:`continuum.corrections.CorrectedModel` (coupled first-order stepping, 8 inputs).
* ``continuum_bump_90s_uncorrected_s``: the same run uncorrected (the ratio's denominator).
* ``continuum_corrected_model_build_s`` (no target): building that corrected model (dynamic
  modes cached, projections, liftings).

Measured (December 2026, one interleaved run of 41 repeats, medians, load average 4.6 on the
2 cores): uncorrected 45.3 ms; corrected 79.9 ms before / 52.9 ms after the
:func:`continuum.modalcoupling.simulate_coupled` speed-up (ratio to uncorrected 1.76 -> 1.17,
1.51x; outputs within 1.4e-12).  cProfile before: the 8 complex first-order ``lfilter`` calls
~40 %, the one output product over 90 001 columns ~30 % (two BLAS threads contending under
load), the complex input array and cos/sin ~25 %.  After: each complex mode one real
second-order ``lfilter`` on (Re, Im), the products in cache-sized column blocks, the steady
harmonic from an exp table, the modal coordinates on first access.  The floor is two real
recursions per complex mode (the uncorrected model: one per real mode), i.e. ~1.2x uncorrected:
~13 ms on an idle machine if the uncorrected keeps its 11.4 ms (benchmarks/README.md).

Measured again 2026-12-21 with one core free (load average 1.3: a full report on the other), 21
interleaved repeats after a warm-up, medians: **corrected 17.3 ms (min 16.7), uncorrected 8.6 ms
(min 8.2), ratio 2.0** -- within the 20 ms target.  ``geometry`` and ``boundary`` change the
model's parameters and sprocket condition, not the stepping, so they are left out of the timed
set (they need the multibody statics: ~2 s, outside the continuum's cost).
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

CHEAP = "wrap-inertia,dynamic-stretching,roller-sites,transport,bending"


def _synthetic():
    path = Path(__file__).with_name("bench_continuum_forced.py")
    spec = importlib.util.spec_from_file_location("trackvib_bench_forced_helper", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.synthetic_roadarm()


def _bump(corrections):
    def setup():
        from continuum import forcing
        from continuum.corrections import corrected_model
        from continuum.shared import params
        from continuum.shared.geometry import load_geometry
        circuit = params.load_circuit()
        speed = params.load_bump_course().speed_m_s
        model = corrected_model(circuit, corrections, 8, track_speed_m_s=speed) if corrections \
            else forcing.model_for(circuit, 8)
        geometry = load_geometry()
        t, af, ar, aaf, aar = _synthetic()

        def run():
            return forcing.roadarm_time_response(circuit, t, af, ar, speed, aaf, aar, model=model,
                                                 geometry=geometry)
        return run
    return setup


def _build():
    def setup():
        from continuum.corrections import corrected_model
        from continuum.shared import params
        circuit = params.load_circuit()
        speed = params.load_bump_course().speed_m_s
        corrected_model(circuit, CHEAP, 8, track_speed_m_s=speed)

        def run():
            return corrected_model(circuit, CHEAP, 8, track_speed_m_s=speed)
        return run
    return setup


def cases(quick):
    return [
        {"key": "continuum_bump_90s_corrected_s", "setup": _bump(CHEAP), "target_s": 0.02,
         "repeats": 5 if quick else 11},
        {"key": "continuum_bump_90s_uncorrected_s", "setup": _bump(None), "target_s": None,
         "repeats": 5 if quick else 11},
        {"key": "continuum_corrected_model_build_s", "setup": _build(), "target_s": None, "repeats": 3},
    ]


def extras(results):
    a, b = results.get("continuum_bump_90s_corrected_s"), results.get("continuum_bump_90s_uncorrected_s")
    return {"continuum_bump_corrected_ratio": a / b} if a and b else {}
