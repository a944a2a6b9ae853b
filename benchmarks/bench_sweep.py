"""Benchmark of the distributed sweep: the full lambda/L_pitch sweep serial vs 2 local Dask workers.

Keys: ``lambda_sweep_serial_s`` and ``lambda_sweep_dask2_s`` (wall time of one full sweep of the
accuracy study, :func:`comparisons.studies.accuracy.sweep`: spans of 3-60 pitches for both the
k_t = 0 and the identified-k_t family; ``--quick``: the report's quick subset), and
``lambda_sweep_speedup`` = serial / Dask (issue 9 expects >= 1.6 on 2 cores).  The cluster is
started and warmed (exudyn imported in the workers) outside the timing; both runs are checked to
give identical results.  ``lambda_sweep_load_average`` (the 1-minute load average after the runs)
is recorded beside the ratio: on a machine busy with other work the ratio is not a property of
the code.
"""
from __future__ import annotations

import os
import sys

_STATE = {}


def _families():
    from comparisons.studies import accuracy
    if "families" not in _STATE:
        _STATE["families"], _ = accuracy._family_parameters(None)
    return _STATE["families"]


def _counts(quick):
    from comparisons.studies import accuracy
    return accuracy.PITCHES_QUICK if quick else accuracy.PITCHES_FULL


def _serial(quick):
    def setup():
        from comparisons.studies import accuracy
        fams, counts = _families(), _counts(quick)

        def fn():
            _STATE["serial"] = accuracy.sweep(fams, counts, None)
        return fn
    return setup


def _dask(quick):
    def setup():
        from comparisons.studies import accuracy
        from continuum.shared.sweep import Sweeper
        fams, counts = _families(), _counts(quick)
        sweeper = Sweeper("dask", workers=2)
        sweeper.client()
        _STATE["sweeper"] = sweeper

        def fn():
            _STATE["dask"] = accuracy.sweep(fams, counts, sweeper)
        return fn
    return setup


def cases(quick: bool) -> list:
    from continuum.shared.sweep import dask_available
    out = [{"key": "lambda_sweep_serial_s", "setup": _serial(quick), "target_s": None, "repeats": 1 if quick else 3}]
    if dask_available():
        out.append({"key": "lambda_sweep_dask2_s", "setup": _dask(quick), "target_s": None,
                    "repeats": 1 if quick else 3})
    return out


def extras(results: dict) -> dict:
    sweeper = _STATE.pop("sweeper", None)
    if sweeper is not None:
        sweeper.close()
    if "lambda_sweep_dask2_s" not in results:
        return {}
    if _STATE.get("serial") != _STATE.get("dask"):
        raise RuntimeError("lambda sweep: Dask results differ from the serial run")
    speedup = results["lambda_sweep_serial_s"] / results["lambda_sweep_dask2_s"]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"lambda_sweep_speedup = {speedup:.2f} (serial / 2 Dask workers; expected >= 1.6; "
          f"1-min load average {load:.1f} on {os.cpu_count()} cores)", file=sys.stderr)
    # the load average says whether the machine was quiet: the ratio is meaningless on a loaded machine
    return {"lambda_sweep_speedup": speedup, "lambda_sweep_load_average": load}
