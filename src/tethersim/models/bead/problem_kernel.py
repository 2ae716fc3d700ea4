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
- Cartesian (kernel.cartesian_derivative_into): z = [R (n x 3), R' (n x 3), s];
- link vectors (kernel_vectors.py): w = [r (n x 3), r' (n x 3), s], r_j = R_j - R_{j+1}.

The functions that read the state take its form as `cartesian`: False (link
coordinates), True (bead positions) or VECTORS; the shuttle-side link is bead N's
position vector in both Cartesian forms.

s is the reel variable (b for the anchor method, l for variable_mass) under no
law, a holding law or a length-rate law, and the lagged reel rate under a
tension law.

The control law (control/compiled.py) reads the measured-state record, kept in
p's scratch (STATE0): t, l and l' always; theta, theta', phi, phi' from the
subsatellite's position and velocity (the sum of the link vectors) when the law
reads one of them (a tension law always gets theta'); the exit direction at O
(the shuttle-side link's, relative to that line) when it reads it; the tension at O, the
shuttle-side link's, under a length-rate law that reads it (under a tension law
it is the law's own output: nan). Every function taking `law` is compiled
twice: law None for tethersim's own laws (dispatched on p[LAW], the cached
entry points bead_rhs, ... of problem_native.py, problem_cartesian.py and
problem_vectors.py), and law a first-class function for any other law
(the *_law functions below, compiled by control.compiled.law_kernel on first
use).
"""
from __future__ import annotations

import math

import numpy as np

from ...control import compiled as cl
from ...control import limits as rl
from ...control import limits_compiled as lc
from ...control.base import (EXIT_IN_PLANE, EXIT_IN_PLANE_RATE, EXIT_OUT_OF_PLANE,
                             EXIT_OUT_OF_PLANE_RATE, PHI, PHI_RATE, TENSION0, THETA,
                             THETA_RATE)
from ...control.exit import exit_angles, link_direction
from ...environment.compiled import force_block, kepler_frame
from ...integrate.jit import njit
from .kernel import (cartesian_derivative_into, cartesian_forces_into, cartesian_link,
                     damping_cartesian_into, damping_links_into, kepler_cartesian_into,
                     kepler_links_into, link_forces_into, state_derivative_into)
from .kernel_vectors import (add_differences, beads_of, damping_vectors_into,
                             hold_subsatellite_into, vector_link, vectors_derivative_into)

# parameter vector: header
(N, EA, OMEGA, GRAVITY, ORBITING, SLACK, RHO, M_SUB, DIVERGENCE, METHOD, REEL, LAW,
 RATE_FILTER, SEG_LENGTH, FINAL_LENGTH, NOMINAL, SEG_SUM, SEG_HEAD_SUM) = range(18)
LAW_READS = 18  # bit k set: the law reads slot k of the measured-state record
ORBIT = 19  # offset of the Keplerian orbit's (e, n, M0) (environment/kepler.py), 0: circular
DAMPING = 20  # the tether's Kelvin-Voigt coefficient c (N s), 0: none
# a link is compressed when L - rest < -(COMPRESSION_RTOL l + COMPRESSION_ATOL)
# (BeadModel.compression_tolerance)
COMPRESSION_RTOL, COMPRESSION_ATOL = 21, 22
FORCES = 23  # offset of the added forces' block (environment/compiled.py), 0: none
LAW_FAULT = 24  # 24, 25: a law that is not built in, its last call (control.compiled.after_law)
LIMITS = 26  # offset of the reel limits' block (control/limits_compiled.py), 0: none
FD_STEP = 27  # the step of a length-rate law's derivative (an acceleration limit)
HEADER = 28
LAW0 = HEADER  # the law's parameters (control/compiled.py), N_PARAMS slots
STATE0 = LAW0 + cl.N_PARAMS  # scratch: the measured-state record, N_STATE slots
ARRAYS = STATE0 + cl.N_STATE  # then rest (n), inv_mass (n + 1), segment (n), base mass (n),
# and scratch: the links' sines and cosines (4 n), the angles they are of (2 n: nan
# until the first call), the tensions (n); then the added forces, if any
# p[METHOD]
ANCHOR, VARIABLE_MASS = 0, 1
# p[REEL]: what the reel does and what the last state element is
FIXED, LENGTH_RATE, TENSION = 0, 1, 2  # (no law or holding), s' = l', tension law
RATE_ARCS, TENSION_ARCS = rl.RATE_ARCS, rl.TENSION_ARCS
VECTORS = 2  # `cartesian` of the link-vector form (False: link coordinates, True: beads)
# the record's slots that need the subsatellite's position and velocity
ANGLES = (1 << THETA) | (1 << THETA_RATE) | (1 << PHI) | (1 << PHI_RATE)
ANGLES_BUT_THETA_RATE = ANGLES & ~(1 << THETA_RATE)
# the exit direction at O (the shuttle-side link's), relative to the line to bead 1
EXIT = ((1 << EXIT_IN_PLANE) | (1 << EXIT_OUT_OF_PLANE) | (1 << EXIT_IN_PLANE_RATE)
        | (1 << EXIT_OUT_OF_PLANE_RATE))


def size(n):
    return ARRAYS + 11 * n + 1


def trig_keys(n):
    """The slice of p holding the angles the trig scratch is of (nan: none yet)."""
    start = ARRAYS + 8 * n + 1
    return slice(start, start + 2 * n)


@njit(cache=True, fastmath=False, inline="always")
def link_trig(y, p, n, keep=True):
    """(4, n) view of p's scratch holding sin alpha, cos alpha, sin beta, cos beta per link:
    computed once per call and shared by the tension law's link sums and the kernel.
    keep: the angles are kept beside them, for link_trig_of to reuse them (else marked
    as none: 2n stores a call spared where nothing reuses them, and the cache lines
    they would take)."""
    start = ARRAYS + 4 * n + 1
    keys = start + 4 * n
    trig = p[start:keys].reshape((4, n))
    for i in range(n):
        # each angle read once, before the stores (which may alias y for all LLVM
        # knows): its sine and cosine are then one sincos call (the same values)
        a = y[i]
        b = y[n + i]
        trig[0, i], trig[1, i] = math.sin(a), math.cos(a)
        trig[2, i], trig[3, i] = math.sin(b), math.cos(b)
    if keep:
        for i in range(2 * n):
            p[keys + i] = y[i]
    elif n > 0:
        p[keys] = math.nan  # of no angles: link_trig_of computes them
    return trig


@njit(cache=True, fastmath=False)
def link_trig_of(y, p, n):
    """link_trig(y, p, n), reusing the scratch when it is of these very angles (bit for
    bit: the same sign of zero; nan never matches), as it is for the events and the
    divergence test after a step, whose state the step's last right-hand side was
    evaluated at: sin and cos of the same bits are the same bits. The comparison has
    no exit, so that it vectorises (2n angles: ~40 ns against ~0.9 us of sines and
    cosines at 80 links)."""
    keys = ARRAYS + 8 * n + 1
    differ = False
    for i in range(2 * n):
        a = y[i]
        k = p[keys + i]
        differ |= (a != k) | (math.copysign(1.0, a) != math.copysign(1.0, k))
    if differ:
        return link_trig(y, p, n)
    start = ARRAYS + 4 * n + 1
    return p[start:start + 4 * n].reshape((4, n))


@njit(cache=True, inline="always")
def _tension_scratch(p, n):
    start = ARRAYS + 10 * n + 1
    return p[start:start + n]


@njit(cache=True, inline="always")
def _rest(p, n):
    return p[ARRAYS:ARRAYS + n]


@njit(cache=True, inline="always")
def _inv_mass(p, n):
    return p[ARRAYS + n:ARRAYS + 2 * n + 1]


@njit(cache=True, fastmath=False)
def set_layout(reel, p, n):
    """BeadModel._layout(reel): rest lengths and inverse masses written into p."""
    rho = p[RHO]
    if p[METHOD] == VARIABLE_MASS:
        # BeadChain(np.full(n, l / n), 0, m, rho): masses (0.5 rho)(l_i + l_{i-1}),
        # + m on the first, + rho (0.5 l_N + 0) on the last
        rest = _rest(p, n)
        inv = _inv_mass(p, n)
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
        # chain.rest_lengths(b), chain.inverse_masses(b): only link/bead N depend on b;
        # p indexed, not viewed: a view costs a reference count taken and dropped, more
        # than the rest of this call
        seg_last = p[ARRAYS + 3 * n]  # segment[n - 1]
        p[ARRAYS + n - 1] = seg_last + reel  # rest[n - 1]
        # inv_mass[n - 1] from base mass[n - 1]
        p[ARRAYS + 2 * n - 1] = 1.0 / (p[ARRAYS + 4 * n] + rho * (0.5 * seg_last + reel))
    p[ARRAYS + 2 * n] = 0.0  # inv_mass[n]: the point O


@njit(cache=True, fastmath=False, inline="always")
def _length_of(rest_last, p, n):
    """BeadModel._length_of."""
    if p[METHOD] == VARIABLE_MASS:
        return rest_last * n
    return p[SEG_HEAD_SUM] + rest_last


@njit(cache=True, inline="always")
def _no_trig(p):
    return p[:0].reshape((4, 0))


# the Cartesian form's (unused) trig: a constant, no view of p made per call (a view
# and its reshape cost ~35 ns a call, more than the reel state of a chain without a law)
NO_TRIG = np.empty((4, 0))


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


@njit(cache=True, fastmath=False, inline="always")
def _vector_sums(w, n):
    """The subsatellite's (X, Y, Z, X', Y', Z') in link vectors: the sums of them all."""
    sx = sy = sz = dsx = dsy = dsz = 0.0
    m = 3 * n
    for j in range(n):
        sx += w[3 * j]
        sy += w[3 * j + 1]
        sz += w[3 * j + 2]
        dsx += w[m + 3 * j]
        dsy += w[m + 3 * j + 1]
        dsz += w[m + 3 * j + 2]
    return sx, sy, sz, dsx, dsy, dsz


@njit(cache=True, fastmath=False)
def _subsatellite(y, n, cartesian, trig):
    """(X, Y, Z, X', Y', Z') of the subsatellite: bead 1, the sum of the link vectors."""
    if cartesian == VECTORS:
        return _vector_sums(y, n)
    if cartesian:
        return y[0], y[1], y[2], y[3 * n], y[3 * n + 1], y[3 * n + 2]
    sx = sy = sz = dsx = dsy = dsz = 0.0
    for i in range(n):
        sa = trig[0, i]
        ca = trig[1, i]
        sb = trig[2, i]
        cb = trig[3, i]
        L = y[2 * n + i]
        da = y[3 * n + i]
        db = y[4 * n + i]
        dl = y[5 * n + i]
        ex, ey, ez = -sb, ca * cb, sa * cb
        sx += L * ex
        sy += L * ey
        sz += L * ez
        dsx += dl * ex + L * (db * -cb)
        dsy += dl * ey + L * (da * (-sa * cb) + db * (-ca * sb))
        dsz += dl * ez + L * (da * (ca * cb) + db * (-sa * sb))
    return sx, sy, sz, dsx, dsy, dsz


@njit(cache=True, fastmath=False)
def _measure_angles(y, n, cartesian, trig, st):
    """theta, theta', phi, phi' of the line from O to the subsatellite into the
    record (frame.libration_angles)."""
    x, yy, z, dx, dy, dz = _subsatellite(y, n, cartesian, trig)
    rho2 = yy * yy + z * z
    st[THETA] = math.atan2(z, yy)
    st[PHI] = math.atan2(-x, math.sqrt(rho2))
    st[THETA_RATE] = (yy * dz - z * dy) / rho2
    r2 = rho2 + x * x
    rho = math.sqrt(rho2)
    st[PHI_RATE] = -(dx * rho - x * (yy * dy + z * dz) / rho) / r2


@njit(cache=True, fastmath=False)
def _measure_exit(y, n, cartesian, st):
    """The exit angles and rates of the shuttle-side link into the record (after
    _measure_angles: they are relative to the line to the subsatellite)."""
    if cartesian:  # link N is bead N's position vector
        k = 3 * (n - 1)
        tx, ty, tz = y[k], y[k + 1], y[k + 2]
        dtx, dty, dtz = y[3 * n + k], y[3 * n + k + 1], y[3 * n + k + 2]
    else:
        tx, ty, tz, dtx, dty, dtz = link_direction(y[n - 1], y[2 * n - 1], y[4 * n - 1],
                                                   y[5 * n - 1])
    e_in, e_out, de_in, de_out = exit_angles(tx, ty, tz, dtx, dty, dtz, st[THETA], st[PHI],
                                             st[THETA_RATE], st[PHI_RATE])
    st[EXIT_IN_PLANE] = e_in
    st[EXIT_OUT_OF_PLANE] = e_out
    st[EXIT_IN_PLANE_RATE] = de_in
    st[EXIT_OUT_OF_PLANE_RATE] = de_out


@njit(cache=True, fastmath=False, inline="always")
def _reads(p, bits):
    return (int(p[LAW_READS]) & bits) != 0


@njit(cache=True, fastmath=False)
def _needs_trig(p, law):
    """Whether the law reads the links' directions (the libration angles): a tension
    law (theta'), a length-rate law that is not built in and reads an angle."""
    if p[REEL] == TENSION:
        return True
    if law is None:
        return False
    return p[REEL] == LENGTH_RATE and _reads(p, ANGLES | EXIT)


@njit(cache=True, fastmath=False)
def _record(t, y, p, n, cartesian, trig, length_rate):
    """The measured-state record of a law that is not built in (p's scratch): t, l'
    and what the law reads of the angles; l is set by the caller."""
    st = p[STATE0:STATE0 + cl.N_STATE]
    st[cl.T] = t
    st[cl.LENGTH_RATE] = length_rate
    if _reads(p, ANGLES_BUT_THETA_RATE | EXIT):
        _measure_angles(y, n, cartesian, trig, st)
    elif _reads(p, 1 << THETA_RATE):  # theta' alone, as the built-in laws get it: no atan2
        st[THETA_RATE] = _theta_rate(y, n, cartesian, trig)
    if _reads(p, EXIT):
        _measure_exit(y, n, cartesian, st)
    return st


@njit(cache=True, fastmath=False)
def _length_rate_law(t, y, p, n, cartesian, trig, law, length, reel):
    """The l' a length-rate law that is not built in commands at length l (reel s)."""
    st = _record(t, y, p, n, cartesian, trig, 0.0)  # l' = 0: BeadModel, the law's output
    st[cl.LENGTH] = length
    if _reads(p, 1 << TENSION0):
        st[TENSION0] = _shuttle_tension(y, p, n, cartesian, reel)
    cl.before_law(st, p, LAW_FAULT)
    return cl.after_law(law(st, p[LAW0:LAW0 + cl.N_PARAMS]), st, p, LAW_FAULT)


@njit(cache=True, fastmath=False, inline="always")
def _theta_rate(y, n, cartesian, trig):
    """theta' of the line from O to the subsatellite (what the built-in tension laws read
    besides t, l and l')."""
    if cartesian == VECTORS:
        _, sy, sz, _, dsy, dsz = _vector_sums(y, n)
    elif cartesian:
        sy, sz, dsy, dsz = y[1], y[2], y[3 * n + 1], y[3 * n + 2]
    else:
        sy, sz, dsy, dsz = _link_sums(y, n, trig)
    return (sy * dsz - sz * dsy) / (sy * sy + sz * sz)


@njit(cache=True, fastmath=False)
def _tension_record(t, y, p, n, cartesian, trig, last):
    """The record of a tension law that is not built in: t, l', theta' always (as the
    built-in laws get it) and the other angles if it reads them; l is set per pass."""
    st = _record(t, y, p, n, cartesian, trig, last)
    if not _reads(p, ANGLES | EXIT):
        st[THETA_RATE] = _theta_rate(y, n, cartesian, trig)
    return st


@njit(cache=True, fastmath=False)
def reel_state(t, y, p, n, cartesian, trig, law):
    """BeadModel.reel_state: (s, l, l') with s = b (anchor) or l (variable_mass).

    trig: link_trig(y, p, n) for the link-coordinate state when _needs_trig (unused
    in Cartesian form). law: None (a built-in law, by p[LAW], on the scalars it
    reads) or the law's function (on the record).
    """
    mode = p[REEL]
    last = y[6 * n]
    lim = int(p[LIMITS])
    arc = lc.arc_code(p, lim)
    if arc in TENSION_ARCS:  # the tension held at a limit: rest_N = L_N EA / (EA + T)
        return _held_tension_reel(y, p, n, cartesian, p[lim + lc.VMAX + arc - 1])
    if mode != TENSION or arc in RATE_ARCS:
        length = last if p[METHOD] == VARIABLE_MASS else p[SEG_SUM] + last
        rate = 0.0
        if arc in RATE_ARCS:
            rate = lc.arc_rate(p, lim, t)
        elif mode == LENGTH_RATE:
            if law is None:
                rate = cl.builtin_command(p[LAW], p[LAW0:LAW0 + cl.N_PARAMS], t, length, 0.0,
                                          0.0)
            else:
                rate = _length_rate_law(t, y, p, n, cartesian, trig, law, length, last)
        return last, length, rate
    # tension law: rest_N = L_N EA / (EA + T), T from the law at l (fixed point)
    return _law_tension_reel(t, y, p, n, cartesian, trig, law, last)


@njit(cache=True, fastmath=False, inline="always")
def _law_tension_reel(t, y, p, n, cartesian, trig, law, last):
    """reel_state under a tension law whose reel rate the law sees is `last`: (s, l, l')."""
    c = p[LAW0:LAW0 + cl.N_PARAMS]
    if cartesian:
        k = 3 * (n - 1)
        x, yy, z = y[k], y[k + 1], y[k + 2]
        vx, vy, vz = y[3 * n + k], y[3 * n + k + 1], y[3 * n + k + 2]
        length_n = math.sqrt(x * x + yy * yy + z * z)
        rate_n = (x * vx + yy * vy + z * vz) / length_n
    else:
        length_n = y[3 * n - 1]
        rate_n = y[6 * n - 1]
    ea = p[EA]
    length = p[NOMINAL]
    if law is None:
        law_id = p[LAW]
        theta_rate = _theta_rate(y, n, cartesian, trig)
        for _ in range(3):
            factor = ea / (ea + cl.builtin_command(law_id, c, t, length, last, theta_rate))
            length = _length_of(length_n * factor, p, n)
        factor = ea / (ea + cl.builtin_command(law_id, c, t, length, last, theta_rate))
    else:  # the same passes, the law on the record
        st = _tension_record(t, y, p, n, cartesian, trig, last)
        for _ in range(3):
            st[cl.LENGTH] = length
            cl.before_law(st, p, LAW_FAULT)
            factor = ea / (ea + cl.after_law(law(st, c), st, p, LAW_FAULT))
            length = _length_of(length_n * factor, p, n)
        st[cl.LENGTH] = length
        cl.before_law(st, p, LAW_FAULT)
        factor = ea / (ea + cl.after_law(law(st, c), st, p, LAW_FAULT))
    length = _length_of(length_n * factor, p, n)
    if p[METHOD] == VARIABLE_MASS:
        return length, length, rate_n * factor * n
    return length_n * factor - p[ARRAYS + 3 * n], length, rate_n * factor * 1.0  # - segment[n - 1]


@njit(cache=True, fastmath=False)
def _held_tension_reel(y, p, n, cartesian, tension):
    """BeadModel._tension_reel at a tension held at a limit: (s, l, l')."""
    if cartesian:
        k = 3 * (n - 1)
        x, yy, z = y[k], y[k + 1], y[k + 2]
        vx, vy, vz = y[3 * n + k], y[3 * n + k + 1], y[3 * n + k + 2]
        length_n = math.sqrt(x * x + yy * yy + z * z)
        rate_n = (x * vx + yy * vy + z * vz) / length_n
    else:
        length_n = y[3 * n - 1]
        rate_n = y[6 * n - 1]
    ea = p[EA]
    factor = ea / (ea + tension)
    length = _length_of(length_n * factor, p, n)
    if p[METHOD] == VARIABLE_MASS:
        return length, length, rate_n * factor * n
    return length_n * factor - p[ARRAYS + 3 * n], length, rate_n * factor * 1.0  # - segment[n - 1]


@njit(cache=True, fastmath=False)
def _shuttle_tension(y, p, n, cartesian, reel):
    """The tension of the shuttle-side link (BeadModel.tensions' last) at reel variable s."""
    if p[METHOD] == VARIABLE_MASS:
        rest = reel / n
    else:
        rest = p[ARRAYS + 3 * n] + reel  # segment[n - 1] + b
    if cartesian:
        k = 3 * (n - 1)
        length_n = math.sqrt(y[k] * y[k] + y[k + 1] * y[k + 1] + y[k + 2] * y[k + 2])
    else:
        length_n = y[3 * n - 1]
    stretch = length_n - rest
    if p[SLACK] != 0.0:
        stretch = max(stretch, 0.0)
    return p[EA] * stretch / rest


@njit(cache=True, fastmath=False, inline="always")
def _reel_derivative(y, p, n, rate):
    if p[REEL] == TENSION and lc.arc_code(p, int(p[LIMITS])) not in RATE_ARCS:
        return (rate - y[6 * n]) / p[RATE_FILTER]  # the lagged reel rate
    return rate


@njit(cache=True, fastmath=False)
def constrain_subsatellite(y, n, trig, dydt):
    """BeadModel._constrain_subsatellite (simplified system): bead 1 stays on the vertical.

    The constraint force F = -m_1 (X'', 0, Z'') of the free chain's bead 1 (the sum
    of the link accelerations r_i'', kinematics.link_accelerations) enters link 1's
    equation only, projected on its basis. trig: link_trig's (4, n) of y.
    """
    tx = tz = 0.0
    for i in range(n):
        sa = trig[0, i]
        ca = trig[1, i]
        sb = trig[2, i]
        cb = trig[3, i]
        L = y[2 * n + i]
        da, db, dl = y[3 * n + i], y[4 * n + i], y[5 * n + i]
        dda, ddb, ddl = dydt[3 * n + i], dydt[4 * n + i], dydt[5 * n + i]
        tx += (ddl * -sb + L * (ddb * -cb) + 2.0 * dl * (db * -cb) + L * (-(db * db) * -sb))
        tz += (ddl * (sa * cb) + L * (dda * (ca * cb) + ddb * (-sa * sb))
               + 2.0 * dl * (da * (ca * cb) + db * (-sa * sb))
               + L * (da * da * (-sa * cb) + 2.0 * (da * db) * (-ca * sb) - db * db * (sa * cb)))
    fx, fz = -tx, -tz
    sa = trig[0, 0]
    ca = trig[1, 0]
    sb = trig[2, 0]
    cb = trig[3, 0]
    L = y[2 * n]
    dydt[3 * n] += fz * (ca * cb) / (L * cb * cb)
    dydt[4 * n] += (fx * -cb + fz * (-sa * sb)) / L
    dydt[5 * n] += fx * -sb + fz * (sa * cb)


@njit(cache=True, fastmath=False, inline="always")
def _frame(t, p):
    """(nu', mu / R^3 - nu'^2, nu'') of the Keplerian orbit at t (p[ORBIT] != 0)."""
    o = int(p[ORBIT])
    rate, accel, n3, _, _ = kepler_frame(t, p[o], p[o + 1], p[o + 2])
    return rate, n3 - rate * rate, accel


@njit(cache=True, fastmath=False, inline="always")
def _rest_rates(p, n, rate):
    """(rest' of links 1..N-1, rest' of link N) at reel rate l' (BeadModel._damping_tensions)."""
    if p[METHOD] == VARIABLE_MASS:
        return rate / n, rate / n
    return 0.0, rate


@njit(cache=True, fastmath=False, inline="always")
def _rhs_start(law, t, y, p, n, cartesian, trig):
    """What every form's right-hand side starts with: the reel state at (t, y), the
    layout it sets (set_layout), and the frame's rate, with the Keplerian orbit's
    d = mu / R^3 - nu'^2 and nu'' (0 on a circular orbit): (l', omega, d, accel). The
    circular terms are taken at the frame's rate, the rest added after."""
    reel, _, rate = reel_state(t, y, p, n, cartesian, trig, law)
    set_layout(reel, p, n)
    omega = p[OMEGA]
    d = accel = 0.0
    if p[ORBIT] != 0.0:
        omega, d, accel = _frame(t, p)
    return rate, omega, d, accel


@njit(cache=True, fastmath=False, inline="always")
def _bead_rhs(law, t, y, p, dydt):
    """BeadModel.rhs: dy/dt of the link-coordinate state."""
    n = int(p[N])
    # the angles kept only where the events and the divergence test need the links'
    # sines and cosines (link_trig_of)
    trig = link_trig(y, p, n, _needs_trig(p, law))
    rate, omega, d, accel = _rhs_start(law, t, y, p, n, False, trig)
    state_derivative_into(y, n, _rest(p, n), _inv_mass(p, n), p[EA], omega, p[GRAVITY],
                          p[ORBITING] != 0.0, p[SLACK] != 0.0, dydt, trig,
                          _tension_scratch(p, n))
    if p[ORBIT] != 0.0:
        kepler_links_into(y, n, trig, d, accel, dydt)
    if p[DAMPING] != 0.0:
        inner, last = _rest_rates(p, n, rate)
        damping_links_into(y, n, _rest(p, n), _inv_mass(p, n), p[EA], p[DAMPING],
                           p[SLACK] != 0.0, inner, last, trig, dydt)
    if p[FORCES] != 0.0:
        link_forces_into(t, y, n, _rest(p, n), _inv_mass(p, n), force_block(p, FORCES), trig,
                         dydt)
    if p[ORBITING] == 0.0:
        constrain_subsatellite(y, n, trig, dydt)
    dydt[6 * n] = _reel_derivative(y, p, n, rate)


@njit(cache=True, fastmath=False, inline="always")
def _bead_cartesian_rhs(law, t, z, p, dzdt):
    """The same equations for z = [R, R', s] (kernel.cartesian_derivative_into)."""
    n = int(p[N])
    rate, omega, d, accel = _rhs_start(law, t, z, p, n, True, NO_TRIG)
    cartesian_derivative_into(z, n, _rest(p, n), _inv_mass(p, n), p[EA], omega,
                              p[GRAVITY], p[ORBITING] != 0.0, p[SLACK] != 0.0, dzdt)
    if p[ORBIT] != 0.0:
        kepler_cartesian_into(z, n, d, accel, dzdt)
    if p[DAMPING] != 0.0:
        inner, last = _rest_rates(p, n, rate)
        damping_cartesian_into(z, n, _rest(p, n), _inv_mass(p, n), p[EA], p[DAMPING],
                               p[SLACK] != 0.0, inner, last, dzdt)
    if p[FORCES] != 0.0:
        cartesian_forces_into(t, z, n, _rest(p, n), _inv_mass(p, n), force_block(p, FORCES),
                              dzdt)
    if p[ORBITING] == 0.0:  # the simplified system: the subsatellite on the vertical
        dzdt[3 * n] = 0.0
        dzdt[3 * n + 2] = 0.0
    dzdt[6 * n] = _reel_derivative(z, p, n, rate)


@njit(cache=True, fastmath=False, inline="always")
def _bead_vectors_rhs(law, t, w, p, dwdt):
    """The same equations for w = [r, r', s] (kernel_vectors.py)."""
    n = int(p[N])
    rate, omega, d, accel = _rhs_start(law, t, w, p, n, VECTORS, NO_TRIG)
    vectors_derivative_into(w, n, _rest(p, n), _inv_mass(p, n), p[EA], omega, p[GRAVITY],
                            p[ORBITING] != 0.0, p[SLACK] != 0.0, dwdt)
    if p[ORBIT] != 0.0 or p[DAMPING] != 0.0 or p[FORCES] != 0.0:  # what acts on the beads
        # (their positions only for the terms that read them)
        beads = beads_of(w, n) if p[ORBIT] != 0.0 or p[FORCES] != 0.0 else w
        add = np.zeros(6 * n)
        if p[ORBIT] != 0.0:
            kepler_cartesian_into(beads, n, d, accel, add)
        if p[DAMPING] != 0.0:
            inner, last = _rest_rates(p, n, rate)
            damping_vectors_into(w, n, _rest(p, n), _inv_mass(p, n), p[EA], p[DAMPING],
                                 p[SLACK] != 0.0, inner, last, add)
        if p[FORCES] != 0.0:
            cartesian_forces_into(t, beads, n, _rest(p, n), _inv_mass(p, n),
                                  force_block(p, FORCES), add)
        add_differences(add, n, dwdt)
    if p[ORBITING] == 0.0:
        hold_subsatellite_into(dwdt, n)
    dwdt[6 * n] = _reel_derivative(w, p, n, rate)


@njit(cache=True, fastmath=False, inline="always")
def _events(reel, length, p, out):
    out[0] = reel  # bead_removal: b = 0
    out[1] = reel - p[SEG_LENGTH]  # bead_addition: b = one link
    out[2] = length - p[FINAL_LENGTH]  # final_length (nan without l_f: never active)
    out[3] = math.nan  # reel_limit, reel_release: with reel limits only (_limit_events)
    out[4] = math.nan


@njit(cache=True, fastmath=False)
def _rate_command(law, t, y, p, n, cartesian, trig, length, reel):
    """BeadModel.rate_command: the length-rate law at (t, l) (0 once it holds l_f)."""
    if p[int(p[LIMITS]) + lc.HOLDING] != 0.0:
        return 0.0
    if law is None:
        return cl.builtin_command(p[LAW], p[LAW0:LAW0 + cl.N_PARAMS], t, length, 0.0, 0.0)
    return _length_rate_law(t, y, p, n, cartesian, trig, law, length, reel)


@njit(cache=True, fastmath=False)
def _tension_command(law, t, y, p, n, cartesian, trig, length, lag):
    """BeadModel.tension_command: the tension law at the reel's length, lagged rate lag."""
    c = p[LAW0:LAW0 + cl.N_PARAMS]
    if law is None:
        return cl.builtin_command(p[LAW], c, t, length, lag, _theta_rate(y, n, cartesian, trig))
    st = _tension_record(t, y, p, n, cartesian, trig, lag)
    st[cl.LENGTH] = length
    return law(st, c)


@njit(cache=True, fastmath=False)
def _limit_events(law, t, y, p, n, cartesian, trig, out, reel, length, rate):
    """reel_limit and reel_release (BeadModel._limit_g, _release_g) into out[3], out[4]."""
    lim = int(p[LIMITS])
    arc = lc.arc_code(p, lim)
    tension_law = p[REEL] == TENSION
    lag = y[6 * n]
    if tension_law and arc in RATE_ARCS:
        lag = lc.arc_lagged(p, lim, t, p[RATE_FILTER])
    accel = math.nan
    if arc in TENSION_ARCS:
        tension = p[lim + lc.VMAX + arc - 1]
    elif tension_law and arc not in RATE_ARCS:
        tension = _tension_command(law, t, y, p, n, cartesian, trig, length, lag)
    else:
        tension = _shuttle_tension(y, p, n, cartesian, reel)
        if arc in RATE_ARCS:
            accel = p[lim + lc.ACCEL]
        elif p[lim + lc.AMAX] == p[lim + lc.AMAX]:  # dc/dt along the motion
            h = p[FD_STEP]
            up = _rate_command(law, t + h, y, p, n, cartesian, trig, length + h * rate, reel)
            down = _rate_command(law, t - h, y, p, n, cartesian, trig, length - h * rate, reel)
            accel = (up - down) / (2.0 * h)
    out[3] = lc.worst_violation(p, lim, rate, accel, tension, arc)
    if arc == 0:
        return
    sign = p[lim + lc.SIGN]
    noise = rl.NOISE
    if not tension_law:
        cmd = _rate_command(law, t, y, p, n, cartesian, trig, length, reel)
        if arc == rl.MAX_SPEED:
            out[4] = sign * cmd - p[lim + lc.VMAX] + noise * p[lim + lc.VMAX]
        elif arc == rl.MAX_ACCELERATION:
            out[4] = sign * (cmd - rate) + noise * abs(cmd)
        else:
            out[4] = sign * (rate - cmd) + noise * abs(cmd)
    elif arc in TENSION_ARCS:
        bound = p[lim + lc.VMAX + arc - 1]
        out[4] = (sign * (_tension_command(law, t, y, p, n, cartesian, trig, length, lag)
                          - bound) + noise * abs(bound))
    else:  # at max_speed: the rate the free law would give is back inside
        free = _law_tension_reel(t, y, p, n, cartesian, trig, law, lag)[2]
        out[4] = sign * free - p[lim + lc.VMAX] + noise * p[lim + lc.VMAX]


@njit(cache=True, fastmath=False, inline="always")
def _bead_events(law, t, y, p, out):
    """g of BeadModel.events(), in the order of compiled.EVENT_NAMES."""
    n = int(p[N])
    # only a law reading the libration angles needs the links' directions (after a
    # step, those of the step's last right-hand side)
    trig = link_trig_of(y, p, n) if _needs_trig(p, law) else _no_trig(p)
    reel, length, rate = reel_state(t, y, p, n, False, trig, law)
    _events(reel, length, p, out)
    if p[LIMITS] != 0.0 and p[REEL] != FIXED:
        _limit_events(law, t, y, p, n, False, trig, out, reel, length, rate)


@njit(cache=True, fastmath=False, inline="always")
def _beads_events(law, t, z, p, out, cartesian):
    """_bead_events for the two Cartesian forms (cartesian True or VECTORS)."""
    n = int(p[N])
    reel, length, rate = reel_state(t, z, p, n, cartesian, NO_TRIG, law)
    _events(reel, length, p, out)
    if p[LIMITS] != 0.0 and p[REEL] != FIXED:
        _limit_events(law, t, z, p, n, cartesian, NO_TRIG, out, reel, length, rate)


# the entry points of the built-in laws (law dispatched on p[LAW]) are in problem_native.py,
# problem_cartesian.py and problem_vectors.py, compiled when a run of that form first
# imports them ...
# ... and of any other law, the law a first-class function value (control.compiled.
# law_kernel compiles them on first use, bind_law gives the integrator's form)
def bead_rhs_law(law, t, y, p, dydt):
    _bead_rhs(law, t, y, p, dydt)


def bead_cartesian_rhs_law(law, t, z, p, dzdt):
    _bead_cartesian_rhs(law, t, z, p, dzdt)


def bead_vectors_rhs_law(law, t, w, p, dwdt):
    _bead_vectors_rhs(law, t, w, p, dwdt)


def bead_events_law(law, t, y, p, out):
    _bead_events(law, t, y, p, out)


def bead_cartesian_events_law(law, t, z, p, out):
    _beads_events(law, t, z, p, out, True)


def bead_vectors_events_law(law, t, w, p, out):
    _beads_events(law, t, w, p, out, VECTORS)


@njit(cache=True, fastmath=False, inline="always")
def _compression_tolerance(p, length):
    return p[COMPRESSION_RTOL] * length + p[COMPRESSION_ATOL]


@njit(cache=True, fastmath=False, inline="always")
def _bead_diverged(law, t, y, p, out):
    """BeadModel.diverged (out[0] = 1: a non-finite state or a link longer than
    DIVERGENCE), else BeadModel.left_regime (out[0] = -1: a link compressed without
    slack).

    Called after every step: its loops have no exit (the state is finite and the chain
    whole but at the very end of a run), so that they vectorise; the verdict is the
    same. The links' sines and cosines, when the law needs them, are the step's last
    right-hand side's (link_trig_of)."""
    n = int(p[N])
    out[0] = 0.0
    lim = p[DIVERGENCE]
    bad = False
    for i in range(y.size):
        bad |= not math.isfinite(y[i])
    for i in range(2 * n, 3 * n):
        bad |= abs(y[i]) > lim
    if bad:
        out[0] = 1.0
        return
    if p[SLACK] != 0.0:
        return
    trig = link_trig_of(y, p, n) if _needs_trig(p, law) else _no_trig(p)
    reel, length, _ = reel_state(t, y, p, n, False, trig, law)
    set_layout(reel, p, n)
    tol = _compression_tolerance(p, length)
    compressed = False
    for i in range(n):  # p indexed, not viewed (set_layout)
        compressed |= y[2 * n + i] - p[ARRAYS + i] < -tol
    if compressed:
        out[0] = -1.0


@njit(cache=True, fastmath=False, inline="always")
def nonfinite(z):
    """Any element of z not finite (no exit from the loop: it vectorises)."""
    bad = False
    for i in range(z.size):
        bad |= not math.isfinite(z[i])
    return bad


@njit(cache=True, fastmath=False, inline="always")
def size_verdict(far, compressed, check):
    """The divergence test's out[0] (integrate/problem.py, rule 4): 1 for a link beyond
    any physical size, -1 for a compressed one when the regime is checked, else 0."""
    if far:
        return 1.0
    if check and compressed:
        return -1.0
    return 0.0


@njit(cache=True, fastmath=False, inline="always")
def _beads_diverged(law, t, z, p, out, cartesian):
    """_bead_diverged for the two Cartesian forms (cartesian True: bead positions, link
    vectors the differences of neighbours; VECTORS: the link vectors themselves).

    Called after every step: its loops have no exit (the state is finite and the chain
    whole but at the very end of a run), so that they vectorise; the verdict is the
    same (diverged before compressed)."""
    n = int(p[N])
    out[0] = 0.0
    if nonfinite(z):
        out[0] = 1.0
        return
    check = p[SLACK] == 0.0
    tol = 0.0
    if check:
        reel, length, _ = reel_state(t, z, p, n, cartesian, NO_TRIG, law)
        set_layout(reel, p, n)
        tol = _compression_tolerance(p, length)
    rest = _rest(p, n)
    lim2 = p[DIVERGENCE] ** 2
    far = False
    compressed = False  # (read only when check: rest is then this state's)
    if cartesian == VECTORS:
        for j in range(n):
            s = vector_link(z, j)[3]
            far |= s > lim2
            compressed |= math.sqrt(s) - rest[j] < -tol
    else:
        for j in range(n - 1):
            s = cartesian_link(z, j, False)[3]
            far |= s > lim2
            compressed |= math.sqrt(s) - rest[j] < -tol
        s = cartesian_link(z, n - 1, True)[3]
        far |= s > lim2
        compressed |= math.sqrt(s) - rest[n - 1] < -tol
    out[0] = size_verdict(far, compressed, check)


def bead_diverged_law(law, t, y, p, out):
    _bead_diverged(law, t, y, p, out)


def bead_cartesian_diverged_law(law, t, z, p, out):
    _beads_diverged(law, t, z, p, out, True)


def bead_vectors_diverged_law(law, t, w, p, out):
    _beads_diverged(law, t, w, p, out, VECTORS)
