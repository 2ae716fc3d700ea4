"""The Galerkin model's exit direction at O: the slopes of the displacements there.

With u = sum A_i sin(i pi y / l), w = sum C_i sin(i pi y / l), v = sum B_j psi_j(y / l)
(basis.py), the tangent at O in the body frame is (u', 1 + v', w') at y = 0:

    u'(0) = sum i pi A_i / l,   v'(0) = sum psi_j'(0) B_j / l,   w'(0) = sum i pi C_i / l

(psi_j'(0) = 1 for j = 1 and 0 beyond it for the monomials xi^j: v'(0) = B_1 / l; every
Legendre shape and rod mode has a slope there: basis.dpsi_start)

and, the shapes scaling with l, their rates carry -(slope) l' / l besides the
modal rates. The body frame is the line O -> subsatellite (the lateral shapes
vanish at y = l), so these are the record's exit angles (control/exit.py).
"""
from __future__ import annotations

import math

from ...control.exit import relative_angles
from ...integrate.jit import njit


@njit(cache=True, fastmath=False)
def exit_angles(q, dq, n, nl, length, rate, dpsi_start):
    """(in-plane, out-of-plane, their rates) from q = [theta, phi, A, B, C] and q';
    dpsi_start the v shapes' slopes at O (basis.dpsi_start)."""
    su = 0.0
    sw = 0.0
    dsu = 0.0
    dsw = 0.0
    for i in range(n):
        k = (i + 1) * math.pi
        su += k * q[2 + i]
        sw += k * q[2 + n + nl + i]
        dsu += k * dq[2 + i]
        dsw += k * dq[2 + n + nl + i]
    sv = 0.0
    dsv = 0.0
    for j in range(nl):
        sv += dpsi_start[j] * q[2 + n + j]
        dsv += dpsi_start[j] * dq[2 + n + j]
    su /= length
    sw /= length
    sv /= length
    dsu = dsu / length - su * rate / length
    dsw = dsw / length - sw * rate / length
    dsv = dsv / length - sv * rate / length
    return relative_angles(su, 1.0 + sv, sw, dsu, dsv, dsw)
