"""Topology of the bead chain: rest lengths, bead masses and the anchor segment.

Bead 1 (index 0 here) is the subsatellite end; bead N is next to the shuttle.
Link N runs from O through the inextensible segment b and the N-th spring to
bead N. Masses and stiffnesses follow the paper:

    m_1 = m + rho l_1 / 2,  m_i = rho (l_{i-1} + l_i) / 2,  m_N = rho (l_{N-1}/2 + l_N + b),
    k_i = EA / l_i (i < N),  k_N = EA / (l_N + b)                            (Eq. 11)

so that sum(m_i) = m + rho (sum(l_i) + b) = m + rho l.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class BeadChain:
    segment: np.ndarray  # (N,) spring rest lengths l_i; segment[-1] is l_N
    anchor: float  # b, the inextensible segment at the shuttle (m)
    subsatellite_mass: float
    tether_density: float

    @property
    def n_beads(self) -> int:
        return int(self.segment.size)

    @property
    def length(self) -> float:
        """Undeformed deployed length l = sum(l_i) + b."""
        return float(self.segment.sum() + self.anchor)

    def rest_lengths(self, anchor: float | None = None) -> np.ndarray:
        """Undeformed length of each link; the N-th is l_N + b."""
        b = self.anchor if anchor is None else anchor
        rest = self.segment.copy()
        rest[-1] += b
        return rest

    def masses(self, anchor: float | None = None) -> np.ndarray:
        b = self.anchor if anchor is None else anchor
        seg = self.segment
        m = 0.5 * self.tether_density * (seg + np.concatenate(([0.0], seg[:-1])))
        m[0] += self.subsatellite_mass
        m[-1] += self.tether_density * (0.5 * seg[-1] + b)
        return m

    def inverse_masses(self, anchor: float | None = None) -> np.ndarray:
        """1/m_i for the N beads, followed by 1/m_{N+1} = 0 for the point O."""
        return np.concatenate((1.0 / self.masses(anchor), [0.0]))

    def material_coordinates(self, anchor: float | None = None) -> np.ndarray:
        """Undeformed arc length from O of each bead (bead 1 is at l)."""
        return np.cumsum(self.rest_lengths(anchor)[::-1])[::-1]

    def with_anchor(self, anchor: float) -> "BeadChain":
        return replace(self, anchor=float(anchor))

    @classmethod
    def uniform(cls, length: float, n_beads: int, subsatellite_mass: float,
                tether_density: float) -> "BeadChain":
        """N equal links of l/N, no anchor segment (b = 0)."""
        seg = np.full(n_beads, length / n_beads)
        return cls(seg, 0.0, subsatellite_mass, tether_density)
