"""Profiles: the shipped S1002/UIC60 files, the reader's checks, the smooth tables."""

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from bogiesim.profiles import ProfileError, load_profile, read_profile_points, smooth_table
from bogiesim.profiles.standard import s1002, uic60

ROOT = Path(__file__).resolve().parents[1]


def test_s1002_file_published_dimensions():
    """EN 13715 S1002: flange height 28 mm, flange thickness 32.5 mm at 10 mm above the datum.

    Measured on the shipped file (not the generator), so a corrupted or
    regenerated file is caught. Tolerance 0.01 mm: the file is sampled every
    0.1 mm and interpolated linearly here.
    """
    pts = read_profile_points(ROOT / "profiles" / "S1002.txt", "wheel")
    s, F = pts[:, 0], pts[:, 1]
    F0 = np.interp(0.0, s, F)
    # the profile file's points are printed to 0.01 mm
    assert F.max() - F0 == pytest.approx(28.0, abs=0.01)
    face = (s > -45) & (s < -30)  # flange face, F decreasing with s
    s10 = np.interp(10.0 + F0, F[face][::-1], s[face][::-1])
    assert 70.0 + s10 == pytest.approx(32.5, abs=0.01)


def test_uic60_file_head_width():
    """EN 13674-1 60E1 / UIC60: head width 72 mm at the R13/flank joint (14.3038 mm deep)."""
    pts = read_profile_points(ROOT / "profiles" / "UIC60.txt", "rail")
    u, h = pts[:, 0], pts[:, 1]
    depth = 14.3037527  # UIC60_definition.md
    left = np.interp(depth, h[u < 0][::-1], u[u < 0][::-1])
    right = np.interp(depth, h[u > 0], u[u > 0])
    assert right - left == pytest.approx(72.0, abs=0.01)


def test_files_match_analytic_definitions():
    """The shipped files are the analytic definitions, to their printed precision (1e-7 mm)."""
    w = read_profile_points(ROOT / "profiles" / "S1002.txt", "wheel")
    r = read_profile_points(ROOT / "profiles" / "UIC60.txt", "rail")
    assert np.max(np.abs(w[:, 1] - s1002(w[:, 0]))) < 1e-6
    assert np.max(np.abs(r[:, 1] - uic60(r[:, 0]))) < 1e-6


def test_s1002_qr_and_flange_angle_from_definition():
    """qR = 10.8 mm (EN 13715 nominal; the definition gives 10.794) and the 70 deg flank."""
    s10 = brentq(lambda s: float(s1002(s)) - 10.0, -40.0, -30.0)
    s26 = brentq(lambda s: float(s1002(s)) - 26.0, -55.0, -39.0)
    # EN 13715 states qR to 0.1 mm; the definition's 10.794 mm is within 0.01 of 10.8
    assert s10 - s26 == pytest.approx(10.8, abs=0.01)
    slope = (s1002(-39.0) - s1002(-39.2)) / 0.2
    assert np.degrees(np.arctan(abs(slope))) == pytest.approx(70.0, abs=0.01)


def test_table_reproduces_profile_and_its_slope():
    """Smoothed S1002 table within 3 um of the definition on the running surface.

    The 0.5 mm cut-off wavelength rounds the curvature jump where the 70 deg
    flank meets the R13 root arc (s = -38.4 mm); elsewhere the error is far
    smaller. 3 um is a tenth of a typical Hertzian approach (20-40 um).
    """
    w = load_profile("S1002", "wheel")
    s = np.linspace(-0.060, 0.0595, 3001)
    F, dF, _ = w.table(s)
    assert np.max(np.abs(F - s1002(s * 1e3) * 1e-3)) < 3e-6
    exact_slope = np.gradient(s1002(s * 1e3), s * 1e3)
    tread = np.abs(s) < 0.025
    assert np.max(np.abs(dF[tread] - exact_slope[tread])) < 1e-3


def _sign_changes(x: np.ndarray) -> int:
    return int(np.sum(np.diff(np.sign(x)) != 0))


def test_tread_curvature_free_of_noise(tmp_path):
    """Curvature on the tread has the sign changes of the exact profile, not more.

    The exact S1002 tread (section B polynomial) changes curvature sign once
    (near s = +13 mm). A measured profile carries noise; with 5 um rms noise
    (a good laser gauge) sampled every 0.1 mm and a 10 mm smoothing wavelength
    the table must still show a single sign change and stay within 1 1/m of
    the exact curvature (which spans -2 to +11 1/m on this range); at 5 mm
    the noise already adds spurious sign changes, which is why the docs ask
    for ~10 mm on measured profiles.
    """
    s = np.linspace(-25.0, 25.0, 2001)
    exact = s1002(s)
    exact_k = np.gradient(np.gradient(exact, s), s) * 1e3  # F'' [1/m] (mm grid)
    assert _sign_changes(exact_k[50:-50]) == 1

    w = load_profile("S1002", "wheel")
    _, _, ddF = w.table(s * 1e-3)
    assert _sign_changes(ddF) == 1

    rng = np.random.default_rng(1)
    S = np.arange(-70.0, 60.0, 0.1)
    noisy = tmp_path / "noisy.txt"
    np.savetxt(noisy, np.column_stack([S, s1002(S) + rng.normal(0, 0.005, S.size)]))
    t = load_profile(noisy, "wheel", smoothing_mm=10.0).table
    _, _, ddFn = t(s * 1e-3)
    assert _sign_changes(ddFn) == 1
    assert np.max(np.abs(ddFn[100:-100] - exact_k[100:-100])) < 1.0


def test_smoothing_directive_in_file(tmp_path):
    S = np.arange(-70.0, 60.0, 0.1)
    f = tmp_path / "w.txt"
    f.write_text(
        "# smoothing_mm: 4\n" + "\n".join(f"{a} {b}" for a, b in zip(S, s1002(S), strict=True))
    )
    a = load_profile(f, "wheel").table
    b = load_profile(f, "wheel", smoothing_mm=4.0).table
    np.testing.assert_array_equal(a.ddf, b.ddf)


def _write(tmp_path, lines, name="p.txt"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def _wheel_lines():
    S = np.arange(-70.0, 60.0, 1.0)
    return [f"{a:.3f} {b:.5f}" for a, b in zip(S, s1002(S), strict=True)]


@pytest.mark.parametrize(
    "mutate, message, line",
    [
        (lambda L: L[:5] + ["12.0 abc"] + L[6:], "'abc' is not a number", 7),
        (lambda L: L[:7] + ["-62.5 nan"] + L[8:], "non-finite", 9),
        (lambda L: L[:9] + ["1.0 2.0 3.0"] + L[10:], "expected two columns", 11),
        (lambda L: L[:30] + [L[28]] + L[31:], "not strictly monotonic", 32),
        (lambda L: L[:20], "only 20 points", None),
    ],
)
def test_bad_file_is_refused_with_file_and_line(tmp_path, mutate, message, line):
    """Each defect is named with the file and (where it has one) the line; line 1 is a comment."""
    p = _write(tmp_path, ["# a test profile"] + mutate(_wheel_lines()))
    with pytest.raises(ProfileError) as exc:
        read_profile_points(p, "wheel")
    text = str(exc.value)
    assert str(p) in text and message in text
    if line is not None:
        assert text.startswith(f"{p}:{line}:")


def test_mirrored_wheel_is_refused(tmp_path):
    S = np.arange(-70.0, 60.0, 1.0)
    p = _write(tmp_path, [f"{-a} {b}" for a, b in zip(S[::-1], s1002(S[::-1]), strict=True)])
    with pytest.raises(ProfileError, match="wrong orientation"):
        read_profile_points(p, "wheel")


def test_inverted_rail_is_refused(tmp_path):
    u = np.arange(-36.0, 36.0, 0.5)
    p = _write(tmp_path, [f"{a} {-b}" for a, b in zip(u, uic60(u), strict=True)])
    with pytest.raises(ProfileError, match="inverted"):
        read_profile_points(p, "rail")


def test_decreasing_lateral_coordinate_is_accepted(tmp_path):
    S = np.arange(-70.0, 60.0, 0.5)[::-1]
    p = _write(tmp_path, [f"{a} {b}" for a, b in zip(S, s1002(S), strict=True)])
    pts = read_profile_points(p, "wheel")
    assert np.all(np.diff(pts[:, 0]) > 0)


def test_worn_profile_from_file_loads_and_runs(tmp_path):
    """A user drops in a measured profile (comma separated, comments) and it loads."""
    S = np.arange(-68.0, 58.0, 0.25)
    F = s1002(S) + 0.3 * np.exp(-(((S - 5.0) / 10.0) ** 2))  # hollow-worn tread
    p = tmp_path / "worn.csv"
    p.write_text(
        "# worn S1002, 250 000 km\n"
        + "\n".join(f"{a:.2f},{b:.4f}" for a, b in zip(S, F, strict=True))
    )
    prof = load_profile(p, "wheel", smoothing_mm=3.0)
    assert prof.table.x0 < -0.06 and prof.table.x_end > 0.05
    assert np.all(np.isfinite(prof.table.ddf))


def test_missing_profile_names_the_shipped_ones():
    with pytest.raises(FileNotFoundError, match="S1002"):
        load_profile("S1003", "wheel")


def test_smooth_table_units():
    """Table in metres: a parabola z = x^2/(2R) in mm has curvature 1/R."""
    x = np.linspace(-20, 20, 401)
    R = 300.0  # mm
    t = smooth_table(np.column_stack([x, x**2 / (2 * R)]))
    _, d1, d2 = t(0.0)
    assert d2 == pytest.approx(1.0 / (R * 1e-3), rel=1e-3)
    # a symmetric parabola: zero slope to round-off of the smoothing spline (1e-9)
    assert d1 == pytest.approx(0.0, abs=1e-9)


def test_flange_face_angle_of_s1002():
    """S1002 flange face: 70.00 deg (section E, S1002_definition.md); 0.2 deg allows the
    smoothing. The flange back (78 deg in the table) is not part of the face."""
    from bogiesim.profiles import flange_face_angle

    w = load_profile("S1002", "wheel").table
    assert np.degrees(flange_face_angle(w, -0.035)) == pytest.approx(70.0, abs=0.2)
    assert np.degrees(np.arctan(np.abs(w.df).max())) > 75.0
    with pytest.raises(ValueError, match="flange face"):
        flange_face_angle(w, -0.069)


@pytest.mark.parametrize(
    "name, kind, declared", [("UIC60", "wheel", "rail"), ("S1002", "rail", "wheel")]
)
def test_declared_kind_is_checked_naming_file_and_role(name, kind, declared):
    """The shipped files carry `# kind: wheel|rail`; UIC60 read as a wheel used to pass the
    reader and fail later without the file ("no flange face ...") or give a NaN conicity."""
    with pytest.raises(ProfileError) as info:
        load_profile(name, kind, role=f"--{kind}")
    text = str(info.value)
    assert f"{name}.txt: is a {declared} profile (# kind: {declared})" in text
    assert f"but --{kind} needs a {kind} profile" in text
    with pytest.raises(ProfileError, match=f"this needs a {kind} profile"):
        read_profile_points(ROOT / "profiles" / f"{name}.txt", kind)


def test_kind_line_must_name_a_kind(tmp_path):
    p = _write(tmp_path, ["# kind: wheels"] + _wheel_lines())
    with pytest.raises(ProfileError, match=rf"{p}:1: '# kind: wheels' is neither wheel nor rail"):
        read_profile_points(p, "wheel")


def test_matching_or_missing_kind_line_is_accepted(tmp_path):
    lines = _wheel_lines()
    a = read_profile_points(_write(tmp_path, ["# kind: wheel"] + lines, "a.txt"), "wheel")
    b = read_profile_points(_write(tmp_path, lines, "b.txt"), "wheel")
    np.testing.assert_array_equal(a, b)


def test_profile_that_is_not_utf8_names_the_file(tmp_path):
    p = tmp_path / "w.txt"
    p.write_bytes("\n".join(["# kind: wheel", *_wheel_lines()]).encode("utf-16"))
    with pytest.raises(ProfileError, match=f"{p}: is UTF-16 text; save it as UTF-8"):
        read_profile_points(p, "wheel")
