"""numba kernel: the track geometry at a distance, from a uniform-grid table.

The table is :class:`bogiesim.track.TrackTable` (a NamedTuple, usable as a numba argument):
``s0`` [m] the first grid distance, ``ds`` [m] the spacing, and the arrays ``curvature``
[1/m], ``cant_angle`` [rad], ``lat_irr`` [m], ``vert_irr`` [m] sampled at ``s0 + i*ds``, and
the heading ``heading`` [rad] and lateral offset ``offset`` [m] of the centreline there (the
first and second integrals of the curvature, :func:`heading_at`); ``lat_slope`` and
``vert_slope`` [-], the irregularities' slopes at the grid points, and ``irr_cubic`` (1.0:
the irregularities are the cubic Hermite interpolant of the values and slopes, C¹; with the
slopes of a cubic spline through the values the spline itself, C²; 0.0: linear). A value,
not a type: either interpolation runs in the same compiled kernel.
Signs are those of :mod:`bogiesim.track` (curvature > 0 to the right, cant angle > 0 with
the left rail higher, lateral irregularity toward +y, vertical toward +z = down).
"""

from __future__ import annotations

import math

from bogiesim._numba import jit


@jit
def track_at(table, s):
    """Track geometry at distance ``s`` [m], interpolated in ``table``: curvature and cant
    linearly, the irregularities linearly or (``table.irr_cubic``) by the cubic Hermite
    interpolant of the grid values and slopes (:func:`hermite`).

    Returns
    -------
    tuple of 8 floats
        ``(kappa, dkappa_ds, phi, dphi_ds, lat, dlat_ds, vert, dvert_ds)``: curvature
        [1/m] and its derivative [1/m^2], cant angle [rad] and its derivative [rad/m],
        lateral and vertical irregularity [m] and their derivatives [-]. Linear: the
        derivatives are the slopes of the grid interval that holds ``s``. Beyond the ends of
        the table the end values are held and the derivatives are zero.
    """
    n = table.curvature.shape[0]
    x = (s - table.s0) / table.ds
    if x <= 0.0:
        return (table.curvature[0], 0.0, table.cant_angle[0], 0.0,
                table.lat_irr[0], 0.0, table.vert_irr[0], 0.0)  # fmt: skip
    if x >= n - 1:
        return (table.curvature[n - 1], 0.0, table.cant_angle[n - 1], 0.0,
                table.lat_irr[n - 1], 0.0, table.vert_irr[n - 1], 0.0)  # fmt: skip
    i = int(math.floor(x))
    w = x - i
    inv = 1.0 / table.ds
    k0, k1 = table.curvature[i], table.curvature[i + 1]
    p0, p1 = table.cant_angle[i], table.cant_angle[i + 1]
    l0, l1 = table.lat_irr[i], table.lat_irr[i + 1]
    v0, v1 = table.vert_irr[i], table.vert_irr[i + 1]
    if table.irr_cubic != 0.0:
        lat, dlat = hermite(l0, l1, table.lat_slope[i], table.lat_slope[i + 1], w, table.ds)
        vert, dvert = hermite(v0, v1, table.vert_slope[i], table.vert_slope[i + 1], w, table.ds)
    else:
        lat, dlat = l0 + w * (l1 - l0), (l1 - l0) * inv
        vert, dvert = v0 + w * (v1 - v0), (v1 - v0) * inv
    return (
        k0 + w * (k1 - k0),
        (k1 - k0) * inv,
        p0 + w * (p1 - p0),
        (p1 - p0) * inv,
        lat,
        dlat,
        vert,
        dvert,
    )


@jit
def hermite(y0, y1, m0, m1, w, h):
    """Value and derivative d/ds of the cubic Hermite interpolant on a cell of length ``h``
    [m] with end values ``y0``, ``y1`` and end slopes ``m0``, ``m1`` (d/ds), at the fraction
    ``w`` in [0, 1] of the cell: y = h00 y0 + h10 h m0 + h01 y1 + h11 h m1 with the Hermite
    basis h00 = 2w³ - 3w² + 1, h10 = w³ - 2w² + w, h01 = -2w³ + 3w², h11 = w³ - w²."""
    w2 = w * w
    w3 = w2 * w
    value = ((2.0 * w3 - 3.0 * w2 + 1.0) * y0 + (w3 - 2.0 * w2 + w) * h * m0
             + (3.0 * w2 - 2.0 * w3) * y1 + (w3 - w2) * h * m1)  # fmt: skip
    slope = ((6.0 * w2 - 6.0 * w) * (y0 - y1) / h + (3.0 * w2 - 4.0 * w + 1.0) * m0
             + (3.0 * w2 - 2.0 * w) * m1)  # fmt: skip
    return value, slope


@jit
def heading_at(table, s):
    """Heading θ [rad] and lateral offset Y [m] of the track centreline at distance ``s`` [m].

    θ(s) = ∫ κ ds and Y(s) = ∫ θ ds, both from the table's first grid point, integrated
    exactly for the table's curvature (linear between grid points): in the cell
    ``s_i <= s < s_i+1`` with u = s - s_i and slope k' = (κ_i+1 - κ_i) / ds,
    θ = θ_i + κ_i u + k' u²/2 and Y = Y_i + θ_i u + κ_i u²/2 + k' u³/6 (``table.heading``
    and ``table.offset`` hold θ_i and Y_i). Beyond the ends of the table the end curvature
    is held. Differences of these give the position of one trajectory frame in another to
    first order in the heading difference (``bogiesim.simulation._rhs_kernel.frame_offset``):
    Y(s1) - Y(s0) - θ(s0)(s1 - s0) is the centreline's offset at s1 from the tangent at s0.
    """
    n = table.curvature.shape[0]
    x = (s - table.s0) / table.ds
    if x <= 0.0:
        i, u = 0, s - table.s0
        slope = 0.0
    elif x >= n - 1:
        i, u = n - 1, s - (table.s0 + (n - 1) * table.ds)
        slope = 0.0
    else:
        i = int(math.floor(x))
        u = (x - i) * table.ds
        slope = (table.curvature[i + 1] - table.curvature[i]) / table.ds
    k = table.curvature[i]
    th = table.heading[i]
    heading = th + k * u + 0.5 * slope * u * u
    offset = table.offset[i] + th * u + 0.5 * k * u * u + slope * u * u * u / 6.0
    return heading, offset
