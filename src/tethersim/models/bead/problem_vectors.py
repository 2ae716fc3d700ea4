"""The compiled entry points of the bead model's link-vector form, for the built-in laws
(the law dispatched on p[LAW]; problem_kernel.py holds the equations). A module of their
own: numba compiles them when a run in this form first imports it (integrate/
compile_cache.py reads which it needs)."""
from __future__ import annotations

from ...integrate.problem import PROBLEM_SIG
from ...integrate.jit import njit
from .problem_kernel import VECTORS, _bead_vectors_rhs, _beads_diverged, _beads_events


@njit(PROBLEM_SIG, cache=True)
def bead_vectors_rhs(t, w, p, dwdt):
    _bead_vectors_rhs(None, t, w, p, dwdt)


@njit(PROBLEM_SIG, cache=True)
def bead_vectors_events(t, w, p, out):
    _beads_events(None, t, w, p, out, VECTORS)


@njit(PROBLEM_SIG, cache=True)
def bead_vectors_diverged(t, w, p, out):
    _beads_diverged(None, t, w, p, out, VECTORS)
