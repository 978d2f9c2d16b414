"""Details of the creep laws that the limit and validation tests do not reach.

- Polach's spin term at finite spin, written out from Polach (2000), *A fast wheel-rail
  forces calculation computer code*, Vehicle System Dynamics 33 (suppl.), 728-739 (the
  formula of bogiesim.contact._creep_kernel.polach_forces' docstring); its small-spin limit
  does not depend on the ellipse factor 1 + 6.3 (1 - e^(-a/b)), its finite-spin value does;
- no creepage, no force;
- FASTSIM's blended flexibilities, written out from CONTACT's ``simpflex`` rule
  (Vollebregt, CONTACT user guide, FASTSIM options; bogiesim.contact._fastsim_kernel).
"""

from __future__ import annotations

import math

import pytest

from bogiesim.contact import kalker_coefficients, polach
from bogiesim.contact._fastsim_kernel import BLENDED, flexibilities, kalker_flexibilities

G, NU, N, MU = 82e9, 0.28, 5e4, 0.3
A, B = 6e-3, 4e-3  # [m] semi-axes
C11, C22, C23, _ = kalker_coefficients(A, B, NU)


def polach_pure_spin_by_hand(phi):
    """F_y of pure spin by Polach (2000): s_yC = φ a, ε_M = (8/3) G b √(ab) C23 |s_yC| /
    (N μ k_s), k_s = 1 + 6.3 (1 - e^(-a/b)), δ = (ε_M² - 1)/(ε_M² + 1),
    K_M = |ε_M| (δ³/3 - δ²/2 + 1/6) - √((1 - δ²)³)/3, F_y = (9/16) a N μ K_M k_s φ / s_C
    with s_C = |φ a|."""
    syc = phi * A
    ks = 1.0 + 6.3 * (1.0 - math.exp(-A / B))
    eps_m = 8.0 / 3.0 * G * B * math.sqrt(A * B) * C23 * abs(syc) / (N * MU * ks)
    d = (eps_m**2 - 1.0) / (eps_m**2 + 1.0)
    km = abs(eps_m) * (d**3 / 3 - d**2 / 2 + 1 / 6) - math.sqrt((1 - d**2) ** 3) / 3
    return 9.0 / 16.0 * A * N * MU * km * ks * phi / abs(syc)


@pytest.mark.parametrize("phi", [0.05, 0.5, 2.0])  # [1/m]: linear, transition, saturating
def test_polach_spin_term(phi):
    """Pure spin: the creep part's force points along (ξ, η) = 0, so F_y is the spin term."""
    fx, fy, mz = polach(0.0, 0.0, phi, A, B, N, MU, G=G, nu=NU)
    # the same closed form evaluated in another order: round-off
    assert fy == pytest.approx(polach_pure_spin_by_hand(phi), rel=1e-12)
    assert fx == 0.0 and mz == 0.0


def test_polach_small_spin_is_kalkers_linear_theory():
    """At vanishing spin F_y = -G c³ C23 φ (Kalker's linear theory; the factor k_s cancels)."""
    phi = 1e-6
    c = math.sqrt(A * B)
    fy = polach(0.0, 0.0, phi, A, B, N, MU, G=G, nu=NU)[1]
    # the next term is O(ε_M²) ~ 1e-8 here: 1e-6
    assert fy == pytest.approx(-G * c**3 * C23 * phi, rel=1e-6)


def test_no_creepage_no_force():
    assert polach(0.0, 0.0, 0.0, A, B, N, MU, G=G, nu=NU) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("creep", [(2e-4, -1e-4, 0.3), (3e-3, 2e-3, -1.5), (0.0, 0.0, 2.0)])
def test_fastsim_blended_flexibilities(creep):
    """Each L_i moves toward the common L = Σ w² / Σ (w²/L_k), w = (ξ, η, 3πaφ/32), with the
    weight min(1, ρ/3), ρ = |(ξ, η, cφ)| / |(μN/(G c² C11), μN/(G c² C22), μN/(G c² C23))|."""
    xi, eta, phi = creep
    L = kalker_flexibilities(A, B, G, C11, C22, C23)
    w = (xi, eta, 3 * math.pi * A * phi / 32)
    common = sum(x * x for x in w) / sum(x * x / lk for x, lk in zip(w, L, strict=True))
    c = math.sqrt(A * B)
    sat = [MU * N / (G * c * c * cij) for cij in (C11, C22, C23)]
    rho = math.hypot(xi, eta, c * phi) / math.hypot(*sat)
    f = min(1.0, rho / 3)
    want = [(1 - f) * lk + f * common for lk in L]
    got = flexibilities(xi, eta, phi, A, B, N, MU, G, C11, C22, C23, BLENDED)
    # the same rule, another order: round-off. abs=0: the flexibilities are ~4e-14 m/Pa, far
    # below approx's default absolute tolerance of 1e-12, which would accept any value
    assert got == pytest.approx(want, rel=1e-12, abs=0.0)
    assert 0.0 < f  # the blend is active
