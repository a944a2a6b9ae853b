"""Sweeps: serial and Dask give identical results in input order."""
import math

import pytest

from continuum.shared.sweep import Sweeper, dask_available, run_cases
from continuum.shared.errors import TrackvibError


def test_serial_in_order():
    assert run_cases(math.sqrt, [4, 9, 1]) == [2.0, 3.0, 1.0]


@pytest.mark.skipif(not dask_available(), reason="dask.distributed not installed")
def test_dask_identical_to_serial():
    cases = [0.5 * i for i in range(9)]
    serial = Sweeper("serial").map(math.sqrt, cases)
    with Sweeper("dask", workers=2) as s:
        assert s.map(math.sqrt, cases) == serial


def test_bad_sweeper_arguments():
    with pytest.raises(TrackvibError, match="workers"):
        Sweeper("serial", workers=-1)
    with pytest.raises(TrackvibError, match="workers"):
        Sweeper("dask", workers=0)
    with pytest.raises(TrackvibError, match="workers"):
        Sweeper.default(workers=-1)
    with pytest.raises(TrackvibError, match="sweep mode"):
        Sweeper("threads")


def test_default_worker_counts():
    """workers=0 is serial in process; workers=1 is one real worker (never silently serial)."""
    assert Sweeper.default(workers=0).mode == "serial"
    if dask_available():
        one = Sweeper.default(workers=1)
        assert (one.mode, one.workers) == ("dask", 1)


def test_thread_policy_metadata():
    from continuum.shared.sweep import thread_policy
    pol = thread_policy(Sweeper.default(workers=0))
    assert pol["blas_threads"] == 1 and pol["workers"] == 0 and pol["scheduler"] is None
    assert "threadpool_limits" in pol["policy"]
    # a dict a script can read: the policy's name, the variables it sets, the limit of every loaded pool
    assert pol["name"] == "one-blas-thread" and pol["mode"] == "serial"
    assert set(pol["env"]) >= {"OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"}
    assert set(pol["env"].values()) == {"1"}
    assert pol["pools"] and all(p["num_threads"] == 1 and p["library"] for p in pol["pools"])
