"""The Galerkin right-hand side compiled with numba: plain arrays in, plain arrays out.

The same equations as kernel.py (the readable numpy reference, used for the
observables and tested equal to this one), written as loops over the
quadrature nodes so that a call costs microseconds. Returns the two solutions
z0, z1 of M z = -f and M z = -g (B part already in the paper's monomial
coordinates) and the pieces of the Eq. (8a) row.
"""
from __future__ import annotations

import numpy as np
from numba import njit

ORBITING, SIMPLIFIED = 0, 1


@njit(cache=True)
def _static(kind, y, length, k1, k2, grav, ea, mass, rho):
    if kind == ORBITING:
        c, s = np.cos(k1 * length), np.sin(k1 * length)
        d = k1 * c - k2 * s
        d1 = -k1 * k1 * s - k1 * k2 * c
        d2 = -k1 ** 3 * c + k1 * k1 * k2 * s
        b = 1.0 / d
        b1 = -d1 / d ** 2
        b2 = -d2 / d ** 2 + 2.0 * d1 ** 2 / d ** 3
        sn, cs = np.sin(k1 * y), np.cos(k1 * y)
        return (b * sn, b * k1 * cs, b * k1 * cs + b1 * sn,
                -b * k1 * k1 * sn + 2.0 * b1 * k1 * cs + b2 * sn)
    cc = grav / ea
    return (y + cc * ((mass + rho * length) * y - 0.5 * rho * y * y),
            1.0 + cc * (mass + rho * length - rho * y),
            1.0 + cc * (mass + rho * length), cc * rho)


@njit(cache=True)
def galerkin_solve(xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi,
                   w_psit, w_dpsit, psit_end, to_tilde,
                   q, dq, length, ld, rho, mass, ea, nonlinear, kind, frame_rate,
                   omega, k1, k2, grav, librating):
    Q, n = phi.shape
    nl = psi.shape[1]
    N = 2 + 2 * n + nl
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    om_t = frame_rate + dth
    wx, wy, wz = om_t * cp, -om_t * sp, dph
    odx, ody = -om_t * dph * sp, -om_t * dph * cp  # omega_dot without theta'', phi''
    yx, yy, yz = ct * sp, ct * cp, -st  # LVLH Y in body components
    lam = ld / length
    lam2 = lam * lam
    rl = rho * length
    om2 = omega * omega

    M = np.zeros((N, N))
    rhs = np.zeros((N, 2))  # columns: -f, -g
    hrow = np.zeros(N)
    kk = 0.0
    r0 = 0.0
    for kq in range(Q + 1):
        end = kq == Q
        if end:
            y = length
            wt = mass
        else:
            y = length * xi[kq]
            wt = rl * w[kq]
        S, Sy, c1, c2 = _static(kind, y, length, k1, k2, grav, ea, mass, rho)
        u = 0.0; wv = 0.0; eta = S
        ud = 0.0; wd = 0.0; etad = ld * c1
        udd = 0.0; wdd = 0.0; etadd = ld * ld * c2
        ul = 0.0; wl = 0.0; etal = c1
        uxi = 0.0; wxi = 0.0; etaxi = length * Sy
        if end:
            for i in range(nl):
                eta += q[ib + i]
                etad += dq[ib + i]
        else:
            for i in range(n):
                A, C, dA, dC = q[ia + i], q[ic + i], dq[ia + i], dq[ic + i]
                f0, f1, f2 = phi[kq, i], chi_phi[kq, i], kap_phi[kq, i]
                u += f0 * A; wv += f0 * C
                ud += f0 * dA + lam * f1 * A; wd += f0 * dC + lam * f1 * C
                udd += 2 * lam * f1 * dA - 2 * lam2 * f1 * A + lam2 * f2 * A
                wdd += 2 * lam * f1 * dC - 2 * lam2 * f1 * C + lam2 * f2 * C
                ul += f1 * A / length; wl += f1 * C / length
                uxi += dphi[kq, i] * A; wxi += dphi[kq, i] * C
            for i in range(nl):
                B, dB = q[ib + i], dq[ib + i]
                g0, g1, g2 = psi[kq, i], chi_psi[kq, i], kap_psi[kq, i]
                eta += g0 * B
                etad += g0 * dB + lam * g1 * B
                etadd += 2 * lam * g1 * dB - 2 * lam2 * g1 * B + lam2 * g2 * B
                etal += g1 * B / length
                etaxi += dpsi[kq, i] * B
        px, py, pz = u, eta, wv
        vx, vy, vz = ud, etad, wd
        # omega x p, omega x (omega x p), omega x v, omega_dot0 x p
        cx, cy, cz = wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px
        ccx, ccy, ccz = wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx
        vvx, vvy, vvz = wy * vz - wz * vy, wz * vx - wx * vz, wx * vy - wy * vx
        ddx, ddy, ddz = ody * pz, -odx * pz, odx * py - ody * px
        ax = udd + ddx + 2 * vvx + ccx
        ay = etadd + ddy + 2 * vvy + ccy
        az = wdd + ddz + 2 * vvz + ccz
        if kind == ORBITING:
            pY = px * yx + py * yy + pz * yz
            ax += om2 * (px - 3 * pY * yx)
            ay += om2 * (py - 3 * pY * yy)
            az += om2 * (pz - 3 * pY * yz)
        else:
            ax -= grav * yx
            ay -= grav * yy
            az -= grav * yz
        # virtual displacements of theta (X x p) and phi (z_b x p)
        jtx, jty, jtz = -sp * pz, -cp * pz, cp * py + sp * px
        jpx, jpy, jpz = -py, px, 0.0
        M[0, 0] += wt * (jtx * jtx + jty * jty + jtz * jtz)
        M[0, 1] += wt * (jtx * jpx + jty * jpy + jtz * jpz)
        M[1, 1] += wt * (jpx * jpx + jpy * jpy)
        rhs[0, 0] -= wt * (jtx * ax + jty * ay + jtz * az)
        rhs[1, 0] -= wt * (jpx * ax + jpy * ay)
        rhs[0, 1] -= wt * (jtx * ul + jty * etal + jtz * wl)
        rhs[1, 1] -= wt * (jpx * ul + jpy * etal)
        hrow[0] += wt * jty
        hrow[1] += wt * jpy
        kk += wt * etal
        r0 += wt * ay
        if end:
            for i in range(nl):
                e = psit_end[i]
                M[0, ib + i] += wt * jty * e
                M[1, ib + i] += wt * jpy * e
                rhs[ib + i, 0] -= wt * ay * e
                rhs[ib + i, 1] -= wt * etal * e
                hrow[ib + i] += wt * e
            continue
        eps = etaxi / length - 1.0
        if nonlinear:
            eps += 0.5 * (uxi * uxi + wxi * wxi) / length ** 2
        ty = ea * eps * w[kq]
        for i in range(n):
            f0 = phi[kq, i] * wt
            M[0, ia + i] += f0 * jtx
            M[0, ic + i] += f0 * jtz
            M[1, ia + i] += f0 * jpx
            rhs[ia + i, 0] -= f0 * ax + ty * uxi / length * dphi[kq, i]
            rhs[ic + i, 0] -= f0 * az + ty * wxi / length * dphi[kq, i]
            rhs[ia + i, 1] -= f0 * ul
            rhs[ic + i, 1] -= f0 * wl
        for i in range(nl):
            g0 = w_psit[i, kq] * rl
            M[0, ib + i] += g0 * jty
            M[1, ib + i] += g0 * jpy
            rhs[ib + i, 0] -= g0 * ay + ea * eps * w_dpsit[i, kq]
            rhs[ib + i, 1] -= g0 * etal
            hrow[ib + i] += g0
    M[1, 0] = M[0, 1]
    for i in range(2, N):
        M[i, 0] = M[0, i]
        M[i, 1] = M[1, i]
    for i in range(n):
        M[ia + i, ia + i] = 0.5 * rl
        M[ic + i, ic + i] = 0.5 * rl
    for i in range(nl):
        for j in range(nl):
            M[ib + i, ib + j] = mass * psit_end[i] * psit_end[j]
        M[ib + i, ib + i] += rl
    s0 = 0 if librating else 2
    zt = np.zeros((N, 2))
    zt[s0:] = np.linalg.solve(M[s0:, s0:], rhs[s0:])
    z = zt.copy()
    for c in range(2):
        for i in range(nl):
            acc = 0.0
            for j in range(nl):
                acc += to_tilde[i, j] * zt[ib + j, c]
            z[ib + i, c] = acc
    hz0 = 0.0
    hz1 = 0.0
    for i in range(N):
        hz0 += hrow[i] * zt[i, 0]
        hz1 += hrow[i] * zt[i, 1]
    return z[:, 0].copy(), z[:, 1].copy(), hz0, hz1, kk, r0
