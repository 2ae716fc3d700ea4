"""Compiled (numba) bead-chain kernel: the same equations as reference.py, one loop over links.

`bead_chain_accelerations_numpy` in reference.py is the readable reference; this file
computes the same (alpha'', beta'', L'') per link with the same floating-point
expressions in the same order (fastmath off, so LLVM neither reassociates nor
contracts to FMA): results agree with the reference to the last bits of the
sines and cosines (numba's libm vs numpy's own), i.e. to round-off.

Each link needs its own tension vector and its two neighbours': a pass of the
tensions, then one of the links (vectorised: accelerations_into). A bead needs its
two links' tension vectors: one pass, carrying the last (cartesian_derivative_into).

Entry points
- `accelerations_into(q, rest, inv_mass, ea, omega, gravity, orbiting, slack, acc, trig,
  ten)`: q (6, n) the links' angles, lengths and rates, writes acc (3, n) (both may
  be views of a state vector and its derivative); inlined into its callers.
- `state_derivative_into(y, n, rest, inv_mass, ea, omega, gravity, orbiting, slack,
  dydt)`: y the model's state [alpha, beta, L, alpha', beta', L', ...] (6N + ...),
  writes dydt[:6N] = [alpha', beta', L', alpha'', beta'', L''].
- `bead_chain_accelerations_compiled(q, dq, ...)`: the (3, N) API of reference.py.
- `cartesian_derivative_into(z, n, ...)`: the same chain in bead positions.
- `link_forces_into`, `cartesian_forces_into`: add the added forces of an
  environment/compiled.py block to the two forms (called only when there are any).
- `kepler_links_into`, `kepler_cartesian_into`: the Keplerian frame's terms beyond
  the circular ones at its rate; `damping_links_into`, `damping_cartesian_into`: the
  Kelvin-Voigt tensions (both called only when the option is on).

The gravity and frame terms are the environment's (acceleration_terms of
environment/orbiting.py and simplified.py, compiled and inlined from
environment/compiled.py), summed in each form's own order.
"""
from __future__ import annotations

import math

import numpy as np

from ...environment.compiled import (OUT, POINT_ROWS, POS, TAN, VEL, force_at, forces_at_points,
                                     kepler_extra, orbiting_terms, prepare_forces,
                                     simplified_terms)
from ...integrate.jit import njit


@njit(cache=True, fastmath=False, inline="always")
def _tension(length, rest, ea, slack):
    stretch = length - rest
    if slack and stretch < 0.0:
        stretch = 0.0
    return ea * stretch / rest


@njit(cache=True, fastmath=False)
def _trig_of(alpha, beta):
    """(sin alpha, cos alpha, sin beta, cos beta) of every link, (4, n)."""
    n = alpha.shape[0]
    trig = np.empty((4, n))
    for i in range(n):
        a = alpha[i]  # read once: one sincos call (problem_kernel.link_trig)
        b = beta[i]
        trig[0, i], trig[1, i] = math.sin(a), math.cos(a)
        trig[2, i], trig[3, i] = math.sin(b), math.cos(b)
    return trig


@njit(cache=True, fastmath=False, inline="always")
def _link_terms(terms, ax, ay, az, last):
    """Add an environment's acceleration terms (orbiting_terms: environment/compiled.py)
    to a link's.

    A link vector is the difference of its two beads' positions, so it gets the
    position and velocity terms of its own vector (the environment is affine,
    environment/base.py rule 3) and the uniform ones only on the last link, whose
    far end O does not move. Summed as Eq. (15) always was: a + position + velocity.
    """
    ux, uy, uz, gx, gy, gz, cx, cy, cz = terms
    ax = ax + gx + cx
    ay = ay + gy + cy
    az = az + gz + cz
    if last:
        ax = ax + ux
        ay = ay + uy
        az = az + uz
    return ax, ay, az


@njit(cache=True, fastmath=False, inline="always")
def _point_terms(terms, ax, ay, az):
    """Add an environment's acceleration terms to a bead's: a + (uniform + (position +
    velocity)), the order the Cartesian form always summed them in."""
    ux, uy, uz, gx, gy, gz, cx, cy, cz = terms
    return ax + (ux + (gx + cx)), ay + (uy + (gy + cy)), az + (uz + (gz + cz))


@njit(cache=True, fastmath=False, inline="always")
def _tension_vector(t, sa, ca, sb, cb):
    """A link's tension vector T = t e from its tension t and its sines and cosines."""
    return t * -sb, t * (ca * cb), t * (sa * cb)


@njit(cache=True, fastmath=False, inline="always")
def _coupled(p, c, x, inv_i, inv_next):
    """The acceleration of a link's end relative to its start from the tension-like
    vectors p, c, x of links i-1, i, i+1 and the inverse masses of its two beads
    (Eq. (15)'s coupling: bead i pulled by p and pushed by c, bead i+1 pulled by c and
    pushed by x)."""
    inv_sum = inv_i + inv_next
    return (p[0] * inv_i - inv_sum * c[0] + x[0] * inv_next,
            p[1] * inv_i - inv_sum * c[1] + x[1] * inv_next,
            p[2] * inv_i - inv_sum * c[2] + x[2] * inv_next)


@njit(cache=True, fastmath=False, inline="always")
def _coupled_increment(i, p, c, x, inv_mass):
    """_coupled for link i (inverse masses inv_mass[i], inv_mass[i + 1])."""
    return _coupled(p, c, x, inv_mass[i], inv_mass[i + 1])


@njit(cache=True, fastmath=False, inline="always")
def _link_accelerations(last, p, c, x, sa, ca, sb, cb, L, da, db, dl, inv_i, inv_next,
                        omega, gravity, orbiting):
    """(alpha'', beta'', L'') of a link from the tension vectors p, c, x of links i-1, i,
    i+1 (zero beyond the chain), its sines and cosines, length and rates and its two
    beads' inverse masses; last: it is the last link. Scalars in and out: an array
    handed to an inlined function is a reference count taken and dropped."""
    ex, ey, ez = -sb, ca * cb, sa * cb
    eay, eaz = -sa * cb, ca * cb  # e_alpha has no X component
    ebx, eby, ebz = -cb, -ca * sb, -sa * sb
    ax, ay, az = _coupled(p, c, x, inv_i, inv_next)
    # the environment (environment/): the link's velocity relative to the frame
    drx = dl * ex + L * (db * ebx)
    dry = dl * ey + L * (da * eay + db * eby)
    drz = dl * ez + L * (da * eaz + db * ebz)
    if orbiting:
        ax, ay, az = _link_terms(orbiting_terms(
            omega, gravity, L, ex, ey, ez, drx, dry, drz), ax, ay, az, last)
    else:
        ax, ay, az = _link_terms(simplified_terms(
            omega, gravity, L, ex, ey, ez, drx, dry, drz), ax, ay, az, last)
    a2 = da * da
    ab2 = 2.0 * da * db
    b2 = db * db
    kx = 2.0 * dl * (db * ebx) + L * (-b2 * ex)
    ky = 2.0 * dl * (da * eay + db * eby) + L * (-a2 * ca * cb + ab2 * sa * sb - b2 * ey)
    kz = 2.0 * dl * (da * eaz + db * ebz) + L * (-a2 * sa * cb - ab2 * ca * sb - b2 * ez)
    rx = ax - kx
    ry = ay - ky
    rz = az - kz
    return ((ry * eay + rz * eaz) / (L * cb * cb), (rx * ebx + ry * eby + rz * ebz) / L,
            rx * ex + ry * ey + rz * ez)


@njit(cache=True, fastmath=False, error_model="numpy", inline="always")
def accelerations_into(q, rest, inv_mass, ea, omega, gravity, orbiting, slack, acc, trig, ten):
    """(alpha'', beta'', L'') of every link into the rows of acc (3, n) (see reference.py),
    q (6, n) the rows alpha, beta, L, alpha', beta', L'.

    trig: the links' (sin alpha, cos alpha, sin beta, cos beta) as a (4, n) array
    (_trig_of, problem_kernel.link_trig); ten: scratch for the n tensions.
    Two passes, the tensions then the links, each link's from its own and its two
    neighbours' tension vectors: the inner links' loop has no branch and no
    loop-carried value, so LLVM vectorises it (the same operations per link as one
    scalar pass: the same bits; numpy's error model: no zero-division branch).
    Inlined into its callers (which must also have numpy's error model), on two 2-D
    views and scalar helpers: each array made or handed on is a reference count
    taken and dropped (an atomic operation); a call with a dozen 1-D views cost
    ~0.35 us, as much as 80 links' arithmetic.
    """
    n = q.shape[1]
    if n == 0:
        return
    for i in range(n):
        ten[i] = _tension(q[2, i], rest[i], ea, slack)
    zero = (0.0, 0.0, 0.0)
    # T_{-1} = T_N = 0: the first and last links by themselves
    c = _tension_vector(ten[0], trig[0, 0], trig[1, 0], trig[2, 0], trig[3, 0])
    x = zero
    if n > 1:
        x = _tension_vector(ten[1], trig[0, 1], trig[1, 1], trig[2, 1], trig[3, 1])
    acc[0, 0], acc[1, 0], acc[2, 0] = _link_accelerations(
        n == 1, zero, c, x, trig[0, 0], trig[1, 0], trig[2, 0], trig[3, 0], q[2, 0], q[3, 0],
        q[4, 0], q[5, 0], inv_mass[0], inv_mass[1], omega, gravity, orbiting)
    for i in range(1, n - 1):
        acc[0, i], acc[1, i], acc[2, i] = _link_accelerations(
            False,
            _tension_vector(ten[i - 1], trig[0, i - 1], trig[1, i - 1], trig[2, i - 1],
                            trig[3, i - 1]),
            _tension_vector(ten[i], trig[0, i], trig[1, i], trig[2, i], trig[3, i]),
            _tension_vector(ten[i + 1], trig[0, i + 1], trig[1, i + 1], trig[2, i + 1],
                            trig[3, i + 1]),
            trig[0, i], trig[1, i], trig[2, i], trig[3, i], q[2, i], q[3, i], q[4, i],
            q[5, i], inv_mass[i], inv_mass[i + 1], omega, gravity, orbiting)
    if n > 1:
        k = n - 1
        acc[0, k], acc[1, k], acc[2, k] = _link_accelerations(
            True,
            _tension_vector(ten[k - 1], trig[0, k - 1], trig[1, k - 1], trig[2, k - 1],
                            trig[3, k - 1]),
            _tension_vector(ten[k], trig[0, k], trig[1, k], trig[2, k], trig[3, k]), zero,
            trig[0, k], trig[1, k], trig[2, k], trig[3, k], q[2, k], q[3, k], q[4, k],
            q[5, k], inv_mass[k], inv_mass[k + 1], omega, gravity, orbiting)


@njit(cache=True, fastmath=False, error_model="numpy")
def state_derivative_into(y, n, rest, inv_mass, ea, omega, gravity, orbiting, slack, dydt,
                          trig, ten=None):
    """dydt[:6n] = [q', q''] for the state y = [q (3n), q' (3n), ...]. trig: the links'
    sines and cosines (see accelerations_into), or (4, 0) to compute them here; ten:
    scratch for the n tensions (None: allocated here)."""
    for k in range(3 * n):
        dydt[k] = y[3 * n + k]
    if trig.shape[1] == 0:
        trig = _trig_of(y[0:n], y[n:2 * n])
    if ten is None:
        ten = np.empty(n)
    accelerations_into(y[0:6 * n].reshape((6, n)), rest, inv_mass, ea, omega, gravity,
                       orbiting, slack, dydt[3 * n:6 * n].reshape((3, n)), trig, ten)


@njit(cache=True, fastmath=False, error_model="numpy")
def _accelerations(q, dq, rest, inv_mass, ea, omega, gravity, orbiting, slack):
    n = q.shape[1]
    out = np.empty((3, n))
    accelerations_into(np.concatenate((q, dq)), rest, inv_mass, ea, omega, gravity, orbiting,
                       slack, out, _trig_of(q[0], q[1]), np.empty(n))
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


@njit(cache=True, fastmath=False, inline="always")
def cartesian_link(pos, j, last):
    """Link j's vector r_j = R_j - R_{j+1} (last: r_j = R_j, R_n being O = 0) and its
    square r_j . r_j; pos[3j:3j + 3] = R_j."""
    if last:
        rx, ry, rz = pos[3 * j], pos[3 * j + 1], pos[3 * j + 2]
    else:
        rx = pos[3 * j] - pos[3 * j + 3]
        ry = pos[3 * j + 1] - pos[3 * j + 4]
        rz = pos[3 * j + 2] - pos[3 * j + 5]
    return rx, ry, rz, rx * rx + ry * ry + rz * rz


@njit(cache=True, fastmath=False, inline="always")
def tension_along(rx, ry, rz, square, rest, ea, slack):
    """Tension vector EA (|r| - rest) / rest r / |r| of a link's vector r (square: r . r)."""
    length = math.sqrt(square)
    f = _tension(length, rest, ea, slack) / length
    return f * rx, f * ry, f * rz


@njit(cache=True, fastmath=False, inline="always")
def _cartesian_tension(pos, j, last, rest, ea, slack):
    """Tension vector T_j of link j (cartesian_link)."""
    rx, ry, rz, square = cartesian_link(pos, j, last)
    return tension_along(rx, ry, rz, square, rest[j], ea, slack)


@njit(cache=True, fastmath=False, inline="always")
def _cartesian_bead(pos, vel, acc, j, p, c, inv_mass, omega, gravity, orbiting):
    """Bead j's acceleration into acc[3j:3j + 3]: (T_{j-1} - T_j) / m_j (p, c) plus the
    environment's terms at its position and velocity."""
    inv = inv_mass[j]
    ax = (p[0] - c[0]) * inv
    ay = (p[1] - c[1]) * inv
    az = (p[2] - c[2]) * inv
    x, y, zz = pos[3 * j], pos[3 * j + 1], pos[3 * j + 2]
    vx, vy, vz = vel[3 * j], vel[3 * j + 1], vel[3 * j + 2]
    if orbiting:
        ax, ay, az = _point_terms(orbiting_terms(
            omega, gravity, 1.0, x, y, zz, vx, vy, vz), ax, ay, az)
    else:
        ax, ay, az = _point_terms(simplified_terms(
            omega, gravity, 1.0, x, y, zz, vx, vy, vz), ax, ay, az)
    acc[3 * j] = ax
    acc[3 * j + 1] = ay
    acc[3 * j + 2] = az


@njit(cache=True, fastmath=False, error_model="numpy")
def cartesian_derivative_into(z, n, rest, inv_mass, ea, omega, gravity, orbiting, slack, dzdt):
    """The same chain in Cartesian beads: dzdt[:6n] for z = [R (n x 3), R' (n x 3), ...].

    R_j is bead j in LVLH (bead 0 the subsatellite), r_j = R_j - R_{j+1} its link
    (R_n = O = 0). Bead j feels T_{j-1} - T_j with T_j = EA (|r_j| - rest_j) /
    rest_j e_j, plus the environment's acceleration at R_j: the rotating frame's
    terms (-W^2 X, 3 W^2 Y + 2 W Z', -2 W Y') or, for the simplified system,
    uniform gravity along +Y. No trigonometry:
    the cheap form of the kernel, for integrating in Cartesian coordinates.

    One pass over the beads, each link's tension vector carried to the next bead; the
    velocities and accelerations indexed through views of their own (an index of z
    offset by 3n in the loop cost half of the kernel's time; two views, each a
    reference count taken and dropped per call, are the cheapest), the last link
    (its far end O) after the loop, so that the loop has no branch. Divisions and
    square roots bound it: a second pass over stored tension vectors (vectorised,
    with strided loads) measured slower. numpy's error model: no zero-division
    branch. The same expressions per bead as ever, so the same bits.
    """
    m = 3 * n
    vel = z[m:2 * m]
    acc = dzdt[m:2 * m]
    for k in range(m):
        dzdt[k] = vel[k]
    if n == 0:
        return
    prev = (0.0, 0.0, 0.0)  # T_{-1}: none before the subsatellite
    for j in range(n - 1):
        cur = _cartesian_tension(z, j, False, rest, ea, slack)
        _cartesian_bead(z, vel, acc, j, prev, cur, inv_mass, omega, gravity, orbiting)
        prev = cur
    cur = _cartesian_tension(z, n - 1, True, rest, ea, slack)
    _cartesian_bead(z, vel, acc, n - 1, prev, cur, inv_mass, omega, gravity, orbiting)


@njit(cache=True, fastmath=False, inline="always")
def _lumped_length(rest, j, n):
    """The undeformed tether length bead j carries (rhs.lumped_lengths)."""
    before = 0.5 * rest[j - 1] if j > 0 else 0.0
    return before + (rest[j] if j == n - 1 else 0.5 * rest[j])


@njit(cache=True, fastmath=False, inline="always")
def _bead_tangent(ex, ey, ez, px, py, pz, j):
    """The tether's unit tangent at bead j (toward the subsatellite): along link j's
    direction e and the next link's p (the mean of the two; e alone at bead 1)."""
    if j == 0:
        return ex, ey, ez
    sx, sy, sz = ex + px, ey + py, ez + pz
    inv = 1.0 / math.sqrt(sx * sx + sy * sy + sz * sz)
    return sx * inv, sy * inv, sz * inv


@njit(cache=True, fastmath=False, inline="always")
def _tangents_into(w, e, n):
    """The tether's unit tangent at each bead (_bead_tangent) into rows TAN of w from the
    link directions in rows e, e + 1, e + 2: a loop with no branch, over contiguous rows."""
    w[TAN, 0], w[TAN + 1, 0], w[TAN + 2, 0] = w[e, 0], w[e + 1, 0], w[e + 2, 0]
    for j in range(1, n):
        sx = w[e, j] + w[e, j - 1]
        sy = w[e + 1, j] + w[e + 1, j - 1]
        sz = w[e + 2, j] + w[e + 2, j - 1]
        inv = 1.0 / math.sqrt(sx * sx + sy * sy + sz * sz)
        w[TAN, j], w[TAN + 1, j], w[TAN + 2, j] = sx * inv, sy * inv, sz * inv


@njit(cache=True, fastmath=False, inline="always")
def _bead_forces(forces, t, w, rest, inv_mass, n):
    """F_j / m_j into rows OUT of w (compiled.forces_at_points): the force per unit
    length at each bead times its lumped length, the subsatellite's force on bead 0."""
    forces_at_points(forces, t, w, n)
    for j in range(n):
        lumped = _lumped_length(rest, j, n)
        w[OUT, j], w[OUT + 1, j], w[OUT + 2, j] = (w[OUT, j] * lumped, w[OUT + 1, j] * lumped,
                                                   w[OUT + 2, j] * lumped)
    sx, sy, sz = force_at(forces, t, w[POS, 0], w[POS + 1, 0], w[POS + 2, 0], w[VEL, 0],
                          w[VEL + 1, 0], w[VEL + 2, 0], w[TAN, 0], w[TAN + 1, 0], w[TAN + 2, 0],
                          True)
    w[OUT, 0], w[OUT + 1, 0], w[OUT + 2, 0] = w[OUT, 0] + sx, w[OUT + 1, 0] + sy, w[OUT + 2, 0] + sz
    for j in range(n):
        inv = inv_mass[j]
        w[OUT, j], w[OUT + 1, j], w[OUT + 2, j] = (w[OUT, j] * inv, w[OUT + 1, j] * inv,
                                                   w[OUT + 2, j] * inv)


@njit(cache=True, fastmath=False, error_model="numpy")
def link_forces_into(t, y, n, rest, inv_mass, forces, trig, dydt):
    """Add the added forces of block `forces` (environment/compiled.py) to the link
    accelerations dydt[3n:6n] of the link state y (rhs.link_force_accelerations).

    Bead j carries F_j = f(R_j, R_j', t_j) lumped_j (+ the subsatellite force on bead 0),
    t_j its tangent (_bead_tangent); link j gets F_j/m_j - F_{j+1}/m_{j+1} (none beyond
    bead N: O does not move), projected on its basis as in accelerations_into. trig:
    link_trig's (4, n). In passes over the beads (directions, positions and
    velocities; tangents; each force over every bead; the projection), so that each
    force's loop is its arithmetic alone and vectorises (numpy's error model: no
    zero-division branch).
    """
    prepare_forces(forces, t)
    e = POINT_ROWS  # rows of the links' directions, after forces_at_points' rows
    w = np.empty((POINT_ROWS + 3, n))
    # bead positions and velocities R_j = sum_{i >= j} r_i, from the shuttle out
    px = py = pz = 0.0
    vx = vy = vz = 0.0
    for j in range(n - 1, -1, -1):
        sa, ca, sb, cb = trig[0, j], trig[1, j], trig[2, j], trig[3, j]
        L = y[2 * n + j]
        da, db, dl = y[3 * n + j], y[4 * n + j], y[5 * n + j]
        ex, ey, ez = -sb, ca * cb, sa * cb
        eay, eaz = -sa * cb, ca * cb
        ebx, eby, ebz = -cb, -ca * sb, -sa * sb
        px += L * ex
        py += L * ey
        pz += L * ez
        vx += dl * ex + L * (db * ebx)
        vy += dl * ey + L * (da * eay + db * eby)
        vz += dl * ez + L * (da * eaz + db * ebz)
        w[e, j], w[e + 1, j], w[e + 2, j] = ex, ey, ez
        w[POS, j], w[POS + 1, j], w[POS + 2, j] = px, py, pz
        w[VEL, j], w[VEL + 1, j], w[VEL + 2, j] = vx, vy, vz
    _tangents_into(w, e, n)
    _bead_forces(forces, t, w, rest, inv_mass, n)
    nx = ny = nz = 0.0  # F_{j+1} / m_{j+1}
    for j in range(n - 1, -1, -1):
        sa, ca, sb, cb = trig[0, j], trig[1, j], trig[2, j], trig[3, j]
        L = y[2 * n + j]
        ex, ey, ez = -sb, ca * cb, sa * cb
        eay, eaz = -sa * cb, ca * cb
        ebx, eby, ebz = -cb, -ca * sb, -sa * sb
        ax, ay, az = w[OUT, j], w[OUT + 1, j], w[OUT + 2, j]
        dx, dy, dz = ax - nx, ay - ny, az - nz
        dydt[5 * n + j] += dx * ex + dy * ey + dz * ez
        dydt[3 * n + j] += (dy * eay + dz * eaz) / (L * cb * cb)
        dydt[4 * n + j] += (dx * ebx + dy * eby + dz * ebz) / L
        nx, ny, nz = ax, ay, az


@njit(cache=True, fastmath=False, inline="always")
def _link_direction(z, j, n):
    """Unit vector of link j, R_j - R_{j+1} (R_n = O = 0), of the Cartesian state z."""
    x, y, w = z[3 * j], z[3 * j + 1], z[3 * j + 2]
    if j < n - 1:
        x, y, w = x - z[3 * j + 3], y - z[3 * j + 4], w - z[3 * j + 5]
    inv = 1.0 / math.sqrt(x * x + y * y + w * w)
    return x * inv, y * inv, w * inv


@njit(cache=True, fastmath=False, error_model="numpy")
def cartesian_forces_into(t, z, n, rest, inv_mass, forces, dzdt):
    """Add the added forces to the bead accelerations dzdt[3n:6n] of the Cartesian
    state z: F_j / m_j, F_j as in link_forces_into. One pass over the beads, each
    bead's forces by force_at: cheaper here than link_forces_into's passes, whose
    fixed cost the Cartesian form's own few nanoseconds per bead do not hide."""
    prepare_forces(forces, t)
    vel = 3 * n
    ox, oy, oz = 0.0, 0.0, 0.0  # the outer link's direction
    for j in range(n):
        x, y, zz = z[3 * j], z[3 * j + 1], z[3 * j + 2]
        vx, vy, vz = z[vel + 3 * j], z[vel + 3 * j + 1], z[vel + 3 * j + 2]
        ex, ey, ez = _link_direction(z, j, n)
        tx, ty, tz = _bead_tangent(ex, ey, ez, ox, oy, oz, j)
        ox, oy, oz = ex, ey, ez
        lumped = _lumped_length(rest, j, n)
        fx, fy, fz = force_at(forces, t, x, y, zz, vx, vy, vz, tx, ty, tz, False)
        fx, fy, fz = fx * lumped, fy * lumped, fz * lumped
        if j == 0:
            sx, sy, sz = force_at(forces, t, x, y, zz, vx, vy, vz, tx, ty, tz, True)
            fx, fy, fz = fx + sx, fy + sy, fz + sz
        inv = inv_mass[j]
        dzdt[vel + 3 * j] += fx * inv
        dzdt[vel + 3 * j + 1] += fy * inv
        dzdt[vel + 3 * j + 2] += fz * inv


@njit(cache=True, fastmath=False)
def kepler_links_into(y, n, trig, d, accel, dydt):
    """Add what the Keplerian frame adds to the circular terms at its rate nu' (kernel run
    with omega = nu'; environment/kepler.py extra_terms, d = mu / R^3 - nu'^2, accel =
    nu'') to the link accelerations dydt[3n:6n]: each link at its own vector
    (reference.kepler_link_accelerations)."""
    for j in range(n):
        sa, ca, sb, cb = trig[0, j], trig[1, j], trig[2, j], trig[3, j]
        L = y[2 * n + j]
        ex, ey, ez = -sb, ca * cb, sa * cb
        dx, dy, dz = kepler_extra(d, accel, L * ex, L * ey, L * ez)
        dydt[5 * n + j] += dx * ex + dy * ey + dz * ez
        dydt[3 * n + j] += (dy * (-sa * cb) + dz * (ca * cb)) / (L * cb * cb)
        dydt[4 * n + j] += (dx * -cb + dy * (-ca * sb) + dz * (-sa * sb)) / L


@njit(cache=True, fastmath=False)
def kepler_cartesian_into(z, n, d, accel, dzdt):
    """The same for the Cartesian state: each bead at its own position (the accelerations
    a view: cartesian_derivative_into)."""
    acc = dzdt[3 * n:6 * n]
    for j in range(n):
        dx, dy, dz = kepler_extra(d, accel, z[3 * j], z[3 * j + 1], z[3 * j + 2])
        acc[3 * j] += dx
        acc[3 * j + 1] += dy
        acc[3 * j + 2] += dz


@njit(cache=True, fastmath=False, inline="always")
def _damping_tension(length, rate, rest, rest_rate, ea, c, slack):
    """c eps' of one link, eps' = (L' - rest' L / rest) / rest (reference.damping_tensions):
    none on a slack link, and never more compression than its elastic tension."""
    extra = c * ((rate - rest_rate * length / rest) / rest)
    if slack:
        if length <= rest:
            return 0.0
        elastic = _tension(length, rest, ea, slack)
        if extra < -elastic:
            extra = -elastic
    return extra


@njit(cache=True, fastmath=False)
def damping_links_into(y, n, rest, inv_mass, ea, c, slack, rest_rate, last_rate, trig, dydt):
    """Add the Kelvin-Voigt tensions c eps' to the link accelerations dydt[3n:6n] in the
    coupled form of Eq. (15) (reference.damping_link_accelerations). rest' is
    rest_rate on every link but the last, last_rate on it."""
    px = py = pz = 0.0  # increment of link j - 1
    sa, ca, sb, cb = trig[0, 0], trig[1, 0], trig[2, 0], trig[3, 0]
    rr = last_rate if n == 1 else rest_rate
    t = _damping_tension(y[2 * n], y[5 * n], rest[0], rr, ea, c, slack)
    cx, cy, cz = t * -sb, t * (ca * cb), t * (sa * cb)
    for i in range(n):
        if i + 1 < n:
            sa1, ca1, sb1, cb1 = trig[0, i + 1], trig[1, i + 1], trig[2, i + 1], trig[3, i + 1]
            rr = last_rate if i + 1 == n - 1 else rest_rate
            t1 = _damping_tension(y[2 * n + i + 1], y[5 * n + i + 1], rest[i + 1], rr, ea, c,
                                  slack)
            xx, xy, xz = t1 * -sb1, t1 * (ca1 * cb1), t1 * (sa1 * cb1)
        else:
            sa1 = ca1 = sb1 = cb1 = 0.0
            xx = xy = xz = 0.0
        dx, dy, dz = _coupled_increment(i, (px, py, pz), (cx, cy, cz), (xx, xy, xz),
                                        inv_mass)
        L = y[2 * n + i]
        dydt[5 * n + i] += dx * -sb + dy * (ca * cb) + dz * (sa * cb)
        dydt[3 * n + i] += (dy * (-sa * cb) + dz * (ca * cb)) / (L * cb * cb)
        dydt[4 * n + i] += (dx * -cb + dy * (-ca * sb) + dz * (-sa * sb)) / L
        px, py, pz = cx, cy, cz
        cx, cy, cz = xx, xy, xz
        sa, ca, sb, cb = sa1, ca1, sb1, cb1


@njit(cache=True, fastmath=False, inline="always")
def damping_bead_into(acc, j, rx, ry, rz, vx, vy, vz, rest, rest_rate, ea, c, slack, inv, px,
                      py, pz):
    """Bead j's share of the Kelvin-Voigt tensions: link j's (its vector r and rate r')
    T_j = c eps' r / |r| pulls it back, link j - 1's (px, py, pz) forward; adds
    (T_{j-1} - T_j) / m_j to acc[3j:3j + 3] and returns T_j for the next bead."""
    length = math.sqrt(rx * rx + ry * ry + rz * rz)
    rate = (rx * vx + ry * vy + rz * vz) / length
    f = _damping_tension(length, rate, rest, rest_rate, ea, c, slack) / length
    tx, ty, tz = f * rx, f * ry, f * rz
    acc[3 * j] += (px - tx) * inv
    acc[3 * j + 1] += (py - ty) * inv
    acc[3 * j + 2] += (pz - tz) * inv
    return tx, ty, tz


@njit(cache=True, fastmath=False)
def damping_cartesian_into(z, n, rest, inv_mass, ea, c, slack, rest_rate, last_rate, dzdt):
    """The same for the Cartesian state: bead j gets (T_{j-1} - T_j) / m_j of the
    increments, link j = R_j - R_{j+1} (R_n = O), L' = r . r' / |r| (velocities and
    accelerations as views: cartesian_derivative_into)."""
    vel = z[3 * n:6 * n]
    acc = dzdt[3 * n:6 * n]
    px = py = pz = 0.0
    for j in range(n):
        if j + 1 < n:
            rx = z[3 * j] - z[3 * j + 3]
            ry = z[3 * j + 1] - z[3 * j + 4]
            rz = z[3 * j + 2] - z[3 * j + 5]
            vx = vel[3 * j] - vel[3 * j + 3]
            vy = vel[3 * j + 1] - vel[3 * j + 4]
            vz = vel[3 * j + 2] - vel[3 * j + 5]
        else:
            rx, ry, rz = z[3 * j], z[3 * j + 1], z[3 * j + 2]
            vx, vy, vz = vel[3 * j], vel[3 * j + 1], vel[3 * j + 2]
        rr = last_rate if j == n - 1 else rest_rate
        px, py, pz = damping_bead_into(acc, j, rx, ry, rz, vx, vy, vz, rest[j], rr, ea, c,
                                       slack, inv_mass[j], px, py, pz)
