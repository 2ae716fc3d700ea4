"""Dormand-Prince 8(5,3) in numba: the step and the dense output of the compiled DOP853.

A port of scipy.integrate.DOP853 (same tableau, same error norm, same step-size
control and initial step), so that with the same rtol/atol it takes
essentially the same steps as the scipy path of integrate_segment; plus the
7th-order dense output (3 extra stages, computed only on steps that contain an
output time or an event sign change: the loop asks for it only then). The
time loop, events and outputs are loop.py's.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _coef

from .jit import njit
from .loop import (DENSE_SIG, FAILED, INITIAL_STEP_SIG, RUNNING, STEP_SIG, Stepper,
                   controlled_step, first_try, hermite_rows, next_time, polynomial,
                   select_initial_step, step_taken)
from .stage_sums import (LANES, WIDTH as BLOCK, end_block, end_block_narrow, fma, stage_block,
                         stage_block_narrow)
from .workspace import padded, workspace_view

N_STAGES = _coef.N_STAGES  # 12
N_EXT = _coef.N_STAGES_EXTENDED  # 16
A = np.ascontiguousarray(_coef.A, dtype=np.float64)
B = np.ascontiguousarray(_coef.B, dtype=np.float64)
C = np.ascontiguousarray(_coef.C, dtype=np.float64)
E3 = np.ascontiguousarray(_coef.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_coef.E5, dtype=np.float64)
D = np.ascontiguousarray(_coef.D, dtype=np.float64)
# the error estimate does not weigh the last stage f(t_new, y_new): the step leaves it
# in f_new only, and the dense output copies it into K when it needs it
assert E5[N_STAGES] == 0.0 and E3[N_STAGES] == 0.0


def _nonzero(rows):
    """(index, count): the stages of nonzero weight of each row, in order (the stage
    sums below run over them: no zero weight tested in their loops)."""
    rows = np.atleast_2d(rows)
    index = np.zeros(rows.shape, dtype=np.int64)
    count = np.zeros(rows.shape[0], dtype=np.int64)
    for r, row in enumerate(rows):
        nz = np.flatnonzero(row)
        index[r, :nz.size] = nz
        count[r] = nz.size
    return index, count


A_NZ, A_COUNT = _nonzero(A)
# B, E5, E3 (the step's end) over the first N_STAGES stages: the same stages
END_W = np.ascontiguousarray(np.vstack([B, E5[:N_STAGES], E3[:N_STAGES]]))
END_NZ, END_COUNT = (v[0] for v in _nonzero(B))
assert all(np.array_equal(np.flatnonzero(row), END_NZ[:END_COUNT]) for row in END_W)

ERROR_EXPONENT = -1.0 / 8.0  # error estimator order 7
DENSE_ROWS = 7


def workspace_size(n):
    # the stages K, the two error sums (in room once kept for two state vectors, so that
    # a saved workspace keeps its size), a stage input
    return padded(N_EXT * n) + 3 * padded(n)


@njit(cache=True)
def _parts(ws, n):
    """(K, the error sums, a stage input) of the workspace."""
    K = workspace_view(ws, 0, (N_EXT, n))
    o, q = padded(N_EXT * n), padded(n)
    return K, workspace_view(ws, o, (2,)), workspace_view(ws, o + 2 * q, (n,))


# The stage combinations are sums over the stages, per element of the state:
# out_i = ((0 + w_0 K_0i) + w_1 K_1i) + ..., zero weights skipped, each term an FMA
# (the axpy loops per stage they were are contracted: 'contract', the only
# fast-math flag used; the stage input y + h sum is one more FMA, y_new and the
# error norm's sum e5 + 0.01 e3 are as the step always rounded them). The step's run
# BLOCK elements at a time, the sums in vector registers (stage_sums.py), over the
# stages in the same order: each element gets the same FMA sequence (the same bits),
# each stage is read once per sum and each element written once, instead of once per
# stage; the step's end makes y_new and the error sums in the same pass. The dense
# output's rows (a few steps only) keep the axpy loops of _combine.
FM = {"contract"}


@njit(cache=True, fastmath=FM)
def _combine(K, w, m, out):
    """out = sum_{j < m} w[j] K[j] (an axpy per stage: the dense output's rows)."""
    n = out.size
    for i in range(n):
        out[i] = 0.0
    for j in range(m):
        c = w[j]
        if c != 0.0:
            for i in range(n):
                out[i] += c * K[j, i]


@njit(cache=True, fastmath=FM, inline="always")
def _element_sum(K, w, index, count, i):
    """The same sum for element i alone (the elements after the last whole block)."""
    a = 0.0
    for k in range(count):
        j = index[k]
        a += w[j] * K[j, i]
    return a


@njit(cache=True, fastmath=FM)
def _stage_input(y, K, s, h, out):
    """out = y + h sum_j A[s, j] K[j]."""
    n = y.size
    w = A[s]
    index = A_NZ[s]
    count = A_COUNT[s]
    end = n - n % BLOCK
    for i in range(0, end, BLOCK):
        stage_block(K, w, index, count, i, y, h, out)
    for i in range(end, n - n % LANES, LANES):  # the same sums, fewer at once
        stage_block_narrow(K, w, index, count, i, y, h, out)
    for i in range(n - n % LANES, n):  # the same, an element at a time
        out[i] = y[i] + h * _element_sum(K, w, index, count, i)


@njit(cache=True, fastmath=False)
def _plain(y, h, b):
    """y + h b rounded twice (no FMA), as the step's own arithmetic always made y_new:
    a function compiled without contraction (numba flags each function's own
    instructions), so that inlined into _step_end it stays so."""
    return y + h * b


@njit(cache=True, fastmath=FM)
def _step_end(K, y, h, rtol, atol, y_new, e):
    """y_new = y + h sum_j B[j] K[j], and the two sums of squares of scipy
    DOP853._estimate_error_norm into e[0:2] (E5 and E3 do not weigh the last stage:
    nothing here needs f(t_new, y_new)); `_error_norm` makes the norm of them.
    A block at a time (stage_sums.end_block), the squares summed over the elements in
    their order, as a loop over the whole state would."""
    n = y.size
    end = n - n % BLOCK
    wb, we5, we3 = END_W[0], END_W[1], END_W[2]
    e[0] = 0.0
    e[1] = 0.0
    for i in range(0, end, BLOCK):
        end_block(K, wb, we5, we3, END_NZ, END_COUNT, i, y, h, atol, rtol, y_new, e)
    for i in range(end, n - n % LANES, LANES):  # the same, fewer at once
        end_block_narrow(K, wb, we5, we3, END_NZ, END_COUNT, i, y, h, atol, rtol, y_new, e)
    e5 = e[0]
    e3 = e[1]
    for i in range(n - n % LANES, n):  # the same, an element at a time
        y_new[i] = _plain(y[i], h, _element_sum(K, wb, END_NZ, END_COUNT, i))
        sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = _element_sum(K, we5, END_NZ, END_COUNT, i) / sc
        a3 = _element_sum(K, we3, END_NZ, END_COUNT, i) / sc
        e5 += a5 * a5
        e3 += a3 * a3
    return e5, e3


@njit(cache=True, inline="always")
def _error_norm(h, e5, e3, n):
    """The error norm from its two sums: scipy's formula, with e5 + 0.01 e3 rounded once
    (an FMA), as the compiled step has always made it (its contracted arithmetic)."""
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt(fma(0.01, e3, e5) * n)


@njit(STEP_SIG, cache=True)
def step(fun, jacobian, factor, solve, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws,
         la_ws, istate):
    """One accepted step (scipy RungeKutta._step_impl); loop.py's STEP_SIG contract."""
    n = y.size
    K, sums, ytmp = _parts(ws, n)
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
        for i in range(n):
            K[0, i] = f[i]
        for s in range(1, N_STAGES):
            _stage_input(y, K, s, h, ytmp)
            fun(t + C[s] * h, ytmp, p, K[s])
        e5, e3 = _step_end(K, y, h, rtol, atol, y_new, sums)
        err = _error_norm(h, e5, e3, n)
        fun(t_new, y_new, p, f_new)  # evaluated on a rejected step too, as scipy does
        nfev += N_STAGES
        h_abs, accepted = controlled_step(h_abs, err, rejected, ERROR_EXPONENT)
        rejected = not accepted
    step_taken(hs, istate, h_abs, h, t_new, nfev)
    return status


@njit(DENSE_SIG, cache=True)
def dense(fun, p, t_old, h, y_old, f_old, y_new, f_new, ws, F):
    """The 7 rows F of scipy's Dop853DenseOutput for the step (t_old, t_old + h)."""
    n = y_old.size
    K, _, ytmp = _parts(ws, n)
    for i in range(n):
        K[N_STAGES, i] = f_new[i]
    for s in range(N_STAGES + 1, N_EXT):
        _stage_input(y_old, K, s, h, ytmp)
        fun(t_old + C[s] * h, ytmp, p, K[s])
    hermite_rows(h, y_old, K[0], y_new, f_new, F)
    for r in range(4):
        row = F[3 + r]
        _combine(K, D[r], N_EXT, row)
        for i in range(n):
            row[i] *= h
    return N_EXT - N_STAGES - 1


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """The initial step of scipy's DOP853 (error estimator of order 7)."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 7.0)


STEPPER = Stepper(step, dense, DENSE_ROWS, initial_step, workspace_size, implicit=False,
                  evaluate=polynomial)
