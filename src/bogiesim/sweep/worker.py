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
from collections.abc import Sequence

import numpy as np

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


#: what a warm-up compiles (or loads): a kind of case (``run`` or ``flange_climb``) and the
#: YAML texts of the scenarios whose kernels it needs (:func:`kernel_variants`; none: the
#: shipped default of the kind). Plain strings: it goes to every Dask worker
WarmUp = tuple[str, tuple[str, ...]]

#: the shipped scenario a kind of case warms up when given none
DEFAULT_SCENARIO = {"run": "straight_disturbance.yaml", "flange_climb": "flange_climb.yaml"}


def warm_up(kind: str, scenarios: Sequence[str] = ()) -> float:
    """Load (compile on a cold cache) the numba kernels of one kind of case, ``run`` or
    ``flange_climb``, for each of ``scenarios`` (YAML texts; none: the kind's shipped
    default) by evaluating its model once; returns the seconds it took. A kernel is compiled
    once per normal-contact model and integrator (:func:`kernel_key`): give one scenario of
    each combination the cases use (:func:`kernel_variants`)."""
    import time

    t0 = time.perf_counter()
    for sc in _scenarios(kind, scenarios):
        if kind == "flange_climb":
            from bogiesim.experiments.flange_contact import build_rig

            rig = build_rig(sc)
            rig.rhs(0.0, rig.nominal_state())
        else:
            from bogiesim.simulation.model import build_model

            warm_up_model(build_model(sc), sc.run.solver.method)
    return time.perf_counter() - t0


def _scenarios(kind: str, texts: Sequence[str]) -> list:
    """The validated scenarios of ``texts``, or the kind's shipped default; ValueError for an
    unknown kind."""
    from bogiesim.resources import find_data_file
    from bogiesim.scenario import load_scenario, scenario_from_text

    if kind not in DEFAULT_SCENARIO:
        raise ValueError(f"unknown kind of case {kind!r}")
    if not texts:
        return [load_scenario(find_data_file(DEFAULT_SCENARIO[kind], "scenarios"))]
    return [scenario_from_text(t) for t in texts]


def kernel_key(scenario) -> tuple[str, ...]:
    """What chooses the compiled versions of a scenario's kernels: its kind, its
    normal-contact model (the tables' type, ``bogiesim._numba.choose_by_tables``) and, for a
    run, the module of its integrator's block loop (:func:`integrator_kernel`: BS23 and
    DOPRI5 share one; ``scipy`` for scipy's methods, which have none)."""
    if scenario.type == "flange_climb":
        return (scenario.type, scenario.contact.normal)
    loop = integrator_kernel(scenario.run.solver.method)
    return (scenario.type, scenario.contact.normal, "scipy" if loop is None else loop.__module__)


#: the track of a warm-up's stand-in for a run (:func:`warm_up_scenario`) [m]
WARM_UP_TRACK_M = 100.0


def warm_up_scenario(scenario):
    """A stand-in for ``scenario`` that calls the same compiled versions (the same vehicle,
    wheels, contact and solver: the kernels' argument types) on a short tangent without
    irregularities, so that building its model costs no spectrum realisation and no file
    (measured: 2.15 s against 0.04 s for vehicle_straight_irregular; the kernels' argument
    types are the same, a test holds it). A flange-climb scenario is its own stand-in."""
    import dataclasses

    from bogiesim.scenario import IrregularitySettings, TangentSection, scenario_from_text

    if scenario.type == "flange_climb":
        return scenario
    run = dataclasses.replace(
        scenario.run, start_distance=min(scenario.run.start_distance, WARM_UP_TRACK_M / 2),
        distance=1.0, duration=None,
    )  # fmt: skip
    short = dataclasses.replace(
        scenario, track=(TangentSection(length=WARM_UP_TRACK_M),),
        irregularities=IrregularitySettings(), run=run,
    )  # fmt: skip
    return scenario_from_text(short.to_yaml())


def kernel_variants(scenarios) -> tuple[str, ...]:
    """The YAML texts of a stand-in (:func:`warm_up_scenario`) of one scenario of each
    :func:`kernel_key` among ``scenarios`` (a sweep's cases), in their order: what a warm-up
    needs to cover them all."""
    seen: dict[tuple, str] = {}
    for sc in scenarios:
        key = kernel_key(sc)
        if key not in seen:
            seen[key] = warm_up_scenario(sc).to_yaml()
    return tuple(seen.values())


def integrator_kernel(method: str):
    """The compiled block loop of the integrator ``method`` (``run.solver.method``): the
    embedded pairs' (BS23, DOPRI5), RKC's or ROS34PW2's; None for scipy's methods, which
    step from Python and call only the right-hand side."""
    from bogiesim.simulation import _dopri5_kernel, _rkc_kernel, _rosw_kernel
    from bogiesim.simulation.simulate import COMPILED_METHODS, RKC, ROSW

    if method == RKC:
        return _rkc_kernel.advance
    if method == ROSW:
        return _rosw_kernel.advance
    return _dopri5_kernel.advance if method in COMPILED_METHODS else None


#: seconds a cold numba cache takes to compile what a command calls first (the notice's
#: estimate): 12.5-15 s measured before the compiled integrator, whose block loop adds about
#: 15 s (measured 2026-12-15 on a loaded machine: a 3 m run cold 43 s with RK45, 58 s DOPRI5);
#: then (issue 12, the block loop's layers inlined) a 3 m run cold 60.6 s of CPU against
#: 66.4 s before and 3.2 s warm (2 shared cores at load 6: wall 4x longer, niced); then
#: (issue 12, only the run's own normal model compiled) 35-38 s of CPU with the default
#: kik_piotrowski and 20-24 s with Hertz, against 49-53 s before for either and 1.5-2.4 s
#: warm (benchmarks/bench_startup.py; the estimate is the default model's, less the warm run)
COLD_COMPILE_S = 35


def warm_up_model(model, method: str = "BS23") -> None:
    """Compile (or load) the kernels a run of ``model`` with the integrator ``method`` calls:
    the right-hand side, the rigid contact pose and the integrator's block loop (a 0.1 ms
    run from the nominal state; its result is discarded)."""
    from bogiesim.contact._search_kernel import rigid_pose
    from bogiesim.simulation.simulate import simulate

    y = model.nominal_state()
    model.evaluate(0.0, y)
    w, r, wr = model.wheel, model.rail, model.wr
    rigid_pose(w, r, wr[0], w, r, wr[1], 0.0, 0.0, 1e-10, 50)
    simulate(model, y, 1e-4, method=method, output_interval=5e-5)


def kernels(kind: str, scenarios: Sequence[str] = ()) -> list:
    """The compiled versions a kind of case calls first, for each of ``scenarios`` (as
    :func:`warm_up`'s), for the compile notice (``bogiesim._numba.compile_notice``)."""
    out: list = []
    for sc in _scenarios(kind, scenarios):
        if kind == "flange_climb":
            from bogiesim.experiments.flange_contact import build_rig

            out += rig_kernels(build_rig(sc))
        else:
            from bogiesim.simulation.model import build_model

            out += run_kernels(build_model(sc), sc.run.solver.method)
    return out


def run_kernels(model, method: str = "BS23") -> list:
    """The compiled versions a run of ``model`` with the integrator ``method`` calls: the
    right-hand side for its arguments' types (compiled once per normal-contact model: its
    tables' type) and the integrator's block loop (:func:`integrator_kernel`; none for
    scipy's methods) for the types of its last two arguments, the model's records and kernel
    arguments (the others are the same for every run)."""
    from bogiesim._numba import Version
    from bogiesim.simulation import _rhs_kernel

    y = model.nominal_state()
    rhs_args = (0.0, y, y, *model.new_records(), *model.kernel_args())
    out = [Version(_rhs_kernel.rhs_kernel, rhs_args)]
    advance = integrator_kernel(method)
    if advance is not None:
        out.append(Version(advance, (model.new_records(), model.kernel_args()), trailing=True))
    return out


def rig_kernels(rig) -> list:
    """The compiled version of the flange rig's right-hand side that ``rig`` calls (one per
    normal-contact model)."""
    from bogiesim._numba import Version
    from bogiesim.experiments import _rig_kernel

    y = np.zeros(_rig_kernel.NSTATE)  # its types only: rig.nominal_state() would compile
    args = (0.0, y, np.empty_like(y), rig.par, rig.wheel, rig.rail, rig.wr, rig.htable,
            rig.ktable, rig.creep_p, rig.buf, rig.out)  # fmt: skip
    return [Version(_rig_kernel.rig_rhs, args)]


def peak_memory() -> int:
    """Peak resident memory of this process so far [bytes] (Linux reports kB)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak * (1 if sys.platform == "darwin" else 1024))
