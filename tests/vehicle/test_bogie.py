"""The state layout, spin bodies and wheel designs."""

from __future__ import annotations

import numpy as np
import pytest

from bogiesim.vehicle.bogie import (
    StateLayout,
    WheelDesign,
    ring_table,
    spin_inertias,
    spin_map,
    spin_parts,
)

DESIGNS = [WheelDesign(w, f) for w in ("solid", "independent") for f in ("fixed", "free")]
RIGID = ("x", "y", "z", "roll", "pitch", "yaw")
WHEELSET = ("x", "y", "z", "roll", "yaw")


def single_bogie_layout(design: WheelDesign) -> StateLayout:
    """The single bogie's bodies as its template lists them (the car body has no dof)."""
    bodies = (("frame", RIGID), ("wheelset1", WHEELSET), ("wheelset2", WHEELSET), ("carbody", ()))
    return StateLayout(design, bodies, ("wheelset1", "wheelset2"))


def test_spin_parts_are_the_result_layout_names():
    """The `/spin/<wheelset>/<part>` names of issue 5."""
    expected = {
        ("solid", "fixed"): ("axle",),
        ("solid", "free"): ("axle", "left_flange", "right_flange"),
        ("independent", "fixed"): ("left_tread", "right_tread"),
        ("independent", "free"): ("left_tread", "right_tread", "left_flange", "right_flange"),
    }
    for (w, f), parts in expected.items():
        assert spin_parts(WheelDesign(w, f)) == parts


def test_spin_map_regions_act_on_the_right_bodies():
    """Tread points drive the tread (or axle); flange points the ring only if it is free."""
    solid_tks = spin_map(WheelDesign("solid", "fixed"))
    assert np.all(solid_tks == 0)  # one axle per wheelset
    irw_pks = spin_map(WheelDesign("independent", "free"))
    parts = spin_parts(WheelDesign("independent", "free"))
    assert parts[irw_pks[0, 0]] == "left_tread"
    assert parts[irw_pks[0, 1]] == "left_flange"
    assert parts[irw_pks[1, 1]] == "right_flange"
    assert parts[irw_pks[1, 0]] == "right_tread"
    irw_tks = spin_map(WheelDesign("independent", "fixed"))
    assert np.all(irw_tks[:, 0] == irw_tks[:, 1])  # flange part of its wheel


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: d.label)
def test_spin_inertia_is_shared_not_created(design):
    """Every design has the wheelset's spin inertia (paper Table 2: 140 kg m^2) in total."""
    inertia = spin_inertias(design, 140.0, 6.0)
    # the sum of the spin bodies' inertias: round-off
    assert inertia.sum() == pytest.approx(140.0, rel=1e-12)
    if design.flange == "free":
        assert np.count_nonzero(inertia == 6.0) == 2
        assert ring_table(design).shape == (2, 3)
    else:
        assert ring_table(design).shape == (0, 3)


def test_ring_heavier_than_wheel_is_an_error():
    with pytest.raises(ValueError, match="flange ring inertia"):
        spin_inertias(WheelDesign("independent", "free"), 140.0, 80.0)


def test_unknown_design_lists_valid_names():
    with pytest.raises(ValueError, match="solid, independent"):
        WheelDesign("rigid", "fixed")
    with pytest.raises(ValueError, match="fixed, free"):
        WheelDesign("solid", "loose")


def test_state_layout_indices():
    """The single bogie's layout is the one before issue 11: frame 0-5, wheelset1 6-10,
    wheelset2 11-15, their 16 rates, then the spins."""
    lay = single_bogie_layout(WheelDesign("independent", "free"))
    assert (lay.nq, lay.spin0, lay.size) == (16, 32, 40)
    names = lay.names()
    assert len(names) == len(set(names)) == lay.size
    assert lay.position("wheelset2", "yaw") == 15
    assert lay.velocity("frame", "roll") == 16 + 3
    assert names[lay.spin(1, "left_flange")] == "spin.wheelset2.left_flange"
    assert lay.body_names == ("frame", "wheelset1", "wheelset2")  # the car body has no dof
    with pytest.raises(ValueError, match="valid"):
        lay.position("wheelset1", "pitch")  # the wheelset's pitch is its spin
    with pytest.raises(ValueError, match="valid"):
        lay.position("carbody", "y")


def test_axlebox_follows_wheelset_rigidly():
    """Small rotations: a yawed wheelset moves its left box forward, its right box back."""
    lay = single_bogie_layout(WheelDesign("solid", "fixed"))
    y = np.zeros(lay.size)
    y[lay.position("wheelset1", "yaw")] = 0.01  # [rad]
    y[lay.position("wheelset1", "roll")] = 0.002  # right end down (+z)
    y[lay.position("wheelset1", "y")] = 0.003
    boxes = lay.axlebox_dofs(y, 1.0)
    assert boxes["axlebox1"]["x"] == pytest.approx(0.01)  # left box (y = -1 m) ahead
    assert boxes["axlebox2"]["x"] == pytest.approx(-0.01)
    assert boxes["axlebox2"]["z"] == pytest.approx(0.002)
    assert boxes["axlebox1"]["y"] == boxes["axlebox2"]["y"] == 0.003
    assert boxes["axlebox3"]["x"] == 0.0  # wheelset 2 at rest
