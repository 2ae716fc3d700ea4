"""The bead model: point masses joined by massless springs (the paper's Eqs. 11-16)."""
from .chain import BeadChain
from .initial import equilibrium_state, paper_state
from .model import BeadModel


def build_bead_model(scenario, control):
    """The bead model of a validated scenario, driven by `control`."""
    system = scenario.physical_system()
    ini = scenario.initial
    chain = BeadChain.uniform(ini.length, scenario.model.beads, system.subsatellite_mass,
                              system.tether_density)
    if ini.state == "equilibrium":
        y0 = equilibrium_state(system, chain)
    else:
        y0 = paper_state(system, chain, ini.amplitude, ini.theta, ini.phi, ini.theta_rate,
                         ini.phi_rate)
    return BeadModel(system, chain, y0, control=control, slack=scenario.model.slack,
                     max_length=scenario.max_length)


__all__ = ["BeadChain", "BeadModel", "build_bead_model", "equilibrium_state", "paper_state"]
