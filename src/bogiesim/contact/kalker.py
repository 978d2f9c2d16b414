"""Kalker's creep coefficients C11, C22, C23 (and C33) of the linear theory.

Data: ``contact/kalker_coefficients.csv`` (Kalker 1990, *Three-dimensional
elastic bodies in rolling contact*, Table E.3, as transcribed in CONTACT's
``linrol``) and ``contact/kalker_c33.csv`` (C33, unverified: see its header).
Interpolation rules: :mod:`bogiesim.contact._kalker_kernel`.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from bogiesim.contact import _kalker_kernel
from bogiesim.resources import find_data_file
from bogiesim.textfiles import read_text

_NU_COLUMNS = ("nu0", "nu025", "nu05")


def _read_csv(name: str) -> tuple[list[str], np.ndarray]:
    path = find_data_file(name, "contact", (".csv",))
    lines = [ln for ln in read_text(path).splitlines() if ln.strip() and not ln.startswith("#")]
    header = lines[0].split(",")
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    return header, rows


def _fill(table: np.ndarray, header: list[str], rows: np.ndarray, coefs: dict[str, int]) -> None:
    col = {name: k for k, name in enumerate(header)}
    for row in rows:
        a_over_b, g = row[col["a_over_b"]], row[col["g"]]
        # the a/b = 1 row belongs to both of Kalker's tables (a <= b and a > b)
        cases = (0, 1) if a_over_b == 1.0 else ((0,) if a_over_b < 1.0 else (1,))
        irow = round(10.0 * g) - 1
        for case in cases:
            for cname, icoef in coefs.items():
                for inu, nucol in enumerate(_NU_COLUMNS):
                    table[case, irow, inu, icoef] = row[col[f"{cname}_{nucol}"]]


@functools.lru_cache(maxsize=1)
def kalker_table() -> np.ndarray:
    """The coefficient table as the kernel wants it: shape (2, 10, 3, 4), see the kernel."""
    table = np.full((2, 10, 3, 4), np.nan)
    _fill(table, *_read_csv("kalker_coefficients"), {"C11": 0, "C22": 1, "C23": 2})
    _fill(table, *_read_csv("kalker_c33"), {"C33": 3})
    if np.isnan(table).any():
        raise ValueError("Kalker coefficient files are incomplete: some (a/b, nu) entries missing")
    return table


def kalker_coefficients(a: float, b: float, nu: float) -> tuple[float, float, float, float]:
    """Kalker's creep coefficients ``(C11, C22, C23, C33)`` [-].

    Parameters
    ----------
    a, b : float
        Contact semi-axes along the rolling direction and laterally [m] (> 0).
    nu : float
        Poisson's ratio [-], 0 <= ν <= 0.5.

    Notes
    -----
    Kalker (1990) Table E.3, interpolated as CONTACT's ``linrol`` does: linear in
    g = min(a/b, b/a), 1/Cij quadratic in ν, Kalker's asymptotes for g < 0.1.
    The linear theory: Fx = -G c² C11 ξ, Fy = -G c² (C22 η + c C23 φ),
    Mz = -G c³ (-C23 η + c C33 φ), c = sqrt(ab).

    Examples
    --------
    >>> [round(c, 2) for c in kalker_coefficients(1.0, 1.0, 0.25)[:3]]
    [4.12, 3.67, 1.47]
    """
    for name, val in (("a", a), ("b", b)):
        if not (val > 0.0 and math.isfinite(val)):
            raise ValueError(f"semi-axis {name} must be positive and finite [m], got {val!r}")
    if not (0.0 <= nu <= 0.5):
        raise ValueError(f"nu must be in [0, 0.5], got {nu!r}")
    return _kalker_kernel.kalker_coefficients(float(a), float(b), float(nu), kalker_table())
