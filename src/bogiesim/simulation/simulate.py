"""Integrator driver: the compiled BS23, DOPRI5, RKC or ROS34PW2 or scipy's ODE solvers on
the model, events, and the recorder.

:func:`simulate` runs a compiled embedded Runge-Kutta pair (``BS23``, the default, and
``DOPRI5``: scipy RK23's and RK45's methods in :mod:`bogiesim.simulation._dopri5_kernel`,
with scipy's or a PI step control), the compiled Runge-Kutta-Chebyshev method ``RKC``
(:mod:`bogiesim.simulation._rkc_kernel`), the compiled Rosenbrock-W method ``ROS34PW2``
(:mod:`bogiesim.simulation._rosw_kernel`), all in blocks of steps with no Python inside a
block, or
steps one of ``scipy.integrate``'s solvers (the ``OdeSolver`` classes that ``solve_ivp``
drives, used step by step so that the run streams its samples to the result file, shows
progress and stops cleanly), samples the dense output at the output interval, re-evaluates
the right-hand side kernel there (:meth:`bogiesim.simulation.model.Model.evaluate`: what is
recorded is what was integrated) and stops with a status:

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
- ``interrupted``: Ctrl-C (KeyboardInterrupt) between two steps (compiled methods: between two
  blocks, milliseconds apart).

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
from bogiesim.analysis.stability import StateInfo, state_steps
from bogiesim.contact.fields import WR_SSPLIT
from bogiesim.profiles import flange_face_angle
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation import _rkc_kernel as R
from bogiesim.simulation import _rosw_kernel as W
from bogiesim.simulation import criteria
from bogiesim.simulation.budget import Budget, BudgetExceeded, BudgetMeter, RecentStates
from bogiesim.simulation.model import Evaluation, Model, build_model, initial_state
from bogiesim.simulation.results import ResultWriter, standard_channels
from bogiesim.vehicle import fields as vehicle_fields
from bogiesim.vehicle.bogie import BODY_DOFS, REGIONS, SIDES, spin_parts
from bogiesim.vehicle.parameters import G_STANDARD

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
    """What a run did: status, message, last time, the solver statistics and the final
    state (to continue from: ``simulate(model, result.y_end, ...)``)."""

    status: str
    message: str
    t_end: float  # [s] last time reached
    n_samples: int
    stats: dict = field(default_factory=dict)
    #: the state at ``t_end`` (after a derailment stop at the located crossing; after a
    #: failure the last accepted step's)
    y_end: np.ndarray | None = field(default=None, repr=False)


def result_bodies(model: Model) -> tuple[str, ...]:
    """The bodies of ``/bodies/<name>/<dof>``: those with degrees of freedom, then the
    axleboxes (two per wheelset, derived from its motion)."""
    boxes = tuple(f"axlebox{i + 1}" for i in range(2 * len(model.wheelsets)))
    return model.layout.body_names + boxes


def result_channels(model: Model) -> dict[str, str]:
    """The channels (name -> units) that :func:`sample_channels` fills for this model."""
    ch = standard_channels(
        len(model.wheelsets), spin_parts(model.design), bodies=result_bodies(model)
    )
    for ws in model.wheelsets:
        for side in SIDES:
            for region in REGIONS:
                for q, units in EXTRA_CONTACT_UNITS.items():
                    ch[f"contacts/{ws}/{side}/{region}/{q}"] = units
        ch[f"criteria/{ws}/lateral_displacement"] = "m"
    ch["criteria/friction_power"] = "W"
    ch["criteria/tgamma"] = "N"
    for point in ride_points(model):
        for direction in RIDE_DIRECTIONS:
            ch[f"ride/carbody/{point}/{direction}"] = "m/s^2"
    return ch


#: the car body's accelerations recorded for ride: lateral (+y) and vertical (+z, down)
RIDE_DIRECTIONS = ("lateral", "vertical")


def ride_points(model: Model) -> dict[str, float]:
    """The car body's ride points, name -> x from its centre of mass [m]: ``centre`` and,
    above each bogie centre, ``bogie1`` (leading), ``bogie2``; none for a car body without
    degrees of freedom (the single bogie's, which follows the track)."""
    if "carbody" not in model.layout.body_names:
        return {}
    frames = [b for b in model.topology.bodies if b.name.startswith("frame")]
    carbody = model.topology.body("carbody")
    points = {"centre": 0.0}
    for i, f in enumerate(sorted(frames, key=lambda b: -b.x)):
        points[f"bogie{i + 1}"] = f.x - carbody.x
    return points


def ride_accelerations(model: Model, ev: Evaluation) -> dict[str, float]:
    """The car body's accelerations at its ride points [m/s^2]: the specific force (what an
    accelerometer fixed to the car body reads: acceleration less gravity) in car-body axes,
    the vertical one less the static 1 g. At the centre of mass it is the element forces
    over the mass (``B_FX..B_FZ``); at x along the car body the angular accelerations add
    α × (x, 0, 0) = (0, ψ̈ x, -θ̈ x) (relative to the car body's trajectory frame: the frame's
    own yaw acceleration V² dκ/ds is left out, < 3e-4 rad/s² in curve_R250's run-out); into
    the car body's axes by its small rotation θ: f - θ × f. In a steady curve the lateral
    one is the uncompensated acceleration the car body's roll changes, + toward the
    curve's centre."""
    points = ride_points(model)
    if not points:
        return {}
    lay, y, d = model.layout, ev.y, ev.dydt
    row = model.arrays.body_rows["carbody"]
    f0 = ev.bodies[row, K.B_FX : K.B_FZ + 1]
    roll, pitch, yaw = (y[lay.position("carbody", q)] for q in ("roll", "pitch", "yaw"))
    pitch_acc = d[lay.velocity("carbody", "pitch")]
    yaw_acc = d[lay.velocity("carbody", "yaw")]
    out = {}
    for point, x in points.items():
        fx, fy, fz = f0[0], f0[1] + yaw_acc * x, f0[2] - pitch_acc * x
        lateral = fy - (yaw * fx - roll * fz)
        vertical = fz - (roll * fy - pitch * fx) + G_STANDARD
        out[f"ride/carbody/{point}/lateral"] = float(lateral)
        out[f"ride/carbody/{point}/vertical"] = float(vertical)
    return out


def write_irregularities(writer: ResultWriter, track) -> None:
    """The track's irregularities as the run used them (a spectrum's realisation or the
    files, times their scale) into ``/track/irregularity/<lateral|vertical>/{distance,
    value}`` [m], static datasets over distance."""
    for direction in ("lateral", "vertical"):
        data = track.irregularity_data(direction)
        if data is None:
            continue
        distance, value = data
        base = f"track/irregularity/{direction}"
        writer.write_static(f"{base}/distance", distance, "m")
        writer.write_static(f"{base}/value", track.irregularity_scale * np.asarray(value), "m")


def write_vehicle_tables(writer: ResultWriter, model: Model) -> None:
    """The vehicle the run simulated, as its kernel tables: ``/model/<table>/<field>``
    (static datasets; units from the schema, ``bogiesim.vehicle.fields``), each with the
    attribute ``rows`` naming its rows (bodies, elements, wheelsets)."""
    arrays, topo = model.arrays, model.topology
    rows = {
        "bodies": [b.name for b in topo.bodies],
        "springs": list(arrays.spring_names),
        "contacts": list(topo.wheelsets),
    }
    for table, names in rows.items():
        data = getattr(arrays, table)
        for name, unit in vehicle_fields.units(table).items():
            writer.write_static(
                f"model/{table}/{name}", data[name], unit, attrs={"rows": ", ".join(names)}
            )


def write_nadal_reference(writer: ResultWriter, model: Model) -> None:
    """Nadal's limit at the wheel's steepest flange angle (Eq. 18 of the paper with β_max and
    the flange friction): static datasets ``/model/criteria/{flange_angle_max [rad],
    mu_flange [-], nadal_limit_steepest [-]}``, the derailment limit the run summary's
    ``min_nadal_margin`` uses (:func:`bogiesim.simulation.criteria.summary`)."""
    beta = flange_angle_max(model)
    mu = float(model.par[K.P_MU_FLANGE])
    writer.write_static("model/criteria/flange_angle_max", [beta], "rad")
    writer.write_static("model/criteria/mu_flange", [mu], "-")
    writer.write_static(criteria.NADAL_STEEPEST, [float(criteria.nadal_limit(beta, mu))], "-")


def flange_angle_max(model: Model) -> float:
    """Largest flange angle of the wheel's flange face [rad] (S1002: 70 deg), used for
    Nadal's limit while the flange is not in contact."""
    return flange_face_angle(model.wheel, float(model.wr[0, WR_SSPLIT]))


class SampleRecorder:
    """The output samples of one model in the result layout: :meth:`rows` turns a block of
    evaluations of the right-hand side (:class:`~bogiesim.simulation.model.Evaluation`
    fields with a leading sample axis, as the compiled integrator returns them) into one
    row of channel values per sample, in the order of :attr:`names`, with numpy operations
    over the whole block (no Python per sample: the recorder's cost, issue 12);
    :meth:`__call__` does the same for one evaluation (name -> value). The channel names,
    state indices and columns are worked out once here."""

    def __init__(self, model: Model, beta_max: float):
        self.model = model
        self.beta_max = beta_max
        self.mu_flange = float(model.par[K.P_MU_FLANGE])
        lay, names = model.layout, model.wheelsets
        self.names: list[str] = ["time", "distance", "track/curvature", "track/cant"]
        # bodies: a state index per dof (the last, zero column of the padded state where a
        # dof is not free); the axleboxes from their wheelset's dofs (lay.axlebox_dofs)
        self._body_index = []
        i = 0
        for body, dofs in lay.bodies:
            if not dofs:
                continue
            for dof in BODY_DOFS:
                self.names.append(f"bodies/{body}/{dof}")
                self._body_index.append(i + dofs.index(dof) if dof in dofs else -1)
            i += len(dofs)
        self._body_index = np.array(self._body_index, dtype=np.intp)
        col = {f"{b}/{d}": j for j, (b, d) in enumerate(
            (n.split("/")[1], n.split("/")[2]) for n in self.names[4:])}  # fmt: skip
        semi = model.topology.axlebox_semi_spacing
        self._boxes = []  # (wheelset's x, y, z, roll, yaw columns, arm d)
        for iw, ws in enumerate(names):
            for side in range(2):
                box = f"axlebox{2 * iw + side + 1}"
                self.names += [f"bodies/{box}/{dof}" for dof in BODY_DOFS]
                cols = tuple(col[f"{ws}/{dof}"] for dof in ("x", "y", "z", "roll", "yaw"))
                self._boxes.append((*cols, semi * (-1.0 if side == 0 else 1.0)))
        self._spin_index = np.array(
            [lay.spin(iw, part) for iw in range(len(names)) for part in spin_parts(model.design)],
            dtype=np.intp,
        )
        self.names += [f"spin/{ws}/{part}" for ws in names for part in spin_parts(model.design)]
        # contacts[wheelset, side, region, column] flattened in this order
        self.contact_cols = np.array(list(CONTACT_COLUMNS.values()))
        self.names += [
            f"contacts/{ws}/{side}/{region}/{q}"
            for ws in names
            for side in SIDES
            for region in REGIONS
            for q in CONTACT_COLUMNS
        ]
        self.names += [
            f"criteria/{ws}/{side}/{q}"
            for ws in names
            for side in SIDES
            for q in ("Y", "Q", "Y_Q", "nadal_limit", "wheel_lift")
        ]
        self.names += [
            f"criteria/{ws}/{q}"
            for ws in names
            for q in ("angle_of_attack", "track_shift_force", "lateral_displacement")
        ]
        self.names += ["criteria/running_resistance", "criteria/friction_power",
                       "criteria/tgamma"]  # fmt: skip
        self._ride = ride_points(model)
        if self._ride:
            self.names += [f"ride/carbody/{p}/{d}" for p in self._ride for d in RIDE_DIRECTIONS]
            self._carbody_row = model.arrays.body_rows["carbody"]
            self._carbody = tuple(lay.position("carbody", q) for q in ("roll", "pitch", "yaw"))
            self._carbody_acc = tuple(lay.velocity("carbody", q) for q in ("pitch", "yaw"))

    def rows(self, block: Evaluation) -> np.ndarray:
        """The channel values of a block of samples, shape (samples, len(names))."""
        t, y, dydt, contacts, wheels, wheelsets, totals, bodies = block
        n = len(t)
        parts = [
            np.asarray(t, dtype=float)[:, None],
            totals[:, [K.G_S, K.G_KAPPA]],
            np.asarray(self.model.track.cant(totals[:, K.G_S]), dtype=float)[:, None],
        ]
        padded = np.concatenate([y, np.zeros((n, 1))], axis=1)  # index -1: a dof not free
        dofs = padded[:, self._body_index]
        parts.append(dofs)
        zero = np.zeros(n)  # the axleboxes' pitch (they do not spin)
        for cx, cy, cz, croll, cyaw, d in self._boxes:
            x, lat, z, roll, yaw = (dofs[:, c] for c in (cx, cy, cz, croll, cyaw))
            parts.append(np.stack([x - yaw * d, lat, z + roll * d, roll, zero, yaw], axis=1))
        parts.append(y[:, self._spin_index])
        parts.append(contacts[..., self.contact_cols].reshape(n, -1))
        # every wheel at once ([wheelset, side] flattened)
        Y, Q = wheels[..., K.W_Y].reshape(n, -1), wheels[..., K.W_Q].reshape(n, -1)
        flange = contacts[:, :, :, 1]
        beta = np.where(flange[..., K.C_N] > 0.0, flange[..., K.C_GAMMA], self.beta_max)
        wheel = np.stack(
            [Y, Q, criteria.y_over_q(Y, Q), criteria.nadal_limit(beta.reshape(n, -1),
             self.mu_flange), wheels[..., K.W_LIFT].reshape(n, -1)], axis=2,
        )  # fmt: skip
        parts.append(wheel.reshape(n, -1))
        parts.append(wheelsets[:, :, [K.S_AOA, K.S_H, K.S_YREL]].reshape(n, -1))
        parts.append(totals[:, [K.G_RESIST, K.G_POWER]])
        parts.append(contacts[..., K.C_TGAMMA].reshape(n, -1).sum(axis=1)[:, None])
        if self._ride:
            parts.append(self._ride_rows(y, dydt, bodies))
        return np.concatenate(parts, axis=1)

    def _ride_rows(self, y, dydt, bodies) -> np.ndarray:
        """:func:`ride_accelerations` over a block: (samples, points x directions)."""
        f0 = bodies[:, self._carbody_row, K.B_FX : K.B_FZ + 1]
        roll, pitch, yaw = (y[:, i] for i in self._carbody)
        pitch_acc, yaw_acc = (dydt[:, i] for i in self._carbody_acc)
        out = []
        for x in self._ride.values():
            fx, fy, fz = f0[:, 0], f0[:, 1] + yaw_acc * x, f0[:, 2] - pitch_acc * x
            out.append(fy - (yaw * fx - roll * fz))
            out.append(fz - (roll * fy - pitch * fx) + G_STANDARD)
        return np.stack(out, axis=1)

    def __call__(self, ev: Evaluation) -> dict[str, float]:
        block = Evaluation(*(np.asarray(v, dtype=float)[None] for v in ev))
        return dict(zip(self.names, self.rows(block)[0].tolist(), strict=True))


def sample_channels(model: Model, ev: Evaluation, beta_max: float) -> dict[str, float]:
    """One output sample of the result layout from an evaluation of the right-hand side
    (:class:`SampleRecorder`; a run builds one recorder for all its samples)."""
    return SampleRecorder(model, beta_max)(ev)


#: Samples a run buffers between writes to its result file: h5py costs ~0.1-0.2 ms per
#: dataset write whatever its length, i.e. ~50 ms per flush of the bogie's 227 channels;
#: 1000 samples (5 s simulated at 5 ms) keep that near 1 % of a run (issue 12). A stop,
#: Ctrl-C or error still writes the buffer (ResultWriter's clean close).
RECORD_FLUSH_EVERY = 1000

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
            f"{self.model.wheelsets[iw]} {SIDES[js]} wheel lifted {lift[iw, js] * 1e3:.3f} mm "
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
        f"{model.wheelsets[iw]} {SIDES[js]} wheel switched its contact ({regions}) "
        f"{switches[iw, js]} times in {window}, at wheelset lateral displacement "
        f"{ylat[:, iw].min() * 1e3:.3f} to {ylat[:, iw].max() * 1e3:.3f} mm: a contact jump of "
        "the profiles (profiles.wheel, profiles.rail) or too tight a tolerance "
        "(run.solver.rtol, run.solver.atol)"
    )


class _Loop:
    """One integration of :func:`simulate`: steps, samples, stops; ``run()`` returns
    (status, message, stop time or None) and leaves ``t``, ``nsteps``, ``n_samples``."""

    njev = 0
    nlu = 0
    #: method-specific statistics for ``SimulationResult.stats`` (RKC's stages, radius)
    extra_stats: dict = {}  # noqa: RUF012  (replaced, never mutated)

    def __init__(self, model, y0, t_end, method, rtol, atol, max_step, times, lift,
                 lateral, lateral_stop, on_sample, on_block, progress, meter, recent,
                 wall0):  # fmt: skip
        self.model, self.t_end, self.method = model, t_end, method
        self.rtol, self.atol, self.max_step = rtol, atol, max_step
        self.times, self.lift, self.lateral, self.lateral_stop = times, lift, lateral, lateral_stop
        self.on_sample, self.on_block, self.progress = on_sample, on_block, progress
        self.meter, self.recent, self.wall0 = meter, recent, wall0
        self.y0 = np.array(y0, dtype=float)
        self.y_last = self.y0  # the state at the last accepted step (or stop)
        self.t = 0.0
        self.nsteps = 0
        self.n_samples = 0

    def emit(self, ev: Evaluation) -> None:
        if self.on_sample is not None:
            self.on_sample(ev)
        if self.on_block is not None:
            self.on_block(Evaluation(*(np.asarray(v, dtype=float)[None] for v in ev)))
        self.n_samples += 1

    def lateral_message(self, worst: float) -> str:
        return (
            f"wheelset lateral displacement {worst * 1e3:.1f} mm "
            f"> {self.lateral_stop * 1e3:g} mm at t = {self.t:.5g} s (state blow-up)"
        )

    def end_of_step(self, t: float, y: np.ndarray) -> None:
        """Progress, the recent states and the budget after an accepted step."""
        self.y_last = y
        if self.progress is not None:
            self.progress(t, time.perf_counter() - self.wall0)
        self.recent.append(t, y)
        self.meter.check(t)

    def run(self) -> tuple[str, str, float | None]:
        model, lift = self.model, self.lift
        try:
            ev = model.evaluate(0.0, self.y0)
            self.emit(ev)
            if lift.exceeded(ev):
                return "derailed", lift.message(ev), 0.0
            return self.integrate()
        except BudgetExceeded as exc:
            return "budget_exceeded", f"{exc.reason}; {chatter_text(model, self.recent)}", None
        except KeyboardInterrupt as exc:  # its text, if any, is the reason (run: SIGTERM)
            reason = str(exc) or "interrupted by the user"
            return "interrupted", f"{reason} at t = {self.t:.5g} s", None


class _ScipyLoop(_Loop):
    """scipy's ``OdeSolver`` stepped from Python (``RK45``, ``DOP853``, ``LSODA``, ...)."""

    def integrate(self) -> tuple[str, str, float | None]:
        model, lift, times = self.model, self.lift, self.times
        kwargs = {"rtol": self.rtol, "atol": self.atol}
        if self.max_step is not None:
            kwargs["max_step"] = self.max_step
        solver = METHODS[self.method](model.rhs, 0.0, self.y0, self.t_end, **kwargs)
        self.solver = solver
        next_i = 1
        while solver.status == "running":
            t_old = solver.t
            msg = solver.step()
            self.t = solver.t
            self.nsteps += 1
            if solver.status == "failed":
                return "failed", f"solver {self.method} failed at t = {solver.t:.5g} s: {msg}", None
            y = solver.y
            if not np.all(np.isfinite(y)):
                return "failed", f"non-finite state at t = {solver.t:.5g} s", None
            ylat = np.abs(y[self.lateral])
            if ylat.max() > self.lateral_stop:
                return "failed", self.lateral_message(ylat.max()), None
            # this step's output samples, then its end, against the lift limit: the first
            # point beyond it stops the run with a last sample at the located crossing
            dense = solver.dense_output() if next_i < times.size else None
            t_ok, t_over = t_old, None
            while next_i < times.size and times[next_i] <= solver.t:
                ev = model.evaluate(float(times[next_i]), dense(times[next_i]))
                if lift.exceeded(ev):
                    t_over = ev.t
                    break
                self.emit(ev)
                t_ok = ev.t
                next_i += 1
            if t_over is None and lift.exceeded_at(solver.t, y):
                t_over = solver.t
            if t_over is not None:
                ev = lift.crossing(dense or solver.dense_output(), t_ok, t_over)
                self.emit(ev)
                self.y_last = ev.y
                return "derailed", lift.message(ev), ev.t
            self.end_of_step(solver.t, y)
        self.njev = int(getattr(solver, "njev", 0))
        self.nlu = int(getattr(solver, "nlu", 0))
        return "completed", f"reached t = {self.t_end:g} s", None


#: the compiled integrators' names (``run.solver.method``) -> scipy class whose tableau,
#: error exponent and initial step they use (:mod:`._dopri5_kernel`)
COMPILED_METHODS: dict[str, type[integrate.OdeSolver]] = {
    "BS23": integrate.RK23,
    "DOPRI5": integrate.RK45,
}
#: the compiled Runge-Kutta-Chebyshev method (:mod:`._rkc_kernel`), with its own step
#: control (rkc.f's: ``standard``)
RKC = "RKC"
#: the compiled Rosenbrock-W method ROS34PW2 (:mod:`._rosw_kernel`; Rang & Angermann 2005):
#: linearly implicit, its steps limited by accuracy, not by the contact's stiff modes
ROSW = "ROS34PW2"
#: ROS34PW2 with the W-matrix's t-column from the last step (f's change that J does not
#: explain; :mod:`._rosw_kernel`, ``CTL_T_COLUMN``): without it the stiff rows' dependence
#: on t (the track under the wheels) is missing from W, and the steps are 2-4 times shorter
#: on the irregular track and in the transition (docs/dynamics.md)
ROSW_T = "ROS34PW2T"
#: every compiled method's name
COMPILED_NAMES = (*COMPILED_METHODS, RKC, ROSW, ROSW_T)
#: the methods that take either step control, ``standard`` or ``pi``
PI_METHODS = (*COMPILED_METHODS, ROSW, ROSW_T)
#: ROS34PW2's Jacobian (forward differences, one call per state): refreshed after this many
#: accepted steps, and at a rejection if at least ROSW_REJECT_AGE steps old (never: on the
#: vehicle a rejection is the contact or the track changing faster than the step, rarely a
#: stale J). A W-method keeps its order with a stale J; a fresher one buys fewer rejections
#: and longer steps where the contact changes, at n calls each. Measured on curve_R250 (the
#: compiled run; rhs calls with the Jacobians' 40 each) every 50 / 100 / 200 steps 12 600 /
#: 11 801 / 12 975 calls; every 50 and at rejections of a J 20 steps old 12 763; at a
#: second or third rejection in a row 13 396, 12 873; only at rejections (the numpy replay,
#: tools/step_diagnosis.py --rosw) 21 304. On vehicle_straight_irregular's first second
#: (78 states, the steps limited by the track's roughness) every 100: 52 598, every 50 and
#: at rejections of a J 20 steps old 73 296, at a second rejection in a row 126 632
ROSW_REFRESH = 100
ROSW_REJECT_AGE = math.inf
#: stages per RKC step at most: a real stability interval of ~0.65 * 50^2 = 1600 h, i.e.
#: steps up to ~0.4 s at the vehicle's |lambda| ~ 3600 1/s, far beyond what accuracy allows
RKC_MAX_STAGES = 50
#: RKC's step control beyond rkc.f's: growth per step at most 1.2 (rkc.f: 10), a rejection
#: shrinks by at most 5 (rkc.f: unbounded), no growth right after one (rkc.f: allowed).
#: rkc.f's own (10, 0, 0) overshoots the stability limit of the vehicle's oscillatory
#: modes (RKC's region is a thin strip along the real axis), and the rejections (each with
#: a new power iteration) and the tiny steps after them cost: curve_R250 21 591 against
#: 18 626 calls, straight_disturbance 18 469 against 12 219 (docs/dynamics.md)
RKC_CONTROL = {"max_factor": 1.2, "reject_min": 0.2, "hold_after_reject": 1.0}
#: step controls (``run.solver.step_control``): scipy's, and Gustafsson's PI control of the
#: compiled integrators (:mod:`._dopri5_kernel`)
STEP_CONTROLS = ("standard", "pi")


#: the methods whose step control is PI unless said otherwise (DOPRI5 keeps scipy's, so
#: that it still means RK45's steps)
PI_BY_DEFAULT = ("BS23", ROSW, ROSW_T)


def step_control_of(method: str, step_control: str | None) -> str:
    """The step control a run uses: ``step_control``, or if None the method's default (``pi``
    for BS23, ``standard`` for DOPRI5 and scipy's); ValueError for an unknown one or ``pi``
    with a scipy method or RKC (whose own control, rkc.f's, is ``standard``)."""
    if step_control is None:
        return "pi" if method in PI_BY_DEFAULT else "standard"
    if step_control not in STEP_CONTROLS:
        valid = ", ".join(STEP_CONTROLS)
        raise ValueError(f"step control {step_control!r} unknown; valid: {valid}")
    if step_control == "pi" and method not in PI_METHODS:
        compiled = ", ".join(PI_METHODS)
        whose = "RKC, with its own control (rkc.f's)," if method == RKC else f"scipy's {method}"
        raise ValueError(
            f"step control 'pi' is the compiled methods' ({compiled}); {whose} takes standard"
        )
    return step_control


#: steps per compiled block: Python (budget, progress, Ctrl-C) runs between blocks; at
#: ~0.2 ms per step of the bogie a block lasts ~25 ms, a prompt stop
BLOCK_STEPS = 128
#: output samples a block holds before it returns
BLOCK_SAMPLES = 32


def initial_step(fun, t0, y0, f0, t_bound, max_step, order, rtol, atol) -> float:
    """First step size [s] (Hairer, Nørsett, Wanner, "Solving Ordinary Differential
    Equations I", 2nd ed. 1993, II.4), as scipy's ``select_initial_step`` (scipy 1.17)."""
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0

    def norm(x):
        return float(np.linalg.norm(x) / x.size**0.5)

    scale = atol + np.abs(y0) * rtol
    d0, d1 = norm(y0 / scale), norm(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = fun(t0 + h0, y0 + h0 * f0)
    d2 = norm((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / (order + 1))
    return min(100 * h0, h1, interval, max_step)


class _DenseStep:
    """The dense output of one compiled step (callable t -> y), for the lift crossing."""

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, q: np.ndarray):
        self.t_old, self.h, self.y_old, self.q = t_old, t - t_old, y_old.copy(), q.copy()

    def __call__(self, t: float) -> np.ndarray:
        out = np.empty_like(self.y_old)
        D.dense_state(float(t), self.t_old, self.h, self.y_old, self.q, out)
        return out


class _CompiledLoop(_Loop):
    """A compiled embedded Runge-Kutta pair (``DOPRI5``, ``BS23``: :mod:`._dopri5_kernel`)
    in blocks."""

    step_control = "standard"

    def _max_step(self) -> float:
        max_step = math.inf if self.max_step is None else float(self.max_step)
        if not max_step > 0.0:
            raise ValueError(f"max_step must be > 0 [s], got {self.max_step!r}")
        return max_step

    def _kernel(self, max_step: float):
        """(st, y, y_old, q, advance): the integrator state, the state, the last step's start
        and dense coefficients (updated by the kernel), and a call running one block with
        the common arguments after them."""
        model, n = self.model, self.y0.size
        scheme = COMPILED_METHODS[self.method]
        tableau = _tableau(scheme)
        ctl = np.zeros(D.NCTL)
        ctl[D.CTL_EXPONENT] = -1.0 / (scheme.error_estimator_order + 1)
        ctl[D.CTL_PI] = 1.0 if self.step_control == "pi" else 0.0
        y = self.y0.copy()
        f = model.rhs(0.0, y)
        h0 = initial_step(
            model.rhs, 0.0, y, f, self.t_end, max_step, scheme.error_estimator_order,
            self.rtol, self.atol,
        )  # fmt: skip
        st = np.zeros(D.NST)
        st[D.ST_H_ABS] = h0
        st[D.ST_I_SAMPLE] = 1.0  # t = 0 is sampled already
        st[D.ST_ERR_OLD] = D.PI_ERR_MIN
        y_old, work = np.empty(n), np.empty((3, n))
        k, q = np.empty((scheme.n_stages + 1, n)), np.empty((n, scheme.P.shape[1]))

        def advance(*common):
            return D.advance(st, y, f, y_old, k, q, work, tableau, ctl, *common)

        return st, y, y_old, q, advance

    def integrate(self) -> tuple[str, str, float | None]:
        model, lift, n = self.model, self.lift, self.y0.size
        max_step = self._max_step()
        st, y, y_old, q, advance = self._kernel(max_step)
        out_t, out_y, out_dydt = (np.empty(BLOCK_SAMPLES), np.empty((BLOCK_SAMPLES, n)),
                                  np.empty((BLOCK_SAMPLES, n)))  # fmt: skip
        out_rec = tuple(np.zeros((BLOCK_SAMPLES, *r.shape)) for r in model.new_records())
        step_t, step_y = np.empty(BLOCK_STEPS), np.empty((BLOCK_STEPS, n))
        step_nsamp, cnt = np.zeros(BLOCK_STEPS, dtype=np.int64), np.zeros(D.NCNT, np.int64)
        lateral = np.array(self.lateral, dtype=np.int64)
        rec, args = model.new_records(), model.kernel_args()  # scratch: not the rhs cache
        try:
            while True:
                code = advance(
                    float(self.t_end), max_step, float(self.rtol), float(self.atol),
                    self.times, float(lift.limit), lateral, float(self.lateral_stop),
                    BLOCK_STEPS, out_t, out_y, out_dydt, out_rec, step_t, step_y,
                    step_nsamp, cnt, rec, args,
                )  # fmt: skip
                m = 0
                try:  # the block's steps, as the scipy loop, then its samples at once
                    for m in range(cnt[D.CNT_STEPS]):
                        self.t = float(step_t[m])
                        self.nsteps += 1
                        self.end_of_step(self.t, step_y[m])
                except BaseException:  # a stop at step m: its samples and those before it
                    self._emit_block(out_t, out_y, out_dydt, out_rec, 0, step_nsamp[m])
                    raise
                self._emit_block(out_t, out_y, out_dydt, out_rec, 0, cnt[D.CNT_SAMPLES])
                self.t = float(st[D.ST_T])
                if code == D.BLOCK:
                    continue
                if code == D.FINISHED:
                    return "completed", f"reached t = {self.t_end:g} s", None
                self.nsteps += 1  # the step that stopped the run
                return self._stop(code, st, y_old, y, q)
        finally:
            model.nfev += int(st[D.ST_NFEV])
            self._finish(st)

    def _finish(self, st: np.ndarray) -> None:
        """Method-specific statistics from the integrator state (none here)."""

    def _emit_block(self, out_t, out_y, out_dydt, out_rec, start: int, stop: int) -> None:
        if stop <= start:
            return
        if self.on_block is not None:  # one call for the block's samples (views)
            views = (out_t, out_y, out_dydt, *out_rec)
            self.on_block(Evaluation(*(a[start:stop] for a in views)))
        if self.on_sample is not None:
            for j in range(start, stop):
                recs = (r[j].copy() for r in out_rec)
                ev = Evaluation(float(out_t[j]), out_y[j].copy(), out_dydt[j].copy(), *recs)
                self.on_sample(ev)
        self.n_samples += stop - start

    def _stop(self, code: int, st, y_old, y, q) -> tuple[str, str, float | None]:
        t = self.t
        if code == D.TOO_SMALL_STEP:
            return "failed", (
                f"solver {self.method} failed at t = {t:.5g} s: Required step size is "
                "less than spacing between numbers."
            ), None  # fmt: skip
        if code == D.NON_FINITE:
            return "failed", f"non-finite state at t = {t:.5g} s", None
        if code == D.LATERAL:
            return "failed", self.lateral_message(float(st[D.ST_LATERAL])), None
        dense = _DenseStep(float(st[D.ST_T_OLD]), t, y_old, q)
        ev = self.lift.crossing(dense, float(st[D.ST_T_OK]), float(st[D.ST_T_OVER]))
        self.emit(ev)
        self.y_last = ev.y
        return "derailed", self.lift.message(ev), ev.t


class _RKCLoop(_CompiledLoop):
    """The compiled Runge-Kutta-Chebyshev method (``RKC``: :mod:`._rkc_kernel`) in blocks."""

    def _kernel(self, max_step: float):
        model, n = self.model, self.y0.size
        ctl = rkc_control()
        y = self.y0.copy()
        f = model.rhs(0.0, y)
        st = np.zeros(R.NST_RKC)
        st[D.ST_H_ABS] = 0.0  # the kernel takes rkc.f's first step
        st[D.ST_I_SAMPLE] = 1.0  # t = 0 is sampled already
        st[R.ST_NEW_RHO] = 1.0
        y_old, work, q = np.empty(n), np.empty((6, n)), np.empty((n, 3))
        work[4] = f  # the power iteration's first direction (rkc.f)

        def advance(*common):
            return R.advance(st, y, f, y_old, q, work, ctl, *common)

        return st, y, y_old, q, advance

    def integrate(self) -> tuple[str, str, float | None]:
        """As the compiled loop's; the message warns of power iterations that did not
        converge (:func:`rkc_warning`)."""
        status, message, t_stop = super().integrate()
        warning = rkc_warning(self.extra_stats)
        return status, message if warning is None else f"{message}; {warning}", t_stop

    def _finish(self, st: np.ndarray) -> None:
        accepted = max(st[R.ST_N_ACCEPTED], 1.0)
        self.extra_stats = {
            "rkc_max_stages": int(st[R.ST_STAGES_MAX]),
            "rkc_mean_stages": float(st[R.ST_STAGES_SUM] / accepted),
            "rkc_spectral_radius": float(st[R.ST_RHO]),
            "rkc_radius_estimates": int(st[R.ST_N_RHO]),
            "rkc_radius_calls": int(st[R.ST_RHO_CALLS]),
            "rkc_radius_unconverged": int(st[R.ST_RHO_UNCONVERGED]),
        }


def rkc_warning(stats: dict) -> str | None:
    """The warning of an RKC run's statistics whose spectral-radius power iterations did not
    all converge (``rkc_radius_unconverged`` > 0), else None. Such an estimate is the
    largest of the iteration's (:mod:`._rkc_kernel`): an upper bound, so the run goes on,
    with perhaps more stages than needed; the usual cause is a dominant oscillatory mode,
    outside the thin strip along the real axis that RKC is made for."""
    n = stats.get("rkc_radius_unconverged", 0)
    if not n:
        return None
    return (
        f"warning: RKC's spectral-radius estimate did not converge in {n} of "
        f"{stats['rkc_radius_estimates']} power iterations ({R.RHO_ITERATIONS} calls each; "
        "their largest estimate was used): usually a dominant oscillatory mode, for which "
        "BS23 or DOPRI5 suit better (docs/dynamics.md, RKC)"
    )


class _ROSWLoop(_CompiledLoop):
    """The compiled Rosenbrock-W methods (``ROS34PW2``, ``ROS34PW2T``: :mod:`._rosw_kernel`)
    in blocks."""

    def _kernel(self, max_step: float):
        model, n = self.model, self.y0.size
        ctl = np.zeros(W.NCTL_ROSW)
        ctl[W.CTL_PI] = 1.0 if self.step_control == "pi" else 0.0
        ctl[W.CTL_REFRESH] = ROSW_REFRESH
        ctl[W.CTL_REJECT_AGE] = ROSW_REJECT_AGE
        ctl[W.CTL_T_COLUMN] = 1.0 if self.method == ROSW_T else 0.0
        y = self.y0.copy()
        f = model.rhs(0.0, y)
        h0 = initial_step(model.rhs, 0.0, y, f, self.t_end, max_step, W.ERROR_ORDER,
                          self.rtol, self.atol)  # fmt: skip
        st = np.zeros(W.NST_ROSW)
        st[D.ST_H_ABS] = h0
        st[D.ST_I_SAMPLE] = 1.0  # t = 0 is sampled already
        st[D.ST_ERR_OLD] = D.PI_ERR_MIN
        st[W.ST_NEW_JAC] = 1.0
        jac_steps = state_steps(StateInfo(tuple(model.layout.names())))
        y_old, q, work = np.empty(n), np.empty((n, 3)), np.zeros((6, n))
        jac, lu, piv = np.empty((n, n)), np.empty((n, n)), np.empty(n, dtype=np.int64)
        u, tab = np.empty((W.B.size, n)), W.transformed_tableau()

        def advance(*common):
            return W.advance(st, y, f, y_old, q, jac, lu, piv, u, work, jac_steps, tab, ctl,
                             *common)  # fmt: skip

        return st, y, y_old, q, advance

    def _finish(self, st: np.ndarray) -> None:
        self.njev, self.nlu = int(st[W.ST_N_JAC]), int(st[W.ST_N_LU])
        self.extra_stats = {
            "rosw_jacobian_calls": int(st[W.ST_JAC_CALLS]),
            "rosw_rejected": int(st[W.ST_N_REJECTED]),
        }


def rkc_control() -> np.ndarray:
    """RKC's control array ``ctl`` (:mod:`._rkc_kernel`'s ``CTL_*``): :data:`RKC_MAX_STAGES`
    and :data:`RKC_CONTROL`."""
    ctl = np.zeros(R.NCTL_RKC)
    ctl[R.CTL_MAX_STAGES] = RKC_MAX_STAGES
    ctl[R.CTL_MAX_FACTOR] = RKC_CONTROL["max_factor"]
    ctl[R.CTL_REJECT_MIN] = RKC_CONTROL["reject_min"]
    ctl[R.CTL_HOLD_AFTER_REJECT] = RKC_CONTROL["hold_after_reject"]
    return ctl


def _tableau(scheme: type[integrate.OdeSolver]) -> tuple[np.ndarray, ...]:
    """scipy's coefficients ``A, B, C, E, P`` of RK45 (Dormand & Prince 1980) or RK23
    (Bogacki & Shampine 1989), contiguous float64 for the kernel."""
    return tuple(
        np.ascontiguousarray(a, dtype=np.float64)
        for a in (scheme.A, scheme.B, scheme.C, scheme.E, scheme.P)
    )


def end_time(model: Model, requested: float) -> float:
    """The run's end time [s]: ``requested``, shortened so that the leading wheelset stays
    on the track (it is ``model.topology.lead`` ahead of the vehicle reference)."""
    room = model.track.length - model.start_distance - model.topology.lead
    return max(0.0, min(requested, room / model.speed))


def simulate(
    model: Model,
    y0: np.ndarray,
    t_end: float,
    *,
    method: str = "BS23",
    rtol: float = 1e-4,
    atol: float = 1e-6,
    max_step: float | None = None,
    output_interval: float = 0.005,
    wheel_lift_stop: float = 0.005,
    lateral_stop: float = 0.040,
    on_sample: Callable[[Evaluation], None] | None = None,
    progress: Callable[[float, float], None] | None = None,
    budget: Budget | None = None,
    on_block: Callable[[Evaluation], None] | None = None,
    step_control: str | None = None,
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
        ``BS23`` (the compiled Bogacki-Shampine 3(2), :mod:`._dopri5_kernel`: scipy RK23's
        method, steps and dense output, without Python per step; the default: the vehicle's
        steps are limited by stability, and per right-hand-side call its stability interval
        is 1.5 times DOPRI5's, docs/dynamics.md), ``DOPRI5`` (the compiled Dormand-Prince
        5(4): scipy RK45's), ``RKC`` (the compiled second-order Runge-Kutta-Chebyshev
        method, :mod:`._rkc_kernel`: stages grown with the stiffness; its own step control),
        ``ROS34PW2`` (the compiled Rosenbrock-W method of order 3, :mod:`._rosw_kernel`:
        linearly implicit, its steps held by accuracy, not by the contact's stiff modes;
        fewer calls than BS23 on smooth track, more where the track's roughness limits the
        step, docs/dynamics.md), ``ROS34PW2T`` (the same with the W-matrix's t-column from
        the last step: fewer calls than BS23 on every shipped scenario, more with Hertz
        contact; both damp slow oscillations below atol at long steps: not for stability
        ramps without ``max_step``) or a scipy solver:
        ``RK45, RK23, DOP853, Radau, BDF, LSODA``.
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
    on_block : callable
        Called with blocks of output samples: an :class:`~bogiesim.simulation.model.Evaluation`
        whose fields have a leading sample axis (``t`` an array), in time order, every
        sample once (compiled methods: the samples of a compiled block at once; scipy's methods:
        blocks of one). The arrays are views into the integrator's buffers, valid only
        during the call (copy what is kept). The recorder's way (:meth:`SampleRecorder.rows`):
        no Python per sample.
    progress : callable
        Called with (t, wall seconds) after every step.
    budget : Budget, optional
        Limits on steps, wall time and stalls (default :class:`Budget`'s); a run out of it
        stops as ``budget_exceeded`` with the reason and where the contact chattered.
    step_control : str or None
        ``standard`` (scipy's) or ``pi`` (Gustafsson's PI control, :mod:`._dopri5_kernel`;
        the compiled methods only); None: ``pi`` for BS23, ``standard`` for the others
        (:func:`step_control_of`).

    Returns
    -------
    SimulationResult
        With ``y_end``, the final state, from which a later call continues the run.
    """
    if method not in METHODS and method not in COMPILED_NAMES:
        valid = ", ".join((*COMPILED_NAMES, *METHODS))
        raise ValueError(f"solver method {method!r} unknown; valid: {valid}")
    step_control = step_control_of(method, step_control)
    if not (t_end > 0.0 and math.isfinite(t_end)):
        raise ValueError(f"t_end must be a positive finite time [s], got {t_end!r}")
    if not output_interval > 0.0:
        raise ValueError(f"output_interval must be > 0 [s], got {output_interval!r}")
    n_out = int(math.floor(t_end / output_interval + 1e-9))
    times = np.arange(n_out + 1) * output_interval
    if times[-1] < t_end - 1e-12:
        times = np.append(times, t_end)
    lift = _LiftWatch(model, wheel_lift_stop)
    lateral = [model.layout.position(w, "y") for w in model.wheelsets]
    meter = BudgetMeter(budget or Budget(key="run.budget"))
    recent = RecentStates(spacing=output_interval)
    nfev0 = model.nfev
    wall0 = time.perf_counter()
    loop = {RKC: _RKCLoop, ROSW: _ROSWLoop, ROSW_T: _ROSWLoop}.get(
        method, _CompiledLoop if method in COMPILED_METHODS else _ScipyLoop
    )
    run = loop(model, y0, t_end, method, rtol, atol, max_step, times, lift, lateral,
               lateral_stop, on_sample, on_block, progress, meter, recent, wall0)  # fmt: skip
    run.step_control = step_control
    status, message, t_stop = run.run()
    t_last = run.t if t_stop is None else t_stop
    wall = time.perf_counter() - wall0
    stats = {
        "method": method,
        "step_control": step_control,
        "rtol": rtol,
        "atol": atol,
        "nfev": model.nfev - nfev0,
        "njev": run.njev,
        "nlu": run.nlu,
        "nsteps": run.nsteps,
        "wall_time_s": wall,
        "simulated_time_s": t_last,
        "real_time_factor": t_last / wall if wall > 0 else float("inf"),
        **run.extra_stats,
    }
    y_end = np.array(run.y_last, dtype=float)  # a copy: the loop's buffers are reused
    return SimulationResult(status, message, t_last, run.n_samples, stats, y_end)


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
            f"{model.topology.lead:g} m ahead)"
        )
    y0 = initial_state(model, rs.initial, start=rs.initial.start)
    recorder = SampleRecorder(model, flange_angle_max(model))
    attrs = {
        "wheel_design": model.design.label,
        "speed_m_s": model.speed,
        "bogiesim_version": __version__,
    }
    channels = result_channels(model)
    with ResultWriter(
        output, scenario.to_yaml(), channels, flush_every=RECORD_FLUSH_EVERY, attrs=attrs
    ) as w:
        write_irregularities(w, model.track)
        write_vehicle_tables(w, model)
        write_nadal_reference(w, model)
        result = simulate(
            model,
            y0,
            t_end,
            method=rs.solver.method,
            rtol=rs.solver.rtol,
            atol=rs.solver.atol,
            max_step=rs.solver.max_step,
            step_control=rs.solver.step_control,
            output_interval=rs.output_interval,
            wheel_lift_stop=rs.wheel_lift_stop,
            lateral_stop=rs.lateral_stop,
            on_block=lambda block: w.append_rows(recorder.names, recorder.rows(block)),
            progress=progress,
            budget=Budget.from_settings(rs.budget, "run.budget"),
        )
        w.set_solver_statistics(result.stats)
        w.set_status(result.status, result.message)
    return result
