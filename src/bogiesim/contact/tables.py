"""The tables of the per-wheel contact kernel for a normal-contact model.

``_wheel_contact_kernel.wheel_contact`` computes the normal model whose tables it receives
(its ``htable`` argument): Hertz's coefficient table (:func:`bogiesim.contact.hertz.
hertz_table`) for ``hertz``, the strip kernels' tables (:func:`bogiesim.contact.strips.
strip_tables`) for the strip models. The choice is made by numba when it compiles a caller,
from the tables' type, so that a run compiles only its own model. :func:`contact_tables`
pairs the tables with the contact parameters that name the model: pass both together.
"""

from __future__ import annotations

import numpy as np

from bogiesim.contact.fields import CP_NORMAL, NORMAL_HERTZ
from bogiesim.contact.hertz import HertzTable, hertz_table
from bogiesim.contact.strips import StripTables, strip_tables


def contact_tables(cpar: np.ndarray) -> HertzTable | StripTables:
    """The tables of the normal-contact model that the contact parameters ``cpar`` name
    (``cpar[CP_NORMAL]``, from ``bogiesim.contact.parameters.contact_parameters``): Hertz's
    for hertz, the strip kernels' for elastic_strips and kik_piotrowski (built once each)."""
    return hertz_table() if int(cpar[CP_NORMAL]) == NORMAL_HERTZ else strip_tables()
