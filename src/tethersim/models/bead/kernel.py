"""Compiled (numba) bead-chain kernel: the same equations as rhs.py, one loop over links.

`bead_chain_accelerations_numpy` in rhs.py is the readable reference; this file
computes the same (alpha'', beta'', L'') per link with the same floating-point
expressions in the same order (fastmath off, so LLVM neither reassociates nor
contracts to FMA): results agree with the reference to the last bits of the
sines and cosines (numba's libm vs numpy's own), i.e. to round-off.

Each link needs its own tension vector and its two neighbours', so the loop
keeps a rolling window (previous, current, next) of tension vectors: one pass,
no temporaries beyond the output.

Entry points
- `accelerations_into(alpha, beta, length, dalpha, dbeta, dlength, rest, inv_mass,
  ea, omega, gravity, orbiting, slack, out_a, out_b, out_l)`: 1-D arrays in,
  writes the three 1-D outputs (may be views of a state-derivative vector).
- `state_derivative_into(y, n, rest, inv_mass, ea, omega, gravity, orbiting, slack,
  dydt)`: y the model's state [alpha, beta, L, alpha', beta', L', ...] (6N + ...),
  writes dydt[:6N] = [alpha', beta', L', alpha'', beta'', L''].
- `bead_chain_accelerations_compiled(q, dq, ...)`: the (3, N) API of rhs.py.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, fastmath=False, inline="always")
def _tension(length, rest, ea, slack):
    stretch = length - rest
    if slack and stretch < 0.0:
        stretch = 0.0
    return ea * stretch / rest


@njit(cache=True, fastmath=False, inline="always")
def _trig(alpha, beta, trig, i):
    """(sin alpha_i, cos alpha_i, sin beta_i, cos beta_i): from trig (4, n) when given."""
    if trig.shape[1] > 0:
        return trig[0, i], trig[1, i], trig[2, i], trig[3, i]
    return math.sin(alpha[i]), math.cos(alpha[i]), math.sin(beta[i]), math.cos(beta[i])


@njit(cache=True, fastmath=False)
def accelerations_into(alpha, beta, length, dalpha, dbeta, dlength, rest, inv_mass, ea,
                       omega, gravity, orbiting, slack, out_a, out_b, out_l, trig):
    """(alpha'', beta'', L'') of every link into out_a, out_b, out_l (see rhs.py).

    trig: the links' (sin alpha, cos alpha, sin beta, cos beta) as a (4, n) array when
    the caller has them already (the same values, so the same results), else (4, 0).
    """
    n = alpha.shape[0]
    if n == 0:
        return
    w2 = omega * omega
    # tension vectors of links i-1 (p), i (c) and i+1 (x); T_{-1} = T_N = 0
    px = py = pz = 0.0
    sa, ca, sb, cb = _trig(alpha, beta, trig, 0)
    ten = _tension(length[0], rest[0], ea, slack)
    cx, cy, cz = ten * -sb, ten * (ca * cb), ten * (sa * cb)
    for i in range(n):
        # link i+1's basis and tension (zero beyond the last link)
        if i + 1 < n:
            sa1, ca1, sb1, cb1 = _trig(alpha, beta, trig, i + 1)
            ten1 = _tension(length[i + 1], rest[i + 1], ea, slack)
            xx, xy, xz = ten1 * -sb1, ten1 * (ca1 * cb1), ten1 * (sa1 * cb1)
        else:
            sa1 = ca1 = sb1 = cb1 = 0.0
            xx = xy = xz = 0.0
        ex, ey, ez = -sb, ca * cb, sa * cb
        eay, eaz = -sa * cb, ca * cb  # e_alpha has no X component
        ebx, eby, ebz = -cb, -ca * sb, -sa * sb
        inv_i = inv_mass[i]
        inv_next = inv_mass[i + 1]
        inv_sum = inv_i + inv_next
        ax = px * inv_i - inv_sum * cx + xx * inv_next
        ay = py * inv_i - inv_sum * cy + xy * inv_next
        az = pz * inv_i - inv_sum * cz + xz * inv_next
        L = length[i]
        da = dalpha[i]
        db = dbeta[i]
        dl = dlength[i]
        if orbiting:
            dry = dl * ey + L * (da * eay + db * eby)
            drz = dl * ez + L * (da * eaz + db * ebz)
            ax = ax - w2 * L * ex
            ay = ay + 3.0 * w2 * L * ey + 2.0 * omega * drz
            az = az - 2.0 * omega * dry
        elif gravity != 0.0 and i == n - 1:
            ay += gravity
        a2 = da * da
        ab2 = 2.0 * da * db
        b2 = db * db
        kx = 2.0 * dl * (db * ebx) + L * (-b2 * ex)
        ky = 2.0 * dl * (da * eay + db * eby) + L * (-a2 * ca * cb + ab2 * sa * sb - b2 * ey)
        kz = 2.0 * dl * (da * eaz + db * ebz) + L * (-a2 * sa * cb - ab2 * ca * sb - b2 * ez)
        rx = ax - kx
        ry = ay - ky
        rz = az - kz
        out_l[i] = rx * ex + ry * ey + rz * ez
        out_a[i] = (ry * eay + rz * eaz) / (L * cb * cb)
        out_b[i] = (rx * ebx + ry * eby + rz * ebz) / L
        # roll the window
        px, py, pz = cx, cy, cz
        cx, cy, cz = xx, xy, xz
        sa, ca, sb, cb = sa1, ca1, sb1, cb1


@njit(cache=True, fastmath=False)
def state_derivative_into(y, n, rest, inv_mass, ea, omega, gravity, orbiting, slack, dydt,
                          trig):
    """dydt[:6n] = [q', q''] for the state y = [q (3n), q' (3n), ...] (trig: see
    accelerations_into)."""
    for k in range(3 * n):
        dydt[k] = y[3 * n + k]
    accelerations_into(y[0:n], y[n:2 * n], y[2 * n:3 * n], y[3 * n:4 * n], y[4 * n:5 * n],
                       y[5 * n:6 * n], rest, inv_mass, ea, omega, gravity, orbiting, slack,
                       dydt[3 * n:4 * n], dydt[4 * n:5 * n], dydt[5 * n:6 * n], trig)


@njit(cache=True, fastmath=False)
def _accelerations(q, dq, rest, inv_mass, ea, omega, gravity, orbiting, slack):
    out = np.empty((3, q.shape[1]))
    accelerations_into(q[0], q[1], q[2], dq[0], dq[1], dq[2], rest, inv_mass, ea, omega,
                       gravity, orbiting, slack, out[0], out[1], out[2], np.empty((4, 0)))
    return out


def bead_chain_accelerations_compiled(q, dq, rest_length, inv_mass, axial_stiffness, omega,
                                      gravity=0.0, orbiting=True, slack=False):
    """The compiled kernel behind the (3, N) API of rhs.bead_chain_accelerations.

    Inputs are coerced to float64 arrays and the flags to bool, so that one
    compiled specialisation serves every caller.
    """
    q = np.asarray(q, dtype=np.float64)
    dq = np.asarray(dq, dtype=np.float64)
    rest = np.asarray(rest_length, dtype=np.float64)
    inv = np.asarray(inv_mass, dtype=np.float64)
    return _accelerations(q, dq, rest, inv, float(axial_stiffness), float(omega),
                          float(gravity), bool(orbiting), bool(slack))


@njit(cache=True, fastmath=False)
def cartesian_derivative_into(z, n, rest, inv_mass, ea, omega, gravity, orbiting, slack, dzdt):
    """The same chain in Cartesian beads: dzdt[:6n] for z = [R (n x 3), R' (n x 3), ...].

    R_j is bead j in LVLH (bead 0 the subsatellite), r_j = R_j - R_{j+1} its link
    (R_n = O = 0). Bead j feels T_{j-1} - T_j with T_j = EA (|r_j| - rest_j) /
    rest_j e_j, plus the rotating frame's terms (-W^2 X, 3 W^2 Y + 2 W Z', -2 W Y')
    or, for the simplified system, uniform gravity along +Y. No trigonometry:
    the cheap form of the kernel, for integrating in Cartesian coordinates.
    """
    w2 = omega * omega
    vel = 3 * n
    for k in range(3 * n):
        dzdt[k] = z[vel + k]
    # tension vector of the previous link (j - 1); none before the subsatellite
    px = py = pz = 0.0
    for j in range(n):
        x, y, zz = z[3 * j], z[3 * j + 1], z[3 * j + 2]
        if j + 1 < n:
            rx, ry, rz = x - z[3 * j + 3], y - z[3 * j + 4], zz - z[3 * j + 5]
        else:
            rx, ry, rz = x, y, zz
        length = math.sqrt(rx * rx + ry * ry + rz * rz)
        f = _tension(length, rest[j], ea, slack) / length
        tx, ty, tz = f * rx, f * ry, f * rz
        inv = inv_mass[j]
        ax = (px - tx) * inv
        ay = (py - ty) * inv
        az = (pz - tz) * inv
        if orbiting:
            ax -= w2 * x
            ay += 3.0 * w2 * y + 2.0 * omega * z[vel + 3 * j + 2]
            az -= 2.0 * omega * z[vel + 3 * j + 1]
        else:
            ay += gravity
        dzdt[vel + 3 * j] = ax
        dzdt[vel + 3 * j + 1] = ay
        dzdt[vel + 3 * j + 2] = az
        px, py, pz = tx, ty, tz
