"""The Python driver of the compiled methods (integrate_segment's "*-compiled*").

A model offers its equations as a `CompiledProblem` (problem.py, whose
docstring is the contract), found from the `rhs` given to integrate_segment by
`compiled_problem_for`: `rhs` is itself a CompiledProblem, or a bound method
whose owner has `compiled_problem(coordinates)`. Otherwise, or when the model
cannot offer one (a control law without a compiled form, say), a
NotImplementedError says so: use method "DOP853". The problem is built on every
call, i.e. for every segment: a model whose layout changes at an event (the
bead chain) offers the equations of its current layout.

A segment that ends diverged, or whose compiled functions raise, is explained
by the problem's `failure` hook when it has one (problem.py, rule 9): the
segment then ends "failed" with the samples so far (a control law's nan or
exception, say).

The time loop is loop.advance, with the method's step (dop853.py, rodas4.py).
The Python side runs only between chunks of steps (progress, Ctrl-C: the only
place that polls interrupt.requested(), a checkpoint hook) and at the end of the
segment. The outputs are filled a window of OUTPUT_WINDOW rows at a time
(loop.advance undoes the step that would pass the window's end, and takes it
again with the next window: the same step). A hook (segment.SegmentHook) gets
the outputs after every chunk, and when a checkpoint is due the loop's whole
state (a dict of arrays: the integrated y, f, [t, h, t_event, t_pause,
t_next_out], the counters, the event values, the method's and the linear
algebra's workspaces, the parameter vector): given back as `resume`, with the
same t0 and t_out, the segment continues bitwise as if it had never stopped. numba
and the compiled loop are imported on first use, so the scipy methods do not
pay for them.
"""
from __future__ import annotations

import importlib
from typing import Callable, Sequence

import numpy as np

from . import interrupt
from .segment import Segment
from .status import SegmentStatus, Status

# method name -> (coordinates the model integrates in: "native" (its own state),
# "cartesian", "vectors" or "inertial" (equivalent forms the model maps to and from its
# state: the bead chain's bead positions, its link vectors, its link vectors in
# inertial axes), module of the method's Stepper)
COMPILED_METHODS = {"DOP853-compiled": ("native", "dop853"),
                    "DOP853-compiled-cartesian": ("cartesian", "dop853"),
                    "DOP853-compiled-vectors": ("vectors", "dop853"),
                    "RODAS4-compiled": ("native", "rodas4"),
                    "RODAS4-compiled-cartesian": ("cartesian", "rodas4"),
                    "RKN12-compiled": ("inertial", "rkn12"),
                    "RKN4-compiled": ("inertial", "rkn4")}
# the methods for y'' = f(t, y) only: a problem of CompiledProblem.second_order form
SECOND_ORDER_METHODS = ("RKN12-compiled", "RKN4-compiled")



def dop853_method(coordinates: str) -> str:
    """The compiled DOP853 method that integrates in `coordinates`."""
    return next(m for m, (c, step) in COMPILED_METHODS.items()
                if c == coordinates and step == "dop853")


# at rtol >= LOOSE_RTOL the low-order pair: where so little accuracy is asked of a stiff
# chain its step is set by the stability of the fastest axial mode, and RKN4 goes 2.3x
# as far as RKN12 per evaluation, at 1/6 of the stage sums (integrate/rkn4.py)
LOOSE_RTOL = 1e-3


def second_order_method(coordinates: str, rtol: float) -> str:
    """The compiled method for y'' = f(t, y) that integrates in `coordinates` at rtol:
    RKN4 from LOOSE_RTOL up, RKN12 below."""
    name = "RKN4-compiled" if rtol >= LOOSE_RTOL else "RKN12-compiled"
    if COMPILED_METHODS[name][0] != coordinates:
        raise ValueError(f"no method for y'' = f(t, y) integrates in {coordinates!r}")
    return name


# output rows held at once: a window the loop fills, emptied between chunks (to the
# hook, when there is one: a long run's outputs then never stand whole in memory)
OUTPUT_WINDOW = 4096

# how a compiled run ends -> the segment's status and message (at t = the end time)
ENDINGS = {Status.COMPLETED: (SegmentStatus.COMPLETED, ""),
           Status.EVENT: (SegmentStatus.EVENT, ""),
           Status.DIVERGED: (SegmentStatus.DIVERGED, "state diverged at t = {t:.6g} s"),
           Status.COLLAPSED: (SegmentStatus.DIVERGED, "step size collapsed at t = {t:.6g} s"),
           Status.FAILED: (SegmentStatus.DIVERGED,
                           "integrator failed at t = {t:.6g} s: required step size is less "
                           "than spacing between numbers."),
           Status.INTERRUPTED: (SegmentStatus.INTERRUPTED, "interrupted at t = {t:.6g} s"),
           Status.LEFT_REGIME: (SegmentStatus.LEFT_REGIME,
                                "the state left the model's physical regime at t = {t:.6g} s")}


def compiled_problem_for(rhs, coordinates: str = "native"):
    """The CompiledProblem `rhs` stands for (module doc); NotImplementedError if none."""
    from .problem import CompiledProblem

    if isinstance(rhs, CompiledProblem):
        return rhs
    owner = getattr(rhs, "__self__", None)
    if owner is not None and callable(getattr(owner, "compiled_problem", None)):
        return owner.compiled_problem(coordinates)
    raise NotImplementedError(
        "method 'DOP853-compiled' needs a model that offers compiled equations "
        f"(got {rhs!r}); use method 'DOP853'")


def integrate_compiled(rhs, t0: float, y0, t_stop: float, t_out, events: Sequence = (),
                       rtol: float = 1e-8, atol=1e-9, diverged: Callable | None = None,
                       progress: Callable[[float], None] | None = None,
                       min_step: float = 1e-10, chunk_work: int = 500_000,
                       method: str = "DOP853-compiled", hook=None,
                       resume: dict | None = None,
                       regime: Callable | None = None) -> Segment:
    """integrate_segment's contract, run by a compiled method (see module doc).

    The Python `events` must all have compiled counterparts of the same name in
    the problem (their terminal/direction attributes are taken from here);
    `diverged` is the Python form of the problem's compiled divergence test and
    is checked again between chunks, as is `regime(t, y)` (the Python form of its
    regime verdict: None, or the sentence the segment ends with); without `regime`
    the problem's regime verdict is not acted on. chunk_work / n is the step budget of one
    compiled call (about 0.05 s of work). With a problem in other coordinates
    (the "-cartesian" methods), rtol/atol apply to those; states in and out are
    the model's. hook and resume: the module doc (segment.py: SegmentHook); the
    returned Segment holds only the outputs not yet handed to a hook.
    """
    from . import loop  # numba: imported only when used
    from .dense_linalg import DENSE
    from .workspace import aligned_zeros

    coordinates, module = COMPILED_METHODS[method]
    stepper = importlib.import_module(f"{__package__}.{module}").STEPPER
    prob = compiled_problem_for(rhs, coordinates)
    if method in SECOND_ORDER_METHODS and not prob.second_order:
        raise NotImplementedError(f"{method} needs accelerations that do not depend on the "
                                  "velocities (CompiledProblem.second_order)")
    ev_fun = prob.events if prob.events is not None else loop.no_events
    div_fun = prob.diverged if prob.diverged is not None else loop.never_diverged
    # an explicit method never calls the linear algebra (the default fills the slots)
    la = prob.linear_algebra or DENSE
    to_model = prob.from_internal or (lambda z: z.copy())
    if prob.from_internal is not None and prob.rows_from_internal:
        def to_model_rows(rows):  # one call for the window (problem.py, rule 5)
            return list(to_model(rows)) if len(rows) else []
    else:
        def to_model_rows(rows):
            return [to_model(row) for row in rows]
    if resume is not None:
        y = np.array(resume["y"], dtype=np.float64)
    else:
        y = np.array(prob.to_internal(y0) if prob.to_internal else y0, dtype=np.float64)
    n = y.size
    if not t_stop > t0:
        raise ValueError(f"{method} integrates forward only (t_stop > t0)")
    names = list(prob.event_names)
    n_ev = len(names)
    active = np.zeros(n_ev, dtype=np.int64)
    direction = np.asarray(prob.event_direction, dtype=np.float64).reshape(n_ev)
    for ev in events:
        name = getattr(ev, "name", None)
        if name not in names:
            raise NotImplementedError(
                f"event {name!r} has no compiled form in this model; use method 'DOP853'")
        k = names.index(name)
        active[k] = 1 if getattr(ev, "terminal", True) else 0
        direction[k] = float(getattr(ev, "direction", 0.0))
    atol_v = np.broadcast_to(np.asarray(atol, dtype=np.float64), (n,)).copy()
    if prob.atol_floor is not None:  # (problem.py, rule 10)
        lead = atol_v[:prob.atol_floor.size]
        np.maximum(lead, prob.atol_floor, out=lead)
    t_out = np.asarray(t_out, dtype=np.float64)
    t_out = np.ascontiguousarray(t_out[(t_out >= t0) & (t_out <= t_stop)])
    # the outputs are filled a window of at most OUTPUT_WINDOW rows at a time
    y_out = np.empty((min(t_out.size, OUTPUT_WINDOW), n))
    p = prob.params
    ws = aligned_zeros(stepper.workspace_size(n))
    la_ws = aligned_zeros(la.workspace_size(n) if stepper.implicit else 0)
    t_pause = hook.next_time if hook is not None else np.inf
    if resume is not None:
        f, fstate, istate, g_prev = _restored(resume, p, ws, la_ws, n, n_ev, method)
        base = int(istate[loop.I_K_OUT])  # outputs before it were handed to the hook
        fstate[loop.F_T_PAUSE] = t_pause
    else:
        f = np.empty(n)
        prob.rhs(t0, y, p, f)
        g_prev = np.zeros(max(n_ev, 1))
        if n_ev:
            ev_fun(t0, y, p, g_prev)
        g_prev = g_prev[:n_ev].copy() if n_ev else np.zeros(0)
        h0 = stepper.initial_step(prob.rhs, p, t0, y, f, t_stop, rtol, atol_v)
        fstate = np.array([t0, h0, np.nan, t_pause, np.inf])
        istate = np.array([0, 0, 2, -1], dtype=np.int64)  # 2 evaluations: f0 and initial_step
        base = 0
        if t_out.size and t_out[0] == t0:
            y_out[0] = y
            istate[loop.I_K_OUT] = 1
    istate[loop.I_K_OUT] -= base  # the index in the window
    work_g = np.zeros(max(n_ev, 1))
    got_t, got_y = [], []  # outputs moved out of the window and not handed to the hook
    last_out = None  # (t, y) of the last output handed to the hook

    def window():
        """The outputs from `base` on that the window holds."""
        last = base + y_out.shape[0]
        fstate[loop.F_T_NEXT_OUT] = t_out[last] if last < t_out.size else np.inf
        return t_out[base:last]

    def take():
        """Move the window's filled rows out (to the hook, when there is one)."""
        nonlocal base, t_win, last_out
        k = int(istate[loop.I_K_OUT])
        if k == 0 or (hook is None and k < t_win.size):
            return
        ts, ys = t_win[:k].copy(), to_model_rows(y_out[:k])
        if hook is not None:
            hook.outputs(ts, ys)
            last_out = (float(ts[-1]), ys[-1])
        else:
            got_t.append(ts)
            got_y.extend(ys)
        base += k
        istate[loop.I_K_OUT] = 0
        t_win = window()

    def collected():
        """The outputs not handed to a hook: those moved out, then the window's filled rows."""
        k = int(istate[loop.I_K_OUT])
        ts = np.concatenate(got_t + [t_win[:k]]) if got_t else t_win[:k].copy()
        return ts, got_y + to_model_rows(y_out[:k])

    t_win = window()
    budget = max(16, int(chunk_work) // max(n, 1))
    status = Status.RUNNING
    try:
        while status == Status.RUNNING:
            try:
                status = Status(loop.advance(
                    stepper.step, stepper.dense, stepper.evaluate, stepper.dense_rows,
                    prob.rhs, ev_fun, div_fun,
                    la.jacobian, la.factor, la.solve, p, y, f, fstate, float(t_stop), t_win,
                    y_out[:t_win.size], float(rtol), atol_v, direction, active, g_prev,
                    work_g, istate, budget, float(min_step), ws, la_ws, regime is not None))
            except Exception as err:  # a compiled function raised: the problem may say why
                failure = prob.failure(p, err) if prob.failure is not None else None
                if failure is None:
                    raise
                return _failed(failure, t0, y0, *collected(), istate, method, last_out)
            if status == Status.RUNNING and diverged is not None and diverged(to_model(y)):
                status = Status.DIVERGED
            if status == Status.RUNNING and regime is not None and \
                    regime(float(fstate[loop.F_T]), to_model(y)) is not None:
                status = Status.LEFT_REGIME
            if status == Status.RUNNING and interrupt.requested():
                status = Status.INTERRUPTED
            if status == Status.RUNNING:
                take()
            if status == Status.RUNNING and hook is not None and fstate[loop.F_T] >= t_pause:
                saved = istate.copy()
                saved[loop.I_K_OUT] = base  # every output before it handed over
                hook.save({"kind": "compiled", "method": method, "y": y.copy(), "f": f.copy(),
                           "fstate": fstate.copy(), "istate": saved, "g_prev": g_prev.copy(),
                           "ws": ws.copy(), "la_ws": la_ws.copy(), "params": p.copy()})
                t_pause = fstate[loop.F_T_PAUSE] = hook.next_time
            if progress is not None:
                progress(float(fstate[loop.F_T]))
    except KeyboardInterrupt:
        status = Status.INTERRUPTED
    t_end = float(fstate[loop.F_T])
    k = int(istate[loop.I_K_OUT])
    if status in (Status.DIVERGED, Status.COLLAPSED, Status.FAILED) and prob.failure is not None:
        failure = prob.failure(p, None)
        if failure is not None:
            return _failed(failure, t0, y0, *collected(), istate, method, last_out)
    ts, ys = collected()
    steps, nfev = int(istate[loop.I_STEPS]), int(istate[loop.I_NFEV])
    state, message = ENDINGS[status]
    message = message.format(t=t_end)
    y_end = to_model(y)
    if status == Status.LEFT_REGIME and regime is not None:
        message = regime(t_end, y_end) or message  # what left the regime, where
    event = names[int(istate[loop.I_EVENT])] if status == Status.EVENT else None
    return Segment(ts, ys, t_end, y_end, state, event, message, steps, nfev,
                   {"method": method})


def _failed(failure, t0, y0, ts, ys, istate, method, last_out=None) -> Segment:
    """The segment up to the last output the loop filled, ended by an RhsFailure (the
    state of the last accepted step may be part-way through a chunk: the last output
    stands for it, or the last one handed to a hook)."""
    from . import loop
    if len(ys):
        t_end, y_end = float(ts[-1]), ys[-1]
    elif last_out is not None:
        t_end, y_end = last_out
    else:
        t_end, y_end = t0, np.asarray(y0, float)
    return Segment(ts, ys, t_end, y_end, SegmentStatus.FAILED, None, str(failure),
                   int(istate[loop.I_STEPS]), int(istate[loop.I_NFEV]),
                   {"method": method, "status": failure.status, "failure_time": failure.t})


def _restored(state, p, ws, la_ws, n, n_ev, method):
    """The loop's arrays from a hook's state (the module doc); ValueError when they do
    not fit this problem (another layout, method or model)."""
    if state.get("kind") != "compiled" or state.get("method") != method:
        raise ValueError(f"the saved integrator state is not of method {method!r}")
    sizes = {"f": n, "params": p.size, "ws": ws.size, "la_ws": la_ws.size, "g_prev": n_ev,
             "fstate": 5, "istate": 4}
    for key, size in sizes.items():
        if np.asarray(state[key]).size != size:
            raise ValueError(f"the saved integrator state does not fit the problem ({key})")
    p[:] = state["params"]  # in place: the problem's own functions may hold views of p
    ws[:] = state["ws"]
    la_ws[:] = state["la_ws"]
    return (np.array(state["f"], dtype=np.float64), np.array(state["fstate"], dtype=np.float64),
            np.array(state["istate"], dtype=np.int64),
            np.array(state["g_prev"], dtype=np.float64))
