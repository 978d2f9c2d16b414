"""Compiled embedded Runge-Kutta integrators of the vehicle's right-hand side: ``DOPRI5``
(scipy RK45's method) and ``BS23`` (scipy RK23's), with scipy's or a PI step control.

The methods, step control and dense output of scipy's ``RK45`` and ``RK23``
(scipy.integrate._ivp.rk), in compiled code that calls
:func:`bogiesim.simulation._rhs_kernel.rhs_kernel` directly:

- tableaux: J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae",
  J. Comput. Appl. Math. 6 (1980) 19-26 (5(4), 6 evaluations per step); P. Bogacki,
  L. F. Shampine, "A 3(2) pair of Runge-Kutta formulas", Appl. Math. Lett. 2 (1989) 321-325
  (3(2), 3 evaluations per step); the arrays ``A, B, C, E, P`` of scipy's classes are passed
  in, so the coefficients are scipy's to the bit; FSAL; the error exponent
  ``-1 / (q + 1)`` (q the error estimator's order: 4, 2) is passed with them;
- error norm: RMS of ``h K^T E / (atol + max(|y|, |y_new|) rtol)`` (E. Hairer, S. P. Nørsett,
  G. Wanner, "Solving Ordinary Differential Equations I", 2nd ed., Springer 1993, II.4);
  accepted when < 1;
- step control ``standard`` (scipy's): the next step times ``min(10, 0.9 err^(-1/(q+1)))``
  (not above 1 after a rejection), a rejected one times ``max(0.2, 0.9 err^(-1/(q+1)))``;
- step control ``pi`` (K. Gustafsson, "Control theoretic techniques for stepsize selection
  in explicit Runge-Kutta methods", ACM TOMS 17 (1991) 533-554; Hairer, Nørsett, Wanner
  II.4 and Hairer & Wanner, "Solving ODEs II", IV.2, "stabilized step size control"): after
  an accepted step the factor ``0.9 err^(-0.7/k) err_old^(0.4/k)`` (k = q + 1, err_old the
  last accepted step's error, at least 1e-4), limited to 0.2-10 (not above 1 after a
  rejection); a rejected step as ``standard``. Where the step is limited by stability (an
  eigenvalue of the Jacobian times h at the method's stability boundary) the standard
  control oscillates about the boundary and rejects one step in four to eight; the PI
  control holds the step just inside it (docs/dynamics.md: the vehicle's steps);
- a step below ten spacings of floating-point numbers at t fails;
- dense output: scipy's continuous extension ``y_old + h Q p(x)``, Q = K^T P (4th order
  for RK45, 3rd for RK23).

:func:`advance` runs one *block*: at most ``max_steps`` steps, filling preallocated output
arrays with the samples (state, derivative and the kernel's records re-evaluated at each
output time: what is recorded is what was integrated) and the accepted steps (t, y), and
returns to Python after the block, at the end time, or at a stop (wheel lift beyond its
limit at a sample or a step end, lateral blow-up, non-finite state, step too small). Python
therefore runs once per block, not per step; Ctrl-C is seen between blocks.
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim._numba import jit, jit_inline
from bogiesim.simulation._rhs_kernel import W_LIFT, rhs_kernel

#: step control of scipy's RK45 and RK23 (Hairer, Nørsett, Wanner II.4)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: PI control (Gustafsson 1991): exponents -0.7/k of this step's error and 0.4/k of the
#: last accepted one's, k = error estimator order + 1; the last error at least this
PI_ALPHA = 0.7
PI_BETA = 0.4
PI_ERR_MIN = 1e-4

# ---- status codes returned by advance() -------------------------------------------------
#: the block ended (step or sample buffer full): call again
BLOCK = 0
#: the end time was reached
FINISHED = 1
#: a wheel lifted beyond the limit: at a sample (``ST_T_OVER``) or at the step end
LIFTED = 2
#: the step size fell below ten floating-point spacings at t
TOO_SMALL_STEP = 3
#: the state became non-finite
NON_FINITE = 4
#: a wheelset's lateral displacement passed the blow-up guard
LATERAL = 5
#: (internal) the step's samples are written: take the next step
GO_ON = -1

# ---- the integrator's state vector ``st`` (float64) -------------------------------------
ST_T = 0  # time reached [s]
ST_H_ABS = 1  # next step size [s]
ST_T_OLD = 2  # start of the last step [s]
ST_PHASE = 3  # 0: take a new step; 1: the last step's samples are not all written
ST_I_SAMPLE = 4  # index of the next output time
ST_T_OK = 5  # last time in the last step known below the lift limit [s]
ST_T_OVER = 6  # first time found above it [s]
ST_NFEV = 7  # right-hand-side evaluations so far
ST_LATERAL = 8  # the largest |lateral displacement| at a LATERAL stop [m]
ST_ERR_OLD = 9  # error norm of the last accepted step (PI control), PI_ERR_MIN at the start
NST = 10

# ---- step control ``ctl`` (float64): the error exponent and the PI flag -----------------
CTL_EXPONENT = 0  # -1 / (error estimator order + 1)
CTL_PI = 1  # 0: scipy's control; 1: PI
NCTL = 2

# ---- block counters ``cnt`` (int64) ------------------------------------------------------
CNT_SAMPLES = 0  # samples written in this block
CNT_STEPS = 1  # steps recorded in this block
NCNT = 2


# _f and _rk_step are inlined into advance (numba IR): every jitted caller links its callees'
# code into its own and optimises and compiles it again, so each layer between advance and
# the right-hand side re-compiled the whole kernel on a cold cache (~3-6 s each, measured)


@jit_inline
def _f(t, y, dydt, rec, args):
    """The right-hand side into ``dydt``, records into the tuple ``rec``."""
    rhs_kernel(t, y, dydt, rec[0], rec[1], rec[2], rec[3], rec[4], *args)


@jit
def dense_state(t, t_old, h, y_old, q, out):
    """The dense output at t into ``out``: ``y_old + h Q p(x)``, p = (x, x^2, x^3, x^4)."""
    x = (t - t_old) / h
    n = y_old.shape[0]
    for i in range(n):
        acc = 0.0
        p = 1.0
        for j in range(q.shape[1]):
            p *= x
            acc += q[i, j] * p
        out[i] = h * acc + y_old[i]


@jit
def _max_lift(rec_w):
    m = 0.0
    for iw in range(rec_w.shape[0]):
        for js in range(2):
            if rec_w[iw, js, W_LIFT] > m:
                m = rec_w[iw, js, W_LIFT]
    return m


@jit_inline
def accept_step(st, t, t_new, y, lateral_dofs, lateral_stop):
    """Book the accepted step [t, t_new] (``y`` its end state) and check the state:
    ``NON_FINITE`` for a non-finite state, ``LATERAL`` (the largest displacement into
    ``st[ST_LATERAL]``) past the blow-up guard, else GO_ON with the step's samples due
    (phase 1) and t known below the lift limit. Shared by every compiled method."""
    st[ST_T_OLD] = t
    st[ST_T] = t_new
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return NON_FINITE
    worst = 0.0
    for j in range(lateral_dofs.shape[0]):
        worst = max(worst, abs(y[lateral_dofs[j]]))
    if worst > lateral_stop:
        st[ST_LATERAL] = worst
        return LATERAL
    st[ST_PHASE] = 1.0
    st[ST_T_OK] = t
    return GO_ON


@jit_inline
def accepted_factor(err, st, pi, k_pi, exponent, rejected):
    """The factor on the step after an accepted one of error norm ``err`` < 1 (the module
    docstring's ``standard`` or ``pi`` control, not above 1 right after a rejection), and
    the PI control's memory ``st[ST_ERR_OLD]`` updated: shared by every embedded pair of the
    block loops (BS23, DOPRI5, ROS34PW2)."""
    if err == 0.0:
        factor = MAX_FACTOR
    elif pi:
        factor = SAFETY * err ** (-PI_ALPHA / k_pi)
        factor *= st[ST_ERR_OLD] ** (PI_BETA / k_pi)
        factor = min(MAX_FACTOR, max(MIN_FACTOR, factor))
    else:
        factor = min(MAX_FACTOR, SAFETY * err**exponent)
    if rejected:
        factor = min(1.0, factor)
    st[ST_ERR_OLD] = max(err, PI_ERR_MIN)
    return factor


@jit_inline
def step_samples(
    st, y, y_old, q, sample_t, lift_limit, out_t, out_y, out_dydt, out_rec, step_t, step_y,
    step_nsamp, cnt, t_bound, rec, args,
):  # fmt: skip
    """The output samples of the accepted step [``st[ST_T_OLD]``, ``st[ST_T]``] on its dense
    output ``y_old + h Q p(x)`` (:func:`dense_state`), then its end, against the lift limit;
    the step recorded. Returns :data:`GO_ON`, or the block's status (``BLOCK``: the sample
    buffer is full, the phase stays 1; ``LIFTED``; ``FINISHED``). The right-hand side's last
    call, at (t_new, y), must have left its records in ``rec``. Shared by every compiled
    method (:func:`advance`, :mod:`._rkc_kernel`)."""
    n = y.shape[0]
    cap = out_t.shape[0]
    t_old, t_new = st[ST_T_OLD], st[ST_T]
    h = t_new - t_old
    i_s = int(st[ST_I_SAMPLE])
    while i_s < sample_t.shape[0] and sample_t[i_s] <= t_new:
        j = cnt[CNT_SAMPLES]
        if j >= cap:
            return BLOCK  # phase stays 1: the next block goes on with this step
        ts = sample_t[i_s]
        ys = out_y[j]
        dense_state(ts, t_old, h, y_old, q, ys)
        rs = (out_rec[0][j], out_rec[1][j], out_rec[2][j], out_rec[3][j], out_rec[4][j])
        _f(ts, ys, out_dydt[j], rs, args)  # the recorder's (not counted in nfev)
        out_t[j] = ts
        if _max_lift(rs[1]) > lift_limit:
            st[ST_T_OVER] = ts
            return LIFTED
        st[ST_T_OK] = ts
        cnt[CNT_SAMPLES] = j + 1
        i_s += 1
        st[ST_I_SAMPLE] = i_s
    # the last evaluation at (t_new, y) left its records in rec
    if _max_lift(rec[1]) > lift_limit:
        st[ST_T_OVER] = t_new
        return LIFTED
    m = cnt[CNT_STEPS]
    step_t[m] = t_new
    for i in range(n):
        step_y[m, i] = y[i]
    step_nsamp[m] = cnt[CNT_SAMPLES]
    cnt[CNT_STEPS] = m + 1
    st[ST_PHASE] = 0.0
    if t_new - t_bound >= 0.0:
        return FINISHED
    return GO_ON


@jit_inline
def _rk_step(t, y, f, h, tab_a, tab_b, tab_c, k, y_new, f_new, ytmp, rec, args):
    """One step of the embedded pair (t, y) with FSAL derivative f: stages into ``k``
    (rows 0..ns), the higher-order solution into ``y_new``, its derivative into ``f_new``."""
    n = y.shape[0]
    ns = tab_b.shape[0]  # stages before the FSAL one: 6 (DOPRI5), 3 (BS23)
    for i in range(n):
        k[0, i] = f[i]
    for s in range(1, ns):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += k[j, i] * tab_a[s, j]
            ytmp[i] = y[i] + acc * h
        _f(t + tab_c[s] * h, ytmp, k[s], rec, args)
    for i in range(n):
        acc = 0.0
        for j in range(ns):
            acc += k[j, i] * tab_b[j]
        y_new[i] = y[i] + h * acc
    _f(t + h, y_new, f_new, rec, args)
    for i in range(n):
        k[ns, i] = f_new[i]


@jit
def _error_norm(k, tab_e, h, y, y_new, rtol, atol):
    n = y.shape[0]
    ssum = 0.0
    for i in range(n):
        acc = 0.0
        for j in range(k.shape[0]):
            acc += k[j, i] * tab_e[j]
        scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        e = acc * h / scale
        ssum += e * e
    return math.sqrt(ssum / n)


@jit
def advance(
    st, y, f, y_old, k, q, work, tab, ctl, t_bound, max_step, rtol, atol,
    sample_t, lift_limit, lateral_dofs, lateral_stop, max_steps,
    out_t, out_y, out_dydt, out_rec, step_t, step_y, step_nsamp, cnt, rec, args,
):  # fmt: skip
    """Integrate one block (see the module docstring); returns a status code.

    ``st`` is the integrator state (``ST_*``), ``y``/``f`` the state and its derivative at
    ``st[ST_T]`` (updated), ``y_old``/``q`` the last step's start and dense coefficients,
    ``k`` (stages + 1, n) the stages, ``work`` (3, n) scratch; ``tab = (A, B, C, E, P)``
    scipy's tableau (RK45 or RK23), ``ctl`` the step control (``CTL_*``). ``sample_t`` are
    all output times; samples go to ``out_t, out_y, out_dydt`` and the record tuple
    ``out_rec`` (first axis: sample), accepted steps to ``step_t, step_y`` with
    ``step_nsamp`` the block's samples written up to each; ``cnt`` the block counters
    (``CNT_*``). ``rec``/``args`` are the kernel's scratch records and arguments
    after them (:meth:`bogiesim.simulation.model.Model.kernel_args`).
    """
    tab_a, tab_b, tab_c, tab_e, tab_p = tab
    n = y.shape[0]
    n_eval = float(tab_b.shape[0])  # right-hand-side calls per attempted step (FSAL)
    exponent = ctl[CTL_EXPONENT]
    pi = ctl[CTL_PI] != 0.0
    k_pi = -1.0 / exponent  # error estimator order + 1
    y_new, f_new, ytmp = work[0], work[1], work[2]
    cnt[CNT_SAMPLES] = 0
    cnt[CNT_STEPS] = 0
    while True:
        if st[ST_PHASE] == 0.0:
            if cnt[CNT_STEPS] >= max_steps or cnt[CNT_STEPS] >= step_t.shape[0]:
                return BLOCK
            t = st[ST_T]
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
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
                _rk_step(t, y, f, h, tab_a, tab_b, tab_c, k, y_new, f_new, ytmp, rec, args)
                st[ST_NFEV] += n_eval
                err = _error_norm(k, tab_e, h, y, y_new, rtol, atol)
                if err < 1.0:
                    h_abs *= accepted_factor(err, st, pi, k_pi, exponent, rejected)
                    break
                h_abs *= max(MIN_FACTOR, SAFETY * err**exponent)
                rejected = True
            # accept: dense coefficients Q = K^T P of this step
            for i in range(n):
                y_old[i] = y[i]
                y[i] = y_new[i]
                f[i] = f_new[i]
                for c in range(tab_p.shape[1]):
                    acc = 0.0
                    for j in range(k.shape[0]):
                        acc += k[j, i] * tab_p[j, c]
                    q[i, c] = acc
            st[ST_H_ABS] = h_abs
            code = accept_step(st, t, t_new, y, lateral_dofs, lateral_stop)
            if code != GO_ON:
                return code
        code = step_samples(
            st, y, y_old, q, sample_t, lift_limit, out_t, out_y, out_dydt, out_rec,
            step_t, step_y, step_nsamp, cnt, t_bound, rec, args,
        )  # fmt: skip
        if code != GO_ON:
            return code
