"""Equivalent conicity: linear and analytic cases of both methods."""

import numpy as np
import pytest

from bogiesim.contact.conicity import equivalent_conicity, read_delta_r_table


@pytest.mark.parametrize("method", ["wavelength", "harmonic"])
def test_linear_delta_r_gives_its_cone(method):
    y = np.linspace(-10, 10, 201)
    con = equivalent_conicity(y, 2 * 0.15 * y, [1.0, 3.0, 8.0], method=method)
    # a linear Δr is exact for both methods; 1e-6 is the quadrature (n_phase = 4000)
    np.testing.assert_allclose(con, 0.15, rtol=1e-6)


@pytest.mark.parametrize("method", ["wavelength", "harmonic"])
def test_offset_delta_r_same_conicity(method):
    """Unequal wheel radii (a constant Δr offset) shift the oscillation, not its wavelength."""
    y = np.linspace(-10, 10, 401)
    a = equivalent_conicity(y, 0.3 * y, [2.0, 4.0], method=method)
    b = equivalent_conicity(y, 0.3 * y + 0.5, [2.0, 4.0], method=method)
    # the same quadrature on a shifted table: 1e-6
    np.testing.assert_allclose(a, b, rtol=1e-6)


def test_cubic_delta_r_against_the_exact_period():
    """Δr = 2 k y + 2 c y^3: the period of y'' + k y + c y^3 = 0 is known (elliptic integral).

    For x'' + w0^2 x + c x^3 = 0 with amplitude A, T = 4 K(m) / sqrt(w0^2 + c A^2),
    m = c A^2 / (2 (w0^2 + c A^2)) (Duffing oscillator, e.g. Nayfeh & Mook 1979).
    Here Δr / 2 = k y + c y^3 with e r0 = 1, so tan(gamma_e) = (2 pi / T)^2.
    The harmonic linearisation gives k + 3/4 c A^2 instead, which agrees at small cA^2.
    """
    from scipy.special import ellipk

    k, c = 0.1, 0.004  # 1/mm^2
    y = np.linspace(-12, 12, 4801)
    dr = 2 * (k * y + c * y**3)
    A = np.array([1.0, 3.0, 6.0])
    m = c * A**2 / (2 * (k + c * A**2))
    T = 4 * ellipk(m) / np.sqrt(k + c * A**2)
    exact = (2 * np.pi / T) ** 2
    # the midpoint rule with n_phase = 4000 on the elliptic-integral period: 1e-4
    np.testing.assert_allclose(equivalent_conicity(y, dr, A), exact, rtol=1e-4)
    harm = equivalent_conicity(y, dr, A, method="harmonic")
    np.testing.assert_allclose(harm, k + 0.75 * c * A**2, rtol=1e-4)


def test_flat_delta_r_gives_zero():
    y = np.linspace(-5, 5, 101)
    dr = np.where(np.abs(y) < 2, 0.0, 0.4 * (y - 2 * np.sign(y)))
    assert equivalent_conicity(y, dr, [1.5])[0] == 0.0
    assert equivalent_conicity(y, dr, [3.0])[0] > 0.0


def test_bad_input():
    y = np.linspace(-5, 5, 11)
    with pytest.raises(ValueError, match="increasing"):
        equivalent_conicity(y[::-1], y, [1.0])
    with pytest.raises(ValueError, match="positive"):
        equivalent_conicity(y, y, [-1.0])
    with pytest.raises(ValueError, match="range"):
        equivalent_conicity(y, y, [4.0 + 2.0])
    with pytest.raises(ValueError, match="method"):
        equivalent_conicity(y, y, [1.0], method="regression")
    with pytest.raises(ValueError, match="finite"):
        equivalent_conicity(y, np.full(11, np.nan), [1.0])


def _table(tmp_path, rows, comment=True):
    """A 201-row cone table Δr = 0.4 y (tan gamma = 0.2) on -10..10 mm with ``rows``
    replaced: {index: "y,dr"}; a comment line after the header shifts the data by one line."""
    lines = [f"{a:.2f},{0.4 * a:.6f}" for a in np.linspace(-10, 10, 201)]
    for i, text in rows.items():
        lines[i] = text
    head = ["y_mm,delta_r_mm"] + (["# a comment"] if comment else [])
    p = tmp_path / "dr.csv"
    p.write_text("\n".join(head + lines) + "\n")
    return p


def test_delta_r_table_reads_in_metres(tmp_path):
    y, dr = read_delta_r_table(_table(tmp_path, {}))
    assert y.size == 201 and y[0] == pytest.approx(-0.01) and y[-1] == pytest.approx(0.01)
    # a linear Δr: exact up to the quadrature, 1e-6
    np.testing.assert_allclose(equivalent_conicity(y, dr, [3e-3]), 0.2, rtol=1e-6)


@pytest.mark.parametrize(
    "rows, line, message",
    [
        ({57: "-4.30,nan"}, 60, "non-finite value"),
        ({100: "0.20,0.08"}, 104, "y_mm = 0.1 is not greater than 0.2 on line 103"),
        ({150: "5.0"}, 153, "expected two numbers"),
        ({3: "-9.7;-3.88"}, 6, "expected two numbers"),
    ],
)
def test_delta_r_table_names_the_bad_line(tmp_path, rows, line, message):
    """Was "need >= 3 finite rows ..." for a 201-row file with one bad row, without the line.
    Line numbers count the header and the comment line (data row i is on line i + 3)."""
    p = _table(tmp_path, rows)
    with pytest.raises(ValueError) as info:
        read_delta_r_table(p)
    assert str(info.value).startswith(f"{p}:{line}: ") and message in str(info.value)


def test_delta_r_table_too_short_or_without_header(tmp_path):
    p = tmp_path / "dr.csv"
    p.write_text("y_mm,delta_r_mm\n0,0\n1,0.4\n")
    with pytest.raises(ValueError, match="2 data rows; a Δr table needs at least 3"):
        read_delta_r_table(p)
    p.write_text("y,dr\n0,0\n")
    with pytest.raises(ValueError, match="header 'y_mm,delta_r_mm'"):
        read_delta_r_table(p)
