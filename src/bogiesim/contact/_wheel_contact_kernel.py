"""numba kernel: the contact forces of one wheel at a given pose and velocity.

:func:`wheel_contact` is the per-contact-point block of the bogie right-hand side
(:func:`bogiesim.simulation._rhs_kernel.rhs_kernel`, ``docs/dynamics.md``) taken out so that the
bogie model and the flange-contact rig (:mod:`bogiesim.experiments.flange_contact`) compute
the contact with one and the same code: contact search, creepages from the velocity of the
wheel material point minus the rail material point, the contact-plane axes t1/t2, Hertz with
Hunt-Crossley damping, the creep forces, and the force and moment on the wheelset and on the
spin body of the point's region. Numba compiles only the normal model whose tables a caller
passes (:func:`wheel_contact`).

Frames and signs: ``docs/architecture.md`` (x forward, y right, z down). All positions and
velocities are in the **local track frame** under the wheelset (the frame that follows the
rails there); spin rates Ω are positive for forward rolling (angular velocity -Ω about the
axle). Imports: numpy/numba/math and the other kernels only.
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim._numba import choose_by_tables, jit, jit_inline
from bogiesim.contact._creep_kernel import FASTSIM, creep_forces
from bogiesim.contact._fastsim_kernel import (
    NSF,
    SF_FX,
    SF_FY,
    SF_MZ,
    THREE,
    blended_flexibilities,
    flexibilities,
    flexibility_constants,
    put_strip,
    strip_forces,
    strips_forces,
)
from bogiesim.contact._hertz_kernel import hertz_from_penetration
from bogiesim.contact._kalker_kernel import kalker_coefficients
from bogiesim.contact._search_kernel import search_minima
from bogiesim.contact._strips_kernel import (
    MAXSTRIPS,
    NS,
    S_A,
    S_B,
    S_L,
    S_Q,
    S_W,
    local_strips,
    solve_strips,
    strip_geometry,
)
from bogiesim.contact.fields import (
    CP_CREEP,
    CP_ESTAR,
    CP_GMOD,
    CP_HC,
    CP_MU_FLANGE,
    CP_MU_TREAD,
    CP_NU,
    CP_NX,
    CP_NY,
    CP_STRIP_DS0,
    CP_STRIP_NX,
    CP_STRIP_WFINE,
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
    MAXPTS,
    REGION_TREAD,
    WR_D,
    WR_SIDE,
)

# --- columns of the output array ``out[MAXPTS, NK]`` (one row per row of the search buffer)
K_ACTIVE = 0  # 1.0 where the point carries a force (penetration > 0, N > 0, a > 0), else 0.0
K_N = 1  # normal force, Hertz with Hunt-Crossley damping [N]
K_FX = 2  # creep force along t1 (longitudinal in the contact plane) [N]
K_FY = 3  # creep force along t2 = n x t1 (lateral in the contact plane) [N]
K_MZ = 4  # spin moment about the normal [N m]
K_XI = 5  # creepages: longitudinal, lateral [-], spin [1/m]
K_ETA = 6
K_PHI = 7
K_A = 8  # Hertz semi-axes along t1 and t2 [m]
K_B = 9
K_FCX = 10  # total contact force on the wheel (normal + creep), local track axes [N]
K_FCY = 11
K_FCZ = 12
K_MCX = 13  # its moment about the wheelset centre, with the spin moment [N m]
K_MCY = 14
K_MCZ = 15
K_MAX = 16  # axial part of that moment (along the axle +y), drives the region's spin body
K_VX = 17  # slip velocity of the wheel material point relative to the rail, local axes [m/s]
K_VY = 18
K_VZ = 19
K_POWER = 20  # friction power -V (Fx xi + Fy eta + Mz phi) [W], >= 0 for dissipation
K_RX = 21  # contact point from the wheelset centre, local track axes [m]
K_RY = 22
K_RZ = 23
K_T1X = 24  # contact-plane axis t1 (unit), local track axes
K_T1Y = 25
K_T1Z = 26
K_T2X = 27  # contact-plane axis t2 = n x t1 (unit)
K_T2Y = 28
K_T2Z = 29
K_PMAX = 30  # peak pressure [Pa]
K_AREA = 31  # contact area [m^2]
NK = 32


@jit
def cross(ax, ay, az, bx, by, bz):
    """Cross product of two 3-vectors given by their components."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@jit
def wheel_contact(
    wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap,
    cpar, htable, ktable, creep_p, buf, out,
):  # fmt: skip
    """Contact points and forces of one wheel on its rail; returns the number of rows filled.

    The normal-contact model is the one whose tables ``htable`` are, a choice numba makes
    when it compiles a caller (``_contact_of_tables``, ``bogiesim._numba.choose_by_tables``):
    Hertz's table (``HertzTable``) :func:`hertz_wheel_contact`, Hertz at every gap minimum;
    the strip models' tables (``StripTables`` elastic_strips, ``LocalStripTables``
    kik_piotrowski) :func:`strip_wheel_contact`. A run thus compiles only its own model;
    ``bogiesim.contact.tables.contact_tables(cpar)`` gives the tables of the model ``cpar``
    names.

    Parameters
    ----------
    wheel, rail : ProfileTable
        Wheel and rail profile tables.
    wr : float64[NWR]
        Assembly vector of this wheel/rail pair (``bogiesim.contact.fields.WR_*``).
    xw : float
        Longitudinal position of the wheelset centre in the local track frame [m] (enters
        the rail velocity in a curve).
    yl, zl, rl, wl : float
        Wheelset lateral and vertical position [m], roll and yaw [rad], local track frame
        (z downward from the nominal axle height).
    vxw, vyl, vzl, vrl, vwl : float
        Their rates [m/s, rad/s] (vxw: longitudinal velocity relative to the moving frame).
    om_tread, om_flange : float
        Spin rates of the tread and flange bodies of this wheel [rad/s], positive rolling
        forward (equal for a wheel whose flange is fixed to the tread).
    V : float
        Speed of the track-following frame [m/s], > 0.
    kap : float
        Track curvature under the wheelset [1/m].
    cpar : float64[NCP]
        Contact parameters, indices ``bogiesim.contact.fields.CP_*`` (built by
        ``bogiesim.contact.parameters.contact_parameters``): E* = E / (2 (1 - ν²)) [Pa],
        shear modulus [Pa], Poisson's ratio [-], tread and flange friction coefficients
        [-], Hunt-Crossley damping factor α [s/m], creep model id
        (``bogiesim.contact.creep.MODELS``), FASTSIM grid, normal-contact model id.
    htable, ktable : tables
        The normal model's tables (``bogiesim.contact.tables.contact_tables``: Hertz's or the
        strip models') and Kalker's coefficient table (``bogiesim.contact.kalker``).
    creep_p : float64[2, np]
        Creep model parameters of the tread (row 0) and flange (row 1) regions.
    buf : float64[MAXPTS, NFIELDS]
        Contact-search output (filled here; columns ``bogiesim.contact.fields.F_*``).
    out : float64[MAXPTS, NK]
        Forces of every point, columns ``K_*`` of this module (output; rows not in contact
        have ``K_ACTIVE = 0`` and zeros elsewhere).

    Returns
    -------
    npts : int
        Number of rows of ``buf`` and ``out`` filled (points in contact and open minima).
    """
    return _contact_of_tables(
        wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V,
        kap, cpar, htable, ktable, creep_p, buf, out,
    )  # fmt: skip


@jit
def hertz_wheel_contact(
    wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap,
    cpar, htable, ktable, creep_p, buf, out,
):  # fmt: skip
    """:func:`wheel_contact` with Hertz at every gap minimum (``htable``: Hertz's table).

    Runs the contact search (``search_minima`` with open minima, so that ``buf`` also holds
    the gaps of points not in contact, for the wheel-lift criterion) and, for every point
    with penetration > 0, computes (``docs/dynamics.md``, "Contact"):

    - the velocity of the wheel material point, v_w = v_c + (ω_ws - Ω e_axle) × r, with
      ω_ws = (φ̇, 0, ψ̇) the wheelset's roll and yaw rates and Ω the spin rate of the body the
      point belongs to (tread or flange region), and of the rail material point, fixed to the
      ground: v_r = -V (1 - κ y) e_x - V κ x e_y in the frame moving at V along the track;
    - the normal force N = N_Hertz(δ) (1 + α δ̇) (Hertz, Hunt & Crossley 1975 damping on the
      approach rate δ̇ = -(v_w - v_r)·n);
    - the contact-plane axes t1 = e_x - (e_x·n) n (normalised), t2 = n × t1, the creepages
      ξ = Δv·t1 / V, η = Δv·t2 / V (Kalker's convention: slip of the wheel relative to the
      rail over the rolling speed) and the spin φ = (ω_wheel + V κ e_z)·n / V (the absolute
      angular velocity of the wheel body along n; the rail does not turn);
    - the creep forces (Fx, Fy, Mz) of the chosen model (``creep_forces``) with the region's
      friction coefficient;
    - the total force F = N n + Fx t1 + Fy t2 on the wheel, its moment about the wheelset
      centre r × F + Mz n, the axial part (M·e_axle) that acts on the spin body, and the
      friction power P = -V (Fx ξ + Fy η + Mz φ).
    """
    estar = cpar[CP_ESTAR]
    gmod = cpar[CP_GMOD]
    nu = cpar[CP_NU]
    mu_tread = cpar[CP_MU_TREAD]
    mu_flange = cpar[CP_MU_FLANGE]
    hc = cpar[CP_HC]
    model = int(cpar[CP_CREEP])
    nx = int(cpar[CP_NX])
    ny = int(cpar[CP_NY])
    npts = search_minima(wheel, rail, wr, yl, zl, rl, wl, True, buf)
    # axle direction in local track axes (roll about x, then yaw about z)
    cr, sr = math.cos(rl), math.sin(rl)
    cyw, syw = math.cos(wl), math.sin(wl)
    eax, eay, eaz = -cr * syw, cr * cyw, sr
    # wheel centre (axle point in the tread-datum plane) from the wheelset centre
    dw = wr[WR_SIDE] * wr[WR_D]
    wcx, wcy, wcz = dw * eax, dw * eay, dw * eaz
    for k in range(npts):
        o = out[k]
        o[:] = 0.0
        pen = buf[k, F_PEN]
        if pen <= 0.0:
            continue
        reg = int(buf[k, F_REGION])
        rx = wcx + buf[k, F_X]
        ry = wcy + buf[k, F_Y]
        rz = wcz + buf[k, F_Z]
        nx_ = buf[k, F_NX]
        ny_ = buf[k, F_NY]
        nz_ = buf[k, F_NZ]
        om_k = om_tread if reg == 0 else om_flange
        # velocity of the wheel material point (local track frame)
        wxr = vrl - om_k * eax
        wyr = -om_k * eay
        wzr = vwl - om_k * eaz
        cx, cy_, cz = cross(wxr, wyr, wzr, rx, ry, rz)
        vwx = vxw + cx
        vwy = vyl + cy_
        vwz = vzl + cz
        # rail material point, fixed to the ground: -V (1 - κ y) e_x - V κ x e_y
        px_ = xw + rx
        py_ = yl + ry
        dvx = vwx + V * (1.0 - kap * py_)
        dvy = vwy + V * kap * px_
        dvz = vwz
        # normal force: Hertz, with Hunt-Crossley damping on the approach rate
        N0, a, b, p0 = hertz_from_penetration(pen, buf[k, F_A], buf[k, F_B], estar, htable)
        approach = -(dvx * nx_ + dvy * ny_ + dvz * nz_)
        N = N0 * (1.0 + hc * approach)
        if N <= 0.0 or a <= 0.0:
            continue
        # contact-plane axes: t1 = e_x minus its normal part, t2 = n x t1
        t1x, t1y, t1z = 1.0 - nx_ * nx_, -nx_ * ny_, -nx_ * nz_
        tn = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
        t1x /= tn
        t1y /= tn
        t1z /= tn
        t2x, t2y, t2z = cross(nx_, ny_, nz_, t1x, t1y, t1z)
        xi = (dvx * t1x + dvy * t1y + dvz * t1z) / V
        eta = (dvx * t2x + dvy * t2y + dvz * t2z) / V
        # spin: absolute angular velocity of the wheel body along n (rail not turning)
        phi = (wxr * nx_ + wyr * ny_ + (wzr + V * kap) * nz_) / V
        mu = mu_tread if reg == 0 else mu_flange
        c11, c22, c23, c33 = kalker_coefficients(a, b, nu, ktable)
        Fx, Fy, Mz = creep_forces(
            model, xi, eta, phi, a, b, N, mu, gmod, nu, c11, c22, c23, c33, nx, ny,
            creep_p[reg],
        )  # fmt: skip
        # force and moment on the wheelset (about its centre), local track axes
        Fcx = N * nx_ + Fx * t1x + Fy * t2x
        Fcy = N * ny_ + Fx * t1y + Fy * t2y
        Fcz = N * nz_ + Fx * t1z + Fy * t2z
        mx, my, mz = cross(rx, ry, rz, Fcx, Fcy, Fcz)
        mx += Mz * nx_
        my += Mz * ny_
        mz += Mz * nz_
        o[K_ACTIVE] = 1.0
        o[K_N] = N
        o[K_FX] = Fx
        o[K_FY] = Fy
        o[K_MZ] = Mz
        o[K_XI] = xi
        o[K_ETA] = eta
        o[K_PHI] = phi
        o[K_A] = a
        o[K_B] = b
        o[K_FCX] = Fcx
        o[K_FCY] = Fcy
        o[K_FCZ] = Fcz
        o[K_MCX] = mx
        o[K_MCY] = my
        o[K_MCZ] = mz
        # the axial part drives the spin body this point belongs to
        o[K_MAX] = mx * eax + my * eay + mz * eaz
        o[K_VX] = dvx
        o[K_VY] = dvy
        o[K_VZ] = dvz
        o[K_POWER] = -V * (Fx * xi + Fy * eta + Mz * phi)
        o[K_RX] = rx
        o[K_RY] = ry
        o[K_RZ] = rz
        o[K_T1X] = t1x
        o[K_T1Y] = t1y
        o[K_T1Z] = t1z
        o[K_T2X] = t2x
        o[K_T2Y] = t2y
        o[K_T2Z] = t2z
        o[K_PMAX] = p0 * N / N0
        o[K_AREA] = math.pi * a * b
    return npts


# ---------------------------------------------------------------- the strip normal models
#: most contact pieces (patch parts of one region) collected before merging to MAXPTS rows
_MAXPIECE = 24
# accumulators of a piece
_P_N, _P_FX, _P_FY, _P_FZ, _P_MX, _P_MY, _P_MZ = 0, 1, 2, 3, 4, 5, 6
_P_RX, _P_RY, _P_RZ, _P_NX, _P_NY, _P_NZ = 7, 8, 9, 10, 11, 12  # N-weighted sums
_P_S, _P_U, _P_YT, _P_R, _P_TH, _P_KW, _P_KR, _P_A, _P_B = 13, 14, 15, 16, 17, 18, 19, 20, 21
_P_DMAX, _P_GMIN, _P_POW, _P_AREA, _P_PMAX, _P_LMAX, _P_QW, _P_QMAX = 22, 23, 24, 25, 26, 27, 28, 29
_P_REG, _P_CX, _P_CY, _P_CZ = 30, 31, 32, 33  # region, creep force sum (track axes)
_P_ROWS = 34


@jit
def _slip(wcx, wcy, wcz, rx, ry, rz, om, eax, eay, eaz, xw, yl, vxw, vyl, vzl, vrl, vwl, V, kap):
    """Slip velocity of the wheel material point at r (from the wheelset centre, local track
    axes) relative to the rail material point, and the wheel's angular velocity."""
    wxr = vrl - om * eax
    wyr = -om * eay
    wzr = vwl - om * eaz
    cx, cy_, cz = cross(wxr, wyr, wzr, rx, ry, rz)
    dvx = vxw + cx + V * (1.0 - kap * (yl + ry))
    dvy = vyl + cy_ + V * kap * (xw + rx)
    dvz = vzl + cz
    return dvx, dvy, dvz, wxr, wyr, wzr


@jit
def _plane_axes(nx_, ny_, nz_):
    """Contact-plane axes t1 = e_x minus its normal part (normalised), t2 = n x t1."""
    t1x, t1y, t1z = 1.0 - nx_ * nx_, -nx_ * ny_, -nx_ * nz_
    tn = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x /= tn
    t1y /= tn
    t1z /= tn
    t2x, t2y, t2z = cross(nx_, ny_, nz_, t1x, t1y, t1z)
    return t1x, t1y, t1z, t2x, t2y, t2z


@jit
def _run_end(rows, n, Qd, j):
    """Index after the run of loaded, adjacent strips that starts at j."""
    k = j + 1
    while k < n and Qd[k] > 0.0:
        dx = rows[k, 0] - rows[k - 1, 0]
        dy = rows[k, 1] - rows[k - 1, 1]
        dz = rows[k, 2] - rows[k - 1, 2]
        step = 0.6 * (rows[k, S_W] + rows[k - 1, S_W])
        if dx * dx + dy * dy + dz * dz > step * step:
            break  # open strips between the two rows (not in overlap)
        k += 1
    return k


@jit
def _equivalent_ellipses(rows, n, Qd, aeq, beq, neq):
    """Equivalent ellipse (semi-axes a, b [m], load [N]) of every strip's own patch.

    FASTSIM's flexibilities need the semi-axes of an ellipse (Kalker 1982); for a
    non-elliptic patch Kik & Piotrowski take an equivalent one. Here it is strip by strip, so
    that it cannot jump when patches merge or split: within a run of loaded strips, strip k
    counts for strip j with the weight W = (smallest load between them) / min(Q_j, Q_k) (1
    inside a run whose load rises to one peak and falls; falling to 0 across a neck that
    unloads), and a = max W L, b = (3/4) sum W Q w / max W Q (exact for a Hertz patch, whose
    strip loads go as 1 - y^2/b^2), load = sum W Q w. A run without an interior minimum of
    the load has W = 1 throughout: one ellipse for all its strips, found in one pass.
    """
    for j in range(n):
        aeq[j] = 0.0
        beq[j] = 0.0
        neq[j] = 0.0
    j0 = 0
    while j0 < n:
        if Qd[j0] <= 0.0:
            j0 += 1
            continue
        j1 = _run_end(rows, n, Qd, j0)
        dip = False
        for k in range(j0 + 1, j1 - 1):
            if Qd[k] < Qd[k - 1] and Qd[k] < Qd[k + 1]:
                dip = True
                break
        if not dip:
            amax = 0.0
            qmax = 0.0
            acc = 0.0
            for k in range(j0, j1):
                amax = max(amax, rows[k, S_L])
                qmax = max(qmax, Qd[k])
                acc += Qd[k] * rows[k, S_W]
            for k in range(j0, j1):
                aeq[k] = amax
                beq[k] = 0.75 * acc / qmax
                neq[k] = acc
        else:
            for j in range(j0, j1):
                qj = Qd[j]
                amax = rows[j, S_L]
                qmax = qj
                acc = qj * rows[j, S_W]
                for direction in (-1, 1):
                    m = qj
                    k = j + direction
                    while j0 <= k < j1:
                        qk = Qd[k]
                        m = min(m, qk)
                        w = m / min(qj, qk)
                        amax = max(amax, w * rows[k, S_L])
                        qmax = max(qmax, w * qk)
                        acc += w * qk * rows[k, S_W]
                        k += direction
                aeq[j] = amax
                beq[j] = 0.75 * acc / qmax
                neq[j] = acc
        j0 = j1


@jit_inline
def strip_fastsim(xi, eta, phi, L, Q, width, a, b, neq, mu, gmod, c11, c22, c23, bound, k, mode,
                  nx):  # fmt: skip
    """FASTSIM forces (Fx, Fy, Mz) [N, N, N m] of one strip of half-length L [m], load Q
    [N/m] and width [m] with its own creepages, the flexibilities of its equivalent ellipse
    (a, b [m], load neq [N], Kalker's coefficients c11, c22, c23 for a/b) and the FASTSIM
    parameters (traction ``bound``, creep reduction ``k``, flexibility ``mode``: the columns
    of a row of ``creep_p``, passed as scalars so that no array view crosses a call)."""
    L1, L2, L3 = flexibilities(xi, eta, phi, a, b, neq, mu, gmod, k * c11, k * c22, k * c23,
                               mode)  # fmt: skip
    q = 2.0 * Q / (math.pi * L)
    return strip_forces(xi, eta, phi, L, q, width, mu, L1, L2, L3, nx, bound)


#: columns of the per-strip state array of :func:`strip_state`
ST_RX, ST_RY, ST_RZ = 0, 1, 2  # strip centre from the wheelset centre, local track axes [m]
ST_FX, ST_FY, ST_FZ = 3, 4, 5  # total force of the strip on the wheel [N]
ST_MZ = 6  # spin moment about the strip centre [N m]
ST_XI, ST_ETA, ST_PHI = 7, 8, 9  # strip creepages [-, -, 1/m]
ST_POWER = 10  # friction power [W]
ST_REGION = 11
ST_VX, ST_VY, ST_VZ = 12, 13, 14  # slip velocity at the strip centre [m/s]
ST_WX, ST_WY, ST_WZ = 15, 16, 17  # angular velocity of the strip's body [rad/s]
NST = 18


@jit
def strip_state(
    wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap,
    cpar, tables, ktable, creep_p, rows, Qd, st, aeq, beq, neq,
):  # fmt: skip
    """Strips of one wheel with their loads and forces (the strip path of wheel_contact).

    Fills ``rows`` (``_strips_kernel`` rows), the damped strip loads ``Qd`` [N/m], the state
    ``st`` (columns ``ST_*``) and each strip's equivalent ellipse (``aeq, beq`` [m], ``neq``
    [N]); arrays of MAXSTRIPS rows. Returns (n, tread_gap). Steps in :func:`strip_wheel_contact`.
    """
    n, tread_gap = strip_geometry(
        wheel, rail, wr, yl, zl, rl, wl, cpar[CP_STRIP_DS0], cpar[CP_STRIP_WFINE], tables, rows
    )
    strip_normal_loads(rows, n, cpar, tables)
    strip_slips(rows, n, wr, xw, yl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V,
                kap, cpar[CP_HC], Qd, st)  # fmt: skip
    _equivalent_ellipses(rows, n, Qd, aeq, beq, neq)
    strip_creep(rows, n, Qd, st, aeq, beq, neq, V, kap, cpar, ktable, creep_p)
    return n, tread_gap


@jit
def strip_normal_loads(rows, n, cpar, tables):
    """Strip loads S_Q, S_L of the strip normal model whose tables are passed (a choice made
    when numba compiles: ``StripTables`` elastic_strips' ``solve_strips``,
    ``LocalStripTables`` kik_piotrowski's ``local_strips``)."""
    _strip_loads_of_tables(rows, n, cpar[CP_ESTAR], tables)


@jit
def strip_slips(
    rows, n, wr, xw, yl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap, hc, Qd, st
):  # fmt: skip
    """Per loaded strip: the slip velocity and body rates at its centre (``st``) and its load
    Q [N/m] with Hunt-Crossley damping on its own approach rate (``Qd``, 0 where unloaded)."""
    cr, sr = math.cos(rl), math.sin(rl)
    cyw, syw = math.cos(wl), math.sin(wl)
    eax, eay, eaz = -cr * syw, cr * cyw, sr
    dw = wr[WR_SIDE] * wr[WR_D]
    wcx, wcy, wcz = dw * eax, dw * eay, dw * eaz
    Qd[:n] = 0.0
    st[:n, :] = 0.0
    for j in range(n):
        if rows[j, S_Q] <= 0.0:
            continue
        rx, ry, rz = wcx + rows[j, F_X], wcy + rows[j, F_Y], wcz + rows[j, F_Z]
        reg = int(rows[j, F_REGION])
        om = om_tread if reg == 0 else om_flange
        dvx, dvy, dvz, wxr, wyr, wzr = _slip(
            wcx, wcy, wcz, rx, ry, rz, om, eax, eay, eaz, xw, yl, vxw, vyl, vzl, vrl, vwl, V, kap
        )
        approach = -(dvx * rows[j, F_NX] + dvy * rows[j, F_NY] + dvz * rows[j, F_NZ])
        Qd[j] = max(rows[j, S_Q] * (1.0 + hc * approach), 0.0)
        st[j, 0], st[j, 1], st[j, 2] = rx, ry, rz
        st[j, 11] = reg
        st[j, 12], st[j, 13], st[j, 14] = dvx, dvy, dvz
        st[j, 15], st[j, 16], st[j, 17] = wxr, wyr, wzr


@jit
def strip_creep(rows, n, Qd, st, aeq, beq, neq, V, kap, cpar, ktable, creep_p):
    """Per loaded strip: creepages at its centre, FASTSIM along it (the other creep models
    act on whole pieces, in :func:`strip_wheel_contact`), its total force, spin moment and
    friction power (``st`` columns ST_FX..ST_POWER). FASTSIM's recursions run two strips at
    a time (``_fastsim_kernel.strips_forces``: the same forces bit for bit, in less time)."""
    gmod = cpar[CP_GMOD]
    nu = cpar[CP_NU]
    model = int(cpar[CP_CREEP])
    nx = int(cpar[CP_STRIP_NX])  # FASTSIM elements along each strip
    # per loaded strip: FASTSIM's inputs and forces (SF_*), then its index and plane axes
    sf = np.empty((n, NSF + 7))
    m = 0
    a_prev = b_prev = n_prev = -1.0
    reg_prev = -1
    c11 = c22 = c23 = 0.0
    L1 = L2 = L3 = c = sat2 = 0.0
    for j in range(n):
        if Qd[j] <= 0.0:
            continue
        reg = int(st[j, 11])
        if model == FASTSIM:  # (the other creep models act on pieces, with their own look-up)
            new_ab = aeq[j] != a_prev or beq[j] != b_prev
            if new_ab:  # one ellipse per run without a dip
                c11, c22, c23, _c33 = kalker_coefficients(aeq[j], beq[j], nu, ktable)
            if new_ab or neq[j] != n_prev or reg != reg_prev:
                # the ellipse's flexibilities, with the region's friction and FASTSIM parameters
                k = creep_p[reg, 1]
                mu = cpar[CP_MU_TREAD] if reg == 0 else cpar[CP_MU_FLANGE]
                L1, L2, L3, c, sat2 = flexibility_constants(
                    aeq[j], beq[j], neq[j], mu, gmod, k * c11, k * c22, k * c23
                )
            a_prev, b_prev, n_prev, reg_prev = aeq[j], beq[j], neq[j], reg
        dvx, dvy, dvz = st[j, 12], st[j, 13], st[j, 14]
        wxr, wyr, wzr = st[j, 15], st[j, 16], st[j, 17]
        nx_, ny_, nz_ = rows[j, F_NX], rows[j, F_NY], rows[j, F_NZ]
        t1x, t1y, t1z, t2x, t2y, t2z = _plane_axes(nx_, ny_, nz_)
        xi = (dvx * t1x + dvy * t1y + dvz * t1z) / V
        eta = (dvx * t2x + dvy * t2y + dvz * t2z) / V
        phi = (wxr * nx_ + wyr * ny_ + (wzr + V * kap) * nz_) / V
        st[j, 7], st[j, 8], st[j, 9] = xi, eta, phi
        sf[m, NSF] = j
        sf[m, NSF + 1], sf[m, NSF + 2], sf[m, NSF + 3] = t1x, t1y, t1z
        sf[m, NSF + 4], sf[m, NSF + 5], sf[m, NSF + 6] = t2x, t2y, t2z
        sf[m, SF_FX] = sf[m, SF_FY] = sf[m, SF_MZ] = 0.0
        if model == FASTSIM:
            mu = cpar[CP_MU_TREAD] if reg == 0 else cpar[CP_MU_FLANGE]
            if int(creep_p[reg, 2]) == THREE:
                f1, f2, f3 = L1, L2, L3
            else:
                f1, f2, f3 = blended_flexibilities(xi, eta, phi, aeq[j], L1, L2, L3, c, sat2)
            q = 2.0 * Qd[j] / (math.pi * rows[j, S_L])
            put_strip(sf, m, xi, eta, phi, rows[j, S_L], q, rows[j, S_W], mu, f1, f2, f3,
                      int(creep_p[reg, 0]))  # fmt: skip
        m += 1
    if model == FASTSIM:
        strips_forces(sf, m, nx)
    for i in range(m):
        j = int(sf[i, NSF])
        t1x, t1y, t1z = sf[i, NSF + 1], sf[i, NSF + 2], sf[i, NSF + 3]
        t2x, t2y, t2z = sf[i, NSF + 4], sf[i, NSF + 5], sf[i, NSF + 6]
        fx, fy, mz = sf[i, SF_FX], sf[i, SF_FY], sf[i, SF_MZ]
        Nj = Qd[j] * rows[j, S_W]
        st[j, 3] = Nj * rows[j, F_NX] + fx * t1x + fy * t2x
        st[j, 4] = Nj * rows[j, F_NY] + fx * t1y + fy * t2y
        st[j, 5] = Nj * rows[j, F_NZ] + fx * t1z + fy * t2z
        st[j, 6] = mz
        st[j, 10] = -V * (fx * st[j, 7] + fy * st[j, 8] + mz * st[j, 9])


#: size of the work array of strip_wheel_contact: rows, Qd, st, aeq, beq, neq, pieces
_WORK_SIZE = MAXSTRIPS * (NS + NST + 4) + _MAXPIECE * _P_ROWS


@jit_inline
def _work_views(work):
    """The work arrays of :func:`strip_wheel_contact` as views of one flat array (no copy):
    rows [MAXSTRIPS, NS], Qd, st [MAXSTRIPS, NST], aeq, beq, neq, pieces [_MAXPIECE, _P_ROWS]."""
    k = MAXSTRIPS * NS
    rows = work[:k].reshape((MAXSTRIPS, NS))
    st = work[k : k + MAXSTRIPS * NST].reshape((MAXSTRIPS, NST))
    k += MAXSTRIPS * NST
    Qd = work[k : k + MAXSTRIPS]
    aeq = work[k + MAXSTRIPS : k + 2 * MAXSTRIPS]
    beq = work[k + 2 * MAXSTRIPS : k + 3 * MAXSTRIPS]
    neq = work[k + 3 * MAXSTRIPS : k + 4 * MAXSTRIPS]
    k += 4 * MAXSTRIPS
    pc = work[k : k + _MAXPIECE * _P_ROWS].reshape((_MAXPIECE, _P_ROWS))
    return rows, Qd, st, aeq, beq, neq, pc


@jit
def strip_wheel_contact(
    wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap,
    cpar, tables, ktable, creep_p, buf, out,
):  # fmt: skip
    """:func:`wheel_contact` with a strip normal model (``tables``: ``StripTables`` for
    elastic_strips, ``LocalStripTables`` for kik_piotrowski; :func:`strip_normal_loads`).

    The strips of the wheel (``_strips_kernel.strip_geometry``), their loads by the chosen
    model, Hunt-Crossley damping strip by strip on each strip's approach rate, the
    creepages of each strip from the material point velocities at its centre (strip-wise:
    the rolling radius and the normal vary across a wide patch), FASTSIM along each strip
    (``_fastsim_kernel.strip_forces``; flexibilities of the strip's equivalent ellipse,
    :func:`_equivalent_ellipses`) or, for the other creep models, the model on each piece's
    equivalent ellipse. Pieces: runs of loaded strips of one region (a patch across the
    flange/tread split is two pieces, its forces shared by where its strips lie); one row of
    ``buf``/``out`` each (at most MAXPTS: the smallest are merged into a neighbour), with the
    columns of the Hertz path meaning the same: the piece's reference point (load centroid)
    and normal (of its resultant normal force), its resultant force and moment about the
    wheelset centre, creepages at the reference point, the spin moment about it. When no
    tread strip carries load, one more row holds the smallest tread gap (K_ACTIVE = 0).
    """
    # one allocation for all work arrays (seven cost 0.44 us per wheel, one 0.08; measured)
    work = np.empty(_WORK_SIZE)
    rows, Qd, st, aeq, beq, neq, pc = _work_views(work)
    n, tread_gap = strip_state(
        wheel, rail, wr, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl, om_tread, om_flange, V, kap,
        cpar, tables, ktable, creep_p, rows, Qd, st, aeq, beq, neq,
    )  # fmt: skip
    gmod = cpar[CP_GMOD]
    nu = cpar[CP_NU]
    model = int(cpar[CP_CREEP])
    nx = int(cpar[CP_NX])
    ny = int(cpar[CP_NY])
    cr, sr = math.cos(rl), math.sin(rl)  # (nx, ny: the other creep models' ellipse grid)
    cyw, syw = math.cos(wl), math.sin(wl)
    eax, eay, eaz = -cr * syw, cr * cyw, sr
    dw = wr[WR_SIDE] * wr[WR_D]
    wcx, wcy, wcz = dw * eax, dw * eay, dw * eaz
    # pieces: runs of loaded strips of one region
    npc = 0
    j = 0
    while j < n:
        if not Qd[j] > 0.0:  # (a NaN load too: the run below would not advance)
            j += 1
            continue
        reg = st[j, 11]
        if npc == _MAXPIECE:
            npc -= 1  # no room: the rest joins the last piece
        else:
            pc[npc, :] = 0.0
            pc[npc, _P_REG] = reg
            pc[npc, _P_GMIN] = np.inf
        P = pc[npc]
        while j < n and Qd[j] > 0.0 and st[j, 11] == reg:
            Nj = Qd[j] * rows[j, S_W]
            rx, ry, rz = st[j, 0], st[j, 1], st[j, 2]
            fx, fy, fz = st[j, 3], st[j, 4], st[j, 5]
            mx, my, mz = cross(rx, ry, rz, fx, fy, fz)
            mzs = st[j, 6]
            P[_P_N] += Nj
            P[_P_FX] += fx
            P[_P_FY] += fy
            P[_P_FZ] += fz
            P[_P_MX] += mx + mzs * rows[j, F_NX]
            P[_P_MY] += my + mzs * rows[j, F_NY]
            P[_P_MZ] += mz + mzs * rows[j, F_NZ]
            P[_P_CX] += fx - Nj * rows[j, F_NX]
            P[_P_CY] += fy - Nj * rows[j, F_NY]
            P[_P_CZ] += fz - Nj * rows[j, F_NZ]
            P[_P_RX] += Nj * rx
            P[_P_RY] += Nj * ry
            P[_P_RZ] += Nj * rz
            P[_P_NX] += Nj * rows[j, F_NX]
            P[_P_NY] += Nj * rows[j, F_NY]
            P[_P_NZ] += Nj * rows[j, F_NZ]
            P[_P_S] += Nj * rows[j, F_S]
            P[_P_U] += Nj * rows[j, F_U]
            P[_P_YT] += Nj * rows[j, F_YTRACK]
            P[_P_R] += Nj * rows[j, F_R]
            P[_P_TH] += Nj * rows[j, F_THETA]
            P[_P_KW] += Nj * rows[j, F_KW]
            P[_P_KR] += Nj * rows[j, F_KR]
            P[_P_A] += Nj * rows[j, S_A]
            P[_P_B] += Nj * rows[j, S_B]
            P[_P_DMAX] = max(P[_P_DMAX], rows[j, F_PEN])
            P[_P_GMIN] = min(P[_P_GMIN], rows[j, F_GAP])
            P[_P_POW] += st[j, 10]
            P[_P_AREA] += 2.0 * rows[j, S_L] * rows[j, S_W]
            P[_P_PMAX] = max(P[_P_PMAX], 2.0 * Qd[j] / (math.pi * rows[j, S_L]))
            P[_P_LMAX] = max(P[_P_LMAX], rows[j, S_L])
            P[_P_QW] += Qd[j] * rows[j, S_W]
            P[_P_QMAX] = max(P[_P_QMAX], Qd[j])
            j += 1
        npc += 1
    # at most MAXPTS rows (one kept free for the tread gap when no tread piece carries):
    # merge the smallest piece into a neighbour of its region (or the nearest)
    have_tread = False
    for i in range(npc):
        if pc[i, _P_REG] == 0.0:
            have_tread = True
    limit = MAXPTS if have_tread or not np.isfinite(tread_gap) else MAXPTS - 1
    while npc > limit:
        im = 0
        for i in range(1, npc):
            if pc[i, _P_N] < pc[im, _P_N]:
                im = i
        it_ = im - 1 if im > 0 else im + 1
        if 0 < im < npc - 1 and pc[im + 1, _P_REG] == pc[im, _P_REG]:
            it_ = im + 1
        if pc[it_, _P_REG] != pc[im, _P_REG]:
            for i in (im - 1, im + 1):
                if 0 <= i < npc and pc[i, _P_REG] == pc[im, _P_REG]:
                    it_ = i
        _merge_piece(pc, it_, im)
        for i in range(im, npc - 1):
            pc[i, :] = pc[i + 1, :]
        npc -= 1
    side = wr[WR_SIDE]
    for i in range(npc):
        P = pc[i]
        o = out[i]
        b = buf[i]
        o[:] = 0.0
        N = P[_P_N]
        iN = 1.0 / N
        rx, ry, rz = P[_P_RX] * iN, P[_P_RY] * iN, P[_P_RZ] * iN
        nnx, nny, nnz = P[_P_NX], P[_P_NY], P[_P_NZ]
        nn = math.sqrt(nnx * nnx + nny * nny + nnz * nnz)
        nnx /= nn
        nny /= nn
        nnz /= nn
        t1x, t1y, t1z, t2x, t2y, t2z = _plane_axes(nnx, nny, nnz)
        reg = int(P[_P_REG])
        om = om_tread if reg == 0 else om_flange
        dvx, dvy, dvz, wxr, wyr, wzr = _slip(
            wcx, wcy, wcz, rx, ry, rz, om, eax, eay, eaz, xw, yl, vxw, vyl, vzl, vrl, vwl, V, kap
        )
        xi = (dvx * t1x + dvy * t1y + dvz * t1z) / V
        eta = (dvx * t2x + dvy * t2y + dvz * t2z) / V
        phi = (wxr * nnx + wyr * nny + (wzr + V * kap) * nnz) / V
        Fcx, Fcy, Fcz = P[_P_FX], P[_P_FY], P[_P_FZ]
        cxs, cys, czs = P[_P_CX], P[_P_CY], P[_P_CZ]
        Mx, My, Mz = P[_P_MX], P[_P_MY], P[_P_MZ]
        a_eq = P[_P_LMAX]
        b_eq = 0.75 * P[_P_QW] / P[_P_QMAX]
        Nres = nn  # |sum N_j n_j|: the resultant normal force along the piece's normal
        power = P[_P_POW]
        if model != FASTSIM:
            # other creep models: on the piece's equivalent ellipse at its reference point
            mu = cpar[CP_MU_TREAD] if reg == 0 else cpar[CP_MU_FLANGE]
            c11, c22, c23, c33 = kalker_coefficients(a_eq, b_eq, nu, ktable)
            fx, fy, mzs = creep_forces(model, xi, eta, phi, a_eq, b_eq, Nres, mu, gmod, nu, c11,
                                       c22, c23, c33, nx, ny, creep_p[reg])  # fmt: skip
            cxs, cys, czs = fx * t1x + fy * t2x, fx * t1y + fy * t2y, fx * t1z + fy * t2z
            Fcx += cxs
            Fcy += cys
            Fcz += czs
            mx, my, mz = cross(rx, ry, rz, cxs, cys, czs)
            Mx += mx + mzs * nnx
            My += my + mzs * nny
            Mz += mz + mzs * nnz
            power = -V * (fx * xi + fy * eta + mzs * phi)
        # the spin moment about the reference point, along its normal
        mx, my, mz = cross(rx, ry, rz, Fcx, Fcy, Fcz)
        spin = (Mx - mx) * nnx + (My - my) * nny + (Mz - mz) * nnz
        o[K_ACTIVE] = 1.0
        o[K_N] = Nres
        o[K_FX] = cxs * t1x + cys * t1y + czs * t1z
        o[K_FY] = cxs * t2x + cys * t2y + czs * t2z
        o[K_MZ] = spin
        o[K_XI] = xi
        o[K_ETA] = eta
        o[K_PHI] = phi
        o[K_A] = a_eq
        o[K_B] = b_eq
        o[K_FCX] = Fcx
        o[K_FCY] = Fcy
        o[K_FCZ] = Fcz
        o[K_MCX] = Mx
        o[K_MCY] = My
        o[K_MCZ] = Mz
        o[K_MAX] = Mx * eax + My * eay + Mz * eaz
        o[K_VX] = dvx
        o[K_VY] = dvy
        o[K_VZ] = dvz
        o[K_POWER] = power
        o[K_RX] = rx
        o[K_RY] = ry
        o[K_RZ] = rz
        o[K_T1X] = t1x
        o[K_T1Y] = t1y
        o[K_T1Z] = t1z
        o[K_T2X] = t2x
        o[K_T2Y] = t2y
        o[K_T2Z] = t2z
        o[K_PMAX] = P[_P_PMAX]
        o[K_AREA] = P[_P_AREA]
        b[:] = 0.0
        b[F_X] = rx - wcx
        b[F_Y] = ry - wcy
        b[F_Z] = rz - wcz
        b[F_NX] = nnx
        b[F_NY] = nny
        b[F_NZ] = nnz
        b[F_S] = P[_P_S] * iN
        b[F_U] = P[_P_U] * iN
        b[F_YTRACK] = P[_P_YT] * iN
        b[F_GAMMA] = math.atan2(-side * nny, -nnz)
        b[F_R] = P[_P_R] * iN
        b[F_PEN] = P[_P_DMAX]
        b[F_KW] = P[_P_KW] * iN
        b[F_KR] = P[_P_KR] * iN
        b[F_A] = P[_P_A] * iN
        b[F_B] = P[_P_B] * iN
        b[F_THETA] = P[_P_TH] * iN
        b[F_REGION] = reg
        b[F_GAP] = P[_P_GMIN]
    nrow = npc
    if not have_tread and np.isfinite(tread_gap) and nrow < MAXPTS:
        out[nrow, :] = 0.0
        buf[nrow, :] = 0.0
        buf[nrow, F_REGION] = REGION_TREAD
        buf[nrow, F_GAP] = tread_gap
        nrow += 1
    return nrow


#: the fields of each normal model's tables (``bogiesim.contact.hertz.HertzTable``,
#: ``bogiesim.contact.strips.StripTables`` and ``LocalStripTables``; a test holds them
#: equal): they choose the model (:func:`wheel_contact`, :func:`strip_normal_loads`)
HERTZ_TABLE_FIELDS = ("du", "max_ratio", "lnm", "lnn", "lnr")
ELASTIC_STRIP_TABLE_FIELDS = (
    "scale", "z_max", "c_inf", "k1", "zk", "kscale", "kappa", "eps", "slo"
)  # fmt: skip
LOCAL_STRIP_TABLE_FIELDS = ("kscale", "kappa", "eps", "slo")  # kik_piotrowski's

#: position of the tables among wheel_contact's arguments
_TABLES_ARG = 18
#: wheel_contact's model, by its tables
_contact_of_tables = choose_by_tables(
    _TABLES_ARG,
    {
        HERTZ_TABLE_FIELDS: hertz_wheel_contact,
        ELASTIC_STRIP_TABLE_FIELDS: strip_wheel_contact,
        LOCAL_STRIP_TABLE_FIELDS: strip_wheel_contact,
    },
)
#: the strip loads' model, by its tables (strip_normal_loads' argument at 3)
_strip_loads_of_tables = choose_by_tables(
    3, {ELASTIC_STRIP_TABLE_FIELDS: solve_strips, LOCAL_STRIP_TABLE_FIELDS: local_strips}
)


@jit
def _merge_piece(pc, into, frm):
    """Add piece ``frm``'s accumulators to piece ``into`` (sums add, extremes combine)."""
    for c in range(_P_ROWS):
        if c == _P_DMAX or c == _P_PMAX or c == _P_LMAX or c == _P_QMAX:
            pc[into, c] = max(pc[into, c], pc[frm, c])
        elif c == _P_GMIN:
            pc[into, c] = min(pc[into, c], pc[frm, c])
        elif c != _P_REG:
            pc[into, c] += pc[frm, c]


@jit
def strips_creep_forces(rows, n, creep, mu, gmod, nu, p, ktable, nx, forces):
    """FASTSIM on every loaded strip of ``rows`` (``_strips_kernel`` rows with S_Q, S_L) for
    given creepages ``creep[j] = (xi, eta, phi)``; writes ``forces[j] = (Fx, Fy, Mz)`` in each
    strip's contact-plane axes (Mz about the strip's centre). For the Python face."""
    Qd = np.empty(n)
    for j in range(n):
        Qd[j] = rows[j, S_Q]
    aeq = np.empty(n)
    beq = np.empty(n)
    neq = np.empty(n)
    _equivalent_ellipses(rows, n, Qd, aeq, beq, neq)
    for j in range(n):
        forces[j, 0] = forces[j, 1] = forces[j, 2] = 0.0
        if Qd[j] <= 0.0:
            continue
        c11, c22, c23, _c33 = kalker_coefficients(aeq[j], beq[j], nu, ktable)
        fx, fy, mz = strip_fastsim(
            creep[j, 0], creep[j, 1], creep[j, 2], rows[j, S_L], Qd[j], rows[j, S_W], aeq[j],
            beq[j], neq[j], mu, gmod, c11, c22, c23, int(p[0]), p[1], int(p[2]), nx,
        )  # fmt: skip
        forces[j, 0] = fx
        forces[j, 1] = fy
        forces[j, 2] = mz
