"""FASTSIM (Kalker 1982) numba kernels: creep forces of an elliptical contact patch.

Kalker, J.J. (1982), "A fast algorithm for the simplified theory of rolling
contact", Vehicle System Dynamics 11(1), 1-13. The patch |x/a|² + |y/b|² <= 1
is cut into ``ny`` strips of equal width along y; each strip is swept from its
leading edge x = +a_y (material enters there: the wheel rolls toward +x) to its
trailing edge in ``nx`` elements of equal length. In the adhesion area the
traction of the rail on the wheel grows as

    ∂px/∂x = ξ/L1 - φ y/L3,    ∂py/∂x = η/L2 + φ x/L3

(the rigid slip divided by Kalker's flexibilities L1, L2, L3 [m/Pa]); where
|p| exceeds the traction bound μ p(x, y) it is scaled back onto the bound (slip).
Tractions are evaluated at element centres; the step from the leading edge to the
first centre is half an element, so pure ξ or η gives exactly the linear theory
in each strip (only the strip quadrature in y carries an O(1/ny²) error).

Kalker's sign convention: ξ, η, φ are the slip of the wheel relative to the rail
over the rolling speed (φ in 1/m), the forces are those of the rail on the wheel,
Mz = Σ (x py - y px) dA about the patch centre.

Traction bound ``bound``: 0 = Kalker's parabolic pressure ∝ (1 - x²/a² - y²/b²) (the
original FASTSIM), 1 = the Hertzian (elliptic) pressure ∝ √(1 - x²/a² - y²/b²) recommended
in CONTACT's documentation. The peak value is set so that the element-centre pressures
sum to N on the grid (2N/(πab) and 3N/(2πab) in the grid limit).

Assumptions (checked by the Python layer): a, b, N, mu, L1, L2, L3 > 0; nx, ny >= 1;
finite creepages. The kernels allocate nothing.
"""

from __future__ import annotations

import math

from bogiesim._numba import jit, jit_inline

PARABOLIC = 0
ELLIPTIC = 1

#: flexibility modes: Kalker's three flexibilities, or blended toward one at large creepage
THREE = 0
BLENDED = 1


@jit
def kalker_flexibilities(a, b, G, c11, c22, c23):
    """Kalker's FASTSIM flexibilities (L1, L2, L3) [m/Pa] (Kalker 1982; 1990 §5.2).

    L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G), L3 = π a √(a/b)/(4 C23 G): with these,
    FASTSIM reproduces the linear theory's Fx(ξ), Fy(η) and Fy(φ) at small creepage.
    Works on scalars and on arrays.
    """
    L1 = 8.0 * a / (3.0 * c11 * G)
    L2 = 8.0 * a / (3.0 * c22 * G)
    L3 = math.pi * a * (a / b) ** 0.5 / (4.0 * c23 * G)
    return L1, L2, L3


@jit
def flexibilities(xi, eta, phi, a, b, N, mu, G, c11, c22, c23, mode):
    """Flexibilities (L1, L2, L3) [m/Pa] for FASTSIM in the given ``mode``.

    THREE: Kalker's three flexibilities. BLENDED: as CONTACT's ``simpflex``
    (Vollebregt, CONTACT user guide, "FASTSIM" options), each L_i moves linearly
    toward one common flexibility L = Σ w_k² / Σ (w_k² / L_k) (w = ξ, η, 3πaφ/32)
    with weight f = min(1, ρ/3), ρ the creepage over its saturation value
    μN/(G c² C_ij) (spin taken as c φ to be dimensionless). With one flexibility
    the traction at large creepage points against the creepage, as it must in
    full slip; at vanishing creepage f -> 0 and the linear theory is kept.
    (In two steps, :func:`flexibility_constants` of the patch and
    :func:`blended_flexibilities` of its creepages, so that patches sharing an ellipse
    compute the first once.)
    """
    if mode == THREE:
        return kalker_flexibilities(a, b, G, c11, c22, c23)
    L1, L2, L3, c, sat2 = flexibility_constants(a, b, N, mu, G, c11, c22, c23)
    return blended_flexibilities(xi, eta, phi, a, L1, L2, L3, c, sat2)


@jit
def flexibility_constants(a, b, N, mu, G, c11, c22, c23):
    """The creepage-free part of :func:`flexibilities` (BLENDED) for an ellipse: Kalker's
    (L1, L2, L3) [m/Pa], c = sqrt(a b) [m] and the squared saturation creepage
    Σ (μN/(G c² C_ij))² [-]."""
    L1, L2, L3 = kalker_flexibilities(a, b, G, c11, c22, c23)
    c = math.sqrt(a * b)
    ch = mu * N / (G * c * c)
    sat2 = (ch / c11) ** 2 + (ch / c22) ** 2 + (ch / c23) ** 2
    return L1, L2, L3, c, sat2


@jit
def blended_flexibilities(xi, eta, phi, a, L1, L2, L3, c, sat2):
    """The BLENDED flexibilities of :func:`flexibilities` for creepages ξ, η [-], φ [1/m]
    from the ellipse's :func:`flexibility_constants`."""
    wphi = phi * 3.0 * math.pi * a / 32.0  # CONTACT's weight (πa²/4)/(8a/3) on the spin
    num = xi * xi + eta * eta + wphi * wphi
    if num == 0.0:
        return L1, L2, L3
    lc = num / (xi * xi / L1 + eta * eta / L2 + wphi * wphi / L3)
    rho = math.sqrt((xi * xi + eta * eta + (c * phi) ** 2) / sat2)
    f = min(1.0, rho / 3.0)
    return (1.0 - f) * L1 + f * lc, (1.0 - f) * L2 + f * lc, (1.0 - f) * L3 + f * lc


@jit
def _peak_bound(bound, N, mu, a, b, nx, ny):
    """μ times the peak of the pressure distribution [Pa], scaled so that the grid's
    quadrature of the pressure is exactly N (then full slip gives |F| = μN exactly).

    In strip coordinates t = x/a_y the element-centre pressure is the same shape on
    every strip, so the quadrature factorises into a sum over t and one over y.
    """
    if bound == PARABOLIC:
        st = nx - (nx * nx - 1.0) / (3.0 * nx)  # Σ (1 - t_i²) in closed form
    else:
        st = 0.0
        for i in range(nx):
            t = -1.0 + (2.0 * i + 1.0) / nx
            st += math.sqrt(1.0 - t * t)
    sy = 0.0
    for j in range(ny):
        y = -1.0 + (2.0 * j + 1.0) / ny
        q = 1.0 - y * y
        sy += q * math.sqrt(q) if bound == PARABOLIC else q
    return mu * N / (a * (2.0 / nx) * st * (2.0 * b / ny) * sy)


@jit
def fastsim_forces(xi, eta, phi, a, b, N, mu, L1, L2, L3, nx, ny, bound):
    """FASTSIM total forces ``(Fx, Fy, Mz)`` [N, N, N·m] of one patch.

    Inputs in SI: creepages ξ, η [-], spin φ [1/m], semi-axes a (rolling), b [m],
    normal force N [N], friction μ [-], flexibilities L1, L2, L3 [m/Pa], grid
    nx x ny, bound 0 parabolic / 1 elliptic.

    The strips at y and -y share their geometry and traction bound, so they are swept
    together: two independent recursions in one loop (half the geometry work, and the
    processor overlaps their sqrt/division latencies; about 2x faster than one strip at
    a time). For odd ny the middle strip is swept twice and counted once.
    """
    pmax = _peak_bound(bound, N, mu, a, b, nx, ny)
    k1 = xi / L1
    k2 = eta / L2
    k3 = phi / L3
    inv_nx = 1.0 / nx
    dy = 2.0 * b / ny
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range((ny + 1) // 2):
        yn = -1.0 + (2.0 * j + 1.0) / ny
        y = b * yn  # strip A at y <= 0, its mirror B at -y
        qy = 1.0 - yn * yn
        ah = a * math.sqrt(qy)
        dx = 2.0 * ah * inv_nx
        wa = k1 - k3 * y
        wb = k1 + k3 * y
        # bound at x = t a_y: parabolic (pmax qy (1 - t²))², elliptic pmax² qy (1 - t²)
        cb = pmax * qy if bound == PARABOLIC else pmax * pmax * qy
        pxa = 0.0
        pya = 0.0
        pxb = 0.0
        pyb = 0.0
        sxa = 0.0
        sya = 0.0
        sxya = 0.0
        sxb = 0.0
        syb = 0.0
        sxyb = 0.0
        h = 0.5 * dx  # leading edge -> first element centre
        xc = ah - h
        xmid = ah - 0.5 * h
        for i in range(nx):
            dpy = h * (k2 + k3 * xmid)
            pxa -= h * wa
            pya -= dpy
            pxb -= h * wb
            pyb -= dpy
            t = 1.0 - (2.0 * i + 1.0) * inv_nx
            u = cb * (1.0 - t * t)
            g2 = u * u if bound == PARABOLIC else u
            ta = pxa * pxa + pya * pya
            if ta > g2:
                sc = math.sqrt(g2 / ta)
                pxa *= sc
                pya *= sc
            tb = pxb * pxb + pyb * pyb
            if tb > g2:
                sc = math.sqrt(g2 / tb)
                pxb *= sc
                pyb *= sc
            sxa += pxa
            sya += pya
            sxya += xc * pya
            sxb += pxb
            syb += pyb
            sxyb += xc * pyb
            h = dx
            xmid = xc - 0.5 * dx
            xc -= dx
        dA = dx * dy
        if 2 * j + 1 == ny:
            dA *= 0.5  # the middle strip of an odd grid was swept as A and B
        fx += (sxa + sxb) * dA
        fy += (sya + syb) * dA
        mz += (sxya - y * sxa + sxyb + y * sxb) * dA
    return fx, fy, mz


@jit
def fastsim_field(xi, eta, phi, a, b, N, mu, L1, L2, L3, nx, ny, bound, x, y, px, py, slip):
    """FASTSIM with the traction field, for plots (one strip at a time; the same
    algorithm as :func:`fastsim_forces`, equal to rounding).

    Same inputs as :func:`fastsim_forces`, plus output arrays of shape (ny, nx):
    element centres ``x, y`` [m], tractions ``px, py`` [Pa] (rail on wheel), and
    ``slip`` (1 where the traction is on the bound, 0 in adhesion).
    Returns ``(Fx, Fy, Mz)`` as :func:`fastsim_forces`.
    """
    pmax = _peak_bound(bound, N, mu, a, b, nx, ny)
    k1 = xi / L1
    k2 = eta / L2
    k3 = phi / L3
    inv_nx = 1.0 / nx
    dy = 2.0 * b / ny
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        yn = -1.0 + (2.0 * j + 1.0) / ny
        yj = b * yn
        qy = 1.0 - yn * yn
        ah = a * math.sqrt(qy)
        dx = 2.0 * ah * inv_nx
        wx = k1 - k3 * yj
        cb = pmax * qy if bound == PARABOLIC else pmax * pmax * qy
        tx = 0.0
        ty = 0.0
        sx = 0.0
        sy = 0.0
        sxy = 0.0
        h = 0.5 * dx
        xc = ah - h
        xmid = ah - 0.5 * h
        for i in range(nx):
            tx -= h * wx
            ty -= h * (k2 + k3 * xmid)
            t = 1.0 - (2.0 * i + 1.0) * inv_nx
            u = cb * (1.0 - t * t)
            g2 = u * u if bound == PARABOLIC else u
            t2 = tx * tx + ty * ty
            slip[j, i] = 0
            if t2 > g2:
                sc = math.sqrt(g2 / t2)
                tx *= sc
                ty *= sc
                slip[j, i] = 1
            x[j, i] = xc
            y[j, i] = yj
            px[j, i] = tx
            py[j, i] = ty
            sx += tx
            sy += ty
            sxy += xc * ty
            h = dx
            xmid = xc - 0.5 * dx
            xc -= dx
        dA = dx * dy
        fx += sx * dA
        fy += sy * dA
        mz += (sxy - yj * sx) * dA
    return fx, fy, mz


@jit
def fastsim_batch(xi, eta, phi, a, b, N, mu, c11, c22, c23, G, mode, nx, ny, bound, out):
    """FASTSIM over many patches (1-D float64 arrays of equal length), one after another.

    Kalker's coefficients c11, c22, c23 per patch (arrays), shear modulus G [Pa] and
    flexibility ``mode`` (see :func:`flexibilities`); writes ``out[k] = (Fx, Fy, Mz)``
    of patch k into ``out`` of shape (n, 3).

    Serial on purpose (issue 12): the ``prange`` version measured 0.70x, 0.89x and 1.10x
    of one thread on the shared 2-core machines (the second core is rarely free, and
    sweeps already run one process per core, which OpenMP threads would oversubscribe), its
    compilation took ~3 s more on a fresh cache, and the simulation never calls it (the
    right-hand side calls the per-patch kernels).
    """
    for k in range(xi.shape[0]):
        L1, L2, L3 = flexibilities(
            xi[k], eta[k], phi[k], a[k], b[k], N[k], mu[k], G, c11[k], c22[k], c23[k], mode
        )
        fx, fy, mz = fastsim_forces(
            xi[k], eta[k], phi[k], a[k], b[k], N[k], mu[k], L1, L2, L3, nx, ny, bound
        )
        out[k, 0] = fx
        out[k, 1] = fy
        out[k, 2] = mz


@jit
def strip_forces(xi, eta, phi, L, q, width, mu, L1, L2, L3, nx, bound):
    """FASTSIM along one strip of a non-elliptic patch: forces (Fx, Fy, Mz) [N, N, N m].

    The strip runs along x from its leading edge x = +L to -L (x from the strip's centre,
    where the creepages xi, eta [-], phi [1/m] are taken: the strip's own rigid slip, so the
    lateral spin term of Kalker's FASTSIM, -phi y, is zero on it), width ``width`` [m],
    pressure q sqrt(1 - x^2/L^2) [Pa] (q the strip's peak). Kalker's recursion as in
    :func:`fastsim_forces` with nx elements, tractions at element centres, the traction bound
    ``bound``: 1 the strip's own (elliptic) pressure, 0 a parabolic one of the same strip load
    (3 pi q / 8) (1 - x^2/L^2) (Kalker's parabolic FASTSIM, strip by strip). Mz about the
    strip's centre. L1..L3: the flexibilities of the patch's equivalent ellipse [m/Pa].
    """
    if not (L > 0.0 and q > 0.0):
        return 0.0, 0.0, 0.0
    k1 = xi / L1
    k2 = eta / L2
    k3 = phi / L3
    dx = 2.0 * L / nx
    if bound == PARABOLIC:
        c = mu * 3.0 * math.pi * q / 8.0
    else:
        c = mu * q
    px = 0.0
    py = 0.0
    sx = 0.0
    sy = 0.0
    sxy = 0.0
    h = 0.5 * dx
    xc = L - h
    xmid = L - 0.5 * h
    for i in range(nx):
        px -= h * k1
        py -= h * (k2 + k3 * xmid)
        t = 1.0 - (2.0 * i + 1.0) / nx
        u = 1.0 - t * t
        g = c * u if bound == PARABOLIC else c * math.sqrt(u)
        tt = px * px + py * py
        if tt > g * g:
            sc = g / math.sqrt(tt)
            px *= sc
            py *= sc
        sx += px
        sy += py
        sxy += xc * py
        h = dx
        xmid = xc - 0.5 * dx
        xc -= dx
    dA = dx * width
    return sx * dA, sy * dA, sxy * dA


@jit
def strip_forces_pair(xi, eta, phi, L, q, width, mu, L1, L2, L3, xi_, eta_, phi_, L_, q_,
                      width_, mu_, L1_, L2_, L3_, nx, bound):  # fmt: skip
    """:func:`strip_forces` of two strips at once (the second's inputs with a trailing ``_``;
    the same ``nx`` and ``bound``): ``(Fx, Fy, Mz, Fx_, Fy_, Mz_)``, each bit for bit what
    :func:`strip_forces` gives for that strip alone.

    The two recursions are independent and swept in one loop, each with exactly the
    operations of :func:`strip_forces` in the same order (no fastmath: the compiler reorders
    no floating-point operation). A strip's recursion is a chain of dependent steps (in slip
    a square root and a division per element); two chains in one loop let the processor
    overlap their latencies, as :func:`fastsim_forces` does with the strips at y and -y.
    """
    if not (L > 0.0 and q > 0.0 and L_ > 0.0 and q_ > 0.0):
        fx, fy, mz = strip_forces(xi, eta, phi, L, q, width, mu, L1, L2, L3, nx, bound)
        fx_, fy_, mz_ = strip_forces(xi_, eta_, phi_, L_, q_, width_, mu_, L1_, L2_, L3_, nx,
                                     bound)  # fmt: skip
        return fx, fy, mz, fx_, fy_, mz_
    k1, k2, k3 = xi / L1, eta / L2, phi / L3
    k1_, k2_, k3_ = xi_ / L1_, eta_ / L2_, phi_ / L3_
    dx = 2.0 * L / nx
    dx_ = 2.0 * L_ / nx
    if bound == PARABOLIC:
        c = mu * 3.0 * math.pi * q / 8.0
        c_ = mu_ * 3.0 * math.pi * q_ / 8.0
    else:
        c = mu * q
        c_ = mu_ * q_
    px = py = sx = sy = sxy = 0.0
    px_ = py_ = sx_ = sy_ = sxy_ = 0.0
    h = 0.5 * dx
    xc = L - h
    xmid = L - 0.5 * h
    h_ = 0.5 * dx_
    xc_ = L_ - h_
    xmid_ = L_ - 0.5 * h_
    for i in range(nx):
        px -= h * k1
        py -= h * (k2 + k3 * xmid)
        px_ -= h_ * k1_
        py_ -= h_ * (k2_ + k3_ * xmid_)
        t = 1.0 - (2.0 * i + 1.0) / nx
        u = 1.0 - t * t
        if bound == PARABOLIC:
            g = c * u
            g_ = c_ * u
        else:
            ru = math.sqrt(u)
            g = c * ru
            g_ = c_ * ru
        tt = px * px + py * py
        if tt > g * g:
            sc = g / math.sqrt(tt)
            px *= sc
            py *= sc
        tt_ = px_ * px_ + py_ * py_
        if tt_ > g_ * g_:
            sc_ = g_ / math.sqrt(tt_)
            px_ *= sc_
            py_ *= sc_
        sx += px
        sy += py
        sxy += xc * py
        sx_ += px_
        sy_ += py_
        sxy_ += xc_ * py_
        h = dx
        xmid = xc - 0.5 * dx
        xc -= dx
        h_ = dx_
        xmid_ = xc_ - 0.5 * dx_
        xc_ -= dx_
    dA = dx * width
    dA_ = dx_ * width_
    return sx * dA, sy * dA, sxy * dA, sx_ * dA_, sy_ * dA_, sxy_ * dA_


#: columns of the strip table of :func:`strips_forces`: FASTSIM's inputs of
#: :func:`strip_forces` (``SF_BOUND`` the traction bound as a float), then its outputs
SF_XI, SF_ETA, SF_PHI, SF_L, SF_Q, SF_W, SF_MU, SF_L1, SF_L2, SF_L3, SF_BOUND = range(11)
SF_FX, SF_FY, SF_MZ = 11, 12, 13
NSF = 14


@jit_inline
def put_strip(sf, m, xi, eta, phi, L, q, width, mu, L1, L2, L3, bound):
    """Row ``m`` of the strip table ``sf`` of :func:`strips_forces`: the inputs of
    :func:`strip_forces` (indexed, not a row view: numba reference-counts views)."""
    sf[m, SF_XI], sf[m, SF_ETA], sf[m, SF_PHI] = xi, eta, phi
    sf[m, SF_L], sf[m, SF_Q], sf[m, SF_W], sf[m, SF_MU] = L, q, width, mu
    sf[m, SF_L1], sf[m, SF_L2], sf[m, SF_L3] = L1, L2, L3
    sf[m, SF_BOUND] = bound


@jit
def strips_forces(sf, m, nx):
    """:func:`strip_forces` of the strips ``sf[:m]`` (columns ``SF_*``, at least NSF; the
    rest are the caller's), written to ``SF_FX, SF_FY, SF_MZ``: neighbours with the same
    bound two at a time (:func:`strip_forces_pair`), bit for bit the single-strip forces."""
    k = 0
    while k < m:
        bound = int(sf[k, SF_BOUND])
        if k + 1 < m and sf[k + 1, SF_BOUND] == sf[k, SF_BOUND]:
            j = k + 1
            fx, fy, mz, fx_, fy_, mz_ = strip_forces_pair(
                sf[k, SF_XI], sf[k, SF_ETA], sf[k, SF_PHI], sf[k, SF_L], sf[k, SF_Q],
                sf[k, SF_W], sf[k, SF_MU], sf[k, SF_L1], sf[k, SF_L2], sf[k, SF_L3],
                sf[j, SF_XI], sf[j, SF_ETA], sf[j, SF_PHI], sf[j, SF_L], sf[j, SF_Q],
                sf[j, SF_W], sf[j, SF_MU], sf[j, SF_L1], sf[j, SF_L2], sf[j, SF_L3], nx, bound,
            )  # fmt: skip
            sf[j, SF_FX], sf[j, SF_FY], sf[j, SF_MZ] = fx_, fy_, mz_
            step = 2
        else:
            fx, fy, mz = strip_forces(
                sf[k, SF_XI], sf[k, SF_ETA], sf[k, SF_PHI], sf[k, SF_L], sf[k, SF_Q],
                sf[k, SF_W], sf[k, SF_MU], sf[k, SF_L1], sf[k, SF_L2], sf[k, SF_L3], nx, bound,
            )  # fmt: skip
            step = 1
        sf[k, SF_FX], sf[k, SF_FY], sf[k, SF_MZ] = fx, fy, mz
        k += step


@jit
def strip_field(xi, eta, phi, L, q, width, mu, L1, L2, L3, nx, bound, x, p, px, py, slip):
    """:func:`strip_forces` with the traction field, for plots: element centres ``x`` [m]
    (from the strip centre), pressure ``p``, tractions ``px, py`` [Pa] and ``slip`` (1 on the
    traction bound), arrays of nx. Returns (Fx, Fy, Mz) as :func:`strip_forces`."""
    k1 = xi / L1
    k2 = eta / L2
    k3 = phi / L3
    dx = 2.0 * L / nx
    c = mu * 3.0 * math.pi * q / 8.0 if bound == PARABOLIC else mu * q
    tx = ty = sx = sy = sxy = 0.0
    h = 0.5 * dx
    xc = L - h
    xmid = L - 0.5 * h
    for i in range(nx):
        tx -= h * k1
        ty -= h * (k2 + k3 * xmid)
        t = 1.0 - (2.0 * i + 1.0) / nx
        u = 1.0 - t * t
        g = c * u if bound == PARABOLIC else c * math.sqrt(u)
        tt = tx * tx + ty * ty
        slip[i] = 0
        if tt > g * g:
            sc = g / math.sqrt(tt)
            tx *= sc
            ty *= sc
            slip[i] = 1
        x[i] = xc
        p[i] = q * math.sqrt(u)
        px[i] = tx
        py[i] = ty
        sx += tx
        sy += ty
        sxy += xc * ty
        h = dx
        xmid = xc - 0.5 * dx
        xc -= dx
    dA = dx * width
    return sx * dA, sy * dA, sxy * dA
