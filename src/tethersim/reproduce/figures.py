"""The paper's figures: run (or reuse) every case and draw it as the paper does.

Each figure is a scenario file of scenarios/ with its model variants. Results are
kept in DIR/data/<case>.nc and reused while the scenario text they were run from is
unchanged (cache.py); the data behind each figure is saved beside its PNG as CSV.
What each figure shows is decided here; the drawing is tethersim.plotting's.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cache import variant_runs


@dataclass(frozen=True)
class Figure:
    name: str
    scenario: str
    kind: str  # "panels", "modes", "shape"
    title: str


FIGURES = [
    Figure("fig5", "fig5_models.toml", "panels",
           "Fig. 5 constant length, orbiting: Galerkin (3, 3) vs 40 beads"),
    Figure("fig6", "fig6_models.toml", "panels",
           "Fig. 6 deployment, orbiting: Galerkin (3, 3) vs 80 beads"),
    Figure("fig7", "fig7_models.toml", "panels",
           "Fig. 7 retrieval, orbiting: Galerkin (3, 3) vs 80 beads"),
    Figure("fig8", "fig8_simplified_retrieval.toml", "panels",
           "Fig. 8 retrieval, simplified: nonlinear Galerkin (3, 3) vs 40 beads"),
    Figure("fig9", "fig9_modes.toml", "modes",
           "Fig. 9 divergence in retrieval vs number of modes (simplified system)"),
    Figure("fig10", "fig10_two_one_modes.toml", "panels",
           "Fig. 10 retrieval, simplified: nonlinear Galerkin (2, 1) vs 40 beads"),
    Figure("fig11", "fig11_skip_rope.toml", "shape",
           "Fig. 11 skip-rope motion at the end of retrieval (160 beads)"),
]
BY_NAME = {f.name: f for f in FIGURES}


def case_results(path: Path, data_dir: Path, rerun: bool = False, overrides=None,
                 on_run=None):
    """[(legend label, Dataset)] for every variant of a scenario file, running what is missing."""
    from ..plotting.panels import label_of
    return [(label or label_of(ds), ds)
            for label, ds in variant_runs(path, data_dir, rerun, overrides, on_run)]


def draw(figure: Figure, results, out_dir: Path) -> list[Path]:
    """Write the figure's PNG and the data behind it; returns the paths written."""
    import matplotlib.pyplot as plt

    from ..plotting.panels import modes_figure, panel_table, panels
    png = out_dir / f"{figure.name}.png"
    written = [png]
    if figure.kind == "panels":
        fig = panels(results, figure.title)
        table = panel_table(results)
    elif figure.kind == "modes":
        import pandas as pd
        rows = []
        for label, ds in results:
            n = int(ds.attrs.get("lateral_modes", 0))
            div = float(ds.attrs["divergence_orbits"]) if ds.attrs.get("status") == "diverged" else np.nan
            rows.append((n, div, float(ds["orbits"][-1])))
        rows.sort()
        fig = modes_figure(rows, figure.title)
        table = pd.DataFrame(rows, columns=["modes", "divergence_orbits", "end_orbits"])
    else:  # the tether's 3-D shape at the end
        from ..plotting.snapshot import snapshot
        label, ds = results[0]
        view = snapshot(ds, at="end", frame="body", exaggerate=1.0)
        fig = view.fig
        fig.suptitle(figure.title, fontsize=9)
        table = _shape_table(ds)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    csv = out_dir / f"{figure.name}.csv"
    table.to_csv(csv, index=False)
    written.append(csv)
    return written


def _shape_table(ds):
    import pandas as pd
    last = ds.isel(time=-1)
    pos = last["bead_position"].values
    pos = pos[np.isfinite(pos[:, 0])]
    return pd.DataFrame(pos, columns=["X", "Y", "Z"])


def make_figures(out_dir, names=None, rerun=False, scenarios_dir="scenarios", overrides=None,
                 on_run=None) -> dict:
    """Run or reuse every case and draw every figure; {name: [paths]}."""
    out_dir = Path(out_dir)
    data_dir = out_dir / "data"
    data_dir.mkdir(parents=True, exist_ok=True)
    done = {}
    for figure in FIGURES:
        if names and figure.name not in names:
            continue
        path = Path(scenarios_dir) / figure.scenario
        results = case_results(path, data_dir, rerun, overrides, on_run)
        done[figure.name] = draw(figure, results, out_dir)
    return done
