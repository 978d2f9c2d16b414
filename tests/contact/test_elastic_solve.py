"""The coupled strip solve (elastic_strips) converges to one solution whatever its start.

``solve_strips`` starts its semi-smooth Newton iteration from the local model's loads,
``solve_strips_line_start`` from a share of each strip's own line-contact load (the start it
had until 2026-12-15). Oracle: the complementarity problem of the strips (u_j = d_j where
Q_j > 0, u_j >= d_j where Q_j = 0; ``_strips_kernel`` module docstring) has one solution, so
both must satisfy it to the solver's tolerance ``_TOL_U`` and agree with each other.
"""

from __future__ import annotations

import numpy as np
import pytest

from bogiesim.contact import _strips_kernel as SK
from bogiesim.contact import fields as fc
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.hertz import effective_modulus
from bogiesim.contact.parameters import DYNAMICS_DS0, DYNAMICS_WFINE, contact_parameters
from bogiesim.contact.strips import DEFAULT_DS0, DEFAULT_WFINE, strip_tables
from bogiesim.contact.wheel import position_for_load, rigid_position

ESTAR = effective_modulus(210e9, 0.28)
#: S1002 right wheel on UIC60 1:40 at 65 kN (the contact_strips benchmark's poses): centred,
#: on the tread, at the flange root, on the flange with 15 mrad of yaw; (y [m], yaw [rad])
POSES = {"centred": (0.0, 0.0), "tread": (3e-3, 7.2e-3), "root": (5.6e-3, 0.0),
         "flange": (6.6e-3, 15e-3)}  # fmt: skip
GRIDS = {"dynamics": (DYNAMICS_DS0, DYNAMICS_WFINE), "default": (DEFAULT_DS0, DEFAULT_WFINE)}


@pytest.fixture(scope="module")
def geom():
    return build_contact_geometry("S1002", "UIC60")


def _rows(geom, pose, grid):
    """The strips in overlap at a pose pressed to 65 kN with the elastic strips."""
    y, yaw = POSES[pose]
    roll = rigid_position(geom, y, yaw)[1]
    cpar = contact_parameters(mu_tread=0.3, mu_flange=0.3, normal="elastic_strips")
    z = position_for_load(geom, "right", y, roll, yaw, 65e3, cpar=cpar, spin=43.5, speed=20.0)
    wheel, rail, wr = geom.pair("right")
    rows = np.zeros((SK.MAXSTRIPS, SK.NS))
    n = SK.strip_geometry(wheel, rail, wr, y, z, roll, yaw, *GRIDS[grid], strip_tables(), rows)[0]
    assert n > 0
    return rows, n


def _assert_complementarity(rows):
    """Loaded strips: displacement = overlap to _TOL_U; unloaded: displacement >= overlap (the
    solver's stopping rule with Q = 0: Q > E* (u - d) is false)."""
    res = rows[:, SK.S_U] - rows[:, fc.F_PEN]
    on = rows[:, SK.S_Q] > 0.0
    assert on.any()
    assert np.abs(res[on]).max() <= SK._TOL_U
    assert np.all(res[~on] >= 0.0)


@pytest.mark.parametrize("grid", list(GRIDS))
@pytest.mark.parametrize("pose", list(POSES))
def test_the_coupled_solution_does_not_depend_on_the_start(geom, pose, grid):
    rows, n = _rows(geom, pose, grid)
    local, line = rows[:n].copy(), rows[:n].copy()
    tab = strip_tables()
    it_local = SK.solve_strips(local, n, ESTAR, tab)
    it_line = SK.solve_strips_line_start(line, n, ESTAR, tab)
    assert it_local < SK._MAXIT and it_line < SK._MAXIT  # both converged
    _assert_complementarity(local)
    _assert_complementarity(line)
    q_local, q_line = local[:, SK.S_Q], line[:, SK.S_Q]
    # two points within the residual tolerance of one solution: the loads differ by at most
    # 2.1e-6 of the largest strip load on 1856 wheel poses of curve_R250 (the alternating
    # load mode across the strips is the least compliant, so a 1e-11 m residual leaves tens
    # of N/m); 1e-5 is five times that
    assert np.abs(q_local - q_line).max() <= 1e-5 * q_line.max()
    # the normal force sums the loads, the alternating mode cancels: measured <= 6.5e-8
    f_local, f_line = (np.sum(r[:, SK.S_Q] * r[:, SK.S_W]) for r in (local, line))
    assert f_local == pytest.approx(f_line, rel=1e-6)
