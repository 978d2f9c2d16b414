"""Sweeps on Dask (issue 14): a LocalCluster and a real scheduler and worker started here as
separate processes on 127.0.0.1 give the same result files, bit for bit, as ``run`` on each
case alone; reruns run only what is missing or changed; a failing case or a lost worker
does not stop the others; bad specs are refused before anything runs."""

from __future__ import annotations

import ctypes
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest

from bogiesim.cli import main
from bogiesim.experiments import parallel_map, using_engine
from bogiesim.resources import find_data_file
from bogiesim.scenario import scenario_from_text
from bogiesim.sweep import Engine
from bogiesim.sweep.runner import run_sweep
from bogiesim.sweep.spec import load_spec

# a short straight run: 0.2 s after a settled start with a 3 mm disturbance (about 1 s each)
BASE = """\
extends: {straight}
run:
  distance_m: null
  duration_s: {duration}
"""
SPEC = """\
base: base.yaml
vary:
  run.speed_kmh: {speeds}
metrics: [max_Y_Q, min_nadal_margin, mean_running_resistance_N]
cases:
  - {{id: solid_irw, vehicle.wheelset: independent, run.speed_kmh: 60}}
"""


def write_spec(folder: Path, speeds=(50, 80), duration=0.2, extra: str = "") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    straight = find_data_file("straight_disturbance.yaml", "scenarios")
    (folder / "base.yaml").write_text(BASE.format(straight=straight, duration=duration))
    spec = folder / "spec.yaml"
    spec.write_text(SPEC.format(speeds=list(speeds)) + extra)
    return spec


def datasets(path: Path) -> dict[str, bytes]:
    """Every dataset of an HDF5 file as raw bytes (bit-identical comparison)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()].tobytes())
                     if isinstance(obj, h5py.Dataset) else None)  # fmt: skip
    return out


def _die_with_parent() -> None:  # preexec_fn of the cluster processes started here
    ctypes.CDLL(None).prctl(1, signal.SIGKILL, 0, 0, 0)


@pytest.fixture(scope="module")
def engine():
    with Engine(workers=2, warm=["run"]) as eng:
        yield eng


@pytest.fixture(scope="module")
def remote(tmp_path_factory):
    """A Dask scheduler and one worker (nanny + worker process) on 127.0.0.1, started as
    separate processes; their address. Stopped (and their process groups killed) after
    the module."""
    folder = tmp_path_factory.mktemp("cluster")
    sched_file = folder / "scheduler.json"
    py = sys.executable
    common = {"start_new_session": True, "preexec_fn": _die_with_parent,
              "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}  # fmt: skip
    sched = subprocess.Popen([py, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", "0", "--no-dashboard", "--scheduler-file",
                              str(sched_file)], **common)  # fmt: skip
    for _ in range(300):
        if sched_file.is_file() and sched_file.stat().st_size:
            break
        time.sleep(0.1)
    address = json.loads(sched_file.read_text())["address"]
    worker = subprocess.Popen([py, "-m", "distributed.cli.dask_worker", address, "--nworkers",
                               "1", "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1",
                               "--preload", "bogiesim.sweep.worker", "--preload-nanny",
                               "bogiesim.sweep.worker"], **common)  # fmt: skip
    try:
        yield address
    finally:
        for p in (worker, sched):
            p.terminate()
            try:
                p.wait(3)
            except subprocess.TimeoutExpired:
                pass
            try:  # the whole process group: the nanny's worker process too
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Each case of the spec run alone with ``python -m bogiesim run``: case id -> file."""
    folder = tmp_path_factory.mktemp("reference")
    spec = load_spec(write_spec(folder / "spec"))
    refs = {}
    for case in spec.cases:
        scenario = folder / f"{case.id}.yaml"
        scenario.write_text(case.text())
        refs[case.id] = folder / f"{case.id}.h5"
        assert main(["run", str(scenario), "-o", str(refs[case.id]), "--quiet"]) == 0
    return refs


def check_identical(out: Path, reference: dict) -> None:
    for cid, ref in reference.items():
        got, want = datasets(out / "cases" / f"{cid}.h5"), datasets(ref)
        assert got.keys() == want.keys() and len(want) > 100
        assert all(got[k] == want[k] for k in want), cid


def test_local_cluster_matches_run_alone(engine, reference, tmp_path):
    spec = load_spec(write_spec(tmp_path))
    report = run_sweep(spec, tmp_path / "out", engine=engine, progress=False)
    assert report.ran == 3 and report.statuses == {"completed": 3}
    check_identical(tmp_path / "out", reference)
    summary = (tmp_path / "out" / "summary.csv").read_text().splitlines()
    header = summary[0].split(",")
    assert header[:5] == ["case", "run.speed_kmh", "vehicle.wheelset", "status", "message"]
    assert "wheelset1/left/max_Y_Q" in header and "mean_running_resistance_N" in header
    assert len(summary) == 4 and (tmp_path / "out" / "sweep.yaml").is_file()


def test_remote_scheduler_matches_run_alone(remote, reference, tmp_path):
    spec = load_spec(write_spec(tmp_path))
    report = run_sweep(spec, tmp_path / "out", scheduler=remote, progress=False)
    assert report.ran == 3 and report.statuses == {"completed": 3}
    check_identical(tmp_path / "out", reference)


def test_study_on_the_remote_scheduler(remote, tmp_path):
    # study ... --scheduler: the same numbers as in this process (--workers 1)
    a, b = tmp_path / "remote", tmp_path / "serial"
    assert main(["study", "fig4b", "--quick", "--scheduler", remote, "--out", str(a)]) == 0
    assert main(["study", "fig4b", "--quick", "--workers", "1", "--out", str(b)]) == 0
    assert (a / "fig4b_cases.csv").read_text() == (b / "fig4b_cases.csv").read_text()


def test_rerun_runs_only_what_is_missing_or_changed(engine, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_spec(write_spec(tmp_path)), out, engine=engine, progress=False)
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "cases").iterdir()}
    again = run_sweep(load_spec(write_spec(tmp_path)), out, engine=engine, progress=False)
    assert (again.skipped, again.ran) == (3, 0)
    # one speed changed: that case alone runs; the others' files are untouched
    changed = run_sweep(load_spec(write_spec(tmp_path, speeds=(50, 90))), out, engine=engine,
                        progress=False)  # fmt: skip
    assert (changed.skipped, changed.ran) == (2, 1)
    for p in (out / "cases").iterdir():
        if p.name in mtimes and "90" not in p.name:
            assert p.stat().st_mtime_ns == mtimes[p.name]
    # a changed base key (not a varied one) changes every case's scenario: all run again
    base = (tmp_path / "base.yaml").read_text().replace("duration_s: 0.2", "duration_s: 0.15")
    (tmp_path / "base.yaml").write_text(base)
    rebased = run_sweep(load_spec(tmp_path / "spec.yaml"), out, engine=engine, progress=False)
    assert (rebased.skipped, rebased.ran) == (0, 3)


def test_failing_cases_do_not_stop_the_others(engine, tmp_path):
    extra = (
        "  - {id: blows_up, run.lateral_stop_mm: 0.5}\n"  # 'failed' at the first step
        "  - {id: no_room, run.start_distance_m: 149.5}\n"  # run_scenario raises
    )
    spec = load_spec(write_spec(tmp_path, speeds=(60,), extra=extra))
    report = run_sweep(spec, tmp_path / "out", engine=engine, progress=False)
    rows = {r.split(",")[0]: r for r in (tmp_path / "out/summary.csv").read_text().splitlines()}
    assert report.statuses["completed"] == 2 and report.statuses["failed"] == 2
    assert "state blow-up" in rows["blows_up"] and "nothing to simulate" in rows["no_room"]


def test_a_lost_worker_is_an_outcome_and_the_rest_go_on(engine):
    # the middle case kills its worker process; the nanny restarts it, the others finish
    items = ["1 + 1", "__import__('os')._exit(3)", "2 + 2"]
    outcomes = dict(engine.run(eval, items, label="lost", progress=False))
    assert [outcomes[i].kind for i in range(3)] == ["ok", "lost", "ok"]
    assert outcomes[0].value == 2 and outcomes[2].value == 4
    assert "worker process died" in outcomes[1].value


def test_parallel_map_keeps_order_and_raises_a_case_error(engine):
    with using_engine(engine):
        assert parallel_map(math.sqrt, [16.0, 9.0, 4.0, 1.0], progress=False) == [4, 3, 2, 1]
        with pytest.raises(ValueError, match="math domain"):
            parallel_map(math.sqrt, [4.0, -1.0], progress=False)


@pytest.mark.parametrize(
    "spec, expected",
    [
        ("base: base.yaml\nvary: {run.speed_kmh: [60]}\nvaries: {}\n", "varies: unknown key"),
        ("base: base.yaml\nvary: {run.sped_kmh: [60]}\n", "did you mean 'speed_kmh'"),
        ("base: base.yaml\nvary: {run.speed_kmh: [60, fast]}\n", "run.speed_kmh"),
        (
            "base: base.yaml\nvary: {run.speed_kmh: []}\n",
            "vary.run.speed_kmh: the list of values is empty",
        ),
        ("base: nowhere.yaml\nvary: {run.speed_kmh: [60]}\n", "base: scenario file"),
        ("base: base.yaml\nvary: {run.speed_kmh: 60}\n", "expected a list of values"),
        ("base: base.yaml\nvary: {run.speed_kmh: [60]}\nmetrics: [max_YQ]\n", "max_Y_Q"),
        ("base: base.yaml\nvary:\n  track[3].length_m: [10]\n", "beyond the 1 items"),
    ],
)
def test_bad_specs_are_refused_before_anything_runs(tmp_path, capsys, spec, expected):
    write_spec(tmp_path)
    (tmp_path / "spec.yaml").write_text(spec)
    out = tmp_path / "out"
    assert main(["sweep", str(tmp_path / "spec.yaml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert expected in err and "spec.yaml" in err and "Traceback" not in err
    assert not out.exists()


def test_an_error_names_the_case(tmp_path, capsys):
    write_spec(tmp_path)
    (tmp_path / "spec.yaml").write_text("base: base.yaml\nvary: {run.speed_kmh: [60, 900]}\n")
    assert main(["sweep", str(tmp_path / "spec.yaml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "spec.yaml:2: run.speed_kmh: case case-" in err and "run.speed_kmh=900" in err


def test_plot_a_metric(engine, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_spec(write_spec(tmp_path)), out, engine=engine, progress=False)
    args = ["sweep", "--out", str(out), "--plot", "max_Y_Q", "--x", "run.speed_kmh"]
    assert main(args) == 0
    assert (out / "max_Y_Q_vs_run.speed_kmh.png").read_bytes()[:4] == b"\x89PNG"
    assert main([*args[:3], "--plot", "no_such_metric", "--x", "run.speed_kmh"]) == 2


def _summary_rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except OSError:
        return 0


def test_resume_after_a_kill_runs_only_the_missing_cases(engine, tmp_path):
    speeds = tuple(range(40, 140, 10))  # 10 cases + the explicit one
    spec_file = write_spec(tmp_path, speeds=speeds, duration=0.4)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen([sys.executable, "-m", "bogiesim", "sweep", str(spec_file),
                             "--out", str(out), "--workers", "2", "--quiet"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and _summary_rows(out / "summary.csv") < 2:
            time.sleep(0.05)
        proc.kill()  # SIGKILL midway: no clean-up at all
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
    done = _summary_rows(out / "summary.csv")
    assert 2 <= done < 11, "the sweep was not killed midway"
    report = run_sweep(load_spec(spec_file), out, engine=engine, progress=False)
    # every case in the summary had its file closed: kept; everything else runs now (a case
    # whose file was closed just after the summary was read is kept too)
    assert report.skipped >= done and report.skipped + report.ran == 11
    assert report.statuses == {"completed": 11}
    assert not list((out / "cases").glob("*.partial"))


@pytest.mark.parametrize("name", ["vehicle_straight_irregular.yaml", "curve_R250.yaml"])
def test_a_warm_up_stand_in_calls_the_same_compiled_versions(name):
    # the stand-in (a short tangent, no irregularities) must give the right-hand side and the
    # block loops arguments of the same numba types as the scenario itself, or the warm-up
    # would compile versions the run does not use
    from numba import typeof

    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model
    from bogiesim.sweep.worker import warm_up_scenario

    sc = load_scenario(find_data_file(name, "scenarios"))
    stand_in = warm_up_scenario(sc)
    assert stand_in.irregularities.spectrum is None and len(stand_in.track) == 1
    a, b = build_model(sc), build_model(stand_in)
    for part in ("kernel_args", "new_records"):
        assert [typeof(x) for x in getattr(a, part)()] == [typeof(x) for x in getattr(b, part)()]


def test_the_warm_up_takes_one_case_of_each_normal_model_and_integrator(tmp_path):
    # issue 12: the kernels are compiled once per normal-contact model (the tables' type)
    # and integrator (BS23 and DOPRI5 share a block loop; scipy's methods have none), so a
    # sweep's warm-up needs one case of each combination, and a speed changes none
    from bogiesim.sweep.worker import kernel_key, kernel_variants

    extra = ("  - {id: hz, contact.normal: hertz}\n  - {id: hz_rkc, contact.normal: hertz, "
             "run.solver.method: RKC}\n  - {id: dp, run.solver.method: DOPRI5}\n"
             "  - {id: rk, run.solver.method: RK45}\n"
             "  - {id: ros, run.solver.method: ROS34PW2}\n")  # fmt: skip
    spec = load_spec(write_spec(tmp_path, speeds=(50, 60, 80), extra=extra))
    by_id = {c.id: c.scenario for c in spec.cases}
    assert kernel_key(by_id["dp"]) == kernel_key(by_id["solid_irw"])  # DOPRI5 = BS23's loop
    variants = kernel_variants(c.scenario for c in spec.cases)
    # the grid's three speeds and the IRW case: one (kik_piotrowski, BS23); then Hertz with
    # BS23, Hertz with RKC, RK45 (no compiled loop) and ROS34PW2 (its own loop): in the
    # cases' order
    keys = [kernel_key(scenario_from_text(t)) for t in variants]
    pair, rkc, rosw = (f"bogiesim.simulation.{m}" for m in ("_dopri5_kernel", "_rkc_kernel",
                                                            "_rosw_kernel"))  # fmt: skip
    kik = ("run", "kik_piotrowski")
    assert keys == [(*kik, pair), ("run", "hertz", pair), ("run", "hertz", rkc), (*kik, "scipy"),
                    (*kik, rosw)]  # fmt: skip
    # each variant is a stand-in of the first case of its combination: the same vehicle,
    # contact and solver on a short tangent without irregularities
    first = scenario_from_text(variants[0])
    case = spec.cases[0].scenario
    assert (first.vehicle, first.contact, first.run.solver) == (case.vehicle, case.contact,
                                                                case.run.solver)  # fmt: skip
    assert len(first.track) == 1 and first.irregularities.spectrum is None
    # each compiled integrator's own block loop is what the warm-up compiles and checks
    from bogiesim.simulation import _dopri5_kernel, _rkc_kernel, _rosw_kernel
    from bogiesim.sweep.worker import integrator_kernel

    loops = {m: integrator_kernel(m) for m in ("BS23", "DOPRI5", "RKC", "ROS34PW2", "RK45")}
    assert loops == {"BS23": _dopri5_kernel.advance, "DOPRI5": _dopri5_kernel.advance,
                     "RKC": _rkc_kernel.advance, "ROS34PW2": _rosw_kernel.advance,
                     "RK45": None}  # fmt: skip
