"""The gravity model and static shape of the Galerkin tether, pluggable by system kind.

An environment supplies:

- ``frame_rate``: the rotation rate of the reference frame about X (Omega for
  the orbiting system's LVLH frame, 0 for the inertially fixed shuttle);
- ``librating``: whether theta and phi are degrees of freedom;
- ``gravity(p, ct, st, cp, sp)``: a_G of Eq. (2b) in body components at body
  positions p (Q, 3), with F_G = -rho dy a_G (so a = a_I + a_G);
- ``potential(X, Y)``: its potential per unit mass plus the centrifugal one
  (for the Jacobi integral), in LVLH coordinates;
- ``static(y, l)``: the static position S(y, l) = y + v_s(y, l) of the material
  point at undeformed arc length y, and the derivatives the reeling kinematics
  need: S_y, c1 = S_y + S_l (so D S / Dt = l' c1 with Dy/Dt = l') and
  c2 = S_yy + 2 S_yl + S_ll (so D^2 S / Dt^2 = l'' c1 + l'^2 c2).
"""
from __future__ import annotations

import numpy as np

from ...system import System, static_stretch_constants


class OrbitingEnvironment:
    """Circular orbit, LVLH frame, linearised gravity gradient (Eq. 2b, with /|R0|^2)."""

    librating = True

    def __init__(self, system: System):
        self.system = system
        self.omega = system.omega
        self.frame_rate = self.omega
        self._k1, self._k2, _ = static_stretch_constants(system, 1.0)

    def compiled_parameters(self):
        """(kind, frame_rate, omega, k1, k2, gravity, librating) for compiled.py."""
        return 0, self.frame_rate, self.omega, self._k1, self._k2, 0.0, True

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


class SimplifiedEnvironment:
    """Inertially fixed shuttle, uniform gravity g along +Y, no libration (theta = phi = 0).

    The static stretch of a tether hanging in uniform gravity with the end mass:
    T_s(y) = g (m + rho (l - y)), so S(y, l) = y + (g / EA) [(m + rho l) y - rho y^2 / 2].
    """

    librating = False
    frame_rate = 0.0

    def __init__(self, system: System):
        self.system = system
        self.omega = system.omega
        self.g = float(system.gravity)
        if self.g <= 0.0:
            raise ValueError("the simplified system needs a positive gravity")

    def compiled_parameters(self):
        return 1, 0.0, self.omega, 0.0, 0.0, self.g, False

    def gravity(self, p, ct, st, cp, sp):
        yb = np.array([ct * sp, ct * cp, -st])
        return np.broadcast_to(-self.g * yb, p.shape)

    def potential(self, x, y):
        return -self.g * y

    def static(self, y, length):
        sy_ = self.system
        c = self.g / sy_.axial_stiffness
        m, rho = sy_.subsatellite_mass, sy_.tether_density
        s = y + c * ((m + rho * length) * y - 0.5 * rho * y * y)
        s_y = 1.0 + c * (m + rho * length - rho * y)
        c1 = 1.0 + c * (m + rho * length) + 0.0 * y
        c2 = c * rho + 0.0 * y
        return s, s_y, c1, c2


def make_environment(system: System):
    if system.kind == "orbiting":
        return OrbitingEnvironment(system)
    if system.kind == "simplified":
        return SimplifiedEnvironment(system)
    raise ValueError(f"system.kind: unknown system {system.kind!r}")
