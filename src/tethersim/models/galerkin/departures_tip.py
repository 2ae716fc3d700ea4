"""`strong_tip`: Eq. (8b) imposed as a boundary condition in strong form.

The exact model tests the v equations with every psi of the v space V, the tip term
m a(l) . dp/dB included, so Eq. (8b) holds only in the weak (integrated) sense. Here V
splits into V0 = {p in V : p(1) = 0} (dimension nl - 1), whose rows have no tip term
and are kept as they are (strong and weak forms agree there), and the one direction
that carries the tip, whose row is replaced by the subsatellite's own equation

    m a_y(l) + T_y(l) = 0,   T_y(l) = EA eps(l) (Eq. 5, eps of Eq. 4 at y = l),

a_y(l) = c1(l) l'' + e . B_t'' + [l'^2 c2 + (omega x (omega x p))_y + g_y](l) (u = w = 0
at the tip, so no libration acceleration enters it; e = psi_t(1)). The tip row is the
weak row minus the projection of the field equation's residual on that direction: the
tau method, with the field equation's residual left free along one direction of V.

Rows in the orthonormal v coordinates of reference.assemble: a Householder reflector H
(H e = |e| e_1, symmetric and orthogonal) rotates the v rows so that rows 1.. are tested
with functions of V0, and row 0 becomes the tip's. The v block of the new mass matrix is
[m e^T; rl H_(1..)]: nonsingular (e is orthogonal to the rows of H_(1..)).
Eq. (8a) is the same equation; its h, k, r0 are those of the exact model. Written for
the circular orbit and the simplified system without damping or added forces; a force
departure's change D (departures_kernel.py) is carried through.
"""
from __future__ import annotations

import numpy as np



def _reflector(e):
    """H symmetric orthogonal with H e = s |e| e_1 (s = +-1, Householder)."""
    v = np.array(e, dtype=float)
    v[0] += np.copysign(np.linalg.norm(v), v[0])
    return np.eye(v.size) - 2.0 * np.outer(v, v) / (v @ v)


def tip_terms(basis, env, params, q, dq, length, rate):
    """(a0_y, c1, T_y) at the tip: a_y(l) = a0_y + c1 l'' + e . B_t'', and EA eps(l).

    At the tip p = (0, eta, 0) and Dp/Dt = (0, eta', 0) (u = w = 0 there at all times), so
    of Eq. (3b) only D2eta/Dt2 = l'' c1 + l'^2 c2 + psi(1) . B'', the centripetal
    -eta (omega_x^2 + omega_z^2) and gravity remain."""
    _, mass, ea, nonlinear = params
    n, nl = basis.n, basis.nl
    th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    ell = float(length)
    S, Sy, c1, c2 = (float(a[0]) for a in env.static(np.array([ell]), ell))
    A, B, C = q[2:2 + n], q[2 + n:2 + n + nl], q[2 + n + nl:]
    eta = S + basis.psi_end @ B
    om_t = env.frame_rate + dth
    gy = env.gravity(np.array([[0.0, eta, 0.0]]), ct, st, cp, sp)[0, 1]
    a0y = rate * rate * c2 - eta * ((om_t * cp) ** 2 + dph * dph) + gy
    k = np.arange(1, n + 1) * np.pi
    slope = k * np.cos(k)  # phi_i'(1) in xi
    eps = (ell * Sy + basis.dpsi_end @ B) / ell - 1.0
    if nonlinear:
        eps += 0.5 * ((slope @ A) ** 2 + (slope @ C) ** 2) / ell**2
    return float(a0y), c1, ea * eps


def strong_tip_solve(basis, env, params, q, dq, length, rate, system, dz0=None):
    """(z0, z1, h.zt0, h.zt1, k, r0) as the model's _modal_solve, with the tip row in
    strong form. system: the exact (M, f, g, h, k, r0) of reference.assemble (or the
    kernel's, the same equations); dz0: a force departure's change of z0 (paper
    coordinates), or None."""
    M, f, g, h, k, r0 = system
    mass = params[1]
    n, nl = basis.n, basis.nl
    N = M.shape[0]
    ib = slice(2 + n, 2 + n + nl)
    s = 0 if env.librating else 2
    M, f, g = np.array(M, dtype=float), np.array(f, dtype=float), np.array(g, dtype=float)
    if dz0 is not None:  # the force departure's D = M (its z0 - the exact z0), tilde coordinates
        dzt = np.array(dz0, dtype=float)
        dzt[ib] = np.linalg.solve(basis.to_tilde, dzt[ib])
        dzt[:s] = 0.0
        f[s:] -= M[s:, s:] @ dzt[s:]
    e = basis.psit_end
    H = _reflector(e)
    M[ib] = H @ M[ib]
    f[ib] = H @ f[ib]
    g[ib] = H @ g[ib]
    a0y, c1, ty = tip_terms(basis, env, params, q, dq, length, rate)
    row = 2 + n
    M[row] = 0.0
    M[row, ib] = mass * e
    f[row] = mass * a0y + ty
    g[row] = mass * c1
    zt = np.zeros((N, 2))
    zt[s:] = np.linalg.solve(M[s:, s:], -np.column_stack([f[s:], g[s:]]))
    z = zt.copy()
    z[ib] = basis.to_tilde @ zt[ib]
    return z[:, 0], z[:, 1], h @ zt[:, 0], h @ zt[:, 1], k, r0
