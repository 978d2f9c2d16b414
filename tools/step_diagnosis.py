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

Usage: PYTHONPATH=src python tools/step_diagnosis.py [--scenario PATH]
[--normal hertz|kik_piotrowski] [--until S] [--jacobian] [--rkc] [--pi] [--rate-atol A]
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
from bogiesim.simulation._rhs_kernel import C_N as FN
from bogiesim.simulation._rkc_kernel import DAMPING, STAGE_RULE
from bogiesim.simulation.model import build_model, initial_state
from bogiesim.simulation.simulate import end_time, initial_step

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
