"""Every column and parameter slot of the kernels' plain arrays has a place of its own.

The kernels pass records and parameters as plain arrays indexed by module constants
(docs/architecture.md). Two names on one index silently overwrite each other: a wrong
semi-axis, a parameter read from another's slot. Each family of constants must be distinct
and fit its array. The parameter arrays of the bogie and of the rig end in the contact
parameters ``cpar`` (``bogiesim.contact.fields.CP_*``, passed on to ``wheel_contact`` as one
slice): their own names fill the slots before that block, a name inside it is an alias of
the contact parameter of the same name.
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
    (fields, "CP_", "NCP"),
    (K, "P_", "NPAR"),
    (K, "C_", "NC"),
    (K, "W_", "NW"),
    (K, "S_", "NS"),
    (K, "G_", "NG"),
    (RK, "R_", "NR"),
]
#: families whose array ends in the block of contact parameters: the name of its first slot
CONTACT_BLOCK = {"P_": "P_CONTACT", "R_": "R_CONTACT"}


@pytest.mark.parametrize("module,prefix,size", FAMILIES, ids=lambda x: getattr(x, "__name__", x))
def test_constants_are_distinct_slots_of_their_array(module, prefix, size):
    values = {
        name: value
        for name, value in vars(module).items()
        if name.startswith(prefix) and name.isupper() and isinstance(value, int)
    }
    n = getattr(module, size)
    if prefix in CONTACT_BLOCK:
        start = values.pop(CONTACT_BLOCK[prefix])
        assert n == start + fields.NCP
        aliases = {name: v for name, v in values.items() if v >= start}
        for name, v in aliases.items():  # e.g. P_MU_FLANGE = P_CONTACT + CP_MU_FLANGE
            assert v == start + getattr(fields, "CP_" + name.removeprefix(prefix)), name
        values = {name: v for name, v in values.items() if name not in aliases}
        n = start
    assert len(values) >= 3
    assert sorted(values.values()) == sorted(set(values.values())), values
    assert all(0 <= v < n for v in values.values()), (values, n)
    assert len(values) == n, (len(values), n)  # dense: no slot without its name
