"""Scenario files: units at the edge, overrides, defaults."""
import math
from pathlib import Path

import pytest

from tethersim import load_scenario
from tethersim.scenario import parse_override

FIG5 = Path(__file__).resolve().parents[2] / "scenarios" / "fig5_constant_length.toml"


def test_fig5_in_si():
    sc = load_scenario(FIG5)
    assert sc.initial.length == 20e3
    assert sc.system.tether_density == pytest.approx(8.35e-3)
    assert sc.system.axial_stiffness == 61645.0
    assert sc.initial.amplitude == pytest.approx((100.0, 1.0, 100.0))
    assert sc.model.beads == 40
    omega = sc.physical_system().omega
    assert sc.duration == pytest.approx(2 * math.pi / omega)


def test_overrides_as_toml_values():
    sc = load_scenario(FIG5, overrides={"model.beads": 12, "run.duration": "0.2 orbit",
                                        "initial.amplitude": ["0 km", "0 km", "0 km"],
                                        "initial.theta": "5 deg"})
    assert sc.model.beads == 12
    assert sc.initial.amplitude == (0.0, 0.0, 0.0)
    assert sc.initial.theta == pytest.approx(math.radians(5))
    assert sc.duration == pytest.approx(0.2 * 2 * math.pi / sc.physical_system().omega)
    assert "beads = 12" in sc.source


@pytest.mark.parametrize("text,key,value", [
    ("model.beads=40", "model.beads", 40),
    ('run.duration="0.2 orbit"', "run.duration", "0.2 orbit"),
    ('initial.amplitude=["0 km", "0 km", "0 km"]', "initial.amplitude", ["0 km"] * 3),
    ("model.slack=true", "model.slack", True),
])
def test_parse_override(text, key, value):
    assert parse_override(text) == (key, value)


def test_orbit_rate_matches_altitude():
    sc = load_scenario(FIG5)
    r0 = 6378.137e3 + 297e3
    assert sc.physical_system().omega == pytest.approx(math.sqrt(3.986004418e14 / r0**3), rel=1e-14)
