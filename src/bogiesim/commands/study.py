"""``python -m bogiesim study``: the paper's multibody experiments, as CSV and PNG.

``study fig4b``: k_S against Y_G (Q = 125 kN, ψ = 0.015 rad, μ = 0.25), TKS and PKS, from the
flange-contact rig, with the analytical model; ``study fig6b``: M_x1, M_x2, M_z and the PKS
K_W against ψ (Q = 125 kN, Y_G = 50 kN); ``study climb``: the Y/Q at which the wheel climbs
against ψ and μ, with Nadal and the modified Nadal criterion; ``study curving``: the
R = 250 m curve for the four wheel designs at several speeds; ``study all``: everything.
Cases run in parallel on the engine of :mod:`bogiesim.sweep` (a Dask LocalCluster, one
single-threaded worker per core; ``--workers 1`` runs them in this process;
``--scheduler tcp://HOST:PORT`` uses an existing Dask cluster). Every case ends with a status
(``flange``, ``tread_only``, ``no_steady_state``, ``budget_exceeded``, ...) and the summary
line of each target counts them. ``--quick`` takes coarse sweeps (for tests). Results and
their reading: ``docs/study.md``.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import signal
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from bogiesim.analysis import analytic
from bogiesim.cli import CommandError
from bogiesim.outputs import check_output_folder

TARGETS = ("fig4b", "fig6b", "climb", "curving")

#: sweeps: (full, quick)
FIG4B_YG_KN = (np.arange(10.0, 221.0, 10.0), np.array([40.0, 80.0, 120.0]))
#: fig6b from 0: the PKS threshold (M_z > M_x2) lies between 0.1 and 0.2 mrad with the
#: kik_piotrowski contact (docs/study.md), hence the points below 1 mrad
FIG6B_PSI = (
    np.array([0, 0.1, 0.2, 0.5, 1, 2, 3, 4, 5, 6, 7.5, 10, 12.5, 15, 20, 25, 30, 40, 50]) * 1e-3,
    np.array([10.0, 20.0, 40.0]) * 1e-3,
)
CLIMB_PSI = (
    np.array([1.0, 2.0, 3.5, 5.0, 7.5, 10.0, 20.0, 40.0]) * 1e-3,
    np.array([10.0, 30.0]) * 1e-3,
)
CLIMB_MU = (np.array([0.25, 0.4]), np.array([0.3]))
CURVING_SPEEDS = ((50.0, 70.0, 90.0), (70.0,))
#: --quick shortens the 50 m curve to 25 m: 8 m of steady window after the 15 m settling
CURVING_QUICK_CURVE_M = 25.0
#: sub-folder of --out with the result files of the curving runs
CURVING_RUNS = "curving_runs"
#: the paper's Figs. 4 and 6: Q, psi (Fig. 4), Y_G (Fig. 6), mu
PAPER = analytic.PAPER


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", choices=(*TARGETS, "all"), help="which result to compute")
    parser.add_argument("--out", type=Path, default=Path("out/study"),
                        help="output folder (default out/study)")  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="coarse sweeps (for tests)")
    parser.add_argument("--workers", type=int, default=None,
                        help="parallel processes (default: all local cores)")  # fmt: skip
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the cases on an existing Dask cluster (tcp://HOST:PORT); "
                        "its workers need bogiesim; curving writes its files under --out, "
                        "which they must share")  # fmt: skip
    parser.add_argument(
        "--scenario",
        type=Path,
        default=None,
        help="flange_climb scenario of the rig for fig4b, fig6b, climb "
        "(default scenarios/flange_climb.yaml; curving always runs scenarios/curve_R250.yaml)",
    )


def run(args: argparse.Namespace) -> int:
    if args.workers is not None and args.workers < 1:
        raise CommandError(f"--workers must be >= 1, got {args.workers}")
    targets = TARGETS if args.target == "all" else (args.target,)
    out = check_output_folder(args.out, "--out")
    if "curving" in targets:
        check_output_folder(out / CURVING_RUNS, "--out")
    scenario = None
    if args.scenario is not None:
        from bogiesim.scenario import FlangeClimbScenario, ScenarioError, load_scenario

        try:
            sc = load_scenario(args.scenario)
        except ScenarioError as exc:
            raise CommandError(str(exc)) from None
        if not isinstance(sc, FlangeClimbScenario):
            raise CommandError(f"--scenario {args.scenario}: type must be flange_climb")
        scenario = str(args.scenario.resolve())  # the workers' folder may not be ours
    out = out.resolve()
    warm = _warm_ups(sorted({KINDS[t] for t in targets}), scenario)
    _compile_first(warm)  # before anything is written: Ctrl-C there leaves nothing
    q = 1 if args.quick else 0
    previous = signal.signal(signal.SIGTERM, _terminate)  # a batch system's stop: as Ctrl-C
    try:
        with _engine(args.workers, args.scheduler, warm) as engine:
            out.mkdir(parents=True, exist_ok=True)  # once the engine runs
            for target in targets:
                t0 = time.perf_counter()
                files, statuses = RUNNERS[target](out, q, args.workers, scenario)
                names = ", ".join(str(f) for f in files)
                print(f"{target}: {names} ({time.perf_counter() - t0:.1f} s; "
                      f"{status_counts(statuses)})")  # fmt: skip
            if engine is not None and args.scheduler is None:
                peaks = engine.peak_memory().values()
                print(f"workers' peak memory: {max(peaks) / 1e6:.0f} MB")
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


#: target -> the kind of case it runs (which numba kernels its workers warm)
KINDS = {"fig4b": "flange_climb", "fig6b": "flange_climb", "climb": "flange_climb",
         "curving": "run"}  # fmt: skip


def status_counts(statuses: Sequence[str]) -> str:
    """``"44 cases: 30 flange, 14 tread_only"``: how many cases ended in each status."""
    counts = Counter(statuses)
    parts = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    return f"{len(statuses)} cases: {parts}"


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt(f"terminated by signal {signal.Signals(signum).name}")


def _warm_ups(kinds: Sequence[str], rig_scenario: str | None) -> list:
    """What the targets' cases compile (:data:`bogiesim.sweep.worker.WarmUp`, one per kind):
    the rig of ``rig_scenario`` (--scenario; None: the shipped one) and the curving runs'
    scenario (their normal-contact model and integrator)."""
    from bogiesim.experiments.curving import repo_scenario
    from bogiesim.scenario import load_scenario

    paths = {"flange_climb": rig_scenario, "run": repo_scenario()}
    return [(k, (load_scenario(paths[k]).to_yaml(),) if paths[k] else ()) for k in kinds]


def _compile_first(warm: Sequence) -> None:
    """On a cold numba cache, compile here once (one notice, Ctrl-C ends it at once) so that
    the workers start from the cache instead of compiling side by side."""
    from bogiesim._numba import compile_notice, exit_on_interrupt
    from bogiesim.sweep.worker import COLD_COMPILE_S, kernels, warm_up

    for kind, scenarios in warm:
        if compile_notice(kernels(kind, scenarios), seconds=COLD_COMPILE_S):
            with exit_on_interrupt("stopped: interrupted while compiling; nothing was written"):
                warm_up(kind, scenarios)


@contextlib.contextmanager
def _engine(workers: int | None, scheduler: str | None, warm: Sequence):
    """The engine of the study's cases (None: in this process, for ``--workers 1``), its
    workers warmed up for ``warm`` (:func:`_warm_ups`)."""
    if workers == 1 and scheduler is None:
        yield None
        return
    from bogiesim.experiments import using_engine
    from bogiesim.sweep.engine import Engine, EngineError

    try:
        engine = Engine(workers=workers, scheduler=scheduler, warm=warm).__enter__()
    except EngineError as exc:
        raise CommandError(str(exc)) from None
    try:
        with using_engine(engine):
            yield engine
    finally:
        engine.close()


# ------------------------------------------------------------------------------ CSV
def write_csv(path: Path, columns: Mapping[str, Sequence]) -> Path:
    """One header line of column names (units in the names), comma-separated rows; floats
    with 10 significant digits (far more than the model's accuracy)."""
    names = list(columns)
    n = len(next(iter(columns.values()))) if columns else 0
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for i in range(n):
            w.writerow([_fmt(columns[c][i]) for c in names])
    return path


def _fmt(v) -> str:
    if isinstance(v, (str, np.str_)):
        return str(v)
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    return f"{float(v):.10g}"


def read_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns of a CSV written by :func:`write_csv` (numbers as float, else str)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.reader(f))
    out = {}
    for j, name in enumerate(rows[0]):
        vals = [r[j] for r in rows[1:]]
        try:
            out[name] = np.array([float(v) for v in vals])
        except ValueError:
            out[name] = np.array(vals)
    return out


# ---------------------------------------------------------------------------- targets
#: what a target returns: the files it wrote and the status of every case
Written = tuple[list[Path], list[str]]


def _flange_sweep(specs, label, workers):
    from bogiesim.experiments import parallel_map
    from bogiesim.experiments.flange_contact import run_case

    return parallel_map(run_case, specs, label=label, workers=workers)


def _cases_csv(path: Path, results) -> Path:
    rows = [r.as_row() for r in results]
    return write_csv(path, {k: [r[k] for r in rows] for k in rows[0]})


def run_fig4b(out: Path, q: int, workers: int | None, scenario: str | None) -> Written:
    from bogiesim.experiments import flange_contact as fc
    from bogiesim.plots import study as study_plots

    specs = fc.fig4b_cases(FIG4B_YG_KN[q] * 1e3, Q=PAPER.Q, psi=PAPER.psi, mu=PAPER.mu,
                           scenario=scenario)  # fmt: skip
    results = _flange_sweep(specs, "fig4b", workers)
    table = fc.fig4b_table(results)
    if table["Y_G_kN"].size == 0:
        raise CommandError("fig4b: no case reached a steady flange contact")
    grid = np.linspace(10e3, 250e3, 97)
    paper = {"Y_G_kN": grid / 1e3}
    for d in analytic.DESIGNS:
        kw = 1.0 if d == "TKS" else PAPER.K_W
        delta, chi = analytic.slip_angles(d, PAPER.psi, PAPER.beta, PAPER.r_W, PAPER.h_F, kw)
        paper[f"kS_{d}"] = analytic.stability_coefficient(PAPER.Q, grid, PAPER.mu, PAPER.beta,
                                                          delta, chi)  # fmt: skip
    return [
        write_csv(out / "fig4b.csv", table),
        _cases_csv(out / "fig4b_cases.csv", results),
        study_plots.plot_fig4b(table, paper, out / "fig4b.png"),
    ], [r.status for r in results]


def run_fig6b(out: Path, q: int, workers: int | None, scenario: str | None) -> Written:
    from bogiesim.experiments import flange_contact as fc
    from bogiesim.plots import study as study_plots

    specs = fc.fig6b_cases(FIG6B_PSI[q], Q=PAPER.Q, Y_G=PAPER.Y_G, mu=PAPER.mu,
                           scenario=scenario)  # fmt: skip
    results = _flange_sweep(specs, "fig6b", workers)
    table = fc.fig6b_table(results)
    if table["psi_rad"].size == 0:
        raise CommandError("fig6b: no case reached a steady flange contact")
    grid = np.linspace(0.0, FIG6B_PSI[0].max(), 201)
    paper = {"psi_rad": grid}
    for d, key in (("TKS", "Mx1"), ("PKS", "Mx2")):
        kw = 1.0 if d == "TKS" else PAPER.K_W
        mx, mz = analytic.flange_moments(d, PAPER.Q, PAPER.Y_G, PAPER.mu, grid, PAPER.beta,
                                         PAPER.r_W, PAPER.h_F, kw)  # fmt: skip
        paper[f"{key}_Nm"] = mx
        paper["Mz_Nm"] = mz
    return [
        write_csv(out / "fig6b.csv", table),
        _cases_csv(out / "fig6b_cases.csv", results),
        study_plots.plot_fig6b(table, paper, out / "fig6b.png"),
    ], [r.status for r in results]


def run_climb(out: Path, q: int, workers: int | None, scenario: str | None) -> Written:
    from bogiesim.experiments import climb, parallel_map
    from bogiesim.plots import study as study_plots

    specs = climb.climb_cases(CLIMB_PSI[q], CLIMB_MU[q], scenario)
    results = parallel_map(climb.run_climb, specs, label="climb", workers=workers)
    table = {
        "design": np.array([r.design for r in results]),
        "mu": np.array([r.mu for r in results]),
        "psi_rad": np.array([r.psi for r in results]),
        "YQ_climb": np.array([r.YQ_climb for r in results]),
        "nadal": np.array([r.nadal for r in results]),
        "modified_nadal": np.array([r.modified_nadal for r in results]),
        "climbed": np.array([r.climbed for r in results]),
        "K_W": np.array([r.K_W for r in results]),
        "beta_at_max_rad": np.array([r.beta_at_max for r in results]),
        "status": np.array([r.status for r in results]),
        "message": np.array([r.message for r in results]),
    }
    return [
        write_csv(out / "climb.csv", table),
        study_plots.plot_climb(table, out / "climb.png"),
    ], [r.status for r in results]


CURVING_COLUMNS = (
    "wheelset", "flange", "speed_kmh", "max_YQ", "min_nadal_margin", "max_aoa_rad",
    "tread_friction_power_W", "flange_friction_power_W", "running_resistance_N", "Tgamma_N",
    "lead_flange_friction_power_W", "lead_flange_normal_force_N", "status",
    "min_nadal_margin_at_contact",
)  # fmt: skip


def run_curving(out: Path, q: int, workers: int | None, scenario: str | None) -> Written:
    from bogiesim.experiments import curving, parallel_map
    from bogiesim.plots import study as study_plots

    runs = out / CURVING_RUNS
    runs.mkdir(exist_ok=True)
    specs = curving.curving_cases(
        list(CURVING_SPEEDS[q]), runs, curve_length_m=CURVING_QUICK_CURVE_M if q else None
    )
    rows = parallel_map(curving.run_curving, specs, label="curving", workers=workers)
    table = {c: np.array([r[c] for r in rows]) for c in CURVING_COLUMNS}
    return [
        write_csv(out / "curving.csv", table),
        study_plots.plot_curving(table, out / "curving.png"),
    ], [r["status"] for r in rows]


RUNNERS = {"fig4b": run_fig4b, "fig6b": run_fig6b, "climb": run_climb, "curving": run_curving}
