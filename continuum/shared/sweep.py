"""Serial or Dask execution of independent study cases (issue: performance and scale).

``run_cases(fn, cases)`` maps a *module-level* function over a list of picklable case
descriptions and returns the results in input order.  With ``dask.distributed`` installed (the
``trackvib[distributed]`` extra) and a :class:`Sweeper` configured for it, the cases run on a
local cluster (one single-threaded process per core, BLAS threads set to 1) or on an existing
scheduler.  Models (exudyn systems included) are built inside the worker from the case
description; nothing unpicklable crosses the wire.  Results are identical to a serial run
because each case is a pure function of its description.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from continuum.shared.errors import TrackvibError

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def dask_available() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def _single_thread_env():
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")


@dataclass
class Sweeper:
    """Where independent cases run.

    Parameters
    ----------
    mode : {"serial", "dask"}
        ``"dask"`` starts a local cluster (``workers`` processes) unless ``scheduler`` is given.
    workers : int, optional
        Number of local worker processes (default: CPU count).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    progress : bool
        Show a tqdm progress bar per sweep (stderr).
    """

    mode: str = "serial"
    workers: int | None = None
    scheduler: str | None = None
    progress: bool = False
    _client: object = field(default=None, repr=False)
    _cluster: object = field(default=None, repr=False)

    def __post_init__(self):
        if self.mode not in ("serial", "dask"):
            raise TrackvibError(f"unknown sweep mode {self.mode!r}; valid: serial, dask")
        if self.workers is not None and (not isinstance(self.workers, int) or self.workers < 1):
            raise TrackvibError(f"workers must be an integer >= 1, got {self.workers!r}")
        if self.mode == "dask" and not dask_available():
            raise TrackvibError("dask.distributed is not installed: pip install 'trackvib[distributed]'")

    @classmethod
    def default(cls, scheduler=None, workers=None, progress=False) -> "Sweeper":
        """Dask when installed (local cluster or ``scheduler``), else serial."""
        if scheduler is not None or (dask_available() and (workers is None or workers > 1)):
            return cls("dask", workers=workers, scheduler=scheduler, progress=progress)
        return cls("serial", progress=progress)

    # -- lifecycle
    def client(self):
        if self.mode != "dask":
            return None
        if self._client is None:
            _single_thread_env()
            from distributed import Client, LocalCluster
            if self.scheduler:
                try:
                    self._client = Client(self.scheduler, timeout="10s")
                except (OSError, TimeoutError) as exc:
                    raise TrackvibError(f"cannot reach Dask scheduler {self.scheduler!r}: {exc}") from None
            else:
                n = self.workers or os.cpu_count() or 1
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=40)
                self._client = Client(self._cluster)
            self._client.run(_single_thread_env)
        return self._client

    def close(self):
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- the one operation
    def map(self, fn, cases, desc=None) -> list:
        """``[fn(c) for c in cases]``, in order, serially or on the cluster."""
        cases = list(cases)
        bar = _bar(len(cases), desc) if self.progress else None
        try:
            if self.mode == "serial" or len(cases) <= 1:
                out = []
                for c in cases:
                    out.append(fn(c))
                    if bar:
                        bar.update()
                return out
            from distributed import as_completed
            client = self.client()
            futures = client.map(fn, cases, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            out = [None] * len(cases)
            for fut in as_completed(futures):
                out[index[fut.key]] = fut.result()
                if bar:
                    bar.update()
            return out
        finally:
            if bar:
                bar.close()


def _bar(n, desc):
    from tqdm import tqdm
    return tqdm(total=n, desc=desc, leave=False)


def run_cases(fn, cases, sweeper: Sweeper | None = None, desc=None) -> list:
    """Map ``fn`` over ``cases`` with ``sweeper`` (serial if None)."""
    return (sweeper or Sweeper("serial")).map(fn, cases, desc=desc)
