"""The bead model's compiled equations, for integrate_segment(method="DOP853-compiled").

compiled_rhs_parts(model) gathers the plain arrays and numbers the kernel needs;
compiled_problem(model) packs them into the parameter vector of the compiled
right-hand side `bead_rhs` (the kernel plus the state packing of model.py:
y = [alpha, beta, L, alpha', beta', L', reel]) and checks it against
BeadModel.rhs before any integration, so a change of the model's equations that
is not carried over here fails loudly instead of integrating something else.

Supported now: constant length (no control law). The parameter vector already
has the reel: REEL_MODE = 1 makes the last link's rest length l_N + b and bead
N's mass rho (l_{N-1}/2 + l_N + b) follow the state's b, with b' = REEL_RATE; a
length-rate law becomes a compiled function writing REEL_RATE (or computing b'
from the state) when retrieval is carried over.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ...integrate.compiled import CompiledProblem
from ...integrate.dop853_compiled import PROBLEM_SIG
from .kernel import state_derivative_into

# parameter vector layout
N, EA, OMEGA, GRAVITY, ORBITING, SLACK, REEL_MODE, REEL_RATE, RHO, M_SUB, DIVERGENCE = range(11)
HEADER = 16  # then rest (n), inv_mass (n + 1), segment (n)


@dataclass(frozen=True)
class BeadParts:
    n: int
    rest: np.ndarray  # (n,) rest length of each link (the N-th includes b)
    inv_mass: np.ndarray  # (n + 1,) 1/m_i, 0 for the point O
    segment: np.ndarray  # (n,) spring rest lengths l_i (without b)
    axial_stiffness: float
    omega: float
    gravity: float
    orbiting: bool
    slack: bool
    tether_density: float
    subsatellite_mass: float
    divergence_length: float


def compiled_rhs_parts(model) -> BeadParts:
    """The arrays the kernel needs, at the model's initial reel state.

    Raises NotImplementedError for what the compiled path does not carry yet.
    """
    if model.control.mode != "none":
        raise NotImplementedError("DOP853-compiled: bead model with a control law "
                                  "(changing length) not supported yet; use 'DOP853'")
    y0 = model.initial_state()
    n = model.n_beads
    reel = float(y0[6 * n])
    layout = getattr(model, "_layout", None)
    if layout is not None:  # the model's own map from reel state to rest lengths/masses
        rest, inv_mass = layout(reel)[:2]
    else:
        rest, inv_mass = model.chain.rest_lengths(reel), model.chain.inverse_masses(reel)
    system = model.system
    return BeadParts(n, np.asarray(rest, float), np.asarray(inv_mass, float),
                     np.asarray(model.chain.segment, float), float(system.axial_stiffness),
                     float(system.omega), float(system.gravity), system.kind == "orbiting",
                     bool(model.slack), float(system.tether_density),
                     float(system.subsatellite_mass), float(model.divergence_length))


def pack_params(parts: BeadParts, reel_mode: int = 0, reel_rate: float = 0.0) -> np.ndarray:
    n = parts.n
    p = np.zeros(HEADER + 3 * n + 1)
    p[[N, EA, OMEGA, GRAVITY, ORBITING, SLACK, REEL_MODE, REEL_RATE, RHO, M_SUB,
       DIVERGENCE]] = [n, parts.axial_stiffness, parts.omega, parts.gravity, parts.orbiting,
                       parts.slack, reel_mode, reel_rate, parts.tether_density,
                       parts.subsatellite_mass, parts.divergence_length]
    p[HEADER:HEADER + n] = parts.rest
    p[HEADER + n:HEADER + 2 * n + 1] = parts.inv_mass
    p[HEADER + 2 * n + 1:] = parts.segment
    return p


@njit(PROBLEM_SIG, cache=True)
def bead_rhs(t, y, p, dydt):
    """dy/dt of the bead model's state; p from pack_params.

    With REEL_MODE = 1 the last rest length and inverse mass in p are rewritten
    from the state's b at each call (p doubles as their scratch space).
    """
    n = int(p[N])
    rest = p[HEADER:HEADER + n]
    inv_mass = p[HEADER + n:HEADER + 2 * n + 1]
    rate = 0.0
    if p[REEL_MODE] == 1.0:
        seg = p[HEADER + 2 * n + 1:HEADER + 3 * n + 1]
        b = y[6 * n]
        rest[n - 1] = seg[n - 1] + b
        rho = p[RHO]
        if n == 1:
            m_last = p[M_SUB] + rho * (seg[0] + b)
        else:
            m_last = rho * (0.5 * seg[n - 2] + seg[n - 1] + b)
        inv_mass[n - 1] = 1.0 / m_last
        rate = p[REEL_RATE]
    state_derivative_into(y, n, rest, inv_mass, p[EA], p[OMEGA], p[GRAVITY],
                          p[ORBITING] != 0.0, p[SLACK] != 0.0, dydt)
    dydt[6 * n] = rate


@njit(PROBLEM_SIG, cache=True)
def bead_diverged(t, y, p, out):
    """BeadModel.diverged: a non-finite state or a link longer than DIVERGENCE."""
    n = int(p[N])
    out[0] = 0.0
    lim = p[DIVERGENCE]
    for i in range(y.size):
        if not np.isfinite(y[i]):
            out[0] = 1.0
            return
    for i in range(2 * n, 3 * n):
        if abs(y[i]) > lim:
            out[0] = 1.0
            return


def compiled_problem(model, check: bool = True) -> CompiledProblem:
    """The model's equations as a CompiledProblem (constant length for now)."""
    parts = compiled_rhs_parts(model)
    prob = CompiledProblem(bead_rhs, pack_params(parts), diverged=bead_diverged,
                           info={"parts": parts})
    if check:
        check_against_model(model, prob)
    return prob


def check_against_model(model, prob: CompiledProblem, rtol: float = 1e-12):
    """bead_rhs == model.rhs at the initial state and at a perturbed one.

    Both run the same kernel, so they agree to round-off (bitwise, in practice);
    the check only guards against the two drifting apart.
    """
    y0 = model.initial_state()
    n = model.n_beads
    rng = np.random.default_rng(0)
    y1 = y0.copy()
    y1[3 * n:6 * n] += 1e-3 * rng.standard_normal(3 * n)
    for y in (y0, y1):
        ref = np.asarray(model.rhs(0.0, y), float)
        got = np.empty_like(y)
        prob.rhs(0.0, np.ascontiguousarray(y, dtype=float), prob.params, got)
        tol = rtol * np.max(np.abs(ref)) + 1e-300
        if ref.shape != got.shape or not np.all(np.abs(got - ref) <= tol):
            raise RuntimeError("models/bead/compiled.py disagrees with BeadModel.rhs: the "
                               "model's equations changed; carry the change over")
