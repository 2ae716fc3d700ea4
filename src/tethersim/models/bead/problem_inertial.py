"""The compiled entry points of the bead model's inertial link-vector form (kernel_inertial.py),
for RKN12-compiled. The chain's reel is fixed, so its rest lengths and masses are written
into p once (problem.py), and p ends with INERTIAL_TAIL: scratch for the links' tension
factors (n), the reel variable s and the length l. A module of its own: numba compiles it
when a run in this form first imports it (integrate/compile_cache.py reads which it needs)."""
from __future__ import annotations

import math

from ...integrate.jit import njit
from ...integrate.problem import PROBLEM_SIG
from ...environment.compiled import force_block
from .kernel_inertial import hold_on_vertical, inertial_derivative_into, inertial_forces_into
from .problem_kernel import (DIVERGENCE, EA, FORCES, GRAVITY, N, OMEGA, ORBITING, SLACK,
                             _compression_tolerance, _events, _inv_mass, _rest, nonfinite,
                             size_verdict)

INERTIAL_TAIL = 2  # after the scratch: the fixed reel variable s, the length l


@njit(PROBLEM_SIG, cache=True)
def bead_inertial_rhs(t, z, p, dz):
    n = int(p[N])
    end = p.size - INERTIAL_TAIL
    orbiting = p[ORBITING] != 0.0
    omega = p[OMEGA] if orbiting else 0.0  # the frame's rate (the simplified one's: none)
    inertial_derivative_into(z, n, _rest(p, n), _inv_mass(p, n), p[EA], omega,
                             p[SLACK] != 0.0, p[end - n:end], dz)
    if p[FORCES] != 0.0 and n > 0:
        inertial_forces_into(t, z, n, _rest(p, n), _inv_mass(p, n), force_block(p, FORCES),
                             omega, dz)
    if not orbiting and n > 0:
        hold_on_vertical(dz, n, p[GRAVITY])


@njit(PROBLEM_SIG, cache=True)
def bead_inertial_events(t, z, p, out):
    """The events of the fixed reel (problem_kernel._events): constants, never crossed."""
    k = p.size - INERTIAL_TAIL
    _events(p[k], p[k + 1], p, out)


@njit(PROBLEM_SIG, cache=True)
def bead_inertial_diverged(t, z, p, out):
    """problem_kernel._beads_diverged on the links' vectors (their lengths do not depend
    on the axes): a link beyond the divergence length diverged, a compressed one (a
    taut chain) out of the regime; no exit from the loops, so that they vectorise."""
    n = int(p[N])
    out[0] = 0.0
    if nonfinite(z):
        out[0] = 1.0
        return
    check = p[SLACK] == 0.0
    tol = _compression_tolerance(p, p[p.size - 1])
    rest = _rest(p, n)
    lim2 = p[DIVERGENCE] ** 2
    far = False
    compressed = False
    for j in range(n):
        s = z[j] * z[j] + z[n + j] * z[n + j] + z[2 * n + j] * z[2 * n + j]
        far |= s > lim2
        compressed |= math.sqrt(s) - rest[j] < -tol
    out[0] = size_verdict(far, compressed, check)
