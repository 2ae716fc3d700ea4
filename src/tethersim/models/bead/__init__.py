"""The bead model: point masses joined by massless springs (the paper's Eqs. 11-16)."""
import math

import numpy as np

from ...environment import build_forces
from .chain import BeadChain
from .initial import equilibrium_state, paper_state
from .model import BeadModel


def initial_chain(scenario) -> BeadChain:
    """The chain at t = 0.

    `model.beads` is the bead count at the scenario's largest length L (or at
    control.reference_length when given), so every spring has rest length l_s = L / beads. At constant length the chain is N equal
    links with b = 0. In a retrieval b lies in (0, l_s] (b = 0 is the removal
    instant), in a deployment in [0, l_s) (b = l_s is the addition instant).
    The variable-mass method keeps `beads` equal links of l / N.
    """
    system = scenario.physical_system()
    l0, n = scenario.initial.length, scenario.model.beads
    m, rho = system.subsatellite_mass, system.tether_density
    if scenario.control.law == "none" or scenario.model.retrieval_method == "variable_mass":
        return BeadChain.uniform(l0, n, m, rho)
    seg = segment_length(scenario)
    if reel_direction(scenario) < 0:  # retrieval
        count = max(1, math.ceil(l0 / seg - 1e-9) - 1)
    else:
        count = max(1, math.floor(l0 / seg + 1e-9))
    anchor = l0 - count * seg
    return BeadChain(np.full(count, seg), anchor, m, rho)


def segment_length(scenario) -> float:
    """l_s: `model.beads` springs span control.reference_length, else the largest length."""
    return (scenario.control.reference_length or scenario.max_length) / scenario.model.beads


def reel_direction(scenario) -> int:
    """-1 for a retrieval, +1 for a deployment, 0 at constant length."""
    c = scenario.control
    if c.law == "none":
        return 0
    if c.final_length is not None:
        return -1 if c.final_length < scenario.initial.length else 1
    return -1 if (c.length_rate or 0.0) < 0 else 1


def build_bead_model(scenario, control, forces=None):
    """The bead model of a validated scenario, driven by `control`, with the added
    `forces` (default: the scenario's environment.forces)."""
    if forces is None:
        forces = build_forces(scenario.environment.forces)
    system = scenario.physical_system()
    ini = scenario.initial
    chain = initial_chain(scenario)
    if ini.state == "equilibrium":
        y0 = equilibrium_state(system, chain)
    else:
        y0 = paper_state(system, chain, ini.amplitude, ini.theta, ini.phi, ini.theta_rate,
                         ini.phi_rate, ini.length_rate)
    method = scenario.model.retrieval_method
    if method == "variable_mass":
        y0[-1] = chain.length
    return BeadModel(system, chain, y0, control=control, slack=scenario.model.slack,
                     max_length=scenario.max_length, method=method,
                     segment_length=segment_length(scenario),
                     stop_at_final_length=scenario.run.stop_at_final_length,
                     direction=reel_direction(scenario),
                     rate_filter=scenario.control.rate_filter,
                     initial_length_rate=ini.length_rate, forces=forces)


__all__ = ["BeadChain", "BeadModel", "build_bead_model", "equilibrium_state", "initial_chain",
           "paper_state"]
