"""The plain Fig. 8 bead reference (benchmarks/reference_simplified.py) against the
bead model: the same 40-bead simplified retrieval, first 2000 s.

The reference integrates Cartesian beads in uniform gravity with numpy and solve_ivp
DOP853, restarted at each bead removal, written independently of tethersim's link
coordinates; only its initial state and parameters come from tethersim's set-up.
Both integrate the same equations, so l(t) and w(l/2) must agree within the two
runs' integration errors. Each run's error is bounded by its change from a ten times
looser tolerance (both errors fall about tenfold a decade here, so that change
overestimates the tighter run's error about tenfold). A wrong equation (the law's
static term, a bead mass, the subsatellite's constraint, the removal rule) moves l by
metres over 2000 s, against bounds of millimetres.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.models import build_model

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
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
