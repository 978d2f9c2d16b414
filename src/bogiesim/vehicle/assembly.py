"""A vehicle topology and a wheel design into the tables the right-hand side reads.

:func:`assemble_vehicle` turns the named bodies and elements of a
:class:`~bogiesim.vehicle.topology.VehicleTopology` into the structured arrays of
:mod:`bogiesim.vehicle.fields` (one per table; names become row indices), plus the state
layout and the name -> row maps, once, before a run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bogiesim.vehicle.bogie import (
    StateLayout,
    WheelDesign,
    layout_of,
    ring_table,
    spin_inertias,
    spin_map,
)
from bogiesim.vehicle.fields import (
    BODY_DTYPE,
    BODY_KINDS,
    CONTACT_DTYPE,
    DOFS,
    LAWS,
    SPIN_DTYPE,
    SPRING_DTYPE,
    TABLE_DTYPE,
)
from bogiesim.vehicle.topology import VehicleTopology


@dataclass(frozen=True)
class RingBearing:
    """Bearing of a free flange ring: friction coefficient [-], mean diameter [m], seal
    drag [N m], regularisation speed [rad/s] (scenario keys ``vehicle.flange_bearing_*``)."""

    mu: float
    diameter: float
    drag: float
    slip: float


@dataclass
class VehicleArrays:
    """The kernel's tables of one vehicle and wheel design, with the maps back to names."""

    bodies: np.ndarray
    springs: np.ndarray
    contacts: np.ndarray
    spins: np.ndarray
    tables: np.ndarray
    layout: StateLayout
    body_rows: dict[str, int]
    spring_names: tuple[str, ...]


def assemble_vehicle(
    topology: VehicleTopology, design: WheelDesign, ring_inertia: float, bearing: RingBearing
) -> VehicleArrays:
    """The tables of ``topology`` with the spin bodies of ``design``.

    ``ring_inertia`` [kg m²]: spin inertia of a free flange ring (taken out of its wheel's).
    Raises ValueError naming an element whose bodies do not exist or that joins a body to
    itself.
    """
    layout = layout_of(design, topology.bodies, topology.wheelsets)
    rows = {b.name: i for i, b in enumerate(topology.bodies)}
    bodies = np.zeros(len(topology.bodies), dtype=BODY_DTYPE)
    q = 0
    for i, b in enumerate(topology.bodies):
        bodies["kind"][i] = BODY_KINDS[b.kind]
        bodies["mass"][i] = b.mass
        bodies["inertia"][i] = b.inertia
        bodies["frame_x"][i] = b.frame_x
        bodies["cg"][i] = b.cg
        for j, dof in enumerate(DOFS):
            if dof in b.dofs:
                bodies["dof"][i, j] = q
                q += 1
            else:
                bodies["dof"][i, j] = -1
    assert q == layout.nq  # the layout and the table count the same dofs

    springs = np.zeros(len(topology.springs), dtype=SPRING_DTYPE)
    table_rows: list[tuple[float, float]] = []
    for j, sp in enumerate(topology.springs):
        for end in (sp.a, sp.b):
            if end not in rows:
                raise ValueError(
                    f"element {sp.name!r}: body {end!r} unknown; valid: {', '.join(rows)}"
                )
        if sp.a == sp.b:
            raise ValueError(f"element {sp.name!r} joins {sp.a!r} to itself")
        a, b = topology.body(sp.a), topology.body(sp.b)
        springs["a"][j] = rows[sp.a]
        springs["b"][j] = rows[sp.b]
        springs["arm_a"][j] = _arm(sp.point, a)
        springs["arm_b"][j] = _arm(sp.point, b)
        springs["k"][j] = sp.k
        springs["c"][j] = sp.c
        springs["preload"][j] = sp.preload
        springs["follows"][j] = 1 if sp.follows else 0
        springs["carried"][j] = sp.carried
        springs["kr"][j] = sp.kr
        springs["cr"][j] = sp.cr
        springs["law"][j] = LAWS[sp.law]
        springs["blow_off"][j] = sp.blow_off
        springs["table_axis"][j] = sp.table_axis
        if sp.law == "blow_off" and not sp.blow_off > 0.0:
            raise ValueError(f"element {sp.name!r}: law blow_off needs a blow-off force > 0")
        if sp.table is not None:
            springs["table_start"][j] = len(table_rows)
            springs["table_len"][j] = len(sp.table[0])
            table_rows += list(zip(*sp.table, strict=True))
    tables = np.zeros(max(1, len(table_rows)), dtype=TABLE_DTYPE)
    for i, (d, f) in enumerate(table_rows):
        tables["deflection"][i] = d
        tables["force"][i] = f

    nparts = len(layout.parts)
    smap = spin_map(design)
    contacts = np.zeros(len(topology.wheelsets), dtype=CONTACT_DTYPE)
    inertia = spin_inertias(design, topology.spin_inertia, ring_inertia)
    spins = np.zeros(len(topology.wheelsets) * nparts, dtype=SPIN_DTYPE)
    for iw, name in enumerate(topology.wheelsets):
        base = iw * nparts
        contacts["body"][iw] = rows[name]
        contacts["spin"][iw] = smap + base
        sl = slice(base, base + nparts)
        spins["inertia"][sl] = inertia
        spins["body"][sl] = rows[name]
        spins["rides_on"][sl] = -1
        for ring, tread, side in ring_table(design):
            k = base + ring
            spins["rides_on"][k] = base + tread
            spins["contact"][k] = iw
            spins["side"][k] = side
            spins["bearing_mu"][k] = bearing.mu
            spins["bearing_d"][k] = bearing.diameter
            spins["bearing_drag"][k] = bearing.drag
            spins["bearing_slip"][k] = bearing.slip
    return VehicleArrays(
        bodies=bodies, springs=springs, contacts=contacts, spins=spins, tables=tables,
        layout=layout, body_rows=rows, spring_names=tuple(s.name for s in topology.springs),
    )  # fmt: skip


def _arm(point, body) -> tuple[float, float, float]:
    """The point (vehicle coordinates) from the body's centre of mass, in its frame [m]."""
    return (point[0] - body.frame_x - body.cg[0], point[1] - body.cg[1], point[2] - body.cg[2])
