"""The compiled Rosenbrock-W integrator (``run.solver.method: ROS34PW2``,
:mod:`bogiesim.simulation._rosw_kernel`) on linear test problems with exact solutions.

J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial differential
algebraic equations of index 1", BIT 45 (2005) 761-787 (ROS34PW2: order 3 with any matrix
in place of the Jacobian, embedded order 2, L-stable); Hairer & Wanner, "Solving ODEs II",
IV.7 (the stability function and the u-form). The kernel calls the vehicle's right-hand
side; here it runs as plain Python (``NUMBA_DISABLE_JIT=1``, in a subprocess) with that call
replaced by ``y' = A y``, so that the same code (stages, forward-difference Jacobian, LU,
error estimate, step control, Hermite dense output, block loop) is checked against
``expm(A t) y0``. Its compiled run on the vehicle is held to scipy's RK45 in
``tests/test_dopri5.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import expm

from bogiesim.scenario import PI_SOLVERS, ScenarioError, load_scenario
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation import _rosw_kernel as W
from bogiesim.simulation.simulate import PI_METHODS, step_control_of

RUN = r"""
import json, math, sys
import numpy as np
from bogiesim.simulation import _dopri5_kernel as D
from bogiesim.simulation import _rosw_kernel as W

def linear(t, y, dydt, rec, args):  # the right-hand side y' = A y (+ g(t), args[1])
    dydt[:] = args[0] @ y
    if len(args) > 1:
        dydt[:] += args[1](t)

W._f = D._f = linear  # plain Python: the kernels look their callees up at call time
data = json.loads(sys.stdin.read())
out = {}

def records():  # the vehicle's record tuple: only the wheels' lift (rows 1) is read
    return tuple(np.zeros((1, 2, 8)) if i == 1 else np.zeros(1) for i in range(5))

def step(a, jac, y, h, g=None, ft=None, t=0.0):
    n = y.size
    lu, piv, u = np.empty((n, n)), np.empty(n, np.int64), np.empty((4, n))
    y_new, e, ytmp = np.empty(n), np.empty(n), np.empty(n)
    args = (a,) if g is None else (a, g)
    f = a @ y + (0.0 if g is None else g(t))
    ok = W._rosw_step(t, y, f, np.zeros(n) if ft is None else ft, h, jac, lu, piv,
                      W.transformed_tableau(), u, y_new, e, ytmp, records(), args)
    assert ok
    return y_new, e

# fixed steps of y' = A y + g(t) with the t-column df/dt = g'(t), an arbitrary constant one
# and none
nt = data["non_autonomous"]
a_na = np.array(nt["A"])
g_na = lambda t: np.array([np.cos(3.0 * t), np.sin(t)])  # noqa: E731
columns = {"exact": lambda t: np.array([-3.0 * np.sin(3.0 * t), np.cos(t)]),
           "arbitrary": lambda t: np.array(nt["column"]), "none": lambda t: None}
out["non_autonomous"] = {}
for jac_key, jac in (("exact_J", a_na), ("wrong_J", np.array(nt["J_wrong"]))):
    for key, column in columns.items():
        res = []
        for n_steps in nt["n_steps"]:
            h, y = nt["T"] / n_steps, np.array(nt["y0"])
            for k in range(n_steps):
                y = step(a_na, jac, y, h, g_na, column(k * h), k * h)[0]
            res.append(y.tolist())
        out["non_autonomous"][f"{jac_key} {key}"] = res

# one step of y' = A y from each y0 (A 2x2, exact Jacobian): the stability function
out["one_step"] = []
for a, h in data["one_step"]:
    a = np.array(a)
    cols = [step(a, a, y0, h)[0].tolist() for y0 in np.eye(2)]
    out["one_step"].append(cols)  # columns of the step's matrix

# fixed steps with J = A and with a perturbed J: the global error at T
a = np.array(data["A"])
y0 = np.array(data["y0"])
for key, jac in (("fixed", a), ("perturbed", np.array(data["J_perturbed"]))):
    res = []
    for n_steps in data["n_steps"]:
        h = data["T"] / n_steps
        y = y0.copy()
        for k in range(n_steps):
            y = step(a, jac, y, h)[0]
        res.append(y.tolist())
    out[key] = res

# the forward-difference Jacobian of a linear right-hand side
n = y0.size
st, jac = np.zeros(W.NST_ROSW), np.empty((n, n))
W._refresh_jacobian(st, 0.0, y0, a @ y0, jac, np.full(n, 1e-6), np.empty(n), np.empty(n),
                    records(), (a,))
out["jacobian"] = jac.tolist()
out["jacobian_calls"] = st[W.ST_JAC_CALLS]

def run(a, y0, t_end, rtol, atol, sample_t, refresh, reject_age, g=None, t_column=0.0):
    n = y0.size
    st = np.zeros(W.NST_ROSW)
    st[D.ST_I_SAMPLE] = 1.0
    st[D.ST_ERR_OLD] = D.PI_ERR_MIN
    st[W.ST_NEW_JAC] = 1.0
    st[D.ST_H_ABS] = 1e-6
    ctl = np.array([1.0, refresh, reject_age, t_column])  # PI, the simulator's refresh rules
    args = (a,) if g is None else (a, g)
    y, f = y0.copy(), a @ y0 + (0.0 if g is None else g(0.0))
    y_old, q, work = np.empty(n), np.empty((n, 3)), np.zeros((6, n))
    jac, lu, piv, u = np.empty((n, n)), np.empty((n, n)), np.empty(n, np.int64), np.empty((4, n))
    steps_j = np.full(n, 1e-6)
    cap = 32
    out_t, out_y, out_dydt = np.empty(cap), np.empty((cap, n)), np.empty((cap, n))
    out_rec = tuple(np.zeros((cap, *r.shape)) for r in records())
    step_t, step_y = np.empty(128), np.empty((128, n))
    step_nsamp, cnt = np.zeros(128, np.int64), np.zeros(D.NCNT, np.int64)
    ts, ys, steps = [], [], []
    for _ in range(10000):
        code = W.advance(st, y, f, y_old, q, jac, lu, piv, u, work, steps_j,
                         W.transformed_tableau(), ctl, t_end, math.inf, rtol, atol, sample_t,
                         1.0, np.zeros(0, np.int64), 1.0, 128, out_t, out_y, out_dydt, out_rec,
                         step_t, step_y, step_nsamp, cnt, records(), args)
        ts += out_t[:cnt[0]].tolist()
        ys += out_y[:cnt[0]].tolist()
        steps += step_t[:cnt[1]].tolist()
        if code != D.BLOCK:
            break
    return {"code": code, "t": ts, "y": ys, "steps": steps, "nfev": st[D.ST_NFEV],
            "n_jac": st[W.ST_N_JAC], "n_lu": st[W.ST_N_LU], "rejected": st[W.ST_N_REJECTED],
            "t_column": work[5].tolist(), "jacobian": jac.tolist()}

c = data["controlled"]
out["controlled"] = run(np.array(c["A"]), np.array(c["y0"]), c["T"], c["rtol"], c["atol"],
                        np.array(c["samples"]), c["refresh"], c["reject_age"])

# Prothero-Robinson: y' = lam (y - phi(t)) + phi'(t), phi = sin(w t): y = phi, a stiff mode
# driven through t; ROS34PW2 (no t-column) and ROS34PW2T (the last step's)
pr = data["prothero_robinson"]
lam, w = pr["lambda"], pr["omega"]
g_pr = lambda t: np.array([-lam * np.sin(w * t) + w * np.cos(w * t)])  # noqa: E731
for key, col in (("pr_plain", 0.0), ("pr_t_column", 1.0)):
    out[key] = run(np.array([[lam]]), np.zeros(1), pr["T"], pr["rtol"], pr["atol"],
                   np.array(pr["samples"]), pr["refresh"], math.inf, g_pr, col)
print(json.dumps(out))
"""

#: a damped oscillator (eigenvalues -1 ± 2i) beside a stiff real mode (-1e4 1/s) and a
#: stiff lightly damped pair (-100 ± 5000i 1/s): the vehicle's picture (slow motion, the
#: overdamped contact bounce, the flange ring's spin mode, docs/dynamics.md)
LAMBDA_STIFF = -1.0e4
A_TEST = [
    [-1.0, 2.0, 0.0, 0.0, 0.0],
    [-2.0, -1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, LAMBDA_STIFF, 0.0, 0.0],
    [0.0, 0.0, 0.0, -100.0, 5000.0],
    [0.0, 0.0, 0.0, -5000.0, -100.0],
]
Y0_TEST = [1.0, 0.0, 1.0, 1.0, 0.0]
#: one step of y' = A y, A = [[x, w], [-w, x]] (eigenvalues x ± i w), hλ up to -1e6
ONE_STEP = [([[x, w], [-w, x]], h) for x, w, h in (
    (-1.0, 0.0, 0.5), (-1.0e4, 0.0, 1e-3), (-1.0e4, 0.0, 100.0), (-100.0, 5000.0, 1e-3),
    (-100.0, 5000.0, 0.1), (-1.0, 3.0, 0.7), (0.0, 1.0e4, 1e-2),
)]  # fmt: skip
#: the convergence test: T = 1 s, h from 1/20 to 1/320 s (|h λ| up to 500 on the stiff mode)
FIXED = {"A": A_TEST, "y0": Y0_TEST, "T": 1.0, "n_steps": [20, 40, 80, 160, 320]}
#: J off by 30 % on every entry (a stale Jacobian) and coupling the stiff components into the
#: slow rows, which A does not: a W-method keeps order 3
J_PERTURBED = (1.3 * np.array(A_TEST) + 0.5 * np.tril(np.ones((5, 5)), -1)).tolist()
CONTROLLED = {"A": A_TEST, "y0": Y0_TEST, "T": 2.0, "rtol": 1e-6, "atol": 1e-9,
              "samples": np.linspace(0.0, 2.0, 41).tolist(), "refresh": 50,
              "reject_age": 20}  # fmt: skip
#: y' = A y + (cos 3t, sin t), A a damped oscillator (eigenvalues -1 ± 2i), over 1 s
NON_AUTONOMOUS = {"A": [[-1.0, 2.0], [-2.0, -1.0]], "y0": [1.0, 0.0], "T": 1.0,
                  "column": [5.0, -7.0], "n_steps": [10, 20, 40, 80, 160],
                  "J_wrong": [[-1.3, 2.6], [-2.1, -1.3]]}  # fmt: skip
#: Prothero & Robinson (1974; Hairer & Wanner II, IV.15): y' = λ (y - sin ωt) + ω cos ωt,
#: y(0) = 0, so y = sin ωt; λ = -1e4 1/s (the contact bounce) driven at ω = 20 1/s (the track
#: under the wheels)
PROTHERO_ROBINSON = {"lambda": -1.0e4, "omega": 20.0, "T": 1.0, "rtol": 1e-6, "atol": 1e-9,
                     "samples": np.linspace(0.0, 1.0, 21).tolist(), "refresh": 50}  # fmt: skip


@pytest.fixture(scope="module")
def plain_run():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    data = {"one_step": ONE_STEP, **FIXED, "J_perturbed": J_PERTURBED, "controlled": CONTROLLED,
            "non_autonomous": NON_AUTONOMOUS, "prothero_robinson": PROTHERO_ROBINSON}  # fmt: skip
    proc = subprocess.run(
        [sys.executable, "-c", RUN], input=json.dumps(data), capture_output=True, text=True,
        env=env, timeout=600, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


def stability_function(z: complex) -> complex:
    """R(z) = 1 + z bᵀ (I - z (A + Γ))⁻¹ 1 of a Rosenbrock method with the exact Jacobian
    (Hairer & Wanner II, IV.7 (7.14)), from the paper's α_ij, γ_ij and b (not the kernel's
    transformed tableau)."""
    beta = W.ALPHA + W.COUPLING
    ones = np.ones(W.B.size)
    return 1.0 + z * W.B @ np.linalg.solve(np.eye(W.B.size) - z * beta, ones)


def test_one_step_is_the_stability_function(plain_run):
    # the oracle: R(h λ) of the paper's coefficients; on the 2x2 block [[x, w], [-w, x]] one
    # step multiplies by [[Re R, Im R], [-Im R, Re R]] (λ = x + i w)
    for (a, h), cols in zip(ONE_STEP, plain_run["one_step"], strict=True):
        z = h * complex(a[0][0], a[0][1])
        r = stability_function(z)
        want = np.array([[r.real, r.imag], [-r.imag, r.real]])
        got = np.array(cols).T
        # round-off of the LU solves on W = I/(h γ) - A (|h λ| up to 1e6): 1e-12 absolute
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_l_stable_on_the_stiff_modes():
    # Rang & Angermann 2005: ROS34PW2 is L-stable: |R(z)| <= 1 on the left half-plane and
    # R(z) -> 0 as z -> -inf (stiffly accurate). The oracle: R on rays of the left half-plane
    # out to |z| = 1e6, far beyond any explicit method's boundary (DOPRI5 3.3 on the real axis)
    for angle in np.linspace(np.pi / 2, np.pi, 13):
        for radius in np.geomspace(1e-3, 1e6, 91):
            z = radius * np.exp(1j * angle)
            assert abs(stability_function(z)) <= 1.0 + 1e-12, z  # round-off only
    assert abs(stability_function(-1e6)) < 1e-5  # R(-inf) = 0: R(z) ~ 1/z there


def test_third_order_on_a_stiff_linear_problem(plain_run):
    # the oracle: expm(A T) y0; h halved: the global error falls 8 times (order 3, Rang &
    # Angermann 2005; measured 2.83-2.99 with J = A)
    exact = expm(np.array(FIXED["A"]) * FIXED["T"]) @ np.array(FIXED["y0"])
    errors = [np.max(np.abs(np.array(y) - exact)) for y in plain_run["fixed"]]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # 2.8-3.2: the asymptotic order up to the next term's share at the coarsest steps
    assert np.all((orders > 2.8) & (orders < 3.2)), orders


def test_w_method_keeps_its_order_with_a_wrong_jacobian(plain_run):
    # the W-property (Rang & Angermann 2005, the W-order conditions): any J, here 30 % off
    # and with couplings A does not have, still gives order 3; what an approximate J costs
    # is the error constant, not the order. The oracle: expm(A T) y0. (Measured, not
    # asserted: a wrong coupling of the *slow* components into the stiff rows, J[2, 3:] =
    # 0.5 where A has 0, drops the observed order to 1.0 at these steps, h |λ| = 30-500,
    # and it recovers only as h |λ| shrinks: 1.4, 1.9 at 1/640, 1/1280 s. The W-property is
    # an h -> 0 statement; on stiff rows the Jacobian's slow columns must stay fresh.)
    exact = expm(np.array(FIXED["A"]) * FIXED["T"]) @ np.array(FIXED["y0"])
    errors = [np.max(np.abs(np.array(y) - exact)) for y in plain_run["perturbed"]]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # measured 3.00-3.01; 2.8-3.2 as for the exact J
    assert np.all((orders > 2.8) & (orders < 3.2)), orders


def test_forward_difference_jacobian_of_a_linear_rhs_is_a(plain_run):
    # the oracle: A itself; forward differences of a linear function are exact up to the
    # round-off of (f(y + d) - f(y)) / d: |A| y0 eps / d ~ 1e4 * 1e-16 / 1e-6 = 1e-6
    np.testing.assert_allclose(np.array(plain_run["jacobian"]), A_TEST, rtol=0, atol=1e-5)
    assert plain_run["jacobian_calls"] == len(Y0_TEST)  # one call per column


def test_controlled_run_is_accurate_at_steps_far_beyond_explicit_ones(plain_run):
    # y' = A y with a real mode at -1e4 1/s and a pair at -100 ± 5000i 1/s: an explicit RK
    # (DOPRI5) is stable up to h = 3.3e-4 s on the first and ~6e-4 s on the second. The
    # oracle: expm(A t) y0 at every sample
    run = plain_run["controlled"]
    assert run["code"] == D.FINISHED
    t = np.array(run["t"])
    np.testing.assert_array_equal(t, np.array(CONTROLLED["samples"][1:]))
    a, y0 = np.array(CONTROLLED["A"]), np.array(CONTROLLED["y0"])
    exact = np.array([expm(a * ti) @ y0 for ti in t])
    # the error per step is held to atol + rtol |y| <= 1e-6; on this dissipative problem the
    # global error is at most their sum (measured 3.4e-7 over ~23 000 steps, most of them
    # resolving the stiff pair's oscillation while it lasts)
    h = np.diff(np.r_[0.0, run["steps"]])
    error = np.max(np.abs(np.array(run["y"]) - exact))
    assert error <= h.size * (CONTROLLED["atol"] + CONTROLLED["rtol"]), (error, h.size)
    explicit_limit = 3.31 / abs(LAMBDA_STIFF)  # DOPRI5's real-axis boundary
    # while the stiff pair's oscillation exceeds atol (e^-100t > 1e-9: t < 0.2 s) accuracy
    # asks for steps that resolve it; once it has died (past 0.5 s, e^-50) the slow
    # oscillator's accuracy sets the step, far beyond the explicit limit: measured 5.4-11 ms,
    # 16-34 times DOPRI5's limit; asserted 10 times, and 20 times in the median
    settled = h[np.array(run["steps"]) > 0.5][:-1]  # the last step: cut to the end time
    assert np.min(settled) > 10 * explicit_limit, np.min(settled)
    assert np.median(settled) > 20 * explicit_limit, np.median(settled)
    # no growth: the stiff components decay (below atol after the transients: e^-100t from
    # t = 0.25 s on)
    assert np.all(np.abs(np.array(run["y"])[t > 0.25, 2:]) < 1e-9)
    # one LU per attempt; Jacobians at the start, every 50 steps and at rejections of an
    # old one: at most that many
    attempts = h.size + run["rejected"]
    assert run["n_lu"] == attempts
    assert run["n_jac"] <= 1 + h.size // CONTROLLED["refresh"] + run["rejected"]


def _non_autonomous_reference() -> np.ndarray:
    """y(T) of NON_AUTONOMOUS by scipy's DOP853 at rtol 1e-13 (the oracle: 1e-12 and below
    against the ROS errors of 1e-7 and above asserted on)."""
    from scipy.integrate import solve_ivp

    a = np.array(NON_AUTONOMOUS["A"])
    sol = solve_ivp(lambda t, y: a @ y + np.array([np.cos(3.0 * t), np.sin(t)]),
                    (0.0, NON_AUTONOMOUS["T"]), NON_AUTONOMOUS["y0"], method="DOP853",
                    rtol=1e-13, atol=1e-15)  # fmt: skip
    return sol.y[:, -1]


def test_t_column_changes_nothing_with_the_exact_jacobian(plain_run):
    # ROS34PW2T's t-column v enters stage i as γ_i h v, γ_i = Σ_j γ_ij (Hairer & Wanner IV.7
    # (7.4a)); on y' = A y + g(t) with J = A its effect on y_new is h² bᵀ(I - hA ⊗ B)⁻¹γ v,
    # B = (α_ij + γ_ij), and the paper's coefficients give bᵀ Bⁿ γ = 0 for every n (the
    # oracle, computed here from α, γ, b): with the exact J the column changes nothing, so
    # ROS34PW2T's gain on the vehicle (docs/dynamics.md) is J's error along the motion that
    # the column carries, not ∂f/∂t itself
    beta = W.ALPHA + W.COUPLING
    gam = W.COUPLING.sum(axis=1)
    for n in range(6):
        assert abs(W.B @ np.linalg.matrix_power(beta, n) @ gam) < 1e-14  # round-off
    runs = plain_run["non_autonomous"]
    exact, arbitrary, none = (np.array(runs[f"exact_J {k}"]) for k in ("exact", "arbitrary",
                                                                        "none"))  # fmt: skip
    # the kernel's steps with the exact df/dt, an arbitrary column and none: the same to the
    # round-off of 10-160 steps (measured 1e-16)
    np.testing.assert_allclose(arbitrary, exact, rtol=0, atol=1e-13)
    np.testing.assert_allclose(none, exact, rtol=0, atol=1e-13)
    errors = np.max(np.abs(exact - _non_autonomous_reference()), axis=1)
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 2.8) & (orders < 3.2)), orders  # measured 2.96-3.00


def test_w_property_covers_the_t_column(plain_run):
    # with J ≠ A (30 % off, a coupling A does not have) the column does enter the result,
    # and any column keeps order 3: the t-column is the W-matrix's column of t taken as a
    # state (Rang & Angermann 2005's W-order conditions). The oracle: DOP853 at rtol 1e-13.
    # A γ_i placed wrongly leaves an h² term: γ on every stage gives order 1.00 here
    # (measured on the numpy replay's k-form with this J and column)
    ref = _non_autonomous_reference()
    runs = {k: np.array(plain_run["non_autonomous"][f"wrong_J {k}"])
            for k in ("exact", "arbitrary", "none")}  # fmt: skip
    # the column matters here: measured differences 2.2e-4 at 10 steps
    assert np.max(np.abs(runs["arbitrary"] - runs["none"])[0]) > 1e-5
    for key, ys in runs.items():
        errors = np.max(np.abs(ys - ref), axis=1)
        orders = np.log2(errors[:-1] / errors[1:])
        assert np.all((orders > 2.8) & (orders < 3.2)), (key, orders)  # measured 2.93-2.99


def test_t_column_run_follows_prothero_robinson(plain_run):
    # Prothero & Robinson (1974): y' = λ (y - sin ωt) + ω cos ωt, y = sin ωt, λ = -1e4 1/s:
    # a stiff mode driven through t, the contact under the moving track in miniature. The
    # kernel's controlled run with the last step's t-column (ROS34PW2T) and without
    # (ROS34PW2) both follow the exact solution; the error per step is held to
    # atol + rtol |y| ~ 1e-6, and the stiff mode damps what accumulates (measured 1.5e-6
    # for both, 374 and 373 steps: the exact J, so the column changes little, above)
    for key in ("pr_plain", "pr_t_column"):
        run = plain_run[key]
        assert run["code"] == D.FINISHED
        t, y = np.array(run["t"]), np.array(run["y"])[:, 0]
        omega = PROTHERO_ROBINSON["omega"]
        assert np.max(np.abs(y - np.sin(omega * t))) < 1e-5, key


def test_t_column_is_the_change_of_f_that_j_does_not_explain(plain_run):
    # the column ROS34PW2T carries into the next step is (f_n - f_(n-1) - J (y_n - y_(n-1)))/h
    # (docs/dynamics.md). On Prothero-Robinson y' = λ y + g(t) (f linear in y, J its forward
    # difference: λ to ~1e-6) that is the forward difference of g over the last step, to
    # (λ - J) Δy/h ~ 1e-5 against |g'| ~ λω = 2e5; a flipped sign of J Δy, a missing 1/h or a
    # column never computed are off by orders of magnitude. ROS34PW2 keeps a zero column.
    lam, omega = PROTHERO_ROBINSON["lambda"], PROTHERO_ROBINSON["omega"]

    def g(t):
        return -lam * np.sin(omega * t) + omega * np.cos(omega * t)

    run = plain_run["pr_t_column"]
    t0, t1 = run["steps"][-2], run["steps"][-1]
    assert t1 == pytest.approx(PROTHERO_ROBINSON["T"], abs=1e-12) and t1 > t0
    assert run["jacobian"][0][0] == pytest.approx(lam, rel=1e-9)
    expected = (g(t1) - g(t0)) / (t1 - t0)
    assert abs(expected) > 1e3  # a column that matters
    assert run["t_column"][0] == pytest.approx(expected, rel=1e-8, abs=1e-3)
    assert plain_run["pr_plain"]["t_column"] == [0.0]


def test_lu_is_numpys_solve():
    # the oracle: numpy.linalg.solve (LAPACK gesv) on random matrices, one with a zero
    # leading entry (pivoting needed), and the singular case reported
    rng = np.random.default_rng(12)
    for n in (2, 5, 40):
        a = rng.standard_normal((n, n))
        a[0, 0] = 0.0
        b = rng.standard_normal(n)
        lu, piv = a.copy(), np.empty(n, np.int64)
        assert W.lu_factor(lu, piv) == 0
        x = b.copy()
        W.lu_solve(lu, piv, x)
        # round-off scaled by the condition number (random matrices: < 1e4 here)
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-9, atol=1e-12)
    singular = np.ones((3, 3))
    assert W.lu_factor(singular, np.empty(3, np.int64)) == 2  # the second pivot is zero


def test_scenario_selects_it_with_either_step_control(tmp_path):
    # the name is validated by the scenario; PI is its default, like BS23's
    assert step_control_of("ROS34PW2", None) == "pi"
    assert step_control_of("ROS34PW2", "standard") == "standard"
    assert step_control_of("ROS34PW2T", None) == "pi"
    path = tmp_path / "s.yaml"
    path.write_text("run:\n  solver: {method: ROS34PW2, step_control: pi}\n", encoding="utf-8")
    assert load_scenario(path).run.solver.method == "ROS34PW2"
    path.write_text("run:\n  solver: {method: ROS3PW}\n", encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == "run.solver.method" and "ROS34PW2" in str(info.value)


def test_the_scenario_and_the_simulation_name_the_same_pi_methods():
    """scenario.PI_SOLVERS (validation, without importing the simulation) and
    simulate.PI_METHODS (what takes the PI control) are one list written twice."""
    assert tuple(PI_METHODS) == PI_SOLVERS


# the stops of tests/test_simulate.py (derailment located on the dense output, blow-up,
# Ctrl-C with a valid file), which every compiled method runs through its own block loop
@pytest.mark.parametrize(
    "check",
    ["test_status_derailed_on_wheel_lift", "test_derailment_stop_located_at_the_limit",
     "test_status_failed_on_blow_up", "test_status_interrupted_keeps_valid_file"],
)  # fmt: skip
@pytest.mark.parametrize("method", ["ROS34PW2", "ROS34PW2T"])
def test_stops_as_the_other_methods(check, method, tmp_path):
    import inspect

    import test_simulate

    fn = getattr(test_simulate, check)
    kwargs = {"tmp_path": tmp_path} if "tmp_path" in inspect.signature(fn).parameters else {}
    fn(method=method, **kwargs)
