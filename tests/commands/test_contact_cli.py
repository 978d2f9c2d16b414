"""``python -m bogiesim contact``: files and columns, values against the API and against
CONTACT (Manchester A-2.2, right wheel, y = 0.5 mm), bad inputs."""

from __future__ import annotations

import csv

import pytest

from bogiesim.cli import main
from bogiesim.commands.contact import PATCH_COLUMNS, WHEEL_COLUMNS, command_parameters
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.wheel import position_for_load, rigid_position, wheel_contact_at


def _read(path):
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    return rows


def test_single_pose_writes_the_files(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["contact", "--y-mm", "0.5", "--yaw-mrad", "1.2", "--fz-N", "10000",
                 "--out", str(out)]) == 0  # fmt: skip
    with (out / "patches.csv").open() as fh:
        assert next(csv.reader(fh)) == PATCH_COLUMNS
    with (out / "wheel.csv").open() as fh:
        assert next(csv.reader(fh)) == WHEEL_COLUMNS
    wheel = _read(out / "wheel.csv")
    assert len(wheel) == 1 and float(wheel[0]["Q_N"]) == pytest.approx(10000.0, rel=1e-9)
    png = out / "patches.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert "1 patch(es)" in capsys.readouterr().out


def test_values_are_the_apis(tmp_path):
    """A range of poses: every number of both files is the API's at the same settings."""
    out = tmp_path / "r"
    args = ["contact", "--y-mm", "4:6.5:1.25", "--yaw-mrad", "5", "--fz-N", "65000", "--mu",
            "0.25", "--speed-m-s", "15", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    assert not (out / "patches.png").exists()  # the figure is for a single pose
    geom = build_contact_geometry("S1002", "UIC60")
    cpar = command_parameters(0.25, "kik_piotrowski")
    wheels = _read(out / "wheel.csv")
    patches = _read(out / "patches.csv")
    assert [float(w["y_mm"]) for w in wheels] == [4.0, 5.25, 6.5]
    yaw, spin = 5e-3, 15.0 / 0.46
    k = 0
    for w in wheels:
        y = float(w["y_mm"]) * 1e-3
        roll = rigid_position(geom, y, yaw)[1]
        z = position_for_load(geom, "right", y, roll, yaw, 65000.0, cpar=cpar, spin=spin,
                              speed=15.0)  # fmt: skip
        c = wheel_contact_at(geom, "right", y, z, roll, yaw, cpar=cpar, spin=spin, speed=15.0)
        # written with 3 decimals of a newton
        assert float(w["Y_N"]) == pytest.approx(c.Y, abs=2e-3)
        assert int(w["n_patches"]) == len(c.pieces)
        for p in c.pieces:
            row = patches[k]
            k += 1
            assert row["region"] == p.region
            assert float(row["normal_force_N"]) == pytest.approx(p.normal_force, abs=2e-3)
            # CONTACT's convention for the longitudinal quantities (commands/contact.py)
            assert float(row["long_force_N"]) == pytest.approx(-p.long_force, abs=2e-3)
            assert float(row["lat_force_N"]) == pytest.approx(p.lat_force, abs=2e-3)
            assert float(row["creep_long"]) == pytest.approx(-p.creep_long, rel=1e-6)
            assert float(row["area_mm2"]) == pytest.approx(p.area * 1e6, abs=1e-4)
    assert k == len(patches)


def test_against_contacts_exact_theory(tmp_path, validation_data):
    """A-2.2 right wheel, y = 0.5 mm, yaw 1.2 mrad, FZ = 10 kN, V = 2 m/s at CONTACT's pitch
    rate, mu = 0.3, G = 82 GPa (CONTACT's mbench_a22_kpec exact case): end to end through
    bogiesim's own kinematics. Measured: normal force +0.1 %, FX 0.039 mu N and FS 0.056 mu N
    from CONTACT's; tolerance 0.08 mu N, that of the A-2.2 creep validation."""
    ref = validation_data
    out = tmp_path / "a22"
    assert main(["contact", "--y-mm", "0.5", "--yaw-mrad", "1.2", "--roll-mrad",
                 str(ref["roll_rad"] * 1e3), "--fz-N", "10000", "--mu", "0.3", "--speed-m-s",
                 "2", "--spin-rad-s", str(4.34741340), "--out", str(out)]) == 0  # fmt: skip
    row = _read(out / "patches.csv")[0]
    mun = 0.3 * ref["FN_N"]
    assert float(row["normal_force_N"]) == pytest.approx(ref["FN_N"], rel=0.01)
    assert abs(float(row["long_force_N"]) - ref["FX_N"]) < 0.08 * mun
    assert abs(float(row["lat_force_N"]) - ref["FS_N"]) < 0.08 * mun
    assert float(row["creep_lat"]) == pytest.approx(ref["ceta"], rel=0.01)
    assert float(row["creep_spin_1_m"]) == pytest.approx(ref["cphi_rad_per_mm"] * 1e3, rel=0.05)


@pytest.fixture
def validation_data():
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "validation/data/mbench_A22_kpec_CONTACT.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    for row in csv.DictReader(lines):
        if row["method"] == "CONTACT_exact" and float(row["y_mm"]) == 0.5:
            return {k: float(v) for k, v in row.items() if k != "method"}
    raise AssertionError("case missing")


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--y-mm", "a:b", "--fz-N", "1e4"], "--y-mm 'a:b'"),
        (["--y-mm", "5:1:1", "--fz-N", "1e4"], "STOP >= START"),
        (["--y-mm", "1", "--fz-N", "-5"], "--fz-N"),
        (["--y-mm", "1", "--fz-N", "1e4", "--mu", "3"], "--mu"),
        (["--y-mm", "30", "--fz-N", "1e4"], "within +-20 mm"),
        (["--y-mm", "1", "--fz-N", "1e4", "--wheel", "nosuch.txt"], "nosuch"),
    ],
)
def test_bad_input_is_one_line_and_status_2(tmp_path, capsys, extra, message):
    assert main(["contact", *extra, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err
