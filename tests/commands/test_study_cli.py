"""``python -m bogiesim study``: every target writes its CSV and PNG (quick sweeps)."""

from __future__ import annotations

import csv

import pytest

from bogiesim.analysis import analytic
from bogiesim.cli import main
from bogiesim.commands.study import read_csv

HEADERS = {
    "fig4b.csv": ["Y_G_kN", "kS_TKS_sim", "kS_PKS_sim", "kS_TKS_analytic", "kS_PKS_analytic"],
    "fig6b.csv": ["psi_rad", "Mx1_sim_Nm", "Mx2_sim_Nm", "Mz_sim_Nm", "K_W_sim"],
    "climb.csv": ["design", "mu", "psi_rad", "YQ_climb", "nadal", "modified_nadal"],
    "curving.csv": [
        "wheelset", "flange", "speed_kmh", "max_YQ", "min_nadal_margin", "max_aoa_rad",
        "tread_friction_power_W", "flange_friction_power_W", "running_resistance_N",
        "Tgamma_N",
    ],
}  # fmt: skip


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    assert main(["study", "all", "--quick", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("name", list(HEADERS))
def test_csv_and_png_written(study_dir, name):
    with (study_dir / name).open(newline="") as f:
        header = next(csv.reader(f))
    # the columns first, in its order (extra columns may follow)
    assert header[: len(HEADERS[name])] == HEADERS[name]
    png = (study_dir / name).with_suffix(".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_quick_numbers_are_physical(study_dir):
    f4 = read_csv(study_dir / "fig4b.csv")
    assert f4["Y_G_kN"].size >= 2  # 80 and 120 kN touch with the flange (40 kN may not)
    # k_S falls with the guiding force (Eq. 16 ~ 1/Y_G), TKS and PKS within 1 %
    assert all(f4["kS_TKS_sim"][:-1] > f4["kS_TKS_sim"][1:])
    assert f4["kS_PKS_sim"] == pytest.approx(f4["kS_TKS_sim"], rel=0.01)
    cu = read_csv(study_dir / "curving.csv")
    assert set(cu["status"]) == {"completed"} and cu["max_YQ"].size == 4


def test_fig4b_and_fig6b_rows_are_the_rig_api(study_dir):
    """Each row of fig4b.csv and fig6b.csv against the flange-contact rig run through the API
    at that row's inputs (bogiesim.experiments.flange_contact.run_case, the paper's Q, psi,
    Y_G, mu): the study adds the sweep and the file only. The CSV prints 10 significant
    digits: rtol 1e-9."""
    from bogiesim.experiments import flange_contact as fc

    p = analytic.PAPER
    f4 = read_csv(study_dir / "fig4b.csv")
    for k, yg in enumerate(f4["Y_G_kN"]):
        for d in fc.DESIGNS:
            r = fc.run_case(fc.CaseSpec(d, p.Q, yg * 1e3, p.psi, p.mu, None))
            assert f4[f"kS_{d}_sim"][k] == pytest.approx(r.k_S, rel=1e-9)
            assert f4[f"kS_{d}_analytic"][k] == pytest.approx(r.k_S_analytic, rel=1e-9)
    f6 = read_csv(study_dir / "fig6b.csv")
    for k, psi in enumerate(f6["psi_rad"]):
        tks = fc.run_case(fc.CaseSpec("TKS", p.Q, p.Y_G, psi, p.mu, None))
        pks = fc.run_case(fc.CaseSpec("PKS", p.Q, p.Y_G, psi, p.mu, None))
        assert f6["Mx1_sim_Nm"][k] == pytest.approx(tks.M_x, rel=1e-9)
        assert f6["Mx2_sim_Nm"][k] == pytest.approx(pks.M_x, rel=1e-9)
        assert f6["Mz_sim_Nm"][k] == pytest.approx(pks.M_z, rel=1e-9)
        assert f6["K_W_sim"][k] == pytest.approx(pks.K_W, rel=1e-9)


def test_analytic_overlays_the_study(study_dir, tmp_path):
    # the analytic command reads fig4b.csv / fig6b.csv as its multibody points
    assert main(["analytic", "--sim", str(study_dir), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig4a.png").is_file() and (tmp_path / "fig6a.png").is_file()


def test_bad_workers_is_a_user_error(tmp_path, capsys):
    assert main(["study", "fig4b", "--workers", "0", "--out", str(tmp_path)]) != 0
    assert "--workers" in capsys.readouterr().err
