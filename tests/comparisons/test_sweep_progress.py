"""Step-level progress of long cases reaches the client while they run (serial and 2 Dask workers).

Reference: a short running-track bump ensemble (2 members, 1.1 s simulated at the 11 mph production
step of 2.5e-4 s = 4 400 steps each; the step hook reports every 200 steps, published every >= 1 % of them).
Checks: intermediate events (0 < fraction < 1) arrive before the first case completes, fractions
of a case never decrease, every case ends with a completion event, and the member outputs with
progress on are bit-identical between serial and 2 workers (the bit-identity with progress off is
tests/comparisons/test_threads.py).  ~20 s on 2 cores.
"""
from types import SimpleNamespace

import numpy as np
import pytest

from comparisons.studies import running as study
from continuum.shared.params import MPH
from continuum.shared import sweep
from continuum.shared.sweep import Sweeper, dask_available

SHORT = {"settle_time_s": 0.6, "ramp_time_s": 0.3, "tensioner_lock_time_s": 0.4}
DURATION_S = 0.5
MEMBERS = 2


def histories():
    t = np.arange(0.0, DURATION_S + 0.1, 0.002)
    w = 2 * np.pi * 2.0
    return SimpleNamespace(speed_m_s=11.0 * MPH, time_s=t,
                           alpha_front_rad=0.1 * np.sin(w * t), alpha_front_rate_rad_s=0.1 * w * np.cos(w * t),
                           alpha_rear_rad=-0.08 * np.sin(w * t), alpha_rear_rate_rad_s=-0.08 * w * np.cos(w * t))


def run_recorded(sweeper):
    events = []
    sweeper.on_progress = events.append
    cases = study.bump_cases(histories(), DURATION_S, MEMBERS, overrides=SHORT)
    results = sweep.run_cases(study.bump_member, cases, sweeper, desc="progress test")
    return events, [{k: v for k, v in r.items() if k != "wall_time_s"} for r in results]


def check_events(events):
    first_done = next(i for i, e in enumerate(events) if e["completed"])
    early = [e for e in events[:first_done] if 0.0 < e["fraction"] < 1.0]
    assert len(early) >= 3, events[:first_done]
    for case in range(MEMBERS):
        mine = [e["fraction"] for e in events if e["case"] == case]
        assert mine == sorted(mine) and mine[-1] == 1.0
        assert [e for e in events if e["case"] == case][-1]["completed"]


@pytest.fixture(scope="module")
def serial():
    with Sweeper.default(workers=0) as sw:
        return run_recorded(sw)


def test_serial_step_progress(serial):
    events, results = serial
    check_events(events)
    assert all("error" not in r for r in results)


@pytest.mark.skipif(not dask_available(), reason="dask.distributed not installed")
def test_two_workers_step_progress_before_first_case(serial):
    with Sweeper.default(workers=2) as sw:
        events, results = run_recorded(sw)
    check_events(events)
    assert results == serial[1]


def test_reporter_publishes_about_every_percent():
    """10 000 steps reported one by one: one publication per 1 % (100) plus none extra at the end."""
    got = []
    rep = sweep._StepReporter(lambda i, f: got.append(f), 0)
    for k in range(1, 10001):
        rep(k, 10000)
    assert len(got) == 100 and got[-1] == 1.0
    assert sweep.step_counter(10, None) is None      # outside a sweep: nobody to tell
