"""Scenario files: TOML with physical units, validated, converted to SI once.

A scenario has five tables: [system], [model], [initial], [control], [run].
Every quantity may be written with the units the paper uses ("20 km",
"8.35 kg/km", "0.2 orbit"); inside tethersim everything is SI.
"""
from __future__ import annotations

import copy
import math
from dataclasses import replace
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field,
                      PlainSerializer, ValidationError, field_validator, model_serializer,
                      model_validator)

from .control import registry as law_registry
from .environment.registry import force_config_type, force_from_config, without_kind_tags
from .scenario_limits import check_limits
from .system import System, damping_from_ratio, static_tension
from .units import parse_duration, parse_quantity


class ScenarioError(ValueError):
    """A scenario that cannot be run; the message is one line naming the key."""


def _registered_model(kind: str) -> str:
    """model.kind names a registered model (models/registry.py)."""
    from .models.registry import model_kinds
    if kind not in model_kinds():
        raise ValueError(f"unknown model {kind!r} (known: {', '.join(model_kinds())})")
    return kind


def _q(dimension: str, si_unit: str = ""):
    """A quantity field: read with units (units.parse_quantity), held in SI, and written
    back (model_dump) with its SI unit, so that a dumped scenario validates again."""
    if not si_unit:
        return (BeforeValidator(lambda v: parse_quantity(v, dimension)),)
    return (BeforeValidator(lambda v: parse_quantity(v, dimension)),
            PlainSerializer(lambda v: f"{v!r} {si_unit}", return_type=str))


Length = Annotated[float, *_q("[length]", "m")]
Mass = Annotated[float, *_q("[mass]", "kg")]
Density = Annotated[float, *_q("[mass]/[length]", "kg/m")]
Force = Annotated[float, *_q("[mass]*[length]/[time]**2", "N")]
Speed = Annotated[float, *_q("[length]/[time]", "m/s")]
Accel = Annotated[float, *_q("[length]/[time]**2", "m/s**2")]
Time = Annotated[float, *_q("[time]", "s")]
Angle = Annotated[float, *_q("[angle]")]
Rate = Annotated[float, *_q("1/[time]", "rad/s")]
Viscosity = Annotated[float, *_q("[mass]*[length]/[time]", "N*s")]
Modulus = Annotated[float, *_q("[mass]/[length]/[time]**2", "Pa")]
VolumeDensity = Annotated[float, *_q("[mass]/[length]**3", "kg/m**3")]
Number = Annotated[float, *_q("")]
Count = Annotated[int, Field(strict=True)]  # true/false or 2.5 are not counts


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SystemConfig(_Section):
    kind: Literal["orbiting", "simplified"] = Field(
        "orbiting",
        description=("`orbiting`: the shuttle on a circular (or Keplerian) orbit, gravity "
                     "gradient and Coriolis in the rotating LVLH frame; `simplified`: the "
                     "paper's Fig. 4 test system (shuttle fixed, planar, uniform gravity "
                     "`system.gravity`)."))
    subsatellite_mass: Mass = Field(500.0, gt=0,
        description="m: mass of the subsatellite at the tether's end (the paper's 500 kg).")
    tether_density: Density = Field(8.35e-3, gt=0,
        description=("rho: tether mass per unit length (the paper's 8.35 kg/km); derived instead "
                     "when the tether is given by `system.material` or `youngs_modulus`."))
    axial_stiffness: Force = Field(61645.0, gt=0,
        description=("EA: axial stiffness of the tether, N per unit strain (the paper's 61645 N);"
                     " derived instead from a material and `system.tether_diameter`."))
    altitude: Length = Field(297e3, gt=0,
        description=("Altitude of the shuttle's circular orbit above a spherical Earth (sets "
                     "Omega: 297 km gives a 90.5 min orbit); with `system.eccentricity`, the "
                     "semi-major axis less the Earth's radius."))
    # simplified system: uniform gravity; when absent it is chosen so that the static
    # tension at the shuttle equals the orbiting system's at `reference_length`
    gravity: Accel | None = Field(None, gt=0,
        description=("Simplified system only: the uniform gravity g; unset, g is chosen so that "
                     "the static tension at the shuttle equals the orbiting system's at "
                     "`system.reference_length` (0.0704 m/s^2 at 20 km)."))
    reference_length: Length = Field(20e3, gt=0,
        description=("Simplified system only: the length at which the unset `system.gravity` "
                     "matches the orbiting static tension. Not `control.reference_length`."))
    # the Keplerian orbit (environment/kepler.py): altitude is then the semi-major
    # axis's (a = R_EARTH + altitude), true_anomaly the shuttle's at t = 0
    eccentricity: float | None = Field(None, ge=0, lt=1, allow_inf_nan=False,
        description=("Orbiting system: puts the shuttle on a Keplerian orbit of this eccentricity"
                     " (unset: the circular orbit of the paper; 0 is the Keplerian frame on a "
                     "circle)."))
    true_anomaly: Angle = Field(0.0,
        description=("The shuttle's true anomaly at t = 0 on the Keplerian orbit "
                     "(`system.eccentricity`); 0 starts at perigee."))
    # axial Kelvin-Voigt damping: the coefficient c (tension = EA eps + c eps'), or the
    # damping ratio of the first longitudinal mode at initial.length (one of the two)
    damping: Viscosity | None = Field(None, ge=0,
        description=("c: Kelvin-Voigt axial damping, tension = EA eps + c eps' (N s per unit "
                     "strain rate); unset: none. Give it or `system.damping_ratio`, not both."))
    damping_ratio: float | None = Field(None, ge=0, lt=1, allow_inf_nan=False,
        description=("The axial damping as the damping ratio of the first longitudinal mode at "
                     "`initial.length` (converted to `system.damping`); unset: none."))
    # the tether as a material (materials.py), instead of axial_stiffness and
    # tether_density: a named material, or its youngs_modulus and material_density,
    # with the tether's diameter (which drag needs in any case)
    tether_diameter: Length | None = Field(None, gt=0,
        description=("The tether's diameter: needed with `system.material` (EA and rho follow "
                     "from it) and read by the `drag` force; unset otherwise."))
    material: str | None = Field(None,
        description=("The tether as a named material (`kevlar49`, `spectra`/`dyneema`, "
                     "`aluminium`), with `system.tether_diameter`: replaces `axial_stiffness` and"
                     " `tether_density`."))
    youngs_modulus: Modulus | None = Field(None, gt=0,
        description=("E of a material not in the list, with `system.material_density` and "
                     "`system.tether_diameter` (instead of `system.material`)."))
    material_density: VolumeDensity | None = Field(None, gt=0,
        description=("Volume density of a material not in the list, with `system.youngs_modulus` "
                     "and `system.tether_diameter`."))

    @model_validator(mode="after")
    def _material(self):
        """EA and rho from the material when it is given (one-line errors name the key)."""
        given = self.model_fields_set
        if self.material is not None:
            from .materials import material
            try:
                mat = material(self.material.lower().replace(" ", ""))
            except ValueError as err:
                raise ValueError(f"material: {err}") from None
            for key in ("youngs_modulus", "material_density"):
                if key in given and getattr(self, key) is not None:
                    raise ValueError(f"{key}: give the material or its youngs_modulus and "
                                     "material_density, not both")
            modulus, density = mat.youngs_modulus, mat.density
        elif self.youngs_modulus is not None or self.material_density is not None:
            if self.youngs_modulus is None or self.material_density is None:
                key = "material_density" if self.material_density is None else "youngs_modulus"
                raise ValueError(f"{key}: a material needs both youngs_modulus and "
                                 "material_density (or a named material)")
            modulus, density = self.youngs_modulus, self.material_density
        else:
            return self
        if self.tether_diameter is None:
            raise ValueError("tether_diameter: a tether given by its material needs its "
                             "diameter")
        from .materials import section_properties
        ea, rho = section_properties(self.tether_diameter, modulus, density)
        for key, value in (("axial_stiffness", ea), ("tether_density", rho)):
            # a dumped scenario holds the derived values: those agree
            if key in given and not math.isclose(getattr(self, key), value, rel_tol=1e-12):
                raise ValueError(f"{key}: give axial_stiffness and tether_density, or the "
                                 "tether's material and diameter, not both")
        object.__setattr__(self, "axial_stiffness", ea)
        object.__setattr__(self, "tether_density", rho)
        return self


class ModelConfig(_Section):
    """[model]: the kind and the keys of every registered model; a scenario may set
    only those of its kind (models/registry.py declares which; Scenario._check)."""

    kind: Annotated[str, AfterValidator(_registered_model)] = Field(
        "bead",
        description=("The tether model: `bead` (point masses and springs) or `galerkin` (the "
                     "hybrid continuous model); only the [model] keys of this kind may be "
                     "set."))
    beads: Count = Field(40, gt=0,
        description=("Bead model: the number of springs at the scenario's largest length (or "
                     "`control.reference_length`), each of rest length l_s = L / beads. A "
                     "retrieval from L starts with one link fewer (19 for 20), the last one "
                     "holding the anchor segment."))
    slack: bool = Field(False,
        description=("Bead model: tension-only springs (a compressed link carries no force); "
                     "false, a compressed link ends the run `left_physical_regime`."))
    retrieval_method: Literal["anchor", "variable_mass", "remesh"] = Field(
        "anchor",
        description=("Bead model reeling: `anchor` (the paper: beads removed and added at the"
                     " anchor point), `variable_mass` (GTOSS: N fixed, every link l / N; "
                     "under a tension law only within the bounds of docs/bead_model.md "
                     "section 9) or `remesh` (the anchor method with links split to keep "
                     "`min_beads` through a retrieval and merged on deployment up to "
                     "`max_link_length`: docs/bead_model.md section 10)."))
    min_beads: Count | None = Field(None, ge=4, description=(
        "remesh: the fewest beads the chain keeps through a retrieval (links split); "
        "unset: the initial count"))
    max_link_length: Length | None = Field(None, gt=0, description=(
        "remesh: the longest link a deployment's merge may make; unset: the anchor's "
        "spring l_s"))
    lateral_modes: Count = Field(3, ge=1, le=12,
        description="Galerkin model: the number of lateral shape functions of u and w (each).")
    longitudinal_modes: Count = Field(3, ge=1, le=12,
        description="Galerkin model: the number of longitudinal shape functions of v.")
    # the Galerkin v shape functions: the paper's xi^i, the integrated Legendre
    # polynomials (same span, well conditioned) or the rod's axial modes
    longitudinal_basis: Literal["monomial", "legendre", "rod_modes"] = Field(
        "legendre",
        description=("Galerkin model: the v shape functions: `legendre` (the span of the "
                     "paper's xi^i, well conditioned and 3-4x cheaper to integrate), "
                     "`monomial` (the paper's xi^i themselves) or `rod_modes` (the rod's "
                     "axial modes, another span, the cheapest at many modes)."))
    # approximations of the exact Galerkin formulation, to study the paper's divergence
    # (models/galerkin/departures.py, docs/divergence.md); none: the exact model
    galerkin_departures: tuple[Literal["frozen_shapes", "fixed_y_rates", "axial_pull",
                                       "steady_tension", "linear_lateral",
                                       "printed_gravity", "strong_tip"], ...] = Field(
        (), description=("Galerkin model: approximations of the exact equations, for the "
                         "study of the paper's divergence (docs/divergence.md); none: the "
                         "exact model."))
    nonlinear: bool = Field(True,
        description=("Galerkin model: the nonlinear strain of the paper's Eqs. (1-10); false, the"
                     " linear model."))
    quadrature_order: Count = Field(0, ge=0,
        description=("Galerkin model: the Gauss-Legendre points of the weak form; 0 chooses them "
                     "from the number of modes (orders too coarse to integrate it are refused)."))
    label: str | None = Field(None,
        description=("A name for the model in outputs and plot legends (the `model_label` "
                     "attribute); a `[[variants]]` table sets it from its own `label`."))

    @model_serializer(mode="wrap")
    def _own_keys(self, handler):
        """Dumped with its model's keys only, so that the dump validates again."""
        from .models.registry import model_keys
        own = model_keys(self.kind)
        return {k: v for k, v in handler(self).items() if k in own}

    def foreign_key(self) -> str | None:
        """The first key set here that its model does not read, if any."""
        from .models.registry import model_keys
        own = model_keys(self.kind)
        return next((k for k in type(self).model_fields
                     if k in self.model_fields_set and k not in own), None)


class InitialConfig(_Section):
    length: Length = Field(20e3, gt=0,
        description="l(0): the deployed (undeformed) tether length at t = 0.")
    amplitude: tuple[Length, Length, Length] = Field((0.0, 0.0, 0.0),
        description=("The paper's Amp = (Ampx, Ampy, Ampz): first-mode amplitudes of u, v and w "
                     "on top of the static stretch; ignored with `initial.state = "
                     "\"equilibrium\"`."))
    theta: Angle = Field(0.0, description="In-plane libration angle of the tether line at t = 0.")
    phi: Angle = Field(0.0, description="Out-of-plane libration angle at t = 0.")
    theta_rate: Rate = Field(0.0,
        description="d theta / dt at t = 0 (relative to the rotating frame).")
    phi_rate: Rate = Field(0.0, description="d phi / dt at t = 0.")
    length_rate: Speed = Field(0.0,
        description=("l'(0): the reel rate at t = 0 (negative reels in). Set it to a rate law's "
                     "first command to start without a jerk; with `control.max_acceleration` "
                     "the reel ramps from it to the command."))
    state: Literal["paper", "equilibrium"] = Field("paper",
        description=("`paper`: the continuous static stretch plus `initial.amplitude`, rotated by"
                     " the libration angles; `equilibrium`: the model's own exact static state on"
                     " the vertical (at rest to the tolerance; amplitudes and angles ignored)."))


class ControlConfig(_Section):
    """[control]: the law (a name in control/registry.py, or the import path of a law
    of one's own: control/declared.py), the keys tethersim's own laws and the models
    read, and the law's own keys under [control.parameters] or directly in [control]
    (its registry entry's schema: checked and converted to SI by Scenario._check,
    resolved by control.registry.resolve)."""

    model_config = ConfigDict(extra="allow", frozen=True)
    law: str = Field("none",
        description=("The reel's control law: a registered name (its keys below, section Keys of "
                     "each control law) or a law of one's own by import path, `\"module:Name\"`; "
                     "`none` keeps the length fixed."))
    # the law's own keys, as its entry declares them (the flat form, the same keys
    # directly under [control], is read too)
    parameters: dict[str, Any] = Field({},
        description=("The law's own keys (those that are not [control] keys), with units; they "
                     "may also be written directly under [control]."))
    final_length: Length | None = Field(None, gt=0,
        description=("l_f: the length a retrieval or deployment aims at; the tension laws require"
                     " it. With `run.stop_at_final_length` the run ends when it is reached."))
    length_rate: Speed | None = Field(None,
        description="`program` law: the constant reel rate (negative reels in).")
    time_constant: Time | None = Field(None, gt=0,
        description=("`program` law: l' = -(l - l_f) / time_constant, an exponential approach to "
                     "l_f instead of a constant rate."))
    gains: tuple[Number, ...] | None = Field(None,
        description=("The law's gains, as many as it declares (`rupp` 2, `lyapunov` 3, ...); "
                     "unset: its published defaults."))
    ramp_time: Time = Field(600.0, ge=0,
        description=("Tension laws: the length-error term rises linearly from 0 over this time, "
                     "so that the tension does not step at t = 0 (0: no ramp; each law's default "
                     "below)."))
    reference_length: Length | None = Field(None, gt=0,
        description=("L, when given: the bead model's springs span it (l_s = L / `model.beads`) "
                     "and it enters the tension scale m Omega^2 L; unset: the scenario's largest "
                     "length."))
    # tension laws: the reel rate they see lags the raw rate by this time constant
    rate_filter: Time = Field(2.0, gt=0,
        description=("Tension laws: the first-order lag through which the law sees the reel rate "
                     "(the reel's inertia; smooths the rate's jump at a bead removal)."))
    # reel limits, for every law (docs/control.md, "Reel limits"); None: no bound
    max_speed: Speed | None = Field(None, gt=0,
        description="Reel limit for every law: |l'| at most this; unset: no bound.")
    max_acceleration: Accel | None = Field(None, gt=0,
        description="Reel limit for every law: |l''| at most this; unset: no bound.")
    min_tension: Force | None = Field(None, ge=0,
        description=("Reel limit for every law: the tension at O is held at this bound rather "
                     "than fall below it (a rate law's reel brakes); unset: no bound."))
    max_tension: Force | None = Field(None, gt=0,
        description=("Reel limit for every law: the tension at O is held at this bound rather "
                     "than exceed it (a rate law's reel slips); unset: no bound."))

    @model_validator(mode="after")
    def _reel_limits(self):
        if (self.min_tension is not None and self.max_tension is not None
                and not self.min_tension < self.max_tension):
            raise ValueError(f"min_tension ({self.min_tension:g} N) must be below "
                             f"max_tension ({self.max_tension:g} N)")
        return self

    @field_validator("law")
    @classmethod
    def _registered(cls, name):
        law_registry.law_entry(name)  # ValueError listing the known laws
        return name


class RunConfig(_Section):
    duration: Any = Field("1 orbit",
        description=("Simulated time: a time (`\"6000 s\"`) or orbits of the shuttle (`\"0.2 "
                     "orbit\"`)."))
    output_interval: Any = Field("10 s",
        description=("Spacing of the output samples (a time or orbits); the integrator's steps "
                     "are independent of it."))
    rtol: float = Field(1e-8, gt=0, lt=1, allow_inf_nan=False,
        description="Relative tolerance of the integrator (at least 100 machine epsilons).")
    atol: float | None = Field(None, gt=0, allow_inf_nan=False,
        description=("Absolute tolerance, in the units of the integrated state; unset: rtol / "
                     "1000."))
    # None: the model's fastest exact path (simulation.integration_method)
    method: Literal["DOP853", "RK45", "Radau", "LSODA", "BDF", "DOP853-compiled",
                    "DOP853-compiled-cartesian", "DOP853-compiled-vectors",
                    "RODAS4-compiled-cartesian", "RKN12-compiled", "RKN4-compiled"] | None = Field(
        None,
        description=("The integrator: scipy's methods, or the compiled DOP853 and (bead "
                     "model) the DOP853 on bead positions or link vectors, the implicit "
                     "RODAS4 and the Runge-Kutta-Nystrom pairs RKN12 and RKN4 (link vectors "
                     "on inertial axes: a fixed reel, no damping, drag or electrodynamic "
                     "force, a circular orbit); unset: the model's fastest exact path "
                     "(compiled DOP853, on link vectors for the bead model, when the law has "
                     "a compiled form; RKN12, or RKN4 from rtol 1e-3 up, for a bead chain "
                     "they can carry)."))
    stop_at_final_length: bool = Field(False,
        description=("End the run (status `final_length`) when the length reaches "
                     "`control.final_length`, rather than run for `run.duration`."))
    # save the run this often in simulated time (tethersim.checkpoint); None: never
    checkpoint_every: Any = Field(None,
        description=("Save the run this often in simulated time (a time or orbits), so that "
                     "`tethersim resume` continues it after a kill; unset: never."))


class EnvironmentConfig(_Section):
    # forces added to the system's environment, each a table of a kind registered in
    # tethersim.environment.FORCES (its schema, with units)
    forces: tuple[force_config_type(), ...] = Field((),
        description=("Forces added to the system's own (gravity gradient or uniform gravity), "
                     "each a `[[environment.forces]]` table with its `kind`; none by default."))


def _plain_name(name: str) -> str:
    """A scenario name becomes a file name: it may not name another folder."""
    if not name.strip() or "/" in name or "\\" in name or name.startswith(".") or "\0" in name:
        raise ValueError(f"{name!r} must be a plain name (no path separators, no leading dot)")
    return name


class Scenario(_Section):
    name: Annotated[str, AfterValidator(_plain_name)] = Field(
        "scenario",
        description=("The case's name, the output file's (`results/NAME.nc`); default: the "
                     "scenario file's stem."))
    description: str = Field("",
        description="Free text about the case (kept with the scenario text in the output).")
    system: SystemConfig = SystemConfig()
    model: ModelConfig = ModelConfig()
    initial: InitialConfig = InitialConfig()
    control: ControlConfig = ControlConfig()
    run: RunConfig = RunConfig()
    environment: EnvironmentConfig = EnvironmentConfig()
    source: str = Field("",
        description=("Set by tethersim, never by a file: the TOML text (with overrides) the "
                     "scenario was read from."))

    @model_validator(mode="after")
    def _check(self):
        sysm = self.physical_system()
        for key in ("duration", "output_interval"):
            try:
                value = parse_duration(getattr(self.run, key), sysm.omega)
            except ValueError as err:
                raise ValueError(f"run.{key}: {err}") from None
            if value <= 0:
                raise ValueError(f"run.{key} must be positive, got {getattr(self.run, key)!r}")
        if self.run.checkpoint_every is not None:
            try:
                every = parse_duration(self.run.checkpoint_every, sysm.omega)
            except ValueError as err:
                raise ValueError(f"run.checkpoint_every: {err}") from None
            if not every > 0:
                raise ValueError(f"run.checkpoint_every must be positive, got "
                                 f"{self.run.checkpoint_every!r}")
        key = self.model.foreign_key()
        if key is not None:
            from .models.registry import key_owners
            owners = " and ".join(key_owners(key)) or "no registered"
            raise ValueError(f"model.{key} is a key of the {owners} model; this scenario uses "
                             f"model.kind = {self.model.kind}")
        # the law's keys, by its registry entry: required keys, gain count, its own
        # keys' units, its rules across keys; a law of one's own is built once here, so
        # that one that cannot be is refused with the scenario
        entry = law_registry.resolve(self)[0]
        if not law_registry.is_builtin(entry):
            try:
                law_registry.build_law(self)
            except ValueError as err:
                raise ValueError(f"control.law: {err}") from None
        if (self.run.method or "").endswith("-cartesian") and self.model.kind != "bead":
            raise ValueError(f"run.method = \"{self.run.method}\" integrates bead positions; "
                             f"model.kind = \"{self.model.kind}\" needs another method")
        check_limits(self)
        # each force built once on the system: its rules across keys and the system
        for i, config in enumerate(self.environment.forces):
            try:
                force_from_config(config, sysm)
            except ValueError as err:
                raise ValueError(f"environment.forces.{i}.{err}") from None
        if self.model.kind == "galerkin" and self.model.galerkin_departures:
            from .models.galerkin.departures import check_departures, check_setting
            s = self.system
            try:
                check_setting(check_departures(self.model.galerkin_departures),
                              s.eccentricity is not None,
                              bool(s.damping or s.damping_ratio), bool(self.environment.forces))
            except ValueError as err:
                raise ValueError(f"model.galerkin_departures: {err}") from None
        return self

    # -- derived values in SI ----------------------------------------------------
    def physical_system(self) -> System:
        s = self.system
        gravity = 0.0
        if s.kind == "simplified":
            gravity = s.gravity or simplified_gravity(s)
        system = System(s.subsatellite_mass, s.tether_density, s.axial_stiffness, s.altitude,
                        s.kind, gravity, s.eccentricity, s.true_anomaly,
                        tether_diameter=s.tether_diameter or 0.0)
        damping = s.damping or 0.0
        if s.damping_ratio is not None:
            damping = damping_from_ratio(system, s.damping_ratio, self.initial.length)
        return replace(system, damping=damping)

    @property
    def duration(self) -> float:
        return parse_duration(self.run.duration, self.physical_system().omega)

    @property
    def output_interval(self) -> float:
        return parse_duration(self.run.output_interval, self.physical_system().omega)

    @property
    def checkpoint_every(self) -> float | None:
        """run.checkpoint_every in seconds, None when the run is not checkpointed."""
        if self.run.checkpoint_every is None:
            return None
        return parse_duration(self.run.checkpoint_every, self.physical_system().omega)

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
def _plain(value):
    """numpy scalars and arrays as the Python numbers and lists TOML holds."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist") and type(value).__module__ == "numpy":
        return value.tolist()
    return value


def _set_path(data: dict, dotted: str, value):
    """Set a dotted key; a value of None removes the key (its default applies)."""
    if dotted == "source":
        raise ScenarioError("source: the scenario text is recorded by tethersim; it cannot be set")
    value = _plain(value)
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        node = node.setdefault(k, {})
        if not isinstance(node, dict):
            raise ScenarioError(f"{dotted}: '{k}' is not a table")
    if value is None:
        node.pop(keys[-1], None)
    else:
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


def revalidated(scenario: Scenario) -> Scenario:
    """The scenario validated afresh (ScenarioError naming the key otherwise)."""
    if not isinstance(scenario, Scenario):
        raise ScenarioError(f"simulate() takes a Scenario (tethersim.load_scenario), "
                            f"got {type(scenario).__name__}")
    try:
        return Scenario.model_validate(scenario.model_dump())
    except ValidationError as err:
        raise ScenarioError(format_error(err)) from None


def format_error(err: ValidationError) -> str:
    """The first validation error as one line: 'key: what is wrong'."""
    e = err.errors()[0]
    # a key is the user's text: its control characters escaped, so the message stays one line
    loc = ".".join(str(p) for p in without_kind_tags(e["loc"])).encode(
        "unicode_escape").decode("ascii")
    msg = e["msg"].removeprefix("Value error, ")
    head, _, rest = msg.partition(": ")
    if loc == "system" and head in SystemConfig.model_fields:  # a rule across its keys
        loc, msg = f"system.{head}", rest
    if e["type"] == "extra_forbidden":
        msg = "unknown key"
    return f"{loc}: {msg}" if loc else msg


def scenario_from_dict(data: dict, source: str = "") -> Scenario:
    """Validate a scenario table; `source` is the text it was read from (default: the
    table itself, written as TOML), never a text the table brings along."""
    data = copy.deepcopy(data)
    if "source" in data:
        raise ScenarioError("source: the scenario text is recorded by tethersim; it cannot be set")
    data["source"] = source or _dump(data)
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_error(err)) from None


def _read(path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file not found: {path}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML ({err})") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"{path}: cannot be read ({err.__class__.__name__})") from None
    if not data:
        raise ScenarioError(f"{path}: the scenario file is empty (every case names at least "
                            "its [system], [model], [initial], [control] or [run])")
    data.setdefault("name", path.stem)
    return data


def _build(data: dict, layers=(), variant_kinds=None, table_shared=None) -> Scenario:
    """The scenario of the file's table `data` with `layers` of dotted keys applied in
    order: [(changes, shared)], shared when the changes apply to every variant of the
    file. variant_kinds: the model kinds of the file's variants, None without any (None
    among them: a model of no variant). table_shared: whether the file's own table is
    shared (default: when it has variants).

    Keys of another model than the resolved one are left out where they were written
    for that other model (_left_out), and refused otherwise (Scenario._check).
    """
    data = copy.deepcopy(data)
    layers = [(dict(changes or {}), shared) for changes, shared in layers]
    kind, switched = _final_kind(data, layers)
    table = data.get("model")
    if table_shared is None:
        table_shared = variant_kinds is not None
    if isinstance(table, dict):  # the file's own table: shared by its variants, if any
        for key in [k for k in table if _left_out(k, kind, -1 < switched, table_shared,
                                                  variant_kinds)]:
            del table[key]
    for i, (changes, shared) in enumerate(layers):
        for key, value in changes.items():
            sub = key.removeprefix("model.") if key.startswith("model.") else None
            if sub is not None and _left_out(sub, kind, i < switched, shared, variant_kinds):
                continue
            _set_path(data, key, value)
    _check_finite(data)
    return scenario_from_dict(data, source=_dump(data))


def _final_kind(data: dict, layers) -> tuple[object, int]:
    """(model.kind the layers resolve to, index of the last layer that sets it; -1: the
    file's table or the default)."""
    table = data.get("model")
    kind = table.get("kind", "bead") if isinstance(table, dict) else "bead"
    switched = -1
    for i, (changes, _) in enumerate(layers):
        if "model.kind" in changes:
            kind, switched = changes["model.kind"], i
    return kind, switched


def _left_out(key: str, kind, switched_later: bool, shared: bool, variant_kinds) -> bool:
    """Whether [model] key `key` is left out of a scenario of model `kind`: it is a key
    of other models only, and a later layer switched model.kind (it was written for the
    model before), or its layer is shared by variants of which one of its models is."""
    from .models.registry import key_owners
    owners = key_owners(key)
    if not owners or kind in owners:
        return False
    if switched_later:
        return True
    return shared and any(k in owners or k is None for k in (variant_kinds or ()))


def load_scenario(path, overrides: dict | None = None, variant: str | None = None) -> Scenario:
    """Read, override and validate a scenario file. Raises ScenarioError.

    A file may list model variants (``[[variants]]`` tables, each a ``label`` and
    dotted keys to override); ``variant`` picks one by label, otherwise the base
    scenario (without any variant) is returned. The file's [model] table is shared by
    its variants: a key there of another model than a variant's is left out of it.
    """
    data = _read(path)
    with law_folder(path):  # a law named by import path: the file's folder first
        return _pick_variant(path, data, overrides, variant)


def _pick_variant(path, data, overrides, variant):
    found = _variant_overrides(data.pop("variants", []))
    kinds = _kinds(data, found, overrides) if found else None
    if variant is None:
        return _build(data, [(overrides, False)], kinds)
    for label, changes in found:
        if label == variant:
            return _build(data, [(changes | {"name": f"{data['name']}-{slug(label)}"}, False),
                                 (overrides, False)], kinds)
    labels = ", ".join(repr(lb) for lb, _ in found) or "none"
    raise ScenarioError(f"variant {variant!r} not in {path} (variants: {labels})")


def load_variants(path, overrides: dict | None = None,
                  across_files: bool = False) -> list[tuple[str | None, Scenario]]:
    """Every variant of a scenario file as (label, scenario); [(None, base)] if none.

    Command-line overrides apply on top of each variant's own; like the file's table
    they are shared: a key of a model that only some variants are is left out of the
    others. across_files: the overrides are meant for many files (the figures' cases),
    so a [model] key of a model none of this file's variants is, is left out too.
    """
    data = _read(path)
    with law_folder(path):  # a law named by import path: the file's folder first
        return _all_variants(data, overrides, across_files)


def _all_variants(data, overrides, across_files):
    found = _variant_overrides(data.pop("variants", []))
    if not found:
        return [(None, _build(data, [(overrides, across_files)], [None] if across_files else None,
                              table_shared=False))]
    kinds = _kinds(data, found, overrides)
    if across_files:
        kinds = kinds + [None]  # (_left_out: a model of no variant)
    return [(label, _build(data, [(changes | {"name": f"{data['name']}-{slug(label)}"}, False),
                                  (overrides, True)], kinds))
            for label, changes in found]


def law_folder(path):
    """A law named by import path is looked for in the scenario file's folder first."""
    from .control.declared import scenario_folder
    return scenario_folder(Path(path).parent)


def _kinds(data, found, overrides) -> list:
    """The model kinds the variants of a file resolve to."""
    return [_final_kind(data, [(changes, False), (overrides or {}, False)])[0]
            for _, changes in found]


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
