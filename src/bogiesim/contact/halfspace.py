"""Reference solution of the frictionless normal contact of two elastic half-spaces on a grid.

Used to check the strip models (``tests/contact/test_strips.py``, the A-2.2 comparison in
``tests/validation/test_mbench_kpec.py``), never by the dynamics. The gap of the undeformed
surfaces h(x, y) >= 0 on a uniform grid of rectangular elements with constant pressure
(Love 1929: the displacement of a uniformly loaded rectangle), the normal displacement
u = K * p by FFT convolution, and the complementarity problem p >= 0, u + h - delta >= 0,
p (u + h - delta) = 0 with the total load prescribed, solved by the conjugate-gradient method
of Polonsky & Keer (Wear 231 (1999) 206-219). Two bodies of the same material: the combined
compliance is 1/(pi E*) with E* = E / (2 (1 - nu^2)) (Johnson, *Contact Mechanics*, 1985,
Eq. 3.96). Checked against Hertz in the tests (peak pressure within 0.1 % on 0.2 mm elements).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _love(x: np.ndarray, y: np.ndarray, a: float, b: float) -> np.ndarray:
    """Integral of 1/r over the rectangle |x'| < a, |y'| < b seen from (x, y) [m]."""

    def f(p, q):
        r = np.hypot(p, q)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = p * np.log(np.where(q + r > 0.0, q + r, 1e-300))
            v += q * np.log(np.where(p + r > 0.0, p + r, 1e-300))
        return v

    return f(x + a, y + b) - f(x + a, y - b) - f(x - a, y + b) + f(x - a, y - b)


@dataclass(frozen=True)
class HalfspaceSolution:
    """Pressure on the grid [Pa], element centres [m], rigid approach [m], iterations."""

    p: np.ndarray  # shape (nx, ny)
    x: np.ndarray
    y: np.ndarray
    approach: float
    iterations: int

    @property
    def p_max(self) -> float:
        return float(self.p.max())

    @property
    def area(self) -> float:
        """Area of the loaded elements [m²]."""
        return float((self.p > 0.0).sum() * (self.x[1] - self.x[0]) * (self.y[1] - self.y[0]))

    @property
    def normal_force(self) -> float:
        return float(self.p.sum() * (self.x[1] - self.x[0]) * (self.y[1] - self.y[0]))


def solve_normal(
    gap: np.ndarray, x: np.ndarray, y: np.ndarray, load: float, estar: float,
    *, tol: float = 1e-10, max_iter: int = 3000,
) -> HalfspaceSolution:  # fmt: skip
    """Pressure for the gap ``gap[i, j]`` at (x[i], y[j]) [m] under the normal load [N].

    ``x``, ``y`` uniform element-centre coordinates [m]; ``estar`` = E/(2(1-nu²)) [Pa].
    Raises ValueError when the load is not positive or the grid is not uniform.
    """
    if not (load > 0.0 and math.isfinite(load)):
        raise ValueError(f"load must be positive and finite [N], got {load!r}")
    dx, dy = float(x[1] - x[0]), float(y[1] - y[0])
    if not (np.allclose(np.diff(x), dx) and np.allclose(np.diff(y), dy)):
        raise ValueError("the grid must be uniform")
    nx, ny = gap.shape
    ix = np.arange(-(nx - 1), nx) * dx
    iy = np.arange(-(ny - 1), ny) * dy
    kernel = _love(*np.meshgrid(ix, iy, indexing="ij"), 0.5 * dx, 0.5 * dy) / (math.pi * estar)
    shape = (2 * nx, 2 * ny)
    kp = np.zeros(shape)
    kp[: 2 * nx - 1, : 2 * ny - 1] = kernel
    kf = np.fft.rfft2(np.roll(np.roll(kp, -(nx - 1), 0), -(ny - 1), 1))

    def conv(p: np.ndarray) -> np.ndarray:
        pp = np.zeros(shape)
        pp[:nx, :ny] = p
        return np.fft.irfft2(np.fft.rfft2(pp) * kf, shape)[:nx, :ny]

    da = dx * dy
    h = gap - gap.min()
    p = np.where(h < 1e-6, 1.0, 0.0)
    p *= load / (p.sum() * da)
    t = np.zeros_like(p)
    g_old, conj = 1.0, 0.0
    it = 0
    while it < max_iter:
        it += 1
        g = conv(p) + h
        s = p > 0.0
        g -= g[s].mean()
        g_new = float((g[s] ** 2).sum())
        t = np.where(s, g + conj * g_new / g_old * t, 0.0)
        g_old = g_new
        r = conv(t)
        r -= r[s].mean()
        tau = float((g[s] * t[s]).sum() / (r[s] * t[s]).sum())
        p_old = p
        p = np.maximum(p - tau * t, 0.0)
        overlap = (p == 0.0) & (g < 0.0)
        conj = 0.0 if overlap.any() else 1.0
        p[overlap] -= tau * g[overlap]
        p *= load / (p.sum() * da)
        if da * np.abs(p - p_old).sum() / load < tol:
            break
    u = conv(p) + h
    approach = float(u[p > 0.0].mean()) + float(gap.min())
    return HalfspaceSolution(p, np.asarray(x, float), np.asarray(y, float), approach, it)


def gap_grid_from_strips(
    rows: np.ndarray, dx: float, dy: float, *, s_step: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The gap of a wheel's strips (rows of ``bogiesim.contact._strips_kernel``) on a grid.

    Lateral coordinate: arc length through the strips' trace-line points; along each strip
    the gap h = -d + A (x - x_c)² (overlap d, curvature constant A, lead x_c: the same
    undeformed geometry the strip models see, unrolled into one plane). Strips must be a fine
    uniform s grid (``s_step``: their spacing, default the smallest one found); a step larger
    than 1.5 of it separates two runs of overlap, between which the gap is set open.
    Returns (gap [nx, ny], x, y) with element centres x [m] (rolling) and y [m] (lateral).
    """
    from bogiesim.contact._strips_kernel import S_A
    from bogiesim.contact.fields import F_PEN, F_S, F_X

    s = rows[:, F_S]
    step = s_step if s_step is not None else float(np.min(np.diff(s)))
    pos = rows[:, :3]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))])
    run = np.concatenate([[0], np.cumsum(np.diff(s) > 1.5 * step)])
    y = np.arange(arc[0] - dy, arc[-1] + 2 * dy, dy)
    d = np.full(y.size, -1.0)
    A = np.full(y.size, float(rows[:, S_A].mean()))
    xc = np.zeros(y.size)
    for k in np.unique(run):
        m = run == k
        inside = (y >= arc[m][0]) & (y <= arc[m][-1])
        d[inside] = np.interp(y[inside], arc[m], rows[m, F_PEN])
        A[inside] = np.interp(y[inside], arc[m], rows[m, S_A])
        xc[inside] = np.interp(y[inside], arc[m], rows[m, F_X])
    ok = d > 0.0
    half = float(np.sqrt(d[ok].max() / A[ok].min())) + 2 * dx if ok.any() else 2 * dx
    x = np.arange(-half, half + 0.5 * dx, dx) + float(np.mean(xc[ok]) if ok.any() else 0.0)
    gap = -d[None, :] + A[None, :] * (x[:, None] - xc[None, :]) ** 2
    gap[:, ~ok] = np.maximum(gap[:, ~ok], 1e-3)
    return gap, x, y
