"""Serial or Dask execution of independent study cases, under one thread policy.

``run_cases(fn, cases)`` maps a *module-level* function over a list of picklable case
descriptions and returns the results in input order.  With ``dask.distributed`` installed (the
``trackvib[distributed]`` extra) and a :class:`Sweeper` configured for it, the cases run on a
local cluster (``workers`` single-threaded processes) or on an existing scheduler.  Models
(exudyn systems included) are built inside the worker from the case description; nothing
unpicklable crosses the wire.

Thread policy (one for every path: CLI, Python API, serial, local and remote workers)
------------------------------------------------------------------------------------
Every case runs with **one BLAS/OpenMP thread**.  The reason is reproducibility, not speed:
OpenBLAS's multithreaded LAPACK kernels (the eigen-solve of the running track's damping
calibration) give results that differ in the last bits from the single-threaded ones, and the
running track with engagement switching is chaotic (e-folding ~0.06 s), so a 1e-14 difference
in a calibrated damper became centimetres within 2 s.  Parallelism comes from independent cases
on separate processes instead.  The policy is enforced twice, because neither way alone covers
every path:

* **environment** (:func:`apply_thread_policy`): ``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``,
  ``MKL_NUM_THREADS``, ``BLIS_NUM_THREADS``, ``VECLIB_MAXIMUM_THREADS``, ``NUMEXPR_NUM_THREADS``
  are set to 1 (overriding the user's value).  This acts on BLAS libraries loaded *later* (numpy
  when the CLI sets it first thing in ``main``; scipy's own OpenBLAS, loaded when scipy.linalg is
  first imported) and on every process started from here (local Dask workers inherit it).
* **threadpoolctl** (:func:`single_threaded`): ``threadpool_limits(1)`` on the libraries already
  loaded.  Every case of :meth:`Sweeper.map` runs inside it, in the serial loop and in the worker
  (a remote ``dask worker`` started by someone else has whatever environment it was given), and
  the running track's calibration (:func:`multibody.running._calibrate_damping`) uses it too, so
  a plain Python-API call (numpy already loaded with its default threads) computes the same bits.

Measured: serial, 1 worker, 2 workers and a scheduler with two ``dask worker`` processes on
127.0.0.1 give bit-identical running-track outputs (tests/comparisons/test_threads.py).  Machines
with a different CPU may still differ (OpenBLAS picks kernels per CPU); that is outside this
policy.  :func:`thread_policy` returns the policy for report metadata (a dict: name, env, per-pool limits).

Step-level progress (workers -> the client's bar)
-------------------------------------------------
A case that takes minutes (a 90 s running-track member) reports its own progress: inside a case
:func:`step_progress` returns a callback ``progress(done_steps, total_steps)`` (the running
track's :func:`multibody.running.simulate` picks it up through :func:`step_counter`).  It
publishes only when the case has advanced by :data:`PROGRESS_STEP` (1 %) of its steps: serially it
calls the sweeper directly; on a Dask worker it logs an event (``Worker.log_event``, batched,
asynchronous) on a topic of this sweep, to which the client subscribed before submitting.  The bar
then shows fractional cases done ("13.4/14").  Progress never touches the numbers (the callback
reads a step count only).

Workers: ``workers=0`` = serial in this process; ``workers=N >= 1`` = N worker processes (one is a
real worker, never silently serial); ``workers=None`` = one per core; ``scheduler`` = an existing
cluster (its workers).
"""
from __future__ import annotations

import os
import threading
import uuid
from dataclasses import dataclass, field

from continuum.shared.errors import TrackvibError

#: BLAS/OpenMP threads of every case (see the module docstring)
BLAS_THREADS = 1
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
POLICY = ("BLAS/OpenMP threads = 1 everywhere: OMP/OPENBLAS/MKL/BLIS/VECLIB/NUMEXPR thread variables = 1 "
          "(before numpy loads in the CLI; inherited by local workers) and threadpoolctl.threadpool_limits(1) "
          "around every case (serial and on every worker) and the running-track damping calibration")


#: fraction of a case's steps between two step-progress publications
PROGRESS_STEP = 0.01
_STEP_REPORTER = None     # the running case's step-progress callback (set by _Policed)


def dask_available() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def apply_thread_policy() -> None:
    """Set the thread variables to 1 in this process's environment (call before numpy loads)."""
    for var in _THREAD_VARS:
        os.environ[var] = str(BLAS_THREADS)


class single_threaded:
    """Context manager: the environment policy plus ``threadpool_limits(1)`` on loaded libraries."""

    def __enter__(self):
        apply_thread_policy()
        # load every BLAS/LAPACK the models use (numpy's and scipy's own OpenBLAS, which scipy loads
        # lazily) BEFORE limiting, so that threadpool_limits sees them all: a library loaded later
        # inside the case would otherwise keep its default thread count in this process
        import numpy  # noqa: F401
        import scipy.linalg  # noqa: F401
        import scipy.sparse.linalg  # noqa: F401
        from threadpoolctl import threadpool_limits   # a dependency: without it serial != workers
        self._limits = threadpool_limits(limits=BLAS_THREADS)
        return self

    def __exit__(self, *exc):
        if self._limits is not None:
            self._limits.restore_original_limits()
        return False


class _Policed:
    """Picklable wrapper: run ``fn(case)`` under :class:`single_threaded` (serial or in a worker),
    with the step-progress callback of case ``index`` installed (see :func:`step_progress`).

    ``topic``: the sweep's event topic (Dask); ``sink``: ``sink(index, fraction)`` in this process
    (serial; not pickled to workers)."""

    def __init__(self, fn, topic=None, sink=None):
        self.fn, self.topic, self.sink = fn, topic, sink

    def __call__(self, case, index=None):
        global _STEP_REPORTER
        publish = None
        if index is not None:
            publish = self.sink if self.sink is not None else _worker_publisher(self.topic)
        previous, _STEP_REPORTER = _STEP_REPORTER, (_StepReporter(publish, index) if publish else None)
        try:
            with single_threaded():
                return self.fn(case)
        finally:
            _STEP_REPORTER = previous


def _worker_publisher(topic):
    """``publish(index, fraction)`` logging an event on ``topic`` from a Dask worker (None elsewhere)."""
    if topic is None:
        return None
    try:
        from distributed import get_worker
        worker = get_worker()
    except (ImportError, ValueError):
        return None
    return lambda index, fraction: worker.log_event(topic, [int(index), float(fraction)])


class _StepReporter:
    """``reporter(done_steps, total_steps)``: publishes the case's fraction done every
    :data:`PROGRESS_STEP` of its steps (and once at the end)."""

    def __init__(self, publish, index):
        self.publish, self.index, self.last = publish, index, 0.0

    def __call__(self, done_steps, total_steps):
        if total_steps <= 0:
            return
        fraction = min(1.0, max(0.0, done_steps / total_steps))
        if fraction - self.last >= PROGRESS_STEP or (fraction >= 1.0 > self.last):
            self.last = fraction
            try:
                self.publish(self.index, fraction)
            except Exception:   # progress is cosmetic: never let it fail a case
                pass


def step_progress():
    """The step-progress callback ``progress(done_steps, total_steps)`` of the case running now in
    this process (inside :meth:`Sweeper.map`), or None outside a sweep."""
    return _STEP_REPORTER


class _StepCounter:
    """tqdm-like counter (``total``, ``n``, ``update``, ``close``) feeding ``callback(n, total)``."""

    def __init__(self, callback, total):
        self.callback, self.total, self.n = callback, int(total), 0

    def update(self, k=1):
        self.n = min(self.total, self.n + int(k))
        self.callback(self.n, self.total)

    def close(self):
        self.n = self.total
        self.callback(self.n, self.total)


def step_counter(total_steps, callback=None):
    """A tqdm-like step counter for a time integration of ``total_steps`` steps that reports to
    ``callback(done, total)`` (default: :func:`step_progress`); None when there is nobody to tell."""
    callback = callback if callable(callback) else step_progress()
    return None if callback is None else _StepCounter(callback, total_steps)


#: short name of the thread policy (results.json ``threads.name``)
POLICY_NAME = "one-blas-thread"


def pool_limits() -> list:
    """The BLAS/OpenMP pools loaded in this process and their thread limits under
    :class:`single_threaded` (as every case runs): one dict per pool, ``library`` (file name),
    ``user_api``, ``internal_api``, ``version``, ``num_threads``."""
    from pathlib import Path
    from threadpoolctl import threadpool_info
    with single_threaded():
        info = threadpool_info()
    return [{"library": Path(i.get("filepath", "")).name, "user_api": i.get("user_api"),
             "internal_api": i.get("internal_api"), "version": i.get("version"),
             "num_threads": int(i.get("num_threads", 0))} for i in info]


def thread_policy(sweeper: "Sweeper | None" = None) -> dict:
    """The thread policy and where cases run, for report metadata (a dict, not a sentence).

    Returns
    -------
    dict
        ``name`` (:data:`POLICY_NAME`), ``blas_threads``, ``env`` (the thread variables and the
        value the policy sets), ``pools`` (:func:`pool_limits` of this process), ``worker_pools``
        (Dask: worker address -> its pools, when reachable), ``policy`` (one-sentence text),
        ``mode`` (serial/dask), ``workers`` (0 = serial in process, N local workers, or the remote
        count once connected, None if unknown), ``scheduler`` (address or None).
    """
    sw = sweeper or Sweeper("serial")
    workers = 0 if sw.mode == "serial" else sw.workers
    worker_pools = None
    if sw.mode == "dask" and sw._client is not None:
        try:
            workers = len(sw._client.scheduler_info()["workers"])
            worker_pools = sw._client.run(pool_limits)
        except Exception:  # metadata only
            pass
    try:
        pools = pool_limits()
    except Exception:  # metadata only (threadpoolctl is a dependency; be safe anyway)
        pools = []
    return {"name": POLICY_NAME, "blas_threads": BLAS_THREADS,
            "env": {var: str(BLAS_THREADS) for var in _THREAD_VARS}, "pools": pools,
            "worker_pools": worker_pools, "policy": POLICY, "mode": sw.mode, "workers": workers,
            "scheduler": sw.scheduler}


def policy_sentence(info: dict) -> str:
    """One readable sentence of a :func:`thread_policy` dict (the rendered report keeps prose)."""
    pools = info.get("pools") or []
    libs = ", ".join(f"{p['internal_api']} {p['library']}: {p['num_threads']}" for p in pools) or "none loaded"
    env = ", ".join(f"{k}={v}" for k, v in (info.get("env") or {}).items())
    return (f"{info.get('name', POLICY_NAME)}: {info.get('blas_threads', BLAS_THREADS)} BLAS/OpenMP thread per case "
            f"({env}; threadpoolctl limits per loaded pool — {libs})")


@dataclass
class Sweeper:
    """Where independent cases run.

    Parameters
    ----------
    mode : {"serial", "dask"}
        ``"dask"`` starts a local cluster (``workers`` processes) unless ``scheduler`` is given.
    workers : int, optional
        Number of local worker processes (default: CPU count); 0 only with ``mode="serial"``.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    progress : bool
        Show a tqdm progress bar per sweep (stderr), moved by step-level progress of long cases.
    on_progress : callable, optional
        ``on_progress(event)`` in this process for every progress event of :meth:`map`: a dict
        ``case`` (index), ``fraction`` (0-1 of that case's steps), ``completed`` (True when the
        case's result arrived).  Called from the Dask client's event thread for step events.
    """

    mode: str = "serial"
    workers: int | None = None
    scheduler: str | None = None
    progress: bool = False
    on_progress: object = field(default=None, repr=False)
    _client: object = field(default=None, repr=False)
    _cluster: object = field(default=None, repr=False)

    def __post_init__(self):
        if self.mode not in ("serial", "dask"):
            raise TrackvibError(f"unknown sweep mode {self.mode!r}; valid: serial, dask")
        low = 0 if self.mode == "serial" else 1
        if self.workers is not None and (isinstance(self.workers, bool) or not isinstance(self.workers, int)
                                         or self.workers < low):
            raise TrackvibError(f"workers must be an integer >= {low} for {self.mode} sweeps, got {self.workers!r}")
        if self.mode == "dask" and not dask_available():
            raise TrackvibError("dask.distributed is not installed: pip install 'trackvib[distributed]'")

    @classmethod
    def default(cls, scheduler=None, workers=None, progress=False) -> "Sweeper":
        """``workers=0``: serial in this process; ``workers=N``: N local Dask workers; ``scheduler``:
        that cluster; neither: one local worker per core when Dask is installed, else serial."""
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
            raise TrackvibError(f"--workers must be an integer >= 0 (0 = serial), got {workers!r}")
        if scheduler is not None:
            if workers == 0:
                raise TrackvibError("--workers 0 (serial) contradicts --scheduler; give one of them")
            return cls("dask", workers=workers, scheduler=scheduler, progress=progress)
        if workers == 0:
            return cls("serial", workers=0, progress=progress)
        if workers is not None:     # explicit N >= 1: really N workers
            return cls("dask", workers=workers, progress=progress)
        if dask_available():
            return cls("dask", workers=None, progress=progress)
        return cls("serial", progress=progress)

    # -- lifecycle
    def client(self):
        if self.mode != "dask":
            return None
        if self._client is None:
            apply_thread_policy()          # inherited by the local worker processes
            from distributed import Client, LocalCluster
            if self.scheduler:
                try:
                    self._client = Client(self.scheduler, timeout="10s")
                except (OSError, TimeoutError) as exc:
                    raise TrackvibError(f"cannot reach Dask scheduler {self.scheduler!r}: {exc}") from None
            else:
                n = self.workers or os.cpu_count() or 1
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                             dashboard_address=":0", silence_logs=40)  # random port: no clash warning
                self._client = Client(self._cluster)
            self._client.run(apply_thread_policy)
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
        """``[fn(c) for c in cases]``, in order, serially or on the cluster (one BLAS thread each).

        A Dask sweeper sends even a single case to its worker (same path as many cases).  Step-level
        progress of the cases (:func:`step_progress`) moves the bar and reaches ``on_progress``."""
        cases = list(cases)
        tracker = _Progress(len(cases), desc, self.progress, self.on_progress)
        try:
            if self.mode == "serial" or not cases:
                task = _Policed(fn, sink=tracker.step if tracker.active else None)
                out = []
                for i, c in enumerate(cases):
                    out.append(task(c, i))
                    tracker.completed(i)
                return out
            from distributed import as_completed
            client = self.client()
            topic = f"trackvib-progress-{uuid.uuid4().hex}" if tracker.active else None
            if topic:
                client.subscribe_topic(topic, lambda event: tracker.step(*event[1]))
            try:
                futures = client.map(_Policed(fn, topic=topic), cases, range(len(cases)), pure=False)
                index = {f.key: i for i, f in enumerate(futures)}
                out = [None] * len(cases)
                for fut in as_completed(futures):
                    out[index[fut.key]] = fut.result()
                    tracker.completed(index[fut.key])
                return out
            finally:
                if topic:
                    client.unsubscribe_topic(topic)
        finally:
            tracker.close()


class _Progress:
    """Per-case fractions done of one :meth:`Sweeper.map`, shown on a tqdm bar and/or passed to
    ``on_progress`` (thread-safe: step events arrive on the Dask client's thread)."""

    def __init__(self, n, desc, show_bar, on_progress):
        self.fractions = [0.0] * n
        self.done = [False] * n
        self.on_progress = on_progress
        self.bar = _bar(n, desc) if show_bar else None
        self.active = self.bar is not None or on_progress is not None
        self.lock = threading.Lock()

    def step(self, index, fraction):
        with self.lock:
            if self.done[index]:
                return
            self.fractions[index] = max(self.fractions[index], float(fraction))
            self._show({"case": int(index), "fraction": float(fraction), "completed": False})

    def completed(self, index):
        with self.lock:
            self.done[index] = True
            self.fractions[index] = 1.0
            self._show({"case": int(index), "fraction": 1.0, "completed": True})

    def _show(self, event):
        if self.bar is not None:
            self.bar.n = round(sum(self.fractions), 2)
            self.bar.refresh()
        if self.on_progress is not None:
            self.on_progress(event)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _bar(n, desc):
    from tqdm import tqdm
    return tqdm(total=n, desc=desc, leave=False, unit="case",
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total} cases [{elapsed}<{remaining}]")


def run_cases(fn, cases, sweeper: Sweeper | None = None, desc=None) -> list:
    """Map ``fn`` over ``cases`` with ``sweeper`` (serial if None)."""
    return (sweeper or Sweeper("serial")).map(fn, cases, desc=desc)
