"""Exact (inverse-square) gravity and the J2 term, as forces on top of the linearised field.

The environment stays the paper's affine field (its linear gravity gradient is what the
bead model's link equations need, environment/base.py rule 3); what it leaves out is a
force per unit mass. For a point at d = r - R0 Y from the Earth's centre, relative to
the frame's origin on the circular orbit (whose own gravity the frame's motion already
carries):

    exact:   a = -mu d / |d|^3 - mu Y / R0^2        linearised: Omega^2 (-X, 2 Y, -Z)

(the gradient -Omega^2 X + 3 Omega^2 Y of the environment less the centrifugal Omega^2
(Y, Z) its frame adds), so the force is rho (a - a_lin) per unit length and m (a - a_lin)
on the subsatellite. With q = (|d|^2 - R0^2) / R0^2 = (r.r - 2 R0 y) / R0^2 and
h = (1 + q)^(-3/2) - 1 (expm1 of a log1p, no cancellation),

    a - a_lin = -Omega^2 (x h,  y h + 3 y - R0 h,  z h),        Omega^2 = mu / R0^3,

which is O(Omega^2 r^2 / R0): the linearised field is its r / R0 -> 0 limit. On a
Keplerian orbit R0 and Omega^2 are the frame's R(t) and mu / R(t)^3 (geometry.FrameOrbit),
the gradient the environment linearises there (kepler.py).

J2: a_J2(d) = -(3/2) J2 mu Re^2 / |d|^5 [d (1 - 5 (k.d)^2 / |d|^2) + 2 (k.d) k], k the
Earth's axis (geometry.py), taken relative to the origin's, a_J2(d) - a_J2(-R0 Y) (R0 and
k where the frame is at t, geometry.FrameOrbit): the frame keeps its orbit (J2's drift of the orbit itself is not modelled), and
the tether feels J2's gradient across it.

Scenario tables:

    [[environment.forces]]
    kind = "exact_gravity"

    [[environment.forces]]
    kind = "j2"
    inclination = "28.5 deg"
    argument_of_latitude = "0 deg"    # u0, at t = 0 from the ascending node
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from ..system import MU_EARTH, R_EARTH
from .base import Force
from .geometry import J2_EARTH, FrameOrbit, earth_axis, from_centre
from .schema import Angle, ForceSchema

CODE = 2
J2_CODE = 3


class ExactGravitySchema(ForceSchema):
    kind: Literal["exact_gravity"] = "exact_gravity"


class J2Schema(ForceSchema):
    kind: Literal["j2"] = "j2"
    inclination: Angle = Field(0.0,
        description="The orbit's inclination i (where the Earth's axis is seen from the frame).")
    argument_of_latitude: Angle = Field(0.0,
        description=("The argument of latitude u0 at t = 0 (u = u0 + Omega t on the circular "
                     "orbit, u0 + nu - nu0 with the true anomaly on a Keplerian one)."))


def _orbiting(system, kind):
    if system is None:
        raise ValueError(f"{kind}: needs the system it acts on (masses and orbit)")
    if system.kind != "orbiting":
        raise ValueError(f"kind: {kind!r} acts on an orbiting system, not {system.kind!r}")


def remainder(r, radius, omega2):
    """a - a_lin of the module doc (m/s^2) at LVLH positions r (..., 3)."""
    r = np.asarray(r, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    q = (x * x + y * y + z * z - 2.0 * radius * y) / (radius * radius)
    h = np.expm1(-1.5 * np.log1p(q))
    return -omega2 * np.stack([x * h, y * h + 3.0 * y - radius * h, z * h], axis=-1)


def compiled_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite, b, c, s, table, size):
    """The twin (base.Force rule 4): c = [rho, m, R0, Omega^2], s = [-, -, -, -, R,
    rate, mu / R^3, u] (the frame's at t: compiled.write_frame)."""
    radius, omega2 = b[s + 4], b[s + 6]
    q = (x * x + y * y + z * z - 2.0 * radius * y) / (radius * radius)
    h = math.expm1(-1.5 * math.log1p(q))
    scale = -omega2 * (b[c + 1] if subsatellite else b[c + 0])
    return scale * (x * h), scale * (y * h + 3.0 * y - radius * h), scale * (z * h)


class ExactGravityForce(Force):
    """The inverse-square gravity's remainder over the linearised gradient."""

    kind = "exact_gravity"
    code = CODE
    reads_velocity = False
    Schema = ExactGravitySchema

    def __init__(self, system):
        _orbiting(system, self.kind)
        self.rho, self.mass = system.tether_density, system.subsatellite_mass
        self.radius = R_EARTH + system.altitude
        self.omega2 = system.omega ** 2
        self.frame = FrameOrbit(system)

    @classmethod
    def from_config(cls, config, system=None):
        return cls(system)

    def _remainder(self, t, r):
        radius, _, n3, _, _ = self.frame.at(t)
        return remainder(r, radius, n3)

    def per_length(self, t, r, v, tangent):
        return self.rho * self._remainder(t, r)

    def on_subsatellite(self, t, r, v, tangent):
        return self.mass * self._remainder(t, r)

    def compiled_parameters(self):
        return [self.rho, self.mass, self.radius, self.omega2]

    def compiled_orbit(self):
        return self.frame.compiled()

    def describe(self):
        return "exact_gravity()"


def j2_acceleration(d, axis, strength):
    """a_J2 (m/s^2) at Earth-centred d (..., 3); strength = 3/2 J2 mu Re^2."""
    d = np.asarray(d, dtype=float)
    d2 = np.sum(d * d, axis=-1)[..., None]
    kd = (d @ axis)[..., None]
    return -strength / d2 ** 2.5 * (d * (1.0 - 5.0 * kd * kd / d2) + 2.0 * kd * axis)


def compiled_j2_time_terms(t, b, c, s, table, size):
    """The Earth's axis k in LVLH at t into b[s + 0:3] (base.Force rule 4)."""
    inc, u = b[c + 4], b[s + 7]  # u: compiled.write_frame's, before this
    si = math.sin(inc)
    b[s + 0], b[s + 1], b[s + 2] = math.cos(inc), -si * math.sin(u), -si * math.cos(u)


def compiled_j2_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite, b, c, s, table, size):
    """The twin: c = [rho, m, R0, 3/2 J2 mu Re^2, inclination, u0, Omega], s = [k, -, R,
    rate, mu / R^3, u] (the frame's at t)."""
    radius, strength = b[s + 4], b[c + 3]
    kx, ky, kz = b[s + 0], b[s + 1], b[s + 2]
    dx, dy, dz = x, y - radius, z
    d2 = dx * dx + dy * dy + dz * dz
    kd = kx * dx + ky * dy + kz * dz
    f = -strength / (d2 * d2 * math.sqrt(d2))
    g = 1.0 - 5.0 * kd * kd / d2
    # the origin's: d0 = -R0 Y
    k0 = -ky * radius
    f0 = -strength / radius ** 5
    g0 = 1.0 - 5.0 * k0 * k0 / (radius * radius)
    ax = f * (dx * g + 2.0 * kd * kx) - f0 * (2.0 * k0 * kx)
    ay = f * (dy * g + 2.0 * kd * ky) - f0 * (-radius * g0 + 2.0 * k0 * ky)
    az = f * (dz * g + 2.0 * kd * kz) - f0 * (2.0 * k0 * kz)
    scale = b[c + 1] if subsatellite else b[c + 0]
    return scale * ax, scale * ay, scale * az


class J2Force(Force):
    """The gradient of the Earth's J2 term across the tether (module doc)."""

    kind = "j2"
    code = J2_CODE
    reads_velocity = False
    Schema = J2Schema

    def __init__(self, system, inclination=0.0, argument_of_latitude=0.0):
        _orbiting(system, self.kind)
        self.rho, self.mass = system.tether_density, system.subsatellite_mass
        self.radius = R_EARTH + system.altitude
        self.omega = system.omega
        self.inclination, self.u0 = float(inclination), float(argument_of_latitude)
        self.strength = 1.5 * J2_EARTH * MU_EARTH * R_EARTH ** 2
        self.frame = FrameOrbit(system, self.u0)

    @classmethod
    def from_config(cls, config, system=None):
        return cls(system, config.inclination, config.argument_of_latitude)

    def _relative(self, t, r):
        radius, _, _, u, _ = self.frame.at(t)
        axis = earth_axis(self.inclination, u)
        origin = from_centre(np.zeros(3), radius)
        return (j2_acceleration(from_centre(r, radius), axis, self.strength)
                - j2_acceleration(origin, axis, self.strength))

    def per_length(self, t, r, v, tangent):
        return self.rho * self._relative(t, r)

    def on_subsatellite(self, t, r, v, tangent):
        return self.mass * self._relative(t, r)

    def compiled_parameters(self):
        return [self.rho, self.mass, self.radius, self.strength, self.inclination, self.u0,
                self.omega]

    def compiled_orbit(self):
        return self.frame.compiled()

    def describe(self):
        return (f"j2(inclination={np.degrees(self.inclination):g} deg, "
                f"argument_of_latitude={np.degrees(self.u0):g} deg)")
