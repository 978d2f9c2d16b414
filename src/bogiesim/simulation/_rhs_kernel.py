"""numba kernel: the right-hand side of the bogie model (docs/dynamics.md).

One function, :func:`rhs_kernel`, computes the state derivative of a bogie (frame and two
wheelsets with their spin bodies) in a track-following reference frame, and fills the
recording arrays with the contact quantities and criteria of the same evaluation, so that
what is recorded is what was integrated.

Frames and signs are those of ``docs/architecture.md``: x forward, y right, z down; roll,
pitch, yaw about x, y, z. The **bogie frame** moves along the track centreline at the
distance ``s = s_start + V t``, turns with the track heading (yaw rate V κ) and is rolled by
the cant angle φ_c. Each wheelset has its own **local track frame** at ``s_i = s + x_i``
(x_i = ±a, semi-wheelbase), which follows the rails under that wheelset; the contact is
solved there and its forces are rotated back into the bogie frame (small angles).

State layout (``NQ`` = 16 positions, then their 16 rates, then the spin rates):
``frame: x y z roll pitch yaw`` (0-5), ``wheelset i: x y z roll yaw`` (6 + 5 i ...).
Spin rates Ω [rad/s] are positive for forward rolling: the angular velocity of a spin body
about the wheelset axle (+y) is -Ω (a wheel rolling toward +x on a rail below it turns
about -y).

Everything here is plain floats and arrays; the Python layer (``bogiesim.simulation.model``)
assembles them. Imports: numpy/numba/math and the other kernels only.
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim._numba import jit
from bogiesim.contact._wheel_contact_kernel import (
    K_A,
    K_ACTIVE,
    K_B,
    K_ETA,
    K_FCX,
    K_FCY,
    K_FCZ,
    K_FX,
    K_FY,
    K_MAX,
    K_MCX,
    K_MCY,
    K_MCZ,
    K_MZ,
    K_N,
    K_PHI,
    K_POWER,
    K_VX,
    K_VY,
    K_VZ,
    K_XI,
    NK,
    cross,
    wheel_contact,
)
from bogiesim.contact.fields import (
    CP_MU_FLANGE,
    F_GAMMA,
    F_GAP,
    F_PEN,
    F_R,
    F_REGION,
    F_S,
    F_U,
    F_X,
    F_YTRACK,
    MAXPTS,
    NCP,
    WR_D,
    WR_INCL,
    WR_R0,
    WR_SIDE,
    WR_YRAIL,
    WR_ZRAIL,
)
from bogiesim.profiles._profile_kernel import profile_eval
from bogiesim.track._track_kernel import track_at
from bogiesim.vehicle._bearing_kernel import ring_bearing_torque

# --- state layout --------------------------------------------------------------------------
NQ = 16  # positions: frame 6 + 2 wheelsets x 5
FRAME = 0  # offset of the frame block: x, y, z, roll, pitch, yaw
WS = (6, 11)  # offsets of the wheelset blocks: x, y, z, roll, yaw
SPIN0 = 2 * NQ  # first spin rate

# --- entries of the parameter vector ``par`` ---------------------------------------------
P_V = 0  # speed [m/s]
P_G = 1  # gravity [m/s^2]
P_S0 = 2  # distance of the bogie centre at t = 0 [m]
P_MF = 3  # frame mass [kg] and inertias [kg m^2]
P_IFX = 4
P_IFY = 5
P_IFZ = 6
P_ZF = 7  # frame centre of mass z in the track frame (negative: above the rail top) [m]
P_MW = 8  # wheelset mass including its two axleboxes [kg]
P_IWX = 9  # wheelset roll and yaw inertia including the axleboxes [kg m^2]
P_IWZ = 10
P_ZW = 11  # wheelset centre z = -r0 [m]
P_XW = 12  # semi-wheelbase a [m]: wheelset 1 at x = +a (leading), wheelset 2 at -a
P_KPX = 13  # primary suspension per axlebox [N/m], [N s/m]
P_KPY = 14
P_KPZ = 15
P_CPX = 16
P_CPY = 17
P_CPZ = 18
P_DP = 19  # primary lateral semi-spacing [m]
P_ZP = 20  # primary z [m]
P_PPRE = 21  # primary vertical preload per axlebox [N]
P_KSX = 22  # secondary suspension per side [N/m], [N s/m]
P_KSY = 23
P_KSZ = 24
P_CSY = 25
P_CSZ = 26
P_DS = 27  # secondary lateral semi-spacing [m]
P_ZS = 28  # secondary z [m]
P_KROLL = 29  # anti-roll bar [N m/rad]
P_CYD = 30  # yaw damper per side [N s/m]
P_DYD = 31  # yaw damper lateral semi-spacing [m]
P_ZYD = 32  # yaw damper z [m]
P_MC = 33  # car-body share carried by this bogie [kg]
P_ZC = 34  # car-body centre of mass z [m]
P_BMU = 35  # free-flange ring bearing: friction coefficient [-]
P_BD = 36  # mean bearing diameter [m]
P_BDRAG = 37  # seal drag torque [N m]
P_BSLIP = 38  # regularisation speed of the Coulomb torque [rad/s]
P_ZBS = 39  # lateral bump-stop z [m]
P_FBO = 40  # yaw damper blow-off force [N]
P_ZREF = 41  # frame z, roll, pitch at which the secondary springs carry exactly the car body
P_RREF = 42
P_PREF = 43
P_CONTACT = 44  # first entry of the contact parameters cpar (bogiesim.contact.fields.CP_*)
NPAR = P_CONTACT + NCP
P_MU_FLANGE = P_CONTACT + CP_MU_FLANGE  # flange friction coefficient (read by the recorder)

# --- recording arrays ---------------------------------------------------------------------
# rec_c[wheelset, side (0 left, 1 right), region (0 tread, 1 flange), C_*]
C_N = 0  # normal force [N]
C_FX = 1  # creep force along t1 (longitudinal) [N]
C_FY = 2  # creep force along t2 (lateral in the contact plane) [N]
C_MZ = 3  # spin moment about the normal [N m]
C_XI = 4  # creepages: longitudinal, lateral [-], spin [1/m]
C_ETA = 5
C_PHI = 6
C_A = 7  # patch semi-axes [m]
C_B = 8
C_PEN = 9  # penetration [m]
C_YTRACK = 10  # lateral position from the (local) track centreline [m]
C_S = 11  # wheel profile coordinate [m]
C_U = 12  # rail profile coordinate [m]
C_GAMMA = 13  # contact angle [rad]
C_POWER = 14  # friction power [W]
C_LEAD = 15  # longitudinal position of the point ahead of the wheel centre [m]
C_TGAMMA = 16  # T-gamma wear number |Fx xi + Fy eta| [N]
C_TX = 17  # total contact force on the wheel in local track axes [N]
C_TY = 18
C_TZ = 19
C_R = 20  # rolling radius [m]
C_VX = 21  # slip velocity of the wheel relative to the rail, local track axes [m/s]
C_VY = 22
C_VZ = 23
NC = 24
# rec_w[wheelset, side, W_*]
W_Y = 0  # lateral force of the wheel on the rail, + toward the field side [N]
W_Q = 1  # vertical force of the wheel on the rail [N]
W_LIFT = 2  # wheel lift: vertical tread gap when the tread is off the rail [m]
NW = 3
# rec_ws[wheelset, S_*]
S_AOA = 0  # yaw relative to the local track tangent [rad] (+ nose toward +y)
S_YREL = 1  # lateral displacement relative to the local track centreline [m]
S_H = 2  # lateral force of the wheelset on the track (track-shifting force), +y [N]
S_FX = 3  # sum of longitudinal contact forces on the wheelset, track axes [N]
S_MZ = 4  # yaw moment of the contact forces about the bogie centre [N m]
NS = 5
# rec_g[G_*]
G_S = 0  # distance of the bogie centre [m]
G_KAPPA = 1  # curvature at the bogie centre [1/m]
G_PHI = 2  # cant angle at the bogie centre [rad]
G_POWER = 3  # total friction power [W]
G_RESIST = 4  # running resistance = friction power / V [N]
G_FX = 5  # sum of the contact forces on the bogie, bogie-frame axes [N]
G_FY = 6
G_MZ = 7  # their yaw moment about the bogie centre [N m]
NG = 8


@jit
def _bump_force(d, bs_d, bs_f):
    """Lateral bump-stop force [N] for the deflection d [m], odd in d.

    ``bs_d`` [m] ascending positive deflections with forces ``bs_f`` [N] (first entry the
    clearance with zero force); linear between points, extrapolated with the last slope.
    """
    x = abs(d)
    n = bs_d.shape[0]
    if x <= bs_d[0]:
        return 0.0
    i = 0
    while i < n - 2 and x > bs_d[i + 1]:
        i += 1
    f = bs_f[i] + (bs_f[i + 1] - bs_f[i]) * (x - bs_d[i]) / (bs_d[i + 1] - bs_d[i])
    return f if d > 0.0 else -f


@jit
def datum_gap(rail, wr, y_ws, z_ws, roll):
    """Vertical gap [m] between the wheel's tread-datum circle (s = 0, radius r0) and the
    rail below it, on the rail's own vertical (> 0: the tread is off the rail).

    The lowest point of the datum circle, rolled with the wheelset (the yaw moves it by
    second-order amounts only), in the rail frame of ``bogiesim.contact._search_kernel``.
    """
    side = wr[WR_SIDE]
    cr, sr = math.cos(roll), math.sin(roll)
    py = side * wr[WR_D]
    pz = wr[WR_R0]
    qy = py * cr - pz * sr
    qz = py * sr + pz * cr
    yl = side * (y_ws + qy) - wr[WR_YRAIL]
    zl = (z_ws - wr[WR_R0] + qz) - wr[WR_ZRAIL]
    ce, se = math.cos(wr[WR_INCL]), math.sin(wr[WR_INCL])
    u = yl * ce - zl * se
    hp = yl * se + zl * ce
    hr, _d, _dd = profile_eval(rail.x0, rail.dx, rail.f, rail.df, rail.ddf, u)
    return hr - hp


@jit
def rhs_kernel(
    t,
    y,
    dydt,
    rec_c,
    rec_w,
    rec_ws,
    rec_g,
    par,
    spin_inertia,
    spin_of,
    rings,
    track,
    wheel,
    rail,
    wr,
    htable,
    ktable,
    creep_p,
    bs_d,
    bs_f,
    buf,
):
    """State derivative ``dydt`` of the bogie at time t [s]; fills the recording arrays.

    Parameters
    ----------
    t : float
        Time [s]; the bogie centre is at ``s = par[P_S0] + V t``.
    y, dydt : float64[n]
        State (layout in the module docstring) and its derivative (output).
    rec_c, rec_w, rec_ws, rec_g : float64 arrays
        Recording arrays (shapes ``[2,2,2,NC]``, ``[2,2,NW]``, ``[2,NS]``, ``[NG]``), output.
    par : float64[NPAR]
        Model parameters (``P_*``).
    spin_inertia : float64[nspin]
        Spin inertia of each spin body [kg m^2].
    spin_of : int64[2, 2, 2]
        Spin body of (wheelset, side 0 left / 1 right, region 0 tread / 1 flange).
    rings : int64[nring, 4]
        Free flange rings: (ring spin index, tread spin index, wheelset, side).
    track : TrackTable
        Track geometry table (``bogiesim.track``).
    wheel, rail : ProfileTable
        Wheel and rail profile tables.
    wr : float64[2, NWR]
        Assembly vectors of the left and right wheel/rail pairs.
    htable : HertzTable
        Hertz coefficient table (``bogiesim.contact.hertz``).
    ktable : float64 array
        Kalker coefficient table (``bogiesim.contact.kalker``).
    creep_p : float64[2, np]
        Creep model parameters of the tread and flange regions.
    bs_d, bs_f : float64 arrays
        Lateral bump-stop characteristic (deflection [m], force [N]).
    buf : float64[MAXPTS, NFIELDS]
        Work array for the contact search.

    Notes
    -----
    Equations (small rotations, bogie frame with angular velocity Ω = V κ about z):
    m r̈ = F + m g_c - m a_O - m Ω̇ × r - 2 m Ω × ṙ, with g_c = g (0, sin φ_c, cos φ_c) the
    gravity and a_O = V² κ (0, cos φ_c, -sin φ_c) the centripetal acceleration of the frame
    origin; I θ̈ = M - I Ω̇ e_z for yaw. The wheelset gets the gyroscopic moments of its spin
    bodies: roll I_x φ̈ = M_x - Σ I_k Ω_k (ψ̇ + V κ), yaw I_z ψ̈ = M_z + Σ I_k Ω_k φ̇ (angular
    momentum -I_k Ω_k e_y turned by the yaw rate ψ̇ + Vκ and the roll rate φ̇); spin bodies
    I_k Ω̇_k = -(M · e_axle) + bearing torques. Contact forces act at the contact points
    themselves: for a flange point x_F ahead of the wheel centre the axial moment contains
    the paper's M_Z = Q x_F (Eq. 25), which turns a free flange against the rolling
    direction; creepages are those of Kalker (slip of the wheel material point relative to
    the rail material point over V, docs/architecture.md).
    """
    V = par[P_V]
    g = par[P_G]
    s = par[P_S0] + V * t
    kap0, dkap0, phc0, dphc0, _l0, _dl0, _v0, _dv0 = track_at(track, s)
    cphi = math.cos(phc0)
    sphi = math.sin(phc0)
    # apparent accelerations in the bogie frame (gravity minus centripetal of the origin)
    gy = g * sphi - V * V * kap0 * cphi
    gz = g * cphi + V * V * kap0 * sphi
    om = V * kap0  # yaw rate of the bogie frame [rad/s]
    omd = V * V * dkap0  # its derivative [rad/s^2]

    n = y.shape[0]
    kout = np.empty((MAXPTS, NK))  # per-point forces of one wheel (wheel_contact)
    for i in range(n):
        dydt[i] = 0.0
    for i in range(NQ):
        dydt[i] = y[NQ + i]
    rec_c[:, :, :, :] = 0.0
    rec_w[:, :, :] = 0.0
    rec_ws[:, :] = 0.0
    rec_g[:] = 0.0
    rec_g[G_S] = s
    rec_g[G_KAPPA] = kap0
    rec_g[G_PHI] = phc0

    # generalised forces, accumulated in the bogie frame
    # frame: Fx Fy Fz Mx My Mz ; wheelsets: Fx Fy Fz Mx Mz ; spins: torques
    ffx = ffy = ffz = fmx = fmy = fmz = 0.0
    wfx0 = wfy0 = wfz0 = wmx0 = wmz0 = 0.0
    wfx1 = wfy1 = wfz1 = wmx1 = wmz1 = 0.0
    nspin = n - SPIN0
    # spin torques accumulate directly in dydt (divided by inertia at the end)

    zf = par[P_ZF]
    zw = par[P_ZW]
    xf = y[FRAME + 0]
    yf = y[FRAME + 1]
    zfr = y[FRAME + 2]
    rf = y[FRAME + 3]
    pf = y[FRAME + 4]
    wf = y[FRAME + 5]
    vxf = y[NQ + FRAME + 0]
    vyf = y[NQ + FRAME + 1]
    vzf = y[NQ + FRAME + 2]
    vrf = y[NQ + FRAME + 3]
    vpf = y[NQ + FRAME + 4]
    vwf = y[NQ + FRAME + 5]

    total_power = 0.0
    total_fx = 0.0
    total_fy = 0.0
    total_mz = 0.0

    for iw in range(2):
        o = WS[iw]
        xi_pos = par[P_XW] if iw == 0 else -par[P_XW]
        xw = y[o + 0]
        yw = y[o + 1]
        zww = y[o + 2]
        rw = y[o + 3]
        ww = y[o + 4]
        vxw = y[NQ + o + 0]
        vyw = y[NQ + o + 1]
        vzw = y[NQ + o + 2]
        vrw = y[NQ + o + 3]
        vww = y[NQ + o + 4]

        # ---- primary suspension: two axleboxes, frame point p = (x_i, ±d, z_p) ----------
        wfx = wfy = wfz = wmx = wmz = 0.0
        for side in range(2):
            sg = -1.0 if side == 0 else 1.0
            py_ = sg * par[P_DP]
            # arms from the centres of mass
            awx, awy, awz = 0.0, py_, par[P_ZP] - zw
            afx, afy, afz = xi_pos, py_, par[P_ZP] - zf
            # displacement of the point on the wheelset (rotation roll, 0, yaw)
            cx, cy_, cz = cross(rw, 0.0, ww, awx, awy, awz)
            ux_w, uy_w, uz_w = xw + cx, yw + cy_, zww + cz
            cx, cy_, cz = cross(vrw, 0.0, vww, awx, awy, awz)
            vx_w, vy_w, vz_w = vxw + cx, vyw + cy_, vzw + cz
            cx, cy_, cz = cross(rf, pf, wf, afx, afy, afz)
            ux_f, uy_f, uz_f = xf + cx, yf + cy_, zfr + cz
            cx, cy_, cz = cross(vrf, vpf, vwf, afx, afy, afz)
            vx_f, vy_f, vz_f = vxf + cx, vyf + cy_, vzf + cz
            fx = -par[P_KPX] * (ux_w - ux_f) - par[P_CPX] * (vx_w - vx_f)
            fy = -par[P_KPY] * (uy_w - uy_f) - par[P_CPY] * (vy_w - vy_f)
            fz = -par[P_KPZ] * (uz_w - uz_f) - par[P_CPZ] * (vz_w - vz_f) + par[P_PPRE]
            # on the wheelset
            mx, my, mz = cross(awx, awy, awz, fx, fy, fz)
            wfx += fx
            wfy += fy
            wfz += fz
            wmx += mx
            wmz += mz
            # reaction on the frame
            mx, my, mz = cross(afx, afy, afz, -fx, -fy, -fz)
            ffx -= fx
            ffy -= fy
            ffz -= fz
            fmx += mx
            fmy += my
            fmz += mz

        # ---- local track frame under this wheelset ----------------------------------------
        si = s + xi_pos
        kap1, dkap1, phc1, dphc1, lat1, dlat1, vert1, dvert1 = track_at(track, si)
        # centreline offset and heading at x_i relative to the bogie frame (κ linear on [s, s_i])
        yc = xi_pos * xi_pos * (2.0 * kap0 + kap1) / 6.0
        dyc = V * xi_pos * xi_pos * (2.0 * dkap0 + dkap1) / 6.0
        dth = xi_pos * (kap0 + kap1) / 2.0  # heading of the local track minus the bogie frame
        dph = phc1 - phc0  # cant angle difference
        yl = yw - yc - lat1
        vyl = vyw - dyc - V * dlat1
        zl = zww - vert1
        vzl = vzw - V * dvert1
        rl = rw - dph
        vrl = vrw - V * (dphc1 - dphc0)
        wl = ww - dth
        vwl = vww - V * (kap1 - kap0)
        # axle direction in local track axes (roll about x, then yaw about z)
        cr, sr = math.cos(rl), math.sin(rl)
        cyw, syw = math.cos(wl), math.sin(wl)
        eax, eay, eaz = -cr * syw, cr * cyw, sr
        rec_ws[iw, S_AOA] = wl
        rec_ws[iw, S_YREL] = yl

        lfx = lfy = lfz = lmx = lmy = lmz = 0.0  # contact loads on the wheelset, local axes
        for side in range(2):
            sg = -1.0 if side == 0 else 1.0
            wrs = wr[side]
            # contact points and their forces: the per-point physics shared with the
            # flange-contact rig (bogiesim.contact._wheel_contact_kernel.wheel_contact)
            npts = wheel_contact(
                wheel, rail, wrs, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl,
                y[SPIN0 + spin_of[iw, side, 0]], y[SPIN0 + spin_of[iw, side, 1]], V, kap1,
                par[P_CONTACT : P_CONTACT + NCP], htable, ktable, creep_p, buf, kout,
            )  # fmt: skip
            tread_gap = 1.0
            have_tread = False
            tread_touch = False
            wy = wz = 0.0
            for k in range(npts):
                reg = int(buf[k, F_REGION])
                if reg == 0:
                    have_tread = True
                    if buf[k, F_GAP] < tread_gap:
                        tread_gap = buf[k, F_GAP]
                o = kout[k]
                if o[K_ACTIVE] == 0.0:
                    continue
                if reg == 0:
                    tread_touch = True
                # the axial part of the moment drives the spin body this point belongs to
                ma = o[K_MAX]
                dydt[SPIN0 + spin_of[iw, side, reg]] -= ma
                lfx += o[K_FCX]
                lfy += o[K_FCY]
                lfz += o[K_FCZ]
                lmx += o[K_MCX] - ma * eax
                lmy += o[K_MCY] - ma * eay
                lmz += o[K_MCZ] - ma * eaz
                total_power += o[K_POWER]
                wy += o[K_FCY]
                wz += o[K_FCZ]
                rc = rec_c[iw, side, reg]
                if o[K_N] > rc[C_N]:  # the geometry of the region's most loaded point
                    rc[C_XI] = o[K_XI]
                    rc[C_ETA] = o[K_ETA]
                    rc[C_PHI] = o[K_PHI]
                    rc[C_A] = o[K_A]
                    rc[C_B] = o[K_B]
                    rc[C_PEN] = buf[k, F_PEN]
                    rc[C_YTRACK] = buf[k, F_YTRACK]
                    rc[C_S] = buf[k, F_S]
                    rc[C_U] = buf[k, F_U]
                    rc[C_GAMMA] = buf[k, F_GAMMA]
                    rc[C_LEAD] = buf[k, F_X]
                    rc[C_R] = buf[k, F_R]
                    rc[C_VX] = o[K_VX]
                    rc[C_VY] = o[K_VY]
                    rc[C_VZ] = o[K_VZ]
                rc[C_N] += o[K_N]
                rc[C_FX] += o[K_FX]
                rc[C_FY] += o[K_FY]
                rc[C_MZ] += o[K_MZ]
                rc[C_POWER] += o[K_POWER]
                rc[C_TGAMMA] += abs(o[K_FX] * o[K_XI] + o[K_FY] * o[K_ETA])
                rc[C_TX] += o[K_FCX]
                rc[C_TY] += o[K_FCY]
                rc[C_TZ] += o[K_FCZ]
            rw_ = rec_w[iw, side]
            rw_[W_Y] = -sg * wy
            rw_[W_Q] = -wz
            # wheel lift: 0 while the tread touches; else the tread's smallest gap, or the
            # gap at the tread datum when the gap has no minimum on the tread
            if tread_touch:
                lift = 0.0
            elif have_tread:
                lift = tread_gap
            else:
                lift = datum_gap(rail, wrs, yl, zl, rl)
            rw_[W_LIFT] = lift if lift > 0.0 else 0.0
        rec_ws[iw, S_H] = -lfy
        rec_ws[iw, S_FX] = lfx
        # contact loads from the local track axes into the bogie frame: rotation by the cant
        # difference dph about x and the heading difference dth about z (small angles); the
        # moment about the axle went to the spin bodies
        bfx = lfx - dth * lfy
        bfy = lfy + dth * lfx - dph * lfz
        bfz = lfz + dph * lfy
        bmx = lmx - dth * lmy
        bmz = lmz + dph * lmy
        total_fx += bfx
        total_fy += bfy
        # yaw moment of the contact loads about the bogie centre (for the power balance)
        total_mz += bmz + xi_pos * bfy - yw * bfx
        rec_ws[iw, S_MZ] = bmz + xi_pos * bfy - yw * bfx
        wfx += bfx
        wfy += bfy
        wfz += bfz
        wmx += bmx
        wmz += bmz
        if iw == 0:
            wfx0, wfy0, wfz0, wmx0, wmz0 = wfx, wfy, wfz, wmx, wmz
        else:
            wfx1, wfy1, wfz1, wmx1, wmz1 = wfx, wfy, wfz, wmx, wmz

    # ---- free flange rings: bearing friction torque between ring and tread ----------------
    for j in range(rings.shape[0]):
        kr = rings[j, 0]
        kt = rings[j, 1]
        load = rec_c[rings[j, 2], rings[j, 3], 1, C_N]
        dom = y[SPIN0 + kr] - y[SPIN0 + kt]
        torque = ring_bearing_torque(dom, load, par[P_BMU], par[P_BD], par[P_BDRAG], par[P_BSLIP])
        dydt[SPIN0 + kr] += torque
        dydt[SPIN0 + kt] -= torque

    # ---- secondary suspension: frame to the car-body share (follows the track) ------------
    mc = par[P_MC]
    # quasi-static car-body load, split over the two sides with the roll load transfer
    cfy = mc * gy
    cfz = mc * gz
    dfz = -(par[P_ZC] - par[P_ZS]) * cfy / (2.0 * par[P_DS])
    # the car body follows the track; vertically it sits where it carries exactly its load
    # in the static equilibrium (frame z, roll, pitch references)
    dzf = zfr - par[P_ZREF]
    drf = rf - par[P_RREF]
    dpf = pf - par[P_PREF]
    for side in range(2):
        sg = -1.0 if side == 0 else 1.0
        afx, afy, afz = 0.0, sg * par[P_DS], par[P_ZS] - zf
        cx, cy_, cz = cross(drf, dpf, wf, afx, afy, afz)
        ux, uy, uz = xf + cx, yf + cy_, dzf + cz
        cx, cy_, cz = cross(vrf, vpf, vwf, afx, afy, afz)
        vy, vz = vyf + cy_, vzf + cz  # no longitudinal secondary damper
        fx = -par[P_KSX] * ux
        fy = 0.5 * cfy - par[P_KSY] * uy - par[P_CSY] * vy
        fz = 0.5 * cfz + sg * dfz - par[P_KSZ] * uz - par[P_CSZ] * vz
        mx, my, mz = cross(afx, afy, afz, fx, fy, fz)
        ffx += fx
        ffy += fy
        ffz += fz
        fmx += mx
        fmy += my
        fmz += mz
        # yaw damper (longitudinal)
        afx, afy, afz = 0.0, sg * par[P_DYD], par[P_ZYD] - zf
        cx, cy_, cz = cross(vrf, vpf, vwf, afx, afy, afz)
        # linear, limited smoothly to the blow-off force: F = -F_b tanh(c v / F_b)
        fx = -par[P_FBO] * math.tanh(par[P_CYD] * (vxf + cx) / par[P_FBO])
        mx, my, mz = cross(afx, afy, afz, fx, 0.0, 0.0)
        ffx += fx
        fmx += mx
        fmy += my
        fmz += mz
    # lateral bump stop at its height, anti-roll bar
    afz = par[P_ZBS] - zf
    ub = yf - rf * afz
    fy = -_bump_force(ub, bs_d, bs_f)
    ffy += fy
    fmx += -afz * fy
    fmx += -par[P_KROLL] * drf

    # ---- equations of motion ------------------------------------------------------------
    mf = par[P_MF]
    dydt[NQ + FRAME + 0] = (ffx + 2.0 * mf * om * vyf) / mf
    dydt[NQ + FRAME + 1] = (ffy + mf * gy - 2.0 * mf * om * vxf) / mf
    dydt[NQ + FRAME + 2] = (ffz + mf * gz) / mf
    dydt[NQ + FRAME + 3] = fmx / par[P_IFX]
    dydt[NQ + FRAME + 4] = fmy / par[P_IFY]
    dydt[NQ + FRAME + 5] = fmz / par[P_IFZ] - omd
    mw = par[P_MW]
    for iw in range(2):
        o = WS[iw]
        xi_pos = par[P_XW] if iw == 0 else -par[P_XW]
        if iw == 0:
            fx, fy, fz, mx, mz = wfx0, wfy0, wfz0, wmx0, wmz0
        else:
            fx, fy, fz, mx, mz = wfx1, wfy1, wfz1, wmx1, wmz1
        # angular momentum of the spin bodies of this wheelset: Σ I_k Ω_k
        hspin = 0.0
        for k in range(nspin):
            used = False
            for side in range(2):
                for reg in range(2):
                    if spin_of[iw, side, reg] == k:
                        used = True
            if used:
                hspin += spin_inertia[k] * y[SPIN0 + k]
        vxw = y[NQ + o + 0]
        vyw = y[NQ + o + 1]
        dydt[NQ + o + 0] = (fx + 2.0 * mw * om * vyw) / mw
        dydt[NQ + o + 1] = (fy + mw * gy - mw * omd * xi_pos - 2.0 * mw * om * vxw) / mw
        dydt[NQ + o + 2] = (fz + mw * gz) / mw
        dydt[NQ + o + 3] = (mx - hspin * (y[NQ + o + 4] + om)) / par[P_IWX]
        dydt[NQ + o + 4] = (mz + hspin * y[NQ + o + 3]) / par[P_IWZ] - omd
    for k in range(nspin):
        dydt[SPIN0 + k] /= spin_inertia[k]

    rec_g[G_POWER] = total_power
    rec_g[G_RESIST] = total_power / V
    rec_g[G_FX] = total_fx
    rec_g[G_FY] = total_fy
    rec_g[G_MZ] = total_mz
