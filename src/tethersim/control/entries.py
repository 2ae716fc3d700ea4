"""The law table: what an entry of the control-law registry holds, and the registered
entries (the rules of each field are in control/registry.py's module doc).

Kept apart from registry.py so that control/declared.py (laws named by import path),
which registry.law_entry calls, can build and register entries without importing the
registry back.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from .base import STATE_NAMES, ControlLaw

MODES = ("none", "length_rate", "tension")


@dataclass(frozen=True)
class Key:
    """One ``control.<name>`` key a law reads.

    dimension: a pint dimensionality ("[length]", "[length]/[time]", "[time]", "[angle]",
    "[mass]*[length]/[time]**2" for a force; "" for a plain number), as in
    units.parse_quantity. default: the SI value when the key is absent (None:
    absent). required: a scenario must set it. sequence: the key is a list of such
    quantities (a tuple of SI values).
    """

    name: str
    dimension: str = ""
    default: Any = None
    required: bool = False
    doc: str = ""
    sequence: bool = False


@dataclass(frozen=True)
class LawConfig:
    """A law's resolved configuration: every key its entry declares, in SI.

    Read as ``config.final_length`` or ``config["final_length"]``; a key absent
    from the scenario and without a default is None. ``gains`` is set for a law
    that takes gains (the scenario's, else the entry's defaults).
    """

    law: str
    values: Mapping[str, Any]

    def __getattr__(self, key):
        try:
            return self.__dict__["values"][key]
        except KeyError:
            raise AttributeError(key) from None

    def __getitem__(self, key):
        return self.values[key]


@dataclass(frozen=True)
class Plant:
    """The physical numbers a law is built for: the system (mass, density, Omega,
    gravity, ...), the scenario's largest length L (the unit m Omega^2 L of the
    nondimensional tension) and the initial length."""

    system: Any  # tethersim.system.System
    max_length: float
    initial_length: float


@dataclass(frozen=True)
class CompiledForm:
    """A law's compiled form (module doc, rule 8)."""

    function: Any  # numba function of compiled.LAW_SIG, or "module:attribute"
    pack: Callable[[ControlLaw], Sequence[float]]
    reads: tuple[str, ...] = STATE_NAMES
    mirrors: tuple[str, ...] = ()  # default: the mode's method
    builtin: int | None = None  # tethersim's own laws: the compiled kernels' own dispatch id

    def __post_init__(self):
        unknown = set(self.reads) - set(STATE_NAMES)
        if unknown:
            raise ValueError(f"CompiledForm.reads: unknown slots {sorted(unknown)} "
                             f"(the record has {', '.join(STATE_NAMES)})")


@dataclass(frozen=True)
class LawEntry:
    """Everything tethersim needs to know about one control law (module doc: the rules)."""

    name: str
    mode: str
    law_class: type
    build: Callable[[LawConfig, Plant], ControlLaw]
    keys: tuple[Key, ...] = ()
    gains: int | None = None
    default_gains: tuple[float, ...] | None = None
    check: Callable[[LawConfig, Plant], None] | None = None
    compiled: CompiledForm | None = None
    doc: str = ""
    _key_names: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("LawEntry.name must be a non-empty string")
        if self.mode not in MODES:
            raise ValueError(f"LawEntry {self.name!r}: mode must be one of {MODES}, "
                             f"got {self.mode!r}")
        if not (isinstance(self.law_class, type) and issubclass(self.law_class, ControlLaw)):
            raise TypeError(f"LawEntry {self.name!r}: law_class must be a ControlLaw subclass")
        if self.gains is not None and (self.default_gains is None
                                       or len(self.default_gains) != self.gains):
            raise ValueError(f"LawEntry {self.name!r}: default_gains must hold {self.gains} "
                             "gains")
        names = tuple(k.name for k in self.keys)
        if len(set(names)) != len(names) or {"law", "gains", "parameters"} & set(names):
            raise ValueError(f"LawEntry {self.name!r}: keys must be distinct and not 'law', "
                             "'gains' (use LawEntry.gains) or 'parameters'")
        object.__setattr__(self, "_key_names", names)

    def key(self, name: str) -> Key | None:
        return next((k for k in self.keys if k.name == name), None)


_LAWS: dict[str, LawEntry] = {}


def register_law(entry: LawEntry, replace: bool = False) -> LawEntry:
    """Add a law to the registry; returns the entry. A name already registered is
    refused (ValueError) unless replace=True."""
    if not isinstance(entry, LawEntry):
        raise TypeError(f"register_law takes a LawEntry, got {type(entry).__name__}")
    if entry.name in _LAWS and not replace:
        raise ValueError(f"control law {entry.name!r} is already registered")
    _LAWS[entry.name] = entry
    return entry


def unregister_law(name: str) -> None:
    """Remove a law (tests, interactive work); unknown names are ignored."""
    _LAWS.pop(name, None)


def law_names() -> tuple[str, ...]:
    """The registered laws, in order of registration."""
    return tuple(_LAWS)
