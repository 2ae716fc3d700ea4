"""The Galerkin right-hand side of kernel.py as products of precomputed tables.

For the longitudinal bases whose mass matrix is solved in closed form ("legendre",
"rod_modes": kernel.galerkin_solve_structured) the same equations are evaluated in
three passes instead of one loop over the nodes with the modes inside:

1. the fields at all Q nodes at once, sum_i c_i T_i(xi_k) for the shape tables T
   (basis.py's, transposed so that the inner loop runs over the nodes: `Basis.rows`),
   four rows a pass, two fields a pass where they share the rows; then one loop over
   the nodes for the pointwise terms (acceleration, tension, the libration rows'
   virtual displacements);
2. the projections onto the test functions, dot products over the nodes with the
   weighted tables, several sums a pass;
3. the closed-form solve (kernel._k_solve's, both columns at once) and the Eq. (8a)
   pieces.

Each pass is a loop over contiguous node arrays that the compiler vectorises, where
the one-loop form accumulated short sums over 7 modes at each node. The modal block
of M is not assembled (the closed-form solve needs only rho l, m and psi_t(1)); the
libration rows are. Every array lives in a workspace handed in by the caller
(`work_size` float64; the compiled problem keeps it in its parameter vector), so a
call allocates nothing. The results equal kernel.galerkin_solve_structured's to
round-off (the sums run in another order; tests/physics/test_galerkin_tables.py).
Added forces are evaluated by kernel.py (galerkin_solve_tables hands them over).
"""
from __future__ import annotations

import numpy as np

from ...environment.base import ORBITING
from ...environment.orbiting import static_factors
from ...environment.compiled import force_count
from ...integrate.jit import njit
from ...integrate.workspace import padded, workspace_view
from .kernel import _static, frame_kinematics, galerkin_solve_structured

# Basis.rows: the row blocks, each (count, Q), in this order (n lateral, nl longitudinal
# rows each): phi, chi_phi, kap_phi, dphi, w phi, w dphi, psi, chi_psi, kap_psi, dpsi
(R_PHI, R_CHI, R_KAP, R_DPHI, R_WPHI, R_WDPHI) = range(6)
(R_PSI, R_CHIPSI, R_KAPPSI, R_DPSI) = range(4)
# the fields at the nodes, rows of the workspace's first array
(F_U, F_W, F_UD, F_WD, F_UDD, F_WDD, F_UL, F_WL, F_UXI, F_WXI, F_ETA, F_ETAD, F_ETADD,
 F_ETAL, F_ETAXI, F_RATE, F_AX, F_AY, F_AZ, F_TU, F_TW, F_TEN, F_JTX, F_JTY, F_JTZ,
 F_KAPU, F_KAPW, F_KAPV, F_DU, F_DW, N_FIELDS) = range(31)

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


@njit(cache=True)
def _layout(n, nl, Q):
    """Offsets in the workspace (whole 64-byte lines from its start): fields
    (N_FIELDS, Q), rhs (N, 2), hrow (N), lib (2, N), W (N - 2, 2), z0 and z1 (N each);
    and the size."""
    N = 2 + 2 * n + nl
    o_rhs = padded(N_FIELDS * Q)
    o_hrow = o_rhs + padded(2 * N)
    o_lib = o_hrow + padded(N)
    o_w = o_lib + padded(2 * N)
    o_z0 = o_w + padded(2 * N)
    o_z1 = o_z0 + padded(N)
    return o_rhs, o_hrow, o_lib, o_w, o_z0, o_z1, o_z1 + padded(N)


def work_size(n: int, nl: int, Q: int) -> int:
    """float64 of the workspace tables_solve needs for n lateral, nl longitudinal modes
    and Q nodes."""
    return int(_layout(n, nl, Q)[-1])


@njit(cache=True, fastmath=FM, inline="always")
def _combine(rows, r0, count, x, x0, out):
    """out = sum_i x[x0 + i] rows[r0 + i] (over the nodes), four rows a pass (a quarter
    of the loads and stores of out). One output a loop: with more, the compiler's
    run-time overlap checks between the arrays exceed its limit and it does not
    vectorise the loop (measured 2x slower)."""
    Q = out.size
    rem = count % 4
    if rem == 0:
        for k in range(Q):
            out[k] = 0.0
    elif rem == 1:
        c = x[x0]
        for k in range(Q):
            out[k] = c * rows[r0, k]
    elif rem == 2:
        c, d = x[x0], x[x0 + 1]
        for k in range(Q):
            out[k] = c * rows[r0, k] + d * rows[r0 + 1, k]
    else:
        c, d, e = x[x0], x[x0 + 1], x[x0 + 2]
        for k in range(Q):
            out[k] = c * rows[r0, k] + d * rows[r0 + 1, k] + e * rows[r0 + 2, k]
    i = rem
    while i < count:
        a, b, c, d = x[x0 + i], x[x0 + i + 1], x[x0 + i + 2], x[x0 + i + 3]
        for k in range(Q):
            out[k] += ((a * rows[r0 + i, k] + b * rows[r0 + i + 1, k])
                       + (c * rows[r0 + i + 2, k] + d * rows[r0 + i + 3, k]))
        i += 4


@njit(cache=True, fastmath=FM, inline="always")
def _combine2(rows, r0, count, x, x0, y, y0, out, out2):
    """_combine for two coefficient vectors x[x0:], y[y0:] of the same table rows (each
    row loaded once for both; two outputs stay under the compiler's overlap checks'
    limit: 1.5x faster than two _combine, measured)."""
    Q = out.size
    rem = count % 4
    if rem == 0:
        for k in range(Q):
            out[k] = 0.0
            out2[k] = 0.0
    elif rem == 1:
        a, A = x[x0], y[y0]
        for k in range(Q):
            t = rows[r0, k]
            out[k] = a * t
            out2[k] = A * t
    elif rem == 2:
        a, b, A, B = x[x0], x[x0 + 1], y[y0], y[y0 + 1]
        for k in range(Q):
            t, u = rows[r0, k], rows[r0 + 1, k]
            out[k] = a * t + b * u
            out2[k] = A * t + B * u
    else:
        a, b, c, A, B, C = x[x0], x[x0 + 1], x[x0 + 2], y[y0], y[y0 + 1], y[y0 + 2]
        for k in range(Q):
            t, u, v = rows[r0, k], rows[r0 + 1, k], rows[r0 + 2, k]
            out[k] = a * t + b * u + c * v
            out2[k] = A * t + B * u + C * v
    i = rem
    while i < count:
        a, b, c, d = x[x0 + i], x[x0 + i + 1], x[x0 + i + 2], x[x0 + i + 3]
        A, B, C, D = y[y0 + i], y[y0 + i + 1], y[y0 + i + 2], y[y0 + i + 3]
        for k in range(Q):
            t, u = rows[r0 + i, k], rows[r0 + i + 1, k]
            v, s = rows[r0 + i + 2, k], rows[r0 + i + 3, k]
            out[k] += (a * t + b * u) + (c * v + d * s)
            out2[k] += (A * t + B * u) + (C * v + D * s)
        i += 4


@njit(cache=True, fastmath=FM)
def _nodes(rows, xi, q, dq, length, ld, n, nl, kind, k1, k2, grav, ea, mass, rho,
           nonlinear, damped, damping, librating, omega, wx, wy, wz, odx, ody, yx, yy, yz,
           cp, sp, F):
    """Pass 1: the displacement fields and their material rates at the nodes, then node
    by node the acceleration, the tension and its slope terms, and the libration rows'
    virtual displacement jt = X x p (jp = z_b x p = (-eta, u, 0) is read from the
    fields): F rows."""
    Q = xi.size
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    lam = ld / length
    lam2 = lam * lam
    lon = 6 * n
    rp, rc = R_PHI * n, R_CHI * n
    rk, rd = R_KAP * n, R_DPHI * n
    gp, gc = lon + R_PSI * nl, lon + R_CHIPSI * nl
    gk, gd = lon + R_KAPPSI * nl, lon + R_DPSI * nl
    _combine2(rows, rp, n, q, ia, q, ic, F[F_U], F[F_W])
    _combine2(rows, rd, n, q, ia, q, ic, F[F_UXI], F[F_WXI])
    _combine2(rows, rc, n, q, ia, q, ic, F[F_UL], F[F_WL])
    _combine2(rows, rk, n, q, ia, q, ic, F[F_KAPU], F[F_KAPW])
    _combine2(rows, gp, nl, q, ib, dq, ib, F[F_ETA], F[F_ETAD])
    _combine2(rows, gc, nl, q, ib, dq, ib, F[F_ETAL], F[F_ETADD])
    _combine(rows, gk, nl, q, ib, F[F_KAPV])
    # velocities: phi dA + lam chi A; accelerations: 2 lam chi dA + lam^2 (kap - 2 chi) A
    _combine2(rows, rp, n, dq, ia, dq, ic, F[F_UD], F[F_WD])
    _combine2(rows, rc, n, dq, ia, dq, ic, F[F_UDD], F[F_WDD])
    if damped:  # eps' at constant length (reference.strain_rate)
        _combine2(rows, rd, n, dq, ia, dq, ic, F[F_DU], F[F_DW])
        _combine2(rows, gd, nl, q, ib, dq, ib, F[F_ETAXI], F[F_RATE])
    else:
        _combine(rows, gd, nl, q, ib, F[F_ETAXI])
    # the static shape S(y, l): its l-dependent factors once, then per node
    if kind == ORBITING:
        b, b1, b2 = static_factors(length, k1, k2)
    else:
        b, b1, b2 = 0.0, 0.0, 0.0
    cc = grav / ea
    il = 1.0 / length  # (multiplications: seven divisions a node were a third of it)
    il2 = il * il
    # a = a_material + Ap p + 2 omega x v + g0 (_acceleration as one linear map)
    (a11, a12, a13, a21, a22, a23, a31, a32, a33, g0x, g0y, g0z) = _acceleration_map(
        omega, grav, kind, wx, wy, wz, odx, ody, yx, yy, yz)
    w2x, w2y, w2z = 2.0 * wx, 2.0 * wy, 2.0 * wz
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
        vx = F[F_UD, k] + lam * xa
        vz = F[F_WD, k] + lam * xc
        vy = F[F_ETAD, k] + lam * xv + ld * c1
        udd = 2.0 * lam * F[F_UDD, k] + lam2 * (F[F_KAPU, k] - 2.0 * xa)
        wdd = 2.0 * lam * F[F_WDD, k] + lam2 * (F[F_KAPW, k] - 2.0 * xc)
        etadd = (2.0 * lam * F[F_ETADD, k] + lam2 * (F[F_KAPV, k] - 2.0 * xv)
                 + ld * ld * c2)
        F[F_UL, k] = xa * il
        F[F_WL, k] = xc * il
        F[F_ETAL, k] = c1 + xv * il
        px, py, pz = F[F_U, k], F[F_ETA, k] + S, F[F_W, k]
        F[F_ETA, k] = py
        F[F_AX, k] = udd + a11 * px + a12 * py + a13 * pz + (w2y * vz - w2z * vy) + g0x
        F[F_AY, k] = etadd + a21 * px + a22 * py + a23 * pz + (w2z * vx - w2x * vz) + g0y
        F[F_AZ, k] = wdd + a31 * px + a32 * py + a33 * pz + (w2x * vy - w2y * vx) + g0z
        uxi, wxi = F[F_UXI, k], F[F_WXI, k]
        eps = (F[F_ETAXI, k] + length * Sy) * il - 1.0
        if nonlinear:
            eps += 0.5 * (uxi * uxi + wxi * wxi) * il2
        ten = ea * eps
        if damped:
            r = F[F_RATE, k] * il
            if nonlinear:
                r += (uxi * F[F_DU, k] + wxi * F[F_DW, k]) * il2
            ten += damping * r
        F[F_TEN, k] = ten
        F[F_TU, k] = ten * uxi * il
        F[F_TW, k] = ten * wxi * il
        if librating:
            F[F_JTX, k], F[F_JTY, k], F[F_JTZ, k] = -sp * pz, -cp * pz, cp * py + sp * px


@njit(cache=True, fastmath=FM, inline="always")
def _acceleration_map(omega, grav, kind, wx, wy, wz, odx, ody, yx, yy, yz):
    """_acceleration's terms in p as one matrix Ap (omega_dot0 x p, omega x (omega x p)
    = omega (omega . p) - |omega|^2 p, the gravity gradient) and its constant g0, row by
    row: (a11, a12, a13, a21, ..., a33, g0x, g0y, g0z)."""
    w2 = wx * wx + wy * wy + wz * wz
    a11, a12, a13 = wx * wx - w2, wx * wy, wx * wz + ody
    a21, a22, a23 = wy * wx, wy * wy - w2, wy * wz - odx
    a31, a32, a33 = wz * wx - ody, wz * wy + odx, wz * wz - w2
    g0x = g0y = g0z = 0.0
    if kind == ORBITING:  # omega^2 (p - 3 (p . Y) Y)
        om2 = omega * omega
        a11 += om2 * (1.0 - 3.0 * yx * yx)
        a12 -= 3.0 * om2 * yx * yy
        a13 -= 3.0 * om2 * yx * yz
        a21 -= 3.0 * om2 * yy * yx
        a22 += om2 * (1.0 - 3.0 * yy * yy)
        a23 -= 3.0 * om2 * yy * yz
        a31 -= 3.0 * om2 * yz * yx
        a32 -= 3.0 * om2 * yz * yy
        a33 += om2 * (1.0 - 3.0 * yz * yz)
    else:
        g0x, g0y, g0z = -grav * yx, -grav * yy, -grav * yz
    return a11, a12, a13, a21, a22, a23, a31, a32, a33, g0x, g0y, g0z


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


@njit(cache=True, fastmath=SUMS)
def _project_lateral(rows, n, F, rl, rhs, ia, ic):
    """The u and w rows of (-f, -g): -rl (w phi_i . (a_x, a_z; u_l, w_l)) - w dphi_i .
    (T u_y, T w_y), six sums of one mode a pass over the nodes (twelve of two)."""
    rw, rd = R_WPHI * n, R_WDPHI * n
    ax, az, ul, wl, tu, tw = F[F_AX], F[F_AZ], F[F_UL], F[F_WL], F[F_TU], F[F_TW]
    i = 0
    while i + 1 < n:
        s1 = s2 = s3 = s4 = s5 = s6 = 0.0
        t1 = t2 = t3 = t4 = t5 = t6 = 0.0
        for k in range(ax.size):
            a, d = rows[rw + i, k], rows[rd + i, k]
            b, g = rows[rw + i + 1, k], rows[rd + i + 1, k]
            x, z, u, v = ax[k], az[k], ul[k], wl[k]
            s1 += a * x
            s2 += a * z
            s3 += a * u
            s4 += a * v
            s5 += d * tu[k]
            s6 += d * tw[k]
            t1 += b * x
            t2 += b * z
            t3 += b * u
            t4 += b * v
            t5 += g * tu[k]
            t6 += g * tw[k]
        rhs[ia + i, 0] = -rl * s1 - s5
        rhs[ic + i, 0] = -rl * s2 - s6
        rhs[ia + i, 1] = -rl * s3
        rhs[ic + i, 1] = -rl * s4
        rhs[ia + i + 1, 0] = -rl * t1 - t5
        rhs[ic + i + 1, 0] = -rl * t2 - t6
        rhs[ia + i + 1, 1] = -rl * t3
        rhs[ic + i + 1, 1] = -rl * t4
        i += 2
    if i < n:
        s1 = s2 = s3 = s4 = s5 = s6 = 0.0
        for k in range(ax.size):
            a, d = rows[rw + i, k], rows[rd + i, k]
            s1 += a * ax[k]
            s2 += a * az[k]
            s3 += a * ul[k]
            s4 += a * wl[k]
            s5 += d * tu[k]
            s6 += d * tw[k]
        rhs[ia + i, 0] = -rl * s1 - s5
        rhs[ic + i, 0] = -rl * s2 - s6
        rhs[ia + i, 1] = -rl * s3
        rhs[ic + i, 1] = -rl * s4


@njit(cache=True, fastmath=SUMS)
def _project_longitudinal(w, w_psit, w_dpsit, F, rl, rhs, hrow, ib):
    """The v rows of (-f, -g) and of the Eq. (8a) row without the subsatellite's terms
    (added by the caller), and the node sums of k and r0: (sum w eta_l, sum w a_y)."""
    ay, etal, ten = F[F_AY], F[F_ETAL], F[F_TEN]
    for i in range(w_psit.shape[0]):
        s1 = s2 = s3 = s4 = 0.0
        for k in range(ay.size):
            g = w_psit[i, k]
            s1 += g * ay[k]
            s2 += g * etal[k]
            s3 += g
            s4 += w_dpsit[i, k] * ten[k]
        rhs[ib + i, 0] = -rl * s1 - s4
        rhs[ib + i, 1] = -rl * s2
        hrow[ib + i] = rl * s3
    sk = sr = 0.0
    for k in range(ay.size):
        sk += w[k] * etal[k]
        sr += w[k] * ay[k]
    return sk, sr


@njit(cache=True, fastmath=SUMS)
def _project_libration(rows, w, w_psit, n, F, rl, lib, rhs, hrow, ia, ib, ic):
    """The libration rows of M (the modal columns and the node sums of the 2 x 2 block),
    of (-f, -g) and of the Eq. (8a) row, without the subsatellite's terms;
    jt = (-sp w, -cp w, cp eta + sp u), jp = (-eta, u, 0)."""
    rw = R_WPHI * n
    U, E = F[F_U], F[F_ETA]
    jtx, jty, jtz = F[F_JTX], F[F_JTY], F[F_JTZ]
    ax, ay, az, ul, wl, etal = F[F_AX], F[F_AY], F[F_AZ], F[F_UL], F[F_WL], F[F_ETAL]
    Q = U.size
    for i in range(n):
        s1 = s2 = s3 = 0.0
        for k in range(Q):
            a = rows[rw + i, k]
            s1 += a * jtx[k]
            s2 += a * jtz[k]
            s3 += a * E[k]
        lib[0, ia + i] = rl * s1
        lib[0, ic + i] = rl * s2
        lib[1, ia + i] = -rl * s3
        lib[1, ic + i] = 0.0
    for i in range(w_psit.shape[0]):
        s1 = s2 = 0.0
        for k in range(Q):
            g = w_psit[i, k]
            s1 += g * jty[k]
            s2 += g * U[k]
        lib[0, ib + i] = rl * s1
        lib[1, ib + i] = rl * s2
    m00 = m01 = m11 = f0 = f1 = g0 = g1 = h0 = h1 = 0.0
    for k in range(Q):
        wk = w[k]
        tx, ty, tz, e, u = jtx[k], jty[k], jtz[k], E[k], U[k]
        m00 += wk * (tx * tx + ty * ty + tz * tz)
        m01 += wk * (ty * u - tx * e)
        m11 += wk * (e * e + u * u)
        f0 += wk * (tx * ax[k] + ty * ay[k] + tz * az[k])
        f1 += wk * (u * ay[k] - e * ax[k])
        g0 += wk * (tx * ul[k] + ty * etal[k] + tz * wl[k])
        g1 += wk * (u * etal[k] - e * ul[k])
        h0 += wk * ty
        h1 += wk * u
    lib[0, 0] = rl * m00
    lib[0, 1] = rl * m01
    lib[1, 1] = rl * m11
    rhs[0, 0] = -rl * f0
    rhs[1, 0] = -rl * f1
    rhs[0, 1] = -rl * g0
    rhs[1, 1] = -rl * g1
    hrow[0] = rl * h0
    hrow[1] = rl * h1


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
    n = phi.shape[1]
    work = np.empty(_layout(n, psit_end.size, xi.size)[-1])
    z0, z1, hz0, hz1, kk, r0 = tables_solve(
        xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows, n, q, dq, length, ld, rho,
        mass, ea, nonlinear, kind, frame_rate, omega, k1, k2, grav, librating, frame_accel,
        damping, work, 0)
    return z0.copy(), z1.copy(), hz0, hz1, kk, r0  # (z0, z1 borrow the workspace)


# without fast-math: a njit function that a fast-math function calls is compiled with
# the caller's flags, and kernel._static (called here) must stay the node loop's own
@njit(cache=True)
def tables_solve(xi, w, w_psit, w_dpsit, psit_end, to_tilde, psi_end, rows, n, q, dq,
                 length, ld, rho, mass, ea, nonlinear, kind, frame_rate, omega, k1, k2, grav,
                 librating, frame_accel, damping, work, w0):
    """galerkin_solve_tables without added forces, from the tables it reads (n lateral
    modes; the compiled problem calls it with no more than these unpacked), in the
    workspace work[w0:w0 + work_size(n, nl, Q)]: z0 and z1 are views of it (borrowed:
    valid while work is, to be copied before they leave compiled code)."""
    Q = xi.size
    nl = psit_end.size
    N = 2 + 2 * n + nl
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    o_rhs, o_hrow, o_lib, o_w, o_z0, o_z1, _ = _layout(n, nl, Q)
    F = workspace_view(work, w0, (N_FIELDS, Q))
    rhs = workspace_view(work, w0 + o_rhs, (N, 2))  # columns: -f, -g
    hrow = workspace_view(work, w0 + o_hrow, (N,))
    lib = workspace_view(work, w0 + o_lib, (2, N))  # the libration rows of M
    th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
    ct, st = (1.0, 0.0) if th == 0.0 else (np.cos(th), np.sin(th))  # (exact at 0:
    cp, sp = (1.0, 0.0) if ph == 0.0 else (np.cos(ph), np.sin(ph))  # the simplified system)
    wx, wy, wz, odx, ody, yx, yy, yz = frame_kinematics(frame_rate, frame_accel, dth, dph,
                                                        ct, st, cp, sp)
    rl = rho * length
    _nodes(rows, xi, q, dq, length, ld, n, nl, kind, k1, k2, grav, ea, mass, rho, nonlinear,
           damping != 0.0, damping, librating, omega, wx, wy, wz, odx, ody, yx, yy, yz,
           cp, sp, F)
    # the subsatellite's terms: v(l) from psi(1), no lateral motion, no slope terms
    S, _, c1, c2 = _static(kind, length, length, k1, k2, grav, ea, mass, rho)
    py, vy = S, ld * c1
    for i in range(nl):
        py += psi_end[i] * q[ib + i]
        vy += psi_end[i] * dq[ib + i]
    ax_e, ay_e, az_e = _acceleration(0.0, py, 0.0, 0.0, vy, 0.0, 0.0, ld * ld * c2, 0.0,
                                     omega, grav, kind, wx, wy, wz, odx, ody, yx, yy, yz)
    etal_e = c1
    # pass 2: the projections onto the test functions, and the Eq. (8a) pieces
    _project_lateral(rows, n, F, rl, rhs, ia, ic)
    sk, sr = _project_longitudinal(w, w_psit, w_dpsit, F, rl, rhs, hrow, ib)
    for i in range(nl):
        e = psit_end[i]
        rhs[ib + i, 0] -= mass * ay_e * e
        rhs[ib + i, 1] -= mass * etal_e * e
        hrow[ib + i] += mass * e
    for i in range(n):
        hrow[ia + i] = 0.0
        hrow[ic + i] = 0.0
    kk = rl * sk + mass * etal_e
    r0 = rl * sr + mass * ay_e
    if librating:
        _project_libration(rows, w, w_psit, n, F, rl, lib, rhs, hrow, ia, ib, ic)
        jtz_e, jpx_e = cp * py, -py  # jt = (0, 0, cos(phi) eta), jp = (-eta, 0, 0) at l
        lib[0, 0] += mass * jtz_e * jtz_e
        lib[1, 1] += mass * jpx_e * jpx_e
        lib[1, 0] = lib[0, 1]
        rhs[0, 0] -= mass * jtz_e * az_e
        rhs[1, 0] -= mass * jpx_e * ax_e
        # (the subsatellite has no l' slope terms: no end terms in the g column)
    else:
        for c in range(2):
            rhs[0, c] = 0.0
            rhs[1, c] = 0.0
        hrow[0] = 0.0
        hrow[1] = 0.0
    _bordered_solve(lib, rhs, workspace_view(work, w0 + o_w, (N - 2, 2)), n, nl, rl, mass,
                    psit_end, librating)
    z0 = workspace_view(work, w0 + o_z0, (N,))
    z1 = workspace_view(work, w0 + o_z1, (N,))
    hz0, hz1 = _finish_into(rhs, hrow, to_tilde, n, nl, z0, z1)
    return z0, z1, hz0, hz1, kk, r0


@njit(cache=True, inline="always")
def _k_solve2(x, r0, n, nl, rl, mass, e):
    """Both columns of x[r0:] (rows A, B, C) <- K^-1 x: kernel._k_solve, with its
    divisions as multiplications by 1 / (rho l / 2) and 1 / (rho l)."""
    ih = 2.0 / rl
    irl = 1.0 / rl
    ee = 0.0
    for i in range(nl):
        ee += e[i] * e[i]
    f = mass / (rl + mass * ee)
    for c in range(2):
        for i in range(n):
            x[r0 + i, c] *= ih
            x[r0 + n + nl + i, c] *= ih
        ex = 0.0
        for i in range(nl):
            ex += e[i] * x[r0 + n + i, c]
        scale = f * ex
        for i in range(nl):
            x[r0 + n + i, c] = (x[r0 + n + i, c] - scale * e[i]) * irl


@njit(cache=True)
def _bordered_solve(lib, zt, W, n, nl, rl, mass, e, librating):
    """zt <- M^-1 zt (in place; zt holds the right-hand sides) with M's modal block K in
    closed form (_k_solve2) bordered by the libration rows lib (2, N), W scratch
    (N - 2, 2): kernel.galerkin_solve_structured's solve."""
    N = zt.shape[0]
    _k_solve2(zt, 2, n, nl, rl, mass, e)
    if not librating:
        return
    for c in range(2):
        for i in range(2, N):
            W[i - 2, c] = lib[c, i]
    _k_solve2(W, 0, n, nl, rl, mass, e)
    s00, s01, s11 = lib[0, 0], lib[0, 1], lib[1, 1]
    for i in range(2, N):
        s00 -= lib[0, i] * W[i - 2, 0]
        s01 -= lib[0, i] * W[i - 2, 1]
        s11 -= lib[1, i] * W[i - 2, 1]
    det = s00 * s11 - s01 * s01
    for c in range(2):
        b0, b1 = zt[0, c], zt[1, c]
        for i in range(2, N):
            b0 -= lib[0, i] * zt[i, c]
            b1 -= lib[1, i] * zt[i, c]
        z0 = (s11 * b0 - s01 * b1) / det
        z1 = (s00 * b1 - s01 * b0) / det
        zt[0, c], zt[1, c] = z0, z1
        for i in range(2, N):
            zt[i, c] = zt[i, c] - W[i - 2, 0] * z0 - W[i - 2, 1] * z1


@njit(cache=True, inline="always")
def _finish_into(zt, hrow, to_tilde, n, nl, z0, z1):
    """kernel._finish into z0, z1: the solution zt with B back to the basis's own
    coefficients; returns (h z0, h z1) in the test functions' coordinates."""
    N = zt.shape[0]
    ib = 2 + n
    hz0 = 0.0
    hz1 = 0.0
    for i in range(N):
        hz0 += hrow[i] * zt[i, 0]
        hz1 += hrow[i] * zt[i, 1]
        z0[i] = zt[i, 0]
        z1[i] = zt[i, 1]
    for i in range(nl):
        a0 = 0.0
        a1 = 0.0
        for j in range(nl):
            a0 += to_tilde[i, j] * zt[ib + j, 0]
            a1 += to_tilde[i, j] * zt[ib + j, 1]
        z0[ib + i] = a0
        z1[ib + i] = a1
    return hz0, hz1
