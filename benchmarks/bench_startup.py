"""Cold and warm start of ``python -m bogiesim run`` per normal-contact model (issue 12).

A short ``scenarios/curve_R250.yaml`` (3 m) with ``contact.normal`` hertz and
kik_piotrowski, each run as a subprocess: cold on a fresh ``NUMBA_CACHE_DIR`` (numba compiles
everything the run calls), then warm on the same directory. CPU time (user + system of the
child, ``resource.getrusage(RUSAGE_CHILDREN)``) is the figure: on a shared machine the wall
time of a compilation varies by 2x with the load, its CPU time by about 10 %. Repeats are
interleaved over the models; min and median. Also the number of numba cache index files a
model's cold run writes (one per compiled function). ``--quick``: one warm run per model on
the default cache (a smoke test, not a measurement).
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

RESULT = "startup"
ROOT = Path(__file__).resolve().parents[1]
MODELS = ("hertz", "kik_piotrowski")
REPEATS = 2


def _scenario(folder: Path, normal: str, distance: float) -> Path:
    """curve_R250 with the normal model ``normal``, ``distance`` [m] long."""
    sc = yaml.safe_load((ROOT / "scenarios" / "curve_R250.yaml").read_text())
    sc["contact"]["normal"] = normal
    sc["run"]["distance_m"] = distance
    path = folder / f"start_{normal}.yaml"
    path.write_text(yaml.safe_dump(sc))
    return path


def _run(scenario: Path, cache: str | None) -> tuple[float, float]:
    """(CPU [s], wall [s]) of one ``bogiesim run`` subprocess on the cache ``cache``."""
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")])
    out = scenario.with_suffix(".h5")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "bogiesim", "run", str(scenario), "-o", str(out), "--quiet"],
        env=env, check=True, capture_output=True,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    out.unlink()
    return cpu, wall


def _rows(label: str, values: list[float], unit: str) -> list[dict]:
    return [
        {"name": f"{label} ({stat})", "value": v, "unit": unit, "goal": "", "met": None}
        for stat, v in (("min", min(values)), ("median", statistics.median(values)))
    ]


def run(quick: bool = False) -> dict:
    times = {(m, k, q): [] for m in MODELS for k in ("cold", "warm") for q in ("cpu", "wall")}
    index_files = {}
    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory(prefix="bogiesim-startup-") as tmp:
        folder = Path(tmp)
        scenarios = {m: _scenario(folder, m, 0.5 if quick else 3.0) for m in MODELS}
        for rep in range(1 if quick else REPEATS):
            for m in MODELS:  # interleaved: the machine's load hits every model alike
                cache = None if quick else str(folder / f"cache_{m}_{rep}")
                kinds = ("warm",) if quick else ("cold", "warm")
                for kind in kinds:
                    cpu, wall = _run(scenarios[m], cache)
                    times[m, kind, "cpu"].append(cpu)
                    times[m, kind, "wall"].append(wall)
                if cache is not None:
                    index_files[m] = len(list(Path(cache).rglob("*.nbi")))
        load.append(os.getloadavg()[0])
    rows = []
    for (m, kind, q), values in times.items():
        if values:
            rows += _rows(f"{kind} start, {m}: {q}", values, "s")
    return {
        "title": "run start-up per normal-contact model (curve_R250, 3 m; subprocesses)",
        "results": rows,
        "meta": {
            "quick": quick,
            "times_s": {f"{m} {k} {q}": v for (m, k, q), v in times.items()},
            "cache_index_files": index_files,
            "load_average_1min": load,
        },
    }
