"""The contract of a control law, shared by every model.

A law reads the measured state of the tether and commands either the reel's
length rate or the tension at the shuttle attachment point O. Lengths are in
metres, rates in SI; theta and phi are the in-plane and out-of-plane libration
angles of the line from O to the subsatellite (frame.libration_angles).

The measured state is one record, the same for the Python and the compiled
form of a law: in Python a ControlInput, in compiled code a float64 array of
N_STATE slots indexed by the constants below (ControlInput.record() gives the
array). A slot the model does not measure holds nan; the exit direction at O
follows TENSION0, and the slots after it are reserved (nan) for later
measurements.

What an implementer of a law provides (a ControlLaw subclass):

1. ``name``: the name the law is registered under (control/registry.py); a
   compiled form is looked up by it.
2. ``mode``: "none", "length_rate" or "tension".
3. mode "length_rate": ``length_rate(inp) -> float``, the commanded dl/dt in m/s;
   mode "tension": ``tension(inp) -> float``, the commanded tension at O in N.
   The method reads only the ControlInput it is given, has no side effects and
   returns the same number for the same input: the models call it several times
   per evaluation (a fixed point, finite differences along the motion).
4. ``final_length``: the target length l_f in m, or None. A length-rate law
   holds l_f once the final_length event fires; a tension law approaches it
   (arrival_length says when it has "arrived").
5. ``describe() -> dict``: attributes for the results (strings and numbers).
6. ``breakpoints() -> tuple`` (optional): the times at which the command is not
   smooth in t (a ramp's end); the run's integration stops and restarts at each,
   so that no step straddles the kink. The default reads ``ramp_time`` (> 0) of a
   law that has one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# -- the measured-state record ---------------------------------------------------------
# slot indices of the compiled record (float64[N_STATE]); names as in ControlInput
T, LENGTH, LENGTH_RATE, THETA, THETA_RATE, PHI, PHI_RATE, TENSION0 = range(8)
# the tether's exit direction at O (its tangent there) relative to the line O ->
# subsatellite, in that line's body frame (frame.body_axes; tangent components
# c_x, c_y, c_z): in plane atan2(c_z, c_y) (the slope of w at O), out of plane
# atan2(c_x, c_y) (the slope of u at O), and their rates (rad, rad/s); control/exit.py
EXIT_IN_PLANE, EXIT_OUT_OF_PLANE, EXIT_IN_PLANE_RATE, EXIT_OUT_OF_PLANE_RATE = range(8, 12)
N_STATE = 16  # slots 12..15 reserved (nan)
STATE_NAMES = ("t", "length", "length_rate", "theta", "theta_rate", "phi", "phi_rate",
               "tension0", "exit_in_plane", "exit_out_of_plane", "exit_in_plane_rate",
               "exit_out_of_plane_rate")
EXIT_SLOTS = STATE_NAMES[EXIT_IN_PLANE:EXIT_OUT_OF_PLANE_RATE + 1]


@dataclass
class ControlInput:
    """The measured state a law reads (the record's slots, by name).

    length_rate is the reel rate the law sees: for a tension law the model's
    (lagged) reel rate; for a length-rate law, whose output it is, 0.
    tension0 is the tension at O where the model measures it (the bead model's
    shuttle-side link under a length-rate law), nan otherwise. The exit_* fields
    are the tether's direction at O relative to the line to the subsatellite
    (the bead model: its shuttle-side link; the Galerkin model: the slopes of the
    lateral displacements at O, under a tension law), nan where not measured.
    """

    t: float
    length: float  # undeformed deployed length l (m)
    length_rate: float  # dl/dt (m/s)
    theta: float  # in-plane libration angle (rad)
    theta_rate: float  # dtheta/dt (rad/s)
    phi: float = 0.0
    phi_rate: float = 0.0
    tension0: float = math.nan  # tension at O (N)
    # the exit direction at O relative to the line to the subsatellite (slots above)
    exit_in_plane: float = math.nan
    exit_out_of_plane: float = math.nan
    exit_in_plane_rate: float = math.nan
    exit_out_of_plane_rate: float = math.nan

    def record(self) -> np.ndarray:
        """The compiled laws' form: float64[N_STATE], reserved slots nan."""
        out = np.full(N_STATE, np.nan)
        out[:len(STATE_NAMES)] = [getattr(self, k) for k in STATE_NAMES]
        return out

    @classmethod
    def from_record(cls, state) -> "ControlInput":
        return cls(*(float(state[i]) for i in range(len(STATE_NAMES))))


# A tension law approaches l_f asymptotically: it has "arrived" within this
# fraction of l_f (1 m at 1 km). A rate law reaches l_f exactly.
ARRIVAL_TOLERANCE = 1e-3


class ControlLaw:
    """Base class. ``mode`` is "none", "length_rate" or "tension" (module doc: the rules)."""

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

    def breakpoints(self) -> tuple[float, ...]:
        """The times (s) at which the command is not smooth in t: a ramp's end, ramp_time,
        for a law that ramps its gain in. The run stops its integration there and starts
        it again (simulation._run_segments), so that no step straddles the kink: a step
        across it loses the method's order and, at rtol 1e-8, shifts a retrieval's
        length by ~1e-7 of it for the rest of the run (benchmarks/RESULTS.md)."""
        ramp = getattr(self, "ramp_time", 0.0) or 0.0
        return (float(ramp),) if ramp > 0.0 else ()


class NoControl(ControlLaw):
    """Constant length: the reel does not move."""

    mode = "none"
    name = "none"

    def length_rate(self, inp: ControlInput) -> float:
        return 0.0
