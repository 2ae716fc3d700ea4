"""Bounds that follow from the physics and the numerics, checked on every scenario.

The schema (scenario.py) checks types, units and signs; these checks refuse values
that parse but cannot give a meaningful answer, each with one line naming the key,
the value and the limit (docs/reliability.md lists them with their reasons):

- a tether that fits its orbit: every length below the altitude (the subsatellite
  hangs toward the Earth), every initial amplitude below the initial length;
- a tether that stays a tether: the static strain at the shuttle, T_s(0) / EA, at
  most MAX_STATIC_STRAIN (linear springs model a tether to strains of a few
  percent; beyond, the chain is effectively compressed or torn), and its fastest
  axial vibration at most MAX_STIFFNESS_RATIO times the orbit rate (a vanishing
  density or an enormous stiffness leaves no time step that resolves it);
- tolerances float64 can deliver: rtol at least 100 eps (as scipy's solvers
  require), atol at least rtol * MIN_ATOL_OVER_RTOL (a component passing through
  zero must not ask for an absolute accuracy no step can reach);
- a quadrature rule that integrates the weak form (the Galerkin model's default
  order for its modes, docs/galerkin_model.md);
- a bounded run: at most MAX_SAMPLES output samples and MAX_ORBITS orbits;
- keys the chosen system does not use are refused rather than ignored;
- a variable-mass bead chain under a tension law whose rate feedback would grow its
  axial modes (models/bead/variable_mass.py, docs/bead_model.md section 9).
"""
from __future__ import annotations

import math

import numpy as np

from .control import registry as law_registry

MAX_STATIC_STRAIN = 0.1
MIN_RTOL = 100 * np.finfo(float).eps
MIN_ATOL_OVER_RTOL = 1e-8
MAX_SAMPLES = 1_000_000
MAX_ORBITS = 10_000
MAX_STIFFNESS_RATIO = 1e8


def check_limits(sc) -> None:
    """Raise ValueError('key: ...') for the first bound `sc` (a Scenario) breaks."""
    _check_lengths(sc)
    _check_strain(sc)
    _check_stiffness_ratio(sc)
    _check_tolerances(sc)
    _check_quadrature(sc)
    _check_run_size(sc)
    _check_unused(sc)
    _check_orbit_and_damping(sc)
    _check_variable_mass(sc)
    _check_remesh(sc)
    _check_reel_limits(sc)


def _check_lengths(sc):
    alt = sc.system.altitude
    ini, c = sc.initial, sc.control
    for key, value in (("initial.length", ini.length), ("control.final_length", c.final_length),
                       ("control.reference_length", c.reference_length)):
        if value is not None and value >= alt:
            raise ValueError(f"{key}: {value:g} m reaches the Earth from system.altitude = "
                             f"{alt:g} m; a tether hangs below the shuttle")
    for axis, a in zip("uvw", ini.amplitude):
        if abs(a) >= ini.length:
            raise ValueError(f"initial.amplitude: the {axis} amplitude {a:g} m is not below "
                             f"initial.length = {ini.length:g} m")


def _static_tension_at_o(sc, length: float) -> float:
    """The tension at O of the tether at rest on the vertical, taken inextensible (the
    elastic solution of Eq. 10 is meaningless where the strain is not small)."""
    system = sc.physical_system()
    m, rho = system.subsatellite_mass, system.tether_density
    if system.kind == "simplified":
        return system.gravity * (m + rho * length)
    return 3.0 * system.omega ** 2 * length * (m + 0.5 * rho * length)


def _check_strain(sc):
    ea = sc.system.axial_stiffness
    top = sc.max_length
    strain = _static_tension_at_o(sc, top) / ea
    if not strain <= MAX_STATIC_STRAIN:
        raise ValueError(f"system.axial_stiffness: {ea:g} N stretches the tether by "
                         f"{100 * strain:.3g} % at l = {top:g} m; at most "
                         f"{100 * MAX_STATIC_STRAIN:g} % is a tether (raise the stiffness)")


def _check_stiffness_ratio(sc):
    """The fastest axial vibration over the orbit rate: the integrators must resolve it
    (explicit) or damp it (RODAS4) without the ratio reaching float64's resolution of
    time. A bead chain's fastest axial mode is 2 c / l_s (c = sqrt(EA / rho), l_s the
    spring rest length), a Galerkin model's about nl pi c / l."""
    system = sc.physical_system()
    c = math.sqrt(system.axial_stiffness / system.tether_density)
    m, top = sc.model, sc.max_length
    if m.kind == "bead":
        fastest = 2.0 * c * m.beads / (sc.control.reference_length or top)
    else:
        fastest = m.longitudinal_modes * math.pi * c / min(sc.initial.length, top)
    ratio = fastest / system.omega
    if not ratio <= MAX_STIFFNESS_RATIO:
        raise ValueError(f"system.tether_density: with system.axial_stiffness = "
                         f"{system.axial_stiffness:g} N the fastest axial vibration is "
                         f"{ratio:.3g} times the orbit rate (at most {MAX_STIFFNESS_RATIO:g}): "
                         "no integrator can resolve it in float64")


def _check_tolerances(sc):
    rtol, atol = sc.run.rtol, sc.run.atol
    if rtol < MIN_RTOL:
        raise ValueError(f"run.rtol: {rtol:g} is below what float64 can deliver "
                         f"(at least {MIN_RTOL:.3g}, 100 machine epsilons)")
    if atol is not None and atol < MIN_ATOL_OVER_RTOL * rtol:
        raise ValueError(f"run.atol: {atol:g} is more than 8 decades below run.rtol = {rtol:g} "
                         f"(at least {MIN_ATOL_OVER_RTOL * rtol:.3g}): no step reaches it "
                         "where a component passes through zero")


def _check_quadrature(sc):
    m = sc.model
    if m.kind != "galerkin" or m.quadrature_order == 0:
        return
    from .models.galerkin.basis import default_quadrature_order
    need = default_quadrature_order(m.lateral_modes, m.longitudinal_modes)
    if m.quadrature_order < need:
        raise ValueError(f"model.quadrature_order: {m.quadrature_order} points do not integrate "
                         f"the weak form of {m.lateral_modes} lateral and {m.longitudinal_modes} "
                         f"longitudinal modes (at least {need}; 0 chooses it)")


def _check_run_size(sc):
    omega = sc.physical_system().omega
    duration, interval = sc.duration, sc.output_interval
    orbits = duration * omega / (2 * math.pi)
    if orbits > MAX_ORBITS:
        raise ValueError(f"run.duration: {orbits:.3g} orbits is more than {MAX_ORBITS} orbits")
    samples = duration / interval
    if samples > MAX_SAMPLES:
        raise ValueError(f"run.output_interval: {interval:g} s gives {samples:.3g} samples over "
                         f"run.duration; at most {MAX_SAMPLES:,} (a longer interval)")


def _check_orbit_and_damping(sc):
    """The Keplerian orbit's perigee above the tether, damping set one way only, and
    options the models do not carry."""
    s = sc.system
    if s.damping is not None and s.damping_ratio is not None:
        raise ValueError("system.damping_ratio: give the damping as system.damping (N s) or "
                         "as system.damping_ratio, not both")
    damped = bool(s.damping) or bool(s.damping_ratio)
    if damped and sc.control.law != "none":
        law = law_registry.law_entry(sc.control.law)
        if law.mode == "tension":
            raise ValueError(f"system.damping: control.law = \"{sc.control.law}\" commands the "
                             "elastic tension; damping is not carried with a tension law")
        if sc.model.kind == "galerkin":
            raise ValueError("system.damping: the Galerkin model's damping is carried at "
                             "constant length only (control.law = \"none\")")
    if s.kind == "simplified":
        if s.eccentricity is not None or s.true_anomaly != 0.0:
            key = "eccentricity" if s.eccentricity is not None else "true_anomaly"
            raise ValueError(f"system.{key}: used only by the orbiting system")
        return
    if s.eccentricity is None:
        if s.true_anomaly != 0.0:
            raise ValueError("system.true_anomaly: used only on a Keplerian orbit "
                             "(system.eccentricity)")
        return
    from .system import R_EARTH
    perigee = (R_EARTH + s.altitude) * (1.0 - s.eccentricity) - R_EARTH
    if perigee <= sc.max_length:
        raise ValueError(f"system.eccentricity: {s.eccentricity:g} brings the perigee to "
                         f"{perigee:g} m of altitude, below the tether's {sc.max_length:g} m")


def _check_unused(sc):
    """A key the chosen system does not use, given a value other than its default."""
    s = sc.system
    if s.kind == "orbiting":
        defaults = type(s).model_fields
        for key in ("gravity", "reference_length"):
            if getattr(s, key) != defaults[key].default:
                raise ValueError(f"system.{key}: used only by the simplified system "
                                 "(system.kind = \"simplified\")")


def _check_variable_mass(sc):
    from .models.bead.variable_mass import check_variable_mass
    check_variable_mass(sc)


def _check_remesh(sc):
    from .models.bead.remesh import check_remesh
    check_remesh(sc)


def _check_reel_limits(sc):
    """Reel limits a law and model can carry (docs/control.md, "Reel limits")."""
    c = sc.control
    set_keys = [k for k in ("max_speed", "max_acceleration", "min_tension", "max_tension")
                if getattr(c, k) is not None]
    if not set_keys:
        return
    from .control.registry import law_entry
    entry = law_entry(c.law)
    if entry.mode == "none":
        raise ValueError(f"control.{set_keys[0]}: control.law = \"none\" does not move the reel")
    if c.max_acceleration is None:
        return
    if entry.mode == "tension" and sc.model.kind == "bead":
        raise ValueError("control.max_acceleration: the bead model's reel rate under a tension "
                         "law is algebraic (no reel acceleration to bound); use control.max_speed")
    # the free reel's l'' is dc/dt along the motion: the Galerkin model differentiates
    # the law along its libration too (its reeling kinematics need that l''), the bead
    # model only in t and l (docs/control.md, "Reel limits")
    reads = set(entry.compiled.reads) if entry.compiled is not None else {"all"}
    along = {"t", "length"} | ({"theta", "theta_rate", "phi", "phi_rate"}
                               if sc.model.kind == "galerkin" else set())
    if entry.mode == "length_rate" and not reads <= along:
        what = ("an undeclared input (no compiled form)" if "all" in reads
                else ", ".join(sorted(reads - along)))
        raise ValueError(f"control.max_acceleration: the {entry.name} law reads {what}; "
                         "the reel's acceleration limit "
                         f"on the {sc.model.kind} model needs a law of "
                         f"{', '.join(sorted(along))}")
