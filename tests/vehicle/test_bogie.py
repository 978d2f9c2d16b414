"""The bogie's state layout, spin bodies and wheel designs."""

from __future__ import annotations

import numpy as np
import pytest

from bogiesim.simulation._rhs_kernel import NQ, SPIN0, WS
from bogiesim.vehicle.bogie import (
    StateLayout,
    WheelDesign,
    axlebox_dofs,
    ring_table,
    spin_inertias,
    spin_map,
    spin_parts,
)

DESIGNS = [WheelDesign(w, f) for w in ("solid", "independent") for f in ("fixed", "free")]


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
    assert np.all(solid_tks[0] == 0) and np.all(solid_tks[1] == 1)  # one axle per wheelset
    irw_pks = spin_map(WheelDesign("independent", "free"))
    parts = spin_parts(WheelDesign("independent", "free"))
    assert parts[irw_pks[0, 0, 0]] == "left_tread"
    assert parts[irw_pks[0, 0, 1]] == "left_flange"
    assert parts[irw_pks[0, 1, 1]] == "right_flange"
    assert irw_pks[1, 1, 0] == len(parts) + parts.index("right_tread")
    irw_tks = spin_map(WheelDesign("independent", "fixed"))
    assert np.all(irw_tks[:, :, 0] == irw_tks[:, :, 1])  # flange part of its wheel


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: d.label)
def test_spin_inertia_is_shared_not_created(design):
    """Every design has the wheelset's spin inertia (paper Table 2: 140 kg m^2) in total."""
    inertia = spin_inertias(design, 140.0, 6.0)
    # sums of the spin bodies' inertias: round-off
    np.testing.assert_allclose(inertia.reshape(2, -1).sum(axis=1), 140.0, rtol=1e-12)
    if design.flange == "free":
        assert np.count_nonzero(inertia == 6.0) == 4
        assert ring_table(design).shape == (4, 4)
    else:
        assert ring_table(design).shape == (0, 4)


def test_ring_heavier_than_wheel_is_an_error():
    with pytest.raises(ValueError, match="flange ring inertia"):
        spin_inertias(WheelDesign("independent", "free"), 140.0, 80.0)


def test_unknown_design_lists_valid_names():
    with pytest.raises(ValueError, match="solid, independent"):
        WheelDesign("rigid", "fixed")
    with pytest.raises(ValueError, match="fixed, free"):
        WheelDesign("solid", "loose")


def test_state_layout_indices():
    lay = StateLayout(WheelDesign("independent", "free"))
    assert lay.size == SPIN0 + 8
    names = lay.names()
    assert len(names) == len(set(names)) == lay.size
    assert lay.position("wheelset2", "yaw") == WS[1] + 4
    assert lay.velocity("frame", "roll") == NQ + 3
    assert names[lay.spin(1, "left_flange")] == "spin.wheelset2.left_flange"
    with pytest.raises(ValueError, match="valid"):
        lay.position("wheelset1", "pitch")  # the wheelset's pitch is its spin


def test_axlebox_follows_wheelset_rigidly():
    """Small rotations: a yawed wheelset moves its left box forward, its right box back."""
    y = np.zeros(SPIN0 + 2)
    y[WS[0] + 4] = 0.01  # yaw of wheelset 1 [rad]
    y[WS[0] + 3] = 0.002  # roll: right end down (+z)
    y[WS[0] + 1] = 0.003
    boxes = axlebox_dofs(y, 1.0)
    assert boxes["axlebox1"]["x"] == pytest.approx(0.01)  # left box (y = -1 m) ahead
    assert boxes["axlebox2"]["x"] == pytest.approx(-0.01)
    assert boxes["axlebox2"]["z"] == pytest.approx(0.002)
    assert boxes["axlebox1"]["y"] == boxes["axlebox2"]["y"] == 0.003
    assert boxes["axlebox3"]["x"] == 0.0  # wheelset 2 at rest
