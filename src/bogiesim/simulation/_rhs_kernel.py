"""numba kernel: the right-hand side of a vehicle given as bodies and elements (docs/dynamics.md).

One function, :func:`rhs_kernel`, computes the state derivative of any vehicle described by
the tables of :mod:`bogiesim.vehicle.fields` (bodies, spring-damper elements, wheelset
contacts, spin bodies, force tables) and fills the recording arrays with the contact
quantities and criteria of the same evaluation, so that what is recorded is what was
integrated. The paper's single bogie and the full vehicle (car body on two bogies) are two
sets of tables for this one function.

Frames and signs are those of ``docs/architecture.md``: x forward, y right, z down; roll,
pitch, yaw about x, y, z. Every body has a **trajectory frame** at ``s_b = s + frame_x``
(s = ``s_start + V t``, the vehicle reference's distance) that follows the track centreline,
turns with its heading (yaw rate V κ(s_b)) and is rolled by its cant φ(s_b); the body's
degrees of freedom are small displacements and rotations relative to it. A spring-damper
between bodies in different frames transforms one frame into the other
(:func:`frame_offset`). A wheelset's contact is solved in the **local track frame** under
the wheelset (at ``s_b + cg_x``); for a wheelset at its own frame's origin that frame is the
wheelset's own (the full vehicle), for one off it (the single bogie's wheelsets at ±a in the
bogie's frame) the centreline offset, heading and cant differences are applied as before the
data-driven model (:func:`local_track`).

State layout (built by ``bogiesim.vehicle.assembly``): the free positions of every body in
body order (``bodies["dof"]`` holds their indices), then their rates (+nq), then the spin
rates. Spin rates Ω [rad/s] are positive for forward rolling: the angular velocity of a spin
body about the wheelset axle (+y) is -Ω (a wheel rolling toward +x on a rail below it turns
about -y).

Everything here is plain floats and arrays; the Python layer (``bogiesim.simulation.model``)
assembles them. Imports: numpy/numba/math, the table constants and the other kernels only.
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
from bogiesim.track._track_kernel import heading_at, track_at
from bogiesim.vehicle._bearing_kernel import ring_bearing_torque
from bogiesim.vehicle.fields import KIND_TRACK, LAW_BLOW_OFF, LAW_TABLE

# --- entries of the parameter vector ``par`` ---------------------------------------------
P_V = 0  # speed [m/s]
P_G = 1  # gravity [m/s^2]
P_S0 = 2  # distance of the vehicle reference at t = 0 [m]
P_CONTACT = 3  # first entry of the contact parameters cpar (bogiesim.contact.fields.CP_*)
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
S_MZ = 4  # yaw moment of the contact forces about the origin of the wheelset's frame [N m]
NS = 5
# rec_g[G_*]
G_S = 0  # distance of the vehicle reference [m]
G_KAPPA = 1  # curvature there [1/m]
G_PHI = 2  # cant angle there [rad]
G_POWER = 3  # total friction power [W]
G_RESIST = 4  # running resistance = friction power / V [N]
G_FX = 5  # sum of the contact forces on the vehicle, each in its wheelset's frame axes [N]
G_FY = 6
G_MZ = 7  # sum of their yaw moments about the origins of the wheelsets' frames [N m]
G_TRACTION = 8  # power the trajectory frames put in: -V Σ (F_x + κ M_z) over wheelsets [W]
NG = 9
# rec_b[body, B_*]
B_S = 0  # distance of the body's trajectory frame [m]
B_KAPPA = 1  # curvature there [1/m]
B_PHI = 2  # cant angle there [rad]
B_FX = 3  # specific force on the body: the element and contact forces over the mass,
B_FY = 4  # in its frame axes [m/s^2] (what an accelerometer at its centre of mass reads,
B_FZ = 5  # gravity excluded)
NB = 6

# --- per-body trajectory-frame quantities (work array fr[body, T_*]) ----------------------
T_S = 0  # distance [m]
T_KAPPA = 1  # curvature [1/m] and its derivative [1/m^2]
T_DKAPPA = 2
T_PHI = 3  # cant angle [rad] and its derivative [rad/m]
T_DPHI = 4
T_LAT = 5  # lateral and vertical irregularity [m] and their derivatives [-]
T_DLAT = 6
T_VERT = 7
T_DVERT = 8
T_HEADING = 9  # heading [rad] and lateral offset [m] of the centreline (heading_at)
T_OFFSET = 10
T_GY = 11  # gravity minus the centripetal acceleration of the frame origin, frame axes
T_GZ = 12  # [m/s^2]
NT = 13

# --- frame offset (out[R_*] of frame_offset) ----------------------------------------------
R_D = 0  # origin of frame b in frame a, less its straight-track position (3) [m]
R_OM = 3  # rotation of frame b relative to frame a, in a's axes (3) [rad]
R_DD = 6  # their rates (3 + 3) [m/s], [rad/s]
R_OMD = 9
NR = 12


@jit
def frame_state(track, s, V, g, out):
    """Track quantities of a trajectory frame at distance ``s`` [m] into ``out[T_*]``.

    Curvature, cant and irregularities (``track_at``), heading and offset (``heading_at``),
    and the apparent gravity in the frame's axes, g_y = g sin φ - V² κ cos φ and
    g_z = g cos φ + V² κ sin φ (gravity minus the centripetal acceleration V² κ of the
    frame's origin, which points toward +y in the horizontal plane).
    """
    kap, dkap, phi, dphi, lat, dlat, vert, dvert = track_at(track, s)
    heading, offset = heading_at(track, s)
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    out[T_S] = s
    out[T_KAPPA] = kap
    out[T_DKAPPA] = dkap
    out[T_PHI] = phi
    out[T_DPHI] = dphi
    out[T_LAT] = lat
    out[T_DLAT] = dlat
    out[T_VERT] = vert
    out[T_DVERT] = dvert
    out[T_HEADING] = heading
    out[T_OFFSET] = offset
    out[T_GY] = g * sphi - V * V * kap * cphi
    out[T_GZ] = g * cphi + V * V * kap * sphi


@jit
def frame_offset(fa, fb, V, out):
    """Position and rotation of trajectory frame b in frame a, with their rates, into
    ``out[R_*]`` (``fa``, ``fb``: the frames' ``T_*`` rows).

    With Δs = s_b - s_a, the heading difference Δθ = θ_b - θ_a, the centreline's offset at
    s_b from the tangent at s_a, Y = Y(s_b) - Y(s_a) - θ_a Δs (``heading_at``: exact for the
    tabulated curvature), and frame a rolled by its cant φ_a:

    - origin of b in a's axes, less its straight-track position (Δs, 0, 0):
      d = (-Δs Δθ²/6, Y cos φ_a, -Y sin φ_a) (the chord of a curve is shorter than its arc
      by Δs Δθ²/6 for constant curvature; the centreline offset lies in the horizontal
      plane, which frame a's cant tilts);
    - rotation of b relative to a: ω = (φ_b - φ_a, Δθ sin φ_a, Δθ cos φ_a) (the heading turns
      about the vertical, which in a's axes is (0, sin φ_a, cos φ_a));
    - their time derivatives at speed V (d/dt = V d/ds, both frames moving).

    Each component to its leading order in the small relative quantities Δθ, φ_b - φ_a, Y,
    exact in the common cant φ_a and for the tabulated curvature. Against the exact plane
    geometry of a circle the lateral offset errs by Δs (κΔs)³/24 and the longitudinal by
    Δs (κΔs)⁴/120: 22 µm and 0.2 µm for the full vehicle's 9.5 m from car body to bogie at
    R = 250 m (``tests/vehicle/test_frames.py`` measures the orders). Applied to a point, the
    rotation is first order: a spring-damper takes as its body a the body with the large
    displacement (the car body, 0.13-0.18 m off its centreline in R = 250 m), whose
    displacement is not turned.
    """
    ds = fb[T_S] - fa[T_S]
    dth = fb[T_HEADING] - fa[T_HEADING]
    yoff = fb[T_OFFSET] - fa[T_OFFSET] - fa[T_HEADING] * ds
    ca = math.cos(fa[T_PHI])
    sa = math.sin(fa[T_PHI])
    # rates: d(Δθ)/dt = V (κ_b - κ_a), dY/dt = V (Δθ - κ_a Δs), dφ_a/dt = V φ'_a
    ddth = V * (fb[T_KAPPA] - fa[T_KAPPA])
    dyoff = V * (dth - fa[T_KAPPA] * ds)
    dphia = V * fa[T_DPHI]
    out[R_D + 0] = -ds * dth * dth / 6.0
    out[R_D + 1] = yoff * ca
    out[R_D + 2] = -yoff * sa
    out[R_OM + 0] = fb[T_PHI] - fa[T_PHI]
    out[R_OM + 1] = dth * sa
    out[R_OM + 2] = dth * ca
    out[R_DD + 0] = -ds * dth * ddth / 3.0
    out[R_DD + 1] = dyoff * ca - yoff * sa * dphia
    out[R_DD + 2] = -dyoff * sa - yoff * ca * dphia
    out[R_OMD + 0] = V * (fb[T_DPHI] - fa[T_DPHI])
    out[R_OMD + 1] = ddth * sa + dth * ca * dphia
    out[R_OMD + 2] = ddth * ca - dth * sa * dphia


@jit
def table_force(tables, start, n, d):
    """Odd force of a force table [N] at the deflection d [m]: 0 within the first row's
    deflection (the clearance), linear between rows, extrapolated with the last slope,
    opposite in sign to d (rows ``start .. start + n - 1`` of ``tables``)."""
    x = abs(d)
    dd = tables["deflection"]
    ff = tables["force"]
    if x <= dd[start]:
        return 0.0
    i = start
    last = start + n - 2
    while i < last and x > dd[i + 1]:
        i += 1
    f = ff[i] + (ff[i + 1] - ff[i]) * (x - dd[i]) / (dd[i + 1] - dd[i])
    return -f if d > 0.0 else f


@jit
def local_track(fw, fl, x, V):
    """The local track frame under a wheelset that sits ``x`` ahead of its frame's origin,
    relative to that frame (``fw``: the wheelset frame's ``T_*`` row, ``fl``: the local
    track's): centreline offset yc and its rate, heading difference dth and its rate, cant
    difference dph and its rate.

    The local frame is the wheelset's frame shifted laterally by yc and turned by dth
    (about z) and dph (about x) about the wheelset's centre, with yc = x² (2κ(s) + κ(s+x))/6
    and dth = x (κ(s) + κ(s+x))/2: the small-angle composition of poses of the bogie model
    before the data-driven one, kept as it was so that the single bogie gives its results.
    Exact (to small angles) for κ linear over [s, s+x], i.e. within a section; across a
    section end it misses up to x³ Δκ'/6 of offset (10 µm at the single bogie's wheelsets,
    a = 1.28 m, entering curve_R250's transition), and it leaves out the lateral shift
    r0 Δφ of a wheelset centre turned by the cant difference about the rail level (0.9 mm
    in curve_R250's cant run-out). A wheelset in its own frame (x = 0, the full vehicle)
    needs none of it: its contact is solved in its own frame, and the elements to its bogie
    transform frames exactly for the tabulated curvature (:func:`frame_offset`).
    """
    if x == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    k0, k1 = fw[T_KAPPA], fl[T_KAPPA]
    yc = x * x * (2.0 * k0 + k1) / 6.0
    dyc = V * x * x * (2.0 * fw[T_DKAPPA] + fl[T_DKAPPA]) / 6.0
    dth = x * (k0 + k1) / 2.0
    ddth = V * (k1 - k0)
    dph = fl[T_PHI] - fw[T_PHI]
    ddph = V * (fl[T_DPHI] - fw[T_DPHI])
    return yc, dyc, dth, ddth, dph, ddph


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
def _springs(springs, tables, bodies, fr, pos, vel, frc, V, rel):
    """Forces and moments of every spring-damper element on its two bodies, added to
    ``frc[body, 0:6]`` (force and moment about the centre of mass, in the body's frame axes).

    Element j joins bodies a and b at one point (``arm_a`` from a's centre of mass in a's
    axes, ``arm_b`` from b's in b's). The deflection u is the displacement of the point on
    a minus that of the point on b, both in a's axes (small rotations: r + θ × arm; frame b
    transformed into a by :func:`frame_offset` when the two frames differ), its rate w
    likewise; the force on a is F = -k u - D(w) + preload + carried load (+ the force table
    on its axis), with D(w) = c w (linear, table) or F_b tanh(c w / F_b) (blow-off); the
    rotational part M = -k_r Δθ - c_r Δθ̇ on the relative rotation. b gets -F and -M (turned
    into its own axes). ``rel``: work array of NR or more entries (frame b in frame a).
    """
    # the tables' columns, once (a field view per access inside the loop costs more)
    col_a, col_b, arm_a, arm_b = springs["a"], springs["b"], springs["arm_a"], springs["arm_b"]
    col_k, col_c, col_law, col_bo = springs["k"], springs["c"], springs["law"], springs["blow_off"]
    col_f0, col_m, col_kr, col_cr = (
        springs["preload"],
        springs["carried"],
        springs["kr"],
        springs["cr"],
    )
    col_follows = springs["follows"]
    frame_x, cg = bodies["frame_x"], bodies["cg"]
    for j in range(springs.shape[0]):
        a = col_a[j]
        b = col_b[j]
        rax, ray, raz = arm_a[j, 0], arm_a[j, 1], arm_a[j, 2]
        rbx, rby, rbz = arm_b[j, 0], arm_b[j, 1], arm_b[j, 2]
        cx, cy, cz = cross(pos[a, 3], pos[a, 4], pos[a, 5], rax, ray, raz)
        uax, uay, uaz = pos[a, 0] + cx, pos[a, 1] + cy, pos[a, 2] + cz
        cx, cy, cz = cross(vel[a, 3], vel[a, 4], vel[a, 5], rax, ray, raz)
        vax, vay, vaz = vel[a, 0] + cx, vel[a, 1] + cy, vel[a, 2] + cz
        cx, cy, cz = cross(pos[b, 3], pos[b, 4], pos[b, 5], rbx, rby, rbz)
        ubx, uby, ubz = pos[b, 0] + cx, pos[b, 1] + cy, pos[b, 2] + cz
        cx, cy, cz = cross(vel[b, 3], vel[b, 4], vel[b, 5], rbx, rby, rbz)
        vbx, vby, vbz = vel[b, 0] + cx, vel[b, 1] + cy, vel[b, 2] + cz
        # b's rotation and rate, in a's axes
        tbx, tby, tbz = pos[b, 3], pos[b, 4], pos[b, 5]
        wbx, wby, wbz = vel[b, 3], vel[b, 4], vel[b, 5]
        moved = frame_x[a] != frame_x[b]
        if moved:
            frame_offset(fr[a], fr[b], V, rel)
            # the point's nominal position in b's frame turns with b's frame
            px = cg[b, 0] + rbx
            py = cg[b, 1] + rby
            pz = cg[b, 2] + rbz
            cx, cy, cz = cross(rel[R_OM], rel[R_OM + 1], rel[R_OM + 2], px, py, pz)
            ubx += rel[R_D] + cx
            uby += rel[R_D + 1] + cy
            ubz += rel[R_D + 2] + cz
            cx, cy, cz = cross(rel[R_OMD], rel[R_OMD + 1], rel[R_OMD + 2], px, py, pz)
            vbx += rel[R_DD] + cx
            vby += rel[R_DD + 1] + cy
            vbz += rel[R_DD + 2] + cz
            tbx += rel[R_OM]
            tby += rel[R_OM + 1]
            tbz += rel[R_OM + 2]
            wbx += rel[R_OMD]
            wby += rel[R_OMD + 1]
            wbz += rel[R_OMD + 2]
        k0, k1, k2 = col_k[j, 0], col_k[j, 1], col_k[j, 2]
        c0, c1, c2 = col_c[j, 0], col_c[j, 1], col_c[j, 2]
        dx, dy, dz = uax - ubx, uay - uby, uaz - ubz
        wx, wy, wz = vax - vbx, vay - vby, vaz - vbz
        law = col_law[j]
        if law == LAW_BLOW_OFF:
            fb = col_bo[j]
            fx = -k0 * dx - fb * math.tanh(c0 * wx / fb)
            fy = -k1 * dy - fb * math.tanh(c1 * wy / fb)
            fz = -k2 * dz - fb * math.tanh(c2 * wz / fb)
        else:
            fx = -k0 * dx - c0 * wx
            fy = -k1 * dy - c1 * wy
            fz = -k2 * dz - c2 * wz
        if law == LAW_TABLE:
            axis = springs["table_axis"][j]
            start = springs["table_start"][j]
            n = springs["table_len"][j]
            if axis == 0:
                fx += table_force(tables, start, n, dx)
            elif axis == 1:
                fy += table_force(tables, start, n, dy)
            else:
                fz += table_force(tables, start, n, dz)
        px, py, pz = col_f0[j, 0], col_f0[j, 1], col_f0[j, 2]  # preload and carried load
        m0, m1, m2 = col_m[j, 0], col_m[j, 1], col_m[j, 2]
        if m0 != 0.0 or m1 != 0.0 or m2 != 0.0:
            py += m0 * fr[b, T_GY]
            pz += m1 * fr[b, T_GZ] + m2 * fr[b, T_GY]
        fx += px
        fy += py
        fz += pz
        mx = -col_kr[j, 0] * (pos[a, 3] - tbx) - col_cr[j, 0] * (vel[a, 3] - wbx)
        my = -col_kr[j, 1] * (pos[a, 4] - tby) - col_cr[j, 1] * (vel[a, 4] - wby)
        mz = -col_kr[j, 2] * (pos[a, 5] - tbz) - col_cr[j, 2] * (vel[a, 5] - wbz)
        if col_follows[j] == 1:
            # the constant part acts at the point as it turned with each body: its moment
            # about the turned arm, (θ × arm) × F0, is first order (the elastic part's is
            # second order); on b the force is -F0, turned by b's own rotation
            dx, dy, dz = cross(pos[a, 3], pos[a, 4], pos[a, 5], rax, ray, raz)
            cx, cy, cz = cross(dx, dy, dz, px, py, pz)
            frc[a, 3] += cx
            frc[a, 4] += cy
            frc[a, 5] += cz
            dx, dy, dz = cross(pos[b, 3], pos[b, 4], pos[b, 5], rbx, rby, rbz)
            cx, cy, cz = cross(dx, dy, dz, px, py, pz)
            frc[b, 3] -= cx
            frc[b, 4] -= cy
            frc[b, 5] -= cz
        # on a
        cx, cy, cz = cross(rax, ray, raz, fx, fy, fz)
        frc[a, 0] += fx
        frc[a, 1] += fy
        frc[a, 2] += fz
        frc[a, 3] += cx + mx
        frc[a, 4] += cy + my
        frc[a, 5] += cz + mz
        # on b: -F and -M, turned into b's axes (v_b = v_a - ω × v_a to first order)
        gx, gy, gz = -fx, -fy, -fz
        nx, ny, nz = -mx, -my, -mz
        if moved:
            cx, cy, cz = cross(rel[R_OM], rel[R_OM + 1], rel[R_OM + 2], gx, gy, gz)
            gx, gy, gz = gx - cx, gy - cy, gz - cz
            cx, cy, cz = cross(rel[R_OM], rel[R_OM + 1], rel[R_OM + 2], nx, ny, nz)
            nx, ny, nz = nx - cx, ny - cy, nz - cz
        cx, cy, cz = cross(rbx, rby, rbz, gx, gy, gz)
        frc[b, 0] += gx
        frc[b, 1] += gy
        frc[b, 2] += gz
        frc[b, 3] += cx + nx
        frc[b, 4] += cy + ny
        frc[b, 5] += cz + nz


@jit
def rhs_kernel(
    t,
    y,
    dydt,
    rec_c,
    rec_w,
    rec_ws,
    rec_g,
    rec_b,
    par,
    bodies,
    springs,
    contacts,
    spins,
    tables,
    track,
    wheel,
    rail,
    wr,
    htable,
    ktable,
    creep_p,
    buf,
):
    """State derivative ``dydt`` of the vehicle at time t [s]; fills the recording arrays.

    Parameters
    ----------
    t : float
        Time [s]; the vehicle reference is at ``s = par[P_S0] + V t``.
    y, dydt : float64[n]
        State (layout in the module docstring) and its derivative (output).
    rec_c, rec_w, rec_ws, rec_g, rec_b : float64 arrays
        Recording arrays (shapes ``[nws,2,2,NC]``, ``[nws,2,NW]``, ``[nws,NS]``, ``[NG]``,
        ``[nbody,NB]``), output.
    par : float64[NPAR]
        Speed, gravity, start distance and the contact parameters (``P_*``).
    bodies, springs, contacts, spins, tables : structured arrays
        The vehicle (``bogiesim.vehicle.fields``: ``BODY_DTYPE``, ``SPRING_DTYPE``,
        ``CONTACT_DTYPE``, ``SPIN_DTYPE``, ``TABLE_DTYPE``).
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
    buf : float64[MAXPTS, NFIELDS]
        Work array for the contact search.

    Notes
    -----
    Equations of a body (small rotations, its trajectory frame turning at Ω = V κ about z,
    the body's centre of mass nominally at ``cg``, x_c = cg_x):
    m ẍ = F_x + 2 m Ω ẏ; m ÿ = F_y + m g_y - m Ω̇ x_c - 2 m Ω ẋ; m z̈ = F_z + m g_z
    (F + m g_c - m a_O - m Ω̇ × r - 2 m Ω × ṙ, with g_c = g (0, sin φ, cos φ) the gravity
    and a_O = V² κ (0, cos φ, -sin φ) the centripetal acceleration of the frame's origin);
    I_x φ̈ = M_x - H (ψ̇ + Ω), I_y θ̈ = M_y, I_z ψ̈ = M_z + H φ̇ - I_z Ω̇, where H = Σ I_k Ω_k
    is the spin angular momentum of a wheelset (angular momentum -H e_y turned by the yaw
    rate ψ̇ + Ω and the roll rate φ̇; 0 for other bodies). Spin bodies:
    I_k Ω̇_k = -(M · e_axle) + bearing torques. A track-following body has no degree of
    freedom; what its elements put on it goes into its constraint. Contact forces act at
    the contact points themselves: for a flange point x_F ahead of the wheel centre the
    axial moment contains the paper's M_Z = Q x_F (Eq. 25), which turns a free flange
    against the rolling direction; creepages are those of Kalker (slip of the wheel
    material point relative to the rail material point over V, docs/architecture.md).
    """
    V = par[P_V]
    g = par[P_G]
    s = par[P_S0] + V * t
    nb = bodies.shape[0]
    nspin = spins.shape[0]
    n = y.shape[0]
    spin0 = n - nspin
    nq = spin0 // 2

    kout = np.empty((MAXPTS, NK))  # per-point forces of one wheel (wheel_contact)
    frames = np.empty((nb + 1, NT))  # (two allocations for the five work arrays)
    fr = frames[:nb]  # trajectory frame of each body
    fl = frames[nb]  # local track frame under a wheelset
    state = np.empty((3, nb, 6))
    pos = state[0]  # pose and rates of each body in its frame
    vel = state[1]
    frc = state[2]  # forces and moments on each body, its frame axes
    frc[:, :] = 0.0
    for i in range(n):
        dydt[i] = 0.0
    for i in range(nq):
        dydt[i] = y[nq + i]
    rec_c[:, :, :, :] = 0.0
    rec_w[:, :, :] = 0.0
    rec_ws[:, :] = 0.0
    rec_g[:] = 0.0
    rec_b[:, :] = 0.0

    frame_x, dof, pose = bodies["frame_x"], bodies["dof"], bodies["pose"]
    for b in range(nb):
        if b > 0 and frame_x[b] == frame_x[b - 1]:
            fr[b, :] = fr[b - 1, :]  # the same frame (the single bogie's bodies share one)
        else:
            frame_state(track, s + frame_x[b], V, g, fr[b])
        if b == 0 and frame_x[0] == 0.0:  # the vehicle reference's own frame
            rec_g[G_KAPPA] = fr[0, T_KAPPA]
            rec_g[G_PHI] = fr[0, T_PHI]
        for i in range(6):
            q = dof[b, i]
            if q >= 0:
                pos[b, i] = y[q]
                vel[b, i] = y[nq + q]
            else:
                pos[b, i] = pose[b, i]
                vel[b, i] = 0.0
    rec_g[G_S] = s
    if frame_x[0] != 0.0:  # no body's frame at the vehicle reference: the track there
        kap_ref, _dk, phi_ref, _dp, _l, _dl, _v, _dv = track_at(track, s)
        rec_g[G_KAPPA] = kap_ref
        rec_g[G_PHI] = phi_ref

    _springs(springs, tables, bodies, fr, pos, vel, frc, V, fl)  # fl: free until the contacts

    # ---- wheel-rail contact of every wheelset ---------------------------------------------
    total_power = 0.0
    total_fx = 0.0
    total_fy = 0.0
    total_mz = 0.0
    traction = 0.0
    contact_body, contact_spin, cg = contacts["body"], contacts["spin"], bodies["cg"]
    for iw in range(contacts.shape[0]):
        b = contact_body[iw]
        xi_pos = cg[b, 0]
        fw = fr[b]
        if xi_pos == 0.0:
            fl[:] = fw[:]
        else:  # the local track under a wheelset off its frame's origin (what it needs)
            kap, dkap, phi, dphi, lat, dlat, vert, dvert = track_at(track, fw[T_S] + xi_pos)
            fl[T_KAPPA] = kap
            fl[T_DKAPPA] = dkap
            fl[T_PHI] = phi
            fl[T_DPHI] = dphi
            fl[T_LAT] = lat
            fl[T_DLAT] = dlat
            fl[T_VERT] = vert
            fl[T_DVERT] = dvert
        xw, yw, zww, rw, ww = pos[b, 0], pos[b, 1], pos[b, 2], pos[b, 3], pos[b, 5]
        vxw, vyw, vzw, vrw, vww = vel[b, 0], vel[b, 1], vel[b, 2], vel[b, 3], vel[b, 5]
        yc, dyc, dth, ddth, dph, ddph = local_track(fw, fl, xi_pos, V)
        yl = yw - yc - fl[T_LAT]
        vyl = vyw - dyc - V * fl[T_DLAT]
        zl = zww - fl[T_VERT]
        vzl = vzw - V * fl[T_DVERT]
        rl = rw - dph
        vrl = vrw - ddph
        wl = ww - dth
        vwl = vww - ddth
        kap1 = fl[T_KAPPA]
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
            sp_tread = contact_spin[iw, side, 0]
            sp_flange = contact_spin[iw, side, 1]
            # contact points and their forces: the per-point physics shared with the
            # flange-contact rig (bogiesim.contact._wheel_contact_kernel.wheel_contact)
            npts = wheel_contact(
                wheel, rail, wrs, xw, yl, zl, rl, wl, vxw, vyl, vzl, vrl, vwl,
                y[spin0 + sp_tread], y[spin0 + sp_flange], V, kap1,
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
                dydt[spin0 + contact_spin[iw, side, reg]] -= ma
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
        # contact loads from the local track axes into the wheelset's frame: rotation by the
        # cant difference dph about x and the heading difference dth about z (small angles);
        # the moment about the axle went to the spin bodies
        bfx = lfx - dth * lfy
        bfy = lfy + dth * lfx - dph * lfz
        bfz = lfz + dph * lfy
        bmx = lmx - dth * lmy
        bmz = lmz + dph * lmy
        total_fx += bfx
        total_fy += bfy
        # yaw moment of the contact loads about the origin of the wheelset's frame (the
        # power balance: a frame moving at V and turning at V κ takes -V (F_x + κ M_z))
        mzo = bmz + xi_pos * bfy - yw * bfx
        total_mz += mzo
        traction -= V * (bfx + fw[T_KAPPA] * mzo)
        rec_ws[iw, S_MZ] = mzo
        frc[b, 0] += bfx
        frc[b, 1] += bfy
        frc[b, 2] += bfz
        frc[b, 3] += bmx
        frc[b, 5] += bmz

    # ---- free flange rings: bearing friction torque between ring and the body it rides on
    for k in range(nspin):
        kt = spins["rides_on"][k]
        if kt < 0:
            continue
        load = rec_c[spins["contact"][k], spins["side"][k], 1, C_N]
        dom = y[spin0 + k] - y[spin0 + kt]
        torque = ring_bearing_torque(
            dom,
            load,
            spins["bearing_mu"][k],
            spins["bearing_d"][k],
            spins["bearing_drag"][k],
            spins["bearing_slip"][k],
        )
        dydt[spin0 + k] += torque
        dydt[spin0 + kt] -= torque

    # ---- equations of motion --------------------------------------------------------------
    spin_body, spin_inertia = spins["body"], spins["inertia"]
    for b in range(nb):
        f = fr[b]
        rb = rec_b[b]
        rb[B_S] = f[T_S]
        rb[B_KAPPA] = f[T_KAPPA]
        rb[B_PHI] = f[T_PHI]
        if bodies["kind"][b] == KIND_TRACK:
            continue
        m = bodies["mass"][b]
        rb[B_FX] = frc[b, 0] / m
        rb[B_FY] = frc[b, 1] / m
        rb[B_FZ] = frc[b, 2] / m
        om = V * f[T_KAPPA]  # yaw rate of the frame [rad/s]
        omd = V * V * f[T_DKAPPA]  # its derivative [rad/s^2]
        q = dof[b]
        inertia = bodies["inertia"][b]
        h = 0.0  # spin angular momentum of a wheelset, Σ I_k Ω_k (its spins in state order)
        for k in range(nspin):
            if spin_body[k] == b:
                h += spin_inertia[k] * y[spin0 + k]
        if q[0] >= 0:
            dydt[nq + q[0]] = (frc[b, 0] + 2.0 * m * om * vel[b, 1]) / m
        if q[1] >= 0:
            dydt[nq + q[1]] = (
                frc[b, 1] + m * f[T_GY] - m * omd * bodies["cg"][b, 0] - 2.0 * m * om * vel[b, 0]
            ) / m
        if q[2] >= 0:
            dydt[nq + q[2]] = (frc[b, 2] + m * f[T_GZ]) / m
        if q[3] >= 0:
            dydt[nq + q[3]] = (frc[b, 3] - h * (vel[b, 5] + om)) / inertia[0]
        if q[4] >= 0:
            dydt[nq + q[4]] = frc[b, 4] / inertia[1]
        if q[5] >= 0:
            dydt[nq + q[5]] = (frc[b, 5] + h * vel[b, 3]) / inertia[2] - omd
    for k in range(nspin):
        dydt[spin0 + k] /= spins["inertia"][k]

    rec_g[G_POWER] = total_power
    rec_g[G_RESIST] = total_power / V
    rec_g[G_FX] = total_fx
    rec_g[G_FY] = total_fy
    rec_g[G_MZ] = total_mz
    rec_g[G_TRACTION] = traction
