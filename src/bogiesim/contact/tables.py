"""The tables of the per-wheel contact kernel for a normal-contact model.

``_wheel_contact_kernel.wheel_contact`` computes the normal model whose tables it receives
(its ``htable`` argument): Hertz's coefficient table (:func:`bogiesim.contact.hertz.
hertz_table`) for ``hertz``, the strip kernels' tables (:func:`bogiesim.contact.strips.
strip_tables`) for ``elastic_strips``, the part of them that the local model reads
(:func:`bogiesim.contact.strips.local_strip_tables`) for ``kik_piotrowski``. numba makes
the choice from the tables' type when it compiles a caller, so that a run compiles only its
own model. :func:`contact_tables` pairs the tables with the contact parameters that name the
model: build both from the same ``cpar``.
"""

from __future__ import annotations

import numpy as np

from bogiesim.contact.fields import CP_NORMAL, NORMAL_ELASTIC_STRIPS, NORMAL_HERTZ
from bogiesim.contact.hertz import HertzTable, hertz_table
from bogiesim.contact.strips import (
    LocalStripTables,
    StripTables,
    local_strip_tables,
    strip_tables,
)


def contact_tables(cpar: np.ndarray) -> HertzTable | StripTables | LocalStripTables:
    """The tables of the normal-contact model that the contact parameters ``cpar`` name
    (``cpar[CP_NORMAL]``, from ``bogiesim.contact.parameters.contact_parameters``): Hertz's
    for hertz, the strip kernels' for elastic_strips, their local part for kik_piotrowski
    (their arrays built once)."""
    normal = int(cpar[CP_NORMAL])
    if normal == NORMAL_HERTZ:
        return hertz_table()
    return strip_tables() if normal == NORMAL_ELASTIC_STRIPS else local_strip_tables()
