"""Track irregularities: a displaced rail moving under the wheelset, seen by the contact.

Oracle (docs/dynamics.md, "Frames": each wheelset's local track frame follows the rails
under it, irregularities included): the contact depends only on the wheelset's pose and
velocity relative to its rails. A rail displaced by δ(s) (lateral, +y, and vertical, +z down)
passes under a wheelset at s_i with the rate V δ'(s_i). So a wheelset at y = δ_y(s_i) + y_r,
ẏ = V δ_y'(s_i) + v_r on the irregular track has exactly the contact forces of a wheelset at
y_r, ẏ = v_r on the same track without irregularities (and likewise vertically). The
irregularities here are ramps (5 mm lateral and 2 mm vertical over 10 m) so that δ' is exact
on the track table; the rates they add (±8 and ±3 mm/s at 60 km/h) change the creepages by
~5e-4 and the forces by kN. Equality to 1e-9 of the largest force: the same arithmetic.
"""

from __future__ import annotations

import numpy as np
import pytest
from model_probe import WHEELSETS, wheel

from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.model import build_model, static_state

START = 30.0  # [m] bogie centre; the wheelsets at 31.28 and 28.72 m, inside the ramps
LAT_SLOPE, VERT_SLOPE = 5e-4, 2e-4  # [-] 5 mm and 2 mm over 10 m


def model(tmp_path, irregular: bool):
    irr = ""
    if irregular:
        s = np.array([0.0, 20.0, 40.0, 60.0])
        lat = np.interp(s, [20.0, 40.0], [0.0, LAT_SLOPE * 20.0]) * 1e3  # mm
        vert = np.interp(s, [20.0, 40.0], [0.0, VERT_SLOPE * 20.0]) * 1e3
        rows = lambda v: "".join(f"{a:g},{b:.9g}\n" for a, b in zip(s, v, strict=True))  # noqa: E731
        (tmp_path / "lat.csv").write_text("distance_m,lateral_mm\n" + rows(lat))
        (tmp_path / "vert.csv").write_text("distance_m,vertical_mm\n" + rows(vert))
        irr = "irregularities: {lateral: lat.csv, vertical: vert.csv}\n"
    sc = scenario_from_text(
        "type: run\nvehicle: {wheelset: solid, flange: fixed}\n"
        "track: [{type: tangent, length_m: 100}]\n"
        f"run: {{speed_kmh: 60, start_distance_m: {START}}}\n" + irr,
        source=tmp_path / "s.yaml",
    )
    return build_model(sc)


def rail_offset(s):
    """(δ_y, δ_z) [m] of the ramps at distance s [m] (20 to 40 m)."""
    return LAT_SLOPE * (s - 20.0), VERT_SLOPE * (s - 20.0)


@pytest.mark.parametrize("lateral", [0.0, -6.8e-3])  # centred, and against the left flange
def test_contact_sees_the_wheelset_relative_to_its_rails(tmp_path, lateral):
    smooth, rough = model(tmp_path, False), model(tmp_path, True)
    lay = smooth.layout
    y = smooth.nominal_state()
    y[lay.position("wheelset1", "y")] = lateral
    y = static_state(smooth, y)
    rng = np.random.default_rng(7)
    y[16:32] += 2e-3 * rng.standard_normal(16)  # arbitrary rates
    a = smooth.vehicle.semi_wheelbase
    y_rough = y.copy()
    V = smooth.speed
    for ws, x in zip(WHEELSETS, (a, -a), strict=True):
        dy, dz = rail_offset(START + x)
        y_rough[lay.position(ws, "y")] += dy
        y_rough[lay.position(ws, "z")] += dz
        y_rough[lay.velocity(ws, "y")] += V * LAT_SLOPE
        y_rough[lay.velocity(ws, "z")] += V * VERT_SLOPE
    e0, e1 = smooth.evaluate(0.0, y), rough.evaluate(0.0, y_rough)
    scale = np.abs(e0.contacts).max()
    # every wheel loaded: the contact is in play
    assert min(wheel(e0, iw, side, "Q") for iw in range(2) for side in ("left", "right")) > 1e4
    np.testing.assert_allclose(e1.contacts, e0.contacts, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(e1.wheels, e0.wheels, rtol=1e-9, atol=1e-9 * scale)
    # the contact's creepages do feel the rails' rate: without it the lateral creepage moves
    y_still = y_rough.copy()
    for ws in WHEELSETS:
        y_still[lay.velocity(ws, "y")] -= V * LAT_SLOPE
    moved = rough.evaluate(0.0, y_still).contacts - e0.contacts
    assert np.abs(moved).max() > 1e-3 * scale
