"""Atmospheric drag on the tether (cross-flow) and on the subsatellite.

The air moves with the Earth (geometry.py): a material point at r moving at v in the
frame meets it at w = v - R' Y + Omega X x d - omega_E k x d (R' = 0 on the circular
orbit; on a Keplerian one R, R', the rate and u are the frame's at t: geometry.py). Per unit length the tether
feels the cross-flow drag of a cylinder of diameter D: only the velocity component
normal to the tether, w_n = w - (w . t) t (t the unit tangent), counts,

    f = -1/2 rho_air(h) C_d D |w_n| w_n,

and the subsatellite F = -1/2 rho_air(h) (C_d A) |w| w. rho_air(h) is a density table
of the altitude above a spherical Earth (atmosphere.py). The shuttle's own drag is taken as
compensated: the frame keeps its orbit.

Scenario table (the diameter is the system's, [system] tether_diameter, unless given):

    [[environment.forces]]
    kind = "drag"
    tether_drag_coefficient = 2.2
    subsatellite_drag_area = "1 m**2"     # C_d A
    inclination = "28.5 deg"
    argument_of_latitude = "0 deg"
    atmosphere = "exponential"           # or "nrlmsis": date, f107, f107a, ap
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field

from ..system import R_EARTH
from . import atmosphere
from .base import Force
from .geometry import OMEGA_EARTH, FrameOrbit, air_velocity, altitude
from .point_rows import OUT, POS, TAN, VEL, WORK, WORK_ROWS
from .schema import Angle, Area, ForceSchema, Length, Number

CODE = 4


class DragSchema(ForceSchema):
    kind: Literal["drag"] = "drag"
    tether_drag_coefficient: Number = Field(2.2,
        description=("C_d of the tether in cross-flow (2.2: a free-molecular cylinder); 0: no "
                     "drag on the tether."))
    diameter: Length | None = Field(None,
        description="The tether's diameter for its drag; unset: `system.tether_diameter`.")
    subsatellite_drag_area: Area = Field(0.0,
        description="C_d A of the subsatellite; 0: no drag on it.")
    inclination: Angle = Field(0.0,
        description="The orbit's inclination i (where the Earth's axis is seen from the frame).")
    argument_of_latitude: Angle = Field(0.0,
        description=("The argument of latitude u0 at t = 0 (u = u0 + Omega t on the circular "
                     "orbit, u0 + nu - nu0 with the true anomaly on a Keplerian one)."))
    atmosphere: Literal["exponential", "nrlmsis"] = Field("exponential",
        description=("The air density: `exponential` (a table of altitude), or `nrlmsis` (NRLMSIS"
                     " 2.1 at `date`, `f107`, `f107a`, `ap`; needs `pip install "
                     "\".[atmosphere]\"`)."))
    date: str = Field("2026-01-01T00:00",
        description="`nrlmsis`: the date and time (ISO 8601) of the atmosphere.")
    f107: Number = Field(150.0, description="`nrlmsis`: the daily F10.7 solar flux (sfu).")
    f107a: Number = Field(150.0, description="`nrlmsis`: the 81-day mean F10.7 solar flux (sfu).")
    ap: Number = Field(15.0, description="`nrlmsis`: the daily geomagnetic Ap index.")


def compiled_time_terms(t, b, c, s, table, size):
    """The Earth's axis k in LVLH at t into b[s + 0:3] (base.Force rule 4)."""
    inc, u = b[c + 4], b[s + 7]  # u: compiled.write_frame's, before this
    si = math.sin(inc)
    b[s + 0], b[s + 1], b[s + 2] = math.cos(inc), -si * math.sin(u), -si * math.cos(u)


def compiled_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite, b, c, s, table, size):
    """The twin (base.Force rule 4): c = [C_d D, C_d A, R0, Omega, i, u0, omega_E],
    s = [k, -, R, rate, mu / R^3, u, R'] (the frame's at t: compiled.write_frame), the
    table atmosphere.DensityTable.compiled_table's uniform grid (b[c + i]
    is c[i], and so for s and the table)."""
    coefficient = b[c + 1] if subsatellite else b[c + 0]
    if coefficient == 0.0:
        return 0.0, 0.0, 0.0
    radius, omega, we, radius_rate = b[s + 4], b[s + 5], b[c + 6], b[s + 8]
    kx, ky, kz = b[s + 0], b[s + 1], b[s + 2]
    dx, dy, dz = x, y - radius, z
    wx = vx - we * (ky * dz - kz * dy)
    wy = vy - radius_rate - omega * dz - we * (kz * dx - kx * dz)
    wz = vz + omega * dy - we * (kx * dy - ky * dx)
    if not subsatellite:
        along = wx * tx + wy * ty + wz * tz
        wx, wy, wz = wx - along * tx, wy - along * ty, wz - along * tz
    h = math.sqrt(dx * dx + dy * dy + dz * dz) - R_EARTH
    # the grid's cell (the table's first altitude, 1 / step and count of cells first),
    # clamped: below the first, the first band; at or above the last, the last
    cells = int(b[table + 2])
    j = 0
    if h > b[table + 0]:
        j = min(int((h - b[table + 0]) * b[table + 1]), cells - 1)
    base = table + 3 + 3 * j
    rho = math.exp(b[base + 1] - (h - b[base]) * b[base + 2])
    f = -0.5 * rho * coefficient * math.sqrt(wx * wx + wy * wy + wz * wz)
    return f * wx, f * wy, f * wz


AIR, HEIGHT, SPEED = WORK, WORK + 3, WORK + 4  # the twin's scratch rows
assert SPEED < WORK + WORK_ROWS  # within the rows point_rows.py leaves for scratch


def compiled_forces_at_points(t, w, n, b, c, s, table, size):
    """The twin per unit length at n points at once, added to rows OUT of w (the layout
    of point_rows.py: positions, velocities, tangents; WORK on: scratch): the same
    arithmetic in two loops, the exponential's (a call to libm) apart, so that the first,
    the air and the altitude, vectorises; the same numbers as compiled_force point by
    point."""
    coefficient = b[c + 0]
    if coefficient == 0.0:
        for j in range(n):
            w[OUT + 0, j] += 0.0
            w[OUT + 1, j] += 0.0
            w[OUT + 2, j] += 0.0
        return
    radius, omega, we, radius_rate = b[s + 4], b[s + 5], b[c + 6], b[s + 8]
    kx, ky, kz = b[s + 0], b[s + 1], b[s + 2]
    for j in range(n):
        tx, ty, tz = w[TAN + 0, j], w[TAN + 1, j], w[TAN + 2, j]
        dx, dy, dz = w[POS + 0, j], w[POS + 1, j] - radius, w[POS + 2, j]
        wx = w[VEL + 0, j] - we * (ky * dz - kz * dy)
        wy = w[VEL + 1, j] - radius_rate - omega * dz - we * (kz * dx - kx * dz)
        wz = w[VEL + 2, j] + omega * dy - we * (kx * dy - ky * dx)
        along = wx * tx + wy * ty + wz * tz
        wx, wy, wz = wx - along * tx, wy - along * ty, wz - along * tz
        # scratch: the cross-flow air velocity, the altitude, the air speed
        w[AIR + 0, j], w[AIR + 1, j], w[AIR + 2, j] = wx, wy, wz
        w[HEIGHT, j] = math.sqrt(dx * dx + dy * dy + dz * dz) - R_EARTH
        w[SPEED, j] = math.sqrt(wx * wx + wy * wy + wz * wz)
    first, inv_step, last = b[table + 0], b[table + 1], int(b[table + 2]) - 1
    for j in range(n):
        h = w[HEIGHT, j]
        k = 0
        if h > first:
            k = min(int((h - first) * inv_step), last)
        base = table + 3 + 3 * k
        rho = math.exp(b[base + 1] - (h - b[base]) * b[base + 2])
        f = -0.5 * rho * coefficient * w[SPEED, j]
        w[OUT + 0, j] += f * w[AIR + 0, j]
        w[OUT + 1, j] += f * w[AIR + 1, j]
        w[OUT + 2, j] += f * w[AIR + 2, j]


class DragForce(Force):
    """Cross-flow drag on the tether and C_d A drag on the subsatellite (module doc)."""

    kind = "drag"
    code = CODE
    Schema = DragSchema

    def __init__(self, system, tether_drag_coefficient=2.2, diameter=None,
                 subsatellite_drag_area=0.0, inclination=0.0, argument_of_latitude=0.0,
                 density=None):
        if system is None or system.kind != "orbiting":
            raise ValueError("kind: 'drag' acts on an orbiting system")
        if diameter is None:
            diameter = system.tether_diameter
        if tether_drag_coefficient != 0.0 and not diameter:
            raise ValueError("diameter: the tether's drag needs its diameter "
                             "(system.tether_diameter, or diameter here)")
        if tether_drag_coefficient < 0 or subsatellite_drag_area < 0 or (diameter or 0) < 0:
            raise ValueError("tether_drag_coefficient: drag coefficients, areas and the "
                             "diameter must not be negative")
        self.cd_d = float(tether_drag_coefficient) * float(diameter or 0.0)
        self.cd_a = float(subsatellite_drag_area)
        self.radius = R_EARTH + system.altitude
        self.omega = system.omega
        self.inclination, self.u0 = float(inclination), float(argument_of_latitude)
        self.frame = FrameOrbit(system, self.u0)
        self.atmosphere = density or atmosphere.exponential()

    @classmethod
    def from_config(cls, config, system=None):
        density = None
        if config.atmosphere == "nrlmsis":
            try:
                np.datetime64(config.date)
            except ValueError:
                raise ValueError(f"date: cannot read {config.date!r} as a date "
                                 "(e.g. 2026-01-01T00:00)") from None
            density = atmosphere.nrlmsis(config.date, config.f107, config.f107a, config.ap,
                                         config.inclination)
        return cls(system, config.tether_drag_coefficient, config.diameter,
                   config.subsatellite_drag_area, config.inclination,
                   config.argument_of_latitude, density)

    def _air(self, t, r, v):
        radius, rate, _, u, radius_rate = self.frame.at(t)
        w = air_velocity(r, v, radius, rate, self.inclination, u, OMEGA_EARTH, radius_rate)
        return w, self.atmosphere.density(altitude(r, radius))

    def per_length(self, t, r, v, tangent):
        w, rho = self._air(t, r, v)
        w = w - np.sum(w * tangent, axis=-1, keepdims=True) * tangent
        return -0.5 * (rho * self.cd_d)[..., None] * np.linalg.norm(w, axis=-1,
                                                                     keepdims=True) * w

    def on_subsatellite(self, t, r, v, tangent):
        w, rho = self._air(t, r, v)
        return -0.5 * rho * self.cd_a * np.linalg.norm(w) * w

    def compiled_parameters(self):
        return [self.cd_d, self.cd_a, self.radius, self.omega, self.inclination, self.u0,
                OMEGA_EARTH]

    def compiled_table(self):
        return self.atmosphere.compiled_table()

    def compiled_orbit(self):
        return self.frame.compiled()

    def describe(self):
        return (f"drag(C_d D={self.cd_d:g} m, C_d A={self.cd_a:g} m^2, "
                f"inclination={np.degrees(self.inclination):g} deg, "
                f"argument_of_latitude={np.degrees(self.u0):g} deg, {self.atmosphere.label})")
