"""numba kernels of the elastic-strip normal contact (non-Hertzian, multi-patch, conformal).

The model (``docs/contact_mechanics.md``, "Elastic strips"):

- **Strips fixed in the wheel.** The wheel profile is cut into strips on a grid fixed in the
  profile coordinate s: cells of ``ds0`` in s, each split into ``m`` strips of equal s-width so
  that the strip's width along the profile (arc length) is about ``wfine`` where the profile is
  steep (|F'| >= 0.3: flange root and face, where patches are narrow) and about ``ds0`` on the
  tread (|F'| <= 0.1). The grid depends on the wheel profile only, never on the pose, so every
  strip quantity is a continuous function of the pose.
- **Rigid overlap per strip.** At the trace-line point of each strip (the contact locus,
  :mod:`._search_kernel`) the normal overlap d of the undeformed surfaces and the relative
  curvature A of the gap along the rolling direction e_x (the wheel's normal curvature along
  e_x by Euler's formula, so that yaw is included; the rail is straight along x) and B across
  (along the profile, wheel plus rail) are evaluated.
- **Semi-elliptic pressure along each strip** (the semi-Hertzian assumption of Kik &
  Piotrowski, Vehicle System Dynamics 46 (2008) 27-48): p(x) = q sqrt(1 - (x - x_c)²/L²), with
  the peak q and the half-length L tied by the local Hertz relation q = κ A E* L, where κ(B/A)
  is the value of p0/(a A E*) of the Hertz ellipse of the same curvature ratio (κ = 1 for a
  line contact, B <= 0: a conformal strip, 4/π for a circle). For a Hertz patch every strip
  of the exact Hertz solution satisfies this relation, which makes the model exact in the
  Hertz limit.
- **Elastic coupling across the strips** (no virtual penetration, no per-patch constant): the
  strip loads Q_j = (π/2) q_j L_j [N/m] solve the complementarity problem
  u_j = Σ_k G_jk(Q_k) = d_j where Q_j > 0, u_j >= d_j where Q_j = 0, with u_j the normal
  displacement at the centre of strip j (Boussinesq half-space: a semi-elliptic line load of
  half-length L_k, integrated over the width of strip k; tables of
  :func:`bogiesim.contact.strips.strip_tables`), scaled by n_j·n_k (the strips of a curved
  patch are not coplanar) and faded out between ``TAPER_D0`` and ``TAPER_D1`` of distance
  (tread and flange patches 30 mm apart on faces 1.2 rad apart are not one half-space). Solved
  by a semi-smooth Newton method on each group of coupled strips. Patches appear, grow, merge
  and split as strips enter and leave the active set: nothing jumps.

Frames and signs: ``docs/architecture.md``. Imports: numpy/numba/math and other kernels only.
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim._numba import jit, jit_inline
from bogiesim.contact._search_kernel import _pose_terms, _strip_gap
from bogiesim.contact.fields import (
    F_A,
    F_B,
    F_GAMMA,
    F_GAP,
    F_KR,
    F_KW,
    F_NX,
    F_NY,
    F_NZ,
    F_PEN,
    F_R,
    F_REGION,
    F_S,
    F_THETA,
    F_U,
    F_X,
    F_Y,
    F_YTRACK,
    F_Z,
    NFIELDS,
    REGION_FLANGE,
    REGION_TREAD,
    WR_D,
    WR_R0,
    WR_SHI,
    WR_SIDE,
    WR_SLO,
    WR_SSPLIT,
    WR_YRAIL,
)
from bogiesim.profiles._profile_kernel import profile_eval

# --- columns of a strip row: the search fields F_* first, then these ----------------------
S_W = NFIELDS  # strip width along the wheel profile (arc length) [m]
S_A = NFIELDS + 1  # gap curvature constants along e_x and across, with yaw [1/m]
S_B = NFIELDS + 2
S_KAPPA = NFIELDS + 3  # kappa(B/A) = q / (L A E*) [-]
S_Q = NFIELDS + 4  # strip load per unit width [N/m] (solution)
S_L = NFIELDS + 5  # half-length of the strip's pressure along x [m] (solution)
S_U = NFIELDS + 6  # elastic displacement at the strip centre [m] (solution)
NS = NFIELDS + 7

#: most strips in overlap per wheel (a 25 mm wide conformal patch at 0.5 mm: 50)
MAXSTRIPS = 192
#: most strip subdivisions of one cell
MAXSUB = 32
#: cells per interval of the coarse scan (strip_geometry)
COARSE = 4
#: strips per cell from which _scan_strips tests a flange cell before cutting it: below, its
#: end gaps cost about as much as the strips they may save
_CELL_TEST_M = 3
#: bound on the relative profile curvature of wheel and rail [1/m] (R = 6.25 mm: S1002's
#: tightest radius is R13 at the flange root, UIC60's R13 at the gauge corner: 2/13 mm = 154)
GAP_CURVATURE = 160.0
#: the elastic coupling of two strips is faded out from TAPER_D0 to TAPER_D1 of distance [m]
TAPER_D0 = 0.015
TAPER_D1 = 0.025
#: steepness |F'| below which strips are ds0 wide, above which wfine wide
_FLAT, _STEEP = 0.1, 0.3


@jit_inline
def _subdivisions(dF, ds0, wfine):
    """Number of strips of a cell of ``ds0`` in s where the profile slope is ``dF``."""
    wn = math.sqrt(1.0 + dF * dF)
    f = (abs(dF) - _FLAT) / (_STEEP - _FLAT)
    f = min(1.0, max(0.0, f))
    target = ds0 + f * (wfine - ds0)
    m = int(math.ceil(ds0 * wn / (1.05 * target)))  # 5 % slack: a flat cell stays whole
    return min(MAXSUB, max(1, m))


@jit_inline
def _table_position(r, tab):
    """(t, i, f) of the curvature ratio r = B/A > 0 on the grid of the kappa and shape-factor
    tables (``strips.StripTables``, uniform in t = r/(1 + r)): node i and fraction f, or
    i >= the last node beyond the grid (the tables share it, so a strip needing several of
    them locates r once)."""
    t = r / (1.0 + r)
    x = t * tab.kscale
    i = int(x)
    return t, i, x - i


@jit_inline
def _kappa_at(t, i, f, tab):
    """kappa at the table position (t, i, f) of :func:`_table_position` (see :func:`_kappa`)."""
    if i >= tab.kappa.size - 1:
        return tab.kappa[tab.kappa.size - 1] / math.sqrt(1.0 - t)
    return (tab.kappa[i] + f * (tab.kappa[i + 1] - tab.kappa[i])) / math.sqrt(1.0 - t)


@jit_inline
def _kappa(A, B, tab):
    """kappa = p0 / (a A E*) [-] of the Hertz ellipse with curvature constants A > 0 and B.

    The local relation q = kappa A E* L between the peak and the half-length of a strip's
    pressure (module docstring): 1 for a line contact (B/A -> 0, and for B <= 0, a conformal
    strip), 4/pi for a circle, growing as sqrt(B/A) as the patch narrows laterally. From the
    table of ``strips.StripTables`` (kappa sqrt(1 - t) on t = r/(1 + r), r = B/A).
    """
    if not B > 0.0:
        return 1.0
    t, i, f = _table_position(B / A, tab)
    return _kappa_at(t, i, f, tab)


@jit_inline
def _strip_row(wheel, rail, wr, s, h, ev, cr, sr, cy, sy, tab, rows, k):
    """Fill strip row ``rows[k]`` (``F_*`` at the trace-line point of ``s``, then ``S_W, S_A,
    S_B``; ``S_KAPPA`` is left to the normal model, which needs it only where a strip carries
    load with local_strips) for a strip of s-width ``h`` (indexed, not passed as a row view: a view
    per strip costs its reference counting, measured); the same quantities as the contact search's
    ``_fill_point`` (normal, curvatures, penetration along the normal), plus the gap
    curvature constants with yaw.

    A and B by Euler's formula for the wheel's normal curvature along a tangent direction t:
    k(t) = k_c (t.e_c)^2 + k_p (t.e_p)^2, with the circumferential curvature k_c = 1/(r wn)
    (Meusnier) and the profile curvature k_p along the principal directions e_c
    (circumferential) and e_p (along the profile) at angle theta on the wheel, turned by roll
    and yaw; t = t1 (e_x made tangent; on the trace line e_x is tangent) for A, t2 = n x t1
    for B, to which the rail adds its profile curvature (the rail is straight along x).
    Without yaw t1 = e_c and A = k_c/2 = cos(gamma_w)/(2 r), the classical value.
    ``ev`` is ``_strip_gap``'s evaluation at s (with the wheelset's lateral position appended).
    """
    side = wr[WR_SIDE]
    gap, F, dF, ddF, r, st, ct, tx, ty, tz, u, dhr, ddhr, y_ws = ev
    wn = math.sqrt(1.0 + dF * dF)
    iwn = 1.0 / wn
    # normal force direction on the wheel (minus the wheel's outward normal), track axes
    nx, ny, nz = st * iwn, -side * dF * iwn, ct * iwn
    my = ny * cr - nz * sr
    fz = -(ny * sr + nz * cr)
    fx = -(nx * cy - my * sy)
    fy = -(nx * sy + my * cy)
    dy = side * wr[WR_D]
    rows[k, F_X] = tx + dy * cr * sy
    rows[k, F_Y] = ty - dy * cr * cy
    rows[k, F_Z] = tz - dy * sr
    rows[k, F_NX] = fx
    rows[k, F_NY] = fy
    rows[k, F_NZ] = fz
    rows[k, F_S] = s
    rows[k, F_U] = u
    rows[k, F_YTRACK] = y_ws + ty
    rows[k, F_GAMMA] = math.atan2(-side * fy, -fz)
    rows[k, F_R] = r
    rows[k, F_GAP] = gap
    rs = 1.0 + dhr * dhr
    rows[k, F_PEN] = -gap / math.sqrt(rs)
    kw = -ddF * iwn * iwn * iwn
    kr = ddhr / (rs * math.sqrt(rs))
    rows[k, F_KW] = kw
    rows[k, F_KR] = kr
    rows[k, F_A] = 0.5 * iwn / r
    rows[k, F_B] = 0.5 * (kw + kr)
    rows[k, F_THETA] = math.atan2(st, ct)
    rows[k, F_REGION] = REGION_FLANGE if s <= wr[WR_SSPLIT] else REGION_TREAD
    # principal directions in wheelset axes, then roll about x and yaw about z
    ecx, ecz = ct, -st
    epx, epy, epz = dF * st * iwn, side * iwn, dF * ct * iwn
    qy, qz = -ecz * sr, ecz * cr
    ecx, ecy, ecz = ecx * cy - qy * sy, ecx * sy + qy * cy, qz
    qy, qz = epy * cr - epz * sr, epy * sr + epz * cr
    epx, epy, epz = epx * cy - qy * sy, epx * sy + qy * cy, qz
    # t1 = e_x made tangent, t2 = n x t1 (the normal force direction n = (fx, fy, fz))
    t1x, t1y, t1z = 1.0 - fx * fx, -fx * fy, -fx * fz
    itn = 1.0 / math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x, t1y, t1z = t1x * itn, t1y * itn, t1z * itn
    t2x, t2y, t2z = fy * t1z - fz * t1y, fz * t1x - fx * t1z, fx * t1y - fy * t1x
    kc = iwn / r
    c1 = t1x * ecx + t1y * ecy + t1z * ecz
    p1 = t1x * epx + t1y * epy + t1z * epz
    c2 = t2x * ecx + t2y * ecy + t2z * ecz
    p2 = t2x * epx + t2y * epy + t2z * epz
    # a concave profile (kw < 0) turned by yaw lowers the curvature along the rolling
    # direction; at a deep overlap of a yawed flange root it can reach 0, where a strip has
    # no finite length. Floored at a tenth of the circumferential part (continuous; it
    # binds only there, never on a strip without yaw)
    A = 0.5 * max(kc * c1 * c1 + kw * p1 * p1, A_FLOOR * kc * c1 * c1)
    B = 0.5 * (kc * c2 * c2 + kw * p2 * p2 + kr)
    rows[k, S_W] = h * wn
    rows[k, S_A] = A
    rows[k, S_B] = B
    rows[k, S_KAPPA] = 0.0  # set by the normal model
    rows[k, S_Q] = 0.0
    rows[k, S_L] = 0.0
    rows[k, S_U] = 0.0


@jit
def strip_geometry(wheel, rail, wr, y_ws, z_ws, roll, yaw, ds0, wfine, tab, rows):
    """Strips in overlap of one wheel at a pose; returns (n, tread_gap).

    Fills ``rows[:n]`` (:func:`_strip_row`) for every strip of the fixed grid (module
    docstring) whose undeformed surfaces overlap, ordered by s (at most MAXSTRIPS: the rest
    are dropped, from the flange end). ``tread_gap`` is the smallest vertical gap [m] over the
    tread-region points evaluated (s > s_split; +inf if none), for the wheel-lift criterion.

    A coarse scan (nodes COARSE cells apart, fixed in the profile) skips the intervals that
    cannot reach the rail: the vertical gap along the trace line curves at most
    GAP_CURVATURE (1 + F'^2)^1.5, so an interval whose end gaps both exceed an eighth of that
    times its length squared holds no overlap. Only the others are cut into strips
    (:func:`_scan_strips`; with ``tests``, its halves and its finely cut flange cells are
    tested the same way first). The finer tests only skip strips that cannot overlap, so the
    rows are those of the scan without them; so is tread_gap when it is negative (its
    minimum lies at an overlapping strip, never skipped). When it is not (no tread strip
    overlaps) and a test skipped tread strips, the scan is redone without the finer tests,
    so that tread_gap is always that of the interval scan alone.
    """
    # one call site with a runtime flag: called with the literals True and False, numba
    # compiled _scan_strips twice (two literal signatures, 5.6 s of a cold start)
    tests = True
    while True:
        n, tread_gap, skipped_tread = _scan_strips(
            wheel, rail, wr, y_ws, z_ws, roll, yaw, ds0, wfine, tab, rows, tests
        )
        if not (tests and skipped_tread and not tread_gap < 0.0):
            return n, tread_gap
        tests = False


@jit_inline
def _no_overlap(g1, g2, slope, length):
    """Whether a piece of the trace line of ``length`` [m] with end gaps g1, g2 [m] cannot
    overlap: its gap curves at most GAP_CURVATURE (1 + F'^2)^1.5 (``slope`` the largest
    |F'| known on it), so its minimum is above min(g1, g2) - that / 8 * length^2."""
    # w^1.5 as w sqrt(w), not w ** 1.5: pow cost 0.6 us per wheel on curve_R250 (measured);
    # the two can differ in the last bit, which moves the test only where min(g1, g2) ties
    # the bound to an ulp: the rows are the same either way (the bound is conservative),
    # only a positive tread_gap could differ there (same on every recorded pose and run)
    w = 1.0 + slope * slope
    w3 = w * math.sqrt(w)
    return min(g1, g2) > 0.125 * GAP_CURVATURE * w3 * length * length


@jit
def _scan_strips(wheel, rail, wr, y_ws, z_ws, roll, yaw, ds0, wfine, tab, rows, tests):
    """The scan of :func:`strip_geometry`: returns (n, tread_gap, skipped_tread).

    Every interval of COARSE cells not excluded by its end gaps is cut into strips. With
    ``tests``, each half of it (two cells) is first tested on its end gaps (the middle node
    evaluated for that), and in a half that may overlap each flange cell of at least
    _CELL_TEST_M strips (s <= s_split) on its own ends; ``skipped_tread`` tells whether a
    skipped half held tread strips. The gaps evaluated only for the tests do not enter
    tread_gap.
    """
    cr, sr, cy, sy, rho, sa, ca = _pose_terms(roll, yaw)
    side = wr[WR_SIDE]
    rail_end = rail.x0 + (rail.f.size - 1) * rail.dx
    s_mid = wr[WR_YRAIL] - wr[WR_D] - side * y_ws
    margin = 0.003 + abs(wr[WR_R0] * roll)
    s_lo = max(wr[WR_SLO], s_mid + rail.x0 - margin)
    s_hi = min(wr[WR_SHI], s_mid + rail_end + margin)
    x0 = wheel.x0  # cells are counted from the wheel table's start: fixed in the profile
    big = COARSE * ds0
    k0 = int(math.floor((s_lo - x0) / big))
    k1 = int(math.ceil((s_hi - x0) / big))
    s_split = wr[WR_SSPLIT]
    half = COARSE // 2
    n = 0
    tread_gap = np.inf
    skipped_tread = False
    gb, dFb = 0.0, 0.0
    for kb in range(k0, k1):
        sa_ = x0 + kb * big
        sb_ = sa_ + big
        if kb == k0:
            res = _strip_gap(wheel, rail, wr, sa_, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
            ga, dFa = res[0], res[2]
        else:
            ga, dFa = gb, dFb
        res = _strip_gap(wheel, rail, wr, sb_, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
        gb, dFb = res[0], res[2]
        if sa_ > s_split:
            tread_gap = min(tread_gap, ga, gb)
        slope = max(abs(dFa), abs(dFb))
        w = 1.0 + slope * slope
        w3 = w * math.sqrt(w)  # as in _no_overlap
        if min(ga, gb) > 0.125 * GAP_CURVATURE * w3 * big * big:
            continue
        if tests:
            res = _strip_gap(wheel, rail, wr, sa_ + half * ds0, y_ws, z_ws, cr, sr, cy, sy, rho,
                             sa, ca)  # fmt: skip
            gm, dFmid = res[0], res[2]
        else:
            gm, dFmid = 0.0, 0.0
        for kh in range(2):
            # the half's end gaps (known), and the left end of its first cell
            gl, dFl = (ga, dFa) if kh == 0 else (gm, dFmid)
            gr_h, dFr_h = (gm, dFmid) if kh == 0 else (gb, dFb)
            if tests and _no_overlap(gl, gr_h, max(abs(dFl), abs(dFr_h)), half * ds0):
                if sa_ + (kh + 1) * half * ds0 > s_split:
                    skipped_tread = True
                continue
            have_left = True
            for kc in range(kh * half, (kh + 1) * half):
                sc_ = sa_ + kc * ds0
                dFm = profile_eval(wheel.x0, wheel.dx, wheel.f, wheel.df, wheel.ddf,
                                   sc_ + 0.5 * ds0)[1]  # fmt: skip
                m = _subdivisions(dFm, ds0, wfine)
                h = ds0 / m
                if tests and m >= _CELL_TEST_M and sc_ + ds0 <= s_split:
                    # a finely cut flange cell: skipped when its end gaps prove no overlap
                    if not have_left:
                        res = _strip_gap(wheel, rail, wr, sc_, y_ws, z_ws, cr, sr, cy, sy, rho,
                                         sa, ca)  # fmt: skip
                        gl, dFl = res[0], res[2]
                    if kc == (kh + 1) * half - 1:
                        gr, dFr = gr_h, dFr_h
                    else:
                        res = _strip_gap(wheel, rail, wr, sc_ + ds0, y_ws, z_ws, cr, sr, cy, sy,
                                         rho, sa, ca)  # fmt: skip
                        gr, dFr = res[0], res[2]
                    skip = _no_overlap(gl, gr, max(abs(dFl), abs(dFr), abs(dFm)), ds0)
                    gl, dFl, have_left = gr, dFr, True
                    if skip:
                        continue
                else:
                    have_left = False
                for i in range(m):
                    s = sc_ + (i + 0.5) * h
                    ev = _strip_gap(wheel, rail, wr, s, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
                    g = ev[0]
                    if s > s_split and g < tread_gap:
                        tread_gap = g
                    if g >= 0.0 or n >= MAXSTRIPS:
                        continue
                    _strip_row(wheel, rail, wr, s, h, (*ev, y_ws), cr, sr, cy, sy, tab, rows, n)
                    n += 1
    return n, tread_gap, skipped_tread


# ------------------------------------------------------------------ the elastic coupling
@jit_inline
def _kernel_pair(z, tab):
    """K1(z) and z k(z) for z >= 0 from the strip-kernel table (``strips.StripTables``).

    k(z) = (2/pi) int_{-1}^{1} sqrt(1 - t^2) / sqrt(t^2 + z^2) dt is the centre-line
    displacement (times pi E* L / Q) of a semi-elliptic line load of half-length L at lateral
    distance z L; K1 = int_0^z k. The table is uniform in t = z / (1 + z); beyond it the
    asymptotes K1 = ln z + c + 1/(16 z^2), z k = 1 - 1/(8 z^2).
    """
    if z >= tab.z_max:
        iz2 = 1.0 / (z * z)
        return math.log(z) + tab.c_inf + iz2 / 16.0, 1.0 - iz2 / 8.0
    t = z / (1.0 + z) * tab.scale
    i = int(t)
    f = t - i
    return (
        tab.k1[i] + f * (tab.k1[i + 1] - tab.k1[i]),
        tab.zk[i] + f * (tab.zk[i + 1] - tab.zk[i]),
    )


@jit_inline
def _taper(D):
    """Fade of the elastic coupling with distance D [m]: 1 below TAPER_D0, 0 above TAPER_D1."""
    if D <= TAPER_D0:
        return 1.0
    if D >= TAPER_D1:
        return 0.0
    t = (D - TAPER_D0) / (TAPER_D1 - TAPER_D0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


@jit
def _influence(rows, i0, n, D, F, Q, qref, cq, estar, tab, U, J, with_jacobian, iL, hw):
    """Displacements U[a] = sum_b G_ab(Q_b) of strips i0..i0+n-1 and (optionally) the
    Jacobian J[a, b] = dG_ab/dQ_b. D, F: distances [m] and coupling factors (taper n.n);
    iL, hw: work arrays of n (each strip's 1/L and half width).

    Row by row (a outer): D, F and J are read and written along their rows, in memory
    order (10 % less time than column by column on curve_R250's flange patch, measured; the
    sums over b run in the same order, so the result is the same to the bit).
    """
    inv = 1.0 / (math.pi * estar)
    for b in range(n):
        qb = Q[b]
        # an unloaded strip's Jacobian column is taken at a small reference load (the self
        # term's derivative is infinite at zero load: G ~ Q ln(1/Q))
        iL[b] = 1.0 / math.sqrt(cq[b] * (qb if qb > 0.0 else qref[b]))
        hw[b] = 0.5 * rows[i0 + b, S_W]
    for a in range(n):
        u = 0.0
        for b in range(n):
            qb = Q[b]
            if qb <= 0.0 and not with_jacobian:
                continue
            f = F[a, b]
            if f == 0.0:
                if with_jacobian:
                    J[a, b] = 0.0
                continue
            if a == b:
                k1p, zkp = _kernel_pair(hw[b] * iL[b], tab)
                kdiff = 2.0 * k1p
                zdiff = 2.0 * zkp
            else:
                Dab = D[a, b]
                k1p, zkp = _kernel_pair((Dab + hw[b]) * iL[b], tab)
                k1m, zkm = _kernel_pair((Dab - hw[b]) * iL[b], tab)
                kdiff = k1p - k1m
                zdiff = zkp - zkm
            if qb > 0.0:
                u += f * inv * qb * kdiff
            if with_jacobian:
                J[a, b] = f * inv * (kdiff - 0.5 * zdiff)
        U[a] = u


@jit
def _lu_solve(M, b, n, prow):
    """Solve M[:n, :n] x = b[:n] in place (Gaussian elimination, partial pivoting).

    ``prow``: work array of n. The pivot row is copied there and each row updated through
    1-D views: numba then vectorises the update (the rows of one 2-D array it does not;
    4.9-5.1 against 8.9 us for n = 33, measured), with the same arithmetic element by
    element.
    """
    for c in range(n):
        p = c
        mx = abs(M[c, c])
        for r in range(c + 1, n):
            v = abs(M[r, c])
            if v > mx:
                mx = v
                p = r
        if p != c:
            for k in range(n):
                t = M[c, k]
                M[c, k] = M[p, k]
                M[p, k] = t
            t = b[c]
            b[c] = b[p]
            b[p] = t
        inv = 1.0 / M[c, c]
        m = n - c - 1
        pr = prow[:m]
        for k in range(m):
            pr[k] = M[c, c + 1 + k]
        for r in range(c + 1, n):
            f = M[r, c] * inv
            if f != 0.0:
                row = M[r, c + 1 : n]
                for k in range(m):
                    row[k] -= f * pr[k]
                b[r] -= f * b[c]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for k in range(r + 1, n):
            s -= M[r, k] * b[k]
        b[r] = s / M[r, r]


#: convergence of the strip solve: overlap residual [m] and Newton iterations
_TOL_U = 1e-11
_MAXIT = 60
#: weight c of the residual in the complementarity function min(Q, c E* r) [-]. Any c > 0 has
#: the same solution; with c = 1 an edge strip could cycle between released (Q = 0, r < 0:
#: taken in) and loaded (its tiny Newton load, taken with the Jacobian at the reference load
#: qref, overshooting its overlap by more than Q / E*: released), to _MAXIT unconverged (2 of
#: 1856 curve_R250 wheel poses, measured). A small c keeps such a strip loaded for the next
#: step, where its own Jacobian brings r to 0 (0 unconverged, at most 6 iterations)
_C_ACTIVE = 0.1


@jit
def _solve_group(rows, i0, n, estar, tab):
    """Strip loads of one group of coupled strips i0..i0+n-1 (semi-smooth Newton).

    Complementarity Q >= 0, r = u(Q) - d >= 0, Q r = 0 written as min(Q, c E* r) = 0
    (c = _C_ACTIVE) and solved by Newton on the active set (strips with Q > c E* r), with
    the step shortened so that no active load turns negative in one go (a load that would is
    set to zero and the strip released; one whose residual opens, r < 0, is taken in).
    Starts from the loads in ``S_Q`` (:func:`solve_strips`). Returns the iterations used
    (each one evaluation of the displacements and the Jacobian; the last, which finds
    convergence, solves nothing).
    """
    D = np.empty((n, n))
    F = np.empty((n, n))
    for a in range(n):
        ra = rows[i0 + a]
        for b in range(n):
            rb = rows[i0 + b]
            dx = ra[0] - rb[0]
            dy = ra[1] - rb[1]
            dz = ra[2] - rb[2]
            Dab = math.sqrt(dx * dx + dy * dy + dz * dz)
            if a != b:
                # neighbours never closer than half their widths (centre-line collocation)
                Dab = max(Dab, 0.5 * (ra[S_W] + rb[S_W]))
            D[a, b] = Dab
            nn = ra[F_NX] * rb[F_NX] + ra[F_NY] * rb[F_NY] + ra[F_NZ] * rb[F_NZ]
            F[a, b] = _taper(Dab) * max(nn, 0.0)
    cq = np.empty(n)
    Q = np.empty(n)
    qref = np.empty(n)
    d = np.empty(n)
    for a in range(n):
        r = rows[i0 + a]
        cq[a] = 2.0 / (math.pi * r[S_KAPPA] * r[S_A] * estar)  # L^2 = cq Q
        d[a] = r[F_PEN]  # normal overlap of the undeformed surfaces [m]
        Q[a] = r[S_Q]  # the start (solve_strips)
        L2 = max(d[a], 0.0) / r[S_A]  # the strip's own rigid-overlap length squared
        qref[a] = 1e-3 * L2 / cq[a]  # where an unloaded strip's own compliance is taken
    U = np.empty(n)
    J = np.empty((n, n))
    iL = np.empty(n)
    hw = np.empty(n)
    prow = np.empty(n)
    M = np.empty((n, n))
    rhs = np.empty(n)
    act = np.empty(n, np.bool_)
    idx = np.empty(n, np.int64)
    it = 0
    done = False
    while it < _MAXIT:
        it += 1
        _influence(rows, i0, n, D, F, Q, qref, cq, estar, tab, U, J, True, iL, hw)
        done = True
        na = 0
        for a in range(n):
            res = U[a] - d[a]
            act[a] = Q[a] > _C_ACTIVE * estar * res
            if act[a]:
                idx[na] = a
                na += 1
                if abs(res) > _TOL_U:
                    done = False
            elif Q[a] != 0.0:
                done = False
        if done:
            break
        for i in range(na):
            a = idx[i]
            s = U[a] - d[a]
            for b in range(n):
                if not act[b] and Q[b] > 0.0:
                    s -= J[a, b] * Q[b]
            rhs[i] = -s
            for k in range(na):
                M[i, k] = J[a, idx[k]]
        _lu_solve(M, rhs, na, prow)
        # projected Newton step: released strips drop to zero, no load below zero
        for a in range(n):
            if not act[a]:
                Q[a] = 0.0
        for i in range(na):
            a = idx[i]
            q = Q[a] + rhs[i]
            Q[a] = q if q > 0.0 else 0.0
    if not done:  # (converged, U is that of the final Q already)
        _influence(rows, i0, n, D, F, Q, qref, cq, estar, tab, U, J, False, iL, hw)
    for a in range(n):
        r = rows[i0 + a]
        r[S_Q] = Q[a]
        r[S_L] = math.sqrt(cq[a] * Q[a]) if Q[a] > 0.0 else 0.0
        r[S_U] = U[a]
    return it


@jit
def solve_strips(rows, n, estar, tab):
    """Strip loads of all ``n`` strips in ``rows`` (filled by :func:`strip_geometry`).

    Newton starts from the local model's loads (:func:`_local_loads`, 1.8 of the solve's
    30.6 us per wheel on curve_R250's wheel poses in the curve; its largest strip-load error
    against the coupled loads was 3 % on a trailing wheel's tread patch and 84 % on the
    leading wheel's flange patch, at the poses examined): 4.1 iterations per wheel against
    6.6 from the start of
    :func:`solve_strips_line_start`, the same solution to the solver's tolerance _TOL_U.
    Writes ``S_KAPPA, S_Q, S_L, S_U``; returns the largest iteration count
    (:func:`_solve_groups`).
    """
    _local_loads(rows, n, estar, tab)
    return _solve_groups(rows, n, estar, tab)


@jit
def solve_strips_line_start(rows, n, estar, tab):
    """:func:`solve_strips` from the start it had before 2026-12-15: for every strip 0.3 of
    its load as a line contact of its own rigid-overlap length L = sqrt(d / A) (0.3 measured
    to need the fewest iterations from there). The same solution to the solver's tolerance;
    kept as an independent start for the tests and the benchmark."""
    for k in range(n):
        kap = _kappa(rows[k, S_A], rows[k, S_B], tab)
        cq = 2.0 / (math.pi * kap * rows[k, S_A] * estar)
        rows[k, S_Q] = 0.3 * (max(rows[k, F_PEN], 0.0) / rows[k, S_A]) / cq
    return _solve_groups(rows, n, estar, tab)


@jit
def _solve_groups(rows, n, estar, tab):
    """The strips' loads by groups, from the start loads in ``S_Q``.

    Strips are split into groups whose members lie within TAPER_D1 of the next (strips
    farther apart do not interact at all, so the groups are exact); each group is solved by
    :func:`_solve_group`. Writes ``S_KAPPA, S_Q, S_L, S_U``; returns the largest iteration count.
    """
    for k in range(n):
        rows[k, S_KAPPA] = _kappa(rows[k, S_A], rows[k, S_B], tab)
    itmax = 0
    i0 = 0
    while i0 < n:
        i1 = i0 + 1
        while i1 < n:
            # the group goes on while the next strip is within reach of any strip of it
            ok = False
            for a in range(i0, i1):
                dx = rows[a, 0] - rows[i1, 0]
                dy = rows[a, 1] - rows[i1, 1]
                dz = rows[a, 2] - rows[i1, 2]
                if dx * dx + dy * dy + dz * dz < TAPER_D1 * TAPER_D1:
                    ok = True
                    break
            if not ok:
                break
            i1 += 1
        it = _solve_group(rows, i0, i1 - i0, estar, tab)
        itmax = max(itmax, it)
        i0 = i1
    return itmax


# ------------------------------------------------------------- the local (fast) strip model


@jit_inline
def _shape_factors_at(i, f, tab):
    """(1/beta1, 1/alpha1) at the table position (i, f) of :func:`_table_position`."""
    last = tab.eps.size - 1
    if i >= last:
        return tab.eps[last], tab.slo[last]
    return (
        tab.eps[i] + f * (tab.eps[i + 1] - tab.eps[i]),
        tab.slo[i] + f * (tab.slo[i + 1] - tab.slo[i]),
    )


@jit_inline
def _shape_factors(r, tab):
    """(1/beta1, 1/alpha1) of the Hertz ellipse with B/A = r > 0 (``strips.StripTables``).

    With alpha1 = delta/(A a^2), beta1 = delta/(B b^2) (Sichani, Enblom & Berg 2014): the
    centre strip of a Hertz patch has A L^2 = delta/alpha1, the edge lies where the overlap
    is (1 - 1/beta1) delta. Both in (0, 1]: 1/beta1 -> 1 and 1/alpha1 -> 0 for a line
    contact (r -> 0), 1/2 and 1/2 for a circle.
    """
    _t, i, f = _table_position(r, tab)
    return _shape_factors_at(i, f, tab)


#: floor of a strip's curvature along the rolling direction, as a fraction of the wheel's
#: circumferential part (_strip_row)
A_FLOOR = 0.1

#: reach of a strip's apex into its neighbours' reference for a strip without lateral
#: curvature (a conformal strip) [m]
REACH_MAX = 0.010
#: strips per block of the pruned reference search (local_strips)
_BLOCK = 8


@jit
def local_strips(rows, n, estar, tab):
    """Strip loads of the local (fast) model, kik_piotrowski (:func:`_local_loads`); writes
    ``S_Q, S_L, S_KAPPA``; returns 0."""
    _local_loads(rows, n, estar, tab)
    return 0


@jit
def _local_loads(rows, n, estar, tab):
    """Strip loads of the local (fast) model; writes ``S_Q, S_L, S_KAPPA``.
    (S_KAPPA: kappa of the floored curvature where a strip carries load, else of its own.)
    Also the start of the coupled model's Newton iteration (:func:`solve_strips`).

    Every strip is the slice of the Hertz ellipse of its own curvature constants (A, B) at a
    reference penetration delta_ref, as in ANALYN (Sichani, Enblom & Berg, Vehicle System
    Dynamics 52 (2014); CONTACT's version): A L^2 = (d - (1 - 1/beta1) delta_ref)/(alpha1/beta1)
    and q = kappa A E* L. Two continuous closures replace the patch constants (no patch is
    ever identified, so nothing jumps when patches merge or split):

    - delta_ref of strip j = max_k [d_k - A_k max(0, |eta_j - eta_k| - l_k)^2] (eta: arc
      length along the strips): the deepest overlap within reach, where strip k reaches
      l_k = its Hertz half-width sqrt(d_k / (beta1 B_k)) (at most REACH_MAX, and REACH_MAX for
      B_k <= 0) and fades beyond with the rolling curvature A_k. Inside a Hertz patch this is
      the patch's penetration exactly; a second patch a few mm away keeps its own. (Searched
      block by block: a block whose best possible value cannot beat the current reference
      is skipped; the result is the exact maximum.)
    - a lateral-curvature floor B_f = B_eq / 2, B_eq the curvature of the parabola as wide
      at half the reference as the overlap is (half width h = 1.5 sum w (d - delta_ref/2)+ /
      delta_ref, B_eq = delta_ref / (2 h^2)): a conformal strip (B <= 0, where the local Hertz
      slice carries nothing) is treated as part of an ellipse of that width; inside a Hertz
      patch B_f = B/2 < B.
    """
    eta = np.empty(n)
    reach = np.empty(n)
    dmax = 0.0
    for k in range(n):
        # rows[k, X], not a row view: numba reference-counts every view (1.5 us per wheel)
        rows[k, S_Q] = 0.0
        rows[k, S_L] = 0.0
        if k == 0:
            eta[k] = 0.0
        else:
            dx = rows[k, 0] - rows[k - 1, 0]
            dy = rows[k, 1] - rows[k - 1, 1]
            dz = rows[k, 2] - rows[k - 1, 2]
            eta[k] = eta[k - 1] + math.sqrt(dx * dx + dy * dy + dz * dz)
        B = rows[k, S_B]
        d = rows[k, F_PEN]
        dmax = max(dmax, d)
        if B > 0.0 and d > 0.0:
            e1, _s1 = _shape_factors(B / rows[k, S_A], tab)
            reach[k] = min(REACH_MAX, math.sqrt(d * e1 / B))
        else:
            reach[k] = REACH_MAX
    if not dmax > 0.0:
        for k in range(n):
            rows[k, S_KAPPA] = _kappa(rows[k, S_A], rows[k, S_B], tab)
        return
    # blocks of strips: their largest overlap, reach and smallest A, for the pruning
    nb = (n + _BLOCK - 1) // _BLOCK
    bd = np.zeros(nb)
    bl = np.zeros(nb)
    ba = np.full(nb, np.inf)
    for k in range(n):
        b = k // _BLOCK
        bd[b] = max(bd[b], rows[k, F_PEN])
        bl[b] = max(bl[b], reach[k])
        ba[b] = min(ba[b], rows[k, S_A])
    ref_prev = -1.0  # the reference of the last width computed, and that half width
    h = 0.0
    for j in range(n):
        dj = rows[j, F_PEN]
        if not dj > 0.0:
            rows[j, S_KAPPA] = _kappa(rows[j, S_A], rows[j, S_B], tab)
            continue
        ref = dj
        for b in range(nb):
            if bd[b] <= ref:
                continue
            k0 = b * _BLOCK
            k1 = min(n, k0 + _BLOCK)
            # nearest possible distance of the block from j, less its largest reach
            if eta[j] < eta[k0]:
                D = eta[k0] - eta[j] - bl[b]
            elif eta[j] > eta[k1 - 1]:
                D = eta[j] - eta[k1 - 1] - bl[b]
            else:
                D = 0.0
            if D > 0.0 and bd[b] - ba[b] * D * D <= ref:
                continue
            for k in range(k0, k1):
                dk = rows[k, F_PEN]
                if dk <= ref:
                    continue
                D = abs(eta[j] - eta[k]) - reach[k]
                v = dk - (rows[k, S_A] * D * D if D > 0.0 else 0.0)
                if v > ref:
                    ref = v
        # the floor of the lateral curvature from the width at half the reference (a
        # function of the reference alone: the strips of one patch share it, computed once)
        if ref != ref_prev:
            half = 0.5 * ref
            acc = 0.0
            for b in range(nb):
                if bd[b] <= half:
                    continue
                for k in range(b * _BLOCK, min(n, (b + 1) * _BLOCK)):
                    v = rows[k, F_PEN] - half
                    if v > 0.0:
                        acc += rows[k, S_W] * v
            h = 1.5 * acc / ref
            ref_prev = ref
        A = rows[j, S_A]
        B = max(rows[j, S_B], 0.25 * ref / (h * h))  # half of the parabola's 0.5 ref / h^2
        t, i, f = _table_position(B / A, tab)  # B > 0 here: kappa's table too
        e1, s1 = _shape_factors_at(i, f, tab)
        v = dj - (1.0 - e1) * ref
        if v <= 0.0:  # unloaded: the strip's own kappa (of its unfloored B)
            rows[j, S_KAPPA] = _kappa(A, rows[j, S_B], tab)
            continue
        L = math.sqrt(s1 * v / (e1 * A))
        kap = _kappa_at(t, i, f, tab)
        rows[j, S_KAPPA] = kap
        rows[j, S_L] = L
        rows[j, S_Q] = 0.5 * math.pi * kap * A * estar * L * L
