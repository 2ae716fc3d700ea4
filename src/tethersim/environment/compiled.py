"""The environment's and the forces' compiled twins, for the numba kernels.

The environment and force modules are plain Python (importing a scenario does not
import numba); their twins (environment/base.py, Environment rule 7 and Force
rule 4) are compiled here, inlined into the kernels that call them, so the
arithmetic is the kernels' own:

- kepler_frame, kepler_extra: kepler.py's frame_motion and extra_terms (the
  Keplerian orbit: the frame's rate, its derivative and mu / R^3 at t);
- orbiting_terms, simplified_terms: acceleration_terms of orbiting.py /
  simplified.py; orbiting_gravity, simplified_gravity: their body_gravity;
  orbiting_static, simplified_static: their static_shape.

The added forces: pack_forces(forces) lays them out as a float64 block the
compiled problems append to their parameter vectors (its offset in header slot 23):

    [count, code_1, table_offset_1, table_size_1, c_1 (FORCE_PARAMS),
     s_1 (TIME_TERMS), code_2, ..., table_1, table_2, ...]

(a table's offset counted from the block's start; size 0: no table). c ends with
the frame's orbit (slots ORBIT on: geometry.FrameOrbit.compiled(), zeros for a force
that needs none). s is a force's terms that depend on time only (the Earth's axis, the
current at t), then where the frame is (slots FRAME on: R, rate, mu / R^3, u, R'):
prepare_forces(block, t) writes them once per right-hand side (write_frame first),
before the kernels' loops call force_at at every material point.

force_at(block, ...) sums the forces of a block at one material point (its
position, velocity and the tether's unit tangent), each by
its twin, dispatched on its code: a new force adds its twin and one branch here
(and in forces_at_points) and its code to COMPILED. forces_at_points does the same
at many points (a bead chain's beads): one dispatch per force, then the twin in a
loop over the points, whose arithmetic is then the same at every point and free of
the dispatch (same results as force_at, bit for bit). A force without a twin is
refused by pack_forces (NotImplementedError: use method "DOP853").
"""
from __future__ import annotations

import math

import numpy as np

from . import (constant, drag, electrodynamic, exact_gravity, geometry, kepler, orbiting,
               simplified)
from ..integrate.jit import njit
# the row layout of forces_at_points' points (the models' kernels import it from here)
from .point_rows import OUT, POINT_ROWS, POS, TAN, VEL, WORK  # noqa: F401


def _inline(fn):
    return njit(cache=True, fastmath=False, inline="always")(fn)


orbiting_terms = _inline(orbiting.acceleration_terms)
simplified_terms = _inline(simplified.acceleration_terms)
orbiting_gravity = _inline(orbiting.body_gravity)
simplified_gravity = _inline(simplified.body_gravity)
orbiting_static = njit(cache=True)(orbiting.static_shape)
simplified_static = njit(cache=True)(simplified.static_shape)
constant_force = _inline(constant.compiled_force)
kepler_frame = _inline(kepler.frame_motion)
kepler_extra = _inline(kepler.extra_terms)
exact_gravity_force = _inline(exact_gravity.compiled_force)
j2_force = _inline(exact_gravity.compiled_j2_force)
drag_force = _inline(drag.compiled_force)
drag_forces_at_points = _inline(drag.compiled_forces_at_points)
electrodynamic_force = _inline(electrodynamic.compiled_force)

j2_time_terms = _inline(exact_gravity.compiled_j2_time_terms)
drag_time_terms = _inline(drag.compiled_time_terms)
electrodynamic_time_terms = _inline(electrodynamic.compiled_time_terms)

ORBIT = 8  # a force's parameter slots: its own, then the frame's orbit (geometry.py)
FORCE_PARAMS = ORBIT + geometry.ORBIT_PARAMS
FRAME = 4  # its time terms: its own, then where the frame is (R, rate, mu / R^3, u, R')
TIME_TERMS = FRAME + 5
HEAD = 3  # code, table offset, table size
STRIDE = HEAD + FORCE_PARAMS + TIME_TERMS
COMPILED = (constant.CODE, exact_gravity.CODE, exact_gravity.J2_CODE, drag.CODE,
            electrodynamic.CODE)  # the codes force_at dispatches on


def pack_forces(forces) -> np.ndarray:
    """The parameter block of `forces` (at least one)."""
    tables = [np.asarray(f.compiled_table(), dtype=float).ravel() for f in forces]
    block = np.zeros(1 + STRIDE * len(forces) + sum(t.size for t in tables))
    block[0] = len(forces)
    offset = 1 + STRIDE * len(forces)
    for k, force in enumerate(forces):
        if force.code not in COMPILED:
            raise NotImplementedError(f"force {force.kind!r} has no compiled form; use "
                                      "method 'DOP853'")
        c = np.asarray(force.compiled_parameters(), dtype=float).ravel()
        if c.size > ORBIT:
            raise ValueError(f"force {force.kind!r}: {c.size} compiled parameters, at most "
                             f"{ORBIT}")
        orbit = np.asarray(force.compiled_orbit(), dtype=float).ravel()
        base = 1 + k * STRIDE
        block[base] = force.code
        block[base + 1] = offset if tables[k].size else 0
        block[base + 2] = tables[k].size
        block[base + HEAD:base + HEAD + c.size] = c
        block[base + HEAD + ORBIT:base + HEAD + ORBIT + orbit.size] = orbit
        block[offset:offset + tables[k].size] = tables[k]
        offset += tables[k].size
    return block


NO_FORCES = np.zeros(1)  # the block of no force (count 0)


def compiled_forces(forces):
    """The block a model hands its compiled kernel: NO_FORCES for none, None when a
    force has no compiled twin (the model then keeps to its numpy reference)."""
    if not forces:
        return NO_FORCES
    try:
        return pack_forces(forces)
    except NotImplementedError:
        return None


@njit(cache=True, inline="always")
def force_count(block):
    """The number of forces in a block (0 for an empty one)."""
    return int(block[0]) if block.size > 0 else 0


@njit(cache=True, inline="always")
def force_block(p, slot):
    """The force block of parameter vector p whose offset is p[slot] (0: none, an
    empty view)."""
    offset = int(p[slot])
    if offset > 0:
        return p[offset:]
    return p[:0]


@njit(cache=True, fastmath=False, inline="always")
def write_frame(block, t, o, s):
    """Where the frame is at t (geometry.FrameOrbit.at) from the orbit at o into
    block[s + FRAME:s + FRAME + 5]: R, rate, mu / R^3, u, R'."""
    if block[o] == geometry.KEPLERIAN:
        e = block[o + geometry.ORBIT_E]
        rate, _, n3, cnu, snu = kepler_frame(t, e, block[o + geometry.ORBIT_RATE],
                                             block[o + geometry.ORBIT_M0])
        radius = block[o + geometry.ORBIT_RADIUS] * (1.0 - e * e) / (1.0 + e * cnu)
        u = block[o + geometry.ORBIT_U0] + math.atan2(snu, cnu) - block[o + geometry.ORBIT_NU0]
        radius_rate = rate * radius * e * snu / (1.0 + e * cnu)
    else:
        radius, rate = block[o + geometry.ORBIT_RADIUS], block[o + geometry.ORBIT_RATE]
        n3 = block[o + geometry.ORBIT_RATE2]
        u = block[o + geometry.ORBIT_U0] + rate * t
        radius_rate = 0.0
    block[s + FRAME] = radius
    block[s + FRAME + 1] = rate
    block[s + FRAME + 2] = n3
    block[s + FRAME + 3] = u
    block[s + FRAME + 4] = radius_rate


@njit(cache=True, fastmath=False)
def prepare_forces(block, t):
    """Write each force's time terms at t (base.Force rule 4) into its slots, after
    where the frame is for the forces that read it: the kernels call it once per
    right-hand side, before force_at."""
    for k in range(int(block[0])):
        base = 1 + k * STRIDE
        code = int(block[base])
        table, size = int(block[base + 1]), int(block[base + 2])
        c = base + HEAD
        s = c + FORCE_PARAMS
        if block[c + ORBIT] != 0.0:
            write_frame(block, t, c + ORBIT, s)
        if code == exact_gravity.J2_CODE:
            j2_time_terms(t, block, c, s, table, size)
        elif code == drag.CODE:
            drag_time_terms(t, block, c, s, table, size)
        elif code == electrodynamic.CODE:
            electrodynamic_time_terms(t, block, c, s, table, size)


@njit(cache=True, fastmath=False, inline="always")
def force_at(block, t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite):
    """Sum of the block's forces at LVLH (x, y, z) moving at (vx, vy, vz) relative to
    the frame, the tether's unit tangent there (tx, ty, tz): N on the subsatellite
    (subsatellite true), else N per metre.

    The twins read the block at offsets (b[c + i] is the force's c[i], and so for its
    time terms s and its table), not through slices: a slice per force and point
    costs more than most forces' arithmetic."""
    fx = fy = fz = 0.0
    for k in range(int(block[0])):
        base = 1 + k * STRIDE
        code = int(block[base])
        table, size = int(block[base + 1]), int(block[base + 2])
        c = base + HEAD
        s = c + FORCE_PARAMS
        gx = gy = gz = 0.0
        if code == constant.CODE:
            gx, gy, gz = constant_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite,
                                        block, c, s, table, size)
        elif code == exact_gravity.CODE:
            gx, gy, gz = exact_gravity_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite,
                                             block, c, s, table, size)
        elif code == exact_gravity.J2_CODE:
            gx, gy, gz = j2_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite,
                                  block, c, s, table, size)
        elif code == drag.CODE:
            gx, gy, gz = drag_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite,
                                    block, c, s, table, size)
        elif code == electrodynamic.CODE:
            gx, gy, gz = electrodynamic_force(t, x, y, z, vx, vy, vz, tx, ty, tz,
                                              subsatellite, block, c, s, table, size)
        fx += gx
        fy += gy
        fz += gz
    return fx, fy, fz


def _at_points(twin):
    """out[:, j] += twin at points j < n (rows of pos, vel, tan: x, y, z): the twin a
    constant of the loop (a function passed as an argument would be called, not
    inlined, at every point)."""
    @njit(fastmath=False, inline="always")
    def add(block, t, w, n, c, s, table, size):
        for j in range(n):
            gx, gy, gz = twin(t, w[POS, j], w[POS + 1, j], w[POS + 2, j], w[VEL, j],
                              w[VEL + 1, j], w[VEL + 2, j], w[TAN, j], w[TAN + 1, j],
                              w[TAN + 2, j], False, block, c, s, table, size)
            w[OUT, j] += gx
            w[OUT + 1, j] += gy
            w[OUT + 2, j] += gz
    return add


constant_at_points = _at_points(constant_force)
exact_gravity_at_points = _at_points(exact_gravity_force)
j2_at_points = _at_points(j2_force)
electrodynamic_at_points = _at_points(electrodynamic_force)


@njit(cache=True, fastmath=False, inline="always")
def forces_at_points(block, t, w, n):
    """The block's forces per unit length (N/m) at n material points into rows OUT of w
    (POINT_ROWS, >= n), from its rows POS, VEL, TAN: the points' LVLH positions,
    velocities and the tether's unit tangents (rows WORK on: scratch; one array, not
    one per quantity: each array an inlined function receives costs its reference
    counting). A force may have a twin of its own over
    the points (drag: its exponential in a loop apart); the others' point twins run in
    a loop. force_at at each point, summed in the same order (the same numbers), with
    the dispatch on each force's code taken once, outside the loop over the points."""
    for j in range(n):
        w[OUT, j] = w[OUT + 1, j] = w[OUT + 2, j] = 0.0
    for k in range(int(block[0])):
        base = 1 + k * STRIDE
        code = int(block[base])
        table, size = int(block[base + 1]), int(block[base + 2])
        c = base + HEAD
        s = c + FORCE_PARAMS
        if code == constant.CODE:
            constant_at_points(block, t, w, n, c, s, table, size)
        elif code == exact_gravity.CODE:
            exact_gravity_at_points(block, t, w, n, c, s, table, size)
        elif code == exact_gravity.J2_CODE:
            j2_at_points(block, t, w, n, c, s, table, size)
        elif code == drag.CODE:
            drag_forces_at_points(t, w, n, block, c, s, table, size)
        elif code == electrodynamic.CODE:
            electrodynamic_at_points(block, t, w, n, c, s, table, size)
        else:  # a code without its branch here: loud (nan), not silently no force
            for j in range(n):
                w[OUT, j] = w[OUT + 1, j] = w[OUT + 2, j] = math.nan
