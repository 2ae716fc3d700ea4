"""RKN4(3)4FM in numba: the Runge-Kutta-Nystrom pair of loose tolerances, y'' = f(t, y).

Dormand, El-Mikkawy & Prince (1987): order 4 with an embedded order 3, 3
evaluations a step (its last stage is the next step's first; the coefficients:
rkn4_tableau.py). Where a tolerance asks for little, a stiff chain's step is set by
the stability of its fastest axial mode, not by accuracy: this pair is stable to
h omega = 3.76 on y'' = -omega^2 y for its 3 evaluations (1.25 an evaluation),
RKN12 to 8.32 for 17 (0.49), DOP853 to 5.97 for 12 (0.50), and its stage sums
are 25 weights a step against RKN12's 182; there its runs cost 1.4-1.8x less than
RKN12's cheapest, at errors less small but far inside the tolerance
(docs/integrators.md, "RKN4 at loose tolerances"; benchmarks/RESULTS.md). What the
pairs share is rkn.py's; the step control and the outputs (a step of its own to each)
are RKN12's.
"""
from __future__ import annotations

from . import rkn
from . import rkn4_tableau as tab
from .jit import njit
from .loop import EVALUATE_SIG, INITIAL_STEP_SIG, STEP_SIG, Stepper, select_initial_step

TABLEAU = rkn.tableau(tab)
C, A_BAR, ENDS, A_NZ, A_COUNT, END_NZ, END_COUNT, FSAL = TABLEAU.arrays
N_STAGES = C.size  # 4
ERROR_EXPONENT = -1.0 / 4.0  # error estimator order 3
STABILITY = 3.76  # h omega < 3.76 on y'' = -omega^2 y (tests/unit/test_rkn_stability.py)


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
    """scipy's initial step for an error estimator of order 3."""
    return select_initial_step(fun, p, t0, y0, f0, t_bound, rtol, atol, 3.0)


STEPPER = Stepper(step, rkn.dense, 0, initial_step, workspace_size, implicit=False,
                  evaluate=evaluate)
