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

FAMILIES = [
    (W, "K_", "NK"),
    (fields, "F_", "NFIELDS"),
    (fields, "WR_", "NWR"),
    (K, "P_", "NPAR"),
    (K, "C_", "NC"),
    (K, "W_", "NW"),
    (K, "S_", "NS"),
    (K, "G_", "NG"),
    (RK, "R_", "NR"),
    (fields, "CP_", "NCP"),
]

#: parameter vectors that end in an embedded copy of the contact parameters ``cpar``
#: (bogiesim.contact.fields.CP_*, checked as their own family): the constant naming the
#: block's first slot, and the names that point inside it
EMBEDDED_CPAR = {"P_": ("P_CONTACT", {"P_MU_FLANGE"}), "R_": ("R_CONTACT", set())}


@pytest.mark.parametrize("module,prefix,size", FAMILIES, ids=lambda x: getattr(x, "__name__", x))
def test_constants_are_distinct_slots_of_their_array(module, prefix, size):
    values = {
        name: value
        for name, value in vars(module).items()
        if name.startswith(prefix) and name.isupper() and isinstance(value, int)
    }
    n = getattr(module, size)
    if prefix in EMBEDDED_CPAR:
        start, inside = EMBEDDED_CPAR[prefix]
        for name in inside:
            assert fields.NCP > values.pop(name) - values[start] >= 0, name
        # the block takes the last NCP slots; its first slot carries the block's name
        assert n == values[start] + fields.NCP
        n = values[start] + 1
    assert len(values) >= 3
    assert sorted(values.values()) == sorted(set(values.values())), values
    assert all(0 <= v < n for v in values.values()), (values, n)
    assert len(values) == n, (len(values), n)  # dense: no slot without its name
