"""All tables of the per-wheel contact kernel in one numba-friendly tuple.

:func:`contact_tables` merges the Hertz coefficient table (:func:`bogiesim.contact.hertz.
hertz_table`) and the strip-model tables (:func:`bogiesim.contact.strips.strip_tables`) into
one NamedTuple, the ``htable`` argument of ``_wheel_contact_kernel.wheel_contact``: the Hertz
kernels read its fields ``du, max_ratio, lnm, lnn, lnr``, the strip kernels the others (both
access their tables by attribute, so the merged tuple serves both).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from bogiesim.contact.hertz import hertz_table
from bogiesim.contact.strips import strip_tables


class ContactTables(NamedTuple):
    """Fields of ``HertzTable`` then of ``StripTables`` (see there)."""

    du: float
    max_ratio: float
    lnm: np.ndarray
    lnn: np.ndarray
    lnr: np.ndarray
    scale: float
    z_max: float
    c_inf: float
    k1: np.ndarray
    zk: np.ndarray
    kscale: float
    kappa: np.ndarray
    eps: np.ndarray
    slo: np.ndarray


@functools.lru_cache(maxsize=1)
def contact_tables() -> ContactTables:
    """Build (once) the merged tables."""
    return ContactTables(*hertz_table(), *strip_tables())
