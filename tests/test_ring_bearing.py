"""The free flange ring's bearing: its torque law, in the bogie and in the rig, action = reaction.

Law (docs/dynamics.md, scenario keys ``vehicle.flange_bearing_*``): the bearing puts
T = -(μ_b N_f d/2 + T_drag) tanh(ΔΩ/ω_s) on the ring and -T on the body it rides on, with
N_f the ring's contact load and ΔΩ the ring's spin rate minus that body's. One
implementation (``bogiesim.vehicle._bearing_kernel.ring_bearing_torque``) serves the bogie
model and the flange-contact rig; the issue found the bogie's copy of the load-dependent
term untested (dropping it went unnoticed), so these tests check the law in the code path
the bogie uses, through the spin accelerations of ``Model.rhs``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from model_probe import STRAIGHT, contact, model_on

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact.fields import F_REGION
from bogiesim.experiments import _rig_kernel as RK
from bogiesim.experiments import flange_contact as fc
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.model import static_state
from bogiesim.vehicle._bearing_kernel import ring_bearing_torque

SETTINGS = scenario_from_text("type: run\n").vehicle  # the scenario defaults
MU, D, DRAG, SLIP = (
    SETTINGS.flange_bearing_mu,
    SETTINGS.flange_bearing_diameter,
    SETTINGS.flange_bearing_drag,
    SETTINGS.flange_bearing_slip,
)


def law(delta_omega, load):
    """The bearing torque on the ring [N m], written out from the documented law."""
    return -(MU * abs(load) * D / 2 + DRAG) * math.tanh(delta_omega / SLIP)


def test_law_limits():
    """No torque without relative spin; the full Coulomb torque well beyond ω_s, odd in ΔΩ;
    the load-dependent part μ_b N d/2 is 85 % of it at N = 17.6 kN (the issue's case:
    0.0015 × 17.6 kN × 0.43 m = 11.4 N m against 2 N m of drag)."""
    assert ring_bearing_torque(0.0, 5e4, MU, D, DRAG, SLIP) == 0.0
    full = ring_bearing_torque(50 * SLIP, 17.6e3, MU, D, DRAG, SLIP)
    assert full == pytest.approx(-(MU * 17.6e3 * D / 2 + DRAG), rel=1e-12)
    assert ring_bearing_torque(-50 * SLIP, 17.6e3, MU, D, DRAG, SLIP) == -full
    assert (full + DRAG) / full == pytest.approx(0.85, abs=0.005)
    for dom, load in ((3e-3, 2e4), (-0.2, 0.0), (0.011, 1.1e5)):
        assert ring_bearing_torque(dom, load, MU, D, DRAG, SLIP) == pytest.approx(
            law(dom, load), rel=1e-12
        )


@pytest.fixture(scope="module")
def climbing():
    """Independent wheels with free rings; the leading wheelset pushed 7 mm to the left and
    yawed 15 mrad: its left wheel rides on the flange alone (the tread is lifted), so the
    left tread body touches nothing but its ring's bearing."""
    model = model_on(STRAIGHT, wheelset="independent", flange="free")
    y = model.nominal_state()
    y[model.layout.position("wheelset1", "y")] = -7e-3
    y[model.layout.position("wheelset1", "yaw")] = -0.015
    return model, static_state(model, y)


def test_bearing_torque_in_the_bogie_is_the_law_with_its_load(climbing):
    """ΔΩ = ±20 ω_s between the left ring and its tread: the tread's spin acceleration is the
    bearing's reaction alone, I_t Ω̇_t = -T, with T the law at the ring's recorded flange
    load; changing only the tread's spin changes the ring's acceleration by the change of T
    and the tread's by its negative (action = reaction; the ring's own contact is the same).
    The load-dependent part is most of the torque here, so dropping it fails."""
    model, y = climbing
    ev = model.evaluate(0.0, y)
    assert contact(ev, 0, "left", "tread", "normal_force") == 0.0  # tread lifted
    load = contact(ev, 0, "left", "flange", "normal_force")
    assert load > 1e4
    assert MU * load * D / 2 > 0.8 * (MU * load * D / 2 + DRAG)
    ring, tread = model.layout.spin(0, "left_flange"), model.layout.spin(0, "left_tread")
    I_ring = SETTINGS.flange_ring_inertia
    I_tread = model.vehicle.wheelset.Iyy / 2 - I_ring  # docs/dynamics.md
    rates = {}
    for sign in (1.0, -1.0):
        yy = y.copy()
        yy[tread] = yy[ring] - sign * 20 * SLIP
        rates[sign] = model.rhs(0.0, yy)
        T = law(sign * 20 * SLIP, load)
        # round-off of the torque sums: 1e-9 of the torque
        assert rates[sign][tread] * I_tread == pytest.approx(-T, rel=1e-9)
    dT = law(20 * SLIP, load) - law(-20 * SLIP, load)
    assert (rates[1.0][ring] - rates[-1.0][ring]) * I_ring == pytest.approx(dT, rel=1e-9)
    assert (rates[1.0][tread] - rates[-1.0][tread]) * I_tread == pytest.approx(-dT, rel=1e-9)
    # the other rings are unloaded: drag only, ΔΩ = 0 there gives no torque
    other = model.layout.spin(1, "left_flange")
    assert rates[1.0][other] == rates[-1.0][other]


def test_bearing_torque_grows_with_the_ring_load(climbing):
    """Pressing the climbing wheel 20 µm further into the rail raises the flange load; the
    full bearing torque (ΔΩ ≫ ω_s) on the lifted tread grows by μ_b ΔN d/2 exactly."""
    model, y = climbing
    ring, tread = model.layout.spin(0, "left_flange"), model.layout.spin(0, "left_tread")
    I_tread = model.vehicle.wheelset.Iyy / 2 - SETTINGS.flange_ring_inertia
    out = []
    for dz in (0.0, 2e-5):
        yy = y.copy()
        yy[model.layout.position("wheelset1", "z")] += dz
        yy[tread] = yy[ring] - 50 * SLIP
        ev = model.evaluate(0.0, yy)
        assert contact(ev, 0, "left", "tread", "normal_force") == 0.0
        out.append((contact(ev, 0, "left", "flange", "normal_force"), ev.dydt[tread] * I_tread))
    (n0, t0), (n1, t1) = out
    assert n1 > n0 + 1e3
    assert t1 - t0 == pytest.approx(MU * (n1 - n0) * D / 2, rel=1e-9)


def test_rig_bearing_is_the_same_law_with_action_and_reaction():
    """The flange-contact rig (PKS, the paper's inputs) calls the same law: with the ring
    turning faster than its tread, I_f Ω̇_f = -M_f + T and I_t Ω̇_t = -M_t - T, with M_t, M_f
    the axial moments of the tread and flange contact points and T the law at the flange
    points' normal force; the bearing torques cancel in the sum."""
    rig = fc.build_rig(design="PKS", wheel_load=125e3, guiding_force=50e3, attack_angle=0.015,
                       mu=0.25)  # fmt: skip
    y = fc.steady_state(rig)
    y = y.copy()
    y[5] = y[4] + 0.004  # ΔΩ = 0.4 ω_s: tanh in its linear-to-saturating range
    geo, frc = rig.contact(y)
    active = frc[:, W.K_ACTIVE] > 0.0
    flange = active & (geo[:, F_REGION] == 1.0)
    tread = active & (geo[:, F_REGION] == 0.0)
    assert flange.any() and tread.any()
    M_t, M_f = frc[tread, W.K_MAX].sum(), frc[flange, W.K_MAX].sum()
    T = law(0.004, frc[flange, W.K_N].sum())
    d = rig.rhs(0.0, y)
    I_t, I_f = rig.par[RK.R_IT], rig.par[RK.R_IF]
    scale = np.abs([M_t, M_f]).max()
    # the same sums in the same order as the kernel's: equal to round-off of the moments
    assert d[5] * I_f == pytest.approx(-M_f + T, abs=1e-9 * scale)
    assert d[4] * I_t == pytest.approx(-M_t - T, abs=1e-9 * scale)
    assert d[4] * I_t + d[5] * I_f == pytest.approx(-(M_t + M_f), abs=1e-9 * scale)
