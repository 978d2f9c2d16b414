"""``python -m bogiesim compare A.h5 B.h5 ... [--out DIR]``: overlay several runs."""

from __future__ import annotations

import argparse
from pathlib import Path

from bogiesim.cli import CommandError
from bogiesim.outputs import check_output_folder


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", type=Path, nargs="+", help="result files (.h5)")
    parser.add_argument(
        "--label", action="append", default=None,
        help="legend label of each file, in order (repeat; default: the file names)",
    )  # fmt: skip
    parser.add_argument("--out", type=Path, default=Path("out") / "compare", help="output folder")


def run(args: argparse.Namespace) -> int:
    from bogiesim.plots.results import compare_figures
    from bogiesim.simulation.results import load_results

    if len(args.files) < 2:
        raise CommandError("compare needs at least two result files")
    missing = [str(f) for f in args.files if not f.is_file()]
    if missing:
        raise CommandError(f"result file(s) not found: {', '.join(missing)}")
    labels = args.label or [f.stem for f in args.files]
    if len(labels) != len(args.files):
        raise CommandError(f"{len(labels)} labels for {len(args.files)} files")
    check_output_folder(args.out, "--out")
    runs = [load_results(f) for f in args.files]
    for f, r in zip(args.files, runs, strict=True):
        print(f"{f}: status {r.status}, {len(r.time)} samples")
    for p in compare_figures(runs, labels, args.out):
        print(f"wrote {p}")
    return 0
