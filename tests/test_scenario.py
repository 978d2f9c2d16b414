"""Scenario files: valid files load in SI, every kind of bad input names file, key and line."""

from __future__ import annotations

import math
import re
import textwrap
from pathlib import Path

import pytest

from bogiesim import config
from bogiesim.scenario import (
    SCENARIO_TYPES,
    CurveSection,
    RunScenario,
    ScenarioError,
    TangentSection,
    TransitionSection,
    load_scenario,
    reference_markdown,
    scenario_from_text,
)

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((REPO / "scenarios").glob("*.yaml"))


def write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return p


def error_of(path: Path) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    return info.value


# --------------------------------------------------------------------------- valid files
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_shipped_scenarios_load_and_round_trip(path):
    sc = load_scenario(path)
    assert isinstance(sc, tuple(SCENARIO_TYPES.values()))
    assert sc.name == path.stem
    # the resolved text stored in result files reads back to the same scenario
    again = scenario_from_text(sc.to_yaml(), source=path)
    assert again == sc


def test_shipped_scenario_set_is_complete():
    names = {p.stem for p in SCENARIOS}
    assert {
        "curve_R250",
        "curve_R250_tks_solid",
        "curve_R250_tks_independent",
        "curve_R250_pks_independent",
        "straight_disturbance",
    } <= names
    designs = {
        (s.vehicle.wheelset, s.vehicle.flange)
        for s in map(load_scenario, SCENARIOS)
        if s.name.startswith("curve_R250")
    }
    assert designs == {(w, f) for w in ("solid", "independent") for f in ("fixed", "free")}


def test_curve_r250_in_si_units_and_realistic():
    sc = load_scenario(REPO / "scenarios" / "curve_R250.yaml")
    assert (sc.vehicle.wheelset, sc.vehicle.flange) == ("independent", "free")
    # unit conversion of exact decimals: round-off
    assert sc.run.speed == pytest.approx(70 / 3.6, rel=1e-15)
    curve = sc.track[-1]
    assert isinstance(curve, CurveSection)
    assert curve.radius == 250.0 and curve.cant == pytest.approx(0.110, rel=1e-15)
    assert curve.curvature == pytest.approx(1 / 250.0) and curve.signed_cant > 0  # right curve
    # uncompensated lateral acceleration v^2/R - g h/e within the realistic passenger range
    a_nc = sc.run.speed**2 / curve.radius - 9.80665 * curve.cant / 1.5
    assert 0.5 < a_nc <= 1.0
    assert sc.profiles.rail_inclination == pytest.approx(math.atan(1 / 40), rel=1e-15)


def test_extends_merges_mappings_and_keeps_the_rest(tmp_path):
    write(
        tmp_path,
        """
        type: run
        vehicle: {wheelset: independent, flange: free}
        run: {speed_kmh: 80, initial: {wheelset_lateral_mm: [1, 2]}}
        """,
        "base.yaml",
    )
    child = write(
        tmp_path,
        """
        extends: base.yaml
        vehicle: {flange: fixed}
        run: {initial: {wheelset_yaw_mrad: [0.5, 0]}}
        """,
    )
    sc = load_scenario(child)
    assert (sc.vehicle.wheelset, sc.vehicle.flange) == ("independent", "fixed")
    assert sc.run.speed == pytest.approx(80 / 3.6)
    assert sc.run.initial.wheelset_lateral == pytest.approx((1e-3, 2e-3))
    assert sc.run.initial.wheelset_yaw == pytest.approx((0.5e-3, 0.0))


def test_error_in_base_file_names_the_base_file(tmp_path):
    write(tmp_path, "type: run\nrun:\n  sped_kmh: 80\n", "base.yaml")
    err = error_of(write(tmp_path, "extends: base.yaml\n"))
    assert err.file.name == "base.yaml" and err.line == 3 and err.key == "run.sped_kmh"


def test_circular_extends_is_refused(tmp_path):
    write(tmp_path, "extends: b.yaml\n", "a.yaml")
    write(tmp_path, "extends: a.yaml\n", "b.yaml")
    assert "circular" in str(error_of(tmp_path / "a.yaml"))


def test_defaults_are_documented_values(tmp_path):
    sc = load_scenario(write(tmp_path, "type: run\n"))
    assert sc.profiles.gauge == 1.435 and sc.profiles.back_to_back == 1.36
    assert sc.profiles.gauge_depth == pytest.approx(0.014)
    # one source of truth: the scenario defaults are the contact assembly's defaults
    from bogiesim.contact.assembly import TrackAssembly

    assert sc.profiles.r0 == 0.46 and sc.profiles.s_split == pytest.approx(TrackAssembly().s_split)
    assert sc.profiles.wheel.name.startswith("S1002")
    assert sc.profiles.rail.name.startswith("UIC60")
    assert sc.contact.model == "fastsim" and sc.contact.rail_condition.stem == "dry"
    assert sc.vehicle.parameters.stem == "passenger_bogie_tables12_manchester"
    assert sc.track == (TangentSection(length=100.0),)
    assert sc.run.speed == pytest.approx(60 / 3.6)
    assert sc.run.end_time(100.0) == pytest.approx(100.0 / (60 / 3.6))
    # BS23 (RK23's method compiled, held to scipy's RK45 by tests/test_dopri5.py) with the PI
    # control (step_control null: BS23's pi) at rtol 1e-4, atol 1e-6: the
    # integrator chosen by measurement (docs/dynamics.md)
    assert sc.run.solver.method == "BS23" and sc.run.solver.step_control is None
    assert (sc.run.solver.rtol, sc.run.solver.atol) == (1e-4, 1e-6)
    # the programmatic defaults equal the file defaults
    assert RunScenario(source=sc.source, name=sc.name).run == sc.run


def test_rail_inclinations(tmp_path):
    for text, slope in (("'1:20'", 1 / 20), ("0", 0.0), ("'1:40'", 1 / 40)):
        p = write(tmp_path, f"profiles: {{rail_inclination: {text}}}\n")
        assert load_scenario(p).profiles.rail_inclination == pytest.approx(math.atan(slope))
    err = error_of(write(tmp_path, "profiles:\n  rail_inclination: '1:30'\n"))
    assert err.key == "profiles.rail_inclination" and err.line == 2


def test_end_time_from_distance_or_duration(tmp_path):
    sc = load_scenario(write(tmp_path, "run: {speed_kmh: 36, distance_m: 50}\n"))
    assert sc.run.end_time(100.0) == pytest.approx(5.0)
    sc = load_scenario(write(tmp_path, "run: {duration_s: 2.5}\n"))
    assert sc.run.end_time(100.0) == 2.5


def test_numbers_in_exponent_form_without_dot(tmp_path):
    # YAML 1.1 (PyYAML) reads 1e-6 as a string; plain scalars that parse are numbers
    sc = load_scenario(write(tmp_path, "run:\n  solver: {rtol: 1e-6, atol: 1e-9}\n"))
    assert sc.run.solver.rtol == 1e-6 and sc.run.solver.atol == 1e-9


def test_step_control_defaults_to_the_methods_own(tmp_path):
    # null: PI for BS23; scipy's control for DOPRI5 (which keeps meaning RK45's steps) and
    # for scipy's methods (bogiesim.simulation.simulate)
    from bogiesim.simulation.simulate import step_control_of

    assert step_control_of("BS23", None) == "pi" and step_control_of("DOPRI5", None) == "standard"
    assert step_control_of("RK45", None) == "standard" and step_control_of("DOPRI5", "pi") == "pi"
    sc = load_scenario(
        write(tmp_path, "run:\n  solver: {method: DOPRI5, step_control: standard}\n")
    )
    assert sc.run.solver.step_control == "standard"


def test_pi_control_with_a_scipy_method_is_refused(tmp_path):
    err = error_of(write(tmp_path, "run:\n  solver: {method: RK45, step_control: pi}\n"))
    assert err.key == "run.solver.step_control" and err.line == 2
    assert "compiled methods (BS23, DOPRI5, ROS34PW2, ROS34PW2T)" in str(err)


# --------------------------------------------------------------------------- bad input
def test_unknown_key_with_did_you_mean(tmp_path):
    p = write(
        tmp_path,
        """
        type: run
        run:
          speed_kmh: 70
          duraton_s: 3
        """,
    )
    err = error_of(p)
    assert err.file == p and err.key == "run.duraton_s" and err.line == 4
    assert "did you mean 'duration_s'" in str(err)
    assert re.match(rf"{re.escape(str(p))}:4: run\.duraton_s: unknown key", str(err))


def test_unknown_top_level_section(tmp_path):
    err = error_of(write(tmp_path, "type: run\ntrak: []\n"))
    assert err.key == "trak" and err.line == 2 and "did you mean 'track'" in str(err)


def test_wrong_type_names_key_and_line(tmp_path):
    p = write(
        tmp_path,
        """
        track:
          - {type: tangent, length_m: 20}
          - {type: transition, length_m: 30}
          - {type: curve, length_m: 50, radius_m: two hundred}
        """,
    )
    err = error_of(p)
    assert err.key == "track[2].radius_m" and err.line == 4
    assert "expected a number" in err.problem


def test_out_of_physical_range(tmp_path):
    p = write(
        tmp_path,
        """
        track:
          - type: curve
            length_m: 50
            radius_m: 20
        """,
    )
    err = error_of(p)
    assert err.key == "track[0].radius_m" and err.line == 4
    assert "out of the physical range [50, 100000]" in err.problem


def test_negative_speed(tmp_path):
    err = error_of(write(tmp_path, "run:\n  speed_kmh: -10\n"))
    assert err.key == "run.speed_kmh" and err.line == 2 and "> 0" in err.problem


def test_bad_choice_with_hint(tmp_path):
    err = error_of(write(tmp_path, "vehicle:\n  wheelset: independant\n"))
    assert err.key == "vehicle.wheelset" and err.line == 2
    assert "did you mean 'independent'" in err.problem


def test_unknown_contact_model(tmp_path):
    err = error_of(write(tmp_path, "contact:\n  model: fastsym\n"))
    assert err.key == "contact.model" and "did you mean 'fastsim'" in err.problem


def test_bad_contact_model_parameter(tmp_path):
    err = error_of(write(tmp_path, "contact:\n  parameters: {bond: elliptic}\n"))
    assert err.key == "contact.parameters" and "bond" in err.problem


def test_unknown_section_type(tmp_path):
    err = error_of(write(tmp_path, "track:\n  - {type: curv, length_m: 5}\n"))
    assert err.key == "track[0].type" and err.line == 2 and "did you mean 'curve'" in err.problem


def test_missing_required_key(tmp_path):
    err = error_of(write(tmp_path, "track:\n  - {type: curve, length_m: 5}\n"))
    assert err.key == "track[0].radius_m" and err.line == 2 and "missing" in err.problem


@pytest.mark.parametrize(
    ("text", "key", "line"),
    [
        ("profiles:\n  wheel: no_such_wheel\n", "profiles.wheel", 2),
        ("contact:\n  rail_condition: icy\n", "contact.rail_condition", 2),
        ("vehicle:\n  parameters: my_train.yaml\n", "vehicle.parameters", 2),
        ("irregularities:\n  lateral: lat.csv\n", "irregularities.lateral", 2),
    ],
)
def test_missing_file(tmp_path, text, key, line):
    err = error_of(write(tmp_path, text))
    assert err.key == key and err.line == line and "not found" in err.problem


def test_relative_file_is_taken_from_the_scenario_folder(tmp_path):
    (tmp_path / "lat.csv").write_text("distance_m,lateral_mm\n0,0\n10,1\n")
    sc = load_scenario(write(tmp_path, "irregularities:\n  lateral: lat.csv\n"))
    assert sc.irregularities.lateral == (tmp_path / "lat.csv").resolve()


def test_wrong_list_length(tmp_path):
    err = error_of(write(tmp_path, "run:\n  initial:\n    wheelset_lateral_mm: [1, 2, 3]\n"))
    assert err.key == "run.initial.wheelset_lateral_mm" and err.line == 3


def test_duration_and_distance_exclusive(tmp_path):
    err = error_of(write(tmp_path, "run:\n  duration_s: 1\n  distance_m: 10\n"))
    assert err.key == "run.duration_s" and err.line == 2


def test_run_past_end_of_track(tmp_path):
    err = error_of(
        write(tmp_path, "track: [{type: tangent, length_m: 50}]\nrun: {distance_m: 60}\n")
    )
    assert err.key == "run.distance_m" and "past the end" in err.problem


def test_two_transitions_in_a_row(tmp_path):
    text = "track:\n  - {type: transition, length_m: 5}\n  - {type: transition, length_m: 5}\n"
    err = error_of(write(tmp_path, text))
    assert err.key == "track[1].type" and err.line == 3


def test_invalid_yaml_gives_the_line(tmp_path):
    err = error_of(write(tmp_path, "run:\n  speed_kmh: [70\n  duration_s: 1\n"))
    assert err.line is not None and "not valid YAML" in err.problem


def test_duplicate_key(tmp_path):
    err = error_of(write(tmp_path, "run:\n  speed_kmh: 70\n  speed_kmh: 80\n"))
    assert err.key == "run.speed_kmh" and err.line == 3 and "duplicate" in err.problem


def test_unknown_scenario_type(tmp_path):
    err = error_of(write(tmp_path, "type: rnu\n"))
    assert err.key == "type" and err.line == 1 and "did you mean 'run'" in err.problem


def test_missing_scenario_file(tmp_path):
    err = error_of(tmp_path / "nope.yaml")
    assert err.file == tmp_path / "nope.yaml" and "cannot read" in err.problem


def test_scenario_error_is_a_value_error():
    assert issubclass(ScenarioError, ValueError)


# --------------------------------------------------------------------------- documentation
def test_readme_documents_every_key():
    readme = (REPO / "scenarios" / "README.md").read_text(encoding="utf-8")
    for key, *_ in config.reference_rows(RunScenario):
        assert f"`{key}`" in readme, f"scenarios/README.md does not document {key}"
    # and the whole table (units, defaults, ranges) is the one the schema generates
    assert reference_markdown() in readme, "regenerate the table in scenarios/README.md"


def test_every_key_has_a_unit_or_is_a_name():
    # keys with a dimension carry the unit in their name; the others are names, flags, ratios
    for key, unit, _default, _rng, doc in config.reference_rows(RunScenario):
        assert doc, f"{key} has no description"
        if unit and unit not in ("-", "state units"):
            suffix = key.rsplit(".", 1)[-1]
            assert "_" in suffix, f"{key} has units {unit} but no unit suffix"


def test_section_classes_are_the_documented_ones():
    assert TransitionSection(length=1.0).length == 1.0
    left = CurveSection(length=1.0, radius=500.0, direction="left", cant=0.1)
    assert left.curvature == pytest.approx(-1 / 500) and left.signed_cant == pytest.approx(-0.1)


def test_round_trip_of_non_default_values(tmp_path):
    (tmp_path / "vert.csv").write_text("distance_m,vertical_mm\n0,0\n10,1\n")
    p = write(
        tmp_path,
        """
        description: every section changed
        vehicle: {wheelset: independent, flange: free, flange_ring_inertia_kgm2: 4.5,
                  flange_bearing_diameter_mm: 800}
        profiles: {rail_inclination: '1:20', gauge_mm: 1437, s_split_mm: -28.5}
        contact: {model: fastsim, parameters: {bound: elliptic}, nx: 12, ny: 8,
                  rail_condition: wet, mu_flange: 0.15}
        track:
          - {type: tangent, length_m: 12.5}
          - {type: transition, length_m: 30}
          - {type: curve, length_m: 40, radius_m: 600, direction: left, cant_mm: 80}
        irregularities: {vertical: vert.csv, scale: 0.5}
        run:
          speed_kmh: 95
          duration_s: 1.5
          initial: {wheelset_lateral_mm: [1.5, -0.5], wheelset_yaw_mrad: [0.2, 0]}
          solver: {method: Radau, rtol: 1e-4, max_step_s: 0.001}
        """,
    )
    sc = load_scenario(p)
    assert sc.track[2].curvature == pytest.approx(-1 / 600)
    assert sc.contact.parameters == {"bound": "elliptic"}
    assert sc.contact.mu_flange == 0.15 and sc.contact.mu_tread is None
    assert sc.vehicle.flange_bearing_diameter == pytest.approx(0.8)
    assert scenario_from_text(sc.to_yaml(), source=p) == sc


def test_invalid_profile_content_is_refused(tmp_path):
    (tmp_path / "worn.txt").write_text("0 0\n1 abc\n")
    err = error_of(write(tmp_path, "profiles:\n  wheel: worn.txt\n"))
    assert err.key == "profiles.wheel" and "invalid profile" in err.problem


def test_unknown_key_in_a_track_section(tmp_path):
    err = error_of(write(tmp_path, "track:\n  - type: tangent\n    radius_m: 300\n"))
    assert err.key == "track[0].radius_m" and err.line == 3 and "length_m" in err.problem


def test_extends_missing_file(tmp_path):
    err = error_of(write(tmp_path, "type: run\nextends: nowhere.yaml\n"))
    assert err.key == "extends" and err.line == 2 and "not found" in err.problem


def test_boolean_is_not_a_number(tmp_path):
    err = error_of(write(tmp_path, "run:\n  speed_kmh: true\n"))
    assert err.key == "run.speed_kmh" and "expected a number" in err.problem
    err = error_of(write(tmp_path, "contact:\n  nx: 10.5\n"))
    assert err.key == "contact.nx" and "whole number" in err.problem


def test_relative_files_are_taken_from_the_file_that_names_them(tmp_path):
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "lat.csv").write_text("distance_m,lateral_mm\n0,0\n10,1\n")
    write(tmp_path / "base", "irregularities: {lateral: lat.csv}\n", "base.yaml")
    sc = load_scenario(write(tmp_path, "extends: base/base.yaml\nrun: {speed_kmh: 50}\n"))
    assert sc.irregularities.lateral == (tmp_path / "base" / "lat.csv").resolve()


# --------------------------------------------------------------------------- issue 9 inputs
@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n  # and another\n"])
def test_empty_scenario_is_refused(tmp_path, text):
    """An empty file used to run the default 5.9 s simulation; it says what a scenario needs."""
    p = tmp_path / "s.yaml"
    p.write_text(text)
    err = error_of(p)
    assert err.file == p and "empty" in err.problem and "type: run" in err.problem
    with pytest.raises(ScenarioError, match="empty"):
        scenario_from_text(text)


def test_explicit_empty_mapping_and_type_only_are_valid(tmp_path):
    """`type: run` is the documented shortest scenario; `{}` says "all defaults" explicitly."""
    assert isinstance(load_scenario(write(tmp_path, "type: run\n")), RunScenario)
    assert isinstance(load_scenario(write(tmp_path, "{}\n")), RunScenario)


def test_empty_base_file_is_refused(tmp_path):
    (tmp_path / "base.yaml").write_text("# nothing yet\n")
    err = error_of(write(tmp_path, "extends: base.yaml\nrun: {speed_kmh: 50}\n"))
    assert err.file == tmp_path / "base.yaml" and "empty" in err.problem


@pytest.mark.parametrize(
    "data, problem, line",
    [
        ("type: run\n".encode("utf-16"), "UTF-16", None),
        (b"type: run\n" + bytes(range(256)), "binary", 2),
        ("type: run\nname: caf\u00e9\n".encode("latin-1"), "not UTF-8", 2),
    ],
    ids=["utf-16", "binary", "latin-1"],
)
def test_scenario_that_is_not_utf8_names_the_file(tmp_path, data, problem, line):
    """Was `error: 'utf-8' codec can't decode ...` without the file."""
    p = tmp_path / "s.yaml"
    p.write_bytes(data)
    err = error_of(p)
    assert err.file == p and problem in err.problem and err.line == line
    assert str(err).startswith(str(p))


def test_utf8_with_byte_order_mark_is_read(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_bytes("\ufeffname: caf\u00e9\n".encode())
    assert load_scenario(p).name == "caf\u00e9"


def test_unreasonably_large_output_is_refused(tmp_path):
    """output_interval_s: 1e-12 passed validation and then died with a MemoryError after
    writing an empty file; it is refused naming the key, its line, the size and what to
    change. 100 m at 60 km/h is 6 s: 6e12 samples."""
    err = error_of(write(tmp_path, "type: run\nrun:\n  output_interval_s: 1e-12\n"))
    assert err.key == "run.output_interval_s" and err.line == 3
    assert "6e+12 samples" in err.problem and "TB" in err.problem and "2 GB" in err.problem
    assert "run.duration_s" in err.problem and "run.distance_m" in err.problem


def test_output_size_estimate_and_the_longest_default_rate_run(tmp_path):
    """samples = floor(T / dt) + 1; an hour at the default 5 ms is 720 001 samples, about
    1.1 GB with the ~193 channels of the standard layout: under the 2 GB limit, accepted."""
    sc = load_scenario(
        write(tmp_path, "track: [{type: tangent, length_m: 1.0e5}]\nrun: {duration_s: 3600}\n")
    )
    samples, channels = sc.output_estimate()
    assert samples == 720001
    assert channels == 193  # solid TKS: standard_channels(2, ("axle",))
    assert samples * channels * 8 < 2e9


def test_rail_profile_given_as_the_wheel_is_refused(tmp_path):
    """Was "no flange face between the flange tip and s_split" at model build, naming
    neither the file nor the key; the shipped files say `# kind: ...`."""
    err = error_of(write(tmp_path, "type: run\nprofiles:\n  wheel: UIC60\n"))
    assert err.key == "profiles.wheel" and err.line == 3
    assert "UIC60.txt: is a rail profile (# kind: rail)" in err.problem
    assert "profiles.wheel needs a wheel profile" in err.problem
    err = error_of(write(tmp_path, "type: flange_climb\nprofiles: {rail: S1002}\n"))
    assert err.key == "profiles.rail" and "is a wheel profile (# kind: wheel)" in err.problem
