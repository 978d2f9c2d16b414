"""Regression: every shipped run scenario gives the results recorded before the right-hand
side became data-driven (issue 11), within the integrator tolerance.

The references (``tests/data/regression/<scenario>.npz``) were written by
``python tools/make_regression_references.py`` with the source tree before the change (its
commit is in each file's ``meta``). Each holds, every 5th output sample, per wheel Y, Q,
Y/Q and the tread and flange friction power, per wheelset the angle of attack, the lateral
displacement from the local track and the body's lateral DOF, the frame's lateral DOF, the
total friction power and the running resistance, and the run's summary table.

**The integrator tolerance** of a quantity is the largest difference, over the run, between
the reference (RK45 at the scenario's rtol 1e-4, atol 1e-6) and the same scenario run ten
times tighter (rtol 1e-5, atol 1e-7) by the same tree: the reference is uncertain by about
that much because of the integrator alone, so a model with the same physics must land
within it. It is stored per quantity in the reference file (the lateral displacements to
0.02-2 µm, the angles of attack to 0.007-0.6 µrad, Y/Q at a sample to 2e-4-0.015 where the
flange impacts are sharp, max Y/Q of the summary to 5e-6-5e-4). On top of it only
round-off: 1e-9 of the channel's largest value (quantities that are exactly zero, such as
the flange power on straight track, must stay zero).
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from bogiesim.scenario import load_scenario
from bogiesim.simulation.simulate import run_scenario

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = sorted((ROOT / "tests" / "data" / "regression").glob("*.npz"))


def _tool():
    """The reference tool (one definition of what a record holds and how it is read)."""
    path = ROOT / "tools" / "make_regression_references.py"
    spec = importlib.util.spec_from_file_location("make_regression_references", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_shipped_run_scenario_has_a_reference():
    shipped = {p.stem for p in _tool().run_scenarios(ROOT)}
    assert shipped == {p.stem for p in REFERENCES}


@pytest.mark.slow
@pytest.mark.parametrize("reference", REFERENCES, ids=lambda p: p.stem)
def test_shipped_scenario_reproduces_its_reference(reference, tmp_path):
    tool = _tool()
    ref = dict(np.load(reference))
    meta = json.loads(str(ref.pop("meta")))
    scenario = load_scenario(ROOT / "scenarios" / meta["scenario"])
    result = run_scenario(scenario, tmp_path / "run.h5")
    assert result.status == "completed", result.message
    new = tool.read_record(tmp_path / "run.h5")
    np.testing.assert_allclose(new["time"], ref["time"], rtol=0, atol=1e-12)
    failures = []
    for q, expected in ref.items():
        if q.startswith("tol_") or q in ("time", "distance"):
            continue
        allowed = float(ref[f"tol_{q}"]) + 1e-9 * float(np.max(np.abs(expected), initial=0.0))
        worst = float(np.max(np.abs(new[q] - expected), initial=0.0))
        if worst > allowed:
            failures.append(f"{q}: {worst:.3g} > {allowed:.3g}")
    assert not failures, f"{meta['scenario']}: " + "; ".join(failures)
