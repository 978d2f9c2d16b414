"""The per-wheel contact compiles only the normal model whose tables it is given (issue 12).

``_wheel_contact_kernel.wheel_contact`` picks Hertz or the strip models by the type of its
tables argument when numba compiles it (an ``overload``), so that a Hertz run never types
(and compiles) the strip path nor a strip run the Hertz contact search. Oracles: the tables'
field names (``HertzTable``, ``StripTables``), the functions numba typed for a fresh
compilation of ``wheel_contact`` (its type map), and the model both choices compute (Hertz's
and kik_piotrowski's forces differ at a flange pose, each equals the model's own kernel).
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
from bogiesim.contact.strips import StripTables
from bogiesim.contact.tables import contact_tables
from bogiesim.contact.wheel import rigid_position

V = 20.0  # rolling speed [m/s]
Y_FLANGE = 7e-3  # lateral displacement that closes the right flange (S1002/UIC60) [m]


def test_the_choice_reads_the_fields_of_each_models_tables():
    assert W.HERTZ_TABLE_FIELDS == HertzTable._fields
    assert W.STRIP_TABLE_FIELDS == StripTables._fields
    assert W._TABLES_ARG == W.wheel_contact.py_func.__code__.co_varnames.index("htable")


@pytest.mark.parametrize("normal", ["hertz", "kik_piotrowski", "elastic_strips"])
def test_contact_tables_follow_the_named_model(normal):
    cpar = contact_parameters(mu_tread=0.3, mu_flange=0.3, normal=normal)
    expected = HertzTable if normal == "hertz" else StripTables
    assert isinstance(contact_tables(cpar), expected)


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


def _typed_functions(args) -> set[str]:
    """Names of the jitted functions a fresh (uncached) compilation of wheel_contact for
    ``args`` calls directly (after the model's body is inlined)."""
    fresh = numba.njit(W.wheel_contact.py_func, error_model="numpy")
    fresh(*args)
    (cres,) = fresh.overloads.values()
    return {
        t.dispatcher.py_func.__name__
        for t in cres.type_annotation.typemap.values()
        if isinstance(t, numba.types.Dispatcher)
    }


def test_a_hertz_contact_types_no_strip_code_and_the_strips_no_contact_search():
    hertz = _typed_functions(_arguments("hertz"))
    strips = _typed_functions(_arguments("kik_piotrowski"))
    assert {"search_minima", "hertz_from_penetration"} <= hertz
    assert "strip_state" not in hertz
    assert "strip_state" in strips
    assert not {"search_minima", "hertz_from_penetration"} & strips


def test_each_choice_computes_its_own_model():
    """wheel_contact gives what the model's own kernel gives, and the two models differ."""
    forces = {}
    for normal, own in (("hertz", W.hertz_wheel_contact), ("kik_piotrowski",
                                                            W.strip_wheel_contact)):  # fmt: skip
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
    with pytest.raises(TypingError, match="neither Hertz's"):
        W.wheel_contact(*args)
