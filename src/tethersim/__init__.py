"""tethersim: flexible tethered satellite systems (bead and Galerkin models, retrieval control).

The public API:
    load_scenario(path, overrides=None, variant=None) -> Scenario
    load_variants(path, overrides=None) -> [(label, Scenario)]
    simulate(scenario) -> xarray.Dataset
    write_netcdf(dataset, path), read_netcdf(path)
    System, Scenario, ScenarioError

The names are imported on first use, so that `import tethersim.cli` (and
`tethersim --help`) does not load xarray, scipy or pint.
"""
import importlib

_WHERE = {"read_netcdf": "results", "write_netcdf": "results", "Scenario": "scenario",
          "ScenarioError": "scenario", "load_scenario": "scenario", "load_variants": "scenario",
          "simulate": "simulation", "System": "system"}

__all__ = sorted(_WHERE)
__version__ = "0.1.0"


def __getattr__(name):
    if name in _WHERE:
        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_WHERE))
