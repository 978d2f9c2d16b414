"""Creep-model registry, Kalker's linear theory, Polach's method, and the numba dispatcher."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from bogiesim.contact import (
    MODELS,
    creep_forces,
    fastsim,
    kalker_coefficients,
    linear,
    model_id,
    model_parameters,
    polach,
)
from bogiesim.contact import _creep_kernel as ck

G, NU = 82e9, 0.28
A, B, N, MU = 6e-3, 4e-3, 1e4, 0.3
MUN = MU * N
C11, C22, C23, C33 = kalker_coefficients(A, B, NU)
C = math.sqrt(A * B)


def test_registry_names_and_unknown_name_lists_valid_ones():
    assert set(MODELS) == {"fastsim", "linear", "polach"}
    assert len(set(MODELS.values())) == 3
    with pytest.raises(ValueError, match="fastsim, linear, polach"):
        model_id("kalker_exact")
    with pytest.raises(ValueError, match="valid models"):
        creep_forces("contact", 1e-4, 0, 0, A, B, N, MU)


def test_model_parameters_defaults_overrides_and_errors():
    np.testing.assert_array_equal(model_parameters("linear"), [1.0])
    p = model_parameters("fastsim", {"bound": "elliptic", "flexibility": "three"})
    np.testing.assert_array_equal(p, [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(
        model_parameters("polach", {"kA": 0.3, "B": 0.2}), [0.3, 1.0, 1.0, 0.2, 0.0]
    )
    with pytest.raises(ValueError, match="unknown parameter"):
        model_parameters("polach", {"kB": 1.0})
    with pytest.raises(ValueError, match="kS"):
        model_parameters("polach", {"kS": 0.0})
    with pytest.raises(ValueError, match="creep_reduction"):
        model_parameters("linear", {"creep_reduction": 1.5})
    with pytest.raises(ValueError, match="bound"):
        model_parameters("fastsim", {"bound": "flat"})


def test_linear_theory_formulas_and_signs():
    # Kalker's linear theory (reference/kalker_coefficients.md): Fx = -G c^2 C11 xi,
    # Fy = -G c^2 (C22 eta + c C23 phi), Mz = -G c^3 (-C23 eta + c C33 phi).
    xi, eta, phi = 2e-3, -1e-3, 0.7
    fx, fy, mz = linear(xi, eta, phi, A, B)
    assert fx == pytest.approx(-G * C**2 * C11 * xi, rel=1e-14)
    # the same closed form in another order: round-off
    assert fy == pytest.approx(-G * C**2 * (C22 * eta + C * C23 * phi), rel=1e-14)
    assert mz == pytest.approx(-G * C**3 * (-C23 * eta + C * C33 * phi), rel=1e-14)
    # pure lateral creepage gives a positive spin moment through the C23 coupling
    assert linear(0.0, 1e-3, 0.0, A, B)[2] > 0
    # no saturation: the force stays proportional to the creepage at any size
    big = linear(1.0, 0.0, 0.0, A, B)[0]
    assert big == pytest.approx(1e3 * linear(1e-3, 0.0, 0.0, A, B)[0], rel=1e-14)
    assert abs(big) > 100 * MUN


@pytest.mark.parametrize("model", sorted(MODELS))
def test_every_model_opposes_small_creepage_with_kalker_slope(model):
    # All models reduce to the linear theory at vanishing creepage (FASTSIM up to its
    # strip quadrature 1/(2 ny^2) = 1.25e-3 at 20 strips, so 2e-3; Polach's
    # kA eps/(1 + kA^2 eps^2) + arctan(kS eps) is 2 eps (1 - O(eps^2)), so 2e-3 covers all).
    s = 1e-9
    fx = creep_forces(model, s, 0.0, 0.0, A, B, N, MU)[0]
    fy = creep_forces(model, 0.0, s, 0.0, A, B, N, MU)[1]
    assert fx == pytest.approx(-G * A * B * C11 * s, rel=2e-3)
    assert fy == pytest.approx(-G * A * B * C22 * s, rel=2e-3)


def test_polach_small_creepage_limits():
    # Polach (2000): for pure spin F_yS -> -G (ab)^1.5 C23 phi (Kalker's linear theory).
    # For combined xi, eta the method uses one coefficient C_jj = sqrt((C11 xi/s)^2 +
    # (C22 eta/s)^2), so F -> G a b C_jj s along -(xi, eta)/s: not the linear theory's
    # separate slopes, but Polach's stated approximation. eps ~ 1e-6: O(eps^2) terms < 1e-9.
    phi = 1e-6
    fx, fy, mz = polach(0.0, 0.0, phi, A, B, N, MU)
    assert fy == pytest.approx(-G * (A * B) ** 1.5 * C23 * phi, rel=1e-9)
    assert fx == 0.0 and mz == 0.0  # Polach's method gives no spin moment
    xi, eta = 3e-9, -2e-9
    s = math.hypot(xi, eta)
    cjj = math.hypot(C11 * xi / s, C22 * eta / s)
    fx, fy, _ = polach(xi, eta, 0.0, A, B, N, MU)
    # at 1e-9 creepage the saturation terms are O(1e-9): 1e-9
    assert fx == pytest.approx(-G * A * B * cjj * xi, rel=1e-9)
    assert fy == pytest.approx(-G * A * B * cjj * eta, rel=1e-9)


def test_polach_saturates_from_below_monotonic_in_the_creepage_direction():
    # F = (2 N mu / pi) [eps/(1+eps^2) + arctan eps] rises monotonically to mu N; the force
    # components follow -(xi, eta)/s exactly (Polach 2000).
    s = np.geomspace(1e-6, 10.0, 80)
    d = np.array([0.6, -0.8])
    fx, fy, _ = polach(d[0] * s, d[1] * s, 0.0, A, B, N, MU)
    F = np.hypot(fx, fy)
    assert np.all(F < MUN) and np.all(np.diff(F) > 0)
    assert F[-1] == pytest.approx(MUN, rel=1e-4)  # 2/(pi eps) left at eps ~ 3e4
    np.testing.assert_allclose(fx / F, -d[0], rtol=1e-12)
    np.testing.assert_allclose(fy / F, -d[1], rtol=1e-12)


def test_polach_2005_reduction_factors_and_falling_friction():
    # Polach (2005): the initial slope is (kA + kS)/2 of Kalker's; with falling friction
    # mu = mu0 [(1 - A) exp(-B w) + A] the large-slip force tends to A mu0 N.
    s = 1e-9
    red = polach(s, 0.0, 0.0, A, B, N, MU, kA=0.6, kS=0.2)[0]
    assert red == pytest.approx(0.4 * (-G * A * B * C11 * s), rel=1e-6)
    big = polach(5.0, 0.0, 0.0, A, B, N, MU, kA=0.6, kS=0.2, A=0.4, B=0.6, speed=30.0)[0]
    # w = 150 m/s: exp(-B w) ~ 1e-39, so mu = 0.4 mu0; arctan leaves 2/(pi kS eps) ~ 1e-5
    assert -big == pytest.approx(0.4 * MUN, rel=1e-4)
    # without speed (w = 0) there is no falling friction
    assert -polach(5.0, 0.0, 0.0, A, B, N, MU, A=0.4, B=0.6)[0] == pytest.approx(MUN, rel=1e-4)


def test_creep_reduction_scales_the_linear_slope():
    s = 1e-9
    for model in ("linear", "fastsim"):
        full = creep_forces(model, s, 0.0, 0.0, A, B, N, MU)[0]
        half = creep_forces(model, s, 0.0, 0.0, A, B, N, MU, params={"creep_reduction": 0.5})[0]
        # a factor on the linear range: exact to 1e-9 (the saturation terms)
        assert half == pytest.approx(0.5 * full, rel=1e-9)


def test_dispatcher_agrees_with_the_python_api():
    c = (-4e-4, 6e-4, 0.3)
    # the same kernel through two Python faces: round-off
    np.testing.assert_allclose(
        creep_forces("fastsim", *c, A, B, N, MU, params={"bound": "elliptic"}),
        fastsim(*c, A, B, N, MU, bound="elliptic"),
        rtol=1e-14,
    )
    np.testing.assert_allclose(
        creep_forces("polach", *c, A, B, N, MU, params={"kA": 0.5}),
        polach(*c, A, B, N, MU, kA=0.5),
        rtol=1e-14,
    )


def test_dispatcher_is_callable_from_other_numba_code():
    # The dynamics right-hand side calls creep_forces from its own jitted code.
    @numba.njit
    def two_patches(p):
        f1 = ck.creep_forces(0, -4e-4, 6e-4, 0.3, A, B, N, MU, G, NU, C11, C22, C23, C33, 20, 20, p)
        f2 = ck.creep_forces(
            0, 4e-4, -6e-4, -0.3, A, B, N, MU, G, NU, C11, C22, C23, C33, 20, 20, p
        )
        return f1[0] + f2[0], f1[1] + f2[1], f1[2] + f2[2]

    total = two_patches(model_parameters("fastsim"))
    # the two patches are each other's sign reversal: their forces cancel
    np.testing.assert_allclose(total, 0.0, atol=1e-9 * MUN)


def test_bad_input_in_the_common_layer():
    for kwargs in ({"nx": 0}, {"nu": 0.6}):
        with pytest.raises(ValueError):
            creep_forces("polach", 1e-4, 0, 0, A, B, N, MU, **kwargs)
    with pytest.raises(ValueError, match="normal_force"):
        polach(1e-4, 0, 0, A, B, -1.0, MU)
    with pytest.raises(ValueError, match="eta"):
        linear(0.0, float("nan"), 0.0, A, B)
