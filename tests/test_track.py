"""Track geometry: clothoid continuity, linear cant run-out, lengths, irregularities, kernel."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bogiesim.scenario import CurveSection, TangentSection, TransitionSection, load_scenario
from bogiesim.track import RAIL_CENTRE_DISTANCE, Track, TrackTable, _track_kernel, read_irregularity

REPO = Path(__file__).resolve().parents[1]

R, H = 250.0, 0.110  # curve radius [m] and cant [m] of scenarios/curve_R250.yaml
SECTIONS = (
    TangentSection(length=20.0),
    TransitionSection(length=50.0),
    CurveSection(length=80.0, radius=R, direction="right", cant=H),
    TransitionSection(length=40.0),
    TangentSection(length=10.0),
)


@pytest.fixture()
def track() -> Track:
    return Track.from_sections(SECTIONS)


def test_length_and_section_starts(track):
    assert track.length == 200.0
    np.testing.assert_array_equal(track.section_starts, [0.0, 20.0, 70.0, 150.0, 190.0])


def test_clothoid_curvature_is_linear_and_continuous(track):
    s = np.linspace(20.0, 70.0, 101)
    # exact linear run-out from 0 to 1/R over the 50 m transition
    np.testing.assert_allclose(track.curvature(s), (s - 20.0) / 50.0 / R, rtol=0, atol=1e-15)
    np.testing.assert_allclose(track.curvature_derivative(s[1:-1]), 1 / (R * 50.0), rtol=1e-12)
    # continuity at every section boundary: across +-eps the values may differ only by the
    # steepest slope times 2 eps (cant 0.110/40 m/m, curvature 1/(250*40) 1/m^2) plus rounding
    eps = 1e-9
    for s0 in track.section_starts[1:]:
        for f, slope in ((track.curvature, 1 / (R * 40.0)), (track.cant, H / 40.0)):
            assert abs(f(s0 + eps) - f(s0 - eps)) <= 2 * eps * slope * (1 + 1e-6) + 1e-16


def test_exit_transition_runs_back_to_straight(track):
    s = np.linspace(150.0, 190.0, 41)
    # a linear clothoid tabulated exactly: round-off
    np.testing.assert_allclose(track.curvature(s), (190.0 - s) / 40.0 / R, atol=1e-15)
    np.testing.assert_allclose(track.cant(s), H * (190.0 - s) / 40.0, atol=1e-15)
    assert track.curvature(195.0) == 0.0 and track.cant(195.0) == 0.0


def test_linear_cant_run_out_and_cant_angle(track):
    s = np.linspace(20.0, 70.0, 51)
    # a linear run-out tabulated exactly: round-off
    np.testing.assert_allclose(track.cant(s), H * (s - 20.0) / 50.0, rtol=0, atol=1e-15)
    # steady curve: phi = arcsin(h / e), positive for a right curve (left rail higher)
    phi = track.cant_angle(100.0)
    assert phi == pytest.approx(np.arcsin(H / RAIL_CENTRE_DISTANCE), rel=1e-15)
    assert phi > 0
    # the derivative is the chain rule of the linear run-out
    s_mid = 45.0
    expected = (H / 50.0) / np.sqrt(RAIL_CENTRE_DISTANCE**2 - track.cant(s_mid) ** 2)
    assert track.cant_angle_derivative(s_mid) == pytest.approx(expected, rel=1e-12)
    # and it matches a central difference of cant_angle (1e-3 m step: error O(step^2) ~ 1e-12)
    fd = (track.cant_angle(s_mid + 1e-3) - track.cant_angle(s_mid - 1e-3)) / 2e-3
    assert track.cant_angle_derivative(s_mid) == pytest.approx(fd, rel=1e-7)


def test_left_curve_is_the_mirror_image():
    right = Track.from_sections(SECTIONS)
    left = Track.from_sections(
        [
            CurveSection(length=s.length, radius=s.radius, direction="left", cant=s.cant)
            if isinstance(s, CurveSection)
            else s
            for s in SECTIONS
        ]
    )
    s = np.linspace(-10, 210, 500)
    np.testing.assert_array_equal(left.curvature(s), -right.curvature(s))
    np.testing.assert_array_equal(left.cant_angle(s), -right.cant_angle(s))


def test_ends_are_held(track):
    assert track.curvature(-5.0) == 0.0 and track.curvature_derivative(-5.0) == 0.0
    only_curve = Track.from_sections([CurveSection(length=10.0, radius=R, cant=H)])
    assert only_curve.curvature(50.0) == pytest.approx(1 / R)
    assert only_curve.cant_angle_derivative(50.0) == 0.0


def test_uncompensated_acceleration_balances_at_equilibrium_speed():
    # at the equilibrium speed v^2 = g R tan(phi) the cant supplies all centripetal acceleration
    tr = Track.from_sections([CurveSection(length=10.0, radius=R, cant=H)])
    phi = tr.cant_angle(5.0)
    v_eq = np.sqrt(9.80665 * R * np.tan(phi))
    assert abs(tr.uncompensated_acceleration(5.0, v_eq)) < 1e-12
    # at 70 km/h the textbook small-angle form v^2/R - g h/e = 0.793 m/s^2 (the figure in
    # scenarios/curve_R250.yaml); the exact in-plane value differs by v^2/R (1 - cos phi),
    # about v^2/R phi^2/2 = 0.004 m/s^2
    v = 70 / 3.6
    textbook = v**2 / R - 9.80665 * H / RAIL_CENTRE_DISTANCE
    assert textbook == pytest.approx(0.793, abs=5e-4)
    exact = tr.uncompensated_acceleration(5.0, v)
    # the small-angle difference v²/R φ²/2 is the leading term; the next is O(φ⁴): 1 %
    assert textbook - exact == pytest.approx(v**2 / R * phi**2 / 2, rel=0.01)


def test_irregularity_file_and_interpolation(tmp_path):
    f = tmp_path / "lat.csv"
    f.write_text("# measured alignment\ndistance_m,lateral_mm\n10,0\n20,2.0\n30,-1.0\n40,0\n")
    s, v = read_irregularity(f)
    np.testing.assert_array_equal(s, [10, 20, 30, 40])
    np.testing.assert_allclose(v, [0, 2e-3, -1e-3, 0], rtol=1e-15)
    tr = Track.from_sections(SECTIONS, lateral=(s, v), irregularity_scale=0.5)
    assert tr.lateral_irregularity(15.0) == pytest.approx(0.5 * 1e-3, rel=1e-12)
    assert tr.lateral_irregularity(25.0) == pytest.approx(0.5 * 0.5e-3, rel=1e-12)
    assert tr.lateral_irregularity(5.0) == 0.0 and tr.lateral_irregularity(45.0) == 0.0
    assert tr.vertical_irregularity(25.0) == 0.0  # no file


def test_irregularity_whitespace_and_metres(tmp_path):
    f = tmp_path / "vert.txt"
    f.write_text("distance_m vertical_m\n0 0.0\n5 0.001\n")
    np.testing.assert_allclose(read_irregularity(f)[1], [0.0, 0.001])


@pytest.mark.parametrize(
    ("text", "line", "what"),
    [
        ("distance lateral\n0 1\n1 2\n", 1, "header"),
        ("distance_m,lateral_mm\n0,1\n0,2\n", 3, "does not increase"),
        ("distance_m,lateral_mm\n0,1\n1,abc\n", 3, "non-numeric"),
        ("distance_m,lateral_mm\n0,1\n1,nan\n", 3, "non-finite"),
        ("distance_m,lateral_mm\n0,1,3\n", 2, "2 columns"),
    ],
)
def test_bad_irregularity_files(tmp_path, text, line, what):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(ValueError, match=rf"bad\.csv:{line}: .*{what}"):
        read_irregularity(f)


def test_from_scenario_reads_irregularity_files(tmp_path):
    (tmp_path / "lat.csv").write_text("distance_m,lateral_mm\n0,0\n50,4\n100,0\n")
    sc_file = tmp_path / "s.yaml"
    sc_file.write_text(
        "track: [{type: tangent, length_m: 100}]\nirregularities: {lateral: lat.csv, scale: 2}\n"
    )
    tr = Track.from_scenario(load_scenario(sc_file))
    # a factor on a linear interpolation: round-off
    assert tr.lateral_irregularity(25.0) == pytest.approx(2 * 2e-3, rel=1e-12)


def test_shipped_curve_scenario_track():
    tr = Track.from_scenario(load_scenario(REPO / "scenarios" / "curve_R250.yaml"))
    assert tr.length == 110.0
    np.testing.assert_array_equal(tr.section_starts, [0.0, 10.0, 60.0])
    assert tr.curvature(100.0) == pytest.approx(1 / 250.0)
    assert tr.cant(100.0) == pytest.approx(0.110)


# --------------------------------------------------------------------------- numba table
def test_table_kernel_matches_python(track):
    table = track.table(ds=0.05, margin=5.0)
    assert isinstance(table, TrackTable)
    rng = np.random.default_rng(1)
    for s in rng.uniform(-10.0, 210.0, 300):
        k, dk, phi, dphi, lat, dlat, vert, dvert = _track_kernel.track_at(table, s)
        # linear interpolation of piecewise-linear curvature and cant is exact away from the
        # section ends; within one grid step of an end the error is at most the change over
        # one step ds, |dkappa/ds| ds = 0.05 / (250 * 40) = 5e-6 1/m.
        assert k == pytest.approx(float(track.curvature(s)), abs=5.1e-6)
        assert phi == pytest.approx(float(track.cant_angle(s)), abs=0.05 * 0.110 / 40 / 1.49)
        assert lat == 0.0 and vert == 0.0 and dlat == 0.0 and dvert == 0.0
    # inside the clothoid (away from its ends) the interpolation and the slope are exact
    for s in (25.0, 41.23, 66.6):
        k, dk, phi, dphi, *_ = _track_kernel.track_at(table, s)
        assert k == pytest.approx(float(track.curvature(s)), rel=1e-12)
        assert dk == pytest.approx(float(track.curvature_derivative(s)), rel=1e-9)
        # dphi: the secant slope of phi = arcsin(h/e) over one step differs from the tangent
        # by at most phi'' ds / 2, phi'' = h'^2 h / (e^2 - h^2)^1.5 (h linear in s)
        h, dh, e = float(track.cant(s)), 0.110 / 50.0, RAIL_CENTRE_DISTANCE
        bound = dh**2 * h / (e * e - h * h) ** 1.5 * table.ds / 2
        assert abs(dphi - float(track.cant_angle_derivative(s))) <= 1.01 * bound + 1e-15


def test_table_kernel_holds_the_ends(track):
    table = track.table(ds=0.1, margin=2.0)
    before = _track_kernel.track_at(table, -100.0)
    after = _track_kernel.track_at(table, 1e4)
    assert before == (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert after[1] == 0.0 and after[3] == 0.0 and after[0] == 0.0


def test_table_kernel_irregularity(tmp_path):
    s = np.array([0.0, 10.0, 20.0])
    v = np.array([0.0, 1e-3, 0.0])
    tr = Track.from_sections([TangentSection(length=30.0)], lateral=(s, v), vertical=(s, -v))
    table = tr.table(ds=0.01, margin=1.0)
    out = _track_kernel.track_at(table, 5.0)
    # linear interpolation of a linear segment: round-off
    assert out[4] == pytest.approx(0.5e-3, rel=1e-9)
    assert out[5] == pytest.approx(1e-4, rel=1e-9)  # slope 1 mm / 10 m
    assert out[6] == pytest.approx(-0.5e-3, rel=1e-9)


def test_table_argument_checks(track):
    with pytest.raises(ValueError, match="ds"):
        track.table(ds=0.0)
    with pytest.raises(ValueError, match="margin"):
        track.table(margin=-1.0)
