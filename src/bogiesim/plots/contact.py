"""Figure of the contact command: the pressure of every patch of one wheel, adhesion and slip."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import cm, colors  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from bogiesim.contact import _fastsim_kernel as FK  # noqa: E402
from bogiesim.contact import _wheel_contact_kernel as W  # noqa: E402
from bogiesim.contact import fields as fc  # noqa: E402
from bogiesim.contact._kalker_kernel import kalker_coefficients  # noqa: E402
from bogiesim.contact._strips_kernel import S_L, S_W  # noqa: E402
from bogiesim.contact.creep import fastsim, model_parameters  # noqa: E402
from bogiesim.contact.kalker import kalker_table  # noqa: E402


def _strip_cells(contact, cpar, nx):
    """(x [m], s [m], dx, ds, p [Pa], slip) of every element of every loaded strip."""
    s_ = contact.strips
    rows, Qd, st, ell = s_.rows, s_.load, s_.state, s_.ellipse
    p_fast = model_parameters("fastsim")
    kt = kalker_table()
    cells = []
    sv = rows[:, fc.F_S]
    # each strip drawn over its share of s: half-way to its neighbours (at most its width)
    gaps = np.diff(sv) if sv.size > 1 else np.array([rows[0, S_W]])
    for j in range(rows.shape[0]):
        L, Q = rows[j, S_L], Qd[j]
        if not (L > 0.0 and Q > 0.0):
            continue
        reg = int(st[j, W.ST_REGION])
        mu = cpar[fc.CP_MU_TREAD] if reg == 0 else cpar[fc.CP_MU_FLANGE]
        a, b, neq = ell[j]
        c11, c22, c23, _ = kalker_coefficients(a, b, cpar[fc.CP_NU], kt)
        k = p_fast[1]
        xi, eta, phi = st[j, W.ST_XI], st[j, W.ST_ETA], st[j, W.ST_PHI]
        L1, L2, L3 = FK.flexibilities(xi, eta, phi, a, b, neq, mu, cpar[fc.CP_GMOD], k * c11,
                                      k * c22, k * c23, int(p_fast[2]))  # fmt: skip
        x, p, px, py = (np.zeros(nx) for _ in range(4))
        slip = np.zeros(nx, dtype=np.int64)
        q = 2.0 * Q / (np.pi * L)
        FK.strip_field(xi, eta, phi, L, q, rows[j, S_W], mu, L1, L2, L3, nx, int(p_fast[0]), x,
                       p, px, py, slip)  # fmt: skip
        near = [g for g in (gaps[j - 1] if j > 0 else None, gaps[j] if j < gaps.size else None)
                if g is not None]  # fmt: skip
        ds = min(rows[j, S_W], min(near)) if near else rows[j, S_W]
        for i in range(nx):
            cells.append((rows[j, fc.F_X] + x[i], rows[j, fc.F_S], 2 * L / nx, ds, p[i], slip[i]))
    return np.array(cells) if cells else np.zeros((0, 6))


def _hertz_cells(contact, cpar, nx):
    """The same cells for the Hertz pieces: FASTSIM on each piece's ellipse."""
    cells = []
    for b, o in zip(contact.buf, contact.out, strict=True):
        if o[W.K_ACTIVE] == 0.0:
            continue
        reg = int(b[fc.F_REGION])
        mu = cpar[fc.CP_MU_TREAD] if reg == 0 else cpar[fc.CP_MU_FLANGE]
        a, bb = o[W.K_A], o[W.K_B]
        _f = fastsim(o[W.K_XI], o[W.K_ETA], o[W.K_PHI], a, bb, o[W.K_N], mu,
                     G=cpar[fc.CP_GMOD], nu=cpar[fc.CP_NU], nx=nx, ny=nx, bound="elliptic",
                     return_field=True)  # fmt: skip
        fld = _f[3]
        p0 = 1.5 * o[W.K_N] / (np.pi * a * bb)
        u = 1.0 - (fld.x / a) ** 2 - (fld.y / bb) ** 2
        p = p0 * np.sqrt(np.maximum(u, 0.0))
        # lateral axis t2 points toward the flange on the wheel profile: s decreases along it
        s = b[fc.F_S] - fld.y
        for x_, s_, p_, sl in zip(fld.x.ravel(), s.ravel(), p.ravel(), fld.slip.ravel(),
                                  strict=True):  # fmt: skip
            cells.append((b[fc.F_X] + x_, s_, 2 * a / nx, 2 * bb / nx, p_, sl))
    return np.array(cells) if cells else np.zeros((0, 6))


def plot_patches(contact, cpar: np.ndarray, path: Path, *, title: str = "", nx: int = 20) -> Path:
    """Pressure of every patch of one wheel over the contact plane [mm, MPa]: x along the
    rolling direction (from the wheel centre, + ahead), the lateral position by the wheel
    profile coordinate s; slip elements dotted (FASTSIM, as the kernel computes the forces)."""
    strips = contact.strips is not None
    cells = _strip_cells(contact, cpar, nx) if strips else _hertz_cells(contact, cpar, nx)
    fig, ax = plt.subplots(figsize=(8.0, 6.0), constrained_layout=True)
    if cells.shape[0] == 0:
        ax.text(0.5, 0.5, "no contact", ha="center", va="center", transform=ax.transAxes)
    else:
        pmax = cells[:, 4].max()
        norm = colors.Normalize(0.0, pmax / 1e6)
        cmap = plt.get_cmap("viridis")
        for x, s, dx, ds, p, _slip in cells:
            if p <= 0.0:
                continue
            ax.add_patch(plt.Rectangle(((x - dx / 2) * 1e3, (s - ds / 2) * 1e3), dx * 1e3,
                                       ds * 1e3, color=cmap(norm(p / 1e6)), lw=0))  # fmt: skip
        sl = (cells[:, 5] > 0) & (cells[:, 4] > 0)
        ax.plot(cells[sl, 0] * 1e3, cells[sl, 1] * 1e3, ".", color="tab:red", ms=2.5)
        fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="pressure [MPa]")
        ax.set_xlim((cells[:, 0].min() - cells[:, 2].max()) * 1e3,
                    (cells[:, 0].max() + cells[:, 2].max()) * 1e3)  # fmt: skip
        ax.set_ylim((cells[:, 1].min() - 1e-3) * 1e3, (cells[:, 1].max() + 1e-3) * 1e3)
        handles = [Patch(color=cmap(0.6), label="adhesion"),
                   Patch(color="tab:red", label="slip (dots)")]  # fmt: skip
        ax.legend(handles=handles, loc="upper right")
    ax.set_xlabel("x, rolling direction, from the wheel centre  [mm]")
    ax.set_ylabel("wheel profile coordinate s  [mm]  (flange below)")
    ax.set_title(title, fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
