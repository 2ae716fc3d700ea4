"""The orbiting system: circular orbit, LVLH frame, linearised gravity gradient (Eq. 2b).

The frame rotates at +Omega about X. A free material point at r = (X, Y, Z)
moving at v relative to the frame accelerates, per unit mass, by

    a(r, v) = (-Omega^2 X, 3 Omega^2 Y + 2 Omega Z', -2 Omega Y')

(gravity gradient and centrifugal terms, then Coriolis); in the body frame of the
Galerkin model, whose rotation carries the frame's, the gravity gradient alone is
a_G = Omega^2 [p - 3 (p . Y) Y] (F_G = -rho dy a_G). Both forms are written here
once for numpy and once for numba (environment/base.py, rules 3 to 7).
"""
from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from ..system import System, static_stretch_constants
from . import kepler
from .base import ABSENT, ORBITING, Environment


def point_acceleration(omega, gravity, r, v):
    """a(r, v) of the module doc for LVLH positions and velocities r, v (..., 3)
    (gravity, the simplified system's, does not enter)."""
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    w2 = omega * omega
    return np.stack([-w2 * r[..., 0], 3.0 * w2 * r[..., 1] + 2.0 * omega * v[..., 2],
                     -2.0 * omega * v[..., 1]], axis=-1)


def acceleration_terms(omega, gravity, s, x, y, z, vx, vy, vz):
    """point_acceleration at the point s (x, y, z) moving at (vx, vy, vz), as terms:
    (uniform x, y, z, position x, y, z, velocity x, y, z), ABSENT where there is none.

    The bead kernels pass a link's length and direction (s = L) or a bead's position
    (s = 1.0): the products are then exactly those the kernels always formed.
    """
    w2 = omega * omega
    return (ABSENT, ABSENT, ABSENT,
            -w2 * s * x, 3.0 * w2 * s * y, ABSENT,
            ABSENT, 2.0 * omega * vz, -2.0 * omega * vy)


def body_gravity(omega, gravity, px, py, pz, yx, yy, yz):
    """a_G at the body position p of the body frame whose LVLH Y is (yx, yy, yz)."""
    om2 = omega * omega
    pY = px * yx + py * yy + pz * yz
    return om2 * (px - 3 * pY * yx), om2 * (py - 3 * pY * yy), om2 * (pz - 3 * pY * yz)


@register_jitable  # plain Python here; compiled where compiled code calls it
def static_factors(length, k1, k2):
    """The factors of Eq. (10) that depend on l only: b = 1 / (k1 cos k1 l - k2 sin k1 l)
    and its first two l-derivatives (S(y, l) = b sin k1 y)."""
    c, s = np.cos(k1 * length), np.sin(k1 * length)
    d = k1 * c - k2 * s
    d1 = -k1 * k1 * s - k1 * k2 * c
    d2 = -k1 ** 3 * c + k1 * k1 * k2 * s
    return 1.0 / d, -d1 / d ** 2, -d2 / d ** 2 + 2.0 * d1 ** 2 / d ** 3


def static_shape(y, length, k1, k2):
    """OrbitingEnvironment.static at one arc length y (Eq. 10)."""
    b, b1, b2 = static_factors(length, k1, k2)
    sn, cs = np.sin(k1 * y), np.cos(k1 * y)
    return (b * sn, b * k1 * cs, b * k1 * cs + b1 * sn,
            -b * k1 * k1 * sn + 2.0 * b1 * k1 * cs + b2 * sn)


class OrbitingEnvironment(Environment):
    """Circular orbit, LVLH frame, linearised gravity gradient (Eq. 2b, with /|R0|^2)."""

    kind = "orbiting"
    code = ORBITING
    librating = True

    def __init__(self, system: System):
        self.system = system
        self.omega = system.omega
        self.frame_rate = self.omega
        self._k1, self._k2, _ = static_stretch_constants(system, 1.0)
        # the Keplerian orbit (kepler.py): e, mean motion, mean anomaly at t = 0
        self.keplerian = system.keplerian
        if self.keplerian:
            e = float(system.eccentricity)
            self.orbit = (e, self.omega, kepler.mean_anomaly(e, system.true_anomaly))

    def frame_motion(self, t):
        """(nu', nu'', mu / R^3) at time t: (Omega, 0, Omega^2) on the circular orbit."""
        if not self.keplerian:
            return self.omega, 0.0, self.omega**2
        return kepler.frame_motion(float(t), *self.orbit)[:3]

    def acceleration_at(self, t, r, v):
        """acceleration(r, v) of the frame at time t (the Keplerian orbit's terms)."""
        if not self.keplerian:
            return self.acceleration(r, v)
        rate, accel, n3 = self.frame_motion(t)
        r = np.asarray(r, dtype=float)
        extra = kepler.extra_terms(n3 - rate * rate, accel, r[..., 0], r[..., 1], r[..., 2])
        return point_acceleration(rate, 0.0, r, v) + np.stack(extra, axis=-1)

    def gravity_at(self, t, p, ct, st, cp, sp):
        """gravity(p, ...) at time t: mu / R^3 [p - 3 (p . Y) Y]."""
        if not self.keplerian:
            return self.gravity(p, ct, st, cp, sp)
        yb = np.array([ct * sp, ct * cp, -st])
        return self.frame_motion(t)[2] * (p - 3.0 * np.outer(p @ yb, yb))

    def compiled_parameters(self):
        """(kind, frame_rate, omega, k1, k2, gravity, librating) for compiled.py."""
        return ORBITING, self.frame_rate, self.omega, self._k1, self._k2, 0.0, True

    def acceleration(self, r, v):
        return point_acceleration(self.omega, 0.0, r, v)

    def gravity(self, p, ct, st, cp, sp):
        # a_G = Omega^2 [r - 3 (r . Y) Y]; Y in body components (ct sp, ct cp, -st)
        yb = np.array([ct * sp, ct * cp, -st])
        return self.omega**2 * (p - 3.0 * np.outer(p @ yb, yb))

    def potential(self, x, y):
        return 0.5 * self.omega**2 * (x * x - 3.0 * y * y)

    def _b_and_derivatives(self, length):
        k1, k2 = self._k1, self._k2
        c, s = np.cos(k1 * length), np.sin(k1 * length)
        d = k1 * c - k2 * s
        d1 = -k1 * k1 * s - k1 * k2 * c
        d2 = -k1**3 * c + k1 * k1 * k2 * s
        b = 1.0 / d
        b1 = -d1 / d**2
        b2 = -d2 / d**2 + 2.0 * d1**2 / d**3
        return b, b1, b2

    def static(self, y, length):
        """S = B(l) sin(k1 y) (Eq. 10: y + v_s), S_y, c1, c2 at arc lengths y."""
        k1 = self._k1
        b, b1, b2 = self._b_and_derivatives(length)
        sn, cs = np.sin(k1 * y), np.cos(k1 * y)
        s = b * sn
        s_y = b * k1 * cs
        c1 = s_y + b1 * sn
        c2 = -b * k1 * k1 * sn + 2.0 * b1 * k1 * cs + b2 * sn
        return s, s_y, c1, c2
