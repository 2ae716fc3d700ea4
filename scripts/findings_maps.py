"""Where the paper's skip-rope and attenuation findings hold: run the sweeps of
scripts/findings/grids.py and write docs/findings.md with its tables and maps.

    PYTHONPATH=src python scripts/findings_maps.py [--fine] [--method anchor|remesh]
                        [--workers N] [--out DIR] [--only NAME ...] [--report-only]

--method is the maps' bead chain (grids.METHODS): remesh (the default: links split to
keep 40 beads to the end, checked against 80 and, for the count check, 20) or anchor
(80 beads at 20 km, 4 left at 1 km, checked against 160: the maps before remesh).
Runs go to DIR (default results/findings/<level>-<method>/); a second call skips the
runs that are done (tethersim.sweep) and re-measures stored runs when the declared
measures change; --only runs the named sweeps alone (no page). With the anchor chain the coarse grids are 53 runs (3 x 3 grids, 80 beads, six runs at
160 beads, four variable-mass attempts, eight Galerkin runs): an 80-bead orbiting
retrieval takes ~11 s on a quiet core, a 160-bead one ~55 s; on this shared machine
(load 11 to 18) the whole took about 55 minutes on 2 workers. --fine is 5 x 5 grids,
103 runs. The remesh maps are 59 runs (six more at 20 beads, the count check) and cost
more, the chain keeping its count at 1 km: on 2 workers at load 10 to 16, the nine
orbiting speed runs at 40 beads took 833 s (with ~300 s of first compilation), the nine
of the amplitude map 488 s, the three orbiting runs at 80 beads 798 s and at 20 beads
104 s; a simplified run at 40 beads (it holds l_f to 3 orbits) takes 5 to 15 minutes.
--report-only rewrites the page from the summaries.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "findings"))

import grids  # noqa: E402
import report  # noqa: E402


def run_all(level: str, method: str, out: Path, workers: int, only=None) -> dict:
    from tethersim.sweep import load_sweep, run_sweep
    (out / "sweeps").mkdir(parents=True, exist_ok=True)
    tables = {}
    known = grids.sweeps(level, method)
    for name in only or known:  # --only: in the order given
        sweep = known[name]
        path = out / "sweeps" / f"{name}.toml"
        text = grids.sweep_text(name, sweep)
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
        spec = load_sweep(path)
        started = time.perf_counter()
        tables[name] = run_sweep(spec, out / name, workers=workers)
        done = tables[name]["status"].value_counts().to_dict()
        print(f"{name}: {len(spec.runs)} runs, {done}, {time.perf_counter() - started:.0f} s",
              flush=True)
    return tables


def read_all(level: str, method: str, out: Path) -> dict:
    """The summaries. A sweep not finished (no summary.csv) gives the rows of the runs it
    has done, the others with status "pending", which the page lists as not run."""
    import pandas as pd
    from tethersim.sweep import load_sweep
    from tethersim.sweep.store import recorded
    from tethersim.sweep.summary import summary_table
    tables = {}
    for name, sweep in grids.sweeps(level, method).items():
        path = out / name / "summary.csv"
        if path.is_file():
            tables[name] = pd.read_csv(path)
            continue
        spec_path = out / "sweeps" / f"{name}.toml"
        spec_path.parent.mkdir(parents=True, exist_ok=True)
        spec_path.write_text(grids.sweep_text(name, sweep))
        spec = load_sweep(spec_path)
        rows = {r.run_id: recorded(out / name, r).row for r in spec.runs}
        tables[name] = summary_table(spec, {k: v for k, v in rows.items() if v})
        done = sum(v is not None for v in rows.values())
        print(f"{name}: {done} of {len(spec.runs)} runs done", flush=True)
    return tables


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fine", action="store_true", help="5 x 5 grids instead of 3 x 3")
    ap.add_argument("--method", choices=sorted(grids.METHODS), default="remesh",
                    help="the maps' bead chain [remesh]")
    ap.add_argument("--only", nargs="+", default=None, metavar="NAME",
                    help="run only these sweeps of grids.py, in this order (no page is written)")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (0: none)")
    ap.add_argument("--out", type=Path, default=None, help="runs [results/findings/<level>]")
    ap.add_argument("--docs", type=Path, default=grids.ROOT / "docs")
    ap.add_argument("--report-only", action="store_true", help="only rewrite the page")
    a = ap.parse_args(argv)
    level = "fine" if a.fine else "coarse"
    out = a.out or grids.ROOT / "results" / "findings" / f"{level}-{a.method}"
    known = grids.sweeps(level, a.method)
    for name in a.only or []:
        if name not in known:
            ap.exit(2, f"--only: unknown sweep {name!r} (known: {', '.join(known)})\n")
    if a.only:
        run_all(level, a.method, out, a.workers, a.only)
        return
    tables = (read_all(level, a.method, out) if a.report_only
              else run_all(level, a.method, out, a.workers))
    written = report.write(tables, level, a.method, out, a.docs)
    print("wrote " + ", ".join(str(p) for p in written))


if __name__ == "__main__":
    main()
