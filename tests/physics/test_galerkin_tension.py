"""Two ways to the tension at O: Eq. (8a) (the y force balance of the whole deployed
tether and subsatellite, through the accelerations) and EA eps(0) (Eq. 5 at y = 0).
For the same displacement field they are equal in the continuum; in the truncated
series the accelerations carry the error of the longitudinal modes, so the gap
must close as longitudinal modes are added (not monotonically at every step)."""
from tethersim.models.galerkin import GalerkinModel
from tethersim.system import System

SYS = System()


def test_tension_at_O_two_ways_converge():
    gaps = {}
    for nl in (3, 7, 11):
        m = GalerkinModel(SYS, 3, nl, length=20e3, amplitude=(100.0, 1.0, 100.0), theta=0.05)
        obs = m.observables(0.0, m.initial_state())
        gaps[nl] = abs(obs["tension0"] - obs["tension0_strain"])
    assert gaps[11] < gaps[7] < 0.1 * gaps[3]
