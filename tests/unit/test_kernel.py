"""The compiled bead kernel equals the numpy reference to round-off.

Tolerance. Both evaluate the same expressions in the same order (fastmath off);
they differ only in the last bit of sin/cos (numba's libm vs numpy's). A relative
error eps ~ 1.1e-16 in a basis component propagates through ~20 multiplications
and additions into each acceleration, where terms of size S cancel (tensions of
neighbouring links nearly balance; gravity gradient vs tension). The error bound
is then ~ c eps S with c a few tens, so we compare against the *term scale* S
(sum of the magnitudes of the terms that make up each acceleration), with
rtol = 1e-12 (~ 4500 eps): generous for round-off, far below any real error (a
wrong sign or index changes a result by O(S)).
"""
import numpy as np
import pytest

from tethersim.models.bead.kernel import (bead_chain_accelerations_compiled,
                                          state_derivative_into)
from tethersim.models.bead.reference import (bead_chain_accelerations,
                                       bead_chain_accelerations_numpy)
from tethersim.system import System

EA = 61645.0
OMEGA = System().omega
RTOL = 1e-12


def random_chain(rng, n, slack):
    rest = rng.uniform(50.0, 500.0, n)
    mass = rng.uniform(0.5, 5.0, n)
    mass[0] += 500.0
    inv_mass = np.concatenate((1.0 / mass, [0.0]))
    alpha = rng.uniform(-np.pi, np.pi, n)
    beta = rng.uniform(-1.0, 1.0, n)
    beta[: max(1, n // 4)] = rng.choice([-1.0, 1.0], max(1, n // 4)) * rng.uniform(0.97, 1.0)
    strain = rng.uniform(-2e-3, 4e-3, n) if slack else rng.uniform(0.0, 4e-3, n)
    length = rest * (1.0 + strain)
    q = np.stack([alpha, beta, length])
    # rates: angles ~ orbit rate to fast lateral waves, L' ~ axial oscillation
    dq = np.stack([rng.normal(0.0, 0.05, n), rng.normal(0.0, 0.05, n), rng.normal(0.0, 0.3, n)])
    return q, dq, rest, inv_mass


def term_scale(q, dq, rest, inv_mass, orbiting, gravity):
    """Magnitude of the terms summed into each acceleration (see module doc)."""
    alpha, beta, length = q
    da, db, dl = np.abs(dq)
    ten = np.abs(EA * (length - rest) / rest)
    inv_i, inv_n = inv_mass[:-1], inv_mass[1:]
    prev = np.concatenate(([0.0], ten[:-1]))
    nxt = np.concatenate((ten[1:], [0.0]))
    s = prev * inv_i + (inv_i + inv_n) * ten + nxt * inv_n
    if orbiting:
        s = s + 4 * OMEGA**2 * length + 4 * OMEGA * (dl + length * (da + db))
    s = s + abs(gravity) + 4 * dl * (da + db) + length * (da + db) ** 2
    cb = np.cos(beta)
    return np.stack([s / (length * cb * cb), s / length, s])


CASES = [(n, slack, orbiting) for n in (1, 2, 3, 17, 80) for slack in (False, True)
         for orbiting in (True, False)]


@pytest.mark.parametrize("n, slack, orbiting", CASES)
def test_compiled_equals_numpy(n, slack, orbiting):
    rng = np.random.default_rng(1000 * n + 10 * slack + orbiting)
    gravity = 0.0 if orbiting else 9.81
    for _ in range(5):
        q, dq, rest, inv_mass = random_chain(rng, n, slack)
        ref = bead_chain_accelerations_numpy(q, dq, rest, inv_mass, EA, OMEGA, gravity,
                                             orbiting, slack)
        got = bead_chain_accelerations_compiled(q, dq, rest, inv_mass, EA, OMEGA, gravity,
                                                orbiting, slack)
        scale = term_scale(q, dq, rest, inv_mass, orbiting, gravity)
        assert got.shape == (3, n)
        assert np.all(np.abs(got - ref) <= RTOL * scale)


def test_slack_links_carry_no_compression():
    rng = np.random.default_rng(7)
    q, dq, rest, inv_mass = random_chain(rng, 9, True)
    q[2] = rest * 0.99  # every link compressed
    dq[:] = 0.0
    acc = bead_chain_accelerations_compiled(q, dq, rest, inv_mass, EA, OMEGA, 0.0, False, True)
    assert np.all(acc == 0.0)  # no force at all: inertial frame, no gravity, at rest


def test_default_implementation_is_compiled_and_falls_back_for_array_stiffness():
    rng = np.random.default_rng(3)
    q, dq, rest, inv_mass = random_chain(rng, 5, False)
    args = (q, dq, rest, inv_mass)
    got = bead_chain_accelerations(*args, EA, OMEGA)
    assert np.array_equal(got, bead_chain_accelerations_compiled(*args, EA, OMEGA))
    ea = np.full(5, EA)  # per-link stiffness: the numpy reference handles it
    assert np.array_equal(bead_chain_accelerations(*args, ea, OMEGA),
                          bead_chain_accelerations_numpy(*args, ea, OMEGA))


@pytest.mark.parametrize("orbiting", [True, False])
def test_state_derivative_into_packs_rates_and_accelerations(orbiting):
    rng = np.random.default_rng(11)
    n = 6
    q, dq, rest, inv_mass = random_chain(rng, n, False)
    y = np.concatenate([q.ravel(), dq.ravel(), [0.0]])
    out = np.full(6 * n + 1, 123.0)
    state_derivative_into(y, n, rest, inv_mass, EA, OMEGA, 9.81, orbiting, False, out,
                          np.empty((4, 0)))
    acc = bead_chain_accelerations_compiled(q, dq, rest, inv_mass, EA, OMEGA, 9.81, orbiting)
    assert np.array_equal(out[: 3 * n], dq.ravel())
    assert np.array_equal(out[3 * n: 6 * n], acc.ravel())
    assert out[6 * n] == 123.0  # the reel entry belongs to the caller
    # the sines and cosines handed in (as the tension law's path does) change nothing
    trig = np.stack([np.sin(q[0]), np.cos(q[0]), np.sin(q[1]), np.cos(q[1])])
    given = np.full(6 * n + 1, 123.0)
    state_derivative_into(y, n, rest, inv_mass, EA, OMEGA, 9.81, orbiting, False, given, trig)
    assert np.array_equal(given, out)
