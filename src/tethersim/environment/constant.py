"""A constant force: a fixed LVLH vector on the subsatellite and/or per unit length.

Scenario table (units at the edge, zero where omitted):

    [[environment.forces]]
    kind = "constant"
    subsatellite = ["0 N", "0 N", "0.05 N"]        # N, LVLH (X, Y, Z)
    per_length = ["0 N/m", "0 N/m", "1e-6 N/m"]    # N per metre of undeformed tether
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from .base import Force
from .schema import ForceSchema, Newton, NewtonPerMetre

CODE = 1


class ConstantSchema(ForceSchema):
    kind: Literal["constant"] = "constant"
    subsatellite: tuple[Newton, Newton, Newton] = Field(
        (0.0, 0.0, 0.0), description="F: a constant force on the subsatellite, LVLH (X, Y, Z).")
    per_length: tuple[NewtonPerMetre, NewtonPerMetre, NewtonPerMetre] = Field(
        (0.0, 0.0, 0.0),
        description="f: a constant force per unit length on the tether, LVLH (X, Y, Z).")


def compiled_force(t, x, y, z, vx, vy, vz, tx, ty, tz, subsatellite, b, c, s, table, size):
    """The compiled twin (base.Force rule 4; compiled in environment/compiled.py):
    c = [F_sub (3), f (3)] at b[c:]."""
    if subsatellite:
        return b[c + 0], b[c + 1], b[c + 2]
    return b[c + 3], b[c + 4], b[c + 5]


class ConstantForce(Force):
    """F (N) on the subsatellite and f (N/m) on the tether, constant LVLH vectors."""

    kind = "constant"
    code = CODE
    Schema = ConstantSchema
    reads_velocity = False

    def __init__(self, subsatellite=(0.0, 0.0, 0.0), per_length=(0.0, 0.0, 0.0)):
        self.subsatellite = np.array(subsatellite, dtype=float).reshape(3)
        self.distributed = np.array(per_length, dtype=float).reshape(3)
        if not (np.all(np.isfinite(self.subsatellite)) and np.all(np.isfinite(self.distributed))):
            raise ValueError("ConstantForce: the force vectors must be finite")

    @classmethod
    def from_config(cls, config: ConstantSchema, system=None) -> "ConstantForce":
        return cls(config.subsatellite, config.per_length)

    def per_length(self, t, r, v, tangent):
        return np.broadcast_to(self.distributed, np.shape(r)).copy()

    def on_subsatellite(self, t, r, v, tangent):
        return self.subsatellite.copy()

    def compiled_parameters(self):
        return np.concatenate([self.subsatellite, self.distributed])

    def describe(self) -> str:
        f, d = self.subsatellite, self.distributed
        return (f"constant(subsatellite=[{f[0]:g}, {f[1]:g}, {f[2]:g}] N, "
                f"per_length=[{d[0]:g}, {d[1]:g}, {d[2]:g}] N/m)")
