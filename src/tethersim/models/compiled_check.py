"""One harness that checks a model's compiled problem against the model itself.

Before every integration on a compiled path, a model's problem.py builds its
CompiledProblem and hands it here with states to try and a comparison of its own
(the tolerances are the model's: they follow from what its two forms compute
differently). The harness evaluates, at each state: the right-hand side of both
forms (to the model's round-off bound), every event function of model.events()
(to round-off of the tether length), and the divergence test (the same verdict:
model.diverged, and model.left_regime for a state of physical size).
A disagreement is a RuntimeError naming the file to carry the change over to: the
compiled path then never integrates equations the model does not have.

A problem is built for every segment (after a bead removal, say), and what it computes
is set by its compiled functions and the model's code and settings, not by its current
state: a check that passed is not repeated in the process for the same kind of problem
(check_key: the model's class and equations, the compiled functions, the law, the
problem's switches and the model's settings that select branches), and any change of
these checks again.
"""
from __future__ import annotations

import enum
import math
from numbers import Integral, Real

import numpy as np

from ..integrate.segment import RhsFailure


def compiled_events(model, prob, y, t=0.0):
    """[(name, g of model.events(), compiled g)] at the model's state y, for the
    model's events now (y mapped into the problem's coordinates first)."""
    z = prob.to_internal(y) if prob.to_internal is not None else np.asarray(y, float)
    g = np.empty(len(prob.event_names))
    prob.events(t, np.ascontiguousarray(z, dtype=float), prob.params, g)
    return [(ev.name, float(ev(t, y)), float(g[prob.event_names.index(ev.name)]))
            for ev in model.events()]


def compiled_verdict(prob, y, t=0.0) -> float:
    """The compiled divergence test's output at the model's state y: > 0 diverged,
    < 0 left the physical regime, 0 neither (integrate/problem.py, rule 4)."""
    z = prob.to_internal(y) if prob.to_internal is not None else np.asarray(y, float)
    out = np.zeros(1)
    prob.diverged(t, np.ascontiguousarray(z, dtype=float), prob.params, out)
    return float(out[0])


def compiled_diverged(prob, y, t=0.0) -> bool:
    return compiled_verdict(prob, y, t) > 0.0


def check_compiled_problem(model, prob, states, compare, where: str, *, rtol: float,
                           check_diverged: bool = True):
    """Raise RuntimeError unless `prob` computes what `model` does at `states`.

    states: [(t, y)] of the model's state; compare(model, prob, y, t) ->
    (compiled, model, scale, floor): both right-hand sides in the problem's
    coordinates, the scale round-off is relative to and an absolute floor; they must
    agree to rtol * scale + floor. where: the file that holds the compiled form.
    A problem of a kind that passed in this process is not checked again (module doc).
    """
    key = check_key(model, prob, compare, where, rtol, check_diverged)
    if key is not None and key in _PASSED:
        return
    _check(model, prob, states, compare, where, rtol, check_diverged)
    if key is not None:
        _PASSED.add(key)


# the check_key of every problem that passed in this process
_PASSED: set = set()


def forget_checks() -> None:
    """Check every problem again, as if none had passed yet in this process."""
    _PASSED.clear()


def check_key(model, prob, compare, where, rtol, check_diverged):
    """What the check's outcome depends on, short of the problem's state and its
    numbers: the model's class and the functions of its equations, the compiled
    functions (and the law's), the problem's event names and integer switches, the
    model's settings as _setting classifies them, and the check itself. None when
    some part cannot be compared (the check then runs every time)."""
    cls = type(model)
    equations = tuple(_code(getattr(model, name, None)) for name in
                      ("rhs", "events", "diverged", "left_regime", "observables"))
    compiled = (prob.rhs, prob.events, prob.diverged, _code(prob.to_internal),
                _code(prob.from_internal), tuple(prob.event_names),
                tuple(prob.event_direction))
    info = tuple(sorted((k, _setting(v)) for k, v in (prob.info or {}).items()))
    try:
        key = (cls, equations, compiled, info, _setting(vars(model), depth=3),
               _code(compare), where, float(rtol), bool(check_diverged))
        hash(key)
    except TypeError:
        return None
    return key


def _code(fn):
    """A function's identity that survives rebuilding it: its code (and a bound
    method's owner class), or the object itself (a compiled function)."""
    if fn is None:
        return None
    owner = getattr(fn, "__self__", None)
    fn = getattr(fn, "__func__", fn)
    code = getattr(fn, "__code__", None)
    if code is None:
        return fn
    return (code, type(owner) if owner is not None else None)


def _setting(value, depth: int = 0):
    """The part of a setting that selects branches of the equations: flags, names,
    integers and types in full; a real number by its kind (nan, infinite, zero, its
    sign) and an array by its rank, so that a new length or chain gives the same key;
    objects by their class and attributes, `depth` levels down."""
    if value is None or isinstance(value, (bool, np.bool_, str, enum.Enum, type, Integral)):
        return value  # (an integer is a switch's code: an arc's, a reel method's)
    if isinstance(value, Real) and not isinstance(value, np.ndarray):
        v = float(value)
        if math.isnan(v):
            return "nan"
        return ("inf" if math.isinf(v) else "0" if v == 0 else "x") + ("-" if v < 0 else "+")
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.ndim)
    if hasattr(value, "py_func"):  # a compiled function
        return value
    if hasattr(value, "__code__") or callable(value) and not hasattr(value, "__dict__"):
        return _code(value)
    if depth <= 0:
        return type(value)
    if isinstance(value, dict):
        return tuple(sorted((str(k), _setting(v, depth - 1)) for k, v in value.items()))
    if isinstance(value, (tuple, list)):
        return (type(value), tuple(_setting(v, depth - 1) for v in value))
    if isinstance(value, (set, frozenset)):
        return (type(value), tuple(sorted(repr(_setting(v, depth - 1)) for v in value)))
    fields = getattr(value, "__dict__", None)
    if fields is None:
        slots = getattr(type(value), "__slots__", ())
        fields = {k: getattr(value, k) for k in slots if hasattr(value, k)}
    return (type(value), _setting(dict(fields), depth - 1))


def _check(model, prob, states, compare, where, rtol, check_diverged):
    name = type(model).__name__
    for t, y in states:
        try:
            got, ref, scale, floor = compare(model, prob, y, t)
        except RhsFailure:  # the model cannot be evaluated at this trial state (a control
            continue  # law outside its domain): the run meets it only if it gets there
        if np.shape(got) != np.shape(ref) or not np.all(np.abs(got - ref) <= rtol * scale + floor):
            raise RuntimeError(f"{where} disagrees with {name}.rhs: the model's equations "
                               "changed; carry the change over")
        for event, g_model, g in compiled_events(model, prob, y, t):
            if not abs(g - g_model) <= 1e-12 * max(model.max_length, abs(g_model)):
                raise RuntimeError(f"{where}: event {event!r} disagrees with {name}.events(); "
                                   "carry the change over")
        if not check_diverged:
            continue
        verdict = compiled_verdict(prob, y, t)
        if bool(model.diverged(y)) != (verdict > 0.0):
            raise RuntimeError(f"{where}: the divergence test disagrees with {name}.diverged")
        if not verdict > 0.0 and (model.left_regime(t, y) is not None) != (verdict < 0.0):
            raise RuntimeError(f"{where}: the regime test disagrees with {name}.left_regime")
