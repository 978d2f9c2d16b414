"""The climb test: Y/Q at which the wheel climbs, against the angle of attack and friction.

Expected (Section 4 of [1] of bogiesim.analysis.analytic, and Nadal 1908): at a small angle of
attack the flange slips mostly longitudinally, that creep takes up the friction and the wheel
sustains a Y/Q well above Nadal's limit; at a large angle of attack the slip turns vertical
and the limit approaches Nadal's (Eq. 18); more friction, lower limit.

The ramp is 200 kN/s from 0.8 of Nadal's Y/Q: measured at psi = 2 mrad, mu = 0.3 (TKS,
free-spinning wheel), the limit is 1.628 at 100 kN/s, 1.642 at 200 kN/s, 1.671 at 500 kN/s:
200 kN/s is within 1 % of the slower, quasi-static ramp and keeps each case to seconds. The
tread's spin is held during the ramp (the paper's kinematics, climb.tread_spin: held).
"""

from __future__ import annotations

import dataclasses

import pytest

from bogiesim.analysis import analytic
from bogiesim.experiments import climb
from bogiesim.experiments import flange_contact as fc

RAMP = 2e5  # [N/s]


#: the numbers measured below are Hertz's (kik_piotrowski: docs/study.md, "Climb test")
HERTZ = dataclasses.replace(
    fc.default_scenario(),
    contact=dataclasses.replace(fc.default_scenario().contact, normal="hertz"),
)


def limit(design: str, psi: float, mu: float) -> climb.ClimbResult:
    rig = fc.build_rig(HERTZ, design=design, attack_angle=psi, mu=mu, ramp_rate=RAMP)
    start = 0.8 * float(analytic.nadal_factor(rig.beta_max, mu))
    return climb.climb_test(rig, start_ratio=start, lift_stop=5e-3, max_ratio=3.0)


@pytest.fixture(scope="module")
def cases():
    return {
        ("TKS", 0.002, 0.3): limit("TKS", 0.002, 0.3),
        ("PKS", 0.002, 0.3): limit("PKS", 0.002, 0.3),
        ("TKS", 0.03, 0.3): limit("TKS", 0.03, 0.3),
        ("PKS", 0.03, 0.3): limit("PKS", 0.03, 0.3),
        ("TKS", 0.03, 0.5): limit("TKS", 0.03, 0.5),
    }


def test_the_wheel_climbs_at_the_flange_face(cases):
    for r in cases.values():
        assert r.climbed
        # the largest Y/Q is reached on the flange face, within 2 deg of its steepest angle
        # (S1002: 70 deg): the contact has run up the flank before the wheel lifts off
        assert abs(r.beta_at_max - r.beta_max) < 0.035


def test_large_attack_angle_approaches_nadal(cases):
    """psi = 30 mrad: within 3 % of Nadal's limit at the flange angle (1.345 at mu = 0.3,
    0.949 at mu = 0.5), TKS and PKS alike (the paper: dK_N -> 1 at large psi). Measured
    1.347 / 1.350 and 0.930: the creep force is saturated and nearly vertical, as Nadal
    assumes; the 2 % below Nadal at mu = 0.5 is the contact angle at the maximum (69.4 deg,
    just under the flank's 70 deg)."""
    for key in (("TKS", 0.03, 0.3), ("PKS", 0.03, 0.3), ("TKS", 0.03, 0.5)):
        r = cases[key]
        assert r.YQ_climb == pytest.approx(r.nadal, rel=0.03)


def test_small_attack_angle_gives_a_high_limit(cases):
    """psi = 2 mrad: the TKS flange's longitudinal slip (tread spin held: omega h_F) takes
    up most of the friction; measured Y/Q = 1.87, 39 % above Nadal, and within 5 % of the
    modified Nadal criterion of the paper (Eq. 21 at the simulated geometry: 1.91); what is
    left is the elastic creep force, not exactly along the rigid slip."""
    small, large = cases[("TKS", 0.002, 0.3)], cases[("TKS", 0.03, 0.3)]
    assert small.YQ_climb > 1.2 * large.YQ_climb
    assert small.YQ_climb == pytest.approx(small.modified_nadal, rel=0.05)


def test_pks_climbs_earlier_than_tks_at_small_attack_angle(cases):
    """The free ring settles near its rolling limit (K_W = 1.020 measured), its longitudinal
    slip nearly vanishes and more of the friction acts in the cross-section: a lower limit
    than the TKS wheel's (the paper's dK_N < 1 near the rolling limit, Fig. 5). Measured
    1.64 against 1.87. It is still above Nadal's 1.345: at 2 mrad the ring's slip (only the
    vertical Omega x_F) is so small that the elastic creep force stays below mu N, which the
    paper's rigid Coulomb friction (modified Nadal = Nadal here) cannot show."""
    pks, tks = cases[("PKS", 0.002, 0.3)], cases[("TKS", 0.002, 0.3)]
    assert pks.YQ_climb < tks.YQ_climb - 0.1
    assert pks.YQ_climb > 1.1 * pks.nadal
    assert pks.K_W > 1.01  # the ring turns slower than the tread (rolling limit ~1.02)


def test_more_friction_lowers_the_limit(cases):
    assert cases[("TKS", 0.03, 0.5)].YQ_climb < cases[("TKS", 0.03, 0.3)].YQ_climb - 0.3


def test_ramp_must_rise():
    rig = fc.build_rig(design="TKS")
    with pytest.raises(ValueError, match="ramp"):
        climb.climb_test(rig, start_ratio=1.0, lift_stop=5e-3, max_ratio=2.0)
