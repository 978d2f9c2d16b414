"""Record the regression references of the shipped run scenarios (issue 11).

    python tools/make_regression_references.py [--tree DIR] [--out DIR] [SCENARIO ...]

For every shipped scenario of ``type: run`` (``scenarios/*.yaml``, or the ones named), the
source tree ``--tree`` (default: this repository) runs it twice through its own command line,
``python -m bogiesim run`` with ``PYTHONPATH=<tree>/src``:

- at the scenario's own solver settings (RK45, rtol 1e-4, atol 1e-6): the **reference**;
- at ten times tighter tolerances (rtol 1e-5, atol 1e-7): the **check run**.

From the result files it keeps a compact record (``tests/data/regression/<scenario>.npz``):
the samples every :data:`STRIDE` output intervals of a few channels per wheel and wheelset
(:data:`CHANNELS`) and the run's summary table (``bogiesim.simulation.criteria.summary``).
For every quantity it also stores the **integrator tolerance**: the largest difference
between the reference and the check run over the run. That is how much the reference itself
is uncertain because of the integrator (its error at rtol 1e-4 is about its difference to a
run ten times tighter); ``tests/test_regression.py`` holds a new model to the reference
within it.

Only the result file's channels are read (the stable names of docs/simulator_io.md), so the
tool runs on any source tree, before or after a change of the model's internals. The
references in the repository were made with the tree of the commit named in each file
(``meta``), before the right-hand side became data-driven.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
#: keep every STRIDE-th output sample (25 ms at the default 5 ms interval)
STRIDE = 5
TIGHT = {"rtol": 1e-5, "atol": 1e-7}
SIDES = ("left", "right")


#: quantity -> (channel pattern, kind): "wheel" patterns take {ws} and {side},
#: "wheelset" patterns {ws}, "total" none
CHANNELS = {
    "Y": ("criteria/{ws}/{side}/Y", "wheel"),
    "Q": ("criteria/{ws}/{side}/Q", "wheel"),
    "Y_Q": ("criteria/{ws}/{side}/Y_Q", "wheel"),
    "flange_friction_power": ("contacts/{ws}/{side}/flange/friction_power", "wheel"),
    "tread_friction_power": ("contacts/{ws}/{side}/tread/friction_power", "wheel"),
    "angle_of_attack": ("criteria/{ws}/angle_of_attack", "wheelset"),
    "lateral_displacement": ("criteria/{ws}/lateral_displacement", "wheelset"),
    "body_y": ("bodies/{ws}/y", "wheelset"),
    "frame_y": ("bodies/frame/y", "total"),
    "friction_power": ("criteria/friction_power", "total"),
    "running_resistance": ("criteria/running_resistance", "total"),
}


def run_scenarios(root: Path) -> list[Path]:
    """The shipped scenarios of type run."""
    out = []
    for path in sorted((root / "scenarios").glob("*.yaml")):
        data = yaml.safe_load(path.read_text()) or {}
        base = data
        while "type" not in base and "extends" in base:  # a variant inherits its type
            base = yaml.safe_load((path.parent / base["extends"]).read_text()) or {}
        if base.get("type", "run") == "run":
            out.append(path)
    return out


def wheelset_names(f: h5py.File) -> list[str]:
    return sorted((k for k in f["criteria"] if k.startswith("wheelset")), key=lambda k: int(k[8:]))


def wheel_array(f: h5py.File, pattern: str, ws: list[str], n: int) -> np.ndarray:
    """A per-wheel channel as an array [time, wheelset, side]."""
    a = [[f[pattern.format(ws=w, side=s)][:n] for s in SIDES] for w in ws]
    return np.moveaxis(np.array(a), -1, 0)


def read_record(path: Path) -> dict[str, np.ndarray]:
    """The quantities of :data:`CHANNELS` from a result file, every STRIDE-th sample, and
    the summary table (per wheel: max Y/Q, min Nadal margin, flange-contact share; per
    wheelset: max |AoA|; mean running resistance and friction power)."""
    with h5py.File(path, "r") as f:
        n = int(f.attrs["n_samples"])
        ws = wheelset_names(f)
        rec = {"time": f["time"][:n][::STRIDE], "distance": f["distance"][:n][::STRIDE]}
        full = {}
        for q, (pattern, kind) in CHANNELS.items():
            if kind == "wheel":
                full[q] = wheel_array(f, pattern, ws, n)
            elif kind == "wheelset":
                full[q] = np.array([f[pattern.format(ws=w)][:n] for w in ws]).T
            else:
                full[q] = f[pattern][:n]
            rec[q] = full[q][::STRIDE]
        lim = wheel_array(f, "criteria/{ws}/{side}/nadal_limit", ws, n)
        flange_n = wheel_array(f, "contacts/{ws}/{side}/flange/normal_force", ws, n)
    # the summary of bogiesim.simulation.criteria.summary, from all samples
    rec["summary_max_Y_Q"] = full["Y_Q"].max(axis=0)
    rec["summary_min_nadal_margin"] = (lim - full["Y_Q"]).min(axis=0)
    rec["summary_flange_contact_share"] = (flange_n > 0).mean(axis=0)
    rec["summary_max_abs_aoa"] = np.abs(full["angle_of_attack"]).max(axis=0)
    rec["summary_mean_running_resistance"] = np.array(full["running_resistance"].mean())
    rec["summary_mean_friction_power"] = np.array(full["friction_power"].mean())
    return rec


def run(tree: Path, scenario: Path, output: Path, solver: dict | None) -> Path:
    """Run ``scenario`` with the source tree ``tree``; ``solver`` overrides run.solver."""
    if solver:
        over = output.with_suffix(".yaml")
        over.write_text(
            yaml.safe_dump({"extends": str(scenario.resolve()), "run": {"solver": solver}})
        )
        scenario = over
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    cmd = [sys.executable, "-m", "bogiesim", "run", str(scenario), "-o", str(output), "--quiet"]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}")
    return output


def git_commit(tree: Path) -> str:
    proc = subprocess.run(
        ["git", "-C", str(tree), "describe", "--always", "--dirty", "--abbrev=40"],
        capture_output=True, text=True,
    )  # fmt: skip
    return proc.stdout.strip() or "unknown"


def make_reference(tree: Path, scenario: Path, out_dir: Path) -> Path:
    """Reference, check run and tolerances of one scenario into ``out_dir/<stem>.npz``."""
    with tempfile.TemporaryDirectory() as tmp:
        ref = read_record(run(tree, scenario, Path(tmp) / "ref.h5", None))
        tight = read_record(run(tree, scenario, Path(tmp) / "tight.h5", TIGHT))
    if ref["time"].shape != tight["time"].shape:
        raise RuntimeError(f"{scenario.name}: the two runs stopped at different times")
    data = {}
    for q, a in ref.items():
        data[q] = a
        if q not in ("time", "distance"):
            data[f"tol_{q}"] = np.array(np.max(np.abs(a - tight[q])))
    meta = {
        "scenario": scenario.name,
        "tree_commit": git_commit(tree),
        "command": "python tools/make_regression_references.py " + scenario.name,
        "stride": STRIDE,
        "check_solver": TIGHT,
        "quantities": {q: kind for q, (_, kind) in CHANNELS.items()},
    }
    data["meta"] = np.array(json.dumps(meta))
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{scenario.stem}.npz"
    np.savez_compressed(path, **data)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=Path, help="default: every run scenario")
    parser.add_argument("--tree", type=Path, default=ROOT, help="source tree that runs them")
    parser.add_argument("--out", type=Path, default=ROOT / "tests" / "data" / "regression")
    args = parser.parse_args(argv)
    scenarios = args.scenarios or run_scenarios(ROOT)
    for sc in scenarios:
        path = make_reference(args.tree.resolve(), sc.resolve(), args.out)
        with np.load(path) as d:
            tols = {k[4:]: float(d[k]) for k in d.files if k.startswith("tol_")}
        print(f"wrote {path}")
        print("  integrator tolerance: " + ", ".join(f"{k} {v:.3g}" for k, v in tols.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
