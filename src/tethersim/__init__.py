"""tethersim: flexible tethered satellite systems (bead and Galerkin models, retrieval control).

The public API:
    load_scenario(path, overrides=None, variant=None) -> Scenario
    load_variants(path, overrides=None) -> [(label, Scenario)]
    simulate(scenario) -> xarray.Dataset
    write_netcdf(dataset, path), read_netcdf(path)
    System, Scenario, ScenarioError
"""
from .results import read_netcdf, write_netcdf
from .scenario import Scenario, ScenarioError, load_scenario, load_variants
from .simulation import simulate
from .system import System

__all__ = ["Scenario", "ScenarioError", "System", "load_scenario", "load_variants", "read_netcdf",
           "simulate", "write_netcdf"]
__version__ = "0.1.0"
