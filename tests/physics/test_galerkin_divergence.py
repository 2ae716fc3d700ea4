"""The paper's divergence of the nonlinear Galerkin model in retrieval (docs/divergence.md).

With the lateral equations truncated at second order in the displacements (the tension
there EA v_y, the v equations keeping Eq. 4: departure `linear_lateral`) the retrievals
of Figs. 7 and 8 diverge abruptly, earlier with more modes; the exact formulation runs
through the same span. Measured (scripts/divergence_map.py): Fig. 8 diverges at 0.447,
0.373 and 0.314 orbit with (1, 1), (2, 2) and (3, 3) modes, Fig. 7 (3, 3) at 0.144 orbit.
"""
import pytest

import tethersim
from tethersim.scenario import load_scenario


def _run(case, modes, duration, departures=()):
    over = {"model.kind": "galerkin", "model.nonlinear": True,
            "model.lateral_modes": modes[0], "model.longitudinal_modes": modes[1],
            "run.duration": duration}
    if departures:
        over["model.galerkin_departures"] = list(departures)
    return tethersim.simulate(load_scenario(f"scenarios/{case}.toml", overrides=over))


def test_second_order_lateral_equations_diverge_earlier_with_more_modes():
    one = _run("fig8_simplified_retrieval", (1, 1), "0.6 orbit", ["linear_lateral"])
    three = _run("fig8_simplified_retrieval", (3, 3), "0.6 orbit", ["linear_lateral"])
    assert one.attrs["status"] == "diverged" and three.attrs["status"] == "diverged"
    # mid-retrieval, not at the start: the tether well below its 20 km
    assert 0.2 < three.attrs["divergence_orbits"] < one.attrs["divergence_orbits"] < 0.6
    assert float(three.length[-1]) < 15e3


def test_exact_formulation_runs_through_the_same_retrieval():
    exact = _run("fig8_simplified_retrieval", (3, 3), "0.6 orbit")
    assert exact.attrs["status"] == "completed"
    assert float(exact.orbits[-1]) == pytest.approx(0.6)


def test_orbiting_retrieval_diverges_with_second_order_lateral_equations_only():
    departed = _run("fig7_retrieval", (3, 3), "0.3 orbit", ["linear_lateral"])
    exact = _run("fig7_retrieval", (3, 3), "0.3 orbit")
    assert departed.attrs["status"] == "diverged"
    assert departed.attrs["divergence_orbits"] < 0.3
    assert exact.attrs["status"] == "completed"


@pytest.mark.slow
def test_divergence_point_stops_moving_beyond_five_modes():
    """Fig. 9: measured 0.314, 0.269 and 0.269 orbit at (3, 3), (5, 5), (7, 7)."""
    t = {n: _run("fig8_simplified_retrieval", (n, n), "0.5 orbit",
                 ["linear_lateral"]).attrs["divergence_orbits"] for n in (3, 5, 7)}
    assert t[5] < t[3] - 0.02
    assert abs(t[7] - t[5]) < 0.01


@pytest.mark.slow
def test_strong_tip_condition_diverges_but_later_with_more_modes():
    """Eq. (8b) in strong form (strong_tip) diverges too, not with the paper's ordering:
    measured 0.524 and 0.796 orbit at (1, 1) and (3, 3) in Fig. 8; the exact model runs
    through (test_exact_formulation_runs_through_the_same_retrieval)."""
    one = _run("fig8_simplified_retrieval", (1, 1), "0.9 orbit", ["strong_tip"])
    three = _run("fig8_simplified_retrieval", (3, 3), "0.9 orbit", ["strong_tip"])
    assert one.attrs["status"] == "diverged" and three.attrs["status"] == "diverged"
    assert 0.3 < one.attrs["divergence_orbits"] < three.attrs["divergence_orbits"] < 0.9
