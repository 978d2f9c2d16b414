"""Equivalent conicity from a rolling-radius-difference function (EN 15302).

A wheelset rolling without slip follows Klingel's kinematic equation along
the track, ``y'' + Δr(y) / (2 e r0) = 0`` (x the distance, e the half
distance of the contact points, r0 the rolling radius). For a cone
``Δr = 2 tan(gamma) y`` its wavelength is ``L = 2 pi sqrt(e r0 / tan(gamma))``;
the equivalent conicity of a real profile pair at amplitude ``A`` is the cone
angle with the same wavelength as the nonlinear oscillation of that
amplitude:

    tan(gamma_e)(A) = (2 pi / L(A))^2 e r0,

independent of e r0. This is the integration method of EN 15302:2008+A1,
Annex B ("integration of the nonlinear differential equation"); the period is
evaluated from energy conservation with V(y) = 1/2 ∫ Δr dy,

    L = 2 ∫ dy / sqrt(2 (V(y_max) - V(y)))   from y_min to y_max,

where the turning points satisfy V(y_min) = V(y_max) and y_max - y_min = 2A
(the oscillation is off centre when Δr(0) != 0, e.g. unequal wheel
diameters). With the substitution y = c - A cos(phi) the integrand stays
finite at the turning points. It reproduces the normative reference results
of EN 15302 Annex E/F (tests/validation/test_en15302.py).

``method="harmonic"`` gives the harmonic linearisation (first Fourier
coefficient of Δr(c + A sin phi), the describing function), which equals the
EN 15302 Annex C regression with sinusoidal weighting; it agrees with the
integration method for smooth Δr and over-estimates it where Δr steepens
sharply within the amplitude (flange contact).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from bogiesim.textfiles import read_text

METHODS = ("wavelength", "harmonic")
#: header of a Δr table file (its first two columns)
DELTA_R_HEADER = ("y_mm", "delta_r_mm")


def _potential(y: np.ndarray, dr: np.ndarray):
    """V(q) = 1/2 ∫_{y0}^{q} Δr dy, exact for Δr linear between the samples."""
    seg = 0.5 * (dr[1:] + dr[:-1]) * np.diff(y)
    cum = 0.5 * np.concatenate([[0.0], np.cumsum(seg)])
    slope = np.diff(dr) / np.diff(y)

    def V(q):
        i = np.clip(np.searchsorted(y, q, side="right") - 1, 0, y.size - 2)
        t = q - y[i]
        return cum[i] + 0.5 * (dr[i] * t + 0.5 * slope[i] * t * t)

    return V


def _centre(f, a: float, y: np.ndarray) -> float:
    """Centre c of an oscillation of amplitude ``a``: root of ``f(c)`` within the table."""
    lo, hi = y[0] + a, y[-1] - a
    if hi <= lo:
        raise ValueError(f"amplitude {a:g} exceeds half the tabulated range [{y[0]:g}, {y[-1]:g}]")
    flo, fhi = f(lo), f(hi)
    if flo * fhi > 0.0:
        raise ValueError(
            f"amplitude {a:g}: the oscillation centre lies outside the tabulated range "
            f"[{y[0]:g}, {y[-1]:g}] (tabulate Δr over a wider range)"
        )
    return float(brentq(f, lo, hi, xtol=1e-13 * max(1.0, abs(hi))))


def equivalent_conicity(
    y: np.ndarray,
    delta_r: np.ndarray,
    amplitudes: np.ndarray,
    *,
    method: str = "wavelength",
    n_phase: int = 4000,
) -> np.ndarray:
    """Equivalent conicity tan(gamma_e) [-] at each amplitude (EN 15302).

    Parameters
    ----------
    y : array_like
        Wheelset lateral displacement, strictly increasing (any length unit,
        the same for all three arrays).
    delta_r : array_like
        Rolling-radius difference r_right - r_left at ``y``, interpolated
        linearly between samples.
    amplitudes : array_like
        Amplitudes of the kinematic oscillation, positive.
    method : {"wavelength", "harmonic"}
        EN 15302 Annex B integration (default) or harmonic linearisation.
    n_phase : int
        Midpoint-rule points over the half (wavelength) or full (harmonic)
        cycle; 4000 keeps the quadrature error under 1e-4 for Δr with kinks.

    Returns
    -------
    numpy.ndarray
        tan(gamma_e) for each amplitude; 0 where Δr is flat over part of the
        oscillation (no restoring, infinite wavelength), NaN where Δr pushes
        the wheelset outward (no oscillation of that amplitude).

    Raises
    ------
    ValueError
        Bad arrays, an unknown method, or an amplitude whose oscillation
        leaves the tabulated range.
    """
    y = np.asarray(y, dtype=float)
    dr = np.asarray(delta_r, dtype=float)
    amp = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if method not in METHODS:
        raise ValueError(f"unknown conicity method {method!r}; valid: {', '.join(METHODS)}")
    if y.ndim != 1 or y.shape != dr.shape or y.size < 3:
        raise ValueError("y and delta_r must be 1-D arrays of the same length (>= 3)")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dr)) and np.all(np.isfinite(amp))):
        raise ValueError("y, delta_r and amplitudes must be finite")
    if np.any(np.diff(y) <= 0):
        raise ValueError("y must be strictly increasing")
    if np.any(amp <= 0):
        raise ValueError("amplitudes must be positive")
    out = np.empty(amp.size)
    if method == "wavelength":
        V = _potential(y, dr)
        phi = (np.arange(n_phase) + 0.5) * (np.pi / n_phase)
        for k, a in enumerate(amp):
            c = _centre(lambda c, a=a: float(V(c + a) - V(c - a)), a, y)
            dv = V(c + a) - V(c - a * np.cos(phi))
            scale = abs(float(V(c + a))) + abs(float(V(c - a))) + 1e-300
            if np.any(dv < -1e-12 * scale):  # Δr pushes outward: no oscillation of this amplitude
                out[k] = np.nan
                continue
            if np.any(dv <= 1e-12 * scale):  # a flat Δr plateau: the wheelset never returns
                out[k] = 0.0
                continue
            period = 2.0 * np.sum(a * np.sin(phi) / np.sqrt(2.0 * dv)) * (np.pi / n_phase)
            out[k] = (2.0 * np.pi / period) ** 2
    else:
        phi = (np.arange(n_phase) + 0.5) * (2.0 * np.pi / n_phase)
        s = np.sin(phi)
        for k, a in enumerate(amp):
            c = _centre(lambda c, a=a: float(np.interp(c + a * s, y, dr).mean()), a, y)
            b1 = np.interp(c + a * s, y, dr).dot(s) * (2.0 / n_phase)  # (1/pi) * integral
            out[k] = b1 / (2.0 * a)
    return out


def read_delta_r_table(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a Δr table file: (y, Δr) [m], for :func:`equivalent_conicity`.

    The file is comma-separated UTF-8 text: the header ``y_mm,delta_r_mm`` (further columns
    are ignored), then one row per lateral displacement y [mm] with the rolling-radius
    difference r_right - r_left [mm]; blank lines and lines starting with ``#`` are skipped.
    Raises ValueError naming the file and the line of the first bad row: not two numbers,
    a non-finite value, y not strictly increasing; or fewer than 3 rows.
    """
    path = Path(path)
    numbered = [
        (k, ln)
        for k, ln in enumerate(read_text(path).splitlines(), start=1)
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    header = tuple(c.strip() for c in numbered[0][1].split(","))[:2] if numbered else ()
    if header != DELTA_R_HEADER:
        raise ValueError(f"{path}: the first line must be the header '{','.join(DELTA_R_HEADER)}'")
    rows: list[tuple[float, float]] = []
    prev_line = 0
    for k, ln in numbered[1:]:
        cells = ln.split(",")
        try:
            y, dr = float(cells[0]), float(cells[1])
        except (ValueError, IndexError):
            raise ValueError(
                f"{path}:{k}: expected two numbers y_mm,delta_r_mm, got {ln!r}"
            ) from None
        if not (np.isfinite(y) and np.isfinite(dr)):
            raise ValueError(f"{path}:{k}: non-finite value in {ln.strip()!r}")
        if rows and y <= rows[-1][0]:
            raise ValueError(
                f"{path}:{k}: y_mm = {y:g} is not greater than {rows[-1][0]:g} on line "
                f"{prev_line}; y_mm must increase strictly from row to row"
            )
        rows.append((y, dr))
        prev_line = k
    if len(rows) < 3:
        raise ValueError(f"{path}: {len(rows)} data rows; a Δr table needs at least 3")
    data = np.array(rows) * 1e-3
    return data[:, 0], data[:, 1]
