"""A control law defined outside tethersim runs on the compiled path of both models.

The laws are in tests/data/user_laws.py, registered through the public registry
(tethersim.control.register_law) with a Python form and a numba compiled form;
compiled_problem checks the one against the other before every integration.

1. "user_rupp" is Rupp's tension law written in newtons straight from
   docs/control.md (3 Omega^2 (m l + rho l^2 / 2) + k1 m Omega^2 (l - l_f) +
   k2 m Omega l'), not from tethersim's TensionLaw, which evaluates it in units of
   m Omega^2 L with L the largest length. The two differ by round-off of the
   tension (~1e-16 relative), so the compiled right-hand sides agree to the
   round-off bound of the models' own check, and whole runs at the same rtol take
   the same steps and differ by round-off grown along the run: we require 1e-9 of
   each observable's size (a tenth of rtol), or, where the round-off flips a step
   decision, twice the run's own integration error (conftest.runs_agree); the
   right-hand sides' test is the one at round-off.
2. "user_weight" commands T = g (m + rho l) + excess, no feedback, on the
   simplified system (uniform gravity g). With excess = 0 it is the tension of the
   hanging tether at rest, so a tether started in static equilibrium stays there:
   l constant to round-off (we allow 1e-9 l). With an excess dT the net upward
   force on the whole tether is dT (the law follows the weight as l shrinks), so
   l - l0 = -dT t^2 / (2 (m + rho l)) for a rigid tether; the elastic tether's step
   response departs from it by at most twice the static stretch dT l / EA the step
   adds (the mass reeled in, rho |l - l0| / (m + rho l) ~ 1e-4, is below that).
3. "user_probe" commands l' = scale * state[slot]: the compiled rhs reads back each
   slot of the measured-state record as the compiled model fills it, which must
   equal the Python model's ControlInput, and be a number where the model measures
   it (nan, so the law's `unmeasured` rate, where it does not: the Galerkin model's
   tension at O, and its exit direction under a length-rate law).
4. A scenario file names the law; its own key is converted by the entry's schema,
   and bad keys, units and gain counts are refused with a one-line message.
"""
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from tethersim import simulate
from tethersim.control import (ControlLaw, LawEntry, build_control, law_entry, law_names,
                               register_law)
from tethersim.control.base import EXIT_SLOTS, STATE_NAMES
from tethersim.control.compiled import USER
from tethersim.control.registry import unregister_law
from tethersim.models import build_model
from tethersim.models.bead import problem as bead_compiled
from tethersim.models.galerkin import problem as galerkin_problem
from tethersim.scenario import ScenarioError, load_scenario, scenario_from_dict
from tethersim.simulation import integration_method

DATA = Path(__file__).resolve().parents[1] / "data"
sys.path.insert(0, str(DATA))
import user_laws  # noqa: E402  (registers user_rupp, user_weight, user_probe)

SCENARIO = DATA / "user_rupp.toml"
RTOL = 1e-8
OBSERVABLES = ("length", "length_rate", "theta", "phi", "u_mid", "w_mid", "v_end", "tension0")


def scenario(kind, control=None, **changes):
    """user_rupp.toml for model `kind`, control keys replaced by `control`."""
    data = tomllib.loads(SCENARIO.read_text())
    if kind != "bead":  # the file's [model] is the bead model's
        data["model"] = {"kind": kind, "lateral_modes": 2, "longitudinal_modes": 2}
    if control is not None:
        data["control"] = control
    for key, value in changes.items():
        section, name = key.split("__")
        data[section][name] = value
    return scenario_from_dict(data)


def builtin_rupp(kind, **changes):
    data = tomllib.loads(SCENARIO.read_text())["control"]
    data.pop("tension_bias")
    return scenario(kind, data | {"law": "rupp"}, **changes)


def model_of(sc):
    return build_model(sc, build_control(sc))


def rhs_states(model):
    if model.kind == "bead":
        return [(150.0 * k, y) for k, y in enumerate(bead_compiled.check_states(model, 3, 1))]
    return galerkin_problem.check_states(model, 3, 1)


def compiled_rhs(prob, t, y):
    out = np.empty(np.size(y))
    prob.rhs(t, np.ascontiguousarray(y, dtype=float), prob.params, out)
    return out


def problem_of(model, coordinates="native", check=True):
    if model.kind == "bead":
        return bead_compiled.compiled_problem(model, coordinates, check=check)
    return galerkin_problem.compiled_problem(model, coordinates, check=check)


# -- 1. Rupp's law, written again -------------------------------------------------------
@pytest.mark.parametrize("kind,coordinates", [("bead", "native"), ("bead", "cartesian"),
                                              ("galerkin", "native")])
def test_user_rupp_rhs_is_builtin_rupp(kind, coordinates):
    user, ref = model_of(scenario(kind)), model_of(builtin_rupp(kind))
    prob = problem_of(user, coordinates)  # checks the compiled form against the Python one
    assert prob.info["law"] == USER and prob.info["law_name"] == "user_rupp"
    ref_prob = problem_of(ref, coordinates)
    assert ref_prob.info["law"] != USER
    for t, y in rhs_states(ref):
        if kind == "bead":  # the bound of the models' own check (compiled.check_against_model)
            b, _, scale, floor = bead_compiled.compare_with_model(ref, ref_prob, y, t)
            a = bead_compiled.compare_with_model(user, prob, y, t)[0]
            assert np.all(np.abs(a - b) <= 1e-12 * scale + floor)
        else:
            b, _, scale = galerkin_problem.compare_with_model(ref, ref_prob, y, t)
            a = galerkin_problem.compare_with_model(user, prob, y, t)[0]
            assert np.all(np.abs(a - b) <= galerkin_problem.CHECK_RTOL * scale)


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
def test_user_rupp_run_is_builtin_rupp_run(kind, runs_agree):
    user = simulate(scenario(kind, run__method="DOP853-compiled"))
    ref = simulate(builtin_rupp(kind, run__method="DOP853-compiled"))
    tight = simulate(builtin_rupp(kind, run__method="DOP853-compiled", run__rtol=RTOL * 1e-3,
                                  run__atol=RTOL * 1e-6))
    assert user.attrs["status"] == ref.attrs["status"] == "completed"
    assert user.attrs["integration_method"] == "DOP853-compiled"
    assert ref.length.values[-1] < ref.length.values[0] - 30.0  # the law reels in
    runs_agree(user, ref, tight, OBSERVABLES, RTOL)


# -- 2. the static tension holds the hanging tether -------------------------------------
def hanging(kind, excess, duration):
    return scenario_from_dict({
        "system": {"kind": "simplified"},
        "model": {"kind": kind} | ({"beads": 10} if kind == "bead" else
                                   {"lateral_modes": 2, "longitudinal_modes": 2}),
        "initial": {"length": "2 km", "state": "equilibrium"},
        "control": {"law": "user_weight", "excess": excess},
        "run": {"duration": duration, "output_interval": "10 s", "rtol": RTOL,
                "method": "DOP853-compiled"}})


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
def test_static_tension_holds_the_equilibrium(kind):
    ds = simulate(hanging(kind, "0 N", "0.05 orbit"))
    assert ds.attrs["status"] == "completed"
    length = ds.length.values
    assert np.max(np.abs(length - length[0])) <= 1e-9 * length[0]
    assert np.max(np.abs(ds.length_rate.values)) <= 1e-9 * length[0] / float(ds.time[-1])


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
def test_excess_tension_lifts_the_whole_tether(kind):
    sc = hanging(kind, "0.5 N", "100 s")
    ds = simulate(sc)
    s = sc.physical_system()
    l0 = sc.initial.length
    rigid = -0.5 * ds.time.values ** 2 / (2.0 * (s.subsatellite_mass + s.tether_density * l0))
    shift = ds.length.values - l0
    assert shift[-1] < -4.0
    assert np.max(np.abs(shift - rigid)) <= 2.0 * 0.5 * l0 / s.axial_stiffness


# -- 3. the measured-state record, read back ---------------------------------------------
UNMEASURED = -7.0  # m/s: what user_probe commands where the slot is nan


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
@pytest.mark.parametrize("slot", STATE_NAMES)
def test_record_slot_is_the_python_input(kind, slot):
    control = {"law": "user_probe", "slot": STATE_NAMES.index(slot), "scale": 1e-3,
               "unmeasured": f"{UNMEASURED} m/s"}
    model = model_of(scenario(kind, control))
    prob = problem_of(model)
    # the Galerkin model measures neither the tension at O nor, under a length-rate law
    # (whose output l' is in the exit rates), the exit direction
    measured = not (kind == "galerkin" and (slot == "tension0" or slot in EXIT_SLOTS))
    nonzero = slot not in ("t", "length_rate", "theta_rate", "phi_rate", "exit_in_plane_rate",
                           "exit_out_of_plane_rate")  # 0 at t = 0 / rest
    for t, y in rhs_states(model):
        reel = -1 if kind == "bead" else 2 * model.n_coordinates
        got = compiled_rhs(prob, t, y)[reel]
        ref = model.length_rate(t, y)  # the Python form on the Python model's ControlInput
        assert got == pytest.approx(ref, rel=1e-12, abs=0.0)
        if measured:
            assert got != UNMEASURED and (got != 0.0 or not nonzero)
        else:
            assert got == UNMEASURED


# -- 4. the scenario file and the schema --------------------------------------------------
def test_scenario_file_names_the_user_law():
    sc = load_scenario(SCENARIO)
    assert sc.control.law == "user_rupp" and "user_rupp" in law_names()
    law = build_control(sc)
    assert isinstance(law, user_laws.DimensionalRupp)
    assert (law.final_length, law.k1, law.k2, law.bias) == (500.0, 1.0, 2.0, 0.0)
    assert build_control(load_scenario(SCENARIO, {"control.tension_bias": "0.2 kN"})).bias == 200.0
    model = model_of(sc)
    expected = "DOP853-compiled-vectors" if sc.model.kind == "bead" else "DOP853-compiled"
    assert integration_method(sc, model) == expected
    assert law_entry("user_rupp").key("tension_bias").dimension == user_laws.FORCE


@pytest.mark.parametrize("overrides,words", [
    ({"control.tension_bias": "3 m"}, ["control.tension_bias", "wrong unit"]),
    ({"control.tension_bais": "1 N"}, ["control.tension_bais", "unknown key"]),
    ({"control.gains": [1.0, 2.0, 6.0]}, ["control.gains", "takes 2 gains"]),
    ({"control.law": "user_none"}, ["control.law", "unknown control law", "user_rupp"]),
    # a law's own keys are its own: the built-in rupp does not take user_rupp's
    ({"control.law": "rupp"}, ["control.tension_bias", "unknown key"]),
])
def test_scenario_schema_refuses(overrides, words):
    with pytest.raises(ScenarioError) as err:
        load_scenario(SCENARIO, overrides)
    message = str(err.value)
    assert "\n" not in message and all(w in message for w in words), message


def test_required_key_and_system_rule():
    with pytest.raises(ScenarioError, match='control.law = "user_rupp" needs control.final_length'):
        scenario("bead", {"law": "user_rupp"})
    with pytest.raises(ScenarioError, match="simplified"):
        scenario("bead", {"law": "user_weight"})


def test_registry_refuses_a_second_entry_and_runs_python_only_laws_on_scipy():
    class Constant(ControlLaw):
        mode = "tension"
        name = "user_constant"

        def tension(self, inp):
            return 5.0

    entry = LawEntry("user_constant", "tension", Constant, lambda config, plant: Constant())
    register_law(entry)
    try:
        with pytest.raises(ValueError, match="already registered"):
            register_law(entry)
        with pytest.raises(ValueError, match="mode"):
            LawEntry("user_bad", "torque", Constant, lambda config, plant: Constant())
        sc = scenario("bead", {"law": "user_constant"})
        model = model_of(sc)
        with pytest.raises(NotImplementedError):
            bead_compiled.compiled_problem(model)
        assert integration_method(sc, model) == "DOP853"
    finally:
        unregister_law("user_constant")
    with pytest.raises(ScenarioError, match="unknown control law"):
        scenario("bead", {"law": "user_constant"})
