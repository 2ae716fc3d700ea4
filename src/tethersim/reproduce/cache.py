"""One run cache: a case's result is reused while the scenario it was run from, and the
code that ran it, are unchanged.

A result file holds the text of the scenario it was run from (attribute "scenario",
the scenario's `source`) and a hash of the package's source (attribute CODE_KEY,
`code_hash`); `cached_run` compares both with the scenario's and the running code's
and runs again when either differs or the file is missing: a result of other code is
never read as this code's. The figures and the report both get their runs here.
"""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

CODE_KEY = "tethersim_code_sha256"


@functools.cache
def code_hash() -> str:
    """sha256 of the package's Python source, file by file in path order."""
    root = Path(__file__).parents[1]
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def result_path(data_dir, sc) -> Path:
    """Where the figures keep the result of a scenario: DATA/<scenario name>.nc."""
    return Path(data_dir) / f"{sc.name}.nc"


def cached_run(sc, target, rerun: bool = False, on_run=None):
    """The result of scenario `sc`: read from `target` when it was run from the same
    scenario text by the same code (and `rerun` is false), else run now and written to
    `target`.

    on_run(name) is called before a run starts.
    """
    from ..results import read_netcdf, write_netcdf
    from ..simulation import simulate
    target = Path(target)
    if target.exists() and not rerun:
        ds = read_netcdf(target)
        if ds.attrs.get("scenario") == sc.source and ds.attrs.get(CODE_KEY) == code_hash():
            return ds
    if on_run:
        on_run(sc.name)
    ds = simulate(sc)
    ds.attrs[CODE_KEY] = code_hash()
    write_netcdf(ds, target)
    return ds


def variant_runs(path, data_dir, rerun: bool = False, overrides=None, on_run=None):
    """[(label, Dataset)] for every variant of a scenario file, running what is missing
    or out of date; label is None for a file without variants."""
    from ..scenario import load_variants
    return [(label, cached_run(sc, result_path(data_dir, sc), rerun, on_run))
            for label, sc in load_variants(path, overrides, across_files=True)]


def stored_runs(path, data_dir) -> list:
    """[(label, Dataset)] for the variants of a scenario file whose result file exists,
    as stored (nothing is run or compared)."""
    from ..results import read_netcdf
    from ..scenario import load_variants
    out = []
    for label, sc in load_variants(path):
        f = result_path(data_dir, sc)
        if f.exists():
            out.append((label, read_netcdf(f)))
    return out
