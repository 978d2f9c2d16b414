"""Physics of the paper's analytical flange-climbing model (bogiesim.analysis.analytic).

[1] is the study (Mikhailov et al., Symmetry 13 (2021) 1955, doi:10.3390/sym13101955; Sections
3-4, Eqs. 1-25); [2] Nadal (1908).
Tolerances: "rounding" means a few ulps of a chain of ~10 float operations
(rtol 1e-12); others are explained where they are set.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from bogiesim.analysis import analytic as an

P = an.PAPER
ROUNDING = 1e-12  # relative: a chain of a few float operations, far above 1e-16 ulps
BETAS = np.radians([60.0, 65.0, 70.0, 75.0])


# ------------------------------------------------------------ reactions (Eqs. 1-3)


def test_normal_force_is_projection_of_loads_on_flange_normal():
    # Eq. 2 as printed, R·sin(pi - beta - phi0), equals Y·sin(beta) + Q·cos(beta),
    # and equals the form inside Eqs. 13-14, sqrt(Q² + Y²)·sin(beta + arctan(Q/Y)).
    Q = np.array([[0.0], [50e3], [125e3], [200e3]])
    Y = np.array([0.0, 10e3, 50e3, 150e3])  # includes N = 0 at Q = Y = 0: atol 1e-9 N there
    for beta in BETAS:
        N = an.flange_normal_force(Q, Y, beta)
        np.testing.assert_allclose(N, Y * np.sin(beta) + Q * np.cos(beta), rtol=ROUNDING, atol=1e-9)
        Ypos = Y[1:]
        eq13 = np.sqrt(Q**2 + Ypos**2) * np.sin(beta + np.arctan(Q / Ypos))
        np.testing.assert_allclose(N[:, 1:], eq13, rtol=ROUNDING, atol=1e-9)


def test_reaction_resolves_into_the_applied_loads():
    # Eqs. 1, 3: R·cos(phi0) = Y, R·sin(phi0) = P.
    Q, Y = 125e3, np.array([0.0, 1e3, 50e3, 500e3])
    R, phi0 = an.reaction_force(Q, Y), an.reaction_angle(Q, Y)
    np.testing.assert_allclose(R * np.cos(phi0), Y, rtol=ROUNDING, atol=1e-9)
    np.testing.assert_allclose(R * np.sin(phi0), Q, rtol=ROUNDING)


# ------------------------------------------------------------ geometry (Eqs. 11, 12, 25)


@pytest.mark.parametrize("psi", [0.002, 0.015, -0.015, 0.1])
@pytest.mark.parametrize("beta_deg", [60.0, 70.0])
def test_contact_lead_is_where_the_yawed_wheel_silhouette_touches(psi, beta_deg):
    # Independent check of the derivation in flange_contact_lead: model the flange as
    # a cone r(s) = R0 - tan(beta)·s (s axial, toward the field side), yaw it by psi,
    # and find numerically its lowest point over the track-lateral line y = y0 (the
    # silhouette seen along a rail straight along x). Its lead in wheel axes must be
    # r·tan(beta)·tan(psi) at the radius r of that point.
    beta = math.radians(beta_deg)
    R0, y0 = 0.485, -0.03
    tb, cp, sp = math.tan(beta), math.cos(psi), math.sin(psi)

    def lowest_z(theta):  # the point of the generator at angle theta lying on y = y0
        s = (y0 - R0 * math.sin(theta) * sp) / (cp - tb * math.sin(theta) * sp)
        return -(R0 - tb * s) * math.cos(theta), s

    best = minimize_scalar(
        lambda t: lowest_z(t)[0], bounds=(-0.6, 0.6), method="bounded", options={"xatol": 1e-13}
    )
    theta = best.x
    r = R0 - tb * lowest_z(theta)[1]
    lead = r * math.sin(theta)
    # The maximum is flat: theta is found to about sqrt(machine eps) ~ 1e-8 relative,
    # which gives the lead to ~1e-7 relative; 1e-6 leaves margin.
    assert lead == pytest.approx(r * tb * math.tan(psi), rel=1e-6)
    r_W, h_F = 0.475, r - 0.475
    assert an.flange_contact_lead(psi, beta, r_W, h_F) == pytest.approx(lead, rel=1e-6)


def test_tan_chi_is_lead_over_flange_depth():
    # Eq. 11: tan(chi) = x_F/h_F, the vertical over the longitudinal slip of the TKS flange.
    psi = np.linspace(-0.05, 0.05, 21)
    for beta in BETAS:
        x_F = an.flange_contact_lead(psi, beta, P.r_W, P.h_F)
        _, chi = an.slip_angles_tks(psi, beta, P.r_W, P.h_F)
        np.testing.assert_allclose(np.tan(chi), x_F / P.h_F, rtol=ROUNDING, atol=1e-15)


def test_printed_forms_of_eqs_11_12():
    # The implementation (arctan2) against Eqs. 11-12 typed as printed.
    psi = np.linspace(0.0005, 0.05, 25)[:, None]
    K_W = np.array([1.0, 1.01, 1.02, 1.021, 1.03, 1.05])
    r, h, b = P.r_W, P.h_F, P.beta
    a = (r + h) * np.tan(psi) * np.tan(b)
    chi11 = np.arctan(a / h)
    chi12 = np.arcsin(a / np.sqrt(((K_W - 1) * r - h) ** 2 + a**2))
    d, c = an.slip_angles_tks(psi, b, r, h)
    ds, cs = an.slip_angles_pks(psi, b, r, h, K_W)
    np.testing.assert_allclose(c, chi11, rtol=ROUNDING)
    np.testing.assert_allclose(d, np.arctan(np.sin(chi11) / np.tan(b)), rtol=ROUNDING)
    # arcsin near 1 loses half the digits (d(arcsin)/dx ~ 1/sqrt(1 - x²)): 1e-8
    np.testing.assert_allclose(cs, chi12, rtol=1e-8)
    np.testing.assert_allclose(ds, np.arctan(np.sin(chi12) / np.tan(b)), rtol=1e-8)


def test_pks_at_unit_speed_ratio_is_tks():
    # K_W = 1: the flange turns with the tread, Eq. 12 becomes Eq. 11 exactly.
    psi = np.linspace(-0.05, 0.05, 11)
    np.testing.assert_allclose(
        an.slip_angles_pks(psi, P.beta, P.r_W, P.h_F, 1.0),
        an.slip_angles_tks(psi, P.beta, P.r_W, P.h_F),
        rtol=ROUNDING,
        atol=1e-15,
    )


def test_slip_direction_is_a_unit_vector_in_the_flange_tangent_plane():
    # (cos d cos c, sin d, cos d sin c) has unit length, so |F| = mu·N (Coulomb), and is
    # orthogonal to the flange normal (0, sin(beta), -cos(beta)) in (x, y, z-up): the
    # meaning of delta = arctan(sin(chi)/tan(beta)).
    psi = np.linspace(-0.1, 0.1, 41)[:, None]
    for beta in BETAS:
        d, c = an.slip_angles_pks(psi, beta, P.r_W, P.h_F, np.array([1.0, 1.021, 1.04]))
        fx, fy, fz = an.friction_components(1.0, 1.0, d, c)
        np.testing.assert_allclose(fx**2 + fy**2 + fz**2, 1.0, rtol=ROUNDING)
        # a rotation of a unit vector by the flange angle: round-off
        np.testing.assert_allclose(fy * np.sin(beta) - fz * np.cos(beta), 0.0, atol=1e-15)


def test_psi_to_zero_limit():
    # psi -> 0: the contact point is under the axle, no vertical slip: chi, delta -> 0,
    # the TKS vertical friction (Eq. 13) vanishes and all friction is longitudinal.
    d, c = an.slip_angles_tks(0.0, P.beta, P.r_W, P.h_F)
    assert (d, c) == (0.0, 0.0)
    fx, fy, fz = an.flange_friction(P.Q, P.Y_G, P.mu, P.beta, d, c)
    N = an.flange_normal_force(P.Q, P.Y_G, P.beta)
    assert fz == 0.0 and fy == 0.0 and fx == pytest.approx(P.mu * N, rel=ROUNDING)
    # and linearly: chi ~ (r_W + h_F)·tan(beta)·psi/h_F, relative error O(chi²) ~ 4e-6 here
    psi = 1e-6
    _, c = an.slip_angles_tks(psi, P.beta, P.r_W, P.h_F)
    assert c == pytest.approx((P.r_W + P.h_F) * math.tan(P.beta) * psi / P.h_F, rel=1e-5)


def test_chi_star_tends_to_right_angle_at_the_rolling_limit():
    # K_W -> (r_W + h_F)/r_W: the PKS flange rolls, no longitudinal slip: chi* -> pi/2.
    K_roll = an.rolling_limit(P.r_W, P.h_F)
    assert K_roll == pytest.approx(1.0 + P.h_F / P.r_W, rel=ROUNDING)
    gaps = np.array([1e-2, 1e-3, 1e-4, 1e-5, 1e-7])
    _, chi = an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, K_roll - gaps)
    assert np.all(np.diff(chi) > 0)
    # residual pi/2 - chi* ~ |b|/x_F = r_W·gap/x_F ~ 2e-6 at the last gap
    assert chi[-1] == pytest.approx(math.pi / 2, abs=1e-5)
    _, chi_at = an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, K_roll)
    assert chi_at == pytest.approx(math.pi / 2, abs=1e-12)  # b is a rounding residue
    # the arcsin of Eq. 12 sees only |b|: symmetric about the rolling limit
    _, chi_above = an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, K_roll + gaps)
    np.testing.assert_allclose(chi_above, chi, rtol=1e-9)  # K_roll ± gap rounds differently


# ------------------------------------------------------------ climb and k_S (Eqs. 6-16)


def test_stability_coefficient_is_eq15_over_its_right_side():
    # Eq. 16 = (Q - F_Z)·tan(beta)/Y_G, and k_S < 1 exactly where Eq. 15 holds.
    Y = np.linspace(5e3, 400e3, 80)
    for design in an.DESIGNS:
        d, c = an.slip_angles(design, P.psi, P.beta, P.r_W, P.h_F, P.K_W)
        kS = an.stability_coefficient(P.Q, Y, P.mu, P.beta, d, c)
        F_Z = an.flange_friction(P.Q, Y, P.mu, P.beta, d, c)[2]
        np.testing.assert_allclose(kS, (P.Q - F_Z) * np.tan(P.beta) / Y, rtol=ROUNDING)
        climbs = an.climb_possible(P.Q, Y, P.mu, P.beta, d, c)
        np.testing.assert_array_equal(climbs, kS < 1)
        assert climbs.any() and not climbs.all()  # the range spans the limit


def test_stability_coefficient_without_friction_is_flange_slope_ratio():
    # mu = 0: Y_Z = Y/tan(beta) against P alone, k_S = Q·tan(beta)/Y_G (climb at Y/Q = tan(beta)).
    Y = np.array([10e3, 100e3, 300e3])
    assert an.stability_coefficient(P.Q, Y, 0.0, P.beta, 0.3, 1.0) == pytest.approx(
        P.Q * math.tan(P.beta) / Y, rel=ROUNDING
    )


@pytest.mark.parametrize("design", an.DESIGNS)
def test_stability_limit_guiding_force_closed_form(design):
    # k_S = 1 at Y/Q = tan(beta)·(1 - a·cos(beta))/(1 + a·sin(beta)·tan(beta)), with
    # a = mu·cos(delta)·sin(chi) (Eq. 16 with N = Y sin(beta) + Q cos(beta)), solved by brentq.
    d, c = an.slip_angles(design, P.psi, P.beta, P.r_W, P.h_F, P.K_W)
    a = P.mu * math.cos(d) * math.sin(c)
    t = math.tan(P.beta)
    closed = t * (1 - a * math.cos(P.beta)) / (1 + a * math.sin(P.beta) * t)
    root = brentq(lambda y: an.stability_coefficient(P.Q, y * P.Q, P.mu, P.beta, d, c) - 1, 0.1, 10)
    assert root == pytest.approx(closed, rel=1e-10)  # brentq default xtol 2e-12 on ~1.6


def test_fig4_trends_stated_in_the_paper():
    # Fig. 4 of [1]: k_S falls with the guiding force and is "practically the same" for
    # both designs; the PKS one is the lower (its chi* > chi for 1 < K_W < 1 + 2 h_F/r_W).
    Y = np.linspace(10e3, 250e3, 49)
    kS = {}
    for design in an.DESIGNS:
        d, c = an.slip_angles(design, P.psi, P.beta, P.r_W, P.h_F, P.K_W)
        kS[design] = an.stability_coefficient(P.Q, Y, P.mu, P.beta, d, c)
        assert np.all(np.diff(kS[design]) < 0)
    assert np.all(kS["PKS"] < kS["TKS"])
    # "practically the same": within 10 % over the whole range (it is 1 % to 9.4 %)
    assert np.all(kS["PKS"] / kS["TKS"] > 0.9)


# ------------------------------------------------------------ Nadal (Eqs. 17-22)


@pytest.mark.parametrize(
    ("beta_deg", "mu", "expected"),
    [
        # Nadal's formula [2] (Eq. 18), by hand: (tan b - mu)/(1 + mu tan b)
        (70.0, 0.3, 2.4474774 / 1.8242432),  # 1.3416
        (75.0, 0.25, 3.4820508 / 1.9330127),  # 1.8014
        (75.0, 0.5, 3.2320508 / 2.8660254),  # 1.1277, the often quoted "1.13" for 75 deg, 0.5
        (60.0, 0.36, 1.3720508 / 1.6235383),  # 0.8451
    ],
)
def test_nadal_limit_values(beta_deg, mu, expected):
    # tan values typed to 8 significant digits: 1e-7 relative
    assert an.nadal_factor(math.radians(beta_deg), mu) == pytest.approx(expected, rel=1e-7)


def test_nadal_is_flange_angle_less_friction_angle():
    beta = np.radians(np.linspace(40, 80, 9))[:, None]
    mu = np.linspace(0, 0.6, 7)
    np.testing.assert_allclose(
        an.nadal_factor(beta, mu), np.tan(beta - np.arctan(mu)), rtol=ROUNDING
    )
    assert an.nadal_factor(beta, 0.0) == pytest.approx(np.tan(beta), rel=ROUNDING)
    assert an.nadal_criterion(P.beta, 0.3, 120e3, 60e3) == pytest.approx(
        2 * an.nadal_factor(P.beta, 0.3), rel=ROUNDING
    )


def test_modified_nadal_limits():
    # Slip along the rail (delta = chi = 0): no friction in the cross-section, K_N = tan(beta).
    # Slip in the cross-section (chi = pi/2, delta = pi/2 - beta): mu_YZ = mu, Nadal's K_N.
    for beta in BETAS:
        assert an.modified_nadal_criterion(beta, 0.3, 0.0, 0.0, 1.0, 1.0) == pytest.approx(
            math.tan(beta), rel=ROUNDING
        )
        d = math.atan(1 / math.tan(beta))
        assert an.friction_coefficient_yz(0.3, d, math.pi / 2) == pytest.approx(0.3, rel=ROUNDING)
        assert an.modified_nadal_criterion(beta, 0.3, d, math.pi / 2, 2.0, 1.0) == pytest.approx(
            an.nadal_criterion(beta, 0.3, 2.0, 1.0), rel=ROUNDING
        )


def test_eq21_uses_delta_not_delta_star():
    # The printed Eq. 21 has sin(delta*) in its numerator: with the TKS delta used there
    # K_N = (tan b - mu_YZ)/(1 + mu_YZ tan b), the same mu_YZ (Eq. 20) above and below.
    d, c = an.slip_angles_tks(P.psi, P.beta, P.r_W, P.h_F)
    mu_yz = P.mu * math.sqrt(math.sin(d) ** 2 + (math.cos(d) * math.sin(c)) ** 2)
    t = math.tan(P.beta)
    assert an.modified_nadal_criterion(P.beta, P.mu, d, c, 1.0, 1.0) == pytest.approx(
        (t - mu_yz) / (1 + mu_yz * t), rel=ROUNDING
    )


def test_nadal_ratio_trends():
    psi = np.array([0.0, 0.001, 0.005, 0.015, 0.05, 0.1, 0.2, 0.3])[:, None]
    K_sym = 1 + 2 * P.h_F / P.r_W  # |(K_W - 1) r_W - h_F| = h_F: same slip as TKS
    K_W = np.array([1.0, 1.01, 1.021, 1.03, K_sym, 1.05])
    dK = an.nadal_ratio(psi, P.beta, P.mu, P.r_W, P.h_F, K_W)
    # identical slip, identical criterion: K_W = 1 (TKS itself) and the mirror speed ratio
    np.testing.assert_allclose(dK[:, [0, 4]], 1.0, rtol=1e-9)  # K_sym carries rounding in b
    # at psi = 0 neither flange slips vertically
    np.testing.assert_allclose(dK[0], 1.0, rtol=ROUNDING)
    # between them the PKS wheel is the less safe (dK_N < 1), beyond it the safer
    assert np.all(dK[1:, 1:4] < 1) and np.all(dK[1:, 5] > 1)
    # the paper's conclusion: dK_N -> 1 at large angles of attack, monotonically here
    gap = np.abs(dK[3:, [1, 2, 3, 5]] - 1)
    assert np.all(np.diff(gap, axis=0) < 0)
    assert np.all(gap[-1] < 2e-4)  # at psi = 0.3 rad both slips are within 2 deg of vertical


# ------------------------------------------------------------ moments (Eqs. 23-25)


def test_vertical_moment_is_linear_in_tan_psi_and_design_free():
    psi = np.linspace(-0.1, 0.1, 41)
    Mz = an.moment_vertical(P.Q, psi, P.beta, P.r_W, P.h_F)
    slope = P.Q * (P.r_W + P.h_F) * math.tan(P.beta)
    np.testing.assert_allclose(Mz, slope * np.tan(psi), rtol=ROUNDING, atol=1e-9)
    _, mz_tks = an.flange_moments("TKS", P.Q, P.Y_G, P.mu, psi, P.beta, P.r_W, P.h_F)
    _, mz_pks = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, psi, P.beta, P.r_W, P.h_F, P.K_W)
    np.testing.assert_array_equal(mz_tks, mz_pks)


def test_longitudinal_moments_fig6_trends():
    # At psi = 0 all friction is longitudinal: M_X = mu·N·(r_W + h_F) for both designs.
    N = an.flange_normal_force(P.Q, P.Y_G, P.beta)
    psi = np.linspace(0.0, 0.05, 201)
    mx1, _ = an.flange_moments("TKS", P.Q, P.Y_G, P.mu, psi, P.beta, P.r_W, P.h_F)
    mx2, _ = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, psi, P.beta, P.r_W, P.h_F, P.K_W)
    assert mx1[0] == mx2[0] == pytest.approx(P.mu * N * (P.r_W + P.h_F), rel=ROUNDING)
    # both fall with psi; the PKS one (slip nearly vertical near the rolling limit) far faster
    assert np.all(np.diff(mx1) < 0) and np.all(np.diff(mx2) < 0)
    assert np.all(mx2[1:] < mx1[1:])
    assert mx2[4] < 0.05 * mx1[4]  # at psi = 1 mrad: cos(chi*) ~ |b|/x_F ~ 0.02


# ------------------------------------------------------------ threshold angle


def _first_crossing_by_scan(K_W, n=200_001, psi_max=0.03):
    psi = np.linspace(0.0, psi_max, n)
    mx, mz = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, psi, P.beta, P.r_W, P.h_F, K_W)
    i = int(np.argmax(mz > mx))
    return psi[i - 1], psi[i]


@pytest.mark.parametrize("K_W", [1.0, 1.01, 1.02, P.K_W, 1.0211, 1.03])
def test_threshold_against_brute_force_scan(K_W):
    lo, hi = _first_crossing_by_scan(K_W)
    th = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, K_W)
    assert lo < th <= hi  # the root lies in the scan cell where M_z first exceeds M_x
    mx, mz = an.flange_moments("PKS", P.Q, P.Y_G, P.mu, th, P.beta, P.r_W, P.h_F, K_W)
    assert mz == pytest.approx(mx, rel=1e-9)  # brentq rtol 1e-13 on psi; M slopes are O(1)/psi


def test_threshold_square_root_law_near_rolling_limit():
    # For |b| << x_F: Q·x_F = mu·N·sin(beta)·|b|·(r_W + h_F)/x_F, so
    # x_F = sqrt(mu N sin(beta) |b| (r_W + h_F)/Q), tan(psi_th) = x_F/((r_W + h_F) tan(beta)).
    N = an.flange_normal_force(P.Q, P.Y_G, P.beta)
    K_roll = an.rolling_limit(P.r_W, P.h_F)
    for gap in (1e-5, 1e-6, 1e-7):
        b = P.r_W * gap
        x_F = math.sqrt(P.mu * N * math.sin(P.beta) * b * (P.r_W + P.h_F) / P.Q)
        expected = math.atan(x_F / ((P.r_W + P.h_F) * math.tan(P.beta)))
        for K_W in (K_roll - gap, K_roll + gap):
            th = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, K_W)
            # neglected terms are O((b/x_F)²) and O(x_F/(r_W+h_F))² relative: < 3e-3 here
            assert th == pytest.approx(expected, rel=3e-3)


def test_threshold_with_paper_inputs():
    # [1] reports psi > 0.0017 rad. Its equations, with beta = 70 deg (not printed), give
    # 0.00107 rad; the root is |b|-sensitive: b = (K_W - 1) r_W - h_F = -2.5e-5 m at
    # K_W = 1.021 (rounded in [1]) and psi_th ~ sqrt(|b|). Asserted: the square-root law
    # within 1 % (b/x_F = 0.017 at the root), not the paper's number.
    th = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, P.K_W)
    N = an.flange_normal_force(P.Q, P.Y_G, P.beta)
    b = abs((P.K_W - 1) * P.r_W - P.h_F)
    x_F = math.sqrt(P.mu * N * math.sin(P.beta) * b * (P.r_W + P.h_F) / P.Q)
    assert th == pytest.approx(math.atan(x_F / ((P.r_W + P.h_F) * math.tan(P.beta))), rel=1e-2)
    assert 0.001 < th < 0.0017


def test_threshold_is_vectorised_and_zero_at_rolling_limit():
    K_W = np.array([[1.0, 1.021], [1.03, 1.04]])
    th = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, K_W)
    assert th.shape == (2, 2)
    for idx in np.ndindex(2, 2):
        one = an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, K_W[idx])
        assert th[idx] == one
    # no friction: M_X = 0, M_Z > 0 for any psi > 0
    assert an.threshold_attack_angle(P.Q, P.Y_G, 0.0, P.beta, P.r_W, P.h_F, P.K_W) == 0.0


def test_threshold_without_a_root_is_an_error():
    # At psi -> pi/2 - beta (x_F -> r_W + h_F) M_Z -> Q·(r_W + h_F) while the TKS M_X is
    # still mu·N·cos(delta)·cos(chi)·(r_W + h_F) with cos(chi) ~ h_F/(r_W + h_F) = 0.02:
    # a tiny Q under a large guiding force leaves M_Z below M_X everywhere.
    with pytest.raises(ValueError, match="never exceeds"):
        an.threshold_attack_angle(100.0, 500e3, 0.5, P.beta, P.r_W, P.h_F, 1.0, design="TKS")


# ------------------------------------------------------------ argument checks


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: an.flange_normal_force(-1.0, P.Y_G, P.beta), "Q"),
        (lambda: an.flange_normal_force(P.Q, -5.0, P.beta), "Y_G"),
        (lambda: an.flange_normal_force(P.Q, P.Y_G, 0.0), "beta"),
        (lambda: an.flange_normal_force(P.Q, P.Y_G, math.pi / 2), "beta"),
        (lambda: an.flange_normal_force(P.Q, P.Y_G, -0.3), "beta"),
        (lambda: an.slip_angles_tks(math.pi / 2, P.beta, P.r_W, P.h_F), "psi"),
        (lambda: an.slip_angles_tks(-2.0, P.beta, P.r_W, P.h_F), "psi"),
        (lambda: an.slip_angles_tks(0.4, P.beta, P.r_W, P.h_F), "psi"),  # > pi/2 - beta
        (lambda: an.slip_angles_tks(float("nan"), P.beta, P.r_W, P.h_F), "psi"),
        (lambda: an.slip_angles_tks(P.psi, P.beta, 0.0, P.h_F), "r_W"),
        (lambda: an.slip_angles_tks(P.psi, P.beta, P.r_W, -0.01), "h_F"),
        (lambda: an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, 0.0), "K_W"),
        (lambda: an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, -1.0), "K_W"),
        (lambda: an.slip_angles_pks(P.psi, P.beta, P.r_W, P.h_F, float("inf")), "K_W"),
        (lambda: an.slip_angles("XYZ", P.psi, P.beta, P.r_W, P.h_F), "design"),
        (lambda: an.nadal_factor(P.beta, -0.1), "mu"),
        (lambda: an.nadal_criterion(P.beta, 0.3, 1.0, 0.0), "G"),
        (lambda: an.stability_coefficient(P.Q, 0.0, P.mu, P.beta, 0.1, 0.1), "Y_G"),
        (lambda: an.stability_coefficient(P.Q, [1e3, np.nan], P.mu, P.beta, 0.1, 0.1), "Y_G"),
        (lambda: an.moment_longitudinal(-1.0, P.r_W, P.h_F), "F_X"),
        (lambda: an.threshold_attack_angle(-1.0, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, 1.0), "Q"),
        (lambda: an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, 0.0), "K_W"),
    ],
)
def test_bad_arguments_name_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


def test_design_error_lists_the_valid_names():
    with pytest.raises(ValueError, match="TKS, PKS"):
        an.threshold_attack_angle(P.Q, P.Y_G, P.mu, P.beta, P.r_W, P.h_F, 1.0, design="IRW")


def test_docstring_examples():
    # the numbers in the docstrings are run, so they cannot drift from the code
    import doctest

    failures, tried = doctest.testmod(an, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert tried > 15 and failures == 0
