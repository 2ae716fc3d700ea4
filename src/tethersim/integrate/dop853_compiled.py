"""Dormand-Prince 8(5,3) in numba: the time loop without Python per step.

A port of scipy.integrate.DOP853 (same tableau, same error norm, same step-size
control and initial step), so that with the same rtol/atol it takes
essentially the same steps as the scipy path of integrate_segment; plus the
7th-order dense output (3 extra stages, computed only on steps that contain an
output time or an event sign change) and Brent root finding of events on it.

The right-hand side, the event function and the divergence test are compiled
functions of one signature (problem.PROBLEM_SIG), passed as first-class
function values, so `advance` is compiled once and cached on disk for every
model:

    fun(t, y, p, out)        out[:] = dy/dt
    events(t, y, p, out)     out[:n_events] = g_k(t, y)
    diverged(t, y, p, out)   out[0] > 0 when the state is beyond any physical size

`p` is the model's float64 parameter vector (read by fun/events/diverged only).

`advance` runs at most `max_steps` steps and returns, so that the Python driver
(integrate/compiled.py) can report progress and honour Ctrl-C between chunks;
it carries (t, y, f, h) in its in/out arrays so a resumed integration is the
same as an uninterrupted one.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from scipy.integrate._ivp import dop853_coefficients as _coef

from .problem import PROBLEM_FN, PROBLEM_SIG

N_STAGES = _coef.N_STAGES  # 12
N_EXT = _coef.N_STAGES_EXTENDED  # 16
A = np.ascontiguousarray(_coef.A, dtype=np.float64)
B = np.ascontiguousarray(_coef.B, dtype=np.float64)
C = np.ascontiguousarray(_coef.C, dtype=np.float64)
E3 = np.ascontiguousarray(_coef.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_coef.E5, dtype=np.float64)
D = np.ascontiguousarray(_coef.D, dtype=np.float64)

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0  # error estimator order 7

# status codes returned by advance
RUNNING, COMPLETED, EVENT, DIVERGED, COLLAPSED, FAILED = 0, 1, 2, 3, 4, 5

# indices of the float in/out array `fstate`
F_T, F_H, F_T_EVENT = 0, 1, 2
# indices of the integer in/out array `istate`
I_K_OUT, I_STEPS, I_NFEV, I_EVENT = 0, 1, 2, 3


@njit(cache=True)
def _rms(x):
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s / x.size)


@njit(cache=True)
def select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, order):
    """scipy.integrate._ivp.common.select_initial_step (forward) for a method whose
    error estimate is of the given order."""
    n = y0.size
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y0) * rtol
    d0 = _rms(y0 / scale)
    d1 = _rms(f0 / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = y0 + h0 * f0
    f1 = np.empty(n)
    fun(t0 + h0, y1, p, f1)
    d2 = _rms((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, interval)


INITIAL_STEP_SIG = types.float64(PROBLEM_FN, types.float64[::1], types.float64,
                                 types.float64[::1], types.float64[::1], types.float64,
                                 types.float64, types.float64[::1])


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """The initial step of scipy's DOP853 (error estimator of order 7)."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 7.0)


# The stage combinations are axpy loops over the state (one per nonzero weight);
# contracting to FMA ('contract', the only fast-math flag used) lets LLVM
# vectorise them (3-4x faster than without, and than a per-element reduction).
FM = {"contract"}


@njit(cache=True, fastmath=FM)
def _combine(K, w, m, out):
    """out = sum_{j < m} w[j] K[j]."""
    n = out.size
    for i in range(n):
        out[i] = 0.0
    for j in range(m):
        c = w[j]
        if c != 0.0:
            for i in range(n):
                out[i] += c * K[j, i]


@njit(cache=True, fastmath=FM)
def _stage_input(y, K, s, h, out):
    """out = y + h sum_j A[s, j] K[j]."""
    _combine(K, A[s], s, out)
    for i in range(y.size):
        out[i] = y[i] + h * out[i]


@njit(cache=True, fastmath=FM)
def _error_norm(K, y, y_new, h, rtol, atol, err5, err3):
    """scipy DOP853._estimate_error_norm (err5, err3: scratch)."""
    n = y.size
    _combine(K, E5, N_STAGES + 1, err5)
    _combine(K, E3, N_STAGES + 1, err3)
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = err5[i] / sc
        a3 = err3[i] / sc
        e5 += a5 * a5
        e3 += a3 * a3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit(cache=True)
def _dense_coefficients(fun, p, t_old, h, y_old, y_new, f_new, K, F, ytmp):
    """The 7 rows F of scipy's Dop853DenseOutput for the step (t_old, t_old + h)."""
    n = y_old.size
    for s in range(N_STAGES + 1, N_EXT):
        _stage_input(y_old, K, s, h, ytmp)
        fun(t_old + C[s] * h, ytmp, p, K[s])
    f_old = K[0]
    for i in range(n):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * f_old[i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + f_old[i])
    for r in range(4):
        row = F[3 + r]
        _combine(K, D[r], N_EXT, row)
        for i in range(n):
            row[i] *= h


@njit(cache=True)
def _dense_eval(t, t_old, h, y_old, F, out):
    x = (t - t_old) / h
    n = y_old.size
    for i in range(n):
        out[i] = 0.0
    m = F.shape[0]
    for r in range(m):
        row = F[m - 1 - r]
        fac = x if r % 2 == 0 else 1.0 - x
        for i in range(n):
            out[i] = (out[i] + row[i]) * fac
    for i in range(n):
        out[i] += y_old[i]


@njit(cache=True)
def _g_at(events, p, t, t_old, h, y_old, F, ytmp, gtmp, k):
    _dense_eval(t, t_old, h, y_old, F, ytmp)
    events(t, ytmp, p, gtmp)
    return gtmp[k]


@njit(cache=True)
def _brentq(events, p, k, xa, xb, fa, fb, xtol, rtol, t_old, h, y_old, F, ytmp, gtmp):
    """scipy's brentq (Brent 1973, as in scipy/optimize/Zeros/brentq.c) on g_k(dense(t))."""
    xpre, xcur = xa, xb
    fpre, fcur = fa, fb
    xblk = fblk = spre = scur = 0.0
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (fpre < 0.0) != (fcur < 0.0):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0.0 else -delta
        fcur = _g_at(events, p, xcur, t_old, h, y_old, F, ytmp, gtmp, k)
    return xcur


@njit(types.int64(PROBLEM_FN, PROBLEM_FN, PROBLEM_FN, types.float64[::1], types.float64[::1],
                  types.float64[::1], types.float64[::1], types.float64, types.float64[::1],
                  types.float64[:, ::1], types.float64, types.float64[::1],
                  types.float64[::1], types.int64[::1], types.float64[::1], types.float64[::1],
                  types.int64[::1], types.int64, types.float64),
      cache=True)
def advance(fun, events, diverged, p, y, f, fstate, t_stop, t_out, y_out, rtol, atol,
            ev_direction, ev_active, g_prev, work_g, istate, max_steps, min_step_rel):
    """Integrate from fstate[F_T] toward t_stop for at most max_steps accepted steps.

    In/out: y (state), f (= fun(t, y)), fstate [t, h_abs, t_event],
    istate [next output index, steps, rhs evaluations, event index],
    g_prev (event values at t), y_out rows filled at t_out[k] as t passes them.
    ev_active[k] != 0 marks the terminal events to locate; ev_direction as scipy's.
    Returns a status code (RUNNING when the step budget is spent).
    """
    n = y.size
    n_ev = ev_active.size
    t = fstate[F_T]
    h_abs = fstate[F_H]
    k_out = istate[I_K_OUT]
    nfev = istate[I_NFEV]
    K = np.empty((N_EXT, n))
    F = np.empty((7, n))
    y_new = np.empty(n)
    ytmp = np.empty(n)
    err5 = np.empty(n)
    err3 = np.empty(n)
    g_new = np.empty(max(n_ev, 1))
    div = np.zeros(1)
    status = RUNNING
    n_out = t_out.size
    for _ in range(max_steps):
        # ---- one accepted step (scipy RungeKutta._step_impl) ----
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_abs < min_step:
                status = FAILED
                break
            t_new = t + h_abs
            if t_new > t_stop:
                t_new = t_stop
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                K[0, i] = f[i]
            for s in range(1, N_STAGES):
                _stage_input(y, K, s, h, ytmp)
                fun(t + C[s] * h, ytmp, p, K[s])
            # y_new = y + h sum B_j K_j  (stage-outer loops: contiguous, vectorised)
            _combine(K, B, N_STAGES, ytmp)
            for i in range(n):
                y_new[i] = y[i] + h * ytmp[i]
            fun(t_new, y_new, p, K[N_STAGES])
            nfev += N_STAGES
            err = _error_norm(K, y, y_new, h, rtol, atol, err5, err3)
            if err < 1.0:
                factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR,
                                                           SAFETY * err ** ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                if err != err:  # nan: shrink as scipy does (max(0.2, nan) is 0.2)
                    h_abs *= MIN_FACTOR
                else:
                    h_abs *= max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT)
                rejected = True
        if status == FAILED:
            break
        istate[I_STEPS] += 1
        t_old = t
        # y_old is kept in y until the end of the step bookkeeping
        have_dense = False
        # ---- events: earliest terminal root in (t_old, t_new] ----
        hit = -1
        t_hit = 0.0
        if n_ev > 0:
            events(t_new, y_new, p, g_new)
            for k in range(n_ev):
                lo = g_prev[k]
                g = g_new[k]
                crossed = (lo < 0.0 <= g) or (lo > 0.0 >= g)
                if not crossed or g == lo or ev_active[k] == 0:
                    continue
                up = g > lo
                d = ev_direction[k]
                if (d > 0.0 and not up) or (d < 0.0 and up):
                    continue
                if not have_dense:
                    _dense_coefficients(fun, p, t_old, h, y, y_new, K[N_STAGES], K, F, ytmp)
                    nfev += 3
                    have_dense = True
                if lo == 0.0:
                    tr = t_old
                else:
                    tr = _brentq(events, p, k, t_old, t_new, lo, g,
                                 1e-13 * max(1.0, abs(t_new)), 4.0 * 2.220446049250313e-16,
                                 t_old, h, y, F, ytmp, work_g)
                if hit < 0 or tr < t_hit:
                    hit = k
                    t_hit = tr
        upto = t_hit if hit >= 0 else t_new
        # ---- outputs in (t_old, upto] ----
        if k_out < n_out and t_out[k_out] <= upto:
            if not have_dense:
                _dense_coefficients(fun, p, t_old, h, y, y_new, K[N_STAGES], K, F, ytmp)
                nfev += 3
                have_dense = True
            while k_out < n_out and t_out[k_out] <= upto:
                if t_out[k_out] == t_new:
                    y_out[k_out, :] = y_new
                else:
                    _dense_eval(t_out[k_out], t_old, h, y, F, y_out[k_out])
                k_out += 1
        if hit >= 0:
            _dense_eval(t_hit, t_old, h, y, F, ytmp)
            y[:] = ytmp
            fun(t_hit, y, p, f)
            nfev += 1
            t = t_hit
            fstate[F_T_EVENT] = t_hit
            istate[I_EVENT] = hit
            status = EVENT
            break
        for k in range(n_ev):
            g_prev[k] = g_new[k]
        y[:] = y_new
        f[:] = K[N_STAGES]
        t = t_new
        finite = True
        for i in range(n):
            if not math.isfinite(y[i]):
                finite = False
                break
        div[0] = 0.0
        diverged(t, y, p, div)
        if not finite or div[0] > 0.0:
            status = DIVERGED
            break
        if t == t_stop:
            status = COMPLETED
            break
        if h < min_step_rel * max(1.0, abs(t)):
            status = COLLAPSED
            break
    fstate[F_T] = t
    fstate[F_H] = h_abs
    istate[I_K_OUT] = k_out
    istate[I_NFEV] = nfev
    return status


@njit(PROBLEM_SIG, cache=True)
def no_events(t, y, p, out):
    """Event function of a problem without events."""
    return


@njit(PROBLEM_SIG, cache=True)
def never_diverged(t, y, p, out):
    out[0] = 0.0
