"""Benchmark of the pitch-plane vehicle (multibody/vehicle.py): the 90 s bump-course run.

``vehicle_bump_90s_s``: wall time of ``roadarm_histories()`` (90 s at 11 mph, 1 kHz output,
1 ms generalized-alpha steps, no progress bar), the roadarm input of the Fig 10/11 case.
"""
from __future__ import annotations


def _setup_bump_run():
    from multibody.vehicle import load_vehicle, roadarm_histories

    load_vehicle()  # parameters and geometry cached outside the timing

    def run():
        return roadarm_histories(progress=False)

    return run


def cases(quick: bool) -> list[dict]:
    return [{"key": "vehicle_bump_90s_s", "setup": _setup_bump_run, "target_s": None,
             "repeats": 1 if quick else 3}]
