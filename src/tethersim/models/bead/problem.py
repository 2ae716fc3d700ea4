"""The bead model's compiled equations, for integrate_segment(method="DOP853-compiled").

compiled_problem(model) packs the model's current layout (chain, reel method,
control law, holding) into the parameter vector of the compiled right-hand side
(problem_kernel.py: the kernel plus the reel of model.py) and checks it against
BeadModel.rhs before any integration, so a change of the model's equations that
is not carried over here fails loudly instead of integrating something else.

Every mode of BeadModel is carried: no law; a length-rate law (the last state
element s = b or l, s' = l'); a tension law (rest_N = L_N EA / (EA + T) by the
model's 3-pass fixed point, the last element the lagged reel rate); a law that
holds l_f; the anchor and variable_mass methods. The events bead_removal,
bead_addition and final_length have compiled forms (EVENT_NAMES); the
integrator stops exactly at them, the simulation applies model.on_event in
Python and builds the problem again for the new layout.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from ...control import compiled as cl
from ...control import limits_compiled as lc
from ...control.guard import checked_against_model, compiled_failure
from ...environment.compiled import pack_forces
from ...integrate.problem import CompiledProblem
from ..compiled_check import check_compiled_problem, compiled_events
from . import problem_kernel as pk
from .kinematics import (bead_positions, cartesian_to_links, link_accelerations,
                         links_to_cartesian, positions_to_links)

# the entry points of each form, imported (so compiled) when a run in that form needs them
_ENTRY_POINTS = {name: "problem_native" for name in ("bead_rhs", "bead_events", "bead_diverged")}
_ENTRY_POINTS |= {name: "problem_cartesian" for name in
                  ("bead_cartesian_rhs", "bead_cartesian_events", "bead_cartesian_diverged")}
_ENTRY_POINTS |= {name: "problem_vectors" for name in
                  ("bead_vectors_rhs", "bead_vectors_events", "bead_vectors_diverged")}
_ENTRY_POINTS |= {name: "problem_inertial" for name in
                  ("bead_inertial_rhs", "bead_inertial_events", "bead_inertial_diverged")}


def __getattr__(name):
    if name in _ENTRY_POINTS:
        return getattr(importlib.import_module(f".{_ENTRY_POINTS[name]}", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


EVENT_NAMES = ("bead_removal", "bead_addition", "final_length", "reel_limit", "reel_release")
EVENT_DIRECTIONS = (-1.0, 1.0, 0.0, 1.0, -1.0)  # BeadModel.events(); the caller's events override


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


def _reference_reel(model, y=None):
    """The reel variable s of state y (default: the initial state if it fits the
    current layout, else the chain's own anchor / length)."""
    n = model.n_beads
    if y is None:
        y = model.initial_state()
    if np.size(y) == 6 * n + 1:
        return float(model.reel_state(0.0, np.asarray(y, float))[0])
    return float(model.chain.length if model.method == "variable_mass" else model.chain.anchor)


def compiled_rhs_parts(model, y=None) -> BeadParts:
    """The arrays the kernel sees at state y (default: the initial state)."""
    rest, inv_mass = model._layout(_reference_reel(model, y))[:2]
    system = model.system
    return BeadParts(model.n_beads, np.asarray(rest, float), np.asarray(inv_mass, float),
                     np.asarray(model.chain.segment, float), float(system.axial_stiffness),
                     float(system.omega), float(system.gravity), system.kind == "orbiting",
                     bool(model.slack), float(system.tether_density),
                     float(system.subsatellite_mass), float(model.divergence_length))


def pack_params(model, law: cl.CompiledLaw | None = None) -> np.ndarray:
    """The parameter vector of problem_kernel for the model's current layout and law
    (law: cl.compiled_law(model.control), NotImplementedError for a law without one)."""
    law = law or cl.compiled_law(model.control)
    mode = law.mode
    if model.method not in ("anchor", "variable_mass", "remesh"):
        raise NotImplementedError(f"retrieval method {model.method!r} has no compiled form")
    reel = {"none": pk.FIXED, "length_rate": pk.LENGTH_RATE, "tension": pk.TENSION}[mode]
    if model.holding and model.arc.free:
        reel = pk.FIXED
    system, chain, n = model.system, model.chain, model.n_beads
    seg = np.asarray(chain.segment, float)
    lf = model.control.final_length
    arrival = getattr(model.control, "arrival_length", None)  # where final_length fires
    if lf is not None and arrival is not None:
        lf = arrival(model.direction or -1)
    nominal = model._nominal_length()
    p = np.zeros(pk.size(n))
    head = {pk.N: n, pk.EA: system.axial_stiffness, pk.OMEGA: system.omega,
            pk.GRAVITY: system.gravity, pk.ORBITING: system.kind == "orbiting",
            pk.SLACK: model.slack, pk.RHO: system.tether_density,
            pk.M_SUB: system.subsatellite_mass, pk.DIVERGENCE: model.divergence_length,
            pk.METHOD: pk.VARIABLE_MASS if model.method == "variable_mass" else pk.ANCHOR,
            pk.REEL: reel, pk.LAW: law.law_id, pk.LAW_READS: law.reads,
            pk.RATE_FILTER: model.rate_filter,
            pk.SEG_LENGTH: model.segment_length,
            pk.FINAL_LENGTH: np.nan if lf is None else lf, pk.NOMINAL: nominal,
            pk.COMPRESSION_RTOL: model.compression[0], pk.COMPRESSION_ATOL: model.compression[1],
            # the same numpy sums as model.py (pairwise summation: keep them bitwise)
            pk.SEG_SUM: chain.segment.sum(), pk.SEG_HEAD_SUM: chain.segment[:-1].sum()}
    for k, v in head.items():
        p[k] = float(v)
    p[pk.LAW0:pk.LAW0 + cl.N_PARAMS] = law.params
    p[pk.STATE0:pk.STATE0 + cl.N_STATE] = np.nan  # the record: what the law does not read
    a = pk.ARRAYS
    # rest (n) and inv_mass (n + 1) at b = 0; set_layout rewrites what follows the reel
    p[a:a + n] = chain.rest_lengths(0.0)
    p[a + n:a + 2 * n + 1] = chain.inverse_masses(0.0)
    p[a + 2 * n + 1:a + 3 * n + 1] = seg
    p[a + 3 * n + 1:a + 4 * n + 1] = _base_masses(chain)
    p[pk.trig_keys(n)] = np.nan  # the trig scratch is of no angles yet
    if model.forces:  # at the end, so that nothing else moves
        p[pk.FORCES] = p.size
        p = np.concatenate([p, pack_forces(model.forces)])
    p[pk.DAMPING] = model.damping
    if model._env.keplerian:  # (e, n, M0) after everything else
        p[pk.ORBIT] = p.size
        p = np.concatenate([p, np.asarray(model._env.orbit, dtype=float)])
    if model.limits.any:  # at the end too
        p[pk.LIMITS] = p.size
        p[pk.FD_STEP] = model.fd_step
        p = np.concatenate([p, lc.pack_block(model)])
    return p


def _base_masses(chain):
    """chain.masses(b) before its last line adds rho (0.5 l_N + b) to bead N."""
    seg = chain.segment
    m = 0.5 * chain.tether_density * (seg + np.concatenate(([0.0], seg[:-1])))
    m[0] += chain.subsatellite_mass
    return m


def links_to_beads(y, n):
    """Model state [alpha, beta, L, rates, b] -> Cartesian [R, R', b]."""
    q = y[:6 * n].reshape(6, n)
    r, dr = links_to_cartesian(*q)
    return np.concatenate([bead_positions(r).ravel(), bead_positions(dr).ravel(), y[6 * n:]])


def link_rates_to_beads(y, ydot, n):
    """d/dt of links_to_beads(y) given the model's ydot: [R', R'', b'], the sums of the
    links' rates and accelerations (link_rates_to_vectors) from O out."""
    w = link_rates_to_vectors(y, ydot, n)
    dr, ddr = w[:3 * n].reshape(n, 3), w[3 * n:6 * n].reshape(n, 3)
    return np.concatenate([bead_positions(dr).ravel(), bead_positions(ddr).ravel(),
                           ydot[6 * n:]])


def links_to_vectors(y, n):
    """Model state [alpha, beta, L, rates, b] -> link vectors [r, r', b]."""
    r, dr = links_to_cartesian(*y[:6 * n].reshape(6, n))
    return np.concatenate([r.ravel(), dr.ravel(), y[6 * n:]])


def _rows(x, *shape):
    """The last axis of x as `shape`, the leading axes (many states at once) kept."""
    return x.reshape(x.shape[:-1] + shape)


def vectors_to_links(w, n):
    """Inverse of links_to_vectors (alpha in (-pi, pi], as kinematics.cartesian_to_links);
    w one state, or rows of states (the outputs of a segment) at once."""
    r, dr = _rows(w[..., :3 * n], n, 3), _rows(w[..., 3 * n:6 * n], n, 3)
    return np.concatenate([*cartesian_to_links(r, dr), w[..., 6 * n:]], axis=-1)


def link_rates_to_vectors(y, ydot, n):
    """d/dt of links_to_vectors(y) given the model's ydot: [r', r'', b'].

    r = L e(alpha, beta): r'' = L'' e + 2 L' (a' e_a + b' e_b)
    + L (a'' e_a + b'' e_b + a'^2 e_aa + 2 a' b' e_ab + b'^2 e_bb)
    (kinematics.link_accelerations)."""
    q = y[:6 * n].reshape(6, n)
    dr = links_to_cartesian(*q)[1]
    ddr = link_accelerations(q[:3], q[3:], ydot[3 * n:6 * n].reshape(3, n))
    return np.concatenate([dr.ravel(), ddr.ravel(), ydot[6 * n:]])


def _turn(x, angle):
    """Rows (..., n, 3) turned by `angle` (a number, or one of shape (..., 1)) about X."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([x[..., 0], c * x[..., 1] - s * x[..., 2], s * x[..., 1] + c * x[..., 2]],
                    axis=-1)


def _frame_turn(v, omega):
    """W x v for rows (..., n, 3), W = (omega, 0, 0): the frame's angular velocity."""
    return np.stack([np.zeros(v.shape[:-1]), -omega * v[..., 2], omega * v[..., 1]], axis=-1)


def links_to_inertial(y, n, omega):
    """Model state [alpha, beta, L, rates, s] -> [q, tau, u, 1] (kernel_inertial.py) at
    tau = 0: the link vectors, their rates seen from axes that do not turn (r' + W x r,
    W = (omega, 0, 0))."""
    r, dr = links_to_cartesian(*y[:6 * n].reshape(6, n))
    du = dr + _frame_turn(r, omega)
    return np.concatenate([r.T.ravel(), [0.0], du.T.ravel(), [1.0]])  # a component at a time


def link_rates_to_inertial(y, ydot, n, omega):
    """d/dt of links_to_inertial(y) given the model's ydot, at tau = 0: [u, 1, u', 0],
    u = r' + W x r and u' = r'' + 2 W x r' + W x (W x r)."""
    r = links_to_cartesian(*y[:6 * n].reshape(6, n))[0]
    w = link_rates_to_vectors(y, ydot, n)
    dr, ddr = w[:3 * n].reshape(n, 3), w[3 * n:6 * n].reshape(n, 3)
    du = ddr + 2.0 * _frame_turn(dr, omega) + _frame_turn(_frame_turn(r, omega), omega)
    return np.concatenate([(dr + _frame_turn(r, omega)).T.ravel(), [1.0], du.T.ravel(),
                           [0.0]])


def inertial_to_links(z, n, omega, reel):
    """Inverse of links_to_inertial at the state's own tau, the reel variable s given;
    z one state, or rows of states (the outputs of a segment) at once."""
    m = 3 * n + 1
    tau = z[..., 3 * n:3 * n + 1]
    q = np.swapaxes(_rows(z[..., :3 * n], 3, n), -1, -2)
    u = np.swapaxes(_rows(z[..., m:m + 3 * n], 3, n), -1, -2)
    r = _turn(q, -omega * tau)
    dr = _turn(u, -omega * tau) - _frame_turn(r, omega)
    return np.concatenate([*cartesian_to_links(r, dr), np.full(z.shape[:-1] + (1,), reel)],
                          axis=-1)


def inertial_refusal(model, law) -> str | None:
    """Why the chain's equations depend on its velocities, so that it has no inertial
    form (kernel_inertial.py) for a whole run; None when it has one."""
    if law.mode != "none" or not law.builtin:
        return "a control law reels the tether"
    if model.damping:
        return "damping reads the links' rates"
    moving = [f.kind for f in model.forces if getattr(f, "reads_velocity", True)]
    if moving:  # (base.Force rule 7)
        return f"added forces read the velocities ({', '.join(moving)})"
    if model._env.keplerian:
        return "the orbit frame of an eccentric orbit turns unevenly"
    if model.limits.any:
        return "reel limits"
    return None


def _inertial_problem(model, law, params, parts, info):
    """The CompiledProblem of the inertial form: the fixed reel's layout written into
    params once, scratch, s and l appended (problem_inertial.py)."""
    from .problem_inertial import (bead_inertial_diverged, bead_inertial_events,
                                   bead_inertial_rhs)
    refusal = inertial_refusal(model, law)
    if refusal is not None:
        raise NotImplementedError(f"the bead chain has no inertial form: {refusal}")
    n, omega = parts.n, parts.omega if parts.orbiting else 0.0
    reel = _reference_reel(model)
    info |= {"omega": omega, "reel": reel}
    pk.set_layout(reel, params, n)
    length = float(model._layout(reel)[2])
    params = np.concatenate([params, np.zeros(n), [reel, length]])  # INERTIAL_TAIL

    def to_internal(y):
        y = np.asarray(y, float)
        if y[6 * n] != reel:
            raise ValueError(f"the inertial form holds the reel at {reel!r}, the state at "
                             f"{y[6 * n]!r}")
        return links_to_inertial(y, n, omega)

    return CompiledProblem(bead_inertial_rhs, params, bead_inertial_events, EVENT_NAMES,
                           EVENT_DIRECTIONS, bead_inertial_diverged, to_internal=to_internal,
                           from_internal=lambda z: inertial_to_links(z, n, omega, reel),
                           rows_from_internal=True, info=info, second_order=True)


def beads_to_links(z, n):
    """Inverse of links_to_beads (alpha in (-pi, pi], as kinematics.cartesian_to_links);
    z one state, or rows of states (the outputs of a segment) at once."""
    pos, vel = _rows(z[..., :3 * n], n, 3), _rows(z[..., 3 * n:6 * n], n, 3)
    r, dr = positions_to_links(pos, vel)
    return np.concatenate([*cartesian_to_links(r, dr), z[..., 6 * n:]], axis=-1)


def compiled_problem(model, coordinates: str = "native", check: bool = True) -> CompiledProblem:
    """The model's equations, in its current layout, as a CompiledProblem.

    coordinates "native": the model's link state; "cartesian": bead positions and
    velocities; "vectors": link vectors and their rates (kernel_vectors.py);
    "inertial": link vectors on axes that do not turn, for a chain whose accelerations
    do not read its velocities (kernel_inertial.py; NotImplementedError otherwise); the
    last three mapped from/to the model's state at the segment's ends and outputs.
    Build it again after every on_event (the chain, or the holding, changes).
    """
    law = cl.compiled_law(model.control)
    params = pack_params(model, law)
    parts = compiled_rhs_parts(model)
    info = {"parts": parts, "law": int(params[pk.LAW]), "law_name": law.name,
            "reel": int(params[pk.REEL])}
    names, dirs = EVENT_NAMES, EVENT_DIRECTIONS
    if coordinates == "native":
        from .problem_native import bead_diverged, bead_events, bead_rhs
        rhs, events = _with_law(law, bead_rhs, bead_events, pk.bead_rhs_law, pk.bead_events_law)
        diverged = _with_law(law, bead_diverged, None, pk.bead_diverged_law, None)[0]
        prob = CompiledProblem(rhs, params, events, names, dirs, diverged, info=info)
    elif coordinates == "cartesian":
        n = parts.n
        from .implicit import LINEAR_ALGEBRA  # RODAS4's O(N) stage solves
        from .problem_cartesian import (bead_cartesian_diverged, bead_cartesian_events,
                                        bead_cartesian_rhs)
        rhs, events = _with_law(law, bead_cartesian_rhs, bead_cartesian_events,
                                pk.bead_cartesian_rhs_law, pk.bead_cartesian_events_law)
        diverged = _with_law(law, bead_cartesian_diverged, None,
                             pk.bead_cartesian_diverged_law, None)[0]
        prob = CompiledProblem(rhs, params, events, names, dirs, diverged,
                               to_internal=lambda y: links_to_beads(np.asarray(y, float), n),
                               from_internal=lambda z: beads_to_links(z, n),
                               rows_from_internal=True, info=info,
                               linear_algebra=LINEAR_ALGEBRA,
                               atol_floor=velocity_atol_floor(model))
    elif coordinates == "vectors":
        n = parts.n
        from .problem_vectors import bead_vectors_diverged, bead_vectors_events, bead_vectors_rhs
        rhs, events = _with_law(law, bead_vectors_rhs, bead_vectors_events,
                                pk.bead_vectors_rhs_law, pk.bead_vectors_events_law)
        diverged = _with_law(law, bead_vectors_diverged, None, pk.bead_vectors_diverged_law,
                             None)[0]
        prob = CompiledProblem(rhs, params, events, names, dirs, diverged,
                               to_internal=lambda y: links_to_vectors(np.asarray(y, float), n),
                               from_internal=lambda w: vectors_to_links(w, n),
                               rows_from_internal=True, info=info)
    elif coordinates == "inertial":
        prob = _inertial_problem(model, law, params, parts, info)
    else:
        raise ValueError(f"unknown coordinates {coordinates!r}")
    info["coordinates"] = coordinates
    if not law.builtin:  # a nan or an exception of the law ends the run by name
        prob.failure = compiled_failure(law.name, pk.LAW_FAULT)
    if check:
        checked_against_model(model, prob, law, check_against_model)
    return prob


# the velocity error estimate's round-off over eps n c, measured 0.002-0.016 at 80-320
# beads on the Fig. 5 chain (benchmarks/RESULTS.md, "The Cartesian default"); with margin
VELOCITY_NOISE = 0.04


def velocity_atol_floor(model) -> np.ndarray:
    """The least atol of the Cartesian state's positions and velocities (CompiledProblem
    rule 10): VELOCITY_NOISE eps n c on the velocities, c = sqrt(EA / rho) the axial
    wave speed; none on the positions.

    A position's round-off, eps L, gives the springs' accelerations a noise of about
    eps L (c n / L)^2; a step the axial stability allows, ~L / (n c), carries it into
    the velocities' error estimate as ~eps n c. Below it a tighter atol only shrinks
    the steps: at 320 beads, rtol 1e-10 and atol 1e-13 took 35x the steps of rtol 1e-9.
    """
    n, s = model.n_beads, model.system
    floor = np.zeros(6 * n)
    floor[3 * n:6 * n] = (VELOCITY_NOISE * np.finfo(float).eps * n
                          * np.sqrt(s.axial_stiffness / s.tether_density))
    return floor


def _with_law(law, rhs, events, rhs_law, events_law):
    """The rhs and events for the law: the cached built-in forms, or the law-taking
    kernels bound to a user law's function (control/compiled.py)."""
    if law.builtin:
        return rhs, events
    return (cl.bind_law(rhs_law, law.function),
            cl.bind_law(events_law, law.function) if events_law is not None else None)


def check_states(model, count: int = 2, seed: int = 0):
    """States of the model's current layout to compare the two right-hand sides at.

    The initial state when it fits the layout, and `count` random ones: small
    angles, links stretched by 1e-3 to 2e-3, rates of the orbit rate's order, and
    for the reel variable a mid-link anchor b (or the chain's l; under a tension
    law a lagged reel rate of ~ -Omega l_N).
    """
    n = model.n_beads
    rng = np.random.default_rng(seed)
    out = []
    y0 = model.initial_state()
    if y0.size == 6 * n + 1:
        out.append(y0)
    om = model.system.omega
    vm = model.method == "variable_mass"
    reel = model.chain.length if vm else 0.5 * model.segment_length
    rest = model._layout(reel)[0]
    for _ in range(count):
        q = np.concatenate([0.05 * rng.standard_normal(n), 0.03 * rng.standard_normal(n),
                            rest * (1.0 + 1e-3 * (1.0 + rng.random(n)))])
        dq = om * np.concatenate([rng.standard_normal(2 * n), rest * rng.standard_normal(n)])
        last = reel
        if model._lagged():
            last = -om * rest[-1] * rng.random()
        out.append(np.concatenate([q, dq, [last]]))
    return out


def compare_with_model(model, prob: CompiledProblem, y, t=0.0):
    """(compiled, model, scale, floor): the derivative at y in the problem's coordinates
    by both, the scale of the terms that nearly cancel in it (tension terms T/m:
    round-off is relative to them, amplified in T by L/(L - rest) under a tension
    law), and an absolute floor for the Cartesian form: its link vectors are
    differences of bead positions ~ l, so they carry 2 eps l of round-off, which a
    link's stiffness EA/rest turns into tension and 1/m into acceleration (0 for
    the link-coordinate form)."""
    n = model.n_beads
    ref = np.asarray(model.rhs(t, y), float)
    reel = model.reel_state(t, y)[0]
    rest, inv_mass = model._layout(reel)[:2]
    ea = model.system.axial_stiffness
    tension = ea * np.abs(y[2 * n:3 * n] - rest) / rest
    terms = 2 * np.max(tension) * np.max(inv_mass)
    floor = 0.0
    coordinates = prob.info.get("coordinates")
    if coordinates == "inertial":
        ref = link_rates_to_inertial(y, ref, n, prob.info["omega"])
    elif prob.to_internal is not None:
        to_rates = link_rates_to_vectors if coordinates == "vectors" else link_rates_to_beads
        ref = to_rates(y, ref, n)
    if prob.to_internal is not None:
        y = prob.to_internal(y)
        reach = np.max(np.abs(y[:3 * n]))
        floor = 4 * np.finfo(float).eps * reach * ea / np.min(rest) * np.max(inv_mass)
    got = np.empty_like(ref)
    prob.rhs(t, np.ascontiguousarray(y, dtype=float), prob.params, got)
    return got, ref, np.max(np.abs(ref)) + terms, floor


def check_against_model(model, prob: CompiledProblem, rtol: float = 1e-12):
    """The compiled rhs == model.rhs at check_states(model), to round-off.

    Both evaluate the same expressions; they differ in the last bits of sin/cos
    (numba's libm vs numpy's) and of the sum over links, amplified at most by the
    strain's inverse (~1e3) in a tension law's rest length: rtol 1e-12 of the
    tension-term scale (4 n eps for the Cartesian form's summed accelerations,
    plus its position round-off floor, compare_with_model).
    The check only guards against the two drifting apart.
    """
    n = model.n_beads
    tol = rtol if prob.to_internal is None else max(rtol, 4 * n * np.finfo(float).eps)
    t0 = model.arc.t0  # (a rate arc's closed forms run from its start)
    states = check_states(model)
    if prob.info.get("coordinates") == "inertial":  # the form holds its reel fixed
        states = [np.concatenate([y[:6 * n], [prob.info["reel"]]]) for y in states]
    check_compiled_problem(model, prob, zip((t0, t0 + 100.0, t0 + 1e4), states),
                           compare_with_model, "models/bead/problem.py", rtol=tol)


def compare_events(model, prob: CompiledProblem, y, t=0.0):
    """[(name, g of model.events(), compiled g)] at state y, for the model's events.

    g is a length (b, b - l_s or l - l_f) computed from the same expressions: they
    agree to round-off of the tether length.
    """
    return compiled_events(model, prob, y, t)
