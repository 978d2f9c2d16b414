"""``python -m bogiesim contact``: the contact of one wheel at given poses (CONTACT's
wheel-rail module used stand-alone): patches, forces, creepages, pressure figure.

``patches.csv`` gives the tangential quantities as CONTACT prints them (its FX, FS, MN and
cksi, ceta, cphi: the rail's slip relative to the wheel and the force on the rail, in the
axes t1, -t2, -n): long_force = -F_x and creep_long = -xi of bogiesim's convention (the
wheel's slip relative to the rail, the force on the wheel, axes t1, t2, n), the lateral and
spin quantities unchanged (docs/contact_mechanics.md). ``wheel.csv``: the wheel's total force
on the rail in track axes, signs of the result files (Y + toward the field side, Q + down).
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from bogiesim.cli import CommandError
from bogiesim.commands.geometry import track_assembly
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.parameters import NORMAL_MODELS, contact_parameters
from bogiesim.contact.strips import DEFAULT_DS0, DEFAULT_WFINE
from bogiesim.contact.wheel import position_for_load, rigid_position, wheel_contact_at
from bogiesim.scenario import RAIL_INCLINATIONS

PATCH_COLUMNS = [
    "y_mm", "yaw_mrad", "side", "patch", "region", "normal_force_N", "long_force_N",
    "lat_force_N", "spin_moment_Nm", "p_max_Pa", "area_mm2", "contact_angle_rad", "wheel_s_mm",
    "rail_u_mm", "creep_long", "creep_lat", "creep_spin_1_m", "approach_mm",
]  # fmt: skip
WHEEL_COLUMNS = ["y_mm", "yaw_mrad", "side", "Y_N", "Q_N", "n_patches"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--y-mm", required=True,
                   help="wheelset lateral displacement [mm]: value or START:STOP:STEP")  # fmt: skip
    p.add_argument("--yaw-mrad", type=float, default=0.0, help="wheelset yaw [mrad] (0)")
    p.add_argument("--roll-mrad", type=float, default=None,
                   help="wheelset roll [mrad] (default: the rigid-contact roll)")  # fmt: skip
    p.add_argument("--fz-N", type=float, required=True, dest="fz",
                   help="vertical force on the wheel [N] (the approach follows)")  # fmt: skip
    p.add_argument("--side", choices=("left", "right"), default="right", help="wheel (right)")
    p.add_argument("--normal", choices=tuple(NORMAL_MODELS), default="kik_piotrowski",
                   help="normal-contact model (kik_piotrowski)")  # fmt: skip
    p.add_argument("--mu", type=float, default=0.3, help="friction coefficient (0.3)")
    p.add_argument("--speed-m-s", type=float, default=20.0, dest="speed",
                   help="rolling speed [m/s] (20)")  # fmt: skip
    p.add_argument("--spin-rad-s", type=float, default=None, dest="spin",
                   help="wheel spin rate [rad/s], + rolling forward (default: pure rolling "
                        "at r0, V/r0)")  # fmt: skip
    p.add_argument("--wheel", default="S1002", help="wheel profile: shipped name or file (S1002)")
    p.add_argument("--rail", default="UIC60", help="rail profile: shipped name or file (UIC60)")
    p.add_argument("--gauge-mm", type=float, default=1435.0, help="track gauge [mm] (1435)")
    p.add_argument("--gauge-depth-mm", type=float, default=14.0,
                   help="gauge-measuring depth below the rail top [mm] (14)")  # fmt: skip
    p.add_argument("--inclination", default="1:40",
                   help=f"rail inclination: {', '.join(RAIL_INCLINATIONS)} (as the scenario key "
                        "profiles.rail_inclination)")  # fmt: skip
    p.add_argument("--back-to-back-mm", type=float, default=1360.0,
                   help="wheel back-to-back distance [mm] (1360)")  # fmt: skip
    p.add_argument("--r0-mm", type=float, default=460.0, help="nominal rolling radius [mm] (460)")
    p.add_argument("--out", type=Path, default=Path("out/contact"), help="output folder")


def parse_range(text: str) -> np.ndarray:
    """``"5"`` or ``"0:10:0.5"`` (mm, STOP included when it falls on a step) -> values [mm]."""
    parts = text.split(":")
    try:
        nums = [float(x) for x in parts]
    except ValueError:
        raise CommandError(f"--y-mm {text!r}: expected a number or START:STOP:STEP") from None
    if len(nums) == 1:
        values = np.array(nums)
    elif len(nums) == 3:
        start, stop, step = nums
        if not (step > 0.0 and stop >= start):
            raise CommandError(f"--y-mm {text!r}: need STEP > 0 and STOP >= START")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > 10000:
            raise CommandError(f"--y-mm {text!r}: {n} poses, at most 10000")
        values = start + step * np.arange(n)
    else:
        raise CommandError(f"--y-mm {text!r}: expected a number or START:STOP:STEP")
    if not np.all(np.isfinite(values)) or np.abs(values).max() > 20.0:
        raise CommandError(f"--y-mm {text!r}: every value must be finite, within +-20 mm")
    return values


def command_parameters(mu: float, normal: str) -> np.ndarray:
    """The contact parameters of the command: the strip models on their fine grid
    (``bogiesim.contact.strips.DEFAULT_DS0`` / ``DEFAULT_WFINE``, 20 FASTSIM elements along a
    strip; the dynamics use a coarser one, ``bogiesim.contact.parameters.DYNAMICS_DS0``)."""
    return contact_parameters(mu_tread=mu, mu_flange=mu, normal=normal, strip_cell=DEFAULT_DS0,
                              strip_fine=DEFAULT_WFINE, strip_nx=20)  # fmt: skip


def _check_args(args: argparse.Namespace) -> None:
    if not (args.fz > 0.0 and math.isfinite(args.fz) and args.fz < 1e6):
        raise CommandError(f"--fz-N must be in (0, 1e6) N, got {args.fz:g}")
    if not (abs(args.yaw_mrad) < 100.0):
        raise CommandError(f"--yaw-mrad must be within +-100 mrad, got {args.yaw_mrad:g}")
    if args.roll_mrad is not None and not abs(args.roll_mrad) < 100.0:
        raise CommandError(f"--roll-mrad must be within +-100 mrad, got {args.roll_mrad:g}")
    if not (0.0 < args.mu < 2.0):
        raise CommandError(f"--mu must be in (0, 2), got {args.mu:g}")
    if not (args.speed > 0.0 and math.isfinite(args.speed)):
        raise CommandError(f"--speed-m-s must be positive, got {args.speed:g}")
    if args.spin is not None and not math.isfinite(args.spin):
        raise CommandError(f"--spin-rad-s must be finite, got {args.spin!r}")


def run(args: argparse.Namespace) -> int:
    from bogiesim.plots.contact import plot_patches

    _check_args(args)
    ys = parse_range(args.y_mm)
    assembly = track_assembly(args)
    geom = build_contact_geometry(args.wheel, args.rail, assembly)
    cpar = command_parameters(args.mu, args.normal)
    spin = args.speed / assembly.r0 if args.spin is None else args.spin
    yaw = args.yaw_mrad * 1e-3
    results = []
    for y_mm in ys:
        y = y_mm * 1e-3
        roll = rigid_position(geom, y, yaw)[1] if args.roll_mrad is None else args.roll_mrad * 1e-3
        kw = {"cpar": cpar, "spin": spin, "speed": args.speed}
        z = position_for_load(geom, args.side, y, roll, yaw, args.fz, **kw)
        results.append((y_mm, wheel_contact_at(geom, args.side, y, z, roll, yaw, **kw)))
    args.out.mkdir(parents=True, exist_ok=True)
    _write_patches(args.out / "patches.csv", results, args)
    _write_wheels(args.out / "wheel.csv", results, args)
    written = ["patches.csv", "wheel.csv"]
    if len(results) == 1:
        y_mm, c = results[0]
        title = (f"{args.normal}, {args.side} wheel, y = {y_mm:g} mm, yaw {args.yaw_mrad:g} "
                 f"mrad, FZ = {args.fz:g} N, mu = {args.mu:g}")  # fmt: skip
        plot_patches(c, cpar, args.out / "patches.png", title=title)
        written.append("patches.png")
    for y_mm, c in results:
        print(f"y = {y_mm:g} mm: {len(c.pieces)} patch(es), Y = {c.Y:.0f} N, Q = {c.Q:.0f} N")
    note = "" if len(results) == 1 else " (the figure is drawn for a single pose only)"
    print(f"wrote {', '.join(written)} in {args.out}{note}")
    return 0


def _write_patches(path: Path, results, args) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(PATCH_COLUMNS)
        for y_mm, c in results:
            for k, p in enumerate(c.pieces, start=1):
                w.writerow([
                    f"{y_mm:.4f}", f"{args.yaw_mrad:.4f}", args.side, k, p.region,
                    f"{p.normal_force:.3f}", f"{-p.long_force:.3f}", f"{p.lat_force:.3f}",
                    f"{p.spin_moment:.5f}", f"{p.p_max:.6e}", f"{p.area * 1e6:.4f}",
                    f"{p.contact_angle:.6f}", f"{p.wheel_s * 1e3:.4f}", f"{p.rail_u * 1e3:.4f}",
                    f"{-p.creep_long:.6e}", f"{p.creep_lat:.6e}", f"{p.creep_spin:.6e}",
                    f"{p.approach * 1e3:.6f}",
                ])  # fmt: skip


def _write_wheels(path: Path, results, args) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(WHEEL_COLUMNS)
        for y_mm, c in results:
            w.writerow([f"{y_mm:.4f}", f"{args.yaw_mrad:.4f}", args.side, f"{c.Y:.3f}",
                        f"{c.Q:.3f}", len(c.pieces)])  # fmt: skip
