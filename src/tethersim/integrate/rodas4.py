"""RODAS4 in numba: steps set by accuracy, not by stiffness.

An explicit method must resolve the stiffest mode of the problem (for the bead
chain the axial one, omega_max = 2 sqrt(EA / (l_i m_i)), which grows like N:
its steps shrink like 1/N and the cost of an orbit grows like N^2). RODAS4
(Hairer & Wanner, Solving ODEs II, IV.7: 6 stages, order 4 with an embedded
order-3 estimate, L-stable, stiffly accurate) damps the modes it does not
resolve, so its step is set by the motion the tolerance asks for. Its price is
one linear system per stage,

    (I - h gamma J) K_i = h gamma (f(Y_i) + sum_j C_ij K_j / h + h gamma_i f_t),

solved by the problem's linear algebra (problem.LinearAlgebra: the bead chain's
is O(N), models/bead/implicit.py) or by the dense default (dense_linalg.py).
J is taken once per step, at its start, and kept through rejections; f_t by a
forward difference in t.

Outputs and events use the cubic Hermite interpolant of each step (the first
three rows of DOP853's dense output, evaluated and root-found by the same
functions, loop.py). The step-size control is Hairer's (safety 0.9, factors
0.2..6, no growth right after a rejection).
"""
from __future__ import annotations

import math

import numpy as np

from .jit import njit
from .loop import (DENSE_SIG, FAILED, INITIAL_STEP_SIG, RUNNING, STEP_SIG, Stepper, first_try,
                   hermite_rows, next_time, polynomial, select_initial_step, step_taken)
from .workspace import padded, workspace_view

# RODAS4 (Hairer & Wanner 1996), in the form G K_i = f(Y_i) + sum C_ij K_j / h + h gamma_i f_t
# with G = I / (h GAMMA) - J, Y_i = y + sum A_ij K_j, y_new = y + sum M_j K_j, err = K_6.
GAMMA = 0.25
N_STAGES = 6
ALPHA = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])
GAMMA_I = np.array([0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0])
_A = [0.1544e+01, 0.9466785280815826, 0.2557011698983284, 0.3314825187068521e+01,
      0.2896124015972201e+01, 0.9986419139977817, 0.1221224509226641e+01,
      0.6019134481288629e+01, 0.1253708332932087e+02, -0.6878860361058950,
      0.1221224509226641e+01, 0.6019134481288629e+01, 0.1253708332932087e+02,
      -0.6878860361058950, 1.0]
_C = [-0.56688e+01, -0.2430093356833875e+01, -0.2063599157091915, -0.1073529058151375,
      -0.9594562251023355e+01, -0.2047028614809616e+02, 0.7496443313967647e+01,
      -0.1024680431464352e+02, -0.3399990352819905e+02, 0.1170890893206160e+02,
      0.8083246795921522e+01, -0.7981132988064893e+01, -0.3152159432874371e+02,
      0.1631930543123136e+02, -0.6058818238834054e+01]


def _lower(values):
    """Strictly lower-triangular 6 x 6 matrix from row-wise packed entries."""
    out = np.zeros((N_STAGES, N_STAGES))
    k = 0
    for i in range(1, N_STAGES):
        for j in range(i):
            out[i, j] = values[k]
            k += 1
    return out


A = _lower(_A)
C = _lower(_C)
M = np.array([_A[6], _A[7], _A[8], _A[9], 1.0, 1.0])
ERROR_ORDER = 4.0  # min(4, 3) + 1
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 6.0
SQRT_EPS = math.sqrt(2.220446049250313e-16)
DENSE_ROWS = 3


def workspace_size(m):
    # the stages K, f_t, f(Y_i), a stage's right-hand side, Y_i
    return padded(N_STAGES * m) + 4 * padded(m)


@njit(cache=True)
def _parts(ws, m):
    K = workspace_view(ws, 0, (N_STAGES, m))
    o, q = padded(N_STAGES * m), padded(m)
    return (K, workspace_view(ws, o, (m,)), workspace_view(ws, o + q, (m,)),
            workspace_view(ws, o + 2 * q, (m,)), workspace_view(ws, o + 3 * q, (m,)))


@njit(STEP_SIG, cache=True)
def step(fun, jacobian, factor, solve, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws,
         la_ws, istate):
    """One accepted RODAS4 step; loop.py's STEP_SIG contract."""
    m = y.size
    K, ft, fi, rhs, ytmp = _parts(ws, m)
    min_step, h_abs = first_try(t, hs)
    # Jacobian and time derivative at (t, y), kept through rejections
    nfev = jacobian(fun, p, t, y, f, la_ws)
    dt = SQRT_EPS * max(1e-6, abs(t))
    fun(t + dt, y, p, ft)
    nfev += 1
    for i in range(m):
        ft[i] = (ft[i] - f[i]) / dt
    accepted = False
    rejected = False
    h = 0.0
    t_new = t
    status = RUNNING
    while not accepted:
        if h_abs < min_step:
            status = FAILED
            break
        t_new, h, h_abs = next_time(t, h_abs, t_stop)
        c = h * GAMMA
        if not factor(m, c, la_ws):
            h_abs *= 0.5
            rejected = True
            continue
        for s in range(N_STAGES):
            if s == 0:
                for i in range(m):
                    fi[i] = f[i]
            else:
                for i in range(m):
                    acc = y[i]
                    for j in range(s):
                        acc += A[s, j] * K[j, i]
                    ytmp[i] = acc
                fun(t + ALPHA[s] * h, ytmp, p, fi)
                nfev += 1
            for i in range(m):
                acc = fi[i] + h * GAMMA_I[s] * ft[i]
                for j in range(s):
                    acc += C[s, j] / h * K[j, i]
                rhs[i] = acc
            solve(c, rhs, K[s], la_ws)
        err = 0.0
        for i in range(m):
            acc = y[i]
            for j in range(N_STAGES):
                acc += M[j] * K[j, i]
            y_new[i] = acc
            sc = atol[i] + rtol * max(abs(y[i]), abs(acc))
            e = K[N_STAGES - 1, i] / sc
            err += e * e
        err = max(math.sqrt(err / m), 1e-10)
        if err != err:
            h_abs *= MIN_FACTOR
            rejected = True
            continue
        factor_h = min(MAX_FACTOR, max(MIN_FACTOR, SAFETY / err ** (1.0 / ERROR_ORDER)))
        if err <= 1.0:
            if rejected:
                factor_h = min(1.0, factor_h)
            h_abs *= factor_h
            accepted = True
        else:
            h_abs *= factor_h
            rejected = True
    if accepted:
        fun(t_new, y_new, p, f_new)
        nfev += 1
    step_taken(hs, istate, h_abs, h, t_new, nfev)
    return status


@njit(DENSE_SIG, cache=True)
def dense(fun, p, t_old, h, y_old, f_old, y_new, f_new, ws, F):
    """The cubic Hermite interpolant of the step: no evaluations."""
    hermite_rows(h, y_old, f_old, y_new, f_new, F)
    return 0


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """scipy's initial step rule (loop.select_initial_step) for a method of order 4."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 4.0)


STEPPER = Stepper(step, dense, DENSE_ROWS, initial_step, workspace_size, implicit=True,
                  evaluate=polynomial)
