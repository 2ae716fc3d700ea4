"""The Galerkin right-hand side of kernel.py as products of precomputed tables.

For the longitudinal bases whose mass matrix is solved in closed form ("legendre",
"rod_modes": kernel.galerkin_solve_structured) the same equations are evaluated in
three passes instead of one loop over the nodes with the modes inside:

1. the fields at all Q nodes at once, sum_i c_i T_i(xi_k) for the shape tables T
   (basis.py's, transposed so that the inner loop runs over the nodes: `Basis.rows`);
2. the pointwise terms (acceleration, tension, the libration rows' virtual
   displacements) node by node;
3. the projections onto the test functions, dot products over the nodes with the
   weighted tables.

Each pass is a loop over contiguous node arrays that the compiler vectorises, where
the one-loop form accumulated short sums over 7 modes at each node. The modal block
of M is not assembled (the closed-form solve needs only rho l, m and psi_t(1)); the
libration rows are. The results equal kernel.galerkin_solve_structured's to round-off
(the sums run in another order; tests/physics/test_galerkin_tables.py). Added forces
are evaluated by kernel.py (galerkin_solve_tables hands them over).
"""
from __future__ import annotations

import numpy as np

from ...environment.base import ORBITING
from ...environment.orbiting import static_factors
from ...environment.compiled import force_count
from ...integrate.jit import njit
from .kernel import _finish, _k_solve, _static, galerkin_solve_structured

# Basis.rows: the row blocks, each (count, Q), in this order (n lateral, nl longitudinal
# rows each): phi, chi_phi, kap_phi, dphi, w phi, w dphi, psi, chi_psi, kap_psi, dpsi
(R_PHI, R_CHI, R_KAP, R_DPHI, R_WPHI, R_WDPHI) = range(6)
(R_PSI, R_CHIPSI, R_KAPPSI, R_DPSI) = range(4)
# the fields of pass 1, rows of the scratch array
(F_U, F_W, F_UD, F_WD, F_UDD, F_WDD, F_UL, F_WL, F_UXI, F_WXI, F_ETA, F_ETAD, F_ETADD,
 F_ETAL, F_ETAXI, F_RATE, F_AX, F_AY, F_AZ, F_TU, F_TW, F_TEN, F_JTX, F_JTY, F_JTZ,
 F_ONE, N_FIELDS) = range(27)

FM = {"contract"}  # FMA contraction (as integrate/dop853.py), in the loops over the nodes,
# which call nothing of kernel.py (their callees would be compiled with these flags)
# the sums over the nodes may also be reassociated (vectorised): another order of the
# same terms, which changes the result by round-off only
SUMS = {"contract", "reassoc"}


def table_rows(b) -> np.ndarray:
    """Basis.rows for the tables of basis b (the order of the R_ constants)."""
    lat = [b.phi, b.chi_phi, b.kap_phi, b.dphi, b.w[:, None] * b.phi, b.w[:, None] * b.dphi]
    lon = [b.psi, b.chi_psi, b.kap_psi, b.dpsi]
    return np.ascontiguousarray(np.vstack([t.T for t in lat + lon]), dtype=float)


@njit(cache=True, fastmath=FM, inline="always")
def _combine(rows, r0, count, x, x0, out):
    """out = sum_i x[x0 + i] rows[r0 + i] (over the nodes), two rows a pass (half the
    loads and stores of out)."""
    Q = out.size
    i = 0
    if count % 2 == 1:
        c = x[x0]
        for k in range(Q):
            out[k] = c * rows[r0, k]
        i = 1
    else:
        for k in range(Q):
            out[k] = 0.0
    while i < count:
        a, b = x[x0 + i], x[x0 + i + 1]
        for k in range(Q):
            out[k] += a * rows[r0 + i, k] + b * rows[r0 + i + 1, k]
        i += 2


@njit(cache=True, fastmath=SUMS)
def _project(rows, r0, count, v, scale, out, o):
    """out[o + i] = scale * rows[r0 + i] . v for i < count (sums over the nodes)."""
    for i in range(count):
        s = 0.0
        for k in range(v.size):
            s += rows[r0 + i, k] * v[k]
        out[o + i] = scale * s


@njit(cache=True, fastmath=SUMS)
def _wsum(w, a, b):
    """sum_k w_k a_k b_k."""
    s = 0.0
    for k in range(w.size):
        s += w[k] * a[k] * b[k]
    return s


@njit(cache=True, fastmath=FM)
def _fields(rows, xi, q, dq, length, ld, n, nl, kind, k1, k2, grav, ea, mass, rho,
            nonlinear, damped, F, tmp):
    """Pass 1: the displacement fields and their material rates at the nodes (F rows)."""
    Q = xi.size
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    lam = ld / length
    lam2 = lam * lam
    lat = 0
    lon = 6 * n
    _combine(rows, lat + R_PHI * n, n, q, ia, F[F_U])
    _combine(rows, lat + R_PHI * n, n, q, ic, F[F_W])
    _combine(rows, lat + R_DPHI * n, n, q, ia, F[F_UXI])
    _combine(rows, lat + R_DPHI * n, n, q, ic, F[F_WXI])
    _combine(rows, lat + R_CHI * n, n, q, ia, F[F_UL])
    _combine(rows, lat + R_CHI * n, n, q, ic, F[F_WL])
    _combine(rows, lon + R_PSI * nl, nl, q, ib, F[F_ETA])
    _combine(rows, lon + R_CHIPSI * nl, nl, q, ib, F[F_ETAL])
    _combine(rows, lon + R_DPSI * nl, nl, q, ib, F[F_ETAXI])
    # velocities: phi dA + lam chi A; accelerations: 2 lam chi dA + lam^2 (kap - 2 chi) A
    _combine(rows, lat + R_PHI * n, n, dq, ia, F[F_UD])
    _combine(rows, lat + R_PHI * n, n, dq, ic, F[F_WD])
    _combine(rows, lon + R_PSI * nl, nl, dq, ib, F[F_ETAD])
    _combine(rows, lat + R_CHI * n, n, dq, ia, F[F_UDD])
    _combine(rows, lat + R_CHI * n, n, dq, ic, F[F_WDD])
    _combine(rows, lon + R_CHIPSI * nl, nl, dq, ib, F[F_ETADD])
    kap_u, kap_w, kap_v = tmp[0], tmp[1], tmp[2]
    _combine(rows, lat + R_KAP * n, n, q, ia, kap_u)
    _combine(rows, lat + R_KAP * n, n, q, ic, kap_w)
    _combine(rows, lon + R_KAPPSI * nl, nl, q, ib, kap_v)
    if damped:  # eps' at constant length (reference.strain_rate)
        d_u, d_w = tmp[3], tmp[4]
        _combine(rows, lon + R_DPSI * nl, nl, dq, ib, F[F_RATE])
        _combine(rows, lat + R_DPHI * n, n, dq, ia, d_u)
        _combine(rows, lat + R_DPHI * n, n, dq, ic, d_w)
        for k in range(Q):
            r = F[F_RATE, k] / length
            if nonlinear:
                r += (F[F_UXI, k] * d_u[k] + F[F_WXI, k] * d_w[k]) / length ** 2
            F[F_RATE, k] = r
    # the static shape S(y, l): its l-dependent factors once, then per node
    if kind == ORBITING:
        b, b1, b2 = static_factors(length, k1, k2)
    else:
        cc = grav / ea
    for k in range(Q):
        y = length * xi[k]
        if kind == ORBITING:
            sn, cs = np.sin(k1 * y), np.cos(k1 * y)
            S, Sy = b * sn, b * k1 * cs
            c1 = b * k1 * cs + b1 * sn
            c2 = -b * k1 * k1 * sn + 2.0 * b1 * k1 * cs + b2 * sn
        else:
            S = y + cc * ((mass + rho * length) * y - 0.5 * rho * y * y)
            Sy = 1.0 + cc * (mass + rho * length - rho * y)
            c1 = 1.0 + cc * (mass + rho * length)
            c2 = cc * rho
        xa, xc, xv = F[F_UL, k], F[F_WL, k], F[F_ETAL, k]
        F[F_UD, k] += lam * xa
        F[F_WD, k] += lam * xc
        F[F_ETAD, k] += lam * xv + ld * c1
        F[F_UDD, k] = 2.0 * lam * F[F_UDD, k] + lam2 * (kap_u[k] - 2.0 * xa)
        F[F_WDD, k] = 2.0 * lam * F[F_WDD, k] + lam2 * (kap_w[k] - 2.0 * xc)
        F[F_ETADD, k] = (2.0 * lam * F[F_ETADD, k] + lam2 * (kap_v[k] - 2.0 * xv)
                         + ld * ld * c2)
        F[F_UL, k] = xa / length
        F[F_WL, k] = xc / length
        F[F_ETAL, k] = c1 + xv / length
        F[F_ETA, k] += S
        F[F_ETAXI, k] += length * Sy


@njit(cache=True)
def galerkin_solve_tables(xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi,
                          w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows,
                          q, dq, length, ld, rho, mass, ea, nonlinear, kind, frame_rate,
                          omega, k1, k2, grav, librating, t, forces, frame_accel, damping):
    """kernel.galerkin_solve_structured's results (arguments: its own, and `rows`,
    Basis.rows), evaluated by table products (module doc)."""
    if force_count(forces) > 0:
        return galerkin_solve_structured(
            xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit,
            w_dpsit, psit_end, to_tilde, psi_end, q, dq, length, ld, rho, mass, ea,
            nonlinear, kind, frame_rate, omega, k1, k2, grav, librating, t, forces,
            frame_accel, damping)
    return tables_solve(xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows,
                        phi.shape[1], q, dq, length, ld, rho, mass, ea, nonlinear, kind,
                        frame_rate, omega, k1, k2, grav, librating, frame_accel, damping)


# without fast-math: a njit function that a fast-math function calls is compiled with
# the caller's flags, and kernel._static (called here) must stay the node loop's own
@njit(cache=True)
def tables_solve(xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows, n, q, dq,
                 length, ld, rho, mass, ea, nonlinear, kind, frame_rate, omega, k1, k2, grav,
                 librating, frame_accel, damping):
    """galerkin_solve_tables without added forces, from the tables it reads (n lateral
    modes; the compiled problem calls it with no more than these unpacked)."""
    Q = xi.size
    nl = psit_end.size
    N = 2 + 2 * n + nl
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    om_t = frame_rate + dth
    wx, wy, wz = om_t * cp, -om_t * sp, dph
    odx, ody = -om_t * dph * sp, -om_t * dph * cp  # omega_dot without theta'', phi''
    if frame_accel != 0.0:  # the Keplerian frame's nu'' x_hat
        odx += frame_accel * cp
        ody -= frame_accel * sp
    yx, yy, yz = ct * sp, ct * cp, -st  # LVLH Y in body components
    rl = rho * length
    F = np.empty((N_FIELDS, Q))
    tmp = np.empty((5, Q))
    damped = damping != 0.0
    _fields(rows, xi, q, dq, length, ld, n, nl, kind, k1, k2, grav, ea, mass, rho,
            nonlinear, damped, F, tmp)
    _pointwise(F, xi, length, ea, omega, grav, kind, nonlinear, damped, damping, librating,
               wx, wy, wz, odx, ody, yx, yy, yz, cp, sp)
    # the subsatellite's terms: v(l) from psi(1), no lateral motion, no slope terms
    S, _, c1, c2 = _static(kind, length, length, k1, k2, grav, ea, mass, rho)
    py, vy = S, ld * c1
    for i in range(nl):
        py += psi_end[i] * q[ib + i]
        vy += psi_end[i] * dq[ib + i]
    ax_e, ay_e, az_e = _acceleration(0.0, py, 0.0, 0.0, vy, 0.0, 0.0, ld * ld * c2, 0.0,
                                     omega, grav, kind, wx, wy, wz, odx, ody, yx, yy, yz)
    etal_e = c1
    # pass 3: the projections onto the test functions, and the Eq. (8a) pieces
    rhs = np.zeros((N, 2))  # columns: -f, -g
    hrow = np.zeros(N)
    lib = np.zeros((2, N))  # the libration rows of M
    proj = np.empty(max(n, nl))
    proj2 = np.empty(max(n, nl))
    lat, lon = 0, 6 * n
    rw, rd = lat + R_WPHI * n, lat + R_WDPHI * n
    for o in (ia, ic):  # u (a_x, T u_y), w (a_z, T w_y)
        fa, ft, fl = (F_AX, F_TU, F_UL) if o == ia else (F_AZ, F_TW, F_WL)
        _project(rows, rw, n, F[fa], -rl, proj, 0)
        _project(rows, rd, n, F[ft], -1.0, proj2, 0)
        for i in range(n):
            rhs[o + i, 0] = proj[i] + proj2[i]
        _project(rows, rw, n, F[fl], -rl, proj, 0)
        for i in range(n):
            rhs[o + i, 1] = proj[i]
    _project(w_psit, 0, nl, F[F_AY], -rl, proj, 0)
    _project(w_dpsit, 0, nl, F[F_TEN], -1.0, proj2, 0)
    for i in range(nl):
        e = psit_end[i]
        rhs[ib + i, 0] = proj[i] + proj2[i] - mass * ay_e * e
    _project(w_psit, 0, nl, F[F_ETAL], -rl, proj, 0)
    _project(w_psit, 0, nl, F[F_ONE], rl, proj2, 0)
    for i in range(nl):
        e = psit_end[i]
        rhs[ib + i, 1] = proj[i] - mass * etal_e * e
        hrow[ib + i] = proj2[i] + mass * e
    kk = rl * _wsum(w, F[F_ETAL], F[F_ONE]) + mass * etal_e
    r0 = rl * _wsum(w, F[F_AY], F[F_ONE]) + mass * ay_e
    if librating:
        _project(rows, rw, n, F[F_JTX], rl, lib[0], ia)
        _project(rows, rw, n, F[F_JTZ], rl, lib[0], ic)
        _project(rows, rw, n, F[F_ETA], -rl, lib[1], ia)  # jp = (-eta, u, 0)
        _project(w_psit, 0, nl, F[F_JTY], rl, lib[0], ib)
        _project(w_psit, 0, nl, F[F_U], rl, lib[1], ib)
        jtz_e, jpx_e = cp * py, -py  # jt = (0, 0, cos(phi) eta), jp = (-eta, 0, 0) at l
        # the node sums of the libration rows: jt = (-sp w, -cp w, cp eta + sp u)
        U, Wf, E = F[F_U], F[F_W], F[F_ETA]
        jtx, jty, jtz = F[F_JTX], F[F_JTY], F[F_JTZ]
        lib[0, 0] = rl * (_wsum(w, jtx, jtx) + _wsum(w, jty, jty) + _wsum(w, jtz, jtz)) \
            + mass * jtz_e * jtz_e
        lib[0, 1] = rl * (-_wsum(w, jtx, E) + _wsum(w, jty, U))
        lib[1, 1] = rl * (_wsum(w, E, E) + _wsum(w, U, U)) + mass * jpx_e * jpx_e
        lib[1, 0] = lib[0, 1]
        rhs[0, 0] = -rl * (_wsum(w, jtx, F[F_AX]) + _wsum(w, jty, F[F_AY])
                           + _wsum(w, jtz, F[F_AZ])) - mass * jtz_e * az_e
        rhs[1, 0] = -rl * (-_wsum(w, E, F[F_AX]) + _wsum(w, U, F[F_AY])) - mass * jpx_e * ax_e
        # (the subsatellite has no l' slope terms: no end terms in the g column)
        rhs[0, 1] = -rl * (_wsum(w, jtx, F[F_UL]) + _wsum(w, jty, F[F_ETAL])
                           + _wsum(w, jtz, F[F_WL]))
        rhs[1, 1] = -rl * (-_wsum(w, E, F[F_UL]) + _wsum(w, U, F[F_ETAL]))
        hrow[0] = rl * _wsum(w, jty, F[F_ONE])
        hrow[1] = rl * _wsum(w, U, F[F_ONE])
    zt = _bordered_solve(lib, rhs, n, nl, rl, mass, psit_end, librating)
    return _finish(zt, hrow, kk, r0, to_tilde, n, nl)


@njit(cache=True, fastmath=FM, inline="always")
def _acceleration(px, py, pz, vx, vy, vz, udd, etadd, wdd, omega, grav, kind, wx, wy, wz,
                  odx, ody, yx, yy, yz):
    """Eq. (3)'s a at a point of body position p, material velocity v and material
    acceleration (udd, etadd, wdd) in the rotating body frame, gravity included."""
    cx, cy, cz = wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px
    ccx, ccy, ccz = wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx
    vvx, vvy, vvz = wy * vz - wz * vy, wz * vx - wx * vz, wx * vy - wy * vx
    ax = udd + ody * pz + 2 * vvx + ccx
    ay = etadd - odx * pz + 2 * vvy + ccy
    az = wdd + odx * py - ody * px + 2 * vvz + ccz
    if kind == ORBITING:
        om2 = omega * omega
        pY = px * yx + py * yy + pz * yz
        ax += om2 * (px - 3 * pY * yx)
        ay += om2 * (py - 3 * pY * yy)
        az += om2 * (pz - 3 * pY * yz)
    else:
        ax -= grav * yx
        ay -= grav * yy
        az -= grav * yz
    return ax, ay, az


@njit(cache=True, fastmath=FM)
def _pointwise(F, xi, length, ea, omega, grav, kind, nonlinear, damped, damping, librating,
               wx, wy, wz, odx, ody, yx, yy, yz, cp, sp):
    """Pass 2: the acceleration, the tension and its slope terms at the nodes (F rows),
    and the libration rows' virtual displacement jt = X x p (jp = z_b x p = (-eta, u, 0)
    is read from the fields)."""
    for k in range(xi.size):
        px, py, pz = F[F_U, k], F[F_ETA, k], F[F_W, k]
        ax, ay, az = _acceleration(px, py, pz, F[F_UD, k], F[F_ETAD, k], F[F_WD, k],
                                   F[F_UDD, k], F[F_ETADD, k], F[F_WDD, k], omega, grav,
                                   kind, wx, wy, wz, odx, ody, yx, yy, yz)
        F[F_AX, k], F[F_AY, k], F[F_AZ, k] = ax, ay, az
        uxi, wxi = F[F_UXI, k], F[F_WXI, k]
        eps = F[F_ETAXI, k] / length - 1.0
        if nonlinear:
            eps += 0.5 * (uxi * uxi + wxi * wxi) / length ** 2
        ten = ea * eps
        if damped:
            ten += damping * F[F_RATE, k]
        F[F_TEN, k] = ten
        F[F_TU, k] = ten * uxi / length
        F[F_TW, k] = ten * wxi / length
        F[F_ONE, k] = 1.0
        if librating:
            F[F_JTX, k], F[F_JTY, k], F[F_JTZ, k] = -sp * pz, -cp * pz, cp * py + sp * px


@njit(cache=True)
def _bordered_solve(lib, rhs, n, nl, rl, mass, e, librating):
    """M z = rhs with M's modal block K in closed form (kernel._k_solve) bordered by the
    libration rows lib (2, N): kernel.galerkin_solve_structured's solve."""
    N = rhs.shape[0]
    zt = np.zeros((N, 2))
    if not librating:
        for c in range(2):
            for i in range(2, N):
                zt[i, c] = rhs[i, c]
            _k_solve(zt[2:, c], n, nl, rl, mass, e)
        return zt
    W = np.empty((N - 2, 2))
    kr = np.empty((N - 2, 2))
    for c in range(2):
        for i in range(2, N):
            W[i - 2, c] = lib[c, i]
            kr[i - 2, c] = rhs[i, c]
        _k_solve(W[:, c], n, nl, rl, mass, e)
        _k_solve(kr[:, c], n, nl, rl, mass, e)
    s00, s01, s11 = lib[0, 0], lib[0, 1], lib[1, 1]
    for i in range(2, N):
        s00 -= lib[0, i] * W[i - 2, 0]
        s01 -= lib[0, i] * W[i - 2, 1]
        s11 -= lib[1, i] * W[i - 2, 1]
    det = s00 * s11 - s01 * s01
    for c in range(2):
        b0, b1 = rhs[0, c], rhs[1, c]
        for i in range(2, N):
            b0 -= lib[0, i] * kr[i - 2, c]
            b1 -= lib[1, i] * kr[i - 2, c]
        z0 = (s11 * b0 - s01 * b1) / det
        z1 = (s00 * b1 - s01 * b0) / det
        zt[0, c], zt[1, c] = z0, z1
        for i in range(2, N):
            zt[i, c] = kr[i - 2, c] - W[i - 2, 0] * z0 - W[i - 2, 1] * z1
    return zt
