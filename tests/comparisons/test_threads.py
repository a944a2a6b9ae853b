"""One thread policy, bit-identical running-track numbers on every scheduler, ensemble statistics.

A short bump-course ensemble (3 members, 0.6 s settling, 0.5 s reported, 11 mph, roadarms moving
by +-0.1 rad at 2 Hz from the start so pins seat and release on moving wheels) is run serially in
this process (numpy loaded with its default thread count), on 1 local worker, on 2 local workers
and on a real cluster (``dask scheduler`` + two ``dask worker`` processes on 127.0.0.1, started
*without* the thread variables: the policy must hold on workers someone else started).  Every
member's outputs must be bit-identical.  ~1 min on 2 cores.
"""
import os
import socket
import subprocess
import sys
import time
from types import SimpleNamespace

import numpy as np
import pytest

from comparisons.studies import running as study
from continuum.shared.errors import TrackvibError
from continuum.shared.params import MPH
from continuum.shared.sweep import Sweeper, dask_available

SHORT = {"settle_time_s": 0.6, "ramp_time_s": 0.3, "tensioner_lock_time_s": 0.4}
DURATION_S = 0.5
MEMBERS = 3
needs_dask = pytest.mark.skipif(not dask_available(), reason="dask.distributed not installed")


def synthetic_histories():
    t = np.arange(0.0, DURATION_S + 0.1, 0.002)
    w = 2 * np.pi * 2.0
    return SimpleNamespace(speed_m_s=11.0 * MPH, time_s=t,
                           alpha_front_rad=0.1 * np.sin(w * t), alpha_front_rate_rad_s=0.1 * w * np.cos(w * t),
                           alpha_rear_rad=-0.08 * np.sin(w * t), alpha_rear_rate_rad_s=-0.08 * w * np.cos(w * t))


def run(sweeper):
    return study.bump_ensemble(synthetic_histories(), DURATION_S, MEMBERS, sweeper, overrides=SHORT)


def strip(results):
    """Member outputs without the wall times."""
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in results]


@pytest.fixture(scope="module")
def serial():
    with Sweeper.default(workers=0) as sw:
        return run(sw)


def test_serial_members_usable_and_differ(serial):
    ens, results = serial
    assert ens["usable_members"] == MEMBERS and not ens["failed"]
    assert ens["members"] == MEMBERS and ens["perturbation"] == study.PERTURBATION
    for s in "12345":
        for key in study.ENSEMBLE_KEYS:
            st = ens[s][key]
            assert set(st) == {"median", "p05", "p95", "members"} and len(st["members"]) == MEMBERS
            assert st["p05"] <= st["median"] <= st["p95"]
    # the perturbation changes the members (they are not copies of member 0)
    assert results[0]["peak_m"] != results[1]["peak_m"]


@needs_dask
@pytest.mark.parametrize("workers", [1, 2])
def test_local_workers_bit_identical(serial, workers):
    with Sweeper.default(workers=workers) as sw:
        assert sw.mode == "dask"
        ens, results = run(sw)
        assert len(sw.client().scheduler_info()["workers"]) == workers
    assert strip(results) == strip(serial[1])
    assert ens == serial[0]


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster():
    """``dask scheduler`` + 2 ``dask worker`` on 127.0.0.1 (no thread variables), torn down after."""
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    dask = [sys.executable, "-m", "dask"]
    procs = [subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", str(port),
                                      "--dashboard-address", ":0", "--no-show"],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]

    def teardown():
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(dask + ["worker", addr, "--nworkers", "1", "--nthreads", "1",
                                                  "--no-dashboard", "--host", "127.0.0.1"],
                                          env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        deadline = time.monotonic() + 60
        with Client(addr, timeout="30s") as c:
            while len(c.scheduler_info()["workers"]) < 2:
                if time.monotonic() > deadline or any(p.poll() is not None for p in procs):
                    raise RuntimeError("dask cluster did not come up with 2 workers in 60 s")
                time.sleep(0.5)
    except Exception:
        teardown()
        raise
    yield addr
    teardown()


@needs_dask
def test_real_cluster_bit_identical(serial, cluster):
    with Sweeper.default(scheduler=cluster) as sw:
        ens, results = run(sw)
        assert len(sw.client().scheduler_info()["workers"]) == 2
    assert strip(results) == strip(serial[1])
    assert ens == serial[0]


def test_failed_members_reported_and_too_few_is_an_error():
    ok = {"member": 0, **{k: [1.0] * 5 for k in study.ENSEMBLE_KEYS}}
    results = [dict(ok, member=k) for k in range(3)] + [{"member": 3, "error": "pin 7 left the loop"}]
    ens = study.ensemble_statistics(results, 4)
    assert ens["usable_members"] == 3 and ens["failed"] == [{"member": 3, "cause": "pin 7 left the loop"}]
    assert len(ens["3"]["peak_m"]["members"]) == 3
    with pytest.raises(TrackvibError, match="only 2 of 4 members usable.*member 3: pin 7"):
        study.ensemble_statistics(results[1:], 4)


def test_verdict():
    st = study.band([1.0, 2.0, 3.0, 4.0, 5.0])
    assert study.verdict(3.0, st)["verdict"] == "inside band"
    v = study.verdict(10.0, st)
    assert v["verdict"] == "outside band" and v["distance"] == pytest.approx(10.0 - st["p95"])


@pytest.mark.parametrize("argv, match", [
    ("bump --model multibody --ensemble 0", "--ensemble"),
    ("bump --model multibody --ensemble 1.5", "ensemble"),
    ("bump --model multibody --ensemble x", "ensemble"),
    ("bump --model multibody --workers -1", "--workers"),
    ("polygonal --model multibody --workers -1", "--workers"),
    ("bump --model multibody --workers 0 --scheduler tcp://127.0.0.1:1", "contradicts"),
])
def test_bad_ensemble_and_workers(cli, argv, match):
    code, out, err = cli(*argv.split())
    assert code == 2 and match in err and err.count("\n") == 1 and "Traceback" not in err


def test_member_cases_are_hashable_for_the_report_cache():
    """The report memoises running cases by their description (forced._key): member cases must
    give hashable keys (no dicts inside)."""
    from comparisons.studies import forced
    cases = study.bump_cases(synthetic_histories(), DURATION_S, 3, overrides=SHORT, series_rate_hz=400.0)
    keys = {forced._key(dict(c, kind="bump-member")) for c in cases}
    assert len(keys) == 3


def test_polygonal_multibody_command_serial_path(cli_json, monkeypatch):
    """``polygonal --model multibody --workers 0``: serial in process (stand-in runs, no exudyn),
    the damping reaches the model's cases, the thread policy is in the output."""
    from multibody import running as R
    seen = []

    def fake(case):
        seen.append(case)
        return {"speed_mph": case["speed_mph"], "pitch_passing_hz": 1.0, "midspan_transverse_amplitude_m": [0.01] * 5,
                "midspan_half_peak_to_peak_m": [0.012] * 5, "mean_span_tension_n": 6e4, "wall_time_s": 0.0}

    monkeypatch.setattr(R, "run_speed_case", fake)
    res = cli_json("polygonal", "--model", "multibody", "--points", "2", "--vmin-mph", "1", "--vmax-mph", "2",
                   "--damping", "0.04", "--workers", "0")
    assert res["speed_mph"] == [1.0, 2.0] and res["threads"]["workers"] == 0 and res["threads"]["blas_threads"] == 1
    assert [c["damping_ratio"] for c in seen] == [0.04, 0.04]
