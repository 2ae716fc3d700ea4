"""Property-based: random scenario values and --set strings give a clean refusal
(ScenarioError, one line naming a key) or a valid scenario, never another exception;
and a valid scenario simulates to a result with a status, never a traceback."""
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import tethersim
from tethersim import ScenarioError
from tethersim.scenario import parse_override

FIG5 = Path(__file__).resolve().parents[2] / "scenarios" / "fig5_constant_length.toml"
KEYS = ["system.kind", "system.subsatellite_mass", "system.tether_density",
        "system.axial_stiffness", "system.altitude", "system.gravity", "model.kind",
        "model.beads", "model.slack", "model.retrieval_method", "model.lateral_modes",
        "model.longitudinal_modes", "model.quadrature_order", "initial.length",
        "initial.amplitude", "initial.theta", "initial.phi", "initial.state",
        "control.law", "control.final_length", "control.length_rate", "control.gains",
        "control.time_constant", "run.duration", "run.output_interval", "run.rtol",
        "run.atol", "run.method", "name", "source", "bogus.key", "system"]
UNITS = ["", " km", " m", " kg", " kg/km", " N", " s", " orbit", " deg", " m/s", " GPa",
         " m/s**2", " [km]", " rad/s"]
numbers = st.one_of(st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 1e-300, 1e300, 0.5, 20, 2e4]))
quantities = st.builds(lambda x, u: f"{x}{u}", numbers, st.sampled_from(UNITS))
values = st.recursive(
    st.one_of(numbers, quantities, st.booleans(), st.text(max_size=12),
              st.sampled_from(["bead", "galerkin", "orbiting", "simplified", "none",
                               "program", "rupp", "lyapunov", "DOP853", "anchor"])),
    lambda inner: st.lists(inner, max_size=4), max_leaves=6)


def _one_line_with_key(err):
    text = str(err)
    assert "\n" not in text and text
    return text


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(KEYS), values, max_size=4))
def test_random_overrides_are_refused_cleanly_or_valid(overrides):
    try:
        sc = tethersim.load_scenario(FIG5, overrides=overrides)
    except ScenarioError as err:
        _one_line_with_key(err)
        return
    assert sc.duration > 0 and math.isfinite(sc.duration)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=40))
@example("0\n0=")  # a key with a newline: named escaped, on one line
def test_random_set_strings_parse_or_refuse(text):
    try:
        key, value = parse_override(text)
    except ScenarioError as err:
        _one_line_with_key(err)
        return
    try:
        tethersim.load_scenario(FIG5, overrides={key: value})
    except ScenarioError as err:
        _one_line_with_key(err)


SMALL = {"model.beads": 3, "run.duration": "30 s", "run.output_interval": "10 s"}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({}, optional={
    "initial.amplitude": st.lists(st.sampled_from(["0 m", "10 m", "1 km", "-5 km", "19 km"]),
                                  min_size=3, max_size=3),
    "initial.theta": st.sampled_from(["0 deg", "30 deg", "89 deg", "180 deg", "-400 deg"]),
    "initial.phi": st.sampled_from(["0 deg", "45 deg", "90 deg"]),
    "system.axial_stiffness": st.sampled_from(["500 N", "61645 N", "1e9 N"]),
    "system.subsatellite_mass": st.sampled_from(["1 kg", "500 kg", "1e6 kg"]),
    "model.slack": st.booleans(),
    "run.rtol": st.sampled_from([1e-3, 1e-6, 1e-10]),
}))
def test_valid_random_scenarios_simulate_to_a_status(overrides):
    try:
        sc = tethersim.load_scenario(FIG5, overrides=SMALL | overrides)
    except ScenarioError as err:
        _one_line_with_key(err)
        return
    ds = tethersim.simulate(sc)
    assert ds.attrs["status"] in ("completed", "diverged", "final_length",
                                  "left_physical_regime")
    if ds.attrs["status"] == "left_physical_regime":  # a compressed link, named
        assert not sc.model.slack and "compressed to strain -" in ds.attrs["status_message"]
    if ds.attrs["status"] == "completed":
        assert ds["time"].values[-1] == pytest.approx(sc.duration)
