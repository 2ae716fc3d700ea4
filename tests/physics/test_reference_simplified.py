"""The plain Fig. 8 references against the models: the 40-bead chain
(benchmarks/reference_simplified.py) against BeadModel, the nonlinear Galerkin (3, 3)
(benchmarks/reference_galerkin.py) against GalerkinModel, the simplified retrieval's
first 2000 s.

The reference integrates Cartesian beads in uniform gravity with numpy and solve_ivp
DOP853, restarted at each bead removal, written independently of tethersim's link
coordinates; only its initial state and parameters come from tethersim's set-up.
Both integrate the same equations, so l(t) and w(l/2) must agree within the two
runs' integration errors. Each run's error is bounded by its change from a ten times
looser tolerance (both errors fall about tenfold a decade here, so that change
overestimates the tighter run's error about tenfold).
"""
import sys
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import reference_galerkin as rg  # noqa: E402
import reference_simplified as rs  # noqa: E402
import work_precision as wp  # noqa: E402

T_END = 2000.0
T_OUT = np.arange(0.0, T_END, 10.0)
KEYS = ("length", "w_mid")


def model_run(tol):
    sc = tethersim.load_scenario(rs.SCENARIO, {"model.kind": "bead", "model.beads": 40,
                                               "run.duration": f"{T_END} s"})
    return wp.reel_loop(build_model(sc, build_control(sc)), "DOP853-compiled", T_END, tol,
                        tol * 1e-3, T_OUT, KEYS)


def plain_run(tol):
    res = rs.retrieve(40, T_END, T_OUT, tol, tol * 1e-3)
    return {"t": res["t"]} | {k: res["obs"][k] for k in KEYS}, res["events"]


def differences(a, b):
    assert np.array_equal(np.round(a["t"], 6), np.round(b["t"], 6))
    return np.array([np.max(np.abs(a[k] - b[k])) for k in KEYS])


@pytest.mark.slow
def test_plain_fig8_bead_retrieval_follows_the_model():
    model_tight, model_loose = model_run(1e-10), model_run(1e-9)
    plain_tight, events = plain_run(1e-8)
    plain_loose, _ = plain_run(1e-7)
    # bead removals all along the run: the restarts are exercised
    removals = [e for e in events if e[1] == "removal"]
    assert len(removals) >= 10
    bound = differences(plain_tight, plain_loose) + differences(model_tight, model_loose)
    diff = differences(plain_tight, model_tight)
    assert np.all(diff <= bound), (diff, bound)
    # the retrieval moved: l from 20 km to under 10 km, w(l/2) of the order of 100 m
    assert plain_tight["length"][-1] < 0.5 * plain_tight["length"][0]
    assert np.max(np.abs(plain_tight["w_mid"])) > 50.0


# --------------------------------------------------------------------- Galerkin (3, 3)

EPS = np.finfo(float).eps
# round-off of the plain model's 10 x 10 solve, N cond eps: its matrix (monomial test
# functions, the reel row) has condition 1e5 to 5e5 at these states (measured; the
# model's, with orthonormalised v test functions, is smaller)
SOLVE_ROUND_OFF = 10 * 5e5 * EPS


def galerkin_model_run(tol):
    sc = tethersim.load_scenario(rg.SCENARIO, {"model.kind": "galerkin", "model.nonlinear": True,
                                               "run.duration": f"{T_END} s"})
    return wp.reel_loop(build_model(sc, build_control(sc)), "DOP853-compiled", T_END, tol,
                        tol * 1e-3, T_OUT, KEYS)


def random_state(rng, z0):
    """A state of the retrieval's size: modes of metres, rates of cm/s, l in 1-20 km."""
    z = z0.copy()
    z[:9] = rng.normal(0.0, [30, 30, 30, 3, 1, 0.3, 100, 30, 30])
    z[9:18] = rng.normal(0.0, 0.05, 9)
    z[18:] = rng.uniform(1e3, 2e4), rng.normal(0.0, 5.0)
    return z


def test_plain_galerkin_quadrature_is_converged():
    """48 Gauss nodes against 96: the right-hand side changes by the solve's round-off
    only."""
    z0, tb, p, _ = rg.fig8_setup()
    fine = rg.Tables(tb.n, tb.nl, 2 * rg.QUAD)
    rng = np.random.default_rng(8)
    for z in (z0, random_state(rng, z0), random_state(rng, z0)):
        d, d2 = rg.rhs(100.0, z, tb, p), rg.rhs(100.0, z, fine, p)
        assert np.max(np.abs(d - d2)) <= SOLVE_ROUND_OFF * np.max(np.abs(d))


def to_model_state(z):
    """The plain state [A, B, C, rates, l, l'] in GalerkinModel's layout (theta, phi
    and their rates first in each half, zero in the simplified system)."""
    return np.concatenate([[0.0, 0.0], z[:9], [0.0, 0.0], z[9:18], z[18:]])


def test_plain_galerkin_has_the_models_equations():
    """The right-hand sides at the initial state and at random ones: the modal
    accelerations and l'' agree to the round-off of the two 10 x 10 solves, relative to
    the largest acceleration."""
    z0, tb, p, sc = rg.fig8_setup()
    model = build_model(sc, build_control(sc))
    assert np.array_equal(to_model_state(z0), model.initial_state())
    rng = np.random.default_rng(80)
    for t, z in [(0.0, z0)] + [(rng.uniform(0, 3000), random_state(rng, z0)) for _ in range(4)]:
        dz, dy = rg.rhs(t, z, tb, p), model.rhs(t, to_model_state(z))
        mine = np.concatenate([dz[9:18], dz[-1:]])
        theirs = np.concatenate([dy[13:22], dy[-1:]])
        assert np.max(np.abs(mine - theirs)) <= SOLVE_ROUND_OFF * np.max(np.abs(mine))


@pytest.mark.slow
def test_plain_galerkin_fig8_retrieval_follows_the_model():
    """The plain Galerkin (3, 3), derived from the paper's equations and sharing no code
    with GalerkinModel, against the model over the first 2000 s of Fig. 8: l(t) and
    w(l/2) of the two tight runs (plain rtol 1e-10, model 1e-11) within the sum of
    their integration errors, each bounded by its change from a ten times looser
    tolerance (errors fall about tenfold a decade: a generous bound; the looser plain
    runs' errors are not monotone in rtol between 1e-7 and 1e-8, so they are not used)."""
    model_tight, model_loose = galerkin_model_run(1e-11), galerkin_model_run(1e-10)
    plain = {tol: rg.retrieve(T_END, T_OUT, tol, tol * 1e-3) for tol in (1e-10, 1e-9)}
    bound = differences(plain[1e-10], plain[1e-9]) + differences(model_tight, model_loose)
    diff = differences(plain[1e-10], model_tight)
    assert np.all(diff <= bound), (diff, bound)
    assert plain[1e-10]["length"][-1] < 0.5 * plain[1e-10]["length"][0]
    assert np.max(np.abs(plain[1e-10]["w_mid"])) > 50.0
