"""`tethersim figures` and `report`: the paper's figures and the reproduction report.

What to run, draw and write is tethersim.reproduce's; here are the arguments
and their checks.
"""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from .app import console, fail


def figures(
    out: Path = typer.Option(Path("figures"), "--out", help="directory for the PNGs and data"),
    only: Optional[List[str]] = typer.Option(None, "--only", help="e.g. --only fig7"),
    rerun: bool = typer.Option(False, "--rerun", help="run again even when results exist"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios", help="scenario directory"),
):
    """Run (or reuse) every case of the paper and draw each figure as the paper does."""
    from ..reproduce.figures import BY_NAME, make_figures
    for name in only or []:
        if name not in BY_NAME:
            fail(f"--only {name}: unknown figure (figures: {', '.join(BY_NAME)})")
    for name in only or BY_NAME:
        if not (scenarios / BY_NAME[name].scenario).is_file():
            fail(f"scenario file not found: {scenarios / BY_NAME[name].scenario}")
    written = make_figures(out, only, rerun, scenarios,
                           on_run=lambda name: console.print(f"running {name} ...", markup=False,
                                                             highlight=False))
    for name, paths in written.items():
        typer.echo(f"{name}: " + ", ".join(str(p) for p in paths))


def report(
    figures_dir: Path = typer.Option(Path("figures"), "--figures",
                                     help="where `tethersim figures` wrote"),
    output: Path = typer.Option(Path("docs/reproduction.md"), "-o", "--output"),
    scenarios: Path = typer.Option(Path("scenarios"), "--scenarios", help="scenario directory"),
):
    """Write the reproduction report (the paper's claims against our measured numbers)."""
    from ..reproduce.report import write_report
    if not (figures_dir / "data").is_dir():
        fail(f"{figures_dir}/data not found: run `tethersim figures --out {figures_dir}` first")
    path = write_report(figures_dir, output, scenarios)
    typer.echo(f"written {path}")
