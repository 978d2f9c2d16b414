"""Hertz normal contact: textbook limits, exact elliptic-integral values, the fast table."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from bogiesim.contact import HertzError, hertz, hertz_from_penetration, hertz_stiffness
from bogiesim.contact import _hertz_kernel as hk
from bogiesim.contact.hertz import (
    MAX_CURVATURE_RATIO,
    effective_modulus,
    exact_coefficients,
    hertz_table,
)

E, NU = 210e9, 0.28
ESTAR = effective_modulus(E, NU)

# Reference values of the exact Hertz relations (Johnson, Contact Mechanics, 1985, ch. 4,
# evaluated with complete elliptic integrals): theta [deg], B/A, b/a, m, n, r as printed.
REFERENCE = [
    ("10", "130.646", "0.04704", "6.6115", "0.3110", "0.4280"),
    ("20", "32.163", "0.10801", "3.8160", "0.4121", "0.6038"),
    ("30", "13.928", "0.18057", "2.7306", "0.4931", "0.7263"),
    ("40", "7.5486", "0.26562", "2.1357", "0.5673", "0.8177"),
    ("50", "4.5989", "0.36524", "1.7541", "0.6407", "0.8867"),
    ("60", "3.0000", "0.48263", "1.4858", "0.7171", "0.9376"),
    ("70", "2.0396", "0.62246", "1.2851", "0.7999", "0.9726"),
    ("80", "1.4203", "0.79155", "1.1278", "0.8927", "0.9932"),
]


def _half_ulp(printed: str) -> float:
    """Half a unit in the last printed digit: the rounding error of a printed value."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0**-decimals


def test_sphere_on_plane_is_textbook():
    # Sphere of radius R on a plane: A = B = 1/(2R); Johnson (1985) Eqs. 4.22-4.23:
    # a = (3NR/4E*)^(1/3), delta = a^2/R, p0 = 3N/(2 pi a^2).
    R, N = 0.46, 10e3
    a, b, delta, p0 = hertz(N, 0.5 / R, 0.5 / R, E=E, nu=NU)
    a_ref = (3.0 * N * R / (4.0 * ESTAR)) ** (1.0 / 3.0)
    # the table row at ratio 1 is exact (ln m = ln n = ln r = 0): only rounding remains
    assert a == pytest.approx(a_ref, rel=1e-12)
    assert b == pytest.approx(a_ref, rel=1e-12)
    assert delta == pytest.approx(a_ref**2 / R, rel=1e-12)
    assert p0 == pytest.approx(3.0 * N / (2.0 * math.pi * a_ref**2), rel=1e-12)


@pytest.mark.parametrize("row", REFERENCE, ids=[r[0] for r in REFERENCE])
def test_exact_coefficients_match_reference_table(row):
    theta = math.radians(float(row[0]))
    ratio = (1.0 + math.cos(theta)) / (1.0 - math.cos(theta))  # cos(theta) = (B-A)/(A+B)
    g, m, n, r = exact_coefficients(ratio)
    # agreement to the printed precision (half a unit in the last digit), plus the
    # rounding of the printed B/A that the reference's own solve started from
    assert ratio == pytest.approx(float(row[1]), abs=_half_ulp(row[1]))
    for value, printed in zip((g, m, n, r), row[2:], strict=True):
        assert value == pytest.approx(float(printed), abs=_half_ulp(printed) * 1.01)


def test_exact_solution_satisfies_the_independent_load_and_approach_forms():
    # hertz_reference.md gives two more exact relations that the m, n, r route does not
    # use: N = 2 pi E* (A+B) a b^2 / (3 E(e)) and delta = K(e) (A+B) b^2 / E(e) (b the
    # minor semi-axis). Checked against the exact coefficients (table error < 1e-6).
    A, B, N = 0.5 / 0.46, 0.5 / 0.08, 12e3
    a, b, delta, _ = hertz(N, A, B, E=E, nu=NU)
    e2 = 1.0 - (b / a) ** 2
    K, Ee = ellipk(e2), ellipe(e2)
    # the kernel's m, n, r come from a table with a relative error < 1e-6 (hertz docstring): 3e-6
    assert 2.0 * math.pi * ESTAR * (A + B) * a * b**2 / (3.0 * Ee) == pytest.approx(N, rel=3e-6)
    assert K * (A + B) * b**2 / Ee == pytest.approx(delta, rel=3e-6)


def test_table_matches_exact_solution_across_curvature_ratios():
    # Linear interpolation of ln m, ln n, ln r in u = ln(ratio) on 2049 points: the error
    # bound h^2/8 max|f''| is ~3e-6 |f''|; measured 2.8e-7 over this sample, so 1e-6.
    table = hertz_table()
    rng = np.random.default_rng(3)
    for u in rng.uniform(0.0, math.log(MAX_CURVATURE_RATIO), 300):
        ratio = math.exp(u)
        _, m, n, r = exact_coefficients(ratio)
        mt, nt, rt = hk.hertz_coefficients(1.0, ratio, table)
        assert mt == pytest.approx(m, rel=1e-6)
        assert nt == pytest.approx(n, rel=1e-6)
        assert rt == pytest.approx(r, rel=1e-6)


def test_axis_orientation_follows_the_smaller_curvature():
    # The major axis lies along the smaller curvature; swapping A and B swaps a and b and
    # leaves approach and peak pressure unchanged (same ellipse turned by 90 degrees).
    A, B, N = 1.09, 6.0, 10e3
    a1, b1, d1, p1 = hertz(N, A, B)
    a2, b2, d2, p2 = hertz(N, B, A)
    assert a1 > b1
    assert a2 < b2
    # swapping A and B swaps the table look-up only: round-off
    assert (a2, b2) == pytest.approx((b1, a1), rel=1e-14)
    assert d2 == pytest.approx(d1, rel=1e-14)
    assert p2 == pytest.approx(p1, rel=1e-14)


def test_penetration_form_inverts_force_form_with_power_three_halves():
    A, B, N = 1.09, 2.5, 8e3
    _, _, delta, _ = hertz(N, A, B)
    N2, a2, b2, _ = hertz_from_penetration(delta, A, B)
    # N = C δ^1.5 inverted: round-off of the power
    assert N2 == pytest.approx(N, rel=1e-12)
    # N = C delta^1.5: doubling the approach multiplies the force by 2^1.5
    N3, *_ = hertz_from_penetration(2.0 * delta, A, B)
    assert N3 / N2 == pytest.approx(2.0**1.5, rel=1e-12)
    assert hertz_stiffness(A, B) * delta**1.5 == pytest.approx(N, rel=1e-9)


def test_no_contact_without_penetration():
    assert hertz_from_penetration(0.0, 1.0, 2.0) == (0.0, 0.0, 0.0, 0.0)
    assert hertz_from_penetration(-1e-6, 1.0, 2.0) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "args",
    [
        (10e3, 0.0, 1.0),  # flat in x: line contact
        (10e3, 1.0, -0.5),  # concave (conformal) lateral curvature sum
        (10e3, 1.0, 1.0e-5),  # ratio 1e5: near line contact outside the table
        (0.0, 1.0, 1.0),
        (-5.0, 1.0, 1.0),
        (float("nan"), 1.0, 1.0),
        (10e3, float("nan"), 1.0),
    ],
)
def test_bad_input_raises_typed_error(args):
    with pytest.raises(HertzError):
        hertz(*args)


def test_hertz_error_is_a_value_error_and_names_the_argument():
    with pytest.raises(ValueError, match="curvature constant B"):
        hertz(1e3, 1.0, -2.0)
    with pytest.raises(ValueError, match="nu"):
        hertz(1e3, 1.0, 2.0, nu=0.7)


@pytest.mark.parametrize("A, B", [(1.0, -0.5), (-2.0, 3.0), (0.0, 1.0), (1.0, 1e-9)])
def test_kernel_fallback_for_non_convex_gap_is_finite(A, B):
    # The dynamics calls the kernel directly: a concave or flat direction must give the
    # documented fallback (the table's most elongated ellipse), never a NaN.
    table = hertz_table()
    N, a, b, p0 = hk.hertz_from_penetration(2e-5, A, B, ESTAR, table)
    assert all(math.isfinite(v) and v > 0 for v in (N, a, b, p0))
    hi = max(A, B)
    clamped = (max(A, hi / MAX_CURVATURE_RATIO), max(B, hi / MAX_CURVATURE_RATIO))
    assert (N, a, b, p0) == hk.hertz_from_penetration(2e-5, *clamped, ESTAR, table)
    assert all(math.isfinite(v) for v in hk.hertz_from_force(1e4, A, B, ESTAR, table))


def test_kernel_no_contact_without_positive_curvature():
    table = hertz_table()
    assert hk.hertz_from_penetration(2e-5, -1.0, -2.0, ESTAR, table) == (0.0, 0.0, 0.0, 0.0)
    assert hk.hertz_from_force(1e4, 0.0, -2.0, ESTAR, table) == (0.0, 0.0, 0.0, 0.0)
