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
        Sweeper("serial", workers=0)
    with pytest.raises(TrackvibError, match="sweep mode"):
        Sweeper("threads")
