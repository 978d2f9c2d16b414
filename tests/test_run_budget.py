"""Bounded work in a run and in the flange rig (issue 16): a run or a rig case out of its
budget ends with status ``budget_exceeded``, the limit, where the contact was and the key
to change, and never replaces an earlier result."""

from __future__ import annotations

import dataclasses

import pytest

from bogiesim.experiments import climb
from bogiesim.experiments import flange_contact as fc
from bogiesim.resources import find_data_file
from bogiesim.scenario import scenario_from_text
from bogiesim.simulation.results import load_results
from bogiesim.simulation.simulate import run_scenario

RUN = """
type: run
vehicle: {{wheelset: solid, flange: fixed}}
track:
  - {{type: tangent, length_m: 30}}
run:
  speed_kmh: 60
  duration_s: 0.2
  initial: {{wheelset_lateral_mm: [2.0, 2.0]}}
  budget: {budget}
"""

#: the budget holds for scipy's RK45 and the compiled methods (which check it per block)
METHODS = ("RK45", "DOPRI5", "BS23")


def _run_text(budget: str, method: str) -> str:
    return RUN.format(budget=budget) + f"  solver: {{method: {method}}}\n"


@pytest.mark.parametrize("method", METHODS)
def test_a_run_out_of_steps_stops_with_the_key_to_raise(tmp_path, method):
    # 0.2 s at ~2 ms per RK45 step needs ~100 steps: 30 are not enough
    sc = scenario_from_text(_run_text("{max_steps: 30}", method))
    result = run_scenario(sc, tmp_path / "r.h5")
    assert result.status == "budget_exceeded"
    assert "30 solver steps" in result.message and "run.budget.max_steps" in result.message
    res = load_results(tmp_path / "r.h5")
    assert res.status == "budget_exceeded" and 0.0 < res.time[-1] < 0.2
    # the samples recorded until the stop are all there, each at the output interval
    assert res.time.size == int(res.time[-1] / 0.005 + 1e-9) + 1


@pytest.mark.parametrize("method", METHODS)
def test_a_stalled_run_says_where_and_keeps_the_earlier_result(tmp_path, method):
    out = tmp_path / "r.h5"
    done = run_scenario(scenario_from_text(_run_text("{}", method)), out)
    assert done.status == "completed"
    # a stall threshold no step can meet: 20 steps must advance 1 s
    text = _run_text("{stall_steps: 20, stall_advance_ms: 1000}", method)
    stalled = scenario_from_text(text)
    result = run_scenario(stalled, out)
    assert result.status == "budget_exceeded" and "stalled: 20 solver steps" in result.message
    # the diagnosis of the contact (on straight track at 2 mm: tread contacts only)
    assert "no wheel switched contact regions" in result.message
    assert load_results(out).status == "completed"  # not replaced
    assert load_results(tmp_path / "r.budget_exceeded.h5").status == "budget_exceeded"


def test_budget_keys_are_validated():
    from bogiesim.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="run.budget.stall_steps"):
        scenario_from_text(RUN.format(budget="{stall_steps: 2}"))
    with pytest.raises(ScenarioError, match="max_wal"):
        scenario_from_text(RUN.format(budget="{max_wal_s: 2}"))


RIG = """
extends: {base}
rig:
  budget: {{stall_steps: 10, stall_advance_ms: 1000}}
"""


def test_a_rig_case_out_of_budget_has_its_status_and_reason(tmp_path):
    path = tmp_path / "rig.yaml"
    path.write_text(RIG.format(base=find_data_file("flange_climb.yaml", "scenarios")))
    r = fc.run_case(fc.CaseSpec("TKS", 125e3, 80e3, 0.015, 0.25, str(path)))
    assert r.status == "budget_exceeded"
    assert "rig.budget.stall_advance_ms" in r.message and "lateral position" in r.message
    c = climb.run_climb(climb.ClimbSpec("PKS", 0.3, 0.01, str(path)))
    assert c.status == "budget_exceeded" and "climb test" in c.message and not c.climbed


def test_the_issue_rail_has_no_steady_state_at_80_kN_and_says_why(tmp_path):
    # UIC60 raised 0.05 mm between u = -34 and -30 mm (issue 16): at Y_G = 80 kN the wheel
    # chatters between the flange root and the flange face (a contact jump); the case ends
    # as no_steady_state with the number of switches and the lateral positions
    src = find_data_file("UIC60.txt", "profiles").read_text().splitlines()
    lines = []
    for line in src:
        cells = line.split()
        if len(cells) == 2 and not line.startswith("#") and -34 <= float(cells[0]) <= -30:
            line = f"{cells[0]} {float(cells[1]) - 0.05:.7f}"
        lines.append(line)
    rail = tmp_path / "rail.txt"
    rail.write_text("\n".join(lines) + "\n")
    sc = tmp_path / "sc.yaml"
    base = find_data_file("flange_climb.yaml", "scenarios")
    # Hertz: its multi-point contact jumps there (the strip contact of kik_piotrowski is
    # continuous and finds a steady flange contact on this rail, docs/study.md)
    sc.write_text(f"extends: {base}\nprofiles: {{rail: {rail}}}\ncontact: {{normal: hertz}}\n")
    r = fc.run_case(fc.CaseSpec("TKS", 125e3, 80e3, 0.015, 0.25, str(sc)))
    assert r.status == "no_steady_state"
    assert "switched" in r.message and "flange face" in r.message and "mm" in r.message


def test_chatter_text_names_the_wheel_that_switched():
    """The diagnosis of a stall: states whose leading left wheel touches with its flange in
    every other step (pressed 7 mm to the left, yawed) name that wheel, how often it
    switched and the lateral displacement range it switched over."""
    from bogiesim.simulation.budget import RecentStates
    from bogiesim.simulation.model import build_model
    from bogiesim.simulation.simulate import chatter_text

    # Hertz: the nominal state then rests on the rails without penetration, so only the
    # flange switches (with the strips the tread's load also changes between the two poses)
    sc = scenario_from_text(RUN.format(budget="{}"))
    model = build_model(
        dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal="hertz"))
    )
    centred = model.nominal_state()
    pressed = centred.copy()
    pressed[model.layout.position("wheelset1", "y")] = -7e-3
    pressed[model.layout.position("wheelset1", "yaw")] = -0.01
    assert model.evaluate(0.0, pressed).contacts[0, 0, 1, 0] > 0.0  # the flange touches
    assert model.evaluate(0.0, centred).contacts[0, 0, 1, 0] == 0.0
    recent = RecentStates(spacing=1.0)
    for k in range(5):  # centred, pressed, centred, ...: four switches
        recent.append(1e-4 * k, pressed if k % 2 else centred)
    text = chatter_text(model, recent)
    # (the nominal state rests on the rails without penetration: only the flange switches)
    assert text.startswith("wheelset1 left wheel switched its contact (flange) 4 times")
    assert "-7.000 to 0.000 mm" in text
