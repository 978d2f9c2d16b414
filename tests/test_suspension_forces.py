"""Every suspension element's force on a displaced body, against Hooke's law by hand.

Oracle: the change of the state derivative of ``Model.rhs`` when one body is displaced (or
given a rate) with all other bodies held and both wheelsets raised off the rails (no
contact acts), against the element forces and moments written out from the vehicle file's
values: m ẍ = F, I θ̈ = M about the body's centre of mass. Each element is linear (springs,
dampers) or a closed form (yaw damper blow-off, bump-stop table), so the difference of two
evaluations is exact; 1e-9 of the largest term covers the round-off of the sums.

Axes of docs/architecture.md (x forward, y right, z down): a height h above the rail is
z = -h, so the arm from the frame's centre of mass (height h_f) down to an element at height
h_e is z_e - z_f = h_f - h_e. A point at arm r on a body rotated by θ moves by θ × r.
Masses and inertias (docs/dynamics.md): each wheelset carries its two axleboxes,
m_w = m_ws + 2 m_ab, I_wx = I_ws,x + 2 (I_ab,x + m_ab d_p²) (likewise I_wz).

Each test runs on the shipped vehicle and on ``distinct_vehicle()``, where no two spacings,
heights, stiffnesses or inertias coincide, so that taking one value for another fails.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from model_probe import (
    LIFT,
    STRAIGHT,
    distinct_vehicle,
    lifted_state,
    model_on,
    response,
    shifted,
)

from bogiesim.vehicle.parameters import G_STANDARD, load_vehicle

VEHICLES = {"shipped": load_vehicle, "distinct": distinct_vehicle}
ROUND_OFF = 1e-9  # of the largest term: the sums of a linear model, differenced


@pytest.fixture(scope="module", params=list(VEHICLES))
def bogie(request):
    """(model, vehicle, lifted nominal state) on straight track."""
    v = VEHICLES[request.param]()
    model = model_on(STRAIGHT, vehicle=v)
    return model, v, lifted_state(model)


def masses(model, v):
    """Hand-derived masses, inertias, spacings and arms of the vehicle file."""
    ws, ab, fr = v.wheelset, v.axlebox, v.frame
    p, s = v.primary, v.secondary
    d = p.semi_spacing
    return dict(
        m_w=ws.mass + 2 * ab.mass,
        I_wx=ws.Ixx + 2 * (ab.Ixx + ab.mass * d**2),
        I_wz=ws.Izz + 2 * (ab.Izz + ab.mass * d**2),
        m_f=fr.mass,
        I_fx=fr.Ixx,
        I_fy=fr.Iyy,
        I_fz=fr.Izz,
        a=v.wheelbase / 2,
        d_p=d,
        d_s=s.semi_spacing,
        d_yd=s.yaw_damper.semi_spacing,
        arm_wp=model.r0 - p.height,  # primary below the wheelset centre (axle at r0)
        arm_fp=fr.cg_height - p.height,  # primary below the frame's centre of mass
        arm_fs=fr.cg_height - s.height,  # secondary (and yaw dampers) below it
        arm_fb=fr.cg_height - s.bump_stop.height,  # lateral bump stop below it
    )


def check(got, expected, scale):
    assert abs(got - expected) <= ROUND_OFF * abs(scale), (got, expected)


WHEELSETS = [("wheelset1", 1.0), ("wheelset2", -1.0)]  # name, sign of x (leading at +a)


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_longitudinal_spring(bogie, ws, xs):
    """Wheelset moved forward by Δx: each box spring pulls back k_x Δx, m_w ẍ = -2 k_x Δx;
    the frame gets +2 k_x Δx at the spring height, a pitch moment (h_f - h_p) 2 k_x Δx."""
    model, v, y0 = bogie
    m, k, dx = masses(model, v), v.primary.kx, 1e-4
    acc = response(model, y0, **{f"{ws}_x": dx})
    F = 2 * k * dx
    check(acc(ws, "x") * m["m_w"], -F, F)
    check(acc("frame", "x") * m["m_f"], F, F)
    check(acc("frame", "pitch") * m["I_fy"], m["arm_fp"] * F, F)
    check(acc("frame", "yaw") * m["I_fz"], 0.0, F)  # the two boxes' pulls have no yaw moment


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_lateral_spring(bogie, ws, xs):
    """Wheelset moved right by Δy, frame held: m_w ÿ = -2 k_y Δy (the lead's example); on the
    wheelset a roll moment 2 k_y Δy (r0 - h_p) (the springs sit h_p - r0 above its centre);
    on the frame +2 k_y Δy at x = ±a, h_f - h_p below its centre: yaw ±a 2 k_y Δy, roll
    -(h_f - h_p) 2 k_y Δy."""
    model, v, y0 = bogie
    m, k, dy = masses(model, v), v.primary.ky, 1e-4
    acc = response(model, y0, **{f"{ws}_y": dy})
    F = 2 * k * dy
    check(acc(ws, "y") * m["m_w"], -F, F)
    check(acc(ws, "roll") * m["I_wx"], m["arm_wp"] * F, F)
    check(acc("frame", "y") * m["m_f"], F, F)
    check(acc("frame", "yaw") * m["I_fz"], xs * m["a"] * F, F)
    check(acc("frame", "roll") * m["I_fx"], -m["arm_fp"] * F, F)


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_vertical_spring(bogie, ws, xs):
    """Wheelset moved down by Δz: m_w z̈ = -2 k_z Δz; the frame is pulled down, 2 k_z Δz at
    x = ±a: a pitch moment M_y = -x F_z = ∓a 2 k_z Δz."""
    model, v, y0 = bogie
    m, k, dz = masses(model, v), v.primary.kz, 1e-4
    acc = response(model, y0, **{f"{ws}_z": dz})
    F = 2 * k * dz
    check(acc(ws, "z") * m["m_w"], -F, F)
    check(acc("frame", "z") * m["m_f"], F, F)
    check(acc("frame", "pitch") * m["I_fy"], -xs * m["a"] * F, F * m["a"])


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_yaw_stiffness(bogie, ws, xs):
    """Wheelset yawed by Δψ: the boxes at y = ±d_p move ∓d_p Δψ along x, so the wheelset
    feels -2 k_x d_p² Δψ about z and the frame the opposite; no lateral force."""
    model, v, y0 = bogie
    m, k, dpsi = masses(model, v), v.primary.kx, 1e-4
    acc = response(model, y0, **{f"{ws}_yaw": dpsi})
    M = 2 * k * m["d_p"] ** 2 * dpsi
    check(acc(ws, "yaw") * m["I_wz"], -M, M)
    check(acc("frame", "yaw") * m["I_fz"], M, M)
    check(acc(ws, "y") * m["m_w"], 0.0, M)


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_roll_stiffness(bogie, ws, xs):
    """Wheelset rolled by Δφ: the boxes move ±d_p Δφ vertically and -(r0 - h_p) Δφ
    laterally: I_wx φ̈ = -2 (k_z d_p² + k_y (r0 - h_p)²) Δφ, a lateral force
    2 k_y (r0 - h_p) Δφ on the wheelset; the frame gets
    2 (k_z d_p² + k_y (r0 - h_p)(h_f - h_p)) Δφ about x."""
    model, v, y0 = bogie
    m, p, dphi = masses(model, v), v.primary, 1e-4
    acc = response(model, y0, **{f"{ws}_roll": dphi})
    M = 2 * p.kz * m["d_p"] ** 2 * dphi
    check(acc(ws, "roll") * m["I_wx"], -M - 2 * p.ky * m["arm_wp"] ** 2 * dphi, M)
    check(acc(ws, "y") * m["m_w"], 2 * p.ky * m["arm_wp"] * dphi, M)
    check(acc("frame", "roll") * m["I_fx"], M + 2 * p.ky * m["arm_wp"] * m["arm_fp"] * dphi, M)


@pytest.mark.parametrize("ws,xs", WHEELSETS)
def test_primary_dampers(bogie, ws, xs):
    """The same elements with rates: F = -c v per box, M = -c d_p² ω for yaw and roll."""
    model, v, y0 = bogie
    m, p, rate = masses(model, v), v.primary, 1e-2
    for dof, force in (("x", 2 * p.cx), ("y", 2 * p.cy), ("z", 2 * p.cz)):
        acc = response(model, y0, **{f"d_{ws}_{dof}": rate})
        check(acc(ws, dof) * m["m_w"], -force * rate, force * rate)
        check(acc("frame", dof) * m["m_f"], force * rate, force * rate)
    acc = response(model, y0, **{f"d_{ws}_yaw": rate})
    M = 2 * p.cx * m["d_p"] ** 2 * rate
    check(acc(ws, "yaw") * m["I_wz"], -M, M)
    acc = response(model, y0, **{f"d_{ws}_roll": rate})
    M = 2 * (p.cz * m["d_p"] ** 2 + p.cy * m["arm_wp"] ** 2) * rate
    check(acc(ws, "roll") * m["I_wx"], -M, M)


def test_frame_translations(bogie):
    """Frame moved by Δ along x, y, z with the wheelsets held: four primary springs and the
    two secondary springs to the track-following car body, -(4 k_p + 2 k_s) Δ; along x and
    y their arms below the centre of mass give pitch -Δ (4 k_px (h_f - h_p) + 2 k_sx (h_f -
    h_s)) and roll +Δ (4 k_py (h_f - h_p) + 2 k_sy (h_f - h_s)). 1 mm stays inside the
    lateral bump stop's 25 mm clearance."""
    model, v, y0 = bogie
    m, p, s, d = masses(model, v), v.primary, v.secondary, 1e-3
    for dof, kp, ks in (("x", p.kx, s.kx), ("y", p.ky, s.ky), ("z", p.kz, s.kz)):
        acc = response(model, y0, **{f"frame_{dof}": d})
        F = (4 * kp + 2 * ks) * d
        check(acc("frame", dof) * m["m_f"], -F, F)
        for ws in ("wheelset1", "wheelset2"):  # each wheelset gets its two boxes' reaction
            check(acc(ws, dof) * m["m_w"], 2 * kp * d, F)
    acc = response(model, y0, frame_x=d)
    M = (4 * p.kx * m["arm_fp"] + 2 * s.kx * m["arm_fs"]) * d
    check(acc("frame", "pitch") * m["I_fy"], -M, M)
    acc = response(model, y0, frame_y=d)
    M = (4 * p.ky * m["arm_fp"] + 2 * s.ky * m["arm_fs"]) * d
    check(acc("frame", "roll") * m["I_fx"], M, M)


def test_frame_rotations_and_anti_roll_bar(bogie):
    """Frame rotated by Δθ about its centre of mass: every spring at arm (x, y, z) from it
    resists with its stiffness times the square of the arm across the axis:
    roll -Δφ (4 (k_pz d_p² + k_py (h_f - h_p)²) + 2 (k_sz d_s² + k_sy (h_f - h_s)²) + K_roll),
    pitch -Δθ (4 (k_pz a² + k_px (h_f - h_p)²) + 2 k_sx (h_f - h_s)²),
    yaw -Δψ (4 (k_px d_p² + k_py a²) + 2 k_sx d_s²)."""
    model, v, y0 = bogie
    m, p, s, d = masses(model, v), v.primary, v.secondary, 1e-4
    roll = 4 * (p.kz * m["d_p"] ** 2 + p.ky * m["arm_fp"] ** 2)
    roll += 2 * (s.kz * m["d_s"] ** 2 + s.ky * m["arm_fs"] ** 2) + s.anti_roll
    pitch = 4 * (p.kz * m["a"] ** 2 + p.kx * m["arm_fp"] ** 2) + 2 * s.kx * m["arm_fs"] ** 2
    yaw = 4 * (p.kx * m["d_p"] ** 2 + p.ky * m["a"] ** 2) + 2 * s.kx * m["d_s"] ** 2
    # the anti-roll bar is 4 % of the roll stiffness here: well above the 1e-9 resolution
    assert s.anti_roll > 0.03 * roll
    for dof, K, inertia in (("roll", roll, "I_fx"), ("pitch", pitch, "I_fy"), ("yaw", yaw, "I_fz")):
        acc = response(model, y0, **{f"frame_{dof}": d})
        check(acc("frame", dof) * m[inertia], -K * d, K * d)


def _yaw_damper_force(v, speed):
    """One yaw damper's force [N] at its extension rate: -F_b tanh(c v / F_b)."""
    yd = v.secondary.yaw_damper
    return -yd.blow_off * math.tanh(yd.damping * speed / yd.blow_off)


def test_frame_dampers_and_yaw_dampers(bogie):
    """Frame rates with the wheelsets held: primary dampers -4 c_p v, secondary dampers
    -2 c_s v (lateral and vertical only); the yaw dampers (longitudinal, at ±d_yd, at the
    secondary height) -F_b tanh(c v / F_b) each: along x both at v, in yaw at ∓d_yd ω.
    The yaw rates cover the linear range and the blow-off."""
    model, v, y0 = bogie
    m, p, s = masses(model, v), v.primary, v.secondary
    rate = 1e-2
    acc = response(model, y0, d_frame_x=rate)
    F = -4 * p.cx * rate + 2 * _yaw_damper_force(v, rate)
    check(acc("frame", "x") * m["m_f"], F, 4 * p.cx * rate)
    M = -4 * p.cx * rate * m["arm_fp"] + 2 * _yaw_damper_force(v, rate) * m["arm_fs"]
    check(acc("frame", "pitch") * m["I_fy"], M, 4 * p.cx * rate)
    for dof, cp, cs in (("y", p.cy, s.cy), ("z", p.cz, s.cz)):
        acc = response(model, y0, **{f"d_frame_{dof}": rate})
        F = (4 * cp + 2 * cs) * rate
        check(acc("frame", dof) * m["m_f"], -F, F)
    for omega in (1e-3, 0.5):  # c d ω / F_b = 0.03 (linear) and 14 (blown off)
        acc = response(model, y0, d_frame_yaw=omega)
        M = -4 * (p.cx * m["d_p"] ** 2 + p.cy * m["a"] ** 2) * omega
        M += 2 * m["d_yd"] * _yaw_damper_force(v, m["d_yd"] * omega)
        check(acc("frame", "yaw") * m["I_fz"], M, abs(M))
    # the blow-off limits the two dampers' moment to 2 d_yd F_b
    assert abs(_yaw_damper_force(v, m["d_yd"] * 0.5)) == pytest.approx(
        s.yaw_damper.blow_off, rel=1e-6
    )
    acc = response(model, y0, d_frame_roll=rate)
    M = 4 * (p.cz * m["d_p"] ** 2 + p.cy * m["arm_fp"] ** 2)
    M += 2 * (s.cz * m["d_s"] ** 2 + s.cy * m["arm_fs"] ** 2)
    check(acc("frame", "roll") * m["I_fx"], -M * rate, M * rate)


def _bump_stop_by_hand(v, dy):
    """The vehicle file's bump-stop table [N] at deflection |dy|: zero inside the
    clearance, linear between its points, the last slope beyond them."""
    bs = v.secondary.bump_stop
    d, f = np.array(bs.displacement), np.array(bs.force)
    x = abs(dy)
    if x <= d[0]:
        return 0.0
    if x >= d[-1]:
        return f[-1] + (f[-1] - f[-2]) / (d[-1] - d[-2]) * (x - d[-1])
    i = int(np.searchsorted(d, x)) - 1
    return f[i] + (f[i + 1] - f[i]) * (x - d[i]) / (d[i + 1] - d[i])


@pytest.mark.parametrize("dy", [0.020, 0.0325, 0.040, -0.040, 0.070])
def test_lateral_bump_stop(bogie, dy):
    """Frame moved laterally beyond the bump stop's clearance: the springs as above plus the
    table force, opposing the deflection, at the bump-stop height (a roll moment). 20 mm is
    inside the 25 mm clearance, 32.5 mm between two table points, 70 mm beyond the table."""
    model, v, y0 = bogie
    m, p, s = masses(model, v), v.primary, v.secondary
    acc = response(model, y0, frame_y=dy)
    f_bs = -math.copysign(_bump_stop_by_hand(v, dy), dy)
    F = -(4 * p.ky + 2 * s.ky) * dy + f_bs
    check(acc("frame", "y") * m["m_f"], F, abs(F))
    M = (4 * p.ky * m["arm_fp"] + 2 * s.ky * m["arm_fs"]) * dy - m["arm_fb"] * f_bs
    check(acc("frame", "roll") * m["I_fx"], M, abs(M))
    if abs(dy) == 0.040:  # a table point: the file's value itself (3730 N)
        assert abs(f_bs) == v.secondary.bump_stop.force[3]


def test_preloads_carry_frame_and_carbody_share(bogie):
    """At nominal length the primary springs carry the frame and the car-body share,
    (m_f + m_c) g / 4 each, and the secondary the car body's weight m_c g, with
    m_c = 2 × axle load - bogie mass (docs/dynamics.md): the frame is in equilibrium and a
    lifted wheelset is pushed down by its two springs, z̈ = g + (m_f + m_c) g / (2 m_w)."""
    model, v, y0 = bogie
    m = masses(model, v)
    m_c = 2 * v.axle_load - (m["m_f"] + 2 * m["m_w"])
    lay = model.layout
    g = G_STANDARD
    d = model.rhs(0.0, model.nominal_state())  # the frame feels no contact force
    for dof in ("x", "y", "z", "roll", "pitch", "yaw"):
        check(d[lay.velocity("frame", dof)], 0.0, g)
    # wheelsets and frame raised together: the primary at nominal length, no contact
    d = model.rhs(0.0, shifted(model, y0, frame_z=-LIFT))
    for ws in ("wheelset1", "wheelset2"):
        check(d[lay.velocity(ws, "z")], g + (m["m_f"] + m_c) * g / (2 * m["m_w"]), g)
        for dof in ("x", "y", "roll", "yaw"):
            check(d[lay.velocity(ws, dof)], 0.0, g)
