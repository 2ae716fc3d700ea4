"""The compiled path's first run: whether it will compile, and the time it takes.

numba compiles the compiled path's functions (the step loop, the method's step, the
model's problem) on the first run and loads them from its disk cache afterwards
(integrate/compile_cache.py). The command line says so before a run that will
compile; simulate() reports the time spent compiling or loading them as
`compile_time_s`, part of `wall_time_s`.
"""
from __future__ import annotations

import importlib
from pathlib import Path

def will_compile(scenario) -> bool:
    """True when the run of `scenario` will compile rather than load its compiled path:
    the modules of compiled_modules, with what they import (a scipy method compiles
    none of it)."""
    from .integrate.compile_cache import cold
    from .integrate.compiled import dop853_method, second_order_method
    from .models.registry import default_coordinates, model_folder, second_order_coordinates
    # (the default when it can: simulation.integration_method)
    kind = scenario.model.kind
    method = scenario.run.method or dop853_method(default_coordinates(kind))
    modules = compiled_modules(model_folder(kind), method)
    second = second_order_coordinates(kind)
    if scenario.run.method is None and second is not None:  # RKN12 / RKN4, where it can
        modules += compiled_modules(model_folder(kind),
                                    second_order_method(second, scenario.run.rtol))
    return bool(modules) and cold(Path(__file__).parent, modules)


def compiled_modules(folder: Path | None, method: str) -> list[str]:
    """The package's modules (dotted, relative to the package) whose import compiles the
    compiled path of `method` for the model whose package is `folder`: the compiled
    loop, the method's step and the model's problem (models/<kind>/problem.py, and
    problem_<coordinates>.py when the model keeps each form's entry points apart;
    docs/architecture.md). Empty for a scipy method; the model's part only for a model
    inside the package."""
    from .integrate.compiled import COMPILED_METHODS
    if method not in COMPILED_METHODS:
        return []
    root = Path(__file__).parent
    coordinates, step = COMPILED_METHODS[method]
    modules = ["integrate.loop", "integrate.dense_linalg", f"integrate.{step}"]
    if folder is not None and root in folder.parents:
        package = folder.relative_to(root).parts
        modules.append(".".join(package + ("problem",)))
        # a model may keep each form's entry points apart (compiled when first imported)
        form = f"problem_{coordinates}"
        if (folder / f"{form}.py").is_file():
            modules.append(".".join(package + (form,)))
    return modules


def warm_up(model, method: str, explicit: bool) -> None:
    """Compile (or load) what the run's compiled method needs before it starts: the
    step loop and the method's step, and, when run.method named it (otherwise
    integration_method has built it), the model's problem once."""
    from .integrate.compiled import COMPILED_METHODS
    if method not in COMPILED_METHODS:
        return
    coordinates, module = COMPILED_METHODS[method]
    importlib.import_module("tethersim.integrate.loop")
    importlib.import_module(f"tethersim.integrate.{module}")
    if explicit:
        model.compiled_problem(coordinates)
