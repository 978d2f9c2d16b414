"""The paper's multibody experiments (issue 6, ``docs/study.md``).

- :mod:`.flange_contact`: the flange-contact rig, steady states, Figs. 4b and 6b;
- :mod:`.climb`: the climb test (guiding force ramped until the wheel climbs);
- :mod:`.curving`: the R = 250 m curve for the four wheel designs.

:func:`parallel_map` runs the cases of a sweep on the parallel engine
(:class:`bogiesim.sweep.Engine`: all local cores, or a Dask cluster) with a progress line.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: the engine that parallel_map uses while a ``using_engine`` block is open
_current_engine: contextvars.ContextVar = contextvars.ContextVar("engine", default=None)


@contextmanager
def using_engine(engine) -> Iterator[None]:
    """Inside the block, :func:`parallel_map` runs on ``engine`` (an open
    :class:`bogiesim.sweep.Engine`) instead of starting one per call."""
    token = _current_engine.set(engine)
    try:
        yield
    finally:
        _current_engine.reset(token)


def parallel_map(
    func: Callable[[T], R],
    items: Iterable[T],
    *,
    label: str = "cases",
    workers: int | None = None,
    progress: bool = True,
) -> list[R]:
    """``[func(item) for item in items]``, in parallel worker processes, in input order.

    ``func`` must be a module-level function (it is pickled to the workers). The cases run
    on the engine of an enclosing :func:`using_engine` block; else on a LocalCluster of
    ``workers`` processes (default: one per local core) started for this call; with
    ``workers=1`` and no engine, in this process. An exception of a case is raised here
    (after the engine has stopped the other cases); a case whose worker process died raises
    RuntimeError. A progress line is written to stderr when ``progress`` is true.
    """
    items = list(items)
    engine = _current_engine.get()
    if engine is None and (workers == 1 or len(items) <= 1):
        return _serial_map(func, items, label, progress)
    if engine is None:
        from bogiesim.sweep.engine import Engine, local_workers

        with Engine(workers=min(local_workers(workers), len(items))) as own:
            return _engine_map(own, func, items, label, progress)
    return _engine_map(engine, func, items, label, progress)


def _serial_map(func, items: list, label: str, progress: bool) -> list:
    from bogiesim.sweep.engine import Progress

    bar = Progress(label, len(items), enabled=progress)
    results = []
    for i, item in enumerate(items):
        bar.show(i, 1, 0)
        results.append(func(item))
    bar.show(len(items), 0, 0, final=True)
    return results


def _engine_map(engine, func, items: list, label: str, progress: bool) -> list:
    results: list = [None] * len(items)
    # closing: an error cancels the cases not yet run at once, not when the traceback goes
    with contextlib.closing(engine.run(func, items, label=label, progress=progress)) as done:
        for i, outcome in done:
            if outcome.kind == "error":
                raise outcome.value
            if outcome.kind == "lost":
                print(file=sys.stderr)
                raise RuntimeError(f"{label}: case {i} ({items[i]!r}): {outcome.value}")
            results[i] = outcome.value
    return results
