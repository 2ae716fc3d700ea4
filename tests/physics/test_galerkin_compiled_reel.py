"""The compiled DOP853 on reeling Galerkin models: equations, events, runs vs scipy.

1. The compiled right-hand side (models/galerkin/problem.py) calls the same compiled
   galerkin_solve as GalerkinModel.rhs and evaluates the control laws with the
   bitwise-equal expressions of control/compiled.py, then forms l'' and the
   accelerations z0 + l'' z1 with the model's expressions in the model's order. The
   two can differ only where the compiler schedules the inlined solve differently;
   without fast-math it may not reassociate, so a difference is an ulp of an
   assembled entry (a sum over <= ~100 quadrature nodes) amplified by the condition
   of the mass matrix (~4e2) and by the cancellation in l'' (Eq. 8a under a tension
   law, the finite difference of a length-rate law): problem.CHECK_RTOL = 1e-11 of
   the scale of those terms (problem.compare_with_model). Measured: bitwise equal.
2. Whole runs through the compiled and the scipy path at the same rtol/atol run the
   same algorithm (a port of scipy's DOP853) on the same equations. Their steps are
   the same except where the error estimate is itself round-off: in the first, tiny
   steps from the initial step (6e-5 s) the error norm is a difference of nearly
   equal stages, which the compiled loop forms with FMA and numpy without; scipy
   against itself with l(0) changed by 1e-15 takes a third step 33 % shorter. From
   there on each path takes the steps its own error control dictates (step counts
   within 1 %), and the two differ by their integration errors, ~ rtol times each
   component's scale: we allow 10 (rtol scale + atol) with the scale of bound_of
   (angles 1 rad, modal coordinates and l the largest length, rates the largest of
   their group). Measured: up to 0.3 of it in the rates of the monomial longitudinal
   coordinates B_i (large alternating coefficients of a small field, the fastest
   motion), below 0.02 in every other component. An event time differs by the state
   difference over the rate of its g, here 10 rtol l / |l'| (final_length,
   g = l - l_f).
"""
from pathlib import Path

import numpy as np
import pytest

from tethersim import simulate
from tethersim.control import build_control
from tethersim.control.base import ControlLaw
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.models.galerkin import GalerkinModel
from tethersim.models.galerkin import problem as gp
from tethersim.scenario import load_variants, scenario_from_dict
from tethersim.simulation import integration_method
from tethersim.system import System

RTOL = 1e-8
ATOL = RTOL * 1e-3  # simulate()'s default
SCEN = Path(__file__).resolve().parents[2] / "scenarios"

LAWS = {
    "none": {"law": "none"},
    "program_retrieval": {"law": "program", "length_rate": "-2.6 m/s", "final_length": "1 km"},
    "program_deployment": {"law": "program", "length_rate": "0.7 m/s", "final_length": "20 km"},
    "program_exponential": {"law": "program", "time_constant": "2000 s",
                            "final_length": "1 km"},
    "rupp": {"law": "rupp", "final_length": "1 km"},
    "lyapunov": {"law": "lyapunov", "final_length": "1 km", "ramp_time": "600 s"},
}


def make(control, system="orbiting", modes=(3, 3), nonlinear=True, length=None, run=None,
         amplitude=100.0):
    if length is None:
        length = "1 km" if control.get("length_rate", "").startswith("0.7") else "20 km"
    a = amplitude
    initial = {"length": length, "amplitude": [f"{a} m", f"{a / 100} m", f"{a} m"],
               "theta": "2 deg", "phi": "1 deg"}
    sysd = {"kind": system}
    if system == "simplified":
        initial |= {"amplitude": ["0 m", f"{a / 100} m", f"{a} m"], "theta": "0 deg",
                    "phi": "0 deg"}
        sysd["reference_length"] = "20 km"
    data = {"system": sysd,
            "model": {"kind": "galerkin", "lateral_modes": modes[0],
                      "longitudinal_modes": modes[1], "nonlinear": nonlinear},
            "initial": initial, "control": control,
            "run": {"duration": "1 orbit", "rtol": RTOL} | (run or {})}
    sc = scenario_from_dict(data)
    return build_model(sc, build_control(sc))


def assert_rhs_equal(model, count=4, seed=1):
    """Compiled rhs, events and divergence test == the model's at check_states."""
    prob = gp.compiled_problem(model)  # runs the built-in check too
    worst = 0.0
    for t, y in gp.check_states(model, count, seed):
        got, ref, scale = gp.compare_with_model(model, prob, y, t)
        assert got.shape == ref.shape == (model.n_states,)
        assert np.all(np.abs(got - ref) <= gp.CHECK_RTOL * scale)
        worst = max(worst, float(np.max(np.abs(got - ref))))
        names = [ev.name for ev in model.events()]
        assert set(names) <= set(prob.event_names)
        for name, g_model, g in gp.compare_events(model, prob, y, t):
            assert g == pytest.approx(g_model, rel=0, abs=1e-12 * model.max_length), name
        assert (gp._diverged(prob, y) > 0) == model.diverged(y)
    return prob, worst


# -- the equations ---------------------------------------------------------------------
@pytest.mark.parametrize("system", ["orbiting", "simplified"])
@pytest.mark.parametrize("nonlinear", [True, False], ids=["nonlinear", "linear"])
@pytest.mark.parametrize("law", list(LAWS))
def test_compiled_rhs_is_model_rhs(law, nonlinear, system):
    model = make(LAWS[law], system, nonlinear=nonlinear)
    prob, worst = assert_rhs_equal(model)  # worst measured: 0 (bitwise)
    reel = {"none": gp.FIXED, "tension": gp.TENSION}.get(model.control.mode, gp.LENGTH_RATE)
    assert prob.info["reel"] == reel


@pytest.mark.parametrize("modes", [(7, 7), (2, 1), (1, 1)])
@pytest.mark.parametrize("law", ["program_exponential", "lyapunov"])
def test_compiled_rhs_other_mode_counts(modes, law):
    for system in ("orbiting", "simplified"):
        assert_rhs_equal(make(LAWS[law], system, modes=modes))


def test_tension_law_stop_at_final_length_event():
    """A tension law's final_length fires at its arrival length (0.1 % from l_f)."""
    model = make(LAWS["lyapunov"], run={"stop_at_final_length": True})
    assert [e.name for e in model.events()] == ["length_floor", "final_length"]
    prob, _ = assert_rhs_equal(model)
    assert prob.params[gp.ARRIVAL] == pytest.approx(1001.0)
    # without stop_at_final_length a tension law has no final_length event: never fires
    free = make(LAWS["lyapunov"])
    assert [e.name for e in free.events()] == ["length_floor"]
    assert np.isnan(gp.compiled_problem(free).params[gp.ARRIVAL])


def test_holding_law():
    """After final_length a length-rate law holds l_f: the problem built again is fixed."""
    model = make(LAWS["program_retrieval"])
    y = model.initial_state()
    assert gp.compiled_problem(model).info["reel"] == gp.LENGTH_RATE
    model.on_event("final_length", 100.0, y)
    assert model.holding
    prob, _ = assert_rhs_equal(model)
    assert prob.info["reel"] == gp.FIXED and np.isnan(prob.params[gp.ARRIVAL])
    out = np.empty_like(y)
    prob.rhs(100.0, y, prob.params, out)
    assert out[-1] == 0.0


class ConstantTension(ControlLaw):
    mode = "tension"
    name = "constant_tension"

    def tension(self, inp):
        return 40.0


def test_unknown_law_is_refused_and_runs_on_scipy():
    model = GalerkinModel(System(), 2, 2, control=ConstantTension(), length_rate=-1.0)
    with pytest.raises(NotImplementedError):
        model.compiled_problem()
    sc = scenario_from_dict({"model": {"kind": "galerkin"}})
    assert integration_method(sc, model) == "DOP853"
    assert integration_method(sc, make(LAWS["lyapunov"])) == "DOP853-compiled"
    chosen = scenario_from_dict({"model": {"kind": "galerkin"}, "run": {"method": "DOP853"}})
    assert integration_method(chosen, make(LAWS["lyapunov"])) == "DOP853"


def test_every_galerkin_scenario_variant_runs_compiled_by_default():
    cases = [(p.stem, label, sc) for p in sorted(SCEN.glob("*.toml"))
             for label, sc in load_variants(p) if sc.model.kind == "galerkin"]
    assert len(cases) >= 12
    for stem, label, sc in cases:
        model = build_model(sc, build_control(sc))
        assert integration_method(sc, model) == "DOP853-compiled", (stem, label)


# -- whole runs --------------------------------------------------------------------------
def run(model, method, t_end, t_out):
    """Segments to t_end, applying on_event as simulate() does: (events, states, steps)."""
    t, y = 0.0, model.initial_state()
    events, ts, ys, steps = [], [], [], 0
    while True:
        seg = integrate_segment(model.rhs, t, y, t_end, t_out, model.events(), method, RTOL,
                                ATOL, model.diverged)
        assert seg.status in ("event", "completed"), seg.message
        steps += seg.n_steps
        ts += list(seg.t)
        ys += list(seg.y)
        t, y = seg.t_end, seg.y_end
        if seg.status != "event":
            return events, np.array(ts), np.array(ys), steps
        events.append((seg.event, t))
        y = model.on_event(seg.event, t, y)
        if y is None:
            return events, np.array(ts), np.array(ys), steps
        t_out = t_out[t_out > t]


def bound_of(model, ys):
    """10 (rtol scale + atol) per state component (module doc): angles 1 rad, modal
    coordinates and l the largest length, rates the largest of their group (angle
    rates, modal rates: one coupled, error-controlled vector; l')."""
    N, n, nl = model.n_coordinates, model.basis.n, model.basis.nl
    top = np.max(ys[:, 2 * N])
    scale = np.empty(ys.shape[1])
    scale[:2] = 1.0
    scale[2:N] = top
    scale[2 * N:] = np.max(np.abs(ys[:, 2 * N:]))
    scale[N:N + 2] = np.max(np.abs(ys[:, N:N + 2]))
    scale[N + 2:2 * N] = np.max(np.abs(ys[:, N + 2:2 * N]))
    scale[2 * N] = top
    assert N == 2 + 2 * n + nl
    return 10 * (RTOL * scale + ATOL)


def compare_runs(build, t_end, expect):
    t_out = np.linspace(0.0, t_end, 41)
    model = build()
    (ev_c, t_c, y_c, steps_c), (ev_s, t_s, y_s, steps_s) = (
        run(b, m, t_end, t_out) for b, m in ((model, "DOP853-compiled"), (build(), "DOP853")))
    assert [e for e, _ in ev_c] == [e for e, _ in ev_s] == expect
    assert abs(steps_c - steps_s) <= 0.01 * steps_s + 2
    assert np.array_equal(t_c, t_s)
    assert np.all(np.abs(y_c - y_s) <= bound_of(model, y_s))
    return ev_c, ev_s, y_s


@pytest.mark.parametrize("system", ["orbiting", "simplified"])
def test_retrieval_matches_scipy(system):
    """Lyapunov law, Fig. 7 / Fig. 8 case (20 km, ramp 600 s), first 400 s."""
    _, _, y = compare_runs(lambda: make(LAWS["lyapunov"], system), 400.0, [])
    assert y[-1, -2] < 20e3 - 100.0  # it does retrieve


def test_program_law_holds_after_final_length():
    """-2.6 m/s from 1.13 km to 1 km (t = 50 s), then the reel holds l_f: two segments.

    Amplitudes of 5 m: with the 100 m of the long-tether cases (9 % of this length)
    the motion is so sensitive that round-off differences grow 1e3-fold in 50 s
    (scipy against itself with a perturbed state does the same).
    """
    ev_c, ev_s, y = compare_runs(
        lambda: make(LAWS["program_retrieval"], length="1.13 km", amplitude=5.0), 80.0,
        ["final_length"])
    kink = 10 * RTOL * 1130.0 / 2.6
    assert abs(ev_c[0][1] - ev_s[0][1]) <= kink
    assert ev_s[0][1] == pytest.approx(50.0, abs=kink)
    assert y[-1, -1] == pytest.approx(1e3, abs=1e-6)


def test_stop_at_final_length_ends_the_run():
    """Simplified system, program law to l_f with run.stop_at_final_length (Fig. 8's end)."""
    build = lambda: make(LAWS["program_retrieval"], "simplified", length="1.13 km",  # noqa: E731
                         run={"stop_at_final_length": True}, amplitude=5.0)
    ev_c, ev_s, _ = compare_runs(build, 80.0, ["final_length"])
    assert abs(ev_c[0][1] - ev_s[0][1]) <= 10 * RTOL * 1130.0 / 2.6


def test_simulate_uses_the_compiled_path():
    """simulate() of a Galerkin retrieval scenario picks DOP853-compiled and gives the
    scipy run's observables."""
    over = {"run.duration": "0.03 orbit", "run.output_interval": "20 s"}
    path = SCEN / "fig7_models.toml"
    fast = simulate(dict(load_variants(path, over))["Nonlinear Galerkin"])
    slow = simulate(dict(load_variants(path, over | {"run.method": "DOP853"}))[
        "Nonlinear Galerkin"])
    assert fast.attrs["integration_method"] == "DOP853-compiled"
    assert slow.attrs["integration_method"] == "DOP853"
    assert fast.attrs["status"] == slow.attrs["status"] == "completed"
    length = 20e3
    for name, scale in (("length", length), ("u_mid", length), ("w_mid", length),
                        ("v_end", length), ("theta", 1.0), ("phi", 1.0)):
        assert np.max(np.abs(fast[name].values - slow[name].values)) <= 10 * RTOL * scale
