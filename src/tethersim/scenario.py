"""Scenario files: TOML with physical units, validated, converted to SI once.

A scenario has five tables: [system], [model], [initial], [control], [run].
Every quantity may be written with the units the paper uses ("20 km",
"8.35 kg/km", "0.2 orbit"); inside tethersim everything is SI.
"""
from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, ValidationError,
                      model_validator)

from .environment.registry import force_config_type
from .system import System, static_tension
from .units import parse_duration, parse_quantity


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the key."""


def _q(dimension: str):
    return BeforeValidator(lambda v: parse_quantity(v, dimension))


Length = Annotated[float, _q("[length]")]
Mass = Annotated[float, _q("[mass]")]
Density = Annotated[float, _q("[mass]/[length]")]
Force = Annotated[float, _q("[mass]*[length]/[time]**2")]
Speed = Annotated[float, _q("[length]/[time]")]
Accel = Annotated[float, _q("[length]/[time]**2")]
Time = Annotated[float, _q("[time]")]
Angle = Annotated[float, _q("[angle]")]
Rate = Annotated[float, _q("1/[time]")]
Number = Annotated[float, _q("")]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SystemConfig(_Section):
    kind: Literal["orbiting", "simplified"] = "orbiting"
    subsatellite_mass: Mass = Field(500.0, gt=0)
    tether_density: Density = Field(8.35e-3, gt=0)
    axial_stiffness: Force = Field(61645.0, gt=0)
    altitude: Length = Field(297e3, gt=0)
    # simplified system: uniform gravity; when absent it is chosen so that the static
    # tension at the shuttle equals the orbiting system's at `reference_length`
    gravity: Accel | None = Field(None, gt=0)
    reference_length: Length = Field(20e3, gt=0)


class ModelConfig(_Section):
    kind: Literal["bead", "galerkin"] = "bead"
    beads: int = Field(40, gt=0)
    slack: bool = False
    retrieval_method: Literal["anchor", "variable_mass"] = "anchor"
    lateral_modes: int = Field(3, ge=1, le=12)
    longitudinal_modes: int = Field(3, ge=1, le=12)
    nonlinear: bool = True
    quadrature_order: int = Field(0, ge=0)  # 0: chosen from the number of modes
    label: str | None = None


class InitialConfig(_Section):
    length: Length = Field(20e3, gt=0)
    amplitude: tuple[Length, Length, Length] = (0.0, 0.0, 0.0)
    theta: Angle = 0.0
    phi: Angle = 0.0
    theta_rate: Rate = 0.0
    phi_rate: Rate = 0.0
    length_rate: Speed = 0.0
    state: Literal["paper", "equilibrium"] = "paper"


class ControlConfig(_Section):
    law: Literal["none", "program", "rupp", "lyapunov"] = "none"
    final_length: Length | None = Field(None, gt=0)
    length_rate: Speed | None = None
    time_constant: Time | None = Field(None, gt=0)
    gains: tuple[Number, ...] | None = None
    ramp_time: Time = Field(600.0, ge=0)
    reference_length: Length | None = Field(None, gt=0)
    # tension laws: the reel rate they see lags the raw rate by this time constant
    rate_filter: Time = Field(2.0, gt=0)


class RunConfig(_Section):
    duration: Any = "1 orbit"
    output_interval: Any = "10 s"
    rtol: float = Field(1e-8, gt=0, lt=1)
    atol: float | None = Field(None, gt=0)
    # None: the model's fastest exact path (simulation.integration_method)
    method: Literal["DOP853", "RK45", "Radau", "LSODA", "BDF", "DOP853-compiled",
                    "DOP853-compiled-cartesian", "RODAS4-compiled-cartesian"] | None = None
    stop_at_final_length: bool = False


class EnvironmentConfig(_Section):
    # forces added to the system's environment, each a table of a kind registered in
    # tethersim.environment.FORCES (its schema, with units)
    forces: tuple[force_config_type(), ...] = ()


class Scenario(_Section):
    name: str = "scenario"
    description: str = ""
    system: SystemConfig = SystemConfig()
    model: ModelConfig = ModelConfig()
    initial: InitialConfig = InitialConfig()
    control: ControlConfig = ControlConfig()
    run: RunConfig = RunConfig()
    environment: EnvironmentConfig = EnvironmentConfig()
    source: str = ""  # the TOML text (with overrides) the scenario was read from

    @model_validator(mode="after")
    def _check(self):
        sysm = self.physical_system()
        for key in ("duration", "output_interval"):
            value = parse_duration(getattr(self.run, key), sysm.omega)
            if value <= 0:
                raise ValueError(f"run.{key} must be positive, got {getattr(self.run, key)!r}")
        c = self.control
        if c.final_length is not None and c.law in ("rupp", "lyapunov"):
            if c.final_length >= self.initial.length:
                raise ValueError(
                    f"control.final_length ({c.final_length:g} m) must be below "
                    f"initial.length ({self.initial.length:g} m) for a retrieval")
        if c.law == "program" and c.length_rate is None and c.time_constant is None:
            raise ValueError("control.law = \"program\" needs control.length_rate or control.time_constant")
        if c.law == "program" and c.time_constant is not None and c.final_length is None:
            raise ValueError("control.time_constant needs control.final_length")
        if c.law in ("rupp", "lyapunov") and c.final_length is None:
            raise ValueError(f"control.law = \"{c.law}\" needs control.final_length")
        if (self.run.method or "").endswith("-cartesian") and self.model.kind != "bead":
            raise ValueError(f"run.method = \"{self.run.method}\" integrates bead positions; "
                             f"model.kind = \"{self.model.kind}\" needs another method")
        if c.gains is not None and c.law in ("rupp", "lyapunov"):
            need = 2 if c.law == "rupp" else 3
            if len(c.gains) != need:
                raise ValueError(f"control.gains: the {c.law} law takes {need} gains, got {len(c.gains)}")
        return self

    # -- derived values in SI ----------------------------------------------------
    def physical_system(self) -> System:
        s = self.system
        gravity = 0.0
        if s.kind == "simplified":
            gravity = s.gravity or simplified_gravity(s)
        return System(s.subsatellite_mass, s.tether_density, s.axial_stiffness, s.altitude,
                      s.kind, gravity)

    @property
    def duration(self) -> float:
        return parse_duration(self.run.duration, self.physical_system().omega)

    @property
    def output_interval(self) -> float:
        return parse_duration(self.run.output_interval, self.physical_system().omega)

    @property
    def max_length(self) -> float:
        """L: the largest tether length of the scenario (the tension scale)."""
        c = self.control
        lengths = [self.initial.length]
        if c.reference_length:
            lengths.append(c.reference_length)
        if c.final_length:
            lengths.append(c.final_length)
        return max(lengths)


def simplified_gravity(s: SystemConfig) -> float:
    """g such that (m + rho l_ref) g equals the orbiting static tension at l_ref."""
    orbiting = System(s.subsatellite_mass, s.tether_density, s.axial_stiffness, s.altitude)
    t0 = float(static_tension(orbiting, 0.0, s.reference_length))
    return t0 / (s.subsatellite_mass + s.tether_density * s.reference_length)


# -- reading -------------------------------------------------------------------------
def _set_path(data: dict, dotted: str, value):
    if dotted == "name":
        data["name"] = value
        return
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        node = node.setdefault(k, {})
        if not isinstance(node, dict):
            raise ScenarioError(f"{dotted}: '{k}' is not a table")
    node[keys[-1]] = value


def parse_override(text: str) -> tuple[str, Any]:
    """'model.beads=40' -> ('model.beads', 40); the value is a TOML value.

    A bare word that is not valid TOML is taken as a string, so
    `--set run.duration=0.2orbit` need not be quoted twice.
    """
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected key=value")
    key, raw = text.split("=", 1)
    key, raw = key.strip(), raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def _format_error(err: ValidationError) -> str:
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"])
    msg = e["msg"].removeprefix("Value error, ")
    if e["type"] == "extra_forbidden":
        msg = "unknown key"
    return f"{loc}: {msg}" if loc else msg


def scenario_from_dict(data: dict, source: str = "") -> Scenario:
    data = copy.deepcopy(data)
    data.setdefault("source", source)
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(_format_error(err)) from None


def _read(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML ({err})") from None
    data.setdefault("name", path.stem)
    return data


def _build(data: dict, overrides: dict | None) -> Scenario:
    data = copy.deepcopy(data)
    for key, value in (overrides or {}).items():
        _set_path(data, key, value)
    _check_finite(data)
    return scenario_from_dict(data, source=_dump(data))


def load_scenario(path, overrides: dict | None = None, variant: str | None = None) -> Scenario:
    """Read, override and validate a scenario file. Raises ScenarioError.

    A file may list model variants (``[[variants]]`` tables, each a ``label`` and
    dotted keys to override); ``variant`` picks one by label, otherwise the base
    scenario (without any variant) is returned.
    """
    data = _read(path)
    variants = data.pop("variants", [])
    if variant is None:
        return _build(data, overrides)
    for label, changes in _variant_overrides(variants):
        if label == variant:
            return _build(data, changes | {"name": f"{data['name']}-{slug(label)}"}
                          | (overrides or {}))
    labels = ", ".join(repr(lb) for lb, _ in _variant_overrides(variants)) or "none"
    raise ScenarioError(f"variant {variant!r} not in {path} (variants: {labels})")


def load_variants(path, overrides: dict | None = None) -> list[tuple[str | None, Scenario]]:
    """Every variant of a scenario file as (label, scenario); [(None, base)] if none.

    Command-line overrides apply on top of each variant's own.
    """
    data = _read(path)
    variants = data.pop("variants", [])
    if not variants:
        return [(None, _build(data, overrides))]
    out = []
    for label, changes in _variant_overrides(variants):
        name = f"{data['name']}-{slug(label)}"
        out.append((label, _build(data, changes | {"name": name} | (overrides or {}))))
    return out


def _variant_overrides(variants) -> list[tuple[str, dict]]:
    if not isinstance(variants, list):
        raise ScenarioError("variants: expected [[variants]] tables")
    out = []
    for i, v in enumerate(variants):
        if not isinstance(v, dict) or "label" not in v:
            raise ScenarioError(f"variants[{i}]: each variant needs a label")
        changes = {}
        for key, value in v.items():
            if key == "label":
                continue
            if isinstance(value, dict):  # nested tables: [variants.model] kind = ...
                for sub, val in _flatten(value, key):
                    changes[sub] = val
            else:
                changes[key] = value
        changes["model.label"] = v["label"]
        out.append((str(v["label"]), changes))
    return out


def _flatten(d: dict, prefix: str):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _flatten(v, f"{prefix}.{k}")
        else:
            yield f"{prefix}.{k}", v


def slug(label: str) -> str:
    """'Nonlinear Galerkin (3, 3)' -> 'nonlinear-galerkin-3-3'."""
    import re
    return re.sub(r"[^a-z0-9]+", "-", label.lower()).strip("-")


def _check_finite(data, prefix=""):
    for k, v in data.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            _check_finite(v, key + ".")
        elif isinstance(v, float) and not math.isfinite(v):
            raise ScenarioError(f"{key}: {v} is not a finite number")
        elif isinstance(v, list):
            for item in v:
                if isinstance(item, float) and not math.isfinite(item):
                    raise ScenarioError(f"{key}: {item} is not a finite number")


def _dump(data: dict) -> str:
    import tomli_w
    return tomli_w.dumps({k: v for k, v in data.items() if k != "source"})
