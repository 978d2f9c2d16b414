"""Bounded work: every integration ends, with a status and a reason, never a hang.

A :class:`Budget` limits one integration (or one case made of several) three ways:

- ``max_steps``: solver steps in all;
- ``max_wall_s``: wall-clock time [s];
- a **stall**: ``stall_steps`` consecutive steps that together advance the simulated time
  by less than ``stall_advance_s`` [s]. This is the signature of a contact that chatters
  (a wheel jumping between two contact points, e.g. the flange root and the flange face of
  S1002 on UIC60): the error control then takes ever smaller steps and the run would crawl.

A :class:`BudgetMeter` counts against a budget; :func:`integrate` steps a scipy
``OdeSolver`` under it like ``scipy.integrate.solve_ivp`` (the same steps, output sampled
on the dense output at ``t_eval``, one terminal event located by ``brentq`` as ``solve_ivp``
does), but keeps only the output samples (memory does not grow with the number of internal
steps) and the last :data:`RECENT_STEPS` step states, from which the caller can say where a
stalled run chattered. ``docs/simulator_api.md`` describes the API.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.integrate import OdeSolver
from scipy.integrate._ivp.ivp import METHODS as _SOLVERS

#: step states kept for the diagnosis of a stall: the last ones, and as many spaced in time
RECENT_STEPS = 64
#: brentq tolerance of the terminal event, as scipy.integrate.solve_ivp (4 machine epsilons)
_EVENT_TOL = 4 * np.finfo(float).eps


@dataclass(frozen=True)
class Budget:
    """Limits on the work of one integration or case (see the module docstring).

    ``key`` is the scenario section that sets it (``run.budget``), named in messages so
    that the user knows which key to change; None disables a limit.
    """

    max_steps: int | None = 2_000_000
    max_wall_s: float | None = 3600.0
    stall_steps: int | None = 20_000
    stall_advance_s: float = 1e-3
    key: str = "budget"

    @classmethod
    def from_settings(cls, settings, key: str) -> Budget:
        """The budget of a scenario's budget section (``BudgetSettings``)."""
        return cls(
            max_steps=settings.max_steps,
            max_wall_s=settings.max_wall_s,
            stall_steps=settings.stall_steps,
            stall_advance_s=settings.stall_advance,
            key=key,
        )


class BudgetExceeded(Exception):
    """An integration ran out of its :class:`Budget`: ``reason`` says which limit, at what
    simulated time, and which scenario key raises it."""

    def __init__(self, reason: str, limit: str, t: float):
        super().__init__(reason)
        self.reason = reason
        self.limit = limit  # "max_steps" | "max_wall_s" | "stall_steps"
        self.t = t


class BudgetMeter:
    """Counts the steps and wall time of one case against a :class:`Budget`.

    One meter may serve several integrations of a case (the rig's steady-state search
    integrates up to four times): the step count and the wall clock run on; the stall
    window restarts with :meth:`restart_window`.
    """

    def __init__(self, budget: Budget):
        self.budget = budget
        self.steps = 0
        self.wall0 = time.perf_counter()
        self._window: deque[float] = deque(maxlen=budget.stall_steps or 1)

    def restart_window(self) -> None:
        self._window.clear()

    def wall(self) -> float:
        return time.perf_counter() - self.wall0

    def check(self, t: float) -> None:
        """Count one step that reached time ``t`` [s]; raise :class:`BudgetExceeded` when a
        limit is passed."""
        b = self.budget
        self.steps += 1
        if b.max_steps is not None and self.steps > b.max_steps:
            raise BudgetExceeded(
                f"{b.max_steps} solver steps at t = {t:.6g} s without finishing "
                f"(raise {b.key}.max_steps)",
                "max_steps",
                t,
            )
        if b.max_wall_s is not None and self.steps % 16 == 0 and self.wall() > b.max_wall_s:
            raise BudgetExceeded(
                f"{b.max_wall_s:g} s of wall time at t = {t:.6g} s without finishing "
                f"(raise {b.key}.max_wall_s)",
                "max_wall_s",
                t,
            )
        if b.stall_steps is None:
            return
        win = self._window
        win.append(t)
        if len(win) == win.maxlen and win[-1] - win[0] < b.stall_advance_s:
            raise BudgetExceeded(
                f"stalled: {b.stall_steps} solver steps advanced the simulated time by only "
                f"{win[-1] - win[0]:.3g} s (< {b.key}.stall_advance_ms = "
                f"{b.stall_advance_s * 1e3:g} ms) before t = {t:.6g} s",
                "stall_steps",
                t,
            )


class RecentStates:
    """The states of the last :data:`RECENT_STEPS` solver steps, and of as many earlier steps
    at least ``spacing`` [s] apart: bounded memory, enough to say where a run chattered (a
    stall shows in the last steps, a slow limit cycle in the spaced ones)."""

    def __init__(self, spacing: float, n: int = RECENT_STEPS):
        self.spacing = spacing
        self.last: deque = deque(maxlen=n)
        self.spaced: deque = deque(maxlen=n)

    def append(self, t: float, y: np.ndarray) -> None:
        self.last.append((t, y.copy()))
        if not self.spaced or t - self.spaced[-1][0] >= self.spacing:
            self.spaced.append((t, self.last[-1][1]))

    def states(self) -> list[tuple[float, np.ndarray]]:
        """(t, y) in time order, each step once."""
        seen = {t for t, _ in self.last}
        return [p for p in self.spaced if p[0] not in seen] + list(self.last)

    def __len__(self) -> int:
        return len(self.states())


@dataclass
class BoundedSolution:
    """What :func:`integrate` returns (the fields of ``solve_ivp``'s result it needs)."""

    t: np.ndarray  # output times [s]: t_eval up to the end, or (t0, t_end) without t_eval
    y: np.ndarray  # states there, shape (n, len(t))
    status: int  # 0: end time reached, 1: the terminal event, -1: the solver failed
    message: str
    t_event: float | None  # time of the terminal event [s]
    nsteps: int


def integrate(
    fun: Callable[[float, np.ndarray], np.ndarray],
    t_span: tuple[float, float],
    y0: np.ndarray,
    *,
    meter: BudgetMeter,
    method: str = "LSODA",
    t_eval: np.ndarray | None = None,
    event: Callable[[float, np.ndarray], float] | None = None,
    recent: RecentStates | None = None,
    **options,
) -> BoundedSolution:
    """``solve_ivp(fun, t_span, y0, method, t_eval=t_eval, events=event, **options)`` with
    one terminal ``event`` (any crossing of zero), under ``meter``'s budget.

    The steps, the output samples and the located event are those of ``solve_ivp``
    (scipy 1.10-1.17: the same solver, dense output and brentq), so results do not change
    by running under a budget. Only the samples at ``t_eval`` (or, without it, the start
    and the end) are kept. ``recent`` receives ``(t, y)`` of every step. Raises
    :class:`BudgetExceeded` from the meter.
    """
    t0, tf = float(t_span[0]), float(t_span[1])
    solver = solver_class(method)(fun, t0, np.asarray(y0, dtype=float), tf, **options)
    meter.restart_window()
    ts: list = [np.array([t0])] if t_eval is None else []
    ys: list = [np.asarray(y0, dtype=float)[:, None]] if t_eval is None else []
    i_eval = 0
    g = event(t0, solver.y) if event is not None else None
    status, t_event, nsteps = None, None, 0
    message = ""
    while status is None:
        message = solver.step()
        nsteps += 1
        if solver.status == "finished":
            status = 0
        elif solver.status == "failed":
            status = -1
            break
        t_old, t, y = solver.t_old, solver.t, solver.y
        if recent is not None:
            recent.append(t, y)
        sol = None
        if event is not None:
            g_new = event(t, y)
            if (g <= 0.0 <= g_new) or (g >= 0.0 >= g_new):
                sol = solver.dense_output()
                t = _locate(event, sol, t_old, t)
                y = sol(t)
                status, t_event = 1, t
            g = g_new
        if t_eval is None:
            if status is not None:
                ts.append(np.array([t]))
                ys.append(np.asarray(y)[:, None])
        else:
            i_new = int(np.searchsorted(t_eval, t, side="right"))
            if i_new > i_eval:
                sol = sol or solver.dense_output()
                ts.append(t_eval[i_eval:i_new])
                ys.append(np.atleast_2d(sol(t_eval[i_eval:i_new])).reshape(len(y0), -1))
                i_eval = i_new
        if status is None:
            meter.check(t)
    if status == -1 and t_eval is None:
        ts.append(np.array([solver.t]))
        ys.append(np.asarray(solver.y)[:, None])
    t_out = np.concatenate(ts) if ts else np.empty(0)
    y_out = np.hstack(ys) if ys else np.empty((len(y0), 0))
    return BoundedSolution(t_out, y_out, status, message or "", t_event, nsteps)


def _locate(event, sol, t_a: float, t_b: float) -> float:
    """The root of event(t, sol(t)) in [t_a, t_b], as solve_ivp's solve_event_equation."""
    return optimize.brentq(lambda s: event(s, sol(s)), t_a, t_b, xtol=_EVENT_TOL, rtol=_EVENT_TOL)


def solver_class(method: str) -> type[OdeSolver]:
    """The scipy solver class of a method name (``RK45``, ``LSODA``, ...)."""
    return _SOLVERS[method]
