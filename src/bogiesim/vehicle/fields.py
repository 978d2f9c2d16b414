"""The vehicle as data: the schema of the body and element tables the right-hand side reads.

A vehicle is a set of bodies and the elements that join them, each kind of row held in one
NumPy structured array (one table per type; the numba kernel reads ``springs["k"][j, 1]``).
Every table is declared once here, field by field (name, dtype, shape, unit, meaning): the
dtype of the array, the documentation table (:func:`schema_markdown`, in
``docs/dynamics.md``) and the units of the tables written into result files all come from
these declarations. The integer codes (body kinds, force laws, degrees of freedom) are the
constants below, imported by the kernel.

Frames (``docs/dynamics.md``, "Frames"): every body has a **trajectory frame** that follows
the track centreline at ``s + frame_x`` (s the vehicle reference's distance), turns with the
track's heading and is rolled by its cant; the body's degrees of freedom are its small
displacements and rotations relative to that frame, its centre of mass sits at ``cg`` in it.
Axes x forward, y right, z down (``docs/architecture.md``).

Imports: numpy only (the kernel imports the constants).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# --- degrees of freedom (columns of the pose arrays)
DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
DOF_X, DOF_Y, DOF_Z, DOF_ROLL, DOF_PITCH, DOF_YAW = range(6)

# --- body kinds
KIND_RIGID = 0  # six degrees of freedom (those listed free), no spin
KIND_WHEELSET = 1  # a rigid body whose pitch is its spin bodies' rotation (gyroscopic terms)
KIND_TRACK = 2  # follows the track: no degree of freedom, a fixed pose in its frame
BODY_KINDS = {"rigid": KIND_RIGID, "wheelset": KIND_WHEELSET, "track": KIND_TRACK}

# --- force laws of a spring-damper element
LAW_LINEAR = 0  # F = preload - k u - c v
LAW_BLOW_OFF = 1  # the damping part saturates: -F_b tanh(c v / F_b)
LAW_TABLE = 2  # plus an odd force table on one axis: -sign(u) T(|u|) (bump stop)
LAWS = {"linear": LAW_LINEAR, "blow_off": LAW_BLOW_OFF, "table": LAW_TABLE}


class Field(NamedTuple):
    """One field of a table: name, numpy scalar type, shape (``()`` for a scalar), unit,
    meaning."""

    name: str
    dtype: str
    shape: tuple[int, ...]
    unit: str
    meaning: str


BODY_FIELDS = (
    Field("kind", "i8", (), "-", "rigid 0, wheelset 1 (pitch = spin bodies), track 2 (no DOF)"),
    Field("mass", "f8", (), "kg", "mass"),
    Field("inertia", "f8", (3,), "kg m^2", "roll, pitch, yaw inertia about the centre of mass"),
    Field("frame_x", "f8", (), "m", "trajectory frame at s + frame_x along the track"),
    Field("cg", "f8", (3,), "m", "nominal centre of mass in its frame (z < 0 above the rail)"),
    Field("dof", "i8", (6,), "-", "state index of x, y, z, roll, pitch, yaw; -1 if not free"),
    Field("pose", "f8", (6,), "m, rad", "value of a degree of freedom that is not free"),
)
SPRING_FIELDS = (
    Field("a", "i8", (), "-", "body row: the force F acts on a, -F on b"),
    Field("b", "i8", (), "-", "the other body row"),
    Field("arm_a", "f8", (3,), "m", "attachment point from a's centre of mass, a's frame axes"),
    Field("arm_b", "f8", (3,), "m", "the same point from b's centre of mass, b's frame axes"),
    Field("k", "f8", (3,), "N/m", "stiffness in x, y, z (a's frame axes)"),
    Field("c", "f8", (3,), "N s/m", "damping in x, y, z"),
    Field("preload", "f8", (3,), "N", "force on a at zero deflection"),
    Field(
        "follows",
        "i8",
        (),
        "-",
        "1: preload and carried load act at the attachment point as it turns with each body "
        "(their moment is the gravitational stiffness of a body on preloaded springs); 0: at "
        "the nominal point",
    ),
    Field(
        "carried",
        "f8",
        (3,),
        "kg",
        "share of a track-following b's quasi-static load: F_y += m_y g_y, "
        "F_z += m_z g_z + m_yz g_y (g_y, g_z: gravity minus centripetal in b's frame)",
    ),
    Field("kr", "f8", (3,), "N m/rad", "rotational stiffness about x, y, z (anti-roll bar: x)"),
    Field("cr", "f8", (3,), "N m s/rad", "rotational damping about x, y, z"),
    Field("law", "i8", (), "-", "force law: linear 0, blow_off 1, table 2"),
    Field("blow_off", "f8", (), "N", "blow-off force of the damping (law blow_off)"),
    Field("table_axis", "i8", (), "-", "axis of the force table (law table): x 0, y 1, z 2"),
    Field("table_start", "i8", (), "-", "first row of the force table in the tables array"),
    Field("table_len", "i8", (), "-", "number of rows of the force table"),
)
CONTACT_FIELDS = (
    Field("body", "i8", (), "-", "body row of the wheelset"),
    Field("spin", "i8", (2, 2), "-", "spin body of (side left/right, region tread/flange)"),
)
SPIN_FIELDS = (
    Field("inertia", "f8", (), "kg m^2", "spin inertia about the axle"),
    Field("body", "i8", (), "-", "body row of the wheelset it spins in"),
    Field("rides_on", "i8", (), "-", "a free flange ring: the spin body of its bearing; else -1"),
    Field("contact", "i8", (), "-", "ring: contact row whose flange load loads the bearing"),
    Field("side", "i8", (), "-", "ring: side of that contact (0 left, 1 right)"),
    Field("bearing_mu", "f8", (), "-", "ring bearing friction coefficient"),
    Field("bearing_d", "f8", (), "m", "ring bearing mean diameter"),
    Field("bearing_drag", "f8", (), "N m", "ring bearing seal drag torque"),
    Field("bearing_slip", "f8", (), "rad/s", "regularisation speed of the Coulomb torque"),
)
#: rows of the force-table array ``tables[row]``: deflection [m], force [N]
TABLE_FIELDS = (
    Field("deflection", "f8", (), "m", "deflection (ascending, the first row the clearance)"),
    Field("force", "f8", (), "N", "restoring force magnitude at that deflection"),
)

SCHEMAS = {
    "bodies": BODY_FIELDS,
    "springs": SPRING_FIELDS,
    "contacts": CONTACT_FIELDS,
    "spins": SPIN_FIELDS,
    "tables": TABLE_FIELDS,
}


def dtype_of(fields: tuple[Field, ...]) -> np.dtype:
    """The structured dtype of a table."""
    return np.dtype([(f.name, f.dtype, f.shape) for f in fields])


BODY_DTYPE = dtype_of(BODY_FIELDS)
SPRING_DTYPE = dtype_of(SPRING_FIELDS)
CONTACT_DTYPE = dtype_of(CONTACT_FIELDS)
SPIN_DTYPE = dtype_of(SPIN_FIELDS)
TABLE_DTYPE = dtype_of(TABLE_FIELDS)


def units(table: str) -> dict[str, str]:
    """Field -> unit of a table (the ``units`` of its columns in a result file)."""
    return {f.name: f.unit for f in SCHEMAS[table]}


def schema_markdown() -> str:
    """The tables of the schema in Markdown, as printed in ``docs/dynamics.md``."""
    out = []
    for table, fields in SCHEMAS.items():
        out += [f"`{table}`:", "", "| field | shape | unit | meaning |", "|---|---|---|---|"]
        for f in fields:
            shape = "x".join(map(str, f.shape)) if f.shape else "1"
            out.append(f"| `{f.name}` | {shape} | {f.unit} | {f.meaning} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"
