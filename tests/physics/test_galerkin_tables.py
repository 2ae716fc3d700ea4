"""kernel_tables.galerkin_solve_tables: the Galerkin right-hand side as table products.

- Equal to kernel.galerkin_solve_structured (the node loop, M in closed form) and to
  the LU of kernel.galerkin_solve at random states, (7, 7) modes, both longitudinal
  bases that use it, orbiting and simplified, with and without damping and with a
  kinematic departure (whose tables the rows are made from): within the round-off of
  the sums and the solve.
- The compiled table path keeps its arrays in the problem's workspace (p[WORK]): what
  `solve` hands back is its own, not overwritten by the next call.
- The Fig. 9 (7, 7) retrieval's first 0.02 orbit on the compiled DOP853 by the table
  path and by the node loop (p[STRUCTURED] 2 and 1, one problem) agree within their
  integration errors (each one's change from rtol 1e-8 to 1e-10).
"""
from pathlib import Path

import numpy as np
import pytest

from tethersim import load_scenario
from tethersim.control import build_control
from tethersim.integrate.compiled import integrate_compiled
from tethersim.models import build_model
from tethersim.models.galerkin.kernel import (_assemble, galerkin_solve,
                                              galerkin_solve_structured)
from tethersim.models.galerkin.kernel_tables import galerkin_solve_tables
from tethersim.models.galerkin.problem import STRUCTURED, compiled_problem, solve

ROOT = Path(__file__).resolve().parents[2]


def _model(path, variant, basis, **extra):
    sc = load_scenario(ROOT / "scenarios" / path, variant=variant,
                       overrides={"model.lateral_modes": 7, "model.longitudinal_modes": 7,
                                  "model.longitudinal_basis": basis, **extra})
    return build_model(sc, build_control(sc))


def _args(model, y, damping):
    N = model.n_coordinates
    return ((y[:N], y[N:2 * N], float(y[2 * N]), -2.0) + model._params
            + tuple(model.env.compiled_parameters()) + (0.0, model._force_block, 0.0,
                                                        damping))


@pytest.mark.parametrize("departures", [[], ["fixed_y_rates"]])
@pytest.mark.parametrize("system", ["orbiting", "simplified"])
@pytest.mark.parametrize("basis", ["legendre", "rod_modes"])
def test_tables_equal_the_node_loop(system, basis, departures, random_galerkin_state):
    path = "fig7_models.toml" if system == "orbiting" else "fig8_simplified_retrieval.toml"
    model = _model(path, "Nonlinear Galerkin", basis,
                   **{"model.galerkin_departures": departures})
    assert model._solver is galerkin_solve_tables
    rng = np.random.default_rng(7)
    N = model.n_coordinates
    for damping in (0.0, 2.0e3):
        for _ in range(3):
            y = random_galerkin_state(model, rng, libration_rates=True)
            rest = _args(model, y, damping)
            loop = galerkin_solve_structured(*model._tables, *rest)
            lu = galerkin_solve(*model._tables, *rest)
            fast = galerkin_solve_tables(*model._tables, model._rows, *rest)
            M = _assemble(*model._tables, *rest)[0]
            s0 = 0 if model.env.librating else 2
            # the round-off of a solve (N cond(M) eps, kernel.py's two solves differ by
            # less), with the sums over the ~60 nodes in another order: a few eps more
            bound = 10 * N * np.linalg.cond(M[s0:, s0:]) * np.finfo(float).eps
            for ref in (loop, lu):
                for a, b in zip(ref, fast):
                    a, b = np.atleast_1d(a), np.atleast_1d(b)
                    assert np.abs(a - b).max() <= bound * np.abs(a).max()


def _retrieval(prob, y0, rtol, t_end):
    t_out = np.linspace(0.0, t_end, 11)
    seg = integrate_compiled(prob, 0.0, y0, t_end, t_out, rtol=rtol, atol=rtol * 1e-3)
    assert seg.status == "completed"
    return np.array(seg.y)


def test_short_77_retrieval_matches_the_node_loop():
    model = _model("fig9_modes.toml", "Nonlinear Galerkin (7, 7)", "rod_modes")
    orbit = 2 * np.pi / model.system.omega
    t_end = 0.02 * orbit
    y0 = model.initial_state()
    runs = {}
    for mode in (1.0, 2.0):  # the node loop, the tables
        prob = compiled_problem(model)
        prob.params[STRUCTURED] = mode
        runs[mode] = {r: _retrieval(prob, y0, r, t_end) for r in (1e-8, 1e-10)}
    N = model.n_coordinates
    err = (np.abs(runs[1.0][1e-8] - runs[1.0][1e-10])
           + np.abs(runs[2.0][1e-8] - runs[2.0][1e-10])).max(axis=0)
    diff = np.abs(runs[1.0][1e-8] - runs[2.0][1e-8]).max(axis=0)
    scale = np.abs(runs[1.0][1e-10]).max(axis=0)
    assert np.abs(runs[1.0][1e-8][-1, 2 * N] - y0[2 * N]) > 1.0  # the reel moved
    assert np.all(diff <= 2 * err + 1e-12 * scale)


def test_solve_hands_back_its_own_arrays():
    model = _model("fig9_modes.toml", "Nonlinear Galerkin (7, 7)", "rod_modes")
    prob = compiled_problem(model)
    N = model.n_coordinates
    y0 = model.initial_state()
    y1 = y0.copy()
    y1[2:N] += 1.0  # another state: other accelerations
    first = solve(0.0, y0, prob.params)
    kept = [first[0].copy(), first[1].copy()]
    second = solve(0.0, y1, prob.params)
    assert not np.array_equal(second[0], kept[0])
    assert np.array_equal(first[0], kept[0]) and np.array_equal(first[1], kept[1])
    again = solve(0.0, y0, prob.params)  # the workspace holds no state between calls
    assert np.array_equal(again[0], kept[0]) and np.array_equal(again[1], kept[1])
