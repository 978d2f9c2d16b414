"""Contact search: symmetry, analytic geometries, penetration, two-point contact, yaw lead."""

import math

import numpy as np
import pytest

from bogiesim.contact import fields as fc
from bogiesim.contact._search_kernel import wheel_contact_points
from bogiesim.contact.assembly import TrackAssembly, build_contact_geometry
from bogiesim.contact.conicity import equivalent_conicity
from bogiesim.contact.geometry import (
    contact_points,
    geometry_functions,
    rigid_contact,
)


@pytest.fixture(scope="module")
def geom():
    return build_contact_geometry("S1002", "UIC60")


def _profile_file(path, x, z, kind):
    path.write_text(
        f"# kind: {kind}\n" + "\n".join(f"{a:.6f} {b:.8f}" for a, b in zip(x, z, strict=True))
    )
    return path


@pytest.fixture(scope="module")
def cone_on_knife_edge(tmp_path_factory):
    """A purely conical wheel (tan gamma = 0.05) on upright knife-edge rails (R = 2 mm crown)."""
    d = tmp_path_factory.mktemp("cone")
    s = np.arange(-60.0, 50.0, 0.1)
    wheel = _profile_file(d / "cone.txt", s, -0.05 * s, "wheel")
    u = np.arange(-8.0, 8.0, 0.02)  # 16 mm deep at the ends: below the gauge-measuring depth
    rail = _profile_file(d / "knife.txt", u, u**2 / (2 * 2.0), "rail")
    return build_contact_geometry(wheel, rail, TrackAssembly(inclination=0.0, strip_spacing=0.5e-3))


def test_centred_wheelset_symmetric(geom):
    """Left and right agree to the refinement tolerance.

    On the near-conformal centred tread the gap varies with s only at second
    order with a relative curvature ~1 1/m, so the minimum's position is
    defined to ~0.1 um by a gap resolved to 1e-15 m.
    """
    rc = rigid_contact(geom, 0.0)
    assert rc.roll == pytest.approx(0.0, abs=1e-10)
    for pl, pr in zip(rc.left, rc.right, strict=True):
        assert pl.wheel_s == pytest.approx(pr.wheel_s, abs=1e-7)
        assert pl.track_y == pytest.approx(-pr.track_y, abs=1e-7)
        assert pl.gamma == pytest.approx(pr.gamma, abs=1e-6)  # F'' ~ 3 1/m times 0.1 um


def test_delta_r_antisymmetric(geom):
    """Symmetric track and wheelset: Δr(-y) = -Δr(y), roll(-y) = -roll(y), sides swap."""
    y = np.linspace(0.0, 0.009, 37)
    f = geometry_functions(geom, np.concatenate([y, -y]))
    n = y.size
    # 30 nm: the 10 nm tolerance of the refined position times the root/flange slope (~2.7)
    np.testing.assert_allclose(f["delta_r"][:n], -f["delta_r"][n:], atol=3e-8)
    np.testing.assert_allclose(f["roll"][:n], -f["roll"][n:], atol=1e-10)
    np.testing.assert_allclose(f["right_wheel_s"][:n], f["left_wheel_s"][n:], atol=1e-7)


def test_cone_on_knife_edge_delta_r_and_conicity(cone_on_knife_edge):
    """Conical wheels on knife-edge rails: Δr = 2 y tan(gamma) / (1 - tan(gamma) r0 / Y).

    The textbook Δr = 2 y tan(gamma) neglects the wheelset roll. With the
    roll phi = -Δr / (2Y) that makes both contacts level (Y the lateral
    position of the rail crowns), each wheel's contact moves along the axle by
    r0 phi and Δr = 2 y tan(gamma) - 2 tan(gamma) r0 phi, which gives the
    factor above (1.03 here). The relation is linear, so the equivalent
    conicity equals Δr / 2y at every amplitude. Tolerance 0.2 %: second-order
    terms in the roll (phi^2 ~ 1e-7) and the 0.1 mm offset of the contact on
    the 2 mm crown (which moves Y by 0.1 mm).
    """
    g = cone_on_knife_edge
    k, r0 = 0.05, g.assembly.r0
    Y = g.wr_right[fc.WR_YRAIL]
    factor = 1.0 / (1.0 - k * r0 / Y)
    y = np.linspace(-0.008, 0.008, 33)
    f = geometry_functions(g, y)
    np.testing.assert_allclose(f["delta_r"], 2 * y * k * factor, rtol=2e-3, atol=1e-8)
    np.testing.assert_allclose(f["roll"], -f["delta_r"] / (2 * Y), rtol=2e-3, atol=1e-9)
    con = equivalent_conicity(f["y"], f["delta_r"], [0.002, 0.004, 0.006])
    np.testing.assert_allclose(con, k * factor, rtol=2e-3)
    # the contact normal is the cone's, turned by the roll (right wheel: gamma = atan k - roll)
    np.testing.assert_allclose(np.tan(f["right_gamma"] + f["roll"]), k, rtol=1e-6)


def test_penetration_of_known_offset(geom):
    """Lowering a touching wheelset by dz gives normal penetration dz cos(gamma).

    The gap closes along the track vertical by dz; the normal overlap of two
    locally parallel surfaces is that times the cosine of the angle between
    the contact normal and the vertical. Checked on the tread (gamma ~ 2 deg)
    and on the flange (gamma ~ 60 deg). Tolerance 0.5 %: at dz = 10 um the
    overlap region is ~1 mm wide, and the curvature of the surfaces changes
    the overlap at second order (dz / radius ~ 1e-3).
    """
    for y in (0.002, 0.008):
        rc = rigid_contact(geom, y)
        dz = 1e-5
        pts = contact_points(geom, "right", y, rc.z + dz, rc.roll)
        main = min(pts, key=lambda p: p.gap)
        assert main.penetration == pytest.approx(dz * math.cos(main.gamma), rel=5e-3)


def _flange_jump(geom, lo=0.0055, hi=0.0070):
    """Bisect the lateral shift at which the rigid contact jumps from the root to the flange."""
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        main = rigid_contact(geom, mid).main_point("right")
        lo, hi = (mid, hi) if main.wheel_s > -0.035 else (lo, mid)
    return 0.5 * (lo + hi)


def test_two_point_contact_tread_and_flange(geom):
    """At the flange jump both the tread point A and the flange point B are returned.

    At the jump both gap minima touch in the rigid solution; pressing the
    wheelset 20 um further down (an elastic approach of the usual size) puts
    both in contact, and both must come back, with their own regions.
    """
    y = _flange_jump(geom)
    rc = rigid_contact(geom, y)
    assert len(rc.right) == 2 and max(p.gap for p in rc.right) < 1e-7
    pts = contact_points(geom, "right", y, rc.z + 2e-5, rc.roll)
    assert len(pts) == 2
    tread, flange = pts  # ordered from the field side to the flange
    assert tread.region == "tread" and flange.region == "flange"
    # at yaw 0 the root point climbs to ~39 deg before the contact jumps to the ~69 deg face
    assert tread.gamma < math.radians(45) and flange.gamma > math.radians(60)
    assert flange.rolling_radius - tread.rolling_radius > 0.005
    assert tread.penetration > 0 and flange.penetration > 0


def test_region_split_is_configurable(geom):
    g2 = build_contact_geometry("S1002", "UIC60", TrackAssembly(s_split=-0.050))
    y = 0.008
    rc = rigid_contact(geom, y)
    p1 = contact_points(geom, "right", y, rc.z + 1e-5, rc.roll)
    p2 = contact_points(g2, "right", y, rc.z + 1e-5, rc.roll)
    assert [p.region for p in p1] == ["flange"] and [p.region for p in p2] == ["tread"]


def test_yawed_flange_leads_by_closed_form(tmp_path):
    """A yawed flange contact leads the wheel centre by x = r tan(beta) sin(psi) - s sin(psi).

    Wheel: a 1:40 tread and a straight 70 deg flange face joined by arcs, so the
    flange contact lies on the straight face, where F'(s) = -tan(beta)
    exactly. For a surface of revolution yawed by psi the contact on a
    prismatic rail is where the wheel normal has no longitudinal component:
    sin(theta) = tan(beta) tan(psi) (roll 0), so the point at radius r leads
    by r sin(theta) cos(psi) - s sin(psi) (the second term because the point
    sits s from the tread datum along the yawed axle). This is the numerator
    of the paper's Eq. 11, (r_W + h_F) tan(beta) tan(psi).
    """
    beta = math.radians(70.0)
    s = np.arange(-60.0, 50.0, 0.05)
    F = np.where(s > -30.0, -s / 40.0, 0.75 + (-30.0 - s) * math.tan(beta))
    F = np.minimum(F, 40.0)  # a tall flange, so that the contact stays on the straight face
    # round the two corners with a short moving average (1 mm), keep the face straight
    kern = np.ones(21) / 21
    Fs = np.convolve(np.pad(F, 10, mode="edge"), kern, mode="valid")
    wheel = _profile_file(tmp_path / "w.txt", s, Fs, "wheel")
    g = build_contact_geometry(wheel, "UIC60", TrackAssembly(strip_spacing=0.5e-3))
    out = np.zeros((fc.MAXPTS, fc.NFIELDS))
    w, r, wr = g.pair("right")
    for psi in (0.005, 0.015, 0.03):
        # push the wheelset toward the right rail until the flange face carries the contact
        n = wheel_contact_points(w, r, wr, 0.0085, 1e-5, 0.0, psi, out)
        rows = [out[k] for k in range(n) if out[k, fc.F_REGION] == fc.REGION_FLANGE]
        assert rows, f"no flange contact at psi = {psi}"
        p = rows[0]
        s_c = p[fc.F_S]
        slope = w(s_c)[1]
        assert slope == pytest.approx(-math.tan(beta), rel=1e-3)  # on the straight face
        expected = p[fc.F_R] * math.tan(beta) * math.sin(psi) - s_c * math.sin(psi)
        assert p[fc.F_X] == pytest.approx(expected, rel=2e-3)
        assert p[fc.F_X] > 0.0  # positive yaw: the right flange touches ahead of the axle


def test_yaw_mirror_symmetry(geom):
    """Yaw of the opposite sign mirrors the lead of the contact point (x -> -x)."""
    rc = rigid_contact(geom, 0.007, 0.01)
    a = contact_points(geom, "right", 0.007, rc.z + 1e-5, rc.roll, 0.01)
    b = contact_points(geom, "right", 0.007, rc.z + 1e-5, rc.roll, -0.01)
    for pa, pb in zip(a, b, strict=True):
        # mirror-image poses: the same arithmetic up to the refinement (10 nm in 7 mm: 1e-6)
        assert pa.x == pytest.approx(-pb.x, rel=1e-6)
        assert pa.penetration == pytest.approx(pb.penetration, rel=1e-6)


def test_normals_are_unit_and_point_into_the_wheel(geom):
    rc = rigid_contact(geom, 0.007)
    for side in ("left", "right"):
        for p in contact_points(geom, side, rc.y, rc.z + 1e-5, rc.roll):
            n = np.array(p.normal)
            # a unit vector normalised in the kernel: round-off
            assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
            assert n[2] < 0.0  # upward (z is down): the rail pushes the wheel up
            sign = -1.0 if side == "left" else 1.0
            assert -sign * n[1] > 0.0  # and toward the track centre


def test_strip_spacing_does_not_change_the_answer(geom):
    """Refined minima are independent of the coarse scan: within 1 um (the refinement tolerance)."""
    fine = build_contact_geometry("S1002", "UIC60", TrackAssembly(strip_spacing=0.25e-3))
    y = np.linspace(-0.009, 0.009, 19)
    a = geometry_functions(geom, y)
    b = geometry_functions(fine, y)
    np.testing.assert_allclose(a["right_wheel_s"], b["right_wheel_s"], atol=2e-6)
    np.testing.assert_allclose(a["delta_r"], b["delta_r"], atol=1e-6)


def test_no_contact_when_lifted(geom):
    out = np.zeros((fc.MAXPTS, fc.NFIELDS))
    w, r, wr = geom.pair("left")
    assert wheel_contact_points(w, r, wr, 0.0, -1e-3, 0.0, 0.0, out) == 0


def test_bad_pose_is_refused(geom):
    with pytest.raises(ValueError, match="finite"):
        contact_points(geom, "left", float("nan"))
    with pytest.raises(ValueError, match="side"):
        contact_points(geom, "middle", 0.0)


def test_overlapping_minima_share_penetration_continuously(geom):
    """Points that appear or vanish inside an overlap carry a load that grows from zero.

    Sweeping a yawed wheelset (8.7 mrad) pressed 0.1 mm into the rail through the S1002
    flange root (y = 5.8 to 7.0 mm in 5 um steps), a second gap minimum appears inside the
    overlap of the first. With one independent Hertz point per minimum the summed point
    loads (~ penetration^1.5) jump there by 11 % of the sweep's largest value; with the
    shared overlap the 5 um steps stay within 3 % of it.

    The known limit (independent review, module docstring of the search kernel): a minimum
    closer to its saddle than about one strip spacing is found late, with a load already
    (17 % of the local load in one 10 nm step with 1 mm strips, 0.03 % with 0.25 mm); this
    sweep's 5 um steps do not resolve that, so it is not asserted here.
    """
    rc = rigid_contact(geom, 0.006)
    ys = np.linspace(0.0058, 0.0070, 241)
    load = []
    two = False
    for y in ys:
        pts = contact_points(geom, "right", y, rc.z + 1e-4, rc.roll, 0.0087)
        load.append(sum(p.penetration**1.5 for p in pts))
        two |= len(pts) == 2
    load = np.array(load)
    assert two  # the sweep does pass through two-point contact
    assert np.max(np.abs(np.diff(load))) < 0.03 * load.max()
