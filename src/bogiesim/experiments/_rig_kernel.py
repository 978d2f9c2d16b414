"""numba kernel: the right-hand side of the flange-contact rig (``docs/study.md``).

One wheel of a wheelset on its rail (the right one, so that a positive yaw is the climbing
orientation: the flange contact leads the wheel centre). The rig holds the wheelset's yaw at
the angle of attack ψ and its roll fixed, and loads the wheel with a vertical force Q
(downward, +z) and a lateral guiding force Y_G (toward the rail, +y). Free: the lateral and
vertical position of the wheelset and the spin of the tread and, for a free flange (PKS), of
the flange ring on its bearing. The contact is :func:`bogiesim.contact._wheel_contact_kernel.
wheel_contact`, the same code as the bogie model's.

State ``y = [y, z, vy, vz, Ω_tread, Ω_flange]`` [m, m, m/s, m/s, rad/s, rad/s] in the track
frame moving at V (``docs/architecture.md``: y right, z down). For a fixed flange (TKS) the
two spin rates are one body and stay equal. Imports: numpy/numba/math and kernels only.
"""

from __future__ import annotations

from bogiesim._numba import jit
from bogiesim.contact._wheel_contact_kernel import K_ACTIVE, K_FCY, K_FCZ, K_MAX, K_N, wheel_contact
from bogiesim.contact.fields import F_REGION, NCP
from bogiesim.vehicle._bearing_kernel import ring_bearing_torque

# --- entries of the rig parameter vector ``par`` -------------------------------------------
R_V = 0  # rolling speed [m/s]
R_PSI = 1  # angle of attack = wheelset yaw [rad]
R_ROLL = 2  # wheelset roll, held [rad]
R_Q = 3  # vertical load on the wheel [N], downward
R_YG0 = 4  # guiding force at t = 0 [N], toward the rail (+y)
R_YGRATE = 5  # its ramp rate [N/s]
R_M = 6  # mass moved laterally and vertically [kg]
R_IT = 7  # spin inertia of the tread body (whole wheel for a fixed flange) [kg m^2]
R_IF = 8  # spin inertia of the flange ring [kg m^2]
R_FREE = 9  # 1.0: free flange ring (PKS), 0.0: fixed (TKS)
R_BMU = 10  # ring bearing: friction coefficient [-], mean diameter [m], drag [N m],
R_BD = 11  # regularisation speed [rad/s] (as the bogie model's P_B*)
R_BDRAG = 12
R_BSLIP = 13
R_CY = 14  # rig dampers on the lateral and vertical rates [N s/m] (no force at rest)
R_CZ = 15
R_HOLD = 16  # 1.0: the tread's spin is held at its current rate (the axle's other wheel
#              rolling on its tread sets it, as the paper's K_W = omega_W/omega_F assumes)
R_CONTACT = 17  # first entry of the contact parameters cpar (bogiesim.contact.fields.CP_*)
NR = R_CONTACT + NCP

NSTATE = 6


@jit
def rig_rhs(t, y, dydt, par, wheel, rail, wr, htable, ktable, creep_p, buf, out):
    """State derivative of the rig at time t [s]; ``buf``/``out`` hold the contact.

    m ÿ = ΣF_y + Y_G(t) - c_y ẏ, m z̈ = ΣF_z + Q - c_z ż (contact forces on the wheel,
    track axes; Q includes the weight; c_y, c_z the rig's dampers), I_t Ω̇_t = -M_t - T_b,
    I_f Ω̇_f = -M_f + T_b, with M the axial moments of the contact forces on each spin body
    (``K_MAX``) and T_b the ring bearing's friction torque
    -(μ_b N_f d/2 + T_drag) tanh((Ω_f - Ω_t)/ω_s) (the bogie model's, with N_f the
    flange-region normal force). Fixed flange: (I_t) Ω̇ = -(M_t + M_f). With ``R_HOLD`` the
    tread (TKS: the whole wheel) keeps its spin rate: Ω̇_t = 0. Returns the
    number of contact rows in ``buf``/``out``.
    """
    V = par[R_V]
    npts = wheel_contact(
        wheel, rail, wr, 0.0, y[0], y[1], par[R_ROLL], par[R_PSI], 0.0, y[2], y[3], 0.0,
        0.0, y[4], y[5], V, 0.0, par[R_CONTACT : R_CONTACT + NCP], htable, ktable, creep_p,
        buf, out,
    )  # fmt: skip
    fy = fz = mt = mf = nf = 0.0
    for k in range(npts):
        if out[k, K_ACTIVE] == 0.0:
            continue
        fy += out[k, K_FCY]
        fz += out[k, K_FCZ]
        if buf[k, F_REGION] == 0.0:
            mt += out[k, K_MAX]
        else:
            mf += out[k, K_MAX]
            nf += out[k, K_N]
    dydt[0] = y[2]
    dydt[1] = y[3]
    dydt[2] = (fy + par[R_YG0] + par[R_YGRATE] * t - par[R_CY] * y[2]) / par[R_M]
    dydt[3] = (fz + par[R_Q] - par[R_CZ] * y[3]) / par[R_M]
    if par[R_HOLD] > 0.5:
        hold = 0.0  # the tread's spin rate is held (its torque is reacted by the axle)
    else:
        hold = 1.0
    if par[R_FREE] > 0.5:
        torque = ring_bearing_torque(
            y[5] - y[4], nf, par[R_BMU], par[R_BD], par[R_BDRAG], par[R_BSLIP]
        )
        dydt[4] = hold * (-mt - torque) / par[R_IT]
        dydt[5] = (-mf + torque) / par[R_IF]
    else:
        dydt[4] = hold * -(mt + mf) / par[R_IT]
        dydt[5] = dydt[4]
    return npts
