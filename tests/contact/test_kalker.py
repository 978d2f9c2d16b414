"""Kalker's creep coefficients: table values, interpolation rules, asymptotes, ν = 0 symmetry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bogiesim.contact import kalker_coefficients
from bogiesim.resources import find_data_file

NUS = (0.0, 0.25, 0.5)


#: Kalker (1990), *Three-dimensional elastic bodies in rolling contact*, Table E.3, typed
#: here from its transcription in CONTACT (E.A.H. Vollebregt, github eve70a/CONTACT,
#: src/m_hertz.f90, subroutine linrol, DATA cij), independently of the CSV file the code
#: loads: a/b, then C11, C22, C23 at nu = 0, 0.25, 0.5. (One older CONTACT revision prints
#: C23 = 1.15 at a/b = 0.8, nu = 0.25, a typo: 1.25 lies between its neighbours 1.14 and
#: 1.36, as the nu = 0 and 0.5 columns do.)
KALKER_E3 = [
    (0.1, 2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731),
    (0.2, 2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809),
    (0.3, 2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889),
    (0.4, 2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977),
    (0.5, 2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07),
    (0.6, 2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18),
    (0.7, 3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29),
    (0.8, 3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40),
    (0.9, 3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51),
    (1.0, 3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63),
    (1 / 0.9, 3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77),
    (1 / 0.8, 3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94),
    (1 / 0.7, 3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18),
    (1 / 0.6, 4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50),
    (1 / 0.5, 4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96),
    (1 / 0.4, 4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70),
    (1 / 0.3, 5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01),
    (1 / 0.2, 6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89),
    (1 / 0.1, 10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0),
]


def test_shipped_table_keeps_its_citation():
    text = find_data_file("kalker_coefficients", "contact", (".csv",)).read_text()
    assert "Kalker (1990)" in text and "Table E.3" in text


def test_published_circle_values():
    # Kalker (1990) Table E.3 at a = b, as quoted in reference/kalker_coefficients.md:
    # C11 = 3.40 / 4.12 / 5.20 and C23 = 1.33 / 1.47 / 1.63 for nu = 0, 0.25, 0.5.
    for nu, c11, c23 in zip(NUS, (3.40, 4.12, 5.20), (1.33, 1.47, 1.63), strict=True):
        got = kalker_coefficients(1.0, 1.0, nu)
        assert got[0] == pytest.approx(c11, rel=1e-12)
        # the table's own decimals: round-off
        assert got[2] == pytest.approx(c23, rel=1e-12)


@pytest.mark.parametrize("row", KALKER_E3, ids=lambda r: f"a/b={r[0]:.3g}")
def test_every_published_row_is_reproduced_at_the_tabulated_nu(row):
    # At a tabulated g and nu the interpolation must return the published entry itself (the
    # Lagrange weights in nu are 1, 0, 0 there); 1e-12: the same decimal numbers
    aob, values = row[0], np.reshape(row[1:], (3, 3))  # [coefficient, nu]
    a, b = (aob, 1.0) if aob <= 1.0 else (1.0, 1.0 / aob)
    for inu, nu in enumerate(NUS):
        got = kalker_coefficients(a, b, nu)[:3]
        np.testing.assert_allclose(got, values[:, inu], rtol=1e-12)


@pytest.mark.parametrize("nu", NUS)
def test_slender_asymptotes_a_much_larger_than_b(nu):
    # Kalker (1990) App. E for g = b/a -> 0 (as in CONTACT linrol), L = ln(16/g^2):
    # C11 = 2 pi / ((L - 2 nu) g) (1 + (3 - ln 4) / (L - 2 nu)),
    # C22 = 2 pi / g (1 + (1 - nu)(3 - ln 4) / d) / d with d = (1 - nu) L + 2 nu,
    # C23 = 2 pi / (3 g^1.5 ((1 - nu) L - 2 + 4 nu)); typed from the formulas, at g = 0.05
    g = 0.05
    L = math.log(16 / g**2)
    d = (1 - nu) * L + 2 * nu
    c11 = 2 * math.pi / ((L - 2 * nu) * g) * (1 + (3 - math.log(4)) / (L - 2 * nu))
    c22 = 2 * math.pi / g * (1 + (1 - nu) * (3 - math.log(4)) / d) / d
    c23 = 2 * math.pi / (3 * g**1.5 * ((1 - nu) * L - 2 + 4 * nu))
    np.testing.assert_allclose(kalker_coefficients(1.0, g, nu)[:3], (c11, c22, c23), rtol=1e-12)
    # a << b: C23 = pi sqrt(g) / (3 (1 - nu)) (1 + nu (ln(16/g) - 5))
    c23 = math.pi * math.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (math.log(16 / g) - 5))
    assert kalker_coefficients(g, 1.0, nu)[2] == pytest.approx(c23, rel=1e-12)


def test_linear_in_g_between_rows():
    lo, hi, mid = (kalker_coefficients(g, 1.0, 0.25) for g in (0.3, 0.4, 0.35))
    # linear interpolation in g is exact at the mid-point: round-off
    np.testing.assert_allclose(mid, 0.5 * (np.array(lo) + np.array(hi)), rtol=1e-12)


def test_inverse_coefficient_is_quadratic_in_nu():
    # CONTACT linrol: 1/C(nu) is the Lagrange parabola through nu = 0, 0.25, 0.5, so a
    # fourth point on it (here nu = 0.28, 0.1) follows from the three table values.
    c = [np.array(kalker_coefficients(2.0, 1.0, nu)) for nu in NUS]
    for nu in (0.1, 0.28, 0.4):
        w = (
            8 * (nu - 0.25) * (nu - 0.5),
            -16 * nu * (nu - 0.5),
            8 * nu * (nu - 0.25),
        )
        inv = sum(wk / ck for wk, ck in zip(w, c, strict=True))
        # the Lagrange parabola in 1/C reproduced by hand: round-off
        np.testing.assert_allclose(kalker_coefficients(2.0, 1.0, nu), 1.0 / inv, rtol=1e-12)


@pytest.mark.parametrize("g", [0.02, 0.1, 0.5, 1.0])
@pytest.mark.parametrize("a_smaller", [True, False])
def test_c11_equals_c22_for_nu_zero(g, a_smaller):
    # For nu = 0 the longitudinal and lateral problems decouple identically (Kalker 1990,
    # Table E.3: the C11 and C22 columns coincide at nu = 0; so do the asymptotes).
    a, b = (g, 1.0) if a_smaller else (1.0, g)
    c11, c22, *_ = kalker_coefficients(a, b, 0.0)
    assert c11 == pytest.approx(c22, rel=1e-12)


@pytest.mark.parametrize("nu", NUS)
@pytest.mark.parametrize("a_smaller", [True, False])
def test_asymptotes_join_the_table_at_g_01(nu, a_smaller):
    # Kalker's g -> 0 asymptotes are leading-order expansions; at g = 0.1 the tabulated
    # exact values differ from them by the next-order terms, a few per cent (measured
    # <= 6 %), so the jump across g = 0.1 must stay below 7 %.
    g = 0.1
    eps = 1e-9
    if a_smaller:
        table, asym = kalker_coefficients(g, 1.0, nu), kalker_coefficients(g - eps, 1.0, nu)
    else:
        table, asym = kalker_coefficients(1.0, g, nu), kalker_coefficients(1.0, g - eps, nu)
    np.testing.assert_allclose(asym[:3], table[:3], rtol=0.07)


def test_slender_ellipse_limits_follow_kalker():
    # a << b (narrow in the rolling direction): C11 -> pi^2/(4(1-nu)), C22 -> pi^2/4
    # (Kalker's asymptotes, reference/kalker_coefficients.md).
    nu = 0.28
    c11, c22, *_ = kalker_coefficients(1e-3, 1.0, nu)
    assert c11 == pytest.approx(math.pi**2 / (4 * (1 - nu)), rel=1e-12)
    # the asymptotes are the kernel's closed forms: round-off
    assert c22 == pytest.approx(math.pi**2 / 4, rel=1e-12)
    # a >> b: coefficients grow like 1/g (the rolling length a dominates c = sqrt(ab))
    assert kalker_coefficients(1.0, 0.01, nu)[0] > kalker_coefficients(1.0, 0.05, nu)[0] > 10


def test_coefficients_positive_everywhere():
    for g in np.geomspace(1e-3, 1.0, 40):
        for nu in (0.0, 0.28, 0.5):
            assert min(kalker_coefficients(g, 1.0, nu)) > 0
            assert min(kalker_coefficients(1.0, g, nu)) > 0


@pytest.mark.parametrize("args", [(0.0, 1.0, 0.28), (1.0, -1.0, 0.28), (1.0, 1.0, 0.6)])
def test_bad_input(args):
    with pytest.raises(ValueError):
        kalker_coefficients(*args)
