"""integrate_segment: one trajectory segment, by the method named."""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .compiled import COMPILED_METHODS, integrate_compiled
from .scipy_loop import integrate_scipy
from .segment import Segment


def integrate_segment(rhs: Callable, t0: float, y0: np.ndarray, t_stop: float,
                      t_out: np.ndarray, events: Sequence = (), method: str = "DOP853",
                      rtol: float = 1e-8, atol=1e-9, diverged: Callable | None = None,
                      progress: Callable[[float], None] | None = None,
                      min_step: float = 1e-10, hook=None, resume: dict | None = None,
                      regime: Callable | None = None) -> Segment:
    """Integrate dy/dt = rhs(t, y) from t0 to t_stop, sampling at t_out.

    events: callables g(t, y) with ``terminal`` and ``direction`` attributes and a
    ``name``; the first terminal root ends the segment there. ``diverged(y)`` is
    checked after every step; a step size below ``min_step`` (relative to the
    time scale) also counts as divergence. ``regime(t, y)``, when given, is checked
    after every step too: None while the state is in the model's physical regime,
    else the sentence that ends the segment with status "left_physical_regime"
    (on the compiled methods the problem's divergence test decides, problem.py
    rule 4, and regime words it); without it neither path checks the regime.

    method "DOP853-compiled" runs the same Dormand-Prince 8(5,3) compiled, the
    time loop included, and "RODAS4-compiled" the implicit RODAS4, for models
    that offer compiled equations (compiled.py; the contract: problem.py); their
    "-cartesian" forms integrate the model's equivalent Cartesian form (rtol/atol
    then apply to bead positions and velocities), "DOP853-compiled-vectors" its link
    vectors (to each link's vector and rate); the others step scipy's OdeSolver
    (scipy_loop.py).

    hook (segment.SegmentHook): given the outputs as they come (the returned
    Segment leaves those out), and the integrator's state at the first step
    boundary that reaches hook.next_time; that state given back as ``resume``
    (with the same t0, t_out and the rest) continues the segment: bitwise on the
    compiled methods, by a restart on scipy's.
    """
    if method in COMPILED_METHODS:
        return integrate_compiled(rhs, t0, y0, t_stop, t_out, events, rtol, atol, diverged,
                                  progress, min_step, method=method, hook=hook,
                                  resume=resume, regime=regime)
    return integrate_scipy(rhs, t0, y0, t_stop, t_out, events, method, rtol, atol, diverged,
                           progress, min_step, hook=hook, resume=resume, regime=regime)
