"""``python -m bogiesim plot FILE [--out DIR]``: the standard figures of a result file."""

from __future__ import annotations

import argparse
from pathlib import Path

from bogiesim.cli import CommandError
from bogiesim.outputs import check_output_folder


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", type=Path, help="result file (.h5) written by 'run'")
    parser.add_argument(
        "--out", type=Path, default=None, help="output folder (default: out/plots/<file stem>)"
    )


def run(args: argparse.Namespace) -> int:
    from bogiesim.plots.results import standard_figures
    from bogiesim.simulation.results import load_results

    if not args.file.is_file():
        raise CommandError(f"result file {args.file} not found")
    out = args.out if args.out is not None else Path("out") / "plots" / args.file.stem
    check_output_folder(out, "--out" if args.out is not None else "output folder (default)")
    res = load_results(args.file)
    written = standard_figures(res, out)
    print(f"{args.file}: status {res.status}, {len(res.time)} samples")
    for p in written:
        print(f"wrote {p}")
    return 0
