"""Nonlinear critical speed on straight track: the ramp (continuation) method.

Hunting is a limit cycle of the nonlinear model. Above the linear critical speed the
centred equilibrium is unstable: a lateral disturbance grows into the cycle. Lowering the
speed in steps, each run started from the previous step's limit cycle, follows the stable
branch of cycles down to the speed at which it ends (the fold of a subcritical Hopf
bifurcation, or the linear critical speed itself when the bifurcation is supercritical).
That lowest speed is the nonlinear critical speed (True 1999; Polach 2006, see
``docs/stability.md``).

Each step is a short, bounded time simulation with :func:`bogiesim.simulation.simulate.simulate`
(the same model and integrator as ``bogiesim run``): a segment of ``segment`` seconds,
extended at most ``extensions`` times while the envelope still changes. The amplitude is
half the peak-to-peak lateral displacement of the leading wheelset over the last quarter of
the segment; a step counts as

- ``limit_cycle``: settled (the amplitude of the last quarter within ``settle_tol`` of the
  quarter before);
- ``decayed``: the amplitude fell below ``dead_amplitude``;
- ``decaying`` / ``growing``: still changing when the budget ran out;
- ``derailed`` / ``failed``: the run stopped (wheel lift, blow-up).

Only ``limit_cycle`` points are on the branch. The bracket [highest speed without a cycle,
lowest speed with one] is then narrowed to ``refine_tol`` by runs at several speeds inside
it, all started from the cycle at its upper end and run in parallel.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np

from bogiesim.analysis.stability import StateInfo, check_straight, with_speed
from bogiesim.simulation.model import build_model, static_state
from bogiesim.simulation.simulate import simulate


@dataclass(frozen=True)
class RampSettings:
    """How the ramp runs; defaults suit the paper's bogie (hunting at 3-6 Hz)."""

    start_factor: float = 1.1  # start speed over the linear critical speed [-]
    step: float = 4.0  # speed step of the ramp [m/s]
    segment: float = 2.0  # simulated time per step [s]: 10 hunting cycles at 5 Hz
    extensions: int = 2  # extra segments while the envelope still changes
    settle_tol: float = 0.02  # relative envelope change that counts as settled [-]
    dead_amplitude: float = 0.05e-3  # amplitude below which the cycle has died [m]
    disturbance: float = 3e-3  # initial lateral displacement of the leading wheelset [m]
    refine_tol: float = 1.0  # width of the final bracket [m/s]
    output_interval: float = 0.002  # sampling of the lateral displacement [s]

    def __post_init__(self) -> None:
        checks = {
            "start_factor": self.start_factor > 1.0,
            "step": self.step > 0.0,
            "segment": self.segment > 0.0,
            "extensions": self.extensions >= 0,
            "settle_tol": 0.0 < self.settle_tol < 1.0,
            "dead_amplitude": self.dead_amplitude > 0.0,
            "disturbance": 0.0 < self.disturbance <= 0.01,
            "refine_tol": self.refine_tol > 0.0,
            "output_interval": 0.0 < self.output_interval <= self.segment / 20.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"ramp setting {name} = {getattr(self, name)!r} out of range")


@dataclass
class CyclePoint:
    """One step of the ramp: the speed and what the motion did there."""

    speed: float  # [m/s]
    amplitude: float  # leading wheelset, half peak-to-peak over the last quarter [m]
    frequency: float  # from the zero crossings of the last half [Hz] (0: none)
    branch: str  # limit_cycle | decayed | decaying | growing | derailed | failed
    simulated: float  # simulated time of the step [s]
    stage: str  # start | ramp | refine
    state: np.ndarray = field(repr=False)  # the state at the end of the step

    @property
    def alive(self) -> bool:
        return self.branch == "limit_cycle"


@dataclass
class Bifurcation:
    """The branch of limit cycles found by the ramp and the nonlinear critical speed."""

    start_speed: float
    points: list[CyclePoint]
    critical_speed: float | None = None  # lowest speed with a settled limit cycle [m/s]
    bracket: tuple[float, float] | None = None  # (highest speed without, lowest with) [m/s]
    note: str = ""

    def kind(self, linear_critical_speed: float | None) -> str | None:
        """``subcritical`` if settled cycles live below the linear critical speed by more
        than the final bracket; else ``supercritical`` (the branch ends at the linear
        critical speed, to within the bracket and the settling budget: close to a
        supercritical Hopf point the cycle shrinks as √(V − V_lin) and settles ever more
        slowly, so the lowest settled cycle may lie a little above V_lin); None if
        undetermined."""
        if self.critical_speed is None or linear_critical_speed is None or self.bracket is None:
            return None
        width = self.bracket[1] - self.bracket[0]
        if self.critical_speed < linear_critical_speed - width:
            return "subcritical"
        return "supercritical"


def leading_lateral(names) -> int:
    """Index of the lateral displacement of the leading wheelset (``wheelset1.y``)."""
    found = sorted(
        (int(m.group(1)), i)
        for i, n in enumerate(names)
        if (m := re.fullmatch(r"wheelset(\d+)\.y", n)) is not None
    )
    if not found:
        raise ValueError("the model has no wheelset lateral displacement (wheelsetN.y)")
    return found[0][1]


def retarget(state: np.ndarray, names, old_speed: float, new_speed: float) -> np.ndarray:
    """A state carried to another speed: every spin rate scaled by new/old speed."""
    out = np.array(state, dtype=float)
    spins = StateInfo(tuple(names)).spins
    out[spins] *= new_speed / old_speed
    return out


def _measure(t: np.ndarray, y: np.ndarray, quarter: float) -> tuple[float, float, float]:
    """(amplitude of the last quarter, of the quarter before [m], frequency [Hz])."""
    end = t[-1]
    last = t >= end - quarter
    before = (t >= end - 2.0 * quarter) & ~last
    amp = 0.5 * float(np.ptp(y[last])) if np.any(last) else 0.0
    amp_before = 0.5 * float(np.ptp(y[before])) if np.any(before) else amp
    half = t >= end - 2.0 * quarter
    th, yh = t[half], y[half] - np.mean(y[half])
    up = np.nonzero((yh[:-1] < 0.0) & (yh[1:] >= 0.0))[0]
    freq = 0.0
    if up.size >= 2:
        tc = th[up] - yh[up] * (th[up + 1] - th[up]) / (yh[up + 1] - yh[up])
        freq = (tc.size - 1) / (tc[-1] - tc[0])
    return amp, amp_before, freq


def run_step(scenario, speed: float, state: np.ndarray, settings: RampSettings, *,
             vehicle=None, stage: str = "ramp") -> CyclePoint:  # fmt: skip
    """Run the model at ``speed`` [m/s] from ``state`` (already at that speed) until the
    motion settles, dies or the budget of ``1 + extensions`` segments runs out."""
    model = build_model(with_speed(scenario, speed), vehicle=vehicle)
    static_state(model, model.nominal_state())  # sets the car body's reference height
    names = model.layout.names()
    j = leading_lateral(names)
    rs = scenario.run
    y = np.array(state, dtype=float)
    total = 0.0
    quarter = settings.segment / 4.0
    for _ in range(settings.extensions + 1):
        t_hist, y_hist = [], []
        last = {}

        def record(ev, t_hist=t_hist, y_hist=y_hist, last=last):
            t_hist.append(ev.t)
            y_hist.append(ev.y[j])
            last["y"] = ev.y

        res = simulate(
            model, y, settings.segment, method=rs.solver.method, rtol=rs.solver.rtol,
            atol=rs.solver.atol, max_step=rs.solver.max_step,
            output_interval=settings.output_interval, wheel_lift_stop=rs.wheel_lift_stop,
            lateral_stop=rs.lateral_stop, on_sample=record,
        )  # fmt: skip
        total += res.t_end
        t_arr, y_arr = np.array(t_hist), np.array(y_hist)
        y = last["y"]
        amp, amp_before, freq = _measure(t_arr, y_arr, quarter)
        if res.status in ("derailed", "failed", "interrupted"):
            return CyclePoint(speed, amp, freq, res.status, total, stage, y)
        if amp < settings.dead_amplitude:
            return CyclePoint(speed, amp, freq, "decayed", total, stage, y)
        if abs(amp - amp_before) <= settings.settle_tol * amp:
            return CyclePoint(speed, amp, freq, "limit_cycle", total, stage, y)
    branch = "decaying" if amp < amp_before else "growing"
    return CyclePoint(speed, amp, freq, branch, total, stage, y)


def _run_case(case: tuple) -> CyclePoint:
    """:func:`run_step` for :func:`bogiesim.experiments.parallel_map` (module level)."""
    scenario, speed, state, settings, vehicle, stage = case
    return run_step(scenario, speed, state, settings, vehicle=vehicle, stage=stage)


def start_state(scenario, speed: float, settings: RampSettings, vehicle=None) -> np.ndarray:
    """Equilibrium at ``speed`` with the leading wheelset displaced by the disturbance
    (vertical positions, roll and spins re-solved at that lateral pose)."""
    model = build_model(with_speed(scenario, speed), vehicle=vehicle)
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
    the cycle establish, then lowers the speed by ``step`` from each previous cycle until
    it dies or the speed would fall below ``min_speed``; then narrows the bracket.
    """
    from bogiesim.experiments import parallel_map

    check_straight(scenario)
    settings = settings or RampSettings()
    v0 = settings.start_factor * linear_critical_speed
    y0 = start_state(scenario, v0, settings, vehicle)
    first = run_step(scenario, v0, y0, settings, vehicle=vehicle, stage="start")
    out = Bifurcation(v0, [first])
    if not first.alive:
        out.note = (
            f"no settled limit cycle at the start speed {v0:.2f} m/s ({first.branch}, "
            f"amplitude {first.amplitude * 1e3:.3f} mm)"
        )
        return out
    names = build_model(with_speed(scenario, v0), vehicle=vehicle).layout.names()
    alive = first
    dead = None
    while True:
        v = alive.speed - settings.step
        if v < min_speed:
            out.note = f"a limit cycle lives down to {alive.speed:.2f} m/s, the lowest speed asked"
            break
        point = run_step(
            scenario, v, retarget(alive.state, names, alive.speed, v), settings, vehicle=vehicle
        )
        out.points.append(point)
        if progress:
            print(f"ramp: {v:.2f} m/s {point.branch}", flush=True)
        if not point.alive:
            dead = point
            break
        alive = point
    while dead is not None and alive.speed - dead.speed > settings.refine_tol:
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
        out.points.extend(points)
        living = [p for p in points if p.alive]
        if living:
            alive = min(living, key=lambda p: p.speed)
        below = [p for p in points if not p.alive and p.speed < alive.speed]
        if below:
            dead = max(below, key=lambda p: p.speed)
    if dead is not None:
        out.critical_speed = alive.speed
        out.bracket = (dead.speed, alive.speed)
    return out
