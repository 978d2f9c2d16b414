"""The per-wheel contact compiles only the normal model whose tables it is given (issue 12).

``_wheel_contact_kernel.wheel_contact`` picks the normal model by the type of its tables
argument when numba compiles a caller (``bogiesim._numba.choose_by_tables``), so that a Hertz
run never compiles the strip models, nor a kik_piotrowski run Hertz's contact search or the
elastic strips' solver. Oracles: the tables' field names (``HertzTable``, ``StripTables``,
``LocalStripTables``), the machine code numba builds for a fresh compilation of
``wheel_contact`` (which functions it holds), and what each choice computes (the model's own
kernel, to the bit; Hertz's and kik_piotrowski's forces differ at a flange pose).
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from numba.core.errors import TypingError

from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields as fc
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.hertz import HertzTable
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.parameters import contact_parameters
from bogiesim.contact.strips import LocalStripTables, StripTables
from bogiesim.contact.tables import contact_tables
from bogiesim.contact.wheel import rigid_position

V = 20.0  # rolling speed [m/s]
Y_FLANGE = 7e-3  # lateral displacement that closes the right flange (S1002/UIC60) [m]


TABLES = {"hertz": HertzTable, "elastic_strips": StripTables, "kik_piotrowski": LocalStripTables}


def test_the_choice_reads_the_fields_of_each_models_tables():
    assert W.HERTZ_TABLE_FIELDS == HertzTable._fields
    assert W.ELASTIC_STRIP_TABLE_FIELDS == StripTables._fields
    assert W.LOCAL_STRIP_TABLE_FIELDS == LocalStripTables._fields
    assert set(LocalStripTables._fields) < set(StripTables._fields)  # the same tables' part
    assert W._TABLES_ARG == W.wheel_contact.py_func.__code__.co_varnames.index("htable")


@pytest.mark.parametrize("normal", list(TABLES))
def test_contact_tables_follow_the_named_model(normal):
    cpar = contact_parameters(mu_tread=0.3, mu_flange=0.3, normal=normal)
    assert type(contact_tables(cpar)) is TABLES[normal]


def _arguments(normal):
    """wheel_contact's arguments for the right wheel in flange contact, yawed."""
    geom = build_contact_geometry("S1002", "UIC60")
    wheel, rail, wr = geom.pair("right")
    cpar = contact_parameters(mu_tread=0.3, mu_flange=0.3, normal=normal)
    yaw = 5e-3
    z, roll = rigid_position(geom, Y_FLANGE, yaw)
    om = V / 0.46
    return (
        wheel, rail, wr, 0.0, Y_FLANGE, z + 4e-5, roll, yaw, 0.0, 0.0, 0.0, 0.0, 0.0, om, om,
        V, 0.0, cpar, contact_tables(cpar), kalker_table(),
        np.array([model_parameters("fastsim")] * 2),
        np.zeros((fc.MAXPTS, fc.NFIELDS)), np.zeros((fc.MAXPTS, W.NK)),
    )  # fmt: skip


def _machine_code(kernel, args) -> str:
    """The LLVM IR of a fresh (uncached) compilation of ``kernel`` for ``args``: its code with
    that of every function it calls linked in (numba's mangled names hold their names)."""
    fresh = numba.njit(kernel.py_func, error_model="numpy")
    fresh(*args)
    return "\n".join(fresh.inspect_llvm().values())


#: functions only one normal model calls
MODEL_ONLY = {
    "hertz": {"hertz_wheel_contact", "search_minima", "hertz_from_penetration"},
    "kik_piotrowski": {"local_strips"},
    "elastic_strips": {"solve_strips"},
}
#: functions both strip models call
STRIPS_ONLY = {"strip_wheel_contact", "strip_state", "strip_geometry"}


@pytest.mark.parametrize("normal", list(TABLES))
def test_a_contact_compiles_no_other_models_code(normal):
    """Hertz's wheel contact holds none of the strip models' code, kik_piotrowski's neither
    Hertz's contact search nor the elastic strips' solver, and so on."""
    code = _machine_code(W.wheel_contact, _arguments(normal))
    own = MODEL_ONLY[normal] | (STRIPS_ONLY if normal != "hertz" else set())
    others = set().union(*MODEL_ONLY.values(), STRIPS_ONLY) - own
    assert {f for f in own if f in code} == own
    assert {f for f in others if f in code} == set()


def test_each_choice_computes_its_own_model():
    """wheel_contact gives what the model's own kernel gives, and the two models differ."""
    forces = {}
    own_kernels = {"hertz": W.hertz_wheel_contact, "kik_piotrowski": W.strip_wheel_contact}
    for normal, own in own_kernels.items():
        args = _arguments(normal)
        n = W.wheel_contact(*args)
        got = args[-1][:n].copy()
        assert own(*args) == n
        np.testing.assert_array_equal(args[-1][:n], got)  # the same code: equal to the bit
        forces[normal] = got[got[:, W.K_ACTIVE] > 0.0, W.K_FCY].sum()
    # a precondition that the two ran different models: Hertz's flange point and the
    # strips' flange piece carry different lateral forces (not a tolerance)
    assert forces["hertz"] != forces["kik_piotrowski"]


def test_tables_of_no_model_are_refused_with_a_clear_error():
    args = list(_arguments("hertz"))
    args[W._TABLES_ARG] = (1.0, 2.0)
    with pytest.raises(TypingError, match="match no implementation"):
        W.wheel_contact(*args)
