"""``python -m bogiesim creep``: creep-force saturation curves and a contact-patch map."""

from __future__ import annotations

import argparse
from pathlib import Path

from bogiesim.cli import CommandError, finite_float
from bogiesim.outputs import check_output_folder

MODEL_NAMES = ("fastsim", "linear", "polach")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--model",
        action="append",
        choices=MODEL_NAMES,
        help="creep model to draw (repeat to overlay several; default: all three)",
    )
    parser.add_argument("--out", type=Path, default=Path("out/creep"), help="output folder")
    parser.add_argument("--mu", type=finite_float, default=0.3, help="friction coefficient [-]")
    parser.add_argument("--normal-force", type=finite_float, default=10e3, help="normal force [N]")
    parser.add_argument(
        "--bound", choices=("parabolic", "elliptic"), default="parabolic",
        help="FASTSIM traction bound",
    )  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from bogiesim.plots import creep as creep_plots

    if not args.mu > 0:
        raise CommandError(f"--mu must be positive, got {args.mu}")
    if not args.normal_force > 0:
        raise CommandError(f"--normal-force must be positive, got {args.normal_force}")
    models = tuple(dict.fromkeys(args.model or MODEL_NAMES))
    check_output_folder(args.out, "--out")
    args.out.mkdir(parents=True, exist_ok=True)
    written = [
        creep_plots.plot_saturation(
            args.out / "creep_saturation.png", models, normal_force=args.normal_force, mu=args.mu
        ),
        creep_plots.plot_patch_map(
            args.out / "contact_patch.png",
            normal_force=args.normal_force,
            mu=args.mu,
            bound=args.bound,
        ),  # fmt: skip
    ]
    for path in written:
        print(path)
    return 0
