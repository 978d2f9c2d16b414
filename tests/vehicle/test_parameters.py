"""The shipped bogie parameter set: the paper's Tables 1-2, the Manchester suspension, and
that every value in the file carries its unit and source."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bogiesim.vehicle.parameters import (
    DEFAULT_VEHICLE,
    G_STANDARD,
    VehicleParameterError,
    load_vehicle,
)


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def test_paper_table_1(vehicle):
    # paper Table 1: 13.8 t per wheelset, wheelbase 2560 mm
    assert vehicle.axle_load == 13800.0
    assert vehicle.wheelbase == pytest.approx(2.560, rel=1e-15)
    assert vehicle.semi_wheelbase == pytest.approx(1.280, rel=1e-15)


def test_paper_table_2_bodies(vehicle):
    ws, fr, ab = vehicle.wheelset, vehicle.frame, vehicle.axlebox
    assert (ws.mass, ws.Ixx, ws.Izz) == (1500.0, 830.0, 830.0)
    # the spin inertia (about the axle, y here) is the smallest of the three: 140 kg m^2
    assert ws.Iyy == 140.0 and ws.Iyy < min(ws.Ixx, ws.Izz)
    assert (fr.mass, fr.Ixx, fr.Iyy, fr.Izz) == (2660.0, 1790.0, 1520.0, 3250.0)
    assert (ab.mass, ab.Ixx, ab.Iyy, ab.Izz) == (175.0, 3.50, 8.55, 8.55)
    assert vehicle.axle_length == pytest.approx(2.0)


def test_carbody_share_gives_the_axle_load(vehicle):
    # derived, not typed in: bogie 2660 + 2*1500 + 4*175 = 6360 kg, share 27600 - 6360 kg
    assert vehicle.bogie_mass == 6360.0
    assert vehicle.carbody_share_mass == 21240.0
    per_wheelset = (vehicle.carbody_share_mass + vehicle.bogie_mass) / 2
    # exact decimals: round-off
    assert per_wheelset == pytest.approx(13800.0, rel=1e-15)
    # static wheel load Q = 13.8 t g / 2 (issue 5, static equilibrium test)
    assert vehicle.wheel_load == pytest.approx(13800 * G_STANDARD / 2, rel=1e-15)


def test_manchester_suspension_in_si(vehicle):
    p, s = vehicle.primary, vehicle.secondary
    # Iwnicki (1998) vehicle 1, through the two public transcriptions of docs/references.md
    assert (p.kx, p.ky, p.kz) == (31391e3, 3884e3, 1220e3)
    assert p.cz == 4e3 and p.semi_spacing == 1.0
    assert (s.kx, s.ky, s.kz, s.cy, s.cz) == (160e3, 160e3, 430e3, 32e3, 20e3)
    assert s.anti_roll == 940e3
    assert s.bump_stop.clearance == pytest.approx(0.025)


def test_bump_stop_force_table(vehicle):
    bs = vehicle.secondary.bump_stop
    # zero inside the clearance, the table values at its points, odd in the displacement
    assert bs.force_at(0.020) == 0.0
    assert bs.force_at(0.040) == pytest.approx(-3730.0, rel=1e-12)
    assert bs.force_at(-0.040) == pytest.approx(3730.0, rel=1e-12)
    # the table's own values: round-off of the interpolation
    np.testing.assert_allclose(-bs.force_at(np.array(bs.displacement)), bs.force, rtol=1e-12)
    # beyond the table: continued with its last slope (stiff end stop), still monotonic
    assert -bs.force_at(0.070) > -bs.force_at(0.065)


def test_yaw_damper_saturates(vehicle):
    yd = vehicle.secondary.yaw_damper
    # linear at small speed: F = -c v; limited to the blow-off force at large speed
    assert yd.force(1e-5) == pytest.approx(-yd.damping * 1e-5, rel=1e-6)
    assert abs(yd.force(10.0)) == pytest.approx(yd.blow_off, rel=1e-9)


def _leaf_lines(text: str):
    """(line number, key, value text, comment) of every scalar key: value line."""
    for i, line in enumerate(text.splitlines(), start=1):
        m = re.match(r"^\s*([A-Za-z_][\w]*):\s*([^#\s][^#]*?)\s*(#.*)?$", line)
        if m and not m.group(2).startswith((">", "|")):
            yield i, m.group(1), m.group(2), m.group(3) or ""


def test_every_value_has_unit_source_and_confidence(vehicle):
    text = vehicle.source.read_text(encoding="utf-8")
    unit_suffix = re.compile(r"_(kg|kgm2|m|mm|t|kN_per_m|kNs_per_m|kNm_per_rad|kN|N)$")
    n = 0
    for line, key, value, comment in _leaf_lines(text):
        if key in ("name", "description"):
            continue
        n += 1
        assert unit_suffix.search(key), f"line {line}: key {key!r} does not name its unit"
        assert re.search(r"src: .+; conf: (H|M|L|est)\b", comment), (
            f"line {line}: {key} = {value} has no 'src: ...; conf: ...' comment"
        )
        if "not in the source" in comment:
            assert "conf: est" in comment, f"line {line}: an estimate must say conf: est"
    assert n >= 40  # the bodies and the suspension, not an empty file


def test_estimates_are_labelled(vehicle):
    text = vehicle.source.read_text(encoding="utf-8")
    yaw = [c for _, k, _, c in _leaf_lines(text) if k in ("damping_kNs_per_m", "blow_off_kN")]
    assert yaw and all("conf: est" in c for c in yaw)


def test_load_by_name_and_path(vehicle, tmp_path):
    assert load_vehicle(DEFAULT_VEHICLE) == vehicle
    assert load_vehicle(vehicle.source) == vehicle


def _variant(tmp_path, vehicle, old: str, new: str):
    text = vehicle.source.read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / "v.yaml"
    p.write_text(text.replace(old, new, 1), encoding="utf-8")
    line = text[: text.index(old)].count("\n") + 1
    return p, line


def test_unknown_key_names_file_key_line(tmp_path, vehicle):
    p, line = _variant(tmp_path, vehicle, "  Kz_kN_per_m: 1220", "  Kz_kN_per_mm: 1220")
    with pytest.raises(VehicleParameterError) as info:
        load_vehicle(p)
    err = info.value
    assert err.file == p and err.line == line and err.key == "primary.Kz_kN_per_mm"
    assert "did you mean 'Kz_kN_per_m'" in str(err)


def test_out_of_range_value(tmp_path, vehicle):
    p, line = _variant(tmp_path, vehicle, "  mass_kg: 2660", "  mass_kg: -2660")
    with pytest.raises(VehicleParameterError) as info:
        load_vehicle(p)
    assert info.value.key == "frame.mass_kg" and info.value.line == line


def test_axle_load_must_exceed_bogie_mass(tmp_path, vehicle):
    p, _ = _variant(tmp_path, vehicle, "axle_load_t: 13.8", "axle_load_t: 3.0")
    with pytest.raises(VehicleParameterError, match="axle_load_t: 2 x axle load"):
        load_vehicle(p)


def test_bad_bump_stop_table(tmp_path, vehicle):
    p, _ = _variant(tmp_path, vehicle, "force_N: [0, 600,", "force_N: [0, 6000,")
    with pytest.raises(VehicleParameterError, match="force_N: must be >= 0 and not decrease"):
        load_vehicle(p)


def test_missing_file_lists_the_shipped_sets():
    with pytest.raises(FileNotFoundError, match=DEFAULT_VEHICLE):
        load_vehicle("no_such_bogie")
