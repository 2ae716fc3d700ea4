"""The Cartesian form of the bead chain (kernel.cartesian_derivative_into).

Checked two ways: against the chain written plainly in numpy (same formula: equal
to round-off of the result's terms), and against the link-coordinate kernel
through the exact map of rates (compiled.link_rates_to_beads), which is the
statement that both integrate the same equations. A bead's acceleration is a sum
of tension terms T/m that nearly cancel, and summing N link accelerations into
bead ones adds ~N eps of them; so differences are measured against the term
scale 2 max(T) max(1/m) (+ the frame terms), with rtol 4 N eps (at least 1e-13).
"""
import numpy as np
import pytest

from tethersim.models.bead.problem import (bead_cartesian_rhs, compiled_problem,
                                            link_rates_to_beads, links_to_beads,
                                            beads_to_links)
from tethersim.models.bead.kernel import cartesian_derivative_into
from tethersim.system import System

EA = 61645.0
OMEGA = System().omega


def plain(z, n, rest, inv_mass, orbiting, gravity, slack):
    pos, vel = z[:3 * n].reshape(n, 3), z[3 * n:6 * n].reshape(n, 3)
    link = pos - np.vstack([pos[1:], np.zeros((1, 3))])
    length = np.linalg.norm(link, axis=1)
    stretch = length - rest
    if slack:
        stretch = np.maximum(stretch, 0.0)
    ten = (EA * stretch / rest / length)[:, None] * link
    force = -ten
    force[1:] += ten[:-1]
    acc = force * inv_mass[:n, None]
    if orbiting:
        acc += np.stack([-OMEGA**2 * pos[:, 0], 3 * OMEGA**2 * pos[:, 1] + 2 * OMEGA * vel[:, 2],
                         -2 * OMEGA * vel[:, 1]], axis=1)
    else:
        acc[:, 1] += gravity
    return np.concatenate([vel.ravel(), acc.ravel()]), np.max(np.abs(ten)) * np.max(inv_mass)


@pytest.mark.parametrize("n", [1, 2, 3, 17, 80])
@pytest.mark.parametrize("orbiting, slack", [(True, False), (False, True)])
def test_cartesian_kernel_equals_plain_numpy(n, orbiting, slack):
    rng = np.random.default_rng(n)
    rest = rng.uniform(50, 500, n)
    inv_mass = np.concatenate([1 / rng.uniform(0.5, 5, n), [0.0]])
    pos = np.cumsum(rng.normal(0, 1, (n, 3)) * rest[:, None] * 0.6, axis=0)[::-1]
    z = np.concatenate([pos.ravel(), rng.normal(0, 1, 3 * n), [0.0]])
    out = np.empty_like(z)
    cartesian_derivative_into(z, n, rest, inv_mass, EA, OMEGA, 9.81, orbiting, slack, out)
    ref, terms = plain(z, n, rest, inv_mass, orbiting, 9.81, slack)
    frame = 4 * OMEGA**2 * np.max(np.abs(pos)) + 4 * OMEGA * np.max(np.abs(z[3 * n:])) + 9.81
    assert np.all(np.abs(out[:6 * n] - ref) <= 1e-13 * (2 * terms + frame))


@pytest.mark.parametrize("beads", [1, 3, 12])
def test_same_equations_as_link_coordinates(beads):
    from tethersim import load_scenario
    from tethersim.control import build_control
    from tethersim.models import build_model

    sc = load_scenario("scenarios/fig5_constant_length.toml", {"model.beads": beads})
    model = build_model(sc, build_control(sc))
    prob = compiled_problem(model, "cartesian", check=False)
    parts = prob.info["parts"]
    rng = np.random.default_rng(beads)
    n = beads
    y = model.initial_state()
    y[3 * n:6 * n] += rng.normal(0, 1e-3, 3 * n)  # rates beyond the initial ones
    z = links_to_beads(y, n)
    assert np.allclose(beads_to_links(z, n), y, rtol=0, atol=1e-12 * model.chain.length)
    out = np.empty_like(z)
    bead_cartesian_rhs(0.0, z, prob.params, out)
    ref = link_rates_to_beads(y, model.rhs(0.0, y), n)
    tension = EA * np.abs(y[2 * n:3 * n] - parts.rest) / parts.rest
    scale = np.max(np.abs(ref)) + 2 * np.max(tension) * np.max(parts.inv_mass)
    assert np.all(np.abs(out - ref) <= max(1e-13, 4 * n * np.finfo(float).eps) * scale)
