"""The contract of a control law, shared by every model.

A law reads the state of the tether through a ControlInput and commands either
the reel's length rate or the tension at the shuttle attachment point.
Lengths are in metres, rates in SI; theta is the in-plane libration angle.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class ControlInput:
    t: float
    length: float  # undeformed deployed length l (m)
    length_rate: float  # dl/dt (m/s)
    theta: float  # in-plane libration angle (rad)
    theta_rate: float  # dtheta/dt (rad/s)
    phi: float = 0.0
    phi_rate: float = 0.0


# A tension law approaches l_f asymptotically: it has "arrived" within this
# fraction of l_f (1 m at 1 km). A rate law reaches l_f exactly.
ARRIVAL_TOLERANCE = 1e-3


class ControlLaw:
    """Base class. ``mode`` is "none", "length_rate" or "tension"."""

    mode: str = "none"
    name: str = "none"
    final_length: float | None = None

    def arrival_length(self, direction: int) -> float:
        """The length at which the law has reached l_f (direction -1 retrieval, +1 deployment)."""
        if self.mode == "tension":
            return self.final_length * (1.0 - direction * ARRIVAL_TOLERANCE)
        return self.final_length

    def length_rate(self, inp: ControlInput) -> float:
        """Commanded dl/dt (mode "length_rate")."""
        raise NotImplementedError

    def tension(self, inp: ControlInput) -> float:
        """Commanded tension at the shuttle (mode "tension"), in newtons."""
        raise NotImplementedError

    def describe(self) -> dict:
        return {"control_law": self.name}


class NoControl(ControlLaw):
    """Constant length: the reel does not move."""

    mode = "none"
    name = "none"

    def length_rate(self, inp: ControlInput) -> float:
        return 0.0
