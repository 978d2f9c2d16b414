"""What runs inside each Dask worker process of the engine (and its Dask preload).

As a Dask preload (``dask worker --preload bogiesim.sweep.worker``, and the engine's
LocalCluster) :func:`dask_setup` ties the worker's life to its parent: on Linux the worker
(or a nanny, with ``--preload-nanny``) gets SIGKILL when the process that started it dies
(``prctl(PR_SET_PDEATHSIG)``), so a killed ``study``, ``sweep`` or test run leaves no worker
behind. :func:`warm_up` loads the numba kernels of a kind of case once per worker, and
:func:`peak_memory` reports the worker's peak resident memory.
"""

from __future__ import annotations

import ctypes
import os
import resource
import signal
import sys

#: prctl option: the signal the calling process gets when its parent dies (linux/prctl.h)
PR_SET_PDEATHSIG = 1


def die_with_parent() -> bool:
    """Ask the kernel to SIGKILL this process when its parent process dies (Linux only;
    elsewhere returns False and Dask's own clean-up is all there is). If the parent is
    already gone (it died before the request), exit at once."""
    if not sys.platform.startswith("linux"):
        return False
    parent = os.getppid()
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
        return False
    if os.getppid() != parent or parent == 1:  # orphaned before the request took effect
        os._exit(1)
    return True


def dask_setup(server) -> None:
    """Dask preload hook (worker or nanny): die with the parent process. A worker also
    ignores SIGINT: Ctrl-C in a terminal reaches every process of the group, and the
    parent (or the nanny) that owns the worker stops it cleanly."""
    die_with_parent()
    from distributed import Worker

    if isinstance(server, Worker):
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        except ValueError:  # not the main thread: nothing to do
            pass


def warm_up(kind: str) -> float:
    """Load (compile on a cold cache) the numba kernels of one kind of case, ``run`` or
    ``flange_climb``, by evaluating the shipped model once; returns the seconds it took."""
    import time

    t0 = time.perf_counter()
    if kind == "flange_climb":
        from bogiesim.experiments.flange_contact import build_rig

        rig = build_rig()
        rig.rhs(0.0, rig.nominal_state())
    elif kind == "run":
        from bogiesim.resources import find_data_file
        from bogiesim.scenario import load_scenario
        from bogiesim.simulation.model import build_model

        model = build_model(load_scenario(find_data_file("straight_disturbance.yaml", "scenarios")))
        warm_up_model(model)
    else:
        raise ValueError(f"unknown kind of case {kind!r}")
    return time.perf_counter() - t0


#: seconds a cold numba cache takes to compile what a command calls first (the notice's
#: estimate): 12.5-15 s measured before the compiled integrator, whose block loop adds about
#: 15 s (measured 2026-12-15 on a loaded machine: a 3 m run cold 43 s with RK45, 58 s DOPRI5);
#: then (issue 12, the block loop's layers inlined) a 3 m run cold 60.6 s of CPU against
#: 66.4 s before and 3.2 s warm (2 shared cores at load 6: wall 4x longer, niced); then
#: (issue 12, only the run's own normal model compiled) 35-38 s of CPU with the default
#: kik_piotrowski and 20-24 s with Hertz, against 49-53 s before for either and 1.5-2.4 s
#: warm (benchmarks/bench_startup.py; the estimate is the default model's, less the warm run)
COLD_COMPILE_S = 35


def warm_up_model(model) -> None:
    """Compile (or load) the kernels a run of ``model`` calls: the right-hand side, the rigid
    contact pose and the compiled integrator's block loop (a 0.1 ms run from the nominal
    state; its result is discarded)."""
    from bogiesim.contact._search_kernel import rigid_pose
    from bogiesim.simulation.simulate import simulate

    y = model.nominal_state()
    model.evaluate(0.0, y)
    w, r, wr = model.wheel, model.rail, model.wr
    rigid_pose(w, r, wr[0], w, r, wr[1], 0.0, 0.0, 1e-10, 50)
    simulate(model, y, 1e-4, output_interval=5e-5)


def kernels(kind: str) -> list:
    """The numba dispatchers a kind of case calls first (for the compile notice)."""
    if kind == "flange_climb":
        from bogiesim.experiments import _rig_kernel

        return [_rig_kernel.rig_rhs]
    from bogiesim.simulation import _dopri5_kernel, _rhs_kernel

    return [_rhs_kernel.rhs_kernel, _dopri5_kernel.advance]


def run_kernels(model) -> list:
    """:func:`kernels` of a run of ``model``, the right-hand side with its arguments: it is
    compiled once per normal-contact model (its tables' type), so a version for another
    model in the cache is not this run's."""
    from bogiesim.simulation import _dopri5_kernel, _rhs_kernel

    y = model.nominal_state()
    rhs_args = (0.0, y, y, *model.new_records(), *model.kernel_args())
    return [(_rhs_kernel.rhs_kernel, rhs_args), _dopri5_kernel.advance]


def peak_memory() -> int:
    """Peak resident memory of this process so far [bytes] (Linux reports kB)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak * (1 if sys.platform == "darwin" else 1024))
