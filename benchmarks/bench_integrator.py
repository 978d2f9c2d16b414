"""The compiled integrators against scipy's RK45, and where a right-hand-side call's time goes.

``run()`` on ``scenarios/curve_R250.yaml`` (the default contact, and the same with
``contact.normal: hertz``), in one process:

- the real-time factor (simulated / wall seconds) of the whole run with the default
  ``BS23`` (the compiled Bogacki-Shampine 3(2) with PI step control), with ``DOPRI5`` (the
  compiled Dormand-Prince 5(4) with scipy's control, the default before), with ``RKC`` (the
  compiled Runge-Kutta-Chebyshev method), with ``ROS34PW2`` (the compiled Rosenbrock-W
  method, PI control), with ``ROS34PW2T`` (the same with the W-matrix's t-column) and with
  scipy's
  ``RK45`` at the scenario's tolerances, the recorder's samples evaluated but not written
  (``simulate``); repeats interleaved (BS23, DOPRI5, RKC, ROS34PW2, ROS34PW2T, RK45, BS23,
  ...) so that
  the machine's
  load hits all alike; min and median, the ratios of the medians, and each method's
  right-hand-side calls (the step count is the machine-independent part of the speed);
- the per-part cost of one right-hand-side call [µs], each part timed inside a jitted loop
  over the wheel poses of the run's samples in the curve (no Python between calls): the
  whole kernel, the four wheel contacts (``wheel_contact``), of them the geometry
  (Hertz: the contact search ``search_minima``; strip models: ``strip_state``, the strips'
  geometry and normal loads), the suspension (``_springs``), and the rest (frames, wheelset
  kinematics, equations of motion); then the Python around it: a ``Model.rhs`` call from
  Python (wrapper + argument unboxing) and the wall time per evaluation of a scipy RK45 run
  (adds scipy's step bookkeeping).
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

from bogiesim._numba import jit
from bogiesim.contact._search_kernel import search_minima
from bogiesim.contact._strips_kernel import MAXSTRIPS, NS
from bogiesim.contact._wheel_contact_kernel import NK, NST, strip_state, wheel_contact
from bogiesim.contact.fields import CP_NORMAL, MAXPTS, NCP, NFIELDS, NORMAL_HERTZ
from bogiesim.scenario import load_scenario
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import Evaluation, build_model, initial_state
from bogiesim.simulation.simulate import end_time, simulate

RESULT = "integrator"
SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "curve_R250.yaml"
#: samples from this distance on are timed: the curve, where the leading wheels flange
CURVE_FROM_M = 60.0


def _scenario(normal: str | None):
    sc = load_scenario(SCENARIO)
    if normal is not None:
        sc = dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=normal))
    return sc


def wheel_poses(model, t: float, y: np.ndarray) -> list[tuple]:
    """The arguments of ``wheel_contact`` for every wheel at (t, y), as the kernel forms
    them (``_rhs_kernel.rhs_kernel``, the wheelset block), for timing it alone."""
    par, track, lay = model.par, model.track_table, model.layout
    V = par[K.P_V]
    s = par[K.P_S0] + V * t
    bodies, contacts, spins = model.arrays.bodies, model.arrays.contacts, model.arrays.spins
    spin0 = lay.size - spins.shape[0]
    out = []
    for iw in range(contacts.shape[0]):
        b = contacts["body"][iw]
        fw, fl = np.empty(K.NT), np.empty(K.NT)
        K.frame_state(track, s + bodies["frame_x"][b], V, par[K.P_G], fw)
        xi_pos = bodies["cg"][b, 0]
        fl[:] = fw
        if xi_pos != 0.0:
            kap, dkap, phi, dphi, lat, dlat, vert, dvert = K.track_at(track, fw[K.T_S] + xi_pos)
            fl[K.T_KAPPA], fl[K.T_DKAPPA], fl[K.T_PHI], fl[K.T_DPHI] = kap, dkap, phi, dphi
            fl[K.T_LAT], fl[K.T_DLAT], fl[K.T_VERT], fl[K.T_DVERT] = lat, dlat, vert, dvert
        nq = (lay.size - spins.shape[0]) // 2
        dof = bodies["dof"][b]
        pos = [y[q] if q >= 0 else bodies["pose"][b, i] for i, q in enumerate(dof)]
        vel = [y[nq + q] if q >= 0 else 0.0 for q in dof]
        yc, dyc, dth, ddth, dph, ddph = K.local_track(fw, fl, xi_pos, V)
        pose = (
            pos[0], pos[1] - yc - fl[K.T_LAT], pos[2] - fl[K.T_VERT], pos[3] - dph,
            pos[5] - dth, vel[0], vel[1] - dyc - V * fl[K.T_DLAT], vel[2] - V * fl[K.T_DVERT],
            vel[3] - ddph, vel[5] - ddth,
        )  # fmt: skip
        for side in range(2):
            om_t = y[spin0 + contacts["spin"][iw, side, 0]]
            om_f = y[spin0 + contacts["spin"][iw, side, 1]]
            out.append((side, *pose, om_t, om_f, V, fl[K.T_KAPPA]))
    return out


@jit
def _time_contacts(poses, sides, wheel, rail, wr, cpar, htable, ktable, creep_p, buf, kout, part):
    """One pass over the poses of ``wheel_contact`` (``part`` 0) or of Hertz's contact
    geometry, the contact search (1; the strip models' is :func:`_time_strip_state`)."""
    acc = 0.0
    for i in range(poses.shape[0]):
        p = poses[i]
        w = wr[sides[i]]
        if part == 0:
            acc += wheel_contact(wheel, rail, w, p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                 p[7], p[8], p[9], p[10], p[11], p[12], p[13], cpar, htable,
                                 ktable, creep_p, buf, kout)  # fmt: skip
        else:
            acc += search_minima(wheel, rail, w, p[1], p[2], p[3], p[4], True, buf)
    return acc


@jit
def _time_strip_state(poses, sides, wheel, rail, wr, cpar, htable, ktable, creep_p, buf, kout,
                      part):  # fmt: skip
    """One pass of the strip models' contact geometry (``strip_state``) over the poses
    (``part`` unused: the parameters of :func:`_time_contacts`)."""
    rows = np.empty((MAXSTRIPS, NS))
    qd = np.empty(MAXSTRIPS)
    st = np.empty((MAXSTRIPS, NST))
    aeq, beq, neq = np.empty(MAXSTRIPS), np.empty(MAXSTRIPS), np.empty(MAXSTRIPS)
    acc = 0.0
    for i in range(poses.shape[0]):
        p = poses[i]
        n, _gap = strip_state(wheel, rail, wr[sides[i]], p[0], p[1], p[2], p[3], p[4], p[5],
                              p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], cpar, htable,
                              ktable, creep_p, rows, qd, st, aeq, beq, neq)  # fmt: skip
        acc += n
    return acc


@jit
def _time_kernel(ts, ys, dydt, rc, rw, rws, rg, rb, args):
    for i in range(ts.shape[0]):
        K.rhs_kernel(ts[i], ys[i], dydt, rc, rw, rws, rg, rb, *args)


@jit
def _time_springs(springs, tables, bodies, frs, poss, vels, V):
    frc = np.zeros((bodies.shape[0], 6))
    rel = np.empty(64)  # work array (NR entries or more)
    for i in range(frs.shape[0]):
        frc[:, :] = 0.0
        K._springs(springs, tables, bodies, frs[i], poss[i], vels[i], frc, V, rel)
    return frc[0, 0]


def body_states(model, t: float, y: np.ndarray):
    """Frames, poses and rates of every body at (t, y), as the kernel forms them."""
    par, lay, bodies = model.par, model.layout, model.arrays.bodies
    V = par[K.P_V]
    s = par[K.P_S0] + V * t
    nb = bodies.shape[0]
    nq = (lay.size - model.arrays.spins.shape[0]) // 2
    fr, pos, vel = np.empty((nb, K.NT)), np.empty((nb, 6)), np.empty((nb, 6))
    for b in range(nb):
        K.frame_state(model.track_table, s + bodies["frame_x"][b], V, par[K.P_G], fr[b])
        for i, q in enumerate(bodies["dof"][b]):
            pos[b, i] = y[q] if q >= 0 else bodies["pose"][b, i]
            vel[b, i] = y[nq + q] if q >= 0 else 0.0
    return fr, pos, vel


def _best(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def breakdown(normal: str | None, repeats: int, quick: bool) -> dict[str, list[float]]:
    """µs per right-hand-side call, by part (see the module docstring): name -> repeats."""
    sc = _scenario(normal)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    # (quick: the first 0.1 s on the tangent, a smoke test, not the curve's figures)
    t_curve = 0.0 if quick else (CURVE_FROM_M - sc.run.start_distance) / model.speed
    t_end = min(end_time(model, sc.run.end_time(model.track.length)), t_curve + 0.5)
    if quick:
        t_end = 0.1
    samples = []
    simulate(model, y0, t_end, method="DOPRI5", on_sample=samples.append)
    states = [(e.t, e.y) for e in samples if e.t >= t_curve][:: 2 if quick else 1]
    ts = np.array([t for t, _ in states])
    ys = np.array([y for _, y in states])
    n = len(states)
    poses, sides = [], []
    for t, y in states:
        for p in wheel_poses(model, t, y):
            sides.append(p[0])
            poses.append(p[1:])
    poses, sides = np.array(poses), np.array(sides, dtype=np.int64)
    cpar = model.par[K.P_CONTACT : K.P_CONTACT + NCP]
    buf, kout = np.empty((MAXPTS, NFIELDS)), np.empty((MAXPTS, NK))
    cargs = (model.wheel, model.rail, model.wr, cpar, model.htable, model.ktable, model.creep_p)
    rec = model.new_records()
    dydt = np.empty(ys.shape[1])
    args = model.kernel_args()
    # compile, then time interleaved
    _time_kernel(ts[:1], ys[:1], dydt, *rec, args)
    # (the strip models' geometry in a loop of its own: it compiles only for their tables)
    geometry = _time_contacts if int(cpar[CP_NORMAL]) == NORMAL_HERTZ else _time_strip_state
    _time_contacts(poses[:1], sides[:1], *cargs, buf, kout, 0)
    geometry(poses[:1], sides[:1], *cargs, buf, kout, 1)
    bs = [body_states(model, t, y) for t, y in states]
    frs, poss, vels = (np.array([b[i] for b in bs]) for i in range(3))
    a = model.arrays
    sargs = (a.springs, a.tables, a.bodies, frs, poss, vels, float(model.speed))
    _time_springs(a.springs, a.tables, a.bodies, frs[:1], poss[:1], vels[:1], sargs[-1])
    parts = {"kernel": [], "contacts": [], "contact geometry": [], "suspension": [],
             "Model.rhs from Python": []}  # fmt: skip
    for _ in range(repeats):
        parts["kernel"] += [
            x / n * 1e6 for x in _best(lambda: _time_kernel(ts, ys, dydt, *rec, args), 1)
        ]
        parts["contacts"] += [
            x / n * 1e6
            for x in _best(lambda: _time_contacts(poses, sides, *cargs, buf, kout, 0), 1)
        ]
        parts["contact geometry"] += [
            x / n * 1e6 for x in _best(lambda: geometry(poses, sides, *cargs, buf, kout, 1), 1)
        ]
        parts["suspension"] += [x / n * 1e6 for x in _best(lambda: _time_springs(*sargs), 1)]

        def py_calls():
            for t, y in states:
                model.rhs(t, y)

        parts["Model.rhs from Python"] += [x / n * 1e6 for x in _best(py_calls, 1)]
    return parts


#: (name, method, step control) of the runs timed against each other
RUNS = (("BS23", "BS23", "pi"), ("DOPRI5", "DOPRI5", "standard"), ("RKC", "RKC", "standard"),
        ("ROS34PW2", "ROS34PW2", "pi"), ("ROS34PW2T", "ROS34PW2T", "pi"),
        ("RK45", "RK45", "standard"))  # fmt: skip
#: the compiled runs (compiled before the timing)
COMPILED_RUNS = 5


def real_time_factors(normal: str | None, repeats: int, quick: bool) -> dict[str, list[float]]:
    """Real-time factor of the whole run by method, repeats interleaved; ``<name> CPU`` the
    same by the process's CPU time, ``<name> rhs calls`` each run's right-hand-side calls."""
    sc = _scenario(normal)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    t_end = end_time(model, sc.run.end_time(model.track.length))
    if quick:
        t_end = min(t_end, 0.1)
    solver = sc.run.solver
    opts = {"rtol": solver.rtol, "atol": solver.atol, "max_step": solver.max_step,
            "output_interval": sc.run.output_interval}  # fmt: skip
    for _name, method, control in RUNS[:COMPILED_RUNS]:  # compiled before timing
        simulate(model, y0, 0.01, method=method, step_control=control, **opts)
    out = {"RK45 wall per rhs evaluation": []}
    for _ in range(repeats):
        for name, method, control in RUNS:
            cpu = time.process_time()
            r = simulate(model, y0, t_end, method=method, step_control=control, **opts)
            cpu = time.process_time() - cpu
            assert r.status == "completed", r.message
            out.setdefault(name, []).append(r.stats["real_time_factor"])
            # by CPU time: the process's own work, steadier than the wall on a shared machine
            out.setdefault(f"{name} CPU", []).append(r.stats["simulated_time_s"] / cpu)
            out.setdefault(f"{name} rhs calls", []).append(r.stats["nfev"])
            if method == "RK45":
                out["RK45 wall per rhs evaluation"].append(
                    r.stats["wall_time_s"] / r.stats["nfev"] * 1e6
                )
    return out


def recorder_share(repeats: int, quick: bool) -> dict[str, list[float]]:
    """The recorder's share of a Hertz run [%] (issue 12: at most 10 %), two ways.

    ``run_scenario`` (result file written) against the same run unrecorded (the initial
    state and ``simulate`` without ``on_block``), interleaved: 1 - unrecorded / recorded, of
    the minima and of the medians; and the recorder alone (the result file opened with its
    static datasets, every block's rows computed and appended, the file closed) replayed
    over the run's blocks, over the unrecorded run's wall time (steadier on a loaded
    machine: one process's work, not a difference of two noisy times)."""
    import tempfile

    from bogiesim.simulation.results import ResultWriter
    from bogiesim.simulation.simulate import (
        RECORD_FLUSH_EVERY,
        SampleRecorder,
        flange_angle_max,
        result_channels,
        run_scenario,
        write_irregularities,
        write_vehicle_tables,
    )  # fmt: skip

    sc = _scenario("hertz")
    if quick:
        sc = dataclasses.replace(sc, run=dataclasses.replace(sc.run, duration=0.1, distance=None))
    model = build_model(sc)
    rs = sc.run
    t_end = end_time(model, rs.end_time(model.track.length))
    opts = {"method": rs.solver.method, "rtol": rs.solver.rtol, "atol": rs.solver.atol,
            "max_step": rs.solver.max_step, "output_interval": rs.output_interval}  # fmt: skip
    blocks = []
    y0 = initial_state(model, rs.initial, start=rs.initial.start)
    simulate(model, y0, t_end, on_block=lambda b: blocks.append(Evaluation(*(a.copy() for a in b))),
             **opts)  # fmt: skip
    recorder = SampleRecorder(model, flange_angle_max(model))
    channels = result_channels(model)
    out = {"recorded": [], "unrecorded": [], "recorder alone": []}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.h5"
        for _ in range(repeats):
            t0 = time.perf_counter()
            run_scenario(sc, path, model=model)
            out["recorded"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            y0 = initial_state(model, rs.initial, start=rs.initial.start)
            simulate(model, y0, t_end, **opts)
            out["unrecorded"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            with ResultWriter(path, sc.to_yaml(), channels, flush_every=RECORD_FLUSH_EVERY) as w:
                write_irregularities(w, model.track)
                write_vehicle_tables(w, model)
                for b in blocks:
                    w.append_rows(recorder.names, recorder.rows(b))
            out["recorder alone"].append(time.perf_counter() - t0)
    return out


def _row(name, values, unit, goal=None, met=None):
    return {"name": name, "value": statistics.median(values), "unit": unit, "min": min(values),
            "max": max(values), "n": len(values), "goal": goal, "met": met}  # fmt: skip


def run(quick: bool = False) -> dict:
    repeats = 1 if quick else 3
    results = []
    meta = {"scenario": SCENARIO.name, "statistic": "value = median of interleaved repeats"}
    for normal in (None, "hertz"):
        label = "default contact" if normal is None else f"normal: {normal}"
        rtf = real_time_factors(normal, repeats, quick)
        results.append(_row(f"{label}: real-time factor BS23 (PI, default)", rtf["BS23"], "x",
                            ">= 20", min(rtf["BS23"]) >= 20))  # fmt: skip
        results.append(_row(f"{label}: real-time factor DOPRI5", rtf["DOPRI5"], "x"))
        results.append(_row(f"{label}: real-time factor RKC", rtf["RKC"], "x"))
        results.append(_row(f"{label}: real-time factor ROS34PW2", rtf["ROS34PW2"], "x",
                            ">= 10", min(rtf["ROS34PW2"]) >= 10))  # fmt: skip
        results.append(_row(f"{label}: real-time factor ROS34PW2T", rtf["ROS34PW2T"], "x",
                            ">= 10", min(rtf["ROS34PW2T"]) >= 10))  # fmt: skip
        results.append(_row(f"{label}: real-time factor RK45", rtf["RK45"], "x"))
        for name in ("DOPRI5", "RKC", "ROS34PW2", "ROS34PW2T", "RK45"):
            ratio = statistics.median(rtf["BS23"]) / statistics.median(rtf[name])
            results.append(_row(f"{label}: BS23 / {name}", [ratio], "x"))
        for name, _method, _control in RUNS:
            results.append(_row(f"{label}: {name} rhs calls", rtf[f"{name} rhs calls"], "-"))
        for name, _method, _control in RUNS:
            results.append(_row(f"{label}: real-time factor {name} by CPU time",
                                rtf[f"{name} CPU"], "x"))  # fmt: skip
        parts = breakdown(normal, repeats, quick)
        kernel = statistics.median(parts["kernel"])
        contacts = statistics.median(parts["contacts"])
        geom = statistics.median(parts["contact geometry"])
        springs = statistics.median(parts["suspension"])
        # strip models: strip_state is the strips, their loads and FASTSIM strip by strip; what
        # is left of the contact is the pieces' assembly
        geom_name = "search" if normal == "hertz" else "strips: geometry, loads, creep"
        rest_name = "normal + creep" if normal == "hertz" else "pieces' assembly"
        results.append(_row(f"{label}: rhs kernel (compiled loop)", parts["kernel"], "us"))
        results.append(_row(f"{label}:   contact {geom_name}", parts["contact geometry"], "us"))
        results.append(_row(f"{label}:   contact {rest_name}", [contacts - geom], "us"))
        results.append(_row(f"{label}:   suspension", parts["suspension"], "us"))
        results.append(_row(f"{label}:   the rest", [kernel - contacts - springs], "us"))
        py = statistics.median(parts["Model.rhs from Python"])
        results.append(_row(f"{label}: Model.rhs wrapper + unboxing", [py - kernel], "us"))
        per_eval = statistics.median(rtf["RK45 wall per rhs evaluation"])
        results.append(_row(f"{label}: scipy RK45 bookkeeping (+ samples)", [per_eval - py], "us"))
    share = recorder_share(1 if quick else 5, quick)
    rec, bare = share["recorded"], share["unrecorded"]
    for stat, f in (("min", min), ("median", statistics.median)):
        pct = 100.0 * (1.0 - f(bare) / f(rec))
        results.append(_row(f"normal: hertz: recorder share of a run ({stat}s)", [pct], "%",
                            "<= 10", pct <= 10.0))  # fmt: skip
    alone = [100.0 * a / min(bare) for a in share["recorder alone"]]
    results.append(_row("normal: hertz: recorder alone / unrecorded run", alone, "%", "<= 10",
                        min(alone) <= 10.0))  # fmt: skip
    results.append(_row("normal: hertz: run_scenario wall", rec, "s"))
    results.append(_row("normal: hertz: unrecorded run wall", bare, "s"))
    return {"title": "Compiled BS23, DOPRI5, RKC, ROS34PW2 and ROS34PW2T vs scipy RK45 on "
            "curve_R250 (one core)",
            "results": results, "meta": meta}  # fmt: skip
