"""The Galerkin model as a CompiledProblem, for integrate_segment(method="DOP853-compiled").

Supported: constant length (no control law, or a reel law that holds l_f). The
parameter vector packs the scalars and the shape tables of basis.py; the
compiled right-hand side unpacks them and calls compiled.galerkin_solve, so the
whole time loop runs without Python. A length that changes under a control law
needs the (Python) law at every evaluation: use method "DOP853" then.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ...integrate.compiled import CompiledProblem
from ...integrate.dop853_compiled import PROBLEM_SIG
from .compiled import galerkin_solve

HEADER = 16  # n, nl, Q, rho, m, EA, nonlinear, kind, frame_rate, omega, k1, k2, g, librating, floor


def pack_params(model) -> np.ndarray:
    b = model.basis
    rho, mass, ea, nonlinear = model._params
    kind, frame_rate, omega, k1, k2, grav, librating = model.env.compiled_parameters()
    head = np.zeros(HEADER)
    head[:15] = [b.n, b.nl, b.order, rho, mass, ea, float(nonlinear), kind, frame_rate, omega,
                 k1, k2, grav, float(librating), model.min_length]
    tables = [b.xi, b.w, b.phi, b.dphi, b.chi_phi, b.kap_phi, b.psi, b.dpsi, b.chi_psi,
              b.kap_psi, b.w_psit, b.w_dpsit, b.psit_end, b.to_tilde]
    return np.concatenate([head] + [np.ascontiguousarray(a, dtype=float).ravel() for a in tables])


@njit(cache=True)
def _unpack(p):
    n, nl, Q = int(p[0]), int(p[1]), int(p[2])
    k = HEADER
    xi = p[k:k + Q]; k += Q
    w = p[k:k + Q]; k += Q
    out = []
    for _ in range(4):
        out.append(p[k:k + Q * n].reshape((Q, n))); k += Q * n
    phi, dphi, chi_phi, kap_phi = out[0], out[1], out[2], out[3]
    out2 = []
    for _ in range(4):
        out2.append(p[k:k + Q * nl].reshape((Q, nl))); k += Q * nl
    psi, dpsi, chi_psi, kap_psi = out2[0], out2[1], out2[2], out2[3]
    w_psit = p[k:k + nl * Q].reshape((nl, Q)); k += nl * Q
    w_dpsit = p[k:k + nl * Q].reshape((nl, Q)); k += nl * Q
    psit_end = p[k:k + nl]; k += nl
    to_tilde = p[k:k + nl * nl].reshape((nl, nl))
    return (xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
            psit_end, to_tilde)


@njit(PROBLEM_SIG, cache=True)
def galerkin_rhs(t, y, p, dydt):
    """dy/dt of the state [q, q', l] at constant length; p from pack_params."""
    n, nl = int(p[0]), int(p[1])
    N = 2 + 2 * n + nl
    (xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
     psit_end, to_tilde) = _unpack(p)
    z0, z1, hz0, hz1, kk, r0 = galerkin_solve(
        xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
        psit_end, to_tilde, y[:N], y[N:2 * N], y[2 * N], 0.0, p[3], p[4], p[5], p[6] != 0.0,
        int(p[7]), p[8], p[9], p[10], p[11], p[12], p[13] != 0.0)
    for i in range(N):
        dydt[i] = y[N + i]
        dydt[N + i] = z0[i]
    dydt[2 * N] = 0.0


@njit(PROBLEM_SIG, cache=True)
def galerkin_events(t, y, p, out):
    n, nl = int(p[0]), int(p[1])
    out[0] = y[2 * (2 + 2 * n + nl)] - p[14]  # length_floor


@njit(PROBLEM_SIG, cache=True)
def galerkin_diverged(t, y, p, out):
    """GalerkinModel.diverged: non-finite, l <= 0, or a displacement field beyond l."""
    n, nl, Q = int(p[0]), int(p[1]), int(p[2])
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
    phi, psi = tables[2], tables[6]
    end = 0.0
    for i in range(nl):
        end += y[2 + n + i]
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


def compiled_problem(model, coordinates: str = "native") -> CompiledProblem:
    if coordinates != "native":
        raise NotImplementedError("the Galerkin model integrates in its own coordinates only")
    if model.control.mode != "none" and not model.holding:
        raise NotImplementedError("DOP853-compiled: Galerkin model with a control law "
                                  "(changing length) not supported yet; use 'DOP853'")
    p = pack_params(model)
    prob = CompiledProblem(galerkin_rhs, p, events=galerkin_events,
                           event_names=("length_floor",), event_direction=(-1.0,),
                           diverged=galerkin_diverged)
    y0 = model.initial_state()
    rng = np.random.default_rng(0)
    for y in (y0, y0 + 1e-3 * rng.standard_normal(y0.size) * (np.arange(y0.size) < y0.size - 1)):
        out = np.empty_like(y)
        galerkin_rhs(0.0, y, p, out)
        ref = model.rhs(0.0, y)
        if not np.allclose(out, ref, rtol=1e-12, atol=1e-14 * np.max(np.abs(ref))):
            raise RuntimeError("compiled Galerkin right-hand side differs from GalerkinModel.rhs")
    return prob
