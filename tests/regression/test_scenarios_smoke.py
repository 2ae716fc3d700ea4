"""Every shipped scenario, every variant: a short smoke run from the file as shipped
(with fewer beads and a tiny duration), checking the result is sane."""
from pathlib import Path

import numpy as np
import pytest

from tethersim import simulate
from tethersim.scenario import load_variants

SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "scenarios").glob("*.toml"))
CASES = [(p, label) for p in SCENARIOS for label, _ in load_variants(p)]


@pytest.mark.parametrize("path,label", CASES, ids=[f"{p.stem}:{lb}" for p, lb in CASES])
def test_scenario_smoke(path, label):
    cases = dict(load_variants(path, {"run.duration": "0.003 orbit",
                                      "run.output_interval": "4 s"}))
    sc = cases[label]
    if sc.model.kind == "bead":
        sc = dict(load_variants(path, {"run.duration": "0.003 orbit", "model.beads": 8,
                                       "run.output_interval": "4 s"}))[label]
    ds = simulate(sc)
    assert ds.attrs["status"] == "completed", ds.attrs.get("status_message")
    assert ds.sizes["time"] >= 3
    for name in ("theta", "phi", "u_mid", "w_mid", "v_end", "tension0", "length"):
        assert np.all(np.isfinite(ds[name].values)), name
    # the tether starts near its static state: tension at O of the order of the
    # static tension at the initial length, never in compression this early
    assert float(ds["tension0"].min()) > 0
    assert abs(float(ds["length"][0]) - sc.initial.length) < 1e-3 * sc.initial.length
