"""The compiled DOP853 on reeling bead models: equations, events, whole runs vs scipy.

1. The compiled right-hand side (models/bead/problem_kernel.py) evaluates the same
   expressions as BeadModel.rhs, in the same order, for every control law, reel
   mode and retrieval method. They differ only in the last bits of sin/cos (numba's
   libm vs numpy's) and of sums over links, and in a tension law the rest length
   rest_N = L_N EA / (EA + T) amplifies a relative error in L_N or T by
   L_N / (L_N - rest_N) ~ 1/strain ~ 1e3 in the tension. So we require agreement to
   1e-12 of the scale of the terms that nearly cancel in the accelerations (the
   tension terms T/m, the same bound as the check run before every integration).
   The link-coordinate form agrees bitwise in practice (reported, not required).
2. Whole runs through the compiled and the scipy path at the same rtol/atol run
   the same algorithm and take the same steps (step counts within 1 %), so they
   differ by round-off grown along the run, far below either's integration error.
   The a-priori bound is that integration error: ~ rtol times each observable's
   scale (10 rtol l for lengths and positions, 10 rtol rad for angles, 10 rtol EA
   for a tension since an error rtol h in a link of rest h gives EA rtol).
   Event times: a removal/addition root g = b is found on the dense output; an
   error delta_b ~ rtol h in b moves it by rtol h / |b'|. We require 1e-6 s, below
   that bound here (h = 250 to 375 m, |b'| >= 0.1 m/s, rtol 1e-8: 2.5e-5 s), and the
   measured difference is ~1e-11 s. The program law's own hold at l_f makes the
   right-hand side kink exactly at final_length's root; there each path finds the
   root within its error on the kink, rtol l / |l'| (0.2 ms here).
"""
from types import SimpleNamespace

import numpy as np
import pytest

from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.models.bead.problem import (check_states, compare_events, compare_with_model,
                                            compiled_problem)
from tethersim.scenario import scenario_from_dict
from tethersim.simulation import integration_method

RTOL = 1e-8
EA = 61645.0

LAWS = {
    "none": {"law": "none"},
    "program_retrieval": {"law": "program", "length_rate": "-0.5 m/s", "final_length": "0.5 km"},
    "program_deployment": {"law": "program", "length_rate": "0.5 m/s", "final_length": "3 km"},
    "program_exponential": {"law": "program", "time_constant": "500 s",
                            "final_length": "0.5 km"},
    "rupp": {"law": "rupp", "final_length": "0.5 km"},
    "lyapunov": {"law": "lyapunov", "final_length": "0.5 km", "ramp_time": "300 s"},
}


def make(control, length="2 km", beads=8, method="anchor", system="orbiting",
         amplitude=("2 m", "0 m", "2 m")):
    data = {"system": {"kind": system},
            "model": {"kind": "bead", "beads": beads, "retrieval_method": method},
            "initial": {"length": length, "amplitude": list(amplitude), "theta": "2 deg",
                        "phi": "1 deg"},
            "control": control, "run": {"duration": "1 orbit", "rtol": RTOL}}
    if system == "simplified":
        data["initial"] |= {"amplitude": ["0 m", "0 m", "0 m"], "phi": "0 deg"}
    sc = scenario_from_dict(data)
    return build_model(sc, build_control(sc))


def assert_rhs_equal(model, coordinates, count=4, seed=1):
    prob = compiled_problem(model, coordinates)  # runs the built-in check too
    worst = 0.0
    for k, y in enumerate(check_states(model, count, seed)):
        got, ref, scale, floor = compare_with_model(model, prob, y, t=150.0 * k)
        assert np.all(np.abs(got - ref) <= 1e-12 * scale + floor)
        worst = max(worst, np.max(np.abs(got - ref)) / scale)
        for name, g_model, g in compare_events(model, prob, y, t=150.0 * k):
            assert g == pytest.approx(g_model, rel=0, abs=1e-12 * model.max_length), name
    return worst


@pytest.mark.parametrize("coordinates", ["native", "cartesian"])
@pytest.mark.parametrize("method", ["anchor", "variable_mass"])
@pytest.mark.parametrize("law", list(LAWS))
def test_compiled_rhs_is_model_rhs(law, method, coordinates):
    assert_rhs_equal(make(LAWS[law], method=method), coordinates)


@pytest.mark.parametrize("law", ["none", "program_retrieval", "lyapunov"])
def test_compiled_rhs_simplified_system(law):
    """Uniform gravity, the subsatellite held on the vertical (BeadModel's constraint)."""
    for coordinates in ("native", "cartesian"):
        assert_rhs_equal(make(LAWS[law], system="simplified"), coordinates)


def test_compiled_rhs_fig7_chain():
    """The Fig. 7 layout: 80 beads at 20 km, lyapunov law with its ramp."""
    control = {"law": "lyapunov", "final_length": "1 km", "ramp_time": "600 s"}
    model = make(control, length="20 km", beads=80, amplitude=("100 m", "0 m", "100 m"))
    for coordinates in ("native", "cartesian"):
        assert_rhs_equal(model, coordinates)


def test_holding_law():
    model = make(LAWS["program_retrieval"])
    model.holding = True
    assert model.events() == [] or all(e.name != "final_length" for e in model.events())
    assert_rhs_equal(model, "native")


def test_unknown_law_is_refused_and_runs_on_scipy():
    model = make(LAWS["lyapunov"])

    class Custom(type(model.control)):
        def tension_nd(self, inp):
            return 1.0
    model.control.__class__ = Custom
    with pytest.raises(NotImplementedError):
        compiled_problem(model)
    sc = scenario_from_dict({"model": {"kind": "bead", "beads": 4}})
    assert integration_method(sc, model) == "DOP853"
    assert integration_method(sc, make(LAWS["lyapunov"])) == "DOP853-compiled-vectors"
    assert integration_method(sc, SimpleNamespace(kind="galerkin")) == "DOP853"
    chosen = scenario_from_dict({"run": {"method": "DOP853-compiled-cartesian"}})
    assert integration_method(chosen, model) == "DOP853-compiled-cartesian"


# -- whole runs ------------------------------------------------------------------------
def atol_of(model):
    """rtol times each component's natural scale (conftest.bead_atol), for the current
    layout; the last element is b or l (a length) or the lagged reel rate."""
    n, h, om = model.n_beads, model.segment_length, model.system.omega
    last = om * h if model.control.mode == "tension" and not model.holding else h
    return RTOL * np.concatenate([np.ones(2 * n), np.full(n, h), np.full(2 * n, om),
                                  np.full(n, om * h), [last]])


def run(model, method, t_end, t_out):
    t, y = 0.0, model.initial_state()
    events, samples, steps = [], [], 0
    while True:
        seg = integrate_segment(model.rhs, t, y, t_end, t_out, model.events(), method, RTOL,
                                atol_of(model), model.diverged)
        assert seg.status in ("event", "completed"), seg.message
        steps += seg.n_steps
        samples += [model.observables(ts, ys) for ts, ys in zip(seg.t, seg.y)]
        t, y = seg.t_end, seg.y_end
        if seg.status != "event":
            return events, samples, steps
        events.append((seg.event, t))
        # the problem is built again from the model for the next segment: after
        # a removal/addition the chain has changed, so check the equations there too
        y = model.on_event(seg.event, t, y)
        if seg.event in ("bead_removal", "bead_addition"):
            prob = compiled_problem(model, check=False)
            got, ref, scale, _ = compare_with_model(model, prob, y, t)
            assert np.max(np.abs(got - ref)) <= 1e-12 * scale
            assert_rhs_equal(model, "native")
        t_out = t_out[t_out > t]


def compare_runs(build, t_end, expect):
    """Compiled and Cartesian-compiled runs against the scipy path (module doc)."""
    t_out = np.linspace(0.0, t_end, 31)
    (ev_c, obs_c, steps_c), (ev_s, obs_s, steps_s), (ev_x, obs_x, _) = (
        run(build(), m, t_end, t_out)
        for m in ("DOP853-compiled", "DOP853", "DOP853-compiled-cartesian"))
    assert [e for e, _ in ev_c] == [e for e, _ in ev_s] == [e for e, _ in ev_x] == expect
    # same algorithm on the same state: the same steps
    assert abs(steps_c - steps_s) <= 0.01 * steps_s + 2
    length = max(o["length"] for o in obs_s)
    scale = {"length": length, "u_mid": length, "w_mid": length, "v_end": length,
             "theta": 1.0, "phi": 1.0, "tension0": EA}
    # the Cartesian form controls the error of bead positions instead: it differs from
    # scipy by its own integration error, within the same a-priori bound
    for obs in (obs_c, obs_x):
        for key, s in scale.items():
            a = np.array([o[key] for o in obs])
            b = np.array([o[key] for o in obs_s])
            assert np.max(np.abs(a - b)) <= 10 * RTOL * s, key
        pos = np.concatenate([o["bead_position"].ravel() for o in obs])
        pos_s = np.concatenate([o["bead_position"].ravel() for o in obs_s])
        assert np.max(np.abs(pos - pos_s)) <= 10 * RTOL * length
    return ev_c, ev_s, ev_x, obs_s


def test_retrieval_matches_scipy():
    """Lyapunov law (no ramp) from just above a removal: 1.755 km, L = 2 km, 8 beads."""
    control = LAWS["lyapunov"] | {"ramp_time": "0 s", "reference_length": "2 km"}
    ev_c, ev_s, ev_x, obs = compare_runs(lambda: make(control, length="1.755 km"), 120.0,
                                         ["bead_removal"])
    assert abs(ev_c[0][1] - ev_s[0][1]) <= 1e-6
    assert abs(ev_x[0][1] - ev_s[0][1]) <= 1e-6
    assert obs[-1]["n_beads"] == obs[0]["n_beads"] - 1
    assert obs[-1]["length"] < obs[0]["length"] - 5.0  # it does retrieve


def test_deployment_matches_scipy():
    """0.1 m/s from 2.245 km (L = 3 km, 8 beads): an addition, then l_f, then holding."""
    control = {"law": "program", "length_rate": "0.1 m/s", "final_length": "2.255 km",
               "reference_length": "3 km"}
    ev_c, ev_s, ev_x, obs = compare_runs(lambda: make(control, length="2.245 km"), 130.0,
                                         ["bead_addition", "final_length"])
    assert abs(ev_c[0][1] - ev_s[0][1]) <= 1e-6
    assert abs(ev_x[0][1] - ev_s[0][1]) <= 1e-6
    assert ev_c[0][1] == pytest.approx(50.0, abs=1e-6)  # b' = 0.1 m/s exactly
    kink = RTOL * 2255.0 / 0.1
    assert all(abs(ev[1][1] - 100.0) <= kink for ev in (ev_c, ev_s, ev_x))
    assert obs[-1]["n_beads"] == obs[0]["n_beads"] + 1
    assert obs[-1]["length"] == pytest.approx(2255.0, abs=1e-6)
