"""The compiled Runge-Kutta-Chebyshev integrator (``run.solver.method: RKC``,
:mod:`bogiesim.simulation._rkc_kernel`) on linear test problems with exact solutions.

Sommeijer, Shampine & Verwer, "RKC: an explicit solver for parabolic PDEs", J. Comput. Appl.
Math. 88 (1997) 315-326; Verwer, Hundsdorfer & Sommeijer, Numer. Math. 57 (1990) 157-178.
The kernel calls the vehicle's right-hand side; here it runs as plain Python
(``NUMBA_DISABLE_JIT=1``, in a subprocess) with that call replaced by ``y' = A y``, so that
the same code (recursion, power iteration, error estimate, step control, Hermite dense
output, block loop) is checked against ``expm(A t) y0``. Its compiled run on the vehicle is
held to scipy's RK45 in ``tests/test_dopri5.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C
from scipy.linalg import expm

from bogiesim.scenario import ScenarioError, load_scenario
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation import _rkc_kernel as R
from bogiesim.simulation.simulate import step_control_of

RUN = r"""
import json, math, sys
import numpy as np
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation import _rkc_kernel as R
from bogiesim.simulation.simulate import rkc_control

def linear(t, y, dydt, rec, args):  # the right-hand side y' = A y
    dydt[:] = args[0] @ y

R._f = D._f = linear  # plain Python: the kernels look their callees up at call time
data = json.loads(sys.stdin.read())
out = {}

def records():  # the vehicle's record tuple: only the wheels' lift (rows 1) is read
    return tuple(np.zeros((1, 2, 8)) if i == 1 else np.zeros(1) for i in range(5))

# one step of each stage count s on y' = lam y, y0 = 1: the stability polynomial's value
steps = []
for s, z in data["one_step"]:
    y, f = np.ones(1), np.array([z])
    work = np.empty((4, 1))
    R._rkc_step(0.0, y, f, 1.0, s, work[0], work[1], work[2], work[3], records(),
                (np.array([[z]]),))
    steps.append(float(work[0][0]))
out["one_step"] = steps

# fixed steps, fixed s: the global error at T
a = np.array(data["A"])
y0 = np.array(data["y0"])
fixed = []
for n_steps in data["n_steps"]:
    h = data["T"] / n_steps
    y = y0.copy()
    work = np.empty((4, y.size))
    for k in range(n_steps):
        f = a @ y
        R._rkc_step(k * h, y, f, h, data["s"], work[0], work[1], work[2], work[3],
                    records(), (a,))
        y = work[0].copy()
    fixed.append(y.tolist())
out["fixed"] = fixed

def run(a, y0, t_end, rtol, atol, sample_t, n_blocks_max=10000):
    n = y0.size
    st = np.zeros(R.NST_RKC)
    st[D.ST_I_SAMPLE] = 1.0
    st[R.ST_NEW_RHO] = 1.0
    y, f = y0.copy(), a @ y0
    y_old, q, work = np.empty(n), np.empty((n, 3)), np.empty((6, n))
    work[4] = f
    ctl = rkc_control()  # the simulator's
    cap = 32
    out_t, out_y, out_dydt = np.empty(cap), np.empty((cap, n)), np.empty((cap, n))
    out_rec = tuple(np.zeros((cap, *r.shape)) for r in records())
    step_t, step_y = np.empty(128), np.empty((128, n))
    step_nsamp, cnt = np.zeros(128, np.int64), np.zeros(D.NCNT, np.int64)
    ts, ys, steps = [], [], []
    for _ in range(n_blocks_max):
        code = R.advance(st, y, f, y_old, q, work, ctl, t_end, math.inf, rtol, atol,
                         sample_t, 1.0, np.zeros(0, np.int64), 1.0, 128, out_t, out_y,
                         out_dydt, out_rec, step_t, step_y, step_nsamp, cnt, records(), (a,))
        ts += out_t[:cnt[0]].tolist()
        ys += out_y[:cnt[0]].tolist()
        steps += step_t[:cnt[1]].tolist()
        if code != D.BLOCK:
            break
    return {"code": code, "t": ts, "y": ys, "steps": steps, "nfev": st[D.ST_NFEV],
            "rho": st[R.ST_RHO], "stages_max": st[R.ST_STAGES_MAX],
            "rho_calls": st[R.ST_RHO_CALLS], "rho_estimates": st[R.ST_N_RHO],
            "rho_unconverged": st[R.ST_RHO_UNCONVERGED]}

for key in ("controlled", "rotating"):
    c = data[key]
    out[key] = run(np.array(c["A"]), np.array(c["y0"]), c["T"], c["rtol"], c["atol"],
                   np.array(c["samples"]))

# the power iteration alone from y (its first direction F(y), as at a run's start)
p = data["power"]
a, y = np.array(p["A"]), np.array(p["y"])
f = a @ y
v, fv = f.copy(), np.empty_like(y)
rho, calls, converged = R._spectral_radius(0.0, y, f, v, fv, records(), (a,))
out["power"] = {"rho": rho, "calls": calls, "converged": bool(converged)}
print(json.dumps(out))
"""

#: a damped oscillator (eigenvalues -1 ± 2i) beside a stiff real mode (-1e4 1/s): the
#: vehicle's picture (slow oscillation, a fast overdamped contact mode)
LAMBDA_STIFF = -1.0e4
A_TEST = [[-1.0, 2.0, 0.0], [-2.0, -1.0, 0.0], [0.0, 0.0, LAMBDA_STIFF]]
Y0_TEST = [1.0, 0.0, 1.0]
#: one RKC step of y' = lam y: (stages, h lam); up to beyond -β(s) ≈ -0.65 s² of each s
ONE_STEP = [(2, -0.5), (2, -1.9), (5, -3.0), (5, -15.0), (20, -100.0), (20, -259.0),
            (50, -1.0), (50, -1500.0)]  # fmt: skip
#: the convergence test: fixed s = 8 (β ≈ 41 > 1e4 h up to h = 4 ms), T = 0.2 s
FIXED = {"A": [[-1.0, 2.0, 0.0], [-2.0, -1.0, 0.0], [0.0, 0.0, -1.0e3]], "y0": Y0_TEST,
         "T": 0.2, "s": 8, "n_steps": [50, 100, 200, 400]}  # fmt: skip
CONTROLLED = {"A": A_TEST, "y0": Y0_TEST, "T": 2.0, "rtol": 1e-6, "atol": 1e-9,
              "samples": np.linspace(0.0, 2.0, 41).tolist()}  # fmt: skip
#: a rotation-dominated, non-normal Jacobian: eigenvalues ±10i (equal modulus), but
#: ‖A v‖/‖v‖ is 100 along y and 1 along x; from y = (1, 0) the power iteration's direction
#: alternates between the axes and its estimates between 100 and 1: it cannot converge
A_ROTATION = [[0.0, -100.0], [1.0, 0.0]]
POWER = {"A": A_ROTATION, "y": [1.0, 0.0]}
#: the same with damping (eigenvalues -1 ± 10i) in a controlled run: every estimate fails
ROTATING = {"A": [[-1.0, -100.0], [1.0, -1.0]], "y0": [1.0, 0.0], "T": 0.5, "rtol": 1e-5,
            "atol": 1e-8, "samples": np.linspace(0.0, 0.5, 11).tolist()}  # fmt: skip


@pytest.fixture(scope="module")
def plain_run():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    data = {"one_step": ONE_STEP, **FIXED, "controlled": CONTROLLED, "rotating": ROTATING,
            "power": POWER}  # fmt: skip
    proc = subprocess.run(
        [sys.executable, "-c", RUN], input=json.dumps(data), capture_output=True, text=True,
        env=env, timeout=600, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


def stability_polynomial(s: int, z: float) -> float:
    """R_s(z) = a_s + b_s T_s(w0 + w1 z) of the damped shifted Chebyshev method
    (Sommeijer et al. 1997, Eq. 2.4-2.6: w0 = 1 + ε/s², w1 = T_s'(w0)/T_s''(w0),
    b_s = T_s''(w0)/T_s'(w0)², a_s = 1 - b_s T_s(w0), ε = 2/13), from numpy's Chebyshev
    series (independent of the kernel's three-term recursion)."""
    w0 = 1.0 + R.DAMPING / s**2
    ts = np.zeros(s + 1)
    ts[s] = 1.0
    t0, t1, t2 = (C.chebval(w0, C.chebder(ts, m)) for m in (0, 1, 2))
    w1, b = t1 / t2, t2 / t1**2
    return 1.0 - b * t0 + b * C.chebval(w0 + w1 * z, ts)


def test_one_step_is_the_stability_polynomial(plain_run):
    # the oracle: the paper's stability polynomial, evaluated with numpy's Chebyshev series
    for (s, z), got in zip(ONE_STEP, plain_run["one_step"], strict=True):
        # the recursion and the series differ in round-off only; 1e-11 absolute: |R| <= ~1
        # and T_50 grows to ~1e3 near w0 (cancellation in a_s + b_s T_s)
        assert abs(got - stability_polynomial(s, z)) <= 1e-11, (s, z)


def test_damped_on_the_real_axis_to_beta():
    # Sommeijer et al. 1997: with ε = 2/13 the real stability interval of the second-order
    # method is [-β(s), 0], β(s) ≈ (2/3)(s² - 1)(1 - 2ε/15) ≈ 0.653 s²; the stage rule
    # s = 1 + ⌊√(1 + 1.54 hρ)⌋ keeps hρ ≤ (s² - 1)/1.54 inside it. The oracle: |R_s| on a
    # fine grid of that interval for every s the kernel may use
    for s in range(2, 51):
        z = -np.linspace(0.0, (s * s - 1.0) / R.STAGE_RULE, 2001)
        worst = max(abs(stability_polynomial(s, x)) for x in z)
        assert worst <= 1.0 + 1e-12, s  # round-off of the series only
        assert R.stages_for((s * s - 1.0) / R.STAGE_RULE * 0.999, 1.0) == s


def test_second_order_on_a_stiff_linear_problem(plain_run):
    # the oracle: expm(A T) y0; fixed s and h halved: the global error falls 4 times
    # (second order, Verwer, Hundsdorfer & Sommeijer 1990; measured 2.002, 2.001, 2.001)
    exact = expm(np.array(FIXED["A"]) * FIXED["T"]) @ np.array(FIXED["y0"])
    errors = [np.max(np.abs(np.array(y) - exact)) for y in plain_run["fixed"]]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # 1.9-2.1: the asymptotic order 2 up to the next term's share at the coarsest h
    assert np.all((orders > 1.9) & (orders < 2.1)), orders


def test_controlled_run_is_stable_far_beyond_explicit_steps(plain_run):
    # y' = A y with a mode at -1e4 1/s: an explicit RK (DOPRI5) is stable up to h = 3.3e-4 s
    # (BS23 2.5e-4); RKC grows its stages instead. The oracle: expm(A t) y0 at every sample
    run = plain_run["controlled"]
    assert run["code"] == D.FINISHED
    t = np.array(run["t"])
    np.testing.assert_array_equal(t, np.array(CONTROLLED["samples"][1:]))
    a, y0 = np.array(CONTROLLED["A"]), np.array(CONTROLLED["y0"])
    exact = np.array([expm(a * ti) @ y0 for ti in t])
    # RKC controls the error per step (rkc.f): each step's local error is held to
    # atol + rtol |y| <= 1e-6 here, and on this dissipative problem the global error is at
    # most their sum, n_steps times that (measured 1.6e-5 over ~890 steps: a second-order
    # method's error per step accumulates; scipy's RK23 at the same tolerances: 2.7e-9 with
    # 24 599 calls, RKC ~4 600)
    h = np.diff(np.r_[0.0, run["steps"]])
    error = np.max(np.abs(np.array(run["y"]) - exact))
    assert error <= h.size * (CONTROLLED["atol"] + CONTROLLED["rtol"]), (error, h.size)
    explicit_limit = 3.31 / abs(LAMBDA_STIFF)  # DOPRI5's real-axis boundary
    # after the stiff mode's transient (accuracy asks for small steps while exp(-1e4 t)
    # matters; past 0.05 s it is e^-500) every step is far beyond the explicit limit, where
    # the oscillator's accuracy sets it: measured 2.1-8.7 ms, 6.3-26 times DOPRI5's limit;
    # asserted 5 times (the smallest right after the transient) and 20 times in the median
    settled = h[np.array(run["steps"]) > 0.05][:-1]  # the last step: cut to the end time
    assert np.min(settled) > 5 * explicit_limit
    assert np.median(settled) > 20 * explicit_limit
    # no growth: the stiff component decays (|y3| below atol after the transient)
    assert np.all(np.abs(np.array(run["y"])[:, 2]) < 1e-9)
    # the power iteration's estimate: 1.2 |lambda|max (rkc.f's safety), to its 1 % test
    assert abs(run["rho"] / (1.2 * abs(LAMBDA_STIFF)) - 1.0) < 0.02
    assert run["rho_unconverged"] == 0  # a dominant real mode: every estimate converges


def test_a_power_iteration_that_cannot_converge_bounds_the_radius(plain_run):
    # A_ROTATION: the oracle is the spectral radius |λ| = 10 from numpy's eigenvalues, and
    # ‖A v‖/‖v‖ on the two axes (1 and 100) that the iterates alternate between. rkc.f stops
    # here (idid = 6); its last estimate (the 50th: 1 on the x axis) would be 10 times
    # below |λ|. The kernel takes the largest, an upper bound (the geometric mean of the
    # estimates tends to |λ|), times the safety 1.2, and says that it did not converge
    power = plain_run["power"]
    radius = max(abs(np.linalg.eigvals(np.array(A_ROTATION))))
    assert not power["converged"]
    assert power["calls"] == R.RHO_ITERATIONS
    assert power["rho"] >= R.RHO_SAFETY * radius
    # the finite-difference products of a linear F are exact to round-off: 1e-9 relative
    assert abs(power["rho"] / (R.RHO_SAFETY * 100.0) - 1.0) < 1e-9


def test_a_run_counts_the_estimates_that_did_not_converge(plain_run):
    # y' = A y with eigenvalues -1 ± 10i (equal modulus, non-normal): the power iterations
    # fail (measured 10 of 11: one started from a direction whose two estimates happened to
    # agree to 1 %), they are counted, and the run goes on to the exact solution (expm)
    # within its tolerances, as the controlled run above
    run = plain_run["rotating"]
    assert run["code"] == D.FINISHED
    assert run["rho_estimates"] >= 2  # the first and the periodic/after-rejection ones
    assert run["rho_estimates"] / 2 <= run["rho_unconverged"] <= run["rho_estimates"]
    a, y0 = np.array(ROTATING["A"]), np.array(ROTATING["y0"])
    exact = np.array([expm(a * ti) @ y0 for ti in run["t"]])
    n_steps = len(run["steps"])
    # the global error at most the sum of the local tolerances (as above): |y| <= 1
    tolerance = n_steps * (ROTATING["atol"] + ROTATING["rtol"])
    assert np.max(np.abs(np.array(run["y"]) - exact)) <= tolerance, n_steps


def test_the_run_warns_of_power_iterations_that_did_not_converge():
    # the count reaches the run's statistics and its message (a warning, not a failure)
    from bogiesim.simulation.simulate import _RKCLoop, rkc_warning

    loop = _RKCLoop.__new__(_RKCLoop)  # _finish reads only the integrator state
    st = np.zeros(R.NST_RKC)
    st[R.ST_N_ACCEPTED], st[R.ST_N_RHO], st[R.ST_RHO_UNCONVERGED] = 100.0, 40.0, 3.0
    loop._finish(st)
    assert loop.extra_stats["rkc_radius_unconverged"] == 3
    text = rkc_warning(loop.extra_stats)
    assert text.startswith("warning: RKC's spectral-radius estimate did not converge in 3 of 40")
    st[R.ST_RHO_UNCONVERGED] = 0.0
    loop._finish(st)
    assert rkc_warning(loop.extra_stats) is None


def test_rkc_takes_no_pi_control(tmp_path):
    # RKC has its own step control (rkc.f's, bounded): 'pi' is refused with a clear message,
    # by simulate and by the scenario's validation (key and line)
    assert step_control_of("RKC", None) == "standard"
    with pytest.raises(ValueError, match="RKC, with its own control"):
        step_control_of("RKC", "pi")
    path = tmp_path / "s.yaml"
    path.write_text("run:\n  solver: {method: RKC}\n", encoding="utf-8")
    assert load_scenario(path).run.solver.method == "RKC"
    path.write_text("run:\n  solver: {method: RKC, step_control: pi}\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == "run.solver.step_control" and info.value.line == 2
    assert "RKC, with its own control" in str(info.value)


def test_the_scenario_and_the_simulation_name_the_same_pi_methods():
    """scenario.COMPILED_SOLVERS (validation, without importing the simulation) and
    simulate.COMPILED_METHODS (what takes the PI control) are one list written twice."""
    from bogiesim.scenario import COMPILED_SOLVERS
    from bogiesim.simulation.simulate import COMPILED_METHODS

    assert tuple(COMPILED_METHODS) == COMPILED_SOLVERS


def test_a_runs_message_ends_with_the_warning(monkeypatch):
    # the compiled run on the vehicle, from its nominal state (not the settled start of a
    # scenario: its first estimate did not converge, measured), and with the count set where
    # the loop reads it: the message and the statistics carry it
    from bogiesim.resources import find_data_file
    from bogiesim.simulation import simulate as S
    from bogiesim.simulation.model import build_model

    model = build_model(load_scenario(find_data_file("straight_disturbance.yaml", "scenarios")))
    run = S.simulate(model, model.nominal_state(), 2e-3, method="RKC")
    assert run.stats["rkc_radius_unconverged"] >= 1
    assert run.message == f"reached t = 0.002 s; {S.rkc_warning(run.stats)}"
    original = S._RKCLoop._finish

    def unconverged(self, st):
        st[R.ST_RHO_UNCONVERGED] = 2.0
        original(self, st)

    monkeypatch.setattr(S._RKCLoop, "_finish", unconverged)
    result = S.simulate(model, model.nominal_state(), 2e-3, method="RKC")
    assert result.status == "completed"
    assert result.message == f"reached t = 0.002 s; {S.rkc_warning(result.stats)}"
    assert result.stats["rkc_radius_unconverged"] == 2
