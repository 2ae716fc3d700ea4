"""The exit direction at O in the measured-state record, against a direct computation.

The record's exit slots (control/base.py: EXIT_IN_PLANE ... EXIT_OUT_OF_PLANE_RATE)
are the tether's tangent at O relative to the line O -> subsatellite. Here they are
computed again from each model's state without control/exit.py:

- bead: the tangent is bead N's position (the shuttle-side link), the line is bead 1's;
  angles from their LVLH components in frame.body_axes, rates by central differences
  of those angles along the model's own right-hand side (h = 0.01 s: truncation
  h^2 |f'''| / 6 ~ 1e-13 rad/s for rates of ~1e-2 rad/s, round-off 1e-16 / h ~ 1e-14);
- Galerkin: the slope at O of the displacement field (u, y + v, w) evaluated from the
  shapes (basis.evaluate_shapes), by a second-order one-sided difference over
  h = 1e-5 l (truncation ~ h^2 (n pi / l)^2 ~ 1e-9 of the slope), rates along the rhs.

Each model's Python record (ControlInput) and its compiled record (the kernels'
record filling, native and Cartesian for the bead model) must agree with it.
"""
import numpy as np
import pytest

from tethersim.control import build_control
from tethersim.control.base import EXIT_SLOTS, STATE_NAMES
from tethersim.frame import body_axes, libration_angles
from tethersim.models import build_model
from tethersim.models.bead import problem as bead_problem
from tethersim.models.bead import problem_kernel as pk
from tethersim.models.galerkin import problem as galerkin_problem
from tethersim.models.galerkin.basis import evaluate_shapes
from tethersim.scenario import load_scenario

SCENARIO = "scenarios/fig7_damped.toml"
SLOTS = [STATE_NAMES.index(s) for s in EXIT_SLOTS]


def model_of(kind, basis="legendre"):
    over = {"model.kind": kind} | ({"model.beads": 8} if kind == "bead" else
                                   {"model.lateral_modes": 3, "model.longitudinal_modes": 2,
                                    "model.longitudinal_basis": basis})
    sc = load_scenario(SCENARIO, overrides=over)
    return build_model(sc, build_control(sc))


def angles_from_vectors(tangent, line):
    theta, phi = libration_angles(line)
    x_b, y_b, z_b = body_axes(theta, phi)
    return np.array([np.arctan2(tangent @ z_b, tangent @ y_b),
                     np.arctan2(tangent @ x_b, tangent @ y_b)])


def bead_angles(model, y):
    pos, _ = model.bead_states(y)
    return angles_from_vectors(pos[-1], pos[0])


def galerkin_angles(model, y):
    N = model.n_coordinates
    length = y[2 * N]
    A, B, C = model.modal(y)
    h = 1e-5
    phi, psi = evaluate_shapes(model.basis, np.array([0.0, h, 2 * h]))
    r = np.stack([phi @ A, np.array([0.0, h, 2 * h]) * length + psi @ B, phi @ C], axis=1)
    slope = (-3 * r[0] + 4 * r[1] - r[2]) / (2 * h * length)
    return np.array([np.arctan2(slope[2], slope[1]), np.arctan2(slope[0], slope[1])])


def direct(model, angles, t, y, h=1e-2):
    ydot = model.rhs(t, y)
    rate = (angles(model, y + h * ydot) - angles(model, y - h * ydot)) / (2 * h)
    return np.concatenate([angles(model, y), rate])


def check(got, want, what):
    tol = np.array([1e-11, 1e-11, 1e-9, 1e-9]) + 1e-7 * np.abs(want)
    assert np.all(np.abs(np.asarray(got) - want) <= tol), (what, got, want)


def test_bead_record_is_the_shuttle_side_link_direction():
    model = model_of("bead")
    n = model.n_beads
    prob = bead_problem.compiled_problem(model)
    p = prob.params.copy()
    for k, y in enumerate(bead_problem.check_states(model, 3, 4)):
        t = 100.0 * k
        want = direct(model, bead_angles, t, y)
        assert np.abs(want[:2]).max() > 1e-3  # a bent tether, not a trivial zero
        inp = model.control_input(t, y)
        check([getattr(inp, s) for s in EXIT_SLOTS], want, "python")
        yc = np.ascontiguousarray(y, dtype=float)
        st = pk._record(t, yc, p, n, False, pk.link_trig(yc, p, n), 0.0)
        check(st[SLOTS], want, "compiled native")
        z = np.ascontiguousarray(bead_problem.links_to_beads(yc, n))
        st = pk._record(t, z, p, n, True, pk._no_trig(p), 0.0)
        check(st[SLOTS], want, "compiled cartesian")


@pytest.mark.parametrize("basis", ["legendre", "monomial", "rod_modes"])
def test_galerkin_record_is_the_slope_at_the_shuttle(basis):
    """Every v basis: the monomials have a slope at O in xi^1 alone, the Legendre shapes
    and rod modes in every one (the record once read B_1 / l for all of them)."""
    model = model_of("galerkin", basis)
    prob = galerkin_problem.compiled_problem(model)
    p = prob.params.copy()
    N = model.n_coordinates
    for t, y in galerkin_problem.check_states(model, 3, 5):
        want = direct(model, galerkin_angles, t, y)
        q, dq, length, rate = model.split(y)
        inp = model._input(t, q, dq, length, rate)
        check([getattr(inp, s) for s in EXIT_SLOTS], want, "python")
        full = np.full(16, np.nan)
        galerkin_problem._measure(t, np.ascontiguousarray(y, dtype=float), p, N, length,
                                  rate, full)
        check(full[SLOTS], want, "compiled")
        if t == 0.0:
            assert np.abs(want[:2]).max() > 1e-3  # the initial bow: a bent tether


@pytest.mark.parametrize("kind", ["bead", "galerkin"])
def test_a_law_that_reads_nothing_of_it_leaves_the_record_as_before(kind):
    # the built-in laws read no exit slot: their compiled record is not touched
    from tethersim.control.compiled import compiled_law
    sc = load_scenario("scenarios/fig7_retrieval.toml", overrides={"model.kind": kind})
    law = compiled_law(build_control(sc))
    assert law.builtin and not any(law.reads & (1 << k) for k in SLOTS)
