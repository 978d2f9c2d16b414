"""Quasi-static curving: the wheel-load difference against the roll-moment balance.

The solid TKS bogie 0.6 s into a R = 250 m curve with 110 mm cant at 70 km/h (steady from
~0.4 s). In the bogie frame (canted by φ, turning at Ω = V κ) every body feels the apparent
acceleration (g_y, g_z) = (g sin φ - V² κ cos φ, g cos φ + V² κ sin φ); g_y = -a_u, the
uncompensated acceleration, 0.789 m/s² here. Take moments about the track centreline at
rail level (the bogie frame's x axis; roll positive right side down; z = -height):

- wheel loads: the rails push up on each wheel, M_Q = Σ_c y_c F_z,c with F_z,c = -Q_c at
  the contact point's lateral position y_c (its position from the local centreline plus the
  local centreline's offset a² κ / 2 under each wheelset, docs/dynamics.md);
- the bogie's bodies (frame at h_f, wheelsets with their axleboxes at the axle height r0):
  Σ_b m_b (y_b g_z + h_b g_y);
- the car-body share m_c, whose load the secondary passes to the frame as if applied at its
  centre of mass h_c (tests/test_inertial_terms.py): m_c h_c g_y;
- the secondary's elastic forces toward the track-following car body, from the frame's
  deflection (u_y, Δφ) relative to the car body's reference: h_s F_y,s (F_y,s = -2 k_sy u_y)
  and -(2 k_sz d_s² + K_roll) Δφ (springs and anti-roll bar);
- the wheelsets' gyroscopic moment: their spin angular momentum H = I_s V / r0 turned at
  V κ needs 2 H V κ (460 N m per wheelset) from these loads: I_x φ̈ = M_x - H V κ = 0.

So M_Q + Σ_b m_b (y_b g_z + h_b g_y) + m_c h_c g_y + h_s F_y,s - (2 k_sz d_s² + K_roll) Δφ
= 2 H V κ. Neglected: the lateral forces' moment arms to the contact points' heights (a
few mm from the rail top; 5 mm × Σ|F_y| is the tolerance), the dampers (the state is
steady) and the flange contact's second point sharing the region's position.

With both wheels' contacts at ±e (e = 0.75 m), M_Q ≈ e ΣΔQ: the outer (left) minus inner
wheel loads of the two wheelsets together are ΣΔQ ≈ M_ext / e, 43.5 kN here, of which the
car-body share gives 40 kN (m_c h_c a_u / e).
"""

from __future__ import annotations

import math

import pytest
from model_probe import WHEELSETS, carbody_reference, contact, contact_force, total, wheel

from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import simulate
from bogiesim.vehicle.parameters import G_STANDARD

R, CANT = 250.0, 0.110


@pytest.fixture(scope="module")
def steady():
    sc = scenario_from_text(
        f"""
type: run
vehicle: {{wheelset: solid, flange: fixed}}
track:
  - {{type: curve, length_m: 100, radius_m: {R}, direction: right, cant_mm: 110}}
run: {{speed_kmh: 70, start_distance_m: 10}}
"""
    )
    model = build_model(sc)
    samples = []
    # held start: the car-body share's reference pose (where the secondary carries it
    # exactly) is taken at the centred vertical equilibrium, so the secondary's roll moment
    # is a term of its own (1074 N m). The settled start takes the reference at the curving
    # pose and the secondary's moment shrinks to 149 N m, below the balance's resolution;
    # the balance itself holds either way (measured 2026-12-15).
    y0 = initial_state(model, sc.run.initial, start="held")
    res = simulate(model, y0, 0.6, output_interval=0.05,
                   on_sample=samples.append, method="RK45", rtol=1e-4, atol=1e-6)  # fmt: skip
    assert res.status == "completed", res.message
    return model, samples[-1]


def external_moments(model, ev):
    """The right-hand terms of the balance (module docstring), by hand from the vehicle file."""
    v, lay = model.vehicle, model.layout
    kappa, phi = 1.0 / R, math.asin(CANT / 1.5)
    V, g = model.speed, G_STANDARD
    gy = g * math.sin(phi) - V**2 * kappa * math.cos(phi)
    gz = g * math.cos(phi) + V**2 * kappa * math.sin(phi)
    m_w = v.wheelset.mass + 2 * v.axlebox.mass
    pos = lambda body, dof: ev.y[lay.position(body, dof)]  # noqa: E731
    bodies = [(v.frame.mass, v.frame.cg_height - pos("frame", "z"), pos("frame", "y"))]
    bodies += [(m_w, model.r0 - pos(ws, "z"), pos(ws, "y")) for ws in WHEELSETS]
    s = v.secondary
    _, roll_ref, _ = carbody_reference(model)
    droll = pos("frame", "roll") - roll_ref
    u_y = pos("frame", "y") - droll * (v.frame.cg_height - s.height)  # spring point, θ × r
    H = v.wheelset.Iyy * V / model.r0
    return {
        "bogie": sum(m * (y * gz + h * gy) for m, h, y in bodies),
        "carbody": v.carbody_share_mass * v.carbody.cg_height * gy,
        "secondary": s.height * (-2 * s.ky * u_y)
        - (2 * s.kz * s.semi_spacing**2 + s.anti_roll) * droll,
        "gyroscopic": -2 * H * V * kappa,
        "a_u": -gy,
    }


def test_roll_moment_balance_of_the_wheel_loads(steady):
    model, ev = steady
    yc = model.vehicle.semi_wheelbase**2 / (2 * R)  # local centreline offset, 3.3 mm
    M_Q, sum_fy = 0.0, 0.0
    for iw in range(2):
        for side in ("left", "right"):
            for region in ("tread", "flange"):
                if contact(ev, iw, side, region, "normal_force") > 0.0:
                    fy, fz = contact_force(ev, iw, side, region)
                    M_Q += (contact(ev, iw, side, region, "track_y") + yc) * fz
                    sum_fy += abs(fy)
    ext = external_moments(model, ev)
    balance = M_Q + ext["bogie"] + ext["carbody"] + ext["secondary"] + ext["gyroscopic"]
    # the neglected arms of the lateral contact forces: 5 mm × Σ|F_y| (300 N m, 1 % of M_Q)
    assert abs(balance) < 0.005 * sum_fy
    # each term matters (the issue: a reversed car-body load transfer passed the
    # steady-curve tests): each exceeds the tolerance (from the held start the secondary's is
    # 1074 N m; from the settled start 149 N m, below it), and each is one the balance
    # needs: leaving it out leaves a larger residual
    for name in ("bogie", "carbody", "secondary", "gyroscopic"):
        assert abs(ext[name]) > 0.005 * sum_fy, name
        assert abs(balance - ext[name]) > abs(balance), name


def test_outer_minus_inner_wheel_load(steady):
    """ΣΔQ (outer minus inner, both wheelsets) against M_ext / e with e = 0.75 m. 10 %: the
    contacts sit between 0.715 and 0.761 m from the centreline (the leading outer wheel's
    root and flange inside e, measured), which moves ΣΔQ by ~7 % from M_ext / e; a reversed
    car-body load transfer (its load at 2 h_s - h_c instead of h_c) halves ΣΔQ."""
    model, ev = steady
    ext = external_moments(model, ev)
    M_ext = -(ext["bogie"] + ext["carbody"] + ext["secondary"] + ext["gyroscopic"])
    dQ = sum(wheel(ev, iw, "left", "Q") - wheel(ev, iw, "right", "Q") for iw in range(2))
    assert dQ == pytest.approx(M_ext / 0.75, rel=0.10)
    v = model.vehicle
    carbody_only = v.carbody_share_mass * v.carbody.cg_height * ext["a_u"] / 0.75
    assert carbody_only == pytest.approx(40.2e3, rel=0.01)  # 21 240 kg × 1.8 m × 0.789 / 0.75
    for iw in range(2):  # each wheelset's outer wheel carries the more
        assert wheel(ev, iw, "left", "Q") > wheel(ev, iw, "right", "Q")


def test_running_resistance_is_the_traction_force(steady):
    """Energy: in steady curving the friction power equals the work the car body does on the
    bogie, so the running resistance P/V is the traction force -ΣF_x - κ ΣM_z (contact
    forces and their yaw moment about the bogie centre, bogie-frame axes; the yaw moment
    works at the yaw rate V κ). 0.5 %: the dampers still dissipate a little of the
    transient at 0.6 s (test_simulate measures 0.09 % at 1.5 s); a resistance off by its
    definition (P·V, the tread power only) is off by far more."""
    model, ev = steady
    traction = -total(ev, "force_x") - total(ev, "moment_z") / R
    assert traction > 500.0  # curving costs about 1 kN here
    assert total(ev, "running_resistance") == pytest.approx(traction, rel=5e-3)
