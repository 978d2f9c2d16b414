"""Regression: every shipped run scenario gives the results recorded before the right-hand
side became data-driven (issue 11), within the integrator tolerance.

The references (``tests/data/regression/<scenario>.npz``) were written by
``python tools/make_regression_references.py`` with the source tree before the change (its
commit is in each file's ``meta``); those of the full vehicle's scenarios, which did not
exist before, with the data-driven model that introduced them (they hold later changes to
it, such as a new integrator, to its results). Each holds, every 5th output sample, per wheel Y, Q,
Y/Q and the tread and flange friction power, per wheelset the angle of attack, the lateral
displacement from the local track and the body's lateral DOF, the frame's lateral DOF, the
total friction power and the running resistance, and the run's summary table.

**The integrator tolerance.** The reference is uncertain because of the integrator alone,
and by how much is measured: the reference tool runs every scenario ten more times with the
same tree, changed only below what the integrator resolves (rtol and atol ten times
tighter; atol changed by -1e-6, 1e-6, 3e-6 of itself; the speed by -1e-12, 1e-12, 3e-12 of
itself; the start by 1, 2, 3 nm). The tighter run shows the reference's integration error;
the perturbed ones how far it moves when only round-off changes, which the adaptive step
control and the contact search (points placed to 10 nm) carry into the dynamics: in flange
impacts a force spike moves by a sample. The largest difference of a quantity to these ten
runs over the run is stored in the reference file (``tol_<quantity>``; for the lateral
displacements 0.02-3 µm, the angles of attack 0.003-0.9 µrad, max Y/Q of the summary
1e-5-5e-4; Y, Q and Y/Q at a sample up to 4.4 kN, 20 kN and 0.015 where a spike moves).

A model with the same physics and other floating-point operations, such as the data-driven
one, is one more draw from that spread, and ten draws understate its extent: among the
reference's own check runs the largest exceeds the second largest by a factor of 1.04 in
the median and up to 2.0 at the 90th percentile of the quantities. The test therefore
allows **twice** the stored tolerance (the data-driven model measured at most 1.96 times it,
curve_R250_pks_solid's angle of attack; everywhere else at most 1.01 times), plus round-off:
1e-9 of the channel's largest value (quantities that are exactly zero, such as the flange
power on straight track, must stay zero). It still sees small physics: a primary lateral
stiffness 1 % higher moves curve_R250_tks_solid's angle of attack by 19.5, the frame's
lateral displacement by 11 and the wheelsets' by 8.7 times the stored tolerance.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from model_probe import regression_tool

from bogiesim.scenario import load_scenario
from bogiesim.simulation.simulate import run_scenario

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = sorted((ROOT / "tests" / "data" / "regression").glob("*.npz"))


def test_every_shipped_run_scenario_has_a_reference():
    shipped = {p.stem for p in regression_tool().run_scenarios(ROOT)}
    assert shipped == {p.stem for p in REFERENCES}


@pytest.mark.slow
@pytest.mark.parametrize("reference", REFERENCES, ids=lambda p: p.stem)
def test_shipped_scenario_reproduces_its_reference(reference, tmp_path):
    tool = regression_tool()
    ref = dict(np.load(reference))
    meta = json.loads(str(ref.pop("meta")))
    scenario = load_scenario(ROOT / "scenarios" / meta["scenario"])
    # The references were made with Hertz's normal contact (the only normal model of their
    # trees); kik_piotrowski became the scenario default afterwards (issue 10), so the
    # references keep their model
    # The references hold scipy RK45's step sequence, which DOPRI5 with scipy's step control
    # reproduces to round-off; the default integrator (BS23 with PI control, issue 12) takes
    # other steps, whose differences the integrator tolerance below does not cover (measured:
    # the frame's lateral displacement on straight_disturbance 0.23 um = 18.8 times the
    # allowed 12 nm; docs/dynamics.md), so the references keep their integrator
    # The references' irregularities were interpolated linearly (the only interpolation of
    # their trees); vehicle_straight_irregular takes the cubic spline since (issue 12: it
    # moves Y/Q by up to 0.0056 and the friction power by up to 1.9 % of its peak there,
    # docs/dynamics.md), so the references keep the linear one
    solver = dataclasses.replace(scenario.run.solver, method="DOPRI5", step_control="standard")
    scenario = dataclasses.replace(
        scenario,
        contact=dataclasses.replace(scenario.contact, normal="hertz"),
        irregularities=dataclasses.replace(scenario.irregularities, interpolation="linear"),
        run=dataclasses.replace(scenario.run, solver=solver),
    )
    result = run_scenario(scenario, tmp_path / "run.h5")
    assert result.status == "completed", result.message
    new = tool.read_record(tmp_path / "run.h5")
    np.testing.assert_allclose(new["time"], ref["time"], rtol=0, atol=1e-12)
    failures = []
    for key in [k for k in ref if k.startswith("tol_")]:
        q = key[4:]
        expected = ref[q]
        allowed = 2.0 * float(ref[key]) + 1e-9 * float(np.max(np.abs(expected), initial=0.0))
        worst = float(np.max(np.abs(new[q] - expected), initial=0.0))
        if worst > allowed:
            failures.append(f"{q}: {worst:.3g} > {allowed:.3g}")
    assert not failures, f"{meta['scenario']}: " + "; ".join(failures)
