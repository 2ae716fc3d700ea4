"""The `tethersim figures`, `plot` and `report` commands (registered on cli.app)."""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from .cli import app, console, fail


@app.command()
def figures(
    out: Path = typer.Option(Path("figures"), "--out", help="directory for the PNGs and data"),
    only: Optional[List[str]] = typer.Option(None, "--only", help="e.g. --only fig7"),
    rerun: bool = typer.Option(False, "--rerun", help="run again even when results exist"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios", help="scenario directory"),
):
    """Run (or reuse) every case of the paper and draw each figure as the paper does."""
    from .reproduce.figures import BY_NAME, make_figures
    for name in only or []:
        if name not in BY_NAME:
            fail(f"--only {name}: unknown figure (figures: {', '.join(BY_NAME)})")
    for name in only or BY_NAME:
        if not (scenarios / BY_NAME[name].scenario).is_file():
            fail(f"scenario file not found: {scenarios / BY_NAME[name].scenario}")
    written = make_figures(out, only, rerun, scenarios,
                           on_run=lambda name: console.print(f"running {name} ...", highlight=False))
    for name, paths in written.items():
        typer.echo(f"{name}: " + ", ".join(str(p) for p in paths))


@app.command()
def plot(
    results: List[Path] = typer.Argument(..., help="result files (netCDF) to overlay"),
    output: Path = typer.Option(..., "-o", "--output", help="PNG file to write"),
    title: str = typer.Option("", "--title"),
    retrieval: bool = typer.Option(False, "--retrieval",
                                   help="length, reel rate, angles, u, w, tension of one result"),
):
    """Draw the standard panels (u(l/2), w(l/2), v(l), T(0)) of one or more results."""
    from .plotting.panels import label_of, panels, retrieval_histories
    from .results import read_netcdf
    if output.suffix.lower() != ".png":
        fail(f"--output {output}: expected a .png file")
    loaded = []
    for path in results:
        if not path.is_file():
            fail(f"result file not found: {path}")
        try:
            ds = read_netcdf(path)
        except Exception:
            fail(f"{path}: not a netCDF result")
        if "u_mid" not in ds or "orbits" not in ds:
            fail(f"{path}: not a tethersim result (no u_mid/orbits)")
        loaded.append((label_of(ds), ds))
    if retrieval and len(loaded) != 1:
        fail("--retrieval draws one result")
    name = title or ", ".join(p.stem for p in results)
    fig = retrieval_histories(loaded[0][1], name) if retrieval else panels(loaded, name)
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_suffix(".part.png")
    fig.savefig(tmp, dpi=110)
    tmp.replace(output)
    typer.echo(f"written {output}")


@app.command()
def report(
    figures_dir: Path = typer.Option(Path("figures"), "--figures", help="where `tethersim figures` wrote"),
    output: Path = typer.Option(Path("docs/reproduction.md"), "-o", "--output"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios", help="scenario directory"),
):
    """Write the reproduction report (the paper's claims against our measured numbers)."""
    from .reproduce.report import write_report
    if not (figures_dir / "data").is_dir():
        fail(f"{figures_dir}/data not found: run `tethersim figures --out {figures_dir}` first")
    path = write_report(figures_dir, output, scenarios)
    typer.echo(f"written {path}")
