"""The compiled step loop, shared by the compiled methods: everything but the step.

`advance` runs at most `max_steps` accepted steps and returns, so that the
Python driver (compiled.py) can report progress and honour Ctrl-C between
chunks; it carries (t, y, f, h) in its in/out arrays so a resumed integration is
the same as an uninterrupted one (a run checkpointed between chunks and resumed
from them is bitwise the run that was never stopped). Around each step it locates the events, fills
the outputs, checks the state and the step size, all written once here; a
method (dop853.py, rodas4.py) supplies only

    step(fun, jacobian, factor, solve, p, t, y, f, t_stop, rtol, atol, hs,
         y_new, f_new, ws, la_ws, istate) -> status                 (STEP_SIG)

one accepted step from (t, y, f = fun(t, y)) with its own step-size control:
hs[H_ABS] in/out is the proposed step, hs[H_STEP] and hs[H_T_NEW] return the
step taken and its end; y_new, f_new the state there and fun of it; the
evaluations of fun it makes are added to istate[I_NFEV]; it returns RUNNING, or
FAILED when the step falls below the spacing of floats at t. ws is the method's
own workspace (flat, allocated once per segment by the driver: workspace_size),
jacobian/factor/solve and la_ws the problem's linear algebra for an implicit
method (problem.LinearAlgebra; an explicit one ignores them); and

    dense(fun, p, t_old, h, y_old, f_old, y_new, f_new, ws, F) -> evaluations
                                                                    (DENSE_SIG)

the rows F of its interpolant on the last step, called only on steps that
contain an output time or an event sign change; and

    evaluate(fun, p, t, t_old, h, y_old, f_old, ws, F, out) -> evaluations
                                                                 (EVALUATE_SIG)

the state at t inside that step, into out: `polynomial` (the interpolant of the
rows F, dense_eval) for a method with one (DOP853, RODAS4); a method without one
takes a step of its own from (t_old, y_old) to t (RKN12, RKN4).

Events are root-found by Brent's method on `evaluate`. The functions of
the problem (problem.PROBLEM_SIG) and of the method are first-class function
values, so `advance` is compiled once and cached on disk for every model and
method.
"""
from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple

import numpy as np
from numba import types

from .jit import njit
from .problem import FACTOR_FN, JACOBIAN_FN, PROBLEM_FN, PROBLEM_SIG, SOLVE_FN
from .status import Status

# the status codes as compile-time integer constants
RUNNING, COMPLETED, EVENT = int(Status.RUNNING), int(Status.COMPLETED), int(Status.EVENT)
DIVERGED, COLLAPSED, FAILED = int(Status.DIVERGED), int(Status.COLLAPSED), int(Status.FAILED)
LEFT_REGIME = int(Status.LEFT_REGIME)

# indices of the float in/out array `fstate`; optional: F_T_PAUSE (fstate of 4 or more):
# the chunk also ends after the first accepted step that reaches this time;
# F_T_NEXT_OUT (5 or more): the first output time after t_out, which holds only a
# window of the outputs (inf: none after it)
F_T, F_H, F_T_EVENT, F_T_PAUSE, F_T_NEXT_OUT = 0, 1, 2, 3, 4
# indices of the integer in/out array `istate`
I_K_OUT, I_STEPS, I_NFEV, I_EVENT = 0, 1, 2, 3
# indices of a step's float in/out array `hs`
H_ABS, H_STEP, H_T_NEW = 0, 1, 2

_F1 = types.float64[::1]
STEP_SIG = types.int64(PROBLEM_FN, JACOBIAN_FN, FACTOR_FN, SOLVE_FN, _F1, types.float64, _F1,
                       _F1, types.float64, types.float64, _F1, _F1, _F1, _F1, _F1, _F1,
                       types.int64[::1])
DENSE_SIG = types.int64(PROBLEM_FN, _F1, types.float64, types.float64, _F1, _F1, _F1, _F1,
                        _F1, types.float64[:, ::1])
INITIAL_STEP_SIG = types.float64(PROBLEM_FN, _F1, types.float64, _F1, _F1, types.float64,
                                 types.float64, _F1)
EVALUATE_SIG = types.int64(PROBLEM_FN, _F1, types.float64, types.float64, types.float64, _F1,
                           _F1, _F1, types.float64[:, ::1], _F1)
STEP_FN = types.FunctionType(STEP_SIG)
DENSE_FN = types.FunctionType(DENSE_SIG)
EVALUATE_FN = types.FunctionType(EVALUATE_SIG)


class Stepper(NamedTuple):
    """A compiled method, as the driver sees it."""

    step: Any  # STEP_SIG
    dense: Any  # DENSE_SIG
    dense_rows: int  # rows of F
    initial_step: Any  # INITIAL_STEP_SIG: (fun, p, t0, y0, f0, t_stop, rtol, atol) -> h0
    workspace_size: Callable[[int], int]  # floats of ws for a state of size n
    implicit: bool  # needs the problem's linear algebra
    evaluate: Any  # EVALUATE_SIG: the state inside the last step (module doc)


@njit(cache=True)
def min_step_at(t):
    """scipy's smallest step at t: 10 spacings of floats."""
    return 10.0 * abs(np.nextafter(t, np.inf) - t)


@njit(cache=True, inline="always")
def first_try(t, hs):
    """(the least step at t, the step to try first: the proposed hs[H_ABS], at least that)."""
    min_step = min_step_at(t)
    h_abs = hs[H_ABS]
    if h_abs < min_step:
        h_abs = min_step
    return min_step, h_abs


@njit(cache=True, inline="always")
def step_taken(hs, istate, h_abs, h, t_new, nfev):
    """Hand a step's outcome back (STEP_SIG): the next proposed step, the step taken and
    its end, the evaluations it made."""
    hs[H_ABS] = h_abs
    hs[H_STEP] = h
    hs[H_T_NEW] = t_new
    istate[I_NFEV] += nfev


@njit(cache=True, inline="always")
def next_time(t, h_abs, t_stop):
    """(t_new, h, |h|) of a step of h_abs from t that stops at t_stop."""
    t_new = t + h_abs
    if t_new > t_stop:
        t_new = t_stop
    h = t_new - t
    return t_new, h, abs(h)


@njit(cache=True, inline="always")
def controlled_step(h_abs, err, rejected, exponent):
    """(the next h_abs, accepted) after a step of error norm err: scipy's RungeKutta
    control (safety 0.9, factors 0.2 to 10, not grown after a rejection) with
    err ** exponent the error's factor (-1 / (the estimator's order + 1))."""
    if err < 1.0:
        factor = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** exponent)
        if rejected:
            factor = min(1.0, factor)
        return h_abs * factor, True
    if err != err:  # nan: shrink as scipy does (max(0.2, nan) is 0.2)
        return h_abs * 0.2, False
    return h_abs * max(0.2, 0.9 * err ** exponent), False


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


@njit(cache=True)
def hermite_rows(h, y_old, f_old, y_new, f_new, F):
    """The cubic Hermite interpolant of the step as the first 3 rows of F (dense_eval's
    form, which is scipy's Dop853DenseOutput's: DOP853 adds 4 more rows)."""
    for i in range(y_old.size):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * f_old[i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + f_old[i])


@njit(cache=True)
def dense_eval(t, t_old, h, y_old, F, out):
    """The interpolant of rows F on the step (t_old, t_old + h) at t."""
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


@njit(EVALUATE_SIG, cache=True)
def polynomial(fun, p, t, t_old, h, y_old, f_old, ws, F, out):
    """`evaluate` of a method with an interpolant: dense_eval of its rows F."""
    dense_eval(t, t_old, h, y_old, F, out)
    return 0


@njit(cache=True)
def _g_at(events, evaluate, fun, p, t, t_old, h, y_old, f_old, ws, F, ytmp, gtmp, k, count):
    count[0] += evaluate(fun, p, t, t_old, h, y_old, f_old, ws, F, ytmp)
    events(t, ytmp, p, gtmp)
    return gtmp[k]


@njit(cache=True)
def _brentq(events, evaluate, fun, p, k, xa, xb, fa, fb, xtol, rtol, t_old, h, y_old, f_old,
            ws, F, ytmp, gtmp, count):
    """scipy's brentq (Brent 1973, as in scipy/optimize/Zeros/brentq.c) on g_k(y(t)),
    the evaluations of fun that `evaluate` makes added to count[0]."""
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
        fcur = _g_at(events, evaluate, fun, p, xcur, t_old, h, y_old, f_old, ws, F, ytmp, gtmp, k,
                     count)
    return xcur


@njit(types.int64(STEP_FN, DENSE_FN, EVALUATE_FN, types.int64, PROBLEM_FN, PROBLEM_FN,
                  PROBLEM_FN, JACOBIAN_FN, FACTOR_FN, SOLVE_FN, _F1, _F1, _F1, _F1,
                  types.float64, _F1, types.float64[:, ::1], types.float64, _F1, _F1,
                  types.int64[::1], _F1, _F1, types.int64[::1], types.int64, types.float64, _F1,
                  _F1, types.boolean),
      cache=True)
def advance(step, dense, evaluate, dense_rows, fun, events, diverged, jacobian, factor, solve,
            p, y, f, fstate, t_stop, t_out, y_out, rtol, atol, ev_direction, ev_active, g_prev,
            work_g, istate, max_steps, min_step_rel, ws, la_ws, check_regime):
    """Integrate from fstate[F_T] toward t_stop for at most max_steps accepted steps.

    In/out: y (state), f (= fun(t, y)), fstate [t, h_abs, t_event(, t_pause,
    t_next_out)],
    istate [next output index, steps, rhs evaluations, event index],
    g_prev (event values at t), y_out rows filled at t_out[k] as t passes them.
    ev_active[k] != 0 marks the terminal events to locate; ev_direction as scipy's.
    step, dense, evaluate, dense_rows, ws: the method (module doc); jacobian, factor, solve,
    la_ws: the problem's linear algebra. check_regime: stop (LEFT_REGIME) when
    `diverged` reports a state outside the model's physical regime (out[0] < 0).
    Returns a status code (RUNNING when the step budget is spent, or when t has
    reached fstate[F_T_PAUSE]: a checkpoint is due, or when the window of outputs
    t_out is full: the step that would pass output fstate[F_T_NEXT_OUT] is undone,
    to be taken again, the same, with the next window; neither changes anything in
    the steps).
    """
    n = y.size
    n_ev = ev_active.size
    any_active = False
    for k in range(n_ev):
        if ev_active[k] != 0:
            any_active = True
    t = fstate[F_T]
    k_out = istate[I_K_OUT]
    hs = np.empty(3)
    hs[H_ABS] = fstate[F_H]
    F = np.empty((dense_rows, n))
    # the state and fun of it at t (y_now, f_now) and at the end of the step (y_new,
    # f_new): two pairs of buffers that trade places at each accepted step, and y, f
    # the caller's pair, written back at the end if it is not the one holding them
    y_now, f_now = y, f
    y_new = np.empty(n)
    f_new = np.empty(n)
    swapped = False
    ytmp = np.empty(n)
    g_new = np.empty(max(n_ev, 1))
    div = np.zeros(1)
    count = np.zeros(1, dtype=np.int64)  # evaluations of fun in a root search
    t_pause = fstate[F_T_PAUSE] if fstate.size > F_T_PAUSE else np.inf
    t_next_out = fstate[F_T_NEXT_OUT] if fstate.size > F_T_NEXT_OUT else np.inf
    status = RUNNING
    n_out = t_out.size
    for _ in range(max_steps):
        h_before = hs[H_ABS]
        steps_before = istate[I_STEPS]
        nfev_before = istate[I_NFEV]
        status = step(fun, jacobian, factor, solve, p, t, y_now, f_now, t_stop, rtol, atol, hs,
                      y_new, f_new, ws, la_ws, istate)
        if status == FAILED:
            break
        h = hs[H_STEP]
        t_new = hs[H_T_NEW]
        istate[I_STEPS] += 1
        t_old = t
        have_dense = False
        # ---- events: earliest terminal root in (t_old, t_new] ----
        hit = -1
        t_hit = 0.0
        if any_active:  # (the values of inactive events are never read)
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
                    istate[I_NFEV] += dense(fun, p, t_old, h, y_now, f_now, y_new, f_new, ws,
                                            F)
                    have_dense = True
                if lo == 0.0:
                    tr = t_old
                else:
                    tr = _brentq(events, evaluate, fun, p, k, t_old, t_new, lo, g,
                                 1e-13 * max(1.0, abs(t_new)), 4.0 * 2.220446049250313e-16,
                                 t_old, h, y_now, f_now, ws, F, ytmp, work_g, count)
                    istate[I_NFEV] += count[0]
                    count[0] = 0
                if hit < 0 or tr < t_hit:
                    hit = k
                    t_hit = tr
        upto = t_hit if hit >= 0 else t_new
        # ---- outputs in (t_old, upto] ----
        if k_out < n_out and t_out[k_out] <= upto:
            if not have_dense:
                istate[I_NFEV] += dense(fun, p, t_old, h, y_now, f_now, y_new, f_new, ws, F)
                have_dense = True
            while k_out < n_out and t_out[k_out] <= upto:
                if t_out[k_out] == t_new:
                    y_out[k_out, :] = y_new
                else:
                    istate[I_NFEV] += evaluate(fun, p, t_out[k_out], t_old, h, y_now, f_now,
                                               ws, F, y_out[k_out])
                k_out += 1
            istate[I_K_OUT] = k_out  # kept at once: a later call may raise (a user law)
        if k_out == n_out and t_next_out <= upto:
            # the window is full before this step's outputs are: undo the step
            hs[H_ABS] = h_before
            istate[I_STEPS] = steps_before
            istate[I_NFEV] = nfev_before
            status = RUNNING
            break
        if hit >= 0:
            istate[I_NFEV] += evaluate(fun, p, t_hit, t_old, h, y_now, f_now, ws, F, ytmp)
            y_now[:] = ytmp
            fun(t_hit, y_now, p, f_now)
            istate[I_NFEV] += 1
            t = t_hit
            fstate[F_T_EVENT] = t_hit
            istate[I_EVENT] = hit
            status = EVENT
            break
        if any_active:
            for k in range(n_ev):
                g_prev[k] = g_new[k]
        y_now, y_new = y_new, y_now
        f_now, f_new = f_new, f_now
        swapped = not swapped
        t = t_new
        bad = False  # no exit from the loop: it vectorises (5x faster)
        for i in range(n):
            bad |= not math.isfinite(y_now[i])
        finite = not bad
        div[0] = 0.0
        diverged(t, y_now, p, div)
        if not finite or div[0] > 0.0:
            status = DIVERGED
            break
        if check_regime and div[0] < 0.0:  # finite, but outside the physical regime
            status = LEFT_REGIME
            break
        if t == t_stop:
            status = COMPLETED
            break
        if h < min_step_rel * max(1.0, abs(t)):
            status = COLLAPSED
            break
        if t >= t_pause:
            break
    if swapped:
        y[:] = y_now
        f[:] = f_now
    fstate[F_T] = t
    fstate[F_H] = hs[H_ABS]
    istate[I_K_OUT] = k_out
    return status


@njit(PROBLEM_SIG, cache=True)
def no_events(t, y, p, out):
    """Event function of a problem without events."""
    return


@njit(PROBLEM_SIG, cache=True)
def never_diverged(t, y, p, out):
    out[0] = 0.0
