"""``python -m bogiesim geometry``: rigid contact geometry functions and equivalent conicity."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from bogiesim.cli import CommandError, finite_float
from bogiesim.contact.assembly import TrackAssembly, build_contact_geometry
from bogiesim.contact.conicity import equivalent_conicity, read_delta_r_table
from bogiesim.contact.geometry import contact_jumps, geometry_functions
from bogiesim.outputs import check_output_folder
from bogiesim.profiles import load_profile
from bogiesim.scenario import RAIL_INCLINATIONS, rail_inclination_slope

GEOMETRY_COLUMNS = ["y_mm", "delta_r_mm", "roll_rad"] + [
    f"{side}_{q}"
    for side in ("left", "right")
    for q in ("contact_angle_rad", "wheel_y_mm", "rail_y_mm", "rolling_radius_mm", "n_points")
]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wheel", default="S1002", help="wheel profile: shipped name or file (S1002)")
    p.add_argument("--rail", default="UIC60", help="rail profile: shipped name or file (UIC60)")
    p.add_argument("--gauge-mm", type=finite_float, default=1435.0, help="track gauge [mm] (1435)")
    p.add_argument("--gauge-depth-mm", type=finite_float, default=14.0,
                   help="gauge-measuring depth below the rail top [mm] (14)")  # fmt: skip
    p.add_argument("--inclination", default="1:40",
                   help=f"rail inclination: {', '.join(RAIL_INCLINATIONS)} (as the scenario key "
                        "profiles.rail_inclination)")  # fmt: skip
    p.add_argument("--back-to-back-mm", type=finite_float, default=1360.0,
                   help="wheel back-to-back distance [mm] (1360)")  # fmt: skip
    p.add_argument(
        "--r0-mm", type=finite_float, default=460.0, help="nominal rolling radius [mm] (460)"
    )
    p.add_argument("--y-max-mm", type=finite_float, default=10.0,
                   help="largest wheelset lateral displacement [mm] (10)")  # fmt: skip
    p.add_argument("--dy-mm", type=finite_float, default=0.05, help="step of the sweep [mm] (0.05)")
    p.add_argument("--yaw-mrad-per-mm", type=finite_float, default=0.0,
                   help="wheelset yaw per mm of lateral shift [mrad/mm] (0; the Manchester "
                        "benchmark A-2.2 uses 2.4)")  # fmt: skip
    p.add_argument("--two-point-gap-mm", type=finite_float, default=0.05,
                   help="a second gap minimum within this of touching counts as two-point "
                        "contact [mm] (0.05)")  # fmt: skip
    p.add_argument("--delta-r", type=Path, metavar="FILE",
                   help="compute the conicity from a Δr table (columns y_mm, delta_r_mm) "
                        "instead of profiles")  # fmt: skip
    p.add_argument("--out", type=Path, default=Path("out/geometry"), help="output folder")


def _amplitudes(y_max: float) -> np.ndarray:
    return np.round(np.arange(0.5e-3, y_max + 1e-9, 0.1e-3), 7)


def _conicity_table(y: np.ndarray, dr: np.ndarray, y_max: float) -> tuple[np.ndarray, np.ndarray]:
    amp, con = [], []
    for a in _amplitudes(y_max):
        try:
            con.append(float(equivalent_conicity(y, dr, [a])[0]))
        except ValueError:
            continue  # the oscillation of this amplitude leaves the tabulated range
        amp.append(a)
    return np.array(amp), np.array(con)


def _write_conicity(path: Path, amp: np.ndarray, con: np.ndarray) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["amplitude_mm", "conicity"])
        for a, c in zip(amp, con, strict=True):
            w.writerow([f"{a * 1e3:.3f}", f"{c:.6f}"])


def conicity_text(amp: np.ndarray, con: np.ndarray, at: float = 3e-3) -> str:
    """The printed line of the equivalent conicity at amplitude ``at`` [m], or why there is
    none (:func:`equivalent_conicity` gives NaN where Δr pushes the wheelset outward)."""
    head = f"equivalent conicity at {at * 1e3:g} mm amplitude:"
    k = np.nonzero(np.isclose(amp, at))[0]
    if not k.size:
        return f"{head} not available (the Δr range is too small for this amplitude)"
    if np.isnan(con[k[0]]):
        return (
            f"{head} undefined: Δr pushes the wheelset outward over this amplitude (no "
            "kinematic oscillation); check that the wheel and rail profiles are the right way "
            "round"
        )
    return f"{head} {con[k[0]]:.4f}"


def track_assembly(args: argparse.Namespace) -> TrackAssembly:
    """The track assembly of the flags (the inclination by the scenario's rule)."""
    try:
        inclination = rail_inclination_slope(args.inclination)
    except ValueError as exc:
        raise CommandError(f"--inclination: {exc}") from None
    return TrackAssembly(
        gauge=args.gauge_mm * 1e-3,
        gauge_depth=args.gauge_depth_mm * 1e-3,
        inclination=inclination,
        back_to_back=args.back_to_back_mm * 1e-3,
        r0=args.r0_mm * 1e-3,
    )


def run(args: argparse.Namespace) -> int:
    from bogiesim.plots import geometry as gp

    check_output_folder(args.out, "--out")
    if args.delta_r is not None:
        y, dr = read_delta_r_table(args.delta_r)
        amp, con = _conicity_table(y, dr, min(-y[0], y[-1]))
        args.out.mkdir(parents=True, exist_ok=True)
        _write_conicity(args.out / "conicity.csv", amp, con)
        gp.plot_conicity(amp, con, args.out / "conicity.png")
        print(conicity_text(amp, con))
        print(f"wrote {args.out / 'conicity.csv'}, {args.out / 'conicity.png'}")
        return 0

    assembly = track_assembly(args)
    if not (0.0 < args.dy_mm <= 1.0 and 0.5 <= args.y_max_mm <= 20.0):
        raise CommandError("--dy-mm must be in (0, 1] and --y-max-mm in [0.5, 20]")
    wheel = load_profile(args.wheel, "wheel", role="--wheel")
    rail = load_profile(args.rail, "rail", role="--rail")
    geom = build_contact_geometry(wheel, rail, assembly)
    args.out.mkdir(parents=True, exist_ok=True)
    n = int(round(args.y_max_mm / args.dy_mm))
    y = np.linspace(-n, n, 2 * n + 1) * args.dy_mm * 1e-3
    fn = geometry_functions(
        geom, y, y * args.yaw_mrad_per_mm, two_point_gap=args.two_point_gap_mm * 1e-3
    )

    with (args.out / "geometry.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(GEOMETRY_COLUMNS)
        for k in range(y.size):
            row = [
                f"{fn['y'][k] * 1e3:.4f}",
                f"{fn['delta_r'][k] * 1e3:.6f}",
                f"{fn['roll'][k]:.6e}",
            ]
            for side in ("left", "right"):
                row += [
                    f"{fn[f'{side}_gamma'][k]:.6f}",
                    f"{fn[f'{side}_wheel_s'][k] * 1e3:.4f}",
                    f"{fn[f'{side}_rail_u'][k] * 1e3:.4f}",
                    f"{fn[f'{side}_rolling_radius'][k] * 1e3:.5f}",
                    int(fn[f"{side}_n_points"][k]),
                ]
            w.writerow(row)
    amp, con = _conicity_table(fn["y"], fn["delta_r"], y[-1])
    _write_conicity(args.out / "conicity.csv", amp, con)
    pngs = [
        gp.plot_contact_points(geom, fn, args.out / "contact_points.png"),
        gp.plot_delta_r(fn, args.out / "delta_r.png"),
        gp.plot_contact_angle(fn, args.out / "contact_angle.png"),
        gp.plot_conicity(amp, con, args.out / "conicity.png"),
        gp.plot_curvature(geom, args.out / "curvature.png"),
    ]
    print(
        f"{geom.wheel.name} on {geom.rail.name}, gauge {args.gauge_mm:g} mm, inclination "
        f"{args.inclination}, back-to-back {args.back_to_back_mm:g} mm, r0 {args.r0_mm:g} mm"
    )
    print(conicity_text(amp, con))
    for side in ("right", "left"):
        jumps = [j for j in contact_jumps(fn, side) if abs(j) > 1e-3]  # beyond the centred jitter
        if jumps:
            where = ", ".join(f"{j * 1e3:+.2f}" for j in jumps)
            print(f"{side} wheel: two-point contact, the contact jumps at y = {where} mm")
    print(f"wrote {args.out / 'geometry.csv'}, {args.out / 'conicity.csv'} and "
          f"{len(pngs)} figures in {args.out}")  # fmt: skip
    return 0
