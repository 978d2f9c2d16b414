"""Parameter sweeps on Dask (issue 14): a spec of varied scenario keys, one result file per
case, one table of results; the same engine runs ``study``.

- :mod:`.engine`: :class:`~.engine.Engine`, a ``dask.distributed`` LocalCluster (one
  single-threaded worker process per core) or a client of an existing scheduler;
- :mod:`.spec`: the sweep spec (YAML), validated case by case before anything runs;
- :mod:`.cases`: what a worker does with one case and the summary row it returns;
- :mod:`.runner`: :func:`~.runner.run_sweep`, resumable, with ``summary.csv``;
- :mod:`.worker`: the workers' Dask preload (die with the parent) and warm-up.

``README.md`` ("Sweeps") has a worked example and the cluster guide.
"""

from bogiesim.sweep.engine import Engine, EngineError, Outcome

__all__ = ["Engine", "EngineError", "Outcome"]
