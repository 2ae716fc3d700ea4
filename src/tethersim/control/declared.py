"""Laws named by import path: ``control.law = "package.module:Name"``.

The module is imported from sys.path, and first from the folder of the scenario
file that names it (so a ``mylaw.py`` next to the TOML works); ``Name`` is
either

- a ControlLaw subclass that declares its schema (the short form, below), or
- a LawEntry (control/registry.py: the full form, for what the short form does
  not say, e.g. rules across keys); it is registered under its own name.

The short form, everything a law of one's own declares:

    class Brake(ControlLaw):
        mode = "tension"                           # or "length_rate"
        parameters = {"final_length": "m",         # unit only: required
                      "bias": ("kN", 0.0)}         # (unit, default in that unit)
        default_gains = (1.0, 2.0)                 # optional: takes control.gains
        compiled = brake                           # optional: numba fn of LAW_SIG
        reads = ("length", "length_rate")          # optional: the record slots read

        def __init__(self, config, plant): ...     # config: parameters in SI
        def pack(self): return (...)               # the numbers `compiled` gets
        def tension(self, inp): ...                # the Python form

Each parameter's unit gives its dimension: a scenario may write it in any unit
of that dimension, under [control.parameters]; it reaches the law in SI.
``final_length`` (and the other keys of [control] the models read,
registry.CONFIG_FIELDS) are read from [control] itself. The law is built as
``Name(config, plant)`` (registry.LawConfig, registry.Plant); it is named by
its import path. Everything wrong with the path or the declaration is a
ValueError of one line (the scenario's "control.law: ..." error).
"""
from __future__ import annotations

import contextlib
import contextvars
import importlib
import sys
from pathlib import Path

from .base import STATE_NAMES, ControlLaw
from .entries import _LAWS, MODES, CompiledForm, Key, LawEntry, register_law

# the folders to look in first: the scenario file's being read (scenario.load_scenario),
# and any a caller adds around it; innermost first
_FOLDERS: contextvars.ContextVar[tuple[Path, ...]] = contextvars.ContextVar("law_folders",
                                                                           default=())
_IMPORTED: dict[str, LawEntry] = {}  # import path -> its entry, once per process
_SOURCES: dict[str, tuple[str, str]] = {}  # import path -> (file, sha256) at import


@contextlib.contextmanager
def scenario_folder(folder):
    """Laws named while this is active are looked for in `folder` first (then in the
    folders of enclosing calls, then on sys.path)."""
    token = _FOLDERS.set((Path(folder).resolve(),) + _FOLDERS.get())
    try:
        yield
    finally:
        _FOLDERS.reset(token)


def is_import_path(name) -> bool:
    return isinstance(name, str) and ":" in name


def imported_entry(path: str) -> LawEntry:
    """The entry of the law at "module:Name" (imported on first use); ValueError
    of one line otherwise."""
    if path in _IMPORTED:
        return _IMPORTED[path]
    module_name, _, attr = path.partition(":")
    if not module_name or not attr or not all(p.isidentifier() for p in module_name.split(".")) \
            or not all(p.isidentifier() for p in attr.split(".")):
        raise ValueError(f"{path!r} is not an import path of the form 'package.module:Name'")
    module = _import(module_name)
    target = module
    for part in attr.split("."):
        if not hasattr(target, part):
            raise ValueError(f"module {module_name!r} ({_file_of(module)}) has no {attr!r}")
        target = getattr(target, part)
    entry = as_entry(target, path)
    _IMPORTED[path] = entry
    _SOURCES[path] = _source_of(module)
    return entry


def imported_path_of(entry: LawEntry) -> str | None:
    """The import path an entry was taken from, if it was."""
    return next((p for p, e in _IMPORTED.items() if e is entry), None)


def imported_source(path: str) -> tuple[str, str] | None:
    """(file, SHA-256 of its bytes) of the module a path was imported from, read when it
    was imported (the code that runs), or None."""
    return _SOURCES.get(path)


def import_root(path: str) -> Path | None:
    """The folder a law named by import path ("pkg.mod:Name") was imported from (the
    sys.path entry its top package sits in), or None when it was not imported here:
    what a run resumed in another process needs to find it again."""
    known = imported_source(path)
    if known is None:
        return None
    module = path.split(":")[0]
    file = Path(known[0])
    depth = module.count(".") + (file.name == "__init__.py")
    return file.parents[depth]


def _source_of(module) -> tuple[str, str] | None:
    import hashlib
    file = getattr(module, "__file__", None)
    if not file or not Path(file).is_file():
        return None
    return file, hashlib.sha256(Path(file).read_bytes()).hexdigest()


def _import(module_name: str):
    folders = [str(f) for f in _FOLDERS.get()]
    added = [f for f in dict.fromkeys(folders) if f not in sys.path]
    sys.path[:0] = added
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name and module_name.startswith(err.name):
            where = ", ".join(folders + ["sys.path"])
            raise ValueError(f"no module {module_name!r} (looked in {where})") from None
        raise ValueError(f"cannot import {module_name!r}: {err}") from None
    except SyntaxError as err:
        raise ValueError(f"cannot import {module_name!r}: syntax error in "
                         f"{err.filename}, line {err.lineno}: {err.msg}") from None
    except Exception as err:  # anything the user's module raises on import
        raise ValueError(f"cannot import {module_name!r}: {type(err).__name__}: "
                         f"{_first_line(err)}") from None
    finally:
        for folder in added:
            with contextlib.suppress(ValueError):
                sys.path.remove(folder)


def as_entry(target, path: str) -> LawEntry:
    """A LawEntry for the object an import path names."""
    if isinstance(target, LawEntry):
        if _LAWS.get(target.name) is not target:
            register_law(target, replace=target.name not in _LAWS)
        return target
    if isinstance(target, type) and issubclass(target, ControlLaw):
        return register_law(entry_from_class(target, path), replace=True)
    raise ValueError(f"{path!r} is not a control law: expected a ControlLaw subclass or a "
                     f"LawEntry, got {_kind_of(target)}")


def entry_from_class(cls, name: str) -> LawEntry:
    """The LawEntry of a ControlLaw subclass in the short form (module doc)."""
    label = f"{name!r}"
    mode = getattr(cls, "mode", None)
    if mode not in MODES:
        raise ValueError(f"{label}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    method = {"tension": "tension", "length_rate": "length_rate"}.get(mode)
    if method and getattr(cls, method) is getattr(ControlLaw, method):
        raise ValueError(f"{label}: mode {mode!r} needs a method {method}(self, inp)")
    keys = tuple(_key(label, k, spec) for k, spec in _parameters(cls, label).items())
    gains = getattr(cls, "default_gains", None)
    if gains is not None:
        try:
            gains = tuple(float(g) for g in gains)
        except (TypeError, ValueError):
            raise ValueError(f"{label}: default_gains must be a sequence of numbers") from None
    compiled = _compiled_form(cls, label)

    def build(config, plant):
        law = cls(config, plant)
        law.name = name  # looked up by name: the entry is registered under the path
        if config.values.get("final_length") is not None and law.final_length is None:
            law.final_length = config.final_length
        return law

    return LawEntry(name, mode, cls, build, keys=keys,
                    gains=None if gains is None else len(gains), default_gains=gains,
                    compiled=compiled, doc=(cls.__doc__ or "").strip().split("\n")[0])


def _parameters(cls, label) -> dict:
    params = getattr(cls, "parameters", {}) or {}
    if not isinstance(params, dict) or not all(isinstance(k, str) for k in params):
        raise ValueError(f"{label}: parameters must be a dict of name -> unit or "
                         "(unit, default)")
    return params


def _key(label, name, spec) -> Key:
    """Key from "unit" (required) or ("unit", default) (default given in that unit)."""
    from ..units import registry
    if isinstance(spec, str):
        unit, default = spec, None
    elif isinstance(spec, (tuple, list)) and len(spec) == 2:
        unit, default = spec
    else:
        unit = default = None
    if not isinstance(unit, str):
        raise ValueError(f"{label}: parameters[{name!r}] must be a unit or (unit, default)")
    ureg = registry()
    try:
        q = ureg.Quantity(1.0, unit or "dimensionless")
    except Exception:
        raise ValueError(f"{label}: parameters[{name!r}]: unknown unit {unit!r}") from None
    dimension = dimension_of(q)
    si = None
    if default is not None:
        if isinstance(default, bool) or not isinstance(default, (int, float)):
            raise ValueError(f"{label}: parameters[{name!r}]: the default must be a number "
                             f"(in {unit or 'no unit'})")
        d = ureg.Quantity(float(default), unit or "dimensionless")
        si = float(d.to("radian").magnitude if dimension == "[angle]"
                   else d.to_base_units().magnitude)
    return Key(name, dimension, si, required=default is None, doc=unit)


def dimension_of(q) -> str:
    """The dimension string units.parse_quantity reads, for a pint quantity."""
    from ..units import KINDS
    if q.dimensionless:
        angular = str(q.units) in ("radian", "degree", "arcminute", "arcsecond")
        return "[angle]" if angular else ""
    for dim in KINDS:
        if dim and dim != "[angle]" and q.check(dim):
            return dim
    return str(q.dimensionality)


def _compiled_form(cls, label) -> CompiledForm | None:
    fn = getattr(cls, "compiled", None)
    if fn is None:
        return None
    reads = tuple(getattr(cls, "reads", STATE_NAMES))
    unknown = set(reads) - set(STATE_NAMES)
    if unknown:
        raise ValueError(f"{label}: reads names unknown slots {sorted(unknown)} (the record "
                         f"has {', '.join(STATE_NAMES)})")
    if not callable(getattr(cls, "pack", None)):
        raise ValueError(f"{label}: a compiled form needs a method pack(self) giving its "
                         "numbers")
    from .law_function import law_function
    try:  # compiled now: a form that does not compile is refused when the law is named
        law_function(fn)
    except Exception as err:
        raise ValueError(f"{label}: its compiled form does not compile as "
                         f"float64(float64[::1], float64[::1]): {type(err).__name__}: "
                         f"{_first_line(err)}") from None
    return CompiledForm(fn, lambda law: law.pack(), reads=reads)


def _first_line(err) -> str:
    lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
    return lines[0] if lines else ""


def _kind_of(target) -> str:
    if isinstance(target, type):
        return f"the class {target.__name__}"
    return f"a {type(target).__name__}"


def _file_of(module) -> str:
    return getattr(module, "__file__", None) or "built-in"
