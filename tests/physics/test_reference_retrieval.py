"""The plain Fig. 7 reference (benchmarks/reference_retrieval.py) and the bead model
have the same right-hand side.

The reference integrates Cartesian beads with numpy and solve_ivp and was written
independently of tethersim's link coordinates; benchmarks/bench_bead.py (section 6)
compares whole runs of the two. Here the equations themselves are compared at
Fig. 7 states with 15 beads (16 springs over 20 km): the initial state, random
link states with a running reel (compiled.check_states), the state at the first
bead removal and the state just after it (the model's on_event against the
reference's own removal rule). Accelerations and the lagged reel rate's
derivative are compared with BeadModel.rhs (link coordinates, mapped to
Cartesian) and with the compiled Cartesian kernel.

Tolerance, as for the compiled check (models/bead/problem.py): both sides
evaluate the same formulas, so they differ by round-off only, but
- the accelerations are differences of tension terms T/m that nearly cancel, so
  round-off is relative to that scale (max |rhs| + 2 max T max 1/m), and in the
  tension law rest_N = L_N EA / (EA + T) amplifies a relative error of L_N or T
  by L_N / (L_N - rest_N) ~ 1/strain ~ 1e3: 1e-12 of the scale;
- the Cartesian link vectors are differences of bead positions of up to
  l = 20 km, each carrying ~2 eps l of round-off that the stiffness EA/rest and
  1/m turn into acceleration: a floor of 4 eps l EA / min(rest) max(1/m)
  (~1e-10 m/s^2 here, against accelerations ~0.1-1 m/s^2);
- the reel rate's derivative (l' - s) / tau: 1e-12 of (|l'| + |s|) / tau.
A real difference in the equations (a bead mass, the anchor in the last link,
a sign of theta', the ramp, the fixed point) changes them by far more.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

from tethersim.integrate import integrate_segment
from tethersim.models.bead.problem import (check_states, compiled_problem,
                                            link_rates_to_beads, links_to_beads)

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import reference_retrieval as rr  # noqa: E402

EPS = np.finfo(float).eps
BEADS = 16  # springs over 20 km: 15 beads at the start


@pytest.fixture
def fig7():
    return rr.fig7_setup(BEADS)


def tolerances(model, t, y, dz_model):
    n = model.n_beads
    reel, _, lrate = model.reel_state(t, y)
    rest, inv_mass = model._layout(reel)[:2]
    ea = model.system.axial_stiffness
    tension = ea * np.abs(y[2 * n:3 * n] - rest) / rest
    acc = dz_model[3 * n:6 * n]
    scale = np.max(np.abs(acc)) + 2 * np.max(tension) * np.max(inv_mass)
    reach = np.max(np.abs(links_to_beads(y, n)[:3 * n]))
    floor = 4 * EPS * reach * ea / np.min(rest) * np.max(inv_mass)
    return 1e-12 * scale + floor, 1e-12 * (abs(lrate) + abs(y[-1])) / model.rate_filter


def assert_same_rhs(model, seg, p, t, y, z=None):
    """The reference's rhs at z (default: y in Cartesian) == the model's at y."""
    n = model.n_beads
    assert seg.size == n
    z = links_to_beads(y, n) if z is None else z
    dz_ref = rr.rhs(t, z, seg, p)
    dz_model = link_rates_to_beads(y, model.rhs(t, y), n)
    prob = compiled_problem(model, "cartesian")
    dz_comp = np.empty_like(z)
    prob.rhs(t, np.ascontiguousarray(z), prob.params, dz_comp)
    tol_acc, tol_reel = tolerances(model, t, y, dz_model)
    acc = slice(3 * n, 6 * n)
    for other in (dz_model, dz_comp):
        assert np.max(np.abs(dz_ref[acc] - other[acc])) <= tol_acc
        assert abs(dz_ref[-1] - other[-1]) <= tol_reel
    # the reel: anchor b and deployed length, to round-off of the tether length
    b, length, _, _ = rr.reel(t, z, seg, p)
    b_model, l_model, _ = model.reel_state(t, y)
    assert abs(b - b_model) <= 1e-12 * model.max_length
    assert abs(length - l_model) <= 1e-12 * model.max_length
    return np.max(np.abs(dz_ref[acc] - dz_model[acc])) / tol_acc


def test_same_rhs_at_initial_and_reeling_states(fig7):
    _, seg, p, _, model = fig7
    assert model.n_beads == BEADS - 1
    y0 = model.initial_state()
    for t in (0.0, 300.0):  # no ramp yet, half the ramp
        assert_same_rhs(model, seg, p, t, y0)
    for t, y in zip((100.0, 1e4), check_states(model, count=2)[1:]):
        assert_same_rhs(model, seg, p, t, y)


def test_same_rhs_across_the_first_bead_removal(fig7):
    z0, seg, p, sc, model = fig7
    rtol = sc.run.rtol
    seg_run = integrate_segment(model.rhs, 0.0, model.initial_state(), sc.duration, [],
                                model.events(), "DOP853-compiled", rtol, rtol * 1e-3,
                                model.diverged)
    assert seg_run.status == "event" and seg_run.event == "bead_removal"
    t, y = seg_run.t_end, seg_run.y_end
    assert abs(model.reel_state(t, y)[0]) <= 1e-9 * model.max_length  # b = 0
    assert_same_rhs(model, seg, p, t, y)
    n = model.n_beads
    z_after = rr.remove_bead(links_to_beads(y, n), n)  # the reference's removal
    y_after = model.on_event("bead_removal", t, y)  # the model's
    assert model.n_beads == n - 1
    # the same state: every remaining bead's position and velocity, and s, kept
    z_model = links_to_beads(y_after, n - 1)
    reach = np.max(np.abs(z_after[:3 * (n - 1)]))
    assert np.max(np.abs(z_model[:3 * (n - 1)] - z_after[:3 * (n - 1)])) <= 8 * EPS * reach
    assert z_model[-1] == z_after[-1]
    # and the same equations after it, from the reference's own state
    assert_same_rhs(model, seg[:-1], p, t, y_after, z_after)
    # the new last link keeps the commanded tension: the law's T, continuous but
    # for dT/dl times the jump of l (the chord of the two merged links)
    _, _, _, force_before = rr.reel(t, links_to_beads(y, n), seg, p)
    _, _, _, force_after = rr.reel(t, z_after, seg[:-1], p)
    tension_after = model.tensions(y_after, t)[-1]
    assert abs(tension_after - force_after) <= 1e-9 * force_after
    assert abs(force_after - force_before) <= 1e-3 * force_before
