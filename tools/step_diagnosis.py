"""Why DOPRI5 takes the steps it takes on a run scenario (issue 12): a diagnosis tool.

Replays the compiled integrator's step control (:mod:`bogiesim.simulation._dopri5_kernel`:
scipy RK45's tableau, Hairer's RMS error norm, safety 0.9, factors 0.2-10) in numpy on
``Model.rhs`` and records every attempted step: t, h, accepted or not, the error norm and
each state component's share of it, whether a flange is loaded. Prints, per track section
(tangent, transition, curve) and per normal model, the accepted/rejected steps, rhs calls,
the step sizes, and which components dominate the error at rejected steps and at the
smallest accepted ones; then, at a few curve states, the largest |lambda| of the Jacobian
(central differences, ``bogiesim.analysis.stability.state_steps``) times the step taken
there, against DOPRI5's stability boundary on the real axis (about 3.3). ``--rkc``: at the
same states, the longest step RKC (:mod:`bogiesim.simulation._rkc_kernel`) is stable with
on all the Jacobian's eigenvalues (its stability polynomial a_s + b_s T_s(w0 + w1 z),
Sommeijer, Shampine & Verwer 1997, with the stage rule s = 1 + floor(sqrt(1 + 1.54 h rho)))
and the mode that limits it: RKC's region is a thin strip along the negative real axis,
so an oscillatory mode can limit it long before the real ones do.

``--rosw``: the same for the Rosenbrock-W method ROS34PW2 (Rang & Angermann, BIT 45, 2005;
the prototype of :mod:`bogiesim.simulation._rosw_kernel`): replayed in numpy on
``Model.rhs`` with the forward-difference Jacobian refreshed every ``--refresh`` accepted
steps and at rejections of one ``--reject-age`` steps old, scipy's LU, the compiled methods'
RMS norm and PI control; its rhs calls count the Jacobians' columns. ``--gate``: issue 12's
gate against scipy RK45 on the output samples (its cubic Hermite interpolant).
``--time-derivative``: with the W-matrix's t-column, ∂f/∂t by a forward difference per step
(one call more; ``difference``) or the last step's (f_n - f_{n-1} - J (y_n - y_{n-1})) / h
(``lagged``, no call: ``ROS34PW2T``); ``--filtered``: the error estimate filtered by
(I - h γ J)⁻¹ (Shampine 1982; Hairer & Wanner II, IV.8); ``--adapt-order``: a second rejection
in a row shrinks the step with the order observed over the two (1 where f jumps).

Usage: PYTHONPATH=src python tools/step_diagnosis.py [--scenario PATH]
[--normal hertz|kik_piotrowski] [--until S] [--jacobian] [--rkc] [--pi] [--rate-atol A]
[--rosw [--refresh K] [--reject-age A] [--time-derivative [difference|lagged]] [--filtered]
[--adapt-order] [--gate]]
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import time
from pathlib import Path

import numpy as np
from scipy import integrate

from bogiesim.analysis.stability import StateInfo, state_steps
from bogiesim.scenario import load_scenario
from bogiesim.simulation import _rosw_kernel
from bogiesim.simulation._rhs_kernel import C_N as FN
from bogiesim.simulation._rkc_kernel import DAMPING, STAGE_RULE
from bogiesim.simulation.model import Evaluation, build_model, initial_state
from bogiesim.simulation.simulate import (
    SampleRecorder,
    end_time,
    flange_angle_max,
    initial_step,
    simulate,
)

ROOT = Path(__file__).resolve().parents[1]
A, B, C, E = (integrate.RK45.A, integrate.RK45.B, integrate.RK45.C, integrate.RK45.E)


@dataclasses.dataclass
class Attempt:
    t: float
    h: float
    err: float
    accepted: bool
    share: np.ndarray  # each component's e_i^2 / sum
    flange: bool = False  # a flange region loaded at the step's end (accepted steps)


def rk_step(fun, t, y, f, h):
    k = np.empty((7, y.size))
    k[0] = f
    for s in range(1, 6):
        k[s] = fun(t + C[s] * h, y + h * (A[s, :s] @ k[:s]))
    y_new = y + h * (B @ k[:6])
    f_new = fun(t + h, y_new)
    k[6] = f_new
    return y_new, f_new, k


def replay(model, y0, t_end, rtol, atol, scale_fn=None, pi=False):
    """Every attempted step of DOPRI5's control; ``scale_fn(y, y_new)`` the error scale;
    ``pi``: the kernel's PI control (K. Gustafsson, ACM TOMS 17, 1991: the factor
    ``0.9 err^(-0.7/5) err_old^(0.4/5)`` after an accepted step)."""
    fun = model.rhs
    t, y = 0.0, y0.copy()
    f = fun(t, y)
    h_abs = initial_step(fun, t, y, f, t_end, np.inf, 4, rtol, atol)
    attempts = []
    nfev = 2
    err_old = 1e-4
    while t < t_end:
        rejected = False
        while True:
            h = min(t + h_abs, t_end) - t
            y_new, f_new, k = rk_step(fun, t, y, f, h)
            nfev += 6
            if scale_fn is None:
                scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            else:
                scale = scale_fn(y, y_new)
            e = h * (k.T @ E) / scale
            e2 = e * e
            err = float(np.sqrt(e2.mean()))
            ok = err < 1.0
            flange = ok and bool(np.any(model.evaluate(t + h, y_new).contacts[:, :, 1, FN] > 0))
            attempts.append(Attempt(t, h, err, ok, e2 / max(e2.sum(), 1e-300), flange))
            if ok and pi:
                factor = 0.9 * err ** (-0.7 / 5) * err_old ** (0.4 / 5) if err > 0 else 10.0
                factor = min(10.0, max(0.2, factor))
                err_old = max(err, 1e-4)
                if rejected:
                    factor = min(1.0, factor)
                h_abs = h * factor
                break
            if ok:
                factor = 10.0 if err == 0 else min(10.0, 0.9 * err**-0.2)
                if rejected:
                    factor = min(1.0, factor)
                h_abs = h * factor
                break
            h_abs = h * max(0.2, 0.9 * err**-0.2)
            rejected = True
        t, y, f = t + h, y_new, f_new
    return attempts, nfev, y


# ---- ROS34PW2, a Rosenbrock-W method (the --rosw prototype) ------------------------------
#: J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial differential
#: algebraic equations of index 1", BIT 45 (2005) 761-787: ROS34PW2, 4 stages, order 3 with
#: any approximation of the Jacobian (a W-method), embedded order 2, stiffly accurate,
#: L-stable. alpha_ij (the stages' arguments), gamma_ij (the Jacobian's coupling), b, b-hat:
#: the kernel's coefficients (bogiesim.simulation._rosw_kernel), the coupling without its
#: diagonal γ, so the prototype and the compiled method cannot drift apart
ROSW_GAMMA = _rosw_kernel.GAMMA
ROSW_ALPHA = _rosw_kernel.ALPHA
ROSW_COUPLING = np.tril(_rosw_kernel.COUPLING, -1)
ROSW_B = _rosw_kernel.B
ROSW_BHAT = _rosw_kernel.B_HAT


def forward_jacobian(fun, t, y, f, steps):
    """df/dy by forward differences (one call per column; ``f = fun(t, y)`` given)."""
    jac = np.empty((y.size, y.size))
    for j in range(y.size):
        yp = y.copy()
        yp[j] += steps[j]
        jac[:, j] = (fun(t, yp) - f) / steps[j]
    return jac


#: the time step of the forward difference of df/dt [s] (--time-derivative): 0.3 mm of
#: travel at 100 km/h, a track-height change of ~1e-6 m through a 1e-3 irregularity slope,
#: the size of the Jacobian's position steps (``state_steps``)
ROSW_TIME_STEP = 1e-5


def rosw_step(fun, t, y, f, h, jac, ft=None, filtered=False):
    """One ROS34PW2 step: (I - h gamma J) k_i = h f(t + a_i h, y + sum a_ij k_j)
    + h J sum g_ij k_j; the t-derivative is left out (a W-method keeps its order with any
    J, here that of the system with t as a state). Returns y_new, the error vector and the
    stage calls made (3: stage 1 is f)."""
    from scipy.linalg import lu_factor, lu_solve

    lu = lu_factor(np.eye(y.size) - h * ROSW_GAMMA * jac)
    k = np.zeros((4, y.size))
    a_t = ROSW_ALPHA.sum(axis=1)
    g_t = ROSW_COUPLING.sum(axis=1) + ROSW_GAMMA  # gamma_i, Hairer & Wanner IV.7 (7.4a)
    for i in range(4):
        fi = f if i == 0 else fun(t + a_t[i] * h, y + ROSW_ALPHA[i, :i] @ k[:i])
        rhs = h * fi + h * (jac @ (ROSW_COUPLING[i, :i] @ k[:i]))
        if ft is not None:
            rhs += g_t[i] * h * h * ft
        k[i] = lu_solve(lu, rhs)
    err = (ROSW_B - ROSW_BHAT) @ k
    if filtered:  # Shampine's / Radau5's filter (I - h gamma J)^-1 err
        err = lu_solve(lu, err)
    return y + ROSW_B @ k, err, 3


def rosw_replay(
    model,
    y0,
    t_end,
    rtol,
    atol,
    refresh=100,
    samples=None,
    flange=True,
    reject_age=10**9,
    time_derivative=False,
    filtered=False,
    adapt_order=False,
):
    """Every attempted ROS34PW2 step with the compiled methods' RMS norm and PI control
    (k = 3: the embedded order is 2); the forward-difference Jacobian (``state_steps``)
    refreshed after every ``refresh`` accepted steps and at a rejection if it is at least
    ``reject_age`` accepted steps old.
    ``samples``: output times, returned as states on the cubic Hermite interpolant.
    Returns attempts, counts {rhs, jac, lu}, the samples."""
    fun = model.rhs
    steps = state_steps(StateInfo(tuple(model.layout.names())))
    t, y = 0.0, y0.copy()
    f = fun(t, y)
    h_abs = initial_step(fun, t, y, f, t_end, np.inf, 2, rtol, atol)
    jac = forward_jacobian(fun, t, y, f, steps)
    count = {"rhs": 2 + y.size, "jac": 1, "lu": 0}
    age, err_old, attempts, out, i_s = 0, 1e-4, [], [], 0
    lagged = np.zeros(y.size)
    samples = np.asarray([] if samples is None else samples)
    while t < t_end:
        rejected, h_prev, err_prev = False, 0.0, 0.0
        ft = None
        if time_derivative == "lagged":  # df/dt from the last step, no call
            ft = lagged
        elif time_derivative:  # df/dt by a forward difference, once per step
            ft = (fun(t + ROSW_TIME_STEP, y) - f) / ROSW_TIME_STEP
            count["rhs"] += 1
        while True:
            h = min(t + h_abs, t_end) - t
            y_new, evec, calls = rosw_step(fun, t, y, f, h, jac, ft, filtered)
            count["rhs"] += calls
            count["lu"] += 1
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            e2 = (evec / scale) ** 2
            err = float(np.sqrt(e2.mean()))
            ok = err < 1.0
            fl = (
                ok
                and flange
                and bool(np.any(model.evaluate(t + h, y_new).contacts[:, :, 1, FN] > 0))
            )
            attempts.append(Attempt(t, h, err, ok, e2 / max(e2.sum(), 1e-300), fl))
            if ok:
                factor = 0.9 * err ** (-0.7 / 3) * err_old ** (0.4 / 3) if err > 0 else 10.0
                factor = min(10.0, max(0.2, factor))
                if rejected:
                    factor = min(1.0, factor)
                err_old = max(err, 1e-4)
                h_abs = h * factor
                break
            exponent = -1 / 3
            if rejected and adapt_order and err_prev > err:
                # the observed order of the last two rejected attempts: ~1 where the step
                # straddles a jump of f (err ~ h |df|), 3 where it is smooth
                order = np.log(err_prev / err) / np.log(h_prev / h)
                exponent = -1 / min(3.0, max(1.0, order))
            h_abs = h * max(0.2, 0.9 * err**exponent)
            h_prev, err_prev = h, err
            rejected = True
            if age >= reject_age:
                jac = forward_jacobian(fun, t, y, f, steps)
                count["rhs"] += y.size
                count["jac"] += 1
                age = 0
        f_new = fun(t + h, y_new)
        count["rhs"] += 1
        while i_s < samples.size and samples[i_s] <= t + h:
            x = (samples[i_s] - t) / h  # cubic Hermite on (y, f, y_new, f_new)
            h00, h10 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x
            h01, h11 = -2 * x**3 + 3 * x**2, x**3 - x**2
            out.append(h00 * y + h10 * h * f + h01 * y_new + h11 * h * f_new)
            i_s += 1
        # the W-matrix's t-column: any value keeps the order; this one is f's change over
        # the step not explained by J (y' = f(t, y): df = J dy + f_t dt)
        lagged = (f_new - f - jac @ (y_new - y)) / h
        t, y, f = t + h, y_new, f_new
        age += 1
        if age >= refresh:
            jac = forward_jacobian(fun, t, y, f, steps)
            count["rhs"] += y.size
            count["jac"] += 1
            age = 0
    return attempts, count, np.array(out)


def gate_channels(model, times, states):
    """Y/Q, angle of attack, friction power and running resistance of the samples (the
    recorder's channels of model.evaluate at each state)."""
    evs = [model.evaluate(t, y) for t, y in zip(times, states, strict=True)]
    block = Evaluation(*(np.stack([np.asarray(e[i], dtype=float) for e in evs])
                         for i in range(len(evs[0]))))  # fmt: skip
    rec = SampleRecorder(model, flange_angle_max(model))
    rows = rec.rows(block)
    pick = {"Y_Q": "/Y_Q", "angle_of_attack": "/angle_of_attack",
            "friction_power": "criteria/friction_power",
            "running_resistance": "criteria/running_resistance"}  # fmt: skip
    return {q: rows[:, [i for i, n in enumerate(rec.names) if n.endswith(end)]]
            for q, end in pick.items()}  # fmt: skip


def gate_against_rk45(model, y0, t_end, times, states, dt):
    """issue 12's gate: max |dY/Q|, angle of attack [rad], friction power and running
    resistance [fraction of their peak] of the samples against scipy RK45's at rtol 1e-4."""
    ref_t, ref_y = [], []

    def keep(ev):
        ref_t.append(ev.t)
        ref_y.append(ev.y)

    simulate(model, y0, t_end, method="RK45", output_interval=dt, on_sample=keep)
    ref_t, ref_y = np.array(ref_t), np.array(ref_y)
    j = np.clip(np.searchsorted(ref_t, times), 0, ref_t.size - 1)
    mine = np.abs(ref_t[j] - times) < 1e-9  # the output times both runs have
    a = gate_channels(model, times[mine], states[mine])
    b = gate_channels(model, ref_t[j[mine]], ref_y[j[mine]])
    out = {q: float(np.max(np.abs(a[q] - b[q]))) for q in a}
    for q in ("friction_power", "running_resistance"):
        out[q] /= float(np.max(np.abs(b[q])))
    return out


def section(model, t) -> str:
    s = model.start_distance + model.speed * t
    return "tangent" if s < 10.0 else "transition" if s < 60.0 else "curve"


def top(shares, names, n=6):
    tot = np.sum(shares, axis=0)
    tot = tot / tot.sum()
    order = np.argsort(tot)[::-1][:n]
    return ", ".join(f"{names[i]} {100 * tot[i]:.0f}%" for i in order)


def report(model, attempts, nfev, names):
    print(f"rhs calls {nfev}, attempts {len(attempts)}, "
          f"accepted {sum(a.accepted for a in attempts)}, "
          f"rejected {sum(not a.accepted for a in attempts)}")  # fmt: skip
    by = collections.defaultdict(list)
    for a in attempts:
        by[section(model, a.t)].append(a)
    for sec in ("tangent", "transition", "curve"):
        at = by[sec]
        if not at:
            continue
        acc = [a for a in at if a.accepted]
        rej = [a for a in at if not a.accepted]
        hs = np.array([a.h for a in acc])
        dur = hs.sum()
        print(f"\n[{sec}] {dur:.3f} s simulated: accepted {len(acc)} ({len(acc) / dur:.0f}/s), "
              f"rejected {len(rej)}; h median {np.median(hs) * 1e3:.3f} ms, "
              f"p10 {np.percentile(hs, 10) * 1e3:.3f}, p90 {np.percentile(hs, 90) * 1e3:.3f}, "
              f"max {hs.max() * 1e3:.3f}")  # fmt: skip
        print(f"  error at accepted steps: median {np.median([a.err for a in acc]):.3f}")
        print("  error share, all accepted:  " + top([a.share for a in acc], names))
        for fl in (False, True):
            sub = np.array([a.h for a in acc if a.flange == fl])
            if sub.size:
                state = "loaded" if fl else "free  "
                h_med, h10 = np.median(sub) * 1e3, np.percentile(sub, 10) * 1e3
                print(f"  flange {state}: {sub.size} steps over {sub.sum():.3f} s, "
                      f"h median {h_med:.3f} ms, p10 {h10:.3f}")  # fmt: skip
        small = [a for a in acc if a.h <= np.percentile(hs, 10)]
        print("  error share, smallest 10%: " + top([a.share for a in small], names))
        if rej:
            print("  error share, rejected:     " + top([a.share for a in rej], names))
            print(f"  rejected err median {np.median([a.err for a in rej]):.2f}, "
                  f"max {max(a.err for a in rej):.2f}")  # fmt: skip


def jacobian_at(model, t, y, steps):
    n = y.size
    jac = np.empty((n, n))
    for j in range(n):
        yp, ym = y.copy(), y.copy()
        yp[j] += steps[j]
        ym[j] -= steps[j]
        jac[:, j] = (model.rhs(t, yp) - model.rhs(t, ym)) / (2.0 * steps[j])
    return jac


def rkc_growth(s: int, z: np.ndarray) -> np.ndarray:
    """|R_s(z)| of RKC's stability polynomial a_s + b_s T_s(w0 + w1 z) (damping 2/13)."""
    w0 = 1.0 + DAMPING / s**2
    t0, t1, d0, d1, dd0, dd1 = 1.0, w0, 0.0, 1.0, 0.0, 0.0  # T_j, T_j', T_j'' at w0
    for _ in range(s - 1):
        t0, t1 = t1, 2 * w0 * t1 - t0
        d0, d1 = d1, 2 * w0 * d1 - d0 + 2 * t0
        dd0, dd1 = dd1, 2 * w0 * dd1 - dd0 + 4 * d0
    b, w1 = dd1 / d1**2, d1 / dd1
    x = w0 + w1 * z
    c0, c1 = np.ones_like(x), x
    for _ in range(s - 1):
        c0, c1 = c1, 2 * x * c1 - c0
    return np.abs(1.0 - b * t1 + b * c1)


def rkc_limit(lam: np.ndarray, names, vec) -> str:
    """RKC's longest stable step on the eigenvalues ``lam`` (stages by the kernel's rule
    with rho = 1.2 |lambda|max, as its power iteration estimates), calls per simulated
    second there, and the eigenvalue that limits it with its mode's largest entries."""
    rho = 1.2 * np.max(np.abs(lam))
    h_ok = s_ok = None
    for h in np.arange(0.1e-3, 20e-3, 0.05e-3):
        s = 1 + int(np.sqrt(1.0 + STAGE_RULE * h * rho))
        growth = rkc_growth(s, h * lam)
        if growth.max() > 1.0 + 1e-9:
            i = int(np.argmax(growth))
            big = np.argsort(np.abs(vec[:, i]))[::-1][:3]
            mode = ", ".join(names[b] for b in big)
            return (f"RKC stable to h {h_ok * 1e3:.2f} ms (s {s_ok}, {s_ok / h_ok:.0f} "
                    f"calls/s); limited by lambda {lam[i]:.0f} ({mode})")  # fmt: skip
        h_ok, s_ok = h, s
    return "RKC stable beyond 20 ms"


def stiffness(model, y0, attempts, names, t_probe, rkc=False):
    """|lambda|max of the Jacobian at the accepted step nearest to each t in t_probe."""
    info = StateInfo(tuple(names))
    steps = state_steps(info)
    acc = [a for a in attempts if a.accepted]
    ts = np.array([a.t for a in acc])
    # re-integrate to the probes with scipy (the state at those times)
    sol = integrate.solve_ivp(model.rhs, (0.0, max(t_probe)), y0, rtol=1e-4, atol=1e-6,
                              dense_output=True)  # fmt: skip
    print("\nJacobian at probe times: |lambda|max, its eigenvector's largest entries, h there")
    for tp in t_probe:
        y = sol.sol(tp)
        lam, vec = np.linalg.eig(jacobian_at(model, tp, y, steps))
        i = np.argmax(np.abs(lam))
        j = np.argmin(np.abs(ts - tp))
        h = acc[j].h
        v = np.abs(vec[:, i])
        big = np.argsort(v)[::-1][:3]
        print(f"  t {tp:.3f} s ({section(model, tp)}): |lambda| {abs(lam[i]):.0f} 1/s "
              f"(lambda {lam[i]:.0f}), h {h * 1e3:.3f} ms, |lambda| h {abs(lam[i]) * h:.2f}; "
              f"mode: {', '.join(names[b] for b in big)}")  # fmt: skip
        srt = np.sort(np.abs(lam))[::-1][:6]
        print(f"    six largest |lambda|: {', '.join(f'{x:.0f}' for x in srt)}")
        if rkc:
            print(f"    {rkc_limit(lam, names, vec)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--normal", default=None)
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "curve_R250.yaml"))
    ap.add_argument("--until", type=float, default=None, help="simulated seconds")
    ap.add_argument("--jacobian", action="store_true")
    ap.add_argument("--pi", action="store_true", help="the PI step control")
    ap.add_argument("--rkc", action="store_true", help="RKC's stable step at the probes")
    ap.add_argument("--rosw", action="store_true", help="replay ROS34PW2 instead")
    ap.add_argument("--refresh", type=int, default=100, help="ROS34PW2: Jacobian every K steps")
    ap.add_argument(
        "--reject-age",
        type=int,
        default=10**9,
        help="ROS34PW2: a rejection refreshes a Jacobian this many steps old (default never)",
    )
    ap.add_argument(
        "--time-derivative",
        nargs="?",
        const="difference",
        default=None,
        choices=("difference", "lagged"),
        help="ROS34PW2: with df/dt, a forward difference per step or the "
        "last step's (f_new - f - J (y_new - y)) / h",
    )
    ap.add_argument(
        "--filtered",
        action="store_true",
        help="ROS34PW2: the error estimate filtered by (I - h gamma J)^-1",
    )
    ap.add_argument(
        "--adapt-order",
        action="store_true",
        help="ROS34PW2: a second rejection in a row shrinks the step with the "
        "order observed over the two (1 at a jump of f)",
    )
    ap.add_argument("--gate", action="store_true", help="ROS34PW2: issue 12's gate vs RK45")
    ap.add_argument(
        "--rate-atol",
        type=float,
        default=None,
        help="atol of the rates and spin rates (positions keep the scenario's)",
    )
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    if args.normal:
        sc = dataclasses.replace(sc, contact=dataclasses.replace(sc.contact, normal=args.normal))
    model = build_model(sc)
    y0 = initial_state(model, sc.run.initial, start=sc.run.initial.start)
    t_end = end_time(model, sc.run.end_time(model.track.length))
    if args.until:
        t_end = min(t_end, args.until)
    names = model.layout.names()
    w0 = time.perf_counter()
    rtol, atol = sc.run.solver.rtol, sc.run.solver.atol
    scale_fn = None
    if args.rate_atol is not None:
        nq = model.layout.nq
        atols = np.full(y0.size, atol)
        atols[nq:] = args.rate_atol

        def scale_fn(y, y_new):
            return atols + np.maximum(np.abs(y), np.abs(y_new)) * rtol

    if args.rosw:
        dt = sc.run.output_interval
        samples = np.arange(1, int(t_end / dt + 1e-9) + 1) * dt
        attempts, count, states = rosw_replay(model, y0, t_end, rtol, atol, args.refresh,
                                              samples, reject_age=args.reject_age,
                                              time_derivative=args.time_derivative,
                                              filtered=args.filtered,
                                              adapt_order=args.adapt_order)  # fmt: skip
        print(f"ROS34PW2 (df/dt {args.time_derivative}, filtered {args.filtered}), "
              f"Jacobian every {args.refresh} steps and at rejections of one "
              f"{args.reject_age} old: "
              f"rhs calls {count['rhs']} (Jacobians {count['jac']}: "
              f"{count['jac'] * y0.size} calls), LUs {count['lu']}; "
              f"replay wall {time.perf_counter() - w0:.1f} s")  # fmt: skip
        report(model, attempts, count["rhs"], names)
        if args.gate:
            gate = gate_against_rk45(model, y0, t_end, samples[: len(states)], states, dt)
            print("against RK45: " + ", ".join(f"{q} {v:.2e}" for q, v in gate.items()))
        return
    attempts, nfev, _ = replay(model, y0, t_end, rtol, atol, scale_fn, args.pi)
    print(f"PI control {args.pi}, rate atol {args.rate_atol}")
    print(f"{Path(args.scenario).name}, normal {sc.contact.normal}, {t_end:.3f} s, "
          f"replay wall {time.perf_counter() - w0:.1f} s")  # fmt: skip
    report(model, attempts, nfev, names)
    if args.jacobian:
        t_curve = (60.0 - model.start_distance) / model.speed
        probes = [0.2, 0.5 * t_curve, t_curve + 0.5, t_end - 0.1]
        stiffness(model, y0, attempts, names, probes, rkc=args.rkc)


if __name__ == "__main__":
    main()
