"""Power balance of the contact engagement (multibody/contact_power.py).

Reference checks: the roller-link gaps evaluated in numpy equal exudyn's own (the data coordinates
of ``ObjectContactCurveCircles``, written at the state the pre-step sees), and at constant speed on
flat ground the power put in equals the power dissipated plus dE/dt within the issue's 2 %
criterion.  The full-window figures (11 mph, 4.5-10.5 s: residual 0.12 % of the input) are in
benchmarks/README.md; here a 3 s run right after the speed ramp (window 1.5-3 s, residual ~0.9 %,
dE/dt ~ -1.3 % of the input, carried by the line fit) keeps the check under half a minute.
"""
import numpy as np
import pytest

from continuum.shared.params import MPH
from multibody import contact_power as cp
from multibody import running as rn


@pytest.fixture(scope="module")
def balance():
    return cp.power_balance(11.0, 3.0, 1.5)


def test_roller_link_gaps_are_exudyns():
    p = rn.load_running_parameters().replace(engagement="contact")
    track = rn.build_running_track(params=p)
    mbs = track.mbs
    ltg = np.array([mbs.systemData.GetObjectLTGData(int(o))[0] for o in track.contact["links"]])
    diffs, count = [], 0

    def monitor(t, q, qd):
        nonlocal count
        pairs = cp.roller_link_pairs(track, q, qd)
        data = np.asarray(mbs.systemData.GetDataCoordinates())
        count += len(pairs["pitch"])
        if len(pairs["pitch"]):
            diffs.append(np.max(np.abs(pairs["gap_m"] - data[ltg[pairs["pitch"]] + 1])))
            assert np.all(pairs["gap_m"] < 0.0)
            assert np.all(pairs["force_n"] == p.rim_contact_stiffness_n_per_m * pairs["gap_m"]
                          + p.rim_contact_damping_n_s_per_m * pairs["gap_rate_m_s"])

    rn.simulate(track, 11.0 * MPH, 0.6, monitor=monitor)
    assert count > 50                       # the rollers carry links in most samples
    assert max(diffs) < 1e-9                # m: the same state, the same geometry (round-off)


def test_power_balance_closes_within_two_percent(balance):
    b = balance
    assert abs(b["residual_fraction"]) < 0.02
    # the roller links are not a rounding term: leaving them out would break the 2 % criterion
    assert b["roller_link_damping_w"] > 0.03 * b["input_w"]
    # the sprocket's pair power equals its constraint's multiplier x omega (inertia: steady speed)
    assert abs(b["drive_w"] + b["drive_constraint_w"]) < 1e-3 * b["drive_w"]
    assert b["samples"] > 500
    assert b["input_w"] == pytest.approx(sum(b[k] for k in cp.INPUT_TERMS))


def test_monitor_leaves_the_run_unchanged():
    p = rn.load_running_parameters().replace(engagement="contact")
    plain = rn.simulate(rn.build_running_track(params=p), 11.0 * MPH, 0.3)
    track = rn.build_running_track(params=p)
    seen = []
    watched = rn.simulate(track, 11.0 * MPH, 0.3, monitor=lambda t, q, qd: seen.append(cp.power_terms(track, q, qd)))
    assert len(seen) == len(watched.time_s)
    assert np.array_equal(plain.midspan_transverse_m, watched.midspan_transverse_m)
    assert np.array_equal(plain.station_tension_n, watched.station_tension_n)
