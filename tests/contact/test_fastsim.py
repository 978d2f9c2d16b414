"""FASTSIM against the linear theory, saturation, symmetries, grid convergence, kernels.

Kalker's sign convention: forces of the rail on the wheel, creepage = slip of the wheel
relative to the rail over the rolling speed, so the linear theory reads
Fx = -G ab C11 xi, Fy = -G ab C22 eta - G (ab)^1.5 C23 phi.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bogiesim.contact import fastsim, kalker_coefficients, linear
from bogiesim.contact._fastsim_kernel import (
    NSF,
    SF_FX,
    SF_MZ,
    put_strip,
    strip_forces,
    strips_forces,
)

G, NU = 82e9, 0.28
A, B, N, MU = 6e-3, 4e-3, 1e4, 0.3
MUN = MU * N
BOUNDS = ("parabolic", "elliptic")
FLEX = ("three", "blended")


@pytest.mark.parametrize("flexibility", FLEX)
@pytest.mark.parametrize("bound", BOUNDS)
@pytest.mark.parametrize("ab", [(6e-3, 4e-3), (3e-3, 6e-3)], ids=["a>b", "a<b"])
@pytest.mark.parametrize("n", [5, 20, 80])
def test_pure_creepage_is_linear_theory_up_to_strip_quadrature(flexibility, bound, ab, n):
    # With L1 = 8a/(3 C11 G) each strip integrates (a_y - x) exactly (element-centre
    # tractions, half step at the leading edge), so the only error is the midpoint rule
    # over the ny strips of the quadratic 1 - y^2/b^2: relative error exactly +1/(2 ny^2).
    # Creepage 1e-9 keeps saturation, and the blending weight (~1e-6 of the way to one
    # flexibility), below 1e-8 relative; tolerance 1e-8.
    a, b = ab
    s = 1e-9
    kw = {"nx": n, "ny": n, "bound": bound, "flexibility": flexibility}
    fx = fastsim(s, 0.0, 0.0, a, b, N, MU, **kw)[0]
    fy = fastsim(0.0, s, 0.0, a, b, N, MU, **kw)[1]
    c11, c22, _, _ = kalker_coefficients(a, b, NU)
    assert fx / (-G * a * b * c11 * s) - 1 == pytest.approx(0.5 / n**2, abs=1e-8)
    assert fy / (-G * a * b * c22 * s) - 1 == pytest.approx(0.5 / n**2, abs=1e-8)


def test_small_creepage_matches_linear_function_and_superposes():
    # Linear range: the forces superpose, and the grid-converged FASTSIM (160 x 160,
    # quadrature error 1/(2*160^2) = 2e-5, spin error 2.1e-5 measured) gives the linear
    # theory's Fx and Fy, including the spin coupling, within 5e-5.
    xi, eta, phi = 2e-9, -3e-9, 4e-7
    fx, fy, _ = fastsim(xi, eta, phi, A, B, N, MU, nx=160, ny=160)
    lx, ly, _ = linear(xi, eta, phi, A, B)
    assert fx == pytest.approx(lx, rel=5e-5)
    assert fy == pytest.approx(ly, rel=5e-5)


def test_spin_coupling_converges_second_order_to_linear_theory():
    # The spin term has no exact strip sum; its error must fall as 1/n^2 (ratio ~4 per
    # halving of the element size: 3.5 < ratio < 4.5 with the measured 4.1-4.3).
    phi = 1e-6
    ref = linear(0.0, 0.0, phi, A, B)[1]
    err = [abs(fastsim(0.0, 0.0, phi, A, B, N, MU, nx=n, ny=n)[1] / ref - 1) for n in (10, 20, 40)]
    assert 3.5 < err[0] / err[1] < 4.5
    assert 3.5 < err[1] / err[2] < 4.5
    assert err[2] < 5e-4


@pytest.mark.parametrize("bound", BOUNDS)
@pytest.mark.parametrize("flexibility", FLEX)
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (-0.6, 0.8), (0.3, -0.95)])
def test_saturation_from_below_monotonic(bound, flexibility, direction):
    # |F| grows monotonically toward mu N and never exceeds it: the pressure is scaled so
    # that its grid quadrature is exactly N, so full slip gives mu N to rounding (1e-12).
    s = np.geomspace(1e-6, 1.0, 80)
    fx, fy, _ = fastsim(
        direction[0] * s, direction[1] * s, 0.0, A, B, N, MU, bound=bound, flexibility=flexibility
    )
    F = np.hypot(fx, fy)
    assert np.all(F <= MUN * (1 + 1e-12))
    assert np.all(np.diff(F) >= -1e-9 * MUN)  # monotonic up to rounding
    assert F[-1] == pytest.approx(MUN, rel=1e-12)
    # the force opposes the creepage at every level (it does work against the slip)
    assert np.all(fx * direction[0] + fy * direction[1] < 0)


@pytest.mark.parametrize("bound", BOUNDS)
def test_blended_flexibility_force_follows_creepage_direction_in_full_slip(bound):
    # In full slip the traction opposes the slip, which is the creepage when it is large.
    # With one flexibility (the blended mode at large creepage) FASTSIM gives exactly that
    # direction; Kalker's three flexibilities tilt it toward (xi/L1, eta/L2) (2.2 deg here).
    d = np.array([-0.6, 0.8])
    fx, fy, _ = fastsim(*(0.5 * d), 0.0, A, B, N, MU, bound=bound, flexibility="blended")
    assert np.degrees(np.arctan2(fy, fx) - np.arctan2(-d[1], -d[0])) == pytest.approx(0, abs=1e-9)
    fx3, fy3, _ = fastsim(*(0.5 * d), 0.0, A, B, N, MU, bound=bound, flexibility="three")
    assert abs(np.degrees(np.arctan2(fy3, fx3) - np.arctan2(-d[1], -d[0]))) > 1.0


@pytest.mark.parametrize("bound", BOUNDS)
def test_sign_reversal_of_all_creepages_reverses_all_forces(bound):
    # The problem is odd in (xi, eta, phi) -> (-xi, -eta, -phi): exact on the grid.
    c = (3e-4, -5e-4, 0.4)
    f = np.array(fastsim(*c, A, B, N, MU, bound=bound))
    g = np.array(fastsim(*(-x for x in c), A, B, N, MU, bound=bound))
    # odd symmetry is exact on the grid: round-off of the sums
    np.testing.assert_allclose(g, -f, rtol=1e-12, atol=1e-12 * MUN)


@pytest.mark.parametrize("bound", BOUNDS)
def test_lateral_mirror_symmetry(bound):
    # Mirror y -> -y maps (xi, eta, phi) to (xi, -eta, -phi) and (Fx, Fy, Mz) to
    # (Fx, -Fy, -Mz); the strips are symmetric about y = 0, so this holds to rounding.
    c = (3e-4, -5e-4, 0.4)
    fx, fy, mz = fastsim(*c, A, B, N, MU, bound=bound)
    gx, gy, gz = fastsim(c[0], -c[1], -c[2], A, B, N, MU, bound=bound)
    assert gx == pytest.approx(fx, rel=1e-12)
    assert gy == pytest.approx(-fy, rel=1e-12)
    assert gz == pytest.approx(-mz, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("xi", [1e-5, 3e-4, 0.05])
def test_single_creepage_gives_only_its_own_force(xi):
    # Pure longitudinal creepage: no lateral force and no spin moment (y-symmetry).
    fx, fy, mz = fastsim(xi, 0.0, 0.0, A, B, N, MU)
    assert fx < 0
    assert abs(fy) < 1e-12 * MUN
    assert abs(mz) < 1e-12 * MUN * A


@pytest.mark.parametrize("phi", [1e-3, 0.5, 5.0])
def test_pure_spin_signs(phi):
    # Pure spin phi > 0 (Kalker's convention): lateral force Fy < 0, as the linear term
    # -G (ab)^1.5 C23 phi, spin moment Mz < 0, as -G (ab)^2 C33 phi, and no Fx.
    fx, fy, mz = fastsim(0.0, 0.0, phi, A, B, N, MU)
    assert fy < 0
    assert mz < 0
    assert abs(fx) < 1e-12 * MUN
    assert abs(fy) < MUN


def test_nu_zero_longitudinal_and_lateral_problems_coincide():
    # For nu = 0, C11 = C22, so L1 = L2, and the traction bound is isotropic: pure xi and
    # pure eta give the same force magnitude at every creepage (a/b fixed).
    for s in (1e-6, 2e-4, 1e-3, 0.1):
        fx = fastsim(s, 0.0, 0.0, A, B, N, MU, nu=0.0, flexibility="three")[0]
        fy = fastsim(0.0, s, 0.0, A, B, N, MU, nu=0.0, flexibility="three")[1]
        # nu = 0 makes the x and y problems identical: round-off
        assert fy == pytest.approx(fx, rel=1e-12)


def test_swapping_a_and_b_follows_kalkers_two_tables():
    # a/b <-> b/a is not a symmetry of rolling contact (the rolling direction is fixed):
    # the small-creepage force follows Kalker's coefficient of each orientation, and the
    # long patch (a > b, rolling along the major axis) is stiffer in both directions.
    s, n = 1e-9, 80
    for a, b in ((6e-3, 3e-3), (3e-3, 6e-3)):
        c11, c22, *_ = kalker_coefficients(a, b, NU)
        fx = fastsim(s, 0.0, 0.0, a, b, N, MU, nx=n, ny=n)[0]
        # FASTSIM's linear limit on an n x n grid is exact to the O(1/n²) term kept here: 1e-8
        assert fx == pytest.approx(-G * a * b * c11 * s * (1 + 0.5 / n**2), rel=1e-8)
    long_ = fastsim(s, s, 0.0, 6e-3, 3e-3, N, MU)
    wide = fastsim(s, s, 0.0, 3e-3, 6e-3, N, MU)
    assert abs(long_[0]) > abs(wide[0]) and abs(long_[1]) > abs(wide[1])
    # in full slip the orientation no longer matters: |F| = mu N for both
    for a, b in ((6e-3, 3e-3), (3e-3, 6e-3)):
        assert math.hypot(*fastsim(0.3, 0.2, 0.0, a, b, N, MU)[:2]) == pytest.approx(MUN, rel=1e-12)


@pytest.mark.parametrize("bound", BOUNDS)
def test_grid_convergence_in_partial_slip(bound):
    # Mid-saturation with spin. The slip boundary cuts through elements, so convergence
    # is first order (change ratio -> 0.5 per halving; measured 0.52-0.68 on 10..160):
    # every change must be below 0.75 of the previous one, and the 80 -> 160 change
    # (measured 5.3-5.9 N) below 0.3 % of mu N.
    c = (-4e-4, 6e-4, 0.3)
    grids = (10, 20, 40, 80, 160)
    f = [np.array(fastsim(*c, A, B, N, MU, nx=n, ny=n, bound=bound)) for n in grids]
    d = [np.abs(f[k + 1][:2] - f[k][:2]).max() for k in range(4)]
    assert all(d[k + 1] < 0.75 * d[k] for k in range(3))
    assert d[3] < 3e-3 * MUN


def test_field_output_matches_totals_and_the_bound():
    fx, fy, mz, fld = fastsim(-1e-4, 1e-4, 0.05, A, B, N, MU, nx=30, ny=24, return_field=True)
    assert fld.px.shape == (24, 30)
    tot = fastsim(-1e-4, 1e-4, 0.05, A, B, N, MU, nx=30, ny=24)
    # same algorithm; the force kernel sweeps mirrored strips together (summation order)
    np.testing.assert_allclose((fx, fy, mz), tot, rtol=1e-12, atol=1e-12 * MUN)
    # partial slip: adhesion at the leading edge (x > 0) of the central strip, slip at its end
    mid = 12
    assert not fld.slip[mid, 0] and fld.slip[mid, -1]
    # no traction above mu * p (parabolic, scaled to N on the grid; 1 % covers the scaling)
    p = 2 * N / (math.pi * A * B) * (1 - (fld.x / A) ** 2 - (fld.y / B) ** 2)
    assert np.all(np.hypot(fld.px, fld.py) <= MU * p * 1.01)
    # adhesion area shrinks as the creepage grows
    big = fastsim(-3e-4, 3e-4, 0.05, A, B, N, MU, nx=30, ny=24, return_field=True)[3]
    assert big.slip.sum() > fld.slip.sum()


@pytest.mark.parametrize("ny", [1, 2, 7, 8])
@pytest.mark.parametrize("bound", BOUNDS)
def test_mirrored_strip_sweep_equals_one_strip_at_a_time(ny, bound):
    # fastsim_forces sweeps the strips at y and -y together (the middle strip of an odd
    # grid twice, counted once); fastsim_field sweeps one strip at a time. Same algorithm:
    # equal up to summation order.
    c = (-2e-4, 3e-4, 0.4)
    tot = fastsim(*c, A, B, N, MU, nx=9, ny=ny, bound=bound)
    fld = fastsim(*c, A, B, N, MU, nx=9, ny=ny, bound=bound, return_field=True)
    # the same sum in another order: round-off
    np.testing.assert_allclose(fld[:3], tot, rtol=1e-12, atol=1e-12 * MUN)


@pytest.mark.parametrize("nx", [1, 4, 10])
def test_strips_swept_in_pairs_equal_one_strip_at_a_time(nx):
    # strips_forces sweeps neighbouring strips of one bound two at a time
    # (strip_forces_pair) for speed; each recursion keeps strip_forces' operations in their
    # order (no fastmath), so the forces must be bit for bit those of strip_forces alone.
    # Strips from adhesion to full slip (creepages 1e-6 to 1e-1, spin to 20 1/m; at nx = 10
    # one strip in adhesion, 7 in partial and 14 in full slip, seen with strip_field), both
    # bounds in runs and alternating (unpaired neighbours), one unloaded strip, odd count.
    rng = np.random.default_rng(12)
    m = 23
    bounds = [0] * 9 + [1] * 6 + [0, 1, 0, 1, 1, 0, 1, 0]
    sf = np.zeros((m, NSF + 2))  # columns past NSF are the caller's: left alone
    sf[:, NSF:] = 7.0
    strips = []
    for k in range(m):
        xi, eta = 10.0 ** rng.uniform(-6, -1, 2) * rng.choice([-1, 1], 2)
        phi = rng.uniform(-20, 20)
        L = 0.0 if k == 5 else rng.uniform(1e-3, 8e-3)
        q = rng.uniform(1e8, 1.5e9)
        fl = 10.0 ** rng.uniform(-14.5, -12.5, 3)  # Kalker's L_i of mm patches [m/Pa]
        args = (xi, eta, phi, L, q, rng.uniform(3e-4, 1.5e-3), 0.3, *fl)
        strips.append(args)
        put_strip(sf, k, *args, bounds[k])
    strips_forces(sf, m, nx)
    for k, args in enumerate(strips):
        assert tuple(sf[k, SF_FX : SF_MZ + 1]) == strip_forces(*args, nx, bounds[k])
    assert np.all(sf[:, NSF:] == 7.0)


def test_arrays_broadcast_like_scalars():
    xi = np.array([[1e-4, -2e-4], [3e-4, 0.0]])
    fx, fy, mz = fastsim(xi, 1e-4, 0.1, A, B, N, MU)
    assert fx.shape == (2, 2)
    # one element of the array path against the scalar path: round-off
    assert fx[1, 0] == pytest.approx(fastsim(3e-4, 1e-4, 0.1, A, B, N, MU)[0], rel=1e-14)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"a": 0.0},
        {"b": -1e-3},
        {"normal_force": 0.0},
        {"mu": -0.1},
        {"mu": 0.0},
        {"xi": float("nan")},
        {"phi": float("inf")},
        {"nx": 0},
        {"ny": 2.5},
        {"bound": "square"},
        {"flexibility": "two"},
        {"G": -1.0},
    ],
)
def test_bad_input_raises_value_error(kwargs):
    args = {"xi": 1e-4, "eta": 0.0, "phi": 0.0, "a": A, "b": B, "normal_force": N, "mu": MU}
    args.update(kwargs)
    pos = [args.pop(k) for k in ("xi", "eta", "phi", "a", "b", "normal_force", "mu")]
    with pytest.raises(ValueError):
        fastsim(*pos, **args)
