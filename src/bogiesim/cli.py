"""Command line: a thin layer of subcommands over the public API.

Each subcommand lives in ``bogiesim.commands.<name>`` and provides
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only
when their command runs, so ``--help`` stays fast and a heavy dependency of
one command (numba compilation, matplotlib) does not slow the others.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import math
import sys

from bogiesim import __version__

#: command name -> (module under bogiesim.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("run", "simulate a scenario (YAML) and write an HDF5 result file"),
    "plot": ("plot", "draw the standard figures of a result file"),
    "compare": ("compare", "overlay several result files"),
    "geometry": ("geometry", "rigid contact geometry: delta-r, contact angles, conicity"),
    "contact": ("contact", "the contact of one wheel at given poses: patches, forces, pressure"),
    "creep": ("creep", "creep-force saturation curves and contact-patch maps"),
    "analytic": ("analytic", "the paper's analytical flange-climbing model and its figures"),
    "study": ("study", "the paper's multibody experiments (fig4b, fig6b, climb, curving)"),
    "stability": (
        "stability",
        "running stability: eigenvalues, linear and nonlinear critical speeds",
    ),
    "sweep": ("sweep", "parameter sweeps of a scenario on all cores or a Dask cluster"),
}


class CommandError(Exception):
    """A user-facing error: printed without a traceback, exit status 2."""


def finite_float(text: str) -> float:
    """argparse type of a number flag: a finite float (``nan`` and ``inf`` are refused, so
    that no result is computed from them)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: a finite number is needed")
    return value


def _os_error_text(exc: OSError) -> str:
    """One line for an operating-system error: the path and what went wrong."""
    where = f"{exc.filename}: " if exc.filename is not None else ""
    return f"{where}{exc.strerror or exc}"


def _available(name: str) -> bool:
    return importlib.util.find_spec(f"bogiesim.commands.{name}") is not None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m bogiesim",
        description="bogiesim: railway bogie dynamics with its own wheel-rail contact.",
    )
    parser.add_argument("--version", action="version", version=f"bogiesim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        if not _available(module):
            continue
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        importlib.import_module(f"bogiesim.commands.{module}").add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    module = importlib.import_module(f"bogiesim.commands.{args._module}")
    try:
        return int(module.run(args) or 0)
    except CommandError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (FileNotFoundError, ValueError) as exc:
        # Input errors from the API carry the file / key / line in their message.
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a path that cannot be written or read (disk full, permissions)
        print(f"error: {_os_error_text(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM in 'run', outside the run itself
        print(f"stopped: {str(exc) or 'interrupted by the user'}", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
