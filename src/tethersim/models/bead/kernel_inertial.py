"""Compiled (numba) bead chain in link vectors on inertial axes, for RKN12.

z = [qx, qy, qz, tau, ux, uy, uz, 1]: the link vectors r_j = R_j - R_{j+1} of
kernel_vectors.py on axes that do not turn with the orbit frame, q_j = Q(tau) r_j
(Q(tau) the rotation by Omega tau about X, the orbit normal: the LVLH frame turns at
Omega about it, design.md §1), each component of all links together (so that the
loops over the links vectorise), then their rates u = q'. tau is the time since the
segment began: it rides in the state as a position whose rate is 1, so that the map
back needs nothing but the state. On these axes the accelerations do not depend on
the velocities (Coriolis' and the centrifugal terms are gone) and the tidal
acceleration of the circular orbit, W^2 (-X, 2Y, -Z) in the frame, becomes

    a = W^2 (3 (e . q) e - q),    e = Q(tau) Y = (0, cos W tau, sin W tau),

so the chain is y'' = f(t, y), which Runge-Kutta-Nystrom methods integrate
(integrate/rkn12.py). The simplified system's frame does not turn (Q = 1): uniform
gravity on the last link and the subsatellite (the sum of the links) held on the
vertical, as in kernel_vectors.py.

Only a chain whose equations have no velocity in them has this form: a fixed reel,
no damping, no added force that reads the velocities (drag, the electrodynamic force;
exact gravity, J2 and constant forces are taken: inertial_forces_into), a circular
orbit (problem.py, inertial_refusal).
"""
from __future__ import annotations

import math

from ...environment.compiled import force_at, prepare_forces
from ...integrate.jit import njit
from .kernel import _bead_tangent, _lumped_length


@njit(cache=True, fastmath=False, error_model="numpy")
def inertial_derivative_into(z, n, rest, inv_mass, ea, omega, slack, factor, dz):
    """dz = [u, a(q), 0] (module doc) of the springs and the tide; the simplified system's
    gravity and hold are hold_on_vertical's. omega: the frame's rate under the axes (0:
    the simplified system, no tide). factor (n): scratch for each link's tension over its
    length, EA (|q| - rest) / (rest |q|) (0 for a slack link when `slack`)."""
    m = 3 * n + 1
    for k in range(m):
        dz[k] = z[m + k]
    qx, qy, qz = z[0:n], z[n:2 * n], z[2 * n:3 * n]
    ax, ay, az = dz[m:m + n], dz[m + n:m + 2 * n], dz[m + 2 * n:m + 3 * n]
    dz[m + 3 * n] = 0.0  # tau'' (tau' = 1)
    if n == 0:
        return
    for j in range(n):
        length = math.sqrt(qx[j] * qx[j] + qy[j] * qy[j] + qz[j] * qz[j])
        stretch = length - rest[j]
        if slack and stretch < 0.0:
            stretch = 0.0
        factor[j] = ea * stretch / (rest[j] * length)  # (one division: they are slow)
    # link j: its own tension pulls both its beads together, link j - 1's pulls bead j
    # out, link j + 1's pulls bead j + 1 in (inv_mass[n] = 0: O)
    angle = omega * z[3 * n]
    ey, ez = math.cos(angle), math.sin(angle)
    w2 = omega * omega
    for j in range(n):
        own = -(inv_mass[j] + inv_mass[j + 1]) * factor[j]
        along = 3.0 * (qy[j] * ey + qz[j] * ez)
        ax[j] = own * qx[j] - w2 * qx[j]
        ay[j] = own * qy[j] + w2 * (along * ey - qy[j])
        az[j] = own * qz[j] + w2 * (along * ez - qz[j])
    for j in range(1, n):
        inner = inv_mass[j] * factor[j - 1]
        ax[j] += inner * qx[j - 1]
        ay[j] += inner * qy[j - 1]
        az[j] += inner * qz[j - 1]
    for j in range(n - 1):
        outer = inv_mass[j + 1] * factor[j + 1]
        ax[j] += outer * qx[j + 1]
        ay[j] += outer * qy[j + 1]
        az[j] += outer * qz[j + 1]


@njit(cache=True, fastmath=False, error_model="numpy")
def hold_on_vertical(dz, n, gravity):
    """The simplified system's gravity and its subsatellite held on the vertical: uniform
    gravity on the last link only (O does not move), and the subsatellite (the sum of the
    links) kept from moving across it."""
    m = 3 * n + 1
    ax, ay, az = dz[m:m + n], dz[m + n:m + 2 * n], dz[m + 2 * n:m + 3 * n]
    ay[n - 1] += gravity
    sx = sz = 0.0
    for j in range(n):
        sx += ax[j]
        sz += az[j]
    ax[0] -= sx
    az[0] -= sz


@njit(cache=True, fastmath=False, error_model="numpy")
def inertial_forces_into(t, z, n, rest, inv_mass, forces, omega, dz):
    """Add the added forces to the link accelerations, for forces of the positions, the
    tether's tangent and t only (base.Force rule 7; the others are refused: problem.py,
    inertial_refusal). Each bead's force is that of kernel.cartesian_forces_into, at
    its position in the frame (the links turned back by -Omega tau and summed from O),
    lumped as there; its acceleration F_j / m_j, turned onto these axes, pulls link j
    and pushes link j - 1 (q_j = R_j - R_{j+1})."""
    prepare_forces(forces, t)
    m = 3 * n + 1
    angle = omega * z[3 * n]
    c, s = math.cos(angle), math.sin(angle)
    ax, ay, az = dz[m:m + n], dz[m + n:m + 2 * n], dz[m + 2 * n:m + 3 * n]
    px = py = pz = 0.0  # R_{j+1} in the frame
    ex, ey, ez, length = _frame_link(z, n, n - 1, c, s)
    ox = oy = oz = next_length = 0.0  # link j - 1's
    for j in range(n - 1, -1, -1):
        rx, ry, rz = ex * length, ey * length, ez * length
        px, py, pz = px + rx, py + ry, pz + rz
        if j > 0:
            ox, oy, oz, next_length = _frame_link(z, n, j - 1, c, s)
            tx, ty, tz = _bead_tangent(ex, ey, ez, ox, oy, oz, j)
        else:
            tx, ty, tz = ex, ey, ez
        lumped = _lumped_length(rest, j, n)
        fx, fy, fz = force_at(forces, t, px, py, pz, 0.0, 0.0, 0.0, tx, ty, tz, False)
        fx, fy, fz = fx * lumped, fy * lumped, fz * lumped
        if j == 0:
            sx, sy, sz = force_at(forces, t, px, py, pz, 0.0, 0.0, 0.0, tx, ty, tz, True)
            fx, fy, fz = fx + sx, fy + sy, fz + sz
        inv = inv_mass[j]
        gx, gy, gz = fx * inv, fy * inv, fz * inv
        gy, gz = c * gy - s * gz, s * gy + c * gz  # onto these axes: Q(tau)
        ax[j] += gx
        ay[j] += gy
        az[j] += gz
        if j > 0:
            ax[j - 1] -= gx
            ay[j - 1] -= gy
            az[j - 1] -= gz
            ex, ey, ez, length = ox, oy, oz, next_length


@njit(cache=True, fastmath=False, inline="always")
def _frame_link(z, n, j, c, s):
    """Link j's direction in the frame (Q(-tau) q_j / |q_j|) and its length."""
    x, y, w = z[j], c * z[n + j] + s * z[2 * n + j], c * z[2 * n + j] - s * z[n + j]
    length = math.sqrt(x * x + y * y + w * w)
    inv = 1.0 / length
    return x * inv, y * inv, w * inv, length
