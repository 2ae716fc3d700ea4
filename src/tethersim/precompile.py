"""Compile the default path's functions into numba's disk cache: `python -m tethersim.precompile`.

The package's build (setup.py) runs this in the build tree, so that the wheel carries
numba's cache files beside the sources (``__pycache__/*.nbi, *.nbc``) and the first
run after an install loads them instead of compiling. The cache is valid where it was
written: numba keys each entry on its version and on the CPU, and the stamp of
integrate/jit.py on the file's contents and the package's compiled sources (no path,
no time), so a copy installed elsewhere on the same machine loads it, and any other
machine or numba compiles again as it would without it. What is compiled: the
compiled loop, the default method's step (DOP853) and the problems of the models of
the package with the built-in laws: the bead chain in link vectors (its default,
DOP853-compiled-vectors), on inertial axes (its default at a fixed reel, RKN12-compiled
and RKN4-compiled), in link coordinates (DOP853-compiled) and in bead positions
(DOP853-compiled-cartesian), and the Galerkin model (DOP853-compiled); other methods
and user laws compile on their first run.
"""
from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

from .warmup import compiled_modules

DEFAULT_METHOD = "DOP853-compiled"
MODELS = ("bead", "galerkin")  # the package's models (models/<kind>/)
# the compiled methods whose functions the wheel carries, per model
METHODS = {"bead": ("RKN12-compiled", "RKN4-compiled", "DOP853-compiled-vectors", DEFAULT_METHOD,
                    "DOP853-compiled-cartesian"),
           "galerkin": (DEFAULT_METHOD,)}


def modules() -> list[str]:
    """The modules whose import compiles the precompiled paths of the package's models."""
    root = Path(__file__).parent
    out: list[str] = []
    for kind in MODELS:
        for method in METHODS[kind]:
            out += [m for m in compiled_modules(root / "models" / kind, method)
                    if m not in out]
    return out


# a small Fig. 5 (constant length) and Fig. 7 (Lyapunov retrieval) case: building their
# compiled problems checks them against the models, whose Python side compiles the few
# functions it calls (compiled on first call, without a signature)
_CASE = {"name": "precompile",
         "system": {"kind": "orbiting", "subsatellite_mass": "500 kg",
                    "tether_density": "8.35 kg/km", "axial_stiffness": "61645 N",
                    "altitude": "297 km"},
         "initial": {"length": "20 km", "amplitude": ["0.1 km", "0.001 km", "0.1 km"]},
         "run": {"duration": "0.01 orbit", "output_interval": "10 s", "rtol": 1e-8}}
_LAWS = ({"law": "none"},
         {"law": "lyapunov", "final_length": "1 km", "gains": [1.0, 2.0, 6.0],
          "ramp_time": "600 s"})


def check_models() -> None:
    """Build and check the package's models' compiled problems for the cases above."""
    from .control import build_control
    from .integrate.compiled import COMPILED_METHODS
    from .models import build_model
    from .scenario import scenario_from_dict
    for kind in MODELS:
        for law in _LAWS:
            model_table = {"kind": kind} | ({"beads": 4} if kind == "bead" else {})
            sc = scenario_from_dict(_CASE | {"model": model_table, "control": law})
            model = build_model(sc, build_control(sc))
            for method in METHODS[kind]:
                try:
                    model.compiled_problem(COMPILED_METHODS[method][0])
                except NotImplementedError:  # a form of some laws only (the inertial one)
                    pass


def main() -> int:
    start = time.process_time()
    for name in modules():
        importlib.import_module(f"{__package__}.{name}")
    try:  # (what the check compiles is small: without it the caches are still whole)
        check_models()
    except Exception as err:
        print(f"tethersim: the models' check functions not compiled ({type(err).__name__}: "
              f"{err})", file=sys.stderr)
    print(f"tethersim: compiled the default path's functions in "
          f"{time.process_time() - start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
