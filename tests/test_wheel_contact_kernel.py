"""The shared per-wheel contact kernel reproduces the bogie right-hand side's contact block.

``bogiesim.contact._wheel_contact_kernel.wheel_contact`` is the per-contact-point block of
``rhs_kernel`` taken out; both must give the same numbers for the same state (one source of
truth for the bogie model and the flange-contact rig).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact.fields import F_R, F_REGION, MAXPTS, NFIELDS
from bogiesim.scenario import load_scenario
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model

SCENARIOS = "scenarios/curve_R250_tks_independent.yaml"


def curve_model():
    """TKS independent wheels (one spin body per wheel, no ring bearing torque), both
    wheelsets in the full R = 250 m curve (bogie centre at 85 m: 60 m of tangent and
    transition behind, wheelsets at 83.7 and 86.3 m)."""
    from pathlib import Path

    sc = load_scenario(Path(__file__).resolve().parents[1] / SCENARIOS)
    sc = dataclasses.replace(sc, run=dataclasses.replace(sc.run, start_distance=85.0))
    return build_model(sc)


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


@pytest.mark.parametrize("jitted", [True, False], ids=["jit", "python"])
def test_reproduces_rhs_kernel_contact_forces(jitted):
    model = curve_model()
    y = flanging_state(model)
    ev = model.evaluate(0.0, y)
    # the state is in the curve and the leading outer wheel is in flange contact
    assert ev.totals[K.G_KAPPA] == pytest.approx(1.0 / 250.0)
    assert ev.contacts[0, 0, 1, K.C_N] > 1e3
    kernel = W.wheel_contact if jitted else W.wheel_contact.py_func
    buf = np.zeros((MAXPTS, NFIELDS))
    out = np.zeros((MAXPTS, W.NK))
    checked = 0
    for iw in range(2):
        for side in range(2):
            n = call(kernel, model, y, iw, side, buf, out)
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
            # the spin body of this wheel (independent wheels, fixed flanges: one per wheel)
            k_spin = model.arrays.contacts["spin"][iw, side, 0]
            torque = ev.dydt[model.layout.spin0 + k_spin] * model.spin_inertia[k_spin]
            assert torque == pytest.approx(-axial, rel=1e-9, abs=1e-6)
    assert checked >= 3 * len(SUMS)  # treads of all four wheels and one flange compared


def test_pure_rolling_has_no_creep():
    """A centred, unyawed wheelset on straight track whose spin rolls the point without slip
    (Ω r = V) has zero creepage and creep force at that point: the kinematics are right."""
    model = curve_model()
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
    assert abs(out[k, W.K_FX]) < 1e-3 * out[k, W.K_N]


def _contact_par(model):
    return model.cpar, model.htable, model.ktable, model.creep_p
