"""The compiled entry points of the bead model's Cartesian form, for the built-in laws (the
law dispatched on p[LAW]; problem_kernel.py holds the equations). A module of their
own: numba compiles them when a run in this form first imports it, so a run does not
wait for the other form's (integrate/compile_cache.py reads which it needs)."""
from __future__ import annotations

from ...integrate.problem import PROBLEM_SIG
from ...integrate.jit import njit
from .problem_kernel import _bead_cartesian_rhs, _beads_diverged, _beads_events


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_rhs(t, z, p, dzdt):
    _bead_cartesian_rhs(None, t, z, p, dzdt)


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_events(t, z, p, out):
    _beads_events(None, t, z, p, out, True)


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_diverged(t, z, p, out):
    _beads_diverged(None, t, z, p, out, True)
