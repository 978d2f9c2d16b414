"""The contact search against a brute-force dense sampling of the gap along the trace line.

Oracle: for a wheel strip s (the circle of radius r0 + F(s) at s along the axle) the trace
line point is where the rotated outward normal (sin θ, -side F'(s), cos θ) has no
component along the rail (Wang 1984; Shabana, Zaazaa & Sugiyama 2008, ch. 4). Here θ is
found numerically (Newton on the rotated normal, not the kernel's closed form), the point
is carried into the rail's own frame and its gap to the rail measured on the rail's
vertical; the gap is sampled every 10 µm (100 samples per 1 mm search strip), its local
minima found by brute force and refined by bounded scalar minimisation.
``search_minima`` must return every minimum the oracle finds that its scan can resolve:
more than 1.5 strip spacings from the saddles either side (its documented resolution,
bogiesim.contact._search_kernel) and at least one strip spacing inside the scanned range.
Random poses of both wheels cover tread, root and flange contact; a second test narrows
the scanned range so that a minimum sits on the first or the last interior strip (the
issue's off-by-one of the minimum scan: no S1002/UIC60 pose puts it there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from bogiesim.contact import fields as fc
from bogiesim.contact._search_kernel import min_gap, rigid_pose, search_minima
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.simulation._rhs_kernel import datum_gap

DS_DENSE = 1e-5  # [m] oracle sampling
#: agreement of the refined position: the kernel stops within 10 nm (_S_TOL); both sides
#: refine the same smooth gap, so 0.2 µm covers the flat bottoms of the tread minima
POS_TOL = 2e-7
#: agreement of the gap: the same tables and geometry evaluated in another order (1e-12 m)
#: plus the gap's curvature times the position tolerance squared (~1e-11 m)
GAP_TOL = 1e-10


@pytest.fixture(scope="module")
def geom():
    return build_contact_geometry("S1002", "UIC60")


def rotation(roll: float, yaw: float) -> np.ndarray:
    """Wheelset axes to track axes: roll about x, then yaw about z."""
    cr, sr, cy, sy = math.cos(roll), math.sin(roll), math.cos(yaw), math.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ rx


def oracle_gap(wheel, rail, wr, s: np.ndarray, pose) -> np.ndarray:
    """Gap [m] on the rail vertical of the trace-line point of each strip s."""
    y_ws, z_ws, roll, yaw = pose
    side, d, r0 = wr[fc.WR_SIDE], wr[fc.WR_D], wr[fc.WR_R0]
    F, dF, _ = wheel(s)
    R = rotation(roll, yaw)
    # rotated normal, x component: A sin θ + B cos θ + C with A, B, C from R's first row
    A, B = R[0, 0], R[0, 2]
    C = R[0, 1] * (-side * dF)
    theta = np.zeros_like(s)
    for _ in range(30):  # Newton from the lowest point, converged to round-off
        f = A * np.sin(theta) + B * np.cos(theta) + C
        theta -= f / (A * np.cos(theta) - B * np.sin(theta))
    radius = r0 + F
    p = np.stack([radius * np.sin(theta), side * (d + s), radius * np.cos(theta)])
    t = R @ p  # track axes, from the wheelset centre
    ty, tz = t[1] + y_ws, t[2] + z_ws - r0
    # the rail's frame: mirrored for the left rail, head origin at (y_rail, z_rail), turned
    # by the inclination (the field side up); u along the head, h down
    yl, zl = side * ty - wr[fc.WR_YRAIL], tz - wr[fc.WR_ZRAIL]
    ce, se = math.cos(wr[fc.WR_INCL]), math.sin(wr[fc.WR_INCL])
    u, h = yl * ce - zl * se, yl * se + zl * ce
    return rail(u)[0] - h, u


def oracle_minima(wheel, rail, wr, pose):
    """The resolvable local minima (s, gap) of the dense gap over the wheel's searched range
    ``WR_SLO``..``WR_SHI`` whose point lies over the rail head (see the module docstring)."""
    ds = wr[fc.WR_DS]
    s = np.arange(wr[fc.WR_SLO], wr[fc.WR_SHI], DS_DENSE)
    g, u = oracle_gap(wheel, rail, wr, s, pose)
    interior = np.flatnonzero((g[1:-1] < g[:-2]) & (g[1:-1] <= g[2:])) + 1
    peaks = np.flatnonzero((g[1:-1] > g[:-2]) & (g[1:-1] >= g[2:])) + 1
    found = []
    for i in interior:
        if not rail.x0 <= u[i] <= rail.x_end:
            continue  # beyond the rail head: the table's straight continuation
        left, right = peaks[peaks < i], peaks[peaks > i]
        if (left.size and s[i] - s[left[-1]] < 1.5 * ds) or (
            right.size and s[right[0]] - s[i] < 1.5 * ds
        ):
            continue  # closer to a saddle than the scan resolves
        if s[i] - s[0] < ds or s[-1] - s[i] < ds:
            continue  # within one strip of the searched range's end
        found.append(refined_minimum(wheel, rail, wr, pose, s[i - 1], s[i + 1]))
    return found


def refined_minimum(wheel, rail, wr, pose, lo, hi):
    """(s, gap) of the oracle gap's minimum on [lo, hi] (bounded scalar minimisation)."""
    res = minimize_scalar(
        lambda x: oracle_gap(wheel, rail, wr, np.array([x]), pose)[0][0],
        bounds=(lo, hi), method="bounded", options={"xatol": 1e-10},
    )  # fmt: skip
    return res.x, res.fun


def kernel_points(wheel, rail, wr, pose):
    out = np.zeros((fc.MAXPTS, fc.NFIELDS))
    n = search_minima(wheel, rail, wr, *pose, True, out)
    return out[:n]


def assert_found(minima, pts, wheel, rail, wr, pose):
    """Every oracle minimum is a kernel point (position and gap); every kernel point's gap
    is the oracle's gap at its position."""
    s_k = pts[:, fc.F_S]
    if len(minima) <= fc.MAXPTS:
        for s_o, g_o in minima:
            k = int(np.argmin(np.abs(s_k - s_o))) if s_k.size else -1
            assert k >= 0 and abs(s_k[k] - s_o) < POS_TOL, (pose, s_o, s_k)
            assert pts[k, fc.F_GAP] == pytest.approx(g_o, abs=GAP_TOL), (pose, s_o)
    g_at, u_at = oracle_gap(wheel, rail, wr, s_k, pose)
    np.testing.assert_allclose(pts[:, fc.F_GAP], g_at, atol=GAP_TOL, err_msg=str(pose))
    # a point's normal penetration is its vertical overlap times the cosine of the rail slope
    # (the surfaces are parallel at a minimum); an open minimum's is its negative clearance.
    # Only where the point does not share an overlap with a neighbour (search_minima).
    cos_rail = 1.0 / np.sqrt(1.0 + rail(u_at)[1] ** 2)
    alone = (g_at > 0.0) | (np.sum(g_at < 0.0) == 1)
    np.testing.assert_allclose(pts[alone, fc.F_PEN], -(g_at * cos_rail)[alone], rtol=1e-9,
                               atol=GAP_TOL, err_msg=str(pose))  # fmt: skip


def random_poses(rng, n):
    """Lateral ±12 mm (tread to flange to past the flange root), yaw ±20 mrad, roll
    ±10 mrad, from 1 mm above to 0.2 mm into the rail."""
    return [
        (rng.uniform(-0.012, 0.012), rng.uniform(-1e-3, 2e-4), rng.uniform(-0.01, 0.01),
         rng.uniform(-0.02, 0.02))
        for _ in range(n)
    ]  # fmt: skip


@pytest.mark.parametrize("side", ["left", "right"])
def test_random_poses_against_dense_sampling(geom, side):
    """40 random poses per wheel: every resolvable gap minimum is found where the dense
    sampling has it, with its gap; in all, tread, root and flange minima are covered."""
    wheel, rail, wr = geom.pair(side)
    regions = set()
    n_minima = 0
    for pose in random_poses(np.random.default_rng(15 if side == "right" else 16), 40):
        minima = oracle_minima(wheel, rail, wr, pose)
        pts = kernel_points(wheel, rail, wr, pose)
        assert_found(minima, pts, wheel, rail, wr, pose)
        n_minima += len(minima)
        regions.update(s < -0.035 for s, _ in minima)
    assert n_minima >= 40 and regions == {True, False}  # flange and tread minima both seen


@pytest.mark.parametrize("end", ["first", "last"])
@pytest.mark.parametrize("offset", [round(x, 2) for x in np.linspace(1.05, 1.95, 10)])
@pytest.mark.parametrize("y_ws", [0.003, 0.0085])
def test_minimum_on_the_first_or_last_interior_strip(geom, end, offset, y_ws):
    """The scanned range narrowed (``WR_SLO``/``WR_SHI``, the wheel's searched range) so that
    it ends ``offset`` strip spacings beyond the oracle's minimum: for offsets below 1.5 the
    minimum lies on the last (or first) interior strip of the scan. Tread contact at 3 mm,
    flange contact at 8.5 mm."""
    wheel, rail, wr = geom.pair("right")
    pose = (y_ws, 0.0, 0.0, 0.004)
    ds = wr[fc.WR_DS]
    (s_min, _), *_ = sorted(oracle_minima(wheel, rail, wr, pose), key=lambda m: m[1])
    narrow = wr.copy()
    if end == "last":
        narrow[fc.WR_SLO], narrow[fc.WR_SHI] = s_min - 10 * ds, s_min + offset * ds
    else:
        narrow[fc.WR_SLO], narrow[fc.WR_SHI] = s_min - offset * ds, s_min + 10 * ds
    minima = oracle_minima(wheel, rail, narrow, pose)
    assert any(abs(s - s_min) < POS_TOL for s, _ in minima)
    assert_found(minima, kernel_points(wheel, rail, narrow, pose), wheel, rail, narrow, pose)


@pytest.mark.parametrize("end", ["low", "high"])
def test_smallest_gap_at_an_end_of_the_scan_is_reported(geom, end):
    """With the searched range narrowed to one side of the only minimum, the gap falls
    toward one end of the range and has no interior minimum: the search (open minima
    included) reports that end, with the oracle's gap there, so that the smallest gap stays
    a continuous function of the pose (what rigid_pose needs)."""
    wheel, rail, wr = geom.pair("right")
    pose = (0.003, 0.0, 0.0, 0.004)
    ds = wr[fc.WR_DS]
    (s_min, _), *_ = sorted(oracle_minima(wheel, rail, wr, pose), key=lambda m: m[1])
    narrow = wr.copy()
    if end == "low":
        narrow[fc.WR_SLO], narrow[fc.WR_SHI] = s_min + 3 * ds, s_min + 13 * ds
    else:
        narrow[fc.WR_SLO], narrow[fc.WR_SHI] = s_min - 13 * ds, s_min - 3 * ds
    assert oracle_minima(wheel, rail, narrow, pose) == []
    pts = kernel_points(wheel, rail, narrow, pose)
    assert len(pts) == 1
    s_end = narrow[fc.WR_SLO] if end == "low" else narrow[fc.WR_SHI]
    assert pts[0, fc.F_S] == pytest.approx(s_end, abs=1e-12)  # the end strip itself
    g_end, _ = oracle_gap(wheel, rail, narrow, np.array([s_end]), pose)
    assert pts[0, fc.F_GAP] == pytest.approx(g_end[0], abs=GAP_TOL)
    s_all = np.linspace(narrow[fc.WR_SLO], narrow[fc.WR_SHI], 500)
    dense, _ = oracle_gap(wheel, rail, narrow, s_all, pose)
    assert g_end[0] <= dense.min() + GAP_TOL


@pytest.mark.parametrize("y_ws", [0.0, 0.003, 0.0075, -0.009])
def test_rigid_pose_touches_both_rails(geom, y_ws):
    """rigid_pose's (z, roll) put the smallest oracle gap (refined) of both wheels at zero
    within its tolerance, 1e-10 m, plus the oracle's GAP_TOL; with one iteration it does not
    claim convergence."""
    wl, rl, wr_l = geom.pair("left")
    wr_, rr, wr_r = geom.pair("right")
    z, roll, ok = rigid_pose(wl, rl, wr_l, wr_, rr, wr_r, y_ws, 0.002, 1e-10, 50)
    assert ok
    for wheel, rail, wr in ((wl, rl, wr_l), (wr_, rr, wr_r)):
        s = np.arange(wr[fc.WR_SLO], wr[fc.WR_SHI], DS_DENSE)
        pose = (y_ws, z, roll, 0.002)
        g, u = oracle_gap(wheel, rail, wr, s, pose)
        g[(u < rail.x0) | (u > rail.x_end)] = np.inf  # over the rail head only
        i = int(np.argmin(g))
        _, g_min = refined_minimum(wheel, rail, wr, pose, s[i - 1], s[i + 1])
        assert abs(g_min) < 1e-10 + GAP_TOL
    assert not rigid_pose(wl, rl, wr_l, wr_, rr, wr_r, y_ws, 0.002, 1e-15, 1)[2]


def test_rigid_pose_reports_failure_without_a_touching_roll():
    """100 mm to the right the wheels cannot both touch at any roll within ±0.03 rad."""
    g = build_contact_geometry("S1002", "UIC60")
    wl, rl, wr_l = g.pair("left")
    wr_, rr, wr_r = g.pair("right")
    assert not rigid_pose(wl, rl, wr_l, wr_, rr, wr_r, 0.1, 0.0, 1e-10, 50)[2]


@pytest.mark.parametrize("pose", [(0.0, -0.03, 0.0), (0.004, -0.02, 0.01), (-0.008, 0.001, -0.012)])
def test_datum_gap_is_the_gap_of_the_tread_datum(geom, pose):
    """The wheel-lift fallback (bogiesim.simulation._rhs_kernel.datum_gap): the vertical gap
    of the tread datum circle's lowest point to the rail, which is the oracle's trace-line
    gap at s = 0 of the unyawed wheelset (S1002: F(0) = 0, the datum)."""
    wheel, rail, wr = geom.pair("right")
    assert wheel(0.0)[0] == pytest.approx(0.0, abs=1e-9)  # the datum is the profile's zero
    y_ws, z_ws, roll = pose
    want, _ = oracle_gap(wheel, rail, wr, np.array([0.0]), (y_ws, z_ws, roll, 0.0))
    assert datum_gap(rail, wr, y_ws, z_ws, roll) == pytest.approx(want[0], abs=1e-9)


def test_min_gap_without_a_minimum(geom):
    """A wheel half a metre beside its rail has no strip over the rail head: min_gap reports
    no minimum (1 m, row -1), whatever the work array holds."""
    wheel, rail, wr = geom.pair("right")
    work = np.full((fc.MAXPTS, fc.NFIELDS), -0.5)  # stale rows must not be reported
    assert min_gap(wheel, rail, wr, -0.5, 0.0, 0.0, 0.0, work) == (1.0, -1)
