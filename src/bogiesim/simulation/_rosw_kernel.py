"""Compiled Rosenbrock-W integrator ``ROS34PW2`` of the vehicle's right-hand side: linearly
implicit (one LU of a dense matrix per attempted step, no Newton iteration), for steps that
an explicit method could only take at its stability boundary.

The method: J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
differential algebraic equations of index 1", BIT Numer. Math. 45 (2005) 761-787, method
ROS34PW2: 4 stages, order 3, embedded order 2, stiffly accurate, L-stable; a W-method, i.e.
of order 3 with *any* matrix J in place of the Jacobian (stability still needs J near it).
Per step, with W = I - h γ J (Hairer & Wanner, "Solving ODEs II", 2nd ed. 1996, IV.7,
(7.4) and (7.25)):

- (I/(h γ) - J) u_i = f(t + α_i h, y + Σ_j a_ij u_j) + Σ_j (c_ij / h) u_j, j < i, with
  u = Γ k, a = A Γ⁻¹, c = diag(1/γ) - Γ⁻¹ from the paper's α_ij (A), γ_ij (Γ, diagonal γ);
  y_new = y + Σ m_i u_i (m = bᵀ Γ⁻¹); the error estimate Σ (m_i - m̂_i) u_i (m̂ = b̂ᵀ Γ⁻¹).
  The time derivative ∂f/∂t is left out (``ctl[CTL_T_COLUMN]`` 0: ``ROS34PW2``): that is
  J of the system with t as a state, with a zero column for t, a valid W-method matrix.
  With ``ctl[CTL_T_COLUMN]`` 1 (``ROS34PW2T``) the t-column is the last step's
  f_t ≈ (f_{n} - f_{n-1} - J (y_{n} - y_{n-1})) / h_{n-1} (no call; any t-column keeps
  the order, and this one is the part of f's change over the step that J does not
  explain, i.e. ∂f/∂t plus J's error along the motion), entering every stage as
  + γ_i h f_t, γ_i = Σ_j γ_ij (Hairer & Wanner IV.7 (7.4a), (7.25));
- J by forward differences (one call per state; the steps ``jac_steps`` of
  :func:`bogiesim.analysis.stability.state_steps`), at the start, after every
  ``ctl[CTL_REFRESH]`` accepted steps and at a rejection when it is at least
  ``ctl[CTL_REJECT_AGE]`` accepted steps old; its calls are counted in ``st[ST_NFEV]``;
- W's LU with partial pivoting (:func:`lu_factor`) at every attempt (h changes);
- 4 right-hand-side calls per accepted step (3 stages; stage 1 is f(t, y), the last step's
  end value: FSAL) and 3 per rejected one;
- error norm, step control (scipy's ``standard`` or Gustafsson's ``pi``, exponent -1/3: the
  embedded order is 2) and limits as BS23's (:mod:`._dopri5_kernel`);
- dense output: the cubic Hermite interpolant on (y_n, f_n, y_{n+1}, f_{n+1}) as RKC's
  (:func:`bogiesim.simulation._rkc_kernel._hermite`), written as ``y_n + h Q p(x)`` for
  :func:`bogiesim.simulation._dopri5_kernel.dense_state`.

:func:`advance` runs one block like DOPRI5's (the samples, stops and block counters of
:mod:`bogiesim.simulation._dopri5_kernel`, whose ``ST_*`` indices it extends).
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim._numba import jit, jit_inline
from bogiesim.simulation._dopri5_kernel import (
    BLOCK,
    CNT_STEPS,
    GO_ON,
    MIN_FACTOR,
    NST,
    SAFETY,
    ST_H_ABS,
    ST_NFEV,
    ST_PHASE,
    ST_T,
    TOO_SMALL_STEP,
    _f,
    accept_step,
    accepted_factor,
    step_samples,
)
from bogiesim.simulation._rkc_kernel import accept_hermite

# ---- ROS34PW2 (Rang & Angermann 2005, its table of coefficients) ------------------------
#: γ, the diagonal of Γ
GAMMA = 4.3586652150845900e-01
#: α_ij: the stages' arguments y + Σ α_ij k_j
ALPHA = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [8.7173304301691801e-01, 0.0, 0.0, 0.0],
    [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
])  # fmt: skip
#: Γ: γ_ij below the diagonal, γ on it
COUPLING = np.array([
    [GAMMA, 0.0, 0.0, 0.0],
    [-8.7173304301691801e-01, GAMMA, 0.0, 0.0],
    [-9.0338057013044082e-01, 5.4180672388095326e-02, GAMMA, 0.0],
    [2.4212380706095346e-01, -1.2232505839045147e00, 5.4526025533510214e-01, GAMMA],
])  # fmt: skip
#: weights of the 3rd-order solution and of the embedded 2nd-order one
B = np.array([2.4212380706095346e-01, -1.2232505839045147e00, 1.5452602553351020e00, GAMMA])
B_HAT = np.array([3.7810903145819369e-01, -9.6042292212423178e-02, 0.5,
                  2.1793326075422950e-01])  # fmt: skip
#: the error estimator's order (the embedded method's)
ERROR_ORDER = 2


def transformed_tableau() -> tuple[np.ndarray, ...]:
    """(a, c, stage times α_i, m, m - m̂, γ_i) of the u-form (Hairer & Wanner IV.7 (7.25)):
    a = A Γ⁻¹, c = diag(1/γ) - Γ⁻¹ (strictly lower), α_i = Σ_j α_ij, m = bᵀ Γ⁻¹,
    γ_i = Σ_j γ_ij (the t-column's weights)."""
    inv = np.linalg.inv(COUPLING)
    a = ALPHA @ inv
    c = np.diag(1.0 / np.diag(COUPLING)) - inv
    return tuple(
        np.ascontiguousarray(x, dtype=np.float64)
        for x in (
            np.tril(a, -1),
            np.tril(c, -1),
            ALPHA.sum(axis=1),
            B @ inv,
            (B - B_HAT) @ inv,
            COUPLING.sum(axis=1),
        )
    )


# ---- the integrator's state vector ``st``: DOPRI5's ST_* and these ----------------------
ST_NEW_JAC = NST  # 1: a new Jacobian before the next attempt
ST_JAC_AGE = NST + 1  # accepted steps since the last Jacobian
ST_N_JAC = NST + 2  # Jacobians computed
ST_JAC_CALLS = NST + 3  # right-hand-side calls of the Jacobians (in ST_NFEV too)
ST_N_LU = NST + 4  # LU factorisations
ST_N_REJECTED = NST + 5  # rejected attempts
NST_ROSW = NST + 6

# ---- control ``ctl`` (float64) -----------------------------------------------------------
CTL_PI = 0  # 0: scipy's control; 1: PI (Gustafsson 1991)
CTL_REFRESH = 1  # accepted steps between two Jacobians
CTL_REJECT_AGE = 2  # a rejection refreshes a Jacobian at least this many steps old
CTL_T_COLUMN = 3  # 1: the W-matrix's t-column from the last step (ROS34PW2T); 0: none
NCTL_ROSW = 4


@jit
def lu_factor(a, piv):
    """LU factorisation with partial pivoting of the square ``a`` in place (L below the
    diagonal, unit diagonal implied; U on and above it), the row swaps into ``piv``
    (LAPACK's getrf convention). Returns 0, or k + 1 if the k-th pivot is zero."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return k + 1
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            lik = a[i, k] * inv
            a[i, k] = lik
            if lik != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]
    return 0


@jit
def lu_solve(a, piv, b):
    """Solve ``A x = b`` in place in ``b`` with the factors of :func:`lu_factor`."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= a[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * b[j]
        b[i] = acc / a[i, i]


@jit_inline
def _refresh_jacobian(st, t, y, f, jac, jac_steps, ytmp, ftmp, rec, args):
    """J = ∂f/∂y at (t, y) by forward differences (``f`` = f(t, y)) into ``jac``, its calls
    counted, age 0, no new one due."""
    n = y.shape[0]
    for i in range(n):
        ytmp[i] = y[i]
    for j in range(n):
        d = jac_steps[j]
        ytmp[j] = y[j] + d
        _f(t, ytmp, ftmp, rec, args)
        ytmp[j] = y[j]
        for i in range(n):
            jac[i, j] = (ftmp[i] - f[i]) / d
    st[ST_NFEV] += n
    st[ST_JAC_CALLS] += n
    st[ST_N_JAC] += 1.0
    st[ST_JAC_AGE] = 0.0
    st[ST_NEW_JAC] = 0.0


@jit_inline
def _rosw_step(t, y, f, ft, h, jac, lu, piv, tab, u, y_new, e, ytmp, rec, args):
    """One ROS34PW2 attempt from (t, y), f = f(t, y), ``ft`` the W-matrix's t-column (zeros:
    none): the 3rd-order solution into ``y_new``, the error estimate into ``e``, stages
    u (4, n). Returns False if W is singular."""
    tab_a, tab_c, tab_t, tab_m, tab_e, tab_g = tab
    n = y.shape[0]
    ns = tab_m.shape[0]
    diag = 1.0 / (h * GAMMA)
    for i in range(n):
        for j in range(n):
            lu[i, j] = -jac[i, j]
        lu[i, i] += diag
    if lu_factor(lu, piv) != 0:
        return False
    for s in range(ns):
        if s == 0:
            for i in range(n):
                u[0, i] = f[i]
        else:
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += tab_a[s, j] * u[j, i]
                ytmp[i] = y[i] + acc
            _f(t + tab_t[s] * h, ytmp, u[s], rec, args)
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += tab_c[s, j] * u[j, i]
                u[s, i] += acc / h
        for i in range(n):
            u[s, i] += tab_g[s] * h * ft[i]
        lu_solve(lu, piv, u[s])
    for i in range(n):
        acc = 0.0
        err = 0.0
        for s in range(ns):
            acc += tab_m[s] * u[s, i]
            err += tab_e[s] * u[s, i]
        y_new[i] = y[i] + acc
        e[i] = err
    return True


@jit
def _error_norm(e, y, y_new, rtol, atol):
    """RMS of e / (atol + max(|y|, |y_new|) rtol) (Hairer, Nørsett & Wanner I, II.4)."""
    n = y.shape[0]
    ssum = 0.0
    for i in range(n):
        r = e[i] / (atol + max(abs(y[i]), abs(y_new[i])) * rtol)
        ssum += r * r
    return math.sqrt(ssum / n)


@jit
def advance(
    st, y, f, y_old, q, jac, lu, piv, u, work, jac_steps, tab, ctl, t_bound, max_step,
    rtol, atol, sample_t, lift_limit, lateral_dofs, lateral_stop, max_steps,
    out_t, out_y, out_dydt, out_rec, step_t, step_y, step_nsamp, cnt, rec, args,
):  # fmt: skip
    """Integrate one block with ROS34PW2 (see the module docstring); returns a status code
    of :mod:`._dopri5_kernel`.

    As :func:`bogiesim.simulation._dopri5_kernel.advance`, with ``st`` of length
    :data:`NST_ROSW` (``st[ST_NEW_JAC]`` 1 at the start), ``q`` (n, 3) the Hermite
    coefficients, ``jac``/``lu`` (n, n) the Jacobian and W's factors, ``piv`` (n,) int64,
    ``u`` (4, n) the stages, ``work`` (6, n) scratch and in its last row the t-column (kept
    over blocks; zeros at the start), ``jac_steps`` (n,) the difference steps, ``tab``
    :func:`transformed_tableau` and ``ctl`` (``CTL_*``).
    """
    n = y.shape[0]
    pi = ctl[CTL_PI] != 0.0
    refresh, reject_age = ctl[CTL_REFRESH], ctl[CTL_REJECT_AGE]
    exponent = -1.0 / (ERROR_ORDER + 1)
    k_pi = ERROR_ORDER + 1.0
    y_new, f_new, e, ytmp, ftmp, ft = work[0], work[1], work[2], work[3], work[4], work[5]
    t_column = ctl[CTL_T_COLUMN] != 0.0
    cnt[0] = 0  # CNT_SAMPLES
    cnt[CNT_STEPS] = 0
    while True:
        if st[ST_PHASE] == 0.0:
            if cnt[CNT_STEPS] >= max_steps or cnt[CNT_STEPS] >= step_t.shape[0]:
                return BLOCK
            t = st[ST_T]
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if st[ST_NEW_JAC] != 0.0:
                _refresh_jacobian(st, t, y, f, jac, jac_steps, ytmp, ftmp, rec, args)
            h_abs = st[ST_H_ABS]
            if h_abs > max_step:
                h_abs = max_step
            elif h_abs < min_step:
                h_abs = min_step
            rejected = False
            while True:
                if h_abs < min_step:
                    return TOO_SMALL_STEP
                t_new = t + h_abs
                if t_new - t_bound > 0.0:
                    t_new = t_bound
                h = t_new - t
                h_abs = abs(h)
                regular = _rosw_step(t, y, f, ft, h, jac, lu, piv, tab, u, y_new, e, ytmp, rec,
                                     args)  # fmt: skip
                st[ST_N_LU] += 1.0
                if regular:  # the stages after the first were evaluated
                    st[ST_NFEV] += u.shape[0] - 1.0
                err = _error_norm(e, y, y_new, rtol, atol) if regular else math.inf
                if err < 1.0:
                    h_abs *= accepted_factor(err, st, pi, k_pi, exponent, rejected)
                    break
                h_abs *= max(MIN_FACTOR, SAFETY * err**exponent)
                rejected = True
                st[ST_N_REJECTED] += 1.0
                if st[ST_JAC_AGE] >= reject_age:
                    _refresh_jacobian(st, t, y, f, jac, jac_steps, ytmp, ftmp, rec, args)
            # accept: f at the new point (the next step's first stage; its records in rec)
            _f(t_new, y_new, f_new, rec, args)
            st[ST_NFEV] += 1.0
            if t_column:  # the next step's t-column: f's change that J does not explain
                for i in range(n):
                    acc = f_new[i] - f[i]
                    for j in range(n):
                        acc -= jac[i, j] * (y_new[j] - y[j])
                    ft[i] = acc / h
            accept_hermite(h, y, f, y_new, f_new, y_old, q)
            st[ST_H_ABS] = h_abs
            st[ST_JAC_AGE] += 1.0
            if st[ST_JAC_AGE] >= refresh:
                st[ST_NEW_JAC] = 1.0
            code = accept_step(st, t, t_new, y, lateral_dofs, lateral_stop)
            if code != GO_ON:
                return code
        code = step_samples(
            st, y, y_old, q, sample_t, lift_limit, out_t, out_y, out_dydt, out_rec,
            step_t, step_y, step_nsamp, cnt, t_bound, rec, args,
        )  # fmt: skip
        if code != GO_ON:
            return code
