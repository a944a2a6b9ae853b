"""``trackvib bump --model multibody``: the running track driven by the vehicle's roadarm histories.

Bad input fails before any simulation (exit 2, one line, nothing written).  A short end-to-end
run (1.5 s of course after the 4.5 s lead-in, ~20 s wall; in the default test run, as issue 7
asks) has the contract's keys, roadarm angles equal to the frozen vehicle reference and span
responses on the scale of the wheel motion that drives them.
"""
import numpy as np
import pytest

BAD = [("--duration 0", "duration"), ("--duration -2", "duration"), ("--duration nan", "duration"),
       ("--sample-rate 0", "sample-rate"), ("--sample-rate 1e9", "sample-rate")]


@pytest.mark.parametrize("extra,word", BAD, ids=[b[0] for b in BAD])
def test_bad_input_exit_2(cli, tmp_path, extra, word):
    code, out, err = cli("bump", "--model", "multibody", *extra.split(), "--plot", str(tmp_path / "f.png"))
    assert code == 2 and out == ""
    assert err.startswith("trackvib: error:") and err.count("\n") == 1 and word in err, err
    assert list(tmp_path.iterdir()) == []


def test_short_bump_run(cli_json):
    """1.5 s of the course: the front wheel climbs the first (4.5 in) obstacle at ~1.0 s.

    Independent values: the roadarm angles against the frozen vehicle reference (first 1.5 s of the
    report's course at 200 Hz, data/reference/vehicle.json; not recomputed here), and the span
    response against the scale of the wheel motion that drives it."""
    from comparisons import reference
    from multibody.vehicle import load_vehicle

    res = cli_json("bump", "--model", "multibody", "--duration", "1.5", "--sample-rate", "200")
    for key in ("time_s", "roadarm_front_rad", "roadarm_rear_rad", "midspan_transverse_m", "peak_m", "rms_m",
                "dynamic_tension_peak_n"):
        assert key in res
    t = np.array(res["time_s"])
    assert t[0] == 0.0 and np.allclose(np.diff(t), 0.005) and t[-1] >= 1.49
    assert reference.FIRST_WINDOW_S == 1.5 and reference.FIRST_WINDOW_RATE_HZ == 200.0
    ref = reference.read("vehicle")
    vals, tol = ref["values"], ref["tolerances"]
    for side in ("front", "rear"):
        a = np.array(res[f"roadarm_{side}_rad"])
        key = f"first_window_alpha_{side}_peak_rad"
        if side == "front":   # the peak (on the obstacle at ~1.1 s) lies inside the window
            assert np.max(np.abs(a)) == pytest.approx(vals[key], rel=tol[key]["rtol"])
        else:   # still rising at 1.5 s (hull pitch; +0.4 % per 5 ms sample): the CLI window may end earlier
            assert 0.9 * vals[key] < np.max(np.abs(a)) <= vals[key] * (1 + tol[key]["rtol"])
        # the CLI's window ends at the running track's last sample, which may be one 200 Hz sample
        # short of 1.5 s: one sample of |alpha| <= peak changes the mean square by <= peak^2 / N
        key = f"first_window_alpha_{side}_rms_rad"
        rms = float(np.sqrt(np.mean(a ** 2)))
        slack = np.max(np.abs(a)) ** 2 / (2 * a.size * rms ** 2)
        assert rms == pytest.approx(vals[key], rel=tol[key]["rtol"] + slack)
    # span response vs the wheel motion: the front roadwheel rises by d = l_arm * max|alpha_1|
    # (~11 cm, the obstacle height); a span driven through its end by a transient of amplitude d
    # moves by less than 2 d (overshoot bound of an underdamped response to a monotone step), and
    # span 1, next to that wheel, visibly follows it (> 5 % of d; the static sag is ~2 mm)
    arm = float(np.hypot(*load_vehicle().arm_vectors_m[0]))
    d = arm * max(np.max(np.abs(res["roadarm_front_rad"])), np.max(np.abs(res["roadarm_rear_rad"])))
    assert 0.08 < d < 0.15
    for s in "12345":
        v = np.array(res["midspan_transverse_m"][s])
        assert v.size == t.size and np.all(np.isfinite(v))
        assert 0.0 < res["rms_m"][s] <= res["peak_m"][s] < 2 * d, (s, res["peak_m"][s], d)
        # clearance from the full-rate maximum, which is >= the maximum of the 200 Hz samples
        assert res["min_clearance_m"][s] <= res["hull_clearance_m"] - np.max(v) + 1e-12
    assert res["peak_m"]["1"] > 0.05 * d
