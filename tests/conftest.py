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
