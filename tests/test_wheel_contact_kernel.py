"""The shared per-wheel contact kernel: each point's forces against the documented per-point
physics, and the bogie right-hand side's records of them.

``bogiesim.contact._wheel_contact_kernel.wheel_contact`` is the per-contact-point block of
``rhs_kernel`` (one source of truth for the bogie model and the flange-contact rig). Oracle
for each point: its material-point slip velocity from rigid-body kinematics by hand, Hertz
through ``bogiesim.contact.hertz_from_penetration``, the creep law through
``bogiesim.contact.creep_forces`` with the region's friction and parameters, and the force,
moment and contact-plane axes assembled by hand (docs/dynamics.md, "Contact").
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import creep_forces, hertz_from_penetration
from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact.fields import (
    F_A,
    F_B,
    F_GAMMA,
    F_NX,
    F_NY,
    F_NZ,
    F_PEN,
    F_R,
    F_REGION,
    F_S,
    F_U,
    F_X,
    F_Y,
    F_YTRACK,
    F_Z,
    MAXPTS,
    NFIELDS,
    WR_D,
    WR_SIDE,
)
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model

#: steel (docs/architecture.md, "Default materials") and the Hunt-Crossley factor
#: alpha = 10 s/m of docs/dynamics.md, typed here (not imported from the model they check)
E_STEEL, NU_STEEL, ALPHA = 210e9, 0.28, 10.0

SCENARIOS = "scenarios/curve_R250_tks_independent.yaml"


def curve_scenario(rail_condition: str = "dry", normal: str = "hertz"):
    """TKS independent wheels (one spin body per wheel, no ring bearing torque), both
    wheelsets in the full R = 250 m curve (bogie centre at 85 m: 60 m of tangent and
    transition behind, wheelsets at 83.7 and 86.3 m), with the normal-contact model
    ``normal`` (Hertz by default: the per-point oracle below is Hertz's)."""
    from pathlib import Path

    scenarios = Path(__file__).resolve().parents[1] / "scenarios"
    sc = scenario_from_text(
        f"extends: {Path(SCENARIOS).name}\n"
        f"contact: {{rail_condition: {rail_condition}, normal: {normal}}}\n",
        source=scenarios / "variant.yaml",
    )
    return dataclasses.replace(sc, run=dataclasses.replace(sc.run, start_distance=85.0))


def curve_model(rail_condition: str = "dry", normal: str = "hertz"):
    return build_model(curve_scenario(rail_condition, normal))


def semi_wheelbase(model, iw):
    """Position of wheelset iw ahead of the bogie centre [m] (+a leading, -a trailing)."""
    return model.topology.body(model.wheelsets[iw]).cg[0]


def offset(model, iw):
    """State index of wheelset iw's first position (x; then y, z, roll, yaw)."""
    return model.layout.position(model.wheelsets[iw], "x")


def flanging_state(model):
    """Leading wheelset against the outer (left) rail, yawed; every rate nonzero."""
    y = model.nominal_state()
    nq, spin0 = model.layout.nq, model.layout.spin0
    for iw, (lat, yaw) in enumerate(((-6.6e-3, -6e-3), (-1.5e-3, 2e-3))):
        o = offset(model, iw)
        # local-track lateral position and yaw (the frame offsets are added back below)
        z, roll, ok = rigid_pose(
            model.wheel, model.rail, model.wr[0], model.wheel, model.rail, model.wr[1],
            lat, yaw, 1e-12, 60,
        )  # fmt: skip
        assert ok
        # bogie-frame values whose local-track values are (lat, yaw) (see local_inputs)
        a = semi_wheelbase(model, iw)
        kap = 1.0 / 250.0
        y[o + 1], y[o + 2], y[o + 3], y[o + 4] = (
            lat + a * a * kap / 2,
            z + 8e-5,
            roll,
            yaw + a * kap,
        )
        y[nq + o : nq + o + 5] = (0.01, 0.02, -0.003, 0.004, -0.002)
    y[spin0:] *= 1.0 + np.array([0.003, -0.002, 0.001, 0.004])
    return y


def local_inputs(model, y, iw):
    """The local-track-frame pose and rates rhs_kernel builds in a constant-curvature curve
    (κ0 = κ1, no cant change, no irregularity): yc = a² κ / 2, heading difference a κ."""
    kap = 1.0 / 250.0
    a = semi_wheelbase(model, iw)
    o = offset(model, iw)
    v = o + model.layout.nq
    yc = a * a * kap / 2.0
    return dict(
        xw=y[o], yl=y[o + 1] - yc, zl=y[o + 2], rl=y[o + 3], wl=y[o + 4] - a * kap,
        vxw=y[v], vyl=y[v + 1], vzl=y[v + 2], vrl=y[v + 3], vwl=y[v + 4], kap=kap,
    )  # fmt: skip


def call(kernel, model, y, iw, side, buf, out):
    li = local_inputs(model, y, iw)
    p = model.par
    spin = y[model.layout.spin0 + model.arrays.contacts["spin"][iw, side]]
    return kernel(
        model.wheel, model.rail, model.wr[side], li["xw"], li["yl"], li["zl"], li["rl"],
        li["wl"], li["vxw"], li["vyl"], li["vzl"], li["vrl"], li["vwl"], spin[0], spin[1],
        p[K.P_V], li["kap"], model.cpar, model.htable, model.ktable, model.creep_p, buf, out,
    )  # fmt: skip


#: rec_c columns summed over the points of a region, and the kernel's columns for them
SUMS = {
    K.C_N: W.K_N,
    K.C_FX: W.K_FX,
    K.C_FY: W.K_FY,
    K.C_MZ: W.K_MZ,
    K.C_POWER: W.K_POWER,
    K.C_TX: W.K_FCX,
    K.C_TY: W.K_FCY,
    K.C_TZ: W.K_FCZ,
}


#: record columns of the region's most loaded point: from the forces, from the search
MOST_LOADED_KERNEL = {
    K.C_XI: W.K_XI, K.C_ETA: W.K_ETA, K.C_PHI: W.K_PHI, K.C_A: W.K_A, K.C_B: W.K_B,
    K.C_VX: W.K_VX, K.C_VY: W.K_VY, K.C_VZ: W.K_VZ,
}  # fmt: skip
MOST_LOADED_SEARCH = {
    K.C_PEN: F_PEN, K.C_YTRACK: F_YTRACK, K.C_S: F_S, K.C_U: F_U, K.C_GAMMA: F_GAMMA,
    K.C_LEAD: F_X, K.C_R: F_R,
}  # fmt: skip


@pytest.mark.parametrize("normal", ["hertz", "kik_piotrowski"])
def test_rhs_records_sum_the_points_and_drive_the_spin_bodies(normal):
    """The right-hand side's per-region records are the sums of the points' forces (the
    recorder's part; the points themselves are checked against the physics below), each
    wheel's spin body gets the points' axial moments, and the wheelset and bogie totals are
    the points' forces turned from the local track axes into the bogie frame (by the heading
    difference x_i κ) with their yaw moment about the bogie centre. The same assembly for
    Hertz's points and for the strip model's pieces (rows of the same columns)."""
    model = curve_model(normal=normal)
    y = flanging_state(model)
    ev = model.evaluate(0.0, y)
    # the state is in the curve and the leading outer wheel is in flange contact (a
    # precondition, not a tolerance: its flange carries 0.93 kN with kik_piotrowski's strips)
    assert ev.totals[K.G_KAPPA] == pytest.approx(1.0 / 250.0)
    assert ev.contacts[0, 0, 1, K.C_N] > 500.0
    buf = np.zeros((MAXPTS, NFIELDS))
    out = np.zeros((MAXPTS, W.NK))
    checked = 0
    wheelset_fy = [0.0, 0.0]
    totals = np.zeros(3)  # the bogie's contact force x, y and yaw moment, bogie-frame axes
    for iw in range(2):
        li = local_inputs(model, y, iw)
        # local axes -> bogie frame: turned by the heading difference x_i κ (constant curve,
        # no cant difference); the moment about the axle went to the spin bodies
        x_i = model.vehicle.semi_wheelbase * (1.0 if iw == 0 else -1.0)
        dth = x_i * li["kap"]
        lf = np.zeros(2)
        lmz = 0.0
        for side in range(2):
            n = call(W.wheel_contact, model, y, iw, side, buf, out)
            act = [k for k in range(n) if out[k, W.K_ACTIVE]]
            lf += [sum(out[k, W.K_FCX] for k in act), sum(out[k, W.K_FCY] for k in act)]
            lmz += sum(out[k, W.K_MCZ] - out[k, W.K_MAX] * np.sin(li["rl"]) for k in act)
        bfx, bfy = lf[0] - dth * lf[1], lf[1] + dth * lf[0]
        y_ws = y[model.layout.position(model.wheelsets[iw], "y")]
        mz = lmz + x_i * bfy - y_ws * bfx  # about the bogie centre
        assert ev.wheelsets[iw, K.S_MZ] == pytest.approx(mz, rel=1e-9, abs=1e-6)
        assert ev.wheelsets[iw, K.S_FX] == pytest.approx(lf[0], rel=1e-9, abs=1e-6)
        totals += [bfx, bfy, mz]
    for name, value in zip((K.G_FX, K.G_FY, K.G_MZ), totals, strict=True):
        assert ev.totals[name] == pytest.approx(value, rel=1e-9, abs=1e-6)
    for iw in range(2):
        for side in range(2):
            n = call(W.wheel_contact, model, y, iw, side, buf, out)
            axial = 0.0
            for reg in range(2):
                rows = [k for k in range(n) if buf[k, F_REGION] == reg and out[k, W.K_ACTIVE]]
                rec = ev.contacts[iw, side, reg]
                for c, kc in SUMS.items():
                    got = sum(out[k, kc] for k in rows)
                    # the same operations in the same order: equal to rounding (1e-9 of the
                    # value, 1e-6 N absolute for the zero components)
                    assert got == pytest.approx(rec[c], rel=1e-9, abs=1e-6), (iw, side, reg, c)
                    checked += bool(rows)
                axial += sum(out[k, W.K_MAX] for k in rows)
                if not rows:
                    continue
                # T-gamma: the sum of |Fx xi + Fy eta| over the points
                tg = sum(abs(out[k, W.K_FX] * out[k, W.K_XI] + out[k, W.K_FY] * out[k, W.K_ETA])
                         for k in rows)  # fmt: skip
                assert rec[K.C_TGAMMA] == pytest.approx(tg, rel=1e-9, abs=1e-9)
                # the geometry and creepages of the region's most loaded point
                top = max(rows, key=lambda k: out[k, W.K_N])
                for c, kc in MOST_LOADED_KERNEL.items():
                    assert rec[c] == out[top, kc], (iw, side, reg, c)
                for c, fc in MOST_LOADED_SEARCH.items():
                    assert rec[c] == buf[top, fc], (iw, side, reg, c)
            # the spin body of this wheel (independent wheels, fixed flanges: one per wheel)
            k_spin = model.arrays.contacts["spin"][iw, side, 0]
            torque = ev.dydt[model.layout.spin0 + k_spin] * model.spin_inertia[k_spin]
            assert torque == pytest.approx(-axial, rel=1e-9, abs=1e-6)
            # the wheel's Y (on the rail, toward its field side) and Q (down on the rail)
            act = [k for k in range(n) if out[k, W.K_ACTIVE]]
            fy, fz = sum(out[k, W.K_FCY] for k in act), sum(out[k, W.K_FCZ] for k in act)
            field = -1.0 if side == 0 else 1.0  # the left wheel's field side is -y
            assert ev.wheels[iw, side, K.W_Y] == pytest.approx(-field * fy, rel=1e-9, abs=1e-6)
            assert ev.wheels[iw, side, K.W_Q] == pytest.approx(-fz, rel=1e-9, abs=1e-6)
            assert ev.wheels[iw, side, K.W_Q] > 0.0
            wheelset_fy[iw] += fy
        li = local_inputs(model, y, iw)
        assert ev.wheelsets[iw, K.S_AOA] == pytest.approx(li["wl"], abs=1e-12)
        assert ev.wheelsets[iw, K.S_YREL] == pytest.approx(li["yl"], abs=1e-12)
        # the track-shifting force: the wheelset's push on the track, +y
        assert ev.wheelsets[iw, K.S_H] == pytest.approx(-wheelset_fy[iw], rel=1e-9, abs=1e-6)
    assert checked >= 3 * len(SUMS)  # treads of all four wheels and one flange compared


#: the size of each output quantity at this state, for the round-off bound of components
#: near zero: forces 1e5 N, moments 1e4 N m, creepages 1e-3, spin 1e-2 1/m, semi-axes
#: 1e-2 m, slip velocities 1e-2 m/s, unit vectors 1, positions 1 m
SCALE = {
    W.K_N: 1e5, W.K_FX: 1e5, W.K_FY: 1e5, W.K_FCX: 1e5, W.K_FCY: 1e5, W.K_FCZ: 1e5,
    W.K_MZ: 1e4, W.K_MCX: 1e4, W.K_MCY: 1e4, W.K_MCZ: 1e4, W.K_MAX: 1e4, W.K_POWER: 1e4,
    W.K_XI: 1e-3, W.K_ETA: 1e-3, W.K_PHI: 1e-2, W.K_A: 1e-2, W.K_B: 1e-2,
    W.K_VX: 1e-2, W.K_VY: 1e-2, W.K_VZ: 1e-2,
    W.K_T1X: 1.0, W.K_T1Y: 1.0, W.K_T1Z: 1.0, W.K_T2X: 1.0, W.K_T2Y: 1.0, W.K_T2Z: 1.0,
    W.K_RX: 1.0, W.K_RY: 1.0, W.K_RZ: 1.0,
}  # fmt: skip


def _point_physics_by_hand(model, sc, li, wr, spin, buf_row, out_row):
    """Expected outputs of one point from the documented per-point physics (a dict)."""
    V, kap = model.speed, li["kap"]
    side, d = wr[WR_SIDE], wr[WR_D]
    cr, sr = np.cos(li["rl"]), np.sin(li["rl"])
    cy, sy = np.cos(li["wl"]), np.sin(li["wl"])
    e_axle = np.array([-cr * sy, cr * cy, sr])  # the axle after roll, then yaw
    n = buf_row[[F_NX, F_NY, F_NZ]]
    r = side * d * e_axle + buf_row[[F_X, F_Y, F_Z]]  # point from the wheelset centre
    reg = int(buf_row[F_REGION])
    omega = np.array([li["vrl"], 0.0, li["vwl"]]) - spin[reg] * e_axle  # body's rotation
    v_wheel = np.array([li["vxw"], li["vyl"], li["vzl"]]) + np.cross(omega, r)
    x_p, y_p = li["xw"] + r[0], li["yl"] + r[1]
    v_rail = np.array([-V * (1.0 - kap * y_p), -V * kap * x_p, 0.0])  # fixed to the ground
    slip = v_wheel - v_rail
    t1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    xi, eta = slip @ t1 / V, slip @ t2 / V
    phi = (omega @ n + kap * V * n[2]) / V
    N0, a, b, _ = hertz_from_penetration(buf_row[F_PEN], buf_row[F_A], buf_row[F_B],
                                         E=E_STEEL, nu=NU_STEEL)  # fmt: skip
    N = N0 * (1.0 + ALPHA * -(slip @ n))
    cond = model.rail_condition.region(reg)
    mu = cond.mu
    params = {**cond.model_params(sc.contact.model, speed=V), **sc.contact.parameters}
    Fx, Fy, Mz = creep_forces(sc.contact.model, xi, eta, phi, a, b, N, mu,
                              G=E_STEEL / (2 * (1 + NU_STEEL)), nu=NU_STEEL, nx=sc.contact.nx,
                              ny=sc.contact.ny, params=params)  # fmt: skip
    F = N * n + Fx * t1 + Fy * t2
    M = np.cross(r, F) + Mz * n
    return {
        W.K_N: N, W.K_A: a, W.K_B: b, W.K_XI: xi, W.K_ETA: eta, W.K_PHI: phi, W.K_FX: Fx,
        W.K_FY: Fy, W.K_MZ: Mz, W.K_VX: slip[0], W.K_VY: slip[1], W.K_VZ: slip[2],
        W.K_FCX: F[0], W.K_FCY: F[1], W.K_FCZ: F[2], W.K_MCX: M[0], W.K_MCY: M[1],
        W.K_MCZ: M[2], W.K_MAX: M @ e_axle, W.K_T1X: t1[0], W.K_T1Y: t1[1], W.K_T1Z: t1[2],
        W.K_T2X: t2[0], W.K_T2Y: t2[1], W.K_T2Z: t2[2], W.K_RX: r[0], W.K_RY: r[1],
        W.K_RZ: r[2], W.K_POWER: -V * (Fx * xi + Fy * eta + Mz * phi),
    }  # fmt: skip


@pytest.mark.parametrize("rail_condition", ["dry", "lubricated_flange"])
def test_point_forces_follow_the_documented_physics(rail_condition):
    """Every point in contact of the four wheels at the flanging state (tread, root and flange
    points, every rate nonzero): slip velocity, creepages, Hertz normal force with its
    Hunt-Crossley factor, creep forces of the region's friction and creep parameters (a
    lubricated flange has its own), the total force, its moment about the wheelset centre
    and the axial part that drives the spin body, each against the by-hand value. 1e-9
    relative (1e-6 absolute for the components near zero): the same formulas evaluated in
    another order."""
    sc = curve_scenario(rail_condition)
    model = build_model(sc)
    y = flanging_state(model)
    buf = np.zeros((MAXPTS, NFIELDS))
    out = np.zeros((MAXPTS, W.NK))
    regions = set()
    for iw in range(2):
        for side in range(2):
            n = call(W.wheel_contact, model, y, iw, side, buf, out)
            li = local_inputs(model, y, iw)
            spin = y[model.layout.spin0 + model.arrays.contacts["spin"][iw, side]]
            for k in range(n):
                if not out[k, W.K_ACTIVE]:
                    assert buf[k, F_PEN] <= 0.0 or out[k, W.K_N] == 0.0
                    continue
                want = _point_physics_by_hand(model, sc, li, model.wr[side], spin, buf[k], out[k])
                assert len(want) == 29  # every output column, each with its own slot
                for col, value in want.items():
                    tol = 1e-9 * max(abs(value), SCALE[col])  # round-off of that quantity
                    assert abs(out[k, col] - value) <= tol, (iw, side, col, out[k, col], value)
                regions.add(int(buf[k, F_REGION]))
    assert regions == {0, 1}


@pytest.mark.parametrize("normal", ["hertz", "kik_piotrowski"])
def test_pure_rolling_has_no_creep(normal):
    """A centred, unyawed wheelset on straight track whose spin rolls the point without slip
    (Ω r = V) has zero creepage and creep force at that point: the kinematics are right
    (for the strip model: at the piece's load centroid, whose rolling radius is F_R)."""
    model = curve_model(normal=normal)
    buf = np.zeros((MAXPTS, NFIELDS))
    out = np.zeros((MAXPTS, W.NK))
    z, roll, ok = rigid_pose(
        model.wheel, model.rail, model.wr[0], model.wheel, model.rail, model.wr[1], 0.0, 0.0,
        1e-12, 60,
    )  # fmt: skip
    assert ok
    p = model.par
    V = p[K.P_V]
    args = (model.wheel, model.rail, model.wr[1], 0.0, 0.0, z + 5e-5, roll, 0.0)
    n = W.wheel_contact(*args, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, V, 0.0, *_contact_par(model),
                        buf, out)  # fmt: skip
    k = int(np.argmax(out[:n, W.K_N]))
    r = float(buf[k, F_R])  # rolling radius of the point
    om = V / r
    W.wheel_contact(*args, 0.0, 0.0, 0.0, 0.0, 0.0, om, om, V, 0.0, *_contact_par(model),
                    buf, out)  # fmt: skip
    # |xi| ~ 1e-12: the rolling radius from the contact point, exactly; the tiny roll of the
    # rigid pose (1e-6 rad) gives |eta| < 1e-8
    assert abs(out[k, W.K_XI]) < 1e-9
    assert abs(out[k, W.K_ETA]) < 1e-6
    if normal == "hertz":
        # a symmetric ellipse: no longitudinal force from the spin. Not so on the strip
        # model's non-elliptic patch, whose strips creep by their own rolling radius and
        # spin (1.1 % of mu N here; CONTACT's patch at y = 0 likewise needs a
        # longitudinal creepage to cancel it, docs/contact_mechanics.md)
        assert abs(out[k, W.K_FX]) < 1e-3 * out[k, W.K_N]


def _contact_par(model):
    return model.cpar, model.htable, model.ktable, model.creep_p
