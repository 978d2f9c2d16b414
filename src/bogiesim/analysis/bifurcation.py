"""Nonlinear critical speed on straight track: the ramp (continuation) method.

Hunting is a limit cycle of the nonlinear model. Above the linear critical speed the
centred equilibrium is unstable: a lateral disturbance grows into the cycle. Lowering the
speed in steps, each run started from the previous step's limit cycle, follows the stable
branch of cycles down to the speed at which it ends (the fold of a subcritical Hopf
bifurcation, or the linear critical speed itself when the bifurcation is supercritical).
That lowest speed is the nonlinear critical speed (True 1999; Polach 2006, see
``docs/stability.md``).

Each step is a bounded time simulation with :func:`bogiesim.simulation.simulate.simulate`
(the same model and integrator as ``bogiesim run``; one model built once and carried from
speed to speed by :meth:`~bogiesim.simulation.model.Model.set_speed`), run in windows of
``window`` seconds until the cycle amplitude settles or ``max_time`` is spent. The
amplitude of a window is the mean, over its hunting cycles (upward zero crossings of the
demeaned signal), of half the peak-to-peak lateral displacement, taken on the wheelset
with the largest one (on a vehicle the two bogies can hunt with different amplitudes). A
step counts as

- ``limit_cycle``: settled, the amplitude's relative change per hunting period between
  consecutive windows below ``settle_tol`` twice running;
- ``decayed``: the amplitude fell below ``dead_amplitude``;
- when ``max_time`` ran out without either, the net change per period between the first
  and the second half of the step (the first window, the transient from the previous
  speed, left out) decides: ``sustained`` within ``settle_tol`` (the hunting neither grows
  nor decays on average: a cycle modulated by a slower motion, e.g. the full vehicle's
  two bogies' cycles at 84.2 m/s, dips every 6-14 s), ``growing`` above it,
  ``decaying`` below ``-settle_tol``;
- ``derailed`` / ``failed``: the run stopped (wheel lift, blow-up).

The window spans several periods of the slowest lateral motion that modulates the cycle
(the car body's lateral modes, 0.6-1.1 Hz on this passenger vehicle), so that it does not
read as growth or decay. ``limit_cycle``, ``sustained`` and ``growing`` points are on the
branch (hunting persists there: :data:`ALIVE`). The bracket
[highest speed without a cycle, lowest speed with one] is then narrowed to ``refine_tol``
by runs at several speeds inside it, all started from the cycle at its upper end and run in
parallel.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field

import numpy as np

from bogiesim.analysis.stability import StateInfo, check_straight, with_speed
from bogiesim.simulation.model import Model, build_model, static_state
from bogiesim.simulation.simulate import simulate

#: restarts from the disturbance below a branch's end, at most (each goes lower)
MAX_RESTARTS = 4
#: the branches on which hunting persists (the branch of cycles the ramp follows)
ALIVE = ("limit_cycle", "sustained", "growing")


@dataclass(frozen=True)
class RampSettings:
    """How the ramp runs. The defaults suit a passenger vehicle: bogie hunting at 3-6 Hz,
    the car body's lateral modes at 0.6-1.1 Hz."""

    start_factor: float = 1.1  # start speed over the linear critical speed [-]
    step: float = 4.0  # speed step of the ramp [m/s]
    window: float = 2.0  # averaging window [s]: 10 cycles at 5 Hz, 1.2-2 car-body periods
    settle_tol: float = 5e-4  # relative amplitude change per hunting period: settled [-]
    max_time: float = 30.0  # simulated time at most per step [s]
    start_time: float = 60.0  # ... for the first step, which grows from the disturbance [s]
    dead_amplitude: float = 0.05e-3  # amplitude below which the cycle has died [m]
    disturbance: float = 3e-3  # initial lateral displacement of the leading wheelset [m]
    refine_tol: float = 1.0  # width of the final bracket [m/s]
    output_interval: float = 0.002  # sampling of the lateral displacement [s]

    def __post_init__(self) -> None:
        checks = {
            "start_factor": self.start_factor > 1.0,
            "step": self.step > 0.0,
            "window": self.window > 0.0,
            "settle_tol": 0.0 < self.settle_tol < 1.0,
            "max_time": self.max_time >= 3.0 * self.window,
            "start_time": self.start_time >= 3.0 * self.window,
            "dead_amplitude": self.dead_amplitude > 0.0,
            "disturbance": 0.0 < self.disturbance <= 0.01,
            "refine_tol": self.refine_tol > 0.0,
            "output_interval": 0.0 < self.output_interval <= self.window / 20.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"ramp setting {name} = {getattr(self, name)!r} out of range")


@dataclass
class CyclePoint:
    """One step of the ramp: the speed and what the motion did there."""

    speed: float  # [m/s]
    amplitude: float  # leading wheelset, mean cycle amplitude of the last window [m]
    frequency: float  # of the largest wheelset's cycle in the last window [Hz] (0: none)
    branch: str  # limit_cycle | sustained | growing | decaying | decayed | derailed | failed
    simulated: float  # simulated time of the step [s]
    stage: str  # start | ramp | refine | restart
    state: np.ndarray = field(repr=False)  # the state at the end of the step
    max_amplitude: float = 0.0  # the largest wheelset's amplitude [m]
    max_wheelset: str = ""  # its name
    change_per_period: float = math.nan  # last relative amplitude change per period [-]
    path: int = 0  # the branch followed: 0 from the start, k after the k-th restart

    @property
    def alive(self) -> bool:
        """Whether hunting persists (settled, sustained or growing)."""
        return self.branch in ALIVE

    @property
    def settled(self) -> bool:
        """Whether the amplitude settled (or died) within the step's time."""
        return self.branch in ("limit_cycle", "decayed")


@dataclass
class Bifurcation:
    """The branch of limit cycles found by the ramp and the nonlinear critical speed."""

    start_speed: float
    points: list[CyclePoint]
    critical_speed: float | None = None  # lowest speed where hunting persists [m/s]
    bracket: tuple[float, float] | None = None  # (highest speed without, lowest with) [m/s]
    note: str = ""

    def kind(self, linear_critical_speed: float | None) -> str | None:
        """``subcritical`` or ``supercritical``; None if undetermined.

        Subcritical: settled cycles live below the linear critical speed V_lin by more than
        the final bracket (coexisting with the stable equilibrium), or the branch ends at
        V_lin with a finite amplitude (a hard onset: the fold lies within the bracket). A
        supercritical Hopf branch starts from zero amplitude at V_lin, A² ∝ V − V_lin (its
        normal form, e.g. Seydel, "Practical Bifurcation and Stability Analysis", 2010):
        :meth:`zero_amplitude_speed` extrapolates the two lowest settled cycles to A = 0,
        and a branch whose A² reaches zero more than a bracket below V_lin did not come
        from V_lin. Else supercritical (close to a supercritical Hopf point the cycle
        shrinks and settles ever more slowly, so the lowest settled cycle may lie a little
        above V_lin)."""
        if self.critical_speed is None or linear_critical_speed is None or self.bracket is None:
            return None
        width = self.bracket[1] - self.bracket[0]
        if self.critical_speed < linear_critical_speed - width:
            return "subcritical"
        v0 = self.zero_amplitude_speed()
        if v0 is not None and v0 < linear_critical_speed - width:
            return "subcritical"
        return "supercritical"

    def zero_amplitude_speed(self) -> float | None:
        """The speed [m/s] at which A² of the two lowest hunting points of the lowest branch
        (its ``path``; largest wheelset), extrapolated linearly, reaches zero; None with
        fewer than two or a non-increasing amplitude."""
        alive = [p for p in self.points if p.alive]
        if not alive:
            return None
        lowest = min(alive, key=lambda p: p.speed)
        cycles = sorted((p for p in alive if p.path == lowest.path), key=lambda p: p.speed)[:2]
        if len(cycles) < 2:
            return None
        (v1, a1), (v2, a2) = ((p.speed, p.max_amplitude**2) for p in cycles)
        if not a2 > a1:
            return None
        return v1 - a1 * (v2 - v1) / (a2 - a1)


def wheelset_laterals(names) -> list[tuple[str, int]]:
    """(name, state index) of every wheelset's lateral displacement, leading first."""
    found = sorted(
        (int(m.group(1)), n, i)
        for i, n in enumerate(names)
        if (m := re.fullmatch(r"wheelset(\d+)\.y", n)) is not None
    )
    if not found:
        raise ValueError("the model has no wheelset lateral displacement (wheelsetN.y)")
    return [(n, i) for _, n, i in found]


def leading_lateral(names) -> int:
    """Index of the lateral displacement of the leading wheelset (``wheelset1.y``)."""
    return wheelset_laterals(names)[0][1]


def retarget(state: np.ndarray, names, old_speed: float, new_speed: float) -> np.ndarray:
    """A state carried to another speed: every spin rate scaled by new/old speed."""
    out = np.array(state, dtype=float)
    spins = StateInfo(tuple(names)).spins
    out[spins] *= new_speed / old_speed
    return out


def cycle_amplitude(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(mean cycle amplitude [m], frequency [Hz]) of the signal ``y(t)``: half the
    peak-to-peak between consecutive upward zero crossings of the demeaned signal,
    averaged over the complete cycles; half the peak-to-peak of the whole and 0 Hz if
    there are fewer than two crossings (no oscillation)."""
    yc = y - np.mean(y)
    up = np.nonzero((yc[:-1] < 0.0) & (yc[1:] >= 0.0))[0]
    if up.size < 2:
        return 0.5 * float(np.ptp(y)), 0.0
    tc = t[up] - yc[up] * (t[up + 1] - t[up]) / (yc[up + 1] - yc[up])
    amps = [0.5 * float(np.ptp(yc[a : b + 1])) for a, b in zip(up[:-1], up[1:], strict=True)]
    return float(np.mean(amps)), (tc.size - 1) / (tc[-1] - tc[0])


@dataclass
class _Window:
    """What one window of a step measured."""

    amplitudes: np.ndarray  # per wheelset [m]
    frequency: float  # of the largest [Hz]

    @property
    def largest(self) -> float:
        return float(self.amplitudes.max())


def change_per_period(before: _Window, after: _Window, window: float) -> float:
    """Relative change of the largest amplitude from one window to the next, per hunting
    period (the window holds window·f periods) [-]."""
    a0, a1 = before.largest, after.largest
    periods = window * after.frequency if after.frequency > 0.0 else 1.0
    return abs(a1 - a0) / max(a1, a0) / max(periods, 1.0)


def net_change_per_period(windows: list[_Window], window: float) -> float | None:
    """Signed relative change per hunting period of the largest amplitude from the first to
    the second half of ``windows[1:]`` (the first window holds the transient from the
    previous speed) [-]: an average over the step, which a modulation of the cycle does not
    read as growth or decay once the halves span it; None with fewer than two windows."""
    later = windows[1:]
    if len(later) < 2:
        return None
    h = len(later) // 2
    m1 = float(np.mean([w.largest for w in later[:h]]))
    m2 = float(np.mean([w.largest for w in later[h:]]))
    f = later[-1].frequency
    periods = 0.5 * len(later) * window * f if f > 0.0 else 1.0  # between the halves' centres
    return (m2 - m1) / max(m1, m2) / max(periods, 1.0)


def ramp_model(scenario, speed: float, vehicle=None) -> Model:
    """The model of the ramp at ``speed`` [m/s], the car body's references at the centred
    equilibrium (every later equilibrium solve holds them)."""
    model = build_model(with_speed(scenario, speed), vehicle=vehicle)
    static_state(model, model.nominal_state(), set_references=True)
    return model


def run_step(
    model: Model,
    speed: float,
    state: np.ndarray,
    settings: RampSettings,
    *,
    run=None,
    stage: str = "ramp",
    max_time: float | None = None,
) -> CyclePoint:
    """Run ``model`` at ``speed`` [m/s] from ``state`` (already at that speed) in windows of
    ``settings.window`` until the cycle amplitude settles or dies, or ``max_time`` (default
    ``settings.max_time``) is spent. ``run``: the scenario's run settings (solver and
    tolerances, the derailment and blow-up stops; None: :func:`simulate`'s defaults)."""
    model.set_speed(speed)
    laterals = wheelset_laterals(model.layout.names())
    cols = np.array([i for _, i in laterals])
    max_time = settings.max_time if max_time is None else max_time
    kw = {}
    if run is not None:
        sv = run.solver
        kw = dict(method=sv.method, rtol=sv.rtol, atol=sv.atol, max_step=sv.max_step,
                  step_control=sv.step_control, wheel_lift_stop=run.wheel_lift_stop,
                  lateral_stop=run.lateral_stop)  # fmt: skip
    y = np.array(state, dtype=float)
    windows: list[_Window] = []
    changes: list[float] = []
    total = 0.0

    def point(branch: str) -> CyclePoint:
        w = windows[-1] if windows else _Window(np.zeros(cols.size), 0.0)
        k = int(np.argmax(w.amplitudes))
        return CyclePoint(speed, float(w.amplitudes[0]), w.frequency, branch, total, stage, y,
                          max_amplitude=w.largest, max_wheelset=laterals[k][0].split(".")[0],
                          change_per_period=changes[-1] if changes else math.nan)  # fmt: skip

    while total < max_time - 1e-9:
        t_hist, y_hist = [], []

        def record(ev, t_hist=t_hist, y_hist=y_hist):
            t_hist.append(ev.t)
            y_hist.append(ev.y[cols])

        res = simulate(model, y, settings.window, output_interval=settings.output_interval,
                       on_sample=record, **kw)  # fmt: skip
        total += res.t_end
        y = res.y_end
        t_arr, y_arr = np.array(t_hist), np.array(y_hist)
        measured = [cycle_amplitude(t_arr, y_arr[:, c]) for c in range(cols.size)]
        amps = np.array([a for a, _ in measured])
        windows.append(_Window(amps, measured[int(np.argmax(amps))][1]))
        if res.status != "completed":
            return point(res.status)
        if windows[-1].largest < settings.dead_amplitude:
            return point("decayed")
        if len(windows) >= 2:
            changes.append(change_per_period(windows[-2], windows[-1], settings.window))
        if len(changes) >= 2 and max(changes[-2:]) < settings.settle_tol:
            return point("limit_cycle")
    net = net_change_per_period(windows, settings.window)
    if net is None:
        return point("decaying")
    changes.append(net)  # what decided
    if net > settings.settle_tol:
        return point("growing")
    return point("sustained" if net >= -settings.settle_tol else "decaying")


def _run_case(case: tuple) -> CyclePoint:
    """:func:`run_step` for :func:`bogiesim.experiments.parallel_map` (module level): a
    worker builds its own model."""
    scenario, speed, state, settings, vehicle, stage = case
    model = ramp_model(scenario, speed, vehicle)
    return run_step(model, speed, state, settings, run=scenario.run, stage=stage)


def start_state(model: Model, settings: RampSettings) -> np.ndarray:
    """Equilibrium of ``model`` with the leading wheelset displaced by the disturbance
    (vertical positions, roll and spins re-solved at that lateral pose; the model's
    references held)."""
    y0 = model.nominal_state()
    y0[leading_lateral(model.layout.names())] = settings.disturbance
    return static_state(model, y0)


def ramp(
    scenario,
    linear_critical_speed: float,
    *,
    min_speed: float,
    settings: RampSettings | None = None,
    vehicle=None,
    workers: int | None = None,
    progress: bool = False,
) -> Bifurcation:
    """The nonlinear critical speed of ``scenario`` by the ramp method.

    Starts at ``start_factor`` × ``linear_critical_speed`` [m/s] with the disturbance, lets
    the cycle establish (up to ``start_time``), then lowers the speed by ``step`` from each
    previous cycle until it dies or the speed would fall below ``min_speed``; then narrows
    the bracket. Then a **restart**: the disturbance is applied afresh at the highest
    speed without hunting; if it hunts there, another branch of cycles coexists below the
    first one's end (the full vehicle: both bogies hunting, and the leading bogie alone),
    and the ramp goes on down that branch; repeated until a restart finds no hunting. One
    model serves the ramp (:meth:`Model.set_speed`); the refinements run in parallel.
    """
    check_straight(scenario)
    settings = settings or RampSettings()
    run = scenario.run
    v0 = settings.start_factor * linear_critical_speed
    model = ramp_model(scenario, v0, vehicle)
    first = _disturbed_step(model, v0, settings, run, "start", progress)
    out = Bifurcation(v0, [first])
    if not first.alive:
        out.note = (
            f"no hunting at the start speed {v0:.2f} m/s ({first.branch}, "
            f"amplitude {first.max_amplitude * 1e3:.3f} mm)"
        )
        return out
    ctx = (scenario, model, settings, vehicle, workers, progress)
    alive, dead = _follow_branch(ctx, first, min_speed, out)
    for k in range(1, MAX_RESTARTS + 1):
        if dead is None:
            break
        restart = _disturbed_step(model, dead.speed, settings, run, "restart", progress)
        restart.path = k
        out.points.append(restart)
        if not restart.alive:
            break
        alive, dead = _follow_branch(ctx, restart, min_speed, out)
    if dead is not None:
        out.critical_speed = alive.speed
        out.bracket = (dead.speed, alive.speed)
    unsettled = [p for p in out.points if p.branch in ("sustained", "growing", "decaying")]
    if unsettled:
        extra = (
            f"{len(unsettled)} step(s) did not settle within their time, judged by their "
            "net change (sustained/growing: hunting; decaying: none): "
            + ", ".join(
                f"{p.speed:.2f} m/s {p.branch}" for p in sorted(unsettled, key=lambda p: p.speed)
            )  # fmt: skip
        )
        out.note = f"{out.note}; {extra}" if out.note else extra
    return out


def _disturbed_step(model: Model, speed: float, settings: RampSettings, run, stage: str,
                    progress: bool) -> CyclePoint:  # fmt: skip
    """A step at ``speed`` from the disturbed equilibrium, with the start's time budget."""
    model.set_speed(speed)
    point = run_step(model, speed, start_state(model, settings), settings, run=run,
                     stage=stage, max_time=settings.start_time)  # fmt: skip
    if progress:
        print(f"ramp: {speed:.2f} m/s {stage} {point.branch} ({point.simulated:g} s)", flush=True)
    return point


def _follow_branch(ctx: tuple, alive: CyclePoint, min_speed: float, out: Bifurcation):
    """Down one branch from the hunting point ``alive``: steps of ``settings.step``, each
    from the previous cycle, until hunting dies, then the bracket narrowed to
    ``refine_tol`` (trial speeds in parallel, all from the cycle at its upper end). Appends
    the points to ``out``; returns (lowest hunting point, highest point below it without
    hunting, or None if hunting lives down to ``min_speed``)."""
    from bogiesim.experiments import parallel_map

    scenario, model, settings, vehicle, workers, progress = ctx
    names = model.layout.names()
    dead = None
    while True:
        v = alive.speed - settings.step
        if v < min_speed:
            out.note = f"a limit cycle lives down to {alive.speed:.2f} m/s, the lowest speed asked"
            return alive, None
        start = retarget(alive.state, names, alive.speed, v)
        point = run_step(model, v, start, settings, run=scenario.run)
        point.path = alive.path
        out.points.append(point)
        if progress:
            print(f"ramp: {v:.2f} m/s {point.branch} ({point.simulated:g} s)", flush=True)
        if not point.alive:
            dead = point
            break
        alive = point
    while alive.speed - dead.speed > settings.refine_tol:
        n = max(1, workers or os.cpu_count() or 1)  # one trial speed per core
        trial = np.linspace(dead.speed, alive.speed, n + 2)[1:-1]
        cases = [
            (scenario, float(v), retarget(alive.state, names, alive.speed, v), settings, vehicle,
             "refine")
            for v in trial
        ]  # fmt: skip
        points = parallel_map(
            _run_case, cases, label="ramp refinement", workers=workers, progress=progress
        )
        for p in points:
            p.path = alive.path
        out.points.extend(points)
        living = [p for p in points if p.alive]
        if living:
            alive = min(living, key=lambda p: p.speed)
        below = [p for p in points if not p.alive and p.speed < alive.speed]
        if below:
            dead = max(below, key=lambda p: p.speed)
    return alive, dead
