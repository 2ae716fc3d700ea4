"""RODAS4 for a chain of point masses, in numba: steps set by accuracy, not by stiffness.

An explicit method must resolve the stiffest axial mode of the bead chain,
omega_max = 2 sqrt(EA / (l_i m_i)), which grows like N: its steps shrink like 1/N
and the cost of an orbit grows like N^2. RODAS4 (Hairer & Wanner, Solving ODEs II,
IV.7: 6 stages, order 4 with an embedded order-3 estimate, L-stable, stiffly
accurate) damps the modes it does not resolve, so its step is set by the motion
the tolerance asks for. Its price is one linear system per step,

    (I - h gamma J) K_i = h gamma (f(Y_i) + sum_j C_ij K_j / h + h gamma_i f_t),

solved here in O(N) because of the chain's structure. The state is the Cartesian
form z = [X (3n), V (3n), s] (models/bead/problem_kernel.bead_cartesian_rhs:
bead j's acceleration depends on beads j - 1, j, j + 1; a tension law or the reel
couples the first and last beads and the reel variable s to it):

- J by finite differences with column groups: the 13 "border" columns (bead 0,
  bead n - 1, s) one by one, the interior beads in 3 interleaved groups per
  component (18 evaluations), so 31 right-hand sides per Jacobian whatever N;
- the position rows X' = V are exact, so the velocity stages are eliminated:
  (I - c A_v - c^2 A_x) k_v - c A_s k_s = r_v + c A_x r_x, k_x = r_x + c k_v
  (c = h gamma), a block-tridiagonal system in the interior beads (3 x 3 blocks,
  block Thomas without pivoting: it is I + c^2 M^-1 K, block diagonally
  dominant for taut springs) bordered by the 7 border unknowns (Schur complement).

Outputs and events use the cubic Hermite interpolant of each step (the first
three rows of dop853_compiled's dense output, evaluated and root-found by the
same functions). The step-size control is Hairer's (safety 0.9, factors 0.2..6,
no growth right after a rejection). `advance` has dop853_compiled.advance's
contract, so integrate/compiled.py drives both.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from .dop853_compiled import (COLLAPSED, COMPLETED, DIVERGED, EVENT, F_H, F_T, F_T_EVENT,
                              FAILED, I_EVENT, I_K_OUT, I_NFEV, I_STEPS, INITIAL_STEP_SIG,
                              RUNNING, _brentq, _dense_eval, select_initial_step)
from .problem import PROBLEM_FN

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


@njit(cache=True)
def _layout(n):
    """Border beads (0 and n - 1, once if n == 1) and the number of interior beads."""
    if n == 1:
        return np.array([0]), 0
    return np.array([0, n - 1]), max(n - 2, 0)


@njit(cache=True)
def _border_columns(n, border):
    """State indices of the border columns: x and v of each border bead, then s."""
    cols = np.empty(6 * border.size + 1, dtype=np.int64)
    k = 0
    for b in border:
        for c in range(3):
            cols[k] = 3 * b + c
            k += 1
        for c in range(3):
            cols[k] = 3 * n + 3 * b + c
            k += 1
    cols[k] = 6 * n
    return cols


@njit(cache=True)
def _delta(v):
    return SQRT_EPS * max(abs(v), 1e-3)


@njit(cache=True)
def jacobian(fun, p, t, z, f0, n, cols, JB, AX, AV, work, ftmp):
    """Finite-difference Jacobian of the chain (module doc). Returns the evaluations used.

    JB[q]: the full column of border column cols[q]; AX[i, d], AV[i, d]: the
    3 x 3 blocks d(acceleration of bead i) / d(x, v of interior bead i + d - 1),
    written only where bead i + d - 1 is interior (the only blocks that are read).
    """
    m = z.size
    for i in range(m):
        work[i] = z[i]
    for q in range(cols.size):
        c = cols[q]
        work[c] = z[c] + _delta(z[c])
        d = work[c] - z[c]  # the step as represented
        fun(t, work, p, ftmp)
        work[c] = z[c]
        for i in range(m):
            JB[q, i] = (ftmp[i] - f0[i]) / d
    nfev = cols.size
    vel = 3 * n
    for g in range(3):
        for comp in range(6):
            base = 3 * n if comp >= 3 else 0
            cc = comp % 3
            first = g if g >= 1 else 3  # interior beads j = first, first + 3, ... <= n - 2
            if first > n - 2:
                continue
            for j in range(first, n - 1, 3):
                k = base + 3 * j + cc
                work[k] = z[k] + _delta(z[k])
            fun(t, work, p, ftmp)
            nfev += 1
            for j in range(first, n - 1, 3):
                k = base + 3 * j + cc
                h = work[k] - z[k]
                work[k] = z[k]
                # bead j moves the accelerations of beads j - 1, j, j + 1 only
                for i in range(j - 1, j + 2):
                    dd = j - i + 1
                    r = vel + 3 * i
                    if comp >= 3:
                        for a in range(3):
                            AV[i, dd, a, cc] = (ftmp[r + a] - f0[r + a]) / h
                    else:
                        for a in range(3):
                            AX[i, dd, a, cc] = (ftmp[r + a] - f0[r + a]) / h
    return nfev


@njit(cache=True)
def _inv3(a, out):
    d = (a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
         - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
         + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]))
    if d == 0.0 or not math.isfinite(d):
        return False
    out[0, 0] = (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]) / d
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) / d
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) / d
    out[1, 0] = (a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]) / d
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) / d
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) / d
    out[2, 0] = (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]) / d
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) / d
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) / d
    return True


@njit(cache=True)
def _block(AX, AV, i, dd, c, out):
    """Reduced-matrix block of bead row i, interior column i + dd - 1: d I - c A_v - c^2 A_x."""
    for a in range(3):
        for b in range(3):
            out[a, b] = -c * AV[i, dd, a, b] - c * c * AX[i, dd, a, b]
            if dd == 1 and a == b:
                out[a, b] += 1.0


@njit(cache=True)
def _interior_solve(DINV, W, U, ni, rhs, out):
    """out = A_II^-1 rhs (block Thomas with the stored factors); rhs, out: (ni, 3)."""
    for a in range(ni):
        for r in range(3):
            s = rhs[a, r]
            if a > 0:
                for q in range(3):
                    s -= W[a, r, q] * out[a - 1, q]
            out[a, r] = s
    for a in range(ni - 1, -1, -1):
        tmp0 = out[a, 0]
        tmp1 = out[a, 1]
        tmp2 = out[a, 2]
        if a < ni - 1:
            for q in range(3):
                x = out[a + 1, q]
                tmp0 -= U[a, 0, q] * x
                tmp1 -= U[a, 1, q] * x
                tmp2 -= U[a, 2, q] * x
        for r in range(3):
            out[a, r] = DINV[a, r, 0] * tmp0 + DINV[a, r, 1] * tmp1 + DINV[a, r, 2] * tmp2


@njit(cache=True, inline="always")
def _border_entry(row, q, nbb, c, JB):
    """-c A_v - c^2 A_x (or -c A_s) of the reduced matrix at `row`, border unknown q:
    k_v of border bead q // 3 (component q % 3), or k_s for the last q."""
    if q < 3 * nbb:
        bq, cq = q // 3, q % 3
        return -c * JB[6 * bq + 3 + cq, row] - c * c * JB[6 * bq + cq, row]
    return -c * JB[6 * nbb, row]


@njit(cache=True)
def factor(n, c, cols, JB, AX, AV, DINV, W, U, X, SINV, BI0, BI1):
    """Factor the reduced matrix at c = h gamma. False when it is singular.

    DINV, W, U: block Thomas factors of A_II; X = A_II^-1 A_IB; SINV: inverse of
    the Schur complement A_BB - A_BI X; BI0, BI1: the A_BI blocks (bead 0 row x
    interior bead 1, bead n - 1 row x interior bead n - 2).
    """
    border, ni = _layout(n)
    nbb = border.size
    nb = 3 * nbb + 1
    vel = 3 * n
    blk = np.empty((3, 3))
    tmp = np.empty((3, 3))
    for a in range(ni):
        i = a + 1
        _block(AX, AV, i, 1, c, blk)
        if a > 0:
            _block(AX, AV, i, 0, c, tmp)  # L: row i, column i - 1
            for r in range(3):
                for q in range(3):
                    W[a, r, q] = (tmp[r, 0] * DINV[a - 1, 0, q] + tmp[r, 1] * DINV[a - 1, 1, q]
                                  + tmp[r, 2] * DINV[a - 1, 2, q])
            for r in range(3):
                for q in range(3):
                    blk[r, q] -= (W[a, r, 0] * U[a - 1, 0, q] + W[a, r, 1] * U[a - 1, 1, q]
                                  + W[a, r, 2] * U[a - 1, 2, q])
        if not _inv3(blk, DINV[a]):
            return False
        if a < ni - 1:
            _block(AX, AV, i, 2, c, tmp)  # U: row i, column i + 1
            U[a, :, :] = tmp
    # A_IB: interior rows x border unknowns (k_v of border beads, k_s), from JB
    aib = np.empty((max(ni, 1), 3))
    for q in range(nb):
        for a in range(ni):
            i = a + 1
            for r in range(3):
                row = vel + 3 * i + r
                aib[a, r] = _border_entry(row, q, nbb, c, JB)
        if ni > 0:
            _interior_solve(DINV, W, U, ni, aib, X[q])
    # A_BI blocks
    if ni > 0:
        _block(AX, AV, 0, 2, c, BI0)  # bead 0 row, interior bead 1
        _block(AX, AV, n - 1, 0, c, BI1)  # bead n - 1 row, interior bead n - 2
    # Schur complement S = A_BB - A_BI X
    S = np.zeros((nb, nb))
    for pr in range(nb):
        if pr < 3 * nbb:
            bp, cp = pr // 3, pr % 3
            row = vel + 3 * border[bp] + cp
        else:
            row = 6 * n
        for q in range(nb):
            v = _border_entry(row, q, nbb, c, JB)
            if pr == q:
                v += 1.0
            if ni > 0 and pr < 3 * nbb:
                if border[bp] == 0:
                    for r in range(3):
                        v -= BI0[cp, r] * X[q, 0, r]
                else:
                    for r in range(3):
                        v -= BI1[cp, r] * X[q, ni - 1, r]
            S[pr, q] = v
    for i in range(nb):
        for j in range(nb):
            if not math.isfinite(S[i, j]):
                return False
    if abs(np.linalg.det(S)) == 0.0:
        return False
    SINV[:nb, :nb] = np.linalg.inv(S)
    return True


@njit(cache=True, inline="always")
def _reduced_rhs(row, i, q, n, c, r, AX, JB, border):
    """Entry `row` of c r_v + c^2 A_x r_x: bead i's component q, or (i < 0) the reel's
    row, which no interior bead moves."""
    s = c * r[row]
    if i >= 0:
        for dd in range(3):
            j = i + dd - 1
            if 1 <= j <= n - 2:
                for b in range(3):
                    s += c * c * AX[i, dd, q, b] * r[3 * j + b]
    for bq in range(border.size):
        for b in range(3):
            s += c * c * JB[6 * bq + b, row] * r[3 * border[bq] + b]
    return s


@njit(cache=True)
def solve(n, c, cols, JB, AX, DINV, W, U, X, SINV, BI0, BI1, r, out, bint, yint):
    """out = (I - c J)^-1 (c r): one Rosenbrock stage (module doc)."""
    border, ni = _layout(n)
    nbb = border.size
    nb = 3 * nbb + 1
    vel = 3 * n
    # b_v = c r_v + c A_x (c r_x); b_s = c r_s + c S_x (c r_x)
    for a in range(ni):
        for q in range(3):
            bint[a, q] = _reduced_rhs(vel + 3 * (a + 1) + q, a + 1, q, n, c, r, AX, JB, border)
    bb = np.empty(nb)
    for pr in range(3 * nbb):
        i, q = border[pr // 3], pr % 3
        bb[pr] = _reduced_rhs(vel + 3 * i + q, i, q, n, c, r, AX, JB, border)
    bb[nb - 1] = _reduced_rhs(6 * n, -1, 0, n, c, r, AX, JB, border)
    if ni > 0:
        _interior_solve(DINV, W, U, ni, bint, yint)
        for pr in range(3 * nbb):
            bp, cp = pr // 3, pr % 3
            if border[bp] == 0:
                for q in range(3):
                    bb[pr] -= BI0[cp, q] * yint[0, q]
            else:
                for q in range(3):
                    bb[pr] -= BI1[cp, q] * yint[ni - 1, q]
    ub = np.empty(nb)
    for pr in range(nb):
        s = 0.0
        for q in range(nb):
            s += SINV[pr, q] * bb[q]
        ub[pr] = s
    # k_v of interior beads: y - X u_B
    for a in range(ni):
        i = a + 1
        for q in range(3):
            s = yint[a, q]
            for k in range(nb):
                s -= X[k, a, q] * ub[k]
            out[vel + 3 * i + q] = s
    for bq in range(nbb):
        for q in range(3):
            out[vel + 3 * border[bq] + q] = ub[3 * bq + q]
    out[6 * n] = ub[nb - 1]
    # k_x = c r_x + c k_v
    for k in range(3 * n):
        out[k] = c * r[k] + c * out[vel + k]


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """scipy's initial step rule (dop853_compiled) for RODAS4, a method of order 4."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 4.0)


@njit(types.int64(PROBLEM_FN, PROBLEM_FN, PROBLEM_FN, types.float64[::1], types.float64[::1],
                  types.float64[::1], types.float64[::1], types.float64, types.float64[::1],
                  types.float64[:, ::1], types.float64, types.float64[::1],
                  types.float64[::1], types.int64[::1], types.float64[::1], types.float64[::1],
                  types.int64[::1], types.int64, types.float64),
      cache=True)
def advance(fun, events, diverged, p, y, f, fstate, t_stop, t_out, y_out, rtol, atol,
            ev_direction, ev_active, g_prev, work_g, istate, max_steps, min_step_rel):
    """dop853_compiled.advance's contract, by RODAS4 on the chain state z = [X, V, s]."""
    m = y.size
    n = (m - 1) // 6
    n_ev = ev_active.size
    t = fstate[F_T]
    h_abs = fstate[F_H]
    k_out = istate[I_K_OUT]
    nfev = istate[I_NFEV]
    border, ni = _layout(n)
    cols = _border_columns(n, border)
    nb = 3 * border.size + 1
    JB = np.empty((cols.size, m))
    AX = np.zeros((n, 3, 3, 3))
    AV = np.zeros((n, 3, 3, 3))
    DINV = np.empty((max(ni, 1), 3, 3))
    W = np.empty((max(ni, 1), 3, 3))
    U = np.empty((max(ni, 1), 3, 3))
    X = np.zeros((nb, max(ni, 1), 3))
    SINV = np.empty((nb, nb))
    BI0 = np.zeros((3, 3))
    BI1 = np.zeros((3, 3))
    bint = np.empty((max(ni, 1), 3))
    yint = np.empty((max(ni, 1), 3))
    K = np.empty((N_STAGES, m))
    F = np.empty((3, m))
    ft = np.empty(m)
    fi = np.empty(m)
    rhs = np.empty(m)
    y_new = np.empty(m)
    f_new = np.empty(m)
    ytmp = np.empty(m)
    work = np.empty(m)
    g_new = np.empty(max(n_ev, 1))
    div = np.zeros(1)
    status = RUNNING
    n_out = t_out.size
    for _ in range(max_steps):
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        # Jacobian and time derivative at (t, y), kept through rejections
        nfev += jacobian(fun, p, t, y, f, n, cols, JB, AX, AV, work, ytmp)
        dt = SQRT_EPS * max(1e-6, abs(t))
        fun(t + dt, y, p, ft)
        nfev += 1
        for i in range(m):
            ft[i] = (ft[i] - f[i]) / dt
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
            c = h * GAMMA
            if not factor(n, c, cols, JB, AX, AV, DINV, W, U, X, SINV, BI0, BI1):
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
                solve(n, c, cols, JB, AX, DINV, W, U, X, SINV, BI0, BI1, rhs, K[s], bint, yint)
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
        if status == FAILED:
            break
        fun(t_new, y_new, p, f_new)
        nfev += 1
        istate[I_STEPS] += 1
        t_old = t
        # cubic Hermite interpolant in dop853_compiled's dense form (3 rows)
        for i in range(m):
            dy = y_new[i] - y[i]
            F[0, i] = dy
            F[1, i] = h * f[i] - dy
            F[2, i] = 2.0 * dy - h * (f_new[i] + f[i])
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
        f[:] = f_new
        t = t_new
        finite = True
        for i in range(m):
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
