"""EN 15302:2008+A1 Annex E/F: the equivalent-conicity algorithm on the reference Δr functions.

References: ``tests/validation/data/en15302/EN15302_E*_delta_r.csv`` (Annex E
reference Δr functions, cases E1-E9) and ``EN15302_AnnexF_reference_conicity.csv``
(Annex F reference conicity against amplitude, 1.0 to 7.5 mm, with its tolerance band
±min(0.05, 0.5 tan γ_e)), as tabulated in github criogenox/B_ECC-Equivalent-Conicity-Calculation.

Every Annex F amplitude is evaluated. An amplitude A can be evaluated only when the
oscillation [c - A, c + A] fits the tabulated Δr, with its centre c where the energy balance
∫ Δr dy = 0 over the oscillation holds (Klingel's equation, bogiesim.contact.conicity).
The tabulations stop at about ±7 mm, so, one by one:

| case | wheels | tabulated y [mm] | evaluated | why the larger amplitudes cannot be |
|---|---|---|---|---|
| E1, E2, E3, E9 | equal diameters | ±6.8 | 1.0-6.7 (58 of 66) | A ≥ 6.8 is wider than the table |
| E4 | equal | ±7.1 | 1.0-7.0 (61) | A ≥ 7.1 is wider than the table |
| E5 | 920/918 mm | ±6.8 | 1.0-5.4 (45) | the 1 mm radius difference moves c off centre: |
|  |  |  |  | from 5.5 it lies beyond the table |
| E6 | 920/918 | -6.9..6.8 | 1.0-5.6 (47) | c beyond the table from 5.7 |
| E7 | 920/918 | -6.8..6.7 | 1.0-5.1 (42) | c beyond the table from 5.2 |
| E8 | 920/918 | -7.1..7.0 | 1.0-6.0 (51) | c beyond the table from 6.1 |

The test checks each refusal against an independent criterion (the energy balance has no
root for c in [y_min + A, y_max - A], from a trapezoid integral of the table) and that the
refusal says so, and that every other amplitude is evaluated and within the Annex F band.
"""

import csv

import numpy as np
import pytest

from bogiesim.contact.conicity import equivalent_conicity

#: case: (first amplitude [mm] that cannot be evaluated, number evaluated) - the table above
EVALUABLE = {
    "E1": (6.8, 58), "E2": (6.8, 58), "E3": (6.8, 58), "E4": (7.1, 61), "E5": (5.5, 45),
    "E6": (5.7, 47), "E7": (5.2, 42), "E8": (6.1, 51), "E9": (6.8, 58),
}  # fmt: skip
CASES = list(EVALUABLE)


@pytest.fixture(scope="module")
def reference(validation_dir):
    path = validation_dir / "en15302" / "EN15302_AnnexF_reference_conicity.csv"
    rows = csv.reader(ln for ln in path.read_text().splitlines() if not ln.startswith("#"))
    out: dict[str, list] = {}
    for row in rows:
        if row[0] == "case":
            continue
        out.setdefault(row[0], []).append([float(v) for v in row[2:6]])
    return {k: np.array(v) for k, v in out.items()}


def _delta_r(validation_dir, case):
    path = validation_dir / "en15302" / f"EN15302_{case}_delta_r.csv"
    rows = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    d = np.loadtxt(rows[1:], delimiter=",")  # rows[0] is the header y_mm,delta_r_mm
    return d[:, 0], d[:, 1]


def fits_the_table(y, dr, amp) -> bool:
    """Whether an oscillation of amplitude ``amp`` with its centre where the integral of Δr
    over it vanishes lies within the tabulated y (trapezoid integral, by hand)."""
    lo, hi = y[0] + amp, y[-1] - amp
    if hi <= lo:
        return False
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(y))])
    balance = [np.interp(c + amp, y, cum) - np.interp(c - amp, y, cum) for c in (lo, hi)]
    return balance[0] * balance[1] <= 0.0


@pytest.mark.parametrize("case", CASES)
def test_reference_conicity_within_annex_f_band(validation_dir, reference, case):
    y, dr = _delta_r(validation_dir, case)
    first_refused, n_evaluated = EVALUABLE[case]
    got, want, refused = [], [], []
    for amp, tg, upper, lower in reference[case]:
        if not fits_the_table(y, dr, amp):
            with pytest.raises(ValueError, match="tabulated range"):
                equivalent_conicity(y, dr, [amp])
            refused.append(amp)
            continue
        value = equivalent_conicity(y, dr, [amp])[0]
        # within the Annex F band (1e-9: the band's printed values are exact decimals)
        assert lower - 1e-9 <= value <= upper + 1e-9, (amp, value)
        got.append(value)
        want.append(tg)
    assert len(got) == n_evaluated and min(refused) == pytest.approx(first_refused)
    assert refused == sorted(refused) and len(got) + len(refused) == len(reference[case])
    # much tighter than the band: the reference values are printed to 0.001; the largest
    # deviation measured is E5's 0.0062 at 1.5 mm (the others <= 0.0007)
    np.testing.assert_allclose(got, want, atol=0.007)
