"""The bogie frame's apparent forces in a curve, against their closed forms.

The bogie frame follows the track: it turns at Ω = V κ about z and is rolled by the cant
angle φ_c (docs/dynamics.md, "Equations"). For a body at rest in it the equations
m r̈ = F + m g_c - m a_O - m Ω̇ × r - 2 m Ω × ṙ and I_x φ̈ = M_x - Σ I_k Ω_k (ψ̇ + V κ) give,
with no contact (wheelsets raised off the rails) and the suspension at rest:

- lateral: ÿ = g sin φ_c - V² κ cos φ_c (gravity in the canted plane minus the centripetal
  acceleration; the negative of the uncompensated acceleration);
- vertical: z̈ = g cos φ_c + V² κ sin φ_c plus the suspension's own forces;
- Coriolis: Δẍ = 2 V κ Δẏ, Δÿ = -2 V κ Δẋ for a lateral or longitudinal rate;
- in a clothoid (κ' = dκ/ds): Ω̇ = V² κ', ψ̈ = -V² κ' for every body and a lateral
  Δÿ = -Ω̇ Δx between bodies Δx apart;
- gyroscopic roll of a spinning wheelset: Δφ̈ = -Σ I_k Ω_k V κ / I_x, about 460 N m per
  wheelset at R = 250 m and 70 km/h (the issue's figure).

Round-off: these are single products of the inputs; 1e-9 of the largest term.
"""

from __future__ import annotations

import math

import pytest
from model_probe import LIFT, WHEELSETS, lifted_state, model_on, response, wheel

from bogiesim.scenario import scenario_from_text
from bogiesim.vehicle.bogie import WheelDesign, spin_parts
from bogiesim.vehicle.parameters import G_STANDARD

R, CANT, KMH = 250.0, 0.110, 70.0
DESIGNS = [("solid", "fixed"), ("solid", "free"), ("independent", "fixed"), ("independent", "free")]
ROUND_OFF = 1e-9


def curve(direction="right", **kw):
    """A constant curve from s = 0 (no transition: κ and cant are uniform)."""
    track = (
        f"  - {{type: curve, length_m: 300, radius_m: {R}, direction: {direction}, cant_mm: 110}}"
    )
    return model_on(track, speed_kmh=KMH, start_m=100.0, **kw)


def check(got, expected, scale):
    assert abs(got - expected) <= ROUND_OFF * abs(scale), (got, expected)


def lateral_and_vertical_by_hand(model, direction):
    """(ÿ, z̈ without suspension) of a free body: g sin φ - V² κ cos φ, g cos φ + V² κ sin φ,
    with κ = ±1/R and φ = ±asin(h / 1.5 m) (left rail higher in a right curve)."""
    sign = 1.0 if direction == "right" else -1.0
    kappa, phi = sign / R, sign * math.asin(CANT / 1.5)
    V, g = model.speed, G_STANDARD
    return g * math.sin(phi) - V**2 * kappa * math.cos(phi), g * math.cos(
        phi
    ) + V**2 * kappa * math.sin(phi)


@pytest.mark.parametrize("direction", ["right", "left"])
def test_lifted_wheelset_feels_gravity_and_centripetal_acceleration(direction):
    """A raised wheelset with its suspension at rest laterally: ÿ = g sin φ - V² κ cos φ
    (-0.789 m/s² at 110 mm cant, 70 km/h, R 250 m); vertically g cos φ + V² κ sin φ plus its
    two primary springs, preload (m_f + m_c) g / 4 each and compressed by the lift."""
    model = curve(direction)
    v = model.vehicle
    gy, gz = lateral_and_vertical_by_hand(model, direction)
    # by hand: 19.44²/250 cos(0.0733) - 9.807 × 0.110/1.5 = 1.508 - 0.719 (to 1e-3)
    assert abs(gy) == pytest.approx(0.789, abs=1e-3)
    d = model.rhs(0.0, lifted_state(model))
    m_w = v.wheelset.mass + 2 * v.axlebox.mass
    preload = (v.frame.mass + v.carbody_share_mass) * G_STANDARD / 4
    for ws in WHEELSETS:
        check(d[model.layout.velocity(ws, "y")], gy, gy)
        z_acc = gz + 2 * (preload + v.primary.kz * LIFT) / m_w
        check(d[model.layout.velocity(ws, "z")], z_acc, z_acc)


@pytest.mark.parametrize("direction", ["right", "left"])
def test_carbody_load_reaches_the_frame_at_the_carbody_height(direction):
    """The track-following car body loads the frame through the secondary with its own
    lateral load m_c ÿ_free at its centre of mass, h_c above the rail: the frame (suspension
    at rest) accelerates at (1 + m_c/m_f) ÿ_free and rolls with I_fx φ̈ = (h_c - h_f) m_c
    ÿ_free, toward the outside of the curve (negative roll in a right curve: the left side
    goes down). A reversed roll load transfer reverses the roll."""
    model = curve(direction)
    v = model.vehicle
    gy, _ = lateral_and_vertical_by_hand(model, direction)
    m_c, m_f = v.carbody_share_mass, v.frame.mass
    d = model.rhs(0.0, model.nominal_state())  # the frame feels no contact force
    check(d[model.layout.velocity("frame", "y")], (1 + m_c / m_f) * gy, gy * m_c / m_f)
    roll = (v.carbody.cg_height - v.frame.cg_height) * m_c * gy / v.frame.Ixx
    check(d[model.layout.velocity("frame", "roll")], roll, roll)
    assert roll * (1 if direction == "right" else -1) < 0.0


@pytest.mark.parametrize("body", ["frame", "wheelset1", "wheelset2"])
def test_coriolis_terms(body):
    """A lateral rate ẏ adds 2 V κ ẏ to ẍ, a longitudinal rate ẋ adds -2 V κ ẋ to ÿ (the
    dampers these rates stretch act along the rate only)."""
    model = curve()
    y0 = lifted_state(model)
    om = model.speed / R
    rate = 0.05
    acc = response(model, y0, **{f"d_{body}_y": rate})
    check(acc(body, "x"), 2 * om * rate, 2 * om * rate)
    acc = response(model, y0, **{f"d_{body}_x": rate})
    check(acc(body, "y"), -2 * om * rate, 2 * om * rate)


def test_transition_yaw_acceleration_of_the_frame():
    """In the middle of a 60 m clothoid to R = 250 m, κ' = 1/(R L): every body at rest in
    the bogie frame has ψ̈ = -V² κ', and the two wheelsets, 2a apart along x, differ in ÿ by
    -V² κ' 2a (the -m Ω̇ × r term)."""
    track = (
        "  - {type: tangent, length_m: 50}\n  - {type: transition, length_m: 60}\n"
        f"  - {{type: curve, length_m: 100, radius_m: {R}, direction: right, cant_mm: 0}}"
    )
    model = model_on(track, speed_kmh=KMH, start_m=80.0)
    omd = model.speed**2 / (R * 60.0)
    d = model.rhs(0.0, lifted_state(model))
    lay = model.layout
    for body in ("frame", *WHEELSETS):
        # κ' from the track table's slope of a linear κ: exact to round-off
        check(d[lay.velocity(body, "yaw")], -omd, omd)
    a = model.vehicle.semi_wheelbase
    diff = d[lay.velocity("wheelset1", "y")] - d[lay.velocity("wheelset2", "y")]
    check(diff, -omd * 2 * a, omd * 2 * a)


def _spin_inertias_by_hand(design, v, ring):
    """docs/dynamics.md: the axle carries 140 kg m² (solid), each independent wheel half;
    a free flange ring takes its own inertia out of its wheel's."""
    wheelset, flange = design
    out = {}
    for part in spin_parts_of(design):
        if part == "axle":
            out[part] = v.wheelset.Iyy - (2 * ring if flange == "free" else 0.0)
        elif part.endswith("tread"):
            out[part] = v.wheelset.Iyy / 2 - (ring if flange == "free" else 0.0)
        else:
            out[part] = ring
    return out


def spin_parts_of(design):
    return spin_parts(WheelDesign(*design))


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: "/".join(d))
@pytest.mark.parametrize("direction", ["right", "left"])
def test_gyroscopic_roll_moment_in_a_curve(design, direction):
    """A raised wheelset whose spin bodies turn at Ω_k: the angular momentum -Σ I_k Ω_k e_y
    turned by the curve's yaw rate V κ gives I_x Δφ̈ = -Σ I_k Ω_k V κ (the term the issue
    found untested). Each spin body turns at its own rate here, so every body's share of
    the sum is checked; at Ω = V/r0 for all the moment is 460 N m per wheelset."""
    model = curve(direction, wheelset=design[0], flange=design[1])
    v = model.vehicle
    y0 = lifted_state(model)
    ring = scenario_from_text("type: run\n").vehicle.flange_ring_inertia  # the default
    inertia = _spin_inertias_by_hand(design, v, ring)
    kappa = (1.0 if direction == "right" else -1.0) / R
    omega0 = model.speed / model.r0
    I_wx = v.wheelset.Ixx + 2 * (v.axlebox.Ixx + v.axlebox.mass * v.primary.semi_spacing**2)
    if design == ("solid", "fixed"):
        moment = -v.wheelset.Iyy * omega0 * model.speed * kappa
        assert abs(moment) == pytest.approx(460.0, rel=0.01)  # the number, by hand
    spinning = y0.copy()
    still = y0.copy()
    for iw in range(2):
        for k, part in enumerate(inertia):
            still[model.layout.spin(iw, part)] = 0.0
            spinning[model.layout.spin(iw, part)] = omega0 * (1.0 + 0.1 * k)
    d1, d0 = model.rhs(0.0, spinning), model.rhs(0.0, still)
    H = sum(inertia[p] * omega0 * (1.0 + 0.1 * k) for k, p in enumerate(inertia))
    for ws in WHEELSETS:
        i = model.layout.velocity(ws, "roll")
        check(d1[i] - d0[i], -H * model.speed * kappa / I_wx, H * model.speed / R / I_wx)


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: "/".join(d))
def test_gyroscopic_yaw_and_roll_coupling_of_every_design(design):
    """On straight track: I_x Δφ̈ = -Σ I_k Ω_k ψ̇ and I_z Δψ̈ = +Σ I_k Ω_k φ̇, with every
    spin body's inertia by hand (the solid TKS case is also test_dynamics's)."""
    track = "  - {type: tangent, length_m: 200}"
    model = model_on(track, wheelset=design[0], flange=design[1])
    v = model.vehicle
    y0 = lifted_state(model)
    H = model.speed / model.r0 * v.wheelset.Iyy  # every design: 140 kg m² in total
    d = v.primary.semi_spacing
    I_wx = v.wheelset.Ixx + 2 * (v.axlebox.Ixx + v.axlebox.mass * d**2)
    I_wz = v.wheelset.Izz + 2 * (v.axlebox.Izz + v.axlebox.mass * d**2)
    rate = 0.1
    for ws in WHEELSETS:
        acc = response(model, y0, **{f"d_{ws}_yaw": rate})
        # the yaw rate also works the primary x dampers (yaw only): roll is gyroscopic alone
        check(acc(ws, "roll"), -H * rate / I_wx, H * rate / I_wx)
        acc = response(model, y0, **{f"d_{ws}_roll": rate})
        check(acc(ws, "yaw"), H * rate / I_wz, H * rate / I_wz)


def test_lifted_state_has_no_contact():
    """The premise of the oracles above: at LIFT no wheel touches its rail."""
    model = curve()
    ev = model.evaluate(0.0, lifted_state(model))
    assert not ev.contacts.any()
    for iw in range(2):
        for side in ("left", "right"):
            assert wheel(ev, iw, side, "wheel_lift") > 0.9 * LIFT  # lifted by about LIFT
