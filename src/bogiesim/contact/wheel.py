"""The contact of one wheel at one pose: Python face of ``_wheel_contact_kernel.wheel_contact``.

For the ``contact`` command and the tests: the wheel's contact pieces (patches, or their parts
on either side of the flange/tread split) with their forces, the wheel's total force on the
rail, and (strip models) every strip; the vertical position at which the wheel carries a
given vertical force. The dynamics call the kernel directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields as fc
from bogiesim.contact._search_kernel import rigid_pose
from bogiesim.contact._strips_kernel import MAXSTRIPS, NS
from bogiesim.contact.assembly import WheelsetContactGeometry
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.tables import contact_tables


@dataclass(frozen=True)
class ContactPiece:
    """One contact piece of a wheel (SI units; forces of the rail on the wheel).

    ``normal_force`` along the piece's normal, ``long_force``/``lat_force`` its creep force
    along the contact-plane axes t1 (rolling) and t2 = n x t1 (Kalker's convention, as
    CONTACT's FX, FS), ``spin_moment`` about its reference point (the load centroid),
    creepages at that point, ``approach`` its largest overlap of the undeformed surfaces.
    """

    region: str
    normal_force: float
    long_force: float
    lat_force: float
    spin_moment: float
    p_max: float
    area: float
    contact_angle: float
    wheel_s: float
    rail_u: float
    creep_long: float
    creep_lat: float
    creep_spin: float
    approach: float


@dataclass(frozen=True)
class StripDetails:
    """Every strip of a strip model: kernel rows (``_strips_kernel``), damped loads [N/m],
    state (``_wheel_contact_kernel.ST_*``) and equivalent ellipses (a, b [m], load [N])."""

    rows: np.ndarray
    load: np.ndarray
    state: np.ndarray
    ellipse: np.ndarray  # (n, 3): a, b, load


@dataclass(frozen=True)
class WheelContact:
    """The contact of one wheel: its pieces, its total force on the rail in track axes
    (``Y`` lateral, + toward the field side; ``Q`` vertical, + down: the result files'
    signs), and the strips of a strip model (None for Hertz)."""

    pieces: list[ContactPiece]
    Y: float
    Q: float
    strips: StripDetails | None
    buf: np.ndarray
    out: np.ndarray


class _Kernel:
    """The kernel's arguments for one wheel of a geometry."""

    def __init__(self, geom: WheelsetContactGeometry, side: str, cpar: np.ndarray):
        self.wheel, self.rail, self.wr = geom.pair(side)
        self.side = side
        self.cpar = np.ascontiguousarray(cpar, dtype=float)
        self.tables = contact_tables(self.cpar)
        self.ktable = kalker_table()
        self.creep_p = np.array([model_parameters("fastsim")] * 2)

    def args(self, y, z, roll, yaw, spin, flange_spin, speed):
        return (
            self.wheel, self.rail, self.wr, 0.0, y, z, roll, yaw, 0.0, 0.0, 0.0, 0.0, 0.0,
            spin, flange_spin, speed, 0.0, self.cpar, self.tables, self.ktable, self.creep_p,
        )  # fmt: skip


def _check(**values: float) -> None:
    for name, v in values.items():
        if not math.isfinite(v):
            raise ValueError(f"{name} must be finite, got {v!r}")


def wheel_contact_at(
    geom: WheelsetContactGeometry,
    side: str,
    y: float,
    z: float,
    roll: float,
    yaw: float,
    *,
    cpar: np.ndarray,
    spin: float,
    speed: float,
    flange_spin: float | None = None,
) -> WheelContact:
    """The contact of one wheel of a wheelset at rest in the moving track frame.

    Pose [m, m, rad, rad] as ``bogiesim.contact.geometry.contact_points``; ``spin`` the
    wheel's spin rate [rad/s] (positive rolling forward; ``flange_spin`` a free flange
    ring's, default the same), ``speed`` the rolling speed V [m/s] > 0; ``cpar`` the contact
    parameters (``bogiesim.contact.parameters.contact_parameters``).
    """
    _check(y=y, z=z, roll=roll, yaw=yaw, spin=spin)
    if not (speed > 0.0 and math.isfinite(speed)):
        raise ValueError(f"speed must be positive and finite [m/s], got {speed!r}")
    k = _Kernel(geom, side, cpar)
    fs = spin if flange_spin is None else flange_spin
    args = k.args(y, z, roll, yaw, spin, fs, speed)
    buf = np.zeros((fc.MAXPTS, fc.NFIELDS))
    out = np.zeros((fc.MAXPTS, W.NK))
    n = W.wheel_contact(*args, buf, out)
    buf, out = buf[:n].copy(), out[:n].copy()
    pieces = []
    for b, o in zip(buf, out, strict=True):
        if o[W.K_ACTIVE] == 0.0:
            continue
        pieces.append(
            ContactPiece(
                region="flange" if b[fc.F_REGION] == fc.REGION_FLANGE else "tread",
                normal_force=float(o[W.K_N]),
                long_force=float(o[W.K_FX]),
                lat_force=float(o[W.K_FY]),
                spin_moment=float(o[W.K_MZ]),
                p_max=float(o[W.K_PMAX]),
                area=float(o[W.K_AREA]),
                contact_angle=float(b[fc.F_GAMMA]),
                wheel_s=float(b[fc.F_S]),
                rail_u=float(b[fc.F_U]),
                creep_long=float(o[W.K_XI]),
                creep_lat=float(o[W.K_ETA]),
                creep_spin=float(o[W.K_PHI]),
                approach=float(b[fc.F_PEN]),
            )  # fmt: skip
        )
    act = out[:, W.K_ACTIVE] > 0.0
    sign = 1.0 if side == "right" else -1.0
    Y = float(-sign * out[act, W.K_FCY].sum())
    Q = float(-out[act, W.K_FCZ].sum())
    strips = None
    if int(k.cpar[fc.CP_NORMAL]) != fc.NORMAL_HERTZ:
        rows = np.zeros((MAXSTRIPS, NS))
        Qd = np.zeros(MAXSTRIPS)
        st = np.zeros((MAXSTRIPS, W.NST))
        ell = np.zeros((3, MAXSTRIPS))
        m, _tg = W.strip_state(*args, rows, Qd, st, ell[0], ell[1], ell[2])
        strips = StripDetails(rows[:m].copy(), Qd[:m].copy(), st[:m].copy(), ell[:, :m].T.copy())
    return WheelContact(pieces, Y, Q, strips, buf, out)


def rigid_position(geom: WheelsetContactGeometry, y: float, yaw: float) -> tuple[float, float]:
    """Vertical position and roll [m, rad] at which both wheels just touch (rigid contact)."""
    _check(y=y, yaw=yaw)
    wl, rl, wrl = geom.pair("left")
    wr_, rr, wrr = geom.pair("right")
    z, roll, ok = rigid_pose(wl, rl, wrl, wr_, rr, wrr, y, yaw, 1e-12, 200)
    if not ok:
        raise ValueError(f"no rigid contact position at y = {y * 1e3:g} mm, yaw {yaw * 1e3:g} mrad")
    return z, roll


def position_for_load(
    geom: WheelsetContactGeometry,
    side: str,
    y: float,
    roll: float,
    yaw: float,
    fz: float,
    *,
    cpar: np.ndarray,
    spin: float,
    speed: float,
) -> float:
    """Vertical position z [m] at which the wheel's vertical force on the rail is ``fz`` [N].

    Starts from the wheel just touching (its smallest gap closed) and lowers it until the
    force passes fz, then Brent's method (the vertical force grows with z)."""
    if not (fz > 0.0 and math.isfinite(fz)):
        raise ValueError(f"the vertical force must be positive [N], got {fz!r}")
    from bogiesim.contact.geometry import contact_points

    pts = contact_points(geom, side, y, 0.0, roll, yaw, include_open=True)
    if not pts:
        raise ValueError(f"the {side} wheel does not lie over its rail at y = {y * 1e3:g} mm")
    z0 = min(p.gap for p in pts)

    def excess(z: float) -> float:
        return wheel_contact_at(geom, side, y, z, roll, yaw, cpar=cpar, spin=spin,
                                speed=speed).Q - fz  # fmt: skip

    hi = z0 + 1e-5
    for _ in range(60):
        if excess(hi) > 0.0:
            break
        hi += 2.0 * (hi - z0)
    else:
        raise ValueError(f"the {side} wheel cannot carry {fz:g} N at y = {y * 1e3:g} mm")
    return brentq(excess, z0 - 1e-6, hi, xtol=1e-14)
