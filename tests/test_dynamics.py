"""The bogie's right-hand side: equilibrium, symmetry, gyroscopic terms, flange-contact slip.

Single evaluations of the kernel (no time integration; those are in test_simulate.py).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from model_probe import lifted_state, response

from bogiesim.analysis import analytic
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model, static_state
from bogiesim.vehicle.parameters import G_STANDARD, load_vehicle

DESIGNS = [("solid", "fixed"), ("solid", "free"), ("independent", "fixed"), ("independent", "free")]


def straight_model(wheelset="solid", flange="fixed", speed_kmh=60.0, normal="kik_piotrowski"):
    sc = scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: {wheelset}, flange: {flange}}}
contact: {{normal: {normal}}}
track:
  - {{type: tangent, length_m: 100}}
run: {{speed_kmh: {speed_kmh}}}
"""
    )
    return build_model(sc)


def pos(model, body, dof):
    """State index of a position (the public layout)."""
    return model.layout.position(body, dof)


def rate(model, body, dof):
    return model.layout.velocity(body, dof)


def displaced_state(model, y1=2e-3, yaw1=1e-3, y2=-1e-3, yaw2=0.5e-3):
    """The centred equilibrium (so the car body's reference stays symmetric), then shifted."""
    y = static_state(model, model.nominal_state())
    y[pos(model, "wheelset1", "y")], y[pos(model, "wheelset1", "yaw")] = y1, yaw1
    y[pos(model, "wheelset2", "y")], y[pos(model, "wheelset2", "yaw")] = y2, yaw2
    return y


@pytest.mark.parametrize("wheelset,flange", DESIGNS)
def test_static_equilibrium_straight_track(wheelset, flange):
    """Each wheel carries Q = 13.8 t g / 2 (paper Table 1), no net lateral force."""
    model = straight_model(wheelset, flange)
    y = static_state(model, model.nominal_state())
    ev = model.evaluate(0.0, y)
    Q = ev.wheels[:, :, K.W_Q]
    expected = model.vehicle.axle_load * G_STANDARD / 2
    # S1002 on UIC60 1:40 touches the centred wheel in two tread points (radii 0.4599 and
    # 0.4604 m); one spin rate leaves them opposite creep forces with a net -4.7 N per
    # wheelset, whose pitch moment moves 0.7 N (1e-5 Q) from the trailing to the leading
    # axle. 5e-5 covers that; a wrong load path (axleboxes, car-body share) is 1e-2 or more.
    np.testing.assert_allclose(Q, expected, rtol=5e-5)
    # the total is the weight up to the vertical residual forces, which the solver accepts
    # up to 7 N per body (1e-4 Q0) but Newton takes far lower here (measured < 0.01 N):
    # 1e-6 of 271 kN (0.3 N) still catches a load-path error of a few newtons
    np.testing.assert_allclose(Q.sum(), 2 * model.vehicle.axle_load * G_STANDARD, rtol=1e-6)
    # the lateral components of the two wheels' normal forces cancel: < 1 N of 1 kN each
    assert np.all(np.abs(ev.wheelsets[:, K.S_H]) < 1.0)
    assert np.all(np.abs(ev.wheels[:, :, K.W_Y]) > 100.0)  # the cancelling parts are there
    # centred on straight track the flange does not touch
    assert np.all(ev.contacts[:, :, 1, K.C_N] == 0.0)


def _mirror(model, y):
    """The mirror image about the track's x-z plane: y, roll, yaw change sign, left <-> right."""
    m = y.copy()
    lay = model.layout
    for body in lay.body_names:
        for dof in ("y", "roll", "yaw"):
            for i in (lay.position(body, dof), lay.velocity(body, dof)):
                m[i] *= -1
    parts = lay.parts
    for iw in range(len(model.wheelsets)):
        for name in parts:
            if name.startswith("left_"):
                other = "right_" + name[len("left_") :]
                i, j = model.layout.spin(iw, name), model.layout.spin(iw, other)
                m[i], m[j] = y[j], y[i]
    return m


@pytest.mark.parametrize("wheelset,flange", [("solid", "fixed"), ("independent", "free")])
def test_left_right_symmetry(wheelset, flange):
    """The mirrored state gives the mirrored derivative (straight track, no cant)."""
    model = straight_model(wheelset, flange)
    y = displaced_state(model)
    rng = np.random.default_rng(1)
    nq, spin0 = model.layout.nq, model.layout.spin0
    y[nq:spin0] += 1e-3 * rng.standard_normal(nq)  # arbitrary rates
    y[spin0:] += 0.05 * rng.standard_normal(y.size - spin0)
    d = model.rhs(0.0, y)
    dm = model.rhs(0.0, _mirror(model, y))
    # the search and FASTSIM treat both sides with mirrored formulas: equal to round-off
    scale = np.max(np.abs(d))
    np.testing.assert_allclose(_mirror(model, d), dm, atol=1e-9 * scale)


def test_gyroscopic_coupling():
    """A spinning wheelset: roll I_x φ̈ = -I_s Ω ψ̇ and yaw I_z ψ̈ = +I_s Ω φ̇ (the angular
    momentum -I_s Ω e_y turned by the yaw and roll rates). The wheelset is lifted off the
    rails so that no contact force masks the terms; the primary suspension (at axle height)
    gives no roll moment from a yaw rate and no yaw moment from a roll rate."""
    model = straight_model("solid", "fixed")
    y = model.nominal_state()
    y[pos(model, "wheelset1", "z")] = -0.02  # 20 mm up: no contact
    omega = y[model.layout.spin(0, "axle")]
    Is = model.spin_inertia[0]
    # roll and yaw inertia of the wheelset with its axleboxes (parallel-axis terms at the
    # primary semi-spacing d): I + 2 (I_box + m_box d^2), from the vehicle file
    v = model.vehicle
    box, d = v.axlebox, v.primary.semi_spacing
    i_roll = v.wheelset.Ixx + 2 * (box.Ixx + box.mass * d**2)
    i_yaw = v.wheelset.Izz + 2 * (box.Izz + box.mass * d**2)
    w = 0.1
    base = model.rhs(0.0, y)
    yy = y.copy()
    yy[rate(model, "wheelset1", "yaw")] = w  # yaw rate
    i = rate(model, "wheelset1", "roll")
    d_roll = model.rhs(0.0, yy)[i] - base[i]
    assert d_roll == pytest.approx(-Is * omega * w / i_roll, rel=1e-9)
    yy = y.copy()
    yy[rate(model, "wheelset1", "roll")] = w  # roll rate
    i = rate(model, "wheelset1", "yaw")
    d_yaw = model.rhs(0.0, yy)[i] - base[i]
    assert d_yaw == pytest.approx(Is * omega * w / i_yaw, rel=1e-9)


def _flange_state(model, psi, lateral=-7e-3):
    """Leading wheelset against the left rail at angle of attack psi (nose to the left)."""
    y = model.nominal_state()
    y[pos(model, "wheelset1", "y")] = lateral
    y[pos(model, "wheelset1", "yaw")] = -psi
    return static_state(model, y)


def _slip_angles(ev):
    """(delta, chi) of the slip velocity of the left flange point: chi in the x-z plane
    from the horizontal, delta out of it (the paper's Eqs. 8-10 decomposition)."""
    c = ev.contacts[0, 0, 1]
    v = np.array([c[K.C_VX], c[K.C_VY], c[K.C_VZ]])
    chi = np.arctan2(abs(v[2]), abs(v[0]))
    delta = np.arcsin(abs(v[1]) / np.linalg.norm(v))
    return delta, chi, c


@pytest.mark.parametrize("psi", [0.005, 0.015])
def test_flange_slip_direction_tks(psi):
    """Rigid (TKS) wheel: the flange point slips at the angles of the paper's Eq. 11.

    The wheel rolls without slip at r_W = V/Ω; the flange point, at radius r_F = r_W + h_F
    and x_F ahead of the wheel centre, slips back at Ω h_F and down at Ω x_F.
    """
    model = straight_model("solid", "fixed")
    y = _flange_state(model, psi)
    y[model.layout.spin0 :] = model.speed / model.r0  # defines r_W = r0
    ev = model.evaluate(0.0, y)
    delta, chi, c = _slip_angles(ev)
    assert c[K.C_N] > 0.0 and c[K.C_GAMMA] > 0.9  # on the flange flank
    r_W = model.r0
    h_F = c[K.C_R] - r_W
    d_ref, chi_ref = analytic.slip_angles_tks(psi, c[K.C_GAMMA], r_W, h_F)
    # Eq. 11 takes x_F = r_F tan(psi) tan(beta) of an unrolled wheelset; here the wheelset
    # rolls by ~1 mrad at the flange and the lateral creep of the yawed axle enters: 1 %
    assert chi == pytest.approx(chi_ref, rel=0.01)
    assert delta == pytest.approx(d_ref, rel=0.01)


@pytest.mark.parametrize("K_W", [1.05, 0.98])
def test_flange_slip_direction_pks(K_W):
    """Free (PKS) flange turning at Ω_F = Ω_W / K_W: slip angles of the paper's Eq. 12."""
    psi = 0.015
    model = straight_model("solid", "free")
    y = _flange_state(model, psi)
    omega_w = model.speed / model.r0
    y[model.layout.spin(0, "axle")] = omega_w
    y[model.layout.spin(0, "left_flange")] = omega_w / K_W
    ev = model.evaluate(0.0, y)
    delta, chi, c = _slip_angles(ev)
    assert c[K.C_N] > 0.0 and c[K.C_GAMMA] > 0.9
    h_F = c[K.C_R] - model.r0
    d_ref, chi_ref = analytic.slip_angles_pks(psi, c[K.C_GAMMA], model.r0, h_F, K_W)
    # as for the TKS wheel (1 %); the longitudinal slip (K_W - 1) r_W - h_F is now a
    # difference of two mm-sized terms, which the 1 mrad roll shifts by ~2 %: 3 %
    assert chi == pytest.approx(chi_ref, rel=0.03)
    assert delta == pytest.approx(d_ref, rel=0.03)


#: Hertz: one point, the identity to rounding; the strip model: each strip's power with its
#: own slip, summed, against the piece's force times the slip at its load centroid (the
#: slip varies across a wide patch; measured 2e-4)
POWER_RTOL = {"hertz": 1e-9, "kik_piotrowski": 1e-3}


@pytest.mark.parametrize("normal", list(POWER_RTOL))
def test_friction_power_is_creep_force_times_slip(normal):
    """P = -(F·v_slip + M_z ω_slip,n) at every contact, with the force of the rail on the
    wheel and the 3-D slip velocity in track axes (at rest in the moving frame the normal
    component of the slip vanishes: wheel and rail surfaces slide on each other)."""
    model = straight_model("independent", "free", normal=normal)
    y = model.nominal_state()
    y[pos(model, "wheelset1", "y")], y[pos(model, "wheelset1", "yaw")] = -7e-3, -0.01
    y[pos(model, "wheelset2", "y")] = 3e-3  # one tread point per wheel (S1002 centred: two)
    y = static_state(model, y)
    spin0 = model.layout.spin0
    y[spin0:] *= 1.0 + 0.003 * np.arange(1, y.size - spin0 + 1)  # some creep everywhere
    ev = model.evaluate(0.0, y)
    c = ev.contacts.reshape(-1, K.NC)
    active = c[:, K.C_N] > 0.0
    assert active.sum() >= 4
    force = c[:, [K.C_TX, K.C_TY, K.C_TZ]]
    slip = c[:, [K.C_VX, K.C_VY, K.C_VZ]]
    spin_power = c[:, K.C_MZ] * c[:, K.C_PHI] * model.speed
    expected = -(np.sum(force * slip, axis=1) + spin_power)
    # the recorded power is -V (Fx xi + Fy eta + Mz phi) in contact-plane axes: the same
    # number if (t1, t2, n) is orthonormal and the slip lies in the contact plane
    np.testing.assert_allclose(c[active, K.C_POWER], expected[active], rtol=POWER_RTOL[normal],
                               atol=1e-6)  # fmt: skip
    assert np.all(c[active, K.C_POWER] > 0.0)  # friction dissipates
    assert ev.totals[K.G_POWER] == pytest.approx(c[active, K.C_POWER].sum(), rel=1e-12)


def test_design_changes_spin_inertia_not_mass():
    """All four designs have the same total spin inertia (paper Table 2: 140 kg m^2) and the
    same translating masses: a raised wheelset pushed sideways by Δy on its primary springs
    accelerates at -2 k_y Δy / m_w with m_w = 1500 + 2 × 175 kg, the frame displaced by Δy
    at -(4 k_py + 2 k_sy) Δy / 2660 kg, in every design."""
    v = load_vehicle()
    m_w = v.wheelset.mass + 2 * v.axlebox.mass
    for wheelset, flange in DESIGNS:
        model = straight_model(wheelset, flange)
        per_wheelset = model.spin_inertia.reshape(2, -1).sum(axis=1)
        # sums of the spin bodies' inertias: round-off
        np.testing.assert_allclose(per_wheelset, model.vehicle.wheelset.Iyy, rtol=1e-12)
        y0 = lifted_state(model)
        acc = response(model, y0, wheelset1_y=1e-4)
        # linear springs, differenced: round-off (1e-9)
        assert acc("wheelset1", "y") == pytest.approx(-2 * v.primary.ky * 1e-4 / m_w, rel=1e-9)
        acc = response(model, y0, frame_y=1e-4)
        k = 4 * v.primary.ky + 2 * v.secondary.ky
        assert acc("frame", "y") == pytest.approx(-k * 1e-4 / v.frame.mass, rel=1e-9)


def test_build_model_rejects_bad_speed():
    model = straight_model()
    with pytest.raises(ValueError, match="speed"):
        dataclasses.replace(model)  # a copy is fine
        from bogiesim.simulation.model import assemble

        assemble(
            design=model.design, vehicle=model.vehicle, track=model.track, speed=-1.0,
            start_distance=0.0, wheel=model.wheel, rail=model.rail, wr=model.wr,
            mu=(0.3, 0.3), creep_model="fastsim", creep_p=model.creep_p, nx=10, ny=10,
            design_settings=None,
        )  # fmt: skip


def test_static_state_in_a_curve_with_free_flange_rings():
    """Independent wheels with free flange rings start in equilibrium inside the transition.

    (Review finding: the rings' regularised bearing drag used to stall the Newton solve
    at 30 and 45 m of curve_R250.) With the lateral pose held (``start="held"``) each ring
    starts at its tread's spin rate; settled, a ring whose flange touches the rail starts
    at its own equilibrium rate (rolling on the flange, K_W != 1) and the others at their
    tread's. Every residual is within the solver's accepted value.
    """
    import dataclasses
    from pathlib import Path

    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model, equilibrium_residual, initial_state

    sc = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "curve_R250.yaml")
    for start in (30.0, 45.0):
        s = dataclasses.replace(sc, run=dataclasses.replace(sc.run, start_distance=start))
        model = build_model(s)
        y = initial_state(model, s.run.initial, start="held")
        lay = model.layout
        for ring, tread, *_ in model.rings:
            assert y[lay.spin0 + ring] == y[lay.spin0 + tread]
        d = model.rhs(0.0, y)
        assert np.all(np.isfinite(d))
        solved = [lay.velocity("frame", dof) for dof in ("x", "z", "roll", "pitch")]
        solved += [lay.velocity(ws, dof) for ws in ("wheelset1", "wheelset2")
                   for dof in ("x", "z", "roll")]  # fmt: skip
        rings = {int(r) for r in model.rings[:, 0]}
        solved += [lay.spin0 + k for k in range(y.size - lay.spin0) if k not in rings]
        # the equilibrium unknowns' accelerations: static_state's bound of 1e-4 m/s² (rad/s²)
        assert np.max(np.abs(d[solved])) < 1e-4
        assert equilibrium_residual(model, y, lateral=False, free_rings=False)[0] < 1.0
        y = initial_state(model, s.run.initial)
        ev = model.evaluate(0.0, y)
        touching = [r for r in model.rings if ev.contacts[r[2], r[3], 1, K.C_N] > 0.0]
        for ring, tread, *_ in model.rings:
            if not any(ring == r[0] for r in touching):
                assert y[model.layout.spin0 + ring] == y[model.layout.spin0 + tread]
        assert equilibrium_residual(model, y)[0] < 1.0
    # at 45 m the leading outer flange touches (13 kN) and its ring turns slower than its
    # tread: it rolls on the larger flange radius (the paper's K_W = Omega_W / Omega_F > 1)
    ring, tread = touching[0][:2]
    assert y[model.layout.spin0 + ring] < y[model.layout.spin0 + tread]
