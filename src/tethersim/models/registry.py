"""The model registry: one entry per model kind, read by the scenario and the simulation.

A model is one package under models/ (its equations, following models/base.py)
plus one `register_model(kind, builder, keys)` line below; `builder(setup, control)`
receives the resolved ModelSetup (models/setup.py) and the control law. `keys` names
the keys of the [model] table the model reads (their types, bounds and defaults are
fields of scenario.ModelConfig); a scenario that sets a key of another model is
refused (scenario.Scenario._check), and `kind` and `label` belong to every model.
"""
from __future__ import annotations

import importlib
import importlib.util
import inspect
from pathlib import Path
from typing import Callable

from .setup import ModelSetup

# kind -> "module:function" of its builder (imported on first use) or the function
_BUILDERS: dict[str, str | Callable] = {}
# kind -> the [model] keys it reads
_KEYS: dict[str, tuple[str, ...]] = {}
# kind -> the coordinates of its default compiled path (register_model)
_COORDINATES: dict[str, str] = {}
# kind -> the coordinates of a form with accelerations of the positions only, preferred
# where the model can offer it (register_model)
_SECOND_ORDER: dict[str, str] = {}
COMMON_KEYS = ("kind", "label")  # keys of every model


def register_model(kind: str, builder: str | Callable, keys: tuple[str, ...] = (),
                   coordinates: str = "native", second_order: str | None = None) -> None:
    """Register a model kind; `builder` is a function or its "module:function" path,
    `keys` the [model] keys it reads (besides COMMON_KEYS), `coordinates` those its
    compiled problem integrates in by default, `second_order` those of a form whose
    accelerations read the positions only, integrated by RKN12 (RKN4 at a loose rtol)
    wherever the model can offer it (models/base.py, rule 12)."""
    _BUILDERS[kind] = builder
    _KEYS[kind] = tuple(keys)
    _COORDINATES[kind] = coordinates
    if second_order is not None:
        _SECOND_ORDER[kind] = second_order


def default_coordinates(kind: str) -> str:
    """The coordinates a model of this kind is integrated in when run.method is unset."""
    return _COORDINATES.get(kind, "native")


def second_order_coordinates(kind: str) -> str | None:
    """The coordinates of the kind's form for y'' = f(t, y) (register_model), or None."""
    return _SECOND_ORDER.get(kind)


def model_kinds() -> tuple[str, ...]:
    return tuple(_BUILDERS)


def model_keys(kind: str) -> tuple[str, ...]:
    """The [model] keys a model of this kind reads, COMMON_KEYS included."""
    return COMMON_KEYS + _KEYS.get(kind, ())


def key_owners(key: str) -> tuple[str, ...]:
    """The kinds whose models read [model] key `key` (every kind for a common key)."""
    return tuple(kind for kind in _BUILDERS if key in model_keys(kind))


def model_folder(kind: str) -> Path | None:
    """The folder of a model's package (its compiled functions live there), found without
    importing it; None for an unknown kind."""
    b = _BUILDERS.get(kind)
    if b is None:
        return None
    if not isinstance(b, str):
        return Path(inspect.getfile(b)).parent
    module = b.split(":")[0]
    spec = importlib.util.find_spec(module.rsplit(".", 1)[0]) if "." in module else None
    if spec is None or not spec.submodule_search_locations:
        return None
    folder = Path(next(iter(spec.submodule_search_locations))) / module.rsplit(".", 1)[1]
    return folder if folder.is_dir() else folder.parent


def _builder(kind: str) -> Callable:
    if kind not in _BUILDERS:
        raise ValueError(f"model.kind: unknown model {kind!r} (known: {', '.join(_BUILDERS)})")
    b = _BUILDERS[kind]
    if isinstance(b, str):
        module, name = b.split(":")
        b = getattr(importlib.import_module(module), name)
    return b


def build_model(scenario, control):
    """The model a validated scenario asks for (model.kind), driven by `control`."""
    return _builder(scenario.model.kind)(ModelSetup.from_scenario(scenario), control)


# the bead chain is integrated in link vectors: its link coordinates' accuracy per
# tolerance at the cost of a Cartesian form (docs/integrators.md, "Link vectors"); a
# chain whose accelerations do not read its velocities (a fixed reel, no damping or
# velocity-reading forces, a circular orbit) in link vectors on inertial axes by RKN12 (RKN4 at a
# loose rtol), 2-3x fewer evaluations at equal error (docs/integrators.md, "RKN12")
register_model("bead", "tethersim.models.bead:build_bead_model",
               keys=("beads", "slack", "retrieval_method", "min_beads", "max_link_length"),
               coordinates="vectors", second_order="inertial")
register_model("galerkin", "tethersim.models.galerkin:build_galerkin_model",
               keys=("lateral_modes", "longitudinal_modes", "nonlinear", "quadrature_order",
                     "longitudinal_basis", "galerkin_departures"))
