"""Compiled (numba) bead chain in link vectors: w = [r (n x 3), r' (n x 3), s].

r_j = R_j - R_{j+1} is link j's vector (bead 0 the subsatellite, R_n = O = 0), the
same vector the link coordinates describe by (alpha, beta, L). Integrated in this
form the tolerance means what it means in the link coordinates: an error relative to
each link, not to the chain's distance from O (docs/integrators.md, "Link vectors").
The springs read their own vector, so no difference of two positions of the chain's
size enters a tension: the Cartesian bead form's round-off floor is gone.

The right-hand side (vectors_derivative_into) is each link's own: r_j'' from the
tensions of links j - 1, j, j + 1 and the environment's terms of r_j (it is affine:
the uniform ones only on the last link), as in the link coordinates but without
their trigonometry. What acts on the beads instead (the Kepler frame's extra terms,
damping, added forces) is computed at the beads (`beads_of` gives the bead state the
Cartesian form's functions read) and added as its differences (`add_differences`);
the simplified system's constraint holds the subsatellite, the sum of the links, on
the vertical (`hold_subsatellite_into`).
"""
from __future__ import annotations

import numpy as np

from ...environment.compiled import orbiting_terms, simplified_terms
from ...integrate.jit import njit
from .kernel import _coupled, _link_terms, damping_bead_into, tension_along


@njit(cache=True, fastmath=False, inline="always")
def vector_link(w, j):
    """Link j's vector and its square."""
    rx, ry, rz = w[3 * j], w[3 * j + 1], w[3 * j + 2]
    return rx, ry, rz, rx * rx + ry * ry + rz * rz


@njit(cache=True, fastmath=False, inline="always")
def _link_acceleration(w, vel, j, p, c, x, inv_i, inv_next, omega, gravity, orbiting, last):
    """r_j'' from the tension vectors of links j - 1 (p), j (c) and j + 1 (x), its two
    beads' inverse masses, and the environment's terms of its own vector
    (kernel._link_terms: the uniform ones only on the last link, whose far end O does
    not move)."""
    rx, ry, rz = w[3 * j], w[3 * j + 1], w[3 * j + 2]
    ax, ay, az = _coupled(p, c, x, inv_i, inv_next)
    vx, vy, vz = vel[3 * j], vel[3 * j + 1], vel[3 * j + 2]
    if orbiting:
        return _link_terms(orbiting_terms(omega, gravity, 1.0, rx, ry, rz, vx, vy, vz),
                           ax, ay, az, last)
    return _link_terms(simplified_terms(omega, gravity, 1.0, rx, ry, rz, vx, vy, vz),
                       ax, ay, az, last)


@njit(cache=True, fastmath=False, inline="always")
def _tension_vector(w, j, rest, ea, slack):
    """Link j's tension vector T_j (kernel.tension_along)."""
    rx, ry, rz, square = vector_link(w, j)
    return tension_along(rx, ry, rz, square, rest[j], ea, slack)


@njit(cache=True, fastmath=False, error_model="numpy")
def vectors_derivative_into(w, n, rest, inv_mass, ea, omega, gravity, orbiting, slack, dwdt):
    """dwdt[:6n] = [r', r''] (module doc):
    r_j'' = T_{j-1} / m_j - (1 / m_j + 1 / m_{j+1}) T_j + T_{j+1} / m_{j+1} (inv_mass[n]
    = 0: O) plus the environment's terms of r_j (it is affine).

    One pass over the links, each tension vector computed once and carried to the two
    links after it (measured faster at 320 beads than a vectorised pass of the
    tensions and one of the links: 1.46 against 1.61 us); the last link after the
    loop, so that the loop has no branch."""
    m = 3 * n
    vel = w[m:2 * m]
    acc = dwdt[m:2 * m]
    for k in range(m):
        dwdt[k] = vel[k]
    if n == 0:
        return
    zero = (0.0, 0.0, 0.0)
    prev = zero
    cur = _tension_vector(w, 0, rest, ea, slack)
    for j in range(n - 1):
        nxt = _tension_vector(w, j + 1, rest, ea, slack)
        acc[3 * j], acc[3 * j + 1], acc[3 * j + 2] = _link_acceleration(
            w, vel, j, prev, cur, nxt, inv_mass[j], inv_mass[j + 1], omega, gravity, orbiting,
            False)
        prev = cur
        cur = nxt
    k = n - 1
    acc[3 * k], acc[3 * k + 1], acc[3 * k + 2] = _link_acceleration(
        w, vel, k, prev, cur, zero, inv_mass[k], inv_mass[k + 1], omega, gravity, orbiting,
        True)


@njit(cache=True, fastmath=False)
def beads_of(w, n):
    """The bead state [R, R'] (6n) of the link vectors w: the sums from O outward."""
    z = np.empty(6 * n)
    for k in range(6):  # the positions' three components, then the velocities'
        base = 3 * n * (k // 3) + k % 3
        s = 0.0
        for j in range(n - 1, -1, -1):
            s += w[base + 3 * j]
            z[base + 3 * j] = s
    return z


@njit(cache=True, fastmath=False)
def damping_vectors_into(w, n, rest, inv_mass, ea, c, slack, rest_rate, last_rate, dwdt):
    """Add the Kelvin-Voigt tensions c eps' to the beads' accelerations dwdt[3n:6n]
    (kernel.damping_cartesian_into, each link's vector and rate read directly)."""
    vel = w[3 * n:6 * n]
    acc = dwdt[3 * n:6 * n]
    px = py = pz = 0.0
    for j in range(n):
        rr = last_rate if j == n - 1 else rest_rate
        px, py, pz = damping_bead_into(acc, j, w[3 * j], w[3 * j + 1], w[3 * j + 2],
                                       vel[3 * j], vel[3 * j + 1], vel[3 * j + 2], rest[j], rr,
                                       ea, c, slack, inv_mass[j], px, py, pz)


@njit(cache=True, fastmath=False)
def add_differences(beads, n, dwdt):
    """Add to the links' accelerations dwdt[3n:6n] what accelerations of the beads,
    beads[3n:6n], make of them: A_j - A_{j+1} (the last link's: A_{n-1})."""
    acc = dwdt[3 * n:6 * n]
    add = beads[3 * n:6 * n]
    for k in range(3 * (n - 1)):
        acc[k] += add[k] - add[k + 3]
    for k in range(3 * (n - 1), 3 * n):
        acc[k] += add[k]


@njit(cache=True, fastmath=False)
def hold_subsatellite_into(dwdt, n):
    """The simplified system: the subsatellite stays on the vertical. Its acceleration
    is the sum of the links' (R_0 = sum r_j); a constraint force on it along X and Z
    enters link 0's alone and cancels that sum's X and Z (the link coordinates'
    constrain_subsatellite)."""
    acc = dwdt[3 * n:6 * n]
    sx = sz = 0.0
    for j in range(n):
        sx += acc[3 * j]
        sz += acc[3 * j + 2]
    acc[0] -= sx
    acc[2] -= sz
