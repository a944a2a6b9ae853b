"""Benchmarks of the continuum forced response (issue 3).

* ``continuum_frf_1000_s`` (target 0.05 s): :func:`continuum.forcing.harmonic_response` at 1000
  frequencies with 8 modes -- model assembly (liftings, inner products, mode-acceleration term)
  and the modal sum; the eigen-solution is cached (it is its own benchmark, issue 2).
* ``continuum_frf_1000_cold_s`` (no target): the same including the circuit eigenanalysis.
* ``continuum_bump_90s_s`` (target 0.01 s): 90 s of roadarm time response at 1 kHz (90 001
  samples) with 8 modes: a smooth synthetic alpha_1(t), alpha_5(t) (bump-like pulses) with
  accelerations, polygonal action at 11 mph superposed, exact FOH stepping
  (:func:`continuum.forcing.roadarm_time_response` on a prebuilt model), all 10 outputs.
"""
from __future__ import annotations

import numpy as np


def _frf(cold: bool):
    def setup():
        from continuum import forcing
        from continuum.shared import params
        circuit = params.load_circuit()
        f = np.linspace(0.0, 14.0, 1000)
        forcing.circuit_basis(circuit, 8)

        def run():
            if cold:
                forcing._BASIS_CACHE.clear()
            return forcing.harmonic_response(circuit, f, modes=8)
        return run
    return setup


def synthetic_roadarm(duration_s=90.0, rate_hz=1000.0):
    """Smooth bump-like roadarm angles: raised-cosine pulses every 2.2 s (front) and 0.9 s later
    (rear), with exact first and second derivatives."""
    t = np.arange(0.0, duration_s + 0.5 / rate_hz, 1.0 / rate_hz)
    period, width = 2.2, 0.3

    def pulse(shift):
        x = np.mod(t - shift, period)
        inside = x < width
        ph = 2 * np.pi * x / width
        a = np.where(inside, 0.1 * (1 - np.cos(ph)), 0.0)
        acc = np.where(inside, 0.1 * (2 * np.pi / width) ** 2 * np.cos(ph), 0.0)
        return a, acc
    af, aaf = pulse(0.5)
    ar, aar = pulse(1.4)
    return t, af, ar, aaf, aar


def _bump():
    def setup():
        from continuum import forcing
        from continuum.shared import params
        from continuum.shared.geometry import load_geometry
        circuit = params.load_circuit()
        model = forcing.model_for(circuit, 8)
        geometry = load_geometry()
        t, af, ar, aaf, aar = synthetic_roadarm()
        speed = params.load_bump_course().speed_m_s

        def run():
            return forcing.roadarm_time_response(circuit, t, af, ar, speed, aaf, aar, model=model,
                                                 geometry=geometry)
        return run
    return setup


def cases(quick):
    return [
        {"key": "continuum_frf_1000_s", "setup": _frf(False), "target_s": 0.05, "repeats": 5 if quick else 11},
        {"key": "continuum_frf_1000_cold_s", "setup": _frf(True), "target_s": None, "repeats": 3},
        {"key": "continuum_bump_90s_s", "setup": _bump(), "target_s": 0.01, "repeats": 5 if quick else 11},
    ]
