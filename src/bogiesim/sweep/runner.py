"""Run a sweep into a folder: resumable, one row per case in ``summary.csv``.

``DIR/sweep.yaml`` is the resolved spec, ``DIR/cases/<id>.h5`` each case's result file and
``DIR/summary.csv`` one row per case: ``case``, the varied keys, ``status``, ``message`` and
the metrics. The summary is rewritten (atomically) after every finished case, so that an
interrupted sweep (Ctrl-C, SIGTERM, a kill) leaves a table of what is done. A rerun of the
same spec into the same folder keeps every case whose file is closed with a status a rerun
would repeat (:data:`~bogiesim.sweep.cases.DONE_STATUSES`) and whose resolved scenario is
unchanged, and runs the rest; a stale file of a case that is run again (failed,
interrupted, out of budget, changed) is removed first.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from bogiesim.sweep import cases as C
from bogiesim.sweep.engine import Engine, Outcome, Progress, local_workers
from bogiesim.sweep.spec import Case, Spec
from bogiesim.sweep.worker import WarmUp, kernel_variants

SUMMARY = "summary.csv"
CASES = "cases"
RESOLVED = "sweep.yaml"


@dataclass
class SweepReport:
    """What a sweep did."""

    total: int
    skipped: int  # kept from an earlier run
    ran: int = 0
    statuses: Counter = field(default_factory=Counter)
    interrupted: bool = False

    def status_text(self) -> str:
        parts = ", ".join(f"{n} {s}" for s, n in sorted(self.statuses.items()))
        return f"{sum(self.statuses.values())} of {self.total} cases: {parts or 'none'}"


def case_file(out: Path, case: Case) -> Path:
    return out / CASES / f"{case.id}.h5"


def kept_row(case: Case, path: Path, metrics: list[str]) -> dict | None:
    """The row of a case finished by an earlier run with the same scenario, else None."""
    state = C.file_state(path)
    if state is None:
        return None
    status, text = state
    if status not in C.DONE_STATUSES or not C.same_scenario(text, case.text()):
        return None
    try:
        return C.row_from_file(case.id, path, metrics)
    except (OSError, KeyError):
        return None


def run_sweep(
    spec: Spec,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    engine: Engine | None = None,
) -> SweepReport:
    """Run the cases of ``spec`` not yet done in ``out`` (see the module docstring).

    ``workers=1`` without ``scheduler`` runs them in this process; otherwise on an engine
    (:class:`bogiesim.sweep.Engine`) started for the sweep, or on ``engine`` if given. A
    KeyboardInterrupt (Ctrl-C, or SIGTERM made one) stops the sweep with the summary of what
    is done and propagates.
    """
    out = Path(out).resolve()  # the workers' working folder may not be ours
    (out / CASES).mkdir(parents=True, exist_ok=True)
    _write_atomic(out / RESOLVED, spec.resolved_yaml())
    metrics = C.selected(spec.metrics, spec.kind)
    rows: dict[str, dict] = {}
    todo: list[Case] = []
    for case in spec.cases:
        row = kept_row(case, case_file(out, case), metrics)
        if row is not None:
            rows[case.id] = row
        else:
            todo.append(case)
            _remove_stale(case_file(out, case))
    report = SweepReport(total=len(spec.cases), skipped=len(rows))
    write_summary(out / SUMMARY, spec, rows, metrics)
    jobs = [C.Job(c.id, c.kind, c.text(), str(case_file(out, c)), tuple(metrics)) for c in todo]
    try:
        warm = (spec.kind, kernel_variants(c.scenario for c in todo))
        for job, row in _execute(jobs, workers, scheduler, progress, warm, engine):
            rows[job.case] = row
            report.ran += 1
            write_summary(out / SUMMARY, spec, rows, metrics)
    except KeyboardInterrupt:
        report.interrupted = True
        raise
    finally:
        report.statuses = Counter(r["status"] for r in rows.values())
    return report


def _execute(jobs: list, workers, scheduler, progress: bool, warm: WarmUp, engine=None):
    """(job, row) of every job as it finishes, in this process or on the engine (its
    workers warmed up for ``warm``)."""
    if not jobs:
        return
    if engine is not None:
        yield from _on_engine(engine, jobs, progress)
        return
    if workers == 1 and scheduler is None:
        bar = Progress("sweep", len(jobs), enabled=progress)
        failed = 0
        for i, job in enumerate(jobs):
            bar.show(i, 1, failed)
            row = C.run_job(job)
            failed += row["status"] not in C.DONE_STATUSES
            yield job, row
        bar.show(len(jobs), 0, failed, final=True)
        return
    n = min(local_workers(workers), len(jobs))
    with Engine(workers=n, scheduler=scheduler, warm=[warm]) as own:
        yield from _on_engine(own, jobs, progress)


def _on_engine(engine: Engine, jobs: list, progress: bool):
    done = engine.run(C.run_job, jobs, label="sweep", progress=progress, failed=_failed)
    with contextlib.closing(done):  # Ctrl-C cancels what has not run at once
        for i, outcome in done:
            yield jobs[i], _row(jobs[i], outcome)


def _failed(outcome: Outcome) -> bool:
    return outcome.kind != "ok" or outcome.value["status"] not in C.DONE_STATUSES


def _row(job, outcome: Outcome) -> dict:
    if outcome.kind == "ok":
        return outcome.value
    if outcome.kind == "lost":
        return C.failed_row(job.case, str(outcome.value), job.metrics, status="worker_lost")
    exc = outcome.value
    return C.failed_row(job.case, f"{type(exc).__name__}: {exc}", job.metrics)


def _remove_stale(path: Path) -> None:
    """Remove the unfinished or outdated file of a case about to run again (and what a
    killed worker left: ``<id>.h5.partial``, ``<id>.<status>.h5``)."""
    from bogiesim.simulation.results import STATUSES

    beside = [path.with_name(f"{path.stem}.{s}{path.suffix}") for s in STATUSES]
    for p in [path, path.with_name(path.name + ".partial"), *beside]:
        if p.is_file():
            p.unlink()


def write_summary(path: Path, spec: Spec, rows: dict[str, dict], metrics: list[str]) -> None:
    """``summary.csv``: one row per case with a result, in the spec's order."""
    header = ["case", *spec.keys, "status", "message", *metrics]
    lines = []
    for case in spec.cases:
        row = rows.get(case.id)
        if row is None:
            continue
        values = {**{k: case.values.get(k, "") for k in spec.keys}, **row}
        lines.append([_cell(values.get(h, "")) for h in header])
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(lines)
    os.replace(tmp, path)


def _cell(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.10g}"
    return str(v)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
