"""The bead chain integrated in link vectors (the default path, DOP853-compiled-vectors).

The state is each link's vector r_j = R_j - R_{j+1} and its rate (kernel_vectors.py);
it is the link coordinates' own vector r_j = L_j e(alpha_j, beta_j) without the angles.
So the integrator's error estimate is relative to each link, as it is in the link
coordinates, and not to the chain's distance from O, as in the Cartesian bead form.
What must follow, checked here against runs it was not written from:
- at the same rtol the link vectors are as accurate as the link coordinates and take
  the same steps (the bead form, the control, is ~10x less accurate there);
- no round-off floor: the springs read their own vectors, so at a tolerance below the
  round-off of positions of the chain's size the steps do not multiply (they do in
  the bead form without its atol floor, test_cartesian_atol_floor.py);
- the compiled equations agree with BeadModel.rhs in every bead scenario (forces,
  damping, the Keplerian frame, the missions' laws, the simplified system), and a
  retrieval's bead removals come at the link coordinates' times.
"""
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.scenario import load_variants

ROOT = Path(__file__).parents[2]
SCENARIOS = ROOT / "scenarios"
VECTORS, LINKS, BEADS = "DOP853-compiled-vectors", "DOP853-compiled", "DOP853-compiled-cartesian"


def fig5_chain(beads):
    sc = tethersim.load_scenario(SCENARIOS / "fig5_constant_length.toml", {"model.beads": beads})
    return build_model(sc, build_control(sc))


def positions(model, method, t_end, rtol, atol):
    t_out = np.linspace(0.0, t_end, 41)
    seg = integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out, (), method,
                            rtol, atol)
    assert seg.status == "completed"
    return np.array([model.bead_states(y)[0] for y in seg.y]), seg.n_steps


@pytest.fixture(scope="module")
def fig5_40():
    model = fig5_chain(40)
    t_end = 0.05 * model.system.orbit_period
    tight, _ = positions(model, LINKS, t_end, 1e-12, 1e-15)
    return model, t_end, tight, float(np.sum(model.chain.rest_lengths()))


@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
def test_link_vectors_are_as_accurate_as_link_coordinates_at_the_same_rtol(fig5_40, rtol):
    """Fig. 5's chain at 40 beads over 0.05 orbit, errors against the link coordinates at
    rtol 1e-12. The two forms estimate the error of the same vectors, so their errors
    and steps agree to the constants of the method (measured: ratios 1.00-1.01, the
    steps within 0.2 %); a factor 2 leaves room for those. The bead form at the same
    rtol, whose estimate is relative to |R_j| up to the tether's length, is the
    control: at least 5x less accurate (measured 21x and 11x here)."""
    model, t_end, tight, length = fig5_40
    err = {}
    steps = {}
    for method in (VECTORS, LINKS, BEADS):
        pos, steps[method] = positions(model, method, t_end, rtol, rtol * 1e-3)
        err[method] = np.max(np.abs(pos - tight)) / length
    print(f"\nrtol {rtol:g}: errors / L {err}, steps {steps}")
    assert 0.5 < err[VECTORS] / err[LINKS] < 2.0
    assert abs(steps[VECTORS] - steps[LINKS]) <= 0.05 * steps[LINKS]
    assert err[BEADS] > 5.0 * err[LINKS]


def test_link_vectors_have_no_round_off_floor():
    """80 beads, 10 s at rtol 1e-12, atol 1e-15 m: far below the round-off of bead
    positions of 20 km (eps L ~ 4e-12 m), which made the bead form take 181,555 steps
    without its atol floor (test_cartesian_atol_floor.py). In link vectors the springs
    read their own vectors (~250 m, round-off ~6e-14 m), so the steps stay those of
    the link coordinates at the same tolerance (within 10 %), and the two agree to
    the tolerance."""
    model = fig5_chain(80)
    pos_v, steps_v = positions(model, VECTORS, 10.0, 1e-12, 1e-15)
    pos_l, steps_l = positions(model, LINKS, 10.0, 1e-12, 1e-15)
    print(f"\nsteps: link vectors {steps_v}, link coordinates {steps_l}; "
          f"max difference {np.max(np.abs(pos_v - pos_l)):.2e} m")
    assert steps_v <= 1.1 * steps_l
    assert np.max(np.abs(pos_v - pos_l)) < 1e-12 * 20e3  # rtol times the tether's length


def _bead_variants():
    paths = (sorted(SCENARIOS.glob("*.toml")) + sorted((SCENARIOS / "forces").glob("*.toml"))
             + sorted((SCENARIOS / "missions").glob("*.toml")))
    for path in paths:
        for label, sc in load_variants(path, {}):
            if sc.model.kind == "bead":
                yield pytest.param(sc, id=f"{path.stem}-{label}")


@pytest.mark.parametrize("scenario", list(_bead_variants()))
def test_compiled_link_vectors_agree_with_the_model_in_every_bead_scenario(scenario):
    """Building the problem checks its right-hand side and events against BeadModel's at
    the initial state and random ones (problem.check_against_model: to round-off of
    the tension terms); it raises if they disagree. Then the default path is these
    link vectors, unless the chain has the inertial form of RKN12
    (test_inertial_form.py)."""
    from tethersim.simulation import integration_method
    model = build_model(scenario, build_control(scenario))
    prob = model.compiled_problem("vectors")
    assert prob.info["coordinates"] == "vectors"
    if scenario.run.method is None:
        try:
            model.compiled_problem("inertial")
            expected = "RKN12-compiled"
        except NotImplementedError:
            expected = VECTORS
        assert integration_method(scenario, model) == expected


def _retrieval(method, rtol):
    sc = tethersim.load_scenario(SCENARIOS / "fig7_retrieval.toml",
                                 {"run.duration": "2500 s", "run.rtol": rtol, "run.method": method})
    ds = tethersim.simulate(sc)
    assert ds.attrs["status"] == "completed"
    return ds


def test_a_retrieval_in_link_vectors_follows_the_link_coordinates():
    """Fig. 7's retrieval (80 beads, Lyapunov tension law) over its first 2500 s: its bead
    removals, length and libration angle at rtol 1e-8 on both forms, against the link
    coordinates at 1e-11. The link vectors' errors are of the link coordinates' size
    (within 3x: the same error estimate, other round-off)."""
    ref = _retrieval(LINKS, 1e-11)
    assert ref.sizes["event"] > 0  # bead removals within the span
    err = {}
    for method in (VECTORS, LINKS):
        ds = _retrieval(method, 1e-8)
        np.testing.assert_array_equal(ds["event_kind"].values, ref["event_kind"].values)
        err[method] = np.array([np.max(np.abs(ds["event_time"].values - ref["event_time"].values)),
                                np.max(np.abs(ds["length"].values - ref["length"].values)),
                                np.max(np.abs(ds["theta"].values - ref["theta"].values))])
    print(f"\nerrors against rtol 1e-11 (removal times s, length m, theta rad): {err}")
    assert np.all(err[VECTORS] <= 3.0 * err[LINKS] + 1e-12)
