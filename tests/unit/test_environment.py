"""The environment and force contracts (environment/base.py) and how the models see them.

Round-off. The numpy forms and the compiled twins evaluate the same products in
the same order where the kernels rely on it (bitwise, below), and otherwise
differ by a few ulps of the terms summed: rtol 1e-14 of those terms.
"""
import math

from dataclasses import replace

import numpy as np
import pytest
from numba import njit

from tethersim import load_scenario, simulate
from tethersim.control import build_control
from tethersim.environment import (ConstantForce, Force, OrbitingEnvironment,
                                   SimplifiedEnvironment, make_environment, parse_force)
from tethersim.environment.compiled import (NO_FORCES, force_at, orbiting_gravity,
                                            orbiting_static, orbiting_terms, pack_forces,
                                            simplified_gravity, simplified_static,
                                            simplified_terms)
from tethersim.frame import body_axes
from tethersim.models import build_model
from tethersim.models.bead import BeadChain, build_bead_model
from tethersim.models.bead import problem_kernel as pk
from tethersim.models.setup import ModelSetup
from tethersim.models.bead.problem import compare_with_model, compiled_problem, pack_params
from tethersim.models.bead.kernel import (_link_terms, _point_terms, cartesian_derivative_into,
                                          state_derivative_into)
from tethersim.models.bead.reference import lumped_lengths
from tethersim.models.galerkin import build_galerkin_model
from tethersim.models.galerkin import problem as gp
from tethersim.scenario import ScenarioError
from tethersim.simulation import integration_method
from tethersim.system import System

FIG5 = "scenarios/fig5_constant_length.toml"
FIG8 = "scenarios/fig8_simplified_retrieval.toml"
SIMPLIFIED = System(kind="simplified", gravity=0.0704)
FORCE = ConstantForce(subsatellite=(0.3, -1.0, 2.0), per_length=(1e-5, -2e-5, 3e-5))


def environments():
    return [make_environment(System()), make_environment(SIMPLIFIED)]


def test_environment_of_each_system_kind():
    assert isinstance(environments()[0], OrbitingEnvironment)
    assert isinstance(environments()[1], SimplifiedEnvironment)
    with pytest.raises(ValueError, match="system.kind"):
        make_environment(System(kind="tumbling"))


# -- Environment rules 3 and 4: one field, two forms ---------------------------------------
@pytest.mark.parametrize("env", environments(), ids=["orbiting", "simplified"])
def test_lvlh_acceleration_is_the_body_gravity_plus_the_frame_terms(env):
    """Rule 4: acceleration(r, v) = -a_G(r) - W x (W x r) - 2 W x v, W = frame_rate X,
    a_G from gravity() in body components mapped to LVLH, at any body frame."""
    rng = np.random.default_rng(1)
    w = np.array([env.frame_rate, 0.0, 0.0])
    for _ in range(5):
        theta, phi = rng.uniform(-1, 1, 2)
        rot = np.stack(body_axes(theta, phi), axis=1)  # body -> LVLH
        r, v = rng.normal(0, 2e4, (7, 3)), rng.normal(0, 10.0, (7, 3))
        ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
        a_g = env.gravity(r @ rot, ct, st, cp, sp) @ rot.T
        expect = -a_g - np.cross(w, np.cross(w, r)) - 2 * np.cross(w, v)
        got = env.acceleration(r, v)
        scale = np.max(np.abs(a_g)) + env.frame_rate * np.max(np.abs(v)) + 1e-300
        assert np.max(np.abs(got - expect)) <= 1e-14 * scale


@pytest.mark.parametrize("env", environments(), ids=["orbiting", "simplified"])
def test_acceleration_is_affine(env):
    """Rule 3: what the bead links rely on, a(r1, v1) - a(r2, v2) = a(r1 - r2, v1 - v2)
    - a(0, 0)."""
    rng = np.random.default_rng(2)
    r1, r2, v1, v2 = rng.normal(0, 1e4, (4, 3))
    zero = np.zeros(3)
    lhs = env.acceleration(r1, v1) - env.acceleration(r2, v2)
    rhs = env.acceleration(r1 - r2, v1 - v2) - env.acceleration(zero, zero)
    assert np.allclose(lhs, rhs, rtol=0, atol=1e-14 * np.max(np.abs(env.acceleration(r1, v1))))


@pytest.mark.parametrize("env, terms, gravity_twin, static_twin", [
    (environments()[0], orbiting_terms, orbiting_gravity, orbiting_static),
    (environments()[1], simplified_terms, simplified_gravity, simplified_static)],
    ids=["orbiting", "simplified"])
def test_compiled_twins_equal_the_numpy_forms(env, terms, gravity_twin, static_twin):
    """Rule 7: the twins, summed, are the numpy forms, to round-off."""
    rng = np.random.default_rng(3)
    g = getattr(env, "g", 0.0)
    for _ in range(5):
        r, v = rng.normal(0, 2e4, 3), rng.normal(0, 10.0, 3)
        t = call(terms, env.omega, g, 1.0, *r, *v)
        total = np.array(t[0:3]) + np.array(t[3:6]) + np.array(t[6:9])
        ref = env.acceleration(r, v)
        assert np.allclose(total, ref, rtol=1e-14, atol=1e-14 * np.max(np.abs(ref)))
        theta, phi = rng.uniform(-1, 1, 2)
        ct, st, cp, sp = np.cos(theta), np.sin(theta), np.cos(phi), np.sin(phi)
        yb = (ct * sp, ct * cp, -st)
        ref = env.gravity(r[None, :], ct, st, cp, sp)[0]
        assert np.allclose(call(gravity_twin, env.omega, g, *r, *yb), ref, rtol=1e-14,
                           atol=1e-14 * np.max(np.abs(ref)))
    y = np.linspace(0.0, 2e4, 7)
    ref = env.static(y, 2e4)
    sysm = env.system
    for k, yk in enumerate(y):
        if env.code == 0:
            got = static_twin(yk, 2e4, env._k1, env._k2)
        else:
            got = static_twin(yk, 2e4, g, sysm.axial_stiffness, sysm.subsatellite_mass,
                              sysm.tether_density)
        assert np.allclose(got, [np.broadcast_to(a, y.shape)[k] for a in ref], rtol=1e-14,
                           atol=0.0)


@njit
def call(fn, *args):
    return fn(*args)


# -- the compiled kernels keep their arithmetic, bit for bit -------------------------------
@njit(fastmath=False)
def _old_link(ax, ay, az, omega, L, ex, ey, dry, drz):
    """The link kernel's frame terms as written before the environment package."""
    w2 = omega * omega
    ax = ax - w2 * L * ex
    ay = ay + 3.0 * w2 * L * ey + 2.0 * omega * drz
    az = az - 2.0 * omega * dry
    return ax, ay, az


@njit(fastmath=False)
def _new_link(ax, ay, az, omega, gravity, L, ex, ey, ez, drx, dry, drz, orbiting, last):
    if orbiting:
        return _link_terms(orbiting_terms(omega, gravity, L, ex, ey, ez, drx, dry, drz),
                           ax, ay, az, last)
    return _link_terms(simplified_terms(omega, gravity, L, ex, ey, ez, drx, dry, drz),
                       ax, ay, az, last)


@njit(fastmath=False)
def _old_point(ax, ay, az, omega, gravity, x, y, vy, vz, orbiting):
    """The Cartesian kernel's frame terms as written before the environment package."""
    w2 = omega * omega
    if orbiting:
        ax -= w2 * x
        ay += 3.0 * w2 * y + 2.0 * omega * vz
        az -= 2.0 * omega * vy
    else:
        ay += gravity
    return ax, ay, az


@njit(fastmath=False)
def _new_point(ax, ay, az, omega, gravity, x, y, z, vx, vy, vz, orbiting):
    if orbiting:
        return _point_terms(orbiting_terms(omega, gravity, 1.0, x, y, z, vx, vy, vz),
                            ax, ay, az)
    return _point_terms(simplified_terms(omega, gravity, 1.0, x, y, z, vx, vy, vz), ax, ay, az)


@njit(fastmath=False)
def _old_body(ax, ay, az, om2, grav, px, py, pz, yx, yy, yz, orbiting):
    """galerkin_solve's gravity as written before the environment package."""
    if orbiting:
        pY = px * yx + py * yy + pz * yz
        ax += om2 * (px - 3 * pY * yx)
        ay += om2 * (py - 3 * pY * yy)
        az += om2 * (pz - 3 * pY * yz)
    else:
        ax -= grav * yx
        ay -= grav * yy
        az -= grav * yz
    return ax, ay, az


@njit(fastmath=False)
def _new_body(ax, ay, az, omega, grav, px, py, pz, yx, yy, yz, orbiting):
    if orbiting:
        gx, gy, gz = orbiting_gravity(omega, grav, px, py, pz, yx, yy, yz)
    else:
        gx, gy, gz = simplified_gravity(omega, grav, px, py, pz, yx, yy, yz)
    return ax + gx, ay + gy, az + gz


@pytest.mark.parametrize("orbiting", [True, False])
def test_twins_keep_the_kernels_arithmetic_bitwise(orbiting):
    """The kernels call the twins instead of their own expressions: every product and
    sum is the one they formed before (absent terms are -0.0, the additive identity),
    so every existing result is unchanged bit for bit."""
    rng = np.random.default_rng(4)
    omega, gravity = System().omega, 0.0704
    for _ in range(200):
        a = rng.normal(0, 1e-3, 3) * rng.choice([1e-6, 1.0, 1e3])
        L, ex, ey, ez, drx, dry, drz = rng.normal(0, 1, 7) * [1e3, 1, 1, 1, 1, 1, 1]
        last = bool(rng.integers(2))
        if rng.integers(4) == 0:
            a[rng.integers(3)] = -0.0  # the sign of a zero survives too
        old = _old_link(*a, omega, L, ex, ey, dry, drz) if orbiting else (
            (a[0], a[1] + gravity, a[2]) if last else tuple(a))
        assert bits(_new_link(*a, omega, gravity, L, ex, ey, ez, drx, dry, drz, orbiting,
                              last)) == bits(old)
        x, y, z, vx, vy, vz = rng.normal(0, 1e4, 6)
        assert (bits(_new_point(*a, omega, gravity, x, y, z, vx, vy, vz, orbiting))
                == bits(_old_point(*a, omega, gravity, x, y, vy, vz, orbiting)))
        yb = rng.normal(0, 1, 3)
        assert (bits(_new_body(*a, omega, gravity, x, y, z, *yb, orbiting))
                == bits(_old_body(*a, omega * omega, gravity, x, y, z, *yb, orbiting)))


def bits(values):
    return np.array(values, dtype=np.float64).view(np.uint64).tolist()


# -- forces: lumping, registry, configuration ---------------------------------------------
@pytest.mark.parametrize("segments, anchor", [([500.0], 0.0), ([500.0], 120.0),
                                              ([400.0, 500.0], 0.0),
                                              ([500.0] * 7, 230.0)])
def test_lumped_lengths_are_the_mass_lumping(segments, anchor):
    """Bead j carries the tether length its mass lumps (chain.py): m_j = rho lumped_j
    (+ m on bead 1), and they add up to l."""
    chain = BeadChain(np.array(segments), anchor, 500.0, 8.35e-3)
    lumped = lumped_lengths(chain.rest_lengths())
    expect = chain.masses() - np.eye(len(segments))[0] * 500.0
    assert np.allclose(chain.tether_density * lumped, expect, rtol=1e-14, atol=1e-12)
    assert math.isclose(lumped.sum(), chain.length, rel_tol=1e-14)


def test_constant_force_numpy_and_compiled():
    r, v, tangent = np.ones((4, 3)), np.zeros((4, 3)), np.tile([0.0, 1.0, 0.0], (4, 1))
    assert np.array_equal(FORCE.per_length(0.0, r, v, tangent),
                          np.tile([1e-5, -2e-5, 3e-5], (4, 1)))
    assert np.array_equal(FORCE.on_subsatellite(0.0, r[0], v[0], tangent[0]), [0.3, -1.0, 2.0])
    block = pack_forces([FORCE, FORCE])
    point = (0.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    assert force_at(block, *point, True) == (0.6, -2.0, 4.0)
    assert force_at(block, *point, False) == (2e-5, -4e-5, 6e-5)
    assert force_at(NO_FORCES, *point, True) == (0.0, 0.0, 0.0)


def test_force_from_a_table_with_units():
    force = parse_force({"kind": "constant", "subsatellite": ["0 N", "0 N", "50 mN"],
                         "per_length": ["0 N/m", "1 N/km", "0 N/m"]})
    assert np.allclose(force.subsatellite, [0, 0, 0.05])
    assert np.allclose(force.distributed, [0, 1e-3, 0])
    assert force.describe() == ("constant(subsatellite=[0, 0, 0.05] N, "
                                "per_length=[0, 0.001, 0] N/m)")


@pytest.mark.parametrize("table, message", [
    ({"kind": "plasma"}, "environment.forces.0: unknown force kind 'plasma' (known: "
                         "'constant', 'exact_gravity', 'j2', 'drag', 'electrodynamic')"),
    ({"subsatellite": ["1 N", "0 N", "0 N"]}, "environment.forces.0: a force needs a kind"),
    ({"kind": "constant", "subsatellite": ["0 N", "0 N", "0.05 m"]},
     "environment.forces.0.subsatellite.2: '0.05 m' has the wrong unit"),
    ({"kind": "constant", "per_length": ["1 N", "0 N/m", "0 N/m"]},
     "environment.forces.0.per_length.0: '1 N' has the wrong unit"),
    ({"kind": "constant", "along": 1}, "environment.forces.0.along: unknown key")])
def test_bad_force_tables_are_one_line_errors_naming_the_key(table, message):
    with pytest.raises(ScenarioError) as err:
        load_scenario(FIG5, {"environment.forces": [table]})
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


def _setup(sc, forces):
    """The scenario resolved for a model builder, with these added forces."""
    return replace(ModelSetup.from_scenario(sc), forces=tuple(forces))


def test_scenario_forces_reach_the_models_and_the_results():
    over = {"environment.forces": [{"kind": "constant", "subsatellite": ["0 N", "0 N", "1 N"]}],
            "model.beads": 3, "run.duration": "20 s", "run.output_interval": "10 s"}
    sc = load_scenario(FIG5, over)
    bead = build_model(sc, build_control(sc))
    assert len(bead.forces) == 1 and np.array_equal(bead.forces[0].subsatellite, [0, 0, 1])
    setup = ModelSetup.from_scenario(sc)
    gal = build_galerkin_model(setup, build_control(sc))
    assert np.array_equal(gal.forces[0].subsatellite, [0, 0, 1])
    assert build_bead_model(replace(setup, forces=()), build_control(sc)).forces == ()
    ds = simulate(sc)
    assert ds.attrs["forces"].startswith("constant(subsatellite=[0, 0, 1] N")
    assert np.all(np.isnan(ds["jacobi"].values))  # a force does work
    assert simulate(load_scenario(FIG5, {k: v for k, v in over.items()
                                         if k != "environment.forces"})).attrs["forces"] == "none"


class PythonOnlyForce(Force):
    """A force with a numpy form only."""

    kind = "python-only"
    code = 99

    def per_length(self, t, r, v, tangent):
        return np.zeros(np.shape(r))

    def on_subsatellite(self, t, r, v, tangent):
        return np.array([0.0, 0.0, 1.0])

    def compiled_parameters(self):
        return ()


def test_a_force_without_a_compiled_twin_runs_on_scipy():
    sc = load_scenario(FIG5, {"model.beads": 3})
    for build in (build_bead_model, build_galerkin_model):
        model = build(_setup(sc, [PythonOnlyForce()]), build_control(sc))
        assert integration_method(sc, model) == "DOP853"
        with pytest.raises(NotImplementedError, match="no compiled form"):
            model.compiled_problem() if hasattr(model, "basis") else compiled_problem(model)
        assert np.all(np.isfinite(model.rhs(0.0, model.initial_state())))
    gal = build_galerkin_model(_setup(sc, [PythonOnlyForce()]), build_control(sc))
    same = build_galerkin_model(_setup(sc, [ConstantForce(subsatellite=(0, 0, 1))]),
                                build_control(sc))
    y = gal.initial_state()
    assert np.allclose(gal.rhs(0.0, y), same.rhs(0.0, y), rtol=1e-12, atol=1e-18)


# -- every right-hand side sees the force -------------------------------------------------
@pytest.mark.parametrize("path", [FIG5, "scenarios/fig7_retrieval.toml", FIG8])
@pytest.mark.parametrize("coordinates", ["native", "cartesian"])
def test_bead_compiled_force_terms_equal_the_model(path, coordinates):
    """The compiled problem (link and Cartesian form) and BeadModel.rhs (numpy force
    terms) agree at random states to the round-off of compiled.check_against_model; the
    force moves the derivative far beyond that."""
    sc = load_scenario(path, {"model.beads": 7})
    model = build_bead_model(_setup(sc, [FORCE]), build_control(sc))
    bare = build_bead_model(_setup(sc, ()), build_control(sc))
    prob = compiled_problem(model, coordinates)  # check_against_model runs here too
    rng = np.random.default_rng(5)
    n, y = model.n_beads, model.initial_state()
    y[3 * n:6 * n] += rng.normal(0, 1e-4, 3 * n)
    got, ref, scale, floor = compare_with_model(model, prob, y, 100.0)
    tol = 1e-12 * scale + floor if coordinates == "native" else 4 * n * 2.2e-16 * scale + floor
    assert np.max(np.abs(got - ref)) <= tol
    moved = np.max(np.abs(ref - compare_with_model(bare, compiled_problem(bare, coordinates),
                                                   y, 100.0)[1]))
    assert moved > 1e6 * tol


@pytest.mark.parametrize("path", [FIG5, FIG8])
def test_galerkin_numpy_and_compiled_force_terms_agree(path):
    """GalerkinModel's numpy kernel and galerkin_solve (and the compiled problem) with a
    force, to the round-off of problem.check_against_model."""
    sc = load_scenario(path, {"model.kind": "galerkin"})
    model = build_galerkin_model(_setup(sc, [FORCE]), build_control(sc))
    prob = gp.compiled_problem(model)  # check_against_model runs here
    for t, y in gp.check_states(model):
        got, ref, scale = gp.compare_with_model(model, prob, y, t)
        model.compiled = False
        numpy_ref = model.rhs(t, y)
        model.compiled = True
        assert np.all(np.abs(numpy_ref - ref) <= 1e-9 * scale)  # the kernels' own test bound


# -- no force: nothing runs, nothing changes ----------------------------------------------
def test_no_force_leaves_the_compiled_problems_as_they_were():
    """Without forces slot 23 is 0 and the parameter vectors keep their size; with them
    the block follows everything else. The compiled bead rhs is then the bare kernel's
    output bit for bit (link and Cartesian form)."""
    sc = load_scenario(FIG5, {"model.beads": 5})
    model = build_bead_model(_setup(sc, ()), build_control(sc))
    p = pack_params(model)
    assert p[pk.FORCES] == 0.0 and p.size == pk.size(5)
    forced = build_bead_model(_setup(sc, [FORCE]), build_control(sc))
    pf = pack_params(forced)
    # (the measured-state record's scratch slots hold nan until a law reads them)
    assert pf[pk.FORCES] == pk.size(5) and np.array_equal(pf[:pk.size(5)][pk.FORCES + 1:],
                                                          p[pk.FORCES + 1:], equal_nan=True)
    assert np.array_equal(pf[pk.size(5):], pack_forces([FORCE]))
    n, y = 5, model.initial_state()
    rest, inv = model._layout(y[-1])[:2]
    sysm = model.system
    for coordinates in ("native", "cartesian"):
        prob = compiled_problem(model, coordinates)
        z = prob.to_internal(y) if prob.to_internal else y
        got, bare = np.empty_like(z), np.empty_like(z)
        prob.rhs(0.0, z, prob.params, got)
        if coordinates == "native":
            state_derivative_into(z, n, rest, inv, sysm.axial_stiffness, sysm.omega, 0.0, True,
                                  False, bare, np.empty((4, 0)))
        else:
            cartesian_derivative_into(z, n, rest, inv, sysm.axial_stiffness, sysm.omega, 0.0,
                                      True, False, bare)
        assert np.array_equal(got[:6 * n], bare[:6 * n])
    gal = build_galerkin_model(_setup(sc, ()), build_control(sc))
    pg = gp.pack_params(gal)
    assert pg[gp.FORCES] == 0.0
    pf = gp.pack_params(build_galerkin_model(_setup(sc, [FORCE]), build_control(sc)))
    end = int(pf[gp.FORCES])  # the forces' block after the tables, nothing else moved
    if pg[gp.WORK] == 0.0:  # (the table products' scratch, if any, is last in both)
        assert end == pg.size
    assert end <= pg.size
    assert np.array_equal(pf[gp.HEADER:end], pg[gp.HEADER:end], equal_nan=True)
