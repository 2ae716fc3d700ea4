"""Keys of another model in [model] are refused; variant files keep working."""
import glob
import subprocess
import sys
from pathlib import Path

import pytest

import tethersim
from tethersim import ScenarioError
from tethersim.models import register_model
from tethersim.models.registry import model_keys
from tethersim.scenario import load_variants
from tethersim.simulation import revalidated

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"


@pytest.mark.parametrize("over, message", [
    ({"model.lateral_modes": 2},
     "model.lateral_modes is a key of the galerkin model; this scenario uses model.kind = bead"),
    ({"model.kind": "galerkin", "model.slack": True},
     "model.slack is a key of the bead model; this scenario uses model.kind = galerkin"),
])
def test_a_key_of_the_other_model_is_refused(over, message):
    with pytest.raises(ScenarioError) as err:
        tethersim.load_scenario(FIG5, over)
    assert str(err.value) == message


def test_a_key_in_the_same_table_as_the_kind_is_refused(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[model]\nkind = "bead"\nbeads = 4\nnonlinear = false\n')
    with pytest.raises(ScenarioError, match="model.nonlinear is a key of the galerkin"):
        tethersim.load_scenario(p)


def test_switching_the_kind_leaves_the_files_keys_of_the_other_model_out():
    sc = tethersim.load_scenario(FIG5, {"model.kind": "galerkin"})  # the file sets beads
    assert sc.model.kind == "galerkin" and "beads" not in sc.source


def test_every_scenario_file_and_variant_loads_and_revalidates():
    for path in sorted(glob.glob(str(ROOT / "scenarios" / "*.toml"))):
        tethersim.load_scenario(path)
        for label, sc in load_variants(path):
            assert revalidated(sc) == sc, (path, label)
            assert sc.model.foreign_key() is None
            assert set(sc.model.model_fields_set) <= set(model_keys(sc.model.kind))


def test_a_shared_override_reaches_only_the_variants_that_read_it():
    cases = dict(load_variants(ROOT / "scenarios" / "fig5_models.toml", {"model.beads": 7}))
    assert cases["Bead"].model.beads == 7
    assert "beads" not in cases["Linear Galerkin"].source
    with pytest.raises(ScenarioError, match="model.beads is a key of the bead model"):
        load_variants(ROOT / "scenarios" / "fig9_modes.toml", {"model.beads": 7})
    # overrides for many files (the figures' cases): each file takes what its models read
    for path in ("fig9_modes.toml", "fig5_constant_length.toml"):
        for _, sc in load_variants(ROOT / "scenarios" / path,
                                   {"model.beads": 7, "model.lateral_modes": 2},
                                   across_files=True):
            assert sc.model.foreign_key() is None
            assert (sc.model.beads == 7) == (sc.model.kind == "bead")


def test_a_registered_model_brings_its_keys(monkeypatch):
    from tethersim.models import registry
    monkeypatch.setattr(registry, "_BUILDERS", dict(registry._BUILDERS))  # undone after
    monkeypatch.setattr(registry, "_KEYS", dict(registry._KEYS))
    register_model("bead_like", "tethersim.models.bead:build_bead_model", keys=("beads",))
    sc = tethersim.load_scenario(FIG5, {"model.kind": "bead_like", "model.beads": 4})
    assert sc.model.beads == 4
    with pytest.raises(ScenarioError, match="model.slack is a key of the bead model"):
        tethersim.load_scenario(FIG5, {"model.kind": "bead_like", "model.slack": True})


def test_cli_refusal_is_one_line_exit_2(tmp_path):
    run = subprocess.run([sys.executable, "-m", "tethersim", "run", str(FIG5),
                          "--set", "model.longitudinal_modes=2"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 2
    lines = (run.stdout + run.stderr).strip().splitlines()
    assert lines == ["error: model.longitudinal_modes is a key of the galerkin model; this "
                     "scenario uses model.kind = bead"]
