"""Results as labelled data: an xarray.Dataset of the observables, written as netCDF."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from .models.base import COMMON_OBSERVABLES

# per-model arrays: name -> (dimensions after time, units, long name)
ARRAY_OUTPUTS = {
    "bead_position": (("bead", "axis"), "m", "bead positions in LVLH (bead 0 = subsatellite)"),
    "bead_velocity": (("bead", "axis"), "m/s", "bead velocities relative to LVLH"),
    "bead_mass": (("bead",), "kg", "bead masses"),
    "link_rest_length": (("bead",), "m", "undeformed length of the link inboard of each bead"),
    "tether_position": (("point", "axis"), "m", "tether positions in LVLH at fixed material points"),
    "modal_A": (("lateral_mode",), "m", "modal coordinates of u"),
    "modal_B": (("longitudinal_mode",), "m", "modal coordinates of v"),
    "modal_C": (("lateral_mode",), "m", "modal coordinates of w"),
}
SCALAR_EXTRA = {
    "n_beads": ("1", "number of beads"),
    "jacobi": ("J", "Jacobi integral of the rotating frame (nan when not an invariant)"),
}


def _stack(rows, dims):
    """Stack per-time arrays, padding the first axis with nan where N varies."""
    first = max(rows, key=lambda a: np.shape(a)[0])
    shape = (len(rows),) + np.shape(first)
    out = np.full(shape, np.nan)
    for i, a in enumerate(rows):
        a = np.asarray(a, float)
        out[(i,) + tuple(slice(0, s) for s in a.shape)] = a
    return out, ("time",) + dims


def build_dataset(samples, events, scenario, model, control, attrs) -> xr.Dataset:
    time = np.array([s["time"] for s in samples], float)
    omega = model.system.omega
    data = {"orbits": (("time",), time * omega / (2 * np.pi))}
    for name in list(COMMON_OBSERVABLES) + list(SCALAR_EXTRA):
        if samples and name in samples[0] and name != "orbits":
            data[name] = (("time",), np.array([s[name] for s in samples], float))
    for name, (dims, _, _) in ARRAY_OUTPUTS.items():
        if samples and name in samples[0]:
            values, full_dims = _stack([s[name] for s in samples], dims)
            data[name] = (full_dims, values)
    coords = {"time": ("time", time, {"units": "s", "long_name": "time"})}
    if any("axis" in d[0] for d in data.values()):
        coords["axis"] = ("axis", np.array(["X", "Y", "Z"]))
    ds = xr.Dataset(data, coords=coords)
    for name in ds.data_vars:
        units, long_name = (COMMON_OBSERVABLES.get(name) or SCALAR_EXTRA.get(name)
                            or ARRAY_OUTPUTS[name][1:])
        ds[name].attrs.update(units=units, long_name=long_name)
    ev_t = np.array([e["time"] for e in events], float)
    ds = ds.assign_coords(event=("event", np.arange(len(events))))
    ds["event_time"] = ("event", ev_t, {"units": "s"})
    ds["event_kind"] = ("event", np.array([str(e["event"]) for e in events], dtype=str))
    for key in ("n_before", "n_after", "bead"):
        ds[f"event_{key}"] = ("event", np.array([e.get(key, -1) for e in events], int))
    # what a change of topology does to the kinetic energy, momentum and length
    for key, units in (("delta_kinetic", "J"), ("delta_momentum", "kg m/s"), ("delta_length", "m")):
        ds[f"event_{key}"] = ("event", np.array([e.get(key, np.nan) for e in events], float),
                              {"units": units})
    sysm = model.system
    ds.attrs.update({
        "title": f"tethersim: {scenario.name}",
        "scenario_name": scenario.name,
        "scenario": scenario.source,
        "system_kind": sysm.kind,
        "orbital_rate_rad_s": omega,
        "max_length_m": scenario.max_length,
        "tension_scale_N": sysm.tension_scale(scenario.max_length),
        "frame": "LVLH: X orbit normal, Y toward Earth centre, Z = X x Y",
    })
    ds.attrs.update(model.describe())
    if scenario.model.label:
        ds.attrs["model_label"] = scenario.model.label
    ds.attrs.update(control.describe())
    ds.attrs.update({k: v for k, v in attrs.items() if v is not None})
    return ds


def write_netcdf(ds: xr.Dataset, path) -> Path:
    """Write atomically: a half-written file never stands under the final name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".nc.part", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="h5netcdf")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def read_netcdf(path) -> xr.Dataset:
    return xr.load_dataset(path, engine="h5netcdf")
