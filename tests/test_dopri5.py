"""The compiled Dormand-Prince 5(4) integrator (``run.solver.method: DOPRI5``) against
scipy's RK45, its reference.

DOPRI5 implements the tableau, error norm, step control, initial step and dense output of
scipy's RK45 (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I, II.4) in
compiled code: on a smooth ODE its steps and samples are scipy's to round-off; on the
vehicle it is held to the thresholds of issue 12 on every shipped run scenario with the
default contact: max |ΔY/Q| ≤ 0.005, angle of attack within 0.1 mrad, friction power and
running resistance within 1 %.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from model_probe import regression_tool
from scipy import integrate

from bogiesim.scenario import load_scenario
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation.simulate import initial_step, run_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_initial_step_is_scipys():
    # the oracle: scipy's own RK45 picks its first step with select_initial_step
    def fun(t, y):
        return np.array([y[1], -4.0 * y[0] - 0.1 * y[1]])

    y0 = np.array([1e-3, 0.2])
    solver = integrate.RK45(fun, 0.0, y0, 2.0, rtol=1e-4, atol=1e-6)
    mine = initial_step(fun, 0.0, y0, fun(0.0, y0), 2.0, np.inf, 4, 1e-4, 1e-6)
    assert mine == solver.h_abs


def test_dense_state_is_scipys_continuous_extension():
    # the oracle: scipy's RkDenseOutput on the same step of a harmonic oscillator
    def fun(t, y):
        return np.array([y[1], -y[0]])

    solver = integrate.RK45(fun, 0.0, np.array([1.0, 0.0]), 10.0, rtol=1e-6, atol=1e-9)
    solver.step()
    dense = solver.dense_output()
    q = solver.K.T.dot(solver.P)
    out = np.empty(2)
    for t in np.linspace(solver.t_old, solver.t, 7):
        D.dense_state(t, solver.t_old, solver.t - solver.t_old, solver.y_old, q, out)
        # same polynomial, other summation order: round-off only
        np.testing.assert_allclose(out, dense(t), rtol=0, atol=1e-15)


def _run(scenario, method: str, path: Path) -> dict:
    solver = dataclasses.replace(scenario.run.solver, method=method)
    sc = dataclasses.replace(scenario, run=dataclasses.replace(scenario.run, solver=solver))
    result = run_scenario(sc, path)
    assert result.status == "completed", result.message
    return regression_tool().read_record(path)


@pytest.mark.slow
@pytest.mark.parametrize("path", regression_tool().run_scenarios(ROOT), ids=lambda p: p.stem)
def test_dopri5_holds_to_scipy_rk45(path, tmp_path):
    scenario = load_scenario(path)  # its own contact (the default, kik_piotrowski) and tolerances
    ref = _run(scenario, "RK45", tmp_path / "rk45.h5")
    new = _run(scenario, "DOPRI5", tmp_path / "dopri5.h5")
    np.testing.assert_array_equal(new["time"], ref["time"])
    # issue 12's thresholds: absolute for Y/Q [-] and the angle of attack [rad]
    assert np.max(np.abs(new["Y_Q"] - ref["Y_Q"])) <= 0.005
    assert np.max(np.abs(new["angle_of_attack"] - ref["angle_of_attack"])) <= 1e-4
    # friction power and running resistance within 1 % of the run's largest value (a
    # relative error per sample is undefined where they pass near zero)
    for q in ("friction_power", "running_resistance"):
        scale = np.max(np.abs(ref[q]))
        assert np.max(np.abs(new[q] - ref[q])) <= 0.01 * scale, q
