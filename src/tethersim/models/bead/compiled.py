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
from .kinematics import bead_positions, cartesian_to_links, links_to_cartesian, positions_to_links
from .kernel import cartesian_derivative_into, state_derivative_into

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


@njit(cache=True)
def _reel(y, p, n):
    """b' and, with REEL_MODE = 1, the last rest length and inverse mass in p
    rewritten from the state's b (p doubles as their scratch space)."""
    if p[REEL_MODE] != 1.0:
        return 0.0
    rest = p[HEADER:HEADER + n]
    inv_mass = p[HEADER + n:HEADER + 2 * n + 1]
    seg = p[HEADER + 2 * n + 1:HEADER + 3 * n + 1]
    b = y[6 * n]
    rest[n - 1] = seg[n - 1] + b
    rho = p[RHO]
    if n == 1:
        m_last = p[M_SUB] + rho * (seg[0] + b)
    else:
        m_last = rho * (0.5 * seg[n - 2] + seg[n - 1] + b)
    inv_mass[n - 1] = 1.0 / m_last
    return p[REEL_RATE]


@njit(PROBLEM_SIG, cache=True)
def bead_rhs(t, y, p, dydt):
    """dy/dt of the bead model's state (link coordinates); p from pack_params."""
    n = int(p[N])
    rate = _reel(y, p, n)
    state_derivative_into(y, n, p[HEADER:HEADER + n], p[HEADER + n:HEADER + 2 * n + 1],
                          p[EA], p[OMEGA], p[GRAVITY], p[ORBITING] != 0.0, p[SLACK] != 0.0,
                          dydt)
    dydt[6 * n] = rate


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_rhs(t, z, p, dzdt):
    """dz/dt of the same chain in Cartesian beads z = [R, R', b] (kernel.py)."""
    n = int(p[N])
    rate = _reel(z, p, n)
    cartesian_derivative_into(z, n, p[HEADER:HEADER + n], p[HEADER + n:HEADER + 2 * n + 1],
                              p[EA], p[OMEGA], p[GRAVITY], p[ORBITING] != 0.0,
                              p[SLACK] != 0.0, dzdt)
    dzdt[6 * n] = rate


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_diverged(t, z, p, out):
    """bead_diverged for the Cartesian form: a link longer than DIVERGENCE."""
    n = int(p[N])
    out[0] = 0.0
    for i in range(z.size):
        if not np.isfinite(z[i]):
            out[0] = 1.0
            return
    lim2 = p[DIVERGENCE] ** 2
    for j in range(n):
        s = 0.0
        for c in range(3):
            d = z[3 * j + c] - (z[3 * j + 3 + c] if j + 1 < n else 0.0)
            s += d * d
        if s > lim2:
            out[0] = 1.0
            return


def links_to_beads(y, n):
    """Model state [alpha, beta, L, rates, b] -> Cartesian [R, R', b]."""
    q = y[:6 * n].reshape(6, n)
    r, dr = links_to_cartesian(*q)
    return np.concatenate([bead_positions(r).ravel(), bead_positions(dr).ravel(), y[6 * n:]])


def link_rates_to_beads(y, ydot, n):
    """d/dt of links_to_beads(y) given the model's ydot: [R', R'', b'].

    r = L e(alpha, beta): r'' = L'' e + 2 L' (a' e_a + b' e_b)
    + L (a'' e_a + b'' e_b + a'^2 e_aa + 2 a' b' e_ab + b'^2 e_bb), with
    e_aa = (0, -ca cb, -sa cb), e_ab = (0, sa sb, -ca sb), e_bb = -e (rhs.py).
    """
    alpha, beta, length, da, db, dl = y[:6 * n].reshape(6, n)
    dda, ddb, ddl = ydot[3 * n:6 * n].reshape(3, n)
    r, dr = links_to_cartesian(alpha, beta, length, da, db, dl)
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    e = np.stack([-sb, ca * cb, sa * cb], axis=1)
    e_a = np.stack([0 * ca, -sa * cb, ca * cb], axis=1)
    e_b = np.stack([-cb, -ca * sb, -sa * sb], axis=1)
    e_aa = np.stack([0 * ca, -ca * cb, -sa * cb], axis=1)
    e_ab = np.stack([0 * ca, sa * sb, -ca * sb], axis=1)
    col = lambda v: v[:, None]  # noqa: E731
    ddr = (col(ddl) * e + 2 * col(dl) * (col(da) * e_a + col(db) * e_b)
           + col(length) * (col(dda) * e_a + col(ddb) * e_b + col(da * da) * e_aa
                            + col(2 * da * db) * e_ab - col(db * db) * e))
    return np.concatenate([bead_positions(dr).ravel(), bead_positions(ddr).ravel(),
                           ydot[6 * n:]])


def beads_to_links(z, n):
    """Inverse of links_to_beads (alpha in (-pi, pi], as kinematics.cartesian_to_links)."""
    pos, vel = z[:3 * n].reshape(n, 3), z[3 * n:6 * n].reshape(n, 3)
    r, dr = positions_to_links(pos, vel)
    return np.concatenate([*cartesian_to_links(r, dr), z[6 * n:]])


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


def compiled_problem(model, coordinates: str = "native", check: bool = True) -> CompiledProblem:
    """The model's equations as a CompiledProblem (constant length for now).

    coordinates "native": the model's link state; "cartesian": bead positions and
    velocities, mapped from/to the model's state at the segment's ends and outputs.
    """
    parts = compiled_rhs_parts(model)
    if coordinates == "native":
        prob = CompiledProblem(bead_rhs, pack_params(parts), diverged=bead_diverged,
                               info={"parts": parts})
    elif coordinates == "cartesian":
        n = parts.n
        prob = CompiledProblem(bead_cartesian_rhs, pack_params(parts),
                               diverged=bead_cartesian_diverged,
                               to_internal=lambda y: links_to_beads(np.asarray(y, float), n),
                               from_internal=lambda z: beads_to_links(z, n),
                               info={"parts": parts})
    else:
        raise ValueError(f"unknown coordinates {coordinates!r}")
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
        if prob.to_internal is not None:
            # the model's rates mapped exactly to bead velocities and accelerations;
            # summing N link accelerations to bead ones costs ~ N eps in round-off
            # a bead's acceleration is a sum of tension terms T/m that nearly cancel:
            # compare on the scale of those terms
            parts = prob.info["parts"]
            tension = parts.axial_stiffness * np.abs(y[2 * n:3 * n] - parts.rest) / parts.rest
            terms = 2 * np.max(tension) * np.max(parts.inv_mass)
            ref = link_rates_to_beads(y, ref, n)
            y = prob.to_internal(y)
            tol = max(rtol, 4 * n * np.finfo(float).eps) * (np.max(np.abs(ref)) + terms)
        else:
            tol = rtol * np.max(np.abs(ref)) + 1e-300
        got = np.empty_like(y)
        prob.rhs(0.0, np.ascontiguousarray(y, dtype=float), prob.params, got)
        if ref.shape != got.shape or not np.all(np.abs(got - ref) <= tol):
            raise RuntimeError("models/bead/compiled.py disagrees with BeadModel.rhs: the "
                               "model's equations changed; carry the change over")
