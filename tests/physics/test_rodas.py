"""RODAS4 on the bead chain (integrate/rodas4.py, models/bead/implicit.py): tableau,
Jacobian, solver, runs.

1. The tableau: for y' = lambda y a Rosenbrock step is y_new = R(z) y, z = h lambda.
   Order 4 means R(z) - e^z = O(z^5), so halving z divides the defect by 2^5 = 32
   (within 15 % at z = 0.05..0.1, where the next term is z/6 of the leading one);
   the embedded order-3 solution y_new - K_6 likewise by 2^4. L-stability: R(-inf) = 0
   (stiffly accurate) and |R(iy)| <= 1 on the imaginary axis.
2. The Jacobian by column groups equals the column-by-column finite-difference
   Jacobian entry for entry (bitwise: the grouped evaluations perform the same
   floating-point operations on each row), and that Jacobian is exactly zero outside
   the structure the solver assumes: this is what makes the O(N) solve exact.
3. The structured solve of (I - c J) x = c r equals a dense LU solve to round-off
   amplified by the condition number (I + c^2 M^-1 K: ~1 + c^2 omega_max^2 < 1e3
   here): 1e-12 relative.
4. Whole runs converge to the tight explicit solution as the tolerance falls
   (an order-4 method: the error falls at least 10x per two decades of tolerance),
   and a retrieval makes the same bead removals at the same times within the
   difference the explicit run's own error allows.
"""
import numpy as np
import pytest

from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.integrate import rodas4 as rc
from tethersim.models import build_model
from tethersim.models.bead import implicit as chain
from tethersim.models.bead.problem import compiled_problem
from tethersim.scenario import scenario_from_dict

METHOD = "RODAS4-compiled-cartesian"


def stability(z, embedded=False):
    """R(z) of the tableau for y' = lambda y (autonomous, J = lambda)."""
    g = rc.GAMMA
    k = np.zeros(rc.N_STAGES, dtype=complex)
    y = 1.0
    for s in range(rc.N_STAGES):
        stage = y + sum(rc.A[s, j] * k[j] for j in range(s))
        rhs = z * stage + sum(rc.C[s, j] * k[j] for j in range(s))  # h f + sum C K (h = 1)
        k[s] = rhs / (1.0 / g - z)  # (1/(h gamma) - J) K = rhs, with h = 1, J = z
    y_new = y + sum(rc.M[j] * k[j] for j in range(rc.N_STAGES))
    return y_new - k[-1] if embedded else y_new


def test_tableau_order_and_l_stability():
    for embedded, order in ((False, 4), (True, 3)):
        d1 = abs(stability(0.1, embedded) - np.exp(0.1))
        d2 = abs(stability(0.05, embedded) - np.exp(0.05))
        assert d1 / d2 == pytest.approx(2.0 ** (order + 1), rel=0.15)
    assert abs(stability(-1e8)) < 1e-6
    for y in np.linspace(0.0, 100.0, 401):
        assert abs(stability(1j * y)) <= 1.0 + 1e-12
    assert abs(stability(-1.0) - np.exp(-1.0)) < 1e-3


def make(control=None, beads=12, system="orbiting", method="anchor", length="2 km"):
    data = {"system": {"kind": system},
            "model": {"kind": "bead", "beads": beads, "retrieval_method": method},
            "initial": {"length": length, "amplitude": ["20 m", "1 m", "20 m"],
                        "theta": "2 deg", "phi": "1 deg"},
            "control": control or {"law": "none"}}
    if system == "simplified":
        data["initial"] |= {"amplitude": ["20 m", "1 m", "0 m"], "phi": "0 deg"}
    sc = scenario_from_dict(data)
    return build_model(sc, build_control(sc))


CASES = {
    "constant": {},
    "lyapunov": {"control": {"law": "lyapunov", "final_length": "0.5 km"}},
    "program": {"control": {"law": "program", "length_rate": "-1 m/s",
                            "final_length": "0.5 km"}},
    "variable_mass": {"control": {"law": "lyapunov", "final_length": "0.5 km"},
                      "method": "variable_mass"},
    "simplified": {"system": "simplified",
                   "control": {"law": "lyapunov", "final_length": "0.5 km"}},
    "three_beads": {"beads": 3, "control": {"law": "lyapunov", "final_length": "0.5 km"}},
    "two_beads": {"beads": 2, "control": {"law": "lyapunov", "final_length": "0.5 km"}},
    "one_bead": {"beads": 1, "control": {"law": "lyapunov", "final_length": "0.5 km"}},
}


def problem_state(case):
    model = make(**CASES[case])
    prob = compiled_problem(model, "cartesian")
    z = prob.to_internal(model.initial_state())
    if model.control.mode == "tension":  # a running reel: the lagged rate state
        z[-1] = -0.3
    return model, prob, z


def dense_jacobian(prob, t, z, f0):
    m = z.size
    jac = np.empty((m, m))
    ftmp = np.empty(m)
    for c in range(m):
        w = z.copy()
        w[c] = z[c] + chain._delta(z[c])
        prob.rhs(t, w, prob.params, ftmp)
        jac[:, c] = (ftmp - f0) / (w[c] - z[c])
    return jac


def structured(prob, t, z):
    m = z.size
    n = (m - 1) // 6
    border, ni = chain._layout(n)
    cols = chain._border_columns(n, border)
    f0 = np.empty(m)
    prob.rhs(t, z, prob.params, f0)
    jb = np.empty((cols.size, m))
    ax = np.zeros((n, 3, 3, 3))
    av = np.zeros((n, 3, 3, 3))
    chain.jacobian(prob.rhs, prob.params, t, z, f0, n, cols, jb, ax, av, np.empty(m),
                   np.empty(m))
    return n, border, ni, cols, f0, jb, ax, av


def assemble(n, cols, jb, ax, av):
    """The dense Jacobian the structured parts stand for (exact position rows)."""
    m = 6 * n + 1
    jac = np.zeros((m, m))
    for k in range(3 * n):
        jac[k, 3 * n + k] = 1.0
    jac[:, cols] = jb.T
    for i in range(n):
        for dd in range(3):
            j = i + dd - 1
            if 1 <= j <= n - 2:
                jac[3 * n + 3 * i:3 * n + 3 * i + 3, 3 * j:3 * j + 3] = ax[i, dd]
                jac[3 * n + 3 * i:3 * n + 3 * i + 3, 3 * n + 3 * j:3 * n + 3 * j + 3] = av[i, dd]
    return jac


@pytest.mark.parametrize("case", list(CASES))
def test_grouped_jacobian_is_the_dense_one(case):
    model, prob, z = problem_state(case)
    t = 120.0
    n, border, ni, cols, f0, jb, ax, av = structured(prob, t, z)
    dense = dense_jacobian(prob, t, z, f0)
    got = assemble(n, cols, jb, ax, av)
    # position rows X' = V: the finite difference of an identity is 1 to rounding
    np.testing.assert_allclose(dense[:3 * n], got[:3 * n], rtol=0, atol=1e-6)
    np.testing.assert_array_equal(dense[3 * n:], got[3 * n:])


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("c", [0.01, 0.3, 3.0])
def test_structured_solve_is_dense_solve(case, c):
    model, prob, z = problem_state(case)
    n, border, ni, cols, f0, jb, ax, av = structured(prob, 120.0, z)
    m = z.size
    nb = 3 * border.size + 1
    k = max(ni, 1)
    dinv, w, u = np.empty((k, 3, 3)), np.empty((k, 3, 3)), np.empty((k, 3, 3))
    x, sinv = np.zeros((nb, k, 3)), np.empty((nb, nb))
    bi0, bi1 = np.zeros((3, 3)), np.zeros((3, 3))
    assert chain.factor(n, c, jb, ax, av, dinv, w, u, x, sinv, bi0, bi1)
    jac = assemble(n, cols, jb, ax, av)
    lhs = np.eye(m) - c * jac
    rng = np.random.default_rng(3)
    for _ in range(3):
        r = rng.standard_normal(m)
        out = np.empty(m)
        chain.solve(n, c, jb, ax, dinv, w, u, x, sinv, bi0, bi1, r, out,
                    np.empty((k, 3)), np.empty((k, 3)))
        ref = np.linalg.solve(lhs, c * r)
        assert np.max(np.abs(out - ref)) <= 1e-12 * np.max(np.abs(ref))


def run(model, method, t_end, rtol, atol, t_out):
    return integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out,
                             model.events(), method, rtol, atol, model.diverged)


def observables(model, seg):
    rows = [model.observables(t, y) for t, y in zip(seg.t, seg.y)]
    return {k: np.array([r[k] for r in rows]) for k in ("theta", "u_mid", "w_mid", "v_end")}


def test_converges_to_the_explicit_solution():
    model = make(beads=20, length="20 km")
    t_out = np.linspace(0.0, 600.0, 61)
    ref = observables(model, run(model, "DOP853-compiled", 600.0, 1e-11, 1e-14, t_out))
    errors, within = [], []
    for tol in (1e-5, 1e-7):
        seg = run(model, METHOD, 600.0, tol, tol, t_out)
        assert seg.status == "completed"
        got = observables(model, seg)
        errors.append(max(np.max(np.abs(got[k] - ref[k])) / np.ptp(ref[k]) for k in ref))
        # the tolerance in each observable's units: rtol of the bead positions (~ l) for
        # the lengths, rtol of a direction (1 rad) for the angle
        within.append(all(np.max(np.abs(got[k] - ref[k])) <= tol * (1.0 if k == "theta" else 20e3)
                          for k in ref))
    assert errors[1] < errors[0] / 10
    assert all(within)


def test_retrieval_removes_the_same_beads():
    """Lyapunov retrieval of 20 km on 20 beads: the first three removals happen at
    the tight explicit run's times, ever closer as the tolerance falls (order 4:
    at least 10x closer for two decades), and the explicit run at rtol 1e-8 is
    itself far closer than either (its error is not what is measured)."""
    control = {"law": "lyapunov", "final_length": "1 km", "ramp_time": "600 s"}

    def removals(method, tol, count=3):
        model = make(control=control, beads=20, length="20 km")
        t, y, times = 0.0, model.initial_state(), []
        while len(times) < count:
            seg = integrate_segment(model.rhs, t, y, 8000.0, np.array([]), model.events(),
                                    method, tol, tol, model.diverged)
            assert seg.status == "event" and seg.event == "bead_removal"
            t, y = seg.t_end, seg.y_end
            times.append(t)
            y = model.on_event(seg.event, t, y)
        return np.array(times)

    ref = removals("DOP853-compiled", 1e-11)
    own = np.max(np.abs(removals("DOP853-compiled", 1e-8) - ref))
    loose = np.max(np.abs(removals(METHOD, 1e-5) - ref))
    tight = np.max(np.abs(removals(METHOD, 1e-7) - ref))
    assert tight < loose / 10
    assert own < tight


def test_a_scenario_runs_on_it_end_to_end():
    """`tethersim run`'s path (simulate: segments, removals, the final-length stop) with
    run.method = RODAS4: the Fig. 7 retrieval on 10 beads ends as the default run does,
    at the final length after the same removals, at a time within the two runs' spread
    (rtol 1e-6 on positions ~20 km: the arrival within 1 s of 7750 s)."""
    from pathlib import Path

    from tethersim import load_scenario
    from tethersim.simulation import simulate

    fig7 = Path(__file__).resolve().parents[2] / "scenarios" / "fig7_retrieval.toml"

    def run_with(extra):
        sc = load_scenario(fig7, {"model.beads": 10} | extra)
        return simulate(sc)

    ref = run_with({})
    got = run_with({"run.method": METHOD, "run.rtol": 1e-6, "run.atol": 1e-6})
    assert got.attrs["integration_method"] == METHOD
    assert got.attrs["status"] == ref.attrs["status"] == "final_length"
    assert list(got.event_kind.values) == list(ref.event_kind.values)
    assert abs(got.attrs["end_time_s"] - ref.attrs["end_time_s"]) < 1.0
