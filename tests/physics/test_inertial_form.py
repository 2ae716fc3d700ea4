"""The bead chain on inertial axes, integrated by RKN12, or RKN4 at a loose tolerance (the
default of a chain at a fixed reel, undamped, without added forces, on a circular orbit).

kernel_inertial.py writes the link vectors on axes that do not turn with the orbit
frame, so that the accelerations read the positions only. Checked here against what
it was not written from:
- the map to those axes and back is the identity, at any time of the segment;
- an RKN12 run agrees with the link-vector DOP853 (the frame's own equations, with
  Coriolis) at the accuracy both are asked for, in the orbiting and in the
  simplified system, and keeps the orbiting system's Jacobi integral;
- RKN4 agrees with it too, at its own tolerance;
- at equal error RKN12 takes fewer evaluations than DOP853 (the reason for the form),
  and at a loose tolerance RKN4 fewer than RKN12 (the reason for RKN4);
- every chain whose equations read its velocities is refused, and the default path
  takes RKN12 (RKN4 from rtol 1e-3 up) exactly where the form exists.
"""
import re
from pathlib import Path

import numpy as np
import pytest

import tethersim
from tethersim.control import build_control
from tethersim.integrate import integrate_segment
from tethersim.models import build_model
from tethersim.models.bead.problem import inertial_to_links, links_to_inertial
from tethersim.simulation import integration_method

ROOT = Path(__file__).parents[2]
SCENARIOS = ROOT / "scenarios"
RKN, RKN4, VECTORS = "RKN12-compiled", "RKN4-compiled", "DOP853-compiled-vectors"


def built(name, overrides=None):
    sc = tethersim.load_scenario(SCENARIOS / name, overrides or {})
    return sc, build_model(sc, build_control(sc))


def test_map_to_inertial_axes_and_back():
    """links_to_inertial at tau = 0, then the vectors turned on by Omega tau (what the
    axes that do not turn see after tau), mapped back at that tau: the same state."""
    _, model = built("fig5_constant_length.toml", {"model.beads": 7})
    rng = np.random.default_rng(3)
    y = model.initial_state()
    n = model.n_beads
    y[3 * n:6 * n] += 1e-3 * rng.standard_normal(3 * n)  # rates of every kind
    omega = model.system.omega
    z = links_to_inertial(y, n, omega)
    tau = 1234.5
    c, s = np.cos(omega * tau), np.sin(omega * tau)
    m = 3 * n + 1
    for base in (0, m):  # q, then u: (y, z) components turned about X
        qy, qz = z[base + n:base + 2 * n].copy(), z[base + 2 * n:base + 3 * n].copy()
        z[base + n:base + 2 * n], z[base + 2 * n:base + 3 * n] = c * qy - s * qz, s * qy + c * qz
    z[3 * n] = tau
    back = inertial_to_links(z, n, omega, y[6 * n])
    assert np.allclose(back, y, rtol=0, atol=1e-12 * np.max(np.abs(y)))


def _positions(model, method, t_end, rtol, atol):
    t_out = np.linspace(0.0, t_end, 23)
    seg = integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out, (), method,
                            rtol, atol)
    assert seg.status == "completed"
    return np.array([model.bead_states(y)[0] for y in seg.y]), seg


CONSTANT = {"environment.forces": [{"kind": "constant",
                                    "subsatellite": ["0.01 N", "0 N", "0.02 N"],
                                    "per_length": ["1e-4 N/m", "0 N/m", "-2e-4 N/m"]}]}


CHAINS = [
    ("fig5_constant_length.toml", {"model.beads": 20}, 270.0),
    # the simplified system: a 2 km chain hanging in uniform gravity, its first axial
    # mode excited, undamped
    ("forces/damping.toml", {"system.damping_ratio": 0.0}, 60.0),
    # added forces of the positions only: exact gravity and J2 on a 100 km chain in
    # orbit, a constant force on the simplified system's chain
    ("forces/exact_gravity_j2.toml", {"model.beads": 10}, 540.0),
    ("forces/damping.toml", {"system.damping_ratio": 0.0} | CONSTANT, 60.0)]


@pytest.mark.parametrize("method, rtol", [(RKN, 1e-10), (RKN4, 1e-8)])
@pytest.mark.parametrize("name, overrides, t_end", CHAINS)
def test_pairs_agree_with_the_rotating_frame(name, overrides, t_end, method, rtol):
    """Positions at every output, each pair at its rtol against the link-vector DOP853 at
    rtol 1e-12 (the frame's equations, Coriolis and all, and the added forces at the
    beads in the frame): each step holds a link's error to rtol of its size, and over
    these spans the positions stay within rtol / 100 of the length. Measured, on the
    four chains: RKN12 at 1e-10 7.3e-16, 6.8e-16, 3.3e-15, 2.2e-15; RKN4 at 1e-8
    3.9e-12, 1.2e-12, 6.3e-11, 1.2e-12 (at rtol 1e-3 2.1e-7 and 5.9e-8 on the first two,
    at 1e-10 4.1e-14 and 1.3e-14: the error follows the tolerance). Axes turned the
    wrong way would turn the mapped chain by 2 Omega t, 0.6 rad at 270 s."""
    _, model = built(name, overrides)
    big_l = float(np.sum(model.chain.rest_lengths()))
    ref, _ = _positions(model, VECTORS, t_end, 1e-12, 1e-15)
    got, seg = _positions(model, method, t_end, rtol, rtol * 1e-3)
    assert seg.extra["method"] == method
    assert np.max(np.abs(got - ref)) / big_l < rtol / 100


def test_rkn4_cheaper_where_stability_sets_the_step():
    """Fig. 5 at 40 beads over 0.05 orbit, rtol 1e-3: both pairs' steps are set by the
    fastest axial mode's stability (the cap, integrate/rkn.py), and RKN4's go 2.3x as far
    per evaluation: fewer than 0.6 of RKN12's evaluations (measured 3,386 against 7,100),
    at an error within rtol / 100 of L (measured 3.8e-8; RKN12's 9.7e-10)."""
    _, model = built("fig5_constant_length.toml", {"model.beads": 40})
    t_end = 0.05 * model.system.orbit_period
    big_l = float(np.sum(model.chain.rest_lengths()))
    tight, _ = _positions(model, VECTORS, t_end, 1e-12, 1e-15)
    got = {m: _positions(model, m, t_end, 1e-3, 1e-6) for m in (RKN4, RKN)}
    assert got[RKN4][1].n_rhs < 0.6 * got[RKN][1].n_rhs
    assert np.max(np.abs(got[RKN4][0] - tight)) / big_l < 1e-5


def _turned(z, n, omega, tau):
    """The state z (at tau = 0) as the axes that do not turn see it after tau: q and u
    turned by Omega tau about X, tau set."""
    z = z.copy()
    c, s = np.cos(omega * tau), np.sin(omega * tau)
    for base in (0, 3 * n + 1):
        qy, qz = z[base + n:base + 2 * n].copy(), z[base + 2 * n:base + 3 * n].copy()
        z[base + n:base + 2 * n], z[base + 2 * n:base + 3 * n] = c * qy - s * qz, s * qy + c * qz
    z[3 * n] = tau
    return z


@pytest.mark.parametrize("name, overrides", [
    # exact gravity alone: on the circular orbit it does not change with time (J2 does:
    # the Earth's axis turns in the frame)
    ("forces/exact_gravity_j2.toml",
     {"model.beads": 10, "environment.forces": [{"kind": "exact_gravity"}]}),
    ("forces/damping.toml", {"system.damping_ratio": 0.0} | CONSTANT)])
def test_accelerations_turn_with_the_axes(name, overrides):
    """The build's check compares the inertial equations with the model's at tau = 0
    only. Later in a segment the same chain is seen turned by Omega tau (the frame has
    turned under the axes): its accelerations must be the same ones turned, the added
    forces' included (the simplified system's axes do not turn: the same ones). To
    round-off of the tension terms (1e-12 of them, compare_with_model's scale;
    measured 2.1e-13 m/s^2 on a scale of 21)."""
    from tethersim.models.bead.problem import compare_with_model
    _, model = built(name, overrides)
    n = model.n_beads
    prob = model.compiled_problem("inertial")
    omega = prob.info["omega"]
    rng = np.random.default_rng(5)
    y = model.initial_state()
    y[3 * n:6 * n] += 1e-3 * rng.standard_normal(3 * n)
    z = prob.to_internal(y)
    base = np.empty_like(z)
    prob.rhs(0.0, z, prob.params, base)
    scale = compare_with_model(model, prob, y)[2]
    m = 3 * n + 1
    for tau in (300.0, 2000.0):
        got = np.empty_like(z)
        prob.rhs(tau, _turned(z, n, omega, tau), prob.params, got)
        want = _turned(base, n, omega, tau)
        assert np.max(np.abs(got[m:m + 3 * n] - want[m:m + 3 * n])) < 1e-12 * scale


def _axial_frequency(model):
    """The straight chain's fastest axial frequency: the eigenvalues of its stretches'
    equations x_j'' = k_{j-1} x_{j-1} / m_j - k_j (1 / m_j + 1 / m_{j+1}) x_j
    + k_{j+1} x_{j+1} / m_{j+1}, k_j = EA / l_j, the shuttle's end fixed."""
    m, l = model.chain.masses(), model.chain.rest_lengths()
    k = model.system.axial_stiffness / l
    inv = np.append(1.0 / m, 0.0)
    n = l.size
    a = np.diag(-k * (inv[:n] + inv[1:]))
    a += np.diag(k[:-1] * inv[1:n], -1) + np.diag(k[1:] * inv[1:n], 1)
    return float(np.sqrt(np.max(-np.linalg.eigvals(a).real)))


@pytest.mark.parametrize("name, overrides", [
    ("fig5_constant_length.toml", {"model.beads": 40}),
    ("forces/damping.toml", {"system.damping_ratio": 0.0, "model.beads": 80})])
def test_step_cap_finds_the_fastest_axial_mode(name, overrides):
    """The step cap's estimate of the fastest omega (integrate/rkn.py: power iteration on
    the compiled accelerations) against the chain's axial eigenvalues, which it was not
    written from: from below (30 steps of power iteration converge from below) and
    within 1e-3 (measured -4.1e-4 and -3.3e-4); the cap, 0.9 of the bound over it, then
    stays inside the bound."""
    from tethersim.integrate import rkn, rkn12
    from tethersim.integrate.workspace import aligned_zeros
    _, model = built(name, overrides)
    prob = model.compiled_problem("inertial")
    z = prob.to_internal(model.initial_state())
    f = np.empty(z.size)
    prob.rhs(0.0, z, prob.params, f)
    ws = aligned_zeros(rkn12.workspace_size(z.size))
    omega = rkn.fastest_frequency(prob.rhs, prob.params, 0.0, z, f, ws, rkn12.N_STAGES)
    assert -1e-3 < omega / _axial_frequency(model) - 1 < 1e-6


def test_jacobi_integral_kept():
    """The orbiting chain's Jacobi integral (its energy in the turning frame:
    BeadModel.jacobi, test_bead_jacobi.py) over 0.2 orbit at rtol 1e-10: relative drift
    below 1e-11 (each step's error moves J by ~ rtol |J| at most; the drift is far
    below, measured 1.3e-15, and a model error would be ~1e-7, test_bead_jacobi.py)."""
    _, model = built("fig5_constant_length.toml", {"model.beads": 20})
    t_end = 0.2 * model.system.orbit_period
    t_out = np.linspace(0.0, t_end, 41)
    seg = integrate_segment(model.rhs, 0.0, model.initial_state(), t_end, t_out, (), RKN,
                            1e-10, 1e-13)
    jac = np.array([model.jacobi(t, y) for t, y in zip(seg.t, seg.y)])
    assert np.max(np.abs(jac - jac[0])) / abs(jac[0]) < 1e-11


def test_fewer_evaluations_at_equal_error():
    """Fig. 5 at 40 beads over 0.05 orbit: RKN12 at rtol 1e-8 is at least as accurate as
    DOP853 (link vectors) at rtol 1e-8 with fewer evaluations (measured at 80 beads:
    5x more accurate, 2.4x fewer)."""
    _, model = built("fig5_constant_length.toml", {"model.beads": 40})
    t_end = 0.05 * model.system.orbit_period
    tight, _ = _positions(model, VECTORS, t_end, 1e-12, 1e-15)
    err = {}
    for method in (RKN, VECTORS):
        got, seg = _positions(model, method, t_end, 1e-8, 1e-11)
        err[method] = (np.max(np.abs(got - tight)), seg.n_rhs)
    assert err[RKN][0] <= err[VECTORS][0]
    assert err[RKN][1] < err[VECTORS][1]


@pytest.mark.parametrize("name, overrides, reason", [
    ("fig7_retrieval.toml", {}, "control law"),
    ("forces/damping.toml", {}, "damping"),
    ("forces/drag_250km.toml", {}, "forces"),
    ("forces/elliptic_orbit.toml", {}, "eccentric"),
])
def test_refused_where_the_equations_read_the_velocities(name, overrides, reason):
    sc, model = built(name, overrides)
    if sc.model.kind != "bead":
        pytest.skip("not a bead scenario")
    with pytest.raises(NotImplementedError, match=reason):
        model.compiled_problem("inertial")
    assert integration_method(sc, model) != RKN


def _bead_variants():
    from tethersim.scenario import load_variants
    for path in sorted(SCENARIOS.glob("*.toml")) + sorted(SCENARIOS.glob("*/*.toml")):
        for label, sc in load_variants(path):
            if sc.model.kind == "bead":
                yield pytest.param(sc, id=f"{path.stem}-{label}")


@pytest.mark.parametrize("scenario", list(_bead_variants()))
def test_inertial_form_agrees_with_the_model_wherever_it_exists(scenario):
    """Building the inertial problem checks its right-hand side (mapped: u' = r'' +
    2 W x r' + W x (W x r)), events and divergence test against BeadModel's at the
    initial state and random ones (problem.check_against_model), raising if they
    disagree; a chain it cannot carry is refused by name, never built."""
    from tethersim.models.bead.problem import inertial_refusal
    from tethersim.control import compiled as cl
    model = build_model(scenario, build_control(scenario))
    refusal = inertial_refusal(model, cl.compiled_law(model.control))
    if refusal is not None:
        with pytest.raises(NotImplementedError, match=re.escape(refusal)):
            model.compiled_problem("inertial")
        return
    prob = model.compiled_problem("inertial")
    assert prob.second_order and prob.info["coordinates"] == "inertial"


def test_default_path_takes_rkn12_at_a_fixed_reel():
    sc, model = built("fig5_constant_length.toml")
    assert integration_method(sc, model) == RKN
    for rtol, method in ((1e-4, RKN), (1e-3, RKN4), (1e-2, RKN4)):  # LOOSE_RTOL
        sc, model = built("fig5_constant_length.toml", {"run.rtol": rtol})
        assert integration_method(sc, model) == method
    sc, model = built("fig7_retrieval.toml")
    assert integration_method(sc, model) == VECTORS
