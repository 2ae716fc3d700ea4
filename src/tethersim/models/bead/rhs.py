"""The bead chain's right-hand side: plain arrays in, plain arrays out.

Derivation (docs/bead_model.md): differencing the bead equations (13) gives, for
each link i, with T_i = k_i v_i e_i, T_0 = 0, T_{N+1} = 0 and 1/m_{N+1} = 0
(the shuttle point O is fixed in the rotating frame),

    r_i'' = T_{i-1}/m_i - (1/m_i + 1/m_{i+1}) T_i + T_{i+1}/m_{i+1}
            - 2 Omega x r_i' - Omega x (Omega x r_i) - Omega^2 r_i + 3 Omega^2 (r_i . Y) Y

(the printed Eq. 15 has T_{i-1}/m_{i+1}). With r_i = L e(alpha, beta),
r_i'' = [e, L e_a, L e_b] (L'', alpha'', beta'') + K(q, q'), and since the columns
are orthogonal the 3x3 solve (16) is a projection. Each link needs only its own
and its neighbours' tensions: no recursion, fixed work per link, order N.
"""
from __future__ import annotations

import numpy as np


def link_tensions(length, rest_length, axial_stiffness, slack):
    """Tension magnitude k_i v_i of each link; tension-only when `slack`."""
    stretch = length - rest_length
    if slack:
        stretch = np.maximum(stretch, 0.0)
    return axial_stiffness * stretch / rest_length


def bead_chain_accelerations(q, dq, rest_length, inv_mass, axial_stiffness, omega,
                             gravity=0.0, orbiting=True, slack=False):
    """Second derivatives of the link coordinates (contract: the numpy reference below).

    Runs the compiled kernel (kernel.py, equal to the reference to round-off,
    tests/unit/test_kernel.py) for a scalar EA; the readable numpy reference
    otherwise, or when numba is unavailable.
    """
    if _compiled is not None and np.ndim(axial_stiffness) == 0:
        return _compiled(q, dq, rest_length, inv_mass, axial_stiffness, omega, gravity,
                         orbiting, slack)
    return bead_chain_accelerations_numpy(q, dq, rest_length, inv_mass, axial_stiffness,
                                          omega, gravity, orbiting, slack)


def bead_chain_accelerations_numpy(q, dq, rest_length, inv_mass, axial_stiffness, omega,
                                   gravity=0.0, orbiting=True, slack=False):
    """Second derivatives of the link coordinates: the readable reference.

    q, dq: arrays (3, N) of (alpha, beta, L) and their rates.
    rest_length: (N,) undeformed length of each link (the N-th includes b).
    inv_mass: (N+1,) 1/m_i of each bead, with inv_mass[N] = 0 for the point O.
    orbiting: rotating LVLH frame with gravity gradient; otherwise an inertial
    frame with uniform gravity `gravity` along +Y (the simplified system).
    Returns (3, N): (alpha'', beta'', L'').
    """
    alpha, beta, length = q
    da, db, dl = dq
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    # basis e, e_a, e_b (rows: X, Y, Z)
    ex, ey, ez = -sb, ca * cb, sa * cb
    eay, eaz = -sa * cb, ca * cb  # e_alpha has no X component
    ebx, eby, ebz = -cb, -ca * sb, -sa * sb

    tension = link_tensions(length, rest_length, axial_stiffness, slack)
    tx, ty, tz = tension * ex, tension * ey, tension * ez

    inv_i = inv_mass[:-1]
    inv_next = inv_mass[1:]

    def coupled(t):
        # T_{i-1}/m_i - (1/m_i + 1/m_{i+1}) T_i + T_{i+1}/m_{i+1}
        prev = np.concatenate(([0.0], t[:-1]))
        nxt = np.concatenate((t[1:], [0.0]))
        return prev * inv_i - (inv_i + inv_next) * t + nxt * inv_next

    ax, ay, az = coupled(tx), coupled(ty), coupled(tz)

    if orbiting:
        # link velocity in LVLH (its X component does not enter: Omega is along X)
        dry = dl * ey + length * (da * eay + db * eby)
        drz = dl * ez + length * (da * eaz + db * ebz)
        w2 = omega * omega
        # gravity gradient + centrifugal: Omega^2 (-X, 3Y, 0); Coriolis: -2 Omega X x r'
        ax = ax - w2 * length * ex
        ay = ay + 3.0 * w2 * length * ey + 2.0 * omega * drz
        az = az - 2.0 * omega * dry
    # uniform gravity is the same on every bead: it cancels in the link difference
    # except on the N-th link, whose far end O is held fixed.
    elif gravity != 0.0:
        ay = ay.copy()
        ay[-1] += gravity

    # velocity-dependent part of r'' : 2 L' (e_a a' + e_b b') + L (e_aa a'^2 + 2 e_ab a'b' + e_bb b'^2)
    # e_aa = (0, -ca cb, -sa cb), e_ab = (0, sa sb, -ca sb), e_bb = -e
    a2, ab2, b2 = da * da, 2.0 * da * db, db * db
    kx = 2.0 * dl * (db * ebx) + length * (-b2 * ex)
    ky = 2.0 * dl * (da * eay + db * eby) + length * (-a2 * ca * cb + ab2 * sa * sb - b2 * ey)
    kz = 2.0 * dl * (da * eaz + db * ebz) + length * (-a2 * sa * cb - ab2 * ca * sb - b2 * ez)
    rx, ry, rz = ax - kx, ay - ky, az - kz

    ddl = rx * ex + ry * ey + rz * ez
    dda = (ry * eay + rz * eaz) / (length * cb * cb)
    ddb = (rx * ebx + ry * eby + rz * ebz) / length
    return np.stack([dda, ddb, ddl])


try:  # the compiled kernel is the default implementation
    from .kernel import bead_chain_accelerations_compiled as _compiled
except ImportError:  # pragma: no cover - numba missing
    _compiled = None
