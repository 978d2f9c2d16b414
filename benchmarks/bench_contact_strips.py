"""Speed of the normal-contact models: per wheel, and per right-hand-side call of curve_R250.

``run()``:

- the per-wheel contact (``wheel_contact``: geometry, normal model, creep forces) at four
  poses of an S1002 wheel on UIC60 1:40 carrying about 65 kN (centred, tread, root, flange),
  timed inside a jitted loop, for every normal model at its default grid, the models'
  repeats interleaved and each repeat about 40 ms long whatever the model; min and median;
- the right-hand side of ``scenarios/curve_R250.yaml`` at the state 60 m along the track
  (reached by running with Hertz), the same state evaluated with a model built for each
  normal model (its own Hunt-Crossley factor): repeats of every model interleaved (hertz,
  elastic_strips, kik_piotrowski, hertz, ...) so that the machine's load hits all alike, each
  about 40 ms long; min and median of the repeats (CPU time), and the ratios to Hertz (the
  issue's budget: the default at most 2x Hertz);
- the **strip kernel by part** (issue 12) on the wheel poses of a DOPRI5 run of curve_R250
  with the default contact (the samples in the curve, s >= 60 m): each part of
  ``strip_state`` timed alone in a jitted loop over the poses, on the inputs the previous
  parts gave there (strip_geometry, the normal loads, slips + damping, the equivalent
  ellipses, creep = Kalker + FASTSIM per strip, of it the Kalker look-ups alone), the whole
  ``wheel_contact`` and, as the difference, the pieces' assembly; µs per wheel;
- the rhs kernel of every normal model in a compiled loop over the recorded curve states
  (those of the strip-kernel section), µs per call and the ratios to Hertz;
- **the strip scan by class** (issue 12, search coherence; :func:`scan_profile`) on the curve's
  wheel poses and on those of a DOPRI5 run of straight_disturbance: per wheel, the gaps the
  coarse, half and cell tests evaluate, the strips they reject, the strips evaluated without
  overlap and those in overlap; the µs per wheel of strip_geometry, of the strips in overlap
  alone (the floor of any exact method) and of the cheapest conceivable coherence skip (a
  perfect, free bound: :func:`_perfect_coherence`), against the rhs kernel on the same states;
- **elastic_strips' coupled solve** on the same wheel poses: strips, groups and Newton
  iterations per wheel, the solve (with strip_geometry) from the local model's loads (the
  default start) and from the earlier line-contact start, and how far the two solutions differ;
- **before/after** (issue 12): the tree of :data:`BASELINE_COMMIT` (checked out into a
  temporary git worktree) and this tree in alternating subprocesses on the same recorded
  poses and states: ``wheel_contact`` and ``strip_state`` µs per wheel, the rhs kernel and a
  ``Model.rhs`` call µs per call (curve states), and the whole curve_R250 run with DOPRI5
  (real-time factor by wall and by CPU time, right-hand-side calls).

Times are the CPU time of the measuring thread (``time.thread_time``) where a loop is timed:
on a shared machine it leaves out the time the thread waits for a core, which wall time
does not (the issue-12 figures in wall time moved 2-4x between repeats; CPU time by a few
per cent). Repeats interleaved; min and median.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from bogiesim._numba import jit, jit_inline
from bogiesim.contact import _wheel_contact_kernel as W
from bogiesim.contact import fields as fc
from bogiesim.contact._kalker_kernel import kalker_coefficients
from bogiesim.contact._search_kernel import _pose_terms, _strip_gap
from bogiesim.contact._strips_kernel import (
    _CELL_TEST_M,
    _MAXIT,
    COARSE,
    GAP_CURVATURE,
    MAXSTRIPS,
    MAXSUB,
    NS,
    S_Q,
    S_W,
    TAPER_D1,
    _no_overlap,
    _strip_row,
    _subdivisions,
    solve_strips,
    solve_strips_line_start,
    strip_geometry,
)
from bogiesim.contact.assembly import build_contact_geometry
from bogiesim.contact.creep import model_parameters
from bogiesim.contact.kalker import kalker_table
from bogiesim.contact.parameters import NORMAL_MODELS, contact_parameters
from bogiesim.contact.tables import contact_tables
from bogiesim.contact.wheel import position_for_load, rigid_position
from bogiesim.profiles._profile_kernel import profile_eval
from bogiesim.simulation import _rhs_kernel as K

RESULT = "contact_strips"
ROOT = Path(__file__).resolve().parents[1]
#: the tree the before/after compares with (the default contact, kik_piotrowski): main before
#: elastic_strips' solver round of 2026-12-15 (its one change on the default's path: the strip
#: scan compiled once, docs/contact_mechanics.md); c4761b3 (before the strip-kernel round of
#: that afternoon) and e90b022 (before issue 12's first strip-kernel stage) are in
#: benchmarks/README.md
BASELINE_COMMIT = "29fc21c"
POSES = {"centred": (0.0, 0.0), "tread": (3e-3, 7.2e-3), "root": (5.6e-3, 0.0),
         "flange": (6.6e-3, 15e-3)}  # fmt: skip
LOAD = 65e3  # [N]
V = 20.0


@numba.njit
def _loop(wheel, rail, wr, y, z, roll, yaw, om, cpar, tables, ktable, creep_p, buf, out, reps):
    n = 0
    for _ in range(reps):
        n = W.wheel_contact(wheel, rail, wr, 0.0, y, z, roll, yaw, 0.0, 0.0, 0.0, 0.0, 0.0, om,
                            om, V, 0.0, cpar, tables, ktable, creep_p, buf, out)  # fmt: skip
    return n


def _summary(times: dict[str, list[float]], label: str, unit: str = "us") -> list[dict]:
    """min and median rows of interleaved repeats, per model."""
    rows = []
    for m, ts in times.items():
        for stat, value in (("min", min(ts)), ("median", statistics.median(ts))):
            rows.append({"name": f"{label}: {m} ({stat})", "value": value, "unit": unit,
                         "goal": "", "met": None})  # fmt: skip
    return rows


def per_wheel(quick: bool) -> tuple[list[dict], dict]:
    geom = build_contact_geometry("S1002", "UIC60")
    wheel, rail, wr = geom.pair("right")
    ktable = kalker_table()
    creep_p = np.array([model_parameters("fastsim")] * 2)
    buf = np.zeros((fc.MAXPTS, fc.NFIELDS))
    out = np.zeros((fc.MAXPTS, W.NK))
    om = V / 0.46
    window = 0.002 if quick else 0.04  # wall time of one timed repeat [s], the same for all
    repeats = 2 if quick else 5
    models = [m for m in NORMAL_MODELS if not (quick and m == "elastic_strips")]
    rows, meta = [], {}
    for pose, (y, yaw) in POSES.items():
        roll = rigid_position(geom, y, yaw)[1]
        args = {}
        for name in models:
            cpar = contact_parameters(mu_tread=0.3, mu_flange=0.3, normal=name)
            z = position_for_load(geom, "right", y, roll, yaw, LOAD, cpar=cpar, spin=om, speed=V)
            args[name] = (wheel, rail, wr, y, z, roll, yaw, om, cpar, contact_tables(cpar),
                          ktable, creep_p, buf, out)  # fmt: skip
            _loop(*args[name], 1)
        # calls per repeat so that every model's repeat lasts about `window`: on a shared
        # machine a window short enough to fit in one scheduler time slice escapes the
        # preemption that longer ones suffer, so windows of unequal length bias the minima
        # (the coupled model, once timed in windows 20 times shorter, came out below Hertz)
        calls = {}
        for name in models:
            t0 = time.perf_counter()
            _loop(*args[name], 20)
            per_call = (time.perf_counter() - t0) / 20
            calls[name] = max(1, int(window / per_call))
        times = {m: [] for m in models}
        for _ in range(repeats):
            for name in models:  # interleaved: the machine's load hits every model alike
                n = calls[name]
                t0 = time.perf_counter()
                _loop(*args[name], n)
                times[name].append((time.perf_counter() - t0) / n * 1e6)
        rows += _summary(times, f"wheel {pose}")
        meta[pose] = {"times_us": times, "calls": calls}
    return rows, meta


def _state_model(sc, normal: str):
    """The bogie model of scenario ``sc`` with the normal-contact model ``normal``."""
    from bogiesim.simulation.model import build_model

    return build_model(
        dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=normal))
    )


def rhs_models(quick: bool) -> tuple[list[dict], dict]:
    import bench_dynamics as bd

    from bogiesim.simulation.model import initial_state
    from bogiesim.simulation.simulate import simulate

    sc, _default, _y0 = bd._model("curve_R250.yaml")
    models = {m: _state_model(sc, m) for m in NORMAL_MODELS}
    hertz = models["hertz"]
    t_end = (bd.RHS_DISTANCE_M - sc.run.start_distance) / hertz.speed
    if quick:
        t_end = 0.2  # a state near the start: the suite only has to run
    states = []
    simulate(hertz, initial_state(hertz, sc.run.initial), t_end,
             on_sample=lambda ev: states.append(ev), **bd.SOLVER)  # fmt: skip
    t, y = states[-1].t, states[-1].y
    timed = list(NORMAL_MODELS)
    # calls per repeat: elastic_strips' repeats as long as the others' (about 40 ms each)
    calls = {m: (50 if quick else 1000) for m in timed}
    calls["elastic_strips"] = 5 if quick else 200
    repeats = 2 if quick else 7
    times = {m: [] for m in timed}
    for m in models:
        models[m].rhs(t, y)  # compiled, caches warm
    for _ in range(repeats):
        for m in timed:  # interleaved: hertz, elastic_strips, kik_piotrowski, hertz, ...
            t0 = time.thread_time()
            for _ in range(calls[m]):
                models[m].rhs(t, y)
            times[m].append((time.thread_time() - t0) / calls[m] * 1e6)
    rows = _summary(times, "curve_R250 rhs")
    for m in ("kik_piotrowski", "elastic_strips"):
        for stat, f in (("min", min), ("median", statistics.median)):
            ratio = f(times[m]) / f(times["hertz"])
            met = bool(ratio <= 2.0) if m == "kik_piotrowski" else None
            rows.append({"name": f"curve_R250 rhs: {m} / hertz ({stat}s)", "value": ratio,
                         "unit": "-", "goal": "<= 2" if met is not None else "",
                         "met": met})  # fmt: skip
    return rows, {"state_time_s": float(t), "repeats": repeats, "calls": calls,
                  "times_us": times}  # fmt: skip


# ------------------------------------------------------------------ the strip kernel by part
PART_NAMES = ("strip_geometry", "normal loads", "slips + damping", "equivalent ellipses",
              "creep (Kalker + FASTSIM)", "  of it: Kalker look-ups")  # fmt: skip


@jit
def _strip_inputs(poses, sides, wheel, rail, wr, cpar, tables, ktable, creep_p, store):
    """strip_state at every pose, keeping each pose's rows, loads, state and ellipses."""
    R, NN, QD, ST, AE, BE, NE = store
    for i in range(poses.shape[0]):
        p = poses[i]
        n, _gap = W.strip_state(wheel, rail, wr[sides[i]], p[0], p[1], p[2], p[3], p[4], p[5],
                                p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], cpar, tables,
                                ktable, creep_p, R[i], QD[i], ST[i], AE[i], BE[i],
                                NE[i])  # fmt: skip
        NN[i] = n


@jit
def _time_part(part, poses, sides, wheel, rail, wr, cpar, tables, ktable, creep_p, store, buf,
               kout):  # fmt: skip
    """One pass of a part over the poses (-1: the whole wheel_contact), on stored inputs."""
    R, NN, QD, ST, AE, BE, NE = store
    rows = np.empty((MAXSTRIPS, NS))
    acc = 0.0
    for i in range(poses.shape[0]):
        p, w, n = poses[i], wr[sides[i]], NN[i]
        if part == -1:
            acc += W.wheel_contact(wheel, rail, w, p[0], p[1], p[2], p[3], p[4], p[5], p[6],
                                   p[7], p[8], p[9], p[10], p[11], p[12], p[13], cpar, tables,
                                   ktable, creep_p, buf, kout)  # fmt: skip
        elif part == 0:
            acc += strip_geometry(wheel, rail, w, p[1], p[2], p[3], p[4],
                                  cpar[fc.CP_STRIP_DS0], cpar[fc.CP_STRIP_WFINE], tables,
                                  rows)[0]  # fmt: skip
        elif part == 1:
            W.strip_normal_loads(R[i], n, cpar, tables)
        elif part == 2:
            W.strip_slips(R[i], n, w, p[0], p[1], p[3], p[4], p[5], p[6], p[7], p[8], p[9],
                          p[10], p[11], p[12], p[13], cpar[fc.CP_HC], QD[i], ST[i])  # fmt: skip
        elif part == 3:
            W._equivalent_ellipses(R[i], n, QD[i], AE[i], BE[i], NE[i])
        elif part == 4:
            W.strip_creep(R[i], n, QD[i], ST[i], AE[i], BE[i], NE[i], p[12], p[13], cpar,
                          ktable, creep_p)  # fmt: skip
        else:  # the Kalker look-ups alone, as strip_creep makes them (one per new ellipse)
            a_prev = b_prev = -1.0
            for j in range(n):
                if QD[i, j] > 0.0 and (AE[i, j] != a_prev or BE[i, j] != b_prev):
                    acc += kalker_coefficients(AE[i, j], BE[i, j], cpar[fc.CP_NU], ktable)[0]
                    a_prev, b_prev = AE[i, j], BE[i, j]
    return acc


def curve_states(quick: bool):
    """(model, [(t, y)], poses, sides) of a DOPRI5 run of curve_R250 with the default contact:
    the samples in the curve (s >= 60 m; quick: the first 0.1 s) and their wheel poses."""
    import bench_integrator as bi

    from bogiesim.simulation.model import build_model, initial_state
    from bogiesim.simulation.simulate import end_time, simulate

    sc = bi._scenario(None)
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    t_curve = 0.0 if quick else (bi.CURVE_FROM_M - sc.run.start_distance) / model.speed
    t_end = 0.1 if quick else end_time(model, sc.run.end_time(model.track.length))
    samples = []
    simulate(model, y0, t_end, method="DOPRI5", on_sample=samples.append)
    states = [(e.t, e.y) for e in samples if e.t >= t_curve]
    poses, sides = [], []
    for t, y in states:
        for p in bi.wheel_poses(model, t, y):
            sides.append(p[0])
            poses.append(p[1:])
    return model, states, np.array(poses), np.array(sides, dtype=np.int64)


def strip_parts(model, poses, sides, quick: bool) -> tuple[list[dict], dict]:
    """µs per wheel of each part of the strip kernel (module docstring), CPU time."""
    from bogiesim.simulation import _rhs_kernel as K

    poses, sides = poses[:: 6 if quick else 3], sides[:: 6 if quick else 3]
    m = len(poses)
    cpar = model.par[K.P_CONTACT : K.P_CONTACT + fc.NCP]
    cargs = (model.wheel, model.rail, model.wr, cpar, model.htable, model.ktable, model.creep_p)
    store = (np.zeros((m, MAXSTRIPS, NS)), np.zeros(m, np.int64), np.zeros((m, MAXSTRIPS)),
             np.zeros((m, MAXSTRIPS, W.NST)), np.zeros((m, MAXSTRIPS)),
             np.zeros((m, MAXSTRIPS)), np.zeros((m, MAXSTRIPS)))  # fmt: skip
    _strip_inputs(poses, sides, *cargs, store)
    buf, kout = np.empty((fc.MAXPTS, fc.NFIELDS)), np.empty((fc.MAXPTS, W.NK))
    parts = range(-1, len(PART_NAMES))
    for part in parts:  # compiled before timing
        _time_part(part, poses[:1], sides[:1], *cargs, store, buf, kout)
    times = {part: [] for part in parts}
    for _ in range(2 if quick else 15):
        for part in parts:  # interleaved
            t0 = time.thread_time()
            _time_part(part, poses, sides, *cargs, store, buf, kout)
            times[part].append((time.thread_time() - t0) / m * 1e6)
    rows = []
    for stat, f in (("min", min), ("median", statistics.median)):
        whole = f(times[-1])
        summed = sum(f(times[p]) for p in range(len(PART_NAMES) - 1))
        for p, name in enumerate(PART_NAMES):
            rows.append({"name": f"strip kernel: {name} ({stat})", "value": f(times[p]),
                         "unit": "us/wheel", "goal": "", "met": None})  # fmt: skip
        rows.append(
            {
                "name": f"strip kernel: assembly, the rest ({stat})",
                "value": whole - summed,
                "unit": "us/wheel",
                "goal": "",
                "met": None,
            }
        )
        rows.append({"name": f"strip kernel: wheel_contact ({stat})", "value": whole,
                     "unit": "us/wheel", "goal": "", "met": None})  # fmt: skip
    meta = {"poses": m, "strips_per_wheel": float(store[1].mean()),
            "loaded_strips_per_wheel": float((store[2] > 0.0).sum() / m),
            "times_us": {("wheel_contact" if p < 0 else PART_NAMES[p].strip()): t
                         for p, t in times.items()}}  # fmt: skip
    return rows, meta


# ------------------------------------------------- the rhs on the curve's states, every model
@numba.njit
def _kernel_loop(ts, ys, dydt, rc, rw, rws, rg, rb, args):
    for i in range(ts.shape[0]):
        K.rhs_kernel(ts[i], ys[i], dydt, rc, rw, rws, rg, rb, *args)


def rhs_on_curve(sc_states, quick: bool) -> tuple[list[dict], dict]:
    """The rhs kernel in a compiled loop over the recorded curve states, each normal model
    (its own model, the same states), CPU time, repeats interleaved; µs per call."""
    import bench_integrator as bi

    from bogiesim.simulation.model import build_model

    ts = np.array([t for t, _ in sc_states])
    ys = np.array([y for _, y in sc_states])
    prep = {}
    for m in NORMAL_MODELS:
        model = build_model(bi._scenario(m))
        rec, dydt, args = model.new_records(), np.empty(ys.shape[1]), model.kernel_args()
        _kernel_loop(ts[:1], ys[:1], dydt, *rec, args)  # compiled before timing
        prep[m] = (dydt, *rec, args)
    times = {m: [] for m in NORMAL_MODELS}
    for _ in range(2 if quick else 7):
        for m in NORMAL_MODELS:  # interleaved
            t0 = time.thread_time()
            _kernel_loop(ts, ys, *prep[m])
            times[m].append((time.thread_time() - t0) / len(ts) * 1e6)
    rows = _summary(times, "rhs kernel on the curve states")
    for m in ("kik_piotrowski", "elastic_strips"):
        for stat, f in (("min", min), ("median", statistics.median)):
            rows.append({"name": f"rhs kernel on the curve states: {m} / hertz ({stat}s)",
                         "value": f(times[m]) / f(times["hertz"]), "unit": "-", "goal": "",
                         "met": None})  # fmt: skip
    return rows, {"states": len(ts), "times_us": times}


# ------------------------------------ the strip scan by class, and what coherence could save
#: columns of the scan counts (scan_counts)
SCAN_CLASSES = ("coarse node gaps", "strips in coarse-rejected intervals", "middle node gaps",
                "strips in rejected halves", "flange cell end gaps", "strips in rejected cells",
                "strips evaluated, no overlap", "strips in overlap")  # fmt: skip


@jit_inline
def _cell_strips(wheel, sc_, ds0, wfine):
    """Strips of the cell starting at ``sc_`` (as _scan_strips cuts it)."""
    dFm = profile_eval(wheel.x0, wheel.dx, wheel.f, wheel.df, wheel.ddf, sc_ + 0.5 * ds0)[1]
    return _subdivisions(dFm, ds0, wfine)


@jit
def scan_counts(wheel, rail, wr, y_ws, z_ws, roll, yaw, ds0, wfine, c, strips):
    """_scan_strips (with its tests) counting what it does, class by class (SCAN_CLASSES, into
    ``c``); the (s, h) of every strip in overlap into ``strips``; returns their number. A copy
    that counts: :func:`scan_profile` checks that it finds strip_geometry's strips."""
    cr, sr, cy, sy, rho, sa, ca = _pose_terms(roll, yaw)
    side = wr[fc.WR_SIDE]
    rail_end = rail.x0 + (rail.f.size - 1) * rail.dx
    s_mid = wr[fc.WR_YRAIL] - wr[fc.WR_D] - side * y_ws
    margin = 0.003 + abs(wr[fc.WR_R0] * roll)
    s_lo = max(wr[fc.WR_SLO], s_mid + rail.x0 - margin)
    s_hi = min(wr[fc.WR_SHI], s_mid + rail_end + margin)
    x0, big, half, s_split = wheel.x0, COARSE * ds0, COARSE // 2, wr[fc.WR_SSPLIT]
    n = 0
    gb, dFb = 0.0, 0.0
    k0 = int(math.floor((s_lo - x0) / big))
    for kb in range(k0, int(math.ceil((s_hi - x0) / big))):
        sa_ = x0 + kb * big
        if kb == k0:
            ev = _strip_gap(wheel, rail, wr, sa_, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
            ga, dFa = ev[0], ev[2]
            c[0] += 1
        else:
            ga, dFa = gb, dFb
        ev = _strip_gap(wheel, rail, wr, sa_ + big, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
        gb, dFb = ev[0], ev[2]
        c[0] += 1
        slope = max(abs(dFa), abs(dFb))
        w = 1.0 + slope * slope
        if min(ga, gb) > 0.125 * GAP_CURVATURE * w * math.sqrt(w) * big * big:
            for kc in range(COARSE):
                c[1] += _cell_strips(wheel, sa_ + kc * ds0, ds0, wfine)
            continue
        ev = _strip_gap(wheel, rail, wr, sa_ + half * ds0, y_ws, z_ws, cr, sr, cy, sy, rho, sa, ca)
        gm, dFmid = ev[0], ev[2]
        c[2] += 1
        for kh in range(2):
            gl, dFl = (ga, dFa) if kh == 0 else (gm, dFmid)
            gr_h, dFr_h = (gm, dFmid) if kh == 0 else (gb, dFb)
            if _no_overlap(gl, gr_h, max(abs(dFl), abs(dFr_h)), half * ds0):
                for kc in range(kh * half, (kh + 1) * half):
                    c[3] += _cell_strips(wheel, sa_ + kc * ds0, ds0, wfine)
                continue
            have_left = True
            for kc in range(kh * half, (kh + 1) * half):
                sc_ = sa_ + kc * ds0
                dFm = profile_eval(wheel.x0, wheel.dx, wheel.f, wheel.df, wheel.ddf,
                                   sc_ + 0.5 * ds0)[1]  # fmt: skip
                m = _subdivisions(dFm, ds0, wfine)
                h = ds0 / m
                if m >= _CELL_TEST_M and sc_ + ds0 <= s_split:
                    if not have_left:
                        ev = _strip_gap(wheel, rail, wr, sc_, y_ws, z_ws, cr, sr, cy, sy, rho,
                                        sa, ca)  # fmt: skip
                        gl, dFl = ev[0], ev[2]
                        c[4] += 1
                    if kc == (kh + 1) * half - 1:
                        gr, dFr = gr_h, dFr_h
                    else:
                        ev = _strip_gap(wheel, rail, wr, sc_ + ds0, y_ws, z_ws, cr, sr, cy, sy,
                                        rho, sa, ca)  # fmt: skip
                        gr, dFr = ev[0], ev[2]
                        c[4] += 1
                    skip = _no_overlap(gl, gr, max(abs(dFl), abs(dFr), abs(dFm)), ds0)
                    gl, dFl, have_left = gr, dFr, True
                    if skip:
                        c[5] += m
                        continue
                else:
                    have_left = False
                for i in range(m):
                    s = sc_ + (i + 0.5) * h
                    if _strip_gap(wheel, rail, wr, s, y_ws, z_ws, cr, sr, cy, sy, rho, sa,
                                  ca)[0] >= 0.0:  # fmt: skip
                        c[6] += 1
                        continue
                    c[7] += 1
                    if n < MAXSTRIPS:
                        strips[n, 0], strips[n, 1] = s, h
                        n += 1
    return n


@jit
def _scan_geometry(poses, sides, wheel, rail, wr, ds0, wfine, tab, rows):
    """strip_geometry at every pose (the scan as the kernel runs it)."""
    acc = 0
    for i in range(poses.shape[0]):
        p = poses[i]
        acc += strip_geometry(wheel, rail, wr[sides[i]], p[1], p[2], p[3], p[4], ds0, wfine,
                              tab, rows)[0]  # fmt: skip
    return acc


@jit
def _known_strips(poses, sides, wheel, rail, wr, tab, rows, strips, nstrips, with_rows):
    """Only the strips known to overlap at each pose: their gaps and (``with_rows``) their
    rows. With rows, the part of the scan no exact method can skip."""
    acc = 0.0
    for i in range(poses.shape[0]):
        p, w = poses[i], wr[sides[i]]
        cr, sr, cy, sy, rho, sa, ca = _pose_terms(p[3], p[4])
        for k in range(nstrips[i]):
            s = strips[i, k, 0]
            ev = _strip_gap(wheel, rail, w, s, p[1], p[2], cr, sr, cy, sy, rho, sa, ca)
            acc += ev[0]
            if with_rows:
                _strip_row(wheel, rail, w, s, strips[i, k, 1], (*ev, p[1]), cr, sr, cy, sy,
                           tab, rows, k)  # fmt: skip
    return acc


@jit
def _grid_gaps(poses, sides, wheel, rail, wr, ds0, cells, gaps):
    """The gap of every strip of the wheel's grid (index cell * MAXSUB + i) at every pose."""
    for j in range(poses.shape[0]):
        p, w = poses[j], wr[sides[j]]
        cr, sr, cy, sy, rho, sa, ca = _pose_terms(p[3], p[4])
        for c in range(cells.size):
            h = ds0 / cells[c]
            for i in range(cells[c]):
                s = wheel.x0 + c * ds0 + (i + 0.5) * h
                gaps[j, c * MAXSUB + i] = _strip_gap(wheel, rail, w, s, p[1], p[2], cr, sr, cy,
                                                     sy, rho, sa, ca)[0]  # fmt: skip


@jit
def _perfect_coherence(poses, sides, wheel, rail, wr, ds0, cells, gaps, bound, tab, rows,
                       store):  # fmt: skip
    """The cheapest a coherence skip could be: every strip of the scan range looked up in a
    cache holding its exact gap at this very pose (a perfect bound, free), only those with a
    gap <= ``bound`` evaluated (their gap stored back, as a cache would), their rows filled
    where they overlap. What remains is the range, the look-ups and the strips near or in
    overlap."""
    acc = 0
    for j in range(poses.shape[0]):
        p, w = poses[j], wr[sides[j]]
        cr, sr, cy, sy, rho, sa, ca = _pose_terms(p[3], p[4])
        rail_end = rail.x0 + (rail.f.size - 1) * rail.dx
        s_mid = w[fc.WR_YRAIL] - w[fc.WR_D] - w[fc.WR_SIDE] * p[1]
        margin = 0.003 + abs(w[fc.WR_R0] * p[3])
        s_lo = max(w[fc.WR_SLO], s_mid + rail.x0 - margin)
        s_hi = min(w[fc.WR_SHI], s_mid + rail_end + margin)
        c0 = max(0, int(math.floor((s_lo - wheel.x0) / ds0)))
        c1 = min(cells.size, int(math.ceil((s_hi - wheel.x0) / ds0)))
        n = 0
        for c in range(c0, c1):
            h = ds0 / cells[c]
            for i in range(cells[c]):
                if gaps[j, c * MAXSUB + i] > bound:
                    continue
                s = wheel.x0 + c * ds0 + (i + 0.5) * h
                ev = _strip_gap(wheel, rail, w, s, p[1], p[2], cr, sr, cy, sy, rho, sa, ca)
                store[c * MAXSUB + i] = ev[0]
                if ev[0] < 0.0:
                    _strip_row(wheel, rail, w, s, h, (*ev, p[1]), cr, sr, cy, sy, tab, rows, n)
                    n += 1
        acc += n
    return acc


def straight_states(quick: bool):
    """(model, [(t, y)], poses, sides) of a DOPRI5 run of straight_disturbance (quick: 0.1 s)."""
    import bench_integrator as bi

    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model, initial_state
    from bogiesim.simulation.simulate import end_time, simulate

    sc = load_scenario(ROOT / "scenarios" / "straight_disturbance.yaml")
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    t_end = 0.1 if quick else end_time(model, sc.run.end_time(model.track.length))
    samples = []
    simulate(model, y0, t_end, method="DOPRI5", on_sample=samples.append)
    states = [(e.t, e.y) for e in samples]
    poses, sides = [], []
    for t, y in states:
        for p in bi.wheel_poses(model, t, y):
            sides.append(p[0])
            poses.append(p[1:])
    return model, states, np.array(poses), np.array(sides, dtype=np.int64)


def scan_profile(label, model, states, poses, sides, quick: bool) -> tuple[list[dict], dict]:
    """The strip scan by class on a run's wheel poses (issue 12, search coherence): per
    wheel, the gaps the coarse, half and cell tests evaluate and the strips they reject, the
    strips evaluated without overlap, those in overlap; CPU time per wheel of strip_geometry,
    of the strips in overlap alone (the floor of any exact method), of a gap evaluation, and
    of the perfect coherence skip (:func:`_perfect_coherence`, bounds 0, 20 and 100 µm); and
    the rhs kernel per call on the run's states, to put the savings against."""
    poses, sides = poses[:: 8 if quick else 1], sides[:: 8 if quick else 1]
    m = len(poses)
    cpar = model.par[K.P_CONTACT : K.P_CONTACT + fc.NCP]
    ds0, wfine = cpar[fc.CP_STRIP_DS0], cpar[fc.CP_STRIP_WFINE]
    geo = (model.wheel, model.rail, model.wr)
    counts = np.zeros((m, len(SCAN_CLASSES)), np.int64)
    strips, nstrips = np.zeros((m, MAXSTRIPS, 2)), np.zeros(m, np.int64)
    rows = np.zeros((MAXSTRIPS, NS))
    for i in range(m):
        p, w = poses[i], model.wr[sides[i]]
        nstrips[i] = scan_counts(*geo[:2], w, p[1], p[2], p[3], p[4], ds0, wfine, counts[i],
                                 strips[i])  # fmt: skip
        n = strip_geometry(*geo[:2], w, p[1], p[2], p[3], p[4], ds0, wfine, model.htable, rows)[0]
        if n != nstrips[i] or not np.array_equal(rows[:n, fc.F_S], strips[i, :n, 0]):
            raise RuntimeError("scan_counts no longer follows _scan_strips: update the copy")
    last = model.wheel.x0 + (model.wheel.f.size - 1) * model.wheel.dx
    ncell = int((last - model.wheel.x0) / ds0)
    cells = np.array([_cell_strips(model.wheel, model.wheel.x0 + c * ds0, ds0, wfine)
                      for c in range(ncell)], dtype=np.int64)  # fmt: skip
    gaps = np.full((m, ncell * MAXSUB), np.inf)
    _grid_gaps(poses, sides, *geo, ds0, cells, gaps)
    store = np.empty(ncell * MAXSUB)
    bounds = (0.0, 2e-5, 1e-4)
    timed = {
        "strip_geometry": (
            lambda: _scan_geometry(poses, sides, *geo, ds0, wfine, model.htable, rows),
            m,
        ),  # fmt: skip
        "strips in overlap alone": (
            lambda: _known_strips(poses, sides, *geo, model.htable, rows, strips, nstrips, True),
            m,
        ),  # fmt: skip
        "one gap evaluation": (
            lambda: _known_strips(poses, sides, *geo, model.htable, rows, strips, nstrips, False),
            max(1, int(nstrips.sum())),
        ),  # fmt: skip
    }
    for b in bounds:
        timed[f"perfect coherence skip, bound {b * 1e6:g} um"] = (
            lambda b=b: _perfect_coherence(poses, sides, *geo, ds0, cells, gaps, b, model.htable,
                                           rows, store), m)  # fmt: skip
    ts = np.array([t for t, _ in states])
    ys = np.array([y for _, y in states])
    rec, dydt, args = model.new_records(), np.empty(ys.shape[1]), model.kernel_args()
    timed["rhs kernel"] = (lambda: _kernel_loop(ts, ys, dydt, *rec, args), len(ts))
    for f, _n in timed.values():
        f()  # compiled before timing
    times = {k: [] for k in timed}
    for _ in range(2 if quick else 9):
        for k, (f, n) in timed.items():  # interleaved
            t0 = time.thread_time()
            f()
            times[k].append((time.thread_time() - t0) / n * 1e6)
    mean = counts.mean(axis=0)
    per_class = dict(zip(SCAN_CLASSES, mean.tolist(), strict=True))
    rows_out = [{"name": f"scan {label}: {c} per wheel", "value": v, "unit": "-", "goal": "",
                 "met": None} for c, v in per_class.items()]  # fmt: skip
    for k, v in times.items():
        unit = "us/call" if k == "rhs kernel" else "us/eval" if k == "one gap evaluation" else (
            "us/wheel")  # fmt: skip
        rows_out += _summary({k: v}, f"scan {label}", unit)
    wheels = m / max(1, len(ts))
    geom, kern = min(times["strip_geometry"]), min(times["rhs kernel"])
    for k in ["strips in overlap alone"] + [f"perfect coherence skip, bound {b * 1e6:g} um"
                                            for b in bounds]:  # fmt: skip
        saving = (geom - min(times[k])) * wheels / kern
        rows_out.append({"name": f"scan {label}: at most saved by '{k}' / rhs kernel (mins)",
                         "value": saving, "unit": "-", "goal": "", "met": None})  # fmt: skip
    meta = {"poses": m, "states": len(ts), "counts_mean": per_class,
            "counts_max": dict(zip(SCAN_CLASSES, counts.max(axis=0).tolist(), strict=True)),
            "evaluated_within_bound": {f"{b:g}": float((gaps <= b).sum(axis=1).mean())
                                       for b in bounds},
            "times_us": times}  # fmt: skip
    return rows_out, meta


# --------------------------------------------------- elastic_strips' solve on the curve poses
@jit
def _elastic_solves(poses, sides, wheel, rail, wr, ds0, wfine, estar, tab, R, NN, IT, start):
    """strip_geometry then the coupled solve at every pose (start 0: solve_strips, from the
    local model's loads; 1: solve_strips_line_start); the rows in R, iterations in IT."""
    for i in range(poses.shape[0]):
        p = poses[i]
        n = strip_geometry(wheel, rail, wr[sides[i]], p[1], p[2], p[3], p[4], ds0, wfine, tab,
                           R[i])[0]  # fmt: skip
        NN[i] = n
        if start == 0:
            IT[i] = solve_strips(R[i], n, estar, tab)
        else:
            IT[i] = solve_strips_line_start(R[i], n, estar, tab)


@jit
def _group_sizes(R, NN, sizes):
    """Strips of every coupled group (solve_strips' grouping) at every pose; returns the
    number of groups."""
    g = 0
    for p in range(R.shape[0]):
        rows, n, i0 = R[p], NN[p], 0
        while i0 < n:
            i1 = i0 + 1
            while i1 < n:
                near = False
                for a in range(i0, i1):
                    d2 = ((rows[a, 0] - rows[i1, 0]) ** 2 + (rows[a, 1] - rows[i1, 1]) ** 2
                          + (rows[a, 2] - rows[i1, 2]) ** 2)  # fmt: skip
                    if d2 < TAPER_D1 * TAPER_D1:
                        near = True
                        break
                if not near:
                    break
                i1 += 1
            sizes[g] = i1 - i0
            g += 1
            i0 = i1
    return g


def elastic_solve(model, poses, sides, quick: bool) -> tuple[list[dict], dict]:
    """elastic_strips' coupled solve on the wheel poses of the curve (``model``'s geometry
    and strip grid): strips, groups and Newton iterations per wheel, its cost from either
    start (CPU time, interleaved, µs per wheel, strip_geometry included: timed alone above)
    and how far the two solutions differ (each converged to the solver's tolerance _TOL_U
    on the displacements)."""
    from bogiesim.contact.strips import strip_tables

    poses, sides = poses[:: 6 if quick else 1], sides[:: 6 if quick else 1]
    m = len(poses)
    cpar = model.par[K.P_CONTACT : K.P_CONTACT + fc.NCP]
    geo = (model.wheel, model.rail, model.wr, cpar[fc.CP_STRIP_DS0], cpar[fc.CP_STRIP_WFINE],
           cpar[fc.CP_ESTAR], strip_tables())  # fmt: skip
    out = {}
    for start in (0, 1):
        R = np.zeros((m, MAXSTRIPS, NS))
        NN, IT = np.zeros(m, np.int64), np.zeros(m, np.int64)
        args = (poses, sides, *geo, R, NN, IT, start)
        _elastic_solves(*args)
        out[start] = (args, R, NN, IT)
    times = {0: [], 1: []}
    for _ in range(2 if quick else 7):
        for start in (0, 1):
            t0 = time.thread_time()
            _elastic_solves(*out[start][0])
            times[start].append((time.thread_time() - t0) / m * 1e6)
    (_, R0, NN, IT0), (_, R1, _, IT1) = out[0], out[1]
    sizes = np.zeros(m * 8, np.int64)
    sizes = sizes[: _group_sizes(R0, NN, sizes)]
    q0, q1 = R0[..., S_Q], R1[..., S_Q]
    dq = np.max(np.abs(q0 - q1), axis=1) / np.maximum(q0.max(axis=1), 1.0)
    force = lambda r: np.sum(r[..., S_Q] * r[..., S_W], axis=1)  # noqa: E731
    df = np.abs(force(R0) - force(R1)) / np.maximum(force(R1), 1.0)
    stats = {
        "strips per wheel (mean / max)": (float(NN.mean()), int(NN.max())),
        "groups per wheel (mean)": float(len(sizes) / m),
        "strips per group (mean / max)": (float(sizes.mean()), int(sizes.max())),
        "iterations per wheel, local start (mean / max)": (float(IT0.mean()), int(IT0.max())),
        "iterations per wheel, line start (mean / max)": (float(IT1.mean()), int(IT1.max())),
        "wheels unconverged (local / line start)": (
            int((IT0 >= _MAXIT).sum()),
            int((IT1 >= _MAXIT).sum()),
        ),
        "largest load difference / largest load": float(dq.max()),
        "largest normal-force difference, relative": float(df.max()),
    }
    rows = []
    for start, label in ((0, "local start"), (1, "line start")):
        for stat, f in (("min", min), ("median", statistics.median)):
            rows.append({"name": f"elastic solve + geometry, {label} ({stat})",
                         "value": f(times[start]), "unit": "us/wheel", "goal": "",
                         "met": None})  # fmt: skip
    for k, v in stats.items():
        for i, x in enumerate(v if isinstance(v, tuple) else (v,)):
            part = k.split("(")[1].rstrip(")").split(" / ")[i] if isinstance(v, tuple) else ""
            rows.append({"name": f"elastic solve: {k.split(' (')[0]}{' ' + part if part else ''}",
                         "value": x, "unit": "-", "goal": "", "met": None})  # fmt: skip
    return rows, {"poses": m, "stats": stats, "times_us": times}


# ------------------------------------------------------------ before/after, two source trees
#: the measurement, run in a subprocess by either tree (only API both trees have); the timing
#: loops are not cached (numba would keep one tree's compiled callees for the other)
MEASURE = r"""
import json, sys, time
import numba, numpy as np
from bogiesim.contact._strips_kernel import MAXSTRIPS, NS
from bogiesim.contact._wheel_contact_kernel import NK, NST, strip_state, wheel_contact
from bogiesim.contact.fields import MAXPTS, NCP, NFIELDS
from bogiesim.scenario import load_scenario
from bogiesim.simulation import _rhs_kernel as K
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import end_time, simulate

@numba.njit
def contacts(poses, sides, wheel, rail, wr, cpar, htable, ktable, creep_p, part):
    buf, kout = np.empty((MAXPTS, NFIELDS)), np.empty((MAXPTS, NK))
    rows, qd = np.empty((MAXSTRIPS, NS)), np.empty(MAXSTRIPS)
    st, aeq = np.empty((MAXSTRIPS, NST)), np.empty(MAXSTRIPS)
    beq, neq = np.empty(MAXSTRIPS), np.empty(MAXSTRIPS)
    acc = 0.0
    for i in range(poses.shape[0]):
        p, w = poses[i], wr[sides[i]]
        if part == 0:
            acc += wheel_contact(wheel, rail, w, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7],
                                 p[8], p[9], p[10], p[11], p[12], p[13], cpar, htable, ktable,
                                 creep_p, buf, kout)
        else:
            acc += strip_state(wheel, rail, w, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7],
                               p[8], p[9], p[10], p[11], p[12], p[13], cpar, htable, ktable,
                               creep_p, rows, qd, st, aeq, beq, neq)[0]
    return acc

@numba.njit
def kernel_loop(ts, ys, dydt, rc, rw, rws, rg, rb, args):
    for i in range(ts.shape[0]):
        K.rhs_kernel(ts[i], ys[i], dydt, rc, rw, rws, rg, rb, *args)

def best(f, n, loops):
    b = float("inf")
    for _ in range(loops):
        t0 = time.thread_time()
        f()
        b = min(b, (time.thread_time() - t0) / n * 1e6)
    return b

scenario, data, t_max = sys.argv[1], np.load(sys.argv[2]), float(sys.argv[3])
sc = load_scenario(scenario)
model = build_model(sc)
cpar = model.par[K.P_CONTACT : K.P_CONTACT + NCP]
cargs = (model.wheel, model.rail, model.wr, cpar, model.htable, model.ktable, model.creep_p)
poses, sides, ts, ys = data["poses"], data["sides"], data["ts"], data["ys"]
rec, dydt, args = model.new_records(), np.empty(ys.shape[1]), model.kernel_args()
contacts(poses[:1], sides[:1], *cargs, 0)
contacts(poses[:1], sides[:1], *cargs, 1)
kernel_loop(ts[:1], ys[:1], dydt, *rec, args)
def python_calls():
    for t, y in zip(ts, ys):
        model.rhs(t, y)
out = {"wheel_contact_us": best(lambda: contacts(poses, sides, *cargs, 0), len(poses), 5),
       "strip_state_us": best(lambda: contacts(poses, sides, *cargs, 1), len(poses), 5),
       "rhs_kernel_us": best(lambda: kernel_loop(ts, ys, dydt, *rec, args), len(ts), 5),
       "model_rhs_us": best(python_calls, len(ts), 3)}
y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
t_end = min(t_max, end_time(model, sc.run.end_time(model.track.length)))
s = sc.run.solver
opts = dict(rtol=s.rtol, atol=s.atol, max_step=s.max_step, output_interval=sc.run.output_interval)
simulate(model, y0, 0.01, method="DOPRI5", **opts)  # the integrator compiled (cache warm)
c0 = time.thread_time()
r = simulate(model, y0, t_end, method="DOPRI5", **opts)
cpu = time.thread_time() - c0
out.update(rtf=r.stats["real_time_factor"], rtf_cpu=r.stats["simulated_time_s"] / cpu,
           nfev=r.stats["nfev"], run_cpu_us_per_call=cpu / r.stats["nfev"] * 1e6)
print(json.dumps(out))
"""


def _measure(tree: Path, data: Path, t_max: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    scenario = str(ROOT / "scenarios" / "curve_R250.yaml")
    proc = subprocess.run([sys.executable, "-c", MEASURE, scenario, str(data), str(t_max)],
                          env=env, capture_output=True, text=True)  # fmt: skip
    if proc.returncode != 0:
        raise RuntimeError(f"measurement with {tree} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def before_after(states, poses, sides, quick: bool) -> tuple[list[dict], dict]:
    """The baseline tree and this tree, alternating subprocesses (module docstring)."""
    import bench_vehicle as bv

    repeats, t_max = (1, 0.1) if quick else (3, float("inf"))
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "states.npz"
        np.savez(data, poses=poses, sides=sides, ts=np.array([t for t, _ in states]),
                 ys=np.array([y for _, y in states]))  # fmt: skip
        baseline = None if quick else bv._worktree(BASELINE_COMMIT, Path(tmp))
        try:
            trees = ({"before": baseline} if baseline else {}) | {"now": ROOT}
            for tree in trees.values():  # the trees' numba caches warm, outside the timing
                _measure(tree, data, 0.01)
            runs: dict[str, list[dict]] = {name: [] for name in trees}
            for _ in range(repeats):
                for name, tree in trees.items():  # interleaved: the load hits both alike
                    runs[name].append(_measure(tree, data, t_max))
        finally:
            if baseline is not None:
                bv._remove_worktree(baseline)
    units = {"wheel_contact_us": ("wheel_contact", "us/wheel"),
             "strip_state_us": ("strip_state", "us/wheel"),
             "rhs_kernel_us": ("rhs kernel", "us/call"), "model_rhs_us": ("Model.rhs", "us/call"),
             "run_cpu_us_per_call": ("DOPRI5 run, CPU per rhs call", "us/call"),
             "rtf": ("DOPRI5 run, real-time factor (wall)", "x"),
             "rtf_cpu": ("DOPRI5 run, real-time factor (CPU)", "x")}  # fmt: skip
    rows = []
    for name, rs in runs.items():
        for key, (label, unit) in units.items():
            vals = [r[key] for r in rs]
            best = max(vals) if key.startswith("rtf") else min(vals)
            rows.append({"name": f"{name}: {label} (best)", "value": best, "unit": unit,
                         "goal": "", "met": None})  # fmt: skip
            rows.append({"name": f"{name}: {label} (median)", "value": statistics.median(vals),
                         "unit": unit, "goal": "", "met": None})  # fmt: skip
    if "before" in runs:
        for key in ("wheel_contact_us", "rhs_kernel_us", "rtf_cpu"):
            f = max if key == "rtf_cpu" else min
            ratio = f(r[key] for r in runs["now"]) / f(r[key] for r in runs["before"])
            rows.append({"name": f"now / before: {units[key][0]}", "value": ratio, "unit": "-",
                         "goal": "", "met": None})  # fmt: skip
    return rows, {"baseline_commit": BASELINE_COMMIT, "repeats": repeats, "runs": runs}


def run(quick: bool = False) -> dict:
    wheel_rows, wheel_meta = per_wheel(quick)
    rhs_rows, meta = rhs_models(quick)
    model, states, poses, sides = curve_states(quick)
    part_rows, part_meta = strip_parts(model, poses, sides, quick)
    curve_rows, curve_meta = rhs_on_curve(states, quick)
    scan_rows, scan_meta = scan_profile("curve_R250", model, states, poses, sides, quick)
    straight = straight_states(quick)
    s_rows, s_meta = scan_profile("straight_disturbance", *straight, quick)
    solve_rows, solve_meta = elastic_solve(model, poses, sides, quick)
    ab_rows, ab_meta = before_after(states, poses, sides, quick)
    return {
        "title": "normal-contact models: per wheel (65 kN), per curve_R250 rhs call, the strip "
        "kernel by part, before/after issue 12's strip work; one core",
        "results": wheel_rows
        + rhs_rows
        + part_rows
        + curve_rows
        + scan_rows
        + s_rows
        + solve_rows
        + ab_rows,
        "meta": {
            **meta,
            "wheel_times_us": wheel_meta,
            "wheel_repeats": 2 if quick else 5,
            "strip_parts": part_meta,
            "rhs_on_curve": curve_meta,
            "scan_curve_R250": scan_meta,
            "scan_straight_disturbance": s_meta,
            "elastic_solve": solve_meta,
            "before_after": ab_meta,
        },
    }


if __name__ == "__main__":
    for r in run()["results"]:
        print(r)
