"""Compiled second-order Runge-Kutta-Chebyshev integrator ``RKC`` of the vehicle's
right-hand side: an explicit method whose real stability interval grows with the square of
its stage count, for steps limited by stiff real (overdamped) modes.

The method, error estimate, step control and spectral-radius estimate of the RKC code:

- B. P. Sommeijer, L. F. Shampine, J. G. Verwer, "RKC: an explicit solver for parabolic
  PDEs", J. Comput. Appl. Math. 88 (1997) 315-326 (and its Fortran ``rkc.f``);
  J. G. Verwer, W. H. Hundsdorfer, B. P. Sommeijer, "Convergence properties of the
  Runge-Kutta-Chebyshev method", Numer. Math. 57 (1990) 157-178;
- s stages, shifted Chebyshev polynomials T_j with damping ε = 2/13: w0 = 1 + ε/s²,
  w1 = T_s'(w0)/T_s''(w0), b_j = T_j''(w0)/T_j'(w0)² (b_0 = b_1 = b_2), a_j = 1 - b_j T_j(w0);
  Y_0 = y_n, Y_1 = y_n + μ̃_1 h F_0 (μ̃_1 = b_1 w1), for j = 2..s
  Y_j = (1 - μ_j - ν_j) y_n + μ_j Y_{j-1} + ν_j Y_{j-2} + μ̃_j h F(Y_{j-1}) + γ̃_j h F_0 with
  μ_j = 2 b_j w0/b_{j-1}, ν_j = -b_j/b_{j-2}, μ̃_j = 2 b_j w1/b_{j-1}, γ̃_j = -a_{j-1} μ̃_j;
  y_{n+1} = Y_s. Second order; the stability polynomial a_s + b_s T_s(w0 + w1 z) stays in
  the unit disc on the negative real axis down to -β(s), β ≈ 0.65 s² (a thin strip: modes
  far from the real axis are not damped, docs/dynamics.md);
- stages s = 1 + ⌊√(1 + 1.54 h ρ)⌋ (the paper's rule, rkc.f's), at most ``ctl[CTL_MAX_STAGES]``
  (the step shortened to (s² - 1)/(1.54 ρ) if more would be needed);
- ρ, the spectral radius of the Jacobian, by a nonlinear power iteration on the right-hand
  side (rkc.f's ``rkcrho``: perturbations of size √u ‖y‖ along the last eigen-direction,
  until two estimates agree to 1 %, at most :data:`RHO_ITERATIONS`), times 1.2; estimated
  at the first step, every :data:`RHO_EVERY` accepted steps and after a rejection (unless
  just estimated); its calls are counted in ``st[ST_NFEV]``. Where the iteration does not
  converge (rkc.f stops with ``idid = 6``) the largest of its estimates is taken, times
  1.2, and ``st[ST_RHO_UNCONVERGED]`` counts it: with dominant eigenvalues of equal
  modulus (a complex pair) the direction turns from iteration to iteration and the
  estimates σ_k = ‖J v_k‖/‖v_k‖ oscillate, but their product is ‖J^k v_0‖/‖v_0‖ ~ |λ|^k,
  so their geometric mean tends to |λ| and the largest is at least that mean: in practice
  an overestimate, so more stages than needed, not fewer (with a non-normal Jacobian up to
  ~10 times: tests/test_rkc.py); the last one, rkc.f's, may lie far below |λ|;
- error estimate (1/15)[12(y_n - y_{n+1}) + 6h(F_n + F_{n+1})] in Hairer's RMS norm with
  ``atol + max(|y_n|, |y_{n+1}|) rtol`` (as DOPRI5 and BS23); accepted when ≤ 1;
- step control (rkc.f): after an accepted step h times
  ``max(0.1, min(10, 0.8 (h/h_old) err_old^(1/3) / err^(2/3)))`` (the first: 0.8 err^(-1/3)),
  a rejected one times ``0.8 err^(-1/3)``; the first step rkc.f's (from h = 1/ρ and the
  change of F over it); FSAL: F_{n+1} is the next step's F_n. Bounds beyond rkc.f's from
  ``ctl`` (:data:`bogiesim.simulation.simulate.RKC_CONTROL`): the largest growth (rkc.f 10),
  the smallest factor after a rejection (rkc.f none) and no growth right after one;
- dense output: the cubic Hermite interpolant on (y_n, F_n, y_{n+1}, F_{n+1}) (third order,
  C¹ across steps), written as ``y_n + h Q p(x)`` for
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
    NST,
    ST_ERR_OLD,
    ST_H_ABS,
    ST_NFEV,
    ST_PHASE,
    ST_T,
    TOO_SMALL_STEP,
    _f,
    accept_step,
    step_samples,
)

#: damping of the shifted Chebyshev polynomials (Sommeijer et al. 1997: ε = 2/13)
DAMPING = 2.0 / 13.0
#: the stage rule s = 1 + ⌊√(1 + STAGE_RULE h ρ)⌋ (Sommeijer et al. 1997; rkc.f)
STAGE_RULE = 1.54
#: safety factor on the power iteration's estimate (rkc.f)
RHO_SAFETY = 1.2
#: accepted steps between two estimates of ρ (rkc.f)
RHO_EVERY = 25
#: power iterations at most; converged when two estimates agree to RHO_AGREE (rkc.f: 50, 1 %)
RHO_ITERATIONS = 50
RHO_AGREE = 0.01
#: unit round-off of float64
UROUND = 2.220446049250313e-16
#: step control of rkc.f: safety 0.8, factors 0.1-10
SAFETY = 0.8
MIN_FACTOR = 0.1
MAX_FACTOR = 10.0

# ---- the integrator's state vector ``st``: DOPRI5's ST_* and these ----------------------
ST_RHO = NST  # spectral radius estimate [1/s] (with RHO_SAFETY)
ST_RHO_AGE = NST + 1  # accepted steps since the last estimate
ST_NEW_RHO = NST + 2  # 1: estimate ρ before the next attempt
ST_RHO_FRESH = NST + 3  # 1: ρ was estimated for the step being attempted
ST_H_OLD = NST + 4  # last accepted step [s]
ST_N_ACCEPTED = NST + 5  # accepted steps so far
ST_STAGES_MAX = NST + 6  # the most stages a step took
ST_RHO_CALLS = NST + 7  # right-hand-side calls of the power iterations (in ST_NFEV too)
ST_N_RHO = NST + 8  # estimates of ρ
ST_STAGES_SUM = NST + 9  # stages of the accepted steps, summed
ST_RHO_UNCONVERGED = NST + 10  # estimates of ρ whose power iteration did not converge
NST_RKC = NST + 11

# ---- control ``ctl`` (float64) -----------------------------------------------------------
CTL_MAX_STAGES = 0
CTL_MAX_FACTOR = 1  # the largest step factor after an accepted step (rkc.f: 10)
CTL_REJECT_MIN = 2  # the smallest factor after a rejection (rkc.f: none, 0)
CTL_HOLD_AFTER_REJECT = 3  # 1: no growth on the step after a rejection (rkc.f: 0)
NCTL_RKC = 4


@jit_inline
def _norm2(x):
    acc = 0.0
    for i in range(x.shape[0]):
        acc += x[i] * x[i]
    return math.sqrt(acc)


@jit_inline
def _spectral_radius(t, y, f, v, fv, rec, args):
    """ρ of the Jacobian at (t, y) by a nonlinear power iteration (rkc.f's ``rkcrho``):
    returns (1.2 σ, calls, converged), σ the last estimate, or the largest one if the
    iteration did not converge in :data:`RHO_ITERATIONS` (the module docstring); ``v`` holds
    the last eigen-direction on entry (``f`` at the start) and the new one on exit; ``fv``
    scratch."""
    n = y.shape[0]
    sqrtu = math.sqrt(UROUND)
    ynrm, vnrm = _norm2(y), _norm2(v)
    if ynrm != 0.0 and vnrm != 0.0:
        dynrm = ynrm * sqrtu
        for i in range(n):
            v[i] = y[i] + v[i] * (dynrm / vnrm)
    elif ynrm != 0.0:
        dynrm = ynrm * sqrtu
        for i in range(n):
            v[i] = y[i] + y[i] * sqrtu
    elif vnrm != 0.0:
        dynrm = UROUND
        for i in range(n):
            v[i] = v[i] * (dynrm / vnrm)
    else:
        dynrm = UROUND
        for i in range(n):
            v[i] = dynrm
    sigma = 0.0
    sigma_max = 0.0
    calls = 0
    converged = False
    for it in range(RHO_ITERATIONS):
        _f(t, v, fv, rec, args)
        calls += 1
        acc = 0.0
        for i in range(n):
            d = fv[i] - f[i]
            acc += d * d
        dfnrm = math.sqrt(acc)
        sigma_last = sigma
        sigma = dfnrm / dynrm
        sigma_max = max(sigma_max, sigma)
        if it >= 1 and abs(sigma - sigma_last) <= max(sigma, 1e-300) * RHO_AGREE:
            converged = True
            break
        if dfnrm != 0.0:
            for i in range(n):
                v[i] = y[i] + (fv[i] - f[i]) * (dynrm / dfnrm)
        else:  # no change of F along v: perturb one component the other way (rkc.f)
            j = it % n
            v[j] = y[j] - (v[j] - y[j])
    for i in range(n):
        v[i] -= y[i]
    return RHO_SAFETY * (sigma if converged else sigma_max), calls, converged


@jit_inline
def _refresh_rho(st, t, y, f, v, fv, rec, args):
    """A new spectral-radius estimate at (t, y) (:func:`_spectral_radius`) into ``st``:
    the radius, its calls counted (and a non-converged iteration), fresh (age 0), no new one
    due."""
    rho, calls, converged = _spectral_radius(t, y, f, v, fv, rec, args)
    if not converged:
        st[ST_RHO_UNCONVERGED] += 1.0
    st[ST_RHO] = rho
    st[ST_NFEV] += calls
    st[ST_RHO_CALLS] += calls
    st[ST_N_RHO] += 1.0
    st[ST_NEW_RHO] = 0.0
    st[ST_RHO_FRESH] = 1.0
    st[ST_RHO_AGE] = 0.0


@jit_inline
def _rkc_step(t, y, f, h, s, y_new, f_new, yjm1, yjm2, rec, args):
    """One s-stage RKC step from (t, y) with F_0 = ``f``: y_{n+1} into ``y_new``, its
    derivative into ``f_new`` (the recursion of Sommeijer et al. 1997, rkc.f's ``step``)."""
    n = y.shape[0]
    w0 = 1.0 + DAMPING / (s * s)
    temp1 = w0 * w0 - 1.0
    temp2 = math.sqrt(temp1)
    arg = s * math.log(w0 + temp2)
    w1 = math.sinh(arg) * temp1 / (math.cosh(arg) * s * temp2 - w0 * math.sinh(arg))
    bjm1 = 1.0 / (2.0 * w0) ** 2
    bjm2 = bjm1
    mus = w1 * bjm1
    for i in range(n):
        yjm2[i] = y[i]
        yjm1[i] = y[i] + h * mus * f[i]
    thjm2, thjm1 = 0.0, mus  # the stages' times, in units of h
    zjm1, zjm2 = w0, 1.0  # T_j(w0)
    dzjm1, dzjm2 = 1.0, 0.0  # T_j'(w0)
    d2zjm1, d2zjm2 = 0.0, 0.0  # T_j''(w0)
    for j in range(2, s + 1):
        zj = 2.0 * w0 * zjm1 - zjm2
        dzj = 2.0 * w0 * dzjm1 - dzjm2 + 2.0 * zjm1
        d2zj = 2.0 * w0 * d2zjm1 - d2zjm2 + 4.0 * dzjm1
        bj = d2zj / (dzj * dzj)
        ajm1 = 1.0 - zjm1 * bjm1
        mu = 2.0 * w0 * bj / bjm1
        nu = -bj / bjm2
        mus = mu * w1 / w0
        _f(t + h * thjm1, yjm1, f_new, rec, args)  # f_new: this stage's scratch
        for i in range(n):
            y_new[i] = (mu * yjm1[i] + nu * yjm2[i] + (1.0 - mu - nu) * y[i]
                        + h * mus * (f_new[i] - ajm1 * f[i]))  # fmt: skip
        thj = mu * thjm1 + nu * thjm2 + mus * (1.0 - ajm1)
        if j < s:
            for i in range(n):
                yjm2[i] = yjm1[i]
                yjm1[i] = y_new[i]
            thjm2, thjm1 = thjm1, thj
            bjm2, bjm1 = bjm1, bj
            zjm2, zjm1 = zjm1, zj
            dzjm2, dzjm1 = dzjm1, dzj
            d2zjm2, d2zjm1 = d2zjm1, d2zj
    _f(t + h, y_new, f_new, rec, args)


@jit
def stages_for(h, rho):
    """Stages s = 1 + ⌊√(1 + 1.54 h ρ)⌋ (at least 2) for step h [s] and spectral radius ρ
    [1/s] (Sommeijer et al. 1997)."""
    return 1 + int(math.sqrt(1.0 + STAGE_RULE * h * rho))


@jit
def _error_norm(y, y_new, f, f_new, h, rtol, atol):
    """The RMS over the components of (1/15)[12(y_n - y_{n+1}) + 6h(F_n + F_{n+1})] over
    atol + max(|y_n|, |y_{n+1}|) rtol (Sommeijer et al. 1997)."""
    n = y.shape[0]
    ssum = 0.0
    for i in range(n):
        e = 0.8 * (y[i] - y_new[i]) + 0.4 * h * (f[i] + f_new[i])
        e /= atol + max(abs(y[i]), abs(y_new[i])) * rtol
        ssum += e * e
    return math.sqrt(ssum / n)


@jit_inline
def _initial_step(t, y, f, rho, h_max, min_step, ytmp, ftmp, rtol, atol, rec, args):
    """rkc.f's first step [s]: h = min(h_max, 1/ρ), the change of F over it, 0.1 h / √est."""
    n = y.shape[0]
    h = h_max
    if rho * h > 1.0:
        h = 1.0 / rho
    h = max(h, min_step)
    for i in range(n):
        ytmp[i] = y[i] + h * f[i]
    _f(t + h, ytmp, ftmp, rec, args)
    acc = 0.0
    for i in range(n):
        e = (ftmp[i] - f[i]) / (atol + abs(y[i]) * rtol)
        acc += e * e
    est = h * math.sqrt(acc / n)
    if 0.1 * h < h_max * math.sqrt(est):
        return max(0.1 * h / math.sqrt(est), min_step)
    return h_max


@jit_inline
def _hermite(h, y_old, f_old, y, f, q):
    """Q of the cubic Hermite interpolant y_old + h (Q[0] x + Q[1] x² + Q[2] x³)."""
    for i in range(y.shape[0]):
        slope = (y[i] - y_old[i]) / h
        q[i, 0] = f_old[i]
        q[i, 1] = 3.0 * slope - 2.0 * f_old[i] - f[i]
        q[i, 2] = f_old[i] + f[i] - 2.0 * slope


@jit_inline
def accept_hermite(h, y, f, y_new, f_new, y_old, q):
    """Move to an accepted step's end for a method whose dense output is the cubic Hermite
    interpolant (RKC, ROS34PW2): ``y_old`` the step's start, ``q`` its Hermite coefficients
    (:func:`_hermite`), ``y``, ``f`` its end value and derivative."""
    for i in range(y.shape[0]):
        y_old[i] = y[i]
    _hermite(h, y_old, f, y_new, f_new, q)
    for i in range(y.shape[0]):
        y[i] = y_new[i]
        f[i] = f_new[i]


@jit
def advance(
    st, y, f, y_old, q, work, ctl, t_bound, max_step, rtol, atol,
    sample_t, lift_limit, lateral_dofs, lateral_stop, max_steps,
    out_t, out_y, out_dydt, out_rec, step_t, step_y, step_nsamp, cnt, rec, args,
):  # fmt: skip
    """Integrate one block with RKC (see the module docstring); returns a status code of
    :mod:`._dopri5_kernel`.

    As :func:`bogiesim.simulation._dopri5_kernel.advance`, with ``st`` of length
    :data:`NST_RKC` (``st[ST_H_ABS]`` 0: rkc.f's first step; ``st[ST_NEW_RHO]`` 1 at the
    start), ``q`` (n, 3) the Hermite coefficients, ``work`` (6, n) scratch (row 4: the last
    eigen-direction of the power iteration, F at the start) and ``ctl`` (``CTL_*``).
    """
    max_stages = int(ctl[CTL_MAX_STAGES])
    max_factor, reject_min = ctl[CTL_MAX_FACTOR], ctl[CTL_REJECT_MIN]
    y_new, f_new, yjm1, yjm2, v, fv = work[0], work[1], work[2], work[3], work[4], work[5]
    cnt[0] = 0  # CNT_SAMPLES
    cnt[CNT_STEPS] = 0
    while True:
        if st[ST_PHASE] == 0.0:
            if cnt[CNT_STEPS] >= max_steps or cnt[CNT_STEPS] >= step_t.shape[0]:
                return BLOCK
            t = st[ST_T]
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if st[ST_NEW_RHO] != 0.0:
                _refresh_rho(st, t, y, f, v, fv, rec, args)
            if st[ST_H_ABS] == 0.0:
                h_max = min(max_step, t_bound - t)
                st[ST_H_ABS] = _initial_step(t, y, f, st[ST_RHO], h_max, min_step, y_new,
                                             f_new, rtol, atol, rec, args)  # fmt: skip
                st[ST_NFEV] += 1.0
            h_abs = min(st[ST_H_ABS], max_step)
            rejected = False
            while True:
                if h_abs < min_step:
                    return TOO_SMALL_STEP
                rho = st[ST_RHO]
                if t + 1.1 * h_abs >= t_bound:  # no sliver of a last step (rkc.f)
                    h_abs = t_bound - t
                s = stages_for(h_abs, rho)
                if s > max_stages:
                    s = max_stages
                    h_abs = (s * s - 1.0) / (STAGE_RULE * rho)
                t_new = t + h_abs if h_abs < t_bound - t else t_bound
                h = t_new - t
                _rkc_step(t, y, f, h, s, y_new, f_new, yjm1, yjm2, rec, args)
                st[ST_NFEV] += s
                err = _error_norm(y, y_new, f, f_new, h, rtol, atol)
                if err <= 1.0:
                    break
                h_abs = h * max(reject_min, SAFETY / err ** (1.0 / 3.0))
                rejected = True
                if st[ST_RHO_FRESH] == 0.0:  # re-estimate ρ, unless this step's is fresh
                    _refresh_rho(st, t, y, f, v, fv, rec, args)
            # accept; the next step from rkc.f's control
            factor = max_factor
            if st[ST_N_ACCEPTED] == 0.0:
                root = err ** (1.0 / 3.0)
                if SAFETY < factor * root:
                    factor = SAFETY / root
            else:
                num = SAFETY * h * st[ST_ERR_OLD] ** (1.0 / 3.0)
                den = st[ST_H_OLD] * err ** (2.0 / 3.0)
                if num < factor * den:
                    factor = num / den
            if rejected and ctl[CTL_HOLD_AFTER_REJECT] != 0.0:  # not larger right after
                factor = min(1.0, factor)
            st[ST_H_ABS] = max(MIN_FACTOR, factor) * h
            st[ST_ERR_OLD] = err
            st[ST_H_OLD] = h
            st[ST_N_ACCEPTED] += 1.0
            st[ST_STAGES_SUM] += s
            st[ST_STAGES_MAX] = max(st[ST_STAGES_MAX], float(s))
            st[ST_RHO_FRESH] = 0.0
            st[ST_RHO_AGE] += 1.0
            if st[ST_RHO_AGE] >= RHO_EVERY:
                st[ST_NEW_RHO] = 1.0
            accept_hermite(h, y, f, y_new, f_new, y_old, q)
            code = accept_step(st, t, t_new, y, lateral_dofs, lateral_stop)
            if code != GO_ON:
                return code
        code = step_samples(
            st, y, y_old, q, sample_t, lift_limit, out_t, out_y, out_dydt, out_rec,
            step_t, step_y, step_nsamp, cnt, t_bound, rec, args,
        )  # fmt: skip
        if code != GO_ON:
            return code
