"""The parallel engine: ``dask.distributed``, from the local cores to a cluster.

:class:`Engine` opens either a LocalCluster with one single-threaded worker process per
core (the default) or a client of an existing Dask scheduler (``scheduler="tcp://HOST:PORT"``,
whose workers have bogiesim installed). Guarantees:

- workers end with the process that started them: Ctrl-C and SIGTERM close the cluster
  cleanly; a killed parent (``study``, ``sweep``, a test run) takes them along, by Dask's
  pipe from each nanny (in the parent) and by the preload :mod:`bogiesim.sweep.worker`,
  which makes the kernel SIGKILL a worker when its parent process dies (locally the
  forkserver, which ends with the parent; remotely the nanny, and with ``--preload-nanny``
  the nanny with its shell);
- local workers are forked from a server process that imported bogiesim and loaded its
  kernels once (:mod:`bogiesim.sweep.preload`): an engine starts in about a second;
- one thread per worker, and numba, OpenMP, OpenBLAS and MKL limited to one thread in each
  (two workers on two cores must not run four threads);
- each worker holds at most :data:`WORKER_MEMORY_LIMIT`: beyond 95 % of it its nanny kills
  it and the case it ran is reported lost (``worker_lost``), the others go on;
- a case is tried once: a case that kills its worker is not sent to the next one
  (``distributed.scheduler.allowed-failures: 0`` on the local scheduler);
- each worker warms its numba cache once (:func:`bogiesim.sweep.worker.warm_up`), for the
  normal-contact models and integrators of the cases (``warm``).

:meth:`Engine.run` yields ``(index, Outcome)`` as cases finish and draws the progress line.
"""

from __future__ import annotations

import logging
import os
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

#: per-worker memory bound [bytes] enforced by the local nanny (terminate at 95 %). A worker
#: of study fig4b peaks at 0.14 GB (forked) to 0.23 GB (spawned), shipped or perturbed rail
#: alike (measured)
WORKER_MEMORY_LIMIT = 2 * 1024**3
#: environment of the local worker processes: one thread for every threading library
THREAD_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
#: Dask preload module of the workers
PRELOAD = "bogiesim.sweep.worker"
#: seconds to connect to an existing scheduler
CONNECT_TIMEOUT = 20
#: Dask settings of the local cluster: a case is tried once (one that kills its worker is
#: not sent to the next); no statistical profiler (it samples the case's thread every 10 ms
#: and competes with it for the GIL); the memory monitor at 0.5 s instead of 0.1 s
LOCAL_CONFIG = {
    "distributed.scheduler.allowed-failures": 0,
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "500ms",
}
#: how the local worker processes start: forked from a server that has imported bogiesim
#: and loaded its kernels once (:mod:`bogiesim.sweep.preload`); spawn where there is no fork
START_METHOD = "forkserver" if sys.platform != "win32" else "spawn"


class EngineError(RuntimeError):
    """The engine could not start (no scheduler at the address, no worker)."""


@dataclass(frozen=True)
class Outcome:
    """What became of one case: ``ok`` with its ``value``, ``error`` (the case raised:
    ``value`` is the exception) or ``lost`` (its worker died: ``value`` is the reason)."""

    kind: str
    value: Any


class Progress:
    """One progress line on stderr: done / running / failed, elapsed, time left."""

    def __init__(self, label: str, total: int, stream=None, enabled: bool = True):
        self.label = label
        self.total = total
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self._last = 0.0

    def show(self, done: int, running: int, failed: int, *, final: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (not final and now - self._last < 0.5):
            return
        self._last = now
        elapsed = now - self.t0
        left = "?"
        if 0 < done < self.total:
            left = f"{elapsed / done * (self.total - done):.0f} s"
        elif done >= self.total:
            left = "0 s"
        self.stream.write(
            f"\r{self.label}: {done}/{self.total} done, {running} running, {failed} failed, "
            f"{elapsed:.0f} s elapsed, about {left} left   " + ("\n" if final else "")
        )
        self.stream.flush()


def local_workers(workers: int | None) -> int:
    """The number of local worker processes: ``workers`` or one per core."""
    return max(1, workers or os.cpu_count() or 1)


class Engine:
    """A Dask client on a LocalCluster of ``workers`` processes or on ``scheduler``.

    Use as a context manager; the cluster and its workers end with the block.
    """

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        *,
        warm: Sequence[str | tuple[str, tuple[str, ...]]] = (),
        memory_limit: int = WORKER_MEMORY_LIMIT,
    ):
        self.workers = workers
        self.scheduler = scheduler
        self.warm = tuple(warm)
        self.memory_limit = memory_limit
        self.client = None
        self.cluster = None

    def __enter__(self) -> Engine:
        import dask
        from distributed import Client, LocalCluster

        # Dask's own log lines (worker restarts, memory warnings) would break the progress
        # line: the engine reports what matters itself
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        try:
            if self.scheduler is not None:
                self.client = Client(self.scheduler, timeout=CONNECT_TIMEOUT)
            else:
                # for this process's lifetime: a nanny restarting a lost worker forks it too
                dask.config.set({"distributed.worker.multiprocessing-method": START_METHOD})
                _start_forkserver()
                with dask.config.set(LOCAL_CONFIG):
                    self.cluster = LocalCluster(
                        n_workers=local_workers(self.workers),
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=":0",  # HTTP routes on a free port: no clash
                        silence_logs=logging.CRITICAL,
                        memory_limit=self.memory_limit,
                        env=THREAD_ENV,
                        preload=[PRELOAD],
                    )
                self.client = Client(self.cluster)
            if not self.client.scheduler_info().get("workers"):
                self.client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except OSError as exc:  # no scheduler at the address, no worker, or no answer in time
            self.close()
            where = f"--scheduler {self.scheduler}" if self.scheduler else "local cluster"
            raise EngineError(f"{where}: {exc or type(exc).__name__}") from None
        except BaseException:
            self.close()
            raise
        self._warm_up()
        return self

    def _warm_up(self) -> None:
        """Load the numba kernels of each of ``warm`` once on every worker: a kind of case
        (its shipped default scenario's) or a :data:`bogiesim.sweep.worker.WarmUp`, a kind
        and the scenarios (YAML texts) whose normal models and integrators the cases use."""
        from bogiesim.sweep.worker import warm_up

        try:
            for item in self.warm:
                kind, scenarios = (item, ()) if isinstance(item, str) else item
                self.client.run(warm_up, kind, tuple(scenarios))
        except Exception as exc:  # e.g. a remote worker without bogiesim
            self.close()
            raise EngineError(f"warming the workers up failed: {type(exc).__name__}: {exc} "
                              "(is bogiesim installed on every worker?)") from None  # fmt: skip

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None

    @property
    def n_workers(self) -> int:
        return len(self.client.scheduler_info().get("workers", {}))

    def peak_memory(self) -> dict[str, int]:
        """Each worker's peak resident memory so far [bytes], by worker address."""
        from bogiesim.sweep.worker import peak_memory

        return self.client.run(peak_memory)

    def run(
        self,
        func: Callable,
        items: Sequence,
        *,
        label: str = "cases",
        progress: bool = True,
        failed: Callable[[Outcome], bool] = lambda o: o.kind != "ok",
    ) -> Iterator[tuple[int, Outcome]]:
        """``func(item)`` for every item on the workers; yields ``(index, Outcome)`` in the
        order the cases finish. ``failed`` tells which outcomes the progress line counts as
        failed. Leaving the loop early (Ctrl-C) cancels what has not run."""
        from distributed import as_completed
        from distributed.client import FutureCancelledError

        tag = uuid.uuid4().hex[:12]
        futures = {
            self.client.submit(func, item, pure=False, retries=0, key=f"{label}-{tag}-{i}"): i
            for i, item in enumerate(items)
        }
        bar = Progress(label, len(items), enabled=progress)
        done = n_failed = 0
        bar.show(0, min(len(items), self.n_workers), 0, final=not items)
        try:
            for fut in as_completed(futures):
                i = futures[fut]
                outcome = _outcome(fut, FutureCancelledError)
                done += 1
                n_failed += bool(failed(outcome))
                running = min(len(items) - done, self.n_workers)
                bar.show(done, running, n_failed, final=done == len(items))
                yield i, outcome
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)


def _start_forkserver() -> None:
    """Start the forkserver of the local workers once per process (a no-op afterwards or
    with spawn): with the workers' one-thread environment, preloading what Dask preloads
    and :mod:`bogiesim.sweep.preload`."""
    if START_METHOD != "forkserver":
        return
    import multiprocessing
    from multiprocessing import forkserver

    from distributed.utils import get_mp_context

    get_mp_context()  # Dask sets its preload list (once per process)
    multiprocessing.get_context("forkserver").set_forkserver_preload(
        ["distributed", "bogiesim.sweep.preload"]
    )
    saved = dict(os.environ)
    os.environ.update(THREAD_ENV)  # read by numpy's BLAS and numba when the server imports them
    try:
        forkserver.ensure_running()
    finally:
        os.environ.clear()
        os.environ.update(saved)


def _outcome(fut, cancelled) -> Outcome:
    """The :class:`Outcome` of a finished future."""
    from distributed.scheduler import KilledWorker

    if fut.status == "finished":
        return Outcome("ok", fut.result())
    try:
        exc = fut.exception()
    except cancelled as e:  # a lost scheduler connection cancels every future
        return Outcome("lost", f"cancelled: {e}")
    if isinstance(exc, KilledWorker):
        return Outcome("lost", "its worker process died (killed, out of memory, or crashed)")
    return Outcome("error", exc)
