"""Every column and parameter slot of the kernels' plain arrays has a place of its own.

The kernels pass records and parameters as plain arrays indexed by module constants
(docs/architecture.md). Two names on one index silently overwrite each other: a wrong
semi-axis, a parameter read from another's slot. Each family of constants must be distinct
and fit its array.
"""

from __future__ import annotations

import pytest

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields
from bogiesim.experiments import _rig_kernel as RK
from bogiesim.simulation import _rhs_kernel as K

#: a family's block of contact parameters (``cpar``, the CP_* family of contact.fields): its
#: first slot's name; the block's slots are named by CP_*, and a name pointing into the
#: block (``P_MU_FLANGE = P_CONTACT + CP_MU_FLANGE``) is an alias of one of them
CONTACT_BLOCK = {(K, "P_"): "P_CONTACT", (RK, "R_"): "R_CONTACT"}
#: families whose every name is the first of a 3-vector (the frame-to-frame transformation:
#: offset, rotation and their rates)
VECTORS = {(K, "R_")}
CP_SLOTS = {v for k, v in vars(fields).items() if k.startswith("CP_") and isinstance(v, int)}

FAMILIES = [
    (W, "K_", "NK"),
    (fields, "F_", "NFIELDS"),
    (fields, "WR_", "NWR"),
    (fields, "CP_", "NCP"),
    (K, "P_", "NPAR"),
    (K, "C_", "NC"),
    (K, "W_", "NW"),
    (K, "S_", "NS"),
    (K, "G_", "NG"),
    (K, "B_", "NB"),
    (K, "T_", "NT"),
    (K, "R_", "NR"),
    (RK, "R_", "NR"),
]


@pytest.mark.parametrize("module,prefix,size", FAMILIES, ids=lambda x: getattr(x, "__name__", x))
def test_constants_are_distinct_slots_of_their_array(module, prefix, size):
    values = {
        name: value
        for name, value in vars(module).items()
        if name.startswith(prefix) and name.isupper() and isinstance(value, int)
    }
    n = getattr(module, size)
    slots = sorted(values.values())
    if (module, prefix) in CONTACT_BLOCK:  # the block's slots: one per contact parameter
        first = values[CONTACT_BLOCK[module, prefix]]
        block = range(first, first + fields.NCP)
        aliases = {name: v for name, v in values.items() if v in block and v != first}
        assert all(v - first in CP_SLOTS for v in aliases.values()), aliases
        slots = sorted([v for v in slots if v not in block] + list(block))
    if (module, prefix) in VECTORS:
        slots = sorted(v + i for v in slots for i in range(3))
    assert len(values) >= 3
    assert slots == sorted(set(slots)), values
    assert all(0 <= v < n for v in slots), (values, n)
    assert slots == list(range(n)), (slots, n)  # dense: no slot without its name
