"""The Galerkin right-hand side compiled with numba: plain arrays in, plain arrays out.

The same equations as reference.py (the readable numpy reference, used for the
observables and tested equal to this one), written as loops over the
quadrature nodes so that a call costs microseconds. Returns the two solutions
z0, z1 of M z = -f and M z = -g (B part already in the paper's monomial
coordinates) and the pieces of the Eq. (8a) row.
"""
from __future__ import annotations

import numpy as np

from ...environment.compiled import (force_at, force_count, orbiting_gravity, orbiting_static,
                                     prepare_forces,
                                     simplified_gravity, simplified_static)
from ...environment.base import ORBITING
from ...integrate.jit import njit


@njit(cache=True)
def _static(kind, y, length, k1, k2, grav, ea, mass, rho):
    if kind == ORBITING:
        return orbiting_static(y, length, k1, k2)
    return simplified_static(y, length, grav, ea, mass, rho)


@njit(cache=True, inline="always")
def frame_kinematics(frame_rate, frame_accel, dth, dph, ct, st, cp, sp):
    """The body frame's angular velocity (wx, wy, wz), its rate without theta'' and phi''
    (odx, ody) and the LVLH Y axis (yx, yy, yz), in body components, from the libration
    rates and the sines and cosines of theta and phi (frame_rate: the orbit's nu',
    frame_accel: its nu'')."""
    om_t = frame_rate + dth
    wx, wy, wz = om_t * cp, -om_t * sp, dph
    odx, ody = -om_t * dph * sp, -om_t * dph * cp  # omega_dot without theta'', phi''
    if frame_accel != 0.0:  # the Keplerian frame's nu'' x_hat
        odx += frame_accel * cp
        ody -= frame_accel * sp
    return wx, wy, wz, odx, ody, ct * sp, ct * cp, -st


@njit(cache=True, fastmath=False)
def _body_force(forces, t, end, px, py, pz, vx, vy, vz, sx, sy, sz, ct, st, cp, sp, dth,
                dph):
    """The added forces at the material point of body position p, material velocity v
    and slope s = dp/dxi (body components), returned in body components.

    The point is at r = R p in LVLH, R = [x_b y_b z_b] (docs/galerkin_model.md section 1),
    and moves relative to the frame at R (v + w_rel x p), w_rel = (theta' cos phi,
    -theta' sin phi, phi') the body's angular velocity relative to LVLH; the tether's unit
    tangent is R s / |s| (body y at the subsatellite, end).
    """
    xbx, xby, xbz = cp, ct * sp, st * sp
    ybx, yby, ybz = -sp, ct * cp, st * cp
    zbx, zby, zbz = 0.0, -st, ct
    ox, oy, oz = dth * cp, -dth * sp, dph
    wx = vx + (oy * pz - oz * py)
    wy = vy + (oz * px - ox * pz)
    wz = vz + (ox * py - oy * px)
    rx = px * xbx + py * ybx + pz * zbx
    ry = px * xby + py * yby + pz * zby
    rz = px * xbz + py * ybz + pz * zbz
    ux = wx * xbx + wy * ybx + wz * zbx
    uy = wx * xby + wy * yby + wz * zby
    uz = wx * xbz + wy * ybz + wz * zbz
    if end:
        tx, ty, tz = ybx, yby, ybz
    else:
        inv = 1.0 / np.sqrt(sx * sx + sy * sy + sz * sz)
        sx, sy, sz = sx * inv, sy * inv, sz * inv
        tx = sx * xbx + sy * ybx + sz * zbx
        ty = sx * xby + sy * yby + sz * zby
        tz = sx * xbz + sy * ybz + sz * zbz
    fx, fy, fz = force_at(forces, t, rx, ry, rz, ux, uy, uz, tx, ty, tz, end)
    return (fx * xbx + fy * xby + fz * xbz, fx * ybx + fy * yby + fz * ybz,
            fx * zbx + fy * zby + fz * zbz)


@njit(cache=True, fastmath=False)
def _strain_rates(phi, dphi, dpsi, q, dq, length, nonlinear, damped):
    """eps' at the quadrature nodes at constant length (reference.strain_rate); empty
    when not damped."""
    Q, n = phi.shape
    nl = dpsi.shape[1]
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    rates = np.zeros(Q if damped else 0)
    if not damped:
        return rates
    for kq in range(Q):
        rate = 0.0
        for i in range(nl):
            rate += dpsi[kq, i] * dq[ib + i]
        rate /= length
        if nonlinear:
            uxi = wxi = lat = 0.0
            for i in range(n):
                uxi += dphi[kq, i] * q[ia + i]
                wxi += dphi[kq, i] * q[ic + i]
            for i in range(n):
                lat += uxi * dphi[kq, i] * dq[ia + i] + wxi * dphi[kq, i] * dq[ic + i]
            rate += lat / length ** 2
        rates[kq] = rate
    return rates


@njit(cache=True, inline="always")
def _mass_completed(M, N, n, nl, ia, ib, ic, rl, mass, psit_end):
    """The mass matrix's rest once the quadrature has summed its libration rows: those
    rows mirrored, and the constant blocks of u, w (rl / 2) and v (rl + m psi psi)."""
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


@njit(cache=True)
def _assemble(xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi,
              w_psit, w_dpsit, psit_end, to_tilde, psi_end,
              q, dq, length, ld, rho, mass, ea, nonlinear, kind, frame_rate,
              omega, k1, k2, grav, librating, t, forces, frame_accel, damping):
    """The mass matrix M, the right-hand sides (-f, -g), the Eq. (8a) row and the pieces
    k, r0 (galerkin_solve) at frame rate frame_rate and its derivative frame_accel
    (nonzero on a Keplerian orbit: omega' gains frame_accel x_hat; omega is then
    sqrt(mu / R^3), the gravity gradient's rate), with tension EA eps + damping eps'
    (eps' at constant length, reference.strain_rate)."""
    Q, n = phi.shape
    nl = psi.shape[1]
    N = 2 + 2 * n + nl
    ia, ib, ic = 2, 2 + n, 2 + n + nl
    th, ph, dth, dph = q[0], q[1], dq[0], dq[1]
    ct, st, cp, sp = np.cos(th), np.sin(th), np.cos(ph), np.sin(ph)
    wx, wy, wz, odx, ody, yx, yy, yz = frame_kinematics(frame_rate, frame_accel, dth, dph,
                                                        ct, st, cp, sp)
    lam = ld / length
    lam2 = lam * lam
    rl = rho * length
    n_forces = force_count(forces)
    rates = _strain_rates(phi, dphi, dpsi, q, dq, length, nonlinear, damping != 0.0)
    if n_forces > 0:
        prepare_forces(forces, t)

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
            for i in range(nl):  # psi_i(1) (ones for the monomials: the same sums)
                eta += psi_end[i] * q[ib + i]
                etad += psi_end[i] * dq[ib + i]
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
            gx, gy, gz = orbiting_gravity(omega, grav, px, py, pz, yx, yy, yz)
        else:
            gx, gy, gz = simplified_gravity(omega, grav, px, py, pz, yx, yy, yz)
        ax += gx
        ay += gy
        az += gz
        if n_forces > 0:  # added forces enter as a_G - f / rho (m at the subsatellite)
            fx, fy, fz = _body_force(forces, t, end, px, py, pz, vx, vy, vz, uxi, etaxi, wxi,
                                     ct, st, cp, sp, dth, dph)
            inv = 1.0 / mass if end else 1.0 / rho
            ax -= fx * inv
            ay -= fy * inv
            az -= fz * inv
        # virtual displacements of theta (X x p) and phi (z_b x p); without libration
        # their rows are not solved for (and their zero accelerations add nothing)
        jtx, jty, jtz = -sp * pz, -cp * pz, cp * py + sp * px
        jpx, jpy, jpz = -py, px, 0.0
        if librating:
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
                if librating:
                    M[0, ib + i] += wt * jty * e
                    M[1, ib + i] += wt * jpy * e
                rhs[ib + i, 0] -= wt * ay * e
                rhs[ib + i, 1] -= wt * etal * e
                hrow[ib + i] += wt * e
            continue
        eps = etaxi / length - 1.0
        if nonlinear:
            eps += 0.5 * (uxi * uxi + wxi * wxi) / length ** 2
        ten = ea * eps
        if damping != 0.0:
            ten += damping * rates[kq]
        ty = ten * w[kq]
        for i in range(n):
            f0 = phi[kq, i] * wt
            if librating:
                M[0, ia + i] += f0 * jtx
                M[0, ic + i] += f0 * jtz
                M[1, ia + i] += f0 * jpx
            rhs[ia + i, 0] -= f0 * ax + ty * uxi / length * dphi[kq, i]
            rhs[ic + i, 0] -= f0 * az + ty * wxi / length * dphi[kq, i]
            rhs[ia + i, 1] -= f0 * ul
            rhs[ic + i, 1] -= f0 * wl
        for i in range(nl):
            g0 = w_psit[i, kq] * rl
            if librating:
                M[0, ib + i] += g0 * jty
                M[1, ib + i] += g0 * jpy
            rhs[ib + i, 0] -= g0 * ay + ten * w_dpsit[i, kq]
            rhs[ib + i, 1] -= g0 * etal
            hrow[ib + i] += g0
    _mass_completed(M, N, n, nl, ia, ib, ic, rl, mass, psit_end)
    return M, rhs, hrow, kk, r0


@njit(cache=True, inline="always")
def _finish(zt, hrow, kk, r0, to_tilde, n, nl):
    """(z0, z1, h z0, h z1, k, r0) from the solution zt in the test functions'
    coordinates: B back to the basis's own coefficients."""
    N = zt.shape[0]
    ib = 2 + n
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


@njit(cache=True)
def galerkin_solve(xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi,
                   w_psit, w_dpsit, psit_end, to_tilde, psi_end,
                   q, dq, length, ld, rho, mass, ea, nonlinear, kind, frame_rate,
                   omega, k1, k2, grav, librating, t, forces, frame_accel, damping):
    """The two solutions and the Eq. (8a) pieces (module doc; arguments: _assemble),
    M solved by LU with pivoting."""
    M, rhs, hrow, kk, r0 = _assemble(
        xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
        psit_end, to_tilde, psi_end, q, dq, length, ld, rho, mass, ea, nonlinear, kind,
        frame_rate, omega, k1, k2, grav, librating, t, forces, frame_accel, damping)
    N = M.shape[0]
    s0 = 0 if librating else 2
    zt = np.zeros((N, 2))
    zt[s0:] = np.linalg.solve(M[s0:, s0:], rhs[s0:])
    return _finish(zt, hrow, kk, r0, to_tilde, phi.shape[1], psi.shape[1])


@njit(cache=True)
def galerkin_solve_structured(xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi,
                              kap_psi, w_psit, w_dpsit, psit_end, to_tilde, psi_end,
                              q, dq, length, ld, rho, mass, ea, nonlinear, kind, frame_rate,
                              omega, k1, k2, grav, librating, t, forces, frame_accel,
                              damping):
    """galerkin_solve with M solved in closed form, O(N) instead of LU's O(N^3).

    The modal block of M is K = rho l diag(1/2 (A, C), 1 (B)) + m e e^T on B, e = psi_t(1)
    (the lateral shapes and the v test functions are orthonormal under the quadrature,
    assembled so), so K^-1 is diagonal plus Sherman-Morrison's rank one; the libration
    rows (theta, phi) border it and are solved through their 2 x 2 Schur complement.
    The same equations as the LU; the results differ from it by round-off.
    """
    M, rhs, hrow, kk, r0 = _assemble(
        xi, w, phi, dphi, chi_phi, kap_phi, psi, dpsi, chi_psi, kap_psi, w_psit, w_dpsit,
        psit_end, to_tilde, psi_end, q, dq, length, ld, rho, mass, ea, nonlinear, kind,
        frame_rate, omega, k1, k2, grav, librating, t, forces, frame_accel, damping)
    n, nl = phi.shape[1], psi.shape[1]
    N = M.shape[0]
    rl = rho * length
    zt = np.zeros((N, 2))
    if librating:
        # W = K^-1 U (U: the modal rows' coupling to theta, phi), S = P - U^T W
        W = np.empty((N - 2, 2))
        for c in range(2):
            for i in range(2, N):
                W[i - 2, c] = M[i, c]
            _k_solve(W[:, c], n, nl, rl, mass, psit_end)
        kr = np.empty((N - 2, 2))
        for c in range(2):
            for i in range(2, N):
                kr[i - 2, c] = rhs[i, c]
            _k_solve(kr[:, c], n, nl, rl, mass, psit_end)
        s00, s01, s11 = M[0, 0], M[0, 1], M[1, 1]
        for i in range(2, N):
            s00 -= M[i, 0] * W[i - 2, 0]
            s01 -= M[i, 0] * W[i - 2, 1]
            s11 -= M[i, 1] * W[i - 2, 1]
        det = s00 * s11 - s01 * s01
        for c in range(2):
            b0, b1 = rhs[0, c], rhs[1, c]
            for i in range(2, N):
                b0 -= M[i, 0] * kr[i - 2, c]
                b1 -= M[i, 1] * kr[i - 2, c]
            z0 = (s11 * b0 - s01 * b1) / det
            z1 = (s00 * b1 - s01 * b0) / det
            zt[0, c], zt[1, c] = z0, z1
            for i in range(2, N):
                zt[i, c] = kr[i - 2, c] - W[i - 2, 0] * z0 - W[i - 2, 1] * z1
    else:
        for c in range(2):
            for i in range(2, N):
                zt[i, c] = rhs[i, c]
            _k_solve(zt[2:, c], n, nl, rl, mass, psit_end)
    return _finish(zt, hrow, kk, r0, to_tilde, n, nl)


@njit(cache=True, inline="always")
def _k_solve(x, n, nl, rl, mass, e):
    """x <- K^-1 x for the modal block K (galerkin_solve_structured), x ordered A, B, C."""
    half = 0.5 * rl
    for i in range(n):
        x[i] /= half
        x[n + nl + i] /= half
    ex = 0.0
    ee = 0.0
    for i in range(nl):
        ex += e[i] * x[n + i]
        ee += e[i] * e[i]
    scale = mass * ex / (rl + mass * ee)
    for i in range(nl):
        x[n + i] = (x[n + i] - scale * e[i]) / rl
