"""Benchmarks of the running multibody track and the 90 s bump course in both models (issues 6, 7, 9).

* ``multibody_rtf`` (target 5): wall time per simulated second of the running track
  (:func:`multibody.running.simulate`: 78 pitches, seat engagement switched every step, the step
  of data/running.toml) at 4 mph from its static state; the build (statics, tensioner, damping
  calibration) is outside the figure.  2 s simulated in ``--quick``, 6 s otherwise.
* ``multibody_bump_90s_s``: the 90 s bump course on the running track: the settling lead-in of
  data/running.toml (ramp, running tensioner, decay), then the vehicle's roadarm histories
  alpha_1(t), alpha_5(t) prescribed on the front and rear roadwheels -- the report's own code
  (:func:`comparisons.studies.forced.running_case`), build included.  In ``--quick`` only the
  first ``QUICK_COURSE_S`` of the course are run and the figure is **extrapolated** linearly in
  simulated time (the key is then listed under ``estimated``).
* ``continuum_bump_course_90s_s``: the continuum (8 modes, polygonal action at the course speed)
  on the same 90 s histories (:func:`comparisons.studies.forced.continuum_bump`), its model build
  (eigenanalysis, liftings) included, like the multibody's.
* ``ratio_multibody_over_continuum`` = multibody_bump_90s_s / continuum_bump_course_90s_s (the same
  output: mid-span transverse displacement and tension of the five spans over the course).
* ``span3_peak_error`` (information, not a target): e = continuum / multibody - 1 of the span-3
  peak |v| over the simulated course window (``span3_peak_window_s``), the multibody measured as
  its fluctuation about the pre-bump running mean (as in the report).

The vehicle histories are computed once, outside every timing (their cost is ``vehicle_bump_90s_s``).
"""
from __future__ import annotations

import numpy as np

QUICK_COURSE_S = 6.0
_STATE: dict = {}


def _histories():
    if "hist" not in _STATE:
        from multibody.vehicle import roadarm_histories
        _STATE["hist"] = roadarm_histories(progress=False)
    return _STATE["hist"]


def _course():
    from comparisons.studies.forced import truncated_histories
    hist = _histories()
    return truncated_histories(hist, QUICK_COURSE_S) if _STATE["quick"] else hist


def _rtf():
    from continuum.shared.params import MPH
    from multibody import running
    duration = 2.0 if _STATE["quick"] else 6.0

    def run():
        track = running.build_running_track()
        return running.simulate(track, 4.0 * MPH, duration).wall_time_s / duration
    return run


def _multibody_bump():
    from comparisons.studies.forced import params_running_settle, running_case
    from continuum.shared.params import MPH
    hist = _course()
    case = {"kind": "bump", "speed_mph": hist.speed_m_s / MPH, "time_s": hist.time_s.tolist(),
            "alpha_front_rad": hist.alpha_front_rad.tolist(), "alpha_rear_rad": hist.alpha_rear_rad.tolist(),
            "alpha_front_rate_rad_s": hist.alpha_front_rate_rad_s.tolist(),
            "alpha_rear_rate_rad_s": hist.alpha_rear_rate_rad_s.tolist(),
            "lead_in_s": params_running_settle()}

    def run():
        out = running_case(case)
        if "error" in out:
            raise RuntimeError(out["error"])
        _STATE["multibody_bump"] = out
    return run


def _continuum_bump():
    from comparisons.studies.forced import continuum_bump
    from continuum import forcing
    from continuum.shared import params
    hist = _histories()
    circuit = params.load_circuit()

    def run():
        forcing._BASIS_CACHE.clear()   # model build included, as in the multibody figure
        _STATE["continuum_bump"] = continuum_bump(circuit, hist, 8, circuit.modal_damping_ratio)
    return run


def cases(quick):
    _STATE["quick"] = bool(quick)
    return [
        {"key": "multibody_rtf", "setup": _rtf, "target_s": 5.0, "repeats": 1 if quick else 3,
         "warmup": False, "value": "returned"},
        {"key": "multibody_bump_90s_s", "setup": _multibody_bump, "target_s": None, "repeats": 1, "warmup": False},
        {"key": "continuum_bump_course_90s_s", "setup": _continuum_bump, "target_s": None,
         "repeats": 3 if quick else 5},
    ]


def extras(results):
    from comparisons.studies.forced import params_running_settle
    out = {}
    mb = _STATE.get("multibody_bump")
    if mb is None:
        return out
    hist = _histories()
    simulated = float(mb["simulated_s"])
    full = params_running_settle() + float(hist.time_s[-1])
    mb_time = results["multibody_bump_90s_s"]
    if simulated < full - 1e-6:
        mb_time *= full / simulated
        out["multibody_bump_90s_s"] = mb_time
        out["estimated"] = [f"multibody_bump_90s_s (from {simulated:g} s of {full:g} s simulated)"]
    cont = results.get("continuum_bump_course_90s_s")
    if cont:
        out["ratio_multibody_over_continuum"] = mb_time / cont
    c = _STATE.get("continuum_bump")
    if c is not None:
        window = hist.time_s <= float(mb["time_s"][-1]) + 1e-9
        c3 = float(np.abs(c.midspan_transverse_m[2][window]).max())
        m3 = float(np.abs(np.asarray(mb["midspan_transverse_m"][2])).max())
        out["span3_peak_error"] = c3 / m3 - 1.0
        out["span3_peak_window_s"] = float(mb["time_s"][-1])
    return out
