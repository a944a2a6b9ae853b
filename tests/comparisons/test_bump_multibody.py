"""``trackvib bump --model multibody``: the running track driven by the vehicle's roadarm histories.

Bad input fails before any simulation (exit 2, one line, nothing written).  A short end-to-end
run (1.5 s of course after the 4.5 s lead-in, ~20 s wall; in the default test run, as issue 7
asks) has the contract's keys, the vehicle's roadarm histories and finite, bounded span responses.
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
    from multibody.vehicle import roadarm_histories

    res = cli_json("bump", "--model", "multibody", "--duration", "1.5", "--sample-rate", "200")
    for key in ("time_s", "roadarm_front_rad", "roadarm_rear_rad", "midspan_transverse_m", "peak_m", "rms_m",
                "dynamic_tension_peak_n"):
        assert key in res
    t = np.array(res["time_s"])
    assert t[0] == 0.0 and np.allclose(np.diff(t), 0.005)
    hist = roadarm_histories(duration_s=1.5, progress=False)
    np.testing.assert_allclose(res["roadarm_front_rad"], np.interp(t, hist.time_s, hist.alpha_front_rad), atol=1e-12)
    assert max(abs(a) for a in res["roadarm_front_rad"]) > 0.05  # the front wheel met the first obstacle
    for s in "12345":
        v = np.array(res["midspan_transverse_m"][s])
        assert v.size == t.size and np.all(np.isfinite(v))
        assert 0.0 < res["rms_m"][s] <= res["peak_m"][s] < 0.5
