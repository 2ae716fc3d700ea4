"""Fig. 5 case, first 0.1 orbit: the Galerkin models against a 40-bead chain.

20 km, constant length, Amp = (100 m, 1 m, 100 m). The scale that tells the
models apart is the foreshortening of the lateral modes,
d = int (u_y^2 + w_y^2) / 2 dy = (pi A)^2 / (4 l) + (pi C)^2 / (4 l) ~ 2.5 m:
the nonlinear Galerkin model and the bead chain carry it in v_end, the linear
Galerkin model does not (the paper's finding). Lateral differences shrink as
modes are added (the bead chain's own error stays).
"""
from pathlib import Path

import numpy as np
import pytest

from tethersim.scenario import load_scenario
from tethersim.simulation import simulate

FIG5 = Path(__file__).resolve().parents[2] / "scenarios" / "fig5_constant_length.toml"
BASE = {"run.duration": "0.1 orbit", "run.output_interval": "5 s", "run.rtol": 1e-9}


def _run(**over):
    return simulate(load_scenario(FIG5, BASE | over))


@pytest.mark.slow
def test_fig5_first_tenth_orbit_against_beads():
    bead = _run(**{"model.kind": "bead", "model.beads": 40})
    runs = {key: _run(**{"model.kind": "galerkin", "model.nonlinear": nl,
                         "model.lateral_modes": n, "model.longitudinal_modes": n})
            for key, nl, n in (("nl3", True, 3), ("lin3", False, 3), ("nl7", True, 7))}
    for ds in (bead, *runs.values()):
        assert ds.attrs["status"] == "completed"

    def dev(key, name):
        return float(np.max(np.abs(runs[key][name].values - bead[name].values)))

    length, amp = 20e3, 100.0
    foreshortening = 2 * (np.pi * amp) ** 2 / (4 * length)
    assert dev("nl3", "v_end") < 0.1 * foreshortening
    assert dev("nl7", "v_end") < 0.1 * foreshortening
    assert dev("lin3", "v_end") > 0.5 * foreshortening
    for name in ("u_mid", "w_mid"):
        assert dev("nl7", name) < dev("nl3", name) < 0.05 * amp
