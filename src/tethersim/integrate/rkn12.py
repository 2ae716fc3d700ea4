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
What the Nystrom pairs share (the stages, their sums, the step) is rkn.py's.
"""
from __future__ import annotations

from . import rkn
from . import rkn12_tableau as tab
from .jit import njit
from .loop import EVALUATE_SIG, INITIAL_STEP_SIG, STEP_SIG, Stepper, select_initial_step

TABLEAU = rkn.tableau(tab)
C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ, END_COUNT, FSAL = TABLEAU.arrays
N_STAGES = C.size  # 17
ERROR_EXPONENT = -1.0 / 11.0  # error estimator order 10
STABILITY = 8.32  # h omega < 8.32 on y'' = -omega^2 y (tests/unit/test_rkn_stability.py)


def workspace_size(n):
    return rkn.workspace_size(n, N_STAGES)


@njit(STEP_SIG, cache=True)
def step(fun, jacobian, factor, solve, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws,
         la_ws, istate):
    """One accepted step; loop.py's STEP_SIG contract (rkn.step)."""
    return rkn.step(fun, p, t, y, f, t_stop, rtol, atol, hs, y_new, f_new, ws, istate,
                    ERROR_EXPONENT, STABILITY, C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ,
                    END_COUNT, FSAL)


@njit(EVALUATE_SIG, cache=True)
def evaluate(fun, p, t, t_old, h, y_old, f_old, ws, F, out):
    """The state at t in the step from t_old: a step of its own, t - t_old long."""
    return rkn.solution(fun, p, t_old, y_old, f_old, t - t_old, ws, out, C, A_BAR, ENDS, A_NZ,
                        A_COUNT, END_NZ, END_COUNT, FSAL)


@njit(INITIAL_STEP_SIG, cache=True)
def initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol):
    """scipy's initial step for an error estimator of order 10."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 10.0)


STEPPER = Stepper(step, rkn.dense, 0, initial_step, workspace_size, implicit=False,
                  evaluate=evaluate)
