"""``python -m bogiesim analytic``: the paper's analytical figures 4a, 5, 6a, 7 and the threshold.

Writes ``fig4a``, ``fig5``, ``fig6a``, ``fig7`` as PNG and CSV (one header line,
column names with their units, comma-separated, no comment lines) into
``--out`` and prints the smallest angle of attack at which the PKS flange turns
against the rolling direction (M_z > M_x). Every input of the paper is a flag
with the paper's value as default. ``--sim DIR`` overlays multibody results
(``fig4b.csv``, ``fig6b.csv`` of the flange-climb study) as points.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from bogiesim.analysis import analytic as an
from bogiesim.cli import CommandError, finite_float
from bogiesim.outputs import check_output_folder
from bogiesim.textfiles import read_text

#: points of each figure's grid (the CSV row counts follow from them)
N_YG = 49  # fig4a: Y_G from --yg-range, 5 kN apart by default
N_PSI_FIG5, N_KW_FIG5 = 101, 101  # fig5: psi x K_W
N_PSI_FIG6 = 2001  # fig6a: fine enough to resolve the fast fall of M_x2 near psi = 0
N_PSI_FIG7, N_KW_FIG7 = 201, 51  # fig7: psi x K_W
N_KW_THRESHOLD = 201  # threshold curve on fig7 (plus the rolling limit itself, its cusp)
K_LINES = (1.0, 1.01, 1.02, 1.021, 1.03, 1.04)  # fig7 M_x curves

#: columns of the multibody files that --sim reads: abscissa, plotted values (one at
#: least), optional extras; other columns are ignored
SIM_FILES = {
    "fig4b.csv": ("Y_G_kN", ("kS_TKS_sim", "kS_PKS_sim"), ()),
    "fig6b.csv": ("psi_rad", ("Mx1_sim_Nm", "Mx2_sim_Nm", "Mz_sim_Nm"), ("K_W_sim",)),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    p = an.PAPER
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("out/analytic"),
        help="output folder (default: out/analytic)",
    )
    parser.add_argument(
        "--sim",
        type=Path,
        default=None,
        metavar="DIR",
        help="overlay multibody results: a folder holding fig4b.csv and/or "
        "fig6b.csv of the flange-climb study",
    )
    g = parser.add_argument_group("paper inputs (defaults: Sections 3-4 of the paper)")
    for flag, default, metavar, text in (
        ("--Q-kN", p.Q / 1e3, "KN", "vertical wheel load Q [kN]"),
        ("--YG-kN", p.Y_G / 1e3, "KN", "guiding force Y_G of Figs. 6-7 [kN]"),
        ("--psi-rad", p.psi, "RAD", "angle of attack psi of Fig. 4 [rad]"),
        ("--KW", p.K_W, "RATIO", "tread/flange speed ratio K_W = omega_W/omega_F, Figs. 4, 6 [-]"),
        ("--mu", p.mu, "MU", "flange-rail friction coefficient (the paper's mu_r) [-]"),
        ("--rW-m", p.r_W, "M", "tread rolling radius r_W [m]"),
        ("--hF-m", p.h_F, "M", "depth of the flange contact below the tread circle h_F [m]"),
        (
            "--beta-deg",
            math.degrees(p.beta),
            "DEG",
            "flange angle beta [deg]; not printed in the paper, 70 = S1002 maximum",
        ),
    ):
        g.add_argument(
            flag,
            type=finite_float,
            default=default,
            metavar=metavar,
            help=f"{text} (default: %(default).4g)",
        )
    r = parser.add_argument_group("figure ranges")
    r.add_argument(
        "--yg-range-kN",
        type=finite_float,
        nargs=2,
        default=(10.0, 250.0),
        metavar=("MIN", "MAX"),
        help="Y_G axis of Fig. 4 [kN] (default: 10 250)",
    )
    r.add_argument(
        "--psi-max-rad",
        type=finite_float,
        default=0.05,
        metavar="RAD",
        help="largest angle of attack of Figs. 5-7 [rad] (default: %(default)g)",
    )
    r.add_argument(
        "--kw-range",
        type=finite_float,
        nargs=2,
        default=(1.0, 1.05),
        metavar=("MIN", "MAX"),
        help="K_W axis of Figs. 5, 7 [-] (default: 1 1.05)",
    )


def run(args: argparse.Namespace) -> int:
    p = an.PaperInputs(
        Q=args.Q_kN * 1e3,
        Y_G=args.YG_kN * 1e3,
        psi=args.psi_rad,
        K_W=args.KW,
        mu=args.mu,
        r_W=args.rW_m,
        h_F=args.hF_m,
        beta=math.radians(args.beta_deg),
    )
    yg_lo, yg_hi = args.yg_range_kN
    kw_lo, kw_hi = args.kw_range
    if not 0 < yg_lo < yg_hi:
        raise CommandError(f"--yg-range-kN needs 0 < MIN < MAX, got {yg_lo} {yg_hi}")
    if not 0 < kw_lo < kw_hi:
        raise CommandError(f"--kw-range needs 0 < MIN < MAX, got {kw_lo} {kw_hi}")
    if not 0 < args.psi_max_rad < math.pi / 2 - p.beta:
        raise CommandError(
            f"--psi-max-rad must lie in (0, pi/2 - beta) = (0, {math.pi / 2 - p.beta:.4f}) rad, "
            f"got {args.psi_max_rad}"
        )
    out = check_output_folder(args.out, "--out")
    sim4, sim6 = _read_sim(args.sim) if args.sim is not None else (None, None)
    out.mkdir(parents=True, exist_ok=True)

    psi_th = float(an.threshold_attack_angle(p.Q, p.Y_G, p.mu, p.beta, p.r_W, p.h_F, p.K_W))
    grids = {"yg": (yg_lo, yg_hi), "kw": (kw_lo, kw_hi), "psi_max": args.psi_max_rad}
    _fig4a(p, out, grids, sim4)
    _fig5(p, out, grids)
    _fig6a(p, out, grids, psi_th, sim6)
    _fig7(p, out, grids, psi_th)

    print(
        f"PKS threshold angle of attack (M_z > M_x): psi > {psi_th:.6f} rad "
        f"({math.degrees(psi_th):.4f} deg) for {_describe(p)}, Y_G = {p.Y_G / 1e3:g} kN, "
        f"K_W = {p.K_W:g}; the paper reports psi > 0.0017 rad"
    )
    print(
        f"PKS flange rolls without longitudinal slip at K_W = {an.rolling_limit(p.r_W, p.h_F):.6f}"
    )
    for name in ("fig4a", "fig5", "fig6a", "fig7"):
        print(f"wrote {out / name}.png, {out / name}.csv")
    return 0


def _describe(p: an.PaperInputs, load: bool = True) -> str:
    """The inputs for figure subtitles (Fig. 5 does not depend on the load)."""
    text = (
        f"mu = {p.mu:g}, beta = {math.degrees(p.beta):g} deg, r_W = {p.r_W:g} m, h_F = {p.h_F:g} m"
    )
    return f"Q = {p.Q / 1e3:g} kN, {text}" if load else text


def _fig4a(p: an.PaperInputs, out: Path, grids: dict, sim: dict | None) -> None:
    """k_S against Y_G for both designs (Eq. 16)."""
    from bogiesim.plots import analytic as plots

    Y_G = np.linspace(*grids["yg"], N_YG) * 1e3
    kS = {d: _stability(p, d, Y_G) for d in an.DESIGNS}
    _write_csv(out / "fig4a.csv", ("Y_G_kN", "kS_TKS", "kS_PKS"), Y_G / 1e3, kS["TKS"], kS["PKS"])
    plots.plot_fig4(
        Y_G,
        kS["TKS"],
        kS["PKS"],
        out / "fig4a.png",
        sim=sim,
        subtitle=f"{_describe(p)}, psi = {p.psi:g} rad, K_W = {p.K_W:g}",
    )


def _fig5(p: an.PaperInputs, out: Path, grids: dict) -> None:
    """dK_N = K_N*/K_N over (psi, K_W) (Eqs. 21-22)."""
    from bogiesim.plots import analytic as plots

    psi = np.linspace(0.0, grids["psi_max"], N_PSI_FIG5)
    K_W = np.linspace(*grids["kw"], N_KW_FIG5)
    dK = an.nadal_ratio(psi[:, None], p.beta, p.mu, p.r_W, p.h_F, K_W[None, :])
    P, K = np.meshgrid(psi, K_W, indexing="ij")
    _write_csv(out / "fig5.csv", ("psi_rad", "K_W", "dK_N"), P.ravel(), K.ravel(), dK.ravel())
    plots.plot_fig5(
        psi,
        K_W,
        dK,
        out / "fig5.png",
        K_roll=float(an.rolling_limit(p.r_W, p.h_F)),
        subtitle=_describe(p, load=False),
    )


def _fig6a(p: an.PaperInputs, out: Path, grids: dict, psi_th: float, sim: dict | None) -> None:
    """M_x1 (TKS), M_x2 (PKS) and M_z against psi (Eqs. 24-25)."""
    from bogiesim.plots import analytic as plots

    psi = np.linspace(0.0, grids["psi_max"], N_PSI_FIG6)
    Mx1, Mz = an.flange_moments("TKS", p.Q, p.Y_G, p.mu, psi, p.beta, p.r_W, p.h_F)
    Mx2, _ = an.flange_moments("PKS", p.Q, p.Y_G, p.mu, psi, p.beta, p.r_W, p.h_F, p.K_W)
    _write_csv(out / "fig6a.csv", ("psi_rad", "Mx1_Nm", "Mx2_Nm", "Mz_Nm"), psi, Mx1, Mx2, Mz)
    plots.plot_fig6(
        psi,
        Mx1,
        Mx2,
        Mz,
        psi_th,
        out / "fig6a.png",
        sim=sim,
        subtitle=f"{_describe(p)}, Y_G = {p.Y_G / 1e3:g} kN, K_W = {p.K_W:g}",
    )


def _fig7(p: an.PaperInputs, out: Path, grids: dict, psi_th: float) -> None:
    """M_z and the PKS M_x over (psi, K_W), with the root-found threshold curve."""
    from bogiesim.plots import analytic as plots

    psi = np.linspace(0.0, grids["psi_max"], N_PSI_FIG7)
    kw_lo, kw_hi = grids["kw"]
    K_W = np.linspace(kw_lo, kw_hi, N_KW_FIG7)
    Mx, Mz = an.flange_moments(
        "PKS", p.Q, p.Y_G, p.mu, psi[:, None], p.beta, p.r_W, p.h_F, K_W[None, :]
    )
    Mz = np.broadcast_to(Mz, Mx.shape)
    P, K = np.meshgrid(psi, K_W, indexing="ij")
    _write_csv(
        out / "fig7.csv",
        ("psi_rad", "K_W", "Mz_Nm", "Mx_Nm"),
        P.ravel(),
        K.ravel(),
        Mz.ravel(),
        Mx.ravel(),
    )
    K_roll = float(an.rolling_limit(p.r_W, p.h_F))
    kw_th = np.linspace(kw_lo, kw_hi, N_KW_THRESHOLD)
    if kw_lo < K_roll < kw_hi:  # the cusp of the threshold curve
        kw_th = np.union1d(kw_th, [K_roll])
    psi_curve = an.threshold_attack_angle(p.Q, p.Y_G, p.mu, p.beta, p.r_W, p.h_F, kw_th)
    plots.plot_fig7(
        psi,
        K_W,
        Mz[:, 0],
        Mx,
        kw_th,
        psi_curve,
        out / "fig7.png",
        K_lines=tuple(k for k in K_LINES if kw_lo <= k <= kw_hi),
        mark=(p.K_W, psi_th),
        subtitle=f"{_describe(p)}, Y_G = {p.Y_G / 1e3:g} kN",
    )


def _stability(p: an.PaperInputs, design: str, Y_G: np.ndarray) -> np.ndarray:
    delta, chi = an.slip_angles(design, p.psi, p.beta, p.r_W, p.h_F, p.K_W)
    return an.stability_coefficient(p.Q, Y_G, p.mu, p.beta, delta, chi)


def _write_csv(path: Path, header: tuple[str, ...], *columns: np.ndarray) -> None:
    data = np.column_stack([np.asarray(c, dtype=float).ravel() for c in columns])
    # %.10g: ten significant digits, far more than the model's accuracy, and round-trips cleanly
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def _read_sim(folder: Path) -> tuple[dict | None, dict | None]:
    """Read the multibody results of the flange-climb study found in ``folder``."""
    if not folder.is_dir():
        raise CommandError(f"--sim {folder}: no such folder")
    found = {name: folder / name for name in SIM_FILES if (folder / name).is_file()}
    if not found:
        raise CommandError(f"--sim {folder}: holds neither {' nor '.join(SIM_FILES)}")
    tables = {name: _read_columns(path, *SIM_FILES[name]) for name, path in found.items()}
    return tables.get("fig4b.csv"), tables.get("fig6b.csv")


def _read_columns(
    path: Path, abscissa: str, values: tuple[str, ...], optional: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """Columns of a CSV with one header line (``#`` lines skipped); needs the abscissa and
    at least one value column; errors name the file, the line and the column."""
    lines = read_text(path).splitlines()  # one line per CSV row: these files quote nothing
    rows = [
        (i, r) for i, r in enumerate(csv.reader(lines), start=1) if r and not r[0].startswith("#")
    ]
    if not rows:
        raise CommandError(f"{path}: empty, expected a header with {abscissa}")
    header = [h.strip() for h in rows[0][1]]
    wanted = [c for c in (abscissa, *values, *optional) if c in header]
    if abscissa not in header or not set(values) & set(header):
        raise CommandError(
            f"{path}: needs column {abscissa} and one of {', '.join(values)}; "
            f"has {', '.join(header)}"
        )
    table: dict[str, list[float]] = {c: [] for c in wanted}
    for line, row in rows[1:]:
        for c in wanted:
            try:
                v = float(row[header.index(c)])
            except (ValueError, IndexError):
                raise CommandError(f"{path}, line {line}: column {c} is not a number") from None
            if not math.isfinite(v):
                raise CommandError(f"{path}, line {line}: column {c} is {v}")
            table[c].append(v)
    return {c: np.asarray(v) for c, v in table.items()}
