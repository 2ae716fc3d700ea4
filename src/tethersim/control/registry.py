"""The control-law registry: every law tethersim can run, looked up by name.

One entry (LawEntry) per law holds all the rest of tethersim needs to know
about it: its name (``control.law`` in a scenario), its configuration schema
(the ``control.*`` keys it reads, with units, defaults and which are required;
how many gains it takes and their defaults), its mode, how to build its Python
form from the resolved configuration and the physical system, and its
compiled form. The scenario validates ``control.*`` against the entry
(scenario.py), ``build_control(scenario)`` builds the law from it, and the
compiled models run its compiled form (control/compiled.py). tethersim's own
laws ("none", "program", "rupp", "lyapunov", control/builtin.py) are
registered through the same ``register_law``. A law in a file of one's own is
named by its import path, ``control.law = "module:Name"``, and registered on
first use under that path (control/declared.py).

What an implementer of a law provides (the LawEntry fields):

1. ``name``: a new name, the value of ``control.law``.
2. ``mode``: "none" (the reel holds), "length_rate" (the law commands dl/dt,
   m/s) or "tension" (it commands the tension at the shuttle attachment point
   O, N).
3. ``law_class``: the Python form, a control.base.ControlLaw subclass with that
   name and mode (its rules are in control/base.py). Every model runs it on
   scipy's integrators, and the compiled integrator checks the compiled form
   against it before every integration, so it is the reference.
4. ``build(config, plant) -> ControlLaw``: the law from its resolved
   configuration (a LawConfig: every declared key, in SI, defaults applied)
   and the physical numbers (a Plant: the System, the tension scale length L,
   the initial length). Raise ValueError for numbers the law cannot run with.
5. ``keys``: the scenario keys it reads, as Key(name, dimension, default,
   required). Keys that are not fields of scenario.ControlConfig are the law's
   own: a scenario may set them under [control.parameters] (or directly under
   [control]) and they are converted to SI by their dimension; any other key is
   refused ("unknown key"). The common
   keys ``final_length``, ``reference_length`` and ``rate_filter`` are read by
   the models whatever the law; declare ``final_length`` if the law reads it.
6. ``gains`` and ``default_gains``: how many numbers ``control.gains`` must
   hold for the law, and the gains it runs with when none are given (None: the
   law takes no gains, and ``control.gains`` is ignored).
7. ``check(config, plant)`` (optional): rules across keys; raise ValueError
   with a one-line message naming the key.
8. ``compiled`` (optional): a CompiledForm, without which the law runs on
   scipy's DOP853 only. Its ``function`` is a numba function of the signature
   compiled.LAW_SIG, float64(float64[::1] state, float64[::1] params),
   returning what the mode commands (N or m/s) from the measured-state record
   (control/base.py: state[LENGTH], state[THETA_RATE], ...) and the law's
   numbers; it may be given as "module:attribute", imported when first
   compiled. ``pack(law)`` gives those numbers from a built law (at most
   compiled.N_PARAMS floats). ``reads`` names the record slots the function
   reads (base.STATE_NAMES); the compiled models fill at least those (t, l and
   l' always) and may leave the others nan. ``mirrors`` names the law_class
   methods the function reproduces: an instance whose class overrides any of
   them has no compiled form. The function must compute what the Python form
   computes, to round-off: compiled_problem refuses to integrate otherwise.
"""
from __future__ import annotations

import math
from typing import Any

from . import declared
from .base import ControlLaw
# the entry types and the table live in entries.py; they are named here too, where
# laws have always imported them from
from .entries import (MODES, CompiledForm, Key, LawConfig, LawEntry, Plant,  # noqa: F401
                      _LAWS, law_names, register_law, unregister_law)

# the keys of scenario.ControlConfig (parsed by the scenario itself); any other
# control.* key belongs to a law and is parsed here, by its entry's Key
CONFIG_FIELDS = ("law", "final_length", "length_rate", "time_constant", "gains", "ramp_time",
                 "reference_length", "rate_filter")


class UnknownLawError(ValueError):
    """control.law names no registered law."""


def law_entry(name: str) -> LawEntry:
    """The entry of a registered law, or of the law at an import path "module:Name"
    (imported on first use, control/declared.py); UnknownLawError (a ValueError)
    listing the known ones, or a one-line ValueError on a bad import path."""
    if declared.is_import_path(name):
        return declared.imported_entry(name)
    try:
        return _LAWS[name]
    except (KeyError, TypeError):
        raise UnknownLawError(f"unknown control law {name!r}; known laws: "
                              f"{', '.join(n for n in law_names() if ':' not in n)}, "
                              "or an import path 'module:Name'") from None


def entry_of(law) -> LawEntry | None:
    """The entry a built law belongs to (by its name and class), or None."""
    entry = _LAWS.get(getattr(law, "name", None))
    if entry is None or not isinstance(law, entry.law_class):
        return None
    return entry


# -- from a scenario to the law's numbers -------------------------------------------
def plant_of(scenario) -> Plant:
    return Plant(scenario.physical_system(), scenario.max_length, scenario.initial.length)


def resolve(scenario) -> tuple[LawEntry, LawConfig, Plant]:
    """The entry, the resolved configuration and the plant of a scenario's law.

    Raises ValueError with a one-line message naming the key: an unknown law, a key
    the law does not take, a missing required key, a wrong gain count, or what the
    entry's check refuses.
    """
    from ..units import parse_quantity

    c = scenario.control
    entry = law_entry(c.law)
    plant = plant_of(scenario)
    values: dict[str, Any] = {}
    own = [k.name for k in entry.keys if k.name not in CONFIG_FIELDS]
    # the law's own keys: under [control.parameters], or directly in [control]
    given = [(f"control.{k}", k, v) for k, v in (c.model_extra or {}).items()]
    given += [(f"control.parameters.{k}", k, v) for k, v in (c.parameters or {}).items()]
    for where, key, raw in given:
        spec = entry.key(key)
        if key in CONFIG_FIELDS and where.startswith("control.parameters."):
            raise ValueError(f"{where}: set control.{key} itself (read by the models too)")
        if spec is None:
            takes = (f" (the {entry.name} law's own keys: {', '.join(own)})" if own
                     else f" (the {entry.name} law takes none)")
            raise ValueError(f"{where}: unknown key{takes}")
        if key in values:
            raise ValueError(f"{where}: given twice (in [control] and [control.parameters])")
        try:
            if spec.sequence:
                if not isinstance(raw, (list, tuple)):
                    raise ValueError("expected a list")
                values[key] = tuple(parse_quantity(v, spec.dimension, key) for v in raw)
            else:
                values[key] = parse_quantity(raw, spec.dimension, key)
        except ValueError as err:
            raise ValueError(f"{where}: {err}") from None
    for spec in entry.keys:
        if spec.name in CONFIG_FIELDS:
            values[spec.name] = getattr(c, spec.name)
        values.setdefault(spec.name, None)
        if values[spec.name] is None:
            values[spec.name] = spec.default
    if entry.gains is not None:
        values["gains"] = tuple(c.gains) if c.gains is not None else tuple(entry.default_gains)
    config = LawConfig(entry.name, values)
    if entry.check is not None:
        entry.check(config, plant)
    for spec in entry.keys:
        if spec.required and values[spec.name] is None:
            section = "control" if spec.name in CONFIG_FIELDS else "control.parameters"
            raise ValueError(f"control.law = \"{c.law}\" needs {section}.{spec.name}")
    if entry.gains is not None and c.gains is not None and len(c.gains) != entry.gains:
        raise ValueError(f"control.gains: the {entry.name} law takes {entry.gains} gains, "
                         f"got {len(c.gains)}")
    if entry.gains is not None and not all(math.isfinite(g) for g in values["gains"]):
        raise ValueError("control.gains must be finite")
    return entry, config, plant


def build_law(scenario) -> ControlLaw:
    """The law a validated scenario asks for, built by its entry. A law that is not
    tethersim's own is checked at every call (control/guard.py)."""
    from .guard import guard
    entry, config, plant = resolve(scenario)
    if is_builtin(entry):
        law = entry.build(config, plant)
    else:
        try:
            law = entry.build(config, plant)
        except ValueError:
            raise
        except Exception as err:  # a law of one's own that cannot be built: one line
            lines = [ln for ln in str(err).splitlines() if ln.strip()] or [""]
            raise ValueError(f"control law {entry.name!r} cannot be built from its "
                             f"parameters: {type(err).__name__}: {lines[0]}") from None
        if not isinstance(law, ControlLaw):
            raise ValueError(f"control law {entry.name!r}: its build gave a "
                             f"{type(law).__name__}, not a ControlLaw")
    if law.mode != entry.mode:
        raise ValueError(f"control law {entry.name!r}: built a law of mode {law.mode!r}, "
                         f"its entry says {entry.mode!r}")
    if not is_builtin(entry):
        guard(law, entry.name)
    return law


def is_builtin(entry: LawEntry) -> bool:
    """tethersim's own laws (dispatched by id in the compiled kernels)."""
    return entry.compiled is not None and entry.compiled.builtin is not None
