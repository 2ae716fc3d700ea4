"""The `tethersim` command. It parses arguments and calls the library."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from .scenario import ScenarioError, load_scenario, parse_override

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="tethersim: flexible tethered satellite systems.")
console = Console(stderr=True)


@app.callback()
def _root():
    """tethersim: flexible tethered satellite systems."""


def fail(message: str, code: int = 2):
    """One line, no traceback, exit status 2 for bad input."""
    console.print(f"[red]error:[/red] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _overrides(values: list[str] | None) -> dict:
    out = {}
    for text in values or []:
        key, value = parse_override(text)
        out[key] = value
    return out


@app.command()
def run(
    scenario: Path = typer.Argument(..., help="scenario file (TOML)"),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="netCDF file to write"),
    set_: Optional[List[str]] = typer.Option(None, "--set", help="override: key=TOML value"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
):
    """Run one scenario and write its results as netCDF."""
    from .results import write_netcdf
    from .simulation import simulate
    try:
        sc = load_scenario(scenario, _overrides(set_))
        out = output or Path("results") / f"{sc.name}.nc"
        if out.suffix != ".nc":
            fail(f"--output {out}: expected a .nc file")
        if out.exists() and out.is_dir():
            fail(f"--output {out} is a directory")
    except ScenarioError as err:
        fail(str(err))
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                  TextColumn("{task.fields[orbits]:.3f} orbit"), TimeElapsedColumn(),
                  console=console, disable=quiet, transient=True) as bar:
        task = bar.add_task(sc.name, total=1.0, orbits=0.0)
        omega = sc.physical_system().omega

        def progress(t, duration):
            bar.update(task, completed=t / duration, orbits=t * omega / 6.283185307179586)

        ds = simulate(sc, progress=progress)
    write_netcdf(ds, out)
    _summary(ds, out)
    if ds.attrs["status"] == "interrupted":
        raise typer.Exit(130)


def _summary(ds, out):
    status = ds.attrs["status"]
    end = float(ds["orbits"][-1]) if ds.sizes["time"] else 0.0
    c = Console()
    c.print(f"[bold]{ds.attrs['scenario_name']}[/bold]: {status} at {end:.4f} orbit "
            f"({ds.attrs['end_time_s']:.1f} s) in {ds.attrs['wall_time_s']:.1f} s wall", highlight=False)
    if ds.attrs.get("status_message"):
        c.print(f"  {ds.attrs['status_message']}", highlight=False)
    if ds.sizes["time"]:
        import numpy as np
        last = ds.isel(time=-1)
        c.print(f"  final: length {float(last['length']) / 1e3:.4f} km, "
                f"theta {np.degrees(float(last['theta'])):.3f} deg, "
                f"phi {np.degrees(float(last['phi'])):.3f} deg, "
                f"v_end {float(last['v_end']):.3f} m, "
                f"T0/(m Omega^2 L) {float(last['tension0_nd']):.4f}", highlight=False)
        c.print(f"  max |u_mid| {float(abs(ds['u_mid']).max()):.2f} m, "
                f"max |w_mid| {float(abs(ds['w_mid']).max()):.2f} m", highlight=False)
        if "jacobi" in ds and np.isfinite(ds["jacobi"]).all():
            j = ds["jacobi"].values
            c.print(f"  Jacobi integral drift {(j.max() - j.min()) / abs(j[0]):.2e} (relative)",
                    highlight=False)
    c.print(f"  written {out}", highlight=False)


def main():  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
