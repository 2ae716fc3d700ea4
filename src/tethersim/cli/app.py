"""The typer app of `tethersim`, and what every command shares.

Here: the app (no commands: cli/__init__.py registers them), the stderr console,
`fail` (one line, exit status 2), `say` (one line on stdout), the --set overrides
and the --quiet option.

Only typer and rich are imported here; every command imports what it needs
(the library, xarray, matplotlib, dask) when it runs, so `tethersim --help`
loads none of that.
"""
from __future__ import annotations

from typing import Annotated, NoReturn

import typer
from rich.console import Console

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="tethersim: flexible tethered satellite systems.")
console = Console(stderr=True)


@app.callback()
def _root():
    """tethersim: flexible tethered satellite systems."""


def fail(message: str, code: int = 2) -> NoReturn:
    """One line, no traceback, exit status 2 for bad input."""
    console.print(f"[red]error:[/red] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def say(text: str, soft_wrap: bool = False) -> None:
    """A line on stdout (rich markup)."""
    Console().print(text, highlight=False, soft_wrap=soft_wrap)


def overrides(values: list[str] | None) -> dict:
    """The --set values as {key: value}; ScenarioError on a malformed one."""
    from ..scenario import parse_override
    out = {}
    for text in values or []:
        key, value = parse_override(text)
        out[key] = value
    return out


Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")]
