"""The bead model of the tether: equations, observables and invariants.

State vector (length 6N + 1):
    [alpha_1..N, beta_1..N, L_1..N, alpha'_1..N, beta'_1..N, L'_1..N, b]
with L_i = rest_i + v_i the stretched length of link i (the paper's v_i is the
extension). Using L rather than v as the coordinate keeps the kinematics free of
b'' when the reel moves: the reel only changes the rest length of link N.
"""
from __future__ import annotations

import numpy as np

from ...control.base import ControlInput, ControlLaw, NoControl
from ...frame import body_axes, libration_angles
from ...system import System
from ..base import Event
from .chain import BeadChain
from .kinematics import bead_positions, links_to_cartesian
from .rhs import bead_chain_accelerations, link_tensions


class BeadModel:
    kind = "bead"

    def __init__(self, system: System, chain: BeadChain, initial_state: np.ndarray,
                 control: ControlLaw | None = None, slack: bool = False,
                 max_length: float | None = None, divergence_length: float | None = None):
        self.system = system
        self.chain = chain
        self.control = control or NoControl()
        self.slack = bool(slack)
        self.max_length = float(max_length or chain.length)
        self._y0 = np.asarray(initial_state, dtype=float)
        # a displacement beyond this is no physical tether any more
        self.divergence_length = divergence_length or 10.0 * self.max_length
        self._orbiting = system.kind == "orbiting"

    # -- state layout ---------------------------------------------------------
    @property
    def n_beads(self) -> int:
        return self.chain.n_beads

    def split(self, y):
        n = self.n_beads
        q = y[: 3 * n].reshape(3, n)
        dq = y[3 * n: 6 * n].reshape(3, n)
        return q, dq, y[6 * n]

    @staticmethod
    def pack(q, dq, anchor) -> np.ndarray:
        return np.concatenate([np.ravel(q), np.ravel(dq), [anchor]])

    def initial_state(self) -> np.ndarray:
        return self._y0.copy()

    # -- equations ------------------------------------------------------------
    def rhs(self, t, y):
        q, dq, b = self.split(y)
        rest = self.chain.rest_lengths(b)
        acc = bead_chain_accelerations(
            q, dq, rest, self.chain.inverse_masses(b), self.system.axial_stiffness,
            self.system.omega, self.system.gravity, self._orbiting, self.slack)
        return np.concatenate([dq.ravel(), acc.ravel(), [self.length_rate(t, y)]])

    def length_rate(self, t, y) -> float:
        if self.control.mode == "none":
            return 0.0
        return float(self.control.length_rate(self.control_input(t, y)))

    def control_input(self, t, y) -> ControlInput:
        r, dr = self.link_vectors(y)
        pos, vel = bead_positions(r), bead_positions(dr)
        theta, phi, dtheta, dphi = libration_angles(pos[0], vel[0])
        q, dq, b = self.split(y)
        return ControlInput(t, self.chain.segment.sum() + b, 0.0, theta, dtheta, phi, dphi)

    def events(self) -> list[Event]:
        return []

    def on_event(self, name, t, y):
        return None

    def diverged(self, y) -> bool:
        q, dq, b = self.split(y)
        return (not np.all(np.isfinite(y))) or bool(np.any(np.abs(q[2]) > self.divergence_length))

    # -- geometry and observables ---------------------------------------------
    def link_vectors(self, y):
        q, dq, _ = self.split(y)
        return links_to_cartesian(q[0], q[1], q[2], dq[0], dq[1], dq[2])

    def bead_states(self, y):
        """Bead positions and velocities in LVLH, bead 0 the subsatellite."""
        r, dr = self.link_vectors(y)
        return bead_positions(r), bead_positions(dr)

    def tensions(self, y):
        q, _, b = self.split(y)
        return link_tensions(q[2], self.chain.rest_lengths(b), self.system.axial_stiffness,
                             self.slack)

    def observables(self, t, y) -> dict:
        q, dq, b = self.split(y)
        pos, vel = self.bead_states(y)
        length = self.chain.segment.sum() + b
        theta, phi = libration_angles(pos[0])
        x_b, y_b, z_b = body_axes(theta, phi)
        mid = self._material_point(pos, b, 0.5 * length)
        tension0 = float(self.tensions(y)[-1])
        return {
            "length": length,
            "length_rate": self.length_rate(t, y),
            "theta": float(theta),
            "phi": float(phi),
            "u_mid": float(mid @ x_b),
            "w_mid": float(mid @ z_b),
            "v_end": float(np.linalg.norm(pos[0]) - length),
            "tension0": tension0,
            "tension0_nd": tension0 / self.system.tension_scale(self.max_length),
            "n_beads": self.n_beads,
            "jacobi": self.jacobi(t, y),
            "bead_position": pos,
            "bead_velocity": vel,
            "bead_mass": self.chain.masses(b),
            "link_rest_length": self.chain.rest_lengths(b),
        }

    def _material_point(self, pos, anchor, s):
        """Position of the material point at undeformed arc length s from O.

        Each spring stretches uniformly, so the point lies on the straight link
        at the same fraction of its rest length.
        """
        coord = self.chain.material_coordinates(anchor)  # decreasing, bead 0 at l
        outer = np.concatenate([pos, np.zeros((1, 3))])  # bead N+1 is O
        coord = np.concatenate([coord, [0.0]])
        j = int(np.searchsorted(-coord, -s))  # first bead with coord <= s
        j = min(max(j, 1), len(coord) - 1)
        s0, s1 = coord[j], coord[j - 1]
        f = (s - s0) / (s1 - s0)
        return outer[j] + f * (outer[j - 1] - outer[j])

    def jacobi(self, t, y) -> float:
        """Jacobi integral: relative kinetic + effective potential + elastic energy.

        An invariant only at constant length without control; nan otherwise.
        """
        if self.control.mode != "none":
            return float("nan")
        q, dq, b = self.split(y)
        pos, vel = self.bead_states(y)
        mass = self.chain.masses(b)
        kinetic = 0.5 * np.sum(mass * np.einsum("ij,ij->i", vel, vel))
        if self._orbiting:
            w2 = self.system.omega ** 2
            potential = 0.5 * w2 * np.sum(mass * (pos[:, 0] ** 2 - 3.0 * pos[:, 1] ** 2))
        else:
            potential = -self.system.gravity * np.sum(mass * pos[:, 1])
        rest = self.chain.rest_lengths(b)
        stretch = q[2] - rest
        if self.slack:
            stretch = np.maximum(stretch, 0.0)
        elastic = 0.5 * np.sum(self.system.axial_stiffness / rest * stretch ** 2)
        return float(kinetic + potential + elastic)

    def describe(self) -> dict:
        return {"model_kind": "bead", "slack": int(self.slack)}
