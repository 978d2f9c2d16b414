"""Bounded work (issue 16): the budget's step loop against scipy and analytic solutions, and
every limit ending an integration with its reason instead of a hang."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bogiesim.simulation.budget import (
    Budget,
    BudgetExceeded,
    BudgetMeter,
    RecentStates,
    integrate,
)

UNLIMITED = Budget(max_steps=None, max_wall_s=None, stall_steps=None)


def oscillator(t, y):
    """Damped harmonic oscillator, omega0 = 2 pi rad/s, damping ratio 0.05."""
    w, z = 2 * math.pi, 0.05
    return np.array([y[1], -(w**2) * y[0] - 2 * z * w * y[1]])


def test_same_steps_samples_and_event_as_solve_ivp():
    # the oracle is scipy itself: integrate must step the same solver the same way, so the
    # rig's and the climb test's numbers do not change under a budget (bit for bit)
    t_eval = np.arange(0.0, 3.0, 0.01)

    def crossing(t, y):  # the second downward zero crossing region: y = -0.5
        return y[0] + 0.5

    crossing.terminal = True
    ref = solve_ivp(oscillator, (0.0, 3.0), [1.0, 0.0], method="LSODA", rtol=1e-6,
                    atol=1e-10, t_eval=t_eval, events=crossing)  # fmt: skip
    sol = integrate(oscillator, (0.0, 3.0), [1.0, 0.0], meter=BudgetMeter(UNLIMITED),
                    method="LSODA", rtol=1e-6, atol=1e-10, t_eval=t_eval,
                    event=crossing)  # fmt: skip
    assert ref.status == sol.status == 1
    assert sol.t_event == ref.t_events[0][0]
    np.testing.assert_array_equal(sol.t, ref.t)
    np.testing.assert_array_equal(sol.y, ref.y)


def test_without_t_eval_only_the_end_is_kept():
    # bounded memory: thousands of internal steps, two states kept (start and end)
    sol = integrate(oscillator, (0.0, 20.0), [1.0, 0.0], meter=BudgetMeter(UNLIMITED),
                    method="RK45", rtol=1e-10, atol=1e-12)  # fmt: skip
    ref = solve_ivp(oscillator, (0.0, 20.0), [1.0, 0.0], method="RK45", rtol=1e-10,
                    atol=1e-12)  # fmt: skip
    assert sol.nsteps > 1000 and sol.y.shape == (2, 2)
    np.testing.assert_array_equal(sol.y[:, -1], ref.y[:, -1])


def test_event_located_at_the_analytic_time():
    # y' = -y from 1: y = 0.5 at t = ln 2; brentq on the dense output to 4 eps, the
    # interpolant's error (RK45 at rtol 1e-10) sets the tolerance
    def half(t, y):
        return y[0] - 0.5

    sol = integrate(lambda t, y: -y, (0.0, 5.0), [1.0], meter=BudgetMeter(UNLIMITED),
                    method="RK45", rtol=1e-10, atol=1e-12, event=half)  # fmt: skip
    assert sol.status == 1
    assert sol.t_event == pytest.approx(math.log(2.0), abs=1e-8)


def test_max_steps_ends_with_the_key_to_raise():
    meter = BudgetMeter(Budget(max_steps=50, max_wall_s=None, stall_steps=None, key="run.budget"))
    with pytest.raises(BudgetExceeded) as info:
        integrate(oscillator, (0.0, 100.0), [1.0, 0.0], meter=meter, method="RK45",
                  rtol=1e-10, atol=1e-12)  # fmt: skip
    assert info.value.limit == "max_steps" and "run.budget.max_steps" in info.value.reason
    assert meter.steps == 51


def test_wall_time_ends_the_integration():
    meter = BudgetMeter(Budget(max_steps=None, max_wall_s=1e-9, stall_steps=None))
    with pytest.raises(BudgetExceeded) as info:
        integrate(oscillator, (0.0, 100.0), [1.0, 0.0], meter=meter, method="RK45")
    # checked every 16 steps (a clock read per step would cost more than a cheap step)
    assert info.value.limit == "max_wall_s" and meter.steps == 16


def relay(t, y):
    """y' = -sign(y): a relay (dry-friction-like) discontinuity at y = 0. An explicit solver
    reaches y = 0 at t = 0.1 from y = 0.1 and then chatters across it with ever smaller
    steps: the signature of a chattering contact."""
    return np.array([-1.0 if y[0] > 0 else 1.0])


def test_a_chattering_right_hand_side_stalls():
    budget = Budget(max_steps=10**6, max_wall_s=None, stall_steps=200, stall_advance_s=1e-3)
    recent = RecentStates(spacing=1e-3)
    with pytest.raises(BudgetExceeded) as info:
        integrate(relay, (0.0, 1.0), [0.1], meter=BudgetMeter(budget), method="RK45",
                  rtol=1e-8, atol=1e-12, recent=recent)  # fmt: skip
    exc = info.value
    assert exc.limit == "stall_steps" and "stalled" in exc.reason
    # it stalls where the sign switches: after the analytic arrival at y = 0 (t = 0.1)
    assert exc.t == pytest.approx(0.1, abs=1e-3)
    # the last steps switch sides of y = 0 within the error control's reach (atol 1e-12;
    # 1e-9 leaves room for the step that lands near zero)
    ys = np.array([y[0] for _t, y in recent.last])
    assert np.any(ys > 0) and np.any(ys < 0) and np.abs(ys).max() < 1e-9
    # bounded: the last RECENT_STEPS steps and as many spaced ones, no more
    assert len(recent) <= 2 * recent.last.maxlen


def test_a_smooth_problem_is_not_stalled():
    # the oscillator with the rig's stall setting (5000 steps under 1 ms) runs to its end
    budget = Budget(max_steps=10**6, max_wall_s=None, stall_steps=5000, stall_advance_s=1e-3)
    sol = integrate(oscillator, (0.0, 5.0), [1.0, 0.0], meter=BudgetMeter(budget),
                    method="LSODA", rtol=1e-6, atol=1e-10)  # fmt: skip
    assert sol.status == 0 and sol.t[-1] == 5.0


def test_the_default_budgets_are_the_scenario_defaults():
    # one set of numbers: Budget()'s defaults are run.budget's, the rig's are rig.budget's
    from bogiesim.experiments.flange_contact import RIG_BUDGET
    from bogiesim.scenario import BudgetSettings, RigBudgetSettings

    assert Budget.from_settings(BudgetSettings(), "budget") == Budget()
    assert RIG_BUDGET == Budget.from_settings(RigBudgetSettings(), "rig.budget")
