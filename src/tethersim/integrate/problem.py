"""What a model provides to run on the compiled integrators: the CompiledProblem contract.

The compiled methods (integrate_segment's "DOP853-compiled" and the
"-cartesian" forms) run the whole time loop in numba. A model takes part by
handing over its equations as compiled functions of the fixed signatures below,
passed to the loop as first-class function values: the loop is compiled once,
cached on disk, and serves every model. This module holds only these
types; a model imports them and nothing else from tethersim.integrate.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numba import types

# fun(t, y, p, out): the signature of a problem's rhs, events and diverged
PROBLEM_SIG = types.void(types.float64, types.float64[::1], types.float64[::1],
                         types.float64[::1])
PROBLEM_FN = types.FunctionType(PROBLEM_SIG)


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
       the state is beyond any physical size (out[0] is zeroed before the call);
       checked after every accepted step. A non-finite state always counts as
       diverged.
    5. ``to_internal(y)`` / ``from_internal(z)`` (optional; None: the same):
       Python maps from the model's state to the integrated one and back,
       applied to the initial state, the outputs and the final state. rtol and
       atol then apply to the integrated state.
    6. ``info``: anything the model wants to keep with the problem; the
       integrator does not read it.
    7. How a model offers it: integrate_segment(rhs, ..., method=<compiled>)
       accepts either a CompiledProblem as ``rhs``, or a bound method ``rhs``
       whose owner has ``compiled_problem(coordinates)`` returning one. The
       method's coordinates are "native" (the model's own state) or
       "cartesian" (an equivalent form the model maps to and from, rule 5);
       a model that cannot offer a problem (a control law without a compiled
       form, say) raises NotImplementedError, and the caller is told to use a
       scipy method. The problem is asked for again for every segment, so a
       model whose layout changes at an event offers that of its current one.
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
    info: dict = field(default_factory=dict)
