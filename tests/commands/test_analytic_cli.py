"""``python -m bogiesim analytic``: files written, their content, flags and errors."""

from __future__ import annotations

import contextlib
import io
import re

import numpy as np
import pytest

from bogiesim.analysis import analytic as an
from bogiesim.cli import main
from bogiesim.commands import analytic as cmd

P = an.PAPER
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EXPECTED = {  # name: (header, rows)
    "fig4a": ("Y_G_kN,kS_TKS,kS_PKS", cmd.N_YG),
    "fig5": ("psi_rad,K_W,dK_N", cmd.N_PSI_FIG5 * cmd.N_KW_FIG5),
    "fig6a": ("psi_rad,Mx1_Nm,Mx2_Nm,Mz_Nm", cmd.N_PSI_FIG6),
    "fig7": ("psi_rad,K_W,Mz_Nm,Mx_Nm", cmd.N_PSI_FIG7 * cmd.N_KW_FIG7),
}


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue(), err.getvalue()


def _read(path) -> tuple[str, np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0], np.loadtxt(lines[1:], delimiter=",", ndmin=2)


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("analytic")
    status, stdout, _ = _run(["analytic", "--out", str(out)])
    assert status == 0
    return out, stdout


@pytest.mark.parametrize("name", EXPECTED)
def test_writes_well_formed_csv_and_png(default_run, name):
    out, _ = default_run
    header, rows = EXPECTED[name]
    first, data = _read(out / f"{name}.csv")
    assert first == header
    assert data.shape == (rows, header.count(",") + 1)
    assert np.all(np.isfinite(data))
    png = (out / f"{name}.png").read_bytes()
    assert png.startswith(PNG_SIGNATURE) and len(png) > 20_000  # a drawn figure, not a blank


def test_prints_the_api_threshold(default_run):
    _, stdout = default_run
    printed = float(re.search(r"psi > ([0-9.]+) rad", stdout).group(1))
    expected = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, P.K_W)
    assert printed == pytest.approx(expected, abs=5e-7)  # printed with 6 decimals


def test_csv_content_is_the_model_with_paper_inputs(default_run):
    out, _ = default_run
    _, fig6 = _read(out / "fig6a.csv")
    psi, mx1, mx2, mz = fig6.T
    # %.10g in the file: 1e-9 relative (psi itself is rounded, so Mz is compared at that psi)
    np.testing.assert_allclose(mz, an.moment_vertical(P.Q, psi, P.beta, P.r_W, P.h_F), rtol=1e-9)
    assert mx1[0] == mx2[0] and mz[0] == 0.0 and psi[-1] == pytest.approx(0.05)
    _, fig4 = _read(out / "fig4a.csv")
    assert fig4[0, 0] == 10.0 and fig4[-1, 0] == 250.0
    assert fig4[:, 1].min() < 1 < fig4[:, 1].max()  # the range crosses the climbing limit
    _, fig5 = _read(out / "fig5.csv")
    assert set(np.round(fig5[:, 1], 6)) >= {1.0, 1.021, 1.05}
    np.testing.assert_allclose(fig5[fig5[:, 0] == 0, 2], 1.0, rtol=1e-9)  # no slip angle at psi 0


def test_every_csv_column_is_the_api_at_its_abscissa(default_run):
    """Each value column of the four CSVs against bogiesim.analysis.analytic evaluated at the
    file's own abscissas (Y_G, psi, K_W) with the paper's inputs; the printed rolling limit
    too. rtol 1e-9: the files print ten significant digits (%.10g), abscissas included."""
    out, stdout = default_run
    _, f4 = _read(out / "fig4a.csv")
    for col, design in ((1, "TKS"), (2, "PKS")):
        delta, chi = an.slip_angles(design, P.psi, P.beta, P.r_W, P.h_F, P.K_W)
        want = an.stability_coefficient(P.Q, f4[:, 0] * 1e3, P.mu, P.beta, delta, chi)
        np.testing.assert_allclose(f4[:, col], want, rtol=1e-9)
    _, f5 = _read(out / "fig5.csv")
    want = an.nadal_ratio(f5[:, 0], P.beta, P.mu, P.r_W, P.h_F, f5[:, 1])
    np.testing.assert_allclose(f5[:, 2], want, rtol=1e-9)
    _, f6 = _read(out / "fig6a.csv")
    mx1, mz = an.flange_moments("TKS", P.Q, P.Y_G, P.mu, f6[:, 0], P.beta, P.r_W, P.h_F)
    mx2, _ = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, f6[:, 0], P.beta, P.r_W, P.h_F, P.K_W)
    np.testing.assert_allclose(f6[:, 1:], np.column_stack([mx1, mx2, mz]), rtol=1e-9, atol=1e-6)
    _, f7 = _read(out / "fig7.csv")
    mx, mz = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, f7[:, 0], P.beta, P.r_W, P.h_F, f7[:, 1])
    mz = np.broadcast_to(mz, mx.shape)
    np.testing.assert_allclose(f7[:, 2:], np.column_stack([mz, mx]), rtol=1e-9, atol=1e-6)
    printed = float(re.search(r"without longitudinal slip at K_W = ([0-9.]+)", stdout).group(1))
    assert printed == pytest.approx(float(an.rolling_limit(P.r_W, P.h_F)), abs=5e-7)  # 6 digits


def test_flags_reach_the_model_and_sim_points_are_drawn(tmp_path):
    sim = tmp_path / "sim"
    sim.mkdir()
    (sim / "fig4b.csv").write_text(
        "# synthetic multibody points\nY_G_kN, kS_TKS_sim, kS_PKS_sim, extra\n"
        "50, 5.7, 5.6, 0\n100, 2.6, 2.5, 0\n200, 1.05, 0.98, 0\n"
    )
    (sim / "fig6b.csv").write_text(
        "psi_rad, Mx1_sim_Nm, Mx2_sim_Nm, Mz_sim_Nm, K_W_sim\n"
        "0.002, 10500, 900, 330, 1.0209\n0.01, 6000, 200, 1700, 1.0210\n"
    )
    out = tmp_path / "out"
    args = ["analytic", "--out", str(out), "--KW", "1.0", "--mu", "0.3", "--beta-deg", "65"]
    status, stdout, _ = _run([*args, "--sim", str(sim)])
    assert status == 0
    # K_W = 1: the PKS flange turns with its tread, so M_x2 = M_x1 (Eq. 12 becomes Eq. 11)
    _, fig6 = _read(out / "fig6a.csv")
    np.testing.assert_array_equal(fig6[:, 1], fig6[:, 2])
    beta = np.radians(65.0)
    mz = an.moment_vertical(P.Q, fig6[:, 0], beta, P.r_W, P.h_F)
    np.testing.assert_allclose(fig6[:, 3], mz, rtol=1e-9)  # %.10g
    assert "beta = 65 deg" in stdout and "mu = 0.3" in stdout
    # the overlaid figures differ from the same run without --sim (points were drawn)
    plain = tmp_path / "plain"
    assert _run([*args, "--out", str(plain)])[0] == 0
    for name in ("fig4a", "fig6a"):
        assert (out / f"{name}.png").read_bytes() != (plain / f"{name}.png").read_bytes()
    assert (out / "fig5.png").read_bytes() == (plain / "fig5.png").read_bytes()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--Q-kN", "-5"], r"\bQ\b"),
        (["--beta-deg", "90"], r"\bbeta\b"),
        (["--KW", "0"], r"\bK_W\b"),
        (["--psi-max-rad", "0.5"], "--psi-max-rad"),
        (["--yg-range-kN", "100", "10"], "--yg-range-kN"),
        (["--sim", "/nonexistent/folder"], "no such folder"),
    ],
)
def test_bad_arguments_give_a_clear_error(tmp_path, argv, message):
    status, _, err = _run(["analytic", "--out", str(tmp_path), *argv])
    assert status == 2
    assert re.search(message, err)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_flag_is_refused_by_the_parser(tmp_path, value, capsys):
    """A NaN input would print NaN results: argparse refuses it (exit 2) naming the flag."""
    with pytest.raises(SystemExit) as info:
        main(["analytic", "--out", str(tmp_path / "o"), f"--mu={value}"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--mu" in err and "a finite number is needed" in err
    assert not (tmp_path / "o").exists()


def test_sim_folder_errors(tmp_path):
    status, _, err = _run(["analytic", "--out", str(tmp_path / "o"), "--sim", str(tmp_path)])
    assert status == 2 and "fig4b.csv" in err
    (tmp_path / "fig6b.csv").write_text("psi_rad,K_W_sim\n0.01,1.02\n")
    status, _, err = _run(["analytic", "--out", str(tmp_path / "o"), "--sim", str(tmp_path)])
    assert status == 2 and "Mx1_sim_Nm" in err
    (tmp_path / "fig6b.csv").write_text("psi_rad,Mz_sim_Nm\n0.01,abc\n")
    status, _, err = _run(["analytic", "--out", str(tmp_path / "o"), "--sim", str(tmp_path)])
    assert status == 2 and "line 2" in err
