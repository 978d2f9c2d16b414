"""Integrator driver: scipy's ODE solvers on the bogie model, events, and the recorder.

:func:`simulate` steps one of ``scipy.integrate``'s solvers (the ``OdeSolver`` classes that
``solve_ivp`` drives, used step by step so that the run streams its samples to the result
file, shows progress and stops cleanly), samples the dense output at the output interval,
re-evaluates the right-hand side kernel there (:meth:`bogiesim.simulation.model.Model.evaluate`:
what is recorded is what was integrated) and stops with a status:

- ``completed``: the end time was reached (the end of the track or the scenario's duration);
- ``derailed``: a wheel lifted more than the threshold: checked at every output sample
  and at the end of every solver step, the crossing is located on the step's dense output
  (brentq on the largest lift minus the threshold) and recorded as a last sample there;
- ``failed``: the solver failed, or the state blew up (non-finite, or a wheelset moved
  laterally more than the threshold);
- ``budget_exceeded``: the run used up its :class:`~bogiesim.simulation.budget.Budget`
  (``run.budget``: solver steps, wall time, or a stall of tiny steps from a chattering
  contact); the message names the limit, the wheel whose contact was switching between
  tread and flange and where, and the key to change;
- ``interrupted``: Ctrl-C (KeyboardInterrupt) between two steps.

:func:`run_scenario` ties a scenario, the model and the result file together.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import integrate, optimize

from bogiesim import __version__
from bogiesim.contact.fields import WR_SSPLIT
from bogiesim.profiles import flange_face_angle
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation import criteria
from bogiesim.simulation.budget import Budget, BudgetExceeded, BudgetMeter, RecentStates
from bogiesim.simulation.model import Evaluation, Model, build_model, initial_state
from bogiesim.simulation.results import ResultWriter, standard_channels
from bogiesim.vehicle.bogie import (
    N_WHEELSETS,
    REGIONS,
    SIDES,
    axlebox_dofs,
    body_dofs,
    spin_parts,
    wheelset_name,
)

METHODS: dict[str, type[integrate.OdeSolver]] = {
    "RK45": integrate.RK45,
    "RK23": integrate.RK23,
    "DOP853": integrate.DOP853,
    "Radau": integrate.Radau,
    "BDF": integrate.BDF,
    "LSODA": integrate.LSODA,
}

#: result-file quantity -> column of the kernel's contact record
CONTACT_COLUMNS = {
    "normal_force": K.C_N,
    "long_force": K.C_FX,
    "lat_force": K.C_FY,
    "spin_moment": K.C_MZ,
    "creep_long": K.C_XI,
    "creep_lat": K.C_ETA,
    "creep_spin": K.C_PHI,
    "a": K.C_A,
    "b": K.C_B,
    "penetration": K.C_PEN,
    "track_y": K.C_YTRACK,
    "wheel_y": K.C_S,
    "rail_y": K.C_U,
    "contact_angle": K.C_GAMMA,
    "friction_power": K.C_POWER,
    "lead": K.C_LEAD,
    "rolling_radius": K.C_R,
    "tgamma": K.C_TGAMMA,
}
#: channels beyond the standard layout, name -> units
EXTRA_CONTACT_UNITS = {"lead": "m", "rolling_radius": "m", "tgamma": "N"}


@dataclass
class SimulationResult:
    """What a run did: status, message, last time and the solver statistics."""

    status: str
    message: str
    t_end: float  # [s] last time reached
    n_samples: int
    stats: dict = field(default_factory=dict)


def result_channels(model: Model) -> dict[str, str]:
    """The channels (name -> units) that :func:`sample_channels` fills for this model."""
    ch = standard_channels(N_WHEELSETS, spin_parts(model.design))
    for iw in range(N_WHEELSETS):
        ws = wheelset_name(iw)
        for side in SIDES:
            for region in REGIONS:
                for q, units in EXTRA_CONTACT_UNITS.items():
                    ch[f"contacts/{ws}/{side}/{region}/{q}"] = units
        ch[f"criteria/{ws}/lateral_displacement"] = "m"
    ch["criteria/friction_power"] = "W"
    ch["criteria/tgamma"] = "N"
    return ch


def flange_angle_max(model: Model) -> float:
    """Largest flange angle of the wheel's flange face [rad] (S1002: 70 deg), used for
    Nadal's limit while the flange is not in contact."""
    return flange_face_angle(model.wheel, float(model.wr[0, WR_SSPLIT]))


def sample_channels(model: Model, ev: Evaluation, beta_max: float) -> dict[str, float]:
    """One output sample of the result layout from an evaluation of the right-hand side."""
    y = ev.y
    out: dict[str, float] = {
        "time": ev.t,
        "distance": float(ev.totals[K.G_S]),
        "track/curvature": float(ev.totals[K.G_KAPPA]),
        "track/cant": float(model.track.cant(ev.totals[K.G_S])),
    }
    bodies = body_dofs(y)
    bodies.update(axlebox_dofs(y, model.vehicle.primary.semi_spacing))
    for body, dofs in bodies.items():
        for dof, val in dofs.items():
            out[f"bodies/{body}/{dof}"] = val
    parts = spin_parts(model.design)
    mu_flange = model.par[K.P_MU_FLANGE]
    for iw in range(N_WHEELSETS):
        ws = wheelset_name(iw)
        for part in parts:
            out[f"spin/{ws}/{part}"] = float(y[model.layout.spin(iw, part)])
        for js, side in enumerate(SIDES):
            for jr, region in enumerate(REGIONS):
                rec = ev.contacts[iw, js, jr]
                for q, col in CONTACT_COLUMNS.items():
                    out[f"contacts/{ws}/{side}/{region}/{q}"] = float(rec[col])
            w = ev.wheels[iw, js]
            Y, Q = float(w[K.W_Y]), float(w[K.W_Q])
            in_flange = ev.contacts[iw, js, 1, K.C_N] > 0.0
            beta = float(ev.contacts[iw, js, 1, K.C_GAMMA]) if in_flange else beta_max
            out[f"criteria/{ws}/{side}/Y"] = Y
            out[f"criteria/{ws}/{side}/Q"] = Q
            out[f"criteria/{ws}/{side}/Y_Q"] = float(criteria.y_over_q(Y, Q))
            out[f"criteria/{ws}/{side}/nadal_limit"] = float(criteria.nadal_limit(beta, mu_flange))
            out[f"criteria/{ws}/{side}/wheel_lift"] = float(w[K.W_LIFT])
        out[f"criteria/{ws}/angle_of_attack"] = float(ev.wheelsets[iw, K.S_AOA])
        out[f"criteria/{ws}/track_shift_force"] = float(ev.wheelsets[iw, K.S_H])
        out[f"criteria/{ws}/lateral_displacement"] = float(ev.wheelsets[iw, K.S_YREL])
    out["criteria/running_resistance"] = float(ev.totals[K.G_RESIST])
    out["criteria/friction_power"] = float(ev.totals[K.G_POWER])
    out["criteria/tgamma"] = float(ev.contacts[..., K.C_TGAMMA].sum())
    return out


#: The derailment stop is located to this time [s] (brentq's xtol): at a lift rate of even
#: 10 m/s the recorded lift is then within 1e-11 m of the limit.
LIFT_TIME_TOLERANCE = 1e-12


class _LiftWatch:
    """The derailment stop: the largest wheel lift against its limit [m], the crossing
    located in time on the solver's dense output (an event with root finding)."""

    def __init__(self, model: Model, limit: float):
        self.model = model
        self.limit = limit

    def exceeded(self, ev: Evaluation) -> bool:
        return bool(np.max(ev.wheels[:, :, K.W_LIFT]) > self.limit)

    def exceeded_at(self, t: float, y: np.ndarray) -> bool:
        return bool(np.max(self.model.wheel_lift(t, y)) > self.limit)

    def crossing(self, dense, t_a: float, t_b: float) -> Evaluation:
        """The evaluation where the largest lift reaches the limit in [t_a, t_b] (at or
        below it at t_a, above at t_b), by brentq on the dense output."""

        def excess(t: float) -> float:
            return float(np.max(self.model.wheel_lift(t, dense(t)))) - self.limit

        t_c = optimize.brentq(excess, t_a, t_b, xtol=LIFT_TIME_TOLERANCE)
        return self.model.evaluate(t_c, dense(t_c))

    def message(self, ev: Evaluation) -> str:
        lift = ev.wheels[:, :, K.W_LIFT]
        iw, js = np.unravel_index(np.argmax(lift), lift.shape)
        return (
            f"{wheelset_name(iw)} {SIDES[js]} wheel lifted {lift[iw, js] * 1e3:.3f} mm "
            f"(limit {self.limit * 1e3:g} mm) at t = {ev.t:.6f} s, "
            f"s = {ev.totals[K.G_S]:.3f} m"
        )


def chatter_text(model: Model, recent: RecentStates) -> str:
    """Where the contact chattered over the solver steps kept in ``recent``: the wheel whose
    touching regions (tread, flange) changed most often, how often, and over which lateral
    displacement of its wheelset; or that no contact switched."""
    states = recent.states()
    if not states:
        return "no step taken"
    flags, ylat = [], []
    for t, y in states:
        ev = model.evaluate(t, y)
        flags.append(ev.contacts[:, :, :, K.C_N] > 0.0)
        ylat.append(ev.wheelsets[:, K.S_YREL].copy())
    flags, ylat = np.array(flags), np.array(ylat)  # (n, wheelset, side, region), (n, wheelset)
    switches = np.any(flags[1:] != flags[:-1], axis=-1).sum(axis=0)  # (wheelset, side)
    window = f"t = {states[0][0]:.6g} to {states[-1][0]:.6g} s"
    iw, js = np.unravel_index(np.argmax(switches), switches.shape)
    if switches[iw, js] == 0:
        return f"no wheel switched contact regions in {window}"
    touched = flags[:, iw, js].any(axis=0)
    regions = " and ".join(r for r, on in zip(REGIONS, touched, strict=True) if on)
    return (
        f"{wheelset_name(iw)} {SIDES[js]} wheel switched its contact ({regions}) "
        f"{switches[iw, js]} times in {window}, at wheelset lateral displacement "
        f"{ylat[:, iw].min() * 1e3:.3f} to {ylat[:, iw].max() * 1e3:.3f} mm: a contact jump of "
        "the profiles (profiles.wheel, profiles.rail) or too tight a tolerance "
        "(run.solver.rtol, run.solver.atol)"
    )


def end_time(model: Model, requested: float) -> float:
    """The run's end time [s]: ``requested``, shortened so that the leading wheelset stays
    on the track (its local track frame is a+ ahead of the bogie centre)."""
    room = model.track.length - model.start_distance - model.vehicle.semi_wheelbase
    return max(0.0, min(requested, room / model.speed))


def simulate(
    model: Model,
    y0: np.ndarray,
    t_end: float,
    *,
    method: str = "RK45",
    rtol: float = 1e-4,
    atol: float = 1e-6,
    max_step: float | None = None,
    output_interval: float = 0.005,
    wheel_lift_stop: float = 0.005,
    lateral_stop: float = 0.040,
    on_sample: Callable[[Evaluation], None] | None = None,
    progress: Callable[[float, float], None] | None = None,
    budget: Budget | None = None,
) -> SimulationResult:
    """Integrate the model from ``y0`` at t = 0 to ``t_end`` [s].

    Parameters
    ----------
    model : Model
        The assembled model (:func:`bogiesim.simulation.model.build_model`).
    y0 : ndarray
        Initial state (:func:`bogiesim.simulation.model.initial_state`).
    t_end : float
        End time [s].
    method : str
        A scipy solver: ``RK45, RK23, DOP853, Radau, BDF, LSODA``.
    rtol, atol : float
        Solver tolerances (atol in state units: m, rad, m/s, rad/s).
    max_step : float or None
        Largest step [s].
    output_interval : float
        Sampling interval [s] of ``on_sample``.
    wheel_lift_stop, lateral_stop : float
        Stop as ``derailed`` when a wheel lift reaches this value [m] (an event: the last
        sample is at the located crossing, within :data:`LIFT_TIME_TOLERANCE` in time);
        as ``failed`` beyond this lateral displacement of a wheelset in the bogie's track
        frame [m] (a blow-up guard, checked at step ends: in a curve it differs from the
        displacement under the wheelset by the chord offset, 3.3 mm at R = 250 m).
    on_sample : callable
        Called with each output :class:`~bogiesim.simulation.model.Evaluation` (t = 0
        included; after a derailment stop, the last one is at the stop time).
    progress : callable
        Called with (t, wall seconds) after every step.
    budget : Budget, optional
        Limits on steps, wall time and stalls (default :class:`Budget`'s); a run out of it
        stops as ``budget_exceeded`` with the reason and where the contact chattered.

    Returns
    -------
    SimulationResult
    """
    if method not in METHODS:
        raise ValueError(f"solver method {method!r} unknown; valid: {', '.join(METHODS)}")
    if not (t_end > 0.0 and math.isfinite(t_end)):
        raise ValueError(f"t_end must be a positive finite time [s], got {t_end!r}")
    if not output_interval > 0.0:
        raise ValueError(f"output_interval must be > 0 [s], got {output_interval!r}")
    kwargs = {"rtol": rtol, "atol": atol}
    if max_step is not None:
        kwargs["max_step"] = max_step
    nfev0 = model.nfev
    wall0 = time.perf_counter()
    solver = METHODS[method](model.rhs, 0.0, np.array(y0, dtype=float), t_end, **kwargs)
    n_out = int(math.floor(t_end / output_interval + 1e-9))
    times = np.arange(n_out + 1) * output_interval
    if times[-1] < t_end - 1e-12:
        times = np.append(times, t_end)
    lift = _LiftWatch(model, wheel_lift_stop)
    status, message = "completed", f"reached t = {t_end:g} s"
    nsteps = 0
    n_samples = 0
    t_stop = None  # time of the derailment stop
    meter = BudgetMeter(budget or Budget(key="run.budget"))
    recent = RecentStates(spacing=output_interval)

    def emit(ev: Evaluation) -> None:
        nonlocal n_samples
        if on_sample is not None:
            on_sample(ev)
        n_samples += 1

    try:
        ev = model.evaluate(0.0, solver.y)
        emit(ev)
        next_i = 1
        if lift.exceeded(ev):
            status, message, t_stop = "derailed", lift.message(ev), 0.0
        while status == "completed" and solver.status == "running":
            t_old = solver.t
            msg = solver.step()
            nsteps += 1
            if solver.status == "failed":
                status, message = "failed", f"solver {method} failed at t = {solver.t:.5g} s: {msg}"
                break
            y = solver.y
            if not np.all(np.isfinite(y)):
                status, message = "failed", f"non-finite state at t = {solver.t:.5g} s"
                break
            ylat = np.abs(y[[K.WS[0] + 1, K.WS[1] + 1]])
            if ylat.max() > lateral_stop:
                status, message = (
                    "failed",
                    f"wheelset lateral displacement {ylat.max() * 1e3:.1f} mm "
                    f"> {lateral_stop * 1e3:g} mm at t = {solver.t:.5g} s (state blow-up)",
                )
                break
            # this step's output samples, then its end, against the lift limit: the first
            # point beyond it stops the run with a last sample at the located crossing
            dense = solver.dense_output() if next_i < times.size else None
            t_ok, t_over = t_old, None
            while next_i < times.size and times[next_i] <= solver.t:
                ev = model.evaluate(float(times[next_i]), dense(times[next_i]))
                if lift.exceeded(ev):
                    t_over = ev.t
                    break
                emit(ev)
                t_ok = ev.t
                next_i += 1
            if t_over is None and lift.exceeded_at(solver.t, y):
                t_over = solver.t
            if t_over is not None:
                ev = lift.crossing(dense or solver.dense_output(), t_ok, t_over)
                emit(ev)
                status, message, t_stop = "derailed", lift.message(ev), ev.t
                break
            if progress is not None:
                progress(solver.t, time.perf_counter() - wall0)
            recent.append(solver.t, y)
            meter.check(solver.t)
    except BudgetExceeded as exc:
        status, message = "budget_exceeded", f"{exc.reason}; {chatter_text(model, recent)}"
    except KeyboardInterrupt as exc:  # its text, if any, is the reason (run: SIGTERM)
        reason = str(exc) or "interrupted by the user"
        status, message = "interrupted", f"{reason} at t = {solver.t:.5g} s"
    t_last = float(solver.t) if t_stop is None else t_stop
    wall = time.perf_counter() - wall0
    stats = {
        "method": method,
        "rtol": rtol,
        "atol": atol,
        "nfev": model.nfev - nfev0,
        "njev": int(getattr(solver, "njev", 0)),
        "nlu": int(getattr(solver, "nlu", 0)),
        "nsteps": nsteps,
        "wall_time_s": wall,
        "simulated_time_s": t_last,
        "real_time_factor": t_last / wall if wall > 0 else float("inf"),
    }
    return SimulationResult(status, message, t_last, n_samples, stats)


def run_scenario(
    scenario,
    output: str | Path,
    *,
    progress: Callable[[float, float], None] | None = None,
    model: Model | None = None,
) -> SimulationResult:
    """Simulate a validated run scenario and write its result file ``output`` (HDF5).

    The file is written as it goes (``output.partial`` until closed), so that a run that
    stops early still leaves a valid file with everything up to that point and its status.
    """
    model = model or build_model(scenario)
    rs = scenario.run
    t_end = end_time(model, rs.end_time(model.track.length))
    if t_end <= 0.0:
        raise ValueError(
            f"run: nothing to simulate (start at {rs.start_distance:g} m on a "
            f"{model.track.length:g} m track with the leading wheelset "
            f"{model.vehicle.semi_wheelbase:g} m ahead)"
        )
    y0 = initial_state(model, rs.initial, start=rs.initial.start)
    beta_max = flange_angle_max(model)
    attrs = {
        "wheel_design": model.design.label,
        "speed_m_s": model.speed,
        "bogiesim_version": __version__,
    }
    with ResultWriter(output, scenario.to_yaml(), result_channels(model), attrs=attrs) as w:
        result = simulate(
            model,
            y0,
            t_end,
            method=rs.solver.method,
            rtol=rs.solver.rtol,
            atol=rs.solver.atol,
            max_step=rs.solver.max_step,
            output_interval=rs.output_interval,
            wheel_lift_stop=rs.wheel_lift_stop,
            lateral_stop=rs.lateral_stop,
            on_sample=lambda ev: w.append(sample_channels(model, ev, beta_max)),
            progress=progress,
            budget=Budget.from_settings(rs.budget, "run.budget"),
        )
        w.set_solver_statistics(result.stats)
        w.set_status(result.status, result.message)
    return result
