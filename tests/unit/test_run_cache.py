"""The run cache of the figures and the report: a result is reused while its scenario and the
code are unchanged."""
from pathlib import Path

from tethersim.reproduce.cache import cached_run
from tethersim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "scenarios" / "fig5_constant_length.toml"
SHORT = {"run.duration": "0.002 orbit", "run.output_interval": "4 s", "model.beads": 4,
         "run.method": "DOP853"}


def test_reused_while_the_scenario_text_is_unchanged(tmp_path):
    target = tmp_path / "case.nc"
    ran = []
    sc = load_scenario(FIG5, SHORT)
    first = cached_run(sc, target, on_run=ran.append)
    stamp = target.stat().st_mtime_ns
    again = cached_run(load_scenario(FIG5, SHORT), target, on_run=ran.append)
    assert ran == [sc.name] and target.stat().st_mtime_ns == stamp
    assert again.attrs["scenario"] == first.attrs["scenario"] == sc.source


def test_run_again_when_the_scenario_changed_or_asked(tmp_path):
    target = tmp_path / "case.nc"
    ran = []
    cached_run(load_scenario(FIG5, SHORT), target, on_run=ran.append)
    changed = load_scenario(FIG5, {**SHORT, "model.beads": 5})
    ds = cached_run(changed, target, on_run=ran.append)
    assert len(ran) == 2 and ds.attrs["scenario"] == changed.source
    cached_run(changed, target, rerun=True, on_run=ran.append)
    assert len(ran) == 3


def test_run_again_when_the_code_changed(tmp_path, monkeypatch):
    """A result of other code (another hash of the package's source) is never reused:
    the figures and the report show what the code they come with computes."""
    from tethersim.reproduce import cache
    target = tmp_path / "case.nc"
    ran = []
    sc = load_scenario(FIG5, SHORT)
    ds = cached_run(sc, target, on_run=ran.append)
    assert ds.attrs[cache.CODE_KEY] == cache.code_hash()
    monkeypatch.setattr(cache, "code_hash", lambda: "0" * 64)
    cached_run(load_scenario(FIG5, SHORT), target, on_run=ran.append)
    assert len(ran) == 2
    cached_run(load_scenario(FIG5, SHORT), target, on_run=ran.append)
    assert len(ran) == 2  # the result of the code now running is reused
