"""The Galerkin model as a CompiledProblem, for integrate_segment(method="DOP853-compiled").

Every mode of GalerkinModel is carried, the reel and the control law included:
no law (constant length), a length-rate law (program: constant rate or
exponential approach; dl/dt = law, l'' its derivative along the motion), a
tension law (rupp, lyapunov: l' is a state and Eq. (8a) with the commanded
T(0) fixes l''), and a law that holds l_f after the final_length event. The
laws are the compiled forms of control/compiled.py (bitwise the Python ones);
a law without one is refused with NotImplementedError (use method "DOP853").

The parameter vector packs the scalars, the law and the shape tables of
basis.py; galerkin_rhs unpacks them and calls compiled.galerkin_solve (the
function GalerkinModel.rhs calls) and then does what GalerkinModel._solve does
with the same expressions in the same order, so the whole time loop runs
without Python. The events length_floor and final_length (GalerkinModel.events)
have compiled forms of the same names; the simulation applies on_event in
Python and builds the problem again for the next segment (holding changes the
reel mode). compiled_problem checks the compiled right-hand side and events
against the model's before any integration (check_against_model).

The law reads the measured-state record (control/base.py), kept in p's scratch
(STATE0): t, l, l' (0 for a length-rate law, whose output it is; the l' state
under a tension law), theta, theta', phi, phi' (state elements), the exit
direction at O (the slopes there, galerkin/exit.py) under a tension law; the tension at
O is not measured (nan): in this model it follows from the boundary equation
(8a), which needs l'', the law's own output. The functions taking `law` are
compiled with law None for tethersim's own laws (dispatched on p[LAW]: the
cached galerkin_rhs, solve) and with law a first-class function for any other
(galerkin_rhs_law, solve_law; control/compiled.py).
"""
from __future__ import annotations

import math

import numpy as np
from numba import types

from ...control import compiled as cl
from ...control import limits as rl
from ...control import limits_compiled as lc
from ...control.base import (EXIT_IN_PLANE, EXIT_IN_PLANE_RATE, EXIT_OUT_OF_PLANE,
                             EXIT_OUT_OF_PLANE_RATE, PHI, PHI_RATE, THETA, THETA_RATE)
from ...control.guard import checked_against_model, compiled_failure
from ...environment.compiled import force_block, kepler_frame, pack_forces
from ...integrate.problem import PROBLEM_SIG, CompiledProblem
from ...integrate.jit import njit
from ...integrate.workspace import padded, workspace_view
from ..compiled_check import check_compiled_problem, compiled_diverged, compiled_events
from .exit import exit_angles
from .kernel import galerkin_solve, galerkin_solve_structured
from .kernel_tables import galerkin_solve_tables, tables_solve, work_size

# parameter vector: header
(N_LAT, N_LON, ORDER, RHO, MASS, EA, NONLINEAR, KIND, FRAME_RATE, OMEGA, K1, K2, GRAV,
 LIBRATING, FLOOR, REEL, LAW, RATE_STATE, FD_STEP, ARRIVAL) = range(20)
LAW_READS = 20  # bit k set: the law reads slot k of the measured-state record
ORBIT = 21  # offset of the Keplerian orbit's (e, n, M0) (environment/kepler.py), 0: circular
DAMPING = 22  # the tether's Kelvin-Voigt coefficient c (N s), 0: none
FORCES = 23  # offset of the added forces' block (environment/compiled.py), 0: none
# a tension at O below -EA (STRAIN_RTOL + STRAIN_ATOL / l) (GalerkinModel.left_regime)
STRAIN_RTOL, STRAIN_ATOL = 24, 25
LAW_FAULT = 26  # 26, 27: a law that is not built in, its last call (control.compiled.after_law)
LIMITS = 28  # offset of the reel limits' block (control/limits_compiled.py), 0: none
STRUCTURED = 29  # M solved by LU (0), in closed form (1), and by table products (2)
WORK = 30  # offset of the table products' workspace (kernel_tables.work_size), 0: none
HEADER = 31
LAW0 = HEADER  # the law's parameters (control/compiled.py), N_PARAMS slots
STATE0 = LAW0 + cl.N_PARAMS  # scratch: the measured-state record, N_STATE slots
TABLES = STATE0 + cl.N_STATE  # then the shape tables (pack_params)
# p[REEL]: what the reel does
FIXED, LENGTH_RATE, TENSION = 0, 1, 2  # (no law or holding), dl/dt = law, tension law
EXIT = ((1 << EXIT_IN_PLANE) | (1 << EXIT_OUT_OF_PLANE) | (1 << EXIT_IN_PLANE_RATE)
        | (1 << EXIT_OUT_OF_PLANE_RATE))
RATE_ARCS, TENSION_ARCS = rl.RATE_ARCS, rl.TENSION_ARCS

EVENT_NAMES = ("length_floor", "final_length", "reel_limit", "reel_release")
EVENT_DIRECTIONS = (-1.0, 0.0, 1.0, -1.0)  # GalerkinModel.events(); the caller's events override


def pack_params(model, law: cl.CompiledLaw | None = None) -> np.ndarray:
    """The parameter vector of galerkin_rhs for the model's current law and holding.

    law: cl.compiled_law(model.control); NotImplementedError for a law without a
    compiled form (control/compiled.py), or an added force without one
    (environment/compiled.py; its block goes at the end, its offset in p[FORCES]).
    """
    law = law or cl.compiled_law(model.control)
    mode = law.mode
    reel = {"none": FIXED, "length_rate": LENGTH_RATE, "tension": TENSION}[mode]
    if model.holding and model.arc.free:
        reel = FIXED
    arrival = np.nan
    for ev in model.events():  # where final_length fires, if it is an event now
        if ev.name == "final_length":
            lf = model.control.final_length
            arrival = model.control.arrival_length(-1 if model.initial_length > lf else 1)
    b = model.basis
    rho, mass, ea, nonlinear = model._params
    kind, frame_rate, omega, k1, k2, grav, librating = model.env.compiled_parameters()
    head = np.zeros(TABLES)
    head[:ARRIVAL + 1] = [b.n, b.nl, b.order, rho, mass, ea, float(nonlinear), kind,
                          frame_rate, omega, k1, k2, grav, float(librating), model.min_length,
                          reel, law.law_id, float(model.rate_state), model.fd_step, arrival]
    head[LAW_READS] = law.reads
    head[STRUCTURED] = {galerkin_solve: 0.0, galerkin_solve_structured: 1.0,
                        galerkin_solve_tables: 2.0}[model._solver]
    head[STRAIN_RTOL], head[STRAIN_ATOL] = model.strain_margin
    head[LAW0:LAW0 + cl.N_PARAMS] = law.params
    head[STATE0:STATE0 + cl.N_STATE] = np.nan  # the record: what is not measured
    tables = [b.xi, b.w, b.phi, b.dphi, b.chi_phi, b.kap_phi, b.psi, b.dpsi, b.chi_psi,
              b.kap_psi, b.w_psit, b.w_dpsit, b.psit_end, b.to_tilde, b.psi_end, model._rows,
              b.dpsi_start]
    p = np.concatenate([head] + [np.ascontiguousarray(a, dtype=float).ravel() for a in tables])
    if model.forces:  # at the end, so that nothing else moves
        p[FORCES] = p.size
        p = np.concatenate([p, pack_forces(model.forces)])
    p[DAMPING] = model.damping
    if model.env.keplerian:  # (e, n, M0) after everything else
        p[ORBIT] = p.size
        p = np.concatenate([p, np.asarray(model.env.orbit, dtype=float)])
    if model.limits.any:  # at the end too
        p[LIMITS] = p.size
        p = np.concatenate([p, lc.pack_block(model)])
    if model._solver is galerkin_solve_tables:  # scratch, last (nothing reads it as input)
        p[WORK] = padded(p.size)
        p = np.concatenate([p, np.zeros(int(p[WORK]) - p.size + work_size(b.n, b.nl, b.order))])
    return p


@njit(cache=True)
def _unpack(p):
    """The shape tables of pack_params as views of p (no copies, no lists: this runs
    at every evaluation)."""
    n, nl, Q = int(p[N_LAT]), int(p[N_LON]), int(p[ORDER])
    a = TABLES
    xi = p[a:a + Q]
    w = p[a + Q:a + 2 * Q]
    a += 2 * Q
    qn = Q * n
    phi = p[a:a + qn].reshape((Q, n))
    dphi = p[a + qn:a + 2 * qn].reshape((Q, n))
    chi_phi = p[a + 2 * qn:a + 3 * qn].reshape((Q, n))
    kap_phi = p[a + 3 * qn:a + 4 * qn].reshape((Q, n))
    a += 4 * qn
    ql = Q * nl
    psi = p[a:a + ql].reshape((Q, nl))
    dpsi = p[a + ql:a + 2 * ql].reshape((Q, nl))
    chi_psi = p[a + 2 * ql:a + 3 * ql].reshape((Q, nl))
    kap_psi = p[a + 3 * ql:a + 4 * ql].reshape((Q, nl))
    a += 4 * ql
    w_psit = p[a:a + ql].reshape((nl, Q))
    w_dpsit = p[a + ql:a + 2 * ql].reshape((nl, Q))
    a += 2 * ql
    psit_end = p[a:a + nl]
    to_tilde = p[a + nl:a + nl + nl * nl].reshape((nl, nl))
    a += nl + nl * nl
    psi_end = p[a:a + nl]
    a += nl
    rows = p[a:a + (6 * n + 4 * nl) * Q].reshape((6 * n + 4 * nl, Q))  # kernel_tables.py
    return (xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
            psit_end, to_tilde, psi_end, rows)


@njit(cache=True)
def _dpsi_start(p):
    """The v shapes' slopes at O (basis.dpsi_start), the last of pack_params's tables."""
    n, nl, Q = int(p[N_LAT]), int(p[N_LON]), int(p[ORDER])
    a = TABLES + 2 * Q + 4 * Q * n + 6 * Q * nl + 2 * nl + nl * nl + (6 * n + 4 * nl) * Q
    return p[a:a + nl]


@njit(cache=True, inline="always")
def _unpack_tables(p):
    """What kernel_tables.tables_solve reads of pack_params's tables, as views of p
    borrowed for the call (integrate/workspace.py: no reshape's checks, no reference
    counts; valid while p is)."""
    n, nl, Q = int(p[N_LAT]), int(p[N_LON]), int(p[ORDER])
    a = TABLES
    xi = workspace_view(p, a, (Q,))
    w = workspace_view(p, a + Q, (Q,))
    a += 2 * Q + 4 * Q * n + 4 * Q * nl
    ql = Q * nl
    w_psit = workspace_view(p, a, (nl, Q))
    w_dpsit = workspace_view(p, a + ql, (nl, Q))
    a += 2 * ql
    psit_end = workspace_view(p, a, (nl,))
    to_tilde = workspace_view(p, a + nl, (nl, nl))
    a += nl + nl * nl
    psi_end = workspace_view(p, a, (nl,))
    a += nl
    rows = workspace_view(p, a, (6 * n + 4 * nl, Q))
    return xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows


@njit(cache=True, fastmath=False)
def _measure(t, y, p, N, length, rate, st):
    """GalerkinModel._input: the record at (t, y) (tension at O: nan; the exit
    direction at O under a tension law, if the law reads it)."""
    st[cl.T] = t
    st[cl.LENGTH] = length
    st[cl.LENGTH_RATE] = rate
    st[THETA] = y[0]
    st[THETA_RATE] = y[N]
    st[PHI] = y[1]
    st[PHI_RATE] = y[N + 1]
    if p[REEL] == TENSION and (int(p[LAW_READS]) & EXIT) != 0:
        e_in, e_out, de_in, de_out = exit_angles(y[:N], y[N:2 * N], int(p[N_LAT]),
                                                 int(p[N_LON]), length, rate, _dpsi_start(p))
        st[EXIT_IN_PLANE] = e_in
        st[EXIT_OUT_OF_PLANE] = e_out
        st[EXIT_IN_PLANE_RATE] = de_in
        st[EXIT_OUT_OF_PLANE_RATE] = de_out


@njit(cache=True, fastmath=False)
def _law_at(law, p, st, s, t, y, N, length, rate, ddth, ddph):
    """The law at s seconds along the motion (GalerkinModel._law_derivative's at(s)):
    a built-in law (by p[LAW]) reads t and l only."""
    if law is None:
        return cl.builtin_command(p[LAW], p[LAW0:LAW0 + cl.N_PARAMS], t + s,
                                  length + s * rate, 0.0, 0.0)
    st[cl.T] = t + s
    st[cl.LENGTH] = length + s * rate
    st[cl.LENGTH_RATE] = 0.0
    st[THETA] = y[0] + s * y[N]
    st[THETA_RATE] = y[N] + s * ddth
    st[PHI] = y[1] + s * y[N + 1]
    st[PHI_RATE] = y[N + 1] + s * ddph
    cl.before_law(st, p, LAW_FAULT)
    return cl.after_law(law(st, p[LAW0:LAW0 + cl.N_PARAMS]), st, p, LAW_FAULT)


@njit(cache=True, fastmath=False)
def law_derivative(law, p, t, y, N, length, rate, h, ddth, ddph):
    """GalerkinModel._law_derivative: the law's rate of change along the motion, with
    theta'' = ddth and phi'' = ddph; the same expressions as the model's."""
    st = p[STATE0:STATE0 + cl.N_STATE]
    f0 = _law_at(law, p, st, 0.0, t, y, N, length, rate, ddth, ddph)
    forward = (_law_at(law, p, st, h, t, y, N, length, rate, ddth, ddph) - f0) / h
    backward = (f0 - _law_at(law, p, st, -h, t, y, N, length, rate, ddth, ddph)) / h
    scale = max(abs(forward), abs(backward))
    if abs(forward - backward) > 1e-3 * scale + 1e-9:
        return backward
    return 0.5 * (forward + backward)


@njit(cache=True, fastmath=False)
def reel_rate(t, y, p, N, law):
    """GalerkinModel.length_rate: l' (0 with no law or holding, the law, or the l' state)."""
    reel = p[REEL]
    if reel == TENSION or p[RATE_STATE] != 0.0:
        return y[2 * N + 1]
    if reel == LENGTH_RATE:
        lim = int(p[LIMITS])
        if lc.arc_code(p, lim) in RATE_ARCS:
            return lc.arc_rate(p, lim, t)
        return _command(law, t, y, p, N, y[2 * N], 0.0)
    return 0.0


@njit(cache=True, fastmath=False)
def _command(law, t, y, p, N, length, rate):
    """What the law commands at (t, y) with l and l' (0 for a length-rate law)."""
    c = p[LAW0:LAW0 + cl.N_PARAMS]
    if law is None:  # a built-in law, by p[LAW]: reads t, l, l', theta'
        return cl.builtin_command(p[LAW], c, t, length, rate, y[N])
    st = p[STATE0:STATE0 + cl.N_STATE]
    _measure(t, y, p, N, length, rate, st)
    cl.before_law(st, p, LAW_FAULT)
    return cl.after_law(law(st, c), st, p, LAW_FAULT)


@njit(cache=True, fastmath=False)
def reel_pull_y(y, p, n, nl, length):
    """GalerkinModel._reel_pull_y: 1/|(u', 1, w')| at O (nonlinear model), else 1."""
    if p[NONLINEAR] == 0.0:
        return 1.0
    su = 0.0
    sw = 0.0
    for i in range(n):
        k = (i + 1) * math.pi
        su += k * y[2 + i]
        sw += k * y[2 + n + nl + i]
    su /= length
    sw /= length
    return 1.0 / math.sqrt(1.0 + su * su + sw * sw)


@njit(cache=True, fastmath=False)
def _solve(law, t, y, p):
    """GalerkinModel._solve: (z0, z1, l'', l', tension pieces (t_cmd, hz0, hz1, k, r0)).

    The accelerations are z0 + l'' z1 (kept apart, for the round-off scale of
    check_against_model); t_cmd is the commanded tension (0 without a tension law).
    """
    n, nl = int(p[N_LAT]), int(p[N_LON])
    N = 2 + 2 * n + nl
    length = y[2 * N]
    rate = reel_rate(t, y, p, N, law)
    frame_rate, omega, frame_accel = p[FRAME_RATE], p[OMEGA], 0.0
    if p[ORBIT] != 0.0:  # the Keplerian frame at t (GalerkinModel._modal_solve)
        o = int(p[ORBIT])
        frame_rate, frame_accel, n3, _, _ = kepler_frame(t, p[o], p[o + 1], p[o + 2])
        omega = math.sqrt(n3)
    if p[STRUCTURED] == 2.0 and p[FORCES] == 0.0:  # (kernel_tables.galerkin_solve_tables)
        xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows = _unpack_tables(p)
        z0, z1, hz0, hz1, kk, r0 = tables_solve(
            xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows, n, y[:N], y[N:2 * N],
            length, rate, p[RHO], p[MASS], p[EA], p[NONLINEAR] != 0.0, int(p[KIND]),
            frame_rate, omega, p[K1], p[K2], p[GRAV], p[LIBRATING] != 0.0, frame_accel,
            p[DAMPING], p, int(p[WORK]))  # (z0, z1: views of p's workspace)
        return _reel(law, t, y, p, n, nl, N, length, rate, z0, z1, hz0, hz1, kk, r0)
    (xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
     psit_end, to_tilde, psi_end, rows) = _unpack(p)
    if p[STRUCTURED] == 2.0:
        z0, z1, hz0, hz1, kk, r0 = galerkin_solve_tables(
            xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit,
            w_dpsit, psit_end, to_tilde, psi_end, rows, y[:N], y[N:2 * N], length, rate,
            p[RHO], p[MASS], p[EA], p[NONLINEAR] != 0.0, int(p[KIND]), frame_rate, omega,
            p[K1], p[K2], p[GRAV], p[LIBRATING] != 0.0, t, force_block(p, FORCES),
            frame_accel, p[DAMPING])
    elif p[STRUCTURED] != 0.0:
        z0, z1, hz0, hz1, kk, r0 = galerkin_solve_structured(
            xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit,
            w_dpsit, psit_end, to_tilde, psi_end, y[:N], y[N:2 * N], length, rate, p[RHO],
            p[MASS], p[EA], p[NONLINEAR] != 0.0, int(p[KIND]), frame_rate, omega, p[K1],
            p[K2], p[GRAV], p[LIBRATING] != 0.0, t, force_block(p, FORCES), frame_accel,
            p[DAMPING])
    else:
        z0, z1, hz0, hz1, kk, r0 = galerkin_solve(
            xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit,
            w_dpsit, psit_end, to_tilde, psi_end, y[:N], y[N:2 * N], length, rate, p[RHO],
            p[MASS], p[EA], p[NONLINEAR] != 0.0, int(p[KIND]), frame_rate, omega, p[K1],
            p[K2], p[GRAV], p[LIBRATING] != 0.0, t, force_block(p, FORCES), frame_accel,
            p[DAMPING])
    return _reel(law, t, y, p, n, nl, N, length, rate, z0, z1, hz0, hz1, kk, r0)


@njit(cache=True, fastmath=False, inline="always")
def _reel(law, t, y, p, n, nl, N, length, rate, z0, z1, hz0, hz1, kk, r0):
    """_solve's l'' from the solve's pieces, by the reel's mode (the same expressions as
    GalerkinModel._reel_solve)."""
    reel = p[REEL]
    tcmd = 0.0
    lim = int(p[LIMITS])
    arc = lc.arc_code(p, lim)
    if reel != FIXED and arc in RATE_ARCS:
        ldd = p[lim + lc.ACCEL]  # the reel holds its speed, or accelerates at the limit
        if reel == TENSION:
            tcmd = _command(law, t, y, p, N, length, rate)
    elif reel != FIXED and arc in TENSION_ARCS:  # the reel holds the limiting tension
        tcmd = p[lim + lc.VMAX + arc - 1]
        ldd = -(tcmd * reel_pull_y(y, p, n, nl, length) + r0 + hz0) / (hz1 + kk)
    elif reel == LENGTH_RATE:
        # the model differentiates the law twice, along z0 and along z0 + z1:
        # l'' = d0 / (1 - (d1 - d0)); a law that reads neither theta' nor phi'
        # gives d1 = d0 exactly, so l'' = d0
        h = p[FD_STEP]
        ldd = law_derivative(law, p, t, y, N, length, rate, h, z0[0], z0[1])
        if (int(p[LAW_READS]) & ((1 << THETA_RATE) | (1 << PHI_RATE))) != 0:
            d1 = law_derivative(law, p, t, y, N, length, rate, h, z0[0] + z1[0],
                                z0[1] + z1[1])
            ldd = ldd / (1.0 - (d1 - ldd))
    elif reel == TENSION:
        tcmd = _command(law, t, y, p, N, length, rate)
        ldd = -(tcmd * reel_pull_y(y, p, n, nl, length) + r0 + hz0) / (hz1 + kk)
    else:
        ldd = 0.0
    return z0, z1, ldd, rate, tcmd, hz0, hz1, kk, r0


@njit(cache=True, fastmath=False, inline="always")
def _galerkin_rhs(law, t, y, p, dydt):
    """GalerkinModel.rhs: dy/dt of [q, q', l (, l')]; p from pack_params."""
    n, nl = int(p[N_LAT]), int(p[N_LON])
    N = 2 + 2 * n + nl
    z0, z1, ldd, rate, _, _, _, _, _ = _solve(law, t, y, p)
    for i in range(N):
        dydt[i] = y[N + i]
        dydt[N + i] = z0[i] + ldd * z1[i]
    dydt[2 * N] = rate
    if p[RATE_STATE] != 0.0:
        dydt[2 * N + 1] = ldd


# the entry points of the built-in laws (law dispatched on p[LAW]) ...
@njit(PROBLEM_SIG, cache=True)
def galerkin_rhs(t, y, p, dydt):
    _galerkin_rhs(None, t, y, p, dydt)


@njit(cache=True, fastmath=False, inline="always")
def _owned(pieces):
    """_solve's pieces with z0, z1 copied (the table path's are views of p's workspace,
    which the next call overwrites): what leaves compiled code."""
    z0, z1, ldd, rate, tcmd, hz0, hz1, kk, r0 = pieces
    return z0.copy(), z1.copy(), ldd, rate, tcmd, hz0, hz1, kk, r0


@njit(cache=True, fastmath=False)
def solve(t, y, p):
    return _owned(_solve(None, t, y, p))


# ... and of any other law, the law a first-class function value (control/compiled.py)
def galerkin_rhs_law(law, t, y, p, dydt):
    _galerkin_rhs(law, t, y, p, dydt)


def _solve_law(law, t, y, p):
    return _owned(_solve(law, t, y, p))


SOLVE_SIG = types.Tuple((types.float64[::1], types.float64[::1]) + (types.float64,) * 7)(
    cl.LAW_FN, types.float64, types.float64[::1], types.float64[::1])


def solve_law(law_fn, t, y, p):
    """solve(t, y, p) for a law that is not built in (compiled on first use, cached)."""
    return cl.law_kernel(_solve_law, SOLVE_SIG)(law_fn, t, y, p)


@njit(cache=True, fastmath=False, inline="always")
def _galerkin_events(law, t, y, p, out):
    """g of GalerkinModel.events(), in the order of EVENT_NAMES (nan: not an event now)."""
    n, nl = int(p[N_LAT]), int(p[N_LON])
    N = 2 + 2 * n + nl
    length = y[2 * N]
    out[0] = length - p[FLOOR]  # length_floor
    out[1] = length - p[ARRIVAL]  # final_length
    out[2] = np.nan
    out[3] = np.nan
    lim = int(p[LIMITS])
    if lim != 0 and p[REEL] != FIXED:
        _limit_events(law, t, y, p, out, N, n, nl, lim)


@njit(cache=True, fastmath=False)
def _limit_events(law, t, y, p, out, N, n, nl, lim):
    """reel_limit and reel_release (GalerkinModel._limit_g, _release_g)."""
    z0, z1, ldd, rate, tcmd, hz0, hz1, kk, r0 = _solve(law, t, y, p)
    pull = reel_pull_y(y, p, n, nl, y[2 * N])
    force_y = hz0 + ldd * hz1 + kk * ldd + r0
    arc = lc.arc_code(p, lim)
    accel = ldd
    if arc in TENSION_ARCS and p[lim + lc.MODE] == lc.RATE_LAW:
        accel = np.nan  # a slipping reel's l'' is not watched (GalerkinModel._limit_g)
    out[2] = lc.worst_violation(p, lim, rate, accel, -force_y / pull, arc)
    if arc == 0:
        return
    sign = p[lim + lc.SIGN]
    if p[lim + lc.MODE] == lc.RATE_LAW:
        c = 0.0 if p[lim + lc.HOLDING] != 0.0 else _command(law, t, y, p, N, y[2 * N], 0.0)
        if arc == rl.MAX_SPEED:
            out[3] = sign * c - p[lim + lc.VMAX] + rl.NOISE * p[lim + lc.VMAX]
        elif arc == rl.MAX_ACCELERATION:
            out[3] = sign * (c - rate) + rl.NOISE * abs(c)
        else:
            out[3] = sign * (rate - c) + rl.NOISE * abs(c)
    elif arc in TENSION_ARCS:
        bound = p[lim + lc.VMAX + arc - 1]
        out[3] = (sign * (_command(law, t, y, p, N, y[2 * N], rate) - bound)
                  + rl.NOISE * abs(bound))
    else:
        free = -(tcmd * pull + r0 + hz0) / (hz1 + kk)
        amax = p[lim + lc.AMAX]
        out[3] = sign * free if arc == rl.MAX_SPEED else sign * free - amax + rl.NOISE * amax


@njit(PROBLEM_SIG, cache=True)
def galerkin_events(t, y, p, out):
    _galerkin_events(None, t, y, p, out)


def galerkin_events_law(law, t, y, p, out):
    _galerkin_events(law, t, y, p, out)


@njit(cache=True, fastmath=False, inline="always")
def _galerkin_diverged(law, t, y, p, out):
    """GalerkinModel.diverged (out[0] = 1: non-finite, l <= 0, or a displacement field
    beyond l), else GalerkinModel.left_regime (out[0] = -1: the tension at O, Eq. 8a,
    negative beyond STRAIN_RTOL EA + STRAIN_ATOL EA / l)."""
    n, nl, Q = int(p[N_LAT]), int(p[N_LON]), int(p[ORDER])
    N = 2 + 2 * n + nl
    out[0] = 0.0
    for i in range(y.size):
        if not np.isfinite(y[i]):
            out[0] = 1.0
            return
    length = y[2 * N]
    if length <= 0.0:
        out[0] = 1.0
        return
    tables = _unpack(p)
    phi, psi, psi_end = tables[2], tables[6], tables[14]
    end = 0.0
    for i in range(nl):
        end += psi_end[i] * y[2 + n + i]
    size = abs(end)
    for k in range(Q):
        u = 0.0
        wv = 0.0
        v = 0.0
        for i in range(n):
            u += phi[k, i] * y[2 + i]
            wv += phi[k, i] * y[2 + n + nl + i]
        for i in range(nl):
            v += psi[k, i] * y[2 + n + i]
        size = max(size, abs(u), abs(wv), abs(v))
    if size > length:
        out[0] = 1.0
        return
    if p[REEL] == TENSION:  # the tension at O is the law's command (GalerkinModel.left_regime)
        return
    z0, z1, ldd, rate, tcmd, hz0, hz1, kk, r0 = _solve(law, t, y, p)
    tension0 = -(hz0 + ldd * hz1 + kk * ldd + r0)  # GalerkinModel._solve's force_y
    if tension0 < -p[EA] * (p[STRAIN_RTOL] + p[STRAIN_ATOL] / length):
        out[0] = -1.0


@njit(PROBLEM_SIG, cache=True)
def galerkin_diverged(t, y, p, out):
    _galerkin_diverged(None, t, y, p, out)


def galerkin_diverged_law(law, t, y, p, out):
    _galerkin_diverged(law, t, y, p, out)


def compiled_problem(model, coordinates: str = "native", check: bool = True) -> CompiledProblem:
    """The model's equations, for its current law and holding, as a CompiledProblem.

    Build it again after every on_event (holding changes the reel).
    """
    if coordinates != "native":
        raise NotImplementedError("the Galerkin model integrates in its own coordinates only")
    law = cl.compiled_law(model.control)
    p = pack_params(model, law)
    rhs = galerkin_rhs if law.builtin else cl.bind_law(galerkin_rhs_law, law.function)
    diverged = (galerkin_diverged if law.builtin
                else cl.bind_law(galerkin_diverged_law, law.function))
    events = galerkin_events  # (the law enters the events only through the reel limits)
    if not law.builtin and model.limits.any:
        events = cl.bind_law(galerkin_events_law, law.function)
    prob = CompiledProblem(rhs, p, events=events, event_names=EVENT_NAMES,
                           event_direction=EVENT_DIRECTIONS, diverged=diverged,
                           info={"reel": int(p[REEL]), "law": int(p[LAW]),
                                 "law_name": law.name, "law_function": law.function})
    if not law.builtin:  # a nan or an exception of the law ends the run by name
        prob.failure = compiled_failure(law.name, LAW_FAULT)
    if check:
        checked_against_model(model, prob, law, check_against_model)
    return prob


# -- the check against GalerkinModel.rhs ---------------------------------------------
# Relative round-off allowed (of the scale of compare_with_model): both paths call the
# same compiled galerkin_solve and bitwise-equal laws, so they agree bitwise unless the
# compiler schedules the inlined solve differently; without fast-math it may not
# reassociate, so any difference is an ulp of an assembled entry (sums over <= ~100
# quadrature nodes) amplified by the condition of the mass matrix (~4e2, docs): well
# below 100 * 4e2 * 1.1e-16 ~ 5e-12.
CHECK_RTOL = 1e-11


def check_states(model, count: int = 2, seed: int = 0):
    """[(t, y)]: the initial state at t = 0 and `count` random states with a reel.

    Random: lengths between 0.05 and 1 of the larger of l(0) and l_f, lateral modal
    coordinates of 1 to 5 % of it (falling as 1/i), longitudinal of 1e-4, their rates
    of the orbit rate's order, angles up to ~0.1 rad (0 for the simplified system,
    which holds the vertical), and under a tension law a reel rate l' up to 5 m/s
    either way; times up to 2000 s (inside and past a ramp).
    """
    rng = np.random.default_rng(seed)
    y0 = model.initial_state()
    out = [(0.0, y0)] if y0.size == model.n_states else []  # (the layout may have changed)
    n, nl = model.basis.n, model.basis.nl
    N = model.n_coordinates
    lf = getattr(model.control, "final_length", None)
    top = max(model.initial_length, lf or 0.0)
    om = model.system.omega
    lib = 1.0 if model.env.librating else 0.0
    for _ in range(count):
        length = top * rng.uniform(0.05, 1.0)
        i = np.arange(1, n + 1)
        lat = length * rng.uniform(0.01, 0.05) / i
        q = np.concatenate([lib * 0.1 * rng.standard_normal(2),
                            lat * rng.standard_normal(n),
                            1e-4 * length * rng.standard_normal(nl),
                            lat * rng.standard_normal(n)])
        dq = om * np.concatenate([lib * 0.3 * rng.standard_normal(2),
                                  lat * rng.standard_normal(n),
                                  1e-4 * length * rng.standard_normal(nl),
                                  lat * rng.standard_normal(n)])
        tail = [length] + ([5.0 * rng.uniform(-1.0, 1.0)] if model.rate_state else [])
        y = np.concatenate([q, dq, tail])
        assert y.size == 2 * N + len(tail)
        out.append((float(rng.uniform(0.0, 2000.0)), y))
    return out


def compare_with_model(model, prob: CompiledProblem, y, t=0.0):
    """(compiled, model, scale): dy/dt at (t, y) by both, and per component the scale
    of the terms round-off is relative to.

    Velocities and a length-rate law's l' are copies or the same expression: their
    own size. The accelerations z0 + l'' z1 come from one linear solve: the size of
    the whole solution, max|z0| + (|l''| + d) max|z1|, with d the size of the terms
    that cancel in l'': (|T_cmd| + |r0| + |h.z0|) / |h.z1 + k| for a tension law
    (Eq. 8a), 2 |l'| / fd_step for the difference of a length-rate law.
    """
    y = np.ascontiguousarray(y, dtype=float)
    ref = np.asarray(model.rhs(t, y), float)
    got = np.empty_like(ref)
    prob.rhs(t, y, prob.params, got)
    function = prob.info.get("law_function")
    pieces = (solve(t, y, prob.params) if function is None
              else solve_law(function, t, y, prob.params))
    z0, z1, ldd, rate, tcmd, hz0, hz1, kk, r0 = pieces
    reel = prob.params[REEL]
    d = 0.0
    if reel == TENSION or lc.arc_code(prob.params, int(prob.params[LIMITS])) in TENSION_ARCS:
        d = (abs(tcmd) + abs(r0) + abs(hz0)) / abs(hz1 + kk)
    elif reel == LENGTH_RATE:
        d = 2.0 * abs(rate) / model.fd_step
    N = model.n_coordinates
    scale = np.abs(ref).copy()
    scale[N:2 * N] = np.max(np.abs(z0)) + (abs(ldd) + d) * np.max(np.abs(z1))
    if model.rate_state:
        scale[2 * N + 1] = abs(ldd) + d
    return got, ref, scale


def compare_events(model, prob: CompiledProblem, y, t=0.0):
    """[(name, g of model.events(), compiled g)] at (t, y), for the model's events now."""
    return compiled_events(model, prob, y, t)


def check_against_model(model, prob: CompiledProblem, rtol: float = CHECK_RTOL):
    """The compiled rhs == GalerkinModel.rhs at check_states(model), to round-off
    (CHECK_RTOL of compare_with_model's scale), the events' g to round-off of the
    length and the same divergence verdict (models/compiled_check.py); RuntimeError
    otherwise (the model's equations changed)."""
    def compare(model, prob, y, t):
        return (*compare_with_model(model, prob, y, t), 0.0)
    check_compiled_problem(model, prob, check_states(model), compare,
                           "models/galerkin/problem.py", rtol=rtol)


def _diverged(prob, y):
    """galerkin_diverged's verdict at y as its output value (1.0 diverged, 0.0 not)."""
    return 1.0 if compiled_diverged(prob, y) else 0.0
