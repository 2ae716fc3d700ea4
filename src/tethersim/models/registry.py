"""The model registry: one entry per model kind, read by the scenario and the simulation.

A model is one package under models/ (its equations, following models/base.py)
plus one `register_model(kind, builder)` line below; `builder(setup, control)`
receives the resolved ModelSetup (models/setup.py) and the control law.
"""
from __future__ import annotations

import importlib
from typing import Callable

from .setup import ModelSetup

# kind -> "module:function" of its builder (imported on first use) or the function
_BUILDERS: dict[str, str | Callable] = {}


def register_model(kind: str, builder: str | Callable) -> None:
    """Register a model kind; `builder` is a function or its "module:function" path."""
    _BUILDERS[kind] = builder


def model_kinds() -> tuple[str, ...]:
    return tuple(_BUILDERS)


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


register_model("bead", "tethersim.models.bead:build_bead_model")
register_model("galerkin", "tethersim.models.galerkin:build_galerkin_model")
