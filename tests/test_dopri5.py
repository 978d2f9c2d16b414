"""The compiled integrators (``run.solver.method: DOPRI5``, ``BS23``; ``step_control:
standard | pi``; ``RKC``, tests/test_rkc.py; ``ROS34PW2``, tests/test_rosw.py) against
scipy's RK45, their reference.

DOPRI5 and BS23 implement the tableau, error norm, step control, initial step and dense
output of scipy's RK45 and RK23 (Dormand & Prince 1980; Bogacki & Shampine 1989; Hairer,
Nørsett & Wanner, Solving ODEs I, II.4) in compiled code: on a smooth ODE their steps and
samples are scipy's to round-off; the PI control is Gustafsson's (ACM TOMS 17, 1991). On the
vehicle the steps sit at the method's stability boundary (Hairer & Wanner, Solving ODEs II,
IV.2), and every compiled method and control is held to the thresholds of issue 12 on every
shipped run scenario with the default contact: max |ΔY/Q| ≤ 0.005, angle of attack within
0.1 mrad, friction power and running resistance within 1 %.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from model_probe import regression_tool
from scipy import integrate

from bogiesim.analysis.stability import StateInfo, jacobian, state_steps
from bogiesim.scenario import load_scenario
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import initial_step, run_scenario, simulate

ROOT = Path(__file__).resolve().parents[1]
CURVE = ROOT / "scenarios" / "curve_R250.yaml"


def _pi_solver(base):
    """scipy's ``base`` (RK45, RK23) with Gustafsson's PI step control (ACM TOMS 17, 1991):
    after an accepted step ``h *= clip(0.9 err^(-0.7/k) err_old^(0.4/k), 0.2, 10)`` (not
    above 1 after a rejection), k = error estimator order + 1, err_old the last accepted
    error (>= 1e-4, 1e-4 at the start); a rejection as scipy's. Written here from the
    formula, independently of the kernel."""
    from scipy.integrate._ivp.rk import rk_step

    class PI(base):
        err_old = 1e-4

        def _step_impl(self):
            t, y, k = self.t, self.y, self.error_estimator_order + 1
            min_step = 10 * np.abs(np.nextafter(t, np.inf) - t)
            h_abs = min(max(self.h_abs, min_step), self.max_step)
            rejected = False
            while True:
                if h_abs < min_step:
                    return False, self.TOO_SMALL_STEP
                t_new = min(t + h_abs, self.t_bound)
                h = t_new - t
                h_abs = abs(h)
                y_new, f_new = rk_step(self.fun, t, y, self.f, h, self.A, self.B, self.C, self.K)
                scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
                err = self._estimate_error_norm(self.K, h, scale)
                if err < 1:
                    factor = 0.9 * err ** (-0.7 / k) * self.err_old ** (0.4 / k)
                    factor = min(10.0, max(0.2, factor)) if err > 0 else 10.0
                    if rejected:
                        factor = min(1.0, factor)
                    self.err_old = max(err, 1e-4)
                    break
                h_abs *= max(0.2, 0.9 * err**self.error_exponent)
                rejected = True
            self.h_previous, self.y_old = h, y
            self.t, self.y, self.f, self.h_abs = t_new, y_new, f_new, h_abs * factor
            return True, None

    return PI


#: steps compared with the reference's (before the rough right-hand side lifts round-off)
FIRST_STEPS = 24


def _short_model(normal: str = "hertz"):
    sc = load_scenario(CURVE)
    sc = dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=normal))
    model = build_model(sc)
    return model, initial_state(model, sc.run.initial, start=sc.run.initial.start)


def _step_ends(model, y0, t_end, **kw) -> np.ndarray:
    ends = []
    simulate(model, y0, t_end, progress=lambda t, _wall: ends.append(t), **kw)
    return np.array(ends)


def _scipy_step_ends(solver) -> np.ndarray:
    ends = []
    while solver.status == "running":
        solver.step()
        ends.append(solver.t)
    return np.array(ends)


@pytest.mark.parametrize(
    ("method", "control", "reference"),
    [("BS23", "standard", integrate.RK23), ("BS23", "pi", _pi_solver(integrate.RK23)),
     ("DOPRI5", "pi", _pi_solver(integrate.RK45))],
)  # fmt: skip
def test_compiled_steps_are_the_references(method, control, reference):
    # the oracle: scipy's RK23 (BS23 standard), and scipy's classes with the PI formula
    # written out above, stepped on the same right-hand side over 0.1 s of the tangent
    # (60-80 steps, Hertz contact: cheap)
    model, y0 = _short_model()
    mine = _step_ends(model, y0, 0.1, method=method, step_control=control)
    h0 = initial_step(model.rhs, 0.0, y0, model.rhs(0.0, y0), 0.1, np.inf,
                      reference.error_estimator_order, 1e-4, 1e-6)  # fmt: skip
    ref = _scipy_step_ends(reference(model.rhs, 0.0, y0, 0.1, rtol=1e-4, atol=1e-6, first_step=h0))
    assert mine.size > FIRST_STEPS and ref.size > FIRST_STEPS
    # the stages are summed in another order than numpy's: round-off (measured 1e-15 of t
    # over these steps); later one of the rough right-hand side's calls (a contact point
    # appearing) lifts it to 1e-9 in one step, after which the two are two draws of the step
    # sequence (DOPRI5 after 27-40 steps, BS23 not within 0.1 s)
    np.testing.assert_allclose(mine[:FIRST_STEPS], ref[:FIRST_STEPS], rtol=1e-12, atol=0)


def _stability_boundary(scheme) -> float:
    """Where the method's stability function R(z) = 1 + z b^T (I - z A)^-1 1 leaves the
    unit disc on the negative real axis (DOPRI5 3.31, BS23 2.51: Hairer & Wanner II, IV.2)."""
    b = scheme.B
    a = np.zeros((b.size, b.size))
    a[:, : scheme.A.shape[1]] = scheme.A  # scipy stores RK45's A without its zero column

    def growth(x):
        z = -x
        return abs(1.0 + z * b @ np.linalg.solve(np.eye(len(b)) - z * a, np.ones(len(b)))) - 1.0

    from scipy.optimize import brentq

    return brentq(growth, 1.0, 6.0)


@pytest.mark.parametrize(
    ("method", "scheme"), [("DOPRI5", integrate.RK45), ("BS23", integrate.RK23)]
)
def test_steps_in_the_curve_sit_at_the_stability_boundary(method, scheme):
    # docs/dynamics.md: with the default contact the steps are limited by stability, not by
    # accuracy: the wheelset's vertical/roll mode on the strips' Hunt-Crossley damping is a
    # real eigenvalue of ~-3600 1/s, and the PI control holds h |lambda| just inside the
    # method's boundary on the real axis. The oracle: the eigenvalues of the central-
    # difference Jacobian at the run's end and the method's own stability function
    sc = load_scenario(CURVE)
    run = dataclasses.replace(sc.run, start_distance=80.0, distance=3.0)
    sc = dataclasses.replace(sc, run=run)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    ends = _step_ends(model, y0, 0.15, method=method, step_control="pi")
    result = simulate(model, y0, 0.15, method=method, step_control="pi")
    h = np.median(np.diff(ends[len(ends) // 2 :]))  # the settled second half
    steps = state_steps(StateInfo(tuple(model.layout.names())))
    lam = np.linalg.eigvals(jacobian(model, result.y_end, steps))
    fastest = lam[np.argmax(np.abs(lam))]
    assert abs(fastest.imag) < 1e-3 * abs(fastest.real)  # a real (overdamped) mode
    # measured 1.000 for both (scipy's control: 0.98, oscillating about it); 3 % either
    # way: the eigenvalue is the central-difference Jacobian's at one state, the steps'
    # median spans 0.07 s of curve in which the flange load breathes
    assert 0.97 <= h * abs(fastest) / _stability_boundary(scheme) <= 1.03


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


def _run(scenario, method: str, path: Path, control: str | None = None) -> dict:
    solver = dataclasses.replace(scenario.run.solver, method=method, step_control=control)
    sc = dataclasses.replace(scenario, run=dataclasses.replace(scenario.run, solver=solver))
    result = run_scenario(sc, path)
    assert result.status == "completed", result.message
    return regression_tool().read_record(path)


@pytest.fixture(scope="module")
def rk45_records(tmp_path_factory):
    """scipy RK45's record of a scenario, run once per scenario for all compiled methods."""
    cache = {}

    def record(path: Path) -> dict:
        if path not in cache:
            out = tmp_path_factory.mktemp(path.stem) / "rk45.h5"
            cache[path] = _run(load_scenario(path), "RK45", out)
        return cache[path]

    return record


#: the compiled methods and step controls held to RK45: the default (BS23, PI), the first
#: compiled default (DOPRI5, scipy's control), RKC (its own control, rkc.f's) and the
#: Rosenbrock-W ROS34PW2 and ROS34PW2T (PI, tests/test_rosw.py); DOPRI5 with PI steps as
#: the PI formula says (test_compiled_steps_are_the_references)
COMPILED = [("BS23", "pi"), ("DOPRI5", "standard"), ("RKC", "standard"), ("ROS34PW2", "pi"),
            ("ROS34PW2T", "pi")]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(("method", "control"), COMPILED, ids=lambda v: v)
@pytest.mark.parametrize("path", regression_tool().run_scenarios(ROOT), ids=lambda p: p.stem)
def test_compiled_holds_to_scipy_rk45(path, method, control, rk45_records, tmp_path):
    scenario = load_scenario(path)  # its own contact (the default, kik_piotrowski) and tolerances
    ref = rk45_records(path)
    new = _run(scenario, method, tmp_path / "compiled.h5", control)
    np.testing.assert_array_equal(new["time"], ref["time"])
    # issue 12's thresholds: absolute for Y/Q [-] and the angle of attack [rad]
    assert np.max(np.abs(new["Y_Q"] - ref["Y_Q"])) <= 0.005
    assert np.max(np.abs(new["angle_of_attack"] - ref["angle_of_attack"])) <= 1e-4
    # friction power and running resistance within 1 % of the run's largest value (a
    # relative error per sample is undefined where they pass near zero)
    for q in ("friction_power", "running_resistance"):
        scale = np.max(np.abs(ref[q]))
        assert np.max(np.abs(new[q] - ref[q])) <= 0.01 * scale, q
