"""The contract every tether model follows.

A model describes equations and nothing else: its state layout, its right-hand
side, its events (a change of topology, a final length), how its state maps to
the common observables, and its invariants. It never loops over time; the
simulation (tethersim.simulation) drives it through tethersim.integrate.

A model must provide:

- ``system``: the tethersim.system.System it simulates.
- ``initial_state() -> ndarray``: the state vector at t = 0.
- ``rhs(t, y) -> ndarray``: dy/dt.
- ``events() -> list[Event]``: root functions g(t, y) with ``terminal`` and
  ``direction`` attributes (scipy's convention). A terminal event stops the
  segment exactly at the root.
- ``on_event(name, t, y) -> ndarray | None``: called at a terminal event; returns
  the state in the (possibly new) layout to restart from, or None to end the run.
- ``observables(t, y) -> dict``: the common observables at one instant
  (theta, phi, u_mid, w_mid, v_end, tension0, length, ...) as floats, plus any
  model-specific arrays declared in ``extra_outputs()``.
- ``jacobi(t, y) -> float``: the Jacobi integral of the rotating frame, or nan
  when it is not an invariant (length changing, control acting).
- ``diverged(y) -> bool``: True when the state is beyond any physical size.
- ``describe() -> dict``: attributes that identify the model in the results.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

COMMON_OBSERVABLES = {
    # name: (units, long name)
    "orbits": ("1", "time in orbits, t Omega / (2 pi)"),
    "length": ("m", "undeformed deployed tether length l"),
    "length_rate": ("m/s", "reel rate dl/dt"),
    "theta": ("rad", "in-plane libration of the line from O to the subsatellite"),
    "phi": ("rad", "out-of-plane libration of the line from O to the subsatellite"),
    "u_mid": ("m", "body-x displacement of the material point at l/2"),
    "w_mid": ("m", "body-z displacement of the material point at l/2"),
    "v_end": ("m", "longitudinal displacement of the subsatellite, |r_sub| - l"),
    "tension0": ("N", "tension at the shuttle attachment point"),
    "tension0_nd": ("1", "tension0 / (m Omega^2 L), L the maximum tether length"),
}


@dataclass
class Event:
    """A root function g(t, y) = 0 for the integrator, named for the model."""

    name: str
    function: Callable[[float, np.ndarray], float]
    terminal: bool = True
    direction: float = 0.0

    def __call__(self, t, y):
        return self.function(t, y)
