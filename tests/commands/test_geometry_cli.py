"""``python -m bogiesim geometry``: files, columns, and the Δr-table mode."""

import csv

import numpy as np
import pytest

from bogiesim.cli import main
from bogiesim.commands.geometry import GEOMETRY_COLUMNS


def _read(path):
    with path.open() as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_geometry_command_writes_csv_and_png(tmp_path, capsys):
    out = tmp_path / "g"
    assert main(["geometry", "--out", str(out), "--dy-mm", "0.25"]) == 0
    header, data = _read(out / "geometry.csv")
    assert header == GEOMETRY_COLUMNS
    assert data.shape == (81, len(GEOMETRY_COLUMNS)) and np.all(np.isfinite(data))
    y = data[:, 0]
    assert y[0] == -10.0 and y[-1] == 10.0
    dr = data[:, header.index("delta_r_mm")]
    np.testing.assert_allclose(dr, -dr[::-1], atol=1e-5)  # symmetric track
    assert data[:, header.index("right_n_points")].max() >= 2  # two-point contact is reported
    cheader, cdata = _read(out / "conicity.csv")
    assert cheader == ["amplitude_mm", "conicity"] and np.all(cdata[:, 1] >= 0)
    for name in ("contact_points", "delta_r", "contact_angle", "conicity", "curvature"):
        png = out / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    text = capsys.readouterr().out
    assert "equivalent conicity at 3 mm amplitude:" in text


def test_geometry_csv_and_printed_conicity_are_the_api(tmp_path, capsys):
    """The written columns and the printed conicity against the API at the same settings
    (bogiesim.contact.geometry.geometry_functions on S1002/UIC60 with the default assembly,
    bogiesim.contact.conicity.equivalent_conicity): the command adds units, sides and
    rounding only. Tolerances: the CSV's printed decimals (y, s, u to 1e-4 mm, Δr to 1e-6 mm,
    radius to 1e-5 mm, angles to 1e-6 rad), the conicity to its 4 printed decimals."""
    from bogiesim.contact.assembly import build_contact_geometry
    from bogiesim.contact.conicity import equivalent_conicity
    from bogiesim.contact.geometry import geometry_functions

    out = tmp_path / "g"
    assert main(["geometry", "--out", str(out), "--dy-mm", "0.25"]) == 0
    header, data = _read(out / "geometry.csv")
    col = {name: data[:, header.index(name)] for name in header}
    fn = geometry_functions(build_contact_geometry(), col["y_mm"] * 1e-3, 0.0 * col["y_mm"])
    np.testing.assert_allclose(col["delta_r_mm"], fn["delta_r"] * 1e3, atol=1e-6)
    np.testing.assert_allclose(col["roll_rad"], fn["roll"], rtol=1e-6, atol=1e-12)
    for side in ("left", "right"):
        np.testing.assert_allclose(col[f"{side}_contact_angle_rad"], fn[f"{side}_gamma"], atol=1e-6)
        np.testing.assert_allclose(
            col[f"{side}_wheel_y_mm"], fn[f"{side}_wheel_s"] * 1e3, atol=1e-4
        )
        np.testing.assert_allclose(col[f"{side}_rail_y_mm"], fn[f"{side}_rail_u"] * 1e3, atol=1e-4)
        np.testing.assert_allclose(
            col[f"{side}_rolling_radius_mm"], fn[f"{side}_rolling_radius"] * 1e3, atol=1e-5
        )
        np.testing.assert_array_equal(col[f"{side}_n_points"], fn[f"{side}_n_points"])
    # the right wheel is at +y: pushing the wheelset right raises its rolling radius
    assert col["right_rolling_radius_mm"][-1] > col["left_rolling_radius_mm"][-1]
    printed = float(capsys.readouterr().out.split("amplitude:")[1].split()[0])
    expected = equivalent_conicity(fn["y"], fn["delta_r"], [3e-3])[0]
    assert printed == pytest.approx(expected, abs=5e-5)
    _, cdata = _read(out / "conicity.csv")
    at3 = cdata[np.isclose(cdata[:, 0], 3.0), 1]
    assert at3.size == 1 and at3[0] == pytest.approx(expected, abs=1e-6)  # 6 decimals in the CSV


def test_delta_r_mode_matches_api(tmp_path, capsys):
    f = tmp_path / "dr.csv"
    y = np.linspace(-8, 8, 161)
    f.write_text("y_mm,delta_r_mm\n" + "\n".join(f"{a:.3f},{2 * 0.2 * a:.6f}" for a in y))
    out = tmp_path / "c"
    assert main(["geometry", "--delta-r", str(f), "--out", str(out)]) == 0
    _, data = _read(out / "conicity.csv")
    # the CSV prints the conicity to 6 decimals: 1e-5 of 0.2
    np.testing.assert_allclose(data[:, 1], 0.2, rtol=1e-5)
    assert "0.2000" in capsys.readouterr().out


def test_bad_delta_r_file(tmp_path, capsys):
    f = tmp_path / "dr.csv"
    f.write_text("y,dr\n1,2\n")
    assert main(["geometry", "--delta-r", str(f), "--out", str(tmp_path)]) == 2
    assert "y_mm,delta_r_mm" in capsys.readouterr().err


@pytest.mark.parametrize("incl", ["1:20", "0"])
def test_other_inclinations_run(tmp_path, incl):
    assert main(["geometry", "--inclination", incl, "--y-max-mm", "3", "--dy-mm", "0.5",
                 "--out", str(tmp_path)]) == 0  # fmt: skip


def test_bad_inclination(tmp_path, capsys):
    assert main(["geometry", "--inclination", "1/40", "--out", str(tmp_path)]) == 2
    assert "inclination" in capsys.readouterr().err


def test_rail_profile_as_wheel_is_refused(tmp_path, capsys):
    """Was exit 0 with conicity `nan`: the file says `# kind: rail`."""
    out = tmp_path / "g"
    assert main(["geometry", "--wheel", "UIC60", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "UIC60.txt: is a rail profile (# kind: rail), but --wheel needs a wheel profile" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


@pytest.mark.parametrize("incl", ["1:30", "1:10", "0.025", "1/40"])
def test_inclination_follows_the_scenario_rule(tmp_path, incl, capsys):
    """One rule for `--inclination` and `profiles.rail_inclination` (1:40, 1:20 or 0): 1:30
    used to be accepted here and refused in a scenario."""
    from bogiesim.scenario import ScenarioError, scenario_from_text

    with pytest.raises(ScenarioError, match="rail inclination"):
        scenario_from_text(f"profiles: {{rail_inclination: '{incl}'}}\n")
    assert main(["geometry", "--inclination", incl, "--out", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: --inclination: rail inclination '{incl}' is not one of")
    assert not (tmp_path / "g").exists()


def test_delta_r_error_names_the_line(tmp_path, capsys):
    f = tmp_path / "dr.csv"
    y = np.linspace(-10, 10, 201)
    rows = [f"{a:.2f},{0.4 * a:.6f}" for a in y]
    rows[120] = "2.00,nan"
    f.write_text("y_mm,delta_r_mm\n" + "\n".join(rows) + "\n")
    assert main(["geometry", "--delta-r", str(f), "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {f}:122: non-finite value") and ">= 3" not in err
    assert not (tmp_path / "c").exists()


def test_outward_delta_r_prints_why_there_is_no_conicity(tmp_path, capsys):
    """Δr = -0.4 y: Klingel's y'' + Δr/(2 e r0) = 0 has no oscillation (the wheelset is
    pushed outward), so the conicity is undefined; it used to be printed as `nan`."""
    f = tmp_path / "dr.csv"
    y = np.linspace(-8, 8, 161)
    f.write_text("y_mm,delta_r_mm\n" + "\n".join(f"{a:.3f},{-0.4 * a:.6f}" for a in y))
    assert main(["geometry", "--delta-r", str(f), "--out", str(tmp_path / "c")]) == 0
    text = capsys.readouterr().out
    assert (
        "equivalent conicity at 3 mm amplitude: undefined: Δr pushes the wheelset outward" in text
    )
    assert "nan" not in text.lower()


def test_non_finite_flag_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["geometry", "--gauge-mm", "nan", "--out", str(tmp_path / "g")])
    assert info.value.code == 2 and "--gauge-mm" in capsys.readouterr().err
