"""`tethersim figures`: one PNG per figure of the paper, with the data behind it."""
from pathlib import Path

import pandas as pd
import pytest
from PIL import Image

from tethersim.reproduce.figures import FIGURES, make_figures
from tethersim.scenario import load_variants

ROOT = Path(__file__).resolve().parents[2]
SHORT = {"run.duration": "0.004 orbit", "run.output_interval": "4 s", "model.beads": 6,
         "run.method": "DOP853"}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    return out, make_figures(out, scenarios_dir=ROOT / "scenarios", overrides=SHORT)


def test_one_png_per_figure(written):
    out, done = written
    assert sorted(done) == sorted(f.name for f in FIGURES)
    for f in FIGURES:
        png = out / f"{f.name}.png"
        with Image.open(png) as im:
            im.verify()
        with Image.open(png) as im:
            assert im.format == "PNG" and im.size[0] > 300 and im.size[1] > 300


@pytest.mark.parametrize("figure", [f for f in FIGURES if f.kind == "panels"], ids=lambda f: f.name)
def test_panel_data_holds_every_model(written, figure):
    out, _ = written
    table = pd.read_csv(out / f"{figure.name}.csv")
    labels = [lb for lb, _ in load_variants(ROOT / "scenarios" / figure.scenario)]
    assert sorted(table["model"].unique()) == sorted(labels)
    for col in ("orbits", "u_mid", "w_mid", "v_end", "tension0_nd"):
        assert col in table and table[col].notna().all()


def test_modes_figure_data(written):
    out, _ = written
    table = pd.read_csv(out / "fig9.csv")
    assert list(table["modes"]) == list(range(1, 8))


def test_results_are_reused(written, tmp_path):
    out, _ = written
    data = out / "data"
    before = {p.name: p.stat().st_mtime_ns for p in data.glob("*.nc")}
    make_figures(out, names=["fig5"], scenarios_dir=ROOT / "scenarios", overrides=SHORT)
    after = {p.name: p.stat().st_mtime_ns for p in data.glob("*.nc")}
    assert before == after  # nothing ran again


def test_report_numbers_come_from_the_runs(written, tmp_path):
    import re

    from tethersim.reproduce.numbers import fmt
    from tethersim.reproduce.report import write_report
    from tethersim.results import read_netcdf
    out, _ = written
    path = write_report(out, tmp_path / "reproduction.md", ROOT / "scenarios", extra_runs=False)
    text = path.read_text()
    for heading in ("## Fig. 5", "## Fig. 6", "## Fig. 7", "## Fig. 8", "## Fig. 9", "## Fig. 10",
                    "## Fig. 11"):
        assert heading in text
    assert text.count("Verdict") + text.count(": reproduced") + text.count(": not reproduced") > 5
    # the Fig. 7 table's bead row holds the run's own end length and peak reel speed
    fig7 = text[text.index("## Fig. 7"):text.index("## Fig. 8")]
    row = next(ln for ln in fig7.splitlines() if ln.startswith("| Bead |"))
    cells = re.split(r"\s*\|\s*", row.strip("| "))
    ds = read_netcdf(out / "data" / "fig7-bead.nc")
    assert cells[2] == fmt(float(ds.length[-1]) / 1e3, 4)
    assert cells[3] == fmt(float(abs(ds.length_rate).max()))
