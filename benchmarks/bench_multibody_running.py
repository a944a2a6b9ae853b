"""Benchmarks of the running multibody track and the 90 s bump course in both models (issues 6, 7, 9).

* ``multibody_rtf`` (target 1.5, issue 15; goal 1.0): wall time per simulated second of the running
  track (:func:`multibody.running.simulate`: 78 pitches, the production engagement of
  data/running.toml, ``"contact"``: exudyn's C++ contact, at its production step
  :func:`multibody.running.production_time_step_s`, 5e-4 s) at 4 mph from its static state; the
  build (statics, tensioner, damping calibration) is outside the figure.  2 s simulated in
  ``--quick``, 6 s otherwise.  ``multibody_rtf_11mph``: the same at the bump course's 11 mph;
  ``multibody_rtf_seats_11mph``: the alternative seat engagement (switched every step in Python)
  at 11 mph (its production step 2.5e-4 s).  The machine's load average before and after the
  suite is in ``machine``.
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
* ``multibody_bump_ensemble_2w_s`` / ``_1w_s``: the bump-course ensemble
  (:func:`comparisons.studies.running.bump_ensemble`, ``ENSEMBLE_MEMBERS`` = 16 members of the
  90 s course; 4 members of the first ``QUICK_COURSE_S`` in ``--quick``) on 2 and on 1 local Dask
  worker, build included; ``ensemble_speedup`` = 1 worker / 2 workers (>= 1.8 expected for
  independent members on 2 free cores); ``ensemble_identical`` = 1 if both runs gave bit-identical
  member outputs.
* ``span3_peak_error`` (information, not a target): e = continuum / multibody ensemble median - 1
  of the span-3 peak |v| over the simulated course window (``span3_peak_window_s``), with the
  multibody band ``span3_peak_band_m`` = [p05, median, p95] and ``span3_peak_verdict``
  (inside / outside band, distance); the bump course is chaotic, a single run is one member.

The vehicle histories are computed once, outside every timing (their cost is ``vehicle_bump_90s_s``).
"""
from __future__ import annotations

import numpy as np

QUICK_COURSE_S = 6.0
ENSEMBLE_MEMBERS = {True: 4, False: 16}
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


def _rtf(speed_mph=4.0, **overrides):
    from continuum.shared.params import MPH
    from multibody import running
    duration = 2.0 if _STATE["quick"] else 6.0
    params = running.load_running_parameters().replace(**overrides)

    def run():
        track = running.build_running_track(params=params)
        return running.simulate(track, speed_mph * MPH, duration).wall_time_s / duration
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


def _ensemble(workers):
    from comparisons.studies.running import bump_ensemble
    from continuum.shared.sweep import Sweeper
    hist = _course()
    duration = float(hist.time_s[-1])
    members = ENSEMBLE_MEMBERS[_STATE["quick"]]

    def run():
        with Sweeper.default(workers=workers) as sw:
            sw.client()            # cluster start outside the members' cost is not separable: included
            _STATE[f"ensemble_{workers}w"] = bump_ensemble(hist, duration, members, sw)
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
        {"key": "multibody_rtf", "setup": _rtf, "target_s": 1.5, "repeats": 1 if quick else 3,
         "warmup": False, "value": "returned"},
        {"key": "multibody_rtf_11mph", "setup": lambda: _rtf(11.0), "target_s": 1.5, "repeats": 1 if quick else 3,
         "warmup": False, "value": "returned"},
        {"key": "multibody_rtf_seats_11mph", "setup": lambda: _rtf(11.0, engagement="seats"), "target_s": 1.5,
         "repeats": 1 if quick else 3, "warmup": False, "value": "returned"},
        {"key": "multibody_bump_90s_s", "setup": _multibody_bump, "target_s": None, "repeats": 1, "warmup": False},
        {"key": "continuum_bump_course_90s_s", "setup": _continuum_bump, "target_s": None,
         "repeats": 3 if quick else 5},
        {"key": "multibody_bump_ensemble_2w_s", "setup": lambda: _ensemble(2), "target_s": None, "repeats": 1,
         "warmup": False},
        {"key": "multibody_bump_ensemble_1w_s", "setup": lambda: _ensemble(1), "target_s": None, "repeats": 1,
         "warmup": False},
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
    e2, e1 = _STATE.get("ensemble_2w"), _STATE.get("ensemble_1w")
    if e2 is not None and e1 is not None:
        out["ensemble_speedup"] = results["multibody_bump_ensemble_1w_s"] / results["multibody_bump_ensemble_2w_s"]
        strip = [[{k: v for k, v in r.items() if k != "wall_time_s"} for r in e[1]] for e in (e1, e2)]
        out["ensemble_identical"] = int(strip[0] == strip[1])
    c = _STATE.get("continuum_bump")
    if c is not None and e2 is not None:
        from comparisons.studies.running import verdict
        window = hist.time_s <= float(mb["time_s"][-1]) + 1e-9
        c3 = float(np.abs(c.midspan_transverse_m[2][window]).max())
        st = e2[0]["3"]["peak_m"]
        v = verdict(c3, st)
        out["span3_peak_error"] = v["error_vs_median"]
        out["span3_peak_band_m"] = [st["p05"], st["median"], st["p95"]]
        out["span3_peak_members"] = v["members"]
        out["span3_peak_verdict"] = f"{v['verdict']} (distance {v['distance']:.4g} m)"
        out["span3_peak_window_s"] = float(mb["time_s"][-1])
    return out
