"""The compiled DOP853 path against scipy's DOP853 on the bead model (Fig. 5 case).

Tolerances. Both are DOP853 with the same rtol, atol, tableau and step control,
so each has a global error of the order of its local error target, ~ rtol times
the size of the state (the chain is well conditioned over 0.05 orbit: no
chaotic growth on this horizon). For bead positions the size is the tether
length l, so |compiled - exact| and |scipy - exact| are both ~ rtol l, and we
require both errors <= 10 rtol l (the factor 10 covers the error growth over
the ~10^3 steps), measured against a tight-tolerance (rtol 1e-12) solution. In
practice the errors are far below that bound (the lengths and angles carry
their own, smaller, rtol |y| scales), so we also require the sharper, derived
comparison: the compiled error is at most twice scipy's, and the two differ by
less than scipy's own error (same algorithm and steps: only round-off differs).

The Jacobi integral: its discrete drift is the integration error projected on
it, again ~ rtol times the size of its terms (the effective potential
3/2 Omega^2 sum m_i Y_i^2 dominates); the compiled path must conserve it as
well as scipy does (within a factor 2, plus that round-off floor).
"""
import numpy as np
import pytest

from tethersim import load_scenario
from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.models.bead.problem import compiled_problem, compiled_rhs_parts

RTOL = 1e-8


def fig5_model(beads=6, overrides=None):
    sc = load_scenario("scenarios/fig5_constant_length.toml",
                       {"model.beads": beads} | (overrides or {}))
    return build_model(sc, build_control(sc))


def run(model, method, rtol, fraction=0.05):
    period = model.system.orbit_period
    t_end = fraction * period
    t_out = np.linspace(0.0, t_end, 41)
    seg = integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out,
                            model.events(), method, rtol, rtol * 1e-3, model.diverged)
    assert seg.status == "completed", seg.message
    pos = np.array([model.bead_states(y)[0] for y in seg.y])
    jac = np.array([model.jacobi(t, y) for t, y in zip(seg.t, seg.y)])
    return seg, pos, jac


@pytest.fixture(scope="module")
def runs():
    model = fig5_model()
    return model, {m: run(model, m, RTOL) for m in ("DOP853-compiled", "DOP853")}, \
        run(model, "DOP853-compiled", 1e-12)


def test_bead_positions_agree_with_scipy(runs):
    model, res, (_, tight, _) = runs
    (seg_c, pos_c, _), (seg_s, pos_s, _) = res["DOP853-compiled"], res["DOP853"]
    assert np.array_equal(seg_c.t, seg_s.t)
    length = model.chain.length
    tol = 10 * RTOL * length
    err_c = np.max(np.abs(pos_c - tight))
    err_s = np.max(np.abs(pos_s - tight))
    # the a-priori bound, for both
    assert max(err_c, err_s) <= tol
    # and the sharper one: as accurate as scipy, and closer to scipy than either is
    # to the exact solution (same steps, so they differ by round-off growth only)
    assert err_c <= 2 * err_s
    assert np.max(np.abs(pos_c - pos_s)) <= err_s
    # the comparison is not vacuous: the motion over the run is >> tol
    assert np.max(np.abs(pos_s - pos_s[0])) > 1e4 * tol


def test_jacobi_conserved_as_well_as_scipy(runs):
    model, res, _ = runs
    _, pos, jac_c = res["DOP853-compiled"]
    jac_s = res["DOP853"][2]
    mass = model.chain.masses()
    w2 = model.system.omega ** 2
    floor = RTOL * 1.5 * w2 * np.sum(mass * pos[0, :, 1] ** 2)
    drift_c = np.max(np.abs(jac_c - jac_c[0]))
    drift_s = np.max(np.abs(jac_s - jac_s[0]))
    assert drift_c <= 2 * drift_s + floor


def test_same_steps_as_scipy(runs):
    """Same algorithm: the step sequences coincide (up to round-off in the error norm)."""
    _, res, _ = runs
    n_c, n_s = res["DOP853-compiled"][0].n_steps, res["DOP853"][0].n_steps
    assert abs(n_c - n_s) <= 0.01 * n_s + 2


def test_compiled_rhs_is_model_rhs():
    model = fig5_model(beads=5)
    prob = compiled_problem(model)  # raises if they disagree
    y = model.initial_state()
    out = np.empty_like(y)
    prob.rhs(0.0, y, prob.params, out)
    assert np.array_equal(out, model.rhs(0.0, y))
    parts = compiled_rhs_parts(model)
    assert parts.n == 5 and parts.inv_mass[-1] == 0.0


def test_simplified_system_with_slack():
    """Uniform gravity and slack links go through the same compiled path."""
    model = fig5_model(beads=4)
    from tethersim.models.bead import BeadModel, equilibrium_state
    from tethersim.system import System
    system = System(kind="simplified", gravity=9.81)
    y0 = equilibrium_state(system, model.chain)
    y0[3:6] += 0.01  # some swing
    simple = BeadModel(system, model.chain, y0, slack=True)
    t_out = np.linspace(0.0, 20.0, 5)
    a = integrate_segment(simple.rhs, 0.0, y0, 20.0, t_out, (), "DOP853-compiled", RTOL, 1e-11)
    b = integrate_segment(simple.rhs, 0.0, y0, 20.0, t_out, (), "DOP853", RTOL, 1e-11)
    pa = np.array([simple.bead_states(y)[0] for y in a.y])
    pb = np.array([simple.bead_states(y)[0] for y in b.y])
    assert np.max(np.abs(pa - pb)) <= 10 * RTOL * model.chain.length


def test_length_changing_model_is_refused():
    model = fig5_model(beads=4)

    class Mode:
        mode = "length_rate"
    model.control = Mode()
    with pytest.raises(NotImplementedError):
        compiled_problem(model)


def test_cartesian_form_integrates_the_same_chain(runs):
    """DOP853-compiled-cartesian: same chain, error control on bead positions.

    Its rtol applies to positions ~ l, so its error is larger than that of the
    link-coordinate runs (whose angles carry finer error scales), but within the
    same a-priori bound 10 rtol l; and against scipy's DOP853 on the same
    Cartesian equations (a plain numpy rhs) it takes the same steps and differs
    by less than its own error.
    """
    model, _, (_, tight, _) = runs
    seg, pos, jac = run(model, "DOP853-compiled-cartesian", RTOL)
    length = model.chain.length
    err = np.max(np.abs(pos - tight))
    assert err <= 10 * RTOL * length

    prob = compiled_problem(model, "cartesian")
    n = model.n_beads

    def plain(t, z):
        out = np.empty_like(z)
        prob.rhs(t, z, prob.params, out)
        return out
    z0 = prob.to_internal(model.initial_state())
    t_out = seg.t
    ref = integrate_segment(plain, 0.0, z0, t_out[-1], t_out, (), "DOP853", RTOL, RTOL * 1e-3)
    pos_ref = np.array([z[:3 * n].reshape(n, 3) for z in ref.y])
    assert abs(ref.n_steps - seg.n_steps) <= 0.01 * ref.n_steps + 2
    assert np.max(np.abs(pos - pos_ref)) <= err
