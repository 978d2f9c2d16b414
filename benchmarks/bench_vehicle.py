"""Speed of the data-driven right-hand side (issue 11): the single bogie before and after, and
the full vehicle.

``run()`` measures, in subprocesses that alternate between two source trees (each with
``PYTHONPATH=<tree>/src``, the numba cache warm):

- the **single bogie** (``scenarios/curve_R250.yaml``) with the tree of
  :data:`BASELINE_COMMIT` (the model before it became bodies and elements as data, checked out
  into a temporary git worktree) and with this tree: µs per right-hand-side call at a
  curving state (the bogie centre 60 m along the track, the leading outer flange in contact,
  reached by running from the scenario's start) and the real-time factor of the whole
  scenario (RK45, rtol 1e-4, atol 1e-6, the result sampled every 5 ms as ``run`` does);
- the **full vehicle** (``scenarios/vehicle_curve_R250.yaml``) with this tree: µs per call
  (the car body's centre 60 m along the track) and its real-time factor, with the default
  normal contact (the single bogie's figures are Hertz's in both trees).

The right-hand side is timed at one state for both trees (saved by the first measurement):
its cost depends on the contact configuration (a second point in a wheel's contact costs a
search refinement and a FASTSIM patch), which two runs to the same place need not share.

Each figure is the minimum and the median of the repeats (the machines here are shared: the
minimum is the speed, the median shows the noise). ``quick``: one repeat of short runs, this
tree only (CI checks that the benchmark works, not the figures).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: main just before issue 11's merge (ad7ea8d): the model before it became bodies and
#: elements as data, with everything else of issue 11's merge base (the bounded step loop of
#: issue 16 included, so that the whole-run figures compare issue 11's change alone)
BASELINE_COMMIT = "adb358efc4092d442e6d8468c5b6fb6cf3c17426"
SINGLE = ROOT / "scenarios" / "curve_R250.yaml"
VEHICLE = ROOT / "scenarios" / "vehicle_curve_R250.yaml"

#: the measurement, run in a subprocess by either tree: only the public API both have
MEASURE = r"""
import dataclasses, json, os, sys, time
import numpy as np
from bogiesim.scenario import load_scenario
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import end_time, simulate
path, distance, calls, t_max = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
state_file, normal = sys.argv[5], sys.argv[6]
sc = load_scenario(path)
if normal != "default" and hasattr(sc.contact, "normal"):  # trees before issue 10: Hertz only
    sc = dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=normal))
model = build_model(sc)
y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
solver = dict(method="RK45", rtol=1e-4, atol=1e-6)
if os.path.exists(state_file):  # the same state for both trees (the cost depends on it)
    saved = np.load(state_file)
    t, y = float(saved["t"]), saved["y"]
else:
    states = []
    t_in = max(1e-3, (distance - sc.run.start_distance) / model.speed)
    simulate(model, y0, t_in, on_sample=states.append, **solver)
    t, y = states[-1].t, states[-1].y
    np.savez(state_file, t=t, y=y)
model.rhs(t, y)
best = float("inf")
for _ in range(10):  # the best of ten loops: the machine's other load only slows a loop down
    t0 = time.perf_counter()
    for _ in range(calls // 10):
        model.rhs(t, y)
    best = min(best, (time.perf_counter() - t0) / (calls // 10) * 1e6)
t_end = min(t_max, end_time(model, sc.run.end_time(model.track.length)))
res = simulate(model, y0, t_end, output_interval=sc.run.output_interval, **solver)
st = res.stats
print(json.dumps({"rhs_us": best, "rtf": st["real_time_factor"], "nfev": st["nfev"],
                  "run_us_per_call": st["wall_time_s"] / st["nfev"] * 1e6,
                  "simulated_s": st["simulated_time_s"], "status": res.status}))
"""


def measure(
    tree: Path,
    scenario: Path,
    distance: float,
    calls: int,
    t_max: float,
    state: Path,
    normal: str = "hertz",
) -> dict:
    """One measurement in a subprocess with ``tree``'s sources; the right-hand side is
    timed at the state in the file ``state`` (made by the first measurement: reached by
    running to ``distance``), so that both trees time the same contact configuration.
    ``normal``: the normal-contact model (``hertz``, the only one of the baseline tree, for
    the before/after comparison; ``default``: the scenario's)."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    args = [str(scenario), str(distance), str(calls), str(t_max), str(state), normal]
    proc = subprocess.run(
        [sys.executable, "-c", MEASURE, *args], env=env, capture_output=True, text=True
    )
    if proc.returncode != 0:
        raise RuntimeError(f"measurement with {tree} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _worktree(commit: str, where: Path) -> Path | None:
    """A git worktree of ``commit`` under ``where`` (None if git cannot make one)."""
    path = where / "baseline"
    proc = subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), commit],
        capture_output=True, text=True,
    )  # fmt: skip
    return path if proc.returncode == 0 else None


def _remove_worktree(path: Path) -> None:
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)],
        capture_output=True, text=True,
    )  # fmt: skip


def _stats(values: list[float]) -> tuple[float, float]:
    return min(values), statistics.median(values)


def _row(name: str, value: float, unit: str, goal: str = "", met=None) -> dict:
    return {"name": name, "value": value, "unit": unit, "goal": goal, "met": met}


def run(quick: bool = False) -> dict:
    repeats, calls, t_max = (1, 100, 0.3) if quick else (5, 2000, float("inf"))
    results, meta = [], {"baseline_commit": BASELINE_COMMIT, "repeats": repeats}
    with tempfile.TemporaryDirectory() as tmp:
        baseline = None if quick else _worktree(BASELINE_COMMIT, Path(tmp))
        try:
            trees = ({"before": baseline} if baseline else {}) | {"now": ROOT}
            warm, state = Path(tmp) / "warm.npz", Path(tmp) / "state.npz"
            for tree in trees.values():  # compile (warm the cache) outside the timing
                measure(tree, SINGLE, 6.0, 10, 0.01, warm)
            runs: dict[str, list[dict]] = {name: [] for name in trees}
            for _ in range(repeats):  # interleaved: the machine's load hits both alike
                for name, tree in trees.items():
                    runs[name].append(measure(tree, SINGLE, 60.0, calls, t_max, state))
        finally:
            if baseline is not None:
                _remove_worktree(baseline)
    for name, rows in runs.items():
        us = _stats([r["rhs_us"] for r in rows])
        rtf = _stats([r["rtf"] for r in rows])
        meta[f"single_bogie_{name}"] = rows
        per_call = _stats([r["run_us_per_call"] for r in rows])
        results += [
            _row(f"single bogie {name}: rhs call (min)", us[0], "us"),
            _row(f"single bogie {name}: rhs call (median)", us[1], "us"),
            _row(f"single bogie {name}: run wall per rhs call (min)", per_call[0], "us"),
            _row(f"single bogie {name}: real-time factor (max)", max(r["rtf"] for r in rows), "-"),
            _row(f"single bogie {name}: real-time factor (median)", rtf[1], "-"),
        ]
    if "before" in runs:
        before = min(r["rhs_us"] for r in runs["before"])
        now = min(r["rhs_us"] for r in runs["now"])
        results.append(
            _row("single bogie: rhs call now / before (min)", now / before, "-", "<= 1",
                 bool(now <= before))
        )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        state = Path(tmp) / "vehicle_state.npz"
        vehicle = [measure(ROOT, VEHICLE, 60.0, calls // 2, t_max, state, "default")
                   for _ in range(repeats)]  # fmt: skip
    meta["full_vehicle"] = vehicle
    results += [
        _row("full vehicle: rhs call (min)", min(r["rhs_us"] for r in vehicle), "us"),
        _row("full vehicle: real-time factor (max)", max(r["rtf"] for r in vehicle), "-"),
        _row("full vehicle: real-time factor (median)",
             statistics.median(r["rtf"] for r in vehicle), "-"),
    ]  # fmt: skip
    return {
        "title": "data-driven right-hand side: single bogie before/after, full vehicle "
        "(RK45, rtol 1e-4, atol 1e-6, one core each)",
        "results": results,
        "meta": meta,
    }


if __name__ == "__main__":
    for r in run(quick="--quick" in sys.argv)["results"]:
        print(r)
