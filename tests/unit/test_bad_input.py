"""Bad input: exit status 2, one line naming the key, no traceback, no output file."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "tethersim", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120)


CASES = [
    # (overrides, words the message must contain)
    (["--set", "system.bogus=1"], ["system.bogus", "unknown key"]),
    (["--set", 'initial.length="20 kg"'], ["initial.length", "wrong unit"]),
    (["--set", "initial.length=20"], ["initial.length", "no unit"]),
    (["--set", 'system.subsatellite_mass="-500 kg"'], ["system.subsatellite_mass", "greater than 0"]),
    (["--set", 'system.subsatellite_mass="0 kg"'], ["system.subsatellite_mass", "greater than 0"]),
    (["--set", 'system.axial_stiffness="0 N"'], ["system.axial_stiffness", "greater than 0"]),
    (["--set", "model.beads=0"], ["model.beads", "greater than 0"]),
    (["--set", "model.beads=-3"], ["model.beads", "greater than 0"]),
    (["--set", 'initial.length="nan km"'], ["initial.length", "finite"]),
    (["--set", "run.rtol=nan"], ["run.rtol", "finite"]),
    (["--set", 'run.duration="0 s"'], ["run.duration", "positive"]),
    (["--set", 'run.duration="-1 orbit"'], ["run.duration", "positive"]),
    (["--set", 'initial.amplitude=["0.1 km", "0 km"]'], ["initial.amplitude"]),
    (["--set", "nonsense"], ["key=value"]),
    (["--set", 'model.kind="galerkin"', "--set", 'run.method="RODAS4-compiled-cartesian"'],
     ["run.method", "model.kind"]),
    (["--set", 'run.method="RK4"'], ["run.method"]),
]


@pytest.mark.parametrize("overrides,words", CASES, ids=[" ".join(c[0][1::2]) for c in CASES])
def test_bad_override_exits_2_with_one_line(tmp_path, overrides, words):
    out = tmp_path / "out.nc"
    res = run_cli("run", str(FIG5), "-o", str(out), "-q", *overrides)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    for w in words:
        assert w in lines[0], lines[0]
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_missing_file(tmp_path):
    res = run_cli("run", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "o.nc"))
    assert res.returncode == 2
    assert "not found" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "o.nc").exists()


def test_invalid_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[system\nkind = 3\n")
    res = run_cli("run", str(bad), "-o", str(tmp_path / "o.nc"))
    assert res.returncode == 2
    assert "not valid TOML" in res.stderr and "Traceback" not in res.stderr


def test_load_scenario_reports_key():
    from tethersim import ScenarioError, load_scenario
    with pytest.raises(ScenarioError, match=r"^model\.beads: "):
        load_scenario(FIG5, overrides={"model.beads": 0})


def test_text_given_is_printed_as_given(tmp_path):
    """Brackets in a path or a name are printed, not read as rich markup."""
    missing = tmp_path / "case[bold]1.toml"
    res = run_cli("run", str(missing))
    assert res.returncode == 2
    assert f"scenario file not found: {missing}" in res.stderr
    res = run_cli("figures", "--only", "fig[red]5")
    assert res.returncode == 2
    assert "--only fig[red]5: unknown figure" in res.stderr
