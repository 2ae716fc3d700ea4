"""Shared fixtures: the paper's system and the bead state's absolute tolerances."""
import numpy as np
import pytest

from tethersim.system import System


@pytest.fixture(scope="session")
def system():
    """The paper's values: m = 500 kg, rho = 8.35 kg/km, EA = 61645 N, h = 297 km."""
    return System()


@pytest.fixture(scope="session")
def bead_atol():
    """atol for the bead state [alpha, beta, L, alpha', beta', L', s] at a given rtol.

    Each component gets rtol times its natural scale: 1 rad for the angles, the
    link rest length h for L (so an angle error and a length error are the same
    position error h * rtol), Omega and Omega h for the rates, h for the reel s.
    """
    def atol(n_beads, link_length, omega, rtol):
        h = link_length
        return rtol * np.concatenate([np.ones(2 * n_beads), np.full(n_beads, h),
                                      np.full(2 * n_beads, omega),
                                      np.full(n_beads, omega * h), [h]])
    return atol


@pytest.fixture(scope="session")
def random_galerkin_state():
    """A Galerkin state drawn near a model's initial one, for comparing two evaluations of
    the right-hand side: the modal coordinates off by ~10 m and their rates by ~0.1 m/s,
    the libration angles by ~0.1 rad where the system librates (with libration_rates,
    their rates by ~1e-3 rad/s too)."""
    def draw(model, rng, libration_rates=False):
        N = model.n_coordinates
        y = model.initial_state()
        y[2:N] += rng.normal(size=N - 2) * 10.0
        y[N + 2:2 * N] += rng.normal(size=N - 2) * 0.1
        if model.env.librating:
            y[[0, 1]] += rng.normal(size=2) * 0.1
            if libration_rates:
                y[[N, N + 1]] += rng.normal(size=2) * 1e-3
        return y
    return draw


@pytest.fixture(scope="session")
def runs_agree():
    """assert(user, ref, tight, names, rtol): two runs of one law written twice agree.

    Where the two laws' round-off difference leaves the step sequence alone, the runs
    differ by round-off grown along the run, within a tenth of rtol of each observable's
    size. Where it flips a step decision (seen on an AMD EPYC at the Galerkin run's first
    steps) they differ by their integration errors: each within the reference run's own
    error against a tight run, so the two within twice it."""
    def check(user, ref, tight, names, rtol):
        for name in names:
            a, b, c = user[name].values, ref[name].values, tight[name].values
            own = np.max(np.abs(b - c))
            assert np.max(np.abs(a - b)) <= max(0.1 * rtol * np.max(np.abs(b)), 2.0 * own), \
                (name, np.max(np.abs(a - b)), own)
    return check
