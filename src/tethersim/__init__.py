"""tethersim: flexible tethered satellite systems (bead and Galerkin models, retrieval control).

The public API:
    load_scenario(path, overrides=None) -> Scenario
    simulate(scenario) -> xarray.Dataset
    write_netcdf(dataset, path), read_netcdf(path)
    System, Scenario, ScenarioError
"""
from .results import read_netcdf, write_netcdf
from .scenario import Scenario, ScenarioError, load_scenario
from .simulation import simulate
from .system import System

__all__ = ["Scenario", "ScenarioError", "System", "load_scenario", "read_netcdf", "simulate",
           "write_netcdf"]
__version__ = "0.1.0"
