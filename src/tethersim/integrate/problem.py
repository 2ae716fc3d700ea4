"""What a model provides to run on the compiled integrators: the CompiledProblem contract.

The compiled methods (integrate_segment's "DOP853-compiled", "RODAS4-compiled",
their "-cartesian" forms) run the whole time loop in numba. A model takes part
by handing over its equations as compiled functions of the fixed signatures
below, passed to the loop as first-class function values: the loop is compiled
once, cached on disk, and serves every model. This module holds only these
types (and, from workspace.py, the helpers to carve a workspace); a model
imports them and nothing else from tethersim.integrate.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numba import types

from .workspace import padded, workspace_view  # (LinearAlgebra, rule 1)

__all__ = ["FACTOR_FN", "FACTOR_SIG", "JACOBIAN_FN", "JACOBIAN_SIG", "PROBLEM_FN", "PROBLEM_SIG",
           "SOLVE_FN", "SOLVE_SIG", "WORKSPACE_SIZE_SIG", "CompiledProblem", "LinearAlgebra",
           "padded", "workspace_view"]

# fun(t, y, p, out): the signature of a problem's rhs, events and diverged
PROBLEM_SIG = types.void(types.float64, types.float64[::1], types.float64[::1],
                         types.float64[::1])
PROBLEM_FN = types.FunctionType(PROBLEM_SIG)

# the linear algebra of an implicit method (LinearAlgebra)
WORKSPACE_SIZE_SIG = types.int64(types.int64)
JACOBIAN_SIG = types.int64(PROBLEM_FN, types.float64[::1], types.float64, types.float64[::1],
                           types.float64[::1], types.float64[::1])
FACTOR_SIG = types.boolean(types.int64, types.float64, types.float64[::1])
SOLVE_SIG = types.void(types.float64, types.float64[::1], types.float64[::1],
                       types.float64[::1])
JACOBIAN_FN = types.FunctionType(JACOBIAN_SIG)
FACTOR_FN = types.FunctionType(FACTOR_SIG)
SOLVE_FN = types.FunctionType(SOLVE_SIG)


@dataclass(frozen=True)
class LinearAlgebra:
    """How an implicit method solves its stage systems (I - c J) k = c r for one problem.

    An implicit method (RODAS4) needs, at every step, the Jacobian J of the
    right-hand side and solutions of (I - c J) k = c r, c = h gamma. A problem
    whose J has a structure the solution can exploit supplies these here; the
    integrator otherwise uses a dense default (finite-difference columns, LU).
    m is the size of the integrated state; ws is the problem's workspace.

    1. ``workspace_size(m) -> int`` (WORKSPACE_SIZE_SIG): the number of float64
       the three functions below need. The integrator allocates ws zeroed and
       starting on a 64-byte boundary, once per segment, and hands the same
       array to every call; nothing else touches it, so it may carry what
       jacobian computed to factor and solve. Carve arrays from it with
       ``workspace_view(ws, offset, shape)`` (a view without reshape's or
       slicing's run-time cost, these functions run several times a step; it
       borrows ws: use it within the call) at offsets rounded up by ``padded``
       (each array on its own cache line, as an allocation would be).
    2. ``jacobian(fun, p, t, y, f, ws) -> int`` (JACOBIAN_SIG): store J = df/dy
       at (t, y) in ws, given f = dy/dt there; return the number of evaluations
       of fun it used (counted in the segment's n_rhs). y and f are not to be
       changed (scratch copies belong in ws).
    3. ``factor(m, c, ws) -> bool`` (FACTOR_SIG): prepare solving with
       I - c J for the last J. Return False when that matrix is singular or not
       finite: the integrator then halves the step and factors again.
    4. ``solve(c, r, out, ws)`` (SOLVE_SIG): out = (I - c J)^-1 (c r) with the
       last factorisation (made with this c); r is not to be changed.
    5. The four are numba functions compiled with exactly these signatures
       (``njit(SIG, cache=True)``), so that they can be passed to the compiled
       loop as first-class function values.
    """

    workspace_size: Any
    jacobian: Any
    factor: Any
    solve: Any


@dataclass
class CompiledProblem:
    """A model's equations for the compiled integrators.

    What an implementer provides, and what it may assume:

    1. ``rhs(t, y, p, out)``: a numba function compiled with exactly
       PROBLEM_SIG (``njit(PROBLEM_SIG, cache=True)``), writing dy/dt into every
       element of ``out``. y and out are float64, C-contiguous, of the
       integrated state's size; y is not to be changed. The same holds for
       ``events`` and ``diverged`` below: all three are passed to the compiled
       loop as first-class function values.
    2. ``params``: a float64 C-contiguous vector passed unchanged as ``p`` to
       every call of every function of the problem and read by nothing else:
       the problem's parameters, and scratch space if it wants (the results of
       a call may depend only on t, y and the parameters).
    3. ``events(t, y, p, out)`` (optional; None: no events): out[k] = g_k(t, y)
       for k < len(event_names) (out has at least one element). A terminal event
       is located where g_k changes sign from one accepted step to the next, by
       Brent's method on the method's interpolant, and the segment stops there.
       ``event_names`` name the g_k; ``event_direction`` gives each one's
       default direction as scipy's (+1 rising, -1 falling, 0 both). Which
       events are terminal, and their directions, come from the Python events
       given to integrate_segment, matched by name: each must have a
       compiled counterpart here (else NotImplementedError).
    4. ``diverged(t, y, p, out)`` (optional; None: never): set out[0] > 0 when
       the state is beyond any physical size, out[0] < 0 when it is of physical
       size but has left the regime the model's equations describe (a
       compressed tether, say); out[0] is zeroed before the call. Checked after
       every accepted step: the segment ends "diverged" or (when the caller
       checks the regime, integrate_segment's ``regime``)
       "left_physical_regime". A non-finite state always counts as diverged.
    5. ``to_internal(y)`` / ``from_internal(z)`` (optional; None: the same):
       Python maps from the model's state to the integrated one and back,
       applied to the initial state, the outputs and the final state. rtol and
       atol then apply to the integrated state. With ``rows_from_internal``
       (optional; False) from_internal also maps a (k, n) array of k states at
       once, row for row as it maps each: the outputs are then mapped in one call.
    6. ``linear_algebra`` (optional; None: the integrator's dense default): the
       stage solves of an implicit method for this problem, see LinearAlgebra.
       Explicit methods do not use it.
    7. ``info``: anything the model wants to keep with the problem; the
       integrator does not read it.
    8. How a model offers it: integrate_segment(rhs, ..., method=<compiled>)
       accepts either a CompiledProblem as ``rhs``, or a bound method ``rhs``
       whose owner has ``compiled_problem(coordinates)`` returning one. The
       method's coordinates are "native" (the model's own state) or
       "cartesian" (an equivalent form the model maps to and from, rule 5);
       a model that cannot offer a problem (a control law without a compiled
       form, say) raises NotImplementedError, and the caller is told to use a
       scipy method. The problem is asked for again for every segment, so a
       model whose layout changes at an event offers that of its current one.
    9. ``failure(p, error)`` (optional; None: no explanation): why the problem
       could not go on. The driver calls it when a segment ends diverged (a
       non-finite state, a collapsed or failed step; error None) or when one of
       the compiled functions raised (error the exception), with the parameter
       vector as the functions left it (scratch included). It returns a
       segment.RhsFailure, and the segment ends "failed" with its message and
       status, the samples so far kept; or None: the ending stands (the
       exception is raised again).
    10. ``atol_floor`` (optional; None: none): a vector of at most the integrated
       state's size, the least absolute tolerance of each of its leading elements
       (the others have none). The driver integrates
       with max(atol, atol_floor): below the round-off an element's error
       estimate carries, a tighter atol only shrinks the steps, it cannot make the
       answer more accurate.
    11. ``second_order`` (optional; False): the integrated state is [q, u], m
       positions and their m rates, rhs writes [u, a] and a depends on t and q
       only. The methods for y'' = f(t, y) (RKN12-compiled, RKN4-compiled) need it.
    """

    rhs: Any  # numba dispatcher, signature PROBLEM_SIG
    params: np.ndarray
    events: Any = None
    event_names: tuple = ()
    event_direction: tuple = ()
    diverged: Any = None
    # maps between the model's state and the integrated one (None: the same)
    to_internal: Callable | None = None
    from_internal: Callable | None = None
    rows_from_internal: bool = False  # from_internal maps (k, n) rows at once (rule 5)
    info: dict = field(default_factory=dict)
    linear_algebra: LinearAlgebra | None = None
    failure: Callable | None = None  # (p, error) -> RhsFailure | None (rule 9)
    atol_floor: np.ndarray | None = None  # the least atol of each element (rule 10)
    second_order: bool = False  # [q, u] with a(t, q) (rule 11)
