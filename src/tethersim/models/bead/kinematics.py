"""Link coordinates (alpha, beta, L) of the bead chain and their map to LVLH.

Each link i is the vector r_i from bead i+1 to bead i (bead N+1 is the shuttle
point O), written r_i = L_i e_i with the same parameterisation as the libration
angles (design §1, Eq. 12a-b):

    e(alpha, beta) = (-sin beta, cos alpha cos beta, sin alpha cos beta).

The columns e, e_alpha = de/dalpha, e_beta = de/dbeta are mutually orthogonal
with |e| = |e_beta| = 1 and |e_alpha| = cos beta; this is what makes the 3x3
solve of Eq. (16) a projection (docs/bead_model.md).
"""
from __future__ import annotations

import numpy as np


def link_basis(alpha, beta):
    """e, e_alpha, e_beta for arrays of angles; each of shape (..., 3)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    cb, sb = np.cos(beta), np.sin(beta)
    # filled column by column: np.stack's bookkeeping cost more than the maths on a chain
    e, e_a, e_b = (np.empty(np.shape(ca) + (3,)) for _ in range(3))
    e[..., 0], e[..., 1], e[..., 2] = -sb, ca * cb, sa * cb
    e_a[..., 0], e_a[..., 1], e_a[..., 2] = 0.0, -sa * cb, ca * cb
    e_b[..., 0], e_b[..., 1], e_b[..., 2] = -cb, -ca * sb, -sa * sb
    return e, e_a, e_b


def links_to_cartesian(alpha, beta, length, dalpha, dbeta, dlength):
    """Link vectors r_i and their rates r_i' (LVLH, rotating-frame derivative)."""
    e, e_a, e_b = link_basis(alpha, beta)
    r = length[:, None] * e
    dr = dlength[:, None] * e + length[:, None] * (dalpha[:, None] * e_a + dbeta[:, None] * e_b)
    return r, dr


def cartesian_to_links(r, dr):
    """Inverse of links_to_cartesian: (alpha, beta, L, alpha', beta', L').

    alpha = atan2(Z, Y), beta = atan2(-X, sqrt(Y^2 + Z^2)) (Eq. 12a-b), and the
    rates by projection on the orthogonal basis (Eq. 12e-g; 12f as derived).
    r and dr are (n, 3), or (..., n, 3) for many chains at once (outputs).
    """
    r = np.atleast_2d(r)
    dr = np.atleast_2d(dr)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    length = np.sqrt(x * x + y * y + z * z)
    alpha = np.arctan2(z, y)
    beta = np.arctan2(-x, np.hypot(y, z))
    e, e_a, e_b = link_basis(alpha, beta)
    dlength = np.einsum("...j,...j->...", dr, e)
    dalpha = np.einsum("...j,...j->...", dr, e_a) / (length * np.cos(beta) ** 2)
    dbeta = np.einsum("...j,...j->...", dr, e_b) / length
    return alpha, beta, length, dalpha, dbeta, dlength


def bead_positions(r):
    """Bead positions R_j = sum_{i >= j} r_i (bead 0 is the subsatellite)."""
    return np.cumsum(r[::-1], axis=0)[::-1]


def positions_to_links(positions, velocities):
    """Link vectors and rates from bead positions/velocities (bead 0 first); (n, 3), or
    (..., n, 3) for many chains at once."""
    def next_bead(x):
        return np.concatenate([x[..., 1:, :], np.zeros(x.shape[:-2] + (1, 3))], axis=-2)
    return positions - next_bead(positions), velocities - next_bead(velocities)


def link_accelerations(q, dq, ddq):
    """Cartesian r_i'' (N, 3) of each link from (alpha, beta, L), rates and accelerations.

    r'' = L'' e + L (alpha'' e_a + beta'' e_b) + 2 L' (alpha' e_a + beta' e_b)
          + L (alpha'^2 e_aa + 2 alpha' beta' e_ab + beta'^2 e_bb)
    """
    alpha, beta, length = q
    da, db, dl = dq
    dda, ddb, ddl = ddq
    e, e_a, e_b = link_basis(alpha, beta)
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    zero = np.zeros_like(ca)
    e_aa = np.stack([zero, -ca * cb, -sa * cb], axis=-1)
    e_ab = np.stack([zero, sa * sb, -ca * sb], axis=-1)
    c = lambda a: a[:, None]  # noqa: E731
    return (c(ddl) * e + c(length) * (c(dda) * e_a + c(ddb) * e_b)
            + 2 * c(dl) * (c(da) * e_a + c(db) * e_b)
            + c(length) * (c(da * da) * e_aa + 2 * c(da * db) * e_ab - c(db * db) * e))
