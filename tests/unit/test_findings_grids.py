"""scripts/findings: the maps' sweeps for either bead chain, and the count check's
measure of convergence (report.count_changes) on tables whose changes are known."""
from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts" / "findings"))

import grids  # noqa: E402
import report  # noqa: E402

BEAD_SWEEPS = ("orbit_amplitudes", "orbit_libration", "orbit_speed", "simplified_amplitudes",
               "simplified_speed", "orbit_check", "simplified_check")


def test_the_anchor_maps_keep_the_scenarios_method():
    for name, sweep in grids.sweeps("coarse", "anchor").items():
        assert "model.retrieval_method" not in sweep["set"] or name == "variable_mass"
    s = grids.sweeps("coarse", "anchor")
    assert s["orbit_speed"]["set"]["model.beads"] == grids.METHODS["anchor"][0]
    assert s["orbit_check"]["set"]["model.beads"] == grids.METHODS["anchor"][1]
    assert not [n for n in s if "_count_" in n]


def test_the_remesh_maps_hold_every_count_once(tmp_path):
    from tethersim.sweep import load_sweep
    s = grids.sweeps("coarse", "remesh")
    for name in BEAD_SWEEPS:
        assert s[name]["set"]["model.retrieval_method"] == "remesh", name
    assert s["variable_mass"] == grids.sweeps("coarse", "anchor")["variable_mass"]
    for system in ("orbit", "simplified"):
        counts = [s[f"{system}_speed"]["set"]["model.beads"], s[f"{system}_check"]["set"]["model.beads"]]
        counts += [s[n]["set"]["model.beads"] for n in s if n.startswith(f"{system}_count_")]
        assert sorted(counts) == sorted(set(grids.COUNTS) | set(grids.METHODS["remesh"]))
    # every sweep file is one tethersim accepts (its keys and values checked)
    for name in (n for n in s if "_count_" in n or n == "orbit_check"):
        path = tmp_path / f"{name}.toml"
        path.write_text(grids.sweep_text(name, s[name]))
        assert len(load_sweep(path).runs) == len(grids.GAINS["coarse"])


def test_an_unknown_method_is_named():
    with pytest.raises(ValueError, match="method: unknown bead method 'beads'"):
        grids.chain("beads")


def _table(status, index, ratio):
    arrival = [2.0 if s == "final_length" else float("nan") for s in status]
    return pd.DataFrame({"control.gains[0]": [0.25, 1.0], "control.final_length": [1e3, 1e3],
                         "status": status, "arrival_orbits": arrival, "skip_rope_index": index,
                         "skip_rope_phase_deg": [90.0, 90.0], "u_mid_amplitude_m": [100.0, 50.0],
                         "w_mid_amplitude_m": [100.0, 50.0], "arrival_amplitude_ratio": ratio})


def test_count_changes_are_relative_to_the_finer_count_over_runs_that_arrive():
    runs = {"orbit": {20: _table(["final_length", "final_length"], [0.5, 0.9], [1.2, 1.0]),
                      40: _table(["final_length", "left_physical_regime"], [0.8, 0.1], [1.1, 3.0]),
                      80: _table(["final_length", "final_length"], [1.0, 0.9], [1.0, 1.0])}}
    d = report.count_changes(runs)
    # only the first case arrives at 40 beads: |0.5 - 0.8| / 0.8, then |0.8 - 1| / 1
    assert d[("orbit", "skip_rope_index")] == pytest.approx({(20, 40): 0.375, (40, 80): 0.2})
    assert d[("orbit", "arrival_amplitude_ratio")] == pytest.approx(
        {(20, 40): 0.1 / 1.1, (40, 80): 0.1})
    assert d[("orbit", "u_mid_amplitude_m")] == {(20, 40): 0.0, (40, 80): 0.0}
