"""The hybrid continuous model discretised by Galerkin's method (the paper's Eqs. 1-10)."""
from ...environment import build_forces
from .basis import Basis, make_basis
from .model import GalerkinModel


def build_galerkin_model(scenario, control, forces=None):
    """The Galerkin model of a validated scenario, driven by `control`, with the added
    `forces` (default: the scenario's environment.forces)."""
    if forces is None:
        forces = build_forces(scenario.environment.forces)
    ini, mod = scenario.initial, scenario.model
    return GalerkinModel(
        scenario.physical_system(), lateral_modes=mod.lateral_modes,
        longitudinal_modes=mod.longitudinal_modes, nonlinear=mod.nonlinear,
        length=ini.length, amplitude=ini.amplitude, theta=ini.theta, phi=ini.phi,
        theta_rate=ini.theta_rate, phi_rate=ini.phi_rate, control=control,
        max_length=scenario.max_length, quadrature_order=mod.quadrature_order,
        length_rate=ini.length_rate, stop_at_final_length=scenario.run.stop_at_final_length,
        forces=forces)


__all__ = ["Basis", "GalerkinModel", "build_galerkin_model", "make_basis"]
