"""Benchmark of the parallel engine (issue 14): 2 local workers against 1, and its overhead.

Run through ``python benchmarks/run.py sweep``.

- **Sweep speed-up**: a sweep of :data:`N_CASES` straight-track runs of a few seconds each
  (``run.speed_kmh`` varied, :data:`DURATION_S` simulated after a settled start), run by
  ``run_sweep`` into a fresh folder in this process (``--workers 1``) and on a LocalCluster
  of 2 workers (started for the sweep, its start-up and warm-up included), interleaved
  repeats; min and median of each and the speed-up of the minima. Also the 2-worker time
  with the engine already open (start-up excluded), and the machine's own ceiling: the same
  cases split over two plain warm processes (no engine), which is what a second core gives
  on this machine at its current load.
- **The command**: ``python -m bogiesim sweep`` with ``--workers 1`` and ``--workers 2`` as a
  user runs it (interleaved), and the speed-up.
- **Engine overhead per case**: the wall time per case of :data:`N_TINY` trivial tasks on
  an open 1-worker engine (scheduling, pickling, result transfer), and of the short cases
  on a 1-worker engine against in-process, per case.
- **study fig4b** (44 rig cases) with ``--workers 1`` and ``--workers 2``, as a command
  (``python -m bogiesim study``), interleaved.

Goals: speed-up >= 1.8 on 2 cores; overhead <= 0.2 s per case. The machine may be shared:
the load average is reported in ``meta``; timings vary between runs.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULT = "sweep"
TITLE = "Parallel engine: sweep and study on 1 and 2 local workers"

N_CASES = 8
DURATION_S = 3.0
N_TINY = 200
GOAL_SPEEDUP = 1.8
GOAL_OVERHEAD_S = 0.2


def _spec(folder: Path, n: int, duration: float) -> Path:
    from bogiesim.resources import find_data_file

    straight = find_data_file("straight_disturbance.yaml", "scenarios")
    (folder / "base.yaml").write_text(
        f"extends: {straight}\nrun:\n  distance_m: null\n  duration_s: {duration}\n"
    )
    speeds = [40 + 10 * i for i in range(n)]
    spec = folder / "spec.yaml"
    spec.write_text(f"base: base.yaml\nvary:\n  run.speed_kmh: {speeds}\n")
    return spec


def _time_sweep(spec_path: Path, folder: Path, workers: int, engine=None) -> float:
    from bogiesim.sweep.runner import run_sweep
    from bogiesim.sweep.spec import load_spec

    spec = load_spec(spec_path)
    out = Path(tempfile.mkdtemp(dir=folder))
    t0 = time.perf_counter()
    report = run_sweep(spec, out, workers=workers, engine=engine, progress=False)
    wall = time.perf_counter() - t0
    if report.statuses.get("completed", 0) != len(spec.cases):
        raise RuntimeError(f"sweep did not complete: {report.status_text()}")
    return wall


def _warm_process() -> None:
    from bogiesim.sweep.worker import warm_up

    warm_up("run")


def _ceiling(spec_path: Path, folder: Path) -> float:
    """Wall time of the sweep's cases split over 2 plain warm processes (no engine, no
    summary): what a second core can give at the machine's current load."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from bogiesim.sweep import cases as C
    from bogiesim.sweep.engine import THREAD_ENV
    from bogiesim.sweep.spec import load_spec

    spec = load_spec(spec_path)
    out = Path(tempfile.mkdtemp(dir=folder))
    metrics = tuple(C.selected(None, "run"))
    jobs = [C.Job(c.id, c.kind, c.text(), str(out / f"{c.id}.h5"), metrics) for c in spec.cases]
    saved = dict(os.environ)
    os.environ.update(THREAD_ENV)  # the workers' environment, as the engine's
    try:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(2, mp_context=ctx, initializer=_warm_process) as pool:
            list(pool.map(time.sleep, [1.0, 1.0]))  # both processes started and warm
            t0 = time.perf_counter()
            list(pool.map(C.run_job, jobs))
            return time.perf_counter() - t0
    finally:
        os.environ.clear()
        os.environ.update(saved)


def _command(spec_path: Path, folder: Path, workers: int) -> float:
    """Wall time of ``python -m bogiesim sweep SPEC --workers N`` into a fresh folder: what
    a user waits for, Python start-up, imports, engine and warm-up included."""
    out = Path(tempfile.mkdtemp(dir=folder)) / "out"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bogiesim", "sweep", str(spec_path), "--out",
                    str(out), "--workers", str(workers), "--quiet"], check=True,
                   capture_output=True)  # fmt: skip
    return time.perf_counter() - t0


def _study(workers: int, out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "bogiesim", "study", "fig4b", "--workers",
                    str(workers), "--out", str(out)], check=True, capture_output=True)  # fmt: skip
    return time.perf_counter() - t0


def _row(name, value, unit, goal="", met=None):
    return {"name": name, "value": value, "unit": unit, "goal": goal, "met": met}


def run(quick: bool = False) -> dict:
    from bogiesim.sweep import Engine
    from bogiesim.sweep.worker import warm_up

    n, duration = (2, 0.1) if quick else (N_CASES, DURATION_S)
    repeats = 1 if quick else 2
    load0 = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        spec = _spec(folder, n, duration)
        warm_up("run")  # this process's kernels loaded before the first serial timing
        t = {k: [] for k in ("serial", "fresh", "open", "one", "ceiling", "c1", "c2")}
        with Engine(workers=2, warm=["run"]) as two, Engine(workers=1, warm=["run"]) as one:
            for _ in range(repeats):  # interleaved: a change of machine load hits all alike
                t["serial"].append(_time_sweep(spec, folder, 1))
                t["fresh"].append(_time_sweep(spec, folder, 2))
                t["open"].append(_time_sweep(spec, folder, 2, engine=two))
                t["one"].append(_time_sweep(spec, folder, 1, engine=one))
                t["ceiling"].append(_ceiling(spec, folder))
            ntiny = 10 if quick else N_TINY
            one.client.gather(one.client.map(repr, range(ntiny), pure=False))  # first use
            t0 = time.perf_counter()
            one.client.gather(one.client.map(repr, range(ntiny), pure=False))
            tiny = (time.perf_counter() - t0) / ntiny
        for _ in range(repeats):
            t["c1"].append(_command(spec, folder, 1))
            t["c2"].append(_command(spec, folder, 2))
        best = {k: min(v) for k, v in t.items()}
        med = {k: statistics.median(v) for k, v in t.items()}
        per_case = (best["one"] - best["serial"]) / n
        speedup = best["serial"] / best["fresh"]
        command = best["c1"] / best["c2"]
        rows += [
            _row(f"sweep of {n} cases, 1 worker (in process), min", best["serial"], "s"),
            _row("  median", med["serial"], "s"),
            _row(f"sweep of {n} cases, 2 workers (engine started for it), min", best["fresh"], "s"),
            _row("  median", med["fresh"], "s"),
            _row(
                "speed-up 2 workers / 1 (minima)",
                speedup,
                "x",
                f">= {GOAL_SPEEDUP}",
                speedup >= GOAL_SPEEDUP,
            ),  # fmt: skip
            _row("sweep, 2 workers, engine already open, min", best["open"], "s"),
            _row("speed-up, engine already open (minima)", best["serial"] / best["open"], "x"),
            _row(
                "the cases on 2 plain warm processes (machine ceiling), min", best["ceiling"], "s"
            ),  # fmt: skip
            _row("machine ceiling speed-up (minima)", best["serial"] / best["ceiling"], "x"),
            _row("command 'sweep --workers 1', min", best["c1"], "s"),
            _row("command 'sweep --workers 2', min", best["c2"], "s"),
            _row(
                "command speed-up (minima)",
                command,
                "x",
                f">= {GOAL_SPEEDUP}",
                command >= GOAL_SPEEDUP,
            ),  # fmt: skip
            _row(
                "engine overhead per trivial task (1 worker)",
                tiny,
                "s",
                f"<= {GOAL_OVERHEAD_S}",
                tiny <= GOAL_OVERHEAD_S,
            ),  # fmt: skip
            _row(
                "engine overhead per sweep case (1 worker vs in process)",
                per_case,
                "s",
                f"<= {GOAL_OVERHEAD_S}",
                per_case <= GOAL_OVERHEAD_S,
            ),  # fmt: skip
        ]
        if not quick:
            s1, s2 = [], []
            for _ in range(repeats):
                s1.append(_study(1, folder / "s1"))
                s2.append(_study(2, folder / "s2"))
            rows += [
                _row("study fig4b (44 cases), 1 worker, min", min(s1), "s"),
                _row("study fig4b (44 cases), 2 workers, min", min(s2), "s"),
                _row("study fig4b speed-up (minima)", min(s1) / min(s2), "x"),
            ]
    return {
        "title": TITLE,
        "results": rows,
        "meta": {
            "quick": quick,
            "cases": n,
            "simulated_s_per_case": duration,
            "repeats": repeats,
            "cpu_count": os.cpu_count(),
            "load_average_before": load0,
            "load_average_after": os.getloadavg(),
        },
    }
