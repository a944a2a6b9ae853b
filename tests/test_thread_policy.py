"""The one thread policy holds in this process: inside ``single_threaded`` every loaded BLAS/OpenMP
pool (numpy's and scipy's, loaded lazily or not) runs one thread.

A missing ``threadpoolctl`` or a library loaded after the limit made a serial run differ from the
workers in the last bits of the damping calibration, which the chaotic running track amplifies to
centimetres (a fresh CI venv without threadpoolctl showed it).
"""
from continuum.shared.sweep import BLAS_THREADS, single_threaded


def test_every_loaded_pool_is_single_threaded_inside_the_policy():
    from threadpoolctl import threadpool_info
    with single_threaded():
        info = threadpool_info()
        assert info, "no BLAS/OpenMP pool found: numpy/scipy not loaded?"
        assert {p["internal_api"] for p in info} & {"openblas", "mkl", "blis"}
        assert all(p["num_threads"] == BLAS_THREADS for p in info), \
            [(p["filepath"], p["num_threads"]) for p in info]


def test_threadpoolctl_is_a_declared_dependency():
    import re
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    deps = re.search(r"^dependencies = \[(.*?)\]", text, flags=re.S | re.M).group(1)
    assert '"threadpoolctl' in deps
