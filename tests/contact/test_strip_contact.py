"""The per-wheel contact with the strip normal models (``wheel_contact`` under CP_NORMAL).

Oracles: Kalker's linear theory (FASTSIM along the strips of a Hertz patch reproduces
Fx = -G a b C11 xi at small creepage), zero creepage of a rolling cylinder, conservation of
the patch's forces across the flange/tread split, continuity of the wheel forces in the pose
(the step shrinks with the step size; Hertz's multi-point contact jumps at the S1002/UIC60
flange), and finiteness at random poses.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields as fc
from bogiesim.contact import kalker_coefficients
from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact.assembly import TrackAssembly, build_contact_geometry
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.geometry import contact_points
from bogiesim.contact.hertz import hertz_from_penetration
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.parameters import contact_parameters
from bogiesim.contact.tables import contact_tables

STRIPS = ("kik_piotrowski", "elastic_strips")
E, NU = 210e9, 0.28
G = E / (2 * (1 + NU))
V = 20.0
R0 = 0.46


@pytest.fixture(scope="module")
def geom():
    return build_contact_geometry("S1002", "UIC60")


def _file(path, x, z, kind):
    path.write_text(
        f"# kind: {kind}\n" + "\n".join(f"{a:.6f} {b:.10f}" for a, b in zip(x, z, strict=True))
    )
    return path


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory):
    """A cylindrical wheel on an upright rail with a 0.3 m parabolic crown: Hertz's gap
    A x^2 + B y^2, A = 1/(2 r0), B = 1/(2 R), and one rolling radius r0 for every strip."""
    d = tmp_path_factory.mktemp("cyl")
    s = np.arange(-60.0, 50.0, 0.1)
    u = np.arange(-40.0, 40.0, 0.05)
    return build_contact_geometry(
        _file(d / "cyl.txt", s, 0.0 * s, "wheel"), _file(d / "crown.txt", u, u**2 / 600.0, "rail"),
        TrackAssembly(inclination=0.0, gauge_depth=0.0005),
    )  # fmt: skip


class Wheel:
    """wheel_contact of one wheel with its tables and work arrays."""

    def __init__(self, geom, side="right", normal="kik_piotrowski", mu=0.3, **kw):
        self.wheel, self.rail, self.wr = geom.pair(side)
        self.geom, self.side = geom, side
        self.cpar = contact_parameters(mu_tread=mu, mu_flange=mu, normal=normal, **kw)
        self.tables, self.ktable = contact_tables(self.cpar), kalker_table()
        self.creep_p = np.array([model_parameters("fastsim")] * 2)
        self.buf = np.zeros((fc.MAXPTS, fc.NFIELDS))
        self.out = np.zeros((fc.MAXPTS, W.NK))

    def __call__(self, y, z, roll=0.0, yaw=0.0, om=V / R0, rates=(0.0,) * 5, om_flange=None):
        n = W.wheel_contact(
            self.wheel, self.rail, self.wr, 0.0, y, z, roll, yaw, *rates, om,
            om if om_flange is None else om_flange, V, 0.0, self.cpar, self.tables,
            self.ktable, self.creep_p, self.buf, self.out,
        )  # fmt: skip
        return self.buf[:n].copy(), self.out[:n].copy()

    def wheel_forces(self, *args, **kw):
        """(Y, Q): lateral (toward the field side) and vertical force of the wheel on the
        rail [N], signs of the result files."""
        _geo, frc = self(*args, **kw)
        act = frc[:, W.K_ACTIVE] > 0.0
        sign = 1.0 if self.side == "right" else -1.0
        return -sign * frc[act, W.K_FCY].sum(), -frc[act, W.K_FCZ].sum()


def _pressed(geom, side, y, overlap, roll=0.0, yaw=0.0):
    pts = contact_points(geom, side, y, 0.0, roll, yaw, include_open=True)
    return min(p.gap for p in pts) + overlap


@pytest.mark.parametrize("normal", STRIPS)
def test_rolling_cylinder_has_no_creep(cylinder, normal):
    w = Wheel(cylinder, normal=normal)
    geo, frc = w(0.0, _pressed(cylinder, "right", 0.0, 20e-6))
    act = frc[:, W.K_ACTIVE] > 0.0
    assert act.sum() == 1
    # every strip rolls at r0: no creepage, no creep force (to rounding, 1e-9 of N)
    assert np.abs(frc[act, W.K_XI]).max() < 1e-12
    assert abs(frc[act, W.K_FX][0]) < 1e-9 * frc[act, W.K_N][0]
    assert abs(frc[act, W.K_FY][0]) < 1e-9 * frc[act, W.K_N][0]


@pytest.mark.parametrize("normal", STRIPS)
def test_small_creepage_gives_kalkers_linear_theory(cylinder, normal):
    """FASTSIM along the strips of a Hertz patch, pure longitudinal creepage 1e-5 (far from
    saturation): Fx = -G a b C11 xi with Hertz's a, b at the same approach."""
    delta = 20e-6
    xi = 1e-5
    w = Wheel(cylinder, normal=normal, strip_cell=0.25e-3, strip_fine=0.25e-3)
    # Kalker's convention: xi = (wheel slip velocity) / V; the wheel turning slower than it
    # rolls slips forward relative to the rail: omega r0 = V (1 - xi)
    geo, frc = w(0.0, _pressed(cylinder, "right", 0.0, delta), om=V * (1.0 - xi) / R0)
    act = frc[:, W.K_ACTIVE] > 0.0
    N, a, b, _p0 = hertz_from_penetration(delta, 0.5 / R0, 0.5 / 0.3, E=E, nu=NU)
    c11 = kalker_coefficients(a, b, NU)[0]
    assert frc[act, W.K_XI][0] == pytest.approx(xi, rel=1e-6)
    # the strip model's own patch (within 1-2 % of Hertz's, test_strips) and the strip
    # quadrature of FASTSIM's linear regime: within 3 %
    assert frc[act, W.K_FX][0] == pytest.approx(-G * a * b * c11 * xi, rel=0.03)
    assert abs(frc[act, W.K_FY][0]) < 1e-3 * abs(frc[act, W.K_FX][0])


def test_patch_across_the_split_shares_its_forces(geom):
    """A root patch of S1002 straddling the flange/tread split: two pieces, one per region,
    whose forces add up to the patch's; the split moves the shares, not the total."""
    y, yaw = 5.9e-3, 0.0
    wl, rl, wrl = geom.pair("left")
    wh, rh, wrh = geom.pair("right")
    z, roll, ok = rigid_pose(wl, rl, wrl, wh, rh, wrh, y, yaw, 1e-12, 200)
    assert ok
    z += 30e-6
    base = Wheel(geom)
    geo0, frc0 = base(y, z, roll, yaw)
    s_split = float(np.average(geo0[:, fc.F_S], weights=frc0[:, W.K_N]))
    totals = []
    for shift in (-0.5e-3, 0.5e-3):
        wr = base.wr.copy()
        wr[fc.WR_SSPLIT] = s_split + shift
        w = Wheel(geom)
        w.wr = wr
        geo, frc = w(y, z, roll, yaw)
        act = frc[:, W.K_ACTIVE] > 0.0
        regions = set(geo[act, fc.F_REGION].astype(int).tolist())
        assert regions == {0, 1}  # the patch is cut in two
        totals.append(frc[act][:, [W.K_FCX, W.K_FCY, W.K_FCZ, W.K_MCX, W.K_MCY, W.K_MCZ]].sum(0))
        share = frc[act & (geo[:, fc.F_REGION] == 1), W.K_FCZ].sum() / frc[act, W.K_FCZ].sum()
        assert 0.0 < share < 1.0
    # the same strips, the same forces: the totals agree to rounding
    np.testing.assert_allclose(totals[0], totals[1], rtol=1e-10, atol=1e-6)


@pytest.mark.parametrize("normal", STRIPS)
def test_finite_at_random_poses_and_rates(geom, normal):
    rng = np.random.default_rng(11)
    w = Wheel(geom, normal=normal)
    for _ in range(40):
        y = rng.uniform(-0.01, 0.01)
        yaw = rng.uniform(-0.04, 0.04)
        roll = rng.uniform(-0.005, 0.005)
        z = _pressed(geom, "right", y, rng.uniform(-1e-4, 8e-4), roll=roll, yaw=yaw)
        rates = tuple(rng.uniform(-0.1, 0.1, 5))
        geo, frc = w(y, z, roll, yaw, om=V / R0 * rng.uniform(0.98, 1.02), rates=rates)
        assert np.all(np.isfinite(geo)) and np.all(np.isfinite(frc))
        assert np.all(frc[:, W.K_N] >= 0.0)


@pytest.mark.parametrize("normal", STRIPS)
def test_deep_overlap_of_a_yawed_flange_root_is_finite(geom, normal):
    """A yawed wheel pressed 1-3 mm into the rail at the flange root (the start of the flange
    rig's vertical root search at 50 mrad): the concave root turned by the yaw once made the
    rolling-direction curvature A of some strips negative, their loads NaN, and the piece
    loop never ended. Every strip keeps A > 0 (the floor of _strips_kernel.A_FLOOR) and the
    forces stay finite and non-negative."""
    from bogiesim.contact._strips_kernel import S_A
    from bogiesim.contact.wheel import wheel_contact_at

    cpar = contact_parameters(mu_tread=0.25, mu_flange=0.25, normal=normal)
    for y in (5.5e-3, 6.0e-3, 6.5e-3, 7.0e-3):
        for overlap in (1e-3, 3e-3):
            z = _pressed(geom, "right", y, overlap, yaw=0.05)
            wc = wheel_contact_at(geom, "right", y, z, 0.0, 0.05, cpar=cpar, spin=V / R0, speed=V)
            assert np.all(wc.strips.rows[:, S_A] > 0.0), (y, overlap)
            assert np.all(np.isfinite(wc.buf)) and np.all(np.isfinite(wc.out)), (y, overlap)
            assert np.all(wc.out[:, W.K_N] >= 0.0) and wc.Q > 0.0


def test_lifted_wheel_reports_the_tread_gap(geom):
    w = Wheel(geom)
    geo, frc = w(0.0, _pressed(geom, "right", 0.0, -2e-4))
    assert np.all(frc[:, W.K_ACTIVE] == 0.0)
    tread = geo[:, fc.F_REGION] == 0.0
    # the tread's smallest vertical gap, on the coarse nodes of the strip scan (2 mm apart:
    # within a few um of the true 0.2 mm)
    assert geo[tread, fc.F_GAP].min() == pytest.approx(2e-4, abs=5e-6)


# ------------------------------------------------------------------------ continuity
def _forces_along(w, ys, z, roll, yaw):
    return np.array([w.wheel_forces(y, z, roll, yaw) for y in ys])


def _steepest_steps(w, ys, z, roll, yaw):
    """Largest change of the lateral and vertical wheel force [N] between neighbouring ys,
    then inside that step at 1/10 and 1/100 of it (refined where the change is largest)."""
    steps = []
    lo, hi = ys[0], ys[-1]
    h = ys[1] - ys[0]
    for _level in range(3):
        yy = np.arange(lo, hi + 0.5 * h, h)
        F = _forces_along(w, yy, z, roll, yaw)
        dF = np.abs(np.diff(F, axis=0)).max(axis=1)
        i = int(np.argmax(dF))
        steps.append(float(dF[i]))
        lo, hi, h = yy[i], yy[i + 1], h / 10.0
    return steps


@pytest.mark.parametrize(("yaw", "Q"), [(0.0, 60e3), (0.005, 70e3), (0.015, 65e3)])
def test_wheel_forces_are_continuous_across_the_flange_root(geom, yaw, Q):
    """The wheel's lateral and vertical force across the S1002/UIC60 root-to-flange
    transition (y 6.0 to 6.5 mm, the wheelset at its rigid roll at 6.26 mm, lowered there to
    carry the vertical load Q of a passenger wheel): where the force changes most, refining
    the 0.01 mm step to 0.001 and 0.0001 mm shrinks the change about tenfold each time for
    the local strip model (a continuous force, steep where the flange face takes over); the
    Hertz path's largest change does not shrink so at the last refinement (a jump)."""
    wl, rl, wrl = geom.pair("left")
    strips, hertz = Wheel(geom, normal="kik_piotrowski"), Wheel(geom, normal="hertz")
    y0 = 6.26e-3
    z0, roll, ok = rigid_pose(wl, rl, wrl, strips.wheel, strips.rail, strips.wr, y0, yaw,
                              1e-12, 200)  # fmt: skip
    assert ok
    z = brentq(lambda z: strips.wheel_forces(y0, z, roll, yaw)[1] - Q, z0 - 1e-4, z0 + 1e-3,
               xtol=1e-14)  # fmt: skip
    ys = np.arange(6.0e-3, 6.5e-3, 1e-5)
    s = _steepest_steps(strips, ys, z, roll, yaw)
    h = _steepest_steps(hertz, ys, z, roll, yaw)
    print(f"\nyaw {yaw * 1e3:g} mrad, {Q / 1e3:g} kN: largest wheel-force change per 0.01 / "
          f"0.001 / 0.0001 mm: strips {np.round(s)} N, hertz {np.round(h)} N")  # fmt: skip
    # continuous: the change over 0.1 um is at most a quarter of that over 1 um (a jump
    # would give the same change at every refinement)
    assert s[2] < 0.25 * s[1] and s[1] < 0.5 * s[0]


def _local_conicity(grid, ys):
    """Conicity seen by the strip model's longitudinal creepage, -r0 dξ/dy, per step of
    ``ys``: the 1:40 cone on UIC60 1:40 carrying 67.7 kN, rolling at V / r0."""
    from bogiesim.contact.wheel import position_for_load, rigid_position, wheel_contact_at

    cone = build_contact_geometry("cone_1_40", "UIC60", TrackAssembly())
    cpar = contact_parameters(mu_tread=0.4, mu_flange=0.4, normal="kik_piotrowski", **grid)
    kw = {"cpar": cpar, "spin": V / R0, "speed": V}
    xi = []
    for y in ys:
        roll = rigid_position(cone, y, 0.0)[1]
        z = position_for_load(cone, "right", y, roll, 0.0, 67.7e3, **kw)
        pieces = wheel_contact_at(cone, "right", y, z, roll, 0.0, **kw).pieces
        xi.append(max(pieces, key=lambda p: p.normal_force).creep_long)
    return -R0 * np.diff(xi) / np.diff(ys)


#: the cone's conicity as the wheelset sees it, Δr/2y of the rigid geometry (the roll moves
#: the contact points; tests/analysis/test_stability.py checks it on the geometry)
CONE_CONICITY = 0.02564
#: the patch (its load centroid) must follow the wheelset across the strips: y from -1.5
#: to 1.5 mm in 0.1 mm steps covers two dynamics cells (1.5 mm) at 15 phases each
CONE_YS = np.arange(-1.5e-3, 1.51e-3, 0.1e-3)


def test_cone_conicity_on_the_validation_grid():
    """Klingel's kinematics need the rolling-radius difference of the rigid geometry: on the
    0.5 mm validation grid the strip model's creepage gives the cone's conicity within 1 %
    at every 0.1 mm of lateral shift (measured 0.0256-0.0258: the patch centroid follows the
    wheelset to 0.7 %)."""
    local = _local_conicity({"strip_cell": 0.5e-3, "strip_fine": 0.15e-3}, CONE_YS)
    assert np.all(np.abs(local / CONE_CONICITY - 1.0) < 0.01), local


@pytest.mark.xfail(
    strict=True,
    reason="known defect (issue 10): on the dynamics grid (1.5 mm tread cells) the load "
    "centroid moves across the fixed strips at a rate that varies with the phase of the "
    "patch on the grid; the local conicity is 0.0212-0.0340 (-17 % to +33 %), period 1.5 mm",
)
def test_cone_conicity_on_the_dynamics_grid():
    """The same on the dynamics grid (``contact_parameters`` defaults): the kinematic
    wavelength of a free wheelset on the cone (tests/analysis/test_stability.py) comes out
    10 % longer than Klingel's at y = 0 with it. The tolerance is the validation grid's."""
    local = _local_conicity({}, CONE_YS)
    assert np.all(np.abs(local / CONE_CONICITY - 1.0) < 0.01), local
