"""The elastic-strip normal contact: Python face of :mod:`bogiesim.contact._strips_kernel`.

Non-Hertzian wheel-rail normal contact on strips fixed in the wheel profile: a semi-elliptic
pressure along each strip (Kik & Piotrowski's semi-Hertzian assumption, with the local Hertz
relation between its peak and its length) and the strips' loads from the elastic half-space
coupling between them (docs/contact_mechanics.md, "Elastic strips"). This module builds the
kernel's table once, validates arguments and returns named results; the dynamics calls the
kernels directly through ``bogiesim.contact._wheel_contact_kernel.wheel_contact``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.integrate import quad
from scipy.special import ellipe, ellipk

from bogiesim.contact import _strips_kernel as SK
from bogiesim.contact import fields as fc
from bogiesim.contact.assembly import WheelsetContactGeometry
from bogiesim.contact.hertz import effective_modulus, exact_coefficients

#: default strip grid: cells of DEFAULT_DS0 in the wheel profile coordinate (the strip width
#: on the tread) and strips about DEFAULT_WFINE wide (arc length) on the steep flange root and
#: face. Halving both changes the normal force by at most 1.5 % (elastic strips) and 2.6 %
#: (local model, at the yawed flange) at the poses of tests/contact/test_strips.py
DEFAULT_DS0 = 0.5e-3  # [m]
DEFAULT_WFINE = 0.15e-3  # [m]

#: table size (uniform in t = z / (1 + z) up to T_MAX)
TABLE_SIZE = 4097
T_MAX = 0.998


class StripTables(NamedTuple):
    """Tables of the strip kernels (``_strips_kernel._kernel_pair`` and ``_kappa``).

    ``k1, zk``: K1(z) and z k(z) on a grid uniform in t = z/(1+z) up to T_MAX; ``scale`` =
    (size - 1)/T_MAX, ``z_max`` the last node, ``c_inf`` the constant of the asymptote
    K1 = ln z + c_inf + 1/(16 z^2). ``kappa``: kappa sqrt(1 - t) of the Hertz ellipse on a grid
    uniform in t = r/(1 + r) (r = B/A), t in [0, KAPPA_TMAX]; ``kscale`` = (size - 1)/KAPPA_TMAX;
    ``eps, slo``: 1/beta1 and 1/alpha1 of the same ellipse on the same grid
    (:func:`hertz_shape_factors`).
    """

    scale: float
    z_max: float
    c_inf: float
    k1: np.ndarray
    zk: np.ndarray
    kscale: float
    kappa: np.ndarray
    eps: np.ndarray
    slo: np.ndarray


class LocalStripTables(NamedTuple):
    """The fields of :class:`StripTables` that kik_piotrowski's strips read (the Hertz
    ellipse's kappa and shape factors, ``_strips_kernel._kappa`` and ``_shape_factors``);
    the elastic strips' half-space kernels are left out, so that a kik_piotrowski run does
    not compile the elastic strips (``_wheel_contact_kernel.strip_normal_loads``)."""

    kscale: float
    kappa: np.ndarray
    eps: np.ndarray
    slo: np.ndarray


#: kappa table: r = B/A up to 1e4 (the Hertz table's range)
KAPPA_SIZE = 2049
KAPPA_TMAX = 1e4 / (1.0 + 1e4)


def hertz_kappa(ratio: float) -> float:
    """kappa = p0 / (a A E*) of the Hertz ellipse with B/A = ``ratio`` >= 0 (1 for 0).

    Independent of the load and E*: with A = 1, p0 / (a E*) from Johnson (1985) ch. 4
    (:func:`bogiesim.contact.hertz.exact_coefficients`). For a circle 4/pi, for the line contact
    (ratio -> 0) 1 (two-dimensional Hertz: p0 = a E* / (2R) = a A E*).
    """
    if ratio <= 0.0:
        return 1.0
    g, m, n, r = exact_coefficients(max(ratio, 1.0 / ratio))
    # semi-axes for N with c = (3N / (4 E* (A + B)))^(1/3): major m c, minor n c;
    # p0 = 3 N / (2 pi a b), a along x (the major axis when A < B, i.e. ratio > 1)
    A, B = 1.0, ratio
    N = 1.0
    c = (3.0 * N / (4.0 * (A + B))) ** (1.0 / 3.0)  # with E* = 1
    a, b = (m * c, n * c) if A <= B else (n * c, m * c)
    p0 = 3.0 * N / (2.0 * math.pi * a * b)
    return p0 / (a * A)


def line_kernel(z: np.ndarray) -> np.ndarray:
    """k(z) = (2/π) ∫_{-1}^{1} √(1-t²)/√(t²+z²) dt = (4/π) (K(m) - E(m)) √(1+z²), m = 1/(1+z²).

    The displacement at lateral distance z·L on the centre line of a semi-elliptic line load
    Q (half-length L along x), times π E* L / Q (Boussinesq; complete elliptic integrals of
    the parameter m). k ~ 1/z far away, (4/π)(ln(4/z) - 1) near the line.
    """
    z = np.abs(np.asarray(z, dtype=float))
    small = z < 1e-6  # 1/(1+z^2) rounds to 1 there: the expansion, exact to O(z^2 ln z)
    zz = np.where(small, 1.0, z)
    m = 1.0 / (1.0 + zz * zz)
    with np.errstate(divide="ignore"):
        near = 4.0 / math.pi * (np.log(4.0 / np.where(small, z, 1.0)) - 1.0)
    return np.where(small, near, 4.0 / math.pi * (ellipk(m) - ellipe(m)) * np.sqrt(1.0 + zz * zz))


def hertz_shape_factors(ratio: float) -> tuple[float, float]:
    """(1/beta1, 1/alpha1) of the Hertz ellipse with B/A = ``ratio`` > 0 (line limit (1, 0)).

    alpha1 = delta / (A a^2) and beta1 = delta / (B b^2) (Sichani, Enblom & Berg, Vehicle
    System Dynamics 52 (2014) 1752-1770, their shape-correction factors 1 + alpha, 1 + beta):
    B b^2 / delta and A a^2 / delta, from Johnson (1985) ch. 4 (independent of the load).
    """
    if ratio <= 0.0:
        return 1.0, 0.0
    g, m, n, r = exact_coefficients(max(ratio, 1.0 / ratio))
    A, B = 1.0, ratio
    c = (3.0 / (4.0 * (A + B))) ** (1.0 / 3.0)  # N = 1, E* = 1
    a, b = (m * c, n * c) if A <= B else (n * c, m * c)
    delta = r * (3.0 / 4.0) ** (2.0 / 3.0) * (A + B) ** (1.0 / 3.0)
    return B * b * b / delta, A * a * a / delta


@functools.lru_cache(maxsize=1)
def strip_tables(size: int = TABLE_SIZE) -> StripTables:
    """Build (once) the tables used by the strip kernels."""
    t = np.linspace(0.0, T_MAX, size)
    z = t / (1.0 - t)
    k1 = np.zeros(size)
    for i in range(1, size):
        # k is log-singular at 0 (integrable); quad per interval
        k1[i] = k1[i - 1] + quad(lambda x: float(line_kernel(x)), z[i - 1], z[i], limit=100)[0]
    zk = np.zeros(size)
    zk[1:] = z[1:] * line_kernel(z[1:])
    c_inf = k1[-1] - math.log(z[-1]) - 1.0 / (16.0 * z[-1] ** 2)
    tk = np.linspace(0.0, KAPPA_TMAX, KAPPA_SIZE)
    kap = np.array([hertz_kappa(x / (1.0 - x)) * math.sqrt(1.0 - x) for x in tk])
    shape = np.array([hertz_shape_factors(x / (1.0 - x)) for x in tk])
    return StripTables(
        float((size - 1) / T_MAX), float(z[-1]), float(c_inf), np.ascontiguousarray(k1),
        np.ascontiguousarray(zk), float((KAPPA_SIZE - 1) / KAPPA_TMAX), np.ascontiguousarray(kap),
        np.ascontiguousarray(shape[:, 0]), np.ascontiguousarray(shape[:, 1]),
    )  # fmt: skip


def local_strip_tables() -> LocalStripTables:
    """kik_piotrowski's part of :func:`strip_tables` (the same arrays, not copies)."""
    t = strip_tables()
    return LocalStripTables(t.kscale, t.kappa, t.eps, t.slo)


@dataclass(frozen=True)
class StripNormalContact:
    """The elastic-strip normal contact of one wheel at one pose (SI units).

    Per strip in overlap (ordered by wheel profile coordinate): ``s`` [m], ``width`` (arc
    length) [m], ``overlap`` (normal, undeformed) [m], ``A``, ``B`` [1/m], ``kappa`` [-],
    ``load`` Q [N/m], ``half_length`` L [m], ``peak`` pressure q [Pa], ``rows`` the kernel's
    rows (columns ``bogiesim.contact.fields.F_*`` then ``_strips_kernel.S_*``).
    """

    rows: np.ndarray
    tread_gap: float
    iterations: int

    @property
    def s(self) -> np.ndarray:
        return self.rows[:, fc.F_S]

    @property
    def width(self) -> np.ndarray:
        return self.rows[:, SK.S_W]

    @property
    def overlap(self) -> np.ndarray:
        return self.rows[:, fc.F_PEN]

    @property
    def load(self) -> np.ndarray:
        return self.rows[:, SK.S_Q]

    @property
    def half_length(self) -> np.ndarray:
        return self.rows[:, SK.S_L]

    @property
    def peak(self) -> np.ndarray:
        """Peak pressure of each strip q = 2 Q / (π L) [Pa] (0 where unloaded)."""
        L = self.half_length
        out = np.zeros_like(L)
        on = L > 0.0
        out[on] = 2.0 * self.load[on] / (math.pi * L[on])
        return out

    @property
    def normal_force(self) -> float:
        """Sum of the strip loads times their widths [N] (scalar sum, each along its normal)."""
        return float(np.sum(self.load * self.width))

    @property
    def area(self) -> float:
        """Contact area Σ 2 L w [m²]."""
        return float(np.sum(2.0 * self.half_length * self.width))

    @property
    def p_max(self) -> float:
        """Largest strip peak pressure [Pa]."""
        return float(self.peak.max()) if self.rows.shape[0] else 0.0


def check_strip_grid(ds0: float, wfine: float) -> None:
    """ValueError naming the bad strip-grid value (cell ds0, fine width wfine [m])."""
    if not (1e-5 <= ds0 <= 5e-3 and math.isfinite(ds0)):
        raise ValueError(f"strip cell must be in [0.01, 5] mm, got {ds0!r} m")
    if not (1e-5 <= wfine <= ds0 and math.isfinite(wfine)):
        raise ValueError(f"fine strip width must be in [0.01 mm, the cell], got {wfine!r} m")


def strip_normal_contact(
    geom: WheelsetContactGeometry,
    side: str,
    y: float,
    z: float,
    roll: float = 0.0,
    yaw: float = 0.0,
    *,
    model: str = "elastic_strips",
    ds0: float = DEFAULT_DS0,
    wfine: float = DEFAULT_WFINE,
    E: float = 210e9,
    nu: float = 0.28,
) -> StripNormalContact:
    """Elastic-strip normal contact of one wheel for a wheelset pose [m, m, rad, rad].

    ``z`` is the downward displacement of the axle centre from its nominal height r0 above
    the rail top (displacement control: the overlap of the undeformed surfaces follows from
    the pose). Returns every strip in overlap with its load (zero where the surfaces overlap
    but the elastic deformation of its neighbours lifts it off).
    """
    from bogiesim.contact.geometry import _check_pose

    _check_pose(y=y, z=z, roll=roll, yaw=yaw)
    check_strip_grid(ds0, wfine)
    wheel, rail, wr = geom.pair(side)
    estar = effective_modulus(E, nu)
    rows = np.zeros((SK.MAXSTRIPS, SK.NS))
    tab = strip_tables()
    n, tread_gap = SK.strip_geometry(wheel, rail, wr, y, z, roll, yaw, ds0, wfine, tab, rows)
    if model == "elastic_strips":
        it = SK.solve_strips(rows, n, estar, tab)
    elif model == "kik_piotrowski":
        it = SK.local_strips(rows, n, estar, tab)
    else:
        raise ValueError(f"unknown strip model {model!r}: elastic_strips or kik_piotrowski")
    return StripNormalContact(rows[:n].copy(), float(tread_gap), int(it))


def strip_creep_forces(
    contact: StripNormalContact,
    creepages: np.ndarray,
    mu: float,
    *,
    G: float = 82e9,
    nu: float = 0.28,
    nx: int = 20,
    params: dict | None = None,
) -> np.ndarray:
    """FASTSIM along every loaded strip of ``contact`` for given strip creepages.

    ``creepages[j] = (xi, eta, phi)`` [-, -, 1/m] at strip j's centre in its contact-plane axes
    (Kalker's convention, as ``bogiesim.contact.creep``); ``params`` the FASTSIM parameters
    (``bogiesim.contact.creep.MODEL_PARAMETERS['fastsim']``). Returns ``forces[j] = (Fx, Fy,
    Mz)`` [N, N, N m] of the rail on the wheel at each strip, Mz about the strip's centre. The
    flexibilities come from each strip's equivalent ellipse
    (``_wheel_contact_kernel._equivalent_ellipses``).
    """
    from bogiesim.contact._wheel_contact_kernel import strips_creep_forces
    from bogiesim.contact.creep import model_parameters
    from bogiesim.contact.kalker import kalker_table

    n = contact.rows.shape[0]
    creep = np.ascontiguousarray(creepages, dtype=float).reshape(n, 3)
    if not np.all(np.isfinite(creep)):
        raise ValueError("creepages must be finite")
    if not (0.0 < mu < 2.0):
        raise ValueError(f"mu must be in (0, 2), got {mu!r}")
    p = model_parameters("fastsim", params)
    forces = np.zeros((n, 3))
    strips_creep_forces(contact.rows, n, creep, mu, G, nu, p, kalker_table(), int(nx), forces)
    return forces
