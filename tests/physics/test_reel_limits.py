"""Reel limits (control/limits.py, docs/control.md "Reel limits") on both models.

1. Over a whole retrieval (5 km -> 1 km, 5 beads or 2 + 2 modes, stop at l_f) each
   bound holds to the precision of the located switch, and its activation is
   recorded (reel_saturated, a reel_limit event). On a saturated arc the held
   quantity is the bound itself (a constant rate, or the tension the rest length
   of the shuttle-side link is made from: round-off relative to 1/strain ~ 1e3);
   on a free arc the bound can be passed only between the located root and the
   true one: Brent's tolerance 1e-13 t + 4 eps t times the quantity's rate. The
   acceleration is checked on the samples of l': if |l''| <= a_max everywhere,
   every difference quotient of l' is too (mean value theorem).
2. A bound never reached gives bitwise the run without it (the same steps: the
   event functions only watch).
3. Closed forms on saturated arcs: the step of the `program` law under
   max_acceleration is a ramp, l = l0 - a t^2 / 2 until t = |c| / a (DOP853
   integrates the quadratic exactly, so to round-off); at max_speed the length is
   linear in time; a stiff one-mode Galerkin tether held at max_tension from t = 0
   follows the massive dumbbell at that constant tension (control/dumbbell.py),
   within the tether's own bow and static stretch (as tests/physics/
   test_galerkin_reeling.py).
4. The compiled problems of both models agree with the Python models on every arc
   (models/compiled_check.py, run by compiled_problem), and one saturated run on the
   scipy path records the same switches as the compiled one.
5. Bad input: one line naming the key.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tethersim import simulate
from tethersim.control import build_control
from tethersim.control import limits as rl
from tethersim.control.dumbbell import dumbbell_rhs
from tethersim.control.feedback import TensionLaw
from tethersim.models import build_model
from tethersim.models.bead import problem as bp
from tethersim.models.galerkin import GalerkinModel
from tethersim.models.galerkin import problem as gp
from tethersim.scenario import ScenarioError, scenario_from_dict
from tethersim.system import System, static_tension

LYAPUNOV = {"law": "lyapunov", "final_length": "1 km"}
PROGRAM = {"law": "program", "length_rate": "-0.5 m/s", "final_length": "1 km"}
# the program law's step at t = 0 whips the chain (docs/control.md); a reel that
# cannot step ramps it, and is how the program law retrieves
RAMPED = PROGRAM | {"max_acceleration": "1e-3 m/s**2"}
GALERKIN_SLOW = pytest.param("galerkin", marks=pytest.mark.slow)
EPS = np.finfo(float).eps


def scenario(model, control, duration="3.5 orbit", slack=False, **run):
    kind = {"kind": model} | ({"lateral_modes": 2, "longitudinal_modes": 2}
                              if model == "galerkin" else {"beads": 5} | ({"slack": True}
                                                                           if slack else {}))
    return scenario_from_dict({
        "system": {"kind": "orbiting"}, "model": kind,
        "initial": {"length": "5 km", "amplitude": ["10 m", "0 m", "10 m"]},
        "control": control,
        "run": {"duration": duration, "output_interval": "20 s", "rtol": 1e-8,
                "stop_at_final_length": True} | run})


def quantity(ds, key):
    """The sampled quantity a bound limits, as a value that must stay <= the bound."""
    if key == "max_speed":
        return np.abs(ds.length_rate.values)
    if key == "max_tension":
        return ds.reel_tension.values
    if key == "min_tension":
        return -ds.reel_tension.values
    return np.abs(np.diff(ds.length_rate.values) / np.diff(ds.time.values))


def switch_tolerance(ds, key, bound):
    """How far past the bound a free arc may go before its located switch (module doc):
    the root's time tolerance at the end times the quantity's fastest sampled rate,
    plus the round-off of the held value."""
    t = ds.time.values
    q = quantity(ds, key)
    dt_root = (1e-13 + 4 * EPS) * t[-1]
    rate = np.max(np.abs(np.diff(q[:t.size - (key == "max_acceleration")])
                         / np.diff(t[:q.size]))) if q.size > 1 else 0.0
    return 10 * rate * dt_root + 1e4 * EPS * abs(bound)


CASES = [  # (law, key, bound in SI, the scenario's value)
    (LYAPUNOV, "max_speed", 0.3, "0.3 m/s"),
    (LYAPUNOV, "max_tension", 10.9, "10.9 N"),
    (LYAPUNOV, "min_tension", 3.0, "3 N"),
    (RAMPED, "max_speed", 0.3, "0.3 m/s"),
    (RAMPED, "max_tension", 11.4, "11.4 N"),
    (RAMPED, "min_tension", 3.0, "3 N"),
    (PROGRAM, "max_acceleration", 1e-3, "1e-3 m/s**2"),
]


@pytest.mark.parametrize("model", ["bead", GALERKIN_SLOW])
@pytest.mark.parametrize("law,key,bound,value", CASES,
                         ids=[f"{c[0]['law']}{'-ramped' * (c[0] is RAMPED)}-{c[1]}"
                              for c in CASES])
def test_bound_holds_over_a_retrieval(model, law, key, bound, value, request):
    # the unramped program law brakes at a_max from l_f while the subsatellite still
    # comes in: the last bead link goes slack 1 s before the stop (strain -3e-7), which
    # the paper's linear springs refuse (left_physical_regime); model.slack models it
    slack = model == "bead" and law is PROGRAM
    if model == "galerkin" and law["law"] == "program":
        # at 0.3-0.5 m/s the tension at O of the 2 + 2 mode tether crosses zero near
        # 2.1 km (-0.02 N at 2.137 km ramped, -0.06 N at 2.074 km braked), which a taut
        # continuum cannot follow (left_physical_regime): stop short of it
        law = law | {"final_length": "2.5 km"}
        if key == "min_tension":  # there it is ~4 N (3 N is reached only below 2.1 km)
            bound, value = 4.5, "4.5 N"
    ds = simulate(scenario(model, law | {key: value}, slack=slack))
    assert ds.attrs["status"] == "final_length"  # the whole retrieval
    q = quantity(ds, key)
    limit = -bound if key == "min_tension" else bound
    assert np.max(q) <= limit + switch_tolerance(ds, key, bound)
    code = rl.LIMIT_NAMES.index(key)
    assert np.any(ds.reel_saturated.values == code)  # it was reached ...
    kinds = list(ds.event_kind.values)
    entered = any(k == "reel_limit" and c == code
                  for k, c in zip(kinds, ds.event_reel_saturated.values))
    assert entered  # ... and its activation recorded (at t = 0 if saturated from the start)
    if entered:
        assert "reel_release" in kinds or ds.reel_saturated.values[-1] == code


def at_length(model, y, length):
    """y with the deployed length moved to `length` (the Galerkin l; the bead model's reel
    variable b, on which l = the other links' rest lengths + b depends linearly)."""
    y = y.copy()
    if model.kind == "galerkin":
        y[2 * model.n_coordinates] = length
    else:
        y[-1] += length - model.reel_state(0.0, y)[1]
    return y


@pytest.mark.parametrize("model_kind", ["bead", "galerkin"])
@pytest.mark.parametrize("switch", ["reel_release", "reel_limit"])
@pytest.mark.parametrize("stop", [True, False], ids=["stop", "hold"])
def test_switch_together_with_final_length(model_kind, switch, stop):
    """A reel switch located within the roots' tolerance of l_f (the program law's command
    drops to 0 there, so its max_speed arc is released at l_f): final_length wins, with the
    state the arc in force reached (l' = -v_max), whichever of the two roots came first.
    Both integration paths apply the model's events, so this holds on both."""
    v, lf, t = 0.3, 4800.0, 700.0
    limits = {"max_speed": f"{v} m/s", "max_acceleration": "1e-3 m/s**2"}
    sc = scenario(model_kind, PROGRAM | limits | {"final_length": "4.8 km"},
                  stop_at_final_length=stop)
    model = build_model(sc, build_control(sc))
    model.arc = rl.Arc(rl.MAX_SPEED, -1.0, 300.0, -v)
    window = 2 * (rl.ROOT_XTOL + rl.ROOT_RTOL) * t * v  # the roots' tolerance, in length
    for gap in (0.4 * window, -0.4 * window):  # still to go, or just past l_f
        y = at_length(model, model.initial_state(), lf + gap)
        assert rl.falls_together(gap, -v, t)
        out = model.apply_event(switch, t, y)
        assert out.record["event"] == "final_length"
        if stop:
            assert out.state is None and out.end_status == "final_length"
            sample = model.observables(t, y)
            assert sample["length_rate"] == -v and sample["reel_saturated"] == rl.MAX_SPEED
        else:  # it holds l_f, braking at a_max from the arc's rate
            assert out.state is not None and model.holding
            assert model.arc.code == rl.MAX_ACCELERATION and model.arc.rate0 == -v
        model = build_model(sc, build_control(sc))
        model.arc = rl.Arc(rl.MAX_SPEED, -1.0, 300.0, -v)
    # farther than the tolerance, the switch is the reel's own
    y = at_length(model, model.initial_state(), lf + 4 * window)
    assert not rl.falls_together(4 * window, -v, t)
    out = model.apply_event("reel_release", t, y)
    assert out.state is not None and "event" not in out.record


@pytest.mark.parametrize("model_kind", ["bead", "galerkin"])
@pytest.mark.parametrize("stop", [True, False], ids=["stop", "hold"])
def test_free_reel_arrives_with_its_rate(model_kind, stop):
    """Under max_acceleration the free reel cannot take the program law's step to 0 at
    l_f: where the final_length root lies just past l_f (the law there already reads 0),
    the stop's sample reads the rate the reel arrived with, and a holding reel brakes
    from it."""
    c, lf, t = -0.5, 4800.0, 700.0
    sc = scenario(model_kind, PROGRAM | {"max_acceleration": "1e-3 m/s**2",
                                         "final_length": "4.8 km"}, stop_at_final_length=stop)
    model = build_model(sc, build_control(sc))
    model.arc = rl.Arc()
    y = at_length(model, model.initial_state(), lf - 1e-11)
    assert model.rate_command(t, y) == 0.0  # past l_f the law holds
    out = model.apply_event("final_length", t, y)
    if stop:
        assert out.state is None
        assert model.observables(t, y)["length_rate"] == c
    else:
        assert model.arc.code == rl.MAX_ACCELERATION and model.arc.rate0 == c
        assert model.arc.accel == 1e-3


@pytest.mark.parametrize("model", ["bead", "galerkin"])
@pytest.mark.parametrize("law", [LYAPUNOV, PROGRAM], ids=["lyapunov", "program"])
def test_bound_never_reached_is_bitwise_the_free_run(model, law):
    duration = "0.3 orbit" if model == "bead" else "0.05 orbit"
    free = simulate(scenario(model, law, duration=duration))
    far = {"max_speed": "100 m/s", "max_tension": "1 kN"}
    if law is LYAPUNOV:  # (the program law's step slackens the chain: T < 0)
        far["min_tension"] = "1e-3 N"
    bounded = simulate(scenario(model, law | far, duration=duration))
    assert list(bounded.event_kind.values) == list(free.event_kind.values)
    for name in free.data_vars:
        a, b = free[name].values, bounded[name].values
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
    assert np.all(bounded.reel_saturated.values == 0)


@pytest.mark.parametrize("model", ["bead", "galerkin"])
def test_acceleration_limit_ramps_the_program_step(model):
    """l' steps to c = -0.5 m/s at t = 0 without a limit; with a_max it ramps:
    l = l0 - a t^2 / 2 until t = |c| / a = 500 s (the release NOISE |c| / a later,
    control/limits.py), then l' = c."""
    a = 1e-3
    ds = simulate(scenario(model, PROGRAM | {"max_acceleration": f"{a} m/s**2"},
                           duration="0.2 orbit"))
    t, length, rate = ds.time.values, ds.length.values, ds.length_rate.values
    end = 500.0 * (1.0 + rl.NOISE)
    ramp = t <= end
    # the length of the ramp: to round-off of l (the bead model's l is its reel
    # variable b plus the springs; no bead is removed before 1 km is reeled in)
    assert np.max(np.abs(length[ramp] - (5000.0 - 0.5 * a * t[ramp] ** 2))) < 64 * EPS * 5e3
    assert np.max(np.abs(rate[ramp] + a * t[ramp])) < 64 * EPS
    assert np.all(rate[~ramp] == -0.5)
    assert ds.reel_saturated.values[0] == rl.MAX_ACCELERATION
    # saturated from the start: the activation is the event list's first entry, at t = 0
    assert ds.event_kind.values[0] == "reel_limit" and ds.event_time.values[0] == 0.0
    assert ds.event_reel_saturated.values[0] == rl.MAX_ACCELERATION
    release = ds.event_time.values[list(ds.event_kind.values).index("reel_release")]
    assert release == pytest.approx(end, rel=1e-12)


@pytest.mark.parametrize("model", ["bead", GALERKIN_SLOW])
def test_length_linear_at_max_speed(model):
    """At max_speed, l(t) = l(t0) - v_max (t - t0) on the arc (between the bead model's
    removals, which move l by the merged links' chord)."""
    v = 0.3
    ds = simulate(scenario(model, RAMPED | {"max_speed": f"{v} m/s"}))
    t, length, sat = ds.time.values, ds.length.values, ds.reel_saturated.values
    n = ds.n_beads.values if "n_beads" in ds else np.zeros_like(t)
    same = (sat[1:] == rl.MAX_SPEED) & (sat[:-1] == rl.MAX_SPEED) & (n[1:] == n[:-1])
    ev_t = ds.event_time.values
    inside = np.array([not np.any((ev_t > a) & (ev_t < b)) for a, b in zip(t[:-1], t[1:])])
    pairs = same & inside
    assert pairs.sum() > 10
    slope = np.diff(length)[pairs] / np.diff(t)[pairs]
    assert np.max(np.abs(slope + v)) < 1e-9 * v


def test_massive_dumbbell_at_max_tension():
    """A stiff one-mode Galerkin tether whose reel holds max_tension below the law's
    command from t = 0 follows the dumbbell at that constant tension."""
    stiff = System(axial_stiffness=100 * 61645.0)
    om, big_l = stiff.omega, 20e3
    eps = stiff.tether_density * big_l / stiff.subsatellite_mass
    t_max = 0.9 * float(static_tension(stiff, 0.0, big_l))
    law = TensionLaw("lyapunov", stiff.subsatellite_mass, stiff.tether_density, om, big_l,
                     1e3, (1.0, 2.0, 6.0), 600.0)
    model = GalerkinModel(stiff, 1, 1, length=big_l, control=law,
                          reel_limits=rl.ReelLimits(max_tension=t_max))
    assert model.arc.code == rl.MAX_TENSION
    t_eval = np.linspace(0.0, 0.1 * stiff.orbit_period, 11)
    sol = solve_ivp(model.rhs, (0.0, t_eval[-1]), model.initial_state(), method="DOP853",
                    rtol=1e-9, atol=1e-9, t_eval=t_eval)
    assert sol.success
    # the arc holds throughout: the law keeps asking for more than t_max
    assert all(model._release_g(t, y) > 0 for t, y in zip(sol.t, sol.y.T))
    N = model.n_coordinates
    lam, theta = sol.y[2 * N] / big_l, sol.y[0]
    tau = t_max / (stiff.subsatellite_mass * om ** 2 * big_l)
    ref = solve_ivp(lambda s, x: dumbbell_rhs(s, x, eps, tension_nd=lambda s, x: tau),
                    (0.0, t_eval[-1] * om), [1.0, 0.0, 0.0, 0.0], rtol=1e-11, atol=1e-13,
                    t_eval=t_eval * om)
    bow = np.max(np.abs(sol.y[2 + 1 + 1])) / big_l
    tol = bow + float(static_tension(stiff, 0.0, big_l)) / stiff.axial_stiffness
    assert ref.y[0, -1] > 1.03  # the reel pays out: a real departure from 20 km
    assert np.max(np.abs(lam - ref.y[0])) < tol
    assert np.max(np.abs(theta - ref.y[2])) < tol
    outputs = model.observables(sol.t[-1], sol.y[:, -1])
    assert outputs["reel_tension"] == pytest.approx(t_max, rel=1e-12)
    assert outputs["reel_tension_command"] > t_max


ARCS = [rl.Arc(rl.MAX_SPEED, -1.0, 50.0, -0.3), rl.Arc(rl.MAX_ACCELERATION, 1.0, 50.0, -0.2, 1e-3),
        rl.Arc(rl.MIN_TENSION, -1.0, 50.0, -0.1), rl.Arc(rl.MAX_TENSION, 1.0, 50.0, 0.1)]


@pytest.mark.parametrize("model_kind", ["bead", "galerkin"])
@pytest.mark.parametrize("law", [LYAPUNOV, PROGRAM], ids=["lyapunov", "program"])
def test_compiled_problem_agrees_on_every_arc(model_kind, law):
    limits = {"max_speed": "0.3 m/s", "min_tension": "3 N", "max_tension": "10.9 N"}
    if model_kind == "galerkin" or law is PROGRAM:
        limits["max_acceleration"] = "1e-3 m/s**2"
    sc = scenario(model_kind, law | limits)
    problem = bp if model_kind == "bead" else gp
    for arc in ARCS:
        if arc.code == rl.MAX_ACCELERATION and "max_acceleration" not in limits:
            continue
        model = build_model(sc, build_control(sc))
        y = model.initial_state()
        if model_kind == "galerkin":
            model.arc = arc
            model._relayout(y, model.tension_mode or arc.tension_arc, arc.rate0)
        else:
            model.arc = rl.Arc(arc.code, arc.sign, arc.t0, arc.rate0, arc.accel, -0.05)
        prob = problem.compiled_problem(model)  # raises unless both agree
        names = {ev.name for ev in model.events()}
        assert {"reel_limit", "reel_release"} <= names <= set(prob.event_names)


@pytest.mark.slow
def test_scipy_path_records_the_same_switches():
    sc = scenario("bead", LYAPUNOV | {"max_speed": "0.3 m/s"}, duration="0.12 orbit")
    compiled = simulate(sc)
    python = simulate(sc.model_copy(update={"run": sc.run.model_copy(
        update={"method": "DOP853"})}))
    assert python.attrs["integration_method"] == "DOP853"
    kinds, times = list(compiled.event_kind.values), compiled.event_time.values
    assert kinds[0] == "reel_limit" and list(python.event_kind.values)[0] == "reel_limit"
    # the first switch: the two paths differ by their integration errors (rtol 1e-8)
    assert python.event_time.values[0] == pytest.approx(times[0], rel=1e-6)
    assert np.max(np.abs(python.length_rate.values)) <= 0.3 * (1 + 1e-12)


@pytest.mark.parametrize("control,message", [
    ({"law": "none", "max_speed": "1 m/s"}, "control.max_speed: control.law = \"none\""),
    (LYAPUNOV | {"min_tension": "5 N", "max_tension": "4 N"}, "min_tension (5 N) must be below"),
    (LYAPUNOV | {"max_acceleration": "1 m/s**2"}, "control.max_acceleration: the bead model"),
    (PROGRAM | {"max_speed": "-1 m/s"}, "control.max_speed"),
    (PROGRAM | {"max_tension": "3 m"}, "control.max_tension"),
])
def test_bad_limits_refused_in_one_line(control, message):
    with pytest.raises(ScenarioError) as err:
        scenario("bead", control)
    text = str(err.value)
    assert message in text and "\n" not in text


EXPONENTIAL = {"law": "exponential", "final_length": "1 km", "retrieval_rate": 0.3,
               "libration_gain": 0.6, "ramp_time": "600 s"}


def test_galerkin_rate_law_of_the_libration_differentiated_along_the_motion():
    """The exponential law reads theta': the free reel's l'' = dc/dt needs theta'', which
    the Galerkin model takes from its dynamics (GalerkinModel._law_derivative). Checked
    against the sampled l'(t) of the integrated motion: np.gradient (second order) at
    dt = 0.5 s, whose own error, ~ 1/3 of its change from dt = 1 s (Richardson), bounds
    the difference; the law's theta' term alone, l a theta'', moves l'' by far more."""
    sc = scenario("galerkin", EXPONENTIAL)
    model = build_model(sc, build_control(sc))
    t_eval = np.arange(700.0, 740.5, 0.5)  # past the ramp: c = l (-c Omega + a theta')
    sol = solve_ivp(model.rhs, (0.0, t_eval[-1]), model.initial_state(), method="DOP853",
                    rtol=1e-11, atol=1e-9, t_eval=np.concatenate([[0.0], t_eval]))
    assert sol.success
    ts, ys = sol.t[1:], sol.y[:, 1:].T
    rate = np.array([model.length_rate(t, y) for t, y in zip(ts, ys)])
    ldd = np.array([model._reel_quantities(t, y)[1] for t, y in zip(ts, ys)])
    fine = np.gradient(rate, ts, edge_order=2)[2:-2:2]
    coarse = np.gradient(rate[::2], ts[::2], edge_order=2)[1:-1]
    err = np.abs(fine - ldd[2:-2:2])
    assert np.max(err) < np.max(np.abs(coarse - fine))
    N = model.n_coordinates
    theta_dd = np.array([model.accelerations(t, y)[0][0] for t, y in zip(ts, ys)])
    libration_term = ys[:, 2 * N] * EXPONENTIAL["libration_gain"] * theta_dd
    assert np.max(np.abs(libration_term)) > 100 * np.max(err)


def test_command_turning_back_faster_than_the_bound():
    """The table law l' = -0.5 m/s, rising linearly to 0 from 200 s to 300 s (slope
    5e-3 m/s^2), under a_max = 1e-3 (bead model): the reel ramps down from 0 at -a_max,
    catches up with the rising command at t = 1.5 / 6e-3 = 250 s (l' = -0.25 m/s), where
    the command's l'' is beyond the bound on the other side, so it ramps up at +a_max at
    once (limits.turned_back) and catches up with the command's 0 at 500 s."""
    a = 1e-3
    ds = simulate(scenario("bead", {"law": "table", "times": ["0 s", "200 s", "300 s"],
                                    "rates": ["-0.5 m/s", "-0.5 m/s", "0 m/s"],
                                    "max_acceleration": f"{a} m/s**2"},
                           duration="600 s", output_interval="5 s"))
    assert ds.attrs["status"] == "completed"
    kinds, times = list(ds.event_kind.values), ds.event_time.values
    codes = list(ds.event_reel_saturated.values)
    assert kinds == ["reel_limit", "reel_release", "reel_release"]
    assert codes == [rl.MAX_ACCELERATION, rl.MAX_ACCELERATION, rl.FREE]
    # the releases, where the reel has caught up to NOISE of the command (limits.py)
    assert times[1] == pytest.approx(250.0, rel=1e-9)
    assert times[2] == pytest.approx(500.0, rel=1e-9)
    t, rate = ds.time.values, ds.length_rate.values
    down, up = t <= times[1], (t > times[1]) & (t <= times[2])
    assert np.max(np.abs(rate[down] + a * t[down])) < 64 * EPS
    assert np.max(np.abs(rate[up] - (-a * times[1] + a * (t[up] - times[1])))) < 64 * EPS
    assert np.all(rate[t > times[2]] == 0.0)
    assert np.max(quantity(ds, "max_acceleration")) <= a * (1 + 1e-12)


@pytest.mark.slow
def test_galerkin_acceleration_limit_under_a_law_of_the_libration():
    """max_acceleration under the exponential law (Galerkin): the reel starts on a ramp
    (the law commands l a theta'(0) at t = 0), catches up with the command where that
    one turns back faster than a_max, and enters the bound on the other side at once
    (limits.turned_back): the bound holds on every sample. (Slow: the law's compiled
    events on the Galerkin model compile for ~17 s.)"""
    a = 1e-3
    ds = simulate(scenario("galerkin", EXPONENTIAL | {"max_acceleration": f"{a} m/s**2"},
                           duration="0.2 orbit", output_interval="5 s"))
    assert ds.attrs["status"] == "completed"
    kinds, codes = list(ds.event_kind.values), ds.event_reel_saturated.values
    assert kinds[0] == "reel_limit" and codes[0] == rl.MAX_ACCELERATION
    assert "reel_release" in kinds
    assert np.max(quantity(ds, "max_acceleration")) <= a + switch_tolerance(
        ds, "max_acceleration", a)
    signs = np.sign(np.diff(ds.length_rate.values)[ds.reel_saturated.values[1:] == 2])
    assert {-1.0, 1.0} <= set(signs)  # both sides of the bound were held


def test_bead_refuses_acceleration_limit_under_a_law_of_the_libration():
    with pytest.raises(ScenarioError) as err:
        scenario("bead", EXPONENTIAL | {"max_acceleration": "1e-3 m/s**2"})
    assert "reads theta_rate" in str(err.value) and "\n" not in str(err.value)
