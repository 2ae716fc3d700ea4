"""The embedded Runge-Kutta-Nystrom pairs for y'' = f(t, y), in numba: what they share.

A pair is its tableau (rkn12_tableau.py, rkn4_tableau.py: exact rationals) and a
module of its own (rkn12.py, rkn4.py) that hands its arrays (`Tableau.arrays`) to
the functions here. The state is y = [q, u] (m positions, their m rates) and
fun(t, y, p, out) writes [u, a(t, q)]: the method reads out[m:] only and never
lets a depend on u (a problem offers this form by CompiledProblem.second_order;
compiled.py refuses the methods for any other). Stage i:

    q_i = q + c_i h u + h^2 sum_j abar_ij a_j,   a_i = a(t + c_i h, q_i)
    q_new = q + h u + h^2 sum_i bbar_i a_i,      u_new = u + h sum_i b_i a_i

The error norm, step-size control and initial step are DOP853's (dop853.py), with
the estimate's order. A pair whose last stage is the new state's ("first same as
last": c = 1 and its row bbar) evaluates it once, as the next step's first stage.
The pairs have no interpolant: the state at a time inside a step (outputs,
events) is a step of its own from the step's start to that time (`solution`), as
accurate as a step.

Where a tolerance asks for little, the step of a stiff problem is set by the
stability of its fastest mode: the step would grow past it, the mode grow, and the
step be rejected, again and again (a quarter of the steps tried on the bead chain
at rtol 1e-4). The step is therefore held to SAFETY times the pair's stability
bound on y'' = -omega^2 y (`STABILITY` of its module, h omega) over the problem's
fastest omega, which `fastest_frequency` estimates at the segment's first step (by
power iteration on the accelerations' derivative, from the positions' alternating
pattern, the fastest mode of a uniform chain). A step the accuracy sets is smaller
and is not touched; a problem that stiffens later (a slack tether drawn taut) is
caught by the step control as before.

The stages' derivatives are kept whole, a row of K each, and the sums read their
accelerations' half (a view of K's columns m:, stage_sums.stage_block): fun writes
into K directly. Row `rate` of K holds the state, so that the view's row `rate` is
u: a stage's c_i h u then enters its sum as one more term, of weight c_i / h
(h^2 (sum_j abar_ij a_j + (c_i / h) u)), as h u does q_new's, of weight 1 / h.
"""
from __future__ import annotations

import math
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from .jit import njit
from .loop import (DENSE_SIG, FAILED, I_NFEV, RUNNING, controlled_step, first_try,
                   next_time, step_taken)
from .stage_sums import LANES, WIDTH as BLOCK, stage_block, stage_block_narrow
from .workspace import padded, workspace_view


class Tableau(NamedTuple):
    """A pair's float arrays, in the order the functions here take them (`arrays`)."""

    C: np.ndarray  # (S,) the stages' times
    A_BAR: np.ndarray  # (S, S)
    ENDS: np.ndarray  # (4, S): bbar, b, and the error estimate's bbar_err, b_err
    A_NZ: np.ndarray  # (S, S + 1) the stages of nonzero weight of each row (and `rate`)
    A_COUNT: np.ndarray  # (S,)
    END_NZ: np.ndarray  # (4, S + 1) the same of ENDS
    END_COUNT: np.ndarray  # (4,)
    fsal: bool  # the last stage is the new state's

    @property
    def arrays(self):
        return (self.C, self.A_BAR, self.ENDS, self.A_NZ, self.A_COUNT, self.END_NZ,
                self.END_COUNT, self.fsal)


def _floats(entries, stages):
    """A row of a tableau module (exact (stage, "p/q") entries) as float64 by stage."""
    row = np.zeros(stages)
    for j, value in entries:
        row[j] = float(Fraction(value))
    return row


def _nonzero(rows, rate):
    """(index, count): the stages of nonzero weight of each row, in order, and the rates'
    row `rate` after them when it is given (the stage sums run over these only)."""
    stages = rows.shape[1]
    index = np.zeros((rows.shape[0], stages + 1), dtype=np.int64)
    count = np.zeros(rows.shape[0], dtype=np.int64)
    for r, row in enumerate(rows):
        nz = list(np.flatnonzero(row)) + ([rate] if rate is not None else [])
        index[r, :len(nz)] = nz
        count[r] = len(nz)
    return index, count


def tableau(tab) -> Tableau:
    """The float arrays of a tableau module: C, A_BAR, B_BAR, B, B_BAR_ERR, B_ERR."""
    stages = len(tab.A_BAR)
    c = np.array([float(Fraction(x)) for x in tab.C])
    a = np.ascontiguousarray([_floats(row, stages) for row in tab.A_BAR])
    ends = np.ascontiguousarray([_floats(getattr(tab, k), stages)
                                 for k in ("B_BAR", "B", "B_BAR_ERR", "B_ERR")])
    a_nz, a_count = _nonzero(a, rate=stages)
    a_nz[0], a_count[0] = 0, 0  # (the first stage is f: no sum)
    end_nz, end_count = _nonzero(ends, rate=None)
    end_nz[0], end_count[0] = _nonzero(ends[:1], rate=stages)[0][0], end_count[0] + 1
    fsal = bool(c[-1] == 1.0 and np.array_equal(a[-1], ends[0]))  # the same rationals
    return Tableau(c, a, ends, a_nz, a_count, end_nz, end_count, fsal)


SAFETY = 0.9  # the step cap's fraction of the stability bound
POWER_STEPS = 30  # evaluations of fastest_frequency


def workspace_size(n, stages):
    # K (the stages' derivatives and the state: stages + 1 rows of n), the weights of
    # the sums that read the rates (stages + 1 rows of stages + 1), a stage input (n),
    # the error estimate (n), zeros (m), a direction (m), the step cap (1)
    m, rows = n // 2, stages + 1
    return (padded(rows * n) + padded(rows * rows) + 2 * padded(n) + 2 * padded(m)
            + padded(1))


@njit(cache=True)
def parts(ws, n, stages):
    """(K, weights, stage input, error estimate, zeros) of the workspace."""
    m, rows = n // 2, stages + 1
    o = padded(rows * n)
    w = o + padded(rows * rows)
    q = padded(n)
    return (workspace_view(ws, 0, (rows, n)), workspace_view(ws, o, (rows, rows)),
            workspace_view(ws, w, (n,)), workspace_view(ws, w + q, (n,)),
            workspace_view(ws, w + 2 * q, (m,)))


@njit(cache=True)
def _cap_parts(ws, n, stages):
    """(direction, [step cap]) of the workspace: the cap is 0 until it is known."""
    m, rows = n // 2, stages + 1
    o = padded(rows * n) + padded(rows * rows) + 2 * padded(n) + padded(m)
    return workspace_view(ws, o, (m,)), workspace_view(ws, o + padded(m), (1,))


@njit(cache=True)
def fastest_frequency(fun, p, t, y, f, ws, stages):
    """An estimate of the fastest omega of the problem at (t, y) (f = fun(t, y)): the
    square root of the largest |eigenvalue| of da/dq, by POWER_STEPS steps of power
    iteration with finite differences (an estimate from below, close when the fastest
    modes are of the starting pattern). 0 when the accelerations do not read q."""
    n = y.size
    m = n // 2
    _, _, ytmp, est, _ = parts(ws, n, stages)
    v = _cap_parts(ws, n, stages)[0]
    size = 0.0
    for i in range(m):
        size += y[i] * y[i]
        v[i] = 1.0 if i % 2 == 0 else -1.0
    eps = 1.4901161193847656e-08 * (1.0 + math.sqrt(size))  # sqrt(machine epsilon)
    for k in range(n):
        ytmp[k] = y[k]
    gain = 0.0
    for _ in range(POWER_STEPS):
        norm = 0.0
        for i in range(m):
            norm += v[i] * v[i]
        norm = math.sqrt(norm)
        if not norm > 0.0 or not math.isfinite(norm):
            break
        for i in range(m):
            ytmp[i] = y[i] + eps * (v[i] / norm)
        fun(t, ytmp, p, est)
        gain = 0.0
        for i in range(m):
            v[i] = (est[m + i] - f[m + i]) / eps
            gain += v[i] * v[i]
        gain = math.sqrt(gain)  # |J v| for |v| = 1
    return math.sqrt(gain) if math.isfinite(gain) else 0.0


@njit(cache=True)
def step_cap(fun, p, t, y, f, ws, stages, stability, istate):
    """The largest step stability allows (module doc), estimated once a segment and
    kept in the workspace; the evaluations counted in istate (loop.py)."""
    cap = _cap_parts(ws, y.size, stages)[1]
    if cap[0] == 0.0:
        omega = fastest_frequency(fun, p, t, y, f, ws, stages)
        istate[I_NFEV] += POWER_STEPS
        cap[0] = SAFETY * stability / omega if omega > 0.0 else np.inf
    return cap[0]


@njit(cache=True, fastmath={"contract"})
def sum_into(K, w, index, count, base, h, out):
    """out = base + h sum_j w[j] K[j] (stage_sums.stage_block a block at a time)."""
    m = out.size
    end = m - m % BLOCK
    for i in range(0, end, BLOCK):
        stage_block(K, w, index, count, i, base, h, out)
    for i in range(end, m - m % LANES, LANES):  # the same sums, fewer at once
        stage_block_narrow(K, w, index, count, i, base, h, out)
    for i in range(m - m % LANES, m):
        a = 0.0
        for k in range(count):
            j = index[k]
            a += w[j] * K[j, i]
        out[i] = base[i] + h * a


@njit(cache=True, fastmath={"contract"})
def stages(fun, p, t, y, f, h, ws, C, A_BAR, ENDS, A_NZ, A_COUNT, fsal):
    """The stages' derivatives into K (the first is f; the last left to `solution`
    when it is the new state's), y into its row `rate`, and the step's weights;
    returns the accelerations' view of K and the weights."""
    n = y.size
    m = n // 2
    S = C.size
    K, W, ytmp, _, _ = parts(ws, n, S)
    for k in range(n):
        K[0, k] = f[k]
        K[S, k] = y[k]
        ytmp[k] = y[k]  # the rates stay: no acceleration reads them (module doc)
    for s in range(1, S):
        for j in range(S):
            W[s, j] = A_BAR[s, j]
        W[s, S] = C[s] / h
    for j in range(S):
        W[0, j] = ENDS[0, j]
    W[0, S] = 1.0 / h
    acc = K[:, m:]
    h2 = h * h
    q, q_in = y[:m], ytmp[:m]
    for s in range(1, S - 1 if fsal else S):
        sum_into(acc, W[s], A_NZ[s], A_COUNT[s], q, h2, q_in)
        fun(t + C[s] * h, ytmp, p, K[s])
    return acc, W


@njit(cache=True, fastmath={"contract"})
def solution(fun, p, t, y, f, h, ws, out, C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ, END_COUNT,
             fsal):
    """out = the state a step h from (t, y, f): [q + h^2 (sum bbar a + u / h),
    u + h sum b a]; returns the evaluations of fun it made."""
    m = y.size // 2
    S = C.size
    acc, W = stages(fun, p, t, y, f, h, ws, C, A_BAR, ENDS, A_NZ, A_COUNT, fsal)
    sum_into(acc, W[0], END_NZ[0], END_COUNT[0], y[:m], h * h, out[:m])
    if fsal:  # the last stage at the new positions (bbar does not read it)
        K = parts(ws, y.size, S)[0]
        for k in range(m):
            out[m + k] = y[m + k]  # (read by no acceleration)
        fun(t + h, out, p, K[S - 1])
    sum_into(acc, ENDS[1], END_NZ[1], END_COUNT[1], y[m:], h, out[m:])
    return S - 1


@njit(DENSE_SIG, cache=True)
def dense(fun, p, t_old, h, y_old, f_old, y_new, f_new, ws, F):
    """No interpolant to build: a pair's `evaluate` steps to the time asked for."""
    return 0


@njit(cache=True)
def step(fun, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws, istate, exponent,
         stability, C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ, END_COUNT, fsal):
    """One accepted step; loop.py's STEP_SIG contract (the control: dop853.step's, the
    step held to the stability cap: module doc)."""
    n = y.size
    m = n // 2
    S = C.size
    cap = step_cap(fun, p, t, y, f, ws, S, stability, istate)
    min_step, h_abs = first_try(t, hs)
    if h_abs > cap:
        h_abs = max(cap, min_step)
    K, _, _, est, zeros = parts(ws, n, S)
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
        nfev += solution(fun, p, t, y, f, h, ws, y_new, C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ,
                         END_COUNT, fsal)
        acc = K[:, m:]
        sum_into(acc, ENDS[2], END_NZ[2], END_COUNT[2], zeros, h * h, est[:m])
        sum_into(acc, ENDS[3], END_NZ[3], END_COUNT[3], zeros, h, est[m:])
        total = 0.0
        for i in range(n):
            sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
            x = est[i] / sc
            total += x * x
        err = math.sqrt(total / n)
        if not fsal:  # the next step's first stage (a rejected step's too)
            fun(t_new, y_new, p, f_new)
            nfev += 1
        h_abs, accepted = controlled_step(h_abs, err, rejected, exponent)
        rejected = not accepted
    if fsal and accepted:  # the next step's first stage: the last one's accelerations
        for k in range(m):
            f_new[k] = y_new[m + k]
            f_new[m + k] = K[S - 1, m + k]
    step_taken(hs, istate, h_abs, h, t_new, nfev)
    return status
