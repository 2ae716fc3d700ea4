"""The bead model's compiled right-hand sides and events, reel and control law included.

numba functions of the signature integrate.problem.PROBLEM_SIG (t, y, p, out): the
kernel (kernel.py) plus BeadModel's reel (model.py: `reel_state`,
`_tension_reel`, `_layout`, `rhs`, `events`) with the same floating-point
expressions in the same order, so that they agree with BeadModel.rhs to
round-off. p is the parameter vector of compiled.pack_params (layout below); it
doubles as scratch space for the rest lengths and inverse masses, which follow
the reel variable at every call.

Two state forms, the same equations:
- native (link coordinates, model.py): y = [alpha, beta, L, alpha', beta', L', s];
- Cartesian (kernel.cartesian_derivative_into): z = [R (n x 3), R' (n x 3), s].

s is the reel variable (b for the anchor method, l for variable_mass) under no
law, a holding law or a length-rate law, and the lagged reel rate under a
tension law.
"""
from __future__ import annotations

import math

from numba import njit

from ...control import compiled as cl
from ...integrate.problem import PROBLEM_SIG
from .kernel import cartesian_derivative_into, state_derivative_into

# parameter vector: header
(N, EA, OMEGA, GRAVITY, ORBITING, SLACK, RHO, M_SUB, DIVERGENCE, METHOD, REEL, LAW,
 RATE_FILTER, SEG_LENGTH, FINAL_LENGTH, NOMINAL, SEG_SUM, SEG_HEAD_SUM) = range(18)
HEADER = 24
LAW0 = HEADER  # the law's parameters (control/compiled.py), N_PARAMS slots
ARRAYS = LAW0 + cl.N_PARAMS  # then rest (n), inv_mass (n + 1), segment (n), base mass (n),
# and scratch for the links' sines and cosines (4 n)
# p[METHOD]
ANCHOR, VARIABLE_MASS = 0, 1
# p[REEL]: what the reel does and what the last state element is
FIXED, LENGTH_RATE, TENSION = 0, 1, 2  # (no law or holding), s' = l', tension law


def size(n):
    return ARRAYS + 8 * n + 1


@njit(cache=True, fastmath=False)
def link_trig(y, p, n):
    """(4, n) view of p's scratch holding sin alpha, cos alpha, sin beta, cos beta per link:
    computed once per call and shared by the tension law's link sums and the kernel."""
    start = ARRAYS + 4 * n + 1
    trig = p[start:start + 4 * n].reshape((4, n))
    for i in range(n):
        trig[0, i] = math.sin(y[i])
        trig[1, i] = math.cos(y[i])
        trig[2, i] = math.sin(y[n + i])
        trig[3, i] = math.cos(y[n + i])
    return trig


@njit(cache=True, inline="always")
def _rest(p, n):
    return p[ARRAYS:ARRAYS + n]


@njit(cache=True, inline="always")
def _inv_mass(p, n):
    return p[ARRAYS + n:ARRAYS + 2 * n + 1]


@njit(cache=True, fastmath=False)
def set_layout(reel, p, n):
    """BeadModel._layout(reel): rest lengths and inverse masses written into p."""
    rest = _rest(p, n)
    inv = _inv_mass(p, n)
    seg = p[ARRAYS + 2 * n + 1:ARRAYS + 3 * n + 1]
    rho = p[RHO]
    if p[METHOD] == VARIABLE_MASS:
        # BeadChain(np.full(n, l / n), 0, m, rho): masses (0.5 rho)(l_i + l_{i-1}),
        # + m on the first, + rho (0.5 l_N + 0) on the last
        s = reel / n
        half = 0.5 * rho
        for i in range(n):
            m = half * (s + (s if i > 0 else 0.0))
            if i == 0:
                m += p[M_SUB]
            if i == n - 1:
                m += rho * (0.5 * s + 0.0)
            rest[i] = s
            inv[i] = 1.0 / m
    else:
        # chain.rest_lengths(b), chain.inverse_masses(b): only link/bead N depend on b
        base = p[ARRAYS + 3 * n + 1:ARRAYS + 4 * n + 1]
        rest[n - 1] = seg[n - 1] + reel
        inv[n - 1] = 1.0 / (base[n - 1] + rho * (0.5 * seg[n - 1] + reel))
    inv[n] = 0.0


@njit(cache=True, fastmath=False, inline="always")
def _length_of(rest_last, p, n):
    """BeadModel._length_of."""
    if p[METHOD] == VARIABLE_MASS:
        return rest_last * n
    return p[SEG_HEAD_SUM] + rest_last


@njit(cache=True, inline="always")
def _no_trig(p):
    return p[:0].reshape((4, 0))


@njit(cache=True, fastmath=False)
def _link_sums(y, n, trig):
    """Subsatellite position (Y, Z) and velocity (Y', Z'): sums of the link vectors."""
    sy = sz = dsy = dsz = 0.0
    for i in range(n):
        sa = trig[0, i]
        ca = trig[1, i]
        sb = trig[2, i]
        cb = trig[3, i]
        L = y[2 * n + i]
        da = y[3 * n + i]
        db = y[4 * n + i]
        dl = y[5 * n + i]
        ey, ez = ca * cb, sa * cb
        sy += L * ey
        sz += L * ez
        dsy += dl * ey + L * (da * (-sa * cb) + db * (-ca * sb))
        dsz += dl * ez + L * (da * (ca * cb) + db * (-sa * sb))
    return sy, sz, dsy, dsz


@njit(cache=True, fastmath=False)
def reel_state(t, y, p, n, cartesian, trig):
    """BeadModel.reel_state: (s, l, l') with s = b (anchor) or l (variable_mass).

    trig: link_trig(y, p, n) for the link-coordinate state (unused in Cartesian form).
    """
    mode = p[REEL]
    law = int(p[LAW])
    c = p[LAW0:LAW0 + cl.N_PARAMS]
    last = y[6 * n]
    if mode != TENSION:
        length = last if p[METHOD] == VARIABLE_MASS else p[SEG_SUM] + last
        rate = cl.length_rate(law, c, t, length) if mode == LENGTH_RATE else 0.0
        return last, length, rate
    # tension law: rest_N = L_N EA / (EA + T), T from the law at l (fixed point)
    if cartesian:
        k = 3 * (n - 1)
        x, yy, z = y[k], y[k + 1], y[k + 2]
        vx, vy, vz = y[3 * n + k], y[3 * n + k + 1], y[3 * n + k + 2]
        length_n = math.sqrt(x * x + yy * yy + z * z)
        rate_n = (x * vx + yy * vy + z * vz) / length_n
        sy, sz, dsy, dsz = y[1], y[2], y[3 * n + 1], y[3 * n + 2]
    else:
        length_n = y[3 * n - 1]
        rate_n = y[6 * n - 1]
        sy, sz, dsy, dsz = _link_sums(y, n, trig)
    theta_rate = (sy * dsz - sz * dsy) / (sy * sy + sz * sz)
    ea = p[EA]
    length = p[NOMINAL]
    for _ in range(3):
        factor = ea / (ea + cl.tension(law, c, t, length, last, theta_rate))
        length = _length_of(length_n * factor, p, n)
    factor = ea / (ea + cl.tension(law, c, t, length, last, theta_rate))
    length = _length_of(length_n * factor, p, n)
    if p[METHOD] == VARIABLE_MASS:
        return length, length, rate_n * factor * n
    seg = p[ARRAYS + 2 * n + 1:ARRAYS + 3 * n + 1]
    return length_n * factor - seg[n - 1], length, rate_n * factor * 1.0


@njit(cache=True, fastmath=False, inline="always")
def _reel_derivative(y, p, n, rate):
    if p[REEL] == TENSION:
        return (rate - y[6 * n]) / p[RATE_FILTER]  # the lagged reel rate
    return rate


@njit(cache=True, fastmath=False)
def constrain_subsatellite(y, n, dydt):
    """BeadModel._constrain_subsatellite (simplified system): bead 1 stays on the vertical.

    The constraint force F = -m_1 (X'', 0, Z'') of the free chain's bead 1 (the sum
    of the link accelerations r_i'', kinematics.link_accelerations) enters link 1's
    equation only, projected on its basis.
    """
    tx = tz = 0.0
    for i in range(n):
        sa = math.sin(y[i])
        ca = math.cos(y[i])
        sb = math.sin(y[n + i])
        cb = math.cos(y[n + i])
        L = y[2 * n + i]
        da, db, dl = y[3 * n + i], y[4 * n + i], y[5 * n + i]
        dda, ddb, ddl = dydt[3 * n + i], dydt[4 * n + i], dydt[5 * n + i]
        tx += (ddl * -sb + L * (ddb * -cb) + 2.0 * dl * (db * -cb) + L * (-(db * db) * -sb))
        tz += (ddl * (sa * cb) + L * (dda * (ca * cb) + ddb * (-sa * sb))
               + 2.0 * dl * (da * (ca * cb) + db * (-sa * sb))
               + L * (da * da * (-sa * cb) + 2.0 * (da * db) * (-ca * sb) - db * db * (sa * cb)))
    fx, fz = -tx, -tz
    sa = math.sin(y[0])
    ca = math.cos(y[0])
    sb = math.sin(y[n])
    cb = math.cos(y[n])
    L = y[2 * n]
    dydt[3 * n] += fz * (ca * cb) / (L * cb * cb)
    dydt[4 * n] += (fx * -cb + fz * (-sa * sb)) / L
    dydt[5 * n] += fx * -sb + fz * (sa * cb)


@njit(PROBLEM_SIG, cache=True)
def bead_rhs(t, y, p, dydt):
    """BeadModel.rhs: dy/dt of the link-coordinate state."""
    n = int(p[N])
    trig = link_trig(y, p, n)
    reel, _, rate = reel_state(t, y, p, n, False, trig)
    set_layout(reel, p, n)
    state_derivative_into(y, n, _rest(p, n), _inv_mass(p, n), p[EA], p[OMEGA], p[GRAVITY],
                          p[ORBITING] != 0.0, p[SLACK] != 0.0, dydt, trig)
    if p[ORBITING] == 0.0:
        constrain_subsatellite(y, n, dydt)
    dydt[6 * n] = _reel_derivative(y, p, n, rate)


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_rhs(t, z, p, dzdt):
    """The same equations for z = [R, R', s] (kernel.cartesian_derivative_into)."""
    n = int(p[N])
    reel, _, rate = reel_state(t, z, p, n, True, _no_trig(p))
    set_layout(reel, p, n)
    cartesian_derivative_into(z, n, _rest(p, n), _inv_mass(p, n), p[EA], p[OMEGA],
                              p[GRAVITY], p[ORBITING] != 0.0, p[SLACK] != 0.0, dzdt)
    if p[ORBITING] == 0.0:  # the simplified system: the subsatellite on the vertical
        dzdt[3 * n] = 0.0
        dzdt[3 * n + 2] = 0.0
    dzdt[6 * n] = _reel_derivative(z, p, n, rate)


@njit(cache=True, fastmath=False, inline="always")
def _events(reel, length, p, out):
    out[0] = reel  # bead_removal: b = 0
    out[1] = reel - p[SEG_LENGTH]  # bead_addition: b = one link
    out[2] = length - p[FINAL_LENGTH]  # final_length (nan without l_f: never active)


@njit(PROBLEM_SIG, cache=True)
def bead_events(t, y, p, out):
    """g of BeadModel.events(), in the order of compiled.EVENT_NAMES."""
    n = int(p[N])
    # only a tension law reads the links' directions (the libration rate)
    trig = link_trig(y, p, n) if p[REEL] == TENSION else _no_trig(p)
    reel, length, _ = reel_state(t, y, p, n, False, trig)
    _events(reel, length, p, out)


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_events(t, z, p, out):
    reel, length, _ = reel_state(t, z, p, int(p[N]), True, _no_trig(p))
    _events(reel, length, p, out)


@njit(PROBLEM_SIG, cache=True)
def bead_diverged(t, y, p, out):
    """BeadModel.diverged: a non-finite state or a link longer than DIVERGENCE."""
    n = int(p[N])
    out[0] = 0.0
    lim = p[DIVERGENCE]
    for i in range(y.size):
        if not math.isfinite(y[i]):
            out[0] = 1.0
            return
    for i in range(2 * n, 3 * n):
        if abs(y[i]) > lim:
            out[0] = 1.0
            return


@njit(PROBLEM_SIG, cache=True)
def bead_cartesian_diverged(t, z, p, out):
    """bead_diverged for the Cartesian form: a link longer than DIVERGENCE."""
    n = int(p[N])
    out[0] = 0.0
    for i in range(z.size):
        if not math.isfinite(z[i]):
            out[0] = 1.0
            return
    lim2 = p[DIVERGENCE] ** 2
    for j in range(n):
        s = 0.0
        for c in range(3):
            d = z[3 * j + c] - (z[3 * j + 3 + c] if j + 1 < n else 0.0)
            s += d * d
        if s > lim2:
            out[0] = 1.0
            return
