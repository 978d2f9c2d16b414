"""``python -m bogiesim sweep SPEC.yaml --out DIR [--workers N] [--scheduler ADDRESS]``.

Runs every case of a sweep spec (:mod:`bogiesim.sweep.spec`: a base scenario, varied keys,
explicit cases, metrics) on the parallel engine and writes ``DIR/summary.csv`` (one row per
case), ``DIR/cases/<id>.h5`` and ``DIR/sweep.yaml``. A rerun into the same folder runs only
what is missing, unfinished or changed. ``sweep --out DIR --plot METRIC --x KEY [--y KEY]``
draws a metric of the summary against one or two varied keys. README.md, "Sweeps".
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from bogiesim.cli import CommandError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", type=Path, nargs="?", help="sweep spec (YAML)")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: one per core; 1: run the "
                        "cases in this process)")  # fmt: skip
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on an existing Dask cluster (tcp://HOST:PORT); its workers "
                        "need bogiesim and must share --out")  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    parser.add_argument("--plot", metavar="METRIC", default=None,
                        help="draw METRIC of DIR/summary.csv against --x (and --y) instead of "
                        "running")  # fmt: skip
    parser.add_argument("--x", metavar="KEY", default=None, help="varied key on the x axis")
    parser.add_argument("--y", metavar="KEY", default=None,
                        help="second varied key: one line per value")  # fmt: skip


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt(f"terminated by signal {signal.Signals(signum).name}")


def run(args: argparse.Namespace) -> int:
    if args.plot is not None:
        return _plot(args)
    if args.spec is None:
        raise CommandError("give the sweep spec (SPEC.yaml), or --plot METRIC --x KEY")
    if args.workers is not None and args.workers < 1:
        raise CommandError(f"--workers must be >= 1, got {args.workers}")
    from bogiesim.outputs import check_output_folder
    from bogiesim.sweep.spec import load_spec

    spec = load_spec(args.spec)  # every case validated before anything runs
    out = check_output_folder(args.out, "--out")
    print(f"sweep: {len(spec.cases)} {spec.kind} cases from {spec.base}")
    _compile_first(spec)
    from bogiesim.sweep.engine import EngineError
    from bogiesim.sweep.runner import SUMMARY, run_sweep

    previous = signal.signal(signal.SIGTERM, _terminate)
    report = None
    try:
        report = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                           progress=not args.quiet)  # fmt: skip
    except EngineError as exc:
        raise CommandError(str(exc)) from None
    except KeyboardInterrupt as exc:
        print(f"\nstopped: {str(exc) or 'interrupted by the user'}; {out / SUMMARY} holds the "
              "cases done; rerun the same command to finish", file=sys.stderr)  # fmt: skip
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(f"{report.skipped} cases kept from an earlier run, {report.ran} run; "
          f"{report.status_text()}")  # fmt: skip
    print(f"wrote {out / SUMMARY}")
    return 0


def _compile_first(spec) -> None:
    """On a cold numba cache, compile here once what the cases run (one notice; Ctrl-C ends
    it at once): each normal-contact model and integrator among them."""
    from bogiesim._numba import compile_notice, exit_on_interrupt
    from bogiesim.sweep.worker import COLD_COMPILE_S, kernel_variants, kernels, warm_up

    variants = kernel_variants(c.scenario for c in spec.cases)
    if compile_notice(kernels(spec.kind, variants), seconds=COLD_COMPILE_S):
        with exit_on_interrupt("stopped: interrupted while compiling; nothing was written"):
            warm_up(spec.kind, variants)


def _plot(args: argparse.Namespace) -> int:
    from bogiesim.plots.sweep import plot_metric
    from bogiesim.sweep.runner import SUMMARY

    if args.x is None:
        raise CommandError("--plot needs --x KEY (a varied key of the summary)")
    summary = args.out / SUMMARY
    if not summary.is_file():
        raise CommandError(f"{summary}: no sweep summary there (run the sweep first)")
    stem = args.plot.replace("/", "_") + f"_vs_{args.x}" + (f"_{args.y}" if args.y else "")
    path = args.out / f"{stem.replace('[', '').replace(']', '')}.png"
    print(f"wrote {plot_metric(summary, args.plot, args.x, args.y, path)}")
    return 0
