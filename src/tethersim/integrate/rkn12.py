"""RKN12(10)17M in numba: an embedded Runge-Kutta-Nystrom pair for y'' = f(t, y).

Dormand, El-Mikkawy & Prince (1987): 17 evaluations a step, the solution of order
12 and an error estimate of order 10 (the coefficients: rkn12_tableau.py). For a
system of second order whose accelerations do not depend on the velocities it takes
2-3x fewer evaluations than DOP853 at equal error on the bead chain, and each stage
sums only the accelerations, half of the state (docs/integrators.md, "RKN12";
benchmarks/RESULTS.md).

The state is y = [q, u] (m positions, their m rates) and fun(t, y, p, out) writes
[u, a(t, q)]: the method reads out[m:] only and never lets a depend on u (a
problem offers this form by CompiledProblem.second_order; compiled.py refuses the
method for any other). Stage i:

    q_i = q + c_i h u + h^2 sum_j abar_ij a_j,   a_i = a(t + c_i h, q_i)
    q_new = q + h u + h^2 sum_i bbar_i a_i,      u_new = u + h sum_i b_i a_i

The error norm, step-size control and initial step are DOP853's (dop853.py), with
the estimate's order 10 (exponent -1/11). The method has no interpolant: the
state at a time inside a step (outputs, events) is a step of its own from the
step's start to that time (`evaluate`, 16 evaluations), as accurate as a step.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from . import rkn12_tableau as tab
from .jit import njit
from .loop import (DENSE_SIG, EVALUATE_SIG, FAILED, INITIAL_STEP_SIG, RUNNING, STEP_SIG,
                   Stepper, controlled_step, first_try, next_time, select_initial_step,
                   step_taken)
from .stage_sums import WIDTH as BLOCK, stage_block
from .workspace import padded, workspace_view

N_STAGES = len(tab.A_BAR)  # 17


def _floats(entries):
    """A row of the tableau (module rkn12_tableau) as float64 by stage."""
    row = np.zeros(N_STAGES)
    for j, value in entries:
        row[j] = float(Fraction(value))
    return row


C = np.array([float(Fraction(x)) for x in tab.C])
A_BAR = np.ascontiguousarray([_floats(row) for row in tab.A_BAR])
# the step's four sums: positions and rates of the solution, then of the error estimate
ENDS = np.ascontiguousarray([_floats(tab.B_BAR), _floats(tab.B), _floats(tab.B_BAR_ERR),
                             _floats(tab.B_ERR)])


def _nonzero(rows, rate=False):
    """(index, count): the stages of nonzero weight of each row, in order, and with
    `rate` the rates' row RATE after them (the stage sums run over these only)."""
    index = np.zeros((rows.shape[0], N_STAGES + 1), dtype=np.int64)
    count = np.zeros(rows.shape[0], dtype=np.int64)
    for r, row in enumerate(rows):
        nz = list(np.flatnonzero(row)) + ([RATE] if rate else [])
        index[r, :len(nz)] = nz
        count[r] = len(nz)
    return index, count


# The stages' derivatives are kept whole, a row of K each, and the sums read their
# accelerations' half (a view of K's columns m:, stage_sums.stage_block): fun writes
# into K directly. Row RATE of K holds the state, so that the view's row RATE is u:
# a stage's c_i h u then enters its sum as one more term, of weight c_i / h
# (h^2 (sum_j abar_ij a_j + (c_i / h) u)), as h u does q_new's, of weight 1 / h.
RATE = N_STAGES
A_NZ, A_COUNT = _nonzero(A_BAR, rate=True)
A_NZ[0], A_COUNT[0] = 0, 0  # (the first stage is f: no sum)
END_NZ, END_COUNT = _nonzero(ENDS)
END_NZ[0], END_COUNT[0] = _nonzero(ENDS[:1], rate=True)[0][0], END_COUNT[0] + 1

ERROR_EXPONENT = -1.0 / 11.0  # error estimator order 10


def workspace_size(n):
    # K (the stages' derivatives and the state: N_STAGES + 1 rows of n), the weights of
    # the sums that read the rates (N_STAGES + 1 rows of N_STAGES + 1), a stage input
    # (n), the error estimate (n), zeros (m)
    m, rows = n // 2, N_STAGES + 1
    return padded(rows * n) + padded(rows * rows) + 2 * padded(n) + padded(m)


@njit(cache=True)
def _parts(ws, n):
    """(K, weights, stage input, error estimate, zeros) of the workspace."""
    m, rows = n // 2, N_STAGES + 1
    o = padded(rows * n)
    w = o + padded(rows * rows)
    q = padded(n)
    return (workspace_view(ws, 0, (rows, n)), workspace_view(ws, o, (rows, rows)),
            workspace_view(ws, w, (n,)), workspace_view(ws, w + q, (n,)),
            workspace_view(ws, w + 2 * q, (m,)))


@njit(cache=True, fastmath={"contract"})
def _sum_into(K, w, index, count, base, h, out):
    """out = base + h sum_j w[j] K[j] (stage_sums.stage_block a block at a time)."""
    m = out.size
    end = m - m % BLOCK
    for i in range(0, end, BLOCK):
        stage_block(K, w, index, count, i, base, h, out)
    for i in range(end, m):
        a = 0.0
        for k in range(count):
            j = index[k]
            a += w[j] * K[j, i]
        out[i] = base[i] + h * a


@njit(cache=True, fastmath={"contract"})
def _stages(fun, p, t, y, f, h, ws):
    """The 17 stages' derivatives into K (the first is f), y into its row RATE, and the
    step's weights; returns the accelerations' view of K and the weights."""
    n = y.size
    m = n // 2
    K, W, ytmp, _, _ = _parts(ws, n)
    for k in range(n):
        K[0, k] = f[k]
        K[RATE, k] = y[k]
        ytmp[k] = y[k]  # the rates stay: no acceleration reads them (module doc)
    for s in range(1, N_STAGES):
        for j in range(N_STAGES):
            W[s, j] = A_BAR[s, j]
        W[s, RATE] = C[s] / h
    for j in range(N_STAGES):
        W[0, j] = ENDS[0, j]
    W[0, RATE] = 1.0 / h
    acc = K[:, m:]
    h2 = h * h
    q, q_in = y[:m], ytmp[:m]
    for s in range(1, N_STAGES):
        _sum_into(acc, W[s], A_NZ[s], A_COUNT[s], q, h2, q_in)
        fun(t + C[s] * h, ytmp, p, K[s])
    return acc, W


@njit(cache=True, fastmath={"contract"})
def _solution(acc, W, y, h, out):
    """out = [q + h^2 (sum bbar a + u / h), u + h sum b a]."""
    m = y.size // 2
    _sum_into(acc, W[0], END_NZ[0], END_COUNT[0], y[:m], h * h, out[:m])
    _sum_into(acc, ENDS[1], END_NZ[1], END_COUNT[1], y[m:], h, out[m:])


@njit(STEP_SIG, cache=True)
def step(fun, jacobian, factor, solve, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws,
         la_ws, istate):
    """One accepted step; loop.py's STEP_SIG contract (the control: dop853.step's)."""
    n = y.size
    m = n // 2
    _, _, _, est, zeros = _parts(ws, n)
    min_step, h_abs = first_try(t, hs)
    accepted = False
    rejected = False
    h = 0.0
    t_new = t
    nfev = 0
    status = RUNNING
    while not accepted:
        if h_abs < min_step:
            status = FAILED
            break
        t_new, h, h_abs = next_time(t, h_abs, t_stop)
        acc, W = _stages(fun, p, t, y, f, h, ws)
        _solution(acc, W, y, h, y_new)
        _sum_into(acc, ENDS[2], END_NZ[2], END_COUNT[2], zeros, h * h, est[:m])
        _sum_into(acc, ENDS[3], END_NZ[3], END_COUNT[3], zeros, h, est[m:])
        total = 0.0
        for i in range(n):
            sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
            x = est[i] / sc
            total += x * x
        err = math.sqrt(total / n)
        fun(t_new, y_new, p, f_new)  # the next step's first stage (a rejected step's too)
        nfev += N_STAGES
        h_abs, accepted = controlled_step(h_abs, err, rejected, ERROR_EXPONENT)
        rejected = not accepted
    step_taken(hs, istate, h_abs, h, t_new, nfev)
    return status


@njit(DENSE_SIG, cache=True)
def dense(fun, p, t_old, h, y_old, f_old, y_new, f_new, ws, F):
    """No interpolant to build: `evaluate` steps to the time asked for."""
    return 0


@njit(EVALUATE_SIG, cache=True)
def evaluate(fun, p, t, t_old, h, y_old, f_old, ws, F, out):
    """The state at t in the step from t_old: a step of its own, t - t_old long."""
    acc, W = _stages(fun, p, t_old, y_old, f_old, t - t_old, ws)
    _solution(acc, W, y_old, t - t_old, out)
    return N_STAGES - 1


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """scipy's initial step for an error estimator of order 10."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 10.0)


STEPPER = Stepper(step, dense, 0, initial_step, workspace_size, implicit=False,
                  evaluate=evaluate)
